// Embedding, in headless Chromium: several faces on one page share one model
// download, one WebAssembly fetch and one AudioContext; and every HTML
// example of README's "Embed in a page" runs as it is written, with the
// package served at node_modules/mouthpiece/ beside it.
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { createServer } from 'node:http';
import path from 'node:path';
import { after, before, test } from 'node:test';

import { collectErrors, extractWav, gridS1, launch, modelFile, repoRoot, serve, tempDir } from './helpers.mjs';

const TYPES = { '.mjs': 'text/javascript', '.wasm': 'application/wasm', '.mpm': 'application/octet-stream' };

let server, tmp, speech;
before(async () => {
  tmp = tempDir();
  speech = readFileSync(extractWav(gridS1('bbws9s'), 44100, path.join(tmp.dir, 'speech.wav')));
  server = await serve();
});
after(async () => {
  await server?.close();
  tmp?.remove();
});

// Counts the page's AudioContexts as they are made.
function countAudioContexts() {
  window.__contexts = 0;
  const Base = window.AudioContext;
  window.AudioContext = class extends Base {
    constructor(...args) {
      super(...args);
      window.__contexts++;
    }
  };
}

// A page at /`name` on the demo server's origin (a route: nothing else it loads needs one).
async function routePage(page, name, html) {
  await page.route(`${server.url}/${name}`, (route) => route.fulfill({ contentType: 'text/html', body: html }));
  return `${server.url}/${name}`;
}

// A site with the package installed: `pages` ({ name: html }) at the root,
// node_modules/mouthpiece/ (the repository's web/ and models/) beside them,
// and the examples' audio files (a GRID sentence). A server of its own, since
// AudioWorklet modules bypass Playwright's routes.
function siteWithPackage(pages) {
  const server = createServer((req, res) => {
    const p = new URL(req.url, 'http://localhost').pathname;
    const send = (type, body) => res.writeHead(200, { 'content-type': type }).end(body);
    if (p === '/favicon.ico') return res.writeHead(204).end();
    if (pages[p.slice(1)]) return send('text/html', pages[p.slice(1)]);
    if (/^\/(lesson-1|answer)\.mp3$/.test(p)) return send('audio/wav', speech);
    const [, rel] = /^\/node_modules\/mouthpiece\/((?:web|models)\/[\w./-]+)$/.exec(p) ?? [];
    if (!rel || rel.includes('..')) return res.writeHead(404).end();
    try {
      send(TYPES[path.extname(rel)], readFileSync(rel === 'models/grid-s1.mpm' ? modelFile() : path.join(repoRoot, rel)));
    } catch {
      res.writeHead(404).end();
    }
  });
  return new Promise((resolve) => server.listen(0, '127.0.0.1', () => resolve({
    url: `http://127.0.0.1:${server.address().port}`,
    close: () => new Promise((done) => server.close(done)),
  })));
}

// Starts a source by running `start` in the page, then waits (up to 20 s)
// for two seconds' worth of frame events from `selector`'s face.
function framesAfter(page, selector, start) {
  return page.evaluate(async ([sel, startSource]) => {
    const el = document.querySelector(sel);
    await el.face.ready;
    let frames = 0;
    el.addEventListener('frame', () => frames++);
    await new Function('el', `return (${startSource})(el)`)(el);
    for (let waited = 0; frames < 2 * el.face.fps && waited < 20000; waited += 100) await new Promise((resolve) => setTimeout(resolve, 100));
    return { frames, kind: el.face.source?.kind ?? null, fps: el.face.fps };
  }, [selector, start.toString()]);
}

