// SPDX-License-Identifier: MIT
// Switching distances of a gltf-lod MSFT_lod chain, shared by three-msft-lod.js and
// babylon-msft-lod.js. No dependencies.
//
// A level whose error is e (world units) is acceptable at camera distance d when the error,
// projected, spans at most pixelError pixels of a viewport viewportHeight pixels high:
//     e * viewportHeight / (2 * d * tan(fovY / 2)) <= pixelError,
// so level k shows from   d_k = e_k * viewportHeight / (2 * tan(fovY / 2) * pixelError).
// gltf-lod writes e_k into the LOD0 node's extras.lod_errors (LOD0 first, 0; the LOD0 node's own
// units, so they are multiplied by its world scale). A file without lod_errors (another tool's)
// falls back to MSFT_screencoverage as Unity's LODGroup reads it: c_{k-1} is the fraction of the
// viewport height that the bounding sphere's diameter (world radius R) spans when level k takes
// over, so d_k = R / (c_{k-1} * tan(fovY / 2)); pixelError and viewportHeight are then the file's.

const finiteList = (v, n) => Array.isArray(v) && v.length === n && v.every((x) => typeof x === 'number' && Number.isFinite(x) && x >= 0);

// extras: the LOD0 node's extras; levels: 1 + MSFT_lod.ids.length. Returns the distance (world
// units, from the object's centre) from which each level shows, [0, d_1, ..., d_n], nondecreasing,
// or null when the extras carry neither list.
export function levelDistances(extras, levels, { worldScale = 1, worldRadius = 0, fovY, viewportHeight, pixelError = 1 }) {
  const t = Math.tan(fovY / 2);
  let d = null;
  if (extras && finiteList(extras.lod_errors, levels)) {
    d = extras.lod_errors.map((e) => (e * worldScale * viewportHeight) / (2 * t * pixelError));
  } else if (extras && finiteList(extras.MSFT_screencoverage, levels) && worldRadius > 0) {
    const c = extras.MSFT_screencoverage;
    d = c.map((_, k) => (k === 0 ? 0 : c[k - 1] > 0 ? worldRadius / (c[k - 1] * t) : Infinity));
  }
  if (!d) return null;
  d[0] = 0;
  for (let k = 1; k < d.length; k++) d[k] = Math.max(d[k], d[k - 1]);
  return d;
}
