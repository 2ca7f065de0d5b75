// Shared by the node --test files: where things are, the WASM core, the
// native CLI, ffmpeg, and small WAV / CSV readers.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { loadCore } from '../../web/mouthpiece-core.mjs';

export const repoRoot = fileURLToPath(new URL('../..', import.meta.url));

// ../shared beside the repository, or $MOUTHPIECE_SHARED.
export const sharedDir = process.env.MOUTHPIECE_SHARED ?? path.join(repoRoot, '..', 'shared');
export const gridS1 = (id) => path.join(sharedDir, 'data', 'grid-s1', 'video', `${id}.mpg`);

// The model the tests synthesise with: the shipped one, or $MOUTHPIECE_MODEL
// (a path, relative to the repository root or absolute) while developing.
export const modelPath = path.resolve(repoRoot, process.env.MOUTHPIECE_MODEL ?? path.join('models', 'grid-s1.mpm'));

let corePromise;
// One instance of the WASM core per test file.
export function core() {
  corePromise ??= loadCore();
  return corePromise;
}

// The native `mouthpiece` command ($MOUTHPIECE_BIN, default the build/native
// one). A missing binary is a failure, not a skip: the build comes first.
export function nativeBin() {
  const bin = process.env.MOUTHPIECE_BIN ?? path.join(repoRoot, 'build', 'native', 'src', 'cli', 'mouthpiece');
  if (!existsSync(bin)) throw new Error(`native mouthpiece binary not found at ${bin}: build it first (tools/build.sh native) or set MOUTHPIECE_BIN`);
  return bin;
}

