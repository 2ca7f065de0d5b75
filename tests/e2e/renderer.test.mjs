// The WebGL renderer in headless Chromium on a synthetic appearance model
// (random mean, basis, background): the texture the GPU rebuilds must equal
// the CPU reconstruction, the canvas must show it warped onto the mesh over
// the background, on WebGL2 and on the WebGL1 path, and the drawing buffer
// must follow CSS size x devicePixelRatio. On the real model, the GPU's
// texture and mouth interior match the core's.
import assert from 'node:assert/strict';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { extractWav, gridS1, launch, readWav, serve, tempDir } from './helpers.mjs';

let server, browser;
before(async () => {
  server = await serve();
  browser = await launch();
});
after(async () => {
  await browser?.close();
  await server?.close();
});

// Runs in the page: builds the synthetic model, draws one face, returns the
// largest differences found. The mesh is a fan of 4 triangles over the
// rectangle [2, 37] x [2, 27] of a 40 x 30 texture, drawn at the same place in
// a 40 x 30 frame, so each canvas pixel inside it is exactly one texel.
async function drawSynthetic({ origin, maxWebGL, paramCount }) {
  const { FaceRenderer, reconstructTexture } = await import(`${origin}/web/renderer.mjs`);
  let seed = 12345;
  const random = () => ((seed = (seed * 1103515245 + 12345) % 2147483648) / 2147483648);
  const w = 40, h = 30, n = w * h, P = paramCount;
  const texCoords = new Float32Array([2, 2, 37, 2, 37, 27, 2, 27, 20, 15]);
  const isInside = (x, y) => x >= 2 && x <= 37 && y >= 2 && y <= 27;
  const mean = new Uint8Array(n * 4), basis = new Int8Array(n * 4 * P);
  for (let i = 0; i < n; i++) {
    for (let c = 0; c < 3; c++) mean[4 * i + c] = 30 + Math.floor(random() * 196);
    mean[4 * i + 3] = isInside(i % w, Math.floor(i / w)) ? 255 : 0;
  }
  // Small basis values with large weights, so a bias of one level in the
  // basis decoding moves the result by several levels.
  for (let i = 0; i < basis.length; i++) basis[i] = Math.floor(random() * 41) - 20;
  const rgba = new Uint8Array(n * 4).map((_, i) => (i % 4 === 3 ? 255 : Math.floor(random() * 256)));
  const appearance = {
    frameWidth: w, frameHeight: h, pointCount: 5, paramCount: P,
    triangles: new Uint32Array([0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4]),
    texture: { width: w, height: h, texCoords, mean, basis, basisScale: Float32Array.from({ length: P }, () => 0.3 + 0.7 * random()) },
    background: { width: w, height: h, rgba },
  };
  const params = Float32Array.from({ length: P }, () => 4 * random() - 2);
  const canvas = document.createElement('canvas');
  canvas.style.cssText = `width:${w}px;height:${h}px;display:block`;
  document.body.append(canvas);
  const renderer = new FaceRenderer(canvas, appearance, { maxWebGL });
  renderer.draw(params, texCoords);
  const gpu = renderer.readTexture();
  const { pixels } = renderer.readCanvas();
  const cpu = reconstructTexture(appearance, params);
  let texture = 0, face = 0, background = 0, clamped = 0;
  for (let i = 0; i < n * 4; i++) texture = Math.max(texture, Math.abs(gpu[i] - cpu[i]));
  for (let y = 0; y < h; y++) {
    for (let x = 0; x < w; x++) {
      const i = 4 * (y * w + x);
      for (let c = 0; c < 3; c++) {
        if (cpu[i + c] === 0 || cpu[i + c] === 255) clamped++;
        // Away from the mesh border, where pixels are partly covered.
        if (x >= 3 && x <= 36 && y >= 3 && y <= 26) face = Math.max(face, Math.abs(pixels[i + c] - cpu[i + c]));
        if (!(x >= 1 && x <= 38 && y >= 1 && y <= 28)) background = Math.max(background, Math.abs(pixels[i + c] - rgba[i + c]));
      }
    }
  }
  const result = { version: renderer.webglVersion, texture, face, background, clamped, size: [canvas.width, canvas.height] };
  renderer.dispose();
  canvas.remove();
  return result;
}

