// What every TalkingFace on a page shares: each model downloaded and read
// once per URL, the synthesiser's WebAssembly fetched and compiled once, and
// one AudioContext with the synthesiser's worklet module loaded (a page may
// open only a few contexts, and each would have its own clock and output).
// A failed load is forgotten, so a face made later tries again.
import { FaceError } from './face-error.mjs';
import { fetchBytes } from './fetch-bytes.mjs';
import { createSynthesizer } from './index.mjs';

const wasmUrl = new URL('./dist/mouthpiece.wasm', import.meta.url);
const workletUrl = new URL('./worklet.mjs', import.meta.url);

const loads = new Map();  // key -> promise

function once(key, load) {
  if (!loads.has(key)) {
    const promise = load();
    loads.set(key, promise);
    promise.catch(() => loads.delete(key));
  }
  return loads.get(key);
}

// The bytes at `url`, failures told as the page shows them.
function fetchFacePart(url, what) {
  return fetchBytes(url, what).catch((e) => {
    throw new FaceError('model', e.message, e);
  });
}

/** The synthesiser's compiled WebAssembly.Module. */
export function loadWasm() {
  return once('wasm', () => fetchFacePart(wasmUrl.href, 'synthesiser (WebAssembly)').then((b) => WebAssembly.compile(b)));
}

async function readModel(bytes, faceBytes) {
  let synth;
  try {
    synth = await createSynthesizer({ model: bytes, face: faceBytes, wasmModule: await loadWasm() });
  } catch (e) {
    if (e instanceof FaceError) throw e;
    const what = /face file/.test(e.message) ? 'face file' : 'face model';
    throw new FaceError('model', `The ${what} could not be read: ${e.message}`, e);
  }
  try {
    return {
      bytes, faceBytes, appearance: synth.appearance(), info: synth.info, fps: synth.fps, avatarChannels: synth.avatarChannels,
    };
  } finally {
    synth.dispose();
  }
}

const isUrl = (v) => typeof v === 'string' || v instanceof URL;

/**
 * A model (URL string, URL, or bytes), and optionally a face file (the
 * same kinds; null: the model's own face), read for drawing: { bytes,
 * faceBytes, appearance, info, fps, avatarChannels }. One download per URL
 * and one read per pair of URLs; bytes are read each time.
 */
export function loadModel(model, face = null) {
  const modelBytes = isUrl(model) ? loadBytes(String(model), 'face model') : Promise.resolve(new Uint8Array(model));
  const faceBytes = face === null ? Promise.resolve(null)
    : isUrl(face) ? loadBytes(String(face), 'face file') : Promise.resolve(new Uint8Array(face));
  const read = async () => readModel(await modelBytes, await faceBytes);
  if (!isUrl(model) || (face !== null && !isUrl(face))) return read();
  return once(`model ${model} face ${face}`, read);
}

// The bytes at a URL, downloaded once.
function loadBytes(url, what) {
  return once(`bytes ${url}`, () => fetchFacePart(url, what));
}

let sharedContext = null;  // Promise<AudioContext>
let users = 0;

/**
 * The page's AudioContext with the synthesiser's worklet module, made on the
 * first call (browsers start a context only after a user gesture). Each call
 * that resolves must be matched by one releaseAudioContext(); the last closes it.
 */
export async function acquireAudioContext() {
  users++;  // at once, so that a face handing the context on to its successor keeps it open
  sharedContext ??= (async () => {
    const ctx = new AudioContext({ latencyHint: 'interactive' });
    await ctx.audioWorklet.addModule(workletUrl.href);
    return ctx;
  })();
  const context = sharedContext;
  try {
    return await context;
  } catch (e) {
    users--;
    if (sharedContext === context) sharedContext = null;
    throw e;
  }
}

export function releaseAudioContext() {
  if (--users > 0) return;
  const context = sharedContext;
  sharedContext = null;
  context?.then((ctx) => ctx.close());
}
