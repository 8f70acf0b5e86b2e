// gltf-lod outputs in real glTF clients: Babylon.js (its MSFT_lod loader extension) and three.js
// (GLTFLoader with three-gltf-extensions' MSFT_lod plugin), in headless Chromium driven by
// playwright-core. Run by tests/clients.sh, which makes the outputs; see docs/ARCHITECTURE.md
// ("Tests") for what is checked and why.
//
//   node tests/clients/run.mjs CASES.tsv [--canary NAME] [--dump DIR] [--contact NAME:VARIANT:OUT.png]
//                              [--distances DISTANCES.tsv] [--picture NAME:OUT.png]
//
// CASES.tsv: one model a line, "name<TAB>input<TAB>variant=output<TAB>variant=output...".
// --canary NAME adds to model NAME an output known to be wrong, made here from its "plain" output
// (makeCanary: every MSFT_lod node swaps meshes with its coarsest level), which the LOD0 check
// must reject in both clients. --dump DIR writes, for each model and client, the input's render,
// LOD0 and the coarsest level side by side (of the plain output in Babylon.js, of the last one in
// three.js). --contact writes LOD0..LODn of one output, rendered by Babylon.js, side by side into
// a PNG (docs/clients_CesiumMilkTruck.png is made so).
// --distances: the switching-distance test of clients/three-msft-lod.js and
// clients/babylon-msft-lod.js (see distanceCases below); DISTANCES.tsv has one gltf-lod output a
// line, "name<TAB>world scale of its mesh<TAB>output.glb<TAB>its --report". --picture writes
// three.js's frames of distance case NAME at the first distance of LOD0, LOD1 and LOD2, as shown
// and magnified (docs/clients_three_distances.png is made so, from uv_sphere_5m).
// Every check prints one line; the last line is "N passed, N failed"; the exit code is 1 if any
// check failed. Nothing is fetched from anywhere but the server started here on 127.0.0.1.
import fs from 'node:fs';
import http from 'node:http';
import os from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));

// LOD0 of an output "matches" its input's render when at most FRAC_MAX of the pixels differ by
// more than 32 (of 255) in a channel and the mean absolute difference is at most MEAN_MAX. Draco
// (14-bit positions, 10-bit normals) and quantization (14-bit positions, 8-bit normals) move
// vertices and shading a little, which shows as a few flipped pixels along silhouettes and faint
// shading changes; a coarser level instead changes outlines and shading over a large area. The
// numbers measured on the covered files are in docs/ARCHITECTURE.md ("Tests").
const FRAC_MAX = 0.004;
const MEAN_MAX = 0.6;
const MIN_COVERAGE = 0.02; // the input's render must show the model on at least 2 % of the pixels
const CASE_TIMEOUT_MS = 300000; // a hang protection only; no check depends on time

const args = process.argv.slice(2);
if (args.length < 1) {
  console.error('usage: node run.mjs CASES.tsv [--canary NAME] [--dump DIR] [--contact NAME:VARIANT:OUT.png] [--picture NAME:OUT.png]');
  process.exit(2);
}
let contact = null, canary = null, dump = null, distancesFile = null, nodesFile = null, picture = null;
for (let i = 1; i < args.length; i++) {
  if (args[i] === '--contact') {
    const [name, variant, ...rest] = args[++i].split(':');
    contact = { name, variant, out: rest.join(':') };
  } else if (args[i] === '--picture') {
    const [name, ...rest] = args[++i].split(':');
    picture = { name, out: rest.join(':') };
  } else if (args[i] === '--dump') {
    dump = args[++i];
  } else if (args[i] === '--distances') {
    distancesFile = args[++i];
  } else if (args[i] === '--nodes') {
    nodesFile = args[++i];
  } else if (args[i] === '--canary') {
    canary = args[++i];
  } else {
    console.error(`unknown argument ${args[i]}`);
    process.exit(2);
  }
}

// ---- cases -------------------------------------------------------------------------------------

function readGltfJson(file) {
  const b = fs.readFileSync(file);
  if (b.readUInt32LE(0) !== 0x46546c67) return JSON.parse(b.toString('utf8'));
  const len = b.readUInt32LE(12);
  return JSON.parse(b.subarray(20, 20 + len).toString('utf8'));
}

