// The package in headless Chromium: in a page and a module Worker (model and
// wasm fetched by the package itself), and in an AudioWorklet (which cannot
// fetch: the page hands it the compiled module and the model bytes), streaming
// the audio the audio thread delivers. Each must give exactly what Node gives.
import assert from 'node:assert/strict';
import { readFile } from 'node:fs/promises';
import { createServer } from 'node:http';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { launch } from '../e2e/helpers.mjs';

import { createSynthesizer } from '../../web/index.mjs';
import { extractWav, gridS1, modelPath, readWav, repoRoot, tempDir } from './helpers.mjs';

const TYPES = { '.mjs': 'text/javascript', '.wasm': 'application/wasm' };
const RATE = 16000;

// Runs in the worklet: one stream over whatever reaches the input, frames posted as they come.
const PROCESSOR = `
import { createSynthesizer } from '/web/index.mjs';
registerProcessor('mouthpiece-test', class extends AudioWorkletProcessor {
  constructor({ processorOptions: { wasmModule, model } }) {
    super();
    this.pending = [];
    createSynthesizer({ model, wasmModule }).then((synth) => {
      this.stream = synth.stream();
      this.port.postMessage({ type: 'ready', latencyMs: this.stream.latencyMs });
    }, (e) => this.port.postMessage({ type: 'error', message: e.message }));
  }
  process(inputs) {
    const channel = inputs[0][0];
    if (channel) this.pending.push(channel.slice());
    if (this.stream) {
      for (const chunk of this.pending.splice(0)) {
        const frames = this.stream.push(chunk, sampleRate);
        if (frames.length) this.port.postMessage({ type: 'frames', landmarks: frames.map((f) => Array.from(f.landmarks)) });
      }
    }
    return true;
  }
});`;

function serve() {
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, 'http://localhost');
    const send = (body, type) => res.writeHead(200, { 'content-type': type }).end(body);
    if (url.pathname === '/') return send('<!doctype html><title>mouthpiece package test</title>', 'text/html');
    if (url.pathname === '/processor.mjs') return send(PROCESSOR, 'text/javascript');
    if (url.pathname === '/model.mpm') return send(await readFile(modelPath), 'application/octet-stream');
    const file = path.join(repoRoot, path.normalize(url.pathname));
    if (!file.startsWith(path.join(repoRoot, 'web') + path.sep)) return res.writeHead(404).end();
    try {
      send(await readFile(file), TYPES[path.extname(file)] ?? 'application/octet-stream');
    } catch {
      res.writeHead(404).end();
    }
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve(server)));
}

// Offline synthesis in a page or Worker: the package fetches the wasm and the model.
async function synthesizeIn(origin, pcm, rate) {
  const { createSynthesizer } = await import(`${origin}/web/index.mjs`);
  const synth = await createSynthesizer({ model: `${origin}/model.mpm` });
  const out = synth.synthesize(Float32Array.from(pcm), rate, { iterations: 5 });
  synth.dispose();
  return { frames: out.frames, landmarks: Array.from(out.landmarks) };
}

let server, browser, origin, pcm, tmp, node;
before(async () => {
  tmp = tempDir();
  const { samples } = readWav(extractWav(gridS1('bgig8p'), RATE, path.join(tmp.dir, 'clip.wav')));
  pcm = samples;
  const synth = await createSynthesizer({ model: await readFile(modelPath) });
  const offline = synth.synthesize(pcm, RATE, { iterations: 5 });
  // What the worklet gets: the audio in 128-sample quanta, the last one padded with silence.
  const padded = new Float32Array(Math.ceil(pcm.length / 128) * 128);
  padded.set(pcm);
  const stream = synth.stream();
  const streamed = [];
  for (let at = 0; at < padded.length; at += 128) streamed.push(...stream.push(padded.subarray(at, at + 128), RATE));
  node = { offline: { frames: offline.frames, landmarks: Array.from(offline.landmarks) },
           streamed: streamed.map((f) => Array.from(f.landmarks)), padded, latencyMs: stream.latencyMs };
  synth.dispose();
  server = await serve();
  origin = `http://127.0.0.1:${server.address().port}`;
  browser = await launch();
});
after(async () => {
  await browser?.close();
  server?.close();
  tmp?.remove();
});

test('in a page the package fetches its wasm and a model URL and synthesises exactly as in Node', async () => {
  const page = await browser.newPage();
  await page.goto(origin);
  const got = await page.evaluate(`(${synthesizeIn})('${origin}', ${JSON.stringify(Array.from(pcm))}, ${RATE})`);
  assert.deepEqual(got, node.offline);
  await page.close();
});

test('in a module Worker the same', async () => {
  const page = await browser.newPage();
  await page.goto(origin);
  const source = `const run = ${synthesizeIn};
    onmessage = (e) => run(e.data.origin, e.data.pcm, e.data.rate).then(postMessage, (error) => postMessage({ error: error.message }));`;
  const got = await page.evaluate(([src, base, samples, rate]) => new Promise((resolve, reject) => {
    const worker = new Worker(URL.createObjectURL(new Blob([src], { type: 'text/javascript' })), { type: 'module' });
    worker.onmessage = (e) => (e.data.error ? reject(new Error(e.data.error)) : resolve(e.data));
    worker.onerror = (e) => reject(new Error(e.message));
    worker.postMessage({ origin: base, pcm: samples, rate });
  }), [source, origin, Array.from(pcm), RATE]);
  assert.deepEqual(got, node.offline);
  await page.close();
});

test('in an AudioWorklet the stream gives, quantum by quantum, what it gives in Node', async () => {
  const page = await browser.newPage();
  await page.goto(origin);
  const got = await page.evaluate(async ([samples, rate, expected]) => {
    const [wasmModule, model] = await Promise.all([
      WebAssembly.compileStreaming(fetch('/web/dist/mouthpiece.wasm')),
      fetch('/model.mpm').then((r) => r.arrayBuffer()).then((b) => new Uint8Array(b)),
    ]);
    const context = new OfflineAudioContext({ numberOfChannels: 1, length: samples.length, sampleRate: rate });
    await context.audioWorklet.addModule('/processor.mjs');
    const node = new AudioWorkletNode(context, 'mouthpiece-test', { processorOptions: { wasmModule, model } });
    const landmarks = [];
    let latencyMs;
    const done = new Promise((resolve, reject) => {
      node.port.onmessage = ({ data }) => {
        if (data.type === 'error') reject(new Error(data.message));
        if (data.type === 'ready') latencyMs = data.latencyMs;
        if (data.type === 'frames') landmarks.push(...data.landmarks);
        if (landmarks.length >= expected) resolve();
      };
    });
    const buffer = context.createBuffer(1, samples.length, rate);
    buffer.copyToChannel(Float32Array.from(samples), 0);
    const source = new AudioBufferSourceNode(context, { buffer });
    source.connect(node).connect(context.destination);
    source.start();
    await context.startRendering();
    await Promise.race([done, new Promise((_, reject) => setTimeout(() => reject(new Error(`${landmarks.length} of ${expected} frames after rendering`)), 20000))]);
    return { landmarks, latencyMs };
  }, [Array.from(node.padded), RATE, node.streamed.length]);
  assert.equal(got.latencyMs, node.latencyMs);
  assert.equal(got.landmarks.length, node.streamed.length);
  assert.deepEqual(got.landmarks, node.streamed);
  await page.close();
});
