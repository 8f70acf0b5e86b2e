// Babylon.js's side of tests/clients/run.mjs (babylon.html: the UMD builds babylonjs and
// babylonjs-loaders, global BABYLON): loads each file, records what its MSFT_lod loader extension
// built, and renders LOD0 and the coarsest level. The Draco and meshopt decoders come from
// node_modules through the page's own origin.
import { SIZE, BACKGROUND, abs, compare, coverage, toPng, errorText, framing, FOV, VIEW_DIR } from './common.mjs';
import { registerMsftLod, setLodDistances } from '/clients/babylon-msft-lod.js';

BABYLON.DracoDecoder.DefaultConfiguration = {
  wasmUrl: abs('/node_modules/three/examples/jsm/libs/draco/gltf/draco_wasm_wrapper.js'),
  wasmBinaryUrl: abs('/node_modules/three/examples/jsm/libs/draco/gltf/draco_decoder.wasm'),
  fallbackUrl: abs('/node_modules/three/examples/jsm/libs/draco/gltf/draco_decoder.js'),
};
// meshoptimizer's classic-script decoder (defines the global MeshoptDecoder Babylon expects).
BABYLON.MeshoptCompression.Configuration = { decoder: { url: abs('/node_modules/meshoptimizer/meshopt_decoder.cjs') } };

// A loader extension that records which glTF nodes Babylon actually turned into scene nodes. Its
// order (after MSFT_lod's 100) matters: MSFT_lod takes a node with the extension first and loads
// each of its levels through the loader again, and each of those calls reaches this extension with
// the level's own node, which it wraps (the loader skips an extension already active on a node).
let babylonLog = null;
class NodeProbe {
  constructor(loader) {
    this.name = 'gltflod_node_probe';
    this.enabled = true;
    this.order = 1000;
    this._loader = loader;
  }
  dispose() { this._loader = null; }
  loadNodeAsync(context, node, assign) {
    const log = babylonLog;
    // The loader drops its glTF when it completes; the node objects stay as they are.
    if (log) log.gltf = this._loader.gltf;
    return this._loader.loadNodeAsync(context, node, (babylonNode) => {
      if (log) log.created.push(node.index);
      assign(babylonNode);
    });
  }
}
BABYLON.GLTF2.registerGLTFExtension('gltflod_node_probe', false, (loader) => new NodeProbe(loader));

let engine = null;
function babylonEngine() {
  if (!engine) {
    const canvas = document.getElementById('canvas');
    engine = new BABYLON.Engine(canvas, false, { preserveDrawingBuffer: true, stencil: true });
    engine.setHardwareScalingLevel(1);
    engine.setSize(SIZE, SIZE);
    // Babylon deletes a shader program when the last material that uses it goes, and every load
    // here has a scene of its own: without this, each load would compile the same programs again
    // (in SwiftShader, on the CPU: most of this test's time). PersistentMode keeps every compiled
    // effect, keyed by its source and defines, until the engine goes.
    BABYLON.Effect.PersistentMode = true;
  }
  return engine;
}

// Loads url into a new scene and waits until the glTF loader reports completion, i.e. after
// MSFT_lod has loaded every level it is allowed to (Babylon's MSFT_lod starts with the coarsest
// level and replaces it with each finer one; the loader's promise resolves at the first, its
// onCompleteObservable fires after the last). maxLODsToLoad counts levels from the coarsest, so
// maxLODsToLoad = 1 loads only each mesh's coarsest level: that is how the coarsest level is
// rendered, through the client's own option, and not by hiding nodes after the fact.
async function babylonLoad(url, maxLODsToLoad) {
  const scene = new BABYLON.Scene(babylonEngine());
  scene.clearColor = new BABYLON.Color4(...BACKGROUND, 1);
  // The lights exist before the materials do, so that each material compiles once.
  const hemi = new BABYLON.HemisphericLight('sky', new BABYLON.Vector3(0, 1, 0), scene);
  hemi.intensity = 0.8;
  hemi.groundColor = new BABYLON.Color3(0.25, 0.25, 0.3);
  const sun = new BABYLON.DirectionalLight('sun', new BABYLON.Vector3(0.4, -0.8, -0.6), scene);
  sun.intensity = 2.5;
  const log = { created: [], lodEvents: [], gltf: null };
  babylonLog = log;
  let completed;
  const complete = new Promise((resolve, reject) => { completed = { resolve, reject }; });
  BABYLON.SceneLoader.OnPluginActivatedObservable.addOnce((plugin) => {
    plugin.animationStartMode = BABYLON.GLTFLoaderAnimationStartMode.NONE;
    plugin.extensionOptions = { MSFT_lod: { maxLODsToLoad } };
    plugin.onExtensionLoadedObservable.add((ext) => {
      if (ext.name === 'MSFT_lod' && ext.onNodeLODsLoadedObservable) ext.onNodeLODsLoadedObservable.add((i) => log.lodEvents.push(i));
    });
    plugin.onCompleteObservable.addOnce(() => completed.resolve());
    plugin.onErrorObservable.addOnce((e) => completed.reject(e));
  });
  try {
    await BABYLON.SceneLoader.AppendAsync('', url, scene);
    await complete;
  } catch (e) {
    babylonLog = null;
    scene.dispose();
    return { error: errorText(e) };
  }
  babylonLog = null;
  return { scene, log };
}

