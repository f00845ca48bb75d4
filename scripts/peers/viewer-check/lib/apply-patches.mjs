// npm postinstall: apply Lichtblick's own patch to protobufjs (vendor/lichtblick/patches/
// protobufjs.patch, verbatim from the Lichtblick repository; Lichtblick applies it through yarn's
// `patch:` protocol to protobufjs 7.2.5). It makes 64-bit integer fields decode to BigInt (and
// their defaults 0n), which parseProtobufSchema.ts relies on (google.protobuf.Timestamp/Duration
// `seconds` -> `sec`). npm has no patch protocol, so this applies the same diff with jsdiff and
// leaves a marker the checker verifies before it decodes anything.
import { createHash } from "node:crypto";
import { existsSync, readFileSync, writeFileSync } from "node:fs";
import { createRequire } from "node:module";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const require = createRequire(import.meta.url);
const { parsePatch, applyPatch } = require("diff");

const here = dirname(dirname(fileURLToPath(import.meta.url)));
const patchPath = join(here, "vendor/lichtblick/patches/protobufjs.patch");
const pkgDir = join(here, "node_modules/protobufjs");
const marker = join(pkgDir, ".lichtblick-patch");
const patchText = readFileSync(patchPath, "utf8");
const digest = createHash("sha256").update(patchText).digest("hex");
const version = JSON.parse(readFileSync(join(pkgDir, "package.json"), "utf8")).version;
if (version !== "7.2.5") throw new Error(`protobufjs ${version}: Lichtblick's patch is for 7.2.5`);
if (existsSync(marker) && readFileSync(marker, "utf8").trim() === digest) {
  console.log("[viewer-check] protobufjs already carries Lichtblick's patch");
  process.exit(0);
}
const patched = [];
for (const filePatch of parsePatch(patchText)) {
  const rel = filePatch.newFileName.replace(/^b\//, "");
  const file = join(pkgDir, rel);
  const out = applyPatch(readFileSync(file, "utf8"), filePatch);
  if (out === false) throw new Error(`Lichtblick's protobufjs patch does not apply to ${rel}`);
  writeFileSync(file, out);
  patched.push(rel);
}
writeFileSync(marker, digest + "\n");
console.log(`[viewer-check] applied Lichtblick's protobufjs patch to ${patched.join(", ")}`);
