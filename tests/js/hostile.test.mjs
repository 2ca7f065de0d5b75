// Issue 15's hostile inputs, end to end. The model files are made from the
// shipped model by tools/fuzz/hostile.mjs (one edit each, checksums re-sealed)
// and must be refused with a message naming the field: natively (`mouthpiece
// synth`; also the AddressSanitizer + UBSan build when build/asan has it, or
// $MOUTHPIECE_ASAN_BIN) and in WASM (the package's Model). Then the CLI's
// paths and audio, and the JS API's integer options and undisposed streams.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { setFlagsFromString } from 'node:v8';
import { runInNewContext } from 'node:vm';
import { after, before, test } from 'node:test';

import { hostileModels } from '../../tools/fuzz/hostile.mjs';
import { createSynthesizer, MAX_ITERATIONS } from '../../web/index.mjs';
import { core, modelPath, nativeBin, repoRoot, tempDir } from './helpers.mjs';

const hostile = hostileModels(readFileSync(modelPath));
const asanBin = process.env.MOUTHPIECE_ASAN_BIN ?? path.join(repoRoot, 'build', 'asan', 'src', 'cli', 'mouthpiece');
let tmp, wav;

// A 16-bit mono WAV (1 s, 16 kHz) of a tone, and a 32-bit float one of `samples`.
function writeWav(file, samples, rate, float = false) {
  const bytes = float ? 4 : 2;
  const data = Buffer.alloc(samples.length * bytes);
  samples.forEach((v, i) => (float ? data.writeFloatLE(v, 4 * i) : data.writeInt16LE(Math.round(v * 32767), 2 * i)));
  const h = Buffer.alloc(44);
  h.write('RIFF', 0, 'latin1');
  h.writeUInt32LE(36 + data.length, 4);
  h.write('WAVEfmt ', 8, 'latin1');
  h.writeUInt32LE(16, 16);
  h.writeUInt16LE(float ? 3 : 1, 20);
  h.writeUInt16LE(1, 22);
  h.writeUInt32LE(rate, 24);
  h.writeUInt32LE(rate * bytes, 28);
  h.writeUInt16LE(bytes, 32);
  h.writeUInt16LE(8 * bytes, 34);
  h.write('data', 36, 'latin1');
  h.writeUInt32LE(data.length, 40);
  writeFileSync(file, Buffer.concat([h, data]));
  return file;
}
const tone = (n, rate, amp = 0.3) => Float32Array.from({ length: n }, (_, i) => amp * Math.sin((2 * Math.PI * 220 * i) / rate));

before(() => {
  tmp = tempDir();
  wav = writeWav(path.join(tmp.dir, 'tone.wav'), tone(16000, 16000), 16000);
  for (const h of hostile) writeFileSync(path.join(tmp.dir, `${h.name}.mpm`), h.bytes);
});
after(() => tmp.remove());

function synthCli(bin, model, extra = [], env = {}) {
  return spawnSync(bin, ['synth', model, wav, '--params', path.join(tmp.dir, 'p.csv'), ...extra],
                   { encoding: 'utf8', timeout: 60000, env: { ...process.env, ...env } });
}

test('every hostile model is refused natively with a message naming the field', () => {
  for (const h of hostile) {
    const r = synthCli(nativeBin(), path.join(tmp.dir, `${h.name}.mpm`));
    assert.equal(r.status, 1, `${h.name}: exit ${r.status} ${r.signal ?? ''} ${r.stderr}`);
    assert.ok(r.stderr.includes(h.field), `${h.name}: ${r.stderr}`);
  }
});

test('every hostile model is refused under AddressSanitizer + UBSan, with no report', (t) => {
  if (!existsSync(asanBin)) return t.skip(`no sanitizer build at ${asanBin} (tools/test.sh builds it)`);
  for (const h of hostile) {
    const r = synthCli(asanBin, path.join(tmp.dir, `${h.name}.mpm`), [], { ASAN_OPTIONS: 'detect_leaks=1', UBSAN_OPTIONS: 'halt_on_error=1:print_stacktrace=1' });
    assert.equal(r.status, 1, `${h.name}: exit ${r.status} ${r.signal ?? ''} ${r.stderr}`);
    assert.ok(r.stderr.includes(h.field), `${h.name}: ${r.stderr}`);
    assert.ok(!/AddressSanitizer|runtime error|LeakSanitizer/.test(r.stderr), `${h.name}: ${r.stderr}`);
  }
});

