// The console over TLS: `node tls_check.mjs --port P [--token T]` fetches the page over https and
// opens a page WebSocket over wss (the test's self-signed certificate, so no verification), then
// checks that plain http on the same port gets no page. Prints {"ok":...}; exit 0 iff ok.
import { createRequire } from "node:module";
import https from "node:https";
import http from "node:http";

const require = createRequire(import.meta.url);
const WebSocket = require("ws");

const args = process.argv.slice(2);
const opt = { port: 0, token: "" };
for (let i = 0; i < args.length; i += 2) {
  if (args[i] === "--port") opt.port = Number(args[i + 1]);
  else if (args[i] === "--token") opt.token = args[i + 1];
  else { console.error(`unknown argument ${args[i]}`); process.exit(2); }
}
const q = opt.token ? `?token=${opt.token}` : "";
const result = { ok: false };
const done = (ok, extra = {}) => {
  Object.assign(result, extra, { ok });
  console.log(JSON.stringify(result));
  process.exit(ok ? 0 : 1);
};
setTimeout(() => done(false, { error: "timeout" }), 20000);

function get(mod, url, options) {
  return new Promise((resolve) => {
    const req = mod.get(url, options, (res) => {
      let body = "";
      res.on("data", (d) => (body += d));
      res.on("end", () => resolve({ status: res.statusCode, body }));
    });
    req.on("error", (e) => resolve({ status: 0, error: e.message }));
    req.setTimeout(5000, () => req.destroy(new Error("timeout")));
  });
}

const page = await get(https, `https://127.0.0.1:${opt.port}/${q}`, { rejectUnauthorized: false });
result.https_status = page.status;
if (page.status !== 200 || !page.body.includes("<html")) done(false, { error: `https GET / gave ${page.status}` });
const plain = await get(http, `http://127.0.0.1:${opt.port}/${q}`, {});
result.plain_http_status = plain.status;
if (plain.status === 200) done(false, { error: "plain http on the TLS port served the page" });
const ws = new WebSocket(`wss://127.0.0.1:${opt.port}/ws${q}`, "mimic.console.v1", {
  rejectUnauthorized: false,
  origin: `https://127.0.0.1:${opt.port}`,
});
ws.on("message", (d, binary) => {
  if (binary) return;
  const m = JSON.parse(d.toString());
  if (m.op === "hello") result.hello = true;
  if (m.op === "state" && result.hello) {
    ws.close();
    done(true, { wss_state_seq: m.seq });
  }
});
ws.on("error", (e) => done(false, { error: `wss: ${e.message}` }));
