// mouthpiece: speech -> photo-real face parameters, in the browser (main thread,
// Worker, AudioWorklet) and in Node. A thin layer over the WebAssembly core
// (web/dist, bindings in src/wasm): argument checks, model loading, and plain
// JS results. Nothing runs at import time that an AudioWorklet scope lacks
// (URL, fetch, TextDecoder, performance): those are only touched when called.
import { fetchBytes } from './fetch-bytes.mjs';
import { loadCore } from './mouthpiece-core.mjs';

// Offline refinement iterations by default: none. The encoder's output alone,
// at its own rate (100 fps), follows the mouth better on held-out GRID clips
// than the paper's refinement at 25 fps (tools/bench/bench_stream.cpp,
// models/README.md), and costs the least.
export const DEFAULT_OFFLINE_ITERATIONS = 0;
// The bound on refinement iterations (the core holds it too): 1000 is far
// past where refinement stops improving.
export const MAX_ITERATIONS = 1000;

const DEFAULT_MODEL = '../models/grid-s1.mpm';  // relative to this module
const inNode = typeof process === 'object' && typeof process.versions?.node === 'string';

let defaultCore;  // one core shared by every synthesiser created without core options

function fail(message) {
  throw new Error(`mouthpiece: ${message}`);
}

function requireInt(value, name, max) {
  if (!Number.isInteger(value) || value < 0 || value > max)
    fail(`${name} must be a whole number in 0..${max}, got ${value}`);
  return value;
}

// A stream or synthesiser dropped without dispose() frees its WebAssembly
// memory when it is garbage-collected (dispose() frees it at once). The
// registry holds only the core handle, never the JS object.
const collected = typeof FinalizationRegistry === 'function'
  ? new FinalizationRegistry((release) => release())
  : { register() {}, unregister() {} };

function requirePcm(pcm, what) {
  if (!(pcm instanceof Float32Array)) fail(`${what}: pcm must be a mono Float32Array`);
}

// The sample rate's range is checked by the core; NaN and non-numbers are
// caught here, since they would turn into 0 or a TypeError on the way in.
function requireRate(sampleRate, what) {
  if (typeof sampleRate !== 'number' || !Number.isFinite(sampleRate) || sampleRate <= 0)
    fail(`${what}: sampleRate must be a positive number of Hz, got ${sampleRate}`);
}

// Core options: a compiled `wasmModule` becomes an instantiateWasm hook (the
// AudioWorklet case: the main thread compiles and posts it); where there is no
// URL the glue must not try to resolve the .wasm's location itself.
const CORE_OPTIONS = ['wasmBinary', 'wasmModule', 'instantiateWasm', 'locateFile'];

function loadCoreWith({ wasmBinary, wasmModule, instantiateWasm, locateFile }) {
  const options = {};
  if (wasmBinary) options.wasmBinary = wasmBinary;
  if (instantiateWasm) options.instantiateWasm = instantiateWasm;
  if (locateFile) options.locateFile = locateFile;
  else if (typeof URL === 'undefined') options.locateFile = (p) => p;
  if (!wasmModule) return loadCore(options);
  // The glue's hook has no error path: a failed instantiation would leave it waiting forever.
  return new Promise((resolve, reject) => {
    options.instantiateWasm = (imports, receive) => {
      WebAssembly.instantiate(wasmModule, imports).then(receive).catch((e) => {
        reject(new Error(`mouthpiece: cannot instantiate options.wasmModule: ${e.message}`));
      });
      return {};
    };
    loadCore(options).then(resolve, reject);
  });
}

function getCore(options) {
  if (CORE_OPTIONS.some((k) => options[k])) return loadCoreWith(options);
  defaultCore ??= loadCoreWith(options).catch((e) => {
    defaultCore = undefined;  // let a later call retry
    throw e;
  });
  return defaultCore;
}

async function readLocal(location) {
  const { readFile } = await import('node:fs/promises');
  return readFile(location);
}

// A file's bytes from a Uint8Array, an ArrayBuffer or a URL string (fetched;
// in Node also a file path or file: URL). `what` names it in errors.
async function fileBytes(value, what) {
  if (value instanceof Uint8Array) return value;
  if (value instanceof ArrayBuffer) return new Uint8Array(value);
  if (typeof value === 'string' || (typeof URL !== 'undefined' && value instanceof URL)) {
    const text = String(value);
    if (inNode && !/^https?:/i.test(text)) return new Uint8Array(await readLocal(text.startsWith('file:') ? new URL(text) : text));
    return fetchBytes(text, what).catch((e) => fail(e.message));
  }
  return fail(`options.${what} must be a Uint8Array, an ArrayBuffer or a URL string`);
}

