// three.js's side of tests/clients/run.mjs (three.html): GLTFLoader with three-gltf-extensions'
// MSFT_lod plugin, DRACOLoader and the meshopt decoder, all from node_modules; records the
// THREE.LOD objects it builds and renders LOD0 and the coarsest level.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { MeshoptDecoder } from 'three/addons/libs/meshopt_decoder.module.js';
import GLTFLodExtension from 'three-gltf-extensions/loaders/MSFT_lod/MSFT_lod.js';
import { SIZE, BACKGROUND, compare, coverage, toPng, errorText, framing, FOV, VIEW_DIR } from './common.mjs';
import { setLodDistances } from '/clients/three-msft-lod.js';
import { GLTFNodeVisibilityExtension } from '/clients/three-node-visibility.js';

let renderer = null;
function threeRenderer() {
  if (!renderer) {
    renderer = new THREE.WebGLRenderer({ canvas: document.getElementById('canvas'), antialias: false, preserveDrawingBuffer: true });
    renderer.setPixelRatio(1);
    renderer.setSize(SIZE, SIZE, false);
  }
  return renderer;
}

const draco = new DRACOLoader();
draco.setDecoderPath('/node_modules/three/examples/jsm/libs/draco/gltf/');

async function threeLoad(url, { visibility = false } = {}) {
  threeRenderer();
  const loader = new GLTFLoader();
  loader.setDRACOLoader(draco);
  loader.setMeshoptDecoder(MeshoptDecoder);
  // loadingMode 'all' (the default): the THREE.LOD gets every level before the load resolves.
  loader.register((parser) => new GLTFLodExtension(parser, { loadingMode: 'all' }));
  if (visibility) loader.register((parser) => new GLTFNodeVisibilityExtension(parser));
  try {
    return { gltf: await loader.loadAsync(url) };
  } catch (e) {
    return { error: errorText(e) };
  }
}

function threeFrame(root) {
  root.updateMatrixWorld(true);
  const box = new THREE.Box3().setFromObject(root, true);
  return { min: box.min.toArray(), max: box.max.toArray() };
}

// level: 0 (the finest) or 'coarsest'; every THREE.LOD shows that level alone.
function threeShow(root, level) {
  root.traverse((o) => {
    if (!o.isLOD) return;
    o.autoUpdate = false;
    const k = level === 'coarsest' ? o.levels.length - 1 : level;
    o.levels.forEach((l, i) => { l.object.visible = i === k; });
  });
}

function threeRender(root, frame) {
  const f = framing(frame);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color().setRGB(...BACKGROUND, THREE.SRGBColorSpace);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.0));
  const sun = new THREE.DirectionalLight(0xffffff, 2.0);
  sun.position.set(0.4, 0.8, 0.6);
  scene.add(sun);
  scene.add(root);
  const cam = new THREE.PerspectiveCamera(FOV * 180 / Math.PI, 1, Math.max(f.dist - f.r * 1.5, f.dist * 0.01), f.dist + f.r * 1.5);
  cam.position.set(...f.c.map((v, i) => v + f.dir[i] * f.dist));
  cam.lookAt(...f.c);
  const r = threeRenderer();
  r.render(scene, cam);
  scene.remove(root);
  const gl = r.getContext();
  const px = new Uint8Array(SIZE * SIZE * 4);
  gl.readPixels(0, 0, SIZE, SIZE, gl.RGBA, gl.UNSIGNED_BYTE, px);
  return px;
}

// Frees a loaded scene's geometry and textures. Materials are left to the garbage collector, not
// disposed: three.js deletes a shader program with the last material using it, and keeping the
// programs saves compiling them again (in SwiftShader, on the CPU) for the next file.
function dispose(root) {
  root.traverse((o) => {
    if (o.geometry) o.geometry.dispose();
    if (o.material) for (const m of [].concat(o.material)) {
      for (const v of Object.values(m)) if (v && v.isTexture) v.dispose();
    }
  });
}

async function threeCase(spec) {
  const out = { input: {}, outputs: {} };
  const input = await threeLoad(spec.input);
  if (input.error) { out.input.error = input.error; return out; }
  const frame = threeFrame(input.gltf.scene);
  const ref = threeRender(input.gltf.scene, frame);
  dispose(input.gltf.scene);
  out.input.coverage = coverage(ref);
  for (const o of spec.outputs) {
    const r = (out.outputs[o.variant] = {});
    const loaded = await threeLoad(o.url);
    if (loaded.error) { r.error = loaded.error; continue; }
    const { scene, parser } = loaded.gltf;
    // Each THREE.LOD as the list of glTF node indices of its levels, finest first.
    r.lods = [];
    scene.traverse((obj) => {
      if (!obj.isLOD) return;
      r.lods.push(obj.levels.map((l) => {
        const a = parser.associations.get(l.object);
        return a && a.nodes !== undefined ? a.nodes : -1;
      }));
    });
    threeShow(scene, 0);
    const lod0 = threeRender(scene, frame);
    r.lod0 = compare(ref, lod0);
    threeShow(scene, 'coarsest');
    const coarsest = threeRender(scene, frame);
    r.coarsest = compare(ref, coarsest);
    if (spec.dump) out.dump = toPng([ref, lod0, coarsest]);
    dispose(scene);
  }
  return out;
}

