// The avatar page's three.js scene: a lit stage, a camera framing the
// avatar's face (drag to turn around it), drawn only when something changed.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

export class AvatarScene {
  constructor(canvas) {
    // The stencil buffer lets the procedural head draw its teeth only inside the open mouth.
    this.renderer = new THREE.WebGLRenderer({ canvas, antialias: true, alpha: true, stencil: true });
    this.renderer.setPixelRatio(Math.min(devicePixelRatio || 1, 2));
    this.renderer.toneMapping = THREE.ACESFilmicToneMapping;
    this.scene = new THREE.Scene();
    this.camera = new THREE.PerspectiveCamera(26, 1, 0.05, 100);
    this.scene.add(new THREE.HemisphereLight(0xfff6ee, 0x8a7a70, 1.5));
    const key = new THREE.DirectionalLight(0xffffff, 2.2);
    key.position.set(-2, 3, 4);
    const rim = new THREE.DirectionalLight(0xcfe3ff, 1.2);
    rim.position.set(3, 1, -3);
    this.scene.add(key, rim);
    this.controls = new OrbitControls(this.camera, canvas);
    this.controls.enablePan = false;
    this.controls.addEventListener('change', () => this.requestRender());
    this.avatar = null;
    new ResizeObserver(() => this.#resize()).observe(canvas);
  }

  // Shows `root` (with `extras`, e.g. a body, beside it) in place of the last
  // avatar, the camera on `focus` (the face: default the whole of root).
  show(root, { focus = root, extras = [] } = {}) {
    if (this.avatar) this.scene.remove(...this.avatar);
    this.avatar = [root, ...extras];
    this.scene.add(...this.avatar);
    this.focus = focus;
    this.#frame(focus);
    this.requestRender();
  }

  // The camera a little above `object`'s centre, far enough back to show all of it.
  #frame(object) {
    const box = new THREE.Box3().setFromObject(object);
    const size = box.getSize(new THREE.Vector3()), centre = box.getCenter(new THREE.Vector3());
    const fit = Math.max(size.y, size.x / this.camera.aspect) * 1.35;
    const distance = fit / (2 * Math.tan(THREE.MathUtils.degToRad(this.camera.fov / 2)));
    this.camera.position.set(centre.x, centre.y + 0.08 * size.y, centre.z + size.z / 2 + distance);
    this.controls.target.copy(centre);
    this.controls.update();
  }

  requestRender() {
    if (this.queued) return;
    this.queued = true;
    requestAnimationFrame(() => {
      this.queued = false;
      this.renderer.render(this.scene, this.camera);
    });
  }

  #resize() {
    const canvas = this.renderer.domElement;
    this.renderer.setSize(canvas.clientWidth, canvas.clientHeight, false);
    this.camera.aspect = canvas.clientWidth / Math.max(1, canvas.clientHeight);
    this.camera.updateProjectionMatrix();
    if (this.focus) this.#frame(this.focus);
    this.requestRender();
  }
}
