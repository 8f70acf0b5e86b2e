// SPDX-License-Identifier: MIT
// three.js: switching distances for the THREE.LOD objects that three-gltf-extensions' MSFT_lod
// plugin (GLTFLodExtension) builds from a gltf-lod output. The plugin places level k at 1 / c_{k-1}
// whatever the object's size and the camera; setLodDistances() replaces that with the distance
// where the level's error spans pixelError pixels (msft-lod-distances.js). Call it after loading,
// and again when the camera's fov, the viewport height or the object's scale change:
//
//   loader.register((parser) => new GLTFLodExtension(parser));
//   const gltf = await loader.loadAsync(url);
//   setLodDistances(gltf.scene, camera, renderer.domElement.height, { pixelError: 1 });
//
// THREE.LOD measures the distance from the camera to its own origin (divided by camera.zoom).
import { Box3, Sphere } from 'three';
import { levelDistances } from './msft-lod-distances.js';

const box = new Box3();
const sphere = new Sphere();

// Returns the number of THREE.LOD objects whose distances were set.
export function setLodDistances(root, camera, viewportHeight, { pixelError = 1 } = {}) {
  root.updateMatrixWorld(true);
  let count = 0;
  root.traverse((lod) => {
    if (!lod.isLOD || lod.levels.length < 2) return;
    // The plugin's levels are in chain order (its own distances grow along the chain); level 0's
    // object is the LOD0 node, whose userData holds the node's extras (GLTFLoader copies them).
    const lod0 = lod.levels[0].object;
    box.setFromObject(lod0).getBoundingSphere(sphere);  // for files without lod_errors only
    const d = levelDistances(lod0.userData, lod.levels.length, {
      worldScale: lod0.matrixWorld.getMaxScaleOnAxis(),
      worldRadius: sphere.radius,
      fovY: (camera.fov * Math.PI) / 180,
      viewportHeight,
      pixelError,
    });
    if (!d) return;
    lod.levels.forEach((level, k) => { level.distance = d[k]; });
    count++;
  });
  return count;
}
