#!/usr/bin/env node
// WASM MFCC throughput, as multiples of real time on one core, for both
// presets from 16 kHz and 44.1 kHz input: offline (one call per buffer) and
// streaming in 128-sample pushes (the AudioWorklet quantum), plus the binding's
// own cost per push. Input: the first N GRID s1 clips (--clips, default 10),
// decoded by ffmpeg. Then runs the native benchmark on the same speech, for
// comparison, if built (build/native/tools/bench/bench_mfcc or $MOUTHPIECE_BENCH_MFCC).
// Usage: node tools/bench/bench_wasm_mfcc.mjs [--clips N] [--seconds S]
//   S: CPU seconds of repetitions per figure (default 2)
import { execFileSync } from 'node:child_process';
import { existsSync, readdirSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';

import { loadCore } from '../../web/mouthpiece-core.mjs';

const { values: opts } = parseArgs({
  options: { clips: { type: 'string', default: '10' }, seconds: { type: 'string', default: '2' } },
});
const repoRoot = fileURLToPath(new URL('../..', import.meta.url));
const sharedDir = process.env.MOUTHPIECE_SHARED ?? path.join(repoRoot, '..', 'shared');
const videoDir = path.join(sharedDir, 'data', 'grid-s1', 'video');
const minSeconds = Number(opts.seconds);  // measuring time per figure

// The clips' audio, mono, at `rate`, concatenated.
function decodeClips(rate) {
  const clips = readdirSync(videoDir).filter((f) => f.endsWith('.mpg')).sort().slice(0, Number(opts.clips));
  const parts = clips.map((clip) => {
    const raw = execFileSync('ffmpeg', ['-v', 'error', '-i', path.join(videoDir, clip), '-vn', '-ac', '1',
                                        '-ar', String(rate), '-f', 'f32le', '-'], { maxBuffer: 1 << 28 });
    return new Float32Array(raw.buffer, raw.byteOffset, raw.length / 4);
  });
  const all = new Float32Array(parts.reduce((n, p) => n + p.length, 0));
  parts.reduce((at, p) => (all.set(p, at), at + p.length), 0);
  return { samples: all, clips: clips.length };
}

// CPU time of this process (user + system) per run of `run`, best and median
// over repetitions filling at least minSeconds. CPU rather than wall time, so
// that other jobs on a shared machine count against the figure less.
const cpuSeconds = () => { const u = process.cpuUsage(); return (u.user + u.system) / 1e6; };
function measure(run) {
  run();  // warm-up (allocation, JIT)
  const times = [];
  for (let total = 0; total < minSeconds || times.length < 3;) {
    const t0 = cpuSeconds();
    run();
    const dt = cpuSeconds() - t0;
    times.push(dt);
    total += dt;
  }
  times.sort((a, b) => a - b);
  return { best: times[0], median: times[times.length >> 1] };
}

const core = await loadCore();
const QUANTUM = 128;
let clipsUsed;
const realTime = (audioSeconds, t) => `${(audioSeconds / t.best).toFixed(0).padStart(6)}x (${(audioSeconds / t.median).toFixed(0)}x)`;
console.log('WASM MFCC throughput, x real time on one core (CPU time; best (median) of repeated runs)');
console.log('  preset  input      audio   offline          streaming, 128-sample pushes');
for (const rate of [44100, 16000]) {
  const { samples, clips } = decodeClips(rate);
  clipsUsed = clips;
  const audioSeconds = samples.length / rate;
  for (const preset of ['kaldi', 'model']) {
    const offline = measure(() => core.computeMfcc(samples, rate, preset));
    const streaming = measure(() => {
      const stream = new core.MfccStream(preset, rate);
      for (let at = 0; at < samples.length; at += QUANTUM) stream.push(samples.subarray(at, at + QUANTUM));
      stream.finish();
      stream.delete();
    });
    console.log(`  ${preset.padEnd(6)}  ${String(rate).padStart(5)} Hz  ${audioSeconds.toFixed(1).padStart(5)} s` +
                `  ${realTime(audioSeconds, offline).padEnd(15)}  ${realTime(audioSeconds, streaming)}`);
  }
}
console.log(`  (input: the first ${clipsUsed} GRID s1 clips, concatenated)`);

// What a push costs beyond the analysis itself: copying in, the call, the result array.
const PUSHES = 100000;
const stream = new core.MfccStream('kaldi', 16000);
const empty = new Float32Array(0);
const overhead = measure(() => { for (let i = 0; i < PUSHES; i++) stream.push(empty); });
stream.delete();
console.log(`binding overhead per MfccStream.push (empty chunk): ${(overhead.best / PUSHES * 1e6).toFixed(2)} us` +
            ` (median ${(overhead.median / PUSHES * 1e6).toFixed(2)} us)`);

const nativeBench = process.env.MOUTHPIECE_BENCH_MFCC ?? path.join(repoRoot, 'build', 'native', 'tools', 'bench', 'bench_mfcc');
if (existsSync(nativeBench)) {
  console.log(`\nnative (${path.relative(repoRoot, nativeBench)}):`);
  // The same speech: the first clip looped to about the same duration.
  const firstClip = path.join(videoDir, readdirSync(videoDir).filter((f) => f.endsWith('.mpg')).sort()[0]);
  console.log(execFileSync(nativeBench, [firstClip, String(3 * clipsUsed)], { encoding: 'utf8' }).trimEnd());
} else {
  console.log(`\nnative: ${path.relative(repoRoot, nativeBench)} not built (tools/build.sh native), no native figure`);
}
