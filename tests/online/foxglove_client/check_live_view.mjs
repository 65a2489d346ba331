// A real Foxglove client (@foxglove/ws-protocol's FoxgloveClient on the ws package) against
// freedog-estimator's live view: it checks the advertised channels and their well-known
// schema names, subscribes to all of them, decodes every message, writes the /pose ones as
// TUM lines (t x y z qx qy qz qw) to OUT, and prints a summary when the server closes.
//   node check_live_view.mjs ws://127.0.0.1:PORT OUT [TIMEOUT_S]
import fs from "node:fs";
import protocol from "@foxglove/ws-protocol";
import WebSocket from "ws";

const { FoxgloveClient } = protocol;  // a CommonJS package: its exports come as the default

const [url, out, timeoutText] = process.argv.slice(2);
const expected = {
  "/pose": "foxglove.PoseInFrame",
  "/trajectory": "foxglove.PosesInFrame",
  "/footholds": "foxglove.SceneUpdate",
  "/covariance": "foxglove.SceneUpdate",
};
const fail = (why) => {
  console.error(`check_live_view: ${why}`);
  process.exit(1);
};
setTimeout(() => fail("timed out"), 1000 * Number(timeoutText ?? 60)).unref();

const client = new FoxgloveClient({ ws: new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]) });
const channels = new Map();  // subscription id -> channel
const counts = {};
const poses = [];
let serverName = null;
const decoder = new TextDecoder();

client.on("serverInfo", (info) => { serverName = info.name; });
client.on("error", (e) => fail(`error ${e}`));
client.on("advertise", (advertised) => {
  for (const c of advertised) {
    if (!(c.topic in expected)) fail(`unexpected channel ${c.topic}`);
    if (c.schemaName !== expected[c.topic]) fail(`${c.topic} has schema ${c.schemaName}, not ${expected[c.topic]}`);
    if (c.encoding !== "json") fail(`${c.topic} is encoded ${c.encoding}`);
    JSON.parse(c.schema);  // a JSON Schema
    channels.set(client.subscribe(c.id), c);
  }
  for (const topic of Object.keys(expected)) {
    if (![...channels.values()].some((c) => c.topic === topic)) fail(`${topic} not advertised`);
  }
  console.log("subscribed");
});
client.on("message", ({ subscriptionId, timestamp, data }) => {
  const channel = channels.get(subscriptionId);
  if (!channel) fail(`a message for unknown subscription ${subscriptionId}`);
  const message = JSON.parse(decoder.decode(data));
  counts[channel.topic] = (counts[channel.topic] ?? 0) + 1;
  if (channel.topic === "/pose") {
    const { position: p, orientation: q } = message.pose;
    const t = message.timestamp.sec + message.timestamp.nsec * 1e-9;
    if (BigInt(message.timestamp.sec) * 1000000000n + BigInt(message.timestamp.nsec) !== timestamp)
      fail(`the frame's time ${timestamp} is not the message's`);
    poses.push(`${t.toFixed(9)} ${p.x} ${p.y} ${p.z} ${q.x} ${q.y} ${q.z} ${q.w}`);
  } else if (channel.topic === "/trajectory") {
    if (!Array.isArray(message.poses) || message.poses.length === 0) fail("an empty trajectory");
  } else {
    const spheres = message.entities?.[0]?.spheres;
    if (!Array.isArray(spheres)) fail(`${channel.topic} without spheres`);
    if (channel.topic === "/covariance" && !(spheres.length === 1 && spheres[0].size.x > 0)) fail("no ellipsoid");
  }
});
client.on("close", () => {
  fs.writeFileSync(out, poses.join("\n") + "\n");
  console.log(JSON.stringify({ server: serverName, counts }));
  process.exit(0);
});
