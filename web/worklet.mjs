// AudioWorklet processor: runs the WASM streaming synthesiser on the audio
// thread, on whatever is connected to its input, and hands each frame to the
// main thread as soon as it is made: written into shared memory
// (frame-ring.mjs) when the page gave it a ring, posted over its port
// otherwise. The worklet scope cannot fetch, so the main thread sends the
// compiled WebAssembly.Module, the model bytes and any face file's bytes in processorOptions.
//
// A frame: { stream, index, time, contextTime, emitted, variance, level, costMs, params, landmarks
//   [, mouthOpen, blendshapes, visemes] } (the avatar channels when the model has them)
//   stream: the `start` it belongs to; time: start of the frame's audio in
//   seconds from the start of the stream (index / the synthesiser's fps);
//   contextTime: the same instant on the AudioContext clock; emitted: the end
//   of the render quantum whose audio completed the frame, same clock; level:
//   RMS of the frame's input audio; costMs: synthesiser time per frame since
//   the previous frames came out (Date.now, whole milliseconds: the scope has
//   no performance.now; pushes that completed no frame included).
// Messages to the main thread:
//   { type: 'ready', fps, synthesisMs } synthesisMs: the longest a frame
//     waited after the start of its audio, measured on a stream of silence at
//     this context's rate
//   { type: 'frames', frames } (without a ring)
//   { type: 'pong', sentAt } the answer to a ping; sentAt: currentTime then
//   { type: 'error', message }
// Messages from it: { type: 'start', stream } starts a new stream (a new
// source); { type: 'stop' } idles until the next start (nothing is
// synthesised); { type: 'ping' }.
import { FrameRing } from './frame-ring.mjs';
import { createSynthesizer } from './index.mjs';

const QUANTUM = 128;  // samples per process() call

class MouthpieceProcessor extends AudioWorkletProcessor {
  constructor({ processorOptions }) {
    super();
    const { wasmModule, model, face, ring } = processorOptions;
    this.ring = ring ? new FrameRing(ring) : null;
    this.mono = new Float32Array(QUANTUM);
    this.synth = null;
    this.active = false;
    this.streamId = 0;
    this.port.onmessage = ({ data }) => {
      if (data.type === 'ping') {
        this.port.postMessage({ type: 'pong', sentAt: currentTime });
        return;
      }
      this.active = data.type === 'start';
      if (!this.active) return;
      this.streamId = data.stream;
      if (this.synth) this.#newStream();
    };
    createSynthesizer({ model, face, wasmModule })
      .then((synth) => {
        this.synth = synth;
        this.fps = synth.fps;
        const synthesisMs = this.#probe();
        this.#newStream();
        this.port.postMessage({ type: 'ready', fps: this.fps, synthesisMs });
      })
      .catch((e) => this.port.postMessage({ type: 'error', message: e.message }));
  }

  // The longest a frame waits after the start of its audio before it comes
  // out, pushing a second of silence quantum by quantum (which meets the
  // frames at every phase): the frame, the synthesiser's context and
  // look-ahead, the resampler's delay and the quantum it completes in.
  #probe() {
    const stream = this.synth.stream();
    const silence = new Float32Array(QUANTUM);
    let longest = 0;
    for (let pushed = QUANTUM; pushed <= sampleRate; pushed += QUANTUM) {
      for (const f of stream.push(silence, sampleRate)) longest = Math.max(longest, pushed / sampleRate - f.time);
    }
    stream.dispose();
    return 1000 * longest;
  }

  #newStream() {
    this.stream?.dispose();
    this.stream = this.synth.stream();
    this.startTime = null;  // AudioContext time of the stream's first sample
    this.samples = 0;
    this.levels = new Map();  // frame index -> RMS, until the frame comes out
    this.sumSquares = 0;
    this.costMs = 0;
  }

  // Mean of the input's channels (silence when nothing is connected, so the
  // stream's clock keeps pace with the context's).
  #downmix(input, n) {
    const mono = this.mono.length === n ? this.mono : (this.mono = new Float32Array(n));
    mono.fill(0);
    for (const channel of input) for (let i = 0; i < n; i++) mono[i] += channel[i] / input.length;
    return mono;
  }

  // RMS per frame of input, kept until the frame of that index comes out.
  #measure(mono) {
    const perFrame = sampleRate / this.fps;
    for (let i = 0; i < mono.length; i++) {
      this.sumSquares += mono[i] * mono[i];
      const index = Math.floor(this.samples / perFrame);
      this.samples++;
      if (Math.floor(this.samples / perFrame) !== index) {
        this.levels.set(index, Math.sqrt(this.sumSquares / perFrame));
        this.sumSquares = 0;
      }
    }
  }

  process(inputs, outputs) {
    if (!this.stream || !this.active) return true;
    const n = outputs[0][0]?.length ?? QUANTUM;
    const mono = this.#downmix(inputs[0], n);
    this.startTime ??= currentTime;
    this.#measure(mono);
    const t0 = Date.now();
    let frames;
    try {
      frames = this.stream.push(mono, sampleRate);
    } catch (e) {
      this.port.postMessage({ type: 'error', message: e.message });
      this.#newStream();
      return true;
    }
    this.costMs += Date.now() - t0;
    if (!frames.length) return true;
    const costMs = this.costMs / frames.length;
    this.costMs = 0;
    const emitted = currentTime + n / sampleRate;
    const out = frames.map((f) => {
      const level = this.levels.get(f.index) ?? 0;
      this.levels.delete(f.index);
      const frame = {
        stream: this.streamId, index: f.index, time: f.time, contextTime: this.startTime + f.time, emitted,
        variance: f.variance, level, costMs, params: f.params, landmarks: f.landmarks,
      };
      if (f.blendshapes) Object.assign(frame, { mouthOpen: f.mouthOpen, blendshapes: f.blendshapes, visemes: f.visemes });
      return frame;
    });
    if (this.ring) {
      for (const f of out) this.ring.write(f);
    } else {
      // Copies: the views share one batch buffer.
      for (const f of out) {
        for (const key of ['params', 'landmarks', 'blendshapes', 'visemes']) if (f[key]) f[key] = f[key].slice();
      }
      this.port.postMessage({ type: 'frames', frames: out });
    }
    return true;
  }
}

registerProcessor('mouthpiece-synth', MouthpieceProcessor);
