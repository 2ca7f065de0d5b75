// The avatar page's TalkingHead stage (avatar.html?engine=talkinghead): the
// TalkingHead class (npm @met4citizen/talkinghead) draws the avatar and runs
// its idle life (breathing, glances, blinks), and mouthpiece's adapter
// (web/talkinghead.mjs) drives its mouth. TalkingHead shows full-body avatars
// only: it poses about fifty named bones, so the procedural head gets a
// skeleton with those names (a stick figure without a body mesh, the head on
// its Head bone), exported to a GLB in the page; ?avatar=URL loads a real one
// (Ready Player Me, or another TalkingHead avatar).
//
// window.__talkingHead: the TalkingHead, for the console.
import * as THREE from 'three';
import { GLTFExporter } from 'three/addons/exporters/GLTFExporter.js';

import { driveTalkingHead } from '../talkinghead.mjs';
import { createBody, createProceduralHead } from './procedural-head.mjs';

// Where the skeleton's bones sit relative to their parents (metres, a standing
// adult). As in Ready Player Me's skeleton, which TalkingHead's poses are
// written for, each limb bone points along its own +y and the poses turn it
// into place (the legs by about 180 degrees, the arms out to the sides);
// bones not listed hang off the hips.
const SKELETON = [
  ['Hips', null, [0, 1.0, 0]], ['Spine', 'Hips', [0, 0.1, 0]], ['Spine1', 'Spine', [0, 0.12, 0]],
  ['Spine2', 'Spine1', [0, 0.12, 0]], ['Neck', 'Spine2', [0, 0.14, 0]], ['Head', 'Neck', [0, 0.1, 0]],
  ['LeftEye', 'Head', [0.032, 0.06, 0.08]], ['RightEye', 'Head', [-0.032, 0.06, 0.08]],
  ['LeftShoulder', 'Spine2', [0.06, 0.1, 0]], ['RightShoulder', 'Spine2', [-0.06, 0.1, 0]],
  ['LeftArm', 'LeftShoulder', [0, 0.12, 0]], ['RightArm', 'RightShoulder', [0, 0.12, 0]],
  ['LeftForeArm', 'LeftArm', [0, 0.27, 0]], ['RightForeArm', 'RightArm', [0, 0.27, 0]],
  ['LeftHand', 'LeftForeArm', [0, 0.25, 0]], ['RightHand', 'RightForeArm', [0, 0.25, 0]],
  ['LeftUpLeg', 'Hips', [0.09, -0.05, 0]], ['RightUpLeg', 'Hips', [-0.09, -0.05, 0]],
  ['LeftLeg', 'LeftUpLeg', [0, 0.42, 0]], ['RightLeg', 'RightUpLeg', [0, 0.42, 0]],
  ['LeftFoot', 'LeftLeg', [0, 0.42, 0]], ['RightFoot', 'RightLeg', [0, 0.42, 0]],
  ['LeftToeBase', 'LeftFoot', [0, 0.12, 0]], ['RightToeBase', 'RightFoot', [0, 0.12, 0]],
];
const HEAD_SCALE = 0.11;  // the procedural head is about 2 units wide; a head about 0.22 m

// ARKit's 52 blend shapes (Apple, ARFaceAnchor.BlendShapeLocation): TalkingHead
// animates all of them (blinks, glances, moods), so an avatar must have each.
const ARKIT = [
  'browDownLeft', 'browDownRight', 'browInnerUp', 'browOuterUpLeft', 'browOuterUpRight', 'cheekPuff', 'cheekSquintLeft',
  'cheekSquintRight', 'eyeBlinkLeft', 'eyeBlinkRight', 'eyeLookDownLeft', 'eyeLookDownRight', 'eyeLookInLeft',
  'eyeLookInRight', 'eyeLookOutLeft', 'eyeLookOutRight', 'eyeLookUpLeft', 'eyeLookUpRight', 'eyeSquintLeft',
  'eyeSquintRight', 'eyeWideLeft', 'eyeWideRight', 'jawForward', 'jawLeft', 'jawOpen', 'jawRight', 'mouthClose',
  'mouthDimpleLeft', 'mouthDimpleRight', 'mouthFrownLeft', 'mouthFrownRight', 'mouthFunnel', 'mouthLeft',
  'mouthLowerDownLeft', 'mouthLowerDownRight', 'mouthPressLeft', 'mouthPressRight', 'mouthPucker', 'mouthRight',
  'mouthRollLower', 'mouthRollUpper', 'mouthShrugLower', 'mouthShrugUpper', 'mouthSmileLeft', 'mouthSmileRight',
  'mouthStretchLeft', 'mouthStretchRight', 'mouthUpperUpLeft', 'mouthUpperUpRight', 'noseSneerLeft', 'noseSneerRight',
  'tongueOut',
];

