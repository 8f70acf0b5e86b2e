// A sample at a given real size, for the switching-distance test (tests/clients.sh, run.mjs
// --distances): the scene's root nodes move under one new root node with a uniform scale, so
// that the bounding box's largest side is SIZE metres. The mesh data is not touched, so gltf-lod
// measures its errors in the mesh's own units and the clients must apply the node's scale.
//   node scaled_asset.mjs IN.glb OUT.glb SIZE
// Prints the scale. Only node translations and scales are allowed in IN's scene (enough for the
// bundled samples); anything else is an error.
import fs from 'node:fs';

const [input, output, sizeText] = process.argv.slice(2);
const size = Number(sizeText);
if (!input || !output || !(size > 0)) {
  console.error('usage: node scaled_asset.mjs IN.glb OUT.glb SIZE');
  process.exit(2);
}
const b = fs.readFileSync(input);
if (b.readUInt32LE(0) !== 0x46546c67) throw new Error(`${input}: not a .glb`);
const jsonLen = b.readUInt32LE(12);
const json = JSON.parse(b.subarray(20, 20 + jsonLen).toString('utf8'));
const scene = json.scenes[json.scene || 0];

// The scene's bounding box from the POSITION bounds of every mesh, through translations and scales.
const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
function visit(i, t, s) {
  const n = json.nodes[i];
  if (n.matrix || n.rotation) throw new Error(`${input}: nodes[${i}] has a matrix or a rotation`);
  const nt = (n.translation || [0, 0, 0]).map((v, a) => t[a] + s[a] * v);
  const ns = (n.scale || [1, 1, 1]).map((v, a) => s[a] * v);
  if (n.mesh !== undefined) {
    for (const p of json.meshes[n.mesh].primitives) {
      const acc = json.accessors[p.attributes.POSITION];
      for (let a = 0; a < 3; a++) {
        const lo = nt[a] + ns[a] * acc.min[a], hi = nt[a] + ns[a] * acc.max[a];
        min[a] = Math.min(min[a], lo, hi);
        max[a] = Math.max(max[a], lo, hi);
      }
    }
  }
  for (const c of n.children || []) visit(c, nt, ns);
}
for (const i of scene.nodes) visit(i, [0, 0, 0], [1, 1, 1]);
const scale = size / Math.max(...max.map((v, a) => v - min[a]));

json.nodes.push({ name: `scaled_to_${size}m`, scale: [scale, scale, scale], children: scene.nodes });
scene.nodes = [json.nodes.length - 1];

let text = Buffer.from(JSON.stringify(json));
text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
const rest = b.subarray(20 + jsonLen);
const header = Buffer.alloc(20);
header.writeUInt32LE(0x46546c67, 0);
header.writeUInt32LE(2, 4);
header.writeUInt32LE(20 + text.length + rest.length, 8);
header.writeUInt32LE(text.length, 12);
header.writeUInt32LE(0x4e4f534a, 16);
fs.writeFileSync(output, Buffer.concat([header, text, rest]));
console.log(scale);
