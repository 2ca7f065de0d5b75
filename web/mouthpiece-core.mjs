// Loads the mouthpiece WebAssembly core (dist/mouthpiece.mjs + .wasm) the same
// way everywhere. In pages and module Workers the Emscripten glue fetches the
// .wasm next to itself; Node has no such fetch, so there the bytes are read
// from disk and handed over as `wasmBinary`. Callers in scopes without fetch
// (an AudioWorklet) pass `wasmBinary` or `instantiateWasm` themselves; nothing
// here runs at import time that such a scope lacks (URL, fetch).
import createModule from './dist/mouthpiece.mjs';

const inNode = typeof process === 'object' && typeof process.versions?.node === 'string';

/**
 * Instantiates the core. `options` are Emscripten module options (e.g.
 * `wasmBinary`, `instantiateWasm`, `locateFile`, `print`).
 * Resolves to the module: `inspectContainer`, `computeMfcc`, `MfccStream`, ...
 * Embind objects (e.g. `new core.MfccStream(...)`) must be freed with `.delete()`.
 */
export async function loadCore(options = {}) {
  if (inNode && !options.wasmBinary && !options.instantiateWasm) {
    const { readFile } = await import('node:fs/promises');
    options = { ...options, wasmBinary: await readFile(new URL('./dist/mouthpiece.wasm', import.meta.url)) };
  }
  return createModule(options);
}
