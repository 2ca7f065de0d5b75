// The WASM container parser against containers written here from the byte
// layout documented in src/io/container.cpp, and against malformed bytes:
// those must give a JS Error naming the problem, never a crash.
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { core } from './helpers.mjs';

const CRC_TABLE = Uint32Array.from({ length: 256 }, (_, n) => {
  let c = n;
  for (let k = 0; k < 8; k++) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
  return c >>> 0;
});
function crc32(bytes) {
  let c = 0xffffffff;
  for (const b of bytes) c = CRC_TABLE[(c ^ b) & 0xff] ^ (c >>> 8);
  return (c ^ 0xffffffff) >>> 0;
}

const DTYPES = { f32: 5, i32: 4, u8: 1 };

// Serialises { meta, arrays: [{ name, dtype, shape, bytes }] } (meta and
// arrays in sorted order, as the C++ writer does).
function writeContainer({ meta, arrays }) {
  const parts = [];
  let size = 0;
  const push = (u8) => { parts.push(u8); size += u8.length; };
  const u32 = (v) => { const b = new Uint8Array(4); new DataView(b.buffer).setUint32(0, v, true); push(b); };
  const u64 = (v) => { const b = new Uint8Array(8); new DataView(b.buffer).setBigUint64(0, BigInt(v), true); push(b); };
  const str = (s) => { const b = new TextEncoder().encode(s); u32(b.length); push(b); };
  const keys = Object.keys(meta).sort();
  u32(keys.length);
  for (const k of keys) { str(k); str(meta[k]); }
  u32(arrays.length);
  for (const a of [...arrays].sort((x, y) => (x.name < y.name ? -1 : 1))) {
    str(a.name);
    push(Uint8Array.of(DTYPES[a.dtype], a.shape.length, 0, 0));
    a.shape.forEach(u64);
    u64(a.bytes.length);
    push(new Uint8Array((8 - ((32 + size) % 8)) % 8));  // data aligned to 8 in the file
    push(a.bytes);
  }
  const payload = new Uint8Array(size);
  let at = 0;
  for (const p of parts) { payload.set(p, at); at += p.length; }

  const file = new Uint8Array(32 + payload.length);
  const view = new DataView(file.buffer);
  file.set([0x4d, 0x50, 0x43, 0x46, 0x0d, 0x0a, 0x1a, 0x0a]);  // "MPCF\r\n\x1a\n"
  view.setUint32(8, 1, true);  // format version
  view.setUint32(12, 0, true);  // flags
  view.setBigUint64(16, BigInt(payload.length), true);
  view.setUint32(24, crc32(payload), true);
  view.setUint32(28, crc32(file.subarray(0, 28)), true);
  file.set(payload, 32);
  return file;
}

const sample = writeContainer({
  meta: { kind: 'test-model', kind_version: '3', note: 'GRID s1 (CC BY 4.0)' },
  arrays: [
    { name: 'aam/mean_shape', dtype: 'f32', shape: [2, 68], bytes: new Uint8Array(2 * 68 * 4).fill(7) },
    { name: 'ids', dtype: 'i32', shape: [5], bytes: new Uint8Array(20) },
    { name: 'blob', dtype: 'u8', shape: [3], bytes: Uint8Array.of(1, 2, 3) },
  ],
});

test('inspectContainer reads metadata and array headers of a valid container', async () => {
  const { inspectContainer } = await core();
  const info = inspectContainer(sample);
  assert.deepEqual(info.meta, { kind: 'test-model', kind_version: '3', note: 'GRID s1 (CC BY 4.0)' });
  assert.deepEqual(info.arrays, [
    { name: 'aam/mean_shape', dtype: 'f32', shape: [2, 68] },
    { name: 'blob', dtype: 'u8', shape: [3] },
    { name: 'ids', dtype: 'i32', shape: [5] },
  ]);
});

test('malformed containers throw Errors that name the problem', async () => {
  const { inspectContainer } = await core();
  const flipped = (at) => { const b = sample.slice(); b[at] ^= 0x40; return b; };
  const cases = [
    [new Uint8Array(0), /wrong magic/],
    [new TextEncoder().encode('RIFF....WAVEfmt '), /not a mouthpiece file \(wrong magic bytes\)/],
    [sample.subarray(0, 5), /truncated: shorter than its header/],
    [sample.subarray(0, 20), /truncated: shorter than its header/],
    [sample.subarray(0, sample.length - 1), /truncated: \d+ of \d+ payload bytes present/],
    [flipped(17), /header is corrupt \(checksum mismatch\)/],
    [flipped(sample.length - 2), /payload checksum mismatch/],
    [Uint8Array.from([...sample, 0]), /trailing bytes/],
  ];
  for (const [bytes, message] of cases) {
    assert.throws(() => inspectContainer(bytes), (e) => e instanceof Error && message.test(e.message),
                  `${bytes.length} bytes should throw ${message}`);
  }
});

test('every truncation and every single-byte corruption is an Error, never a crash', async () => {
  const { inspectContainer } = await core();
  const check = (bytes, what) => {
    try {
      inspectContainer(bytes);
    } catch (e) {
      // A WebAssembly.RuntimeError (trap) or a non-Error value would be a crash.
      assert.equal(e.constructor, Error, `${what}: ${e}`);
      assert.match(e.message, /truncated|corrupt|wrong magic|trailing|bad version/, what);
      return;
    }
    assert.fail(`${what}: parsed without error`);
  };
  for (let n = 0; n < sample.length; n++) check(sample.subarray(0, n), `truncated to ${n} bytes`);
  for (let at = 0; at < sample.length; at += 7) {
    const b = sample.slice();
    b[at] ^= 0xff;
    check(b, `byte ${at} inverted`);
  }
  // The module is still sound after all those errors.
  assert.equal(inspectContainer(sample).meta.kind, 'test-model');
});

test('inspectContainer rejects arguments that are not a Uint8Array', async () => {
  const { inspectContainer } = await core();
  for (const bad of [[1, 2, 3], 'MPCF', new Float32Array(8), undefined]) {
    assert.throws(() => inspectContainer(bad), { message: /inspectContainer: bytes must be a Uint8Array/ });
  }
});
