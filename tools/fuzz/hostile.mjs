#!/usr/bin/env node
// The hostile model files of issue 15, made from the shipped model: each is
// one edit an attacker could make, re-sealed with valid checksums. They are
// regression tests (tests/js/hostile.test.mjs loads each natively, under
// AddressSanitizer when that build exists, and in WASM; the fuzz driver
// replays them), made here rather than committed as binaries.
//
//   node tools/fuzz/hostile.mjs [OUT_DIR] [MODEL]   writes OUT_DIR/<name>.mpm
//   node tools/fuzz/hostile.mjs --seed OUT.mpm [--lite] [MODEL]  the fuzzers' seed (fuzzSeed below)
//
// Each entry: name, what it reproduces, the field the refusal must name.
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

import { readContainer, setValues, values, writeContainer } from './container.mjs';

const repoRoot = fileURLToPath(new URL('../..', import.meta.url));
export const shippedModel = path.join(repoRoot, 'models', 'grid-s1.mpm');

function edit(bytes, change) {
  const c = readContainer(bytes);
  change(c);
  return writeContainer(c);
}
const setArray = (name, change) => (c) => {
  const a = c.arrays.get(name);
  const v = values(a);
  change(v);
  setValues(a, v);
};

export const HOSTILE = [
  { name: 'input-dim-int-max', field: 'gp/visual/kernel/input_dim',
    what: 'input_dim 2147483647 overflowed 1 + inputDim in Kernel::addRbf (SIGSEGV)',
    change: setArray('gp/visual/kernel/input_dim', (v) => { v[0] = 2147483647; }) },
  { name: 'input-dim-bit-flip', field: 'gp/audio/kernel/input_dim',
    what: 'one bit flipped in input_dim (8 -> 2^30 + 8): grew to 16.9 GB',
    change: setArray('gp/audio/kernel/input_dim', (v) => { v[0] ^= 1 << 30; }) },
  { name: 'triangle-index-2^30', field: 'aam/triangles',
    what: 'a triangle index of 2^30 overflowed 2*v+1 past the bounds check in warp.cpp (heap-buffer-overflow)',
    change: setArray('aam/triangles', (v) => { v[7] = 2 ** 30; }) },
  { name: 'triangle-index-bit-flip', field: 'aam/triangles',
    what: 'one bit flipped in a triangle index (v | 2^30)',
    change: setArray('aam/triangles', (v) => { v[100] |= 1 << 30; }) },
  { name: 'texture-width-65999998', field: 'aam/texture_width',
    what: 'texture_width 65999998 overflowed a 32-bit width*height in WASM (memory access out of bounds, 1.75 GB kept)',
    change: (c) => c.meta.set('aam/texture_width', '65999998') },
  { name: 'texture-20000x20000', field: 'aam/texture_',
    what: 'a 20000x20000 texture cost 2.3 GB and 3 s before it was refused',
    change: (c) => { c.meta.set('aam/texture_width', '20000'); c.meta.set('aam/texture_height', '20000'); } },
  { name: 'mean-shape-more-points', field: 'aam/texture_frame_shape',
    what: 'mean_shape with more points than the texture frame shape: appearance() returned heap garbage',
    change: (c) => {
      const mean = c.arrays.get('aam/mean_shape');
      const m = values(mean);
      setValues(mean, [...m, ...m.subarray(0, 4)]);
      mean.shape = [m.length + 4];
      const basis = c.arrays.get('aam/shape_basis');
      const b = values(basis);
      const cols = basis.shape[1];
      setValues(basis, [...b, ...b.subarray(0, 4 * cols)]);
      basis.shape = [basis.shape[0] + 4, cols];
    } },
  { name: 'num-mel-bins-1e9', field: 'front/fbank/num_mel_bins',
    what: 'num_mel_bins 1e9 asked for 32 GB',
    change: (c) => c.meta.set('front/fbank/num_mel_bins', '1000000000') },
  { name: 'delta-window-int-max', field: 'front/fbank/delta_window',
    what: 'delta_window 2147483647 took 13 s for 6 s of audio, and again at every stream()',
    change: (c) => c.meta.set('front/fbank/delta_window', '2147483647') },
  { name: 'nan-visual-alpha', field: 'gp/visual/alpha',
    what: 'a NaN in gp/visual/alpha: synthesis exited 0 with empty columns',
    change: setArray('gp/visual/alpha', (v) => { v[17] = NaN; }) },
  { name: 'inf-visual-offset', field: 'gp/visual/offset',
    what: 'an Inf in gp/visual/offset was accepted',
    change: setArray('gp/visual/offset', (v) => { v[3] = Infinity; }) },
  { name: 'nan-kernel-param', field: 'gp/visual/kernel/log_params',
    what: 'a NaN kernel parameter was accepted',
    change: setArray('gp/visual/kernel/log_params', (v) => { v[0] = NaN; }) },
  // Found by the fuzzer after the above were fixed (seed 1, case 1473 of the lite seed).
  { name: 'texture-basis-scale-huge', field: 'aam/texture_basis_scale',
    what: 'a texture basis scale of -3.4e38: the dequantised basis overflowed to Inf and the renderer drew it',
    change: setArray('aam/texture_basis_scale', (v) => { v[13] = -3.4028234663852886e38; }) },
];

