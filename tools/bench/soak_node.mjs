#!/usr/bin/env node
// Soak: one stream of the npm package, in Node, for a long time at real-time
// pace (128-sample quanta at 44.1 kHz, as an AudioWorklet delivers them),
// printing every minute the memory (process RSS, JS heap, WASM memory) and
// the per-frame cost (mean and 99th percentile of the push time per frame
// emitted, wall clock; and the process's CPU time per frame, which a busy
// machine's preemption does not inflate), and counting non-finite outputs.
// Flat columns are the pass.
//
//   node tools/bench/soak_node.mjs [--minutes 60] [--fast]
// --fast pushes as fast as it can (the same audio-hours, sooner).
// Audio: held-out GRID s1 speech with pauses, looped (a synthetic voice-like
// signal where the shared data is missing).
import { existsSync } from 'node:fs';
import { performance } from 'node:perf_hooks';

import { createSynthesizer } from '../../web/index.mjs';
import { gridS1, readWav, speechWithPauses, tempDir } from '../../tests/e2e/helpers.mjs';

const arg = (name, fallback) => {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? Number(process.argv[i + 1]) : fallback;
};
const minutes = arg('minutes', 60);
const fast = process.argv.includes('--fast');
const RATE = 44100, QUANTUM = 128;

function audio() {
  if (existsSync(gridS1('bbaf2n'))) {
    const tmp = tempDir();
    try {
      return { samples: readWav(speechWithPauses(tmp.dir).file).samples, what: 'GRID s1 held-out speech with pauses' };
    } finally {
      tmp.remove();
    }
  }
  const s = new Float32Array(RATE * 8);
  for (let i = 0; i < s.length; i++) {
    const t = i / RATE;
    s[i] = 0.3 * Math.sin(2 * Math.PI * (120 + 40 * Math.sin(t)) * t) * Math.max(0, Math.sin(2 * Math.PI * 0.7 * t));
  }
  return { samples: s, what: 'synthetic voiced signal' };
}

const { samples, what } = audio();
const synth = await createSynthesizer();
const stream = synth.stream();
const wasmMiB = () => {
  // The core's memory: the largest WebAssembly.Memory-backed ArrayBuffer Node reports is close enough;
  // process.memoryUsage().arrayBuffers includes it.
  return process.memoryUsage().arrayBuffers / 2 ** 20;
};
console.log(`soak: ${minutes} min, ${fast ? 'as fast as possible' : 'real time'}, latency ${stream.latencyMs} ms, ${what} (${(samples.length / RATE).toFixed(1)} s looped), ${RATE} Hz in ${QUANTUM}-sample pushes`);
console.log('  min  audio_s   frames  rss_MiB  heap_MiB  buffers_MiB  us/frame(mean)  us/frame(p99)  cpu_us/frame  nonfinite');

let at = 0, frames = 0, nonFinite = 0, audioSeconds = 0;
let windowCosts = [], windowFrames = 0, windowCpu = process.cpuUsage();
const start = performance.now();
const chunk = new Float32Array(QUANTUM);
function pushQuantum() {
  for (let i = 0; i < QUANTUM; i++) {
    chunk[i] = samples[at];
    at = at + 1 === samples.length ? 0 : at + 1;
  }
  const t0 = performance.now();
  const out = stream.push(chunk, RATE);
  const dt = performance.now() - t0;
  audioSeconds += QUANTUM / RATE;
  if (out.length) {
    for (const f of out) {
      frames++;
      windowFrames++;
      for (const v of f.params) if (!Number.isFinite(v)) { nonFinite++; break; }
      for (const v of f.landmarks) if (!Number.isFinite(v)) { nonFinite++; break; }
      if (!Number.isFinite(f.variance)) nonFinite++;
    }
    windowCosts.push((dt * 1000) / out.length);
  } else if (windowCosts.length) {
    windowCosts[windowCosts.length - 1] += (dt * 1000);  // a push that emitted nothing counts to the last frame
  }
}
function report(minute) {
  const m = process.memoryUsage();
  const sorted = [...windowCosts].sort((a, b) => a - b);
  const mean = sorted.reduce((s, v) => s + v, 0) / Math.max(1, sorted.length);
  const p99 = sorted[Math.floor(0.99 * (sorted.length - 1))] ?? 0;
  const cpu = process.cpuUsage(windowCpu);
  const cpuPerFrame = (cpu.user + cpu.system) / Math.max(1, windowFrames);
  console.log(`  ${String(minute).padStart(3)}  ${audioSeconds.toFixed(0).padStart(7)}  ${String(frames).padStart(7)}  ${(m.rss / 2 ** 20).toFixed(1).padStart(7)}  ${(m.heapUsed / 2 ** 20).toFixed(1).padStart(8)}  ${wasmMiB().toFixed(1).padStart(11)}  ${mean.toFixed(1).padStart(14)}  ${p99.toFixed(1).padStart(13)}  ${cpuPerFrame.toFixed(1).padStart(12)}  ${nonFinite}`);
  windowCosts = [];
  windowFrames = 0;
  windowCpu = process.cpuUsage();
}

const quantumMs = (1000 * QUANTUM) / RATE;
let minute = 0;
await new Promise((resolve) => {
  const tick = () => {
    const elapsed = performance.now() - start;
    const due = fast ? audioSeconds + 60 : elapsed / 1000;  // fast: a minute of audio per tick
    while (audioSeconds < due) pushQuantum();
    const progress = fast ? audioSeconds / 60 : elapsed / 60000;
    while (minute < Math.floor(progress)) report(++minute);
    if (progress >= minutes) return resolve();
    setTimeout(tick, fast ? 0 : Math.max(1, quantumMs * 8));
  };
  tick();
});
stream.dispose();
synth.dispose();
console.log(`soak done: ${frames} frames, ${nonFinite} non-finite, ${((performance.now() - start) / 60000).toFixed(1)} min of wall time`);
