// Synthesised frames from the AudioWorklet to the page through shared memory
// (a SharedArrayBuffer, which a page may share only when it is cross-origin
// isolated): the worklet writes each frame into the next of `slots` slots as
// it is made, the page reads whatever is new when it draws. No message, no
// copy on a task queue in between. Imports nothing, so the worklet scope can load it.
//
// Layout: Int32 [frames written, then per slot the number of the frame it
// holds + 1, 0 while being written] | Float64 per slot [the frame's numbers,
// NUMBERS] | Float32 per slot [the frame's arrays, in the order of `arrays`
// ({ name: length }, e.g. { params: 30, landmarks: 136 })].
const NUMBERS = ['stream', 'index', 'time', 'contextTime', 'emitted', 'variance', 'level', 'costMs', 'mouthOpen'];
const counters = (slots) => 2 * Math.ceil((1 + slots) / 2);  // Int32s, an even number so the Float64s align

export class FrameRing {
  // A new ring, in new shared memory, for `seconds` of frames at `fps`.
  static create({ seconds, fps, arrays }) {
    const slots = Math.ceil(seconds * fps);
    const floats = Object.values(arrays).reduce((a, b) => a + b, 0);
    const bytes = 4 * counters(slots) + 8 * NUMBERS.length * slots + 4 * floats * slots;
    return new FrameRing({ buffer: new SharedArrayBuffer(bytes), slots, arrays });
  }

  // `options` as from another ring's `options`: the same memory, seen from here.
  constructor(options) {
    const { buffer, slots, arrays } = options;
    this.options = options;
    this.slots = slots;
    this.arrays = [];  // [name, offset in a slot, length]
    let offset = 0;
    for (const [name, length] of Object.entries(arrays)) {
      this.arrays.push([name, offset, length]);
      offset += length;
    }
    this.floatsPerSlot = offset;
    const numbersAt = 4 * counters(slots);
    this.written = new Int32Array(buffer, 0, 1);
    this.held = new Int32Array(buffer, 4, slots);
    this.numbers = new Float64Array(buffer, numbersAt, NUMBERS.length * slots);
    this.floats = new Float32Array(buffer, numbersAt + 8 * NUMBERS.length * slots, offset * slots);
  }

  // Worklet side: appends `frame` ({ ...NUMBERS, and each array }; a missing number is NaN).
  write(frame) {
    const n = Atomics.load(this.written, 0), slot = n % this.slots;
    Atomics.store(this.held, slot, 0);
    NUMBERS.forEach((key, i) => { this.numbers[slot * NUMBERS.length + i] = frame[key] ?? NaN; });
    const at = slot * this.floatsPerSlot;
    for (const [name, offset] of this.arrays) this.floats.set(frame[name], at + offset);
    Atomics.store(this.held, slot, n + 1);
    Atomics.store(this.written, 0, n + 1);
  }

  // Page side: the frames written since frame number `from` (copies), the
  // number to read from next time, and how many were lost: overwritten
  // before they were read (the page did not read for `slots` frames, e.g. a
  // hidden tab) or while being read.
  read(from) {
    const written = Atomics.load(this.written, 0);
    const first = Math.max(from, written - this.slots);
    const frames = [];
    let lost = first - from;
    for (let n = first; n < written; n++) {
      const slot = n % this.slots;
      if (Atomics.load(this.held, slot) !== n + 1) { lost++; continue; }
      const frame = {};
      NUMBERS.forEach((key, i) => { frame[key] = this.numbers[slot * NUMBERS.length + i]; });
      const at = slot * this.floatsPerSlot;
      for (const [name, offset, length] of this.arrays) frame[name] = this.floats.slice(at + offset, at + offset + length);
      if (Atomics.load(this.held, slot) !== n + 1) { lost++; continue; }
      frames.push(frame);
    }
    return { frames, next: written, lost };
  }
}
