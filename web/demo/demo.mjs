// The demo page: microphone, dropped or picked files and GRID sample
// sentences driving one <mouthpiece-face>, with a live plot and timing figures.
import '../element.mjs';
import { mouthOpening } from '../face-metrics.mjs';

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
// progress from its controls). Each choice replaces the player's source, which
// cancels whatever was still loading, so an earlier, slower choice can never
// start over a later one.

const player = $('player');
const status = $('status');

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
  stopAll();
  player.currentTime = 0;
  status.textContent = `Stopped: ${player.dataset.label}`;
};

const playing = () => face.face.source?.node?.mediaElement === player;

// Plays `url` (labelled `label`); with `withVideo`, the same file's picture
// beside the face, shown once it has a frame to show.
async function play(url, label, { withVideo }) {
  hideBanner();
  stopAll();
  if (player.src.startsWith('blob:')) URL.revokeObjectURL(player.src);
  $('real').hidden = true;
  if (withVideo) video.src = url;
  else video.removeAttribute('src');
  player.dataset.label = label;
  player.src = url;
  $('player-box').hidden = false;
  try {
    await face.attachMediaElement(player);
    await player.play();
  } catch (e) {
    if (e.name !== 'AbortError') showBanner(`${label} could not be played: ${e.message}`);  // AbortError: replaced by a later choice
  }
}

player.addEventListener('loadstart', () => { status.textContent = `Loading ${player.dataset.label}…`; });
player.addEventListener('waiting', () => { status.textContent = `Loading ${player.dataset.label}…`; });
player.addEventListener('playing', () => { status.textContent = `Playing ${player.dataset.label}`; });
player.addEventListener('error', () => {
  if (!player.getAttribute('src')) return;
  status.textContent = '';
  showBanner(`${player.dataset.label} could not be played (${player.error?.message || 'the browser cannot decode it'}).`);
});
// Played again from its controls after a stop: the face listens again.
player.addEventListener('play', () => {
  if (!playing()) face.attachMediaElement(player).catch(() => { /* shown by the error event */ });
});
// The face goes back to rest once the end has been heard (the sound is delayed).
player.addEventListener('ended', () => {
  status.textContent = `Played ${player.dataset.label}`;
  setTimeout(() => { if (player.ended && playing()) face.stop(); }, face.face.latency?.soundDelayMs ?? 0);
});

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

const playFile = (file) => play(URL.createObjectURL(file), `“${file.name}”`, { withVideo: false });
$('file').onchange = (e) => e.target.files[0] && playFile(e.target.files[0]);
const drop = $('drop');
drop.addEventListener('dragover', (e) => { e.preventDefault(); drop.classList.add('over'); });
drop.addEventListener('dragleave', () => drop.classList.remove('over'));
drop.addEventListener('drop', (e) => {
  e.preventDefault();
  drop.classList.remove('over');
  const file = e.dataTransfer.files[0];
  if (file) playFile(file);
});

// A GRID sentence as it reads: "bin blue at f two now" -> "Bin blue at F two now".
const sentence = (words) => words.replace(/\b[a-z]\b/g, (c) => c.toUpperCase()).replace(/^./, (c) => c.toUpperCase());

async function listSamples() {
  const list = $('samples');
  try {
    const response = await fetch('/api/samples');
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    const samples = (await response.json()).slice(0, 6);
    list.replaceChildren(...samples.map(({ id, words }) => {
      const item = document.createElement('li');
      const button = document.createElement('button');
      const label = `“${sentence(words || id)}”`;
      button.textContent = label;
      button.title = `GRID clip ${id}`;
      button.dataset.id = id;
      button.onclick = () => play(`/grid/${id}.webm`, label, { withVideo: true });
      item.append(button);
      return item;
    }));
    if (!samples.length) list.innerHTML = '<li>no GRID clips found on the server</li>';
  } catch (e) {
    list.innerHTML = `<li>the sample list could not be loaded (${e.message})</li>`;
  }
}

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
listSamples();

if (new URLSearchParams(location.search).get('autostart') === 'mic') {
  face.face.ready.then(() => face.attachMicrophone()).catch(() => { /* shown by the error event */ });
}
