// Shared by the end-to-end tests: the demo server on a free port, headless
// Chromium, console-error collection, artifacts, the model file.
import { existsSync, mkdirSync } from 'node:fs';
import path from 'node:path';

import { chromium } from 'playwright-core';

import { startServer } from '../../tools/serve.mjs';
import { repoRoot } from '../js/helpers.mjs';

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
