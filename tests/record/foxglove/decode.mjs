// Opens an MCAP recording with Foxglove's own libraries and decodes every message with its
// channel's schema, as Foxglove does: @mcap/core reads the records; schema encoding omgidl:
// @foxglove/omgidl-parser + @foxglove/omgidl-serialization; ros2msg (ROS 2 topics, as rosbag2
// writes them): @foxglove/rosmsg parse(..., {ros2: true}) + @foxglove/rosmsg2-serialization.
//   node decode.mjs <node_modules parent dir> <file.mcap> [expected.jsonl]
// Prints one "type <name> <count> <first topic>" line per schema, "channel <topic> <schema
// encoding> <message encoding> <metadata json>" per channel, "field <type> <path> <json>" for a
// few fields of the first message of each type, and "decoded <n> messages, <k> types, <e> errors";
// exits 1 on any error. expected.jsonl: lines {"topic": ..., "values": {...}} (mimic's
// record::to_json of what was published, in order): the messages of each of those channels must
// decode to exactly those values, one for one ("values <topic> <n> equal" per topic).
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";
import { canonical, firstDiff } from "../../support/values.mjs";

const [modulesDir, file, expectedFile] = process.argv.slice(2);
if (!modulesDir || !file) {
  console.error("usage: node decode.mjs <dir with node_modules> <file.mcap> [expected.jsonl]");
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(modulesDir), "package.json"));
const { McapStreamReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");
const { parse: parseRosMsg } = require("@foxglove/rosmsg");
const { MessageReader: Ros2MessageReader } = require("@foxglove/rosmsg2-serialization");

// expected values by topic, and what each channel's messages decoded to
const expected = new Map();
if (expectedFile) {
  for (const line of fs.readFileSync(expectedFile, "utf8").split("\n")) {
    if (line.length === 0) continue;
    const { topic, values } = JSON.parse(line);
    if (!expected.has(topic)) expected.set(topic, []);
    expected.get(topic).push(values);
  }
}
const decodedByTopic = new Map();

// Decoded values (typed arrays, BigInt) in to_json's form: canonical() (tests/support/values.mjs).
const bytes = fs.readFileSync(file);
const stream = new McapStreamReader({ validateCrcs: true });
stream.append(new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength));

const schemas = new Map();  // id -> {name, reader}
const channels = new Map(); // id -> {topic, schema}
const counts = new Map();   // type name -> messages decoded
const firsts = new Map();   // type name -> first decoded message
let decoded = 0, errors = 0, footer = false;

function show(type, obj, prefix, depth) {
  for (const [k, v] of Object.entries(obj)) {
    const p = prefix ? `${prefix}.${k}` : k;
    if (v !== null && typeof v === "object" && !ArrayBuffer.isView(v) && !Array.isArray(v) && depth < 2) {
      show(type, v, p, depth + 1);
    } else {
      let j;
      if (ArrayBuffer.isView(v)) j = JSON.stringify(Array.from(v).slice(0, 8));
      else j = JSON.stringify(v, (key, x) => (typeof x === "bigint" ? x.toString() : x));
      if (j !== undefined && j.length > 200) j = j.slice(0, 200) + "...";
      console.log(`field ${type} ${p} ${j}`);
    }
  }
}

for (let rec; (rec = stream.nextRecord()); ) {
  switch (rec.type) {
    case "Schema": {
      if (rec.encoding !== "omgidl" && rec.encoding !== "ros2msg") { console.log(`error schema ${rec.name}: encoding ${rec.encoding}`); errors++; break; }
      try {
        const text = new TextDecoder().decode(rec.data);
        const reader = rec.encoding === "omgidl"
          ? new MessageReader(rec.name, parseIDL(text))
          : new Ros2MessageReader(parseRosMsg(text, { ros2: true }));
        schemas.set(rec.id, { name: rec.name, encoding: rec.encoding, reader });
      } catch (e) {
        console.log(`error schema ${rec.name}: ${e.message}`);
        errors++;
      }
      break;
    }
    case "Channel": {
      const schema = schemas.get(rec.schemaId);
      if (!channels.has(rec.id)) // (the summary section repeats every Channel record)
        console.log(`channel ${rec.topic} ${schema?.encoding} ${rec.messageEncoding} ${JSON.stringify(Object.fromEntries(rec.metadata))}`);
      channels.set(rec.id, { topic: rec.topic, schema, encoding: rec.messageEncoding });
      break;
    }
    case "Message": {
      const ch = channels.get(rec.channelId);
      if (!ch || !ch.schema || ch.encoding !== "cdr") { console.log(`error message on channel ${rec.channelId}`); errors++; break; }
      try {
        const msg = ch.schema.reader.readMessage(rec.data);
        decoded++;
        const n = ch.schema.name;
        counts.set(n, (counts.get(n) ?? 0) + 1);
        if (!firsts.has(n)) firsts.set(n, { topic: ch.topic, msg });
        if (expected.has(ch.topic)) {
          if (!decodedByTopic.has(ch.topic)) decodedByTopic.set(ch.topic, []);
          decodedByTopic.get(ch.topic).push(canonical(msg));
        }
      } catch (e) {
        console.log(`error decoding ${ch.schema.name} on ${ch.topic}: ${e.message}`);
        errors++;
      }
      break;
    }
    case "Footer":
      footer = true;
      break;
    default:
      break;
  }
}
if (!stream.done()) { console.log("error: stream not complete (truncated file?)"); errors++; }
if (!footer) { console.log("error: no footer"); errors++; }
for (const [name, n] of [...counts.entries()].sort()) console.log(`type ${name} ${n} ${firsts.get(name).topic}`);
for (const [name, { msg }] of [...firsts.entries()].sort()) show(name, msg, "", 0);
for (const [topic, want] of expected) {
  const got = decodedByTopic.get(topic) ?? [];
  let bad = got.length !== want.length ? `${got.length} messages decoded, ${want.length} expected` : undefined;
  for (let i = 0; !bad && i < want.length; i++) {
    const d = firstDiff(want[i], got[i]);
    if (d) bad = `message #${i}: ${d}`;
  }
  if (bad) { console.log(`error values ${topic}: ${bad}`); errors++; }
  else console.log(`values ${topic} ${want.length} equal`);
}
console.log(`decoded ${decoded} messages, ${counts.size} types, ${errors} errors`);
process.exit(errors === 0 ? 0 : 1);