for (const maxWebGL of [2, 1]) {
  test(`WebGL${maxWebGL}: GPU texture = CPU reconstruction, warped onto the mesh over the background`, async () => {
    const page = await browser.newPage();
    await page.goto(`${server.url}/web/demo/embed.html`);
    const r = await page.evaluate(drawSynthetic, { origin: server.url, maxWebGL, paramCount: 7 });
    assert.equal(r.version, maxWebGL);
    assert.deepEqual(r.size, [40, 30]);
    assert.ok(r.texture <= 1, `texture pass differs from the CPU by ${r.texture} levels`);
    assert.ok(r.face <= 1, `face pixels differ from the texture by ${r.face} levels`);
    assert.ok(r.background <= 1, `background pixels differ by ${r.background} levels`);
    assert.ok(r.clamped > 0, 'the random model exercises clamping');
    await page.close();
  });
}

test('the drawing buffer is CSS size x devicePixelRatio, the face keeps its aspect ratio', async () => {
  const context = await browser.newContext({ deviceScaleFactor: 2 });
  const page = await context.newPage();
  await page.goto(`${server.url}/web/demo/embed.html`);
  const r = await page.evaluate(async (origin) => {
    const { fitViewport } = await import(`${origin}/web/renderer.mjs`);
    const { FaceRenderer } = await import(`${origin}/web/renderer.mjs`);
    const canvas = document.createElement('canvas');
    canvas.style.cssText = 'width:300px;height:100px;display:block';
    document.body.append(canvas);
    const one = new Uint8Array([255, 255, 255, 255]);
    const renderer = new FaceRenderer(canvas, {
      frameWidth: 360, frameHeight: 288, pointCount: 3, paramCount: 1, triangles: new Uint32Array([0, 1, 2]),
      texture: { width: 1, height: 1, texCoords: new Float32Array(6), mean: one, basis: new Int8Array(4), basisScale: new Float32Array(1) },
      background: { width: 1, height: 1, rgba: one },
    });
    const vp = renderer.draw(new Float32Array(1), new Float32Array(6));
    return { size: [canvas.width, canvas.height], vp, expected: fitViewport(600, 200, 360, 288) };
  }, server.url);
  assert.deepEqual(r.size, [600, 200]);
  assert.deepEqual(r.vp, r.expected);
  assert.equal(r.vp.height, 200);
  assert.ok(Math.abs(r.vp.width / r.vp.height - 360 / 288) < 0.01, `aspect ${r.vp.width}/${r.vp.height}`);
  await context.close();
});

// Runs `fn` in a page with the origin and the PCM of a held-out GRID clip (16 kHz).
async function inPageWithClip(fn) {
  const tmp = tempDir();
  try {
    const pcm = readWav(extractWav(gridS1('bbaz4n'), 16000, path.join(tmp.dir, 'clip.wav'))).samples;
    const page = await browser.newPage();
    await page.goto(`${server.url}/web/demo/embed.html`);
    try {
      return await page.evaluate(fn, [server.url, Array.from(pcm)]);
    } finally {
      await page.close();
    }
  } finally {
    tmp.remove();
  }
}

// The real model: the GPU's texture for synthesised parameters against the
// core's own CPU texture (AamModel::textureFromParams through the bindings).
test('real model: GPU texture = the core\'s textureFromParams for synthesised frames', async () => {
  const r = await inPageWithClip(async ([origin, samples]) => {
    const { createSynthesizer } = await import(`${origin}/web/index.mjs`);
    const { FaceRenderer } = await import(`${origin}/web/renderer.mjs`);
    const synth = await createSynthesizer({ model: `${origin}/models/grid-s1.mpm` });
    const a = synth.appearance();
    const out = synth.synthesize(Float32Array.from(samples), 16000);
    const canvas = document.createElement('canvas');
    canvas.style.cssText = 'width:360px;height:288px;display:block';
    document.body.append(canvas);
    const renderer = new FaceRenderer(canvas, a);
    const P = a.paramCount, L = 2 * a.pointCount;
    let worst = 0, inside = 0;
    for (const f of [10, 35, 60]) {
      const params = out.params.subarray(f * P, (f + 1) * P);
      renderer.draw(params, out.landmarks.subarray(f * L, (f + 1) * L));
      const gpu = renderer.readTexture();
      const { rgb, pixels } = synth.textureFromParams(params);  // RGB at raster index pixels[k]
      pixels.forEach((raster, k) => {
        inside++;
        for (let c = 0; c < 3; c++) {
          const want = Math.round(Math.min(255, Math.max(0, rgb[3 * k + c])));
          worst = Math.max(worst, Math.abs(gpu[4 * raster + c] - want));
        }
      });
    }
    synth.dispose();
    return { worst, inside };
  });
  assert.ok(r.inside > 1000, `${r.inside} texels inside the mesh`);
  assert.ok(r.worst <= 1, `GPU texture differs from the core's by ${r.worst} levels`);
});

