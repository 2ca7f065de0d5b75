// The 3D avatar page: a TalkingFace on a small canvas turns the microphone, a
// file or a GRID sentence into frames, and each frame's avatar channels (ARKit
// blend shapes) drive the morph targets of a three.js head: the procedural
// one, or the glTF avatar at ?avatar=URL. With ?engine=talkinghead the
// TalkingHead class draws the avatar instead (talkinghead-stage.mjs).
//
// window.__avatar (read-only, for tests and the console): influences() the
// head's current { name: influence } of the channels, shown() the frame they
// were set from ({ time in its source, channels: { name: value } }, null at
// rest), source() which avatar is shown ('procedural' or the URL).
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

import { TalkingFace } from '../talking-face.mjs';
import { AvatarScene } from './avatar-scene.mjs';
import { driveMorphTargets, matchingTargets, readInfluences } from './morph-targets.mjs';
import { createBody, createProceduralHead } from './procedural-head.mjs';
import { talkingHeadStage } from './talkinghead-stage.mjs';
import { acceptFiles, listSamples, speechPlayer } from './sources.mjs';

const $ = (id) => document.getElementById(id);
const banner = $('banner');
const note = $('avatar-note');
const micButton = $('mic');

function showBanner(message) {
  banner.textContent = message;
  banner.hidden = false;
}
const hideBanner = () => { banner.hidden = true; };
function showNote(message) {
  note.textContent = message;
  note.hidden = false;
}

const face = new TalkingFace($('face'), { model: '/models/grid-s1.mpm' });
face.addEventListener('error', (e) => showBanner(e.message));

// --- the avatar ------------------------------------------------------------------

const query = new URLSearchParams(location.search);
const avatarUrl = query.get('avatar');
const talkingHead = query.get('engine') === 'talkinghead';

let scene = null, procedural = null, avatar = { root: null, source: null };
if (talkingHead) {
  $('avatar').hidden = true;
  $('talkinghead').hidden = false;
  face.ready.then(() => talkingHeadStage($('talkinghead'), face, avatarUrl)).then((stage) => {
    avatar = stage;
    showNote(`TalkingHead shows ${avatarUrl ?? 'the procedural head on a skeleton'}: mouthpiece drives ${stage.targets.length} of its morph targets.`);
  }, (e) => showBanner(`TalkingHead could not show the avatar: ${e.message || e}`));
} else {
  scene = new AvatarScene($('avatar'));
  procedural = createProceduralHead();
  avatar = { root: procedural, source: 'procedural' };
  scene.show(procedural, { extras: [createBody()] });
}

// The glTF at `url` in place of the procedural head, if it loads and has
// morph targets with the channels' names; otherwise the page says why.
async function loadAvatar(url) {
  let gltf;
  try {
    gltf = await new GLTFLoader().loadAsync(url);
  } catch (e) {
    return showNote(`The avatar ${url} could not be loaded (${e.message || e}); showing the procedural head.`);
  }
  await face.ready.catch(() => {});
  const names = face.avatarChannels?.blendshapes;
  if (!names) return;  // the model's own message says the avatar cannot move
  const matched = matchingTargets(gltf.scene, names);
  if (!matched.length) {
    return showNote(`The avatar ${url} has no morph targets named like ARKit's blend shapes (${names.slice(0, 3).join(', ')}, …); showing the procedural head.`);
  }
  // The camera on the meshes that move, i.e. the face.
  const moving = [];
  gltf.scene.traverse((o) => { if (o.morphTargetDictionary && matchingTargets(o, names).length) moving.push(o); });
  scene.show(gltf.scene, { focus: moving[0] });
  avatar = { root: gltf.scene, source: url };
  showNote(`Showing ${url}: ${matched.length} of the ${names.length} channels drive its morph targets.`);
}

// --- frames to morph targets ---------------------------------------------------------
// The frame the 2D face shows (for a played source the one being heard, its
// sound delayed to meet the face; for the microphone the newest) drives the head.

face.addEventListener('sourcechange', (e) => {
  micButton.textContent = e.detail.kind === 'microphone' ? 'Stop microphone' : 'Start microphone';
});

