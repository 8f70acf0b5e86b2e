#!/usr/bin/env node
// Independent checker for Draco-compressed glTF files written by gltf-lod (KHR_draco_mesh_compression).
// It decodes every compressed primitive with Google's own decoder (npm draco3d) and compares it with
// the same primitive of the uncompressed output, so it shares no code with src/draco_io.cpp.
//
// Usage:
//   node tests/draco_check.mjs [--modules DIR] [--no-grid-check] COMPRESSED PLAIN
//
//   COMPRESSED  output of `gltf-lod IN --draco` (or `--draco --draco-fallback`), .glb or .gltf
//   PLAIN       output of the same command without --draco: same meshes, same order, same primitives
//   --modules DIR     where to look for the draco3d module (may be repeated): an npm prefix (holding
//                     node_modules/) or a node_modules folder itself
//   --no-grid-check   skip check 6 (one quantization grid per MSFT_lod group)
//   --probe           exit 0 when draco3d loads (3 when it is not found), check nothing
//
// The module is searched like tests/validate.mjs searches gltf-validator (gltf_common.mjs):
// $GLTF_VALIDATOR_DIR, the --modules folders, the folder of this script, the working directory.
//
// Checks, for primitive i of mesh m:
//  1. Draco primitive: it decodes; num_points == every attribute (and morph target) accessor count;
//     3 * num_faces == indices count; `attributes` and the extension's attributes name the same
//     semantics; each Draco attribute has its semantic's type (POSITION, NORMAL, TEX_COORD, COLOR,
//     else GENERIC) and only NORMAL uses the octahedral transform; accessor min/max equal the
//     min/max of the decoded data (float32-exact).
//  2. Every decoded point matches a PLAIN vertex within the tolerance the bitstream implies (see
//     tolerances()), and the decoded faces, mapped through that matching, are PLAIN's faces as a
//     multiset (corners compared up to rotation, winding kept); PLAIN faces with two corners on
//     one POSITION value (zero area) may be missing, since edgebreaker drops them.
//  3. Draco primitive with morph targets: point order is kept (decoded point k ~ PLAIN vertex k),
//     decoded indices == PLAIN indices, target accessors equal PLAIN's element for element.
//  4. Fallback data (attribute accessors with a bufferView) equals the decoded data exactly, indices
//     equal the decoded faces; without fallback, extensionsRequired lists KHR_draco_mesh_compression.
//  5. Primitive without Draco: attributes, targets and indices equal PLAIN's element for element.
//  6. One quantization grid per LOD group (MSFT_lod node + its ids): every Draco primitive of the
//     group has the same quantization bits, min and range for each quantized non-NORMAL semantic.
//
// Exit status: 0 all checks pass, 1 some check fails (each failure printed), 2 bad usage or an
// unreadable file, 3 draco3d not found.
import {
    CheckFailure, Unreadable, bufferViewBytes, equalBytes, fail, failures, fmt, fmtVec, kComponents, kTypedArray, moduleNotFound,
    moduleRequires, readAccessor, readGltf,
} from './gltf_common.mjs';

const kExt = 'KHR_draco_mesh_compression';

function usage(message) {
    console.error(`draco_check.mjs: ${message}`);
    console.error('usage: node draco_check.mjs [--modules DIR] [--no-grid-check] COMPRESSED PLAIN');
    process.exit(2);
}

const args = process.argv.slice(2);
const files = [];
const moduleDirs = [];
let gridCheck = true, probe = false;
for (let i = 0; i < args.length; ++i) {
    const a = args[i];
    if (a === '--probe') probe = true;
    else if (a === '--modules') {
        if (i + 1 >= args.length) usage('--modules needs a value');
        moduleDirs.push(args[++i]);
    } else if (a === '--no-grid-check') gridCheck = false;
    else if (a.startsWith('--')) usage(`unknown option ${a}`);
    else files.push(a);
}
if (!probe && files.length !== 2) usage('need exactly two files: COMPRESSED PLAIN');

// Finds draco3d like tests/validate.mjs finds gltf-validator (gltf_common.mjs, moduleRequires).
function loadDraco3d() {
    const tried = [];
    for (const { root, req } of moduleRequires(moduleDirs)) {
        try {
            return req('draco3d');
        } catch (e) {
            tried.push(root);
        }
    }
    moduleNotFound('draco_check.mjs', 'draco3d', tried, 'draco3d');
}

if (probe) {
    loadDraco3d();
    process.exit(0);
}

// ---------------------------------------------------------------------------------------------
// glTF reading

// (gltf_common.mjs: readGltf, readAccessor)

// First element where two decoded accessors differ, for messages.
function firstDifference(a, b) {
    const n = Math.min(a.values.length, b.values.length);
    for (let i = 0; i < n; ++i) {
        if (!Object.is(a.values[i], b.values[i])) {
            const e = Math.floor(i / a.n);
            return `element ${e}: ${fmtVec(a.values, e, a.n)} vs ${fmtVec(b.values, e, b.n)}`;
        }
    }
    return `lengths ${a.values.length} vs ${b.values.length}`;
}

// ---------------------------------------------------------------------------------------------
// Draco decoding

