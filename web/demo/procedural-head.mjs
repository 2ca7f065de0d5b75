// A stylised head built in code (no asset file, so no licence to worry about):
// skin, hair, ears, eyes that blink, brows, nose, and a mouth of lips, a dark
// interior, teeth and a tongue. The mouth's meshes carry morph targets named
// by ARKit's mouth and jaw blend shapes, stored as a glTF file's are after
// GLTFLoader (geometry.morphAttributes.position/normal as deltas,
// morphTargetsRelative, mesh.morphTargetDictionary), so whatever drives a
// loaded ARKit avatar drives this one.
//
// Units: the head is about 2 tall, centred on the origin, facing +z; +x is
// the face's own left (ARKit's Left).
import * as THREE from 'three';

const smoothstep = (a, b, x) => {
  const t = Math.min(1, Math.max(0, (x - a) / (b - a)));
  return t * t * (3 - 2 * t);
};

// --- the skull: a unit sphere shaped into a head ------------------------------

const HEAD = { width: 0.86, height: 1.08, depth: 0.94 };
const narrowing = (y) => 0.86 + 0.14 * smoothstep(-0.95, 0.35, y);  // the jaw narrower than the cranium
// The lower face brought forward, so lips and chin sit on a nearly upright front.
const muzzle = (x, y, z) => 0.2 * Math.exp(-(((y + 0.68) / 0.25) ** 2) - (x / 0.45) ** 2) * smoothstep(0.2, 0.8, z);

// A point of the unit sphere on the head's surface.
function shapeHead(x, y, z) {
  return [x * HEAD.width * narrowing(y), y * HEAD.height, z * HEAD.depth + muzzle(x, y, z)];
}

// The z of the face's surface at (x, y) (front half).
function surfaceZ(x, y) {
  const yu = y / HEAD.height;
  const xu = x / (HEAD.width * narrowing(yu));
  const zu = Math.sqrt(Math.max(0, 1 - xu * xu - yu * yu));
  return zu * HEAD.depth + muzzle(xu, yu, zu);
}

// --- the mouth -----------------------------------------------------------------

const MOUTH = { y: -0.5, halfWidth: 0.2, outerMargin: 0.025, upper: 0.062, lower: 0.082, gap: 0.001 };
const JAW_DROP = 0.2;
// How far in front of the skin the layers of the mouth lie (interior, teeth, the lips' inner edge).
const LAYER = { interior: 0.004, tongue: 0.006, teeth: 0.009, lips: 0.014 };

// A point of the lips: around the mouth at angle t (0 the face's left corner,
// pi/2 the middle of the upper lip), across the lip at s (0 its inner edge,
// 1 where it meets the skin). u = cos t runs from the right corner (-1) to the
// left (1); `open` is 1 at the middle of a lip and 0 at the corners.
function lipPoint(t, s) {
  const u = Math.cos(t), v = Math.sin(t), upper = v >= 0;
  return { u, v, s, upper, open: Math.sqrt(Math.max(0, 1 - u * u)) };
}

// Where a point of the lips is at rest, mouth-centred [x, y] and its height above the skin.
function lipRest({ u, v, s, upper }) {
  const inner = [MOUTH.halfWidth * u, MOUTH.gap * v];
  // The outer edge: a fuller lower lip, and a cupid's bow dip in the upper one.
  const height = upper ? MOUTH.upper - 0.014 * Math.exp(-((u / 0.12) ** 2)) : MOUTH.lower;
  const outer = [(MOUTH.halfWidth + MOUTH.outerMargin) * u, height * v];
  const fullness = (upper ? 0.042 : 0.052) * (0.35 + 0.65 * Math.abs(v));
  const lift = LAYER.lips * (1 - s) - 0.004 * s + fullness * Math.sin(Math.PI * s ** 0.75);
  return [inner[0] + (outer[0] - inner[0]) * s, inner[1] + (outer[1] - inner[1]) * s, lift];
}

// Weight of the face's left (side 1) or right (side -1) half of the mouth, and of its corner.
const half = (u, side) => smoothstep(-0.6, 0.6, side * u);
const corner = (u, side) => Math.max(0, side * u) ** 1.5;

