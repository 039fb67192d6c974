// One command through the ground station's own protocol (/ws), as the page sends it: sign in with
// the operator token, send the command, print the bridge's reply as JSON, exit 0 if it was applied.
// Usage: node ws_command.mjs --url ws://127.0.0.1:PORT/ws --token-file F --command '{"verb":"reference","values":[0.2,0.1]}'
import { WebSocket } from "ws";
import fs from "node:fs";

const args = Object.fromEntries(
  process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith("--") ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []),
);
const token = fs.readFileSync(args["token-file"], "utf8").trim();
const ws = new WebSocket(args.url);
const timer = setTimeout(() => {
  console.error("ws_command.mjs: no reply within 15 s");
  process.exit(1);
}, 15000);
ws.on("open", () => ws.send(JSON.stringify({ type: "auth", token })));
ws.on("message", (data) => {
  const m = JSON.parse(data.toString());
  if (m.type === "auth") {
    if (!m.operator) {
      console.error(`ws_command.mjs: sign-in refused: ${m.message}`);
      process.exit(1);
    }
    ws.send(JSON.stringify({ type: "command", id: 1, ...JSON.parse(args.command) }));
  } else if (m.type === "reply" && m.id === 1) {
    clearTimeout(timer);
    console.log(JSON.stringify(m));
    ws.close();
    process.exit(m.result === 0 ? 0 : 1);
  }
});
ws.on("error", (e) => {
  console.error(`ws_command.mjs: ${e.message}`);
  process.exit(1);
});
