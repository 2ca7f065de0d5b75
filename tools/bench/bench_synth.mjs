#!/usr/bin/env node
// Live synthesis cost in the browser build and natively. Prints:
//  - through the package API (WASM): per-frame cost of stream.push in
//    128-sample chunks (the AudioWorklet quantum), and of offline synthesis
//    (the encoder alone, and refined A); model load time; the WASM heap after
//    loading;
//  - the per-frame split into front end, encoder, GP mean and AAM shape from
//    bench_synth_stages, natively and as WASM under Node (if built; see
//    tools/bench/wasm/CMakeLists.txt);
//  - what a page downloads: the JS modules, the .wasm and the model, raw and gzipped.
// Input: held-out GRID s1 clips (models/splits/test.txt), decoded by ffmpeg at 44.1 kHz.
// Usage: node tools/bench/bench_synth.mjs [--clips N] [--seconds S] [--model M.mpm]
//   Figures are CPU time (of this process; of the stage benchmark for the split),
//   the best of repetitions filling S seconds each (default 1): the least
//   disturbed by other jobs on a shared machine.
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';
import { gzipSync } from 'node:zlib';

import { createSynthesizer, DEFAULT_OFFLINE_ITERATIONS } from '../../web/index.mjs';
import { loadCore } from '../../web/mouthpiece-core.mjs';

const repoRoot = fileURLToPath(new URL('../..', import.meta.url));
const { values: opts } = parseArgs({
  options: {
    clips: { type: 'string', default: '3' },
    seconds: { type: 'string', default: '1' },
    model: { type: 'string', default: process.env.MOUTHPIECE_MODEL ?? path.join('models', 'grid-s1.mpm') },
  },
});
const sharedDir = process.env.MOUTHPIECE_SHARED ?? path.join(repoRoot, '..', 'shared');
const modelFile = path.resolve(repoRoot, opts.model);
const minSeconds = Number(opts.seconds);
const RATE = 44100, QUANTUM = 128;

// The clips' audio, mono at RATE, concatenated.
function decodeClips() {
  const ids = readFileSync(path.join(repoRoot, 'models', 'splits', 'test.txt'), 'utf8')
    .split('\n').filter((l) => l && !l.startsWith('#')).slice(0, Number(opts.clips));
  const parts = ids.map((id) => {
    const raw = execFileSync('ffmpeg', ['-v', 'error', '-i', path.join(sharedDir, 'data', 'grid-s1', 'video', `${id}.mpg`),
                                        '-vn', '-ac', '1', '-ar', String(RATE), '-f', 'f32le', '-'], { maxBuffer: 1 << 28 });
    return new Float32Array(raw.buffer.slice(raw.byteOffset, raw.byteOffset + raw.length));
  });
  const all = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
  parts.reduce((at, p) => (all.set(p, at), at + p.length), 0);
  return { samples: all, ids };
}

// CPU time of this process in ms: on a shared machine wall time counts other jobs too.
const cpuMs = () => { const u = process.cpuUsage(); return (u.user + u.system) / 1e3; };
function best(run) {
  run();  // warm-up
  let bestMs = Infinity;
  for (let total = 0, reps = 0; total < minSeconds * 1e3 || reps < 3; reps++) {
    const t0 = cpuMs();
    run();
    const dt = cpuMs() - t0;
    bestMs = Math.min(bestMs, dt);
    total += dt;
  }
  return bestMs;
}

const us = (ms) => `${(ms * 1e3).toFixed(1).padStart(9)} us`;
const kb = (n) => `${(n / 1024).toFixed(0).padStart(6)} KiB`;

const { samples, ids } = decodeClips();
const modelBytes = new Uint8Array(readFileSync(modelFile));
console.log(`model ${path.relative(repoRoot, modelFile)}; audio: ${ids.join(' ')} at ${RATE} Hz (${(samples.length / RATE).toFixed(1)} s)`);