// Runs a command, returning stdout; a failure throws with its stderr.
export function run(cmd, args) {
  try {
    return execFileSync(cmd, args, { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
  } catch (e) {
    throw new Error(`${cmd} ${args.join(' ')} failed: ${e.stderr || e.message}`);
  }
}

// A fresh temporary directory and a function that removes it.
export function tempDir() {
  const dir = mkdtempSync(path.join(tmpdir(), 'mouthpiece-js-'));
  return { dir, remove: () => rmSync(dir, { recursive: true, force: true }) };
}

// The audio of a video as a mono 16-bit WAV at `rate` Hz.
export function extractWav(video, rate, out) {
  run('ffmpeg', ['-v', 'error', '-y', '-i', video, '-vn', '-ac', '1', '-ar', String(rate), '-c:a', 'pcm_s16le', out]);
  return out;
}

// Mono WAV (16-bit integer or 32-bit float PCM) -> { sampleRate, samples }
// with samples in [-1, 1) (int16 / 32768, as libsndfile scales them).
export function readWav(file) {
  const b = readFileSync(file);
  const fail = (why) => { throw new Error(`${file}: ${why}`); };
  if (b.toString('latin1', 0, 4) !== 'RIFF' || b.toString('latin1', 8, 12) !== 'WAVE') fail('not a RIFF/WAVE file');
  let fmt;
  for (let pos = 12; pos + 8 <= b.length;) {
    const id = b.toString('latin1', pos, pos + 4);
    const size = b.readUInt32LE(pos + 4);
    const body = pos + 8;
    if (id === 'fmt ') {
      fmt = { format: b.readUInt16LE(body), channels: b.readUInt16LE(body + 2),
               sampleRate: b.readUInt32LE(body + 4), bits: b.readUInt16LE(body + 14) };
    } else if (id === 'data') {
      if (!fmt) fail('data chunk before fmt chunk');
      if (fmt.channels !== 1) fail(`${fmt.channels} channels, expected mono`);
      const data = b.subarray(body, Math.min(body + size, b.length));
      let samples;
      if (fmt.format === 1 && fmt.bits === 16) {
        samples = Float32Array.from({ length: data.length >> 1 }, (_, i) => data.readInt16LE(2 * i) / 32768);
      } else if (fmt.format === 3 && fmt.bits === 32) {
        samples = Float32Array.from({ length: data.length >> 2 }, (_, i) => data.readFloatLE(4 * i));
      } else {
        fail(`unsupported sample format ${fmt.format}/${fmt.bits}-bit`);
      }
      return { sampleRate: fmt.sampleRate, samples };
    }
    pos = body + size + (size & 1);
  }
  return fail('no data chunk');
}

// CSV with a header row -> { header, rows } (rows of the fields as text).
export function readCsv(file) {
  const lines = readFileSync(file, 'utf8').split('\n').filter((l) => l.trim() !== '');
  return { header: lines[0].split(','), rows: lines.slice(1).map((l) => l.split(',')) };
}

// Half a unit in the last printed digit of a decimal number ("12.3457" ->
// 5e-5, "1.5e-05" -> 5e-7): how far the printed text may be from the value.
export function printRounding(text) {
  const m = /^[-+]?\d*(?:\.(\d*))?(?:e([-+]?\d+))?$/i.exec(text.trim());
  if (!m) throw new Error(`not a decimal number: '${text}'`);
  return 0.5 * 10 ** (Number(m[2] ?? 0) - (m[1] ?? '').length);
}

// Largest |a[i] - b[i]| - slack[i] (slack defaults to 0) of equally long arrays.
export function maxAbsDiff(a, b, slack = null) {
  if (a.length !== b.length) throw new Error(`length mismatch: ${a.length} vs ${b.length}`);
  let m = 0;
  for (let i = 0; i < a.length; i++) m = Math.max(m, Math.abs(a[i] - b[i]) - (slack ? slack[i] : 0));
  return m;
}

// The native `mouthpiece synth` of an audio file (extra CLI `args`, e.g.
// --face F.mpf), its CSVs written next to `prefix`: { frames, params,
// landmarks } as flat Float64Arrays (rows without the frame column) and the
// print rounding of each value.
export function nativeSynthesis(audioFile, args, prefix) {
  const params = `${prefix}-params.csv`, landmarks = `${prefix}-lm.csv`;
  run(nativeBin(), ['synth', modelPath, audioFile, '--params', params, '--landmarks', landmarks, ...args]);
  const flat = (file) => {
    const { rows } = readCsv(file);
    const fields = rows.flatMap((r) => r.slice(1));
    return { frames: rows.length, data: Float64Array.from(fields, Number), rounding: Float64Array.from(fields, printRounding) };
  };
  const p = flat(params), l = flat(landmarks);
  assert.equal(p.frames, l.frames);
  return { frames: p.frames, params: p.data, landmarks: l.data, paramsRounding: p.rounding, landmarksRounding: l.rounding };
}

export const LANDMARK_TOL = 0.01;  // px
// Parameters, as a fraction of each parameter's largest magnitude in the clip.
// Not absolute: they reach several hundred (texture units), where one float32
// step is 6e-5, and the float32 audio front end rounds differently natively
// (SSE2) and in WASM (SIMD128); seen: 1e-5, and 2e-5 px on the landmarks.
const PARAM_TOL = 1e-4;

// A WASM synthesis result against nativeSynthesis's, beyond the CSV's own
// print rounding (the CLI prints 7 significant digits).
export function assertClose(wasm, native, what) {
  assert.equal(wasm.frames, native.frames, `${what}: frame count`);
  const dl = maxAbsDiff(wasm.landmarks, native.landmarks, native.landmarksRounding);
  assert.ok(dl < LANDMARK_TOL, `${what}: max landmark difference ${dl} px`);
  const P = wasm.params.length / wasm.frames;
  const scale = new Float64Array(P);
  native.params.forEach((v, i) => { scale[i % P] = Math.max(scale[i % P], Math.abs(v)); });
  let dp = 0;
  native.params.forEach((v, i) => {
    dp = Math.max(dp, (Math.abs(wasm.params[i] - v) - native.paramsRounding[i]) / scale[i % P]);
  });
  assert.ok(dp < PARAM_TOL, `${what}: max parameter difference ${dp} of the parameter's magnitude`);
}
