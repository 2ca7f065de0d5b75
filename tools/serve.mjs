#!/usr/bin/env node
// Static server for the browser demo: the repository's web/ and models/, and
// the GRID sample sentences transcoded on request (Chromium cannot play their
// MPEG-1) to WebM in a cache outside the repository. Every response carries
// the headers that make the pages cross-origin isolated (COOP same-origin,
// COEP require-corp), so the synthesiser can hand its frames over in shared
// memory; everything the pages load is same-origin, which COEP allows. Files
// are served whole or by byte range (so the demo's player can seek).
//
//   node tools/serve.mjs            port from $PORT, default 8080
//   $MOUTHPIECE_MODEL               model file served as /models/grid-s1.mpm
//                                   (default models/grid-s1.mpm)
//   $MOUTHPIECE_SHARED              data directory (default ../shared)
//   $MOUTHPIECE_WEB_DIST            WebAssembly build served as /web/dist/
//                                   (default web/dist)
//   $MOUTHPIECE_ISOLATE=0           without those headers (the pages then use
//                                   the message port)
//
// Also importable: startServer({ port, host, model, webDist, isolate }) -> { server, url, close() }.
import { execFile } from 'node:child_process';
import { createReadStream } from 'node:fs';
import { mkdir, readFile, rename, stat } from 'node:fs/promises';
import { createServer } from 'node:http';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { promisify } from 'node:util';

const repoRoot = fileURLToPath(new URL('..', import.meta.url));
const sharedDir = process.env.MOUTHPIECE_SHARED ?? path.join(repoRoot, '..', 'shared');
const gridVideo = path.join(sharedDir, 'data', 'grid-s1', 'video');
const gridAlign = path.join(sharedDir, 'data', 'grid-s1', 'align');
const cacheDir = path.join(tmpdir(), 'mouthpiece-grid-webm');
const run = promisify(execFile);

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.css': 'text/css; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8', '.wasm': 'application/wasm', '.json': 'application/json',
  '.webm': 'video/webm', '.png': 'image/png', '.svg': 'image/svg+xml', '.txt': 'text/plain; charset=utf-8',
};

// Resolves `rel` inside `root`, or null if it would leave it.
function inside(root, rel) {
  const file = path.join(root, path.normalize(decodeURIComponent(rel)));
  return file.startsWith(root + path.sep) ? file : null;
}

// The WebM (VP8 + Opus) of GRID clip `id`, transcoded once; concurrent
// requests share one ffmpeg run, and the file appears atomically.
const transcoding = new Map();
async function gridWebm(id) {
  const out = path.join(cacheDir, `${id}.webm`);
  try {
    await stat(out);
    return out;
  } catch { /* not cached yet */ }
  if (!transcoding.has(id)) {
    const job = (async () => {
      await mkdir(cacheDir, { recursive: true });
      const tmp = `${out}.${process.pid}.tmp.webm`;
      await run('ffmpeg', ['-v', 'error', '-y', '-i', path.join(gridVideo, `${id}.mpg`),
        '-c:v', 'libvpx', '-b:v', '1M', '-deadline', 'realtime', '-cpu-used', '8',
        '-c:a', 'libopus', '-b:a', '96k', tmp]);
      await rename(tmp, out);
      return out;
    })().finally(() => transcoding.delete(id));
    transcoding.set(id, job);
  }
  return transcoding.get(id);
}

// The words of a GRID clip from its alignment ("start end word" lines; sil and sp are pauses).
async function gridWords(id) {
  try {
    const text = await readFile(path.join(gridAlign, `${id}.align`), 'utf8');
    return text.split('\n').map((l) => l.trim().split(/\s+/)[2]).filter((w) => w && w !== 'sil' && w !== 'sp').join(' ');
  } catch {
    return '';
  }
}

// Held-out GRID clips (models/splits/test.txt) whose video is present: [{ id, words }].
async function samples() {
  const text = await readFile(path.join(repoRoot, 'models', 'splits', 'test.txt'), 'utf8');
  const ids = text.split('\n').map((l) => l.trim()).filter((l) => l && !l.startsWith('#'));
  const present = [];
  for (const id of ids) {
    try {
      await stat(path.join(gridVideo, `${id}.mpg`));
      present.push({ id, words: await gridWords(id) });
    } catch { /* clip not in this data directory */ }
  }
  return present;
}

