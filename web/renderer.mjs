// WebGL renderer of the appearance model: the face mesh drawn over the
// background image, its texture rebuilt on the GPU every frame.
//
// Two passes. (1) In texture space (a framebuffer the size of the model's
// texture) a fragment shader sums mean + sum_p w_p * basis_p, the P quantised
// basis images being tiles of one atlas texture and w_p = params_p * scale_p
// uniforms. Doing this once per texel, not once per screen pixel, keeps the
// cost independent of the canvas size. (2) The mesh, its vertices at the
// frame's landmarks, samples that texture bilinearly over the background.
// The texture is stored premultiplied (zero outside the mesh), so bilinear
// filtering at the mesh border fades into the background instead of to black.
//
// A model with a mouth interior (aam/mouth_interior.hpp) adds a third pass:
// the kBlend exemplars chosen for the frame's inner lips (interiorBlend, the
// C++ choice's mirror) summed into a texture of the interior's raster, drawn
// over the face on the six triangles between the inner lips.
//
// GLSL ES 1.00 only, so the same shaders run on WebGL2 and WebGL1.

export class NoWebGLError extends Error {
  constructor() {
    super('This browser cannot draw the face: WebGL is not available (it may be turned off, or the graphics driver is blocked).');
    this.name = 'NoWebGLError';
  }
}

// The first of WebGL2 / WebGL1 the canvas gives (WebGL1 only if `maxVersion`
// is 1); throws NoWebGLError if neither.
export function createContext(canvas, maxVersion = 2) {
  // No multisampling: the face's silhouette is already soft (its texture fades to
  // transparent over the border texel, magnified on screen).
  const attributes = { alpha: true, premultipliedAlpha: true, antialias: false, preserveDrawingBuffer: false };
  const kinds = maxVersion >= 2 ? ['webgl2', 'webgl', 'experimental-webgl'] : ['webgl', 'experimental-webgl'];
  for (const kind of kinds) {
    const gl = canvas.getContext(kind, attributes);
    if (gl) return { gl, version: kind === 'webgl2' ? 2 : 1 };
  }
  throw new NoWebGLError();
}

const WEIGHTS_PER_VEC = 4;

// Where tile `tile` of an atlas (row-major, uTilesPerRow across, tiles of uTexSize) begins, texels.
const TILE_ORIGIN = `
vec2 tileOrigin(float tile) {
  float row = floor(tile / uTilesPerRow);
  return vec2(tile - row * uTilesPerRow, row) * uTexSize;
}`;

const TEXTURE_VS = `
attribute vec2 aCorner;
void main() { gl_Position = vec4(aCorner, 0.0, 1.0); }`;

// Texel = mean + sum of weighted basis texels; the basis bytes are biased by
// 128 (stored unsigned). Four weights per vec4 uniform: P/4 uniform vectors
// (30 for P = 120; GPUs offer hundreds, WebGL only guarantees 16).
const textureFs = (vecCount) => `
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uMean;
uniform sampler2D uBasis;
uniform vec2 uTexSize;
uniform vec2 uAtlasSize;
uniform float uTilesPerRow;
uniform vec4 uWeights[${vecCount}];
${TILE_ORIGIN}

vec3 basisTexel(float tile, vec2 texel) {
  return texture2D(uBasis, (tileOrigin(tile) + texel) / uAtlasSize).rgb * 255.0 - 128.0;
}

void main() {
  vec2 texel = gl_FragCoord.xy;  // pixel centre: integer + 0.5
  vec4 mean = texture2D(uMean, texel / uTexSize);
  vec3 rgb = mean.rgb * 255.0;
  for (int i = 0; i < ${vecCount}; i++) {
    vec4 w = uWeights[i];
    float tile = float(i * ${WEIGHTS_PER_VEC});
    rgb += w.x * basisTexel(tile, texel) + w.y * basisTexel(tile + 1.0, texel)
         + w.z * basisTexel(tile + 2.0, texel) + w.w * basisTexel(tile + 3.0, texel);
  }
  float inside = mean.a;  // 1 inside the mesh, 0 outside
  gl_FragColor = vec4(clamp(rgb, 0.0, 255.0) / 255.0 * inside, inside);
}`;

