// Checks what a viewer makes of Holdfast's data, with the viewer's own parsing code: Lichtblick's
// mcap-support (parseChannel and the JSON-Schema / Protobuf parsers) and message-path (the path
// parser and the structure traversal its Plot/RawMessages/... inputs validate with), vendored
// verbatim under vendor/lichtblick (see PROVENANCE.md), and the npm packages Lichtblick uses
// (@mcap/core, its wasm decompressors, protobufjs 7.2.5 with Lichtblick's patch,
// @foxglove/ws-protocol).
//
//   node check.mjs [--mcap FILE]... [--ws URL] [--layout FILE] [--expect-official NAME]...
//                  [--timeout-s 10] [--max-per-channel N] [--fallback-subprotocol foxglove.sdk.v1]
//                  [--allow-silent TOPIC]...
//
// Prints one JSON report on stdout (format in README.md beside this file) and exits 1 when any
// check failed ("failures" lists them), 2 on a usage error.
import { open } from "node:fs/promises";
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const lichtblick = require("./lib/lichtblick.cjs");
const { McapIndexedReader, McapStreamReader } = require("@mcap/core");
const base64 = require("@protobufjs/base64");

const { parseChannel, loadDecompressHandlers } = lichtblick;
const { parseMessagePath } = lichtblick.messagePath;
const { messagePathStructures, traverseStructure, validTerminatingStructureItem } =
  lichtblick.messagePathsForDatatype;

const LICHTBLICK = { repo: "https://github.com/lichtblick-suite/lichtblick", commit: "9554e1e429c2c6409d4ea44d2f0e3082049f82ab" };
// packages/suite-base/src/panels/shared/constants.ts and panels/Gauge/constants.ts
const PLOTABLE_ROS_TYPES = ["bool", "duration", "float32", "float64", "int16", "int32", "int64", "int8", "string", "time", "uint16", "uint32", "uint64", "uint8"];
const GAUGE_DATA_TYPES = ["float32", "float64", "int16", "int32", "int8", "string", "uint16", "uint32", "uint8"];
const NUMERIC = ["bool", "duration", "float32", "float64", "int16", "int32", "int64", "int8", "time", "uint16", "uint32", "uint64", "uint8"];
// packages/suite-base/src/util/layout.ts
const PANEL_TITLE_CONFIG_KEY = "foxglovePanelTitle";
const LICHTBLICK_SUBPROTOCOL = "foxglove.websocket.v1"; // FoxgloveClient.SUPPORTED_SUBPROTOCOL

// ---------------------------------------------------------------------------------------------
function parseArgs(argv) {
  const a = { mcap: [], ws: null, layout: null, official: [], timeoutS: 10, maxPerChannel: null, fallback: "foxglove.sdk.v1", allowSilent: [] };
  for (let i = 0; i < argv.length; i++) {
    const k = argv[i];
    const v = () => { if (i + 1 >= argv.length) usage(`${k} needs a value`); return argv[++i]; };
    if (k === "--mcap") a.mcap.push(v());
    else if (k === "--ws") a.ws = v();
    else if (k === "--layout") a.layout = v();
    else if (k === "--expect-official") a.official.push(v());
    else if (k === "--timeout-s") a.timeoutS = Number(v());
    else if (k === "--max-per-channel") a.maxPerChannel = Number(v());
    else if (k === "--fallback-subprotocol") a.fallback = v() || null;
    else if (k === "--allow-silent") a.allowSilent.push(v());
    else usage(`unknown argument ${k}`);
  }
  if (a.mcap.length === 0 && !a.ws) usage("give --mcap FILE and/or --ws URL");
  return a;
}
function usage(msg) {
  process.stderr.write(`viewer-check: ${msg}\nusage: node check.mjs [--mcap FILE]... [--ws URL] [--layout FILE] [--expect-official NAME]... [--timeout-s S] [--max-per-channel N] [--fallback-subprotocol P|''] [--allow-silent TOPIC]...\n`);
  process.exit(2);
}

const errText = (e) => (e instanceof Error ? e.message : String(e));

/** Field list as the viewer holds it (MessageDefinitionField), compacted for the report. */
function fieldsOf(def) {
  return (def?.definitions ?? []).map((f) => {
    const o = { name: f.name, type: f.type };
    if (f.isArray) o.isArray = true;
    if (f.arrayLength != undefined) o.arrayLength = f.arrayLength;
    if (f.isComplex) o.isComplex = true;
    if (f.isConstant) { o.isConstant = true; o.value = typeof f.value === "bigint" ? String(f.value) : f.value; }
    return o;
  });
}

