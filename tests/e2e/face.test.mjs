// The demo's "your face" path in headless Chromium: a photo (a frame of a
// stranger's GRID clip, as a PNG) made into a face file by the native
// `mouthpiece face`, picked in the page: the face drawn becomes that photo's
// (its frame, its pixels), a sample sentence moves its mouth through the
// same player as before the swap (the page's AudioContext is handed over),
// the GRID face comes back, and a damaged face file is reported.
import assert from 'node:assert/strict';
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { nativeBin } from '../js/helpers.mjs';
import { artifact, collectErrors, launch, run, serve, sharedDir, tempDir } from './helpers.mjs';

let server, browser, tmp, faceFile;
before(async () => {
  tmp = tempDir();
  const photo = path.join(tmp.dir, 'photo.png');
  run('ffmpeg', ['-v', 'error', '-y', '-ss', '0.4', '-i', path.join(sharedDir, 'data', 'grid-multi', 'lbax4n.mpg'),
    '-frames:v', '1', photo]);
  faceFile = path.join(tmp.dir, 'photo.mpf');
  run(nativeBin(), ['face', photo, '-o', faceFile]);
  server = await serve();
  browser = await launch();
});
after(async () => {
  await browser?.close();
  await server?.close();
  tmp?.remove();
});

// The drawn face's frame size, once its model and face are loaded.
const drawnFrame = (page) => page.evaluate(async () => {
  const el = document.getElementById('face');
  await el.face.ready;
  return { width: el.face.appearance.frameWidth, height: el.face.appearance.frameHeight };
});

// Plays the first sample sentence to its end; the mouth opening (inner lips'
// gap, px) of every frame that arrived meanwhile.
async function playSample(page) {
  await page.evaluate(() => {
    window.__openings = [];
    document.getElementById('face').addEventListener('frame', (e) => {
      const l = e.detail.landmarks;
      window.__openings.push(Math.hypot(l[2 * 66] - l[2 * 62], l[2 * 66 + 1] - l[2 * 62 + 1]));
    });
  });
  await page.locator('#samples button').first().click();
  await page.waitForFunction(() => document.getElementById('player').ended, null, { timeout: 60000 });
  return page.evaluate(() => window.__openings);
}

test('a face file made from a photo talks in the demo, and the GRID face comes back', async () => {
  const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
  const errors = collectErrors(page);
  await page.goto(`${server.url}/web/demo/`);
  await page.locator('#samples button').first().waitFor();
  const grid = await drawnFrame(page);
  const before = await playSample(page);
  assert.ok(before.length > 100, `${before.length} frames with the GRID face`);

  await page.setInputFiles('#face-file', faceFile);
  await page.waitForFunction(() => document.getElementById('face').face?.appearance, null, { timeout: 30000 });
  const mine = await drawnFrame(page);
  assert.notDeepEqual(mine, grid, 'the photo\'s frame is drawn');
  assert.match(await page.locator('#face-status').textContent(), /Your face: “photo\.mpf”/);

  const openings = await playSample(page);
  assert.ok(openings.length > 100, `${openings.length} frames with the photo's face`);
  const range = Math.max(...openings) - Math.min(...openings);
  assert.ok(range > 2, `the photo's mouth opens and closes (${range.toFixed(1)} px)`);
  await page.locator('#samples button').first().click();
  await page.waitForFunction(() => document.getElementById('player').currentTime > 1.2, null, { timeout: 60000 });
  await page.screenshot({ path: artifact('demo-your-face.png') });
  await page.locator('#stop').click();

  await page.locator('#face-reset').click();
  await page.waitForFunction(() => document.getElementById('face').face?.appearance, null, { timeout: 30000 });
  assert.deepEqual(await drawnFrame(page), grid, 'back to the GRID face');
  assert.equal(await page.locator('#face-status').isHidden(), true);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a damaged face file is reported in the banner', async () => {
  const page = await browser.newPage();
  await page.goto(`${server.url}/web/demo/`);
  await drawnFrame(page);
  const bytes = readFileSync(faceFile);
  const damaged = path.join(tmp.dir, 'damaged.mpf');
  writeFileSync(damaged, bytes.subarray(0, bytes.length >> 1));
  await page.setInputFiles('#face-file', damaged);
  await page.locator('#banner').waitFor({ state: 'visible', timeout: 30000 });
  assert.match(await page.locator('#banner').textContent(), /face file could not be read: face file: /);
  await page.close();
});