let D; // draco3d decoder module
const kDracoTypeName = ['POSITION', 'NORMAL', 'COLOR', 'TEX_COORD', 'GENERIC'];

function dracoType(componentType) {
    return { 5120: D.DT_INT8, 5121: D.DT_UINT8, 5122: D.DT_INT16, 5123: D.DT_UINT16, 5125: D.DT_UINT32, 5126: D.DT_FLOAT32 }[componentType];
}

// Decodes one Draco bufferView. Returns { numPoints, faces: Uint32Array, attrs: { SEM: { values,
// numComponents, q } } } where values are typed like the glTF accessor and q is the attribute's
// transform: { kind: 'quant', bits, min: [], range } | { kind: 'oct', bits } | { kind: 'none' }.
//
// The transform parameters are only visible on a mesh decoded with SkipAttributeTransform (the
// normal decode drops them after dequantizing), so the data is decoded twice: once normally for the
// values a viewer sees, once skipping the transform for the parameters.
function decodeDraco(bytes, extAttributes, accessors) {
    const data = new Int8Array(bytes.buffer, bytes.byteOffset, bytes.length);
    const decoder = new D.Decoder();
    const raw = new D.Decoder();
    for (const t of [D.POSITION, D.NORMAL, D.COLOR, D.TEX_COORD, D.GENERIC]) raw.SkipAttributeTransform(t);
    const mesh = new D.Mesh();
    const rawMesh = new D.Mesh();
    try {
        const status = decoder.DecodeArrayToMesh(data, data.length, mesh);
        if (!status.ok()) throw new CheckFailure(`Draco decode failed: ${status.error_msg()}`);
        const status2 = raw.DecodeArrayToMesh(data, data.length, rawMesh);
        if (!status2.ok()) throw new CheckFailure(`Draco decode (raw) failed: ${status2.error_msg()}`);
        const numPoints = mesh.num_points();
        const numFaces = mesh.num_faces();
        const faceBytes = numFaces * 12;
        const fptr = D._malloc(Math.max(faceBytes, 4));
        decoder.GetTrianglesUInt32Array(mesh, faceBytes, fptr);
        const faces = new Uint32Array(D.HEAPU8.slice(fptr, fptr + faceBytes).buffer);
        D._free(fptr);
        const attrs = {};
        const typeErrors = [];
        for (const [sem, uid] of Object.entries(extAttributes)) {
            const acc = accessors[sem];
            const att = decoder.GetAttributeByUniqueId(mesh, uid);
            if (!att || att.ptr === 0) throw new CheckFailure(`${sem}: no Draco attribute with unique id ${uid}`);
            const nc = att.num_components();
            // The attribute type selects Draco's per-type quantization and prediction (and the
            // octahedral transform for NORMAL), so a semantic must carry its own type; this also
            // catches swapped unique ids between attributes of equal size (POSITION/NORMAL).
            const want = sem === 'POSITION' ? D.POSITION : sem === 'NORMAL' ? D.NORMAL : sem.startsWith('TEXCOORD_') ? D.TEX_COORD : sem.startsWith('COLOR_') ? D.COLOR : D.GENERIC;
            if (att.attribute_type() !== want) typeErrors.push(`${sem}: Draco attribute ${uid} has type ${kDracoTypeName[att.attribute_type()] ?? att.attribute_type()}, expected ${kDracoTypeName[want]}`);
            if (!acc) { attrs[sem] = null; continue; } // reported by the caller (semantic sets differ)
            const T = kTypedArray[acc.componentType];
            const dt = dracoType(acc.componentType);
            if (!T || dt === undefined) throw new CheckFailure(`${sem}: componentType ${acc.componentType} has no Draco data type`);
            const byteLength = numPoints * nc * T.BYTES_PER_ELEMENT;
            const ptr = D._malloc(Math.max(byteLength, 4));
            const ok = decoder.GetAttributeDataArrayForAllPoints(mesh, att, dt, byteLength, ptr);
            const values = new T(D.HEAPU8.slice(ptr, ptr + byteLength).buffer);
            D._free(ptr);
            if (!ok) throw new CheckFailure(`${sem}: GetAttributeDataArrayForAllPoints failed for componentType ${acc.componentType}`);
            const rawAtt = raw.GetAttributeByUniqueId(rawMesh, uid);
            let q = { kind: 'none' };
            const qt = new D.AttributeQuantizationTransform();
            const ot = new D.AttributeOctahedronTransform();
            if (qt.InitFromAttribute(rawAtt)) {
                q = { kind: 'quant', bits: qt.quantization_bits(), range: qt.range(), min: [] };
                for (let c = 0; c < nc; ++c) q.min.push(qt.min_value(c));
            } else if (ot.InitFromAttribute(rawAtt)) {
                q = { kind: 'oct', bits: ot.quantization_bits() };
                if (sem !== 'NORMAL') typeErrors.push(`${sem}: octahedral (normal) quantization on a non-NORMAL attribute`);
            }
            D.destroy(qt);
            D.destroy(ot);
            attrs[sem] = { values, numComponents: nc, q };
        }
        return { numPoints, faces, attrs, typeErrors };
    } finally {
        D.destroy(mesh);
        D.destroy(rawMesh);
        D.destroy(decoder);
        D.destroy(raw);
    }
}

