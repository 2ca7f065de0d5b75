// The package's synthesis (WASM) against the native `mouthpiece synth` on
// held-out GRID clips, offline (the encoder alone, refined A, B) and
// streaming; streaming against offline; and bad input: each a thrown Error,
// never a hang or a crash.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { createSynthesizer } from '../../web/index.mjs';
import {
  assertClose, extractWav, gridS1, LANDMARK_TOL, maxAbsDiff, modelPath, nativeBin, nativeSynthesis, readCsv, readWav, run, tempDir,
} from './helpers.mjs';

// Held-out clips (models/splits/test.txt), at the recording's rate and at 16 kHz.
const CLIPS = [{ id: 'bbaz4n', rate: 44100 }, { id: 'bgauzp', rate: 16000 }];

let tmp, synth;
const audio = {};  // id -> { file, sampleRate, samples }
before(async () => {
  tmp = tempDir();
  for (const { id, rate } of CLIPS) {
    const file = extractWav(gridS1(id), rate, path.join(tmp.dir, `${id}.wav`));
    audio[id] = { file, ...readWav(file) };
  }
  synth = await createSynthesizer({ model: readFileSync(modelPath) });
});
after(() => {
  synth?.dispose();
  tmp?.remove();
});

// The native CLI's result for the same audio (see nativeSynthesis).
function nativeSynth(id, args) {
  return nativeSynthesis(audio[id].file, args, path.join(tmp.dir, `${id}-${args.join('_')}`));
}

// Chunk sizes from 1 sample to 1 s, including the AudioWorklet quantum (128).
function* unevenChunks(samples) {
  const sizes = [128, 1, 4000, 333, 128, 17, 44100, 160, 400, 2047];
  let at = 0;
  for (let i = 0; at < samples.length; i++) {
    const n = sizes[i % sizes.length];
    yield samples.subarray(at, at + n);
    at += n;
  }
}

// Streams a whole recording; returns the frames joined like an offline result.
function streamAll(stream, { samples, sampleRate }, chunks = unevenChunks(samples)) {
  const out = [];
  for (const chunk of chunks) out.push(...stream.push(chunk, sampleRate));
  out.push(...stream.flush());
  out.forEach((f, i) => assert.equal(f.index, i, 'frames come out in order, once each'));
  const join = (key) => Float32Array.from(out.flatMap((f) => [...f[key]]));
  return { frames: out.length, params: join('params'), landmarks: join('landmarks'), variance: Float32Array.from(out, (f) => f.variance) };
}

for (const { id, rate } of CLIPS) {
  for (const [init, iterations, fps] of [['bc', 0, 100], ['bc', 10, 25], ['hmm', 0, 25]]) {
    test(`offline synthesis (${init}, ${iterations} iterations) of ${id} at ${rate} Hz equals the native CLI's`, () => {
      const out = synth.synthesize(audio[id].samples, audio[id].sampleRate, { init, iterations });
      assert.equal(out.fps, fps);
      assert.equal(out.params.length, out.frames * synth.paramCount);
      assert.equal(out.landmarks.length, out.frames * 2 * synth.landmarkCount);
      assert.equal(out.variance.length, out.frames);
      // A 3 s GRID sentence: 75 video frames, 298 frames of 10 ms.
      const expected = fps === 25 ? 75 : 298;
      assert.ok(Math.abs(out.frames - expected) <= 2, `${out.frames} frames`);
      assertClose(out, nativeSynth(id, ['--init', init, '--iterations', String(iterations)]), `${id} ${init} ${iterations}`);
    });
  }
}

test('streaming synthesis in uneven chunks equals the native streaming CLI and offline synthesis', () => {
  const { id } = CLIPS[0];
  const stream = synth.stream();
  const got = streamAll(stream, audio[id]);
  stream.dispose();
  assertClose(got, nativeSynth(id, ['--stream']), `${id} streamed`);
  const offline = synth.synthesize(audio[id].samples, audio[id].sampleRate);
  assert.equal(got.frames, offline.frames);
  assert.ok(maxAbsDiff(got.landmarks, offline.landmarks) < LANDMARK_TOL, 'streamed landmarks = offline');
});