test('two faces on one page make one model request, one WebAssembly fetch and one AudioContext', async () => {
  const browser = await launch();
  try {
    const page = await browser.newPage();
    const errors = collectErrors(page);
    const requests = [];
    page.on('request', (r) => requests.push(new URL(r.url()).pathname));
    await page.addInitScript(countAudioContexts);
    const url = await routePage(page, 'two-faces.html', `<!doctype html><meta charset="utf-8"><title>two faces</title>
      <script type="module" src="/web/element.mjs"></script>
      <mouthpiece-face id="a" model="/models/grid-s1.mpm"></mouthpiece-face>
      <mouthpiece-face id="b" model="/models/grid-s1.mpm"></mouthpiece-face>`);
    await page.goto(url);
    // Both speak at once: each its own synthesiser, in the one context.
    const r = await page.evaluate(async () => {
      const faces = [...document.querySelectorAll('mouthpiece-face')];
      await Promise.all(faces.map((el) => el.face.ready));
      const counts = faces.map(() => 0);
      faces.forEach((el, i) => el.addEventListener('frame', () => counts[i]++));
      const ctx = new OfflineAudioContext(1, 44100, 44100);
      const tone = ctx.createBuffer(1, 44100, 44100);
      tone.getChannelData(0).forEach((_, i, d) => { d[i] = 0.3 * Math.sin(i / 10) * Math.sin(i / 3000); });
      await Promise.all(faces.map((el) => el.speak(tone)));
      const [a, b] = faces.map((el) => el.face.audio.ctx);
      const shared = a === b;
      faces[0].remove();  // the other face keeps the context
      await new Promise((resolve) => setTimeout(resolve, 100));
      const afterOne = b.state;
      faces[1].remove();
      await new Promise((resolve) => setTimeout(resolve, 100));
      return { counts, shared, afterOne, afterBoth: b.state, contexts: window.__contexts };
    });
    const count = (p) => requests.filter((x) => x === p).length;
    assert.equal(count('/models/grid-s1.mpm'), 1, `model requests: ${requests}`);
    assert.equal(count('/web/dist/mouthpiece.wasm'), 1, `WebAssembly fetches: ${requests}`);
    assert.equal(r.contexts, 1, 'one AudioContext');
    assert.ok(r.shared, 'both faces run in it');
    assert.ok(r.counts.every((n) => n >= 20), `both faces spoke the 1 s tone: ${r.counts} frames`);
    assert.equal(r.afterOne, 'running', 'removing one face leaves the context to the other');
    assert.equal(r.afterBoth, 'closed', 'removing the last face closes it');
    assert.deepEqual(errors, []);
  } finally {
    await browser.close();
  }
});

// The ```html blocks of README's "Embed in a page".
function readmeExamples() {
  const readme = readFileSync(path.join(repoRoot, 'README.md'), 'utf8');
  const section = readme.split(/^## /m).find((s) => s.startsWith('Embed in a page'));
  assert.ok(section, 'README has a section "Embed in a page"');
  return [...section.matchAll(/^```html\n([\s\S]*?)^```$/gm)].map((m) => m[1]);
}

test('README: the lesson page with an <audio> element, the microphone button and the recorded answer all run as written', async () => {
  const examples = readmeExamples();
  const find = (pattern) => {
    const found = examples.filter((html) => pattern.test(html));
    assert.equal(found.length, 1, `one README example matches ${pattern}`);
    return found[0];
  };
  const lesson = find(/<audio id="lesson"/), microphone = find(/<mouthpiece-face microphone>/), answer = find(/id="answer"/);
  assert.equal(examples.length, 3, 'no README example goes untested');

  const site = await siteWithPackage({ 'lesson.html': lesson, 'microphone.html': microphone, 'answer.html': answer });
  const browser = await launch(['--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream',
    `--use-file-for-fake-audio-capture=${path.join(tmp.dir, 'speech.wav')}`]);
  try {
    const cases = [
      ['lesson.html', '#tutor', () => document.getElementById('lesson').play(), 'media'],
      ['microphone.html', 'mouthpiece-face', (el) => el.shadowRoot.querySelector('button').click(), 'microphone'],
      ['answer.html', '#tutor', () => document.getElementById('answer').click(), 'buffer'],
    ];
    for (const [name, selector, start, kind] of cases) {
      const page = await browser.newPage();
      const errors = collectErrors(page);
      page.on('response', (r) => { if (r.status() >= 400) errors.push(`${r.status()} ${r.url()}`); });
      await page.goto(`${site.url}/${name}`);
      const r = await framesAfter(page, selector, start);
      assert.equal(r.kind, kind, `${name}: the face listens to its ${kind} source`);
      assert.ok(r.frames >= 2 * r.fps, `${name}: ${r.frames} frames`);
      assert.deepEqual(errors, [], name);
      await page.close();
    }
  } finally {
    await browser.close();
    await site.close();
  }
});