// Per-component tolerance and the step errors are reported in, from the attribute's transform.
//  quant: Draco rounds to a grid of step = range / (2^bits - 1), so the error is at most step/2; 1%
//         slack plus a few float32 ulps of the magnitude cover the float arithmetic of dequantizing.
//  oct:   normals are quantized in octahedral coordinates (s, t) in [-1, 1]^2. Draco's
//         OctahedronToolBox uses max_value = 2^bits - 2 intervals, so step = 2 / (2^bits - 2) and
//         |ds|, |dt| <= h = step / 2. Unfolding w = (s, t, 1 - |s| - |t|) to v = w / |w| with
//         |w| >= 1/sqrt(3) and |dw| <= sqrt(6) h moves any component of v by at most
//         sqrt(3) * sqrt(6) * h = 2.12 steps. We allow kOctTolerance = 2.2 steps; measured on
//         glTF-Transform/draco3d output of our samples the worst was about 1.5 steps (of this
//         step). This assumes PLAIN normals are unit length (glTF requires it; Draco normalizes).
//  none:  attribute stored exactly (integers, or floats Draco did not quantize): tolerance 0.
const kOctTolerance = 2.2;
// Half a grid step; a whole step for WEIGHTS_n, which gltf-lod rounds so that each vertex's
// quantized weights keep summing to one (largest remainder: every weight moves by less than one
// step).
function tolerances(q, n, sem) {
    if (q.kind === 'quant') {
        const step = q.range / (2 ** q.bits - 1);
        const tol = [];
        const half = sem.startsWith('WEIGHTS_') ? 1.0 : 0.5;
        for (let c = 0; c < n; ++c) tol.push(step * half * 1.01 + 2 ** -21 * Math.max(Math.abs(q.min[c]), Math.abs(q.min[c] + q.range)) + 1e-30);
        return { step, tol };
    }
    if (q.kind === 'oct') {
        const step = 2 / (2 ** q.bits - 2);
        return { step, tol: new Array(n).fill(kOctTolerance * step) };
    }
    return { step: 0, tol: new Array(n).fill(0) };
}

// ---------------------------------------------------------------------------------------------
// Checking

const maxErrorPerStep = {}; // semantic -> worst |decoded - plain| / step over all matched points
const exactSemantics = new Set();

function primitiveFaces(doc, prim, count) {
    if (prim.indices === undefined) return Uint32Array.from({ length: count - (count % 3) }, (_, i) => i);
    return Uint32Array.from(readAccessor(doc, prim.indices).values);
}

function minMaxCheck(where, sem, acc, values, n) {
    if (!acc.min && !acc.max) return;
    const lo = new Array(n).fill(Infinity);
    const hi = new Array(n).fill(-Infinity);
    for (let i = 0; i < values.length; i += n) {
        for (let c = 0; c < n; ++c) {
            const v = values[i + c];
            if (v < lo[c]) lo[c] = v;
            if (v > hi[c]) hi[c] = v;
        }
    }
    // Stored integers are compared as integers, floats as the float32 the JSON number rounds to.
    const norm = (x) => (acc.componentType === 5126 ? Math.fround(x) : x);
    for (const [name, want, got] of [['min', acc.min, lo], ['max', acc.max, hi]]) {
        if (!want) continue;
        const bad = got.some((g, c) => norm(want[c]) !== g) || want.length !== n;
        if (bad) fail(where, `${sem} accessor ${name} [${want.map(fmt).join(', ')}] but decoded data has [${got.map(fmt).join(', ')}]`);
    }
}

// Worst |decoded point k - PLAIN vertex v| / tolerance over all attributes and components.
// A zero-length PLAIN normal has no direction, and Draco's octahedral coding can only decode a
// unit vector (it yields (1,0,0)): such a normal matches any decoded value. Some scans carry them
// (dragon_100k.glb has one; the validator reports it on the input already).
let zeroNormals = 0;  // PLAIN zero normals met (reported in the summary)
let droppedDegenerate = 0;  // PLAIN faces with two corners on one position that Draco dropped
function zeroNormal(s, v) {
    if (s.sem !== 'NORMAL' || s.n !== 3) return false;
    return s.plain[3 * v] === 0 && s.plain[3 * v + 1] === 0 && s.plain[3 * v + 2] === 0;
}

function pointScore(sems, k, v) {
    let worst = 0;
    for (const s of sems) {
        if (zeroNormal(s, v)) continue;
        for (let c = 0; c < s.n; ++c) {
            const d = Math.abs(s.dec[k * s.n + c] - s.plain[v * s.n + c]);
            if (d === 0) continue;
            const r = s.tol[c] > 0 ? d / s.tol[c] : Infinity;
            if (r > worst) worst = r;
        }
    }
    return worst;
}