test('a stream emits each frame as soon as its future context has arrived', () => {
  const { samples, sampleRate } = audio[CLIPS[0].id];
  const hopSamples = sampleRate / synth.fps;
  const stream = synth.stream();
  assert.ok(stream.latencyMs > 0 && stream.latencyMs <= 50, `latency ${stream.latencyMs} ms`);
  const waitSamples = (stream.latencyMs / 1000) * sampleRate;
  let pushed = 0, emitted = 0;
  for (let at = 0; at < samples.length; at += 128) {
    const chunk = samples.subarray(at, at + 128);
    emitted += stream.push(chunk, sampleRate).length;
    pushed += chunk.length;
    // Frame n comes out once the audio up to n hops + the latency is in, less
    // the resampler's few samples of look-ahead (under one 128-sample quantum).
    const due = Math.floor((pushed - 128 - waitSamples) / hopSamples) + 1;
    const possible = Math.floor((pushed - waitSamples) / hopSamples + 1e-9) + 1;
    assert.ok(emitted >= due && emitted <= Math.max(0, possible),
              `${emitted} frames out after ${pushed} samples (due ${due}, possible ${possible})`);
  }
  stream.dispose();
});

test('bad model bytes are a clear Error', async () => {
  const bytes = readFileSync(modelPath);
  const cases = [
    [new Uint8Array(0), /wrong magic/],
    [bytes.subarray(0, 1000), /truncated/],
    [(() => { const b = Uint8Array.from(bytes); b[b.length >> 1] ^= 0xff; return b; })(), /checksum/],
  ];
  for (const [model, message] of cases) await assert.rejects(createSynthesizer({ model }), message);
  await assert.rejects(createSynthesizer({ model: [1, 2, 3] }), /options.model must be/);
  await assert.rejects(createSynthesizer({ model: path.join(tmp.dir, 'missing.mpm') }), /ENOENT/);
  // A compiled module that is not the core (an empty one) must reject, not hang.
  const notTheCore = await WebAssembly.compile(Uint8Array.of(0, 0x61, 0x73, 0x6d, 1, 0, 0, 0));
  await assert.rejects(createSynthesizer({ model: bytes, wasmModule: notTheCore }), /cannot instantiate options.wasmModule/);
});

test('bad PCM and sample rates are clear Errors, and the synthesiser still works after them', () => {
  const { samples, sampleRate } = audio[CLIPS[1].id];
  const nan = samples.slice(0, 16000);
  nan[1234] = NaN;
  assert.throws(() => synth.synthesize(new Float32Array(0), 16000), /audio too short/);
  assert.throws(() => synth.synthesize(new Float32Array(100), 16000), /audio too short/);
  assert.throws(() => synth.synthesize(nan, 16000), /sample 1234 is NaN/);
  assert.throws(() => synth.synthesize([0, 1, 2], 16000), /pcm must be a mono Float32Array/);
  assert.throws(() => synth.synthesize(samples, sampleRate, { init: 'viterbi' }), /init must be 'bc' or 'hmm'/);
  assert.throws(() => synth.synthesize(samples, sampleRate, { iterations: -1 }), /iterations must be a whole number/);
  for (const rate of [0, -1, NaN, Infinity, '16000']) {
    assert.throws(() => synth.synthesize(samples, rate), /sampleRate must be a positive number/, `rate ${rate}`);
  }
  for (const rate of [1, 1e9]) assert.throws(() => synth.synthesize(samples, rate), /sample rate .* outside the supported range/);

  const stream = synth.stream();
  for (const rate of [0, -1, NaN]) assert.throws(() => stream.push(samples.subarray(0, 128), rate), /sampleRate must be/);
  assert.throws(() => stream.push(samples.subarray(0, 128), 1e9), /outside the supported range/);
  // A rejected first push does not start the stream: the rate is still free.
  assert.deepEqual(stream.push(samples.subarray(0, 128), 16000), []);
  assert.equal(stream.sampleRate, 16000);
  stream.dispose();

  const changed = synth.stream();
  changed.push(samples.subarray(0, 128), 16000);
  assert.throws(() => changed.push(samples.subarray(0, 128), 44100), /sample rate changed from 16000 to 44100 Hz/);
  changed.dispose();

  const withNan = synth.stream();
  assert.throws(() => withNan.push(nan, 16000), /NaN/);
  assert.throws(() => withNan.flush(), /failed earlier/);
  withNan.dispose();

  for (const iterations of [-1, 1.5, NaN, 1001])
    assert.throws(() => synth.synthesize(samples, sampleRate, { iterations }), /must be a whole number in 0\.\.1000, got/);

  const flushed = synth.stream();
  flushed.push(samples, sampleRate);
  flushed.flush();
  assert.throws(() => flushed.push(samples, sampleRate), /has been flushed/);
  flushed.dispose();
  assert.throws(() => flushed.push(samples, sampleRate), /has been disposed/);

  assert.ok(synth.synthesize(samples, sampleRate, { iterations: 0 }).frames > 0);
});

