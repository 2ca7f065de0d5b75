// Measures of a face from its 68 landmarks (iBUG 300-W order, x0,y0,x1,y1,...).
const point = (lm, i) => [lm[2 * i], lm[2 * i + 1]];

function centroid(lm, from, to) {
  let x = 0, y = 0;
  for (let i = from; i <= to; i++) {
    x += lm[2 * i];
    y += lm[2 * i + 1];
  }
  const n = to - from + 1;
  return [x / n, y / n];
}

// Inter-ocular distance: between the centres of the two eyes (points 36-41, 42-47).
export function interOcular(lm) {
  const [ax, ay] = centroid(lm, 36, 41), [bx, by] = centroid(lm, 42, 47);
  return Math.hypot(bx - ax, by - ay);
}

// Mouth opening: mean gap between the inner lips (upper 61-63 over lower 67-65)
// divided by the inter-ocular distance, so it does not depend on the face's size.
export function mouthOpening(lm) {
  let gap = 0;
  for (const [upper, lower] of [[61, 67], [62, 66], [63, 65]]) {
    const [ux, uy] = point(lm, upper), [lx, ly] = point(lm, lower);
    gap += Math.hypot(lx - ux, ly - uy);
  }
  return gap / 3 / interOcular(lm);
}

// The box around the mouth (outer lips 48-59) in frame pixels, grown by `margin` of its size.
export function mouthBox(lm, margin = 0.25) {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  for (let i = 48; i <= 59; i++) {
    x0 = Math.min(x0, lm[2 * i]); x1 = Math.max(x1, lm[2 * i]);
    y0 = Math.min(y0, lm[2 * i + 1]); y1 = Math.max(y1, lm[2 * i + 1]);
  }
  const mx = (x1 - x0) * margin, my = (y1 - y0) * margin;
  return { x0: x0 - mx, y0: y0 - my, x1: x1 + mx, y1: y1 + my };
}
