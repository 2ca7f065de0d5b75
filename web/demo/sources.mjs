// What the demo pages play to a TalkingFace: files and GRID sample sentences
// through one <audio> player, and the list of sentences the server offers.

// A GRID sentence as it reads: "bin blue at f two now" -> "Bin blue at F two now".
export const sentence = (words) => words.replace(/\b[a-z]\b/g, (c) => c.toUpperCase()).replace(/^./, (c) => c.toUpperCase());

// Fills `list` with a button per held-out GRID sentence the server has (at
// most `limit`); a click calls onPick(url, label).
export async function listSamples(list, onPick, limit = 6) {
  try {
    const response = await fetch('/api/samples');
    if (!response.ok) throw new Error(`HTTP ${response.status}`);
    const samples = (await response.json()).slice(0, limit);
    list.replaceChildren(...samples.map(({ id, words }) => {
      const item = document.createElement('li');
      const button = document.createElement('button');
      const label = `“${sentence(words || id)}”`;
      button.textContent = label;
      button.title = `GRID clip ${id}`;
      button.dataset.id = id;
      button.onclick = () => onPick(`/grid/${id}.webm`, label);
      item.append(button);
      return item;
    }));
    if (!samples.length) list.innerHTML = '<li>no GRID clips found on the server</li>';
  } catch (e) {
    list.innerHTML = `<li>the sample list could not be loaded (${e.message})</li>`;
  }
}

// Calls onFile(file) for a file dropped on `zone` or picked with `input`.
export function acceptFiles(zone, input, onFile) {
  input.onchange = () => input.files[0] && onFile(input.files[0]);
  zone.addEventListener('dragover', (e) => { e.preventDefault(); zone.classList.add('over'); });
  zone.addEventListener('dragleave', () => zone.classList.remove('over'));
  zone.addEventListener('drop', (e) => {
    e.preventDefault();
    zone.classList.remove('over');
    const file = e.dataTransfer.files[0];
    if (file) onFile(file);
  });
}

// The <audio> `player` played to `face()` (the TalkingFace), its state in
// `status`: `play(url, label)` plays a file or sentence, `stop()` rewinds.
// Each play replaces the player's source, which cancels whatever was still
// loading, so an earlier, slower choice can never start over a later one.
// Errors other than that go to showError(message).
export function speechPlayer(face, player, status, showError) {
  const listening = () => face().source?.node?.mediaElement === player;
  const label = () => player.dataset.label;
  player.addEventListener('loadstart', () => { status.textContent = `Loading ${label()}…`; });
  player.addEventListener('waiting', () => { status.textContent = `Loading ${label()}…`; });
  player.addEventListener('playing', () => { status.textContent = `Playing ${label()}`; });
  player.addEventListener('error', () => {
    if (!player.getAttribute('src')) return;
    status.textContent = '';
    showError(`${label()} could not be played (${player.error?.message || 'the browser cannot decode it'}).`);
  });
  // Played again from its controls after a stop: the face listens again.
  player.addEventListener('play', () => {
    if (!listening()) face().attachMediaElement(player).catch(() => { /* shown by the face's error event */ });
  });
  // The face goes back to rest once the end has been heard (the sound is delayed).
  player.addEventListener('ended', () => {
    status.textContent = `Played ${label()}`;
    setTimeout(() => { if (player.ended && listening()) face().stop(); }, face().latency?.soundDelayMs ?? 0);
  });

  return {
    async play(url, text) {
      face().stop();
      player.pause();
      if (player.src.startsWith('blob:')) URL.revokeObjectURL(player.src);
      player.dataset.label = text;
      player.src = url;
      try {
        await face().attachMediaElement(player);
        await player.play();
      } catch (e) {
        if (e.name !== 'AbortError') showError(`${text} could not be played: ${e.message}`);  // AbortError: replaced by a later choice
      }
    },
    stop() {
      face().stop();
      player.pause();
      player.currentTime = 0;
      status.textContent = `Stopped: ${label()}`;
    },
  };
}
