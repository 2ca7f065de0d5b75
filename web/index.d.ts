// Type declarations of the mouthpiece package's main entry (web/index.mjs).

/** Refinement iterations of offline synthesis unless told otherwise (0: the encoder's output at its own rate). */
export const DEFAULT_OFFLINE_ITERATIONS: number;
/** The most refinement iterations a call accepts. */
export const MAX_ITERATIONS: 1000;

export interface CreateOptions {
  /** The model (.mpm) as bytes or a URL string (in Node also a file path); default: the bundled GRID s1 model. */
  model?: Uint8Array | ArrayBuffer | string | URL;
  /** A face file (.mpf, made by `mouthpiece face` from a photo or a video) as bytes or a URL string: that person is drawn with the model's motion. Default: the model's own face. */
  face?: Uint8Array | ArrayBuffer | string | URL | null;
  /** The core's .wasm bytes (scopes that cannot fetch it, e.g. an AudioWorklet). */
  wasmBinary?: ArrayBuffer | Uint8Array;
  /** The core's .wasm compiled elsewhere (e.g. posted from the main thread to an AudioWorklet). */
  wasmModule?: WebAssembly.Module;
  /** Emscripten's instantiateWasm hook. */
  instantiateWasm?: (imports: WebAssembly.Imports, receive: (instance: WebAssembly.Instance) => void) => object;
  /** Emscripten's locateFile hook. */
  locateFile?: (path: string, prefix: string) => string;
}

export interface SynthesizeOptions {
  /** Latent initialisation: the encoder ('bc', default) or HMM/Viterbi ('hmm'; results at 25 fps). */
  init?: 'bc' | 'hmm';
  /** Refinement iterations under the GP likelihood and dynamics at 25 fps (default 0: none). */
  iterations?: number;
}

export interface SynthesisResult {
  /** Frames per second of the rows: the synthesiser's, or 25 with init 'hmm' or refinement. */
  fps: number;
  frames: number;
  /** frames x paramCount AAM parameters, row-major. */
  params: Float32Array;
  /** frames x 2*landmarkCount: x0, y0, x1, y1, ... in the model's video-frame pixels, row-major. */
  landmarks: Float32Array;
  /** frames: GP predictive variance of the parameters. */
  variance: Float32Array;
  /** With avatar channels (Synthesizer.avatarChannels not null): frames values in [0, 1], the inner lips' gap. */
  mouthOpen?: Float32Array;
  /** frames x avatarChannels.blendshapes.length ARKit blend shape values in [0, 1], row-major. */
  blendshapes?: Float32Array;
  /** frames x avatarChannels.visemes.length viseme weights (each frame's sum to 1), row-major. */
  visemes?: Float32Array;
}

/** The avatar channels' names, in the order of the values. */
export interface AvatarChannelNames {
  /** ARKit blend shape names (jawOpen, mouthClose, mouthFunnel, ...). */
  blendshapes: string[];
  /** The 15 Oculus visemes: sil PP FF TH DD kk CH SS nn RR aa E ih oh ou. */
  visemes: string[];
}

export interface StreamFrame {
  /** Frame number from the start of the stream (the synthesiser's fps). */
  index: number;
  /** Start of the frame's audio, seconds from the start of the stream (index / fps). */
  time: number;
  /** paramCount AAM parameters (a view, valid as long as you keep it). */
  params: Float32Array;
  /** 2*landmarkCount coordinates in video-frame pixels. */
  landmarks: Float32Array;
  variance: number;
  /** With avatar channels: the inner lips' gap in [0, 1]. */
  mouthOpen?: number;
  /** With avatar channels: blend shape values in [0, 1], named by Synthesizer.avatarChannels.blendshapes. */
  blendshapes?: Float32Array;
  /** With avatar channels: viseme weights summing to 1, named by Synthesizer.avatarChannels.visemes. */
  visemes?: Float32Array;
}

