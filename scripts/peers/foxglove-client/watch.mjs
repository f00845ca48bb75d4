// A viewer that subscribes to every channel of a holdfast console for SECONDS and prints how
// many messages it got per topic (JSON). For measuring the console's load on a running set:
// node watch.mjs ws://127.0.0.1:8765 60
import protocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = protocol;
const [url, seconds] = process.argv.slice(2);
const client = new FoxgloveClient({ ws: new WebSocket(url, ["foxglove.sdk.v1"]) });
const topicOf = new Map();
const counts = {};
client.on("advertise", (channels) => {
  for (const c of channels) topicOf.set(client.subscribe(c.id), c.topic);
});
client.on("message", ({ subscriptionId, data }) => {
  JSON.parse(new TextDecoder().decode(data));
  const t = topicOf.get(subscriptionId);
  counts[t] = (counts[t] ?? 0) + 1;
});
client.on("error", (e) => { console.error(String(e)); process.exit(1); });
setTimeout(() => { process.stdout.write(JSON.stringify(counts) + "\n"); process.exit(0); }, Number(seconds) * 1000);
