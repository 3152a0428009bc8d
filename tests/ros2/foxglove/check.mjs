// mimic's ROS 2 CDR against Foxglove's own ROS 2 libraries (tests/ros2/wire_test.cpp runs it):
//   node check.mjs <dir with node_modules> <wire_dump executable> [DDS type name]
// (with a type name, only that type's lines are checked)
//
// For every line of `wire_dump` (one per ROS 2 type and case, see wire_dump.cpp), with the type's
// definitions taken from @foxglove/rosmsg-msgs-common (ROS 2 Humble, parsed there by
// @foxglove/rosmsg with {ros2: true}; the few types it lacks from NOT_IN_MSGS_COMMON below),
// never from mimic's text:
//   bytes      @foxglove/rosmsg2-serialization's MessageWriter writes the values; its bytes must
//              equal mimic's byte for byte (else: the first differing byte and the field it is in)
//   fox_reads  its MessageReader decodes mimic's bytes, every byte consumed, to the same values
//   mimic_reads `wire_dump --decode` decodes Foxglove's bytes to the same values
// and once per type:
//   definition mimic's Ros2Definition<T>::text (an MCAP "ros2msg" schema) parsed by
//              @foxglove/rosmsg parse(text, {ros2: true}) has the same messages, field names,
//              types, array kinds and constants as those reference definitions of the type and
//              every type it uses (default values and bounds, which are not on the wire,
//              differing are printed as "note" lines)
// Output lines: "<check> <DDS type> <case> ok" or "<check> <DDS type> <case> FAIL <detail>",
// "cases <DDS type> <n>", "note ...", and last "checked <n> types, <m> cases, <f> failures".
// Exits 1 on any failure.
import { spawnSync } from "node:child_process";
import path from "node:path";
import { createRequire } from "node:module";
import { canonical, firstDiff } from "../../support/values.mjs";

const [modulesDir, dumpExe, onlyType] = process.argv.slice(2);
if (!modulesDir || !dumpExe) {
  console.error("usage: node check.mjs <dir with node_modules> <wire_dump executable> [type]");
  process.exit(2);
}
const require = createRequire(path.join(path.resolve(modulesDir), "package.json"));
const { parse } = require("@foxglove/rosmsg");
const { ros2humble } = require("@foxglove/rosmsg-msgs-common");
const { MessageReader, MessageWriter } = require("@foxglove/rosmsg2-serialization");

// ROS 2 types that @foxglove/rosmsg-msgs-common does not ship (ROS 2's graph messages): their ROS 2
// Humble definitions as in rmw_dds_common's msg/ (Gid is 24 bytes before Jazzy), written here,
// independently of mimic's text, and parsed the same way.
const NOT_IN_MSGS_COMMON = {
  "rmw_dds_common/Gid": "char[24] data\n",
  "rmw_dds_common/NodeEntitiesInfo":
    "string<=256 node_namespace\nstring<=256 node_name\n" +
    "rmw_dds_common/Gid[] reader_gid_seq\nrmw_dds_common/Gid[] writer_gid_seq\n",
  "rmw_dds_common/ParticipantEntitiesInfo":
    "rmw_dds_common/Gid gid\nrmw_dds_common/NodeEntitiesInfo[] node_entities_info_seq\n",
};
function parseReference(name) {
  // the type's text with every package type it uses after it, as a ros2msg schema has them
  const names = [name];
  for (let i = 0; i < names.length; i++) {
    for (const m of NOT_IN_MSGS_COMMON[names[i]].matchAll(/^(\w+\/\w+)/gm))
      if (!names.includes(m[1])) names.push(m[1]);
  }
  const text = names.map((n, i) => (i === 0 ? "" : `${"=".repeat(80)}\nMSG: ${n}\n`) +
    NOT_IN_MSGS_COMMON[n]).join("");
  return { name, definitions: parse(text, { ros2: true })[0].definitions };
}
const DISTRO = { ...ros2humble };
for (const n of Object.keys(NOT_IN_MSGS_COMMON)) DISTRO[n] = parseReference(n);
let failures = 0;
function report(check, type, kase, detail) {
  if (detail === undefined) {
    console.log(`${check} ${type} ${kase} ok`);
  } else {
    failures++;
    console.log(`${check} ${type} ${kase} FAIL ${detail}`);
  }
}

// "sensor_msgs/msg/JointState" -> "sensor_msgs/JointState" (msgs-common's and .msg's form)
const shortName = (ros2Name) => ros2Name.replace("/msg/", "/");

// The root definition and every complex type it uses, root first (what MessageWriter takes).
function definitionsOf(name) {
  const out = [];
  const seen = new Set();
  const add = (n) => {
    if (seen.has(n)) return;
    seen.add(n);
    const d = DISTRO[n];
    if (!d) throw new Error(`no reference definition of ${n} (@foxglove/rosmsg-msgs-common has none)`);
    out.push(d);
    for (const f of d.definitions) if (f.isComplex) add(f.type);
  };
  add(name);
  return out;
}
const byName = (defs) => new Map(defs.map((d) => [d.name, d.definitions]));