/**
 * Compares a decoded message with the datatypes the viewer lists for it: keys it holds that the
 * datatypes do not name (the viewer would not offer them), and values whose kind does not match
 * the listed type (null counted apart).
 */
function auditValue(value, typeName, datatypes, path, acc, depth = 0) {
  const def = datatypes.get(typeName);
  if (!def || value == null || typeof value !== "object" || depth > 16) return;
  const fields = new Map(def.definitions.filter((f) => !f.isConstant).map((f) => [f.name, f]));
  for (const [key, v] of Object.entries(value)) {
    const f = fields.get(key);
    const here = path ? `${path}.${key}` : key;
    if (!f) { acc.unlisted.add(here); if (depth === 0) acc.topUnlisted = true; continue; }
    const check = (x, p) => {
      if (x === null || x === undefined) { acc.nulls.set(p, (acc.nulls.get(p) ?? 0) + 1); return; }
      if (f.isComplex) { if (typeof x !== "object") acc.mismatch(p, f.type, typeof x); else auditValue(x, f.type, datatypes, p, acc, depth + 1); return; }
      const t = f.type;
      const ok = t === "string" ? typeof x === "string"
        : t === "bool" ? typeof x === "boolean"
          : /int64$/.test(t) ? typeof x === "bigint" || typeof x === "number"
            : /^(u?int(8|16|32)|float(32|64))$/.test(t) ? typeof x === "number"
              : true;
      if (!ok) acc.mismatch(p, t, typeof x);
    };
    if (f.isArray) {
      if (f.type === "uint8" && x8(v)) continue;
      if (!Array.isArray(v) && !ArrayBuffer.isView(v)) { if (v === null) acc.nulls.set(here, (acc.nulls.get(here) ?? 0) + 1); else acc.mismatch(here, `${f.type}[]`, typeof v); continue; }
      Array.from(v).forEach((x) => check(x, `${here}[]`));
    } else check(v, here);
  }
}
const x8 = (v) => v instanceof Uint8Array;

function newChannelReport(base) {
  return {
    topic: base.topic, channel_id: base.id, schema_name: base.schemaName ?? null,
    schema_encoding: base.schemaEncoding ?? null, message_encoding: base.messageEncoding,
    parsed: false, error: null, messages: 0, decoded: 0, decode_errors: 0, first_decode_error: null,
    messages_with_unlisted_keys: 0, unlisted_keys: [], value_type_mismatches: [], null_values: {},
    root_fields: [], datatypes: {},
  };
}
function makeAudit() {
  const acc = { unlisted: new Set(), topUnlisted: false, nulls: new Map(), mism: new Map() };
  acc.mismatch = (p, want, got) => { const k = `${p}: expected ${want}, got ${got}`; acc.mism.set(k, (acc.mism.get(k) ?? 0) + 1); };
  return acc;
}
/** Decodes one message with the channel's parsed deserializer and audits it. */
function decodeInto(rep, state, data) {
  rep.messages++;
  if (!state.parsed) return;
  try {
    const msg = state.parsed.deserialize(data);
    rep.decoded++;
    const acc = state.acc;
    acc.topUnlisted = false;
    auditValue(msg, rep.schema_name ?? "", state.parsed.datatypes, "", acc);
    if (acc.topUnlisted || (rep.schema_name == null && msg && typeof msg === "object" && Object.keys(msg).length > 0)) rep.messages_with_unlisted_keys++;
    if (rep.schema_name == null && msg && typeof msg === "object") Object.keys(msg).forEach((k) => acc.unlisted.add(k));
  } catch (e) {
    rep.decode_errors++;
    rep.first_decode_error ??= errText(e);
  }
}
function finishChannel(rep, state) {
  if (state.parsed) {
    for (const [name, def] of state.parsed.datatypes) rep.datatypes[name] = fieldsOf(def);
    rep.root_fields = rep.datatypes[rep.schema_name ?? ""] ?? [];
  }
  if (state.acc) {
    rep.unlisted_keys = [...state.acc.unlisted].sort();
    rep.value_type_mismatches = [...state.acc.mism].map(([what, count]) => ({ what, count }));
    rep.null_values = Object.fromEntries(state.acc.nulls);
  }
}
function channelFailures(where, rep, failures) {
  if (!rep.parsed) failures.push(`${where} ${rep.topic}: channel not parsed by the viewer: ${rep.error}`);
  if (rep.decode_errors > 0) failures.push(`${where} ${rep.topic}: ${rep.decode_errors} message(s) failed to decode: ${rep.first_decode_error}`);
  if (rep.messages_with_unlisted_keys > 0) failures.push(`${where} ${rep.topic}: ${rep.messages_with_unlisted_keys} message(s) hold keys the datatypes do not list: ${rep.unlisted_keys.join(", ")}`);
  else if (rep.unlisted_keys.length > 0) failures.push(`${where} ${rep.topic}: nested keys the datatypes do not list: ${rep.unlisted_keys.join(", ")}`);
  for (const m of rep.value_type_mismatches) failures.push(`${where} ${rep.topic}: ${m.what} (${m.count} value(s))`);
}

