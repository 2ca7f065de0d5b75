#!/usr/bin/env node
// Browser figures, measured in headless Chromium (software WebGL on the CPU:
// a real GPU is far faster at the rendering part):
//   - renderer frame time (texture pass + mesh, waited for with a 1-pixel
//     readPixels) at a few canvas sizes;
//   - synthesis cost per 40 ms frame inside the AudioWorklet, on a fake
//     microphone playing held-out GRID speech;
//   - the microphone-to-face latency budget: look-ahead, interpolation, the
//     worklet-to-page delivery margin (render quantum and message hop inside),
//     audio buffering, rendering; and how often the page had to wait for a frame.
//
//   node tools/bench/bench_browser.mjs [seconds of microphone, default 15]
// Uses models/grid-s1.mpm, else out/dev.mpm ($MOUTHPIECE_MODEL overrides).
import { launch, modelFile, serve, speechWithPauses, tempDir } from '../../tests/e2e/helpers.mjs';

const seconds = Number(process.argv[2] ?? 15);
const tmp = tempDir();
const speech = speechWithPauses(tmp.dir);
const server = await serve();
const browser = await launch(['--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream',
  `--use-file-for-fake-audio-capture=${speech.file}`]);

const percentile = (v, q) => [...v].sort((a, b) => a - b)[Math.min(v.length - 1, Math.floor(q * v.length))];
const median = (v) => percentile(v, 0.5);
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 1000 } });
  await page.goto(`${server.url}/web/demo/embed.html`);
  await page.evaluate(() => document.querySelector('mouthpiece-face').face.ready);

  // Renderer: draws of a changing face, each waited for.
  const renderer = await page.evaluate(async () => {
    const el = document.querySelector('mouthpiece-face');
    const { renderer, appearance: a } = el.face;
    const gl = renderer.gl;
    const params = new Float32Array(a.paramCount);
    const landmarks = Float32Array.from(a.meanShape);
    const pixel = new Uint8Array(4);
    const out = [];
    for (const [w, h] of [[360, 288], [720, 576], [1200, 960]]) {
      el.style.width = `${w}px`;
      el.style.height = `${h}px`;
      const times = [];
      for (let i = 0; i < 60; i++) {
        for (let p = 0; p < a.paramCount; p++) params[p] = Math.sin(i * 0.3 + p);
        const t0 = performance.now();
        renderer.draw(params, landmarks);
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
        times.push(performance.now() - t0);
      }
      out.push({ size: `${renderer.canvas.width}x${renderer.canvas.height}`, times: times.slice(10) });
    }
    return { version: renderer.webglVersion, paramCount: a.paramCount, texture: `${a.texture.width}x${a.texture.height}`, sizes: out };
  });
  console.log(`renderer (WebGL${renderer.version}, P = ${renderer.paramCount}, texture ${renderer.texture}), per frame incl. GPU wait:`);
  for (const s of renderer.sizes) console.log(`  ${s.size.padEnd(10)} median ${median(s.times).toFixed(2)} ms, best ${Math.min(...s.times).toFixed(2)} ms`);

  // Synthesis in the worklet and the latency budget, on the fake microphone.
  await page.goto(`${server.url}/web/demo/?autostart=mic`);
  // Measured after the first second (stream start-up).
  await page.waitForFunction(() => document.getElementById('face').face?.stats.frames > 25, null, { timeout: 60000 });
  const r = await page.evaluate(async (ms) => {
    const face = document.getElementById('face').face;
    let cost = 0, frames = 0;
    const perPost = [];  // ms of synthesiser time per frame, per message
    face.audio.node.port.addEventListener('message', ({ data }) => {
      if (data.type !== 'frames') return;
      cost += data.costMs;
      frames += data.frames.length;
      perPost.push(data.costMs / data.frames.length);
    });
    await new Promise((resolve) => setTimeout(resolve, ms));
    const { ctx } = face.audio;
    const late = face.stats.lateDraws / face.stats.draws;
    return {
      late,
      cost, frames, perPost, sampleRate: ctx.sampleRate, baseLatency: ctx.baseLatency,
      latency: face.latency, fps: face.stats.fps, renderMs: face.stats.renderMs,
    };
  }, seconds * 1000);
  console.log(`synthesis in the AudioWorklet (${r.sampleRate} Hz, ${seconds} s of speech with pauses): ` +
    `mean ${(r.cost / r.frames).toFixed(2)} ms per 40 ms frame over ${r.frames} frames ` +
    `(Date.now, 1 ms steps: per message 95th percentile ${percentile(r.perPost, 0.95).toFixed(0)} ms, max ${Math.max(...r.perPost).toFixed(0)} ms)`);
  console.log(`display: ${r.fps.toFixed(1)} fps, ${r.renderMs.toFixed(2)} ms CPU per draw call (live page); ` +
    `${(100 * r.late).toFixed(1)}% of draws waited for their next frame`);
  const frameMs = 1000 / 60;
  const budget = [
    ['look-ahead + back-constraint context (synthesiser latency)', r.latency.synthesisMs],
    ['interpolation (one frame in hand)', r.latency.interpolationMs],
    ['delivery margin (worklet to main thread)', r.latency.deliveryMs],
    ['audio graph buffering (AudioContext.baseLatency)', r.baseLatency * 1000],
    ['rendering (half a 60 Hz display frame on average + draw)', frameMs / 2 + r.renderMs],
  ];
  console.log('microphone-to-face latency budget:');
  for (const [what, ms] of budget) console.log(`  ${ms.toFixed(1).padStart(6)} ms  ${what}`);
  console.log(`  ${budget.reduce((s, [, ms]) => s + ms, 0).toFixed(1).padStart(6)} ms  total (before any capture latency of the device itself)`);
  console.log(`model: ${modelFile()}`);
} finally {
  await browser.close();
  await server.close();
  tmp.remove();
}