/** Everything a GPU renderer needs to draw the face; pixel centres are at integer coordinates. */
export interface Appearance {
  /** The video frame the model describes. */
  frameWidth: number;
  frameHeight: number;
  pointCount: number;
  /** P: parameters per frame. */
  paramCount: number;
  /** 2*pointCount: landmarks in video pixels at the reference pose. */
  meanShape: Float32Array;
  /** Row-major [2*pointCount][P]: shape = meanShape + shapeBasis * params. */
  shapeBasis: Float32Array;
  /** 3 point indices per triangle of the mesh. */
  triangles: Uint32Array;
  texture: {
    /** The texture (mean-shape) frame. */
    width: number;
    height: number;
    /** 2*pointCount: each landmark's position in the texture frame, pixels. */
    texCoords: Float32Array;
    /** width*height*4 RGBA; alpha 255 inside the mesh, 0 outside. */
    mean: Uint8Array;
    /** P images of width*height*4 (image i at offset i*width*height*4), RGBA with A unused (0), quantised. */
    basis: Int8Array;
    /** P: texture = mean + sum_p params[p] * basisScale[p] * basis_p (RGB, 0..255 units). */
    basisScale: Float32Array;
  };
  /** The still background the face is drawn over (frameWidth x frameHeight). */
  background: { width: number; height: number; rgba: Uint8Array };
  /** The inside of the mouth, drawn from real frames (absent: the texture's own). */
  interior?: Interior;
}

/**
 * The mouth's interior: exemplars of real frames' insides of the lips, each
 * warped into one canonical open mouth; a frame draws the `blend` whose keys
 * are nearest its own (interiorBlend in renderer.mjs) between its inner lips.
 */
export interface Interior {
  /** The canonical mouth's raster. */
  width: number;
  height: number;
  /** Exemplars. */
  count: number;
  /** count images of width*height*4 RGBA; alpha 255 inside the canonical mouth, 0 (and black) outside. */
  exemplars: Uint8Array;
  /** The first of the 8 inner-lip landmarks (60 of dlib's 68). */
  firstPoint: number;
  /** 16: the inner-lip points' positions in the raster, pixels. */
  texCoords: Float32Array;
  /** 3 landmark indices per triangle between the inner lips. */
  triangles: Uint32Array;
  /** count x 16: each exemplar's inner lips in the mouth's frame (origin between the corners 48 and 54, in mouth widths). */
  keys: Float32Array;
  /** s: weights exp(-(d^2 - d_min^2) / 2 s^2) over the key distances d. */
  keyScale: number;
  /** The exemplars' colour times this (a photo's brightness over the model speaker's). */
  gain: number;
  /** Exemplars blended per frame. */
  blend: number;
}

export declare class SynthStream {
  /** Frames per second (the model's: 100 for the shipped one). */
  readonly fps: number;
  /** Audio after the start of a frame that must arrive before it comes out, ms (the encoder's future frames and one analysis window). */
  readonly latencyMs: number;
  /** The vocal tract length warp the front end applies now (1 without VTLN). */
  readonly warp: number;
  /** The rate fixed by the first push, or null before it. */
  readonly sampleRate: number | null;
  /**
   * Feeds mono PCM of any length; returns the frames it completed. The rate must stay the same
   * for the whole stream: a change throws (create a new stream instead).
   */
  push(chunk: Float32Array, sampleRate: number): StreamFrame[];
  /** Ends the stream and returns the pending frames; later pushes throw. */
  flush(): StreamFrame[];
  dispose(): void;
}

export declare class Synthesizer {
  readonly fps: number;
  readonly paramCount: number;
  readonly landmarkCount: number;
  /** The avatar channels' names, or null if the model has no avatar calibration (it predates them). */
  readonly avatarChannels: AvatarChannelNames | null;
  /** Provenance metadata of the model (training clips, attribution). */
  readonly info: Record<string, string>;
  /** Offline synthesis of a whole mono recording (8-96 kHz). */
  synthesize(pcm: Float32Array, sampleRate: number, options?: SynthesizeOptions): SynthesisResult;
  stream(): SynthStream;
  appearance(): Appearance;
  /** The AAM's own texture of `params`: RGB (0..255) at each texture pixel, pixels[k] = y*width + x. */
  textureFromParams(params: Float32Array): { rgb: Float32Array; pixels: Int32Array };
  /** The interior's exemplars and weights for 2*landmarkCount landmarks (the CPU reference), or null without an interior. */
  interiorBlend(landmarks: Float32Array): { index: Int32Array; weight: Float32Array } | null;
  /** Frees the model and its streams; later calls throw. */
  dispose(): void;
}

export function createSynthesizer(options?: CreateOptions): Promise<Synthesizer>;

// The page-side modules have their own entry points (they need a DOM, and
// this one runs in AudioWorklets too); their types are re-exported here as
// types only, for annotations: import the values from 'mouthpiece/talking-face',
// 'mouthpiece/element' and 'mouthpiece/face-metrics'.
export type { FaceError, FaceErrorKind, FaceFrame, FaceLatency, FaceSource, FaceStats, SourceKind, TalkingFace, TalkingFaceEventMap, TalkingFaceOptions } from './talking-face.js';
export type { MouthpieceFaceElement, MouthpieceFaceEventMap } from './element.js';