// ---------------------------------------------------------------------------------------------
// (1) MCAP, as McapIterableSource / McapIndexedIterableSource / McapUnindexedIterableSource do.
async function checkMcap(file, opts, failures) {
  const out = { kind: "mcap", file, reader: null, problems: [], channels: [], datatypes: new Map(), topics: [], _schemaBytes: new Map() };
  const decompressHandlers = await loadDecompressHandlers();
  const fh = await open(file, "r");
  try {
    const { size } = await fh.stat();
    const readable = {
      size: async () => BigInt(size),
      read: async (offset, length) => {
        const buf = new Uint8Array(Number(length));
        const { bytesRead } = await fh.read(buf, 0, buf.length, Number(offset));
        if (bytesRead !== buf.length) throw new Error(`short read at ${offset}`);
        return buf;
      },
    };
    let reader;
    try {
      reader = await McapIndexedReader.Initialize({ readable, decompressHandlers });
      if (reader.chunkIndexes.length === 0 || reader.channelsById.size === 0) reader = undefined;
    } catch (e) {
      out.problems.push(`indexed reader: ${errText(e)} (the viewer falls back to the stream reader)`);
      reader = undefined;
    }
    const states = new Map(); // channel id -> {rep, parsed, acc, seen}
    const addChannel = (channel, schema) => {
      const rep = newChannelReport({ topic: channel.topic, id: channel.id, schemaName: schema?.name, schemaEncoding: schema?.encoding, messageEncoding: channel.messageEncoding });
      const st = { rep, parsed: null, acc: makeAudit(), seen: 0, last: null };
      if (channel.schemaId !== 0 && schema == undefined) {
        rep.error = `Missing schema info for schema id ${channel.schemaId} (channel ${channel.id}, topic ${channel.topic})`;
      } else {
        try {
          st.parsed = parseChannel({ messageEncoding: channel.messageEncoding, schema });
          rep.parsed = true;
          if (schema?.encoding === "protobuf") out._schemaBytes.set(channel.topic, schema.data);
          for (const [n, d] of st.parsed.datatypes) out.datatypes.set(n, d);
          out.topics.push({ name: channel.topic, schemaName: schema?.name });
        } catch (e) {
          rep.error = `Error in topic ${channel.topic} (channel ${channel.id}): ${errText(e)}`;
        }
      }
      states.set(channel.id, st);
      out.channels.push(rep);
    };
    const onMessage = (m) => {
      const st = states.get(m.channelId);
      if (!st) return;
      st.seen++;
      if (opts.maxPerChannel != null && st.seen > opts.maxPerChannel) { st.rep.messages++; st.last = m.data; st.skipped = (st.skipped ?? 0) + 1; return; }
      decodeInto(st.rep, st, m.data);
    };
    if (reader) {
      out.reader = "indexed";
      for (const channel of reader.channelsById.values()) addChannel(channel, reader.schemasById.get(channel.schemaId));
      for await (const m of reader.readMessages()) onMessage(m);
    } else {
      out.reader = "stream";
      const stream = new McapStreamReader({ decompressHandlers });
      const schemas = new Map();
      const buf = new Uint8Array(1 << 20);
      let pos = 0;
      for (;;) {
        const { bytesRead } = await fh.read(buf, 0, buf.length, pos);
        if (bytesRead === 0) break;
        pos += bytesRead;
        stream.append(buf.slice(0, bytesRead));
        for (let rec; (rec = stream.nextRecord()); ) {
          if (rec.type === "Schema") schemas.set(rec.id, rec);
          else if (rec.type === "Channel" && !states.has(rec.id)) addChannel(rec, rec.schemaId === 0 ? undefined : schemas.get(rec.schemaId));
          else if (rec.type === "Message") onMessage(rec);
        }
      }
      if (!stream.done()) out.problems.push("the file ends inside a record (truncated recording)");
    }
    for (const st of states.values()) {
      if (st.last) { st.rep.messages--; decodeInto(st.rep, st, st.last); st.skipped--; }
      if (st.skipped) st.rep.not_decoded = st.skipped;
      finishChannel(st.rep, st);
      channelFailures(`mcap ${file}:`, st.rep, failures);
    }
    // Falling back to the stream reader is what the viewer does silently; a file that ends inside a
    // record (a recording still open, or cut) is a failure.
    for (const p of out.problems) if (!p.startsWith("indexed reader:")) failures.push(`mcap ${file}: ${p}`);
  } finally {
    await fh.close();
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// (2) Live Foxglove WebSocket server, as FoxgloveWebSocketPlayer does.
const textEncoder = new TextEncoder();
function channelForParse(channel) {
  // FoxgloveWebSocketPlayer's "advertise" handler, schema encodings json/protobuf/flatbuffer/ros1/cdr.
  let schemaEncoding;
  let schemaData;
  if (channel.encoding === "json" && (channel.schemaEncoding == undefined || channel.schemaEncoding === "jsonschema")) {
    schemaEncoding = "jsonschema";
    schemaData = textEncoder.encode(channel.schema);
  } else if ((channel.encoding === "protobuf" && (channel.schemaEncoding == undefined || channel.schemaEncoding === "protobuf")) ||
    (channel.encoding === "flatbuffer" && (channel.schemaEncoding == undefined || channel.schemaEncoding === "flatbuffer"))) {
    schemaEncoding = channel.encoding;
    schemaData = new Uint8Array(base64.length(channel.schema));
    if (base64.decode(channel.schema, schemaData, 0) !== schemaData.byteLength) throw new Error(`Failed to decode base64 schema on channel ${channel.id}`);
  } else if (channel.encoding === "ros1" && (channel.schemaEncoding == undefined || channel.schemaEncoding === "ros1msg")) {
    schemaEncoding = "ros1msg";
    schemaData = textEncoder.encode(channel.schema);
  } else if (channel.encoding === "cdr" && (channel.schemaEncoding == undefined || ["ros2idl", "ros2msg", "omgidl"].includes(channel.schemaEncoding))) {
    schemaEncoding = channel.schemaEncoding ?? "ros2msg";
    schemaData = textEncoder.encode(channel.schema);
  } else {
    throw new Error(channel.schemaEncoding
      ? `Unsupported combination of message / schema encoding: (${channel.encoding} / ${channel.schemaEncoding})`
      : `Unsupported message encoding ${channel.encoding}`);
  }
  return { messageEncoding: channel.encoding, schema: { name: channel.schemaName, encoding: schemaEncoding, data: schemaData } };
}

/**
 * Opens the socket and the FoxgloveClient on it at once (as FoxgloveWebSocketPlayer does: the
 * server sends serverInfo and its advertisements right after the handshake). Resolves when the
 * handshake succeeded or failed.
 */
async function connect(FoxgloveClient, url, subprotocol, timeoutMs) {
  const { default: WebSocket } = await import("ws");
  const ws = new WebSocket(url, [subprotocol]);
  const client = new FoxgloveClient({ ws });
  const early = { serverInfo: null, advertised: [], errors: [] };
  client.on("serverInfo", (info) => { early.serverInfo = info; });
  client.on("advertise", (channels) => early.advertised.push(...channels));
  client.on("error", (e) => early.errors.push(e));
  return await new Promise((resolve) => {
    const timer = setTimeout(() => { ws.terminate(); resolve({ error: "no handshake within the timeout" }); }, timeoutMs);
    ws.once("open", () => { clearTimeout(timer); resolve({ ws, client, early, negotiated: ws.protocol }); });
    ws.once("unexpected-response", (_req, res) => { clearTimeout(timer); resolve({ error: `server answered the handshake with HTTP ${res.statusCode}` }); ws.terminate(); });
    ws.once("error", (e) => { clearTimeout(timer); resolve({ error: errText(e) }); });
  });
}

async function checkWs(url, opts, failures) {
  const { default: protocol } = await import("@foxglove/ws-protocol");
  const { FoxgloveClient } = protocol;
  const out = { kind: "ws", url, lichtblick_subprotocol: FoxgloveClient.SUPPORTED_SUBPROTOCOL, handshake: {}, subprotocol_used: null, server_name: null, capabilities: [], problems: [], channels: [], datatypes: new Map(), topics: [], _schemaBytes: new Map() };
  const timeoutMs = opts.timeoutS * 1000;
  let conn = await connect(FoxgloveClient, url, FoxgloveClient.SUPPORTED_SUBPROTOCOL, timeoutMs);
  out.handshake[FoxgloveClient.SUPPORTED_SUBPROTOCOL] = conn.error ? `refused: ${conn.error}` : `accepted (negotiated ${JSON.stringify(conn.negotiated)})`;
  if (conn.error) {
    failures.push(`ws ${url}: the viewer's handshake (subprotocol ${FoxgloveClient.SUPPORTED_SUBPROTOCOL}) fails: ${conn.error}`);
    out.handshake.note = `Lichtblick offers only ${FoxgloveClient.SUPPORTED_SUBPROTOCOL}; its pinned @foxglove/ws-protocol 0.7.2 also throws when the server negotiates any other subprotocol, so the fallback below is this checker's, not the viewer's`;
    if (!opts.fallback) return out;
    conn = await connect(FoxgloveClient, url, opts.fallback, timeoutMs);
    out.handshake[opts.fallback] = conn.error ? `refused: ${conn.error}` : `accepted (negotiated ${JSON.stringify(conn.negotiated)})`;
    if (conn.error) { failures.push(`ws ${url}: no handshake with ${opts.fallback} either: ${conn.error}`); return out; }
    out.subprotocol_used = opts.fallback;
  } else out.subprotocol_used = FoxgloveClient.SUPPORTED_SUBPROTOCOL;

  const { client, early } = conn;
  const byId = new Map(); // channel id -> state
  const bySub = new Map();
  await new Promise((resolve) => {
    let settleTimer = null;
    const deadline = setTimeout(resolve, timeoutMs);
    const maybeDone = () => {
      const pending = [...byId.values()].filter((s) => s.parsed && s.rep.messages === 0 && !opts.allowSilent.includes(s.rep.topic));
      if (byId.size > 0 && pending.length === 0 && settleTimer == null) {
        // a short grace period so that a further advertisement batch is not missed
        settleTimer = setTimeout(() => {
          settleTimer = null;
          const still = [...byId.values()].filter((s) => s.parsed && s.rep.messages === 0 && !opts.allowSilent.includes(s.rep.topic));
          if (still.length === 0) { clearTimeout(deadline); resolve(); }
        }, 300);
      }
    };
    const onServerInfo = (info) => { out.server_name = info.name; out.capabilities = info.capabilities; };
    if (early.serverInfo) onServerInfo(early.serverInfo);
    for (const e of early.errors) out.problems.push(`client error: ${errText(e)}`);
    client.on("error", (e) => out.problems.push(`client error: ${errText(e)}`));
    client.on("serverInfo", onServerInfo);
    client.on("status", (s) => { if (s.level >= 2) out.problems.push(`server status (level ${s.level}): ${s.message}`); });
    client.on("close", () => { clearTimeout(deadline); resolve(); });
    const onAdvertise = (channels) => {
      for (const channel of channels) {
        const rep = newChannelReport({ topic: channel.topic, id: channel.id, schemaName: channel.schemaName, schemaEncoding: channel.schemaEncoding, messageEncoding: channel.encoding });
        const st = { rep, parsed: null, acc: makeAudit() };
        try {
          const forParse = channelForParse(channel);
          st.parsed = parseChannel(forParse);
          rep.parsed = true;
          if (forParse.schema.encoding === "protobuf") out._schemaBytes.set(channel.topic, forParse.schema.data);
          for (const [n, d] of st.parsed.datatypes) out.datatypes.set(n, d);
          out.topics.push({ name: channel.topic, schemaName: channel.schemaName });
          bySub.set(client.subscribe(channel.id), st);
        } catch (e) {
          rep.error = `Failed to parse channel schema on ${channel.topic}: ${errText(e)}`;
        }
        byId.set(channel.id, st);
      }
      maybeDone();
    };
    onAdvertise(early.advertised);
    client.on("advertise", onAdvertise);
    client.on("message", ({ subscriptionId, data }) => {
      const st = bySub.get(subscriptionId);
      if (!st) return;
      decodeInto(st.rep, st, data);
      maybeDone();
    });
  });
  try { client.close(); } catch { /* closing */ }
  for (const st of byId.values()) {
    finishChannel(st.rep, st);
    out.channels.push(st.rep);
    channelFailures(`ws ${url}:`, st.rep, failures);
    if (st.parsed && st.rep.messages === 0 && !opts.allowSilent.includes(st.rep.topic)) failures.push(`ws ${url}: ${st.rep.topic}: no message within ${opts.timeoutS} s`);
  }
  if (byId.size === 0) failures.push(`ws ${url}: no channel advertised within ${opts.timeoutS} s`);
  for (const p of out.problems) failures.push(`ws ${url}: ${p}`);
  return out;
}

// ---------------------------------------------------------------------------------------------
// (3) Layout: every message path of every panel, resolved as the panels' MessagePathInput does.
function layoutPaths(panelId, type, config) {
  const paths = []; // {field, path, validTypes, numeric}
  const add = (field, path, validTypes, numeric = false) => { if (typeof path === "string" && path !== "") paths.push({ field, path, validTypes, numeric }); };
  const topics = []; // {field, topic}
  switch (type) {
    case "Plot":
      (config.paths ?? []).forEach((p, i) => add(`paths[${i}].value`, p?.value, PLOTABLE_ROS_TYPES, true));
      if (config.xAxisPath) add("xAxisPath.value", config.xAxisPath.value, PLOTABLE_ROS_TYPES, true);
      break;
    case "StateTransitions":
      (config.paths ?? []).forEach((p, i) => add(`paths[${i}].value`, p?.value, PLOTABLE_ROS_TYPES));
      break;
    case "RawMessages":
      add("topicPath", config.topicPath, undefined);
      add("diffTopicPath", config.diffTopicPath, undefined);
      break;
    case "Gauge":
      add("path", config.path, GAUGE_DATA_TYPES, true);
      break;
    case "Indicator":
      add("path", config.path, ["primitive"]);
      break;
    case "Table":
      add("topicPath", config.topicPath, undefined);
      break;
    case "3D":
      for (const t of Object.keys(config.topics ?? {})) topics.push({ field: `topics.${t}`, topic: t });
      break;
    default:
      for (const k of ["path", "topicPath"]) add(k, config[k], undefined);
      (Array.isArray(config.paths) ? config.paths : []).forEach((p, i) => add(`paths[${i}].value`, p?.value, undefined));
  }
  return { paths, topics };
}

function explainTraversal(structure, parts) {
  let item = structure;
  let at = "";
  for (const part of parts) {
    if (part.type === "name") {
      if (!item || item.structureType !== "message") return `.${part.name}: ${at || "the message"} is ${item ? `a ${item.structureType}` : "missing"}, not a message (index it first?)`;
      const next = item.nextByName[part.name];
      if (!next) return `field "${part.name}" is not in ${item.datatype || "the message"} (fields: ${Object.keys(item.nextByName).join(", ")})`;
      item = next;
      at += `.${part.name}`;
    } else if (part.type === "slice") {
      if (!item || item.structureType !== "array") return `indexing [${part.start === part.end ? part.start : `${part.start}:${part.end}`}] on ${at || "the message"}, which is ${item ? `a ${item.structureType}${item.structureType === "primitive" ? ` (${item.primitiveType})` : ""}` : "missing"}, not an array`;
      item = item.next;
      at += "[]";
    } else if (part.type === "filter") {
      if (!item || item.structureType !== "message") return `filter {${part.repr}} on ${at || "the message"}, which is not a message`;
      if (part.value == undefined) return `filter {${part.repr}} has no value`;
      let cur = item;
      for (const n of part.path) { cur = cur?.structureType === "message" ? cur.nextByName[n] : undefined; if (!cur) return `filter {${part.repr}}: field "${n}" not found`; }
    }
  }
  return null;
}

function resolvePath(src, pathText, validTypes, numeric) {
  const parsed = parseMessagePath(pathText);
  if (!parsed) return { resolved: false, reason: "the message-path parser rejects it" };
  const topic = src.topics.find((t) => t.name === parsed.topicName);
  if (!topic) {
    const failed = src.channels.find((c) => c.topic === parsed.topicName);
    return { resolved: false, reason: failed ? `topic "${parsed.topicName}" exists but the viewer dropped it (${failed.error})` : `no topic "${parsed.topicName}"` };
  }
  let structures;
  try { structures = src.structures ??= messagePathStructures(src.datatypes); } catch (e) { return { resolved: false, reason: `datatypes: ${errText(e)}` }; }
  const structure = topic.schemaName == undefined ? { structureType: "message", nextByName: {}, datatype: "" } : structures[topic.schemaName];
  const result = traverseStructure(structure, parsed.messagePath);
  const leaf = result.structureItem;
  const leafType = leaf ? (leaf.structureType === "primitive" ? leaf.primitiveType : leaf.structureType === "message" ? `message ${leaf.datatype}` : "array") : null;
  if (!result.valid || !leaf) return { resolved: false, reason: explainTraversal(structure, parsed.messagePath) ?? "the path does not traverse the datatypes", leaf_type: leafType };
  if (!validTerminatingStructureItem(leaf, validTypes)) return { resolved: false, reason: `the path ends on ${leafType}; the panel accepts ${validTypes.join(", ")}`, leaf_type: leafType };
  if (numeric && !(leaf.structureType === "primitive" && NUMERIC.includes(leaf.primitiveType))) return { resolved: false, reason: `the path ends on ${leafType}, not a number`, leaf_type: leafType };
  return { resolved: true, leaf_type: leafType, modifier: parsed.modifier ?? null };
}

function layoutTreeIds(node, acc) {
  if (typeof node === "string") acc.add(node);
  else if (node && typeof node === "object") { layoutTreeIds(node.first, acc); layoutTreeIds(node.second, acc); }
  return acc;
}

function checkLayout(file, sources, failures) {
  const layout = JSON.parse(readFileSync(file, "utf8"));
  const configById = layout.configById ?? {};
  const out = { file, panels: [], paths: [], unresolved: [], title_issues: [], orphan_configs: [] };
  const inTree = layoutTreeIds(layout.layout, new Set());
  for (const cfg of Object.values(configById)) for (const tab of cfg?.tabs ?? []) layoutTreeIds(tab.layout, inTree);
  for (const [id, config] of Object.entries(configById)) {
    const type = id.split("!")[0] ?? "";
    const titleKey = typeof config?.[PANEL_TITLE_CONFIG_KEY] === "string" ? PANEL_TITLE_CONFIG_KEY : "title" in (config ?? {}) ? "title" : null;
    out.panels.push({ id, type, title_key: titleKey, title: config?.[PANEL_TITLE_CONFIG_KEY] ?? config?.title ?? null, in_layout: inTree.has(id) });
    if (config && "title" in config && !(PANEL_TITLE_CONFIG_KEY in config)) {
      const issue = `${id}: has "title" (${JSON.stringify(config.title)}) but no "${PANEL_TITLE_CONFIG_KEY}": Lichtblick does not show it as the panel's title`;
      out.title_issues.push(issue);
      failures.push(`layout ${file}: ${issue}`);
    }
    if (!inTree.has(id)) out.orphan_configs.push(id);
    const { paths, topics } = layoutPaths(id, type, config ?? {});
    for (const src of sources) {
      const label = src.kind === "mcap" ? src.file : src.url;
      for (const p of paths) {
        const r = { panel: id, field: p.field, path: p.path, source: label, ...resolvePath(src, p.path, p.validTypes, p.numeric) };
        out.paths.push(r);
        if (!r.resolved) { out.unresolved.push(r); failures.push(`layout ${file}: ${id} ${p.field} "${p.path}" against ${label}: ${r.reason}`); }
      }
      for (const t of topics) {
        const ok = src.topics.some((x) => x.name === t.topic);
        const r = { panel: id, field: t.field, path: t.topic, source: label, resolved: ok, reason: ok ? undefined : `no topic "${t.topic}" (or the viewer dropped it)` };
        out.paths.push(r);
        if (!ok) { out.unresolved.push(r); failures.push(`layout ${file}: ${id} ${t.field} against ${label}: ${r.reason}`); }
      }
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// (4) A channel's schema against the official foxglove schema (@foxglove/schemas).
function officialDatatypes(fullName, messageEncoding) {
  const internal = require("@foxglove/schemas/internal");
  const short = fullName.replace(/^foxglove\./, "");
  const schema = internal.foxgloveMessageSchemas[short];
  if (!schema) throw new Error(`@foxglove/schemas has no message schema ${short}`);
  const datatypes = new Map();
  if (messageEncoding === "json") {
    const json = internal.generateJsonSchema(schema);
    return { datatypes: lichtblick.parseJsonSchema(json, fullName).datatypes, root: null };
  }
  // Protobuf: the official .proto files, generated by the package as the foxglove SDK does.
  const protobufjs = require("protobufjs");
  const root = new protobufjs.Root();
  protobufjs.parse("syntax = \"proto3\"; package google.protobuf; message Timestamp { int64 seconds = 1; int32 nanos = 2; } message Duration { int64 seconds = 1; int32 nanos = 2; }", root, { keepCase: true });
  const enums = Object.values(internal.foxgloveEnumSchemas);
  for (const s of Object.values(internal.foxgloveMessageSchemas)) {
    if (s.protoEquivalent) continue;
    protobufjs.parse(internal.generateProto(s, enums.filter((e) => e.parentSchemaName === s.name)), root, { keepCase: true });
  }
  root.resolveAll();
  const type = root.lookupType(fullName);
  lichtblick.protobufDefinitionsToDatatypes(datatypes, type);
  return { datatypes, root };
}

function protoFields(type) {
  return type.fieldsArray.map((f) => ({ name: f.name, id: f.id, type: f.resolvedType ? f.resolvedType.fullName.replace(/^\./, "") : f.type, repeated: f.repeated }));
}

function compareOfficial(name, sources, failures) {
  const out = { schema: name, channels: [] };
  for (const src of sources) {
    for (const ch of src.channels.filter((c) => c.schema_name === name)) {
      const r = { source: src.kind === "mcap" ? src.file : src.url, topic: ch.topic, equal: false, differences: [] };
      out.channels.push(r);
      if (!ch.parsed) { r.differences.push(`not parsed by the viewer: ${ch.error}`); failures.push(`official ${name}: ${r.source} ${ch.topic}: ${ch.error}`); continue; }
      let off;
      try { off = officialDatatypes(name, ch.message_encoding); } catch (e) { r.differences.push(errText(e)); failures.push(`official ${name}: ${errText(e)}`); continue; }
      const names = new Set([...off.datatypes.keys(), ...Object.keys(ch.datatypes)]);
      for (const t of [...names].sort()) {
        // Field order is not part of the comparison (a JSON Schema's properties have none that matters).
        const sorted = (fs) => JSON.stringify([...fs].sort((a, b) => (a.name < b.name ? -1 : a.name > b.name ? 1 : 0)));
        const want = off.datatypes.has(t) ? sorted(fieldsOf(off.datatypes.get(t))) : null;
        const got = ch.datatypes[t] ? sorted(ch.datatypes[t]) : null;
        if (want !== got) r.differences.push(want == null ? `type ${t} is not in the official schema` : got == null ? `type ${t} is missing` : `type ${t}: fields ${got}, official ${want}`);
      }
      // The wire too (field numbers and protobuf types), for protobuf channels.
      if (off.root && src.rawSchemas?.has(ch.topic)) {
        const chType = src.rawSchemas.get(ch.topic);
        const wireDiff = (a, b, path, seen) => {
          if (seen.has(path)) return; seen.add(path);
          const fa = protoFields(a), fb = protoFields(b);
          if (JSON.stringify(fa) !== JSON.stringify(fb)) r.differences.push(`wire ${a.fullName.replace(/^\./, "")}: ${JSON.stringify(fa)} vs official ${JSON.stringify(fb)}`);
          for (const f of a.fieldsArray) { const g = b.fields[f.name]; if (f.resolvedType instanceof Object && f.resolvedType.fieldsArray && g?.resolvedType?.fieldsArray) wireDiff(f.resolvedType, g.resolvedType, f.resolvedType.fullName, seen); }
        };
        wireDiff(chType, off.root.lookupType(name), name, new Set());
      }
      r.equal = r.differences.length === 0;
      if (!r.equal) failures.push(`official ${name}: ${r.source} ${ch.topic}: ${r.differences.join("; ")}`);
    }
  }
  if (out.channels.length === 0) failures.push(`official ${name}: no channel with that schema`);
  return out;
}

// ---------------------------------------------------------------------------------------------
const opts = parseArgs(process.argv.slice(2));
const failures = [];
const sources = [];
const started = Date.now();
try {
  for (const f of opts.mcap) sources.push(await checkMcap(f, opts, failures));
  if (opts.ws) sources.push(await checkWs(opts.ws, opts, failures));
} catch (e) {
  failures.push(`checker error: ${e instanceof Error ? e.stack : String(e)}`);
}
// Raw protobuf types of protobuf channels, for the wire comparison (the report keeps datatypes only).
if (opts.official.length > 0) {
  const protobufjs = require("protobufjs");
  const { FileDescriptorSet } = require("protobufjs/ext/descriptor");
  for (const src of sources) {
    src.rawSchemas = new Map();
    for (const ch of src.channels.filter((c) => c.parsed && c.message_encoding === "protobuf" && src._schemaBytes?.has(c.topic))) {
      try {
        const root = protobufjs.Root.fromDescriptor(FileDescriptorSet.decode(src._schemaBytes.get(ch.topic)));
        root.resolveAll();
        src.rawSchemas.set(ch.topic, root.lookupType(ch.schema_name));
      } catch { /* the datatypes comparison still runs */ }
    }
  }
}
const layout = opts.layout ? checkLayout(opts.layout, sources, failures) : null;
const official = opts.official.map((n) => compareOfficial(n, sources, failures));
const report = {
  ok: failures.length === 0,
  failures,
  lichtblick: LICHTBLICK,
  elapsed_s: (Date.now() - started) / 1000,
  sources: sources.map(({ datatypes, topics, structures, rawSchemas, _schemaBytes, ...rest }) => rest),
  layout,
  official,
};
// Exit only once the report is written: process.exit() right after a write to a pipe cuts the
// report short (Node writes pipes asynchronously).
process.exitCode = report.ok ? 0 : 1;
process.stdout.write(
  JSON.stringify(report, (_k, v) => (typeof v === "bigint" ? v.toString() : v), 2) + "\n",
  () => process.exit(),
);
