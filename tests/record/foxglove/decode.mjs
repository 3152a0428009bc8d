// Opens an MCAP recording with Foxglove's own libraries (@mcap/core, @foxglove/omgidl-parser,
// @foxglove/omgidl-serialization) and decodes every message with its channel's schema.
//   node decode.mjs <node_modules parent dir> <file.mcap>
// Prints one "type <name> <count>" line per schema, "field <type> <path> <json>" for a few fields
// of the first message of each type, and "decoded <n> messages, <k> types, <e> errors"; exits 1 on
// any error.
import fs from "node:fs";
import path from "node:path";
import { createRequire } from "node:module";

const [modulesDir, file] = process.argv.slice(2);
if (!modulesDir || !file) {
  console.error("usage: node decode.mjs <dir with node_modules> <file.mcap>");
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(modulesDir), "package.json"));
const { McapStreamReader } = require("@mcap/core");
const { parseIDL } = require("@foxglove/omgidl-parser");
const { MessageReader } = require("@foxglove/omgidl-serialization");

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
      if (rec.encoding !== "omgidl") { console.log(`error schema ${rec.name}: encoding ${rec.encoding}`); errors++; break; }
      try {
        const defs = parseIDL(new TextDecoder().decode(rec.data));
        schemas.set(rec.id, { name: rec.name, reader: new MessageReader(rec.name, defs) });
      } catch (e) {
        console.log(`error schema ${rec.name}: ${e.message}`);
        errors++;
      }
      break;
    }
    case "Channel":
      channels.set(rec.id, { topic: rec.topic, schema: schemas.get(rec.schemaId), encoding: rec.messageEncoding });
      break;
    case "Message": {
      const ch = channels.get(rec.channelId);
      if (!ch || !ch.schema || ch.encoding !== "cdr") { console.log(`error message on channel ${rec.channelId}`); errors++; break; }
      try {
        const msg = ch.schema.reader.readMessage(rec.data);
        decoded++;
        const n = ch.schema.name;
        counts.set(n, (counts.get(n) ?? 0) + 1);
        if (!firsts.has(n)) firsts.set(n, { topic: ch.topic, msg });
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
console.log(`decoded ${decoded} messages, ${counts.size} types, ${errors} errors`);
process.exit(errors === 0 ? 0 : 1);
