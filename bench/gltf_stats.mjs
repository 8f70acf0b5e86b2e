// Counts what a glTF asset holds, from its JSON only (works on Draco / meshopt / quantized files,
// since accessor counts stay in the JSON): meshes, primitives, triangles (indices count / 3 for
// TRIANGLES primitives, POSITION count / 3 when not indexed), nodes, nodes that carry MSFT_lod and
// the LOD node references they list, image bytes inside the file, and extensionsUsed; for an
// uncompressed GLB also its zero-area triangles (distinct indices, two equal positions).
// Usage: node bench/gltf_stats.mjs FILE.glb|FILE.gltf   -> one JSON object on stdout
import { readFileSync } from 'node:fs';

let bin = null; // GLB binary chunk, if any
function readJson(path) {
  const buf = readFileSync(path);
  if (buf.length >= 12 && buf.readUInt32LE(0) === 0x46546c67) { // 'glTF'
    const len = buf.readUInt32LE(12);
    const type = buf.readUInt32LE(16);
    if (type !== 0x4e4f534a) throw new Error('first GLB chunk is not JSON');
    if (buf.length >= 28 + len) bin = buf.subarray(28 + len, 28 + len + buf.readUInt32LE(20 + len));
    return JSON.parse(buf.subarray(20, 20 + len).toString('utf8'));
  }
  return JSON.parse(buf.toString('utf8'));
}

const gltf = readJson(process.argv[2]);
const SIZE = { 5120: 1, 5121: 1, 5122: 2, 5123: 2, 5125: 4, 5126: 4 };
const NCOMP = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };
// Element i of an accessor stored uncompressed in the GLB binary chunk, as a string key
// (or null when the data is not there: compressed, sparse, external buffer).
function reader(ai) {
  const a = gltf.accessors[ai];
  if (!bin || a.bufferView === undefined || a.sparse) return null;
  const v = gltf.bufferViews[a.bufferView];
  if ((v.buffer || 0) !== 0 || (v.extensions && v.extensions.EXT_meshopt_compression)) return null;
  const size = SIZE[a.componentType] * NCOMP[a.type];
  const stride = v.byteStride || size;
  const base = (v.byteOffset || 0) + (a.byteOffset || 0);
  return (i) => bin.subarray(base + i * stride, base + i * stride + size).toString('hex');
}
// Zero-area triangles (three distinct indices, two equal positions), which a Draco encoder drops.
function degenerate(p) {
  if (p.indices === undefined || (p.extensions && p.extensions.KHR_draco_mesh_compression)) return null;
  const ir = reader(p.indices), pr = reader(p.attributes.POSITION);
  if (!ir || !pr) return null;
  const a = gltf.accessors[p.indices];
  const idx = (i) => parseInt(Buffer.from(ir(i), 'hex').reverse().toString('hex'), 16);
  let n = 0;
  for (let t = 0; t + 2 < a.count; t += 3) {
    const i0 = idx(t), i1 = idx(t + 1), i2 = idx(t + 2);
    if (i0 === i1 || i1 === i2 || i0 === i2) continue;
    const p0 = pr(i0), p1 = pr(i1), p2 = pr(i2);
    if (p0 === p1 || p1 === p2 || p0 === p2) n++;
  }
  return n;
}
const acc = gltf.accessors || [];
let primitives = 0, triangles = 0, zeroArea = 0;
for (const mesh of gltf.meshes || []) {
  for (const p of mesh.primitives || []) {
    primitives++;
    const mode = p.mode === undefined ? 4 : p.mode;
    if (mode !== 4) continue;
    if (p.indices !== undefined) triangles += Math.floor(acc[p.indices].count / 3);
    else if (p.attributes && p.attributes.POSITION !== undefined) triangles += Math.floor(acc[p.attributes.POSITION].count / 3);
    const z = degenerate(p);
    if (z === null) zeroArea = null;
    else if (zeroArea !== null) zeroArea += z;
  }
}
let lodNodes = 0, lodRefs = 0;
for (const n of gltf.nodes || []) {
  const ext = n.extensions && n.extensions.MSFT_lod;
  if (ext) { lodNodes++; lodRefs += (ext.ids || []).length; }
}
// Bytes of images stored in the file (bufferView or data: URI), and images left as external files:
// glTF-Transform embeds every image into a .glb, gltf-lod keeps them as files beside it.
let imageBytes = 0, externalImages = 0;
for (const img of gltf.images || []) {
  if (img.bufferView !== undefined) imageBytes += gltf.bufferViews[img.bufferView].byteLength;
  else if (img.uri && img.uri.startsWith('data:')) imageBytes += Math.floor((img.uri.length - img.uri.indexOf(',') - 1) * 3 / 4);
  else if (img.uri) externalImages++;
}
console.log(JSON.stringify({
  meshes: (gltf.meshes || []).length,
  primitives,
  triangles,
  zero_area_triangles: zeroArea, // null when some primitive's data could not be read
  nodes: (gltf.nodes || []).length,
  lod_nodes: lodNodes,
  lod_refs: lodRefs,
  image_bytes: imageBytes,
  external_images: externalImages,
  extensions: gltf.extensionsUsed || [],
}));
