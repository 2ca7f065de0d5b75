// FrameTimeline (web/timeline.mjs): display-rate sampling between 25 Hz frames,
// and the face metrics of web/face-metrics.mjs on hand-made landmarks.
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { interOcular, mouthBox, mouthOpening } from '../../web/face-metrics.mjs';
import { FrameTimeline } from '../../web/timeline.mjs';

const frame = (time, value) => ({ time, params: Float32Array.of(value, -value), landmarks: Float32Array.of(10 * value, 0), variance: value });

test('sample() blends the two frames around t, holds the ends, and reuses its buffers', () => {
  const tl = new FrameTimeline(2, 2);
  assert.equal(tl.sample(0), null);
  tl.push(frame(1.0, 1));
  tl.push(frame(1.04, 3));
  const mid = tl.sample(1.01);
  assert.deepEqual(Array.from(mid.params), [1.5, -1.5]);
  assert.deepEqual(Array.from(mid.landmarks), [15, 0]);
  assert.equal(mid.variance, 1.5);
  assert.equal(tl.sample(0.5).params[0], 1, 'before the first frame: the first');
  assert.equal(tl.sample(9).params[0], 3, 'past the last frame: the last');
  assert.equal(tl.sample(1.02).params, mid.params, 'the output buffers are reused');
});

test('push() forgets frames older than keepSeconds behind the newest', () => {
  const tl = new FrameTimeline(2, 2, { keepSeconds: 0.1 });
  for (let i = 0; i < 50; i++) tl.push(frame(i * 0.04, i));
  assert.ok(tl.frames.length <= 5, `${tl.frames.length} frames kept`);
  assert.equal(tl.latest.params[0], 49);
  assert.equal(tl.sample(49 * 0.04 - 0.02).params[0], 48.5);
});

test('mouth opening: inner-lip gap over inter-ocular distance', () => {
  const lm = new Float32Array(136);
  const set = (i, x, y) => { lm[2 * i] = x; lm[2 * i + 1] = y; };
  for (let i = 36; i <= 41; i++) set(i, 100, 50);  // left eye centre (100, 50)
  for (let i = 42; i <= 47; i++) set(i, 160, 50);  // right eye centre (160, 50)
  for (let i = 48; i <= 59; i++) set(i, 110 + i - 48, 120);
  for (const [u, l, x] of [[61, 67, 120], [62, 66, 130], [63, 65, 140]]) { set(u, x, 118); set(l, x, 130); }
  assert.equal(interOcular(lm), 60);
  assert.ok(Math.abs(mouthOpening(lm) - 12 / 60) < 1e-6);
  const box = mouthBox(lm, 0);
  assert.deepEqual([box.x0, box.x1], [110, 121]);
});