test('every hostile model is refused in WASM with a message naming the field', async () => {
  const { Model } = await core();
  for (const h of hostile) {
    const t0 = performance.now();
    assert.throws(() => new Model(h.bytes), (e) => e instanceof Error && e.message.includes(h.field), h.name);
    assert.ok(performance.now() - t0 < 2000, `${h.name} took ${performance.now() - t0} ms to refuse`);
    await assert.rejects(createSynthesizer({ model: h.bytes }), (e) => e.message.includes(h.field), h.name);
  }
});

test('mouthpiece info /dev/zero is refused at once', () => {
  const t0 = performance.now();
  const r = spawnSync(nativeBin(), ['info', '/dev/zero'], { encoding: 'utf8', timeout: 10000 });
  assert.equal(r.status, 1);
  assert.match(r.stderr, /not a mouthpiece file/);
  assert.ok(performance.now() - t0 < 5000);
});

test('output paths with a colon are files, never ffmpeg protocols', () => {
  const out = path.join(tmp.dir, 'concat:a.mp4');
  const r = spawnSync(nativeBin(), ['synth', modelPath, wav, '-o', out, '--iterations', '0'], { encoding: 'utf8', timeout: 120000, cwd: tmp.dir });
  assert.equal(r.status, 0, r.stderr);
  assert.ok(existsSync(out));
  const relative = spawnSync(nativeBin(), ['synth', modelPath, wav, '-o', 'x:y.mp4', '--iterations', '0'], { encoding: 'utf8', timeout: 120000, cwd: tmp.dir });
  assert.equal(relative.status, 0, relative.stderr);
  assert.ok(existsSync(path.join(tmp.dir, 'x:y.mp4')));
});

test('samples far outside [-1, 1] are refused with a message saying so', async () => {
  const loud = writeWav(path.join(tmp.dir, 'loud.wav'), tone(16000, 16000, 20000), 16000, true);
  const r = spawnSync(nativeBin(), ['synth', modelPath, loud, '--params', path.join(tmp.dir, 'p.csv')], { encoding: 'utf8' });
  assert.equal(r.status, 1);
  assert.match(r.stderr, /far outside \[-1, 1\]/);
  const synth = await createSynthesizer({ model: readFileSync(modelPath) });
  try {
    assert.throws(() => synth.synthesize(tone(16000, 16000, 1000), 16000), /far outside \[-1, 1\]/);
    assert.doesNotThrow(() => synth.synthesize(tone(16000, 16000, 1.5), 16000));  // a little clipping is fine
  } finally {
    synth.dispose();
  }
});

test('JS integer options are bounded', async () => {
  const synth = await createSynthesizer({ model: readFileSync(modelPath) });
  try {
    for (const iterations of [2 ** 31, MAX_ITERATIONS + 1, -1, 1.5])
      assert.throws(() => synth.synthesize(tone(8000, 16000), 16000, { iterations }), /iterations must be a whole number in 0\.\.1000/);
    // 0.1's stream options are refused, not silently ignored.
    assert.throws(() => synth.stream({ lookahead: 2 }), /stream: takes no options/);
  } finally {
    synth.dispose();
  }
});

test('streams dropped without dispose() free their memory when collected', async () => {
  setFlagsFromString('--expose-gc');
  const gc = runInNewContext('gc');
  const synth = await createSynthesizer({ model: readFileSync(modelPath) });
  const chunk = tone(4410, 44100);
  const cycle = async () => {
    for (let i = 0; i < 200; i++) synth.stream().push(chunk, 44100);  // never disposed
    gc();
    await new Promise((r) => setTimeout(r, 20));
    gc();
    await new Promise((r) => setTimeout(r, 20));
  };
  await cycle();
  const first = process.memoryUsage().arrayBuffers;
  for (let k = 0; k < 5; k++) await cycle();
  const grown = (process.memoryUsage().arrayBuffers - first) / 2 ** 20;
  // 1000 more streams held would be about 125 MiB of WASM memory.
  assert.ok(grown < 32, `WASM memory grew ${grown.toFixed(1)} MiB over 1000 undisposed streams`);
  synth.dispose();
});
