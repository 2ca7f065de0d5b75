// A TypeScript page that embeds mouthpiece, importing it by package name as a
// consumer would (tsc resolves 'mouthpiece/...' through package.json's
// exports, the package referring to itself). Type-checked, never run, by
// tests/js/types.test.mjs. Each @ts-expect-error must be an error, so the
// types cannot silently become `any`.
import type { FaceFrame, StreamFrame, TalkingFace as TalkingFaceType } from 'mouthpiece';
import { createSynthesizer } from 'mouthpiece';
import { MouthpieceFaceElement } from 'mouthpiece/element';
import { mouthOpening } from 'mouthpiece/face-metrics';
import { FaceError, TalkingFace } from 'mouthpiece/talking-face';
import { driveTalkingHead, talkingHeadAnimation } from 'mouthpiece/talkinghead';

// The tag is registered: querySelector and createElement know its class.
const el = document.querySelector('mouthpiece-face');
if (el) {
  const typed: MouthpieceFaceElement = el;
  typed.addEventListener('frame', (e) => {
    const opening: number = mouthOpening(e.detail.landmarks);
    const at: number = e.detail.time + opening;
    const jaw: number | undefined = e.detail.blendshapes?.[0];  // avatar channels: optional, Float32Array
    // @ts-expect-error: a frame has no such field
    e.detail.phonemes;
    void at;
    void jaw;
  });
  typed.addEventListener('error', (e) => {
    e.preventDefault();
    const kind: 'microphone' | 'webgl' | 'model' | 'audio' | 'other' = e.detail.kind;
    void kind;
  });
  typed.addEventListener('click', (e) => { const x: number = e.clientX; void x; });
}
const made = document.createElement('mouthpiece-face');
made.setAttribute('microphone', '');
made.face?.stop();

// TalkingFace on a canvas of the page's own.
const face: TalkingFaceType = new TalkingFace(document.createElement('canvas'), { model: '/models/grid-s1.mpm', face: '/faces/tutor.mpf' });
face.addEventListener('sourcechange', (e) => { const kind: string | null = e.detail.kind; void kind; });
face.addEventListener('error', (e) => {
  if (e.error instanceof FaceError && e.error.kind === 'microphone') console.warn(e.message);
});
async function lesson(audio: HTMLAudioElement): Promise<void> {
  await face.ready;
  await face.attachMediaElement(audio);
  const buffer = await face.decode(await (await fetch('answer.mp3')).arrayBuffer());
  await face.speak(buffer);
  // @ts-expect-error: speak takes a decoded AudioBuffer, not a URL
  await face.speak('answer.mp3');
  const frame: FaceFrame | null = null;
  void frame;
}
void lesson;

// The synthesiser alone.
async function offline(pcm: Float32Array): Promise<number> {
  const synth = await createSynthesizer();
  const out = synth.synthesize(pcm, 16000, { iterations: 0 });
  const frames: StreamFrame[] = synth.stream().push(pcm, 16000);
  // @ts-expect-error: init is 'bc' or 'hmm'
  synth.synthesize(pcm, 16000, { init: 'viterbi' });
  const names: string[] = synth.avatarChannels?.visemes ?? [];
  const weight: number = out.visemes?.[names.indexOf('PP')] ?? 0;
  return out.frames + frames.length + weight;
}
void offline;

// A TalkingHead avatar driven live and from a recording.
declare const head: { mtAvatar: Record<string, { realtime: number | null; needsUpdate: boolean }> };
const driven = driveTalkingHead(head, face, { which: 'visemes' });
const targets: string[] = driven.targets;
driven.stop();
// @ts-expect-error: 'phonemes' is not a channel kind
driveTalkingHead(head, face, { which: 'phonemes' });
async function recorded(pcm: Float32Array): Promise<number> {
  const synth = await createSynthesizer({ face: new Uint8Array(0) });
  const anim = talkingHeadAnimation(synth.synthesize(pcm, 16000), synth.avatarChannels!);
  return anim.dt.length + targets.length;
}
void recorded;
