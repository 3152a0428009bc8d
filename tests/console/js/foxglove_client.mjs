// The console's Foxglove WebSocket side, checked with Foxglove's own client and decoder:
// @foxglove/ws-protocol's FoxgloveClient over `ws` (subprotocol foxglove.websocket.v1), the
// advertised OMG IDL schemas parsed with @foxglove/omgidl-parser and messages decoded with
// @foxglove/omgidl-serialization's MessageReader, as Foxglove does.
//   node foxglove_client.mjs --url ws://HOST:PORT/ws[?token=T] --topic robot/joint_state
//        [--count 5] [--timeout-s 30] [--max-inflight 5]
// Prints one JSON object per line: {"event":"server_info"}, {"event":"channels"}, {"event":"schemas"}
// (every advertised channel's schema must parse and its schemaName resolve), {"event":"subscribed"},
// one {"event":"message"} per decoded message (bigint -> string, typed arrays -> arrays),
// {"event":"unsubscribed"} (after the unsubscribe at most --max-inflight messages of that
// subscription may still arrive, none later than 1 s after it), {"event":"closed"}; last line
// {"ok":true|false,...}. Exit 0 iff ok.
import { createRequire } from "node:module";

const require = createRequire(import.meta.url);
const { FoxgloveClient } = require("@foxglove/ws-protocol");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const WebSocket = require("ws");

function parseArgs(argv) {
  const o = { url: undefined, topic: undefined, count: 5, timeoutS: 30, maxInflight: 5 };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i], v = argv[i + 1];
    if (a === "--url") { o.url = v; i++; }
    else if (a === "--topic") { o.topic = v; i++; }
    else if (a === "--count") { o.count = Number(v); i++; }
    else if (a === "--timeout-s") { o.timeoutS = Number(v); i++; }
    else if (a === "--max-inflight") { o.maxInflight = Number(v); i++; }
    else { usage(`unknown argument ${a}`); }
  }
  if (!o.url || !o.topic) usage("--url and --topic are required");
  if (!(o.count >= 1) || !(o.timeoutS > 0) || !(o.maxInflight >= 0)) usage("bad --count/--timeout-s/--max-inflight");
  return o;
}
function usage(msg) {
  console.error(`${msg}\nusage: node foxglove_client.mjs --url ws://HOST:PORT/ws[?token=T] --topic T [--count 5] [--timeout-s 30] [--max-inflight 5]`);
  process.exit(2);
}

// BigInt -> string, typed arrays -> arrays, recursively.
function plain(x) {
  if (typeof x === "bigint") return x.toString();
  if (ArrayBuffer.isView(x)) return Array.from(x, plain);
  if (Array.isArray(x)) return x.map(plain);
  if (x !== null && typeof x === "object") {
    const o = {};
    for (const [k, v] of Object.entries(x)) o[k] = plain(v);
    return o;
  }
  return x;
}
const emit = (obj) => console.log(JSON.stringify(obj));
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

const opt = parseArgs(process.argv.slice(2));
const t0 = Date.now();
const errors = [];
let finished = false;

let channelsPrinted = false;
function printChannels() {
  if (channelsPrinted) return;
  channelsPrinted = true;
  emit({ event: "channels", channels: [...channels.values()].map(summary) });
}
function finish(extra = {}) {
  if (finished) return;
  finished = true;
  if (channels.size > 0) printChannels();
  const ok = errors.length === 0;
  emit({ ok, errors, elapsed_s: (Date.now() - t0) / 1000, ...extra });
  process.exit(ok ? 0 : 1);
}
const deadline = setTimeout(() => {
  errors.push(`timeout after ${opt.timeoutS} s (stage: ${stage})`);
  try { ws.terminate(); } catch { /* ignore */ }
  finish();
}, opt.timeoutS * 1000);
deadline.unref();

let stage = "connect";
const ws = new WebSocket(opt.url, [FoxgloveClient.SUPPORTED_SUBPROTOCOL], { handshakeTimeout: opt.timeoutS * 1000 });
ws.on("unexpected-response", (_req, res) => {
  errors.push(`upgrade refused: HTTP ${res.statusCode}`);
  finish();
});
const client = new FoxgloveClient({ ws });