// Matches decoded points to PLAIN vertices. `sems` lists { sem, dec, plain, n, tol, step }.
// Returns { match: Int32Array (plain index or -1), score: Float64Array } where score is the worst
// |diff| / tolerance over all attributes (<= 1 means within tolerance).
function matchPoints(numPoints, plainCount, sems, posSem) {
    const pos = sems.find((s) => s.sem === posSem);
    // Grid cell = position quantization step: with tolerance ~ step/2 the true vertex is in the
    // decoded point's cell or a neighbour. Unquantized positions must match exactly; any cell works.
    const pp = pos.plain;
    let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < plainCount; ++i) for (let c = 0; c < 3; ++c) {
        lo[c] = Math.min(lo[c], pp[3 * i + c]);
        hi[c] = Math.max(hi[c], pp[3 * i + c]);
    }
    const extent = Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-30);
    let cell = Math.max(pos.step, Math.max(...pos.tol) * 2, extent / 4096);
    cell = Math.max(cell, extent / 2 ** 16); // keeps cell keys below 2^53
    const key = (x, y, z) => {
        const ix = Math.floor((x - lo[0]) / cell) + 1, iy = Math.floor((y - lo[1]) / cell) + 1, iz = Math.floor((z - lo[2]) / cell) + 1;
        return ix + iy * 2 ** 17 + iz * 2 ** 34;
    };
    const grid = new Map();
    for (let i = 0; i < plainCount; ++i) {
        const k = key(pp[3 * i], pp[3 * i + 1], pp[3 * i + 2]);
        const list = grid.get(k);
        if (list) list.push(i); else grid.set(k, [i]);
    }
    const score = (k, v) => pointScore(sems, k, v);
    const match = new Int32Array(numPoints).fill(-1);
    const best = new Float64Array(numPoints).fill(Infinity);
    const dp = pos.dec;
    for (let k = 0; k < numPoints; ++k) {
        const x = dp[3 * k], y = dp[3 * k + 1], z = dp[3 * k + 2];
        for (let dz = -1; dz <= 1; ++dz) for (let dy = -1; dy <= 1; ++dy) for (let dx = -1; dx <= 1; ++dx) {
            const list = grid.get(key(x + dx * cell, y + dy * cell, z + dz * cell));
            if (!list) continue;
            for (const v of list) {
                const s = score(k, v);
                if (s < best[k] || (s === best[k] && v < match[k])) { best[k] = s; match[k] = v; }
            }
        }
    }
    return { match, best };
}

// Canonical PLAIN vertex ids. Vertices that quantization cannot tell apart (every attribute
// within twice its tolerance of the other's) form one class, represented by its lowest id: a
// decoded point may match any of them, so faces are compared by class.
function canonicalVertices(plainCount, sems, posSem) {
    const parent = new Int32Array(plainCount);
    for (let i = 0; i < plainCount; ++i) parent[i] = i;
    const find = (i) => {
        while (parent[i] !== i) i = parent[i] = parent[parent[i]];
        return i;
    };
    const pos = sems.find((s) => s.sem === posSem);
    const pp = pos.plain;
    const cell = Math.max(Math.max(...pos.tol) * 2, 1e-30);
    // Cell (x, y, z) = floor(coordinate / cell). Its key is a number (cells counted from the
    // lowest one, 2^17 per axis, below 2^53) when the cells span fewer than 2^17 - 2 per axis, as
    // on quantized positions; else a string (a number key for strings took a third of the time).
    const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < plainCount; ++i) for (let c = 0; c < 3; ++c) {
        const v = Math.floor(pp[3 * i + c] / cell);
        if (v < lo[c]) lo[c] = v;
        if (v > hi[c]) hi[c] = v;
    }
    const numeric = plainCount > 0 && [0, 1, 2].every((c) => hi[c] - lo[c] < 2 ** 17 - 2);
    const key = numeric ? (x, y, z) => (x - lo[0] + 1) + (y - lo[1] + 1) * 2 ** 17 + (z - lo[2] + 1) * 2 ** 34
                        : (x, y, z) => `${x},${y},${z}`;
    const grid = new Map();
    for (let i = 0; i < plainCount; ++i) {
        const k = key(Math.floor(pp[3 * i] / cell), Math.floor(pp[3 * i + 1] / cell), Math.floor(pp[3 * i + 2] / cell));
        const list = grid.get(k);
        if (list) list.push(i); else grid.set(k, [i]);
    }
    const close = (i, j) => {
        for (const s of sems) {
            if (zeroNormal(s, i) || zeroNormal(s, j)) continue;
            for (let c = 0; c < s.n; ++c)
                if (!(Math.abs(s.plain[i * s.n + c] - s.plain[j * s.n + c]) <= 2 * s.tol[c])) return false;
        }
        return true;
    };
    for (let i = 0; i < plainCount; ++i) {
        const x = Math.floor(pp[3 * i] / cell), y = Math.floor(pp[3 * i + 1] / cell), z = Math.floor(pp[3 * i + 2] / cell);
        for (let dz = -1; dz <= 1; ++dz) for (let dy = -1; dy <= 1; ++dy) for (let dx = -1; dx <= 1; ++dx) {
            const list = grid.get(key(x + dx, y + dy, z + dz));
            if (!list) continue;
            for (const j of list) {
                if (j >= i || !close(i, j)) continue;
                const a = find(i), b = find(j);
                if (a !== b) parent[Math.max(a, b)] = Math.min(a, b);
            }
        }
    }
    const canon = new Int32Array(plainCount);
    for (let i = 0; i < plainCount; ++i) canon[i] = find(i);
    return canon;
}

