// FrameRing (web/frame-ring.mjs): frames written on one side of shared memory
// are read, in order and intact, on the other; frames overwritten before the
// reader came back are counted as lost.
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { FrameRing } from '../../web/frame-ring.mjs';

const frame = (n) => ({
  stream: 3, index: n, time: n / 100, contextTime: 12.5 + n / 100, emitted: 12.53 + n / 100,
  variance: 0.5 + n, level: 0.01 * n, costMs: 0.25, mouthOpen: n / 10, params: Float32Array.of(n, -n), landmarks: Float32Array.of(10 * n, 1, 2),
  visemes: Float32Array.of(0.25, 0.75),
});

test('frames written are read back in order, copied, with every number', () => {
  const writer = FrameRing.create({ seconds: 0.1, fps: 100, arrays: { params: 2, landmarks: 3, visemes: 2 } });
  assert.equal(writer.slots, 10);
  const reader = new FrameRing(writer.options);  // the other side: the same memory
  for (let n = 0; n < 4; n++) writer.write(frame(n));
  const { frames, next, lost } = reader.read(0);
  assert.equal(next, 4);
  assert.equal(lost, 0);
  assert.deepEqual(frames.map((f) => f.index), [0, 1, 2, 3]);
  const f = frames[2], want = frame(2);
  for (const key of ['stream', 'index', 'time', 'contextTime', 'emitted', 'variance', 'level', 'costMs', 'mouthOpen']) assert.equal(f[key], want[key], key);
  assert.deepEqual(Array.from(f.params), [2, -2]);
  assert.deepEqual(Array.from(f.landmarks), [20, 1, 2]);
  assert.deepEqual(Array.from(f.visemes), [0.25, 0.75]);
  writer.write(frame(4));
  assert.deepEqual(Array.from(f.params), [2, -2], 'a frame read is a copy');
  assert.deepEqual(reader.read(next).frames.map((x) => x.index), [4], 'from `next` on: only the new one');
});

test('a reader that falls more than a ring behind loses the overwritten frames', () => {
  const ring = FrameRing.create({ seconds: 0.05, fps: 100, arrays: { params: 1, landmarks: 1 } });
  for (let n = 0; n < 12; n++) ring.write({ ...frame(n), mouthOpen: undefined, params: Float32Array.of(n), landmarks: Float32Array.of(n) });
  const { frames, next, lost } = ring.read(0);
  assert.equal(lost, 7);
  assert.equal(next, 12);
  assert.deepEqual(frames.map((f) => f.index), [7, 8, 9, 10, 11]);
  assert.deepEqual(frames.map((f) => f.params[0]), [7, 8, 9, 10, 11]);
  assert.ok(frames.every((f) => Number.isNaN(f.mouthOpen)), 'a number the frame lacks reads as NaN');
});