// Everything the server sends, as promises/queues the main sequence below awaits.
let serverInfo;
const channels = new Map(); // id -> channel
let advertiseCount = 0, lastAdvertiseAt = 0;
const byChannelSub = new Map(); // subscription id -> [{at, msg}]
let closed = false, closeInfo;
const waiters = new Set();
const notify = () => { for (const w of [...waiters]) w(); };
function until(pred, what, ms = opt.timeoutS * 1000) {
  return new Promise((resolve, reject) => {
    const check = () => {
      if (pred()) { waiters.delete(check); clearTimeout(timer); resolve(); return true; }
      if (closed) { waiters.delete(check); clearTimeout(timer); reject(new Error(`connection closed while waiting for ${what} (${JSON.stringify(closeInfo)})`)); return true; }
      return false;
    };
    const timer = setTimeout(() => { waiters.delete(check); reject(new Error(`no ${what} within ${ms} ms`)); }, ms);
    if (!check()) waiters.add(check);
  });
}

client.on("open", () => { notify(); });
client.on("error", (e) => { errors.push(`client error: ${e?.message ?? e}`); notify(); });
client.on("serverInfo", (m) => { if (serverInfo) errors.push("serverInfo received twice"); serverInfo = m; notify(); });
client.on("status", (m) => { emit({ event: "status", level: m.level, message: m.message }); });
client.on("advertise", (chs) => {
  if (!serverInfo) errors.push("advertise before serverInfo");
  for (const c of chs) channels.set(c.id, c);
  advertiseCount++;
  lastAdvertiseAt = Date.now();
  notify();
});
client.on("unadvertise", (ids) => { for (const id of ids) channels.delete(id); notify(); });
client.on("message", (m) => {
  if (!byChannelSub.has(m.subscriptionId)) byChannelSub.set(m.subscriptionId, []);
  byChannelSub.get(m.subscriptionId).push({ at: Date.now(), m });
  notify();
});
client.on("close", (e) => { closed = true; closeInfo = { code: e?.code, reason: e?.reason }; notify(); });

function topicMatches(channelTopic, topic) {
  return channelTopic === topic || channelTopic.endsWith("/" + topic);
}