// Face keys as the lexicographically smallest rotation (rotation only, so winding is kept; a
// face that repeats a corner has several rotations starting with the same id), sorted.
function faceKeys(faces, map) {
    const out = [];
    for (let f = 0; f + 2 < faces.length; f += 3) {
        const a = map(faces[f]), b = map(faces[f + 1]), c = map(faces[f + 2]);
        const r = [[a, b, c], [b, c, a], [c, a, b]];
        r.sort((x, y) => x[0] - y[0] || x[1] - y[1] || x[2] - y[2]);
        out.push(`${r[0][0]},${r[0][1]},${r[0][2]}`);
    }
    return out.sort();
}

function checkDracoPrimitive(where, cdoc, pdoc, cprim, pprim, ext, groupsOut) {
    const ca = cprim.attributes || {};
    const pa = pprim.attributes || {};
    const extAttrs = ext.attributes || {};
    // 1. semantic sets
    for (const sem of Object.keys(ca)) if (!(sem in extAttrs)) fail(where, `${sem} is in attributes but not in the ${kExt} extension (uncompressed attribute)`);
    for (const sem of Object.keys(extAttrs)) if (!(sem in ca)) fail(where, `${sem} is in the ${kExt} extension but not in attributes`);
    for (const sem of new Set([...Object.keys(ca), ...Object.keys(pa)])) {
        if (!(sem in ca) || !(sem in pa)) fail(where, `attribute ${sem} only in ${sem in ca ? 'COMPRESSED' : 'PLAIN'}`);
    }
    if ((cprim.mode ?? 4) !== 4) fail(where, `mode ${cprim.mode}: Draco primitives must be TRIANGLES`);
    const caccs = {};
    for (const [sem, idx] of Object.entries(ca)) {
        const acc = (cdoc.json.accessors || [])[idx];
        if (!acc) throw new CheckFailure(`${sem}: accessors[${idx}] does not exist`);
        caccs[sem] = acc;
    }
    const { bytes } = bufferViewBytes(cdoc, ext.bufferView);
    const dec = decodeDraco(bytes, extAttrs, caccs);
    for (const e of dec.typeErrors) fail(where, e);
    const n = dec.numPoints;
    for (const [sem, acc] of Object.entries(caccs)) {
        if (acc.count !== n) fail(where, `${sem} accessor count ${acc.count} but Draco has ${n} points`);
    }
    (cprim.targets || []).forEach((t, ti) => {
        for (const [sem, idx] of Object.entries(t)) {
            const acc = cdoc.json.accessors[idx];
            if (acc && acc.count !== n) fail(where, `target ${ti} ${sem} accessor count ${acc.count} but Draco has ${n} points`);
        }
    });
    if (cprim.indices === undefined) fail(where, 'Draco primitive has no indices accessor');
    const iacc = cdoc.json.accessors[cprim.indices];
    if (iacc && iacc.count !== dec.faces.length) fail(where, `indices accessor count ${iacc.count} but Draco has ${dec.faces.length / 3} faces (${dec.faces.length} indices)`);
    for (const [sem, a] of Object.entries(dec.attrs)) {
        if (!a) continue;
        const acc = caccs[sem];
        const want = kComponents[acc.type];
        if (a.numComponents !== want) { fail(where, `${sem}: Draco attribute has ${a.numComponents} components, accessor ${acc.type}`); dec.attrs[sem] = null; continue; }
        minMaxCheck(where, sem, acc, a.values, want);
    }

    // 4. fallback data / extensionsRequired
    let missingView = false;
    for (const [sem, idx] of Object.entries(ca)) {
        const acc = caccs[sem];
        if (acc.bufferView === undefined) { missingView = true; continue; }
        const a = dec.attrs[sem];
        if (!a) continue;
        const fb = readAccessor(cdoc, idx);
        if (!equalBytes(fb.bytes, new Uint8Array(a.values.buffer, a.values.byteOffset, a.values.byteLength))) {
            fail(where, `${sem} fallback data differs from the Draco-decoded data: ${firstDifference(fb, { values: a.values, n: a.numComponents })}`);
        }
    }
    if (iacc && iacc.bufferView !== undefined) {
        const fi = readAccessor(cdoc, cprim.indices).values;
        let bad = fi.length !== dec.faces.length ? 0 : -1;
        for (let i = 0; bad < 0 && i < fi.length; ++i) if (fi[i] !== dec.faces[i]) bad = i;
        if (bad >= 0) fail(where, `indices fallback data differs from the Draco faces at index ${bad} (${fi[bad]} vs ${dec.faces[bad]}; counts ${fi.length} vs ${dec.faces.length})`);
    } else missingView = true;
    if (missingView && !(cdoc.json.extensionsRequired || []).includes(kExt)) fail(where, `accessors without bufferView (no fallback) but extensionsRequired does not list ${kExt}`);

    // 2. comparison with PLAIN
    const sems = [];
    for (const [sem, a] of Object.entries(dec.attrs)) {
        if (!a || !(sem in pa)) continue;
        const p = readAccessor(pdoc, pa[sem]);
        const acc = caccs[sem];
        if (p.acc.componentType !== acc.componentType || p.acc.type !== acc.type || !!p.acc.normalized !== !!acc.normalized) {
            fail(where, `${sem}: COMPRESSED accessor ${acc.type}/${acc.componentType}${acc.normalized ? ' normalized' : ''} vs PLAIN ${p.acc.type}/${p.acc.componentType}${p.acc.normalized ? ' normalized' : ''}`);
            continue;
        }
        // Integer data (normalized or not) is never quantized by Draco: it must come back exact.
        const q = acc.componentType === 5126 ? a.q : { kind: 'none' };
        const { step, tol } = tolerances(q, p.n, sem);
        sems.push({ sem, dec: a.values, plain: p.values, n: p.n, tol, step, q: a.q });
        if (q.kind === 'none') exactSemantics.add(sem);
    }
    groupsOut.push(Object.fromEntries(sems.map((s) => [s.sem, s.q])));
    const posSem = sems.find((s) => s.sem === 'POSITION');
    if (!posSem) { fail(where, 'no POSITION to match points with'); return; }
    const plainCount = pdoc.json.accessors[pa.POSITION].count;
    for (const s of sems) if (s.plain.length !== plainCount * s.n) fail(where, `PLAIN ${s.sem} count differs from PLAIN POSITION count`);
    const plainFaces = primitiveFaces(pdoc, pprim, plainCount);

    const reportWorst = (list, label) => {
        // list: array of [k, v]; names the worst point and its per-semantic errors in steps
        for (const s of sems) {
            let worst = -1, wk = -1, wv = -1;
            for (const [k, v] of list) {
                for (let c = 0; c < s.n; ++c) {
                    const d = Math.abs(s.dec[k * s.n + c] - s.plain[v * s.n + c]);
                    if (d > worst) { worst = d; wk = k; wv = v; }
                }
            }
            if (worst > 0 && (s.tol.every((t) => t === 0) || worst > Math.min(...s.tol))) {
                fail(where, `${label} ${s.sem}: worst |diff| ${fmt(worst)} (${s.step ? fmt(worst / s.step) + ' steps, ' : ''}tolerance ${fmt(Math.max(...s.tol))}) ` +
                    `at decoded point ${wk} ${fmtVec(s.dec, wk, s.n)} vs PLAIN vertex ${wv} ${fmtVec(s.plain, wv, s.n)}`);
            }
        }
    };
    const record = (pairs) => {
        for (const s of sems) {
            if (!s.step) continue;
            let m = maxErrorPerStep[s.sem] || 0;
            for (const [k, v] of pairs) {
                if (zeroNormal(s, v)) { ++zeroNormals; continue; }
                for (let c = 0; c < s.n; ++c) m = Math.max(m, Math.abs(s.dec[k * s.n + c] - s.plain[v * s.n + c]) / s.step);
            }
            maxErrorPerStep[s.sem] = m;
        }
    };

    const hasTargets = (cprim.targets || []).length > 0 || (pprim.targets || []).length > 0;
    if (hasTargets) {
        // 3. morph targets are stored outside Draco, so the points must keep PLAIN's order.
        if (n !== plainCount) fail(where, `morph primitive: Draco has ${n} points, PLAIN ${plainCount} vertices (order must be kept)`);
        const bad = [];
        const pairs = [];
        for (let k = 0; k < Math.min(n, plainCount); ++k) { pairs.push([k, k]); if (pointScore(sems, k, k) > 1) bad.push([k, k]); }
        if (bad.length) { fail(where, `morph primitive: ${bad.length} decoded points differ from the PLAIN vertex with the same index`); reportWorst(bad, 'same-index'); }
        record(pairs);
        let diff = dec.faces.length !== plainFaces.length ? 0 : -1;
        for (let i = 0; diff < 0 && i < plainFaces.length; ++i) if (dec.faces[i] !== plainFaces[i]) diff = i;
        if (diff >= 0) fail(where, `morph primitive: decoded indices differ from PLAIN's at index ${diff} (${dec.faces[diff]} vs ${plainFaces[diff]}; counts ${dec.faces.length} vs ${plainFaces.length})`);
        compareTargets(where, cdoc, pdoc, cprim, pprim);
        return;
    }
    const { match, best } = matchPoints(n, plainCount, sems, 'POSITION');
    const unmatched = [];
    const pairs = [];
    for (let k = 0; k < n; ++k) {
        if (match[k] < 0) unmatched.push(k);
        else if (best[k] > 1) unmatched.push(k);
        else pairs.push([k, match[k]]);
    }
    record(pairs);
    if (unmatched.length) {
        const nearest = unmatched.filter((k) => match[k] >= 0).map((k) => [k, match[k]]);
        fail(where, `${unmatched.length} of ${n} decoded points match no PLAIN vertex within tolerance` +
            (nearest.length < unmatched.length ? ` (${unmatched.length - nearest.length} have no PLAIN vertex in a neighbouring grid cell, e.g. decoded point ${unmatched.find((k) => match[k] < 0)} ${fmtVec(posSem.dec, unmatched.find((k) => match[k] < 0) ?? 0, 3)})` : ''));
        if (nearest.length) reportWorst(nearest, 'nearest candidate');
        return; // faces cannot be compared meaningfully
    }
    const canon = canonicalVertices(plainCount, sems, posSem.sem ?? posSem);
    const got = faceKeys(dec.faces, (i) => (i < n ? canon[match[i]] : -1 - i));
    const want = faceKeys(plainFaces, (i) => (i < plainCount ? canon[i] : -1 - i));
    // Draco's edgebreaker drops faces with two corners on the same POSITION value (zero area,
    // nothing to see); such PLAIN faces may be missing, every other face must be there.
    const pp = posSem.plain;
    const samePos = (a, b) => pp[3 * a] === pp[3 * b] && pp[3 * a + 1] === pp[3 * b + 1] && pp[3 * a + 2] === pp[3 * b + 2];
    const degenerateFaces = [];
    for (let f = 0; f + 2 < plainFaces.length; f += 3) {
        const [a, b, c] = [plainFaces[f], plainFaces[f + 1], plainFaces[f + 2]];
        if (samePos(a, b) || samePos(b, c) || samePos(a, c)) degenerateFaces.push(a, b, c);
    }
    const degenerate = new Map();
    for (const k of faceKeys(degenerateFaces, (i) => canon[i])) degenerate.set(k, (degenerate.get(k) || 0) + 1);
    let i = 0, j = 0, extra = [], missing = [];
    while (i < got.length || j < want.length) {
        if (j >= want.length || (i < got.length && got[i] < want[j])) extra.push(got[i++]);
        else if (i >= got.length || want[j] < got[i]) missing.push(want[j++]);
        else { ++i; ++j; }
    }
    const lost = missing.filter((k) => {
        const left = degenerate.get(k) || 0;
        if (left === 0) return true;
        degenerate.set(k, left - 1);
        return false;
    });
    droppedDegenerate += missing.length - lost.length;
    if (extra.length || lost.length) {
        fail(where, `faces differ after matching points: ${extra.length} decoded faces not in PLAIN (e.g. PLAIN vertices ${extra.slice(0, 3).join(' | ')}), ` +
            `${lost.length} PLAIN faces of non-zero area not decoded (e.g. ${lost.slice(0, 3).join(' | ')})`);
    }
}

