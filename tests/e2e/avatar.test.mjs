// The 3D avatar page (web/demo/avatar.html) in headless Chromium, with a model
// that has avatar channels ($MOUTHPIECE_MODEL, as helpers' modelFile() reads
// it): a sample sentence must move the procedural head's jaw (its jawOpen
// influence, read through window.__avatar, ranges widely, stays in [0, 1]
// and follows the audio's level) with no console errors; a glTF avatar (the procedural head
// exported by three's GLTFExporter, its target names capitalised) must be
// driven the same way; an avatar URL that does not load must be reported on
// the page while the procedural head keeps working. A model without avatar
// channels (one older than their calibration) must instead get the page's
// plain message, and the other tests are skipped.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import { createSynthesizer } from '../../web/index.mjs';
import { artifact, collectErrors, launch, modelFile, pearson, serve } from './helpers.mjs';

const MIN_JAW_RANGE = 0.2;  // of jawOpen over a sentence: a mouth that visibly opens and closes
// jawOpen's correlation with the audio's level over the sentence, at the lag (0-200 ms) where it is
// best: the jaw opens when there is sound (a face that ignored the voice would be near 0; the energy
// envelope as a predictor of s1's real mouth opening reaches 0.70 on held-out clips, models/README.md).
// The lag is searched because software WebGL draws the head at a few frames per second, so what a
// sample reads trails the player's clock by 10-180 ms (six runs: best r 0.51-0.63; at lag 0 r fell
// to 0.15 once).
const MIN_ENVELOPE_CORR = 0.4;

let server, browser, hasChannels;
before(async () => {
  const synth = await createSynthesizer({ model: readFileSync(modelFile()) });
  hasChannels = Boolean(synth.avatarChannels);
  synth.dispose();
  server = await serve();
  browser = await launch();
});
after(async () => {
  await browser?.close();
  await server?.close();
});

async function openAvatarPage(query = '', viewport = { width: 1200, height: 900 }) {
  const page = await browser.newPage({ viewport });
  const errors = collectErrors(page);
  await page.goto(`${server.url}/web/demo/avatar.html${query}`);
  await page.locator('#samples button').first().waitFor();
  // TalkingHead compiles its shaders in software WebGL: 15-20 s here.
  await page.waitForFunction(() => 'jawOpen' in (window.__avatar?.influences() ?? {}), null, { timeout: 60000 });
  return { page, errors };
}

// Plays the first sample sentence; the head's jawOpen influence sampled every 50 ms until it has been
// heard, each sample with the audio's level then (dB RMS of the 40 ms of the sample's own audio, decoded
// in the page, centred on the player's time).
async function speakSample(page, screenshot) {
  await page.evaluate(() => {
    window.__jaw = [];
    const player = document.getElementById('player');
    window.__sampler = setInterval(() => {
      if (!player.paused) window.__jaw.push({ time: player.currentTime, jaw: window.__avatar.influences().jawOpen });
    }, 50);
  });
  await page.locator('#samples button').first().click();
  await page.waitForFunction(() => document.getElementById('player').currentTime > 1, null, { timeout: 30000 });
  if (screenshot) await page.screenshot({ path: artifact(screenshot) });
  await page.waitForFunction(() => document.getElementById('player').ended, null, { timeout: 30000 });
  const samples = await page.evaluate(async () => {
    clearInterval(window.__sampler);
    const bytes = await (await fetch(document.getElementById('player').currentSrc)).arrayBuffer();
    const audio = await new OfflineAudioContext(1, 1, 16000).decodeAudioData(bytes);
    const pcm = audio.getChannelData(0), half = Math.round(0.02 * audio.sampleRate);
    const level = (time) => {
      const mid = Math.round(time * audio.sampleRate);
      let sum = 0, n = 0;
      for (let i = Math.max(0, mid - half); i < Math.min(pcm.length, mid + half); ++i, ++n) sum += pcm[i] * pcm[i];
      return 10 * Math.log10(Math.max(1e-6, sum / Math.max(1, n)));
    };
    // The level at each lag the face may trail the player's clock by (0-200 ms, every 10 ms).
    return window.__jaw.map(({ time, jaw }) => ({ jaw, levels: Array.from({ length: 21 }, (_, k) => level(time - 0.01 * k)) }));
  });
  return Object.assign(samples.map((s) => s.jaw), { levelsAtLag: (k) => samples.map((s) => s.levels[k]) });
}