// The MSFT_lod chains the file declares, read here and not from either client: [{node, ids}].
function declaredLods(file) {
  const json = readGltfJson(file);
  return (json.nodes || []).flatMap((n, i) => (n.extensions && n.extensions.MSFT_lod ? [{ node: i, ids: n.extensions.MSFT_lod.ids }] : []));
}

// A wrong output: the same file with every MSFT_lod node's mesh swapped with its coarsest level's,
// so that LOD0 shows the coarsest mesh. Both clients still find every level, each with a mesh of
// its own; only the picture of LOD0 gives it away.
function makeCanary(file, out) {
  editGlbJson(file, out, (json) => {
    for (const n of json.nodes || []) {
      if (!n.extensions || !n.extensions.MSFT_lod) continue;
      const coarsest = json.nodes[n.extensions.MSFT_lod.ids.at(-1)];
      [n.mesh, coarsest.mesh] = [coarsest.mesh, n.mesh];
    }
  });
}

// Writes the .glb file to out with its JSON changed by edit(json); the binary chunk as it was.
function editGlbJson(file, out, edit) {
  const b = fs.readFileSync(file);
  if (b.readUInt32LE(0) !== 0x46546c67) throw new Error(`${file}: not a .glb`);
  const jsonLen = b.readUInt32LE(12);
  const json = JSON.parse(b.subarray(20, 20 + jsonLen).toString('utf8'));
  edit(json);
  let text = Buffer.from(JSON.stringify(json));
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const rest = b.subarray(20 + jsonLen);
  const header = Buffer.alloc(20);
  header.writeUInt32LE(0x46546c67, 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(20 + text.length + rest.length, 8);
  header.writeUInt32LE(text.length, 12);
  header.writeUInt32LE(0x4e4f534a, 16);
  fs.writeFileSync(out, Buffer.concat([header, text, rest]));
}

const cases = fs.readFileSync(args[0], 'utf8').split('\n').filter((l) => l.trim() && !l.startsWith('#')).map((line) => {
  const [name, input, ...outs] = line.split('\t');
  return {
    name,
    input: path.resolve(input),
    outputs: outs.map((o) => {
      const eq = o.indexOf('=');
      const file = path.resolve(o.slice(eq + 1));
      return { variant: o.slice(0, eq), file, lods: declaredLods(file) };
    }),
  };
});
if (canary) {
  const c = cases.find((x) => x.name === canary);
  const plain = c && c.outputs.find((o) => o.variant === 'plain');
  if (!plain || !plain.lods.length) {
    console.error(`--canary ${canary}: no such model with a plain output that has MSFT_lod`);
    process.exit(2);
  }
  const file = plain.file.replace(/\.glb$/, '.canary.glb');
  makeCanary(plain.file, file);
  c.outputs.push({ variant: 'canary', file, lods: declaredLods(file) });
}

// ---- switching distances ------------------------------------------------------------------------

// The camera of the distance test: a 60 degree vertical field of view and one pixel of error in a
// viewport 1080 pixels high (gltf-lod's defaults, so that the report's distance_fov60 applies;
// the modules are handed 1080, the canvas that renders it is 256 pixels: which level shows
// depends only on the number handed over, and at 256 the near levels' distances would put the
// camera inside the 5 m sphere). Level k (error e_k in world units: the report's error_abs times
// the mesh's world scale, which the test made) is acceptable from d_k = e_k * H / (2 tan(fov/2) px)
// on; the level expected at distance d is the coarsest acceptable one, the largest k with
// d_k <= d. The scripted distances are 0.8 and 1.25 times each d_k, and half of d_1 (LOD0).
const DIST_FOV = Math.PI / 3, DIST_PIXEL_ERROR = 1, DIST_VIEWPORT = 1080;
// The canary run hands the modules a viewport 8 times too small: distances 8 times too short,
// which the within-one-level check must catch.
const DIST_CANARY_FACTOR = 8;
const distanceCases = !distancesFile ? [] : fs.readFileSync(distancesFile, 'utf8').split('\n').filter((l) => l.trim()).map((line) => {
  const [name, scale, output, report] = line.split('\t');
  const levels = JSON.parse(fs.readFileSync(report, 'utf8')).meshes[0].levels;
  const errors = [0, ...levels.map((l) => l.error_abs * Number(scale))];
  const switchAt = errors.map((e) => (e * DIST_VIEWPORT) / (2 * Math.tan(DIST_FOV / 2) * DIST_PIXEL_ERROR));
  const distances = [...new Set([0.5 * switchAt[1], ...switchAt.slice(1).flatMap((d) => [0.8 * d, 1.25 * d])])].sort((a, b) => a - b);
  const expected = distances.map((d) => switchAt.reduce((best, dk, k) => (dk <= d ? k : best), 0));
  const reported = [0, ...levels.map((l) => l.distance_fov60 * Number(scale))];
  // The same file without lod_errors, as another tool would write it: the modules must fall back
  // to MSFT_screencoverage (Unity's reading), which gltf-lod derived from the same errors at the
  // same 1080 pixels and 1 px, and show the same levels.
  const coverageOnly = path.resolve(output).replace(/\.glb$/, '.coverage-only.glb');
  editGlbJson(output, coverageOnly, (json) => { for (const n of json.nodes) if (n.extras) delete n.extras.lod_errors; });
  // The sphere's world radius, for three.mjs's outline measurement: half the mesh's box, scaled.
  const json = readGltfJson(output);
  const pos = json.accessors[json.meshes[0].primitives[0].attributes.POSITION];
  const radius = (Math.max(...pos.max.map((v, a) => v - pos.min[a])) / 2) * Number(scale);
  return { name, file: path.resolve(output), coverageOnly, errors, switchAt, reported, distances, expected, radius };
});

// --nodes NODES.tsv: outputs of --emit nodes, "name<TAB>output.glb" a line. Read from the file
// here: the mesh nodes of the default scene, and those KHR_node_visibility hides (LOD1..n). Babylon
// reads the extension and must draw exactly the others (each <name>_LOD0); three.js does not read
// it and draws them all (README, "Engines without MSFT_lod"). The canary is the same file without
// the extension, which Babylon's check must reject.
const nodesCases = !nodesFile ? [] : fs.readFileSync(nodesFile, 'utf8').split('\n').filter((l) => l.trim()).map((line) => {
  const [name, output] = line.split('\t');
  const json = readGltfJson(output);
  const nodes = json.nodes || [];
  const inScene = new Set(), stack = [...((json.scenes || [])[json.scene || 0] || { nodes: [] }).nodes];
  while (stack.length) {
    const n = stack.pop();
    if (inScene.has(n)) continue;
    inScene.add(n);
    stack.push(...(nodes[n].children || []));
  }
  const hiddenNode = (n) => n.extensions && n.extensions.KHR_node_visibility && n.extensions.KHR_node_visibility.visible === false;
  const meshNodes = [...inScene].filter((i) => nodes[i].mesh !== undefined).sort((a, b) => a - b);
  const hidden = meshNodes.filter((i) => hiddenNode(nodes[i]));
  const shown = meshNodes.filter((i) => !hiddenNode(nodes[i]));
  const canaryFile = path.resolve(output).replace(/\.glb$/, '.visible.glb');
  editGlbJson(output, canaryFile, (j) => { for (const n of j.nodes) if (n.extensions) delete n.extensions.KHR_node_visibility; });
  return { name, file: path.resolve(output), canaryFile, meshNodes, hidden, shown };
});

// ---- server: 127.0.0.1, an ephemeral port, only the page, node_modules and the case files ------

const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.cjs': 'text/javascript',
  '.wasm': 'application/wasm', '.json': 'application/json', '.glb': 'model/gltf-binary', '.gltf': 'model/gltf+json',
  '.bin': 'application/octet-stream', '.png': 'image/png', '.jpg': 'image/jpeg', '.jpeg': 'image/jpeg' };
