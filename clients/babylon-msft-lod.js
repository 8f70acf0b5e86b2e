// SPDX-License-Identifier: MIT
// Babylon.js: MSFT_lod as distance-switched LOD levels. Babylon's own MSFT_lod loader extension
// loads the levels progressively (coarsest first), disposes each once a finer one is in and ends
// on LOD0; it never switches by distance. registerMsftLod() replaces it with a loader extension
// that loads every level of a chain and gives each LOD0 primitive mesh its level meshes with
// Mesh.addLODLevel, at the distance where each level's error spans pixelError pixels
// (msft-lod-distances.js). setLodDistances() sets them again for another camera or viewport:
//
//   registerMsftLod(BABYLON);                 // before loading; BABYLON is the global or the module
//   await BABYLON.SceneLoader.AppendAsync('', url, scene);
//   setLodDistances(scene, camera, engine.getRenderHeight(), { pixelError: 1 });
//
// Babylon measures the distance from the camera to each primitive mesh's bounding sphere centre.
import { levelDistances } from './msft-lod-distances.js';

const NAME = 'MSFT_lod';

class MsftLodLevels {
  constructor(loader) {
    this.name = NAME;
    this.order = 100;
    this._loader = loader;
    this.enabled = loader.isExtensionUsed(NAME);
  }

  dispose() { this._loader = null; }

  loadNodeAsync(context, node, assign) {
    const ext = node.extensions && node.extensions[NAME];
    const loader = this._loader;
    const nodes = loader.gltf.nodes || [];
    if (!ext || !Array.isArray(ext.ids) || !ext.ids.every((id) => nodes[id] && nodes[id] !== node)) return null;
    // LOD0 as the loader would load it (it skips this extension for this node); each level's node
    // is loaded disabled, until setLodDistances makes its meshes LOD levels: Babylon then draws a
    // level only through its LOD0 mesh (with that mesh's world matrix), never on its own.
    const lod0 = loader.loadNodeAsync(context, node, assign);
    const levels = ext.ids.map((id) => {
      const n = nodes[id];
      return loader.loadNodeAsync(`/nodes/${id}`, n, (t) => t.setEnabled(false)).then(() => n);
    });
    return Promise.all([lod0, ...levels]).then(([root, ...levelNodes]) => {
      const prims = [node, ...levelNodes].map((n) => n._primitiveBabylonMeshes || []);
      for (const t of levelNodes) t._babylonTransformNode.parent = root.parent;
      // One chain per primitive: level k's primitive j replaces LOD0's primitive j.
      const chain = { root, extras: node.extras || {}, levelRoots: levelNodes.map((n) => n._babylonTransformNode),
        levels: prims[0].map((m, j) => prims.map((p) => p[j])) };
      if (chain.levels.length && chain.levels.every((l) => l.every(Boolean))) {
        root.metadata = root.metadata || {};
        root.metadata.gltflodChain = chain;
      }
      return root;
    });
  }
}

export function registerMsftLod(BABYLON) {
  BABYLON.GLTF2.unregisterGLTFExtension(NAME);
  BABYLON.GLTF2.registerGLTFExtension(NAME, true, (loader) => new MsftLodLevels(loader));
}

// Sets (or resets) the LOD levels of every chain in the scene for camera and viewportHeight
// pixels. Returns the number of chains set.
export function setLodDistances(scene, camera, viewportHeight, { pixelError = 1 } = {}) {
  let count = 0;
  for (const t of [...scene.transformNodes, ...scene.meshes]) {
    const chain = t.metadata && t.metadata.gltflodChain;
    if (!chain) continue;
    t.computeWorldMatrix(true);
    const { min, max } = t.getHierarchyBoundingVectors(true);
    const s = t.getWorldMatrix().m;  // column lengths of the world matrix: the world scale per axis
    const scale = Math.max(Math.hypot(s[0], s[1], s[2]), Math.hypot(s[4], s[5], s[6]), Math.hypot(s[8], s[9], s[10]));
    const d = levelDistances(chain.extras, chain.levels[0].length, {
      worldScale: scale,
      worldRadius: max.subtract(min).length() / 2,
      fovY: camera.fov,
      viewportHeight,
      pixelError,
    });
    if (!d) continue;
    for (const meshes of chain.levels) {
      const lod0 = meshes[0];
      for (const l of lod0.getLODLevels().slice()) lod0.removeLODLevel(l.mesh);
      for (let k = 1; k < meshes.length; k++) lod0.addLODLevel(d[k], meshes[k]);
    }
    for (const t of chain.levelRoots) t.setEnabled(true);
    count++;
  }
  return count;
}
