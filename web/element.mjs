// <mouthpiece-face>: a talking face for any page. Importing this module
// registers the element.
//
//   <script type="module" src=".../web/element.mjs"></script>
//   <mouthpiece-face model="models/grid-s1.mpm" src="speech.mp3"></mouthpiece-face>
//
// Attributes: model (URL of the .mpm; default the package's GRID model),
// face (URL of a face file made by `mouthpiece face` from a photo or video:
// that person speaks with the model's motion; default the model's own face;
// changing model or face loads the new one),
// src (an audio file: the element shows player controls and the face speaks
// it), microphone (shows a button that starts the microphone). Methods:
// attachMicrophone(), attachMediaElement(el), decode(bytes), speak(audioBuffer),
// stop(); `face` is the TalkingFace behind it. Every face on a page shares the
// model download, the compiled WebAssembly and the AudioContext
// (face-resources.mjs).
// Events: `frame` (detail = { time, index, params, landmarks, variance, level,
// contextTime, emitted[, mouthOpen, blendshapes, visemes] }, the avatar
// channels named by face.avatarChannels: time is the start of the frame's audio in seconds
// from the start of the source, index counts frames at the synthesiser's rate
// (face.fps), contextTime is that start and emitted the moment the frame was
// made, both on the AudioContext clock),
// `error` (detail = { message, kind }; the message is shown over the face
// unless a listener calls preventDefault()),
// `ready` once the model is loaded.
import { acquireAudioContext, releaseAudioContext } from './face-resources.mjs';
import { TalkingFace } from './talking-face.mjs';

const STYLE = `
:host { display: inline-block; position: relative; width: 360px; height: 288px; background: #111; }
canvas { display: block; width: 100%; height: 100%; }
.controls { position: absolute; left: 0; right: 0; bottom: 0; display: flex; gap: 6px; padding: 6px; }
.controls:empty { display: none; }
audio { flex: 1; min-width: 0; height: 32px; }
button { font: inherit; padding: 4px 10px; }
.message { position: absolute; inset: 0; display: none; align-items: center; justify-content: center;
  padding: 16px; text-align: center; color: #fff; background: rgba(60, 0, 0, 0.82); font: 15px/1.4 system-ui, sans-serif; }
.message.shown { display: flex; }
`;

export class MouthpieceFaceElement extends HTMLElement {
  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    root.innerHTML = `<style>${STYLE}</style><canvas part="canvas"></canvas>
      <div class="controls" part="controls"></div><div class="message" role="alert" part="message"></div>`;
    this.canvas = root.querySelector('canvas');
    this.controls = root.querySelector('.controls');
    this.messageBox = root.querySelector('.message');
  }

  connectedCallback() {
    if (this.face) return;
    const options = {};
    for (const name of ['model', 'face'])
      if (this.hasAttribute(name)) options[name] = new URL(this.getAttribute(name), document.baseURI).href;
    this.face = new TalkingFace(this.canvas, options);
    this.face.addEventListener('frame', (e) => this.dispatchEvent(new CustomEvent('frame', { detail: e.detail })));
    this.face.addEventListener('error', (e) => this.showError(e.error));
    this.face.ready.then(() => this.dispatchEvent(new Event('ready')), () => {});
    this.#buildControls();
  }

  disconnectedCallback() {
    this.face?.dispose();
    this.face = null;
  }

  static get observedAttributes() { return ['model', 'face']; }

  // Another model or face: a new TalkingFace on a new canvas (the old
  // canvas's WebGL context is lost with the old face).
  // A media element (the player) can feed only the AudioContext it first fed,
  // so the page's context is held over to the new face.
  attributeChangedCallback(name, before, after) {
    if (!this.face || before === after) return;
    const held = this.face.holdsContext ? acquireAudioContext() : null;
    this.face.dispose();
    this.face = null;
    const canvas = document.createElement('canvas');
    canvas.setAttribute('part', 'canvas');
    this.canvas.replaceWith(canvas);
    this.canvas = canvas;
    this.messageBox.classList.remove('shown');
    this.connectedCallback();
    if (held) this.#handOver(held, this.face);
  }

  // Releases the held context once `face` has its own audio graph in it.
  async #handOver(held, face) {
    try {
      await held;
    } catch {
      return;  // no context: the new face opens its own
    }
    try {
      await face.startAudio();
    } catch { /* shown by the error event */ }
    releaseAudioContext();
  }

  #buildControls() {
    this.controls.replaceChildren();
    if (this.hasAttribute('microphone')) {
      const button = document.createElement('button');
      button.textContent = 'Microphone';
      button.onclick = () => (this.face.source?.kind === 'microphone' ? this.stop() : this.attachMicrophone().catch(() => {}));
      this.face.addEventListener('sourcechange', (e) => {
        button.textContent = e.detail.kind === 'microphone' ? 'Stop' : 'Microphone';
      });
      this.controls.append(button);
    }
    const src = this.getAttribute('src');
    if (src) {
      const audio = document.createElement('audio');
      audio.controls = true;
      audio.crossOrigin = 'anonymous';  // else a cross-origin file reaches the synthesiser as silence
      audio.src = new URL(src, document.baseURI).href;
      audio.addEventListener('play', () => {
        if (this.face.source?.node?.mediaElement !== audio) this.attachMediaElement(audio).catch(() => {});
      });
      this.controls.append(audio);
    }
  }

  // Fires `error` for `error` (a FaceError or any Error) and, unless a
  // listener prevented it, shows the message over the face.
  showError(error) {
    const event = new CustomEvent('error', { cancelable: true, detail: { message: error.message, kind: error.kind ?? 'other' } });
    if (!this.dispatchEvent(event)) return;
    this.messageBox.textContent = error.message;
    this.messageBox.classList.add('shown');
  }

  clearError() {
    this.messageBox.classList.remove('shown');
  }

  attachMicrophone() {
    this.clearError();
    return this.face.attachMicrophone();
  }

  attachMediaElement(element) {
    this.clearError();
    return this.face.attachMediaElement(element);
  }

  decode(bytes) {
    return this.face.decode(bytes);
  }

  speak(audioBuffer) {
    this.clearError();
    return this.face.speak(audioBuffer);
  }

  stop() {
    this.face.stop();
  }
}

if (!customElements.get('mouthpiece-face')) customElements.define('mouthpiece-face', MouthpieceFaceElement);
