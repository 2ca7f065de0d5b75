// TalkingFace: a canvas showing the face speaking whatever audio it is given
// (microphone, an AudioBuffer, an <audio>/<video> element). The synthesiser
// runs in an AudioWorklet (worklet.mjs). Its frames reach this thread through
// shared memory when the page is cross-origin isolated (frame-ring.mjs, read
// on every display frame), over the worklet's port otherwise; the WebGL
// renderer draws them at display rate, each frame held until the next.
//
// Timing. A frame comes out of the synthesiser at most `synthesisMs` after
// the start of its audio (its own frame, the back-constraint's context, the
// look-ahead: measured by the worklet). The microphone's speaker hears no
// playback, so every display frame draws the newest frame: the face trails
// the voice by that plus the delivery. For played sources (files, media
// elements) the sound goes through a DelayNode so that face and sound reach
// the listener together, delayed by what the face needs, measured as the
// source starts: synthesisMs, plus the message hop when frames come over the
// port, minus how far the audio graph renders ahead of what is heard
// (getOutputTimestamp); each display frame draws the frame whose audio is
// being heard. `latency` reports the figures.
import { FaceError } from './face-error.mjs';
import { acquireAudioContext, loadModel, loadWasm, releaseAudioContext } from './face-resources.mjs';
import { FrameRing } from './frame-ring.mjs';
import { FaceRenderer } from './renderer.mjs';
import { FrameTimeline } from './timeline.mjs';

export { FaceError };

const RING_SECONDS = 2;  // of frames in shared memory: what a page that stops drawing (a hidden tab) can catch up on
const RECENT = 100;  // measurements kept for the figures in `latency`
const PINGS = 5;

// The context time being heard now: getOutputTimestamp's position moved on by
// the time since it was taken; without it, the render position less the
// output latency.
function heardTime(ctx) {
  const ts = ctx.getOutputTimestamp?.();
  if (ts?.contextTime > 0) return ts.contextTime + (performance.now() - ts.performanceTime) / 1000;
  return ctx.currentTime - (ctx.outputLatency || ctx.baseLatency || 0);
}

function quantile(values, q) {
  if (!values.length) return null;
  const sorted = [...values].sort((a, b) => a - b);
  return sorted[Math.max(0, Math.ceil(q * sorted.length) - 1)];
}

const MIC_CONSTRAINTS = { audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false } };

function microphoneError(e) {
  const messages = {
    NotAllowedError: 'Microphone access was refused. Allow the microphone for this page (the icon in the address bar) and try again.',
    SecurityError: 'Microphone access was refused. Allow the microphone for this page (the icon in the address bar) and try again.',
    NotFoundError: 'No microphone was found. Plug one in and try again.',
    NotReadableError: 'The microphone is in use by another program or could not be opened.',
  };
  if (!navigator.mediaDevices?.getUserMedia) {
    return new FaceError('microphone', 'This page cannot use a microphone here (it needs https or localhost, and a browser with getUserMedia).', e);
  }
  return new FaceError('microphone', messages[e?.name] ?? `The microphone could not be started: ${e?.message ?? e}`, e);
}

// A media element can feed one MediaElementAudioSourceNode in its life.
const elementSources = new WeakMap();

export class TalkingFace extends EventTarget {
  #pong = null;  // the waiting ping's resolver

  // `options`: model (URL string or bytes); face (URL string or bytes of a
  // face file from `mouthpiece face`; null: the model's own face).
  constructor(canvas, { model = new URL('../models/grid-s1.mpm', import.meta.url).href, face = null } = {}) {
    super();
    this.canvas = canvas;
    this.options = { model, face };
    // synthMs: synthesiser time over all `frames`; lostFrames: overwritten in
    // shared memory before this page read them; draws, lateDraws: display
    // frames of a played source, and those whose frame had not arrived (the
    // previous one was held).
    this.stats = { fps: 0, renderMs: 0, synthMsPerFrame: 0, synthMs: 0, frames: 0, lostFrames: 0, draws: 0, lateDraws: 0 };
    // The last RECENT measurements, ms: delivery (a frame's emission to its
    // arrival here), lag (the start of the drawn frame's audio to the draw, live
    // sources), ahead (the graph's render position less the heard one).
    this.recent = { delivery: [], lag: [], ahead: [] };
    this.soundDelayParts = null;
    this.source = null;  // { kind, node, audible, stop() }
    this.streamId = 0;  // of the current source: frames of earlier ones are dropped
    this.ready = this.#load();
    this.ready.catch((e) => this.#fail(e));
  }

  // Model, core and renderer (model and core shared with the page's other
  // faces); the audio graph waits for the first source (browsers start an
  // AudioContext only after a user gesture).
  async #load() {
    const [{ bytes, faceBytes, appearance, info, fps, avatarChannels }, wasmModule] = await Promise.all([
      loadModel(this.options.model, this.options.face), loadWasm()]);
    Object.assign(this, { modelBytes: bytes, faceBytes, wasmModule, appearance, info, fps, avatarChannels });
    try {
      this.renderer = new FaceRenderer(this.canvas, appearance);
    } catch (e) {
      throw new FaceError('webgl', e.message, e);
    }
    this.timeline = new FrameTimeline();
    this.neutral = { params: new Float32Array(appearance.paramCount), landmarks: appearance.meanShape };
    this.#startAnimation();
  }