// The switching-distance test (run.mjs --distances): one gltf-lod output, the camera at each of
// spec.distances from the scene's centre along VIEW_DIR with a vertical fov of spec.fov radians;
// for each entry of spec.runs ({name, viewportHeight} handed to clients/three-msft-lod.js, or
// viewportHeight null: the plugin's own distances, 1 / coverage) the level each THREE.LOD shows
// after a render, as THREE.LOD.update picked it during renderer.render, and the fraction of the
// pixels the model covers; with spec.outlineRadius (the sphere's world radius), also the shown
// level's measured outline error (outlineError) in pixels of spec.viewportHeight.
// The shown level's on-screen error, measured by rendering: its outline against LOD0's over the
// upper 60 degrees of the object's outline (run.mjs uses a sphere, centred in the view, whose
// outline is a circle of radius rho about the centre), in pixels of a viewport viewportHeight
// high. Both levels are drawn alone, EDGE_SS times finer, into 256 x 256 windows of a viewport
// EDGE_SS * viewportHeight high (PerspectiveCamera.setViewOffset), side by side along that arc;
// per column, the first row from the top that is not background is the edge, and the two edges'
// distance, times the cosine of the outline's slope there (the distance across the outline), is
// the error. The largest, / EDGE_SS, is returned: a lower bound of the level's projected
// distance from LOD0 (the outline is where the eye sees it), in steps of 1 / EDGE_SS px.
const EDGE_SS = 4;
function outlineError(scene, cam, lod, level, viewportHeight, radius, d, px) {
  const v = EDGE_SS * viewportHeight;
  const t = Math.tan((cam.fov * Math.PI) / 360);
  const rho = ((v / 2) * Math.tan(Math.asin(Math.min(radius / d, 0.999)))) / t;
  const r = threeRenderer();
  const gl = r.getContext();
  const bg = BACKGROUND.map((c) => Math.round(c * 255));
  const half = rho / 2;  // the arc's half width: 30 degrees either side of the top
  const windows = Math.max(1, Math.ceil((2 * half) / SIZE));
  let worst = 0, columns = 0;
  lod.autoUpdate = false;
  for (let w = 0; w < windows; w++) {
    const x0 = Math.round(v / 2 - half + w * SIZE);
    const um = x0 + SIZE / 2 - v / 2;  // the window's middle column, from the centre
    const y0 = Math.round(v / 2 - Math.sqrt(Math.max(rho * rho - um * um, 0)) - SIZE / 2);
    cam.setViewOffset(v, v, x0, y0, SIZE, SIZE);
    const edges = [0, level].map((k) => {
      lod.levels.forEach((l, i) => { l.object.visible = i === k; });
      r.render(scene, cam);
      gl.readPixels(0, 0, SIZE, SIZE, gl.RGBA, gl.UNSIGNED_BYTE, px);
      const top = new Array(SIZE).fill(-1);
      for (let x = 0; x < SIZE; x++) {
        for (let y = 0; y < SIZE; y++) {  // from the top: readPixels rows are bottom-up
          const i = ((SIZE - 1 - y) * SIZE + x) * 4;
          if (Math.max(Math.abs(px[i] - bg[0]), Math.abs(px[i + 1] - bg[1]), Math.abs(px[i + 2] - bg[2])) > 8) { top[x] = y; break; }
        }
      }
      return top;
    });
    for (let x = 0; x < SIZE; x++) {
      const u = x0 + x + 0.5 - v / 2;
      // Both edges inside the window (not at its first row: the outline may be above it).
      if (Math.abs(u) > half || edges[0][x] <= 0 || edges[1][x] <= 0) continue;
      columns++;
      worst = Math.max(worst, (Math.abs(edges[0][x] - edges[1][x]) * Math.sqrt(rho * rho - u * u)) / rho);
    }
  }
  lod.autoUpdate = true;
  cam.clearViewOffset();
  return columns > half ? worst / EDGE_SS : null;  // null: the windows missed most of the arc
}

