// The appearance object a GPU renderer draws from: reconstructing shape and
// texture from it on the CPU, as a shader would, must give the AAM's own
// shapeFromParams (the synthesised landmarks) and textureFromParams.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { createSynthesizer } from '../../web/index.mjs';
import { interiorBlend } from '../../web/renderer.mjs';
import { extractWav, gridS1, modelPath, readWav, tempDir } from './helpers.mjs';

let tmp, synth, app, frames;
before(async () => {
  tmp = tempDir();
  synth = await createSynthesizer({ model: readFileSync(modelPath) });
  app = synth.appearance();
  const { samples, sampleRate } = readWav(extractWav(gridS1('bbil4p'), 16000, path.join(tmp.dir, 'clip.wav')));
  frames = synth.synthesize(samples, sampleRate, { iterations: 5 });
});
after(() => {
  synth?.dispose();
  tmp?.remove();
});

const paramsOf = (t) => frames.params.subarray(t * app.paramCount, (t + 1) * app.paramCount);

test('the appearance object has the documented layout', () => {
  const { pointCount: L, paramCount: P, texture: tex } = app;
  assert.equal(L, synth.landmarkCount);
  assert.equal(P, synth.paramCount);
  assert.ok(app.frameWidth > 0 && app.frameHeight > 0);
  const typed = [
    [app.meanShape, Float32Array, 2 * L], [app.shapeBasis, Float32Array, 2 * L * P],
    [tex.texCoords, Float32Array, 2 * L], [tex.mean, Uint8Array, tex.width * tex.height * 4],
    [tex.basis, Int8Array, tex.width * tex.height * 4 * P], [tex.basisScale, Float32Array, P],
    [app.background.rgba, Uint8Array, app.background.width * app.background.height * 4],
  ];
  for (const [array, type, length] of typed) {
    assert.ok(array instanceof type, `${array.constructor.name} should be a ${type.name}`);
    assert.equal(array.length, length);
  }
  assert.ok(app.triangles instanceof Uint32Array && app.triangles.length % 3 === 0 && app.triangles.length > 0);
  assert.ok(app.triangles.every((i) => i < L), 'triangle indices name landmarks');
  assert.deepEqual([app.background.width, app.background.height], [app.frameWidth, app.frameHeight]);
  for (let i = 0; i < L; i++) {
    const [x, y] = [tex.texCoords[2 * i], tex.texCoords[2 * i + 1]];
    assert.ok(x >= -0.5 && x <= tex.width - 0.5 && y >= -0.5 && y <= tex.height - 0.5, `texCoord ${i} (${x}, ${y})`);
  }
  for (let i = 3; i < app.background.rgba.length; i += 4) assert.equal(app.background.rgba[i], 255);
  assert.ok(tex.basisScale.every((s) => s > 0 && Number.isFinite(s)));
});

test('meanShape + shapeBasis * params gives the synthesised landmarks', () => {
  const { pointCount: L, paramCount: P } = app;
  for (const t of [0, frames.frames >> 1, frames.frames - 1]) {
    const c = paramsOf(t);
    for (let r = 0; r < 2 * L; r++) {
      let v = app.meanShape[r];
      for (let p = 0; p < P; p++) v += app.shapeBasis[r * P + p] * c[p];
      const want = frames.landmarks[t * 2 * L + r];
      assert.ok(Math.abs(v - want) < 1e-3, `frame ${t}, coordinate ${r}: ${v} vs ${want}`);
    }
  }
});

test('mean + sum of params * basisScale * basis gives the AAM texture, alpha marking the mesh', () => {
  const { paramCount: P, texture: tex } = app;
  const plane = tex.width * tex.height * 4;
  for (const t of [0, frames.frames >> 1]) {
    const c = paramsOf(t);
    const weights = Float32Array.from(c, (v, p) => v * tex.basisScale[p]);
    const { rgb, pixels } = synth.textureFromParams(c);
    assert.equal(rgb.length, 3 * pixels.length);
    const inside = new Uint8Array(tex.width * tex.height);
    let worst = 0;
    pixels.forEach((raster, k) => {
      inside[raster] = 1;
      assert.equal(tex.mean[4 * raster + 3], 255, `alpha at texture pixel ${k}`);
      for (let ch = 0; ch < 3; ch++) {
        let v = tex.mean[4 * raster + ch];
        for (let p = 0; p < P; p++) v += weights[p] * tex.basis[p * plane + 4 * raster + ch];
        worst = Math.max(worst, Math.abs(v - rgb[3 * k + ch]));
      }
    });
    // The mean is rounded to 8 bits (0.5); the basis is the model's own 8-bit one.
    assert.ok(worst <= 0.5 + 1e-3, `frame ${t}: max |GPU-layout texture - textureFromParams| = ${worst}`);
    for (let raster = 0; raster < inside.length; raster++) {
      if (inside[raster]) continue;
      assert.equal(tex.mean[4 * raster + 3], 0, `alpha outside the mesh at ${raster}`);
    }
  }
  for (let p = 0; p < P; p++)
    for (let i = 3; i < plane; i += 4) if (tex.basis[p * plane + i] !== 0) assert.fail(`basis ${p} alpha at ${i} is not 0`);
});

test('the mouth interior: its layout, and the renderer chooses its exemplars as the core does', () => {
  const inner = app.interior;
  assert.ok(inner, 'the shipped model has a mouth interior');
  const { width: w, height: h, count: K } = inner;
  assert.equal(inner.exemplars.length, K * w * h * 4);
  assert.equal(inner.keys.length, K * 16);
  assert.equal(inner.texCoords.length, 16);
  assert.ok(inner.triangles.every((i) => i >= inner.firstPoint && i < inner.firstPoint + 8));
  for (let i = 3; i < inner.exemplars.length; i += 4) {
    const a = inner.exemplars[i];
    assert.ok(a === 0 || a === 255);
    if (a === 0) assert.equal(inner.exemplars[i - 1] + inner.exemplars[i - 2] + inner.exemplars[i - 3], 0);
  }
  let blended = 0;
  for (let t = 0; t < frames.frames; t += 3) {
    const landmarks = frames.landmarks.subarray(t * 2 * app.pointCount, (t + 1) * 2 * app.pointCount);
    const core = synth.interiorBlend(landmarks);
    const mine = interiorBlend(inner, landmarks);
    assert.deepEqual(Array.from(mine.index), Array.from(core.index), `frame ${t}`);
    mine.weight.forEach((v, j) => assert.ok(Math.abs(v - core.weight[j]) < 1e-5, `frame ${t}, weight ${j}: ${v} vs ${core.weight[j]}`));
    if (core.weight[1] > 0.05) blended++;
  }
  assert.ok(blended > 0, 'some frames blend more than one exemplar');
});