// True (and the test skipped) when the model has no avatar channels to drive the head.
function skippedWithoutChannels(t) {
  if (!hasChannels) t.skip(`${modelFile()} has no avatar channels`);
  return !hasChannels;
}

test('a model without avatar channels gets a plain message', async (t) => {
  if (hasChannels) return t.skip(`${modelFile()} has avatar channels`);
  const page = await browser.newPage();
  const errors = collectErrors(page);
  await page.goto(`${server.url}/web/demo/avatar.html`);
  await page.locator('#avatar-note').waitFor({ state: 'visible', timeout: 30000 });
  assert.match(await page.locator('#avatar-note').textContent(), /no avatar channels/);
  assert.deepEqual(errors, []);
  await page.close();
});

test('a sample sentence opens and closes the 3D head\'s jaw', async (t) => {
  if (skippedWithoutChannels(t)) return;
  const { page, errors } = await openAvatarPage();
  assert.equal(await page.evaluate(() => window.__avatar.source()), 'procedural');
  assert.equal(await page.locator('#avatar-note').isHidden(), true, 'no message for the procedural head');
  await page.screenshot({ path: artifact('avatar-idle.png') });
  const jaw = await speakSample(page, 'avatar.png');
  const range = Math.max(...jaw) - Math.min(...jaw);
  // While the sentence plays (about 3 s; software WebGL starves the 50 ms timer to 100-200 ms).
  assert.ok(jaw.length >= 10, `${jaw.length} samples`);
  assert.ok(jaw.every((v) => v >= 0 && v <= 1), `jawOpen within [0, 1]: ${Math.min(...jaw)}..${Math.max(...jaw)}`);
  assert.ok(range > MIN_JAW_RANGE, `jawOpen ranged ${range.toFixed(2)} over the sentence (more than ${MIN_JAW_RANGE} wanted)`);
  const byLag = Array.from({ length: 21 }, (_, k) => pearson(jaw, jaw.levelsAtLag(k)));
  const lag = byLag.indexOf(Math.max(...byLag)), r = byLag[lag];
  console.log(`jawOpen against the audio's level: r = ${r.toFixed(2)} with the face ${10 * lag} ms behind the player's clock, over ${jaw.length} samples (r at 0 ms ${byLag[0].toFixed(2)})`);
  assert.ok(r > MIN_ENVELOPE_CORR, `jawOpen against the audio's level: r = ${r.toFixed(2)} (more than ${MIN_ENVELOPE_CORR} wanted)`);
  assert.notEqual(await page.locator('#viseme').textContent(), '', 'the live figures show a viseme');
  assert.deepEqual(errors, []);
  await page.close();
});

test('TalkingHead draws the avatar and mouthpiece\'s adapter drives its jaw with the sentence, then hands it back', async (t) => {
  if (skippedWithoutChannels(t)) return;
  // A phone-sized page: software WebGL draws TalkingHead's scene at a few frames per second, fewer pixels faster.
  const { page, errors } = await openAvatarPage('?engine=talkinghead', { width: 390, height: 844 });
  assert.match(await page.locator('#avatar-note').textContent(), /TalkingHead shows the procedural head on a skeleton: mouthpiece drives 19 of its morph targets/);
  assert.equal(await page.locator('#avatar').isHidden(), true, 'the three.js stage gives way');
  // The jaw's values are the channels' (tested against the audio above); what this adds is that they
  // reach TalkingHead's meshes, at the few frames per second software WebGL draws its scene (5-8 samples).
  const jaw = await speakSample(page, 'avatar-talkinghead.png');
  const range = Math.max(...jaw) - Math.min(...jaw);
  assert.ok(jaw.length >= 5, `${jaw.length} samples`);
  assert.ok(jaw.every((v) => v >= 0 && v <= 1), `jawOpen within [0, 1]: ${Math.min(...jaw)}..${Math.max(...jaw)}`);
  assert.ok(range > MIN_JAW_RANGE, `jawOpen ranged ${range.toFixed(2)} under TalkingHead (more than ${MIN_JAW_RANGE} wanted)`);
  // After the sentence the targets are TalkingHead's again (no realtime value left).
  const left = await page.evaluate(() => Object.entries(window.__talkingHead.mtAvatar).filter(([, m]) => m.realtime !== null).map(([k]) => k));
  assert.deepEqual(left, []);
  assert.deepEqual(errors, []);
  await page.close();
});

