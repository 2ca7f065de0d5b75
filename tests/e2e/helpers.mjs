// Shared by the end-to-end tests: the demo server on a free port, headless
// Chromium, console-error collection, artifacts, the model file.
import { existsSync, mkdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';

import { chromium } from 'playwright-core';

import { startServer } from '../../tools/serve.mjs';
import { extractWav, gridS1, readWav, repoRoot } from '../js/helpers.mjs';

export { extractWav, gridS1, readWav, repoRoot, run, sharedDir, tempDir } from '../js/helpers.mjs';

// The shipped model, else the development one ($MOUTHPIECE_MODEL overrides both).
export function modelFile() {
  const candidates = [process.env.MOUTHPIECE_MODEL, path.join(repoRoot, 'models', 'grid-s1.mpm'), path.join(repoRoot, 'out', 'dev.mpm')];
  const found = candidates.find((f) => f && existsSync(f));
  if (!found) throw new Error('no model: set MOUTHPIECE_MODEL or put one at models/grid-s1.mpm');
  return found;
}

export const artifactsDir = path.join(repoRoot, 'tests', 'artifacts');
export function artifact(name) {
  mkdirSync(artifactsDir, { recursive: true });
  return path.join(artifactsDir, name);
}

export const serve = (options = {}) => startServer({ port: 0, model: modelFile(), ...options });

export function launch(args = [], options = {}) {
  return chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    args: ['--no-sandbox', '--disable-quic', '--autoplay-policy=no-user-gesture-required', ...args],
    ...options,
  });
}

// Console errors and uncaught exceptions of a page, as text.
export function collectErrors(page) {
  const errors = [];
  page.on('console', (m) => { if (m.type() === 'error') errors.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => errors.push(`pageerror: ${e.message}`));
  return errors;
}

// Pearson correlation of two equally long series.
export function pearson(a, b) {
  const n = a.length;
  const ma = a.reduce((s, v) => s + v, 0) / n, mb = b.reduce((s, v) => s + v, 0) / n;
  let sab = 0, saa = 0, sbb = 0;
  for (let i = 0; i < n; i++) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) ** 2;
    sbb += (b[i] - mb) ** 2;
  }
  return sab / Math.sqrt(saa * sbb);
}

// 16-bit mono WAV of `samples` in [-1, 1].
export function writeWav(file, samples, rate) {
  const data = Buffer.alloc(samples.length * 2);
  samples.forEach((v, i) => data.writeInt16LE(Math.max(-32768, Math.min(32767, Math.round(v * 32768))), 2 * i));
  const header = Buffer.alloc(44);
  header.write('RIFF', 0, 'latin1');
  header.writeUInt32LE(36 + data.length, 4);
  header.write('WAVEfmt ', 8, 'latin1');
  header.writeUInt32LE(16, 16);
  header.writeUInt16LE(1, 20);
  header.writeUInt16LE(1, 22);
  header.writeUInt32LE(rate, 24);
  header.writeUInt32LE(rate * 2, 28);
  header.writeUInt16LE(2, 32);
  header.writeUInt16LE(16, 34);
  header.write('data', 36, 'latin1');
  header.writeUInt32LE(data.length, 40);
  writeFileSync(file, Buffer.concat([header, data]));
}

// Held-out GRID sentences (models/splits/test.txt) for the fake microphone.
export const SPEECH_CLIPS = ['bbaz4n', 'bbws9s', 'bgauzp'];

// The clips' audio at 44.1 kHz mono, each followed by `gapSeconds` of
// silence, as a WAV in `dir`: { file, seconds }.
export function speechWithPauses(dir, { clips = SPEECH_CLIPS, gapSeconds = 1 } = {}) {
  const RATE = 44100;
  const parts = clips.map((id) => readWav(extractWav(gridS1(id), RATE, path.join(dir, `${id}.wav`))).samples);
  const gap = new Float32Array(gapSeconds * RATE);
  const all = parts.flatMap((p) => [p, gap]);
  const out = new Float32Array(all.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of all) {
    out.set(p, at);
    at += p.length;
  }
  const file = path.join(dir, 'speech-with-pauses.wav');
  writeWav(file, out, RATE);
  return { file, seconds: out.length / RATE };
}