function compareAccessors(where, what, cdoc, pdoc, ci, pi) {
    const a = readAccessor(cdoc, ci);
    const b = readAccessor(pdoc, pi);
    const layout = (x) => `${x.acc.type}/${x.acc.componentType}${x.acc.normalized ? ' normalized' : ''} x${x.acc.count}`;
    if (layout(a) !== layout(b)) return fail(where, `${what}: COMPRESSED ${layout(a)} vs PLAIN ${layout(b)}`);
    if (!equalBytes(a.bytes, b.bytes)) fail(where, `${what} differs from PLAIN: ${firstDifference(a, b)}`);
}

function compareTargets(where, cdoc, pdoc, cprim, pprim) {
    const ct = cprim.targets || [], pt = pprim.targets || [];
    if (ct.length !== pt.length) return fail(where, `${ct.length} morph targets vs PLAIN ${pt.length}`);
    ct.forEach((t, ti) => {
        const sems = new Set([...Object.keys(t), ...Object.keys(pt[ti])]);
        for (const sem of sems) {
            if (!(sem in t) || !(sem in pt[ti])) fail(where, `target ${ti} ${sem} only in ${sem in t ? 'COMPRESSED' : 'PLAIN'}`);
            else compareAccessors(where, `target ${ti} ${sem}`, cdoc, pdoc, t[sem], pt[ti][sem]);
        }
    });
}

