// A real Foxglove WebSocket client (foxglove's @foxglove/ws-protocol over `ws`) driving the
// holdfast console through one scripted session. Prints one JSON object of what it saw on
// stdout; the Rust test judges it. Usage: node client.mjs ws://127.0.0.1:PORT SPEC_JSON
// SPEC: {"param": {"name", "value"}, "bad_param": {"name", "value"}, "setpoint": {...},
//        "far_setpoint": {...}} (one the controller refuses)
import protocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = protocol;

const [url, specText] = process.argv.slice(2);
const spec = JSON.parse(specText);
const seen = {
  server_name: null, capabilities: [], channels: {}, services: [], states: [], statuses: [],
  parameters: null, after_set: null, after_bad_set: null, service_responses: {}, service_failures: {},
  telemetry_setpoints: [], station_keeping: [], parameter_updates: [], removed_status_ids: [], errors: [],
};
const deadline = setTimeout(() => finish("timeout"), 40000);
const decoder = new TextDecoder();
// The foxglove SDK's server names the protocol `foxglove.sdk.v1`: the same wire format as
// `foxglove.websocket.v1` (this client's), renamed. The client leaves the name to its socket.
const ws = new WebSocket(url, ["foxglove.sdk.v1"]);
const client = new FoxgloveClient({ ws });
const channelById = new Map();
const subscriptionTopic = new Map();
const waiters = [];

function when(predicate) {
  return new Promise((resolve) => {
    const check = () => { if (predicate()) { resolve(); return true; } return false; };
    if (!check()) waiters.push(check);
  });
}
function poke() { for (let i = waiters.length - 1; i >= 0; i--) if (waiters[i]()) waiters.splice(i, 1); }
function finish(outcome) {
  clearTimeout(deadline);
  seen.outcome = outcome;
  process.stdout.write(JSON.stringify(seen) + "\n");
  try { client.close(); } catch (_) {}
  process.exit(0);
}

client.on("error", (e) => { seen.errors.push(String(e)); poke(); });
client.on("serverInfo", (info) => {
  seen.server_name = info.name; seen.capabilities = info.capabilities; seen.subprotocol = ws.protocol; poke();
});
client.on("status", (s) => { seen.statuses.push({ level: s.level, message: s.message }); poke(); });
client.on("removeStatus", ({ statusIds }) => { seen.removed_status_ids.push(...statusIds); poke(); });
client.on("advertise", (channels) => {
  for (const c of channels) {
    channelById.set(c.id, c);
    seen.channels[c.topic] = { encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding };
    if (["vessel_state", "controller_telemetry", "station_keeping_error"].includes(c.topic)) {
      subscriptionTopic.set(client.subscribe(c.id), c.topic);
    }
  }
  poke();
});
client.on("advertiseServices", (services) => { for (const s of services) seen.services.push({ id: s.id, name: s.name }); poke(); });
client.on("message", ({ subscriptionId, data }) => {
  const topic = subscriptionTopic.get(subscriptionId);
  const msg = JSON.parse(decoder.decode(data));
  if (topic === "vessel_state" && seen.states.length < 5) seen.states.push(msg);
  if (topic === "controller_telemetry") seen.telemetry_setpoints.push({ setpoint: msg.setpoint, mode: msg.mode });
  if (topic === "station_keeping_error") { seen.station_keeping.push(msg); if (seen.station_keeping.length > 5) seen.station_keeping.shift(); }
  poke();
});
client.on("parameterValues", ({ parameters, id }) => {
  if (id === "list") seen.parameters = parameters;
  if (id === "set") seen.after_set = parameters;
  if (id === "bad") seen.after_bad_set = parameters;
  if (id === undefined) seen.parameter_updates.push(...parameters);
  poke();
});
client.on("serviceCallResponse", (r) => {
  const s = seen.services.find((x) => x.id === r.serviceId);
  seen.service_responses[s ? s.name : r.serviceId] = decoder.decode(r.data);
  poke();
});
client.on("serviceCallFailure", (r) => {
  const s = seen.services.find((x) => x.id === r.serviceId);
  seen.service_failures[s ? s.name : r.serviceId] = r.message;
  poke();
});

client.on("open", async () => {
  try {
    await when(() => seen.states.length >= 3);
    client.getParameters([], "list");
    await when(() => seen.parameters !== null);
    client.subscribeParameterUpdates([spec.param.name]);
    client.setParameters([{ name: spec.param.name, value: spec.param.value }], "set");
    await when(() => seen.after_set !== null);
    await when(() => seen.parameter_updates.some((p) => p.name === spec.param.name && p.value === spec.param.value));
    client.setParameters([{ name: spec.bad_param.name, value: spec.bad_param.value }], "bad");
    await when(() => seen.after_bad_set !== null);
    await when(() => seen.statuses.some((s) => s.message.includes(spec.bad_param.name) && s.level === 2));
    const ch = client.advertise({ topic: "setpoint", encoding: "json", schemaName: "holdfast.SetpointRequest" });
    client.sendMessage(ch, new TextEncoder().encode(JSON.stringify(spec.setpoint)));
    await when(() => seen.statuses.some((s) => s.message.startsWith("setpoint")));
    const sp = spec.setpoint;
    await when(() => seen.telemetry_setpoints.some((t) =>
      Math.abs(t.setpoint[0] - sp.x_m) < 1e-9 && Math.abs(t.setpoint[1] - sp.y_m) < 1e-9));
    client.sendMessage(ch, new TextEncoder().encode("{\"x_m\": 1}"));
    await when(() => seen.statuses.some((s) => s.message.startsWith("setpoint not understood")));
    // A setpoint the controller refuses (too far): refused by name, and its alarm latches as a
    // status until alarms/reset clears it.
    client.sendMessage(ch, new TextEncoder().encode(JSON.stringify(spec.far_setpoint)));
    await when(() => seen.statuses.some((s) => s.message.startsWith("setpoint: the controller refused")));
    await when(() => seen.statuses.some((s) => s.message.startsWith("ALARM setpoint refused")));
    const reset = seen.services.find((s) => s.name === "alarms/reset");
    client.sendServiceCallRequest({ serviceId: reset.id, callId: 2, encoding: "json", data: new TextEncoder().encode("{}") });
    await when(() => "alarms/reset" in seen.service_responses || "alarms/reset" in seen.service_failures);
    await when(() => seen.removed_status_ids.length > 0);
    const svc = seen.services.find((s) => s.name === "thrusters/enable");
    if (svc) {
      client.sendServiceCallRequest({ serviceId: svc.id, callId: 1, encoding: "json", data: new TextEncoder().encode("{}") });
      await when(() => "thrusters/enable" in seen.service_responses || "thrusters/enable" in seen.service_failures);
    }
    finish("done");
  } catch (e) {
    seen.errors.push(String(e));
    finish("error");
  }
});
