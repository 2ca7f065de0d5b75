// The demo page in headless Chromium, driven by a fake microphone playing
// held-out GRID sentences with pauses between them (?autostart=mic): the face
// must open its mouth in words and close it in pauses, the canvas must change
// in the mouth region, nothing may log an error; and a refused microphone, no
// WebGL and a missing model must each show a plain-language message.
import assert from 'node:assert/strict';
import { writeFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import { fitViewport } from '../../web/renderer.mjs';
import { mouthBox, mouthOpening } from '../../web/face-metrics.mjs';
import { artifact, collectErrors, launch, pearson, serve, speechWithPauses, tempDir } from './helpers.mjs';

const MAX_LAG_SECONDS = 0.28;  // within the 300 ms allowed

// Records every `frame` event of the page (capture phase on window sees the element's events).
function recordFrames() {
  window.__frames = [];
  window.addEventListener('frame', (e) => {
    const { index, time, landmarks, variance, level } = e.detail;
    window.__frames.push({ index, time, level, variance, landmarks: Array.from(landmarks) });
  }, true);
}

let server, tmp, speech;
before(async () => {
  tmp = tempDir();
  speech = speechWithPauses(tmp.dir);
  server = await serve();
});
after(async () => {
  await server?.close();
  tmp?.remove();
});

// The RGB inside `box` (CSS pixels of the element) of each PNG screenshot,
// compared in the page: { level } of the first (mean value) and the largest
// mean absolute difference between any two, with the pair.
async function regionStats(page, shots, box) {
  return page.evaluate(async ([images, r]) => {
    const region = async (base64) => {
      const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${base64}`)).blob());
      const c = new OffscreenCanvas(bitmap.width, bitmap.height).getContext('2d');
      c.drawImage(bitmap, 0, 0);
      const rgba = c.getImageData(Math.round(r.x0), Math.round(r.y0), Math.round(r.x1 - r.x0), Math.round(r.y1 - r.y0)).data;
      return rgba.filter((_, i) => i % 4 !== 3);
    };
    const regions = await Promise.all(images.map(region));
    const level = regions[0].reduce((s, v) => s + v, 0) / regions[0].length;
    let change = 0, pair = [0, 0];
    for (let i = 0; i < regions.length; i++) {
      for (let j = i + 1; j < regions.length; j++) {
        let sum = 0;
        for (let k = 0; k < regions[i].length; k++) sum += Math.abs(regions[i][k] - regions[j][k]);
        if (sum / regions[i].length > change) { change = sum / regions[i].length; pair = [i, j]; }
      }
    }
    return { level, change, pair };
  }, [shots.map((s) => s.toString('base64')), box]);
}

test('microphone: the mouth follows the speech (opens in words, closes in pauses) and the canvas changes there', async () => {
  const browser = await launch(['--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream',
    `--use-file-for-fake-audio-capture=${speech.file}`]);
  try {
    const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
    const errors = collectErrors(page);
    await page.addInitScript(recordFrames);
    await page.goto(`${server.url}/web/demo/?autostart=mic`);
    const face = page.locator('#face');

    const fps = await page.evaluate(async () => {
      const { face } = document.getElementById('face');
      await face.ready;
      return face.fps;
    });
    // A full loop of the fake microphone's file plus margin.
    const wanted = Math.ceil((speech.seconds + 2) * fps);
    const shots = [];
    await page.waitForFunction(() => window.__frames.length > 0, null, { timeout: 60000 });
    while ((await page.evaluate(() => window.__frames.length)) < wanted) {
      shots.push(await face.screenshot());
      await page.waitForTimeout(300);
      if (shots.length > 400) throw new Error('the frames stopped coming');
    }
    await page.screenshot({ path: artifact('demo-mic-page.png') });
    const frames = await page.evaluate(() => window.__frames);
    writeFileSync(artifact('demo-mic-frames.json'), JSON.stringify(frames));

    // Frames are consecutive and on the synthesiser's clock.
    frames.forEach((f, i) => {
      assert.equal(f.index, frames[0].index + i);
      assert.ok(Math.abs(f.time - f.index / fps) < 1e-9);
    });
    // Skip the first second (the synthesiser's normalisation settling).
    const used = frames.slice(fps);
    const opening = used.map((f) => mouthOpening(f.landmarks));
    const level = used.map((f) => f.level);
    const peak = Math.max(...level);
    assert.ok(peak > 0.01, `the microphone delivered speech (peak RMS ${peak})`);
    // The envelope: RMS per frame in dB (floor -60 dBFS), as loudness is heard.
    // (Linear RMS correlates less, ~0.46 on this run's data: a few loud vowels dominate it.)
    const envelope = level.map((v) => Math.max(-60, 20 * Math.log10(v)));

    let best = { r: -Infinity, lag: 0 };
    const maxLag = Math.round(MAX_LAG_SECONDS * fps);
    for (let lag = -maxLag; lag <= maxLag; lag++) {
      // Positive lag: the mouth moves `lag` frames after the sound.
      const a = [], b = [];
      for (let i = 0; i < used.length; i++) {
        const j = i + lag;
        if (j >= 0 && j < used.length) { a.push(envelope[i]); b.push(opening[j]); }
      }
      const r = pearson(a, b);
      if (r > best.r) best = { r, lag };
    }
    console.log(`mouth opening vs audio envelope: r = ${best.r.toFixed(3)} at lag ${(1000 * best.lag / fps).toFixed(0)} ms over ${used.length} frames`);
    assert.ok(best.r >= 0.5, `Pearson r of mouth opening and audio envelope ${best.r.toFixed(3)} < 0.5`);

    const speaking = opening.filter((_, i) => level[i] > 0.25 * peak);
    const silent = opening.filter((_, i) => level[i] < 0.02 * peak);
    const mean = (v) => v.reduce((s, x) => s + x, 0) / v.length;
    assert.ok(silent.length > fps, `pauses were heard (${silent.length} silent frames)`);
    console.log(`mean mouth opening: speaking ${mean(speaking).toFixed(3)}, pauses ${mean(silent).toFixed(3)}`);
    assert.ok(mean(speaking) > 1.5 * mean(silent), 'the mouth is more open in words than in pauses');

    // The canvas: the mouth region changes between screenshots, far more than
    // a corner of the background (which the face never covers).
    const size = await face.boundingBox();
    const vp = fitViewport(size.width, size.height, 360, 288);  // CSS pixels at DPR 1
    const toCss = (b) => ({ x0: vp.x + (b.x0 / 360) * vp.width, x1: vp.x + (b.x1 / 360) * vp.width,
                            y0: vp.y + (b.y0 / 288) * vp.height, y1: vp.y + (b.y1 / 288) * vp.height });
    const mouth = toCss(mouthBox(used[0].landmarks, 0.3));
    const corner = toCss({ x0: 4, y0: 4, x1: 40, y1: 40 });
    const { change: mouthChange, pair } = await regionStats(page, shots, mouth);
    const { change: cornerChange } = await regionStats(page, shots, corner);
    writeFileSync(artifact('demo-mic-face-a.png'), shots[pair[0]]);
    writeFileSync(artifact('demo-mic-face-b.png'), shots[pair[1]]);
    console.log(`canvas change: mouth region ${mouthChange.toFixed(2)} levels, background corner ${cornerChange.toFixed(2)}`);
    assert.ok(mouthChange > 4, `the mouth region changed by at most ${mouthChange.toFixed(2)} levels`);
    assert.ok(cornerChange < 1, `the background corner changed by ${cornerChange.toFixed(2)} levels`);

    const latency = await page.locator('#latency').textContent();
    assert.match(latency, /trails your voice by \d+ ms from the start of a frame's audio to its draw/);
    assert.match(await page.locator('#delivery').textContent(), /^shared memory/, 'the demo server makes the page cross-origin isolated');
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});

test('a refused microphone shows a plain-language message', async () => {
  // A (fake) microphone exists, but without the fake-ui flag nobody grants it.
  const browser = await launch(['--use-fake-device-for-media-stream']);
  try {
    const context = await browser.newContext({ permissions: [] });
    const page = await context.newPage();
    await page.goto(`${server.url}/web/demo/?autostart=mic`);
    const banner = page.locator('#banner');
    await banner.waitFor({ state: 'visible', timeout: 60000 });
    assert.match(await banner.textContent(), /Microphone access was refused/);
    await page.screenshot({ path: artifact('demo-mic-refused.png') });
  } finally {
    await browser.close();
  }
});

test('without WebGL the page says so', async () => {
  const browser = await launch(['--disable-3d-apis']);
  try {
    const page = await browser.newPage();
    await page.goto(`${server.url}/web/demo/`);
    const banner = page.locator('#banner');
    await banner.waitFor({ state: 'visible', timeout: 60000 });
    assert.match(await banner.textContent(), /WebGL is not available/);
    await page.screenshot({ path: artifact('demo-no-webgl.png') });
  } finally {
    await browser.close();
  }
});

test('a model that fails to load is reported', async () => {
  const browser = await launch();
  try {
    const page = await browser.newPage();
    await page.route('**/models/grid-s1.mpm', (route) => route.fulfill({ status: 404, body: 'not found' }));
    await page.goto(`${server.url}/web/demo/`);
    const banner = page.locator('#banner');
    await banner.waitFor({ state: 'visible', timeout: 60000 });
    assert.match(await banner.textContent(), /face model could not be loaded .*HTTP 404/);
    // On a page of its own the element shows the message over the face.
    await page.goto(`${server.url}/web/demo/embed.html`);
    const overlay = page.locator('mouthpiece-face .message');
    await overlay.waitFor({ state: 'visible', timeout: 60000 });
    assert.match(await overlay.textContent(), /face model could not be loaded .*HTTP 404/);
  } finally {
    await browser.close();
  }
});

test('the embed page (a script tag and the element) draws the face without errors', async () => {
  const browser = await launch();
  try {
    const page = await browser.newPage();
    const errors = collectErrors(page);
    await page.goto(`${server.url}/web/demo/embed.html`);
    await page.evaluate(() => document.querySelector('mouthpiece-face').face.ready);
    await page.waitForTimeout(500);
    const shot = await page.locator('mouthpiece-face').screenshot({ path: artifact('embed.png') });
    // The middle of the frame is the face, not the element's dark backdrop.
    const { level } = await regionStats(page, [shot], { x0: 140, y0: 100, x1: 220, y1: 200 });
    assert.ok(level > 60, `the face is drawn (mean level ${level.toFixed(1)})`);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});

// A played source's sound delay is the synthesiser's wait plus the message
// hop less the output's buffering, and with it the frame whose audio is heard
// was almost always in hand when drawn.
function inTime({ delay, latency, stats }) {
  const { synthesisMs, hopMs, outputMs } = latency.soundDelayParts;
  console.log(`played file (${latency.delivery}): sound delayed ${latency.soundDelayMs.toFixed(1)} ms ` +
    `(synthesis ${synthesisMs.toFixed(1)} + hop ${hopMs.toFixed(1)} - output ${outputMs.toFixed(1)}); ${stats.lateDraws} of ${stats.draws} draws waited for their frame`);
  assert.ok(Math.abs(delay * 1000 - latency.soundDelayMs) < 0.01);
  assert.ok(Math.abs(latency.soundDelayMs - Math.max(0, synthesisMs + hopMs - outputMs)) < 0.01);
  assert.ok(outputMs >= 0 && outputMs < 100, `the output holds ${outputMs} ms`);
  assert.ok(stats.draws > 0 && stats.lateDraws <= 0.05 * stats.draws, `${stats.lateDraws} of ${stats.draws} draws waited for their frame`);
}

async function playedFile(page) {
  await page.evaluate(() => document.getElementById('face').face.ready);
  await page.setInputFiles('#file', speech.file);
  const fps = await page.evaluate(() => document.getElementById('face').face.fps);
  await page.waitForFunction((n) => window.__frames.length >= n, Math.floor(speech.seconds * fps) - 5, { timeout: 120000 });
  return page.evaluate(() => {
    const face = document.getElementById('face').face;
    return { delay: face.audio.delay.delayTime.value, latency: face.latency, stats: face.stats };
  });
}

// A dropped/picked file and a sample sentence: the face speaks them through the
// delay line, one frame per frame period of audio, drawn in time with the sound.
test('a picked audio file and a GRID sample sentence drive the face, their sound delayed by the latency', async () => {
  const browser = await launch();
  try {
    const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
    const errors = collectErrors(page);
    await page.addInitScript(recordFrames);
    await page.goto(`${server.url}/web/demo/`);
    const r = await playedFile(page);
    // Frames come by shared memory, read at the draw: the sound waits for the
    // synthesiser alone, less what the audio output holds anyway.
    assert.equal(r.latency.delivery, 'shared memory');
    assert.equal(r.latency.soundDelayParts.hopMs, 0);
    inTime(r);
    assert.match(await page.locator('#latency').textContent(), /sound delayed \d+ ms to meet the face/);

    const { before, fps } = await page.evaluate(() => ({ before: window.__frames.length, fps: document.getElementById('face').face.fps }));
    await page.locator('#samples button').first().click();
    await page.locator('#real').waitFor({ state: 'visible' });
    // Two seconds of frames.
    await page.waitForFunction((n) => window.__frames.length >= n, before + 2 * fps, { timeout: 120000 });
    const time = await page.evaluate(() => document.getElementById('video').currentTime);
    assert.ok(time > 0.5, `the sample video plays (at ${time} s)`);
    await page.screenshot({ path: artifact('demo-sample.png') });
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});

test('a page that is not cross-origin isolated gets its frames over the message port, the played sound still in time', async () => {
  const plain = await serve({ isolate: false });
  const browser = await launch();
  try {
    const page = await browser.newPage();
    const errors = collectErrors(page);
    await page.addInitScript(recordFrames);
    await page.goto(`${plain.url}/web/demo/`);
    const r = await playedFile(page);
    assert.equal(r.latency.delivery, 'message port');
    // The hop, on the audio clock, can be less than one render callback: 0.
    assert.ok(r.latency.soundDelayParts.hopMs >= 0, 'the sound also waits for the hop');
    inTime(r);
    assert.match(await page.locator('#delivery').textContent(), /^message port/);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
    await plain.close();
  }
});

test('<mouthpiece-face src> plays its audio through a media element and fires frame events', async () => {
  const browser = await launch();
  try {
    const page = await browser.newPage();
    const errors = collectErrors(page);
    await page.goto(`${server.url}/web/demo/embed.html`);
    const r = await page.evaluate(async () => {
      const el = document.createElement('mouthpiece-face');
      el.setAttribute('src', '/grid/bbws9s.webm');
      document.body.append(el);
      await el.face.ready;
      const frames = [];
      el.addEventListener('frame', (e) => frames.push(e.detail));
      const audio = el.shadowRoot.querySelector('audio');
      await audio.play();
      await new Promise((resolve) => setTimeout(resolve, 2500));
      return { frames: frames.length, fps: el.face.fps, kind: el.face.source?.kind, keys: Object.keys(frames[0] ?? {}).sort(), params: frames[0]?.params.length, paramCount: el.face.appearance.paramCount };
    });
    assert.equal(r.kind, 'media');
    assert.ok(r.frames >= 1.6 * r.fps, `${r.frames} frame events in 2.5 s at ${r.fps} fps`);
    for (const key of ['time', 'index', 'params', 'landmarks', 'variance', 'level', 'contextTime', 'emitted']) assert.ok(r.keys.includes(key), `detail.${key}`);
    assert.equal(r.params, r.paramCount);
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});