// The interior's texel: the weighted sum of three exemplar tiles of the atlas, times the gain.
const INTERIOR_FS = `
#ifdef GL_FRAGMENT_PRECISION_HIGH
precision highp float;
#else
precision mediump float;
#endif
uniform sampler2D uAtlas;
uniform vec2 uTexSize;
uniform vec2 uAtlasSize;
uniform float uTilesPerRow;
uniform vec3 uTiles;
uniform vec3 uWeights;
uniform float uGain;
${TILE_ORIGIN}

vec4 tileTexel(float tile) {
  return texture2D(uAtlas, (tileOrigin(tile) + gl_FragCoord.xy) / uAtlasSize);
}

void main() {
  vec4 texel = uWeights.x * tileTexel(uTiles.x) + uWeights.y * tileTexel(uTiles.y) + uWeights.z * tileTexel(uTiles.z);
  gl_FragColor = vec4(min(texel.rgb * uGain, vec3(texel.a)), texel.a);
}`;

// Positions in the model's frame pixels (centres at integers) -> clip space.
const MESH_VS = `
attribute vec2 aPosition;
attribute vec2 aTexCoord;
uniform vec2 uFrameSize;
uniform vec2 uTexSize;
varying vec2 vUv;
void main() {
  vUv = (aTexCoord + 0.5) / uTexSize;
  vec2 unit = (aPosition + 0.5) / uFrameSize;
  gl_Position = vec4(unit.x * 2.0 - 1.0, 1.0 - unit.y * 2.0, 0.0, 1.0);
}`;

const IMAGE_FS = `
precision mediump float;
uniform sampler2D uImage;
varying vec2 vUv;
void main() { gl_FragColor = texture2D(uImage, vUv); }`;

function compile(gl, type, source) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
    throw new Error(`WebGL shader failed to compile: ${gl.getShaderInfoLog(shader)}`);
  }
  return shader;
}

function program(gl, vs, fs, attributes) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs));
  attributes.forEach((name, i) => gl.bindAttribLocation(p, i, name));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`WebGL program failed to link: ${gl.getProgramInfoLog(p)}`);
  const uniforms = {};
  const count = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const name = gl.getActiveUniform(p, i).name.replace(/\[0\]$/, '');
    uniforms[name] = gl.getUniformLocation(p, name);
  }
  return { program: p, uniforms };
}

// An RGBA8 texture, clamped (WebGL1 allows no other wrap for non-power-of-two sizes).
function texture(gl, width, height, pixels, filter) {
  const t = gl.createTexture();
  gl.bindTexture(gl.TEXTURE_2D, t);
  gl.pixelStorei(gl.UNPACK_ALIGNMENT, 1);
  gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA, width, height, 0, gl.RGBA, gl.UNSIGNED_BYTE, pixels);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filter);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filter);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  return t;
}

// `count` RGBA images of w x h (image i at offset i*w*h*4 of `images`) as
// tiles of one atlas: `places` tiles (at least count), row-major, as many
// across as the GPU's texture size allows; each byte mapped by `toByte`,
// places past count left at `fill`. `what` names the images in the error.
function tileAtlas({ images, count, places = count, width: w, height: h, fill = 0, toByte = null }, maxTextureSize, what) {
  const tilesPerRow = Math.min(places, Math.floor(maxTextureSize / w));
  const rows = Math.ceil(places / tilesPerRow);
  if (tilesPerRow < 1 || rows * h > maxTextureSize) {
    throw new Error(`the model's ${what} (${count} images of ${w}x${h}) does not fit in this GPU's ${maxTextureSize}px textures`);
  }
  const width = tilesPerRow * w, height = rows * h;
  const pixels = new Uint8Array(width * height * 4).fill(fill);
  for (let k = 0; k < count; k++) {
    const x0 = (k % tilesPerRow) * w, y0 = Math.floor(k / tilesPerRow) * h;
    for (let y = 0; y < h; y++) {
      const row = images.subarray((k * h + y) * w * 4, (k * h + y + 1) * w * 4), dst = ((y0 + y) * width + x0) * 4;
      if (toByte) for (let i = 0; i < row.length; i++) pixels[dst + i] = toByte(row[i]);
      else pixels.set(row, dst);
    }
  }
  return { width, height, tilesPerRow, pixels };
}