// ---- WASM through the package ----
const t0 = performance.now();
const core = await loadCore();
const coreMs = performance.now() - t0;  // wall: compilation runs on other threads too
const loadMs = best(() => new core.Model(modelBytes).delete());
const synth = await createSynthesizer({ model: modelBytes });
const heapBytes = core.HEAP8.length;

console.log('\nWASM (package API, Node):');
console.log(`  core instantiation ${coreMs.toFixed(0)} ms; model load from bytes ${loadMs.toFixed(1)} ms; heap after load ${(heapBytes / 2 ** 20).toFixed(1)} MiB`);
let frames = 0;
const streamMs = best(() => {
  const stream = synth.stream();
  frames = 0;
  for (let at = 0; at < samples.length; at += QUANTUM) frames += stream.push(samples.subarray(at, at + QUANTUM), RATE).length;
  frames += stream.flush().length;
  stream.dispose();
});
console.log(`  per ${(1000 / synth.fps).toFixed(0)} ms frame, stream.push of ${QUANTUM}-sample chunks ${us(streamMs / frames)}`);
const PUSHES = 10000, empty = new Float32Array(0), idle = synth.stream();
idle.push(samples.subarray(0, QUANTUM), RATE);
const pushMs = best(() => { for (let i = 0; i < PUSHES; i++) idle.push(empty, RATE); });
idle.dispose();
console.log(`  binding overhead per push (empty chunk) ${us(pushMs / PUSHES)}`);
for (const iterations of [0, 20]) {
  let out;
  const ms = best(() => { out = synth.synthesize(samples, RATE, { iterations }); });
  console.log(`  offline synthesis (${iterations} iterations, ${out.fps} fps) per output frame ${us(ms / out.frames)}${iterations === DEFAULT_OFFLINE_ITERATIONS ? ', the default' : ''}`);
}
synth.dispose();

// ---- the stage split, natively and as WASM ----
const tmp = mkdtempSync(path.join(tmpdir(), 'bench-synth-'));
const pcmFile = path.join(tmp, 'audio.f32');
writeFileSync(pcmFile, samples);
const stageArgs = [modelFile, pcmFile, String(RATE), opts.seconds];
const builds = [
  ['native', process.env.MOUTHPIECE_BENCH_STAGES ?? path.join(repoRoot, 'build', 'native', 'tools', 'bench', 'bench_synth_stages'), []],
  ['WASM (Node)', process.env.MOUTHPIECE_BENCH_STAGES_WASM ?? path.join(repoRoot, 'build', 'bench-wasm', 'bench_synth_stages.cjs'), ['node', '--no-experimental-fetch']],  // the glue would fetch() its .wasm in Node 20
];
for (const [what, bin, runner] of builds) {
  if (!existsSync(bin)) {
    console.log(`\n${what} stage split: ${path.relative(repoRoot, bin)} not built, no figure`);
    continue;
  }
  const [cmd, ...args] = [...runner, bin, ...stageArgs];
  console.log(`\n${what} stage split (${path.relative(repoRoot, bin)}):`);
  console.log(execFileSync(cmd, args, { encoding: 'utf8' }).trimEnd());
}
rmSync(tmp, { recursive: true, force: true });

// ---- what a page downloads ----
console.log('\ndownload (a page using the package):');
const files = ['web/index.mjs', 'web/mouthpiece-core.mjs', 'web/dist/mouthpiece.mjs', 'web/dist/mouthpiece.wasm', path.relative(repoRoot, modelFile)];
let raw = 0, gz = 0;
for (const f of files) {
  const bytes = readFileSync(path.join(repoRoot, f));
  const zipped = gzipSync(bytes, { level: 9 }).length;
  raw += bytes.length;
  gz += zipped;
  console.log(`  ${f.padEnd(28)} ${kb(bytes.length)} raw ${kb(zipped)} gzipped`);
}
console.log(`  ${'total'.padEnd(28)} ${kb(raw)} raw ${kb(gz)} gzipped (${(raw / 1e6).toFixed(2)} MB raw)`);