const INT64 = new Set(["int64", "uint64"]);
const PRIM_SIZE = {
  bool: 1, int8: 1, uint8: 1, byte: 1, char: 1, int16: 2, uint16: 2, int32: 4, uint32: 4,
  int64: 8, uint64: 8, float32: 4, float64: 8, time: 8, duration: 8,
};

// wire_dump's JSON values -> what MessageWriter takes (64-bit integers as BigInt).
function toWriterValue(fields, defs, v) {
  const out = {};
  for (const f of fields) {
    if (f.isConstant) continue;
    const x = v[f.name];
    const one = (e) => {
      if (f.isComplex) return toWriterValue(defs.get(f.type), defs, e);
      if (INT64.has(f.type)) return BigInt(e);
      return e;
    };
    out[f.name] = f.isArray ? x.map(one) : one(x);
  }
  return out;
}

// Any decoded value (typed arrays, BigInt) -> wire_dump's JSON form, to compare with it.

// Where each field's bytes lie in the payload (offsets in the whole buffer, the 4-byte
// encapsulation header first; alignment counts from its end, as XCDR1 does): [start, end, path].
function layout(fields, defs, v) {
  const spans = [[0, 4, "(encapsulation header)"]];
  let pos = 0;
  const align = (a, p) => {
    const np = Math.ceil(pos / a) * a;
    if (np > pos) spans.push([4 + pos, 4 + np, `(padding before ${p})`]);
    pos = np;
  };
  const leaf = (size, alignment, p) => {
    align(alignment, p);
    spans.push([4 + pos, 4 + pos + size, p]);
    pos += size;
  };
  const str = (s, p) => {
    leaf(4, 4, `${p} (string length)`);
    leaf(Buffer.byteLength(s, "utf8") + 1, 1, p);
  };
  const walk = (fs, val, prefix) => {
    for (const f of fs) {
      if (f.isConstant) continue;
      const p = prefix ? `${prefix}.${f.name}` : f.name;
      const one = (e, q) => {
        if (f.isComplex) walk(defs.get(f.type), e, q);
        else if (f.type === "string") str(e, q);
        else if (f.type === "time" || f.type === "duration") {
          leaf(4, 4, `${q}.sec`);
          leaf(4, 4, `${q}.nanosec`);
        } else leaf(PRIM_SIZE[f.type], PRIM_SIZE[f.type], q);
      };
      const x = val[f.name];
      if (f.isArray) {
        if (f.arrayLength === undefined) leaf(4, 4, `${p} (sequence length)`);
        x.forEach((e, i) => one(e, `${p}[${i}]`));
      } else {
        one(x, p);
      }
    }
  };
  walk(fields, v, "");
  return spans;
}

const hex = (b) => Buffer.from(b.buffer, b.byteOffset, b.byteLength).toString("hex");
const byte = (b, i) => (i < b.length ? b[i].toString(16).padStart(2, "0") : "(end)");

function compareBytes(mimic, fox, spans) {
  const n = Math.max(mimic.length, fox.length);
  for (let i = 0; i < n; i++) {
    if (i < mimic.length && i < fox.length && mimic[i] === fox[i]) continue;
    const span = spans.find(([s, e]) => i >= s && i < e);
    const where = span ? `${span[2]}, bytes ${span[0]}..${span[1] - 1}` : "past the last field";
    return `byte ${i} (${where}): mimic ${byte(mimic, i)} foxglove ${byte(fox, i)}; ` +
      `sizes mimic ${mimic.length} foxglove ${fox.length}; ` +
      `mimic ${hex(mimic.subarray(Math.max(0, i - 8), i + 8))} foxglove ` +
      `${hex(fox.subarray(Math.max(0, i - 8), i + 8))} (from byte ${Math.max(0, i - 8)})`;
  }
  return undefined;
}

