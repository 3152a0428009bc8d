// Abuse of the console's HTTP/WebSocket port: wrong tokens, HTTP garbage, malformed and huge
// WebSocket frames, bad requests on mimic.console.v1, a stale reset, an unknown subprotocol, and
// many clients (half of them never reading) vanishing abruptly. Raw `net` sockets produce what
// the `ws` library refuses to.
//   node bad_clients.mjs --host 127.0.0.1 --port P [--token T] [--clients 50] [--timeout-s 60]
//        [--pid SERVER_PID] [--cases name,name...]
// One JSON object per line: {"event":"phase","name":...} markers (the caller measures the server's
// memory around them; this script does not judge memory), {"event":"case","name":...,"ok":bool,
// "detail":...} per case, last {"ok":<all cases ok>,...}. Exit 0 iff ok.
import net from "node:net";
import http from "node:http";
import crypto from "node:crypto";
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const WebSocket = require("ws");

const CONSOLE = "mimic.console.v1";
const FOXGLOVE = "foxglove.websocket.v1";
const WS_GUID = "258EAFA5-E914-47DA-95CA-C5AB0DC85B11";

function usage(msg) {
  console.error(`${msg}\nusage: node bad_clients.mjs --host H --port P [--token T] [--clients 50] [--timeout-s 60] [--pid PID] [--cases a,b]`);
  process.exit(2);
}
function parseArgs(argv) {
  const o = { host: "127.0.0.1", port: undefined, token: undefined, clients: 50, timeoutS: 60, pid: undefined, cases: undefined };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i], v = argv[i + 1];
    if (v === undefined) usage(`${a} needs a value`);
    if (a === "--host") o.host = v;
    else if (a === "--port") o.port = Number(v);
    else if (a === "--token") o.token = v;
    else if (a === "--clients") o.clients = Number(v);
    else if (a === "--timeout-s") o.timeoutS = Number(v);
    else if (a === "--pid") o.pid = Number(v);
    else if (a === "--cases") o.cases = v.split(",").filter(Boolean);
    else usage(`unknown argument ${a}`);
    i++;
  }
  if (!(o.port > 0 && o.port < 65536)) usage("--port is required");
  if (!(o.clients >= 2) || !(o.timeoutS > 0)) usage("bad --clients/--timeout-s");
  if (o.token === "") o.token = undefined;
  return o;
}
const opt = parseArgs(process.argv.slice(2));

const emit = (obj) => console.log(JSON.stringify(obj));
const phase = (name) => emit({ event: "phase", name, t_s: (Date.now() - T0) / 1000 });
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const T0 = Date.now();
let currentCase = "start";

// --- small helpers --------------------------------------------------------------------------

// `?token=...` for a token (undefined: the configured one; null: none).
function query(token) {
  const t = token === undefined ? opt.token : token;
  return t === undefined || t === null ? "" : `?token=${encodeURIComponent(t)}`;
}
const wsUrl = (token) => `ws://${opt.host}:${opt.port}/ws${query(token)}`;