test('real model: the mouth interior is the core\'s choice of exemplars, drawn only between the inner lips', async () => {
  const r = await inPageWithClip(async ([origin, samples]) => {
    const { createSynthesizer } = await import(`${origin}/web/index.mjs`);
    const { FaceRenderer } = await import(`${origin}/web/renderer.mjs`);
    const synth = await createSynthesizer({ model: `${origin}/models/grid-s1.mpm` });
    const a = synth.appearance();
    const inner = a.interior;
    const out = synth.synthesize(Float32Array.from(samples), 16000);
    const P = a.paramCount, L = 2 * a.pointCount;
    // The frame whose inner lips part most (62 over 66).
    let f = 0;
    const gap = (t) => out.landmarks[t * L + 2 * 66 + 1] - out.landmarks[t * L + 2 * 62 + 1];
    for (let t = 0; t < out.frames; t++) if (gap(t) > gap(f)) f = t;
    const params = out.params.subarray(f * P, (f + 1) * P), landmarks = out.landmarks.subarray(f * L, (f + 1) * L);
    const draw = (appearance) => {
      const canvas = document.createElement('canvas');
      canvas.style.cssText = `width:${a.frameWidth}px;height:${a.frameHeight}px;display:block`;
      document.body.append(canvas);
      const renderer = new FaceRenderer(canvas, appearance);
      renderer.draw(params, landmarks);
      return { interior: renderer.readInterior(), canvas: renderer.readCanvas() };
    };
    const withInterior = draw(a), without = draw({ ...a, interior: undefined });
    // The GPU's blend against the core's choice of exemplars and weights.
    const { index, weight } = synth.interiorBlend(landmarks);
    const n = inner.width * inner.height;
    let worst = 0, texels = 0;
    for (let i = 0; i < n; i++) {
      if (inner.exemplars[4 * i + 3] === 0) continue;
      texels++;
      for (let c = 0; c < 3; c++) {
        let v = 0;
        index.forEach((k, j) => { v += weight[j] * inner.exemplars[(k * n + i) * 4 + c]; });
        worst = Math.max(worst, Math.abs(withInterior.interior[4 * i + c] - Math.min(255, Math.round(v * inner.gain))));
      }
    }
    // Canvas pixels that changed, and how far outside the inner lips' box.
    const xs = [], ys = [];
    for (let p = 60; p < 68; p++) xs.push(landmarks[2 * p]), ys.push(landmarks[2 * p + 1]);
    const box = [Math.min(...xs), Math.max(...xs), Math.min(...ys), Math.max(...ys)];
    const { width, pixels } = withInterior.canvas;
    let changed = 0, outside = 0;
    for (let i = 0; i < pixels.length; i += 4) {
      if (Math.max(...[0, 1, 2].map((c) => Math.abs(pixels[i + c] - without.canvas.pixels[i + c]))) <= 1) continue;
      changed++;
      const x = (i / 4) % width, y = Math.floor(i / 4 / width);
      if (x < box[0] - 1 || x > box[1] + 1 || y < box[2] - 1 || y > box[3] + 1) outside++;
    }
    synth.dispose();
    return { worst, texels, changed, outside, gap: gap(f) };
  });
  assert.ok(r.texels > 500, `${r.texels} interior texels`);
  assert.ok(r.worst <= 1, `the GPU's interior differs from the core's blend by ${r.worst} levels`);
  assert.ok(r.changed > 20, `the interior changed ${r.changed} canvas pixels (inner lips ${r.gap} px apart)`);
  assert.equal(r.outside, 0, `${r.outside} changed pixels outside the inner lips`);
});

test('a lost WebGL context is rebuilt when restored', async () => {
  const page = await browser.newPage();
  await page.goto(`${server.url}/web/demo/embed.html`);
  const r = await page.evaluate(async () => {
    const el = document.querySelector('mouthpiece-face');
    await el.face.ready;
    const { renderer, appearance: a } = el.face;
    const params = new Float32Array(a.paramCount);
    const before = renderer.draw(params, a.meanShape) && renderer.readTexture();
    const lose = renderer.gl.getExtension('WEBGL_lose_context');
    lose.loseContext();
    await new Promise((resolve) => setTimeout(resolve, 100));
    const whileLost = renderer.draw(params, a.meanShape);
    lose.restoreContext();
    await new Promise((resolve) => renderer.canvas.addEventListener('webglcontextrestored', resolve, { once: true }));
    renderer.draw(params, a.meanShape);
    const after = renderer.readTexture();
    return { whileLost, same: before.every((v, i) => v === after[i]), nonzero: after.some((v) => v > 0) };
  });
  assert.equal(r.whileLost, null);
  assert.ok(r.nonzero && r.same, 'the restored renderer draws the same texture');
  await page.close();
});