// The basis images as tiles of one atlas, biased to unsigned bytes; tiles
// beyond P (padding to a multiple of 4) are zero.
export function basisAtlas(tex, paramCount, maxTextureSize) {
  const places = Math.ceil(paramCount / WEIGHTS_PER_VEC) * WEIGHTS_PER_VEC;
  return tileAtlas({ images: tex.basis, count: paramCount, places, width: tex.width, height: tex.height, fill: 128, toByte: (v) => v + 128 },
    maxTextureSize, 'texture basis');
}

// The interior's exemplars as tiles of one atlas.
const interiorAtlas = (interior, maxTextureSize) =>
  tileAtlas({ images: interior.exemplars, count: interior.count, width: interior.width, height: interior.height }, maxTextureSize, 'mouth interior');

// The exemplars the interior blends for a frame's landmarks, as the C++
// MouthInterior::choose picks them: the key (the 8 inner-lip points in the
// mouth's frame, in mouth widths), the `blend` nearest keys, weights
// exp(-(d^2 - d_min^2) / 2 s^2) normalised. { index: [..], weight: [..] }.
export function interiorBlend(interior, landmarks) {
  const L = 48, R = 54, first = interior.firstPoint, n = interior.texCoords.length / 2;
  const lx = landmarks[2 * L], ly = landmarks[2 * L + 1], rx = landmarks[2 * R], ry = landmarks[2 * R + 1];
  const width = Math.hypot(rx - lx, ry - ly);
  const key = new Float64Array(2 * n);
  if (width > 1e-6) {
    const ox = (lx + rx) / 2, oy = (ly + ry) / 2, ux = (rx - lx) / width, uy = (ry - ly) / width;
    for (let i = 0; i < n; i++) {
      const dx = landmarks[2 * (first + i)] - ox, dy = landmarks[2 * (first + i) + 1] - oy;
      key[2 * i] = (dx * ux + dy * uy) / width;
      key[2 * i + 1] = (-dx * uy + dy * ux) / width;
    }
  }
  const d2 = Array.from({ length: interior.count }, (_, k) => {
    let sum = 0;
    for (let j = 0; j < 2 * n; j++) sum += (interior.keys[k * 2 * n + j] - key[j]) ** 2;
    return sum;
  });
  const order = d2.map((_, k) => k).sort((a, b) => d2[a] - d2[b] || a - b).slice(0, interior.blend);
  const s2 = 2 * interior.keyScale * interior.keyScale;
  const raw = order.map((k) => Math.exp(-(d2[k] - d2[order[0]]) / s2));
  const total = raw.reduce((a, b) => a + b, 0);
  return { index: order, weight: raw.map((w) => w / total) };
}

// CPU reference of the texture pass (premultiplied RGBA bytes, rows as stored),
// for checking the shader and for pages without a GPU read-back.
export function reconstructTexture(appearance, params) {
  const { texture: tex, paramCount } = appearance;
  const n = tex.width * tex.height;
  const out = new Uint8Array(n * 4);
  const weights = Float64Array.from({ length: paramCount }, (_, p) => params[p] * tex.basisScale[p]);
  for (let i = 0; i < n; i++) {
    if (tex.mean[4 * i + 3] === 0) continue;
    for (let c = 0; c < 3; c++) {
      let v = tex.mean[4 * i + c];
      for (let p = 0; p < paramCount; p++) v += weights[p] * tex.basis[p * n * 4 + 4 * i + c];
      out[4 * i + c] = Math.round(Math.min(255, Math.max(0, v)));
    }
    out[4 * i + 3] = 255;
  }
  return out;
}

// The viewport that shows a frame of aspect `frameW / frameH` as large as
// possible in the middle of a `width` x `height` drawing buffer.
export function fitViewport(width, height, frameW, frameH) {
  const scale = Math.min(width / frameW, height / frameH);
  const w = Math.round(frameW * scale), h = Math.round(frameH * scale);
  return { x: Math.floor((width - w) / 2), y: Math.floor((height - h) / 2), width: w, height: h };
}

