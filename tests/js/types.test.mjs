// The package's types as a TypeScript consumer sees them: tests/types/consumer.ts
// (the element, TalkingFace, the face metrics and the synthesiser, imported by
// package name) must type-check under `tsc --noEmit --strict`, its
// @ts-expect-error lines included.
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { test } from 'node:test';

import { repoRoot } from './helpers.mjs';

test('a TypeScript page importing the element and TalkingFace type-checks', () => {
  const tsc = path.join(repoRoot, 'node_modules', '.bin', 'tsc');
  const r = spawnSync(tsc, ['--noEmit', '-p', path.join(repoRoot, 'tests', 'types')], { encoding: 'utf8' });
  assert.equal(r.error, undefined, `tsc could not run: ${r.error?.message} (npm ci installs it)`);
  assert.equal(r.status, 0, `tsc reported:\n${r.stdout}${r.stderr}`);
});