// The model's bytes; undefined means the bundled model.
async function modelBytes(model) {
  if (model !== undefined) return fileBytes(model, 'model');
  if (typeof URL === 'undefined')
    fail('no URL support in this scope (an AudioWorklet?): pass the model bytes as { model: Uint8Array }');
  const url = new URL(DEFAULT_MODEL, import.meta.url);
  return inNode ? new Uint8Array(await readLocal(url)) : fileBytes(url.href, 'model');
}

/**
 * Loads the core and a model. Options: `model` (Uint8Array | ArrayBuffer | URL
 * string; default the bundled GRID s1 model); `face` (the same kinds: a face
 * file made by `mouthpiece face` from a photo or a video) to draw that person
 * with the model's motion; and for scopes that cannot fetch the .wasm:
 * `wasmBinary` (bytes), `wasmModule` (a compiled WebAssembly.Module),
 * `instantiateWasm`, `locateFile` (Emscripten options).
 */
export async function createSynthesizer(options = {}) {
  const [core, bytes, face] = await Promise.all([
    getCore(options), modelBytes(options.model),
    options.face === undefined || options.face === null ? null : fileBytes(options.face, 'face'),
  ]);
  return new Synthesizer(core, face ? new core.Model(bytes, face) : new core.Model(bytes));
}

export class Synthesizer {
  #core;
  #model;
  #streams = new Set();  // WeakRefs: an undisposed stream does not outlive its last reference

  constructor(core, model) {
    this.#core = core;
    this.#model = model;
    // Streams share the C++ model, so freeing this handle never pulls it from under one.
    collected.register(this, () => model.delete(), this);
    this.fps = model.fps;
    this.paramCount = model.paramCount;
    this.landmarkCount = model.landmarkCount;
    // The avatar channels' names (the core's, in its order), or null if the
    // model predates avatar calibration.
    this.avatarChannels = model.hasAvatar() ? core.avatarChannelNames() : null;
  }

  #live(what) {
    if (!this.#model) fail(`${what}: the synthesiser has been disposed`);
    return this.#model;
  }

  /** Provenance of the model (training data, attribution). */
  get info() {
    return this.#live('info').info();
  }

  /**
   * Offline synthesis of a whole mono recording at any rate in 8-96 kHz:
   * `{ fps, frames, params, landmarks, variance }`, params frames x paramCount
   * and landmarks frames x 2*landmarkCount (x0, y0, ... in video pixels), row-major;
   * at the synthesiser's fps, or 25 with `init: 'hmm'` or refinement `iterations`.
   * With avatar channels also `mouthOpen` (frames), `blendshapes` (frames x
   * avatarChannels.blendshapes.length) and `visemes` (frames x avatarChannels.visemes.length).
   */
  synthesize(pcm, sampleRate, { init = 'bc', iterations = DEFAULT_OFFLINE_ITERATIONS } = {}) {
    const model = this.#live('synthesize');
    requirePcm(pcm, 'synthesize');
    requireRate(sampleRate, 'synthesize');
    if (init !== 'bc' && init !== 'hmm') fail(`synthesize: init must be 'bc' or 'hmm', got ${init}`);
    requireInt(iterations, 'synthesize: iterations', MAX_ITERATIONS);
    const r = model.synthesize(pcm, sampleRate, init, iterations);
    const out = { fps: r.fps, frames: r.frames, params: r.params, landmarks: r.landmarks, variance: r.variance };
    if (r.blendshapes) Object.assign(out, { mouthOpen: r.mouthOpen, blendshapes: r.blendshapes, visemes: r.visemes });
    return out;
  }

