// Type declarations of web/element.mjs (the package's "./element" export):
// importing it registers <mouthpiece-face>.
import type { FaceError, FaceErrorKind, FaceFrame, FaceSource, TalkingFace } from './talking-face.js';

export interface MouthpieceFaceEventMap {
  /** Every synthesised frame. */
  frame: CustomEvent<FaceFrame>;
  /** Cancelable: preventDefault() keeps the message from being shown over the face. */
  error: CustomEvent<{ message: string; kind: FaceErrorKind | 'other' }>;
  /** The model is loaded and the face drawn. */
  ready: Event;
}

/**
 * <mouthpiece-face>. Attributes: `model` (URL of the .mpm; default the
 * package's GRID model), `face` (URL of a face file from `mouthpiece face`), `src` (an audio file, shown with player controls),
 * `microphone` (a button that starts the microphone).
 */
export declare class MouthpieceFaceElement extends HTMLElement {
  /** The TalkingFace behind the element; null while it is not in a document. */
  face: TalkingFace | null;
  readonly canvas: HTMLCanvasElement;
  attachMicrophone(): Promise<FaceSource>;
  attachMediaElement(element: HTMLMediaElement): Promise<FaceSource>;
  decode(bytes: ArrayBuffer | Uint8Array): Promise<AudioBuffer>;
  speak(audioBuffer: AudioBuffer): Promise<void>;
  stop(): void;
  /** Fires `error` and, unless a listener prevented it, shows the message over the face. */
  showError(error: FaceError | Error): void;
  clearError(): void;
  addEventListener<K extends keyof MouthpieceFaceEventMap>(type: K, listener: (this: MouthpieceFaceElement, ev: MouthpieceFaceEventMap[K]) => unknown, options?: boolean | AddEventListenerOptions): void;
  addEventListener<K extends keyof HTMLElementEventMap>(type: K, listener: (this: MouthpieceFaceElement, ev: HTMLElementEventMap[K]) => unknown, options?: boolean | AddEventListenerOptions): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | AddEventListenerOptions): void;
  removeEventListener<K extends keyof MouthpieceFaceEventMap>(type: K, listener: (this: MouthpieceFaceElement, ev: MouthpieceFaceEventMap[K]) => unknown, options?: boolean | EventListenerOptions): void;
  removeEventListener<K extends keyof HTMLElementEventMap>(type: K, listener: (this: MouthpieceFaceElement, ev: HTMLElementEventMap[K]) => unknown, options?: boolean | EventListenerOptions): void;
  removeEventListener(type: string, listener: EventListenerOrEventListenerObject, options?: boolean | EventListenerOptions): void;
}

declare global {
  interface HTMLElementTagNameMap {
    'mouthpiece-face': MouthpieceFaceElement;
  }
}
