// Loads the vendored Lichtblick sources (vendor/lichtblick, verbatim .ts and .ne files) in Node.
// Node cannot run them as they are, so — as Lichtblick's own build does with webpack/babel — they
// are transpiled: each .ts by TypeScript's transpileModule (CommonJS), grammar.ne by nearley's
// compiler (what nearley-loader runs). The output goes to node_modules/.viewer-check-build/<hash
// of the sources and tool versions>/, built once and reused. The workspace aliases Lichtblick
// resolves through its tsconfig/webpack (@lichtblick/message-path, @lichtblick/mcap-support,
// @lichtblick/suite-base/*) are mapped to those outputs; every other import resolves from this
// peer's node_modules (the pinned npm packages). No vendored source is changed.
"use strict";
const fs = require("node:fs");
const path = require("node:path");
const crypto = require("node:crypto");
const Module = require("node:module");

const root = path.resolve(__dirname, "..");
const vendor = path.join(root, "vendor", "lichtblick");
const sources = [
  "packages/mcap-support/src/parseChannel.ts",
  "packages/mcap-support/src/parseJsonSchema.ts",
  "packages/mcap-support/src/parseProtobufSchema.ts",
  "packages/mcap-support/src/protobufDefinitionsToDatatypes.ts",
  "packages/mcap-support/src/parseFlatbufferSchema.ts",
  "packages/mcap-support/src/types.ts",
  "packages/mcap-support/src/decompressHandlers.ts",
  "packages/message-path/src/index.ts",
  "packages/message-path/src/parseMessagePath.ts",
  "packages/message-path/src/types.ts",
  "packages/message-path/src/grammar.ne",
  "packages/suite-base/src/components/MessagePathSyntax/messagePathsForDatatype.ts",
  "packages/suite-base/src/components/MessagePathSyntax/isTypicalFilterName.ts",
  "packages/suite-base/src/util/assertNever.ts",
  "packages/suite-base/src/util/naturalSort.ts",
  "packages/suite-base/src/types/RosDatatypes.ts",
];

function pkgVersion(name) {
  return JSON.parse(fs.readFileSync(path.join(root, "node_modules", name, "package.json"), "utf8")).version;
}

function checkProtobufjsPatch() {
  const marker = path.join(root, "node_modules/protobufjs/.lichtblick-patch");
  const patch = fs.readFileSync(path.join(vendor, "patches/protobufjs.patch"));
  const digest = crypto.createHash("sha256").update(patch).digest("hex");
  if (!fs.existsSync(marker) || fs.readFileSync(marker, "utf8").trim() !== digest) {
    throw new Error("protobufjs lacks Lichtblick's patch: run `npm ci` in scripts/peers/viewer-check (its postinstall applies it)");
  }
}

function build() {
  const hash = crypto.createHash("sha256");
  hash.update(`typescript ${pkgVersion("typescript")} nearley ${pkgVersion("nearley")} v1\n`);
  for (const rel of sources) hash.update(rel).update("\0").update(fs.readFileSync(path.join(vendor, rel))).update("\0");
  const out = path.join(root, "node_modules", ".viewer-check-build", hash.digest("hex").slice(0, 16));
  if (fs.existsSync(path.join(out, ".complete"))) return out;

  const ts = require("typescript");
  const nearley = require("nearley");
  const compile = require("nearley/lib/compile");
  const generate = require("nearley/lib/generate");
  const bootstrapped = require("nearley/lib/nearley-language-bootstrapped");
  // A private temporary folder, renamed into place: concurrent checkers never see half a build.
  const tmp = `${out}.tmp-${process.pid}-${Date.now()}`;
  for (const rel of sources) {
    const text = fs.readFileSync(path.join(vendor, rel), "utf8");
    let js;
    let target;
    if (rel.endsWith(".ne")) {
      // What `nearleyc` (nearley/bin/nearleyc.js) does, first parse of the grammar file included;
      // the result is a CommonJS module (module.exports = grammar).
      const parser = new nearley.Parser(nearley.Grammar.fromCompiled(bootstrapped));
      parser.feed(text);
      parser.feed("\n");
      if (parser.results.length === 0) throw new Error(`${rel}: nearley could not parse the grammar`);
      js = generate(compile(parser.results[0], { version: pkgVersion("nearley"), args: [rel] }), "grammar");
      target = rel; // required as "./grammar.ne": Node loads an unknown extension as CommonJS JavaScript
    } else {
      js = ts.transpileModule(text, {
        fileName: rel,
        reportDiagnostics: false,
        compilerOptions: {
          module: ts.ModuleKind.CommonJS,
          target: ts.ScriptTarget.ES2022,
          esModuleInterop: true,
          sourceMap: false,
        },
      }).outputText;
      target = rel.replace(/\.ts$/, ".js");
    }
    const dest = path.join(tmp, target);
    fs.mkdirSync(path.dirname(dest), { recursive: true });
    fs.writeFileSync(dest, js);
  }
  fs.writeFileSync(path.join(tmp, "package.json"), '{ "type": "commonjs" }\n');
  fs.writeFileSync(path.join(tmp, ".complete"), "");
  try {
    fs.renameSync(tmp, out);
  } catch (err) {
    fs.rmSync(tmp, { recursive: true, force: true });
    if (!fs.existsSync(path.join(out, ".complete"))) throw err;
  }
  return out;
}

checkProtobufjsPatch();
const built = build();
const aliases = [
  ["@lichtblick/message-path", path.join(built, "packages/message-path/src/index.js")],
  ["@lichtblick/mcap-support", path.join(built, "packages/mcap-support/src/index.js")],
];
const suiteBase = "@lichtblick/suite-base/";
const originalResolve = Module._resolveFilename;
Module._resolveFilename = function resolveLichtblickAliases(request, parent, ...rest) {
  for (const [name, target] of aliases) if (request === name) return target;
  if (request.startsWith(suiteBase)) {
    return originalResolve.call(this, path.join(built, "packages/suite-base/src", request.slice(suiteBase.length)), parent, ...rest);
  }
  return originalResolve.call(this, request, parent, ...rest);
};

const at = (rel) => require(path.join(built, rel));
module.exports = {
  buildDir: built,
  parseChannel: at("packages/mcap-support/src/parseChannel.js").parseChannel,
  parseJsonSchema: at("packages/mcap-support/src/parseJsonSchema.js").parseJsonSchema,
  protobufDefinitionsToDatatypes: at("packages/mcap-support/src/protobufDefinitionsToDatatypes.js").protobufDefinitionsToDatatypes,
  loadDecompressHandlers: at("packages/mcap-support/src/decompressHandlers.js").loadDecompressHandlers,
  messagePath: at("packages/message-path/src/index.js"),
  messagePathsForDatatype: at("packages/suite-base/src/components/MessagePathSyntax/messagePathsForDatatype.js"),
};