test('a disposed synthesiser and its streams throw clear Errors', async () => {
  const own = await createSynthesizer({ model: readFileSync(modelPath) });
  const stream = own.stream();
  own.dispose();
  const pcm = new Float32Array(16000);
  assert.throws(() => own.synthesize(pcm, 16000), /synthesize: the synthesiser has been disposed/);
  assert.throws(() => own.stream(), /disposed/);
  assert.throws(() => own.appearance(), /disposed/);
  assert.throws(() => stream.push(pcm, 16000), /push: the stream has been disposed/);
  own.dispose();  // twice is harmless
});

test('avatar channels: named once, bounded, the same natively, offline and streamed', () => {
  const { id } = CLIPS[0];
  const names = synth.avatarChannels;
  assert.ok(names, 'the shipped model carries the avatar calibration');
  assert.equal(names.blendshapes[0], 'jawOpen');
  assert.deepEqual(names.visemes, ['sil', 'PP', 'FF', 'TH', 'DD', 'kk', 'CH', 'SS', 'nn', 'RR', 'aa', 'E', 'ih', 'oh', 'ou']);
  const B = names.blendshapes.length, V = names.visemes.length;
  const out = synth.synthesize(audio[id].samples, audio[id].sampleRate);
  assert.equal(out.blendshapes.length, out.frames * B);
  assert.equal(out.visemes.length, out.frames * V);
  assert.ok(out.blendshapes.every((v) => v >= 0 && v <= 1) && out.mouthOpen.every((v) => v >= 0 && v <= 1));
  for (let t = 0; t < out.frames; t++) {
    const sum = out.visemes.subarray(t * V, (t + 1) * V).reduce((a, b) => a + b, 0);
    assert.ok(Math.abs(sum - 1) < 1e-5, `frame ${t}: visemes sum to ${sum}`);
  }
  // The native CLI's JSON (values rounded to 1e-4).
  const file = path.join(tmp.dir, `${id}-channels.json`);
  run(nativeBin(), ['synth', modelPath, audio[id].file, '--blendshapes', file]);
  const native = JSON.parse(readFileSync(file, 'utf8'));
  assert.deepEqual(native.blendshapeNames, names.blendshapes);
  assert.equal(native.frames.length, out.frames);
  let worst = 0;
  native.frames.forEach((f, t) => {
    worst = Math.max(worst, Math.abs(f.mouthOpen - out.mouthOpen[t]));
    names.blendshapes.forEach((n, k) => { worst = Math.max(worst, Math.abs(f.blendshapes[n] - out.blendshapes[t * B + k])); });
    names.visemes.forEach((n, k) => { worst = Math.max(worst, Math.abs(f.visemes[n] - out.visemes[t * V + k])); });
  });
  assert.ok(worst < 1e-3, `native and WASM channels differ by ${worst}`);
  const stream = synth.stream();
  const frames = [];
  for (const chunk of unevenChunks(audio[id].samples)) frames.push(...stream.push(chunk, audio[id].sampleRate));
  frames.push(...stream.flush());
  stream.dispose();
  assert.equal(frames.length, out.frames);
  const drift = Math.max(...frames.map((f, t) => Math.max(Math.abs(f.mouthOpen - out.mouthOpen[t]),
    ...Array.from(f.blendshapes, (v, k) => Math.abs(v - out.blendshapes[t * B + k])))));
  assert.ok(drift < 1e-4, `streamed channels differ from offline by ${drift}`);
});
