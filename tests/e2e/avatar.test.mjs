// The 3D avatar page (web/demo/avatar.html) in headless Chromium, with a model
// that has avatar channels ($MOUTHPIECE_MODEL, as helpers' modelFile() reads
// it): a sample sentence must move the procedural head's jaw (its jawOpen
// influence, read through window.__avatar, is the channel of the frame shown,
// ranges widely, stays in [0, 1] and comes from frames all through the
// sentence) with no console errors; a glTF avatar (the procedural head
// exported by three's GLTFExporter, its target names capitalised) must be
// driven the same way; an avatar URL that does not load must be reported on
// the page while the procedural head keeps working. A model without avatar
// channels (one older than their calibration) must instead get the page's
// plain message, and the other tests are skipped.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { after, before, test } from 'node:test';

import { createSynthesizer } from '../../web/index.mjs';
import { artifact, collectErrors, launch, modelFile, serve } from './helpers.mjs';

const MIN_JAW_RANGE = 0.2;  // of jawOpen over a sentence: a mouth that visibly opens and closes
// That the channels follow the face the voice belongs to is the native tests' (test_synth_avatar.cpp:
// jawOpen against a held-out clip's real jaw, all its frames); here, that the head shows them. Comparing
// a few frames' jawOpen with the audio's level was tried and was noise: software WebGL draws 5-8 frames
// a second, and over those 20 frames r ranged 0.20-0.63 from run to run.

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

// Plays the first sample sentence; every 50 ms while it plays, the head's jawOpen influence and the
// frame it was set from (its time in the sentence and its jawOpen channel). Returns the influences, one
// per frame shown, with those frames' { time, channel } as .frames and the sentence's length as .duration.
async function speakSample(page, screenshot) {
  await page.evaluate(() => {
    window.__jaw = [];
    const player = document.getElementById('player');
    window.__sampler = setInterval(() => {
      const shown = window.__avatar.shown();
      if (player.paused || !shown || shown.time === window.__jaw.at(-1)?.time) return;
      window.__jaw.push({ time: shown.time, channel: shown.channels.jawOpen, jaw: window.__avatar.influences().jawOpen });
    }, 50);
  });
  await page.locator('#samples button').first().click();
  await page.waitForFunction(() => document.getElementById('player').currentTime > 1, null, { timeout: 30000 });
  if (screenshot) await page.screenshot({ path: artifact(screenshot) });
  await page.waitForFunction(() => document.getElementById('player').ended, null, { timeout: 30000 });
  const { samples, duration } = await page.evaluate(() => {
    clearInterval(window.__sampler);
    return { samples: window.__jaw, duration: document.getElementById('player').duration };
  });
  return Object.assign(samples.map((s) => s.jaw), { frames: samples.map(({ time, channel }) => ({ time, channel })), duration });
}

// The checks every driven three.js head passes: its jawOpen is the shown frame's channel (float32 to
// three's number), within [0, 1], ranging widely, from frames in order through the sentence (software
// WebGL shows 2-8 of the sentence's 25 frames a second, so the first and last may be a second from its ends).
function assertDrivenBySentence(jaw, who) {
  const range = Math.max(...jaw) - Math.min(...jaw), times = jaw.frames.map((f) => f.time);
  assert.ok(jaw.length >= 5, `${jaw.length} frames shown`);
  jaw.forEach((v, i) => assert.ok(Math.abs(v - jaw.frames[i].channel) < 1e-6, `${who}: jawOpen ${v} at ${times[i]} s, the frame's channel ${jaw.frames[i].channel}`));
  assert.ok(jaw.every((v) => v >= 0 && v <= 1), `jawOpen within [0, 1]: ${Math.min(...jaw)}..${Math.max(...jaw)}`);
  assert.ok(range > MIN_JAW_RANGE, `${who}: jawOpen ranged ${range.toFixed(2)} over the sentence (more than ${MIN_JAW_RANGE} wanted)`);
  assert.ok(times.every((t, i) => i === 0 || t > times[i - 1]), `frames shown in order: ${times.join(', ')}`);
  assert.ok(times[0] < 1 && times.at(-1) > jaw.duration - 1, `frames from ${times[0]} s to ${times.at(-1)} s of ${jaw.duration} s`);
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
  assertDrivenBySentence(await speakSample(page, 'avatar.png'), 'the procedural head');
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
  // TalkingHead sets its meshes from the realtime values on its own clock, smoothing them: what this adds
  // to the test above is that the values reach its meshes, at the few frames per second software WebGL
  // draws its scene (5-8 samples).
  const jaw = await speakSample(page, 'avatar-talkinghead.png');
  const range = Math.max(...jaw) - Math.min(...jaw);
  assert.ok(jaw.length >= 5, `${jaw.length} samples`);
  assert.ok(jaw.every((v) => v >= 0 && v <= 1), `jawOpen within [0, 1]: ${Math.min(...jaw)}..${Math.max(...jaw)}`);
  assert.ok(range > MIN_JAW_RANGE, `jawOpen ranged ${range.toFixed(2)} under TalkingHead (more than ${MIN_JAW_RANGE} wanted)`);
  // After the sentence (the face's next display frame) the targets are TalkingHead's again: no realtime value left.
  await page.waitForFunction(() => Object.values(window.__talkingHead.mtAvatar).every((m) => m.realtime === null), null, { timeout: 10000 }).catch(() => {});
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
  assertDrivenBySentence(await speakSample(page, 'avatar-gltf.png'), 'the glTF head');
  assert.deepEqual(errors, []);
  await page.close();
});

test('an avatar URL that does not load is reported and the procedural head still speaks', async (t) => {
  if (skippedWithoutChannels(t)) return;
  const { page, errors } = await openAvatarPage('?avatar=/does-not-exist.glb');
  await page.locator('#avatar-note').waitFor({ state: 'visible' });
  assert.match(await page.locator('#avatar-note').textContent(), /\/does-not-exist\.glb could not be loaded.*procedural head/);
  assert.equal(await page.evaluate(() => window.__avatar.source()), 'procedural');
  assertDrivenBySentence(await speakSample(page), 'the procedural head');
  // The failed fetch of the avatar is the only console error.
  assert.ok(errors.every((e) => /404|Not Found/i.test(e)), errors.join('\n'));
  await page.close();
});
