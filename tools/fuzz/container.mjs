// The container format (src/io/container.cpp) in plain JS: read any file into
// { meta, arrays } and write it back with valid checksums, so scripts can
// edit a model as an attacker would and re-seal it. Arrays keep their dtype,
// shape and raw little-endian bytes; `values(a)` / `setValues(a, v)` view
// them as numbers.
const MAGIC = [0x4d, 0x50, 0x43, 0x46, 0x0d, 0x0a, 0x1a, 0x0a];
export const DTYPES = { u8: 1, i8: 2, i16: 3, i32: 4, f32: 5, f64: 6 };
const NAMES = Object.fromEntries(Object.entries(DTYPES).map(([k, v]) => [v, k]));
const ARRAY_TYPES = { u8: Uint8Array, i8: Int8Array, i16: Int16Array, i32: Int32Array, f32: Float32Array, f64: Float64Array };

const CRC_TABLE = Uint32Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
export function crc32(bytes) {
  let c = 0xffffffff;
  for (let i = 0; i < bytes.length; i++) c = CRC_TABLE[(c ^ bytes[i]) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

// { meta: Map, arrays: Map name -> { dtype, shape: number[], bytes: Uint8Array } }
export function readContainer(file) {
  const b = ArrayBuffer.isView(file) ? new Uint8Array(file.buffer, file.byteOffset, file.byteLength) : new Uint8Array(file);
  if (!MAGIC.every((m, i) => b[i] === m)) throw new Error('not a mouthpiece container');
  const view = new DataView(b.buffer, b.byteOffset, b.byteLength);
  let at = 32;
  const u32 = () => { const v = view.getUint32(at, true); at += 4; return v; };
  const u64 = () => { const v = Number(view.getBigUint64(at, true)); at += 8; return v; };
  const str = () => { const n = u32(); const s = new TextDecoder().decode(b.subarray(at, at + n)); at += n; return s; };
  const meta = new Map();
  for (let i = 0, n = u32(); i < n; i++) { const k = str(); meta.set(k, str()); }
  const arrays = new Map();
  for (let i = 0, n = u32(); i < n; i++) {
    const name = str();
    const dtype = NAMES[b[at]], rank = b[at + 1];
    at += 4;
    const shape = Array.from({ length: rank }, u64);
    const size = u64();
    at += (8 - (at % 8)) % 8;
    arrays.set(name, { dtype, shape, bytes: new Uint8Array(b.subarray(at, at + size)) });
    at += size;
  }
  return { meta, arrays };
}

// Bytes of { meta, arrays } with fresh checksums (keys in sorted order, as the C++ writer).
export function writeContainer({ meta, arrays }) {
  const parts = [];
  let size = 0;
  const push = (u8) => { parts.push(u8); size += u8.length; };
  const u32 = (v) => { const x = new Uint8Array(4); new DataView(x.buffer).setUint32(0, v, true); push(x); };
  const u64 = (v) => { const x = new Uint8Array(8); new DataView(x.buffer).setBigUint64(0, BigInt(v), true); push(x); };
  const str = (s) => { const x = new TextEncoder().encode(s); u32(x.length); push(x); };
  const keys = [...meta.keys()].sort();
  u32(keys.length);
  for (const k of keys) { str(k); str(String(meta.get(k))); }
  const names = [...arrays.keys()].sort();
  u32(names.length);
  for (const name of names) {
    const a = arrays.get(name);
    str(name);
    push(Uint8Array.of(DTYPES[a.dtype], a.shape.length, 0, 0));
    a.shape.forEach(u64);
    u64(a.bytes.length);
    push(new Uint8Array((8 - ((32 + size) % 8)) % 8));
    push(a.bytes);
  }
  const payload = new Uint8Array(size);
  let at = 0;
  for (const p of parts) { payload.set(p, at); at += p.length; }
  const file = new Uint8Array(32 + payload.length);
  const view = new DataView(file.buffer);
  file.set(MAGIC);
  view.setUint32(8, 1, true);
  view.setUint32(12, 0, true);
  view.setBigUint64(16, BigInt(payload.length), true);
  view.setUint32(24, crc32(payload), true);
  view.setUint32(28, crc32(file.subarray(0, 28)), true);
  file.set(payload, 32);
  return file;
}

// The numbers of an array (a copy), and an array's bytes replaced by numbers of its dtype.
export function values(a) {
  const T = ARRAY_TYPES[a.dtype];
  const copy = new Uint8Array(a.bytes);
  return new T(copy.buffer);
}
export function setValues(a, v) {
  a.bytes = new Uint8Array(ARRAY_TYPES[a.dtype].from(v).buffer);
}
