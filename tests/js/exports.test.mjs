// The package's exports map as Node applies it to a consumer (a package may
// import itself by name): every documented entry point resolves to its file
// and its types exist, the page modules that need no DOM import in Node, and
// internal modules stay private.
import assert from 'node:assert/strict';
import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { repoRoot } from './helpers.mjs';

const pkg = JSON.parse(readFileSync(path.join(repoRoot, 'package.json'), 'utf8'));
const file = (rel) => pathToFileURL(path.join(repoRoot, rel)).href;

test('the page modules resolve by short name and by their path in the package', () => {
  for (const name of ['element', 'talking-face', 'face-metrics', 'talkinghead']) {
    assert.equal(import.meta.resolve(`mouthpiece/${name}`), file(`web/${name}.mjs`));
    assert.equal(import.meta.resolve(`mouthpiece/web/${name}.mjs`), file(`web/${name}.mjs`));
  }
  assert.equal(import.meta.resolve('mouthpiece'), file('web/index.mjs'));
  assert.equal(import.meta.resolve('mouthpiece/models/grid-s1.mpm'), file('models/grid-s1.mpm'));
});

test('every target of the exports map exists, the entry points with their types', () => {
  for (const [entry, target] of Object.entries(pkg.exports)) {
    for (const t of typeof target === 'string' ? [target] : Object.values(target)) {
      assert.ok(existsSync(path.join(repoRoot, t)), `${entry}: ${t} exists`);
    }
  }
  for (const name of ['element', 'talking-face', 'face-metrics', 'talkinghead']) {
    for (const entry of [`./${name}`, `./web/${name}.mjs`]) assert.equal(pkg.exports[entry]?.types, `./web/${name}.d.ts`, entry);
  }
  assert.equal(pkg.exports['.'].types, './web/index.d.ts');
});

test('TalkingFace, FaceError and the face metrics import through the exports map', async () => {
  const { TalkingFace, FaceError } = await import('mouthpiece/talking-face');
  assert.equal(typeof TalkingFace, 'function');
  const error = new FaceError('model', 'no model');
  assert.equal(error.kind, 'model');
  assert.ok(error instanceof Error);
  const { mouthOpening } = await import('mouthpiece/web/face-metrics.mjs');
  // A face whose inner lips (61-63 over 67-65) are 10 px apart, eyes 40 px apart.
  const lm = new Float32Array(136);
  for (let i = 36; i <= 41; i++) lm[2 * i] = 0;
  for (let i = 42; i <= 47; i++) lm[2 * i] = 40;
  for (const i of [65, 66, 67]) lm[2 * i + 1] = 10;
  assert.ok(Math.abs(mouthOpening(lm) - 0.25) < 1e-6);
});

test('internal modules are not exported', async () => {
  for (const name of ['mouthpiece/web/worklet.mjs', 'mouthpiece/web/face-resources.mjs', 'mouthpiece/src/wasm/bindings.cpp']) {
    assert.throws(() => import.meta.resolve(name), { code: 'ERR_PACKAGE_PATH_NOT_EXPORTED' }, name);
  }
});