// Each shape's displacement [dx, dy, dz] of a point of the lips at full
// weight. Upper and lower lip meet at the corners, where the lip-specific
// terms vanish (`open` is 0 there), so the surface never tears.
const sided = (side, f) => (p) => f(p, side);
const LIP_SHAPES = {
  jawOpen: ({ u, upper, open }) => [-0.035 * u, upper ? 0.012 * open : -JAW_DROP * open ** 0.8, upper ? 0 : -0.02 * open],
  mouthClose: ({ upper, open }) => [0, upper ? -0.012 * open : 0.19 * open ** 0.8, 0],
  mouthFunnel: ({ u, s, upper, open }) => [-0.07 * u, (upper ? 0.045 : -0.055) * open * (1 - 0.5 * s), 0.06 - 0.03 * s],
  mouthPucker: ({ u, s, upper, open }) => [-0.09 * u, (upper ? 0.015 : -0.015) * s * open, 0.07 * (1 - 0.4 * s)],
  mouthSmileLeft: sided(1, ({ u }, side) => [0.04 * side * corner(u, side), 0.055 * corner(u, side), -0.03 * corner(u, side)]),
  mouthSmileRight: sided(-1, ({ u }, side) => [0.04 * side * corner(u, side), 0.055 * corner(u, side), -0.03 * corner(u, side)]),
  mouthFrownLeft: sided(1, ({ u }, side) => [0, -0.05 * corner(u, side), -0.01 * corner(u, side)]),
  mouthFrownRight: sided(-1, ({ u }, side) => [0, -0.05 * corner(u, side), -0.01 * corner(u, side)]),
  mouthStretchLeft: sided(1, (p, side) => stretch(p, side)),
  mouthStretchRight: sided(-1, (p, side) => stretch(p, side)),
  mouthLowerDownLeft: sided(1, ({ u, upper, open }, side) => [0, upper ? 0 : -0.06 * half(u, side) * open ** 0.6, 0]),
  mouthLowerDownRight: sided(-1, ({ u, upper, open }, side) => [0, upper ? 0 : -0.06 * half(u, side) * open ** 0.6, 0]),
  mouthUpperUpLeft: sided(1, ({ u, upper, open }, side) => [0, upper ? 0.05 * half(u, side) * open ** 0.6 : 0, 0]),
  mouthUpperUpRight: sided(-1, ({ u, upper, open }, side) => [0, upper ? 0.05 * half(u, side) * open ** 0.6 : 0, 0]),
  mouthPressLeft: sided(1, (p, side) => press(p, side)),
  mouthPressRight: sided(-1, (p, side) => press(p, side)),
  // Rolled in: the lip's outer edge comes towards the mouth line and the lip goes back.
  mouthRollLower: ({ s, upper, open }) => (upper ? [0, 0, 0] : [0, 0.035 * s * open, -0.03 * open * (1 - 0.3 * s)]),
  mouthRollUpper: ({ s, upper, open }) => (upper ? [0, -0.03 * s * open, -0.03 * open * (1 - 0.3 * s)] : [0, 0, 0]),
};

// The corner pulled sideways, the lips thinned on that side.
function stretch({ u, s, upper, open }, side) {
  const thin = 0.012 * s * half(u, side) * open;
  return [0.06 * side * corner(u, side), -0.012 * corner(u, side) + (upper ? -thin : thin), 0];
}

// The lips pressed together and flattened on that side.
function press({ u, s, upper, open }, side) {
  const w = half(u, side) * Math.sqrt(open);
  return [0.01 * side * corner(u, side), (upper ? -0.025 : 0.025) * s * w, -0.015 * s * w];
}

// --- geometry ----------------------------------------------------------------------

