// AudioWorklet processor: runs the WASM streaming synthesiser on the audio
// thread, on whatever is connected to its input, and posts each synthesised
// frame to the main thread. The worklet scope cannot fetch, so the main thread
// sends the compiled WebAssembly.Module and the model bytes in processorOptions.
//
// Messages to the main thread:
//   { type: 'ready', latencyMs, latencyFrames, sampleRate }
//   { type: 'frames', frames: [{ index, time, contextTime, params, landmarks, variance, level }], costMs }
//     time: start of the frame's audio in seconds from the start of the stream;
//     contextTime: the same instant on the AudioContext clock; level: RMS of
//     the frame's input audio; costMs: time spent in the synthesiser since the
//     previous post (pushes that completed no frame included).
//   { type: 'error', message }
// Messages from it: { type: 'start' } starts a new stream (a new source);
// { type: 'stop' } idles until the next start (nothing is synthesised).
import { createSynthesizer } from './index.mjs';

const FPS = 25;

class MouthpieceProcessor extends AudioWorkletProcessor {
  constructor({ processorOptions }) {
    super();
    const { wasmModule, model, lookahead, iterations } = processorOptions;
    this.streamOptions = { lookahead, iterations };
    this.mono = new Float32Array(128);
    this.synth = null;
    this.active = false;
    this.port.onmessage = ({ data }) => {
      this.active = data.type === 'start';
      if (this.active && this.synth) this.#newStream();
    };
    createSynthesizer({ model, wasmModule })
      .then((synth) => {
        this.synth = synth;
        this.#newStream();
        this.port.postMessage({ type: 'ready', latencyMs: this.stream.latencyMs, latencyFrames: this.stream.latencyFrames, sampleRate });
      })
      .catch((e) => this.port.postMessage({ type: 'error', message: e.message }));
  }

  #newStream() {
    this.stream?.dispose();
    this.stream = this.synth.stream(this.streamOptions);
    this.startTime = null;  // AudioContext time of the stream's first sample
    this.samples = 0;
    this.levels = new Map();  // frame index -> RMS, until the frame comes out
    this.sumSquares = 0;
    this.costMs = 0;  // synthesiser time since the last post (Date: the scope has no performance.now)
  }

  // Mean of the input's channels (silence when nothing is connected, so the
  // stream's clock keeps pace with the context's).
  #downmix(input, n) {
    const mono = this.mono.length === n ? this.mono : (this.mono = new Float32Array(n));
    mono.fill(0);
    for (const channel of input) for (let i = 0; i < n; i++) mono[i] += channel[i] / input.length;
    return mono;
  }

  // RMS per 40 ms of input, kept until the frame of that index is posted.
  #measure(mono) {
    const perFrame = sampleRate / FPS;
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
    const n = outputs[0][0]?.length ?? 128;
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
    if (frames.length) {
      const costMs = this.costMs;
      this.costMs = 0;
      const out = frames.map((f) => {
        const level = this.levels.get(f.index) ?? 0;
        this.levels.delete(f.index);
        return {
          index: f.index, time: f.time, contextTime: this.startTime + f.time, variance: f.variance, level,
          params: f.params.slice(), landmarks: f.landmarks.slice(),  // copies: the views share one batch buffer
        };
      });
      this.port.postMessage({ type: 'frames', frames: out, costMs });
    }
    return true;
  }
}

registerProcessor('mouthpiece-synth', MouthpieceProcessor);
