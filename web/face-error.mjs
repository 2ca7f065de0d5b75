// Errors with a plain-language message for the page; `kind` says which part
// failed: 'microphone' | 'webgl' | 'model' | 'audio'.
export class FaceError extends Error {
  constructor(kind, message, cause) {
    super(message, { cause });
    this.name = 'FaceError';
    this.kind = kind;
  }
}