// mimic's definition text (parsed by Foxglove) against the reference definitions.
const FIELD_KEYS = ["name", "type", "isComplex", "isArray", "arrayLength", "isConstant", "value"];
// not on the wire (XCDR1 writes a bounded string or sequence as an unbounded one): notes
const NOTE_KEYS = ["defaultValue", "upperBound", "arrayUpperBound"];
function compareDefinition(type, ros2Name, text) {
  let parsed;
  try {
    parsed = parse(text, { ros2: true });
  } catch (e) {
    return `@foxglove/rosmsg cannot parse mimic's definition: ${e.message}`;
  }
  const root = shortName(ros2Name);
  const mine = new Map(parsed.map((d, i) => [i === 0 ? root : d.name, d.definitions]));
  const theirs = byName(definitionsOf(root));
  for (const n of theirs.keys()) {
    if (!mine.has(n)) return `mimic's definition lacks ${n} (used by ${root})`;
  }
  for (const [n, fields] of mine) {
    const want = DISTRO[n]?.definitions;
    if (!want) return `mimic's definition has ${n}, which the reference does not know`;
    if (fields.length !== want.length)
      return `${n}: ${fields.length} fields (${fields.map((f) => f.name)}) != the reference's ` +
        `${want.length} (${want.map((f) => f.name)})`;
    const notes = [];
    for (let i = 0; i < want.length; i++) {
      for (const k of FIELD_KEYS) {
        if (fields[i][k] !== want[i][k])
          return `${n} field ${i} (${want[i].name}): ${k} ${JSON.stringify(fields[i][k])} != ` +
            `the reference's ${JSON.stringify(want[i][k])}`;
      }
      for (const k of NOTE_KEYS) {
        const a = JSON.stringify(canonical(fields[i][k])) ?? "none";
        const b = JSON.stringify(canonical(want[i][k])) ?? "none";
        if (a !== b) notes.push(`${want[i].name} ${k} ${a} (reference: ${b})`);
      }
    }
    if (notes.length > 0)
      console.log(`note ${type} ${n} differs only off the wire: ${notes.join(", ")}`);
  }
  return undefined;
}

// ---- run ------------------------------------------------------------------------------------
const dump = spawnSync(dumpExe, [], { encoding: "utf8", maxBuffer: 1 << 28 });
if (dump.status !== 0) {
  console.log(`error: ${dumpExe} exited ${dump.status}: ${dump.stderr}`);
  process.exit(1);
}
const lines = dump.stdout
  .split("\n")
  .filter((l) => l.length > 0)
  .map((l) => JSON.parse(l))
  .filter((l) => onlyType === undefined || l.type === onlyType);
if (lines.length === 0) {
  console.log(`error: ${dumpExe} printed no case${onlyType ? ` of ${onlyType}` : ""}`);
  process.exit(1);
}
const cases = new Map();  // DDS type -> number of cases
const foxBytes = [];      // what wire_dump --decode gets
const expected = new Map(); // "type case" -> values
for (const l of lines) {
  cases.set(l.type, (cases.get(l.type) ?? 0) + 1);
  expected.set(`${l.type} ${l.case}`, l.values);
  let defs;
  try {
    defs = definitionsOf(shortName(l.ros2_name));
  } catch (e) {
    report("bytes", l.type, l.case, e.message);
    continue;
  }
  const map = byName(defs);
  const mimic = Buffer.from(l.cdr_hex, "hex");
  // Foxglove writes the values
  let fox;
  try {
    fox = new MessageWriter(defs).writeMessage(toWriterValue(defs[0].definitions, map, l.values));
    foxBytes.push({ type: l.type, case: l.case, cdr_hex: hex(fox) });
    report("bytes", l.type, l.case, compareBytes(mimic, fox, layout(defs[0].definitions, map, l.values)));
  } catch (e) {
    report("bytes", l.type, l.case, `MessageWriter: ${e.message}`);
  }
  // Foxglove reads mimic's bytes
  try {
    const reader = new MessageReader(defs);
    const got = canonical(reader.readMessage(mimic));
    let d = firstDiff(l.values, got);
    if (!d && reader.lastReadByteLength() !== mimic.length)
      d = `decoded ${reader.lastReadByteLength()} of mimic's ${mimic.length} bytes`;
    report("fox_reads", l.type, l.case, d);
  } catch (e) {
    report("fox_reads", l.type, l.case, `MessageReader: ${e.message}`);
  }
}
// mimic reads Foxglove's bytes
const decoded = spawnSync(dumpExe, ["--decode"], {
  encoding: "utf8",
  maxBuffer: 1 << 28,
  input: foxBytes.map((x) => JSON.stringify(x)).join("\n") + "\n",
});
if (decoded.status !== 0) {
  console.log(`error: ${dumpExe} --decode exited ${decoded.status}: ${decoded.stderr}`);
  process.exit(1);
}
for (const l of decoded.stdout.split("\n").filter((x) => x.length > 0).map((x) => JSON.parse(x))) {
  if (l.error !== undefined) report("mimic_reads", l.type, l.case, l.error);
  else report("mimic_reads", l.type, l.case, firstDiff(expected.get(`${l.type} ${l.case}`), l.values));
}
// mimic's definition texts
const texts = new Map(lines.map((l) => [l.type, l]));
for (const [type, l] of texts) {
  report("definition", type, "-", compareDefinition(type, l.ros2_name, l.definition));
}
for (const [type, n] of cases) console.log(`cases ${type} ${n}`);
console.log(`checked ${cases.size} types, ${lines.length} cases, ${failures} failures`);
process.exit(failures === 0 ? 0 : 1);
