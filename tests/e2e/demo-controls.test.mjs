// The demo's controls as a new user meets them, in headless Chromium: a slow
// (uncached, transcoding) sample clicked before a fast one must never start
// after it; while a sample loads the page says so instead of showing an empty
// video box; the player pauses, stops and shows progress; the file picker is
// reached by keyboard; samples read as sentences; the plot is not redrawn
// while nothing plays.
import assert from 'node:assert/strict';
import { after, before, test } from 'node:test';

import { artifact, collectErrors, launch, serve } from './helpers.mjs';

const SLOW_SECONDS = 3;  // about what the server's first transcode of a GRID clip takes

let server, browser;
before(async () => {
  server = await serve();
  browser = await launch();
});
after(async () => {
  await browser?.close();
  await server?.close();
});

// The demo with every frame event and every start of the player recorded.
async function openDemo(viewport = { width: 1200, height: 900 }) {
  const page = await browser.newPage({ viewport });
  const errors = collectErrors(page);
  await page.addInitScript(() => {
    window.__frames = [];
    window.__playing = [];
    window.addEventListener('frame', () => window.__frames.push(performance.now()), true);
    document.addEventListener('playing', (e) => { if (e.target.id === 'player') window.__playing.push(e.target.currentSrc); }, true);
  });
  await page.goto(`${server.url}/web/demo/`);
  await page.evaluate(() => document.getElementById('face').face.ready);
  await page.locator('#samples button').nth(1).waitFor();
  return { page, errors };
}

test('a slow sample clicked before a fast one never plays after it; the page says it is loading meanwhile', async () => {
  const { page, errors } = await openDemo({ width: 390, height: 844 });
  const [slow, fast] = await page.locator('#samples button').evaluateAll((b) => b.slice(0, 2).map((x) => x.dataset.id));
  // The first clip's file (audio and video) answers SLOW_SECONDS late, as an uncached one does.
  await page.route(`**/grid/${slow}.webm`, async (route) => {
    await new Promise((resolve) => setTimeout(resolve, SLOW_SECONDS * 1000));
    await route.continue().catch(() => { /* the browser gave up on it: replaced */ });
  });

  await page.locator(`#samples button[data-id="${slow}"]`).click();
  await page.waitForTimeout(500);
  assert.match(await page.locator('#status').textContent(), /^Loading “.+”…$/);
  assert.equal(await page.locator('#real').isHidden(), true, 'no empty video box while the sample loads');
  assert.ok(await page.locator('#player').isVisible(), 'the player is on the first screen');
  const box = await page.locator('#player').boundingBox();
  assert.ok(box.y + box.height <= 844, `the player is on a phone's first screen (bottom at ${box.y + box.height})`);
  await page.screenshot({ path: artifact('demo-sample-loading-phone.png') });

  await page.locator(`#samples button[data-id="${fast}"]`).click();
  await page.waitForFunction(() => document.getElementById('player').ended, null, { timeout: 30000 });
  // Past the moment the slow clip's file arrives, and then some.
  await page.waitForTimeout((SLOW_SECONDS + 1) * 1000);
  const r = await page.evaluate(() => ({
    playing: window.__playing, lastFrame: window.__frames.at(-1), now: performance.now(),
    video: document.getElementById('video').currentSrc, source: document.getElementById('face').face.source?.kind ?? null,
    status: document.getElementById('status').textContent,
  }));
  assert.ok(r.playing.length >= 1 && r.playing.every((src) => src.endsWith(`/grid/${fast}.webm`)), `the player played only ${fast}: ${r.playing}`);
  assert.ok(r.video.endsWith(`/grid/${fast}.webm`), `the real video is ${fast}'s`);
  assert.equal(r.source, null, 'the face went back to rest after the sentence');
  assert.ok(r.now - r.lastFrame > SLOW_SECONDS * 1000, `no frames since the sentence ended (the last ${(r.now - r.lastFrame).toFixed(0)} ms ago)`);
  assert.match(r.status, /^Played “.+”$/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a sample pauses, resumes and stops from the player, which shows its progress', async () => {
  const { page, errors } = await openDemo();
  await page.locator('#samples button').first().click();
  await page.waitForFunction(() => document.getElementById('player').currentTime > 0.5, null, { timeout: 30000 });
  assert.ok(await page.evaluate(() => document.getElementById('player').controls), 'the player shows its progress and a pause button');
  await page.evaluate(() => document.getElementById('player').pause());
  const paused = await page.evaluate(() => document.getElementById('player').currentTime);
  await page.waitForTimeout(600);
  assert.equal(await page.evaluate(() => document.getElementById('player').currentTime), paused, 'paused');
  await page.evaluate(() => document.getElementById('player').play());
  await page.waitForFunction((t) => document.getElementById('player').currentTime > t + 0.2, paused);
  assert.ok(await page.evaluate(() => !document.getElementById('video').paused), 'the real video follows');
  await page.locator('#stop').click();
  const r = await page.evaluate(() => ({ time: document.getElementById('player').currentTime, paused: document.getElementById('player').paused,
    source: document.getElementById('face').face.source, status: document.getElementById('status').textContent }));
  assert.deepEqual({ time: r.time, paused: r.paused, source: r.source }, { time: 0, paused: true, source: null });
  assert.match(r.status, /^Stopped: “.+”$/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('the samples read as sentences, the file picker is reached by keyboard, and the idle plot is not redrawn', async () => {
  const { page, errors } = await openDemo();
  const labels = await page.locator('#samples button').allTextContents();
  for (const label of labels) assert.match(label, /^“[A-Z][a-z]+( [A-Za-z]+){5}”$/, `a sentence, not a clip id: ${label}`);

  await page.locator('#mic').focus();
  await page.keyboard.press('Tab');
  assert.equal(await page.evaluate(() => document.activeElement.id), 'file', 'Tab from the microphone button reaches the file picker');
  const [chooser] = await Promise.all([page.waitForEvent('filechooser', { timeout: 5000 }), page.keyboard.press('Space')]);
  assert.ok(chooser, 'Space opens the file chooser');

  const clears = await page.evaluate(async () => {
    let n = 0;
    const g = document.getElementById('plot').getContext('2d');
    const clear = g.clearRect.bind(g);
    g.clearRect = (...a) => { n++; clear(...a); };
    await new Promise((resolve) => setTimeout(resolve, 1500));
    return n;
  });
  assert.equal(clears, 0, `the plot was redrawn ${clears} times in 1.5 s with nothing playing`);
  assert.deepEqual(errors, []);
  await page.close();
});
