// The loader in headless Chromium, in a page and in a module Worker (where the
// Emscripten glue fetches the .wasm itself): the core must give exactly the
// MFCCs it gives in Node, and readable Errors.
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { createServer } from 'node:http';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { launch } from '../e2e/helpers.mjs';

import { core, extractWav, gridS1, readWav, repoRoot, tempDir } from './helpers.mjs';

const TYPES = { '.mjs': 'text/javascript', '.js': 'text/javascript', '.wasm': 'application/wasm' };

// Serves web/ from the repository, and an empty page at /; records the paths asked for.
const requested = new Set();
function serveWeb() {
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, 'http://localhost');
    requested.add(url.pathname);
    if (url.pathname === '/') {
      res.writeHead(200, { 'content-type': 'text/html' }).end('<!doctype html><title>mouthpiece test</title>');
      return;
    }
    const file = path.join(repoRoot, path.normalize(url.pathname));
    if (!file.startsWith(path.join(repoRoot, 'web') + path.sep)) return res.writeHead(404).end();
    try {
      const body = await readFile(file);
      res.writeHead(200, { 'content-type': TYPES[path.extname(file)] ?? 'application/octet-stream' }).end(body);
    } catch {
      res.writeHead(404).end();
    }
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve(server)));
}

// Runs in the page or in the Worker: MFCCs of `pcm` and the error of bad bytes.
async function useCore(loaderUrl, pcm) {
  const { loadCore } = await import(loaderUrl);
  const core = await loadCore();
  const { data, frames, dim } = core.computeMfcc(Float32Array.from(pcm), 16000, 'model');
  let error;
  try {
    core.inspectContainer(new Uint8Array(64));
  } catch (e) {
    error = `${e.constructor.name}: ${e.message}`;
  }
  return { data: Array.from(data), frames, dim, error };
}

let server, browser, origin, pcm, tmp;
before(async () => {
  tmp = tempDir();
  pcm = readWav(extractWav(gridS1('bbaf2n'), 16000, path.join(tmp.dir, 'clip.wav'))).samples;
  server = await serveWeb();
  origin = `http://127.0.0.1:${server.address().port}`;
  browser = await launch();
});
after(async () => {
  await browser?.close();
  server?.close();
  tmp?.remove();
});

async function expected() {
  const { data, frames, dim } = (await core()).computeMfcc(pcm, 16000, 'model');
  return { data: Array.from(data), frames, dim, error: 'Error: not a mouthpiece file (wrong magic bytes)' };
}

test('in a page the loader fetches the wasm and the core matches Node exactly', async () => {
  const page = await browser.newPage();
  await page.goto(origin);
  requested.clear();
  const got = await page.evaluate(`(${useCore})(${JSON.stringify(`${origin}/web/mouthpiece-core.mjs`)}, ${JSON.stringify(Array.from(pcm))})`);
  assert.deepEqual(got, await expected());
  assert.ok(requested.has('/web/dist/mouthpiece.wasm'), 'the page fetched the .wasm next to the module');
  await page.close();
});

test('in a module Worker the loader works the same', async () => {
  const page = await browser.newPage();
  await page.goto(origin);
  const workerSource = `const useCore = ${useCore};
    onmessage = async (e) => postMessage(await useCore(e.data.loaderUrl, e.data.pcm));`;
  const got = await page.evaluate(([source, loaderUrl, pcmArray]) => new Promise((resolve, reject) => {
    const worker = new Worker(URL.createObjectURL(new Blob([source], { type: 'text/javascript' })), { type: 'module' });
    worker.onmessage = (e) => resolve(e.data);
    worker.onerror = (e) => reject(new Error(e.message));
    worker.postMessage({ loaderUrl, pcm: pcmArray });
  }), [workerSource, `${origin}/web/mouthpiece-core.mjs`, Array.from(pcm)]);
  assert.deepEqual(got, await expected());
  await page.close();
});
