// The demo page: microphone, dropped or picked files and GRID sample
// sentences driving one <mouthpiece-face>, with a live plot and timing figures.
import '../element.mjs';
import { mouthOpening } from '../face-metrics.mjs';
import { acceptFiles, listSamples, speechPlayer } from './sources.mjs';

const $ = (id) => document.getElementById(id);
const face = $('face');
const banner = $('banner');
const micButton = $('mic');
const video = $('video');

function showBanner(message) {
  banner.textContent = message;
  banner.hidden = false;
}
const hideBanner = () => { banner.hidden = true; };

// The page shows errors in its banner instead of over the face.
face.addEventListener('error', (e) => {
  e.preventDefault();
  showBanner(e.detail.message);
});

// --- sources -----------------------------------------------------------------
// Files and sample sentences play through one <audio> player (pause, seek and
// progress from its controls; sources.mjs), the real video of a sentence beside the face.

const player = $('player');
const speech = speechPlayer(() => face.face, player, $('status'), showBanner);

function stopAll() {
  face.stop();
  player.pause();
  video.pause();
}

micButton.onclick = async () => {
  if (face.face.source?.kind === 'microphone') return stopAll();
  hideBanner();
  stopAll();
  $('player-box').hidden = true;
  $('real').hidden = true;
  await face.attachMicrophone().catch(() => { /* shown by the error event */ });
};

$('stop').onclick = () => {
  video.pause();
  speech.stop();
};

// Plays `url` (labelled `label`); with `withVideo`, the same file's picture
// beside the face, shown once it has a frame to show.
function play(url, label, { withVideo }) {
  hideBanner();
  video.pause();
  $('real').hidden = true;
  if (withVideo) video.src = url;
  else video.removeAttribute('src');
  $('player-box').hidden = false;
  return speech.play(url, label);
}

// The real video plays muted beside the face and follows the player, as much
// later as the sound is delayed, so picture, sound and synthesised face line up.
let follow;
const later = (action) => {
  clearTimeout(follow);
  follow = setTimeout(action, face.face.latency?.soundDelayMs ?? 0);
};
video.muted = true;
video.addEventListener('loadeddata', () => { $('real').hidden = false; });
player.addEventListener('playing', () => {
  if (!video.getAttribute('src')) return;
  const at = player.currentTime;
  later(() => {
    video.currentTime = at;
    video.play().catch(() => { /* replaced by a later choice */ });
  });
});
player.addEventListener('pause', () => later(() => video.pause()));
player.addEventListener('seeking', () => later(() => { video.currentTime = player.currentTime; }));

acceptFiles($('drop'), $('file'), (file) => play(URL.createObjectURL(file), `“${file.name}”`, { withVideo: false }));

// --- your face ---------------------------------------------------------------
// A face file from `mouthpiece face` (made natively: the landmarks come from
// dlib's 68-point predictor, about 100 MB, which a page cannot download).

let faceUrl = null;
function useFace(file) {
  hideBanner();
  stopAll();
  if (faceUrl) URL.revokeObjectURL(faceUrl);
  faceUrl = file ? URL.createObjectURL(file) : null;
  if (faceUrl) face.setAttribute('face', faceUrl);
  else face.removeAttribute('face');
  $('face-status').hidden = !file;
  $('face-status').firstElementChild.textContent = file ? `Your face: “${file.name}”.` : '';
}
acceptFiles($('face-drop'), $('face-file'), useFace);
$('face-reset').onclick = () => useFace(null);

// --- plot and figures --------------------------------------------------------

const HISTORY_SECONDS = 10;
const history = [];
face.addEventListener('frame', (e) => {
  const { landmarks, variance, level } = e.detail;
  history.push({ opening: mouthOpening(landmarks), variance, level });
  if (history.length > HISTORY_SECONDS * face.face.fps) history.shift();
});

// The plot is drawn when a frame arrives or it changes size, never while idle.
const plot = $('plot');
let plotQueued = false;
function schedulePlot() {
  if (plotQueued) return;
  plotQueued = true;
  requestAnimationFrame(() => {
    plotQueued = false;
    drawPlot();
  });
}
face.addEventListener('frame', schedulePlot);
new ResizeObserver(schedulePlot).observe(plot);

function drawPlot() {
  const dpr = devicePixelRatio || 1;
  const w = Math.round(plot.clientWidth * dpr), h = Math.round(plot.clientHeight * dpr);
  if (plot.width !== w || plot.height !== h) Object.assign(plot, { width: w, height: h });
  const g = plot.getContext('2d');
  g.clearRect(0, 0, w, h);
  const series = (key, colour, max) => {
    g.strokeStyle = colour;
    g.lineWidth = 1.5 * dpr;
    g.beginPath();
    const step = w / (HISTORY_SECONDS * face.face.fps - 1);
    history.forEach((f, i) => {
      const x = w - (history.length - 1 - i) * step;
      const y = h - 4 * dpr - (h - 8 * dpr) * Math.min(1, f[key] / max);
      i ? g.lineTo(x, y) : g.moveTo(x, y);
    });
    g.stroke();
  };
  // Each series scaled to its own maximum over the window, so all three stay readable.
  const peak = (key) => Math.max(1e-9, ...history.map((f) => f[key]));
  series('level', '#888', peak('level'));
  series('variance', '#1a5fb4', peak('variance'));
  series('opening', '#c01c28', Math.max(0.2, peak('opening')));
}

function showFigures() {
  const f = face.face;
  const { stats, latency, source } = f;
  const ms = (v) => `${v.toFixed(1)} ms`;
  $('fps').textContent = source ? `${stats.fps.toFixed(0)} fps` : 'idle';
  $('render').textContent = stats.renderMs ? `${ms(stats.renderMs)} per frame (WebGL${f.renderer?.webglVersion ?? ''})` : '–';
  $('synth').textContent = stats.frames ? `${ms(stats.synthMsPerFrame)} per ${(1000 / f.fps).toFixed(0)} ms frame` : '–';
  if (latency) {
    const whole = (v) => (v === null ? '–' : v.toFixed(0));
    $('delivery').textContent = latency.delivery === 'shared memory'
      ? 'shared memory (the page is cross-origin isolated)'
      : 'message port (the page is not cross-origin isolated)';
    // Measured on this page, on the AudioContext clock.
    const wait = `a frame waits up to ${whole(latency.synthesisMs)} ms for its audio and context`;
    const parts = latency.soundDelayParts;
    $('latency').textContent = source?.audible
      ? `sound delayed ${whole(latency.soundDelayMs)} ms to meet the face (${wait}` +
        `${parts.hopMs ? `, plus ${whole(parts.hopMs)} ms over the message port` : ''}, less the ${whole(parts.outputMs)} ms the audio output holds the sound)`
      : source
        ? `the face trails your voice by ${whole(latency.faceLagMs)} ms from the start of a frame's audio to its draw ` +
          `(${wait}, then ${whole(latency.deliveryMs)} ms to reach the page)`
        : wait;
  }
  micButton.textContent = source?.kind === 'microphone' ? 'Stop microphone' : 'Start microphone';
}
setInterval(showFigures, 500);
listSamples($('samples'), (url, label) => play(url, label, { withVideo: true }));

if (new URLSearchParams(location.search).get('autostart') === 'mic') {
  face.face.ready.then(() => face.attachMicrophone()).catch(() => { /* shown by the error event */ });
}
