// A page's session without a browser, for the console's process tests:
//   node session.mjs --url ws://127.0.0.1:P/ws --steps '[STEP, ...]' [--timeout-s 120]
// STEP is {"send": {request}} (waits for its result; "expect": false if it must be refused;
// "view_seq": "newest" is replaced by the newest state's seq) or
// {"wait": "<JavaScript expression over s, the newest state message>", "label": "..."}.
// Prints {"event":"result",...} / {"event":"waited","label":...,"state":{recording,calibration,
// safety}} per step and a final {"ok":...}; exit 0 iff every step did what it said.
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const WebSocket = require("ws");

const args = process.argv.slice(2);
const opt = { url: "", steps: [], timeoutS: 120 };
for (let i = 0; i < args.length; i += 2) {
  if (args[i] === "--url") opt.url = args[i + 1];
  else if (args[i] === "--steps") opt.steps = JSON.parse(args[i + 1]);
  else if (args[i] === "--timeout-s") opt.timeoutS = Number(args[i + 1]);
  else { console.error(`unknown argument ${args[i]}`); process.exit(2); }
}
const emit = (o) => console.log(JSON.stringify(o));
const finish = (ok, error) => { emit({ ok, error }); process.exit(ok ? 0 : 1); };
setTimeout(() => finish(false, "timeout"), opt.timeoutS * 1000);

const origin = opt.url.replace(/^ws/, "http").replace(/\/ws.*$/, "");
const ws = new WebSocket(opt.url, "mimic.console.v1", { origin });
let state = null, nextId = 1;
const pending = new Map();
const waiters = [];
ws.on("error", (e) => finish(false, `socket: ${e.message}`));
ws.on("close", () => finish(false, "the console closed the socket"));
ws.on("message", (d, binary) => {
  if (binary) return;
  const m = JSON.parse(d.toString());
  if (m.op === "state") {
    state = m;
    for (const w of [...waiters]) w();
  } else if (m.op === "result" && pending.has(m.id)) {
    pending.get(m.id)(m);
    pending.delete(m.id);
  }
});
const send = (req) => new Promise((resolve) => {
  const id = nextId++;
  pending.set(id, resolve);
  ws.send(JSON.stringify({ ...req, id }));
});
const until = (fn) => new Promise((resolve) => {
  const check = () => {
    let v = false;
    try { v = state && fn(state); } catch { v = false; }
    if (v) { waiters.splice(waiters.indexOf(check), 1); resolve(); }
  };
  waiters.push(check);
  check();
});
ws.on("open", async () => {
  await until(() => true);
  for (const step of opt.steps) {
    if (step.send) {
      const req = { ...step.send };
      if (req.view_seq === "newest") req.view_seq = state.seq;
      const r = await send(req);
      emit({ event: "result", op: step.send.op, ok: r.ok, error: r.error });
      const expect = step.expect !== false;
      if (r.ok !== expect) finish(false, `${step.send.op}: ok ${r.ok}, expected ${expect}: ${r.error || ""}`);
    } else if (step.wait) {
      const fn = new Function("s", `return (${step.wait});`);
      await until(fn);
      emit({ event: "waited", label: step.label || step.wait,
        state: { recording: state.recording, calibration: state.calibration, safety: state.safety } });
    }
  }
  finish(true);
});
