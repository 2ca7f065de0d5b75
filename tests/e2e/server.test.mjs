// The demo server (tools/serve.mjs) under hostile requests: symlinks planted
// in its roots and in its cache, path traversal, node_modules/ beyond the served
// module roots (three.js, TalkingHead), many bad clip ids at once,
// real ones past the transcode bound, other methods, and a failing ffmpeg
// whose details must stay in the server's log.
import assert from 'node:assert/strict';
import { chmodSync, existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { MAX_TRANSCODES, startServer } from '../../tools/serve.mjs';
import { fileURLToPath } from 'node:url';

// (Not ../js/helpers.mjs: this test needs neither the WASM build nor a browser.)
const repoRoot = fileURLToPath(new URL('../..', import.meta.url));
const sharedDir = process.env.MOUTHPIECE_SHARED ?? path.join(repoRoot, '..', 'shared');
const gridS1 = (id) => path.join(sharedDir, 'data', 'grid-s1', 'video', `${id}.mpg`);

const SECRET = 'root:x:0:0';  // what /etc/passwd starts with
let dir, root, logged, server;

function makeRoot() {
  dir = mkdtempSync(path.join(tmpdir(), 'mouthpiece-serve-'));
  root = path.join(dir, 'repo');
  for (const d of ['web/demo', 'web/dist', 'models', 'outside']) mkdirSync(path.join(root, d), { recursive: true });
  writeFileSync(path.join(root, 'web', 'demo', 'index.html'), '<!doctype html><title>demo</title>');
  writeFileSync(path.join(root, 'web', 'ok.txt'), 'inside');
  writeFileSync(path.join(root, 'outside', 'secret.txt'), SECRET);
  writeFileSync(path.join(root, 'models', 'grid-s1.mpm'), 'model');
  symlinkSync('/etc/passwd', path.join(root, 'web', 'passwd.txt'));
  symlinkSync('/etc', path.join(root, 'models', 'etc'));
  symlinkSync('../outside', path.join(root, 'web', 'up'));
  symlinkSync('/etc/passwd', path.join(root, 'web', 'dist', 'mouthpiece.wasm'));
  symlinkSync('ok.txt', path.join(root, 'web', 'alias.txt'));  // inside the root: fine
  // Of node_modules/, only three.js's build/ and examples/jsm/ and TalkingHead's modules/ are served.
  for (const d of ['three/build', 'three/examples/jsm/loaders', 'playwright-core', '@met4citizen/talkinghead/modules']) mkdirSync(path.join(root, 'node_modules', d), { recursive: true });
  writeFileSync(path.join(root, 'node_modules', '@met4citizen', 'talkinghead', 'modules', 'talkinghead.mjs'), 'export class TalkingHead {}');
  writeFileSync(path.join(root, 'node_modules', '@met4citizen', 'talkinghead', 'package.json'), '{"name": "@met4citizen/talkinghead"}');
  writeFileSync(path.join(root, 'node_modules', 'three', 'build', 'three.module.js'), 'export const REVISION = "test";');
  writeFileSync(path.join(root, 'node_modules', 'three', 'examples', 'jsm', 'loaders', 'GLTFLoader.js'), 'export class GLTFLoader {}');
  writeFileSync(path.join(root, 'node_modules', 'three', 'package.json'), '{"name": "three"}');
  writeFileSync(path.join(root, 'node_modules', 'playwright-core', 'package.json'), '{"name": "playwright-core"}');
  symlinkSync('/etc/passwd', path.join(root, 'node_modules', 'three', 'build', 'passwd.js'));
  symlinkSync('../../playwright-core', path.join(root, 'node_modules', 'three', 'build', 'up'));
}

async function get(p, init) {
  const r = await fetch(server.url + p, init);
  return { status: r.status, text: await r.text(), headers: r.headers };
}

before(async () => {
  makeRoot();
  logged = [];
  const cacheDir = path.join(dir, 'cache');
  mkdirSync(cacheDir, { mode: 0o700 });
  symlinkSync('/etc/passwd', path.join(cacheDir, 'bbaf2n.webm'));  // planted in the cache
  server = await startServer({ port: 0, root, model: path.join(root, 'models', 'grid-s1.mpm'), cacheDir,
                               videoDir: path.join(dir, 'video'), log: (...a) => logged.push(a.join(' ')) });
  mkdirSync(path.join(dir, 'video'));
  writeFileSync(path.join(dir, 'video', 'broken.mpg'), 'not a video');
  symlinkSync('/etc/passwd', path.join(dir, 'video', 'sneaky.mpg'));
});
after(async () => {
  await server?.close();
  rmSync(dir, { recursive: true, force: true });
});

test('symlinks inside web/, models/ and web/dist leading outside are not followed', async () => {
  assert.equal((await get('/web/ok.txt')).text, 'inside');
  assert.equal((await get('/web/alias.txt')).text, 'inside');
  for (const p of ['/web/passwd.txt', '/models/etc/passwd', '/web/up/secret.txt', '/web/dist/mouthpiece.wasm']) {
    const r = await get(p);
    assert.equal(r.status, 404, p);
    assert.ok(!r.text.includes(SECRET), p);
  }
});

test('path traversal, encoded or not, stays inside the roots', async () => {
  for (const p of ['/web/../../etc/passwd', '/web/%2e%2e/%2e%2e/etc/passwd', '/web/..%2f..%2f..%2fetc%2fpasswd',
                   '/web/dist/..%2f..%2f..%2f..%2fetc/passwd', '/models/%2e%2e%2foutside%2fsecret.txt',
                   '/web/%00', '/web/%E0%A4%A', '/web/up%2f..%2f..%2foutside/secret.txt']) {
    const r = await get(p);
    assert.ok(r.status === 404 || r.status === 400, `${p}: ${r.status}`);
    assert.ok(!r.text.includes(SECRET), p);
  }
});

test('of node_modules/ only three/build/, three/examples/jsm/ and TalkingHead\'s modules/ are served', async () => {
  const module = await get('/node_modules/three/build/three.module.js');
  assert.equal(module.status, 200);
  assert.match(module.headers.get('content-type'), /^text\/javascript/);
  assert.equal((await get('/node_modules/three/examples/jsm/loaders/GLTFLoader.js')).text, 'export class GLTFLoader {}');
  assert.equal((await get('/node_modules/@met4citizen/talkinghead/modules/talkinghead.mjs')).text, 'export class TalkingHead {}');
  for (const p of ['/node_modules/playwright-core/package.json', '/node_modules/three/package.json', '/node_modules/three/',
                   '/node_modules/@met4citizen/talkinghead/package.json', '/node_modules/@met4citizen/talkinghead/modules/..%2fpackage.json',
                   '/node_modules/three/build/passwd.js', '/node_modules/three/build/up/package.json',
                   '/node_modules/three/build/..%2f..%2fplaywright-core/package.json', '/node_modules/three/build/%2e%2e/package.json',
                   '/node_modules/three%2fbuild%2f..%2fpackage.json', '/node_modules/three/examples/jsm/..%2f..%2fpackage.json']) {
    const r = await get(p);
    assert.ok(r.status === 404 || r.status === 400, `${p}: ${r.status}`);
    assert.ok(!r.text.includes(SECRET) && !r.text.includes('"name"'), p);
  }
});

test('a symlink planted in the transcode cache is not served', async () => {
  const r = await get('/grid/bbaf2n.webm');
  assert.equal(r.status, 500);
  assert.equal(r.text, 'server error');
  assert.ok(logged.some((l) => l.includes('not a regular file')), logged.join('\n'));
});

test('a cache directory others can write to is refused', async () => {
  const open = path.join(dir, 'open-cache');
  mkdirSync(open);
  chmodSync(open, 0o777);
  const log = [];
  const s = await startServer({ port: 0, root, cacheDir: open, videoDir: path.join(dir, 'video'), log: (...a) => log.push(a.join(' ')) });
  try {
    const r = await fetch(`${s.url}/grid/broken.webm`);
    assert.equal(r.status, 500);
    assert.equal(await r.text(), 'server error');
    assert.ok(log.some((l) => l.includes('is not private')), log.join('\n'));
  } finally {
    await s.close();
  }
});

test('30 bad clip ids at once start no ffmpeg', async () => {
  const ids = Array.from({ length: 30 }, (_, i) => `nosuch${i}x${Math.random().toString(36).slice(2, 8)}`);
  const rs = await Promise.all(ids.map((id) => get(`/grid/${id}.webm`)));
  assert.deepEqual(rs.map((r) => r.status), ids.map(() => 404));
  assert.equal(server.stats().started, 0);
  assert.equal((await get('/grid/sneaky.webm')).status, 404);  // a symlinked video leading outside
  assert.equal(server.stats().started, 0);
  assert.equal((await get(`/grid/${'a'.repeat(40)}.webm`)).status, 404);  // overlong ids never reach the disk
});

test('a failing transcode answers a generic 500; the details are in the log', async () => {
  const r = await get('/grid/broken.webm');
  assert.equal(r.status, 500);
  assert.equal(r.text, 'server error');
  assert.ok(!/ffmpeg|\//.test(r.text));
  assert.ok(logged.some((l) => l.includes('ffmpeg') && l.includes('broken')), logged.join('\n'));
});

test('methods other than GET and HEAD get 405', async () => {
  for (const method of ['POST', 'PUT', 'DELETE', 'PATCH', 'OPTIONS']) {
    const r = await get('/models/grid-s1.mpm', { method });
    assert.equal(r.status, 405, method);
    assert.equal(r.headers.get('allow'), 'GET, HEAD');
  }
  assert.equal((await get('/models/grid-s1.mpm', { method: 'HEAD' })).status, 200);
  assert.equal(readFileSync(path.join(root, 'models', 'grid-s1.mpm'), 'utf8'), 'model');  // DELETE did nothing
});

test('real clips requested at once transcode at most MAX_TRANSCODES at a time', async (t) => {
  const ids = readFileSync(path.join(repoRoot, 'models', 'splits', 'test.txt'), 'utf8').split('\n')
    .map((l) => l.trim()).filter((l) => l && !l.startsWith('#') && existsSync(gridS1(l))).slice(0, 5);
  if (ids.length < 3) return t.skip('GRID s1 videos are not in the shared data directory');
  const cacheDir = mkdtempSync(path.join(tmpdir(), 'mouthpiece-serve-cache-'));
  const s = await startServer({ port: 0, cacheDir, log: () => {} });
  try {
    const rs = await Promise.all(ids.map((id) => fetch(`${s.url}/grid/${id}.webm`).then(async (r) => ({ status: r.status, size: (await r.arrayBuffer()).byteLength }))));
    assert.deepEqual(rs.map((r) => r.status), ids.map(() => 200));
    assert.ok(rs.every((r) => r.size > 1000));
    assert.equal(s.stats().started, ids.length);
    assert.ok(s.stats().maxActive <= MAX_TRANSCODES, `max ${s.stats().maxActive} at once`);
  } finally {
    await s.close();
    rmSync(cacheDir, { recursive: true, force: true });
  }
});
