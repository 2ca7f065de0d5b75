#!/usr/bin/env node
// Static server for the browser demo: the repository's web/ and models/, the
// parts of node_modules/ the 3D pages import (three.js's build/ and
// examples/jsm/, TalkingHead's modules/; nothing else under node_modules/), and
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
//   $MOUTHPIECE_CACHE               the transcode cache (default a private
//                                   directory, mode 0700, under ~/.cache)
//
// Hostile requests: only GET and HEAD (405 otherwise); only regular files
// whose real path (symlinks resolved) lies inside web/, models/, the WASM
// build or one of the module roots; a clip id is transcoded only if its video exists, at most
// MAX_TRANSCODES at once (503 past a short queue); a 500 says only "server
// error" (the details go to the server's log).
//
// Also importable: startServer({ port, host, model, webDist, isolate, root, cacheDir, log })
//   -> { server, url, close(), stats() }.
import { execFile } from 'node:child_process';
import { createReadStream } from 'node:fs';
import { lstat, mkdir, readFile, realpath, rename, stat, unlink } from 'node:fs/promises';
import { createServer } from 'node:http';
import { homedir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { promisify } from 'node:util';

const repoRoot = fileURLToPath(new URL('..', import.meta.url)).replace(/\/$/, '');
const sharedDir = process.env.MOUTHPIECE_SHARED ?? path.join(repoRoot, '..', 'shared');
const gridVideo = path.join(sharedDir, 'data', 'grid-s1', 'video');
const gridAlign = path.join(sharedDir, 'data', 'grid-s1', 'align');
const defaultCache = process.env.MOUTHPIECE_CACHE ??
  path.join(process.env.XDG_CACHE_HOME ?? path.join(homedir(), '.cache'), 'mouthpiece', 'grid-webm');
const run = promisify(execFile);
export const MAX_TRANSCODES = 2;
const MAX_QUEUED = 8;

const TYPES = {
  '.html': 'text/html; charset=utf-8', '.css': 'text/css; charset=utf-8', '.mjs': 'text/javascript; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8', '.wasm': 'application/wasm', '.json': 'application/json',
  '.webm': 'video/webm', '.png': 'image/png', '.svg': 'image/svg+xml', '.txt': 'text/plain; charset=utf-8',
};

// The only parts of node_modules/ served, at /node_modules/<root>.
const MODULE_ROOTS = ['three/build/', 'three/examples/jsm/', '@met4citizen/talkinghead/modules/'];

const httpError = (status, message) => Object.assign(new Error(message), { status });

// The real path of `rel` inside `root` if it is a regular file there (symlinks
// resolved, so none can lead outside), else a 404 error.
async function fileInside(root, rel) {
  let decoded;
  try {
    decoded = decodeURIComponent(rel);
  } catch {
    throw httpError(400, 'bad request');
  }
  if (decoded.includes('\0')) throw httpError(400, 'bad request');
  const notFound = httpError(404, 'not found');
  let file, realRoot;
  try {
    realRoot = await realpath(root);
    file = await realpath(path.join(realRoot, path.normalize(decoded)));
  } catch {
    throw notFound;
  }
  if (!file.startsWith(realRoot + path.sep)) throw notFound;
  const info = await stat(file).catch(() => null);
  if (!info?.isFile()) throw notFound;
  return file;
}

// A directory only this user can use: created 0700, and refused if it is a
// symlink, someone else's, or open to others (a shared /tmp path could be
// planted with symlinks by another user).
async function privateDir(dir) {
  await mkdir(dir, { recursive: true, mode: 0o700 });
  const info = await lstat(dir);
  const mine = typeof process.getuid !== 'function' || info.uid === process.getuid();
  if (!info.isDirectory() || !mine || (info.mode & 0o077) !== 0)
    throw new Error(`cache directory ${dir} is not private (a directory of this user, mode 0700)`);
  return realpath(dir);
}

// At most `limit` jobs at once, `queue` more waiting; past that a 503.
function limiter(limit, queue) {
  let active = 0;
  const waiting = [];
  const stats = { started: 0, maxActive: 0, refused: 0 };
  const release = () => {
    active--;
    waiting.shift()?.();
  };
  async function runLimited(job) {
    if (active >= limit) {
      if (waiting.length >= queue) {
        stats.refused++;
        throw httpError(503, 'busy: too many transcodes at once, try again');
      }
      await new Promise((resolve) => waiting.push(resolve));
    }
    active++;
    stats.started++;
    stats.maxActive = Math.max(stats.maxActive, active);
    try {
      return await job();
    } finally {
      release();
    }
  }
  return { run: runLimited, stats };
}

// The WebM (VP8 + Opus) of GRID clip `id`, transcoded once; concurrent
// requests share one ffmpeg run, and the file appears atomically. Only ids
// whose video exists start ffmpeg.
function gridTranscoder(cacheReady, videoDir) {
  const transcoding = new Map();
  const limit = limiter(MAX_TRANSCODES, MAX_QUEUED);
  async function webm(id) {
    const cache = await cacheReady;
    const out = path.join(cache, `${id}.webm`);
    const cached = await lstat(out).catch(() => null);
    if (cached?.isFile()) return out;
    if (cached) throw new Error(`cache entry ${out} is not a regular file`);
    const source = await fileInside(videoDir, `${id}.mpg`);
    if (!transcoding.has(id)) {
      const job = limit.run(async () => {
        const tmp = `${out}.${process.pid}.${Math.random().toString(36).slice(2)}.tmp.webm`;
        try {
          await run('ffmpeg', ['-v', 'error', '-nostdin', '-n', '-i', `file:${source}`,
            '-c:v', 'libvpx', '-b:v', '1M', '-deadline', 'realtime', '-cpu-used', '8',
            '-c:a', 'libopus', '-b:a', '96k', `file:${tmp}`]);
          await rename(tmp, out);
        } catch (e) {
          await unlink(tmp).catch(() => {});
          throw e;
        }
        return out;
      }).finally(() => transcoding.delete(id));
      transcoding.set(id, job);
    }
    return transcoding.get(id);
  }
  return { webm, stats: limit.stats };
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
async function samples(videoDir) {
  const text = await readFile(path.join(repoRoot, 'models', 'splits', 'test.txt'), 'utf8');
  const ids = text.split('\n').map((l) => l.trim()).filter((l) => l && !l.startsWith('#'));
  const present = [];
  for (const id of ids) {
    try {
      await stat(path.join(videoDir, `${id}.mpg`));
      present.push({ id, words: await gridWords(id) });
    } catch { /* clip not in this data directory */ }
  }
  return present;
}

// The file, or the byte range a media element asks for (so players can seek).
async function sendFile(req, res, file) {
  const info = await stat(file);
  if (!info.isFile()) throw httpError(404, 'not found');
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
                              webDist = process.env.MOUTHPIECE_WEB_DIST, isolate = process.env.MOUTHPIECE_ISOLATE !== '0',
                              root = repoRoot, cacheDir = defaultCache, videoDir = gridVideo,
                              log = (...a) => console.error(...a) } = {}) {
  const modelFile = model ? path.resolve(model) : path.join(root, 'models', 'grid-s1.mpm');
  const distDir = path.resolve(webDist ?? path.join(root, 'web', 'dist'));
  const cacheReady = privateDir(cacheDir);
  cacheReady.catch(() => {});  // reported by the requests that need it
  const grid = gridTranscoder(cacheReady, videoDir);
  const server = createServer(async (req, res) => {
    let p = req.url;
    if (isolate) {
      res.setHeader('cross-origin-opener-policy', 'same-origin');
      res.setHeader('cross-origin-embedder-policy', 'require-corp');
    }
    try {
      if (req.method !== 'GET' && req.method !== 'HEAD') {
        res.writeHead(405, { allow: 'GET, HEAD', 'content-type': 'text/plain; charset=utf-8' }).end('method not allowed');
        return;
      }
      const url = new URL(req.url, 'http://localhost');
      p = url.pathname;
      if (p === '/' || p === '/demo' || p === '/demo/') {
        res.writeHead(302, { location: `/web/demo/${url.search}` }).end();
      } else if (p === '/favicon.ico') {
        res.writeHead(204).end();
      } else if (p === '/api/samples') {
        res.writeHead(200, { 'content-type': 'application/json' }).end(JSON.stringify(await samples(videoDir)));
      } else if (p === '/models/grid-s1.mpm') {
        await sendFile(req, res, modelFile);
      } else if (/^\/grid\/[a-z0-9]{1,32}\.webm$/.test(p)) {
        await sendFile(req, res, await grid.webm(path.basename(p, '.webm')));
      } else if (p.startsWith('/web/dist/')) {
        await sendFile(req, res, await fileInside(distDir, p.slice('/web/dist/'.length)));
      } else if (p.startsWith('/node_modules/')) {
        const rel = p.slice('/node_modules/'.length);
        const served = MODULE_ROOTS.find((r) => rel.startsWith(r));
        if (!served) throw httpError(404, 'not found');
        await sendFile(req, res, await fileInside(path.join(root, 'node_modules', served), rel.slice(served.length)));
      } else {
        const [, top, rest] = /^\/(web|models)\/(.*)$/.exec(p) ?? [];
        if (!top) throw httpError(404, 'not found');
        await sendFile(req, res, await fileInside(path.join(root, top), p.endsWith('/') ? `${rest}index.html` : rest));
      }
    } catch (e) {
      if (res.headersSent) return res.destroy(e);
      const status = e.status ?? (e.code === 'ENOENT' ? 404 : 500);
      // Details (paths, ffmpeg's command line) go to the log, never to the client.
      if (status === 500) log(`serve.mjs: ${req.method} ${p}: ${e.stack ?? e}`);
      const text = status === 404 ? 'not found' : status === 500 ? 'server error' : e.message;
      res.writeHead(status, { 'content-type': 'text/plain; charset=utf-8' }).end(text);
    }
  });
  return new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(port, host, () => {
      const url = `http://${host}:${server.address().port}`;
      resolve({ server, url, close: () => new Promise((done) => server.close(done)), stats: () => ({ ...grid.stats }) });
    });
  });
}

if (process.argv[1] && fileURLToPath(import.meta.url) === path.resolve(process.argv[1])) {
  const { url } = await startServer({ port: Number(process.env.PORT ?? 8080), host: process.env.HOST ?? '127.0.0.1' });
  console.log(`mouthpiece demo at ${url}/web/demo/  (embed example: ${url}/web/demo/embed.html, latency: ${url}/web/demo/latency.html, 3D avatar: ${url}/web/demo/avatar.html)`);
}