export class FaceRenderer {
  // `appearance` as from synth.appearance(); `maxWebGL` 1 forces the WebGL1
  // path. Throws NoWebGLError without WebGL.
  constructor(canvas, appearance, { maxWebGL = 2 } = {}) {
    this.canvas = canvas;
    this.appearance = appearance;
    const { gl, version } = createContext(canvas, maxWebGL);
    this.gl = gl;
    this.webglVersion = version;
    // A lost context (GPU reset, too many contexts) is rebuilt when the
    // browser restores it; until then draw() does nothing.
    canvas.addEventListener('webglcontextlost', (e) => e.preventDefault());
    canvas.addEventListener('webglcontextrestored', () => this.#setUp());
    this.#setUp();
  }

  #setUp() {
    const { gl, appearance: a } = this;
    const tex = a.texture;
    this.weights = new Float32Array(Math.ceil(a.paramCount / WEIGHTS_PER_VEC) * WEIGHTS_PER_VEC);

    const vectors = this.weights.length / WEIGHTS_PER_VEC;
    if (vectors + 4 > gl.getParameter(gl.MAX_FRAGMENT_UNIFORM_VECTORS)) {
      throw new Error(`this GPU cannot hold the model's ${a.paramCount} parameters as shader uniforms`);
    }
    this.texturePass = program(gl, TEXTURE_VS, textureFs(vectors), ['aCorner']);
    this.meshPass = program(gl, MESH_VS, IMAGE_FS, ['aPosition', 'aTexCoord']);

    const atlas = basisAtlas(tex, a.paramCount, gl.getParameter(gl.MAX_TEXTURE_SIZE));
    this.atlas = { ...atlas, texture: texture(gl, atlas.width, atlas.height, atlas.pixels, gl.NEAREST) };
    delete this.atlas.pixels;
    this.meanTexture = texture(gl, tex.width, tex.height, tex.mean, gl.NEAREST);
    this.faceTexture = texture(gl, tex.width, tex.height, null, gl.LINEAR);
    this.framebuffer = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, this.faceTexture, 0);
    if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE) throw new Error('WebGL cannot render to an RGBA texture here');
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);

    const bg = a.background;
    this.backgroundTexture = texture(gl, bg.width, bg.height, bg.rgba, gl.LINEAR);

    const buffer = (target, data, usage) => {
      const b = gl.createBuffer();
      gl.bindBuffer(target, b);
      gl.bufferData(target, data, usage);
      return b;
    };
    this.cornerBuffer = buffer(gl.ARRAY_BUFFER, new Float32Array([-1, -1, 1, -1, -1, 1, 1, 1]), gl.STATIC_DRAW);
    // The background as a mesh of two triangles over the whole frame, through the same program.
    const fw = a.frameWidth, fh = a.frameHeight;
    this.backgroundPositions = buffer(gl.ARRAY_BUFFER, new Float32Array([-0.5, -0.5, fw - 0.5, -0.5, -0.5, fh - 0.5, fw - 0.5, fh - 0.5]), gl.STATIC_DRAW);
    this.backgroundTexCoords = buffer(gl.ARRAY_BUFFER, new Float32Array([-0.5, -0.5, bg.width - 0.5, -0.5, -0.5, bg.height - 0.5, bg.width - 0.5, bg.height - 0.5]), gl.STATIC_DRAW);
    this.meshPositions = buffer(gl.ARRAY_BUFFER, new Float32Array(2 * a.pointCount), gl.DYNAMIC_DRAW);
    this.meshTexCoords = buffer(gl.ARRAY_BUFFER, tex.texCoords, gl.STATIC_DRAW);
    if (a.pointCount > 65536) throw new Error('mesh too large for 16-bit indices');
    this.meshIndices = buffer(gl.ELEMENT_ARRAY_BUFFER, Uint16Array.from(a.triangles), gl.STATIC_DRAW);
    this.indexCount = a.triangles.length;

    this.interior = null;
    const inner = a.interior;
    if (inner) {
      const atlas = interiorAtlas(inner, gl.getParameter(gl.MAX_TEXTURE_SIZE));
      const coords = new Float32Array(2 * a.pointCount);  // the interior's raster coordinates of its points (the rest unused)
      coords.set(inner.texCoords, 2 * inner.firstPoint);
      const target = texture(gl, inner.width, inner.height, null, gl.LINEAR);
      const framebuffer = gl.createFramebuffer();
      gl.bindFramebuffer(gl.FRAMEBUFFER, framebuffer);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, target, 0);
      if (gl.checkFramebufferStatus(gl.FRAMEBUFFER) !== gl.FRAMEBUFFER_COMPLETE) throw new Error('WebGL cannot render to an RGBA texture here');
      gl.bindFramebuffer(gl.FRAMEBUFFER, null);
      this.interior = {
        pass: program(gl, TEXTURE_VS, INTERIOR_FS, ['aCorner']),
        atlas: { width: atlas.width, height: atlas.height, tilesPerRow: atlas.tilesPerRow, texture: texture(gl, atlas.width, atlas.height, atlas.pixels, gl.NEAREST) },
        target, framebuffer,
        texCoords: buffer(gl.ARRAY_BUFFER, coords, gl.STATIC_DRAW),
        indices: buffer(gl.ELEMENT_ARRAY_BUFFER, Uint16Array.from(inner.triangles), gl.STATIC_DRAW),
        indexCount: inner.triangles.length,
      };
    }
  }

  // Sizes the drawing buffer to the canvas's CSS size times devicePixelRatio,
  // so the face stays sharp however the page scales it.
  resize() {
    const dpr = globalThis.devicePixelRatio || 1;
    const w = Math.max(1, Math.round(this.canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(this.canvas.clientHeight * dpr));
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
  }

  // Draws the face of `params` (P floats) with its landmarks (2 * pointCount
  // floats, frame pixels).
  draw(params, landmarks) {
    const { gl, appearance: a } = this;
    if (gl.isContextLost()) return null;
    const tex = a.texture;
    for (let p = 0; p < a.paramCount; p++) this.weights[p] = params[p] * tex.basisScale[p];

    // Pass 1: the texture.
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer);
    gl.viewport(0, 0, tex.width, tex.height);
    gl.disable(gl.BLEND);
    const tp = this.texturePass;
    gl.useProgram(tp.program);
    this.#bindTexture(0, this.meanTexture, tp.uniforms.uMean);
    this.#bindTexture(1, this.atlas.texture, tp.uniforms.uBasis);
    gl.uniform2f(tp.uniforms.uTexSize, tex.width, tex.height);
    gl.uniform2f(tp.uniforms.uAtlasSize, this.atlas.width, this.atlas.height);
    gl.uniform1f(tp.uniforms.uTilesPerRow, this.atlas.tilesPerRow);
    gl.uniform4fv(tp.uniforms.uWeights, this.weights);
    this.#attribute(0, this.cornerBuffer);
    gl.disableVertexAttribArray(1);
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);

    // Pass 2: background, then the mesh over it.
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    this.resize();
    const vp = fitViewport(this.canvas.width, this.canvas.height, a.frameWidth, a.frameHeight);
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(0, 0, 0, 0);
    gl.clear(gl.COLOR_BUFFER_BIT);
    gl.viewport(vp.x, vp.y, vp.width, vp.height);
    const mp = this.meshPass;
    gl.useProgram(mp.program);
    gl.uniform2f(mp.uniforms.uFrameSize, a.frameWidth, a.frameHeight);

    gl.uniform2f(mp.uniforms.uTexSize, a.background.width, a.background.height);
    this.#bindTexture(0, this.backgroundTexture, mp.uniforms.uImage);
    this.#attribute(0, this.backgroundPositions);
    this.#attribute(1, this.backgroundTexCoords);
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);

    gl.enable(gl.BLEND);
    gl.blendFunc(gl.ONE, gl.ONE_MINUS_SRC_ALPHA);
    gl.uniform2f(mp.uniforms.uTexSize, tex.width, tex.height);
    this.#bindTexture(0, this.faceTexture, mp.uniforms.uImage);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.meshPositions);
    gl.bufferSubData(gl.ARRAY_BUFFER, 0, landmarks instanceof Float32Array ? landmarks : Float32Array.from(landmarks));
    this.#attribute(0, this.meshPositions);
    this.#attribute(1, this.meshTexCoords);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.meshIndices);
    gl.drawElements(gl.TRIANGLES, this.indexCount, gl.UNSIGNED_SHORT, 0);
    if (this.interior) this.#drawInterior(landmarks, vp);
    return vp;
  }

  // Pass 3: the mouth's interior, blended into its raster, then drawn between the inner lips.
  #drawInterior(landmarks, vp) {
    const { gl, appearance: a, interior: i } = this;
    const inner = a.interior;
    const { index, weight } = interiorBlend(inner, landmarks);
    const tiles = [0, 1, 2].map((j) => (j < index.length ? index[j] : 0));
    const weights = [0, 1, 2].map((j) => (j < weight.length ? weight[j] : 0));
    gl.bindFramebuffer(gl.FRAMEBUFFER, i.framebuffer);
    gl.viewport(0, 0, inner.width, inner.height);
    gl.disable(gl.BLEND);
    gl.useProgram(i.pass.program);
    this.#bindTexture(0, i.atlas.texture, i.pass.uniforms.uAtlas);
    gl.uniform2f(i.pass.uniforms.uTexSize, inner.width, inner.height);
    gl.uniform2f(i.pass.uniforms.uAtlasSize, i.atlas.width, i.atlas.height);
    gl.uniform1f(i.pass.uniforms.uTilesPerRow, i.atlas.tilesPerRow);
    gl.uniform3f(i.pass.uniforms.uTiles, ...tiles);
    gl.uniform3f(i.pass.uniforms.uWeights, ...weights);
    gl.uniform1f(i.pass.uniforms.uGain, inner.gain);
    this.#attribute(0, this.cornerBuffer);
    gl.disableVertexAttribArray(1);
    gl.drawArrays(gl.TRIANGLE_STRIP, 0, 4);

    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(vp.x, vp.y, vp.width, vp.height);
    gl.enable(gl.BLEND);
    const mp = this.meshPass;
    gl.useProgram(mp.program);
    gl.uniform2f(mp.uniforms.uFrameSize, a.frameWidth, a.frameHeight);
    gl.uniform2f(mp.uniforms.uTexSize, inner.width, inner.height);
    this.#bindTexture(0, i.target, mp.uniforms.uImage);
    this.#attribute(0, this.meshPositions);
    this.#attribute(1, i.texCoords);
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, i.indices);
    gl.drawElements(gl.TRIANGLES, i.indexCount, gl.UNSIGNED_SHORT, 0);
  }

  // The texture pass's output for the last draw (premultiplied RGBA, rows as
  // stored), to check it against reconstructTexture().
  readTexture() {
    const { gl } = this;
    const { width, height } = this.appearance.texture;
    const out = new Uint8Array(width * height * 4);
    gl.bindFramebuffer(gl.FRAMEBUFFER, this.framebuffer);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, out);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    return out;
  }

  // The interior pass's output for the last draw (premultiplied RGBA, rows as
  // stored), or null without an interior.
  readInterior() {
    const { gl, interior: i } = this;
    if (!i) return null;
    const { width, height } = this.appearance.interior;
    const out = new Uint8Array(width * height * 4);
    gl.bindFramebuffer(gl.FRAMEBUFFER, i.framebuffer);
    gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, out);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    return out;
  }

  // The canvas pixels of the last draw, top row first (call in the same task as draw()).
  readCanvas() {
    const { gl, canvas } = this;
    const w = canvas.width, h = canvas.height, row = w * 4;
    const raw = new Uint8Array(w * h * 4);
    gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, raw);
    const out = new Uint8Array(raw.length);
    for (let y = 0; y < h; y++) out.set(raw.subarray((h - 1 - y) * row, (h - y) * row), y * row);
    return { width: w, height: h, pixels: out };
  }

  #bindTexture(unit, t, location) {
    const { gl } = this;
    gl.activeTexture(gl.TEXTURE0 + unit);
    gl.bindTexture(gl.TEXTURE_2D, t);
    gl.uniform1i(location, unit);
  }

  #attribute(index, buffer) {
    const { gl } = this;
    gl.bindBuffer(gl.ARRAY_BUFFER, buffer);
    gl.enableVertexAttribArray(index);
    gl.vertexAttribPointer(index, 2, gl.FLOAT, false, 0, 0);
  }

  dispose() {
    this.gl.getExtension('WEBGL_lose_context')?.loseContext();
  }
}