async function main() {
  await until(() => ws.readyState === WebSocket.OPEN, "open");
  if (ws.protocol !== FoxgloveClient.SUPPORTED_SUBPROTOCOL)
    errors.push(`negotiated subprotocol "${ws.protocol}", expected ${FoxgloveClient.SUPPORTED_SUBPROTOCOL}`);

  stage = "serverInfo";
  await until(() => serverInfo !== undefined, "serverInfo");
  emit({ event: "server_info", name: serverInfo.name, capabilities: serverInfo.capabilities,
    supportedEncodings: serverInfo.supportedEncodings, metadata: serverInfo.metadata, sessionId: serverInfo.sessionId });

  stage = "advertise";
  await until(() => advertiseCount > 0, "advertise");
  // Channels may be advertised in several messages: settle briefly, then wait for the topic.
  while (Date.now() - lastAdvertiseAt < 300) await sleep(50);
  const findChannel = () => [...channels.values()].find((c) => c.topic === opt.topic)
    ?? [...channels.values()].find((c) => topicMatches(c.topic, opt.topic));
  stage = `a channel for topic ${opt.topic}`;
  await until(() => findChannel() !== undefined, stage);
  printChannels();

  // Every advertised schema must parse and its schemaName resolve.
  stage = "schemas";
  const readers = new Map(); // channel id -> MessageReader
  const failed = [];
  const parsedBySchema = new Map(); // schema text -> definitions | Error
  for (const c of channels.values()) {
    try {
      if (c.encoding !== "cdr") throw new Error(`message encoding "${c.encoding}", expected "cdr"`);
      if (c.schemaEncoding !== "omgidl") throw new Error(`schemaEncoding "${c.schemaEncoding}", expected "omgidl"`);
      if (typeof c.schema !== "string" || c.schema.length === 0) throw new Error("empty schema");
      if (!parsedBySchema.has(c.schema)) {
        try { parsedBySchema.set(c.schema, parseIDL(c.schema)); } catch (e) { parsedBySchema.set(c.schema, e); }
      }
      const defs = parsedBySchema.get(c.schema);
      if (defs instanceof Error) throw new Error(`schema does not parse: ${defs.message}`);
      readers.set(c.id, new MessageReader(c.schemaName, defs));
    } catch (e) {
      failed.push({ id: c.id, topic: c.topic, schemaName: c.schemaName, error: e.message });
    }
  }
  emit({ event: "schemas", channels: channels.size, distinct_schemas: parsedBySchema.size, ok: readers.size, failed });
  for (const f of failed) errors.push(`channel ${f.topic} (${f.schemaName}): ${f.error}`);

  const channel = findChannel();
  const reader = readers.get(channel.id);
  if (!reader) throw new Error(`no usable schema for ${channel.topic}`);

  stage = "subscribe";
  const subId = client.subscribe(channel.id);
  emit({ event: "subscribed", topic: channel.topic, channelId: channel.id, subscriptionId: subId, schemaName: channel.schemaName });
  const got = () => byChannelSub.get(subId)?.length ?? 0;
  let decodedN = 0;
  stage = "messages";
  while (decodedN < opt.count) {
    await until(() => got() > decodedN, `message #${decodedN + 1} on ${channel.topic}`);
    const { m } = byChannelSub.get(subId)[decodedN];
    decodedN++;
    const bytes = new Uint8Array(m.data.buffer, m.data.byteOffset, m.data.byteLength);
    let value;
    try {
      if (bytes.byteLength < 4) throw new Error(`payload of ${bytes.byteLength} bytes (no encapsulation header)`);
      value = plain(reader.readMessage(bytes));
    } catch (e) {
      errors.push(`decoding message #${decodedN} on ${channel.topic}: ${e.message}`);
      emit({ event: "message", topic: channel.topic, n: decodedN, bytes: bytes.byteLength, error: e.message });
      continue;
    }
    emit({ event: "message", topic: channel.topic, n: decodedN, timestamp_ns: m.timestamp.toString(),
      bytes: bytes.byteLength, value });
  }
  const others = [...byChannelSub.keys()].filter((k) => k !== subId);
  if (others.length > 0) errors.push(`messages for unknown subscription ids ${others.join(",")}`);

  // Unsubscribe: a couple of messages already in flight may still arrive, none after 1 s.
  stage = "unsubscribe";
  const before = got();
  const unsubAt = Date.now();
  client.unsubscribe(subId);
  await sleep(1500);
  const after = (byChannelSub.get(subId) ?? []).slice(before);
  const late = after.filter((x) => x.at - unsubAt > 1000);
  emit({ event: "unsubscribed", subscriptionId: subId, received_after: after.length,
    last_after_ms: after.length ? after[after.length - 1].at - unsubAt : null, late: late.length });
  if (after.length > opt.maxInflight)
    errors.push(`${after.length} messages after unsubscribe (at most ${opt.maxInflight} in flight allowed)`);
  if (late.length > 0) errors.push(`${late.length} messages more than 1 s after unsubscribe`);
  if (closed) errors.push(`connection closed by the server (${JSON.stringify(closeInfo)})`);

  stage = "close";
  client.close();
  await until(() => closed, "close", 5000);
  emit({ event: "closed", code: closeInfo?.code });
  return { topic: channel.topic, decoded: decodedN, channels: channels.size };
}

function summary(c) {
  return { id: c.id, topic: c.topic, schemaName: c.schemaName, encoding: c.encoding, schemaEncoding: c.schemaEncoding };
}

main().then((r) => finish(r), (e) => {
  errors.push(e.message);
  try { ws.terminate(); } catch { /* ignore */ }
  finish();
});