async function threeDistances(spec) {
  const loaded = await threeLoad(spec.url);
  if (loaded.error) return { error: loaded.error };
  const root = loaded.gltf.scene;
  const f = framing(threeFrame(root));
  const n = Math.hypot(...VIEW_DIR);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color().setRGB(...BACKGROUND, THREE.SRGBColorSpace);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x404050, 1.0));
  scene.add(root);
  const lods = [];
  root.traverse((o) => { if (o.isLOD) lods.push(o); });
  const cam = new THREE.PerspectiveCamera(spec.fov * 180 / Math.PI, 1, 0.01, 1000);
  const r = threeRenderer();
  const gl = r.getContext();
  const px = new Uint8Array(SIZE * SIZE * 4);
  const out = { lods: lods.length, runs: {} };
  // --picture (run.mjs): the module's frames at spec.picture's distance indices, as a viewer sees
  // them (top) and magnified about the centre to the object's size (below), each labelled with
  // the level shown.
  let sheet = null, sheetCtx = null;
  if (spec.picture && spec.picture.length) {
    sheet = document.createElement('canvas');
    sheet.width = SIZE * spec.picture.length;
    sheet.height = 2 * SIZE + 24;
    sheetCtx = sheet.getContext('2d');
    sheetCtx.fillStyle = '#ffffff';
    sheetCtx.fillRect(0, 0, sheet.width, sheet.height);
    sheetCtx.imageSmoothingEnabled = false;
  }
  for (const run of spec.runs) {
    const set = run.viewportHeight === null ? 0 : setLodDistances(root, cam, run.viewportHeight, { pixelError: spec.pixelError });
    const rows = [];
    for (const d of spec.distances) {
      cam.position.set(...f.c.map((v, i) => v + (VIEW_DIR[i] / n) * d));
      cam.near = Math.max(d - f.r * 1.5, d * 0.01);
      cam.far = d + f.r * 1.5;
      cam.updateProjectionMatrix();
      cam.lookAt(...f.c);
      r.render(scene, cam);
      gl.readPixels(0, 0, SIZE, SIZE, gl.RGBA, gl.UNSIGNED_BYTE, px);
      const shown = lods.map((l) => {
        const visible = l.levels.flatMap((lv, k) => (lv.object.visible ? [k] : []));
        return visible.length === 1 ? visible[0] : -1;
      });
      const row = { distance: d, shown, coverage: coverage(px) };
      const slot = sheet && run.name === 'module' ? spec.picture.indexOf(spec.distances.indexOf(d)) : -1;
      if (slot >= 0) {
        // The crop: the object's projected size and a margin (spec.radius, world units), else a quarter.
        const across = spec.radius ? (spec.radius / (d * Math.tan(spec.fov / 2))) * SIZE : SIZE / 4;
        const x = slot * SIZE, crop = Math.round(Math.min(SIZE, Math.max(16, 1.3 * across)));
        sheetCtx.drawImage(r.domElement, x, 24, SIZE, SIZE);
        sheetCtx.drawImage(r.domElement, (SIZE - crop) / 2, (SIZE - crop) / 2, crop, crop, x, 24 + SIZE, SIZE, SIZE);
        sheetCtx.fillStyle = '#000000';
        sheetCtx.font = '14px monospace';
        sheetCtx.fillText(`${d.toPrecision(3)} m: LOD${shown[0]} (below: ${(SIZE / crop).toFixed(1)}x)`, x + 6, 17);
        sheetCtx.strokeStyle = '#808080';
        sheetCtx.strokeRect(x + 0.5, 24.5, SIZE - 1, 2 * SIZE - 1);
      }
      if (spec.outlineRadius && run.viewportHeight && lods.length === 1 && shown[0] >= 0) {
        row.outlinePx = outlineError(scene, cam, lods[0], shown[0], spec.viewportHeight, spec.outlineRadius, d, px);
      }
      rows.push(row);
    }
    out.runs[run.name] = { set, levelDistances: lods.map((l) => l.levels.map((lv) => lv.distance)), rows };
  }
  if (sheet) out.picture = sheet.toDataURL('image/png');
  scene.remove(root);
  dispose(root);
  return out;
}

// --emit nodes (run.mjs --nodes): which glTF nodes' meshes three.js draws after a load, plain or
// (spec.visibility) with clients/three-node-visibility.js: a node (parser.associations) is drawn
// when it and all its ancestors are visible and it, or one of its children that is a primitive of
// its mesh, is a mesh.
async function threeNodes(spec) {
  const r = await threeLoad(spec.url, { visibility: !!spec.visibility });
  if (r.error) return { error: r.error };
  const parser = r.gltf.parser;
  const drawn = new Set();
  r.gltf.scene.traverse((o) => {
    if (!o.isMesh) return;
    for (let p = o; p; p = p.parent) if (!p.visible) return;
    let a = parser.associations.get(o);
    if (!a || a.nodes === undefined) a = o.parent ? parser.associations.get(o.parent) : null;
    if (a && a.nodes !== undefined) drawn.add(a.nodes);
  });
  return { drawn: [...drawn].sort((x, y) => x - y) };
}
window.runNodes = (spec) => threeNodes(spec);
window.runModel = (spec) => threeCase(spec);
window.runDistances = (spec) => threeDistances(spec);
window.pageReady = true;