// Gives the mesh a still (zero) morph target for each ARKit name no mesh of
// `root` has: the procedural head moves only its mouth.
function addStillTargets(root, mesh) {
  const have = new Set();
  root.traverse((o) => Object.keys(o.morphTargetDictionary ?? {}).forEach((n) => have.add(n)));
  const g = mesh.geometry;
  for (const name of ARKIT.filter((n) => !have.has(n))) {
    for (const kind of ['position', 'normal']) {
      const still = new THREE.Float32BufferAttribute(new Float32Array(g.attributes[kind].count * 3), 3);
      still.name = name;
      (g.morphAttributes[kind] ??= []).push(still);
    }
  }
  g.morphTargetsRelative = true;
  mesh.updateMorphTargets();
}

// A GLB (object URL) of the procedural head on a skeleton with `boneNames`.
async function riggedHead(boneNames) {
  const armature = new THREE.Group();
  armature.name = 'Armature';
  const bones = new Map();
  const bone = (name) => {
    if (!bones.has(name)) {
      const b = new THREE.Bone();
      b.name = name;
      bones.set(name, b);
    }
    return bones.get(name);
  };
  for (const [name, parent, at] of SKELETON) {
    const b = bone(name);
    b.position.fromArray(at);
    (parent ? bone(parent) : armature).add(b);
  }
  for (const name of boneNames) if (!bones.has(name)) bone('Hips').add(bone(name));
  const head = createProceduralHead();
  addStillTargets(head, head.getObjectByName('skin'));
  head.add(createBody());
  head.scale.setScalar(HEAD_SCALE);
  head.position.set(0, 0.1, 0.02);
  bone('Head').add(head);
  // TalkingHead stands an avatar on the floor by the lowest point of its
  // meshes: an unseen speck at each toe marks where the floor is.
  const speck = new THREE.MeshBasicMaterial({ transparent: true, opacity: 0, depthWrite: false });
  for (const toe of ['LeftToeBase', 'RightToeBase']) bone(toe).add(new THREE.Mesh(new THREE.BoxGeometry(0.01, 0.01, 0.01), speck));
  const scene = new THREE.Scene();
  scene.add(armature);
  const glb = await new GLTFExporter().parseAsync(scene, { binary: true });
  return { url: URL.createObjectURL(new Blob([glb], { type: 'model/gltf-binary' })), materials: materialsByName(head) };
}

// Each mesh's material and draw order by the name glTF gives it back under.
function materialsByName(root) {
  const m = new Map();
  root.traverse((o) => {
    if (o.isMesh) m.set(THREE.PropertyBinding.sanitizeNodeName(o.name), { material: o.material, renderOrder: o.renderOrder });
  });
  return m;
}

/**
 * Shows TalkingHead in `container`, its mouth driven by `face` (a TalkingFace,
 * ready). Returns { root (the avatar's scene graph), source, targets }.
 */
export async function talkingHeadStage(container, face, avatarUrl) {
  const { TalkingHead } = await import('talkinghead');
  const head = new TalkingHead(container, {
    lipsyncModules: [], cameraView: 'head', avatarMood: 'neutral', cameraRotateEnable: true, cameraZoomEnable: true,
  });
  const rigged = avatarUrl ? null : await riggedHead(new Set(head.posePropNames.map((p) => p.split('.')[0])));
  try {
    await head.showAvatar({ url: avatarUrl ?? rigged.url, body: 'M', avatarMood: 'neutral', lipsyncLang: 'en' });
  } finally {
    if (rigged) URL.revokeObjectURL(rigged.url);
  }
  // glTF keeps neither the procedural materials' stencil (teeth only inside
  // the open mouth) nor their draw order: give them back.
  if (rigged) {
    head.armature.traverse((o) => {
      const m = o.isMesh && rigged.materials.get(o.name);
      if (m) Object.assign(o, m);
    });
  }
  const drive = driveTalkingHead(head, face);
  window.__talkingHead = head;  // for the console
  return { root: head.armature, source: avatarUrl ?? 'procedural', targets: drive.targets };
}