let rest, shownFrame = null;
face.addEventListener('display', ({ detail: frame }) => {
  const names = face.avatarChannels?.blendshapes;
  if (!names) return;
  shownFrame = frame;
  showChannels(frame);
  if (!scene) return;  // TalkingHead's adapter drives its avatar
  rest ??= new Float32Array(names.length);
  driveMorphTargets(avatar.root, names, frame?.blendshapes ?? rest);
  scene.requestRender();
});

// An idle blink every few seconds, so the head looks alive between sentences.
const BLINK_SECONDS = 0.16;
let nextBlink = performance.now() + 2500;
function blink(now) {
  requestAnimationFrame(blink);
  if (!procedural || avatar.root !== procedural || now < nextBlink) return;
  const t = (now - nextBlink) / 1000 / BLINK_SECONDS;
  procedural.blink(t < 1 ? 1 - Math.abs(2 * t - 1) : 0);
  if (t >= 1) nextBlink = now + 2500 + 3000 * Math.random();
  scene.requestRender();
}

// --- live figures ------------------------------------------------------------------------

const figures = { jawOpen: $('jaw-open'), mouthOpen: $('mouth-open'), mouthFunnel: $('mouth-funnel'), viseme: $('viseme') };
let figuresDue = 0;
function showChannels(frame) {
  const now = performance.now();
  if (frame && now < figuresDue) return;  // ten updates a second are readable; rest is shown at once
  figuresDue = now + 100;
  const { blendshapes, visemes } = face.avatarChannels;
  const value = (name) => (frame ? frame.blendshapes[blendshapes.indexOf(name)].toFixed(2) : '–');
  figures.jawOpen.textContent = value('jawOpen');
  figures.mouthFunnel.textContent = value('mouthFunnel');
  figures.mouthOpen.textContent = frame ? frame.mouthOpen.toFixed(2) : '–';
  if (!frame) return void (figures.viseme.textContent = '–');
  const top = frame.visemes.reduce((best, w, i) => (w > frame.visemes[best] ? i : best), 0);
  figures.viseme.textContent = `${visemes[top]} (${frame.visemes[top].toFixed(2)})`;
}

window.__avatar = Object.freeze({
  influences: () => (avatar.root ? readInfluences(avatar.root, face.avatarChannels?.blendshapes ?? []) : {}),
  shown: () => shownFrame && {
    time: shownFrame.time,
    channels: Object.fromEntries(face.avatarChannels.blendshapes.map((name, k) => [name, shownFrame.blendshapes[k]])),
  },
  source: () => avatar.source,
});

// --- sources ---------------------------------------------------------------------------

const speech = speechPlayer(() => face, $('player'), $('status'), showBanner);

// On a phone the head is above the sample list: bring it back into view to watch it speak.
function showStage() {
  const head = $(talkingHead ? 'talkinghead' : 'avatar');
  const box = head.getBoundingClientRect();
  if (box.top < 0 || box.bottom > innerHeight) head.scrollIntoView({ block: 'start' });
}

function play(url, label) {
  hideBanner();
  $('player-box').hidden = false;
  showStage();
  return speech.play(url, label);
}

micButton.onclick = async () => {
  if (face.source?.kind === 'microphone') return face.stop();
  hideBanner();
  $('player').pause();
  $('player-box').hidden = true;
  await face.attachMicrophone().catch(() => { /* shown by the error event */ });
};
$('stop').onclick = () => speech.stop();
acceptFiles($('drop'), $('file'), (file) => play(URL.createObjectURL(file), `“${file.name}”`));
listSamples($('samples'), play);

face.ready.then(() => {
  if (!face.avatarChannels) {
    showNote('This model has no avatar channels (it predates their calibration), so the 3D head cannot move; ' +
      'the 2D face still speaks. A model trained by a newer mouthpiece train has them.');
  }
  requestAnimationFrame(blink);
}, () => { /* shown by the error event */ });
if (avatarUrl && !talkingHead) loadAvatar(avatarUrl);