// 5. A primitive gltf-lod left uncompressed must be PLAIN's, element for element.
function checkPlainPrimitive(where, cdoc, pdoc, cprim, pprim) {
    const ca = cprim.attributes || {}, pa = pprim.attributes || {};
    for (const sem of new Set([...Object.keys(ca), ...Object.keys(pa)])) {
        if (!(sem in ca) || !(sem in pa)) fail(where, `attribute ${sem} only in ${sem in ca ? 'COMPRESSED' : 'PLAIN'}`);
        else compareAccessors(where, sem, cdoc, pdoc, ca[sem], pa[sem]);
    }
    if ((cprim.indices === undefined) !== (pprim.indices === undefined)) fail(where, `indices only in ${cprim.indices !== undefined ? 'COMPRESSED' : 'PLAIN'}`);
    else if (cprim.indices !== undefined) compareAccessors(where, 'indices', cdoc, pdoc, cprim.indices, pprim.indices);
    if ((cprim.mode ?? 4) !== (pprim.mode ?? 4)) fail(where, `mode ${cprim.mode ?? 4} vs PLAIN ${pprim.mode ?? 4}`);
    compareTargets(where, cdoc, pdoc, cprim, pprim);
}

// LOD groups: union of each MSFT_lod node's mesh with the meshes of its ids. Both files are read
// because gltf-lod writes the same node tree into both, while third-party compressors used for
// testing (glTF-Transform) drop MSFT_lod from theirs.
function lodGroups(docs, meshCount) {
    const parent = Array.from({ length: meshCount }, (_, i) => i);
    const find = (x) => (parent[x] === x ? x : (parent[x] = find(parent[x])));
    for (const doc of docs) {
        const nodes = doc.json.nodes || [];
        for (const node of nodes) {
            const ids = node.extensions?.MSFT_lod?.ids;
            if (!ids || node.mesh === undefined || node.mesh >= meshCount) continue;
            for (const id of ids) {
                const m = nodes[id]?.mesh;
                if (m !== undefined && m < meshCount) parent[find(m)] = find(node.mesh);
            }
        }
    }
    const groups = new Map();
    for (let m = 0; m < meshCount; ++m) {
        const r = find(m);
        if (!groups.has(r)) groups.set(r, []);
        groups.get(r).push(m);
    }
    return [...groups.values()];
}