// [{ name, field, what, bytes }] from the model's bytes (default: the shipped model).
export function hostileModels(modelBytes = readFileSync(shippedModel)) {
  return HOSTILE.map(({ change, ...h }) => ({ ...h, bytes: edit(modelBytes, change) }));
}

// The fuzzers' seed: the shipped model with a VTLN section in its front end
// (a small reference GMM over its log-mel bins), so one file reaches every
// loader and field. With `lite`
// the model keeps fewer Viterbi states and support points (rows of alpha and
// states, blocks of var_mat: still consistent, its GP sums shorter), so a
// case costs less while every loader and code path is the same.
export function fuzzSeed(modelBytes = readFileSync(shippedModel), { lite = false, states = 32, support = 48 } = {}) {
  const c = readContainer(modelBytes);
  if (lite) cutModel(c, states, support);
  if (!c.meta.has('front/vtln/warps')) addVtln(c, Number(c.meta.get('front/fbank/num_mel_bins')));
  return writeContainer(c);
}

function cutModel(c, states, support) {
  const rows = (name, n) => {
    const a = c.arrays.get(name);
    const [r, cols] = a.shape;
    const keep = Math.min(r, n);
    setValues(a, values(a).subarray(0, keep * cols));
    a.shape = [keep, cols];
    return keep;
  };
  rows('gp/states', states);
  for (const gp of ['audio', 'visual', 'dynamics']) {
    const m = rows(`gp/${gp}/support`, support);
    rows(`gp/${gp}/alpha`, m);
    const v = c.arrays.get(`gp/${gp}/var_mat`);
    const n = v.shape[0], all = values(v), sub = new Float32Array(m * m);
    for (let i = 0; i < m; i++) sub.set(all.subarray(i * n, i * n + m), i * m);
    setValues(v, sub);
    v.shape = [m, m];
  }
  c.meta.set('info/lite', `the shipped model cut to ${states} states and ${support} support points, for fuzzing`);
}

// What VtlnModel::save writes (src/audio/vtln.cpp), with plausible values.
function addVtln(c, dim, components = 4) {
  const f32 = (shape, f) => {
    const n = shape.reduce((a, b) => a * b, 1);
    const a = { dtype: 'f32', shape };
    setValues(a, Float32Array.from({ length: n }, (_, i) => f(i)));
    return a;
  };
  const meta = { warps: '0.9,0.95,1,1.05,1.1', 'gate/margin_db': 6, 'gate/floor_rise_db_per_frame': 0.01,
    forget_frames: 2000, warmup_frames: 10, prior_per_frame: 0.5, hysteresis: 0.1,
    'cmvn/prior_frames': 200, 'cmvn/time_constant_frames': 400 };
  for (const [k, v] of Object.entries(meta)) c.meta.set(`front/vtln/${k}`, String(v));
  c.arrays.set('front/vtln/cmvn/prior_mean', f32([dim], (i) => 3 - 0.1 * i));
  c.arrays.set('front/vtln/cmvn/prior_var', f32([dim], () => 4));
  c.arrays.set('front/vtln/gmm/weights', f32([components], () => 1 / components));
  c.arrays.set('front/vtln/gmm/means', f32([components, dim], (i) => Math.sin(i)));
  c.arrays.set('front/vtln/gmm/variances', f32([components, dim], (i) => 0.5 + (i % 3) * 0.25));
}

if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1])) {
  if (process.argv[2] === '--seed') {
    const [out, ...rest] = process.argv.slice(3);
    const model = rest.find((a) => a !== '--lite');
    writeFileSync(out, fuzzSeed(model ? readFileSync(model) : undefined, { lite: rest.includes('--lite') }));
    process.exit(0);
  }
  const out = process.argv[2] ?? 'hostile-models';
  const model = process.argv[3] ? readFileSync(process.argv[3]) : undefined;
  mkdirSync(out, { recursive: true });
  for (const h of hostileModels(model)) {
    writeFileSync(path.join(out, `${h.name}.mpm`), h.bytes);
    console.log(`${h.name}.mpm  (${h.what}; the refusal names ${h.field})`);
  }
}