// A waitable set of conditions, re-checked on every notify().
class Waitable {
  #waiters = new Set();
  notify() { for (const w of [...this.#waiters]) w(); }
  // Resolves true when pred() holds, false after ms.
  until(pred, ms) {
    return new Promise((resolve) => {
      let timer;
      const check = () => {
        if (!pred()) return false;
        this.#waiters.delete(check); clearTimeout(timer); resolve(true); return true;
      };
      if (check()) return;
      timer = setTimeout(() => { this.#waiters.delete(check); resolve(false); }, ms);
      this.#waiters.add(check);
    });
  }
}

// Plain HTTP GET with node's client: {status} or {error}.
function httpGet(path, ms = 5000) {
  return new Promise((resolve) => {
    const req = http.get({ host: opt.host, port: opt.port, path, agent: false, timeout: ms }, (res) => {
      res.resume();
      res.on("end", () => resolve({ status: res.statusCode }));
      res.on("error", (e) => resolve({ status: res.statusCode, error: e.message }));
    });
    req.on("timeout", () => { req.destroy(new Error(`no response within ${ms} ms`)); });
    req.on("error", (e) => resolve({ error: e.message }));
  });
}

// A raw TCP connection: everything received, whether/how the peer closed, and (after an upgrade)
// the server's WebSocket frames.
class RawConn extends Waitable {
  constructor(sock) {
    super();
    this.sock = sock;
    this.buf = Buffer.alloc(0);
    this.ended = false;   // FIN from the server
    this.closed = false;  // socket fully closed
    this.error = null;    // e.g. ECONNRESET / EPIPE
    this.ws = false;      // parse frames from now on
    this.frames = [];     // {fin, opcode, payload}
    this.texts = [];      // complete text messages
    this.closeFrame = null; // {code, reason}
    this.partial = null;
    sock.on("data", (d) => {
      this.buf = this.buf.length ? Buffer.concat([this.buf, d]) : d;
      if (this.ws) this.#parse();
      this.notify();
    });
    sock.on("end", () => { this.ended = true; this.notify(); });
    sock.on("close", () => { this.closed = true; this.notify(); });
    sock.on("error", (e) => { this.error = e.code ?? e.message; this.notify(); });
  }
  static connect(ms = 5000) {
    return new Promise((resolve, reject) => {
      const sock = net.connect({ host: opt.host, port: opt.port });
      const timer = setTimeout(() => { sock.destroy(); reject(new Error(`connect timeout ${ms} ms`)); }, ms);
      sock.once("connect", () => { clearTimeout(timer); sock.setNoDelay(true); resolve(new RawConn(sock)); });
      sock.once("error", (e) => { clearTimeout(timer); reject(e); });
    });
  }
  // The server is done with this connection (closed, reset or sent a WebSocket close frame).
  get gone() { return this.ended || this.closed || this.error !== null || this.closeFrame !== null; }
  how() {
    const h = [];
    if (this.closeFrame) h.push(`close frame ${this.closeFrame.code ?? "(no code)"}${this.closeFrame.reason ? ` "${this.closeFrame.reason}"` : ""}`);
    if (this.ended) h.push("FIN");
    if (this.error) h.push(this.error);
    if (this.closed && h.length === 0) h.push("closed");
    return h.join(", ");
  }
  write(b) {
    if (this.sock.destroyed) return false;
    try { return this.sock.write(b); } catch { return false; }
  }
  destroy() { this.sock.destroy(); }
  startWs() { this.ws = true; this.#parse(); }
  #parse() {
    for (;;) {
      const b = this.buf;
      if (b.length < 2) return;
      let len = b[1] & 0x7f, off = 2;
      if (len === 126) { if (b.length < 4) return; len = b.readUInt16BE(2); off = 4; }
      else if (len === 127) { if (b.length < 10) return; len = Number(b.readBigUInt64BE(2)); off = 10; }
      const masked = (b[1] & 0x80) !== 0;
      if (masked) off += 4;
      if (b.length < off + len) return;
      let payload = b.subarray(off, off + len);
      if (masked) { const k = b.subarray(off - 4, off); payload = Buffer.from(payload.map((x, i) => x ^ k[i & 3])); }
      const f = { fin: (b[0] & 0x80) !== 0, opcode: b[0] & 0x0f, payload, masked };
      this.buf = b.subarray(off + len);
      this.frames.push({ fin: f.fin, opcode: f.opcode, length: len, masked });
      if (f.opcode === 8) {
        this.closeFrame = { code: len >= 2 ? payload.readUInt16BE(0) : undefined, reason: payload.subarray(2).toString() };
      } else if (f.opcode === 1 || f.opcode === 2) {
        this.partial = { opcode: f.opcode, parts: [payload] };
      } else if (f.opcode === 0 && this.partial) {
        this.partial.parts.push(payload);
      }
      if (f.fin && f.opcode <= 2 && this.partial) {
        if (this.partial.opcode === 1) this.texts.push(Buffer.concat(this.partial.parts).toString());
        this.partial = null;
      }
    }
  }
}

// Sends bytes on a fresh connection and waits for a response head and/or the server closing.
async function rawHttp(bytes, { closeAfterWrite = false, ms = 5000 } = {}) {
  const c = await RawConn.connect();
  c.write(bytes);
  if (closeAfterWrite) c.sock.end();
  const t = Date.now();
  await c.until(() => c.gone || c.buf.indexOf("\r\n\r\n") >= 0, ms);
  // after a response, give the server a moment to close
  if (!c.gone) await c.until(() => c.gone, closeAfterWrite ? ms : 500);
  const head = c.buf.toString("latin1");
  const m = /^HTTP\/1\.[01] (\d{3})/.exec(head);
  const r = { status: m ? Number(m[1]) : null, closed: c.gone, how: c.how(), ms: Date.now() - t };
  c.destroy();
  return r;
}

// A WebSocket upgrade on a raw connection. token: see query(); protocol: null for none.
async function rawUpgrade({ protocol, token, path = "/ws", extraHeaders = "" } = {}) {
  const c = await RawConn.connect();
  const key = crypto.randomBytes(16).toString("base64");
  c.write(`GET ${path}${query(token)} HTTP/1.1\r\nHost: ${opt.host}:${opt.port}\r\nUpgrade: websocket\r\n` +
    `Connection: Upgrade\r\nSec-WebSocket-Key: ${key}\r\nSec-WebSocket-Version: 13\r\n` +
    (protocol ? `Sec-WebSocket-Protocol: ${protocol}\r\n` : "") + extraHeaders + "\r\n");
  await c.until(() => c.gone || c.buf.indexOf("\r\n\r\n") >= 0, 5000);
  const end = c.buf.indexOf("\r\n\r\n");
  if (end < 0) return { c, status: null, headers: {}, how: c.how() || "no response within 5 s" };
  const lines = c.buf.subarray(0, end).toString("latin1").split("\r\n");
  c.buf = c.buf.subarray(end + 4);
  const m = /^HTTP\/1\.[01] (\d{3})/.exec(lines[0]);
  const headers = {};
  for (const l of lines.slice(1)) {
    const i = l.indexOf(":");
    if (i > 0) headers[l.slice(0, i).trim().toLowerCase()] = l.slice(i + 1).trim();
  }
  const status = m ? Number(m[1]) : null;
  const accept = crypto.createHash("sha1").update(key + WS_GUID).digest("base64");
  if (status === 101) c.startWs();
  return { c, status, headers, acceptOk: headers["sec-websocket-accept"] === accept };
}

// A client WebSocket frame. len overrides the announced payload length (number or bigint).
function frame({ opcode, payload = Buffer.alloc(0), fin = true, rsv = 0, mask = true, len }) {
  if (typeof payload === "string") payload = Buffer.from(payload);
  const n = BigInt(len ?? payload.length);
  let hdr;
  if (n < 126n) { hdr = Buffer.from([0, Number(n)]); }
  else if (n < 65536n) { hdr = Buffer.alloc(4); hdr[1] = 126; hdr.writeUInt16BE(Number(n), 2); }
  else { hdr = Buffer.alloc(10); hdr[1] = 127; hdr.writeBigUInt64BE(n, 2); }
  hdr[0] = (fin ? 0x80 : 0) | rsv | opcode;
  if (!mask) return Buffer.concat([hdr, payload]);
  hdr[1] |= 0x80;
  const key = crypto.randomBytes(4);
  const body = Buffer.allocUnsafe(payload.length);
  for (let i = 0; i < payload.length; i++) body[i] = payload[i] ^ key[i & 3];
  return Buffer.concat([hdr, key, body]);
}

// A raw, upgraded mimic.console.v1 (or foxglove) connection that has received its first text
// message (hello / serverInfo).
async function rawWs(protocol = CONSOLE) {
  const u = await rawUpgrade({ protocol });
  if (u.status !== 101) { u.c.destroy(); throw new Error(`upgrade (${protocol}) answered ${u.status ?? u.how}`); }
  if (!(await u.c.until(() => u.c.texts.length > 0 || u.c.gone, 5000))) { u.c.destroy(); throw new Error(`no first message on ${protocol} within 5 s`); }
  if (u.c.texts.length === 0) { u.c.destroy(); throw new Error(`connection closed before the first message (${u.c.how()})`); }
  return u.c;
}

// A mimic.console.v1 client with the ws library: hello, states (seq, local receive time), results.
function openConsole({ token, protocol = CONSOLE } = {}) {
  const st = new Waitable();
  Object.assign(st, { hello: null, states: [], results: [], binaries: 0, closed: false, closeCode: null, error: null, httpStatus: null, open: false });
  const ws = new WebSocket(wsUrl(token), [protocol], { handshakeTimeout: 5000 });
  st.ws = ws;
  ws.on("unexpected-response", (req, res) => { st.httpStatus = res.statusCode; res.resume(); req.destroy(); st.closed = true; st.notify(); });
  ws.on("open", () => { st.open = true; st.notify(); });
  ws.on("message", (data, isBinary) => {
    if (isBinary) { st.binaries++; return; }
    let m;
    try { m = JSON.parse(data.toString()); } catch { st.error = "server sent malformed JSON"; st.notify(); return; }
    if (m.op === "hello") st.hello = { ...m, at: Date.now() };
    else if (m.op === "state") st.states.push({ seq: m.seq, at: Date.now() });
    else if (m.op === "result") st.results.push(m);
    st.notify();
  });
  ws.on("close", (code) => { st.closed = true; st.closeCode = code; st.notify(); });
  ws.on("error", (e) => { st.error = e.message; st.notify(); });
  st.send = (text) => { if (ws.readyState === WebSocket.OPEN) ws.send(text); };
  st.close = () => { try { ws.terminate(); } catch { /* ignore */ } };
  return st;
}

// A fresh console client gets hello and a state within ms: {ok, hello_ms, state_ms, detail}.
async function freshConsole(ms = 5000) {
  const t = Date.now();
  const st = openConsole();
  await st.until(() => st.hello || st.closed, ms);
  const helloMs = st.hello ? st.hello.at - t : null;
  await st.until(() => st.states.length > 0 || st.closed, Math.max(0, ms - (Date.now() - t)));
  const stateMs = st.states.length ? st.states[0].at - t : null;
  const r = { ok: helloMs !== null && stateMs !== null && st.hello.op === "hello", hello_ms: helloMs, state_ms: stateMs };
  if (!r.ok) r.detail = `http ${st.httpStatus ?? "-"}, closed ${st.closed} (${st.closeCode ?? "-"}), error ${st.error ?? "-"}`;
  st.close();
  return r;
}

// A fresh Foxglove client gets serverInfo then advertise within ms.
async function freshFoxglove(ms = 5000) {
  const t = Date.now();
  const w = new Waitable();
  let info = null, adv = null, closed = false, err = null;
  const ws = new WebSocket(wsUrl(), [FOXGLOVE], { handshakeTimeout: ms });
  ws.on("unexpected-response", (req, res) => { err = `http ${res.statusCode}`; res.resume(); req.destroy(); closed = true; w.notify(); });
  ws.on("message", (data, isBinary) => {
    if (isBinary) return;
    try {
      const m = JSON.parse(data.toString());
      if (m.op === "serverInfo" && !info) info = Date.now() - t;
      if (m.op === "advertise" && !adv) adv = Date.now() - t;
    } catch { err = "malformed JSON"; }
    w.notify();
  });
  ws.on("close", () => { closed = true; w.notify(); });
  ws.on("error", (e) => { err = e.message; w.notify(); });
  await w.until(() => (info !== null && adv !== null) || closed, ms);
  ws.terminate();
  return { ok: info !== null && adv !== null, server_info_ms: info, advertise_ms: adv, error: err };
}

// --- cases ----------------------------------------------------------------------------------

async function caseWrongToken() {
  const T = opt.token;
  const wrong = [null, "", "wrong", T + "x", T.slice(0, -1), "x" + T.slice(1)];
  if (T.toUpperCase() !== T) wrong.push(T.toUpperCase());
  const bad = [];
  const checks = [];
  for (const w of wrong) {
    if (w === T) continue;
    const label = w === null ? "(none)" : JSON.stringify(w);
    const g = await httpGet(`/${query(w)}`);
    checks.push({ what: `GET / token ${label}`, status: g.status ?? g.error });
    if (g.status !== 401 && g.status !== 403) bad.push(`GET / with token ${label}: ${g.status ?? g.error}`);
    for (const p of [CONSOLE, FOXGLOVE]) {
      const u = await rawUpgrade({ protocol: p, token: w });
      checks.push({ what: `upgrade ${p} token ${label}`, status: u.status ?? u.how });
      if (u.status !== 401 && u.status !== 403) bad.push(`upgrade ${p} with token ${label}: ${u.status ?? u.how}`);
      u.c.destroy();
    }
  }
  const g = await httpGet(`/${query()}`);
  checks.push({ what: "GET / right token", status: g.status ?? g.error });
  if (g.status !== 200) bad.push(`GET / with the right token: ${g.status ?? g.error}`);
  const fc = await freshConsole();
  if (!fc.ok) bad.push(`console with the right token: ${JSON.stringify(fc)}`);
  const ff = await freshFoxglove();
  if (!ff.ok) bad.push(`foxglove with the right token: ${JSON.stringify(ff)}`);
  return { ok: bad.length === 0, detail: { failures: bad, checks } };
}

async function caseHttpGarbage() {
  const bad = [], sub = [];
  const judge = (name, r) => {
    // 4xx, or no answer and the connection closed; anything else (2xx/3xx/5xx, or left open) fails
    const ok = r.status !== null ? r.status >= 400 && r.status < 500 : r.closed;
    sub.push({ name, ok, ...r });
    if (!ok) bad.push(name);
  };
  const random = Buffer.concat([Buffer.from([0x01, 0xff, 0x00]), crypto.randomBytes(4096), Buffer.from("\r\n\r\n")]);
  judge("random_bytes", await rawHttp(random));
  const longHeader = Buffer.from(`GET /${query()} HTTP/1.1\r\nHost: ${opt.host}\r\nX-Long: ${"a".repeat(100 * 1024)}\r\n\r\n`);
  judge("header_line_100k", await rawHttp(longHeader));
  const longTarget = Buffer.from(`GET /${"b".repeat(100 * 1024)} HTTP/1.1\r\nHost: ${opt.host}\r\n\r\n`);
  judge("request_target_100k", await rawHttp(longTarget));
  judge("bad_request_line", await rawHttp(Buffer.from("HELLO THERE\r\n\r\n")));
  // an incomplete request, then the client closes (half-close): the server must close its side
  const partial = await rawHttp(Buffer.from(`GET /${query()} HTTP/1.1\r\nHost: ${opt.host}\r\nX-Part`), { closeAfterWrite: true });
  const pOk = partial.closed && (partial.status === null || partial.status >= 400);
  sub.push({ name: "incomplete_then_close", ok: pOk, ...partial });
  if (!pOk) bad.push("incomplete_then_close");
  const g = await httpGet(`/${query()}`);
  sub.push({ name: "normal_get_after", ok: g.status === 200, status: g.status ?? g.error });
  if (g.status !== 200) bad.push(`normal GET afterwards: ${g.status ?? g.error}`);
  return { ok: bad.length === 0, detail: { failures: bad, sub } };
}

// Each bad frame on its own upgraded connection: the server must close it within 5 s.
async function badFrameCases(list) {
  const sub = [];
  for (const { name, protocol = CONSOLE, send, ms = 5000 } of list) {
    let c;
    try { c = await rawWs(protocol); } catch (e) { sub.push({ name, ok: false, how: `setup: ${e.message}` }); continue; }
    const t = Date.now();
    await send(c);
    const closed = await c.until(() => c.gone, ms);
    sub.push({ name, ok: closed, how: closed ? c.how() : `still open after ${ms} ms`, ms: Date.now() - t });
    c.destroy();
  }
  return sub;
}

async function caseMalformedFrames() {
  const txt = (id) => JSON.stringify({ op: "nope", id });
  const sub = await badFrameCases([
    { name: "reserved_bits", send: (c) => c.write(frame({ opcode: 1, rsv: 0x70, payload: txt("rsv") })) },
    { name: "unmasked_client_frame", send: (c) => c.write(frame({ opcode: 1, mask: false, payload: txt("unmasked") })) },
    { name: "bad_opcode_3", send: (c) => c.write(frame({ opcode: 3, payload: "x" })) },
    { name: "bad_opcode_11", send: (c) => c.write(frame({ opcode: 0xb })) },
    { name: "invalid_utf8_text", send: (c) => c.write(frame({ opcode: 1, payload: Buffer.from([0x7b, 0x22, 0xff, 0xfe, 0xc3, 0x28, 0x22, 0x7d]) })) },
    { name: "control_frame_too_long", send: (c) => c.write(frame({ opcode: 9, payload: Buffer.alloc(200, 0x70) })) },
    { name: "fragmented_control_frame", send: (c) => c.write(frame({ opcode: 9, fin: false, payload: "p" })) },
    { name: "continuation_without_start", send: (c) => c.write(frame({ opcode: 0, payload: "x" })) },
    { name: "truncated_then_close", send: (c) => { c.write(frame({ opcode: 1, len: 100, payload: "{\"op\":\"no" })); c.sock.end(); } },
  ]);
  const fresh = await freshConsole();
  const ok = sub.every((s) => s.ok) && fresh.ok;
  return { ok, detail: { failures: sub.filter((s) => !s.ok).map((s) => s.name).concat(fresh.ok ? [] : ["fresh client"]), sub, fresh } };
}

async function caseHugeFrame() {
  const big = (id) => Buffer.from(JSON.stringify({ op: "nope", id, pad: "a".repeat(4 * 1024 * 1024) }));
  const sub = await badFrameCases([
    { name: "announce_1GiB", send: (c) => c.write(frame({ opcode: 1, len: 2 ** 30, payload: Buffer.alloc(64 * 1024, 0x61) })) },
    { name: "announce_2^63", send: (c) => c.write(frame({ opcode: 2, len: 2n ** 63n + 5n, payload: Buffer.alloc(16) })) },
    { name: "real_4MiB_text", ms: 10000, send: (c) => c.write(frame({ opcode: 1, payload: big("big") })) },
    { name: "real_4MiB_fragmented", ms: 10000, send: (c) => {
      const p = big("frag");
      const step = 256 * 1024;
      for (let i = 0; i < p.length; i += step)
        c.write(frame({ opcode: i === 0 ? 1 : 0, fin: i + step >= p.length, payload: p.subarray(i, i + step) }));
    } },
    { name: "real_4MiB_foxglove", protocol: FOXGLOVE, ms: 10000, send: (c) => c.write(frame({ opcode: 1, payload: big("fox") })) },
  ]);
  const fresh = await freshConsole();
  const ok = sub.every((s) => s.ok) && fresh.ok;
  return { ok, detail: { failures: sub.filter((s) => !s.ok).map((s) => s.name).concat(fresh.ok ? [] : ["fresh client"]), sub, fresh } };
}

async function caseUnknownOps() {
  const st = openConsole();
  try {
    if (!(await st.until(() => st.hello && st.states.length > 0, 5000)))
      return { ok: false, detail: `no hello/state within 5 s (http ${st.httpStatus ?? "-"}, closed ${st.closed})` };
    // seq 1 must be stale by the time the reset below is sent
    await sleep(Math.max(0, 1500 - (Date.now() - st.states[0].at)));
    const lastSeq = () => st.states[st.states.length - 1].seq;
    const requests = [
      { name: "unknown_op", id: "u1", text: JSON.stringify({ op: "nope", id: "u1" }) },
      { name: "not_json", id: null, text: "not json" },
      { name: "say_text_not_string", id: "u3", text: JSON.stringify({ op: "say", text: 123, id: "u3" }) },
      { name: "reset_stale_view_seq_1", id: "u4", text: JSON.stringify({ op: "reset", confirm: true, view_seq: 1, id: "u4" }) },
      { name: "json_array", id: null, text: "[]" },
      { name: "plot_unknown_joint", id: "u6", text: JSON.stringify({ op: "plot", joints: ["NotAJoint"], id: "u6" }) },
      { name: "json_null", id: null, text: "null" },
      { name: "missing_op", id: "u8", text: JSON.stringify({ id: "u8" }) },
      { name: "mode_unknown", id: "u9", text: JSON.stringify({ op: "mode", mode: "flying", id: "u9" }) },
      { name: "reset_confirm_not_true", id: "u10", text: () => JSON.stringify({ op: "reset", confirm: "true", view_seq: lastSeq(), id: "u10" }) },
    ];
    const sub = [];
    for (const r of requests) {
      const before = st.results.length;
      const match = (x) => (r.id === null ? x.id === undefined || x.id === null : x.id === r.id);
      st.send(typeof r.text === "function" ? r.text() : r.text);
      const found = () => st.results.slice(before).find(match);
      await st.until(() => found() !== undefined || st.closed, 3000);
      const res = found();
      sub.push({ name: r.name, ok: res !== undefined && res.ok === false, result: res ?? null });
      if (st.closed) break;
    }
    const seqAfter = st.states.length ? lastSeq() : null;
    const moreStates = await st.until(() => st.states.length && lastSeq() > seqAfter, 2000);
    const open = !st.closed && st.ws.readyState === WebSocket.OPEN;
    const failures = sub.filter((s) => !s.ok).map((s) => s.name);
    if (sub.length < requests.length) failures.push(`connection closed after ${sub[sub.length - 1]?.name} (code ${st.closeCode})`);
    if (!open) failures.push("connection not open afterwards");
    if (!moreStates) failures.push("no new state within 2 s after the requests");
    return { ok: failures.length === 0, detail: { failures, sub } };
  } finally { st.close(); }
}

async function caseStaleReset() {
  const st = openConsole();
  try {
    if (!(await st.until(() => st.states.length > 0, 5000))) return { ok: false, detail: "no state within 5 s" };
    const old = st.states[st.states.length - 1];
    if (!(await st.until(() => st.states[st.states.length - 1].at - old.at > 1500, 5000)))
      return { ok: false, detail: "no state more than 1.5 s after the remembered one" };
    const newest = st.states[st.states.length - 1];
    st.send(JSON.stringify({ op: "reset", confirm: true, view_seq: old.seq, id: "stale1" }));
    await st.until(() => st.results.some((r) => r.id === "stale1") || st.closed, 3000);
    const res = st.results.find((r) => r.id === "stale1");
    const ok = res !== undefined && res.ok === false && /stale/i.test(String(res.error ?? ""));
    return { ok, detail: { view_seq: old.seq, newest_seq: newest.seq, age_ms: Date.now() - old.at, result: res ?? null, closed: st.closed } };
  } finally { st.close(); }
}

async function caseUnknownSubprotocol() {
  const u = await rawUpgrade({ protocol: "nonsense" });
  let ok, how;
  if (u.status === null) { ok = u.c.gone; how = `no response, ${u.how}`; }
  else if (u.status !== 101) { ok = true; how = `HTTP ${u.status}`; }
  else if (u.headers["sec-websocket-protocol"]) { ok = false; how = `101 with subprotocol "${u.headers["sec-websocket-protocol"]}"`; }
  else { ok = await u.c.until(() => u.c.gone, 3000); how = `101 without a subprotocol, then ${ok ? u.c.how() : "left open for 3 s"}`; }
  u.c.destroy();
  const fresh = await freshConsole();
  return { ok: ok && fresh.ok, detail: { status: u.status, how, fresh } };
}

// The page's WebSocket must come from the page: a foreign Origin is refused (401/403), the
// console's own origin (and no Origin, a non-browser client) accepted.
async function caseForeignOrigin() {
  const sub = [];
  for (const [origin, want] of [["http://evil.example", false], [`http://${opt.host}:${opt.port}.evil.example`, false],
    [`http://${opt.host}:${opt.port}`, true]]) {
    const u = await rawUpgrade({ protocol: CONSOLE, extraHeaders: `Origin: ${origin}\r\n` });
    const ok = want ? u.status === 101 : u.status === 401 || u.status === 403;
    sub.push({ origin, ok, status: u.status ?? u.how });
    u.c.destroy();
  }
  return { ok: sub.every((x) => x.ok), detail: { sub } };
}

// One client of the many_clients rounds. reader false: stops reading (socket paused) right after
// connecting (console) or after subscribing to everything advertised (foxglove).
function manyClient(protocol, reader) {
  const w = new Waitable();
  const s = { protocol, reader, ready: false, failed: null, texts: 0, binaries: 0, subscribed: 0 };
  const ws = new WebSocket(wsUrl(), [protocol], { handshakeTimeout: 10000 });
  s.ws = ws;
  const subscribed = new Set();
  let nextSub = 1;
  const ready = () => {
    if (s.ready) return;
    s.ready = true;
    if (!reader) ws.pause();
    w.notify();
  };
  ws.on("unexpected-response", (req, res) => { s.failed = `http ${res.statusCode}`; res.resume(); req.destroy(); w.notify(); });
  ws.on("open", () => { if (protocol === CONSOLE && !reader) ready(); });
  ws.on("message", (data, isBinary) => {
    if (isBinary) { s.binaries++; return; }
    s.texts++;
    let m;
    try { m = JSON.parse(data.toString()); } catch { return; }
    if (protocol === CONSOLE && m.op === "hello") ready();
    if (protocol === FOXGLOVE && m.op === "advertise") {
      const subs = [];
      for (const ch of m.channels ?? []) {
        if (subscribed.has(ch.id)) continue;
        subscribed.add(ch.id);
        subs.push({ id: nextSub++, channelId: ch.id });
      }
      if (subs.length) ws.send(JSON.stringify({ op: "subscribe", subscriptions: subs }));
      s.subscribed = subscribed.size;
      ready();
    }
  });
  ws.on("error", (e) => { if (!s.ready && !s.failed) s.failed = e.message; w.notify(); });
  ws.on("close", (code) => { if (!s.ready && !s.failed) s.failed = `closed ${code}`; s.closedEarly = true; w.notify(); });
  s.wait = (ms) => w.until(() => s.ready || s.failed !== null, ms);
  return s;
}

async function caseManyClients() {
  const N = opt.clients, rounds = 3, bad = [], roundInfo = [];
  for (let r = 1; r <= rounds; r++) {
    phase(`many_clients:round${r}:connect`);
    const t = Date.now();
    const cs = [];
    for (let i = 0; i < N; i++) cs.push(manyClient(i < N / 2 ? CONSOLE : FOXGLOVE, i % 2 === 0));
    await Promise.all(cs.map((c) => c.wait(10000)));
    const connected = cs.filter((c) => c.ready).length;
    const connectMs = Date.now() - t;
    phase(`many_clients:round${r}:connected`);
    await sleep(2000); // readers read, the others' backlog builds up in the server
    const closedEarly = cs.filter((c) => c.ready && c.closedEarly).length;
    const readers = cs.filter((c) => c.reader && c.ready);
    const stats = {
      console_reader_texts: readers.filter((c) => c.protocol === CONSOLE).reduce((a, c) => a + c.texts, 0),
      foxglove_reader_messages: readers.filter((c) => c.protocol === FOXGLOVE).reduce((a, c) => a + c.binaries, 0),
      foxglove_channels_subscribed: Math.max(0, ...cs.map((c) => c.subscribed)),
    };
    cs.forEach((c, i) => {
      const sock = c.ws._socket;
      if (!sock) { c.ws.terminate(); return; }
      if (i % 2 === 0 && typeof sock.resetAndDestroy === "function") sock.resetAndDestroy(); // RST
      else sock.destroy(); // FIN
    });
    phase(`many_clients:round${r}:destroyed`);
    const failures = {};
    for (const c of cs) if (!c.ready) failures[c.failed ?? "timeout"] = (failures[c.failed ?? "timeout"] ?? 0) + 1;
    const probe = await freshConsole();
    roundInfo.push({ round: r, connected, of: N, connect_ms: connectMs, closed_by_server_while_held: closedEarly, failures, ...stats, probe });
    if (connected !== N) bad.push(`round ${r}: ${connected}/${N} connected ${JSON.stringify(failures)}`);
    if (!probe.ok) bad.push(`round ${r}: fresh console client after the round: ${JSON.stringify(probe)}`);
  }
  await sleep(1000);
  phase("many_clients:after");
  const fc = await freshConsole();
  const ff = await freshFoxglove();
  if (!fc.ok) bad.push(`fresh console client afterwards: ${JSON.stringify(fc)}`);
  if (!ff.ok) bad.push(`fresh foxglove client afterwards: ${JSON.stringify(ff)}`);
  let alive = null;
  if (opt.pid) {
    try { process.kill(opt.pid, 0); alive = true; } catch (e) { alive = e.code === "EPERM"; }
    if (!alive) bad.push(`server process ${opt.pid} is gone`);
  }
  return { ok: bad.length === 0, detail: { failures: bad, rounds: roundInfo, fresh_console: fc, fresh_foxglove: ff, pid_alive: alive } };
}

// --- main -----------------------------------------------------------------------------------

const CASES = [
  ["wrong_token", caseWrongToken, () => opt.token !== undefined],
  ["http_garbage", caseHttpGarbage],
  ["malformed_ws_frames", caseMalformedFrames],
  ["huge_frame", caseHugeFrame],
  ["unknown_ops", caseUnknownOps],
  ["stale_reset", caseStaleReset],
  ["unknown_subprotocol", caseUnknownSubprotocol],
  ["foreign_origin", caseForeignOrigin],
  ["many_clients", caseManyClients],
];
if (opt.cases) for (const n of opt.cases) if (!CASES.some(([name]) => name === n)) usage(`unknown case ${n}`);

const results = [];
const timer = setTimeout(() => {
  emit({ event: "case", name: currentCase, ok: false, detail: `overall timeout of ${opt.timeoutS} s reached` });
  emit({ ok: false, error: `timeout in ${currentCase}`, cases: results });
  process.exit(1);
}, opt.timeoutS * 1000);

async function main() {
  phase("start");
  for (const [name, fn, enabled] of CASES) {
    if (opt.cases && !opt.cases.includes(name)) continue;
    if (enabled && !enabled()) continue;
    currentCase = name;
    phase(`${name}:start`);
    const t = Date.now();
    let r;
    try { r = await fn(); } catch (e) { r = { ok: false, detail: `exception: ${e.stack ?? e}` }; }
    emit({ event: "case", name, ok: r.ok, elapsed_s: (Date.now() - t) / 1000, detail: r.detail });
    results.push({ name, ok: r.ok });
    phase(`${name}:end`);
  }
  phase("end");
  clearTimeout(timer);
  const ok = results.length > 0 && results.every((r) => r.ok);
  emit({ ok, cases: results, failed: results.filter((r) => !r.ok).map((r) => r.name), elapsed_s: (Date.now() - T0) / 1000 });
  process.exit(ok ? 0 : 1);
}
main();