const fileRoots = [...new Set(cases.flatMap((c) => [c.input, ...c.outputs.map((o) => o.file)]).concat(distanceCases.map((c) => c.file))
  .concat(nodesCases.map((c) => c.file))
  .map((f) => path.dirname(f)))];
const clientModules = path.join(here, '..', '..', 'clients');
const badRequests = [];

function resolveUrl(pathname) {
  if (/^\/(babylon|three)\.html$|^\/(babylon|three|common)\.mjs$/.test(pathname)) return path.join(here, pathname);
  if (/^\/clients\/[a-z0-9-]+\.js$/.test(pathname)) return path.join(clientModules, pathname.slice('/clients/'.length));
  if (pathname.startsWith('/node_modules/')) {
    const p = path.normalize(path.join(here, pathname));
    return p.startsWith(path.join(here, 'node_modules') + path.sep) ? p : null;
  }
  if (pathname.startsWith('/fs/')) {
    const p = path.normalize(pathname.slice(3));
    return fileRoots.some((r) => p.startsWith(r + path.sep)) ? p : null;
  }
  return null;
}

const server = http.createServer((req, res) => {
  const url = new URL(req.url, 'http://127.0.0.1');
  const file = resolveUrl(decodeURIComponent(url.pathname));
  if (req.method !== 'GET' || !file || !fs.existsSync(file) || !fs.statSync(file).isFile()) {
    if (url.pathname !== '/favicon.ico') badRequests.push(`${req.method} ${url.pathname}`);
    res.writeHead(404);
    res.end();
    return;
  }
  res.writeHead(200, { 'Content-Type': TYPES[path.extname(file).toLowerCase()] || 'application/octet-stream', 'Cache-Control': 'no-store' });
  fs.createReadStream(file).pipe(res);
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const origin = `http://127.0.0.1:${server.address().port}`;
const fileUrl = (f) => `${origin}/fs${f.split(path.sep).map(encodeURIComponent).join('/')}`;

// ---- browser -----------------------------------------------------------------------------------

const userDataDir = fs.mkdtempSync(path.join(os.tmpdir(), 'gltflod-chromium-'));
const context = await chromium.launchPersistentContext(userDataDir, {
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  headless: true,
  viewport: { width: 600, height: 300 },
  deviceScaleFactor: 1,
  // WebGL on SwiftShader (ANGLE over its software Vulkan), the page itself composited in software
  // (compositing through SwiftShader costs as much CPU as the test's own drawing), and none of
  // Chromium's background connections.
  args: ['--no-sandbox', '--use-angle=swiftshader', '--disable-gpu-compositing',
    '--disable-background-networking', '--disable-component-update', '--disable-sync', '--no-first-run', '--disable-quic'],
});
const offOrigin = [];
await context.route('**/*', (route) => {
  const u = route.request().url();
  if (u.startsWith(origin + '/') || u.startsWith('data:') || u.startsWith('blob:')) return route.continue();
  offOrigin.push(u);
  return route.abort();
});
// One page per client (babylon.html, three.html), both running at once.
const CLIENTS = ['babylon', 'three'];
const pages = {};
const pageErrors = [];
for (const client of CLIENTS) {
  const page = client === 'babylon' && context.pages()[0] ? context.pages()[0] : await context.newPage();
  page.on('pageerror', (e) => pageErrors.push(`${client} page: ${e}`));
  page.on('console', (m) => {
    if (m.type() === 'error') pageErrors.push(`${client} page: ${m.text()}`);
    else if (process.env.CLIENTS_DEBUG) console.log(`  ${client} page:`, m.text());
  });
  pages[client] = page;
}

let passed = 0, failed = 0;
// One check, one line; detail (why it failed) is printed only on failure.
function check(ok, what, detail) {
  if (ok) passed++; else failed++;
  console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}${!ok && detail ? ': ' + detail : ''}`);
  return ok;
}
const fmt = (d) => `mean |diff| ${d.mean.toFixed(2)}, ${(d.frac * 100).toFixed(2)} % of pixels differ`;
const matches = (d) => d.frac <= FRAC_MAX && d.mean <= MEAN_MAX;
const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);

// Runs every model through one client, in order; a model that hangs fails the whole run.
async function runClient(client) {
  const page = pages[client];
  await page.goto(`${origin}/${client}.html`);
  await Promise.race([
    page.waitForFunction(() => window.pageReady === true, null, { timeout: 120000 }),
    new Promise((_, reject) => page.once('pageerror', reject)),
  ]);
  const results = [];
  for (const c of cases) {
    const spec = {
      input: fileUrl(c.input),
      outputs: c.outputs.map((o) => ({ variant: o.variant, url: fileUrl(o.file), lods: o.lods })),
      contact: client === 'babylon' && contact && contact.name === c.name ? { variant: contact.variant } : null,
      dump: !!dump,
    };
    let timer;
    results.push(await Promise.race([
      page.evaluate((sp) => window.runModel(sp), spec),
      new Promise((_, reject) => { timer = setTimeout(() => reject(new Error(`${client}: ${c.name} timed out`)), CASE_TIMEOUT_MS); }),
    ]).finally(() => clearTimeout(timer)));
  }
  return results;
}

try {
  const started = Date.now();
  const [babylonResults, threeResults] = await Promise.all(CLIENTS.map(runClient));
  console.log(`     both clients ran in ${((Date.now() - started) / 1000).toFixed(1)} s (not checked)`);
  const results = { babylon: babylonResults, three: threeResults };

  const coarseCaught = { babylon: 0, three: 0 };
  const coarseTotal = { babylon: 0, three: 0 };
  cases.forEach((c, ci) => {
    for (const client of CLIENTS) {
      const r = results[client][ci];
      const inName = `${client} ${path.basename(c.input)} (input)`;
      if (dump && r.dump) {
        fs.mkdirSync(dump, { recursive: true });
        fs.writeFileSync(path.join(dump, `${c.name}.${client}.png`), Buffer.from(r.dump.split(',')[1], 'base64'));
      }
      if (!check(!r.input.error, `${inName} loads`, r.input.error)) continue;
      check(r.input.coverage >= MIN_COVERAGE, `${inName} is on screen (${(r.input.coverage * 100).toFixed(1)} % of the pixels)`, `below ${MIN_COVERAGE * 100} %`);
      for (const o of c.outputs) {
        const name = `${client} ${c.name}.${o.variant} (${path.basename(o.file)})`;
        const x = r.outputs[o.variant];
        if (!check(!x.error, `${name} loads`, x.error)) continue;
        const chains = o.lods.map((l) => [l.node, ...l.ids]);
        const lodText = `${chains.length} MSFT_lod node(s), levels ${[...new Set(chains.map((ch) => ch.length))].join('/') || '-'}`;
        if (client === 'babylon') {
          const want = Math.max(0, ...chains.map((ch) => ch.length));
          const bad = x.lods.filter((l) => !l.created.every(Boolean) || !same(l.shown, l.shown.map((_, i) => i === 0)));
          // Every LOD index once; the order may vary where chains differ in length and Draco
          // decodes in workers (CesiumMilkTruck --draco: [0,3,1,2], every level created and shown).
          check(bad.length === 0 && same([...x.lodEvents].sort((p, q) => p - q), [...Array(want).keys()]),
            `${name} MSFT_lod reaches every level (${lodText})`,
            `LOD events ${JSON.stringify(x.lodEvents)}, want 0..${want - 1}; ` +
            bad.map((l) => `node ${l.node}: created ${JSON.stringify(l.created)}, shown at the end ${JSON.stringify(l.shown)}`).join('; '));
        } else {
          const got = x.lods.map((l) => JSON.stringify(l)).sort();
          check(same(got, chains.map((ch) => JSON.stringify(ch)).sort()),
            `${name} builds a THREE.LOD with every level (${lodText})`,
            `THREE.LOD levels (glTF nodes) ${JSON.stringify(x.lods)}, want ${JSON.stringify(chains)}`);
        }
        if (o.variant === 'canary') {
          check(!matches(x.lod0), `${name} a file whose LOD0 is its coarsest level fails the LOD0 check (${fmt(x.lod0)})`,
            'the LOD0 tolerance lets it pass');
          continue;
        }
        check(matches(x.lod0), `${name} LOD0 renders as the input (${fmt(x.lod0)})`, `over ${FRAC_MAX * 100} % or ${MEAN_MAX}`);
        if (client === 'babylon' && (x.coarsest || x.coarsestError)) {
          if (!check(!x.coarsestError, `${name} loads with maxLODsToLoad 1`, x.coarsestError)) continue;
          const bad = x.coarsestLods.filter((l) => !same(l.created, l.created.map((_, i) => i === l.created.length - 1)) ||
            !same(l.shown, l.created.map((_, i) => i === l.created.length - 1)));
          check(bad.length === 0, `${name} maxLODsToLoad 1 shows the coarsest level alone`,
            bad.map((l) => `node ${l.node}: created ${JSON.stringify(l.created)}, shown ${JSON.stringify(l.shown)}`).join('; '));
        }
        if (chains.length && x.coarsest) {
          coarseTotal[client]++;
          if (!matches(x.coarsest)) coarseCaught[client]++;
          console.log(`     ${name} coarsest level against the input: ${fmt(x.coarsest)}${matches(x.coarsest) ? ' (within the LOD0 tolerance)' : ''}`);
        }
      }
      if (client === 'babylon' && contact && contact.name === c.name) {
        if (check(!!r.contact, `contact image of ${c.name}.${contact.variant}`, r.outputs[contact.variant]?.contactError || 'not made')) {
          fs.writeFileSync(contact.out, Buffer.from(r.contact.split(',')[1], 'base64'));
          console.log(`     wrote ${contact.out}`);
        }
      }
    }
  });
  if (distanceCases.length) {
    const runs = {
      three: [{ name: 'plugin', viewportHeight: null }, { name: 'module', viewportHeight: DIST_VIEWPORT },
        { name: 'canary', viewportHeight: DIST_VIEWPORT / DIST_CANARY_FACTOR }],
      babylon: [{ name: 'module', viewportHeight: DIST_VIEWPORT }, { name: 'canary', viewportHeight: DIST_VIEWPORT / DIST_CANARY_FACTOR }],
    };
    const dist = {};
    await Promise.all(CLIENTS.map(async (client) => {
      dist[client] = [];
      for (const c of distanceCases) {
        // --picture: three.js's frames at the first distance of LOD0, LOD1 and LOD2, for the README.
        const frames = client === 'three' && picture && picture.name === c.name
          ? [0, 1, 2].map((k) => c.expected.indexOf(k)).filter((i) => i >= 0)
          : null;
        const r = await pages[client].evaluate((sp) => window.runDistances(sp),
          { url: fileUrl(c.file), distances: c.distances, fov: DIST_FOV, pixelError: DIST_PIXEL_ERROR, runs: runs[client],
            outlineRadius: c.radius, viewportHeight: DIST_VIEWPORT, picture: frames, radius: c.radius });
        if (frames) {
          if (check(!!r.picture, `${client} ${c.name}: picture of ${frames.length} distances`, 'not made')) {
            fs.writeFileSync(picture.out, Buffer.from(r.picture.split(',')[1], 'base64'));
            console.log(`     wrote ${picture.out}`);
          }
        }
        r.coverageOnly = await pages[client].evaluate((sp) => window.runDistances(sp),
          { url: fileUrl(c.coverageOnly), distances: c.distances, fov: DIST_FOV, pixelError: DIST_PIXEL_ERROR,
            runs: [{ name: 'module', viewportHeight: DIST_VIEWPORT }] });
        dist[client].push(r);
      }
    }));
    distanceCases.forEach((c, ci) => {
      for (const client of CLIENTS) {
        const r = dist[client][ci];
        const name = `${client} ${c.name} switching distances`;
        if (!check(!r.error, `${name}: loads`, r.error)) continue;
        const m = r.runs.module, bad = [];
        const px = (k, d) => (c.errors[k] * DIST_VIEWPORT) / (2 * d * Math.tan(DIST_FOV / 2));
        check(r.lods === 1 && m.set === 1, `${name}: the module sets the one chain`, `${r.lods} chains, ${m.set} set`);
        if (client === CLIENTS[0]) {
          check(c.reported.every((d, k) => Math.abs(d - c.switchAt[k]) <= 1e-4 * c.switchAt[k]),
            `${c.name}: the report's distance_fov60 times the scale is each level's distance`,
            `report ${c.reported.join(', ')}, from error_abs ${c.switchAt.join(', ')}`);
        }
        console.log(`     ${client} ${c.name}: levels from ${c.switchAt.map((d) => d.toPrecision(3)).join(', ')} m (expected); ` +
          `the module set ${m.levelDistances[0].map((d) => d.toPrecision(3)).join(', ')}` +
          (r.runs.plugin ? `; the plugin alone ${r.runs.plugin.levelDistances[0].map((d) => d.toPrecision(3)).join(', ')}` : ''));
        const measured = (row) => (row.outlinePx === undefined ? '' : ` ${row.outlinePx === null ? '-' : row.outlinePx.toFixed(2)} |`);
        console.log(`     | distance (m) | level expected | level shown | its error (px, from the measured error) |` +
          (r.runs.plugin ? ' its outline error (px, rendered) |' : '') + ` shown, canary (distances / ${DIST_CANARY_FACTOR}) |` +
          (r.runs.plugin ? ' canary outline error (px, rendered) | shown, plugin alone |' : ''));
        c.distances.forEach((d, i) => {
          const shown = m.rows[i].shown[0];
          if (!(shown >= 0 && Math.abs(shown - c.expected[i]) <= 1)) bad.push(`at ${d.toPrecision(3)} m LOD${shown} (expected LOD${c.expected[i]})`);
          if (!(m.rows[i].coverage > 0)) bad.push(`at ${d.toPrecision(3)} m nothing on screen`);
          console.log(`     | ${d.toPrecision(3)} | LOD${c.expected[i]} | LOD${shown} | ${shown >= 0 ? px(shown, d).toFixed(2) : '-'} |` +
            measured(m.rows[i]) + ` LOD${r.runs.canary.rows[i].shown[0]} |` + measured(r.runs.canary.rows[i]) +
            (r.runs.plugin ? ` LOD${r.runs.plugin.rows[i].shown[0]} |` : ''));
        });
        const exact = c.distances.filter((_, i) => m.rows[i].shown[0] === c.expected[i]).length;
        check(bad.length === 0, `${name}: the level shown is within one level of the expected one at all ${c.distances.length} distances, ` +
          `on screen at each (${exact} exact)`, bad.join('; '));
        const caught = c.distances.filter((_, i) => Math.abs(r.runs.canary.rows[i].shown[0] - c.expected[i]) > 1).length;
        check(caught > 0, `${name}: canary, distances ${DIST_CANARY_FACTOR} times too short, fails the check at ${caught} of ${c.distances.length} distances`,
          'the check lets wrong distances pass');
        // three.js measures each shown level's outline against LOD0's by rendering (three.mjs,
        // outlineError, in steps of a quarter pixel): at most the pixel error plus one step for
        // the module's levels, and more than that somewhere for the canary's.
        if (r.runs.plugin) {
          const step = 0.25, limit = DIST_PIXEL_ERROR + step;
          const over = c.distances.flatMap((d, i) => (m.rows[i].outlinePx !== null && m.rows[i].outlinePx <= limit ? []
            : [`at ${d.toPrecision(3)} m ${m.rows[i].outlinePx === null ? 'no outline found' : m.rows[i].outlinePx + ' px'}`]));
          const worst = Math.max(...m.rows.map((row) => row.outlinePx || 0));
          check(over.length === 0, `${name}: the shown level's outline, rendered, is within ${limit} px of LOD0's at every distance (at most ${worst.toFixed(2)})`,
            over.join('; '));
          const canaryWorst = Math.max(...r.runs.canary.rows.map((row) => row.outlinePx || 0));
          check(canaryWorst > limit, `${name}: canary, its outline is up to ${canaryWorst.toFixed(2)} px off, over ${limit}`,
            'the measurement does not see a level shown too close');
        }
        const co = r.coverageOnly;
        if (check(!co.error, `${name}: the file without lod_errors loads`, co.error)) {
          const cm = co.runs.module;
          const off = c.distances.flatMap((d, i) => (cm.rows[i].shown[0] >= 0 && Math.abs(cm.rows[i].shown[0] - c.expected[i]) <= 1 && cm.rows[i].coverage > 0
            ? [] : [`at ${d.toPrecision(3)} m LOD${cm.rows[i].shown[0]} (expected LOD${c.expected[i]})`]));
          const same = c.distances.filter((_, i) => cm.rows[i].shown[0] === c.expected[i]).length;
          check(cm.set === 1 && off.length === 0, `${name}: without lod_errors (MSFT_screencoverage as Unity reads it, levels from ` +
            `${cm.levelDistances[0].map((d) => d.toPrecision(3)).join(', ')} m) within one level at all ${c.distances.length} distances (${same} exact)`,
            `${cm.set} chain(s) set; ${off.join('; ')}`);
        }
        if (r.runs.plugin) {
          const off = c.distances.filter((_, i) => Math.abs(r.runs.plugin.rows[i].shown[0] - c.expected[i]) > 1).length;
          console.log(`     ${name}: the plugin's own distances (1 / coverage) are off by more than one level at ${off} of ${c.distances.length} distances (not checked)`);
        }
      }
    });
  }
  if (nodesCases.length) {
    const res = {};
    await Promise.all(CLIENTS.map(async (client) => {
      res[client] = [];
      for (const c of nodesCases) {
        const r = await pages[client].evaluate((sp) => window.runNodes(sp), { url: fileUrl(c.file) });
        r.canary = await pages[client].evaluate((sp) => window.runNodes(sp), { url: fileUrl(c.canaryFile) });
        if (client === 'three') {
          // three.js with clients/three-node-visibility.js, on the file and on its canary.
          r.plugin = await pages[client].evaluate((sp) => window.runNodes(sp), { url: fileUrl(c.file), visibility: true });
          r.plugin.canary = await pages[client].evaluate((sp) => window.runNodes(sp), { url: fileUrl(c.canaryFile), visibility: true });
        }
        res[client].push(r);
      }
    }));
    const hiddenTotal = nodesCases.reduce((n, c) => n + c.hidden.length, 0);
    check(hiddenTotal > 0, `--emit nodes: the files hide ${hiddenTotal} level nodes with KHR_node_visibility`);
    nodesCases.forEach((c, ci) => {
      for (const client of CLIENTS) {
        const r = res[client][ci];
        const name = `${client} --emit nodes ${c.name}`;
        if (!check(!r.error && !r.canary.error, `${name}: loads`, r.error || r.canary.error)) continue;
        // Babylon: exactly the shown nodes (LOD0 of each mesh); three.js: every level, as documented.
        const want = client === 'babylon' ? c.shown : c.meshNodes;
        check(same(r.drawn, want), `${name}: draws ${client === 'babylon' ? 'exactly LOD0 of every mesh' : 'every level (it does not read KHR_node_visibility)'} ` +
          `(${r.drawn.length} nodes)`, `drew nodes ${r.drawn.join(',')}, expected ${want.join(',')}`);
        if (client === 'babylon' && c.hidden.length)
          check(!same(r.canary.drawn, c.shown), `${name}: canary, the file without KHR_node_visibility, fails that check (${r.canary.drawn.length} nodes drawn)`,
            'the check cannot see hidden levels drawn');
        if (client !== 'three') continue;
        const p = r.plugin;
        if (!check(!p.error && !p.canary.error, `${name} with three-node-visibility.js: loads`, p.error || p.canary.error)) continue;
        check(same(p.drawn, c.shown), `${name} with three-node-visibility.js: draws exactly LOD0 of every mesh (${p.drawn.length} nodes)`,
          `drew nodes ${p.drawn.join(',')}, expected ${c.shown.join(',')}`);
        if (c.hidden.length)
          check(!same(p.canary.drawn, c.shown), `${name} with three-node-visibility.js: canary, the file without KHR_node_visibility, fails that check (${p.canary.drawn.length} nodes drawn)`,
            'the check cannot see hidden levels drawn');
      }
    });
  }
  // The negative check: the tolerance that LOD0 passes must reject a coarser level. The canary
  // case does that on a made-up file; this does it on the real chains.
  for (const client of ['babylon', 'three']) {
    check(coarseTotal[client] === 0 || coarseCaught[client] > 0,
      `${client}: the LOD0 tolerance rejects the coarsest level of ${coarseCaught[client]} of ${coarseTotal[client]} outputs`,
      'a coarser level passes as LOD0: the tolerance is too loose');
  }
  check(badRequests.length === 0, 'every file the clients asked for exists', badRequests.join(', '));
  check(pageErrors.length === 0, "no error in the pages' consoles", pageErrors.join(' | '));
  check(offOrigin.length === 0, 'nothing was fetched from outside 127.0.0.1', offOrigin.join(', '));
} catch (e) {
  check(false, 'client test', (e.stack || String(e)) + (pageErrors.length ? '\n  page errors: ' + pageErrors.join('\n  ') : '') +
    (badRequests.length ? '\n  missing files: ' + badRequests.join(', ') : ''));
} finally {
  await context.close().catch(() => {});
  server.close();
  fs.rmSync(userDataDir, { recursive: true, force: true });
}
console.log(`clients: ${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
