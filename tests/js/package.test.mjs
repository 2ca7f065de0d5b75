// `npm pack` must give a tarball that installs into an empty project without
// the repository and works there: import 'mouthpiece', the bundled model by
// default, synthesis of a GRID clip identical to the repository's.
import assert from 'node:assert/strict';
import { copyFileSync, existsSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';
import { pathToFileURL } from 'node:url';

import { createSynthesizer } from '../../web/index.mjs';
import { extractWav, gridS1, modelPath, readWav, repoRoot, run, tempDir } from './helpers.mjs';

const DEFAULT_MODEL = path.join('models', 'grid-s1.mpm');

let tmp, tarball, project;
before(() => {
  tmp = tempDir();
  const packed = JSON.parse(run('npm', ['pack', '--json', '--pack-destination', tmp.dir, repoRoot]));
  tarball = { file: path.join(tmp.dir, packed[0].filename), entries: packed[0].files.map((f) => f.path) };
  project = path.join(tmp.dir, 'app');
  run('mkdir', [project]);
  writeFileSync(path.join(project, 'package.json'), JSON.stringify({ name: 'app', version: '1.0.0', type: 'module', private: true }));
  run('npm', ['install', '--offline', '--no-audit', '--no-fund', '--prefix', project, tarball.file]);
});
after(() => tmp?.remove());

test('the tarball holds the module, its types, the WASM and the model, and nothing of the sources', () => {
  for (const f of ['package.json', 'LICENSE', 'web/index.mjs', 'web/index.d.ts', 'web/mouthpiece-core.mjs',
                   'web/element.mjs', 'web/element.d.ts', 'web/talking-face.mjs', 'web/talking-face.d.ts',
                   'web/face-metrics.mjs', 'web/face-metrics.d.ts', 'web/face-resources.mjs', 'web/worklet.mjs',
                   'web/dist/mouthpiece.mjs', 'web/dist/mouthpiece.wasm', 'models/README.md']) {
    assert.ok(tarball.entries.includes(f), `${f} is in the tarball`);
  }
  // Until the shipped model is committed, $MOUTHPIECE_MODEL stands in for it (see below).
  if (!process.env.MOUTHPIECE_MODEL) assert.ok(tarball.entries.includes(DEFAULT_MODEL), `${DEFAULT_MODEL} is in the tarball`);
  assert.ok(!tarball.entries.some((f) => /^(src|tests|tools|build)\//.test(f)), `no sources: ${tarball.entries}`);
});

test('an installed project resolves the page modules through the exports map', () => {
  const script = path.join(project, 'resolve.mjs');
  writeFileSync(script, `
    const names = ['mouthpiece/element', 'mouthpiece/web/element.mjs', 'mouthpiece/talking-face', 'mouthpiece/face-metrics'];
    const { mouthOpening } = await import('mouthpiece/face-metrics');
    console.log(JSON.stringify({ resolved: names.map((n) => import.meta.resolve(n)), metrics: typeof mouthOpening }));
  `);
  const { resolved, metrics } = JSON.parse(run('node', [script]));
  const installed = pathToFileURL(path.join(project, 'node_modules', 'mouthpiece')).href;
  assert.deepEqual(resolved, ['element', 'element', 'talking-face', 'face-metrics'].map((m) => `${installed}/web/${m}.mjs`));
  assert.equal(metrics, 'function');
});

test('the installed package synthesises a GRID clip with its bundled model, as the repository does', async () => {
  const installed = path.join(project, 'node_modules', 'mouthpiece');
  if (process.env.MOUTHPIECE_MODEL && !existsSync(path.join(installed, DEFAULT_MODEL)))
    copyFileSync(modelPath, path.join(installed, DEFAULT_MODEL));
  const wav = extractWav(gridS1('bbws9s'), 16000, path.join(tmp.dir, 'clip.wav'));
  const script = path.join(project, 'main.mjs');
  writeFileSync(script, `
    import { readFileSync } from 'node:fs';
    import { createSynthesizer } from 'mouthpiece';
    const samples = new Float32Array(JSON.parse(readFileSync(process.argv[2], 'utf8')));
    const synth = await createSynthesizer();
    const out = synth.synthesize(samples, 16000, { iterations: 5 });
    console.log(JSON.stringify({ frames: out.frames, fps: out.fps, landmarks: Array.from(out.landmarks) }));
    synth.dispose();
  `);
  const samplesFile = path.join(tmp.dir, 'samples.json');
  const { samples } = readWav(wav);
  writeFileSync(samplesFile, JSON.stringify(Array.from(samples)));
  const got = JSON.parse(run('node', [script, samplesFile]));

  const synth = await createSynthesizer({ model: readFileSync(modelPath) });
  const want = synth.synthesize(samples, 16000, { iterations: 5 });
  synth.dispose();
  assert.equal(got.fps, 25);
  assert.equal(got.frames, want.frames);
  assert.deepEqual(Float32Array.from(got.landmarks), want.landmarks);
});