function babylonFrame(scene) {
  let min = new BABYLON.Vector3(Infinity, Infinity, Infinity), max = min.scale(-1);
  for (const m of scene.meshes) {
    if (!m.isEnabled() || m.getTotalVertices() === 0) continue;
    m.computeWorldMatrix(true);
    const bb = m.getBoundingInfo().boundingBox;
    min = BABYLON.Vector3.Minimize(min, bb.minimumWorld);
    max = BABYLON.Vector3.Maximize(max, bb.maximumWorld);
  }
  // In glTF's coordinates: Babylon's glTF root turns the scene to left-handed by mirroring X.
  return { min: [-max.x, min.y, min.z], max: [-min.x, max.y, max.z] };
}

async function babylonRender(scene, frame) {
  const f = framing(frame);
  const target = new BABYLON.Vector3(-f.c[0], f.c[1], f.c[2]);
  const cam = new BABYLON.UniversalCamera('cam', target.add(new BABYLON.Vector3(-f.dir[0], f.dir[1], f.dir[2]).scale(f.dist)), scene);
  cam.setTarget(target);
  cam.fov = FOV;
  cam.minZ = Math.max(f.dist - f.r * 1.5, f.dist * 0.01);
  cam.maxZ = f.dist + f.r * 1.5;
  scene.activeCamera = cam;
  await scene.whenReadyAsync();
  scene.render();
  const px = await babylonEngine().readPixels(0, 0, SIZE, SIZE);
  return new Uint8Array(px.buffer, px.byteOffset, px.byteLength).slice();
}

// What the loader built for each MSFT_lod node: which of its levels became scene nodes during the
// load, and which are in the scene at the end (Babylon disposes a level once the next finer one is
// in; the glTF node keeps _babylonTransformNode only while its level is shown).
function babylonLodState(log, lods) {
  const nodes = (log.gltf && log.gltf.nodes) || [];
  const shown = (tn) => !!tn && !tn.isDisposed() && tn.isEnabled();
  return lods.map(({ node, ids }) => {
    const chain = [node, ...ids];
    return {
      node,
      created: chain.map((i) => log.created.includes(i)),
      shown: chain.map((i) => !!nodes[i] && shown(nodes[i]._babylonTransformNode)),
    };
  });
}

async function babylonCase(spec, contact) {
  const out = { input: {}, outputs: {} };
  const input = await babylonLoad(spec.input, 10);
  if (input.error) { out.input.error = input.error; return out; }
  const frame = babylonFrame(input.scene);
  const ref = await babylonRender(input.scene, frame);
  input.scene.dispose();
  out.input.coverage = coverage(ref);
  for (const o of spec.outputs) {
    const r = (out.outputs[o.variant] = {});
    const full = await babylonLoad(o.url, 1000);
    if (full.error) { r.error = full.error; continue; }
    r.lodEvents = full.log.lodEvents;
    r.lods = babylonLodState(full.log, o.lods);
    const lod0 = await babylonRender(full.scene, frame);
    full.scene.dispose();
    r.lod0 = compare(ref, lod0);
    // The coarsest level, for the plain output only: the compressed outputs hold the same chain,
    // and each Babylon load costs more than anything else here.
    let coarsest = null;
    if (o.variant === 'plain') {
      const coarse = await babylonLoad(o.url, 1);
      if (coarse.error) { r.coarsestError = coarse.error; continue; }
      r.coarsestLods = babylonLodState(coarse.log, o.lods);
      coarsest = await babylonRender(coarse.scene, frame);
      coarse.scene.dispose();
      r.coarsest = compare(ref, coarsest);
    }
    if (contact && o.variant === contact.variant) {
      // LOD0 ... LODn: maxLODsToLoad = n+1-k stops the progressive load at level k.
      const levels = Math.max(0, ...o.lods.map((l) => l.ids.length));
      const images = [lod0];
      for (let k = 1; k <= levels; k++) {
        const s = await babylonLoad(o.url, levels + 1 - k);
        if (s.error) { r.contactError = s.error; break; }
        images.push(await babylonRender(s.scene, frame));
        s.scene.dispose();
      }
      out.contact = toPng(images);
    }
    if (spec.dump && coarsest) out.dump = toPng([ref, lod0, coarsest]);
  }
  return out;
}

