// rotorlab web's Foxglove WebSocket protocol, tried with the protocol's own reference client
// (@foxglove/ws-protocol's FoxgloveClient over the `ws` package), as tests/support/foxglove.sh runs it:
//   1. a read-only client: serverInfo, the rigs' channels, State at the station's rate (every
//      message's payload and timestamp), and its publishing refused;
//   2. the operator's client (?token=): a reference published on /<rig>/command is applied;
//   3. a rig that starts later is advertised, and unadvertised when it stops (the shell script
//      starts and stops it when this script prints "ready-for-second-rig" / "second-rig-seen").
// Everything it saw goes to --out as JSON; the shell script compares it with `rotorlab monitor`.
// Usage: node foxglove.mjs --url ws://127.0.0.1:PORT/ --token-file F --rig NAME --second-rig NAME --seconds S --out FILE
import wsProtocol from "@foxglove/ws-protocol"; // CommonJS: its named exports are under default
import { WebSocket } from "ws";
import fs from "node:fs";

const { FoxgloveClient } = wsProtocol;

const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith("--") ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []),
);
const token = fs.readFileSync(args["token-file"], "utf8").trim();
const seconds = Number(args.seconds ?? 4);
const decoder = new TextDecoder();
const result = { server_info: null, channels: [], states: [], statuses: 0, events: 0, refusals: [], operator: [], second_rig: {} };
function connect(url) {
  const ws = new WebSocket(url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL]);
  const client = new FoxgloveClient({ ws });
  const state = { client, ws, info: null, channels: new Map(), statuses: [], open: false, closed: null };
  client.on("open", () => (state.open = true));
  client.on("close", (e) => (state.closed = e?.code ?? "closed"));
  client.on("error", (e) => state.statuses.push({ level: 2, message: `client error: ${e.message}` }));
  client.on("serverInfo", (info) => (state.info = info));
  client.on("advertise", (chs) => chs.forEach((c) => state.channels.set(c.id, c)));
  client.on("unadvertise", (ids) => ids.forEach((id) => state.channels.delete(id)));
  client.on("status", (s) => state.statuses.push(s));
  return state;
}
const sleep = (s) => new Promise((r) => setTimeout(r, s * 1000));
async function until(pred, what, timeoutS = 20) {
  const end = Date.now() + timeoutS * 1000;
  while (!pred()) {
    if (Date.now() > end) throw new Error(`timed out waiting for ${what}`);
    await sleep(0.05);
  }
}
const topicId = (s, topic) => [...s.channels.values()].find((c) => c.topic === topic)?.id;

async function main() {
  const rig = args.rig;
  // 1. Read-only.
  const viewer = connect(args.url);
  await until(() => viewer.info && topicId(viewer, `/${rig}/state`) !== undefined, `serverInfo and /${rig}/state`);
  result.server_info = viewer.info;
  result.channels = [...viewer.channels.values()].map((c) => ({ topic: c.topic, encoding: c.encoding, schemaName: c.schemaName, schemaEncoding: c.schemaEncoding, schema: JSON.parse(c.schema) }));
  const subs = new Map();
  subs.set(viewer.client.subscribe(topicId(viewer, `/${rig}/state`)), "state");
  subs.set(viewer.client.subscribe(topicId(viewer, `/${rig}/status`)), "status");
  subs.set(viewer.client.subscribe(topicId(viewer, `/${rig}/event`)), "event");
  viewer.client.on("message", ({ subscriptionId, timestamp, data }) => {
    const kind = subs.get(subscriptionId);
    const payload = decoder.decode(data);
    if (kind === "state") result.states.push({ timestamp_ns: timestamp.toString(), payload });
    else if (kind === "status") result.statuses++;
    else if (kind === "event") result.events++;
  });
  await sleep(seconds);
  // Publishing without the token: the advertisement and a message are refused.
  const channel = viewer.client.advertise({ topic: `/${rig}/command`, encoding: "json", schemaName: "rotorlab.Command" });
  viewer.client.sendMessage(channel, new TextEncoder().encode(JSON.stringify({ verb: "reference", values: [0.1, 0.0] })));
  await until(() => viewer.statuses.filter((s) => s.level === 2).length >= 2, "two refusals");
  result.refusals = viewer.statuses.filter((s) => s.level === 2).map((s) => s.message);

  // 2. The operator: a reference published on /<rig>/command is applied.
  const op = connect(`${args.url}?token=${encodeURIComponent(token)}`);
  await until(() => op.info && topicId(op, `/${rig}/state`) !== undefined, "the operator's serverInfo");
  const cmd = op.client.advertise({ topic: `/${rig}/command`, encoding: "json", schemaName: "rotorlab.Command" });
  await sleep(0.2);
  op.client.sendMessage(cmd, new TextEncoder().encode(JSON.stringify({ verb: "reference", values: [0.3, 0.1] })));
  await until(() => op.statuses.some((s) => s.level === 0), "the operator's command applied", 15);
  result.operator = op.statuses.map((s) => ({ level: s.level, message: s.message }));
  const applied = result.states.length;
  await until(() => result.states.slice(applied).some((s) => JSON.stringify(JSON.parse(s.payload).r) === "[0.3,0.1]"), "the new reference in State", 10);

  // 3. A rig that appears later, and goes.
  const second = args["second-rig"];
  console.log("ready-for-second-rig");
  await until(() => topicId(viewer, `/${second}/state`) !== undefined, `/${second}/state advertised`, 60);
  const ids = [`/${second}/state`, `/${second}/status`, `/${second}/event`].map((t) => topicId(viewer, t));
  result.second_rig.advertised = ids.every((id) => id !== undefined);
  console.log("second-rig-seen");
  await until(() => ids.every((id) => !viewer.channels.has(id)), `/${second} unadvertised`, 60);
  result.second_rig.unadvertised = true;
  result.second_rig.first_rig_still_advertised = topicId(viewer, `/${rig}/state`) !== undefined;

  viewer.client.close();
  op.client.close();
  fs.writeFileSync(args.out, JSON.stringify(result, null, 1));
  console.log(`foxglove: ${result.states.length} State messages, ${result.statuses} Status, ${result.events} Event; ${result.refusals.length} refusals`);
  process.exit(0);
}

main().catch((e) => {
  console.error(`foxglove.mjs: ${e.message}`);
  fs.writeFileSync(args.out, JSON.stringify({ ...result, error: e.message }, null, 1));
  process.exit(1);
});
