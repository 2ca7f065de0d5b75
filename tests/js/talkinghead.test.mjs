// The TalkingHead adapter's recorded-speech path: an offline result of a
// held-out clip as TalkingHead's animation template (`anim` of speakAudio),
// frame for frame the synthesiser's channels at its 10 ms frames. (The live
// path runs against the real TalkingHead in tests/e2e/avatar.test.mjs.)
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { createSynthesizer } from '../../web/index.mjs';
import { talkingHeadAnimation } from '../../web/talkinghead.mjs';
import { extractWav, gridS1, modelPath, readWav, tempDir } from './helpers.mjs';

test('an offline result becomes TalkingHead\'s animation template, frame for frame', async () => {
  const tmp = tempDir();
  const synth = await createSynthesizer({ model: readFileSync(modelPath) });
  try {
    const { samples, sampleRate } = readWav(extractWav(gridS1('bbaz4n'), 16000, path.join(tmp.dir, 'a.wav')));
    const r = synth.synthesize(samples, sampleRate);
    const names = synth.avatarChannels;
    const blend = talkingHeadAnimation(r, names);
    assert.equal(blend.dt.length, r.frames);
    assert.ok(blend.dt.every((ms) => ms === 10));
    assert.deepEqual(Object.keys(blend.vs), ['mouthOpen', ...names.blendshapes]);
    const jaw = names.blendshapes.indexOf('jawOpen'), B = names.blendshapes.length;
    for (const t of [0, 100, r.frames - 1]) {
      assert.equal(blend.vs.jawOpen[t], r.blendshapes[t * B + jaw]);
      assert.equal(blend.vs.mouthOpen[t], r.mouthOpen[t]);
    }
    const visemes = talkingHeadAnimation(r, names, { which: 'visemes' });
    assert.deepEqual(Object.keys(visemes.vs), names.visemes.map((v) => `viseme_${v}`));
    const sum = Object.values(visemes.vs).reduce((s, v) => s + v[150], 0);
    assert.ok(Math.abs(sum - 1) < 1e-5, `a frame's viseme weights sum to 1 (${sum})`);
    assert.throws(() => talkingHeadAnimation(r, null), /no avatar channels/);
  } finally {
    synth.dispose();
    tmp.remove();
  }
});
