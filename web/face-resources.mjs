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

async function readModel(bytes) {
  let synth;
  try {
    synth = await createSynthesizer({ model: bytes, wasmModule: await loadWasm() });
  } catch (e) {
    throw e instanceof FaceError ? e : new FaceError('model', `The face model could not be read: ${e.message}`, e);
  }
  try {
    return { bytes, appearance: synth.appearance(), info: synth.info, fps: synth.fps, avatarChannels: synth.avatarChannels };
  } finally {
    synth.dispose();
  }
}

/**
 * A model (URL string, URL, or bytes) read for drawing: { bytes, appearance,
 * info, fps }. One download and one read per URL; bytes are read each time.
 */
export function loadModel(model) {
  if (typeof model !== 'string' && !(model instanceof URL)) return readModel(new Uint8Array(model));
  const url = String(model);
  return once(`model ${url}`, async () => readModel(await fetchFacePart(url, 'face model')));
}

let sharedContext = null;  // Promise<AudioContext>
let users = 0;

/**
 * The page's AudioContext with the synthesiser's worklet module, made on the
 * first call (browsers start a context only after a user gesture). Each call
 * that resolves must be matched by one releaseAudioContext(); the last closes it.
 */
export async function acquireAudioContext() {
  sharedContext ??= (async () => {
    const ctx = new AudioContext({ latencyHint: 'interactive' });
    await ctx.audioWorklet.addModule(workletUrl.href);
    return ctx;
  })();
  const context = sharedContext;
  try {
    const ctx = await context;
    users++;
    return ctx;
  } catch (e) {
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
