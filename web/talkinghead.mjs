// Drives a TalkingHead avatar (npm @met4citizen/talkinghead: a full-body
// three.js avatar class) with mouthpiece's avatar channels instead of its own
// text-based lip-sync, through the two ways its README (Appendix F) offers to
// set blend shapes from outside:
//  - live, every frame: the `realtime` value of `head.mtAvatar[name]`, which
//    overrides TalkingHead's own animation of that target until set to null;
//  - for recorded speech: an animation template for `head.speakAudio({ audio,
//    anim })`, played in sync with the audio by TalkingHead itself.
// Names match the avatar's morph targets case-insensitively (avatars spell
// ARKit's names with varying case). No import of TalkingHead: the head is the
// caller's.

// The avatar's morph target key for each of `names` (null where it has none).
function targetKeys(head, names) {
  const keys = new Map(Object.keys(head.mtAvatar ?? {}).map((k) => [k.toLowerCase(), k]));
  return names.map((n) => keys.get(n.toLowerCase()) ?? null);
}

function channelNames(channels, which) {
  if (!channels) throw new Error('mouthpiece: the model has no avatar channels (retrain it with word alignments)');
  return which === 'visemes' ? channels.visemes.map((v) => `viseme_${v}`) : ['mouthOpen', ...channels.blendshapes];
}

/**
 * Drives `head` (a TalkingHead whose avatar is shown) from `face` (a
 * TalkingFace or a <mouthpiece-face>) live: the frame the face shows (for a
 * played source the one being heard) sets the avatar's matching morph
 * targets; at rest they go back to TalkingHead. `which`: 'blendshapes' (default: mouthOpen
 * and the 18 ARKit mouth and jaw shapes) or 'visemes' (the 15 Oculus viseme
 * weights on TalkingHead's viseme_* targets). Returns { targets, stop() }:
 * the names driven, and a function that hands the targets back to TalkingHead.
 */
export function driveTalkingHead(head, face, { which = 'blendshapes' } = {}) {
  const talking = face.face ?? face;  // the element's TalkingFace
  const names = channelNames(talking.avatarChannels, which);
  const keys = targetKeys(head, names);
  if (!keys.some(Boolean)) throw new Error(`mouthpiece: the avatar has none of the morph targets ${names.join(', ')}`);
  const set = (values) => keys.forEach((key, k) => {
    if (key) Object.assign(head.mtAvatar[key], { realtime: values ? values[k] : null, needsUpdate: true });
  });
  const onDisplay = ({ detail: d }) => set(d && (which === 'visemes' ? d.visemes : [d.mouthOpen, ...d.blendshapes]));
  talking.addEventListener('display', onDisplay);
  return {
    targets: keys.filter(Boolean),
    stop() {
      talking.removeEventListener('display', onDisplay);
      set(null);
    },
  };
}

/**
 * An offline synthesis result (synth.synthesize(...), with avatar channels)
 * as TalkingHead's animation template: pass it as `anim` to
 * `head.speakAudio({ audio, anim })` with the same audio.
 */
export function talkingHeadAnimation(result, channels, { which = 'blendshapes' } = {}) {
  const names = channelNames(channels, which);
  const n = result.frames, ms = 1000 / result.fps;
  const vs = Object.fromEntries(names.map((name) => [name, new Array(n)]));
  const width = which === 'visemes' ? channels.visemes.length : channels.blendshapes.length;
  for (let t = 0; t < n; t++) {
    if (which === 'visemes') names.forEach((name, k) => { vs[name][t] = result.visemes[t * width + k]; });
    else {
      vs.mouthOpen[t] = result.mouthOpen[t];
      channels.blendshapes.forEach((name, k) => { vs[name][t] = result.blendshapes[t * width + k]; });
    }
  }
  return { name: 'mouthpiece', dt: new Array(n).fill(ms), vs };
}