// The switching-distance test (run.mjs --distances), as threeDistances in three.mjs: the file is
// loaded with clients/babylon-msft-lod.js in place of Babylon's MSFT_lod (registered here, after
// every runModel case, which test Babylon's own), and the level shown at each distance is the mesh
// that Mesh.getLOD picked during scene.render (onLODLevelSelection). Each run is one
// setLodDistances call with its viewportHeight.
let babylonLodRegistered = false;
async function babylonDistances(spec) {
  if (!babylonLodRegistered) {
    registerMsftLod(BABYLON);
    babylonLodRegistered = true;
  }
  const loaded = await babylonLoad(spec.url, 1000);
  if (loaded.error) return { error: loaded.error };
  const scene = loaded.scene;
  const f = framing(babylonFrame(scene));
  const n = Math.hypot(...VIEW_DIR);
  const target = new BABYLON.Vector3(-f.c[0], f.c[1], f.c[2]);
  const cam = new BABYLON.UniversalCamera('cam', target.add(new BABYLON.Vector3(0, 0, 1)), scene);
  cam.fov = spec.fov;
  scene.activeCamera = cam;
  await scene.whenReadyAsync();
  const chains = [...scene.transformNodes, ...scene.meshes].flatMap((t) => (t.metadata && t.metadata.gltflodChain ? [t.metadata.gltflodChain] : []));
  // What getLOD picked for each LOD0 primitive during the last render, as a level index.
  const picked = chains.map((c) => c.levels.map(() => -2));
  chains.forEach((c, i) => c.levels.forEach((meshes, j) => {
    meshes[0].onLODLevelSelection = (value, master, selected) => { picked[i][j] = meshes.indexOf(selected); };
  }));
  const out = { lods: chains.length, runs: {} };
  for (const run of spec.runs) {
    const set = setLodDistances(scene, cam, run.viewportHeight, { pixelError: spec.pixelError });
    const rows = [];
    for (const d of spec.distances) {
      cam.position = target.add(new BABYLON.Vector3(-VIEW_DIR[0], VIEW_DIR[1], VIEW_DIR[2]).scale(d / n));
      cam.setTarget(target);
      cam.minZ = Math.max(d - f.r * 1.5, d * 0.01);
      cam.maxZ = d + f.r * 1.5;
      for (const p of picked) p.fill(-2);
      scene.render();
      const px = await babylonEngine().readPixels(0, 0, SIZE, SIZE);
      // A chain shows one level when all its primitives picked the same one.
      rows.push({ distance: d, shown: picked.map((p) => (p.every((k) => k === p[0]) ? p[0] : -1)),
        coverage: coverage(new Uint8Array(px.buffer, px.byteOffset, px.byteLength)) });
    }
    out.runs[run.name] = {
      set,
      levelDistances: chains.map((c) => [0, ...c.levels[0][0].getLODLevels().map((l) => l.distanceOrScreenCoverage).reverse()]),
      rows,
    };
  }
  scene.dispose();
  return out;
}

// --emit nodes (run.mjs --nodes): which glTF nodes' meshes Babylon draws after a plain load,
// from the loader's own node objects (the probe above): a node is drawn when one of its primitive
// meshes is enabled and visible (KHR_node_visibility sets isVisible false).
async function babylonNodes(spec) {
  const r = await babylonLoad(spec.url, 10);
  if (r.error) return { error: r.error };
  const drawn = [];
  for (const node of r.log.gltf.nodes || []) {
    const meshes = node._primitiveBabylonMeshes || [];
    if (meshes.some((m) => m.isEnabled() && m.isVisible && m.getTotalVertices() > 0)) drawn.push(node.index);
  }
  r.scene.dispose();
  return { drawn };
}
window.runNodes = (spec) => babylonNodes(spec);
window.runModel = (spec) => babylonCase(spec, spec.contact);
window.runDistances = (spec) => babylonDistances(spec);
window.pageReady = true;
