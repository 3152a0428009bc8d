// Shared by the Foxglove checks (tests/record/foxglove/decode.mjs, tests/ros2/foxglove/check.mjs):
// decoded values in a comparable form, and the first difference between two value trees.

// BigInt -> string, typed arrays -> arrays, recursively (JSON-comparable).
export function canonical(x) {
  if (typeof x === "bigint") return x.toString();
  if (ArrayBuffer.isView(x)) return Array.from(x, canonical);
  if (Array.isArray(x)) return x.map(canonical);
  if (x !== null && typeof x === "object") {
    const o = {};
    for (const [k, v] of Object.entries(x)) o[k] = canonical(v);
    return o;
  }
  return x;
}

// The first difference between two field trees ("path: expected a, decoded b"), or undefined.
// Numbers are compared exactly (Object.is: -0 differs from 0).
export function firstDiff(want, got, p = "") {
  const show = (v) => JSON.stringify(v, (k, y) => (Object.is(y, -0) ? "-0" : y));
  if (Array.isArray(want) || Array.isArray(got)) {
    if (!Array.isArray(want) || !Array.isArray(got))
      return `${p || "."}: expected ${show(want)}, decoded ${show(got)}`;
    if (want.length !== got.length)
      return `${p}.length: expected ${want.length}, decoded ${got.length}`;
    for (let i = 0; i < want.length; i++) {
      const d = firstDiff(want[i], got[i], `${p}[${i}]`);
      if (d) return d;
    }
    return undefined;
  }
  if (want !== null && typeof want === "object" && got !== null && typeof got === "object") {
    const keys = new Set([...Object.keys(want), ...Object.keys(got)]);
    for (const k of keys) {
      if (!(k in want)) return `${p}.${k}: missing in the expected values`;
      if (!(k in got)) return `${p}.${k}: missing in the decoded values`;
      const d = firstDiff(want[k], got[k], p ? `${p}.${k}` : k);
      if (d) return d;
    }
    return undefined;
  }
  return Object.is(want, got) ? undefined : `${p || "."}: expected ${show(want)}, decoded ${show(got)}`;
}