  #fail(e) {
    const error = e instanceof FaceError ? e : new FaceError('audio', e.message ?? String(e), e);
    this.lastError = error;
    this.dispatchEvent(Object.assign(new Event('error'), { error, message: error.message }));
    return error;
  }

  // This face's synthesiser worklet and sound delay in the page's shared
  // AudioContext, made once.
  async #audio() {
    await this.ready;
    this.audioReady ??= (async () => {
      const ctx = await acquireAudioContext();
      if (this.disposed) {
        releaseAudioContext();
        throw new FaceError('audio', 'The face was removed from the page before its audio started.');
      }
      this.holdsContext = true;
      const { node, ring } = this.#worklet(ctx);
      node.connect(ctx.destination);  // silent; keeps the node pulled by the graph
      const ready = await new Promise((resolve, reject) => {
        node.port.onmessage = ({ data }) => {
          if (data.type === 'ready') resolve(data);
          else if (data.type === 'error') reject(new FaceError('model', `The synthesiser could not start: ${data.message}`));
        };
      });
      node.port.onmessage = ({ data }) => this.#onWorkletMessage(data);
      const delay = new DelayNode(ctx, { maxDelayTime: 1 });
      delay.connect(ctx.destination);
      this.ring = ring;
      this.ringNext = 0;
      if (ring) this.drainTimer = setInterval(() => this.#drain(), 250);  // a hidden page gets no animation frames
      this.audio = { ctx, node, delay, synthesisMs: ready.synthesisMs };
      return this.audio;
    })();
    return this.audioReady;
  }

  // The synthesiser's node, writing to shared memory where this page may
  // share it (cross-origin isolated), else posting to its port.
  #worklet(ctx) {
    const { modelBytes: model, faceBytes: face, wasmModule, appearance: a } = this;
    const make = (ring) => new AudioWorkletNode(ctx, 'mouthpiece-synth', {
      numberOfInputs: 1, numberOfOutputs: 1, outputChannelCount: [1],
      processorOptions: { model, face, wasmModule, ring: ring?.options },
    });
    if (globalThis.crossOriginIsolated) {
      const arrays = { params: a.paramCount, landmarks: 2 * a.pointCount };
      if (this.avatarChannels) Object.assign(arrays, { blendshapes: this.avatarChannels.blendshapes.length, visemes: this.avatarChannels.visemes.length });
      const ring = FrameRing.create({ seconds: RING_SECONDS, fps: this.fps, arrays });
      try {
        return { node: make(ring), ring };
      } catch { /* a browser that cannot send shared memory to the worklet: the port, then */ }
    }
    return { node: make(null), ring: null };
  }

  #record(kind, ms) {
    const values = this.recent[kind];
    values.push(ms);
    if (values.length > RECENT) values.shift();
  }

  /**
   * The live figures, ms (null before the audio starts): `delivery` ('shared
   * memory' or 'message port'), `synthesisMs` (the longest a frame waits
   * after the start of its audio), `deliveryMs` (median, a frame's emission
   * to its arrival on this thread), `faceLagMs` (median, the start of the
   * drawn frame's audio to its draw, live sources), `aheadMs` (median, the
   * graph's render position less the heard one), `soundDelayMs` (played
   * sources' delay) and `soundDelayParts` ({ synthesisMs, hopMs, outputMs }:
   * what that delay was made of when the source started). All on the
   * AudioContext clock.
   */
  get latency() {
    if (!this.audio) return null;
    const { delivery, lag, ahead } = this.recent;
    return {
      delivery: this.ring ? 'shared memory' : 'message port', synthesisMs: this.audio.synthesisMs,
      deliveryMs: quantile(delivery, 0.5), faceLagMs: quantile(lag, 0.5), aheadMs: quantile(ahead, 0.5),
      soundDelayMs: 1000 * this.audio.delay.delayTime.value, soundDelayParts: this.soundDelayParts,
    };
  }

  // The delay that brings a played source's sound and face together, in
  // seconds: the longest a frame waits for its audio, plus (over the port)
  // the 95th percentile of the hop, less the least the graph was seen to
  // render ahead of what is heard (sound the output holds anyway).
  #soundDelay() {
    const hopMs = this.ring ? 0 : quantile(this.recent.delivery, 0.95) ?? 0;
    const outputMs = this.recent.ahead.length ? Math.min(...this.recent.ahead) : 0;
    this.soundDelayParts = { synthesisMs: this.audio.synthesisMs, hopMs, outputMs };
    return Math.max(0, this.audio.synthesisMs + hopMs - outputMs) / 1000;
  }

  #onWorkletMessage(data) {
    if (data.type === 'error') return this.#fail(new FaceError('audio', `Synthesis failed: ${data.message}`));
    if (data.type === 'frames') this.#receive(data.frames);
    if (data.type === 'pong') this.#pong?.(data);
  }

  // The port's hop before any frame has come over it: a few pings, each pong
  // timed from the audio thread's currentTime to this thread's (so the
  // context must be running).
  async #measureHop() {
    const { ctx, node } = this.audio;
    for (let i = 0; i < PINGS; i++) {
      const { sentAt } = await new Promise((resolve) => {
        this.#pong = resolve;
        node.port.postMessage({ type: 'ping' });
      });
      this.#record('delivery', 1000 * (ctx.currentTime - sentAt));
    }
    this.#pong = null;
  }

  // Frames written to shared memory since the last read.
  #drain() {
    if (!this.ring) return;
    const { frames, next, lost } = this.ring.read(this.ringNext);
    this.ringNext = next;
    this.stats.lostFrames += lost;
    if (frames.length) this.#receive(frames);
  }

  #receive(frames) {
    const now = this.audio.ctx.currentTime;
    for (const f of frames) {
      if (f.stream !== this.streamId) continue;  // made before the current source was attached
      this.stats.frames++;
      this.stats.synthMs += f.costMs;
      // Running mean over about a second of frames.
      this.stats.synthMsPerFrame += (f.costMs - this.stats.synthMsPerFrame) * Math.min(1, 1 / this.fps);
      this.#record('delivery', 1000 * (now - f.emitted));
      const detail = { time: f.time, index: f.index, params: f.params, landmarks: f.landmarks, variance: f.variance, level: f.level, contextTime: f.contextTime, emitted: f.emitted };
      if (f.blendshapes) Object.assign(detail, { mouthOpen: f.mouthOpen, blendshapes: f.blendshapes, visemes: f.visemes });
      this.timeline.push({ time: f.contextTime, frame: detail });
      this.dispatchEvent(new CustomEvent('frame', { detail }));
    }
  }

  // Connects `sourceNode` to the synthesiser (and, if `audible`, through the
  // delay to the speakers), replacing the current source.
  async #attach(kind, makeSource, { audible, stopSource = () => {} }) {
    const audio = await this.#audio();
    this.stop();
    await audio.ctx.resume();
    if (audible && !this.ring && !this.recent.delivery.length) await this.#measureHop();
    const node = await makeSource(audio.ctx);
    audio.node.port.postMessage({ type: 'start', stream: ++this.streamId });
    this.timeline.clear();
    if (audible) audio.delay.delayTime.value = this.#soundDelay();
    node.connect(audio.node);
    if (audible) node.connect(audio.delay);
    this.source = {
      kind, node, audible,
      stop: () => {
        // Only this face's connections: a media element's node may feed another face too.
        node.disconnect(audio.node);
        if (audible) node.disconnect(audio.delay);
        stopSource(node);
      },
    };
    this.dispatchEvent(new CustomEvent('sourcechange', { detail: { kind } }));
    return this.source;
  }

  /**
   * Opens this face's audio graph now (in the page's shared AudioContext)
   * rather than at its first source; resolves when the synthesiser is ready.
   */
  async startAudio() {
    try {
      await this.#audio();
    } catch (e) {
      throw this.#fail(e);
    }
  }

  /** Live face from the microphone. Rejects (and fires `error`) if it is refused. */
  async attachMicrophone() {
    let stream;
    try {
      await this.ready;
      try {
        stream = await navigator.mediaDevices.getUserMedia(MIC_CONSTRAINTS);
      } catch (e) {
        throw microphoneError(e);
      }
      return await this.#attach('microphone', (ctx) => ctx.createMediaStreamSource(stream), {
        audible: false,
        stopSource: () => stream.getTracks().forEach((t) => t.stop()),
      });
    } catch (e) {
      throw this.#fail(e);
    }
  }

  /** Drives the face from an <audio> or <video> element (whose sound is then delayed to match). */
  async attachMediaElement(element) {
    try {
      return await this.#attach('media', (ctx) => {
        let source = elementSources.get(element);
        if (!source || source.context !== ctx) {
          source = ctx.createMediaElementSource(element);
          elementSources.set(element, source);
        }
        return source;
      }, { audible: true });
    } catch (e) {
      throw this.#fail(e);
    }
  }

  /** Decodes audio file bytes (any format the browser knows) to an AudioBuffer. */
  async decode(bytes) {
    const { ctx } = await this.#audio();
    try {
      return await ctx.decodeAudioData(bytes instanceof ArrayBuffer ? bytes : bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
    } catch (e) {
      throw this.#fail(new FaceError('audio', `This file could not be decoded as audio (${e.message}).`, e));
    }
  }

  /** Speaks an AudioBuffer; resolves when it has been heard to the end. */
  async speak(audioBuffer) {
    let player;
    const source = await this.#attach('buffer', (ctx) => (player = new AudioBufferSourceNode(ctx, { buffer: audioBuffer })), {
      audible: true,
      stopSource: (node) => { try { node.stop(); } catch { /* not started or already ended */ } },
    });
    const { delay } = await this.#audio();
    const ended = new Promise((resolve) => { player.onended = resolve; });
    player.start();
    await ended;
    await new Promise((resolve) => setTimeout(resolve, delay.delayTime.value * 1000));
    if (this.source === source) this.stop();
  }

  /** Disconnects the current source (and closes the microphone). */
  stop() {
    if (!this.source) return;
    this.source.stop();
    this.audio.node.port.postMessage({ type: 'stop' });
    this.timeline.clear();  // back to the neutral face, not frozen mid-word
    this.source = null;
    this.dispatchEvent(new CustomEvent('sourcechange', { detail: { kind: null } }));
  }

  // The frame to draw now: for a played source the one whose audio is being
  // heard (counting the draws where it has not arrived yet), for a live one
  // the newest.
  #due() {
    const { ctx, delay } = this.audio;
    if (!this.source.audible) {
      const newest = this.timeline.latest;
      if (newest) this.#record('lag', 1000 * (ctx.currentTime - newest.time));
      return newest;
    }
    const t = heardTime(ctx) - delay.delayTime.value;
    const entry = this.timeline.at(t);
    if (entry) {
      this.stats.draws++;
      if (t >= this.timeline.latest.time + 1 / this.fps) this.stats.lateDraws++;
    }
    return entry;
  }

  #startAnimation() {
    let frames = 0, renderTotal = 0, windowStart = performance.now();
    // Redraw every display frame while a source plays; otherwise only when
    // the canvas changed size or the source stopped.
    this.needsDraw = true;
    this.resizeObserver = new ResizeObserver(() => { this.needsDraw = true; });
    this.resizeObserver.observe(this.canvas);
    this.addEventListener('sourcechange', () => { this.needsDraw = true; });
    let dpr = globalThis.devicePixelRatio;
    let shown = null;  // the frame on screen (null: the neutral face)
    const tick = () => {
      if (this.disposed) return;
      this.raf = requestAnimationFrame(tick);
      if (globalThis.devicePixelRatio !== dpr) {  // zoom, or a move to another screen
        dpr = globalThis.devicePixelRatio;
        this.needsDraw = true;
      }
      if (this.source) {
        this.#drain();
        this.#record('ahead', 1000 * (this.audio.ctx.currentTime - heardTime(this.audio.ctx)));
      }
      if (!this.source && !this.needsDraw) return;
      this.needsDraw = false;
      const due = (this.source && this.#due())?.frame ?? null;
      if (due !== shown) {
        shown = due;
        this.dispatchEvent(new CustomEvent('display', { detail: due }));
      }
      const { params, landmarks } = due ?? this.neutral;
      const t0 = performance.now();
      this.renderer.draw(params, landmarks);
      renderTotal += performance.now() - t0;
      frames++;
      const elapsed = performance.now() - windowStart;
      if (elapsed >= 1000) {
        this.stats.fps = (frames * 1000) / elapsed;
        this.stats.renderMs = renderTotal / frames;
        frames = 0;
        renderTotal = 0;
        windowStart = performance.now();
      }
    };
    this.raf = requestAnimationFrame(tick);
  }

  dispose() {
    if (this.disposed) return;
    this.disposed = true;
    cancelAnimationFrame(this.raf);
    clearInterval(this.drainTimer);
    this.resizeObserver?.disconnect();
    this.stop();
    if (this.audio) {
      this.audio.node.disconnect();
      this.audio.delay.disconnect();
    }
    if (this.holdsContext) releaseAudioContext();
    this.holdsContext = false;
    this.renderer?.dispose();
  }
}
