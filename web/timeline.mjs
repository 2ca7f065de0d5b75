// The 25 Hz synthesised frames on the listener's clock, sampled at display
// rate: the frame shown at time t is the linear blend of the two frames whose
// start times bracket t (params and landmarks are both linear in the model's
// parameters, so blending them together stays a valid face).
export class FrameTimeline {
  // `paramCount` and `landmarkCount` (floats) size the reusable output buffers.
  constructor(paramCount, landmarkCount, { keepSeconds = 2 } = {}) {
    this.frames = [];
    this.keepSeconds = keepSeconds;
    this.params = new Float32Array(paramCount);
    this.landmarks = new Float32Array(landmarkCount);
  }

  // A frame { time, params, landmarks, variance } with `time` the start of its
  // audio on the listener's clock, seconds. Frames arrive in time order.
  push(frame) {
    this.frames.push(frame);
    const oldest = frame.time - this.keepSeconds;
    let drop = 0;
    while (drop < this.frames.length - 2 && this.frames[drop + 1].time < oldest) drop++;
    if (drop) this.frames.splice(0, drop);
  }

  clear() {
    this.frames.length = 0;
  }

  get latest() {
    return this.frames[this.frames.length - 1];
  }

  // The face at time t: { params, landmarks, variance } in buffers reused by
  // the next call, or null before any frame. Before the first frame or past
  // the last it holds the nearest one.
  sample(t) {
    const f = this.frames;
    if (!f.length) return null;
    let i = f.length - 1;
    while (i > 0 && f[i].time > t) i--;
    const a = f[i], b = f[Math.min(i + 1, f.length - 1)];
    const span = b.time - a.time;
    const w = span > 0 ? Math.min(1, Math.max(0, (t - a.time) / span)) : 0;
    blend(a.params, b.params, w, this.params);
    blend(a.landmarks, b.landmarks, w, this.landmarks);
    return { params: this.params, landmarks: this.landmarks, variance: a.variance + w * (b.variance - a.variance) };
  }
}

function blend(a, b, w, out) {
  for (let i = 0; i < out.length; i++) out[i] = a[i] + w * (b[i] - a[i]);
}
