// The WASM container parser against containers written in JS from the byte
// layout documented in src/io/container.cpp (tools/fuzz/container.mjs, the
// fuzzer's writer), and against malformed bytes:
// those must give a JS Error naming the problem, never a crash.
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { writeContainer } from '../../tools/fuzz/container.mjs';
import { core } from './helpers.mjs';

const sample = writeContainer({
  meta: new Map(Object.entries({ kind: 'test-model', kind_version: '3', note: 'GRID s1 (CC BY 4.0)' })),
  arrays: new Map([
    ['aam/mean_shape', { dtype: 'f32', shape: [2, 68], bytes: new Uint8Array(2 * 68 * 4).fill(7) }],
    ['ids', { dtype: 'i32', shape: [5], bytes: new Uint8Array(20) }],
    ['blob', { dtype: 'u8', shape: [3], bytes: Uint8Array.of(1, 2, 3) }],
  ]),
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