// ---------------------------------------------------------------------------------------------

async function main() {
    const [cfile, pfile] = files;
    let cdoc, pdoc;
    try {
        cdoc = readGltf(cfile);
        pdoc = readGltf(pfile);
    } catch (e) {
        if (e instanceof Unreadable) { console.error(`draco_check.mjs: ${e.message}`); process.exit(2); }
        throw e;
    }
    D = await loadDraco3d().createDecoderModule({});
    const start = Date.now();

    const cm = cdoc.json.meshes || [], pm = pdoc.json.meshes || [];
    if (cm.length !== pm.length) fail('meshes', `COMPRESSED has ${cm.length} meshes, PLAIN ${pm.length}`);
    const meshCount = Math.min(cm.length, pm.length);
    let dracoCount = 0, plainCount = 0;
    const quantByMesh = Array.from({ length: meshCount }, () => []); // per Draco primitive: { where, SEM: q }
    for (let m = 0; m < meshCount; ++m) {
        const cps = cm[m].primitives || [], pps = pm[m].primitives || [];
        if (cps.length !== pps.length) fail(`mesh ${m}`, `${cps.length} primitives vs PLAIN ${pps.length}`);
        for (let i = 0; i < Math.min(cps.length, pps.length); ++i) {
            const where = `mesh ${m}${cm[m].name ? ` "${cm[m].name}"` : ''} primitive ${i}`;
            const ext = cps[i].extensions?.[kExt];
            try {
                if (ext) {
                    const out = [];
                    checkDracoPrimitive(where, cdoc, pdoc, cps[i], pps[i], ext, out);
                    for (const q of out) quantByMesh[m].push({ where, q });
                    ++dracoCount;
                } else {
                    checkPlainPrimitive(where, cdoc, pdoc, cps[i], pps[i]);
                    ++plainCount;
                }
            } catch (e) {
                if (!(e instanceof CheckFailure)) throw e;
                fail(where, e.message);
            }
        }
    }

    // 6. one quantization grid per LOD group
    let groupsChecked = 0;
    if (gridCheck) {
        for (const group of lodGroups([cdoc, pdoc], meshCount)) {
            const entries = group.flatMap((m) => quantByMesh[m]);
            if (entries.length < 2) continue;
            ++groupsChecked;
            const sems = new Set(entries.flatMap((e) => Object.keys(e.q)));
            for (const sem of sems) {
                if (sem === 'NORMAL') continue;
                const desc = (q) => (q.kind === 'quant' ? `bits ${q.bits} min [${q.min.map(fmt).join(', ')}] range ${fmt(q.range)}` : q.kind === 'oct' ? `octahedral bits ${q.bits}` : 'not quantized');
                const withSem = entries.filter((e) => e.q[sem]);
                if (!withSem.some((e) => e.q[sem].kind === 'quant')) continue;
                const kinds = new Map();
                for (const e of withSem) {
                    const d = desc(e.q[sem]);
                    if (!kinds.has(d)) kinds.set(d, []);
                    kinds.get(d).push(e.where);
                }
                if (kinds.size > 1) {
                    fail(`LOD group of meshes [${group.join(', ')}]`, `${sem} uses ${kinds.size} quantization grids: ` +
                        [...kinds].map(([d, w]) => `${d} (${w.join('; ')})`).join(' / '));
                }
            }
        }
    }

    const secs = ((Date.now() - start) / 1000).toFixed(2);
    if (failures.length) {
        console.log(`draco_check: ${failures.length} failure(s) in ${cfile} vs ${pfile} (${secs} s)`);
        process.exit(1);
    }
    const errs = Object.entries(maxErrorPerStep).map(([s, v]) => `${s} ${v.toFixed(3)}`);
    for (const s of exactSemantics) if (!(s in maxErrorPerStep)) errs.push(`${s} exact`);
    console.log(`draco_check: OK ${cfile} vs ${pfile}: ${dracoCount} Draco primitives checked, ${plainCount} uncompressed primitives compared` +
        `${gridCheck ? `, ${groupsChecked} LOD groups share one grid` : ', grid check skipped'}; max error / quantization step: ${errs.join(', ') || 'none'}` +
        `${zeroNormals ? ` (${zeroNormals} zero-length PLAIN normals accepted as any direction)` : ''}` +
        `${droppedDegenerate ? `; ${droppedDegenerate} zero-area PLAIN faces dropped by Draco` : ''} (${secs} s)`);
}

await main();
