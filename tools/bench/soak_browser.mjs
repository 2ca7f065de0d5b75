#!/usr/bin/env node
// Soak in headless Chromium: the demo page's <mouthpiece-face> on a fake
// microphone (held-out GRID speech with pauses, looped by Chromium) for a
// long time, synthesising in the AudioWorklet. Every minute it prints the
// page's JS heap, Chromium's total RSS, the frames synthesised and their
// cost in the worklet, frames lost and drawn late, and non-finite outputs
// seen by the page. Flat columns are the pass.
//
//   node tools/bench/soak_browser.mjs [--minutes 30]
import { execFileSync } from 'node:child_process';

import { launch, serve, speechWithPauses, tempDir } from '../../tests/e2e/helpers.mjs';

const i = process.argv.indexOf('--minutes');
const minutes = i > 0 ? Number(process.argv[i + 1]) : 30;

// Resident memory of every process of this Chromium (browser, renderer, GPU,
// audio), MiB: the browser is the one started with our fake-microphone file.
function chromiumRssMiB(marker) {
  const rows = execFileSync('ps', ['-e', '-o', 'pid=,ppid=,rss=,args='], { encoding: 'utf8' }).trim().split('\n')
    .map((l) => {
      const [pid, ppid, rss, ...args] = l.trim().split(/\s+/);
      return [Number(pid), Number(ppid), Number(rss), args.join(' ')];
    });
  const roots = rows.filter((r) => r[3].includes(marker)).map((r) => r[0]);
  const keep = new Set(roots);
  for (let grew = true; grew;) {
    grew = false;
    for (const [pid, ppid] of rows) if (keep.has(ppid) && !keep.has(pid)) { keep.add(pid); grew = true; }
  }
  return rows.filter(([pid]) => keep.has(pid)).reduce((sum, [, , rss]) => sum + rss, 0) / 1024;
}

const tmp = tempDir();
const speech = speechWithPauses(tmp.dir);
const server = await serve();
const browser = await launch(['--use-fake-ui-for-media-stream', '--use-fake-device-for-media-stream',
  `--use-file-for-fake-audio-capture=${speech.file}`, '--enable-precise-memory-info']);
try {
  const page = await browser.newPage({ viewport: { width: 900, height: 700 } });
  const errors = [];
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(`${server.url}/web/demo/?autostart=mic`);
  await page.waitForFunction(() => document.getElementById('face').face?.stats.frames > 25, null, { timeout: 120000 });
  await page.evaluate(() => {
    window.soak = { nonFinite: 0, frames: 0 };
    document.getElementById('face').face.addEventListener('frame', (e) => {
      const d = e.detail;
      window.soak.frames++;
      if (![...d.params, ...d.landmarks, d.variance].every(Number.isFinite)) window.soak.nonFinite++;
    });
  });
  console.log(`browser soak: ${minutes} min, fake microphone (${speech.seconds.toFixed(1)} s of speech with pauses, looped), AudioWorklet synthesis`);
  console.log('  min   frames  ms/frame(worklet)  lost  late_draws  js_heap_MiB  chromium_rss_MiB  nonfinite');
  let before = await page.evaluate(() => ({ ...document.getElementById('face').face.stats }));
  for (let m = 1; m <= minutes; m++) {
    await page.waitForTimeout(60000);
    const s = await page.evaluate(() => ({
      stats: { ...document.getElementById('face').face.stats },
      heap: performance.memory ? performance.memory.usedJSHeapSize / 2 ** 20 : NaN,
      soak: { ...window.soak },
    }));
    const frames = s.stats.frames - before.frames;
    const cost = frames ? (s.stats.synthMs - before.synthMs) / frames : NaN;
    const rss = chromiumRssMiB(speech.file);
    console.log(`  ${String(m).padStart(3)}  ${String(frames).padStart(7)}  ${cost.toFixed(3).padStart(17)}  ${String(s.stats.lostFrames - before.lostFrames).padStart(4)}  ${String(s.stats.lateDraws - before.lateDraws).padStart(10)}  ${s.heap.toFixed(1).padStart(11)}  ${rss.toFixed(0).padStart(16)}  ${s.soak.nonFinite}`);
    before = s.stats;
  }
  if (errors.length) console.log(`page errors: ${errors.join(' | ')}`);
  console.log('browser soak done');
} finally {
  await browser.close();
  await server.close();
  tmp.remove();
}