// A grid mesh over (i, j), closed around i: positions from at(i, j) and, per
// named shape, the displaced positions from shapes[name](i, j). The shapes
// become relative morph targets (position and normal deltas).
function morphingGrid(ringSize, rows, at, shapes = {}) {
  const index = [];
  for (let i = 0; i < ringSize; i++) {
    for (let j = 0; j + 1 < rows; j++) {
      const a = i * rows + j, b = ((i + 1) % ringSize) * rows + j;
      index.push(a, a + 1, b, b, a + 1, b + 1);  // front faces towards +z
    }
  }
  const build = (f) => {
    const g = new THREE.BufferGeometry();
    const p = [];
    for (let i = 0; i < ringSize; i++) for (let j = 0; j < rows; j++) p.push(...f(i, j));
    g.setAttribute('position', new THREE.Float32BufferAttribute(p, 3));
    g.setIndex(index);
    g.computeVertexNormals();
    return g;
  };
  const geometry = build(at);
  return withMorphTargets(geometry, Object.entries(shapes).map(([name, f]) => [name, build(f)]));
}

// `geometry` with each [name, displaced copy] as a relative morph target.
function withMorphTargets(geometry, targets) {
  const delta = (attribute, target) => new THREE.Float32BufferAttribute(target.array.map((v, k) => v - attribute.array[k]), 3);
  geometry.morphAttributes.position = [];
  geometry.morphAttributes.normal = [];
  for (const [name, target] of targets) {
    const position = delta(geometry.attributes.position, target.attributes.position);
    const normal = delta(geometry.attributes.normal, target.attributes.normal);
    position.name = normal.name = name;
    geometry.morphAttributes.position.push(position);
    geometry.morphAttributes.normal.push(normal);
  }
  geometry.morphTargetsRelative = true;
  return geometry;
}

const add = (a, b) => a.map((v, k) => v + b[k]);
// Mouth-centred [x, y, height above the skin] to model space.
const onFace = ([x, y, lift]) => [x, MOUTH.y + y, surfaceZ(x, MOUTH.y + y) + lift];

const RING = 96, ACROSS = 10;
const ringAngle = (i) => (2 * Math.PI * i) / RING;

function lipsGeometry() {
  const point = (i, j) => lipPoint(ringAngle(i), j / (ACROSS - 1));
  const shapes = Object.fromEntries(Object.entries(LIP_SHAPES).map(([name, shape]) =>
    [name, (i, j) => { const p = point(i, j); return onFace(add(lipRest(p), shape(p))); }]));
  return morphingGrid(RING, ACROSS, (i, j) => onFace(lipRest(point(i, j))), shapes);
}

// The dark inside of the mouth: a sheet just in front of the skin filling the
// lips' inner edge (a little beyond it, under the lips), following that edge
// through every shape.
function interiorGeometry() {
  const RADII = 6, MARGIN = 0.022;
  const point = (i, j) => {
    const p = lipPoint(ringAngle(i), 0);
    const r = j / (RADII - 1);
    const rest = lipRest(p);
    return { p, r, xy: [r * (rest[0] + 0.3 * MARGIN * p.u), r * (rest[1] + MARGIN * p.v)] };
  };
  const place = ({ r, xy }, [dx, dy]) => onFace([xy[0] + r * dx, xy[1] + r * dy, LAYER.interior]);
  const shapes = Object.fromEntries(Object.entries(LIP_SHAPES).map(([name, shape]) =>
    [name, (i, j) => { const q = point(i, j); return place(q, shape(q.p)); }]));
  return morphingGrid(RING, RADII, (i, j) => place(point(i, j), [0, 0]), shapes);
}

// A curved strip of teeth (or the tongue) in front of the interior, from
// `top` down to `bottom` (mouth-centred), `dropWithJaw` of the jaw's drop.
function archGeometry({ halfWidth, top, bottom, layer, dropWithJaw }) {
  const ACROSS_X = 24, ROWS = 4;
  const rest = [], dropped = [];
  const index = [];
  for (let i = 0; i < ACROSS_X; i++) {
    for (let j = 0; j < ROWS; j++) {
      const x = halfWidth * (2 * i / (ACROSS_X - 1) - 1);
      // Rounded at the sides, as a row of teeth or a tongue tip is.
      const y = top + (bottom - top) * (j / (ROWS - 1)) * (1 - 0.35 * (x / halfWidth) ** 4);
      rest.push(...onFace([x, y, layer]));
      dropped.push(...onFace([x, y - JAW_DROP * dropWithJaw, layer]));
      if (i + 1 < ACROSS_X && j + 1 < ROWS) {
        const a = i * ROWS + j, b = a + ROWS;
        index.push(a, a + 1, b, b, a + 1, b + 1);
      }
    }
  }
  const make = (p) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(p, 3));
    g.setIndex(index);
    g.computeVertexNormals();
    return g;
  };
  return dropWithJaw ? withMorphTargets(make(rest), [['jawOpen', make(dropped)]]) : make(rest);
}