// The file, or the byte range a media element asks for (so players can seek).
async function sendFile(req, res, file) {
  const info = await stat(file);
  if (!info.isFile()) throw Object.assign(new Error('not a file'), { code: 'ENOENT' });
  const headers = { 'content-type': TYPES[path.extname(file)] ?? 'application/octet-stream', 'cache-control': 'no-cache', 'accept-ranges': 'bytes' };
  const [, from, to] = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range ?? '') ?? [];
  let start = 0, end = info.size - 1, status = 200;
  if (from !== undefined && (from || to)) {
    start = from ? Number(from) : Math.max(0, info.size - Number(to));
    end = from && to ? Math.min(Number(to), info.size - 1) : info.size - 1;
    if (start > end) return res.writeHead(416, { 'content-range': `bytes */${info.size}` }).end();
    status = 206;
    headers['content-range'] = `bytes ${start}-${end}/${info.size}`;
  }
  res.writeHead(status, { ...headers, 'content-length': end - start + 1 });
  if (req.method === 'HEAD' || info.size === 0) return res.end();
  createReadStream(file, { start, end }).pipe(res);
}

export function startServer({ port = 8080, host = '127.0.0.1', model = process.env.MOUTHPIECE_MODEL,
                              webDist = process.env.MOUTHPIECE_WEB_DIST, isolate = process.env.MOUTHPIECE_ISOLATE !== '0' } = {}) {
  const modelFile = model ? path.resolve(model) : path.join(repoRoot, 'models', 'grid-s1.mpm');
  const distDir = path.resolve(webDist ?? path.join(repoRoot, 'web', 'dist'));
  const server = createServer(async (req, res) => {
    const url = new URL(req.url, 'http://localhost');
    const p = url.pathname;
    if (isolate) {
      res.setHeader('cross-origin-opener-policy', 'same-origin');
      res.setHeader('cross-origin-embedder-policy', 'require-corp');
    }
    try {
      if (p === '/' || p === '/demo' || p === '/demo/') {
        res.writeHead(302, { location: `/web/demo/${url.search}` }).end();
      } else if (p === '/favicon.ico') {
        res.writeHead(204).end();
      } else if (p === '/api/samples') {
        res.writeHead(200, { 'content-type': 'application/json' }).end(JSON.stringify(await samples()));
      } else if (p === '/models/grid-s1.mpm') {
        await sendFile(req, res, modelFile);
      } else if (/^\/grid\/[a-z0-9]+\.webm$/.test(p)) {
        await sendFile(req, res, await gridWebm(path.basename(p, '.webm')));
      } else if (p.startsWith('/web/dist/')) {
        const file = inside(distDir, p.slice('/web/dist/'.length));
        if (!file) return res.writeHead(404).end('not found');
        await sendFile(req, res, file);
      } else {
        const [, top, rest] = /^\/(web|models)\/(.*)$/.exec(p) ?? [];
        let file = top && inside(path.join(repoRoot, top), rest || '.');
        if (!file) return res.writeHead(404).end('not found');
        if (p.endsWith('/')) file = path.join(file, 'index.html');
        await sendFile(req, res, file);
      }
    } catch (e) {
      if (res.headersSent) return res.destroy(e);
      const missing = e.code === 'ENOENT';
      res.writeHead(missing ? 404 : 500, { 'content-type': 'text/plain; charset=utf-8' })
        .end(missing ? `not found: ${p}` : `server error: ${e.message}`);
    }
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(port, host, () => {
      const url = `http://${host}:${server.address().port}`;
      resolve({ server, url, close: () => new Promise((done) => server.close(done)) });
    });
  });
}

if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1])) {
  const { url } = await startServer({ port: Number(process.env.PORT ?? 8080), host: process.env.HOST ?? '127.0.0.1' });
  console.log(`mouthpiece demo at ${url}/web/demo/  (embed example: ${url}/web/demo/embed.html, latency: ${url}/web/demo/latency.html)`);
}
