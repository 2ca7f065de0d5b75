// Type declarations of web/face-metrics.mjs (the package's "./face-metrics"
// export): measures of a face from its 68 landmarks (x0, y0, x1, y1, ...).

/** Distance between the centres of the two eyes, pixels. */
export function interOcular(landmarks: ArrayLike<number>): number;
/** Mean gap between the inner lips over the inter-ocular distance (0 closed; about 0.2-0.4 wide open). */
export function mouthOpening(landmarks: ArrayLike<number>): number;
/** The box around the outer lips, pixels, grown by `margin` of its size (default 0.25). */
export function mouthBox(landmarks: ArrayLike<number>, margin?: number): { x0: number; y0: number; x1: number; y1: number };
