// clients/gltf-transform-msft-lod.js in glTF-Transform (npm @gltf-transform/*, run by
// tests/clients.sh): each gltf-lod output goes through dedup + prune, then draco, meshopt and a
// texture resize (the last only for files with textures), with the extension registered; every
// MSFT_lod chain of the input must come out with the same levels (the nodes, by name, in order,
// each with its mesh's triangle count) and the same MSFT_screencoverage and lod_errors. The
// canary runs dedup + prune without the extension, and the same check must find the chains lost.
//   node gltf_transform.mjs OUT_DIR FILE.glb...   (writes OUT_DIR/<name>.<steps>.glb)
// One line per check; the last line is "N passed, N failed"; the exit code is 1 if any failed.
import fs from 'node:fs';
import path from 'node:path';
import { Logger, NodeIO } from '@gltf-transform/core';
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { dedup, prune, draco, meshopt, textureCompress } from '@gltf-transform/functions';
import draco3d from 'draco3dgltf';
import { MeshoptEncoder, MeshoptDecoder } from 'meshoptimizer';
import sharp from 'sharp';
import os from 'node:os';
import { fileURLToPath, pathToFileURL } from 'node:url';

// clients/ has no node_modules: the module is imported from a copy in a temporary folder whose
// node_modules is a link to this folder's, so that it gets the same @gltf-transform/core as here
// (Node resolves the link to its real path: one module instance, as a user's install would have).
const here = path.dirname(fileURLToPath(import.meta.url));
const modDir = fs.mkdtempSync(path.join(os.tmpdir(), 'gltflod-gt-'));
fs.copyFileSync(path.join(here, '..', '..', 'clients', 'gltf-transform-msft-lod.js'), path.join(modDir, 'gltf-transform-msft-lod.mjs'));
fs.symlinkSync(path.join(here, 'node_modules'), path.join(modDir, 'node_modules'));
const { MSFTLod } = await import(pathToFileURL(path.join(modDir, 'gltf-transform-msft-lod.mjs')).href);
fs.rmSync(modDir, { recursive: true, force: true });

const [outDir, ...files] = process.argv.slice(2);
if (!outDir || !files.length) {
  console.error('usage: node gltf_transform.mjs OUT_DIR FILE.glb...');
  process.exit(2);
}
fs.mkdirSync(outDir, { recursive: true });

function readJson(file) {
  const b = fs.readFileSync(file);
  return JSON.parse(b.subarray(20, 20 + b.readUInt32LE(12)).toString('utf8'));
}

// Each chain as the file says: LOD0's node name, then per level (LOD0 first) the node's name and
// its mesh's triangles, and the two extras.
function chains(json) {
  const tris = (n) => (json.meshes[n.mesh].primitives || []).reduce((t, p) => t + (p.indices !== undefined ? json.accessors[p.indices].count / 3 : 0), 0);
  return (json.nodes || []).flatMap((n) => {
    const ext = n.extensions && n.extensions.MSFT_lod;
    if (!ext) return [];
    const levels = [n, ...ext.ids.map((i) => json.nodes[i])];
    return [{ name: n.name, levels: levels.map((l) => `${l.name} ${tris(l)}`),
      coverage: JSON.stringify((n.extras || {}).MSFT_screencoverage), errors: JSON.stringify((n.extras || {}).lod_errors) }];
  });
}

// The chains of `want` missing or changed in `got`, as text.
function lost(want, got) {
  const byName = new Map(got.map((c) => [c.name, c]));
  return want.flatMap((w) => {
    const g = byName.get(w.name);
    if (!g) return [`${w.name}: no MSFT_lod`];
    const bad = [];
    if (JSON.stringify(g.levels) !== JSON.stringify(w.levels)) bad.push(`levels ${JSON.stringify(g.levels)}, want ${JSON.stringify(w.levels)}`);
    if (g.coverage !== w.coverage) bad.push(`MSFT_screencoverage ${g.coverage}, want ${w.coverage}`);
    if (g.errors !== w.errors) bad.push(`lod_errors ${g.errors}, want ${w.errors}`);
    return bad.length ? [`${w.name}: ${bad.join('; ')}`] : [];
  });
}

let passed = 0, failed = 0;
function check(ok, what, detail) {
  if (ok) passed++; else failed++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${!ok && detail ? ': ' + detail : ''}`);
}

await MeshoptEncoder.ready;
await MeshoptDecoder.ready;
const deps = {
  'draco3d.encoder': await draco3d.createEncoderModule(),
  'draco3d.decoder': await draco3d.createDecoderModule(),
  'meshopt.encoder': MeshoptEncoder,
  'meshopt.decoder': MeshoptDecoder,
};
// Errors only: glTF-Transform's info lines (prune's counts, the canary's "Missing optional
// extension") would bury the checks' lines.
const logger = new Logger(Logger.Verbosity.ERROR);
const io = new NodeIO().setLogger(logger).registerExtensions([...ALL_EXTENSIONS, MSFTLod]).registerDependencies(deps);
const plainIo = new NodeIO().setLogger(logger).registerExtensions(ALL_EXTENSIONS).registerDependencies(deps);
const steps = [
  ['dedup-prune', () => [dedup(), prune()]],
  ['draco', () => [dedup(), prune(), draco()]],
  ['meshopt', () => [dedup(), prune(), meshopt({ encoder: MeshoptEncoder, level: 'medium' })]],
  ['resize', () => [dedup(), prune(), textureCompress({ encoder: sharp, resize: [64, 64] })], (json) => (json.images || []).length > 0],
];

for (const file of files) {
  const name = path.basename(file, '.glb');
  const want = chains(readJson(file));
  if (!want.length) {
    check(false, `${name}: has MSFT_lod chains`, 'none in the input');
    continue;
  }
  for (const [step, transforms, applies] of steps) {
    if (applies && !applies(readJson(file))) continue;
    const out = path.join(outDir, `${name}.${step}.glb`);
    const doc = (await io.read(file)).setLogger(logger);
    await doc.transform(...transforms());
    await io.write(out, doc);
    const json = readJson(out);
    const bad = lost(want, chains(json));
    check(bad.length === 0 && (json.extensionsUsed || []).includes('MSFT_lod'),
      `${name}: ${step} keeps all ${want.length} chain(s), ${want.reduce((t, c) => t + c.levels.length, 0)} levels`, bad.join(' | ') || 'MSFT_lod not in extensionsUsed');
  }
  // The canary: without the extension the same steps must lose the chains.
  const out = path.join(outDir, `${name}.canary.gltf-transform.glb`);
  const doc = (await plainIo.read(file)).setLogger(logger);
  await doc.transform(dedup(), prune());
  const bytes = await plainIo.writeBinary(doc);
  fs.writeFileSync(out, bytes);
  const missing = lost(want, chains(readJson(out)));
  check(missing.length === want.length, `${name}: canary, dedup + prune without the extension, loses ${missing.length} of ${want.length} chain(s)`,
    'the check does not see a lost chain');
  fs.rmSync(out);
}
console.log(`gltf-transform: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