test('on a phone, tapping a sample below the head brings the head back into view', async (t) => {
  if (skippedWithoutChannels(t)) return;
  const { page, errors } = await openAvatarPage('', { width: 390, height: 844 });
  const sample = page.locator('#samples button').nth(2);
  await sample.scrollIntoViewIfNeeded();
  const top = () => page.evaluate(() => document.getElementById('avatar').getBoundingClientRect().top);
  assert.ok(await top() < 0, 'the head has scrolled out of view above the samples');
  await sample.click();
  await page.waitForFunction(() => {
    const r = document.getElementById('avatar').getBoundingClientRect();
    return r.top >= -1 && r.bottom <= innerHeight + 1;
  }, null, { timeout: 10000 });
  await page.screenshot({ path: artifact('avatar-phone-sample.png') });
  assert.deepEqual(errors, []);
  await page.close();
});

// The procedural head as a .glb, its morph targets named JawOpen, MouthClose, ... (exporters vary in case).
async function exportedHead(page) {
  const bytes = await page.evaluate(async () => {
    const { createProceduralHead } = await import('/web/demo/procedural-head.mjs');
    const { GLTFExporter } = await import('three/addons/exporters/GLTFExporter.js');
    const head = createProceduralHead();
    head.traverse((o) => {
      if (o.morphTargetDictionary) {
        o.morphTargetDictionary = Object.fromEntries(Object.entries(o.morphTargetDictionary).map(([name, i]) => [name[0].toUpperCase() + name.slice(1), i]));
      }
    });
    return Array.from(new Uint8Array(await new GLTFExporter().parseAsync(head, { binary: true })));
  });
  return Buffer.from(bytes);
}

test('a glTF avatar with ARKit-named morph targets is driven like the procedural head', async (t) => {
  if (skippedWithoutChannels(t)) return;
  const { page: exporter } = await openAvatarPage();
  const glb = await exportedHead(exporter);
  await exporter.close();

  const page = await browser.newPage({ viewport: { width: 1200, height: 900 } });
  const errors = collectErrors(page);
  await page.route((url) => url.pathname === '/test-avatar.glb', (route) => route.fulfill({ body: glb, contentType: 'model/gltf-binary' }));
  await page.goto(`${server.url}/web/demo/avatar.html?avatar=/test-avatar.glb`);
  await page.waitForFunction(() => window.__avatar?.source() === '/test-avatar.glb', null, { timeout: 30000 });
  assert.match(await page.locator('#avatar-note').textContent(), /Showing \/test-avatar\.glb: 18 of the 18 channels/);
  const jaw = await speakSample(page, 'avatar-gltf.png');
  assert.ok(Math.max(...jaw) - Math.min(...jaw) > MIN_JAW_RANGE, `the glTF head's jaw ranged ${Math.max(...jaw) - Math.min(...jaw)}`);
  assert.deepEqual(errors, []);
  await page.close();
});

test('an avatar URL that does not load is reported and the procedural head still speaks', async (t) => {
  if (skippedWithoutChannels(t)) return;
  const { page, errors } = await openAvatarPage('?avatar=/does-not-exist.glb');
  await page.locator('#avatar-note').waitFor({ state: 'visible' });
  assert.match(await page.locator('#avatar-note').textContent(), /\/does-not-exist\.glb could not be loaded.*procedural head/);
  assert.equal(await page.evaluate(() => window.__avatar.source()), 'procedural');
  const jaw = await speakSample(page);
  assert.ok(Math.max(...jaw) - Math.min(...jaw) > MIN_JAW_RANGE, 'the procedural head moved');
  // The failed fetch of the avatar is the only console error.
  assert.ok(errors.every((e) => /404|Not Found/i.test(e)), errors.join('\n'));
  await page.close();
});
