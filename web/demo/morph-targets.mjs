// Driving an avatar's morph targets by name: the same code for the procedural
// head and for any glTF avatar (Ready Player Me, VRM and Blender exports spell
// the ARKit names with varying case, so names match case-insensitively).

// Each mesh's morph target indices by lower-case name, made once per mesh.
const lowerCaseIndex = new WeakMap();
function targetIndex(mesh) {
  let index = lowerCaseIndex.get(mesh);
  if (!index) {
    index = new Map(Object.entries(mesh.morphTargetDictionary).map(([name, i]) => [name.toLowerCase(), i]));
    lowerCaseIndex.set(mesh, index);
  }
  return index;
}

// Every mesh under `root` that has morph targets.
function morphingMeshes(root) {
  const meshes = [];
  root.traverse((o) => { if (o.morphTargetDictionary && o.morphTargetInfluences) meshes.push(o); });
  return meshes;
}

// Sets, on every mesh under `root`, the morph target named names[k] to
// values[k] (a value of null or undefined leaves it). Returns how many
// targets were set (0: the avatar has none of these names).
export function driveMorphTargets(root, names, values) {
  let set = 0;
  for (const mesh of morphingMeshes(root)) {
    const index = targetIndex(mesh);
    names.forEach((name, k) => {
      const i = index.get(name.toLowerCase());
      if (i === undefined || values[k] == null) return;
      mesh.morphTargetInfluences[i] = values[k];
      set++;
    });
  }
  return set;
}

// Of `names`, those some mesh under `root` has as a morph target.
export function matchingTargets(root, names) {
  const found = new Set(morphingMeshes(root).flatMap((mesh) => [...targetIndex(mesh).keys()]));
  return names.filter((name) => found.has(name.toLowerCase()));
}

// { name: influence } of `names` under `root` (the largest over its meshes), for display and tests.
export function readInfluences(root, names) {
  const out = {};
  for (const mesh of morphingMeshes(root)) {
    const index = targetIndex(mesh);
    for (const name of names) {
      const i = index.get(name.toLowerCase());
      if (i !== undefined) out[name] = Math.max(out[name] ?? -Infinity, mesh.morphTargetInfluences[i]);
    }
  }
  return out;
}