  /** A live stream: push audio as it arrives, get each frame once its audio is in. */
  stream(...options) {
    // The look-ahead and refinement options of 0.1 are gone: the model's encoder
    // fixes the look-ahead (latencyMs). Refused rather than ignored.
    if (options.length > 0) fail('stream: takes no options (the look-ahead is the model\'s own; see latencyMs)');
    const model = this.#live('stream');
    const streams = this.#streams;
    let ref = null;
    const stream = new SynthStream(this.#core, model, () => streams.delete(ref), this, this.avatarChannels);
    ref = typeof WeakRef === 'function' ? new WeakRef(stream) : { deref: () => stream };
    streams.add(ref);
    return stream;
  }

  /** The AAM's data for a GPU renderer (see index.d.ts, Appearance). */
  appearance() {
    return this.#live('appearance').appearance();
  }

  /** The AAM's texture of `params` (the CPU reference), RGB over the texture pixels. */
  textureFromParams(params) {
    return this.#live('textureFromParams').textureFromParams(params);
  }

  /** The interior's exemplars and weights for these landmarks (the CPU reference), or null without one. */
  interiorBlend(landmarks) {
    return this.#live('interiorBlend').interiorBlend(landmarks);
  }

  /** Frees the model and every stream made from it; later calls throw. */
  dispose() {
    for (const ref of [...this.#streams]) ref.deref()?.dispose();
    this.#streams.clear();
    if (this.#model) {
      collected.unregister(this);
      this.#model.delete();
    }
    this.#model = null;
  }
}

export class SynthStream {
  #core;
  #model;
  #handle = { stream: null };  // the core stream; what the finalizer frees
  #sampleRate = null;
  #state = 'open';  // 'open' | 'flushed' | 'failed' | 'disposed'
  #failure = '';
  #onDispose;
  #owner;  // the synthesiser, kept alive while this stream is
  #channels;  // numbers of blend shapes and visemes per frame, or null

  constructor(core, model, onDispose, owner, avatarChannels) {
    this.#owner = owner;
    this.#channels = avatarChannels && { blendshapes: avatarChannels.blendshapes.length, visemes: avatarChannels.visemes.length };
    this.#core = core;
    this.#model = model;
    this.fps = model.fps;
    this.#onDispose = onDispose;
    // Probed on a throwaway stream so it is known before the first push
    // (which fixes the sample rate); the value does not depend on the rate.
    // latencyMs: audio after the start of a frame that must arrive before the
    // frame comes out (the encoder's future frames and one analysis window).
    const probe = new core.SynthStream(model, 16000);
    this.latencyMs = probe.latencySeconds * 1000;
    probe.delete();
    const handle = this.#handle;
    collected.register(this, () => {  // captures the handle and the callback, never `this`
      handle.stream?.delete();
      handle.stream = null;
      onDispose();
    }, this);
  }

  /** The vocal tract length warp the stream's front end applies now (1 without VTLN). */
  get warp() {
    return this.#handle.stream ? this.#handle.stream.warp : 1;
  }

  /** The rate fixed by the first push, or null before it. */
  get sampleRate() {
    return this.#sampleRate;
  }

  #check(what) {
    if (this.#state === 'disposed') fail(`${what}: the stream has been disposed`);
    if (this.#state === 'flushed') fail(`${what}: the stream has been flushed; create a new one`);
    if (this.#state === 'failed') fail(`${what}: the stream failed earlier (${this.#failure}); create a new one`);
  }

  // Runs a core call; an error there leaves the C++ stream in an unknown
  // state, so the stream refuses further use.
  #call(run) {
    try {
      return frames(run(), this.#model.paramCount, this.#model.landmarkCount, this.fps, this.#channels);
    } catch (e) {
      this.#state = 'failed';
      this.#failure = e.message;
      throw e;
    }
  }

  /**
   * Feeds a chunk of mono PCM (any length) at `sampleRate`, the same for the
   * whole stream (a change is an Error). Returns the frames it completed:
   * `[{ index, time, params, landmarks, variance }]`, with avatar channels
   * also `mouthOpen`, `blendshapes` and `visemes` (names: the synthesiser's avatarChannels).
   */
  push(chunk, sampleRate) {
    this.#check('push');
    requirePcm(chunk, 'push');
    requireRate(sampleRate, 'push');
    if (this.#sampleRate !== null && sampleRate !== this.#sampleRate)
      fail(`push: sample rate changed from ${this.#sampleRate} to ${sampleRate} Hz mid-stream; create a new stream`);
    if (!this.#handle.stream) {
      this.#handle.stream = new this.#core.SynthStream(this.#model, sampleRate);
      this.#sampleRate = sampleRate;
    }
    return this.#call(() => this.#handle.stream.push(chunk));
  }

  /** Ends the stream: returns the frames still pending. Later pushes throw. */
  flush() {
    this.#check('flush');
    const out = this.#handle.stream ? this.#call(() => this.#handle.stream.finish()) : [];
    this.#state = 'flushed';
    return out;
  }

  dispose() {
    if (this.#state === 'disposed') return;
    collected.unregister(this);
    this.#handle.stream?.delete();
    this.#handle.stream = null;
    this.#state = 'disposed';
    this.#onDispose(this);
  }
}

// A core batch (null: no frame) -> one object per frame (views into the batch's arrays).
function frames(batch, paramCount, landmarkCount, fps, channels) {
  if (batch === null) return [];
  const out = new Array(batch.count);
  const L = 2 * landmarkCount;
  for (let i = 0; i < batch.count; i++) {
    const index = batch.first + i;
    out[i] = {
      index,
      time: index / fps,
      params: batch.params.subarray(i * paramCount, (i + 1) * paramCount),
      landmarks: batch.landmarks.subarray(i * L, (i + 1) * L),
      variance: batch.variance[i],
    };
    if (channels) {
      const B = channels.blendshapes, V = channels.visemes;
      out[i].mouthOpen = batch.mouthOpen[i];
      out[i].blendshapes = batch.blendshapes.subarray(i * B, (i + 1) * B);
      out[i].visemes = batch.visemes.subarray(i * V, (i + 1) * V);
    }
  }
  return out;
}