// The skull, its chin dropping with the jaw (the lower front of the face, fading towards the ears and the neck).
function skinGeometry() {
  const sphere = new THREE.SphereGeometry(1, 128, 96);
  const p = sphere.attributes.position;
  const rest = [], dropped = [];
  for (let k = 0; k < p.count; k++) {
    const [x, y, z] = shapeHead(p.getX(k), p.getY(k), p.getZ(k));
    const jaw = smoothstep(MOUTH.y - 0.03, MOUTH.y - 0.3, y) * smoothstep(0.05, 0.55, p.getZ(k)) *
      (1 - smoothstep(0.45, 0.85, Math.abs(p.getX(k))));
    rest.push(x, y, z);
    dropped.push(x, y - JAW_DROP * jaw, z - 0.02 * jaw);
  }
  const make = (positions) => {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
    g.setIndex(sphere.index);
    g.computeVertexNormals();
    return g;
  };
  return withMorphTargets(make(rest), [['jawOpen', make(dropped)]]);
}

// A cap of the head's shape a little above the skin, tilted back so it comes lower behind.
function hairGeometry() {
  const cap = new THREE.SphereGeometry(1, 96, 32, 0, 2 * Math.PI, 0, 1.28);
  cap.rotateX(-0.38);
  const p = cap.attributes.position;
  for (let k = 0; k < p.count; k++) {
    const [x, y, z] = shapeHead(p.getX(k), p.getY(k), p.getZ(k));
    p.setXYZ(k, 1.045 * x, 1.045 * y + 0.02, 1.045 * z);
  }
  cap.computeVertexNormals();
  return cap;
}

// --- the parts ---------------------------------------------------------------------

const material = (color, options = {}) => new THREE.MeshStandardMaterial({ color, roughness: 0.6, ...options });
const mesh = (name, geometry, mat, renderOrder = 0) => Object.assign(new THREE.Mesh(geometry, mat), { name, renderOrder });

// The interior marks where the mouth is open (stencil 1); teeth and tongue
// are drawn only there, so they never show outside the lips.
const INSIDE_MOUTH = { stencilWrite: true, stencilRef: 1, stencilFunc: THREE.EqualStencilFunc };

function eye(side, skin) {
  const group = new THREE.Group();
  const x = 0.3 * side, y = 0.06;
  group.position.set(x, y, surfaceZ(x, y) - 0.055);
  const R = 0.12;
  const cap = (radius, angle, color, options) => {
    const g = new THREE.SphereGeometry(radius, 32, 12, 0, 2 * Math.PI, 0, angle).rotateX(Math.PI / 2);
    return new THREE.Mesh(g, material(color, options));
  };
  group.add(new THREE.Mesh(new THREE.SphereGeometry(R, 32, 24), material(0xfbfaf6, { roughness: 0.25 })));
  group.add(cap(R * 1.004, 0.55, 0x6b4326, { roughness: 0.3 }));
  group.add(cap(R * 1.008, 0.26, 0x141010, { roughness: 0.2 }));
  const glint = new THREE.Mesh(new THREE.SphereGeometry(0.016, 12, 8), new THREE.MeshBasicMaterial({ color: 0xffffff }));
  glint.position.set(-0.03, 0.035, R * 0.98);
  group.add(glint);
  // The upper lid: a skin-coloured shell over the top of the eye, turned down to blink.
  const lid = new THREE.Mesh(new THREE.SphereGeometry(R * 1.06, 32, 16, 0, 2 * Math.PI, 0, Math.PI / 2), skin);
  lid.name = 'eyelid';
  group.add(lid);
  return { group, lid };
}

