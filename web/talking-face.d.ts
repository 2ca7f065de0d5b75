// Type declarations of web/talking-face.mjs (the package's "./talking-face" export).
import type { Appearance, AvatarChannelNames } from './index.js';

export type FaceErrorKind = 'microphone' | 'webgl' | 'model' | 'audio';

/** An error with a plain-language message for the page; `kind` says which part failed. */
export declare class FaceError extends Error {
  constructor(kind: FaceErrorKind, message: string, cause?: unknown);
  readonly name: 'FaceError';
  readonly kind: FaceErrorKind;
}

export interface TalkingFaceOptions {
  /** The model (.mpm) as a URL or bytes; default the package's GRID s1 model. Faces given the same URL share one download. */
  model?: string | URL | Uint8Array | ArrayBuffer;
  /** A face file (.mpf, from `mouthpiece face`) as a URL or bytes: that person speaks with the model's motion; default (null) the model's own face. */
  face?: string | URL | Uint8Array | ArrayBuffer | null;
}

/** One synthesised frame, as the `frame` events carry it. */
export interface FaceFrame {
  /** Start of the frame's audio, seconds from the start of the source (index / fps). */
  time: number;
  /** Frame number from the start of the source, at the synthesiser's rate (`fps`). */
  index: number;
  /** paramCount AAM parameters. */
  params: Float32Array;
  /** 68 landmarks (x0, y0, x1, y1, ...) in the model's video-frame pixels, iBUG 300-W order. */
  landmarks: Float32Array;
  /** GP predictive variance of the parameters. */
  variance: number;
  /** RMS of the frame's input audio. */
  level: number;
  /** `time` on the AudioContext clock, seconds. */
  contextTime: number;
  /** When the frame was made, on the AudioContext clock, seconds. */
  emitted: number;
  /** With avatar channels (the model has them; names: avatarChannels): the inner lips' gap in [0, 1]. */
  mouthOpen?: number;
  /** With avatar channels: ARKit blend shape values in [0, 1], named by avatarChannels.blendshapes. */
  blendshapes?: Float32Array;
  /** With avatar channels: viseme weights summing to 1, named by avatarChannels.visemes. */
  visemes?: Float32Array;
}

export type SourceKind = 'microphone' | 'media' | 'buffer';

export interface FaceSource {
  kind: SourceKind;
  node: AudioNode;
  /** Played sources (media elements, buffers) are heard, delayed to meet the face; the microphone is not. */
  audible: boolean;
  stop(): void;
}

/** Live timing figures, ms; medians over the last 100 measurements. */
export interface FaceLatency {
  delivery: 'shared memory' | 'message port';
  /** The longest a frame waits after the start of its audio. */
  synthesisMs: number;
  deliveryMs: number | null;
  faceLagMs: number | null;
  aheadMs: number | null;
  soundDelayMs: number;
  soundDelayParts: { synthesisMs: number; hopMs: number; outputMs: number } | null;
}

export interface FaceStats {
  fps: number;
  renderMs: number;
  synthMsPerFrame: number;
  synthMs: number;
  frames: number;
  lostFrames: number;
  draws: number;
  lateDraws: number;
}

export interface TalkingFaceEventMap {
  frame: CustomEvent<FaceFrame>;
  /** The frame put on screen (for a played source the one being heard; null: the face at rest), when it changes. */
  display: CustomEvent<FaceFrame | null>;
  error: Event & { readonly error: FaceError; readonly message: string };
  sourcechange: CustomEvent<{ kind: SourceKind | null }>;
}

/**
 * A canvas showing a face speaking whatever audio it is given. Every face on a
 * page shares one download per model URL, one compiled WebAssembly module and
 * one AudioContext.
 */
export declare class TalkingFace extends EventTarget {
  constructor(canvas: HTMLCanvasElement, options?: TalkingFaceOptions);
  readonly canvas: HTMLCanvasElement;
  /** Resolves when the model is loaded and the face drawn; rejects with a FaceError (also fired as `error`). */
  readonly ready: Promise<void>;
  /** Frames per second of the model (after `ready`). */
  readonly fps: number;
  /** The model's appearance (after `ready`). */
  readonly appearance: Appearance;
  /** The model's provenance metadata (after `ready`). */
  readonly info: Record<string, string>;
  /** The avatar channels' names (after `ready`), or null if the model has none. */
  readonly avatarChannels: AvatarChannelNames | null;
  readonly source: FaceSource | null;
  readonly stats: FaceStats;
  /** null until the first source starts the audio. */
  readonly latency: FaceLatency | null;
  readonly lastError?: FaceError;
  /** Opens the face's audio graph now rather than at its first source; resolves when the synthesiser is ready. */
  startAudio(): Promise<void>;
  /** Live face from the microphone; rejects (and fires `error`) if it is refused. */
  attachMicrophone(): Promise<FaceSource>;
  /** Drives the face from an <audio> or <video> element, whose sound is then delayed to meet the face. */
  attachMediaElement(element: HTMLMediaElement): Promise<FaceSource>;
  /** Decodes audio file bytes (any format the browser plays) to an AudioBuffer. */
  decode(bytes: ArrayBuffer | Uint8Array): Promise<AudioBuffer>;
  /** Speaks an AudioBuffer; resolves when it has been heard to the end. */
  speak(audioBuffer: AudioBuffer): Promise<void>;
  /** Disconnects the current source (and closes the microphone). */
  stop(): void;
  dispose(): void;
  addEventListener<K extends keyof TalkingFaceEventMap>(type: K, listener: (this: TalkingFace, ev: TalkingFaceEventMap[K]) => unknown, options?: boolean | AddEventListenerOptions): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject | null, options?: boolean | AddEventListenerOptions): void;
  removeEventListener<K extends keyof TalkingFaceEventMap>(type: K, listener: (this: TalkingFace, ev: TalkingFaceEventMap[K]) => unknown, options?: boolean | EventListenerOptions): void;
  removeEventListener(type: string, listener: EventListenerOrEventListenerObject | null, options?: boolean | EventListenerOptions): void;
}
