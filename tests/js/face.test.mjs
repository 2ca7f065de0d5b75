// Another person's face in the package: a face file made natively (`mouthpiece
// face`) from a clip of a stranger; the WASM synthesiser drawing it gives the
// native `synth --face` numbers, its appearance is the face's (the photo's
// frame and background), the avatar channels are the model's own, and a bad
// face file is a clear Error.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { createSynthesizer } from '../../web/index.mjs';
import { assertClose, extractWav, modelPath, nativeBin, nativeSynthesis, readWav, run, sharedDir, tempDir } from './helpers.mjs';

const CLIP = path.join(sharedDir, 'data', 'grid-multi', 'lbax4n.mpg');  // a man the model never saw

let tmp, faceFile, wavFile, audio, plain, faced;
before(async () => {
  tmp = tempDir();
  faceFile = path.join(tmp.dir, 'lbax4n.mpf');
  run(nativeBin(), ['face', CLIP, '-o', faceFile]);
  wavFile = extractWav(CLIP, 16000, path.join(tmp.dir, 'lbax4n.wav'));
  audio = readWav(wavFile);
  const model = readFileSync(modelPath);
  [plain, faced] = await Promise.all([createSynthesizer({ model }), createSynthesizer({ model, face: readFileSync(faceFile) })]);
});
after(() => {
  plain?.dispose();
  faced?.dispose();
  tmp?.remove();
});

test('a face drawn in WASM gives the native synth --face numbers', () => {
  const out = faced.synthesize(audio.samples, audio.sampleRate);
  assertClose(out, nativeSynthesis(wavFile, ['--face', faceFile], path.join(tmp.dir, 'faced')), 'lbax4n with its face');
  // The same motion as the model's own face, other landmarks.
  const own = plain.synthesize(audio.samples, audio.sampleRate);
  assert.deepEqual(out.params, own.params);
  assert.notDeepEqual(out.landmarks, own.landmarks);
  assert.deepEqual(out.blendshapes, own.blendshapes);
});

test("the appearance is the face's: its photo's frame and background", () => {
  const a = faced.appearance(), own = plain.appearance();
  assert.equal(a.paramCount, own.paramCount);
  assert.equal(a.background.width, a.frameWidth);
  assert.equal(a.background.rgba.length, 4 * a.frameWidth * a.frameHeight);
  assert.notEqual(a.frameWidth, own.frameWidth);
  // The texture frame is the model's scaled up to the photo's resolution, never down.
  assert.ok(a.texture.width >= own.texture.width, `${a.texture.width} >= ${own.texture.width}`);
});

test('a bad face file is a clear Error', async () => {
  const bytes = readFileSync(faceFile);
  await assert.rejects(createSynthesizer({ model: readFileSync(modelPath), face: bytes.subarray(0, bytes.length >> 1) }),
    /face file: .*(truncated|shorter|payload)/i);
  await assert.rejects(createSynthesizer({ model: readFileSync(modelPath), face: readFileSync(modelPath) }), /face file: this is a 'mouthpiece-model' file, expected 'mouthpiece-face'/);
  await assert.rejects(createSynthesizer({ face: 42 }), /options\.face must be/);
});
