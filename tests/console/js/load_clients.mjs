// Clients that keep a console busy, for tests/bench/pipeline_bench.sh (variant console_clients):
//   node load_clients.mjs --url ws://127.0.0.1:P/ws [--clients 50]
// Half are pages (mimic.console.v1, every state and video frame read), half Foxglove clients
// subscribed to every channel the console advertises (re-subscribing as channels appear). Runs
// until SIGTERM / SIGINT, then prints {"ok":true,"clients":N,"messages":M,"bytes":B} (exit 0 iff
// every client connected).
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const WebSocket = require("ws");

const args = process.argv.slice(2);
const opt = { url: "", clients: 50 };
for (let i = 0; i < args.length; i += 2) {
  if (args[i] === "--url") opt.url = args[i + 1];
  else if (args[i] === "--clients") opt.clients = Number(args[i + 1]);
  else { console.error(`unknown argument ${args[i]}`); process.exit(2); }
}
if (!opt.url || !(opt.clients >= 1)) { console.error("usage: --url WS_URL [--clients N]"); process.exit(2); }

let open = 0, messages = 0, bytes = 0, errors = 0;
const sockets = [];
for (let i = 0; i < opt.clients; i++) {
  const foxglove = i % 2 === 1;
  const ws = new WebSocket(opt.url, foxglove ? "foxglove.websocket.v1" : "mimic.console.v1");
  let sub = 1;
  const subscribed = new Set();
  ws.on("open", () => { open++; });
  ws.on("error", () => { errors++; });
  ws.on("message", (d, binary) => {
    messages++;
    bytes += d.length;
    if (!foxglove || binary) return;
    const m = JSON.parse(d.toString());
    if (m.op !== "advertise") return;
    const subs = [];
    for (const c of m.channels) {
      if (subscribed.has(c.id)) continue;
      subscribed.add(c.id);
      subs.push({ id: sub++, channelId: c.id });
    }
    if (subs.length) ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
  });
  sockets.push(ws);
}
const stop = () => {
  for (const ws of sockets) ws.terminate();
  console.log(JSON.stringify({ ok: open === opt.clients, clients: open, messages, bytes, errors }));
  process.exit(open === opt.clients ? 0 : 1);
};
// alive until told (the console may close its sockets first, when it is stopped before us)
setInterval(() => {}, 1000);
process.on("SIGTERM", stop);
process.on("SIGINT", stop);