function brow(side, color) {
  const points = [0, 0.25, 0.5, 0.75, 1].map((t) => {
    const x = side * (0.15 + 0.28 * t), y = 0.29 + 0.06 * Math.sin(Math.PI * (0.25 + 0.75 * t)) - 0.02 * t;
    return new THREE.Vector3(x, y, surfaceZ(x, y) + 0.008);
  });
  return new THREE.Mesh(new THREE.TubeGeometry(new THREE.CatmullRomCurve3(points), 24, 0.02, 8), material(color, { roughness: 0.9 }));
}

function ear(side, skin) {
  const e = new THREE.Mesh(new THREE.SphereGeometry(0.17, 24, 16), skin);
  e.scale.set(0.4, 0.9, 0.6);
  e.position.set(side * 0.83, -0.02, -0.03);
  return e;
}

const OPEN_LID = -0.55, CLOSED_LID = 0.95;  // the lids' turn about x, radians

// The head as a THREE.Group (its mouth meshes morph; see above), with
// `blink(amount)` (0 open, 1 closed) for the page's idle animation.
export function createProceduralHead() {
  const head = new THREE.Group();
  head.name = 'procedural head';
  const skin = material(0xf0c4a0, { roughness: 0.65 });
  const dark = 0x3a2617;

  head.add(mesh('skin', skinGeometry(), skin));
  head.add(mesh('hair', hairGeometry(), material(0x4a3020, { roughness: 0.85, side: THREE.DoubleSide })));
  head.add(ear(1, skin), ear(-1, skin), brow(1, dark), brow(-1, dark));
  const nose = new THREE.Mesh(new THREE.SphereGeometry(0.085, 24, 16), material(0xeab892, { roughness: 0.6 }));
  nose.scale.set(0.85, 0.75, 0.8);
  nose.position.set(0, -0.2, surfaceZ(0, -0.2) - 0.01);
  head.add(nose);
  const eyes = [eye(1, skin), eye(-1, skin)];
  for (const { group } of eyes) head.add(group);

  const interior = material(0x3d1016, {
    roughness: 1, polygonOffset: true, polygonOffsetFactor: -2, polygonOffsetUnits: -4,
    stencilWrite: true, stencilRef: 1, stencilZPass: THREE.ReplaceStencilOp,
  });
  head.add(mesh('mouth interior', interiorGeometry(), interior, 1));
  head.add(mesh('tongue', archGeometry({ halfWidth: 0.11, top: -0.045, bottom: -0.11, layer: LAYER.tongue, dropWithJaw: 0.75 }),
    material(0xb4525c, { roughness: 0.5, ...INSIDE_MOUTH }), 2));
  const teeth = material(0xf6f2ea, { roughness: 0.35, ...INSIDE_MOUTH });
  head.add(mesh('upper teeth', archGeometry({ halfWidth: 0.14, top: 0.035, bottom: -0.03, layer: LAYER.teeth, dropWithJaw: 0 }), teeth, 3));
  head.add(mesh('lower teeth', archGeometry({ halfWidth: 0.13, top: -0.005, bottom: -0.06, layer: LAYER.teeth, dropWithJaw: 0.95 }), teeth, 3));
  head.add(mesh('lips', lipsGeometry(), material(0xc45a62, { roughness: 0.45 }), 4));

  head.blink = (amount) => {
    for (const { lid } of eyes) lid.rotation.x = OPEN_LID + (CLOSED_LID - OPEN_LID) * amount;
  };
  head.blink(0);
  return head;
}

// Neck and shoulders under the head, in a shirt.
export function createBody() {
  const body = new THREE.Group();
  const neck = new THREE.Mesh(new THREE.CylinderGeometry(0.3, 0.36, 0.9, 32, 1, true), material(0xe6b48f, { roughness: 0.7 }));
  neck.position.set(0, -1.15, -0.12);
  const shoulders = new THREE.Mesh(new THREE.SphereGeometry(1, 48, 24), material(0x2f7d8c, { roughness: 0.8 }));
  shoulders.scale.set(1.35, 0.55, 0.7);
  shoulders.position.set(0, -1.95, -0.15);
  body.add(neck, shoulders);
  return body;
}
