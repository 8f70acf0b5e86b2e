#!/usr/bin/env node
// Independent checker for EXT_meshopt_compression files written by gltf-lod (--meshopt).
// It decodes every compressed bufferView with the meshoptimizer project's own JavaScript decoder
// (npm meshoptimizer, MeshoptDecoder) and compares the result with the uncompressed output, so it
// shares no code with src/meshopt_io.cpp.
//
// Usage:
//   node tests/meshopt_check.mjs [--modules DIR] [--probe] [--lossy] COMPRESSED PLAIN
//
//   COMPRESSED  output of `gltf-lod IN ... --meshopt`, .glb or .gltf
//   PLAIN       output of the same command without --meshopt: same meshes, same order, same
//               primitives (accessor and bufferView indices may differ)
//   --modules DIR  where to look for the meshoptimizer module (may be repeated): an npm prefix
//                  (holding node_modules/) or a node_modules folder itself
//   --probe        exit 0 when meshoptimizer's decoder loads (3 when it is not found), check nothing
//   --lossy        for attributes whose componentType differs from PLAIN's (quantized output) only
//                  compare counts, not elements
//
// The module is searched like tests/draco_check.mjs searches draco3d (gltf_common.mjs):
// $GLTF_VALIDATOR_DIR, the --modules folders, the folder of this script, the working directory.
//
// Checks:
//  1. Structure (EXT_meshopt_compression spec): extensionsUsed and extensionsRequired list the
//     extension; each compressed bufferView's extension object has buffer, byteLength, byteStride,
//     count, mode (and optional byteOffset, filter) with valid values; bufferView.byteLength ==
//     count * byteStride; bufferView.byteStride (if any) == the extension's; ATTRIBUTES: byteStride
//     % 4 == 0 and <= 256; TRIANGLES: count % 3 == 0; TRIANGLES/INDICES: byteStride 2 or 4 and
//     filter NONE; OCTAHEDRAL: byteStride 4 or 8; QUATERNION: 8; EXPONENTIAL: % 4 == 0; the stream
//     header byte is the one the spec names (0xa0 / 0xe1 / 0xd1: vertex codec version 0, index
//     codec version 1); the parent bufferView's buffer is a fallback buffer (extension
//     `fallback: true`, no uri) that no uncompressed bufferView and no extension object uses, and
//     whose byteLength covers every parent view; the extension's buffer holds data and the
//     compressed range lies inside it.
//  2. Every compressed bufferView decodes (MeshoptDecoder.decodeGltfBuffer) into byteLength bytes;
//     every accessor of COMPRESSED is read from the decoded views (in range; min/max, when given,
//     equal the min/max of the decoded data).
//  3. Against PLAIN: for every mesh primitive, each attribute and morph target accessor equals
//     PLAIN's element for element (decoded element bytes; layouts may differ); indices equal
//     triangle by triangle up to a rotation of the corners (winding kept) for TRIANGLES, exactly
//     otherwise; skins' inverseBindMatrices and joints, every animation sampler's input and output
//     (and interpolation), EXT_mesh_gpu_instancing attributes equal.
//
// Exit status: 0 all checks pass, 1 some check fails (each failure printed), 2 bad usage or an
// unreadable file, 3 meshoptimizer not found.
import fs from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

import {
    CheckFailure, Unreadable, equalBytes, fail, failures, fmt, fmtVec, moduleNotFound, moduleRequires, readAccessor,
    readGltf as readGltfFile,
} from './gltf_common.mjs';

const kExt = 'EXT_meshopt_compression';

function usage(message) {
    console.error(`meshopt_check.mjs: ${message}`);
    console.error('usage: node meshopt_check.mjs [--modules DIR] [--probe] [--lossy] COMPRESSED PLAIN');
    process.exit(2);
}

const args = process.argv.slice(2);
const files = [];
const moduleDirs = [];
let probe = false, lossy = false;
for (let i = 0; i < args.length; ++i) {
    const a = args[i];
    if (a === '--probe') probe = true;
    else if (a === '--lossy') lossy = true;
    else if (a === '--modules') {
        if (i + 1 >= args.length) usage('--modules needs a value');
        moduleDirs.push(args[++i]);
    } else if (a.startsWith('--')) usage(`unknown option ${a}`);
    else files.push(a);
}
if (!probe && files.length !== 2) usage('need exactly two files: COMPRESSED PLAIN');

// Finds meshoptimizer's decoder through a require() rooted in each candidate folder
// (gltf_common.mjs, moduleRequires). meshoptimizer >= 0.2x exports a CommonJS build as
// 'meshoptimizer/decoder.cjs'; otherwise the ESM decoder next to the package's main file is imported.
async function loadMeshoptDecoder() {
    const tried = [];
    for (const { root, req } of moduleRequires(moduleDirs)) {
        let dec = null;
        try {
            dec = req('meshoptimizer/decoder.cjs');
        } catch (e) {
            try {
                const main = req.resolve('meshoptimizer');
                for (const name of ['meshopt_decoder.mjs', 'meshopt_decoder.module.js']) {
                    const p = path.join(path.dirname(main), name);
                    if (fs.existsSync(p)) { dec = (await import(pathToFileURL(p).href)).MeshoptDecoder; break; }
                }
            } catch (e2) { /* not here */ }
        }
        if (dec && typeof dec.decodeGltfBuffer === 'function') return dec;
        tried.push(root);
    }
    moduleNotFound('meshopt_check.mjs', 'meshoptimizer', tried, 'meshoptimizer');
}

if (probe) {
    const dec = await loadMeshoptDecoder();
    try {
        await dec.ready;
    } catch (e) {
        console.error(`meshopt_check.mjs: meshoptimizer decoder failed to initialise: ${e.message}`);
        process.exit(3);
    }
    process.exit(0);
}

// ---------------------------------------------------------------------------------------------
// glTF reading

const isFallback = (b) => b?.extensions?.[kExt]?.fallback === true;

// gltf_common.mjs's reader, with this file's rules: fallback buffers are never loaded (a loader
// supporting the extension may skip them), so a fallback buffer with a uri is a check failure, not
// an unreadable file; a buffer without data is null; compressed views read from doc.decoded.
function readGltf(file) {
    return readGltfFile(file, { skipBuffer: isFallback, lenient: true, compressed: (bv) => bv.extensions?.[kExt] !== undefined });
}

// First element where two decoded accessors differ (bytewise, so -0/NaN patterns count), for messages.
function firstDifference(a, b) {
    const es = a.bytes.length / Math.max(a.acc.count, 1);
    const count = Math.min(a.acc.count, b.acc.count);
    let diffs = 0, first = -1;
    for (let e = 0; e < count; ++e) {
        for (let k = 0; k < es; ++k) {
            if (a.bytes[e * es + k] !== b.bytes[e * es + k]) { ++diffs; if (first < 0) first = e; break; }
        }
    }
    if (first < 0) return `counts ${a.acc.count} vs ${b.acc.count}`;
    return `${diffs} of ${count} elements differ, first element ${first}: ${fmtVec(a.values, first, a.n)} vs PLAIN ${fmtVec(b.values, first, b.n)}`;
}

let minMaxSlack = 0;  // filtered accessors whose min/max differ from this decoder's by one unit
function minMaxCheck(where, acc, values, n, slack = 0) {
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
        if (!want || values.length === 0) continue;
        const bad = want.length !== n || got.some((g, c) => Math.abs(norm(want[c]) - g) > slack);
        if (!bad && got.some((g, c) => norm(want[c]) !== g)) ++minMaxSlack;
        if (bad) fail(where, `accessor ${name} [${want.map(fmt).join(', ')}] but decoded data has [${got.map(fmt).join(', ')}]`);
    }
}

// ---------------------------------------------------------------------------------------------
// 1. structure and 2. decoding

const kModes = ['ATTRIBUTES', 'TRIANGLES', 'INDICES'];
const kFilters = ['NONE', 'OCTAHEDRAL', 'QUATERNION', 'EXPONENTIAL'];
const kHeader = { ATTRIBUTES: 0xa0, TRIANGLES: 0xe1, INDICES: 0xd1 };
const isCount = (x) => Number.isInteger(x) && x >= 0;

// Checks the extension objects and decodes every compressed view into doc.decoded. Returns
// statistics for the summary.
function checkAndDecode(doc, decoder) {
    const json = doc.json;
    const buffers = json.buffers || [];
    const views = json.bufferViews || [];
    const stats = { byKind: new Map(), compressedBytes: 0, decodedBytes: 0, views: 0 };
    const where = 'structure';
    if (!(json.extensionsUsed || []).includes(kExt)) fail(where, `extensionsUsed does not list ${kExt}`);
    if (!(json.extensionsRequired || []).includes(kExt)) fail(where, `extensionsRequired does not list ${kExt}`);

    const fallbackEnd = new Map(); // buffer index -> end of the furthest parent view
    buffers.forEach((b, i) => {
        if (!isFallback(b)) return;
        fallbackEnd.set(i, 0);
        if (b.uri !== undefined) fail(`buffers[${i}]`, `fallback buffer has a uri (${b.uri.slice(0, 40)}); gltf-lod writes data-less fallback buffers`);
        if (i === 0 && doc.glbBin) fail(`buffers[${i}]`, 'fallback buffer is buffer 0 of a GLB, which is the BIN chunk (spec: "the placeholder buffer should have index 1 or above")');
    });

    views.forEach((bv, vi) => {
        const w = `bufferViews[${vi}]`;
        const e = bv.extensions?.[kExt];
        if (!e) {
            if (isFallback(buffers[bv.buffer])) fail(w, `uncompressed view uses fallback buffers[${bv.buffer}] (spec: "All references to the buffer must come from bufferViews that have a ${kExt} extension specified")`);
            else if (!doc.buffers[bv.buffer]) fail(w, `uncompressed view uses buffers[${bv.buffer}], which has no data`);
            else if ((bv.byteOffset || 0) + bv.byteLength > doc.buffers[bv.buffer].length) fail(w, 'uncompressed view lies outside its buffer');
            return;
        }
        ++stats.views;
        const mode = e.mode;
        const filter = e.filter ?? 'NONE';
        const key = filter === 'NONE' ? `${mode}` : `${mode}/${filter}`;
        stats.byKind.set(key, (stats.byKind.get(key) || 0) + 1);
        const bad = [];
        for (const f of ['buffer', 'byteLength', 'byteStride', 'count']) if (!isCount(e[f])) bad.push(`${f} ${JSON.stringify(e[f])} is missing or not a non-negative integer`);
        if (e.byteOffset !== undefined && !isCount(e.byteOffset)) bad.push(`byteOffset ${JSON.stringify(e.byteOffset)} is not a non-negative integer`);
        if (!kModes.includes(mode)) bad.push(`mode ${JSON.stringify(mode)} is not one of ${kModes.join(', ')}`);
        if (!kFilters.includes(filter)) bad.push(`filter ${JSON.stringify(filter)} is not one of ${kFilters.join(', ')}`);
        const stride = e.byteStride, count = e.count;
        if (isCount(stride) && isCount(count) && bv.byteLength !== stride * count) bad.push(`bufferView.byteLength ${bv.byteLength} != count ${count} * byteStride ${stride} (spec: "The parent bufferView.byteLength is equal to byteStride times count")`);
        if (bv.byteStride !== undefined && bv.byteStride !== stride) bad.push(`bufferView.byteStride ${bv.byteStride} != extension byteStride ${stride} (spec: "When parent bufferView has byteStride defined, it matches byteStride in the extension JSON")`);
        if (mode === 'ATTRIBUTES' && !(stride % 4 === 0 && stride <= 256 && stride > 0)) bad.push(`ATTRIBUTES with byteStride ${stride} (spec: "byteStride must be divisible by 4 and must be <= 256")`);
        if (mode === 'TRIANGLES' && count % 3 !== 0) bad.push(`TRIANGLES with count ${count} (spec: "count must be divisible by 3")`);
        if ((mode === 'TRIANGLES' || mode === 'INDICES') && stride !== 2 && stride !== 4) bad.push(`${mode} with byteStride ${stride} (spec: "byteStride must be equal to 2 or 4")`);
        if ((mode === 'TRIANGLES' || mode === 'INDICES') && filter !== 'NONE') bad.push(`${mode} with filter ${filter} (spec: "filter must be equal to NONE or omitted")`);
        if (filter === 'OCTAHEDRAL' && stride !== 4 && stride !== 8) bad.push(`OCTAHEDRAL with byteStride ${stride} (spec: 4 or 8)`);
        if (filter === 'QUATERNION' && stride !== 8) bad.push(`QUATERNION with byteStride ${stride} (spec: 8)`);
        if (filter === 'EXPONENTIAL' && stride % 4 !== 0) bad.push(`EXPONENTIAL with byteStride ${stride} (spec: divisible by 4)`);
        // parent buffer: a data-less fallback buffer large enough for the view
        const pb = buffers[bv.buffer];
        if (!pb) bad.push(`parent buffer ${bv.buffer} does not exist`);
        else if (!isFallback(pb)) bad.push(`parent buffers[${bv.buffer}] is not marked fallback (extensions.${kExt}.fallback: true)`);
        else fallbackEnd.set(bv.buffer, Math.max(fallbackEnd.get(bv.buffer), (bv.byteOffset || 0) + bv.byteLength));
        // source buffer: real data, range inside it
        const sb = buffers[e.buffer];
        let source = null;
        if (!sb) bad.push(`extension buffer ${e.buffer} does not exist`);
        else if (isFallback(sb)) bad.push(`extension buffer ${e.buffer} is a fallback buffer (spec: "No references to the buffer may come from ${kExt} extension JSON")`);
        else if (!doc.buffers[e.buffer]) bad.push(`extension buffer ${e.buffer} has no data`);
        else {
            const data = doc.buffers[e.buffer];
            const off = e.byteOffset || 0;
            if (off + e.byteLength > data.length || off + e.byteLength > (sb.byteLength ?? Infinity)) bad.push(`compressed range [${off}, ${off + e.byteLength}) lies outside buffers[${e.buffer}] (${data.length} bytes, byteLength ${sb.byteLength})`);
            else source = data.subarray(off, off + e.byteLength);
        }
        for (const b of bad) fail(w, b);
        if (bad.length || !source) return;
        stats.compressedBytes += source.length;
        stats.decodedBytes += bv.byteLength;
        if (source.length === 0 || source[0] !== kHeader[mode]) {
            fail(w, `${mode} stream header byte 0x${(source[0] ?? 0).toString(16)}, spec requires 0x${kHeader[mode].toString(16)}` +
                (mode === 'ATTRIBUTES' && (source[0] & 0xf0) === 0xa0 ? ` (vertex codec version ${source[0] & 15}; ${kExt} allows only version 0)` : ''));
            return;
        }
        const target = new Uint8Array(count * stride);
        try {
            decoder.decodeGltfBuffer(target, count, stride, source, mode, filter);
        } catch (err) {
            fail(w, `MeshoptDecoder.decodeGltfBuffer(${mode}${filter !== 'NONE' ? '/' + filter : ''}, count ${count}, stride ${stride}, ${source.length} bytes) failed: ${err.message}`);
            return;
        }
        doc.decoded.set(vi, target);
    });
    for (const [bi, end] of fallbackEnd) {
        const len = buffers[bi].byteLength;
        if (!(len >= end)) fail(`buffers[${bi}]`, `fallback buffer byteLength ${len} < ${end}, the end of its furthest view (spec: "The byteLength property of such a placeholder buffer MUST be sufficiently large to contain all uncompressed buffer views referencing it")`);
    }
    return stats;
}

// ---------------------------------------------------------------------------------------------
// 3. comparison with PLAIN

let compared = 0;
let rotated = 0; // triangles whose corners COMPRESSED stores rotated relative to PLAIN (allowed)
let permuted = 0; // primitives whose vertices COMPRESSED stores in another order (compared as triangles)

const layout = (x) => `${x.acc.type}/${x.acc.componentType}${x.acc.normalized ? ' normalized' : ''} x${x.acc.count}`;

function compareAccessors(where, what, cdoc, pdoc, ci, pi, allowLossy = false) {
    let a, b;
    try {
        a = readAccessor(cdoc, ci);
    } catch (e) {
        if (!(e instanceof CheckFailure)) throw e;
        return fail(where, `${what}: COMPRESSED ${e.message}`);
    }
    try {
        b = readAccessor(pdoc, pi);
    } catch (e) {
        if (!(e instanceof CheckFailure)) throw e;
        return fail(where, `${what}: PLAIN ${e.message}`);
    }
    ++compared;
    if (allowLossy && lossy && a.acc.componentType !== b.acc.componentType) {
        if (a.acc.count !== b.acc.count) fail(where, `${what}: COMPRESSED count ${a.acc.count} vs PLAIN ${b.acc.count}`);
        return;
    }
    if (layout(a) !== layout(b)) return fail(where, `${what}: COMPRESSED ${layout(a)} vs PLAIN ${layout(b)}`);
    if (!equalBytes(a.bytes, b.bytes)) fail(where, `${what} (accessors[${ci}] vs PLAIN accessors[${pi}]) differs: ${firstDifference(a, b)}`);
}

// Indices: TRIANGLES compared triangle by triangle up to rotation (the TRIANGLES codec may rotate a
// triangle's corners, never flip it); other modes exactly. Component types may differ.
function compareIndices(where, cdoc, pdoc, cprim, pprim) {
    if ((cprim.indices === undefined) !== (pprim.indices === undefined)) return fail(where, `indices only in ${cprim.indices !== undefined ? 'COMPRESSED' : 'PLAIN'}`);
    if (cprim.indices === undefined) return;
    let a, b;
    try {
        a = readAccessor(cdoc, cprim.indices);
        b = readAccessor(pdoc, pprim.indices);
    } catch (e) {
        if (!(e instanceof CheckFailure)) throw e;
        return fail(where, `indices: ${e.message}`);
    }
    ++compared;
    const x = a.values, y = b.values;
    if (a.acc.type !== 'SCALAR' || x.length !== y.length) return fail(where, `indices: COMPRESSED ${layout(a)} vs PLAIN ${layout(b)}`);
    const mode = cprim.mode ?? 4;
    if (mode !== 4) {
        for (let i = 0; i < x.length; ++i) if (x[i] !== y[i]) return fail(where, `indices differ at ${i}: ${x[i]} vs PLAIN ${y[i]}`);
        return;
    }
    if (x.length % 3) return fail(where, `TRIANGLES indices count ${x.length} is not a multiple of 3`);
    let bad = 0, first = -1, flipped = 0;
    for (let t = 0; t < x.length; t += 3) {
        const p0 = y[t], p1 = y[t + 1], p2 = y[t + 2];
        const c0 = x[t], c1 = x[t + 1], c2 = x[t + 2];
        const exact = c0 === p0 && c1 === p1 && c2 === p2;
        const same = exact || (c0 === p1 && c1 === p2 && c2 === p0) || (c0 === p2 && c1 === p0 && c2 === p1);
        if (same && !exact) ++rotated;
        if (!same) {
            ++bad;
            if (first < 0) first = t / 3;
            if ((c0 === p0 && c1 === p2 && c2 === p1) || (c0 === p1 && c1 === p0 && c2 === p2) || (c0 === p2 && c1 === p1 && c2 === p0)) ++flipped;
        }
    }
    if (bad) {
        const f = 3 * first;
        fail(where, `${bad} of ${x.length / 3} triangles differ from PLAIN's (up to rotation)${flipped ? `, ${flipped} of them with flipped winding` : ''}; ` +
            `first: triangle ${first} (${x[f]}, ${x[f + 1]}, ${x[f + 2]}) vs PLAIN (${y[f]}, ${y[f + 1]}, ${y[f + 2]})`);
    }
}

function compareTargets(where, cdoc, pdoc, cprim, pprim) {
    const ct = cprim.targets || [], pt = pprim.targets || [];
    if (ct.length !== pt.length) return fail(where, `${ct.length} morph targets vs PLAIN ${pt.length}`);
    ct.forEach((t, ti) => {
        for (const sem of new Set([...Object.keys(t), ...Object.keys(pt[ti])])) {
            if (!(sem in t) || !(sem in pt[ti])) fail(where, `target ${ti} ${sem} only in ${sem in t ? 'COMPRESSED' : 'PLAIN'}`);
            else compareAccessors(where, `target ${ti} ${sem}`, cdoc, pdoc, t[sem], pt[ti][sem], true);
        }
    });
}

// gltf-lod puts each triangle primitive's vertices in vertex-cache / first-use order before
// encoding (LOD0 keeps its input order otherwise), so COMPRESSED may hold PLAIN's vertices
// permuted, unused ones dropped, and the triangles reordered. Then the primitive is compared as
// what it draws: the multiset of triangles, each corner the bytes of all its attributes and morph
// targets (rotation allowed, winding kept). Returns false when the layouts do not allow it.
// An unindexed PLAIN primitive counts as indexed 0, 1, 2, ... (gltf-lod indexes it, merging
// corners equal in every byte).
function triangleIndices(doc, prim) {
    if (prim.indices !== undefined) return readAccessor(doc, prim.indices).values;
    const n = readAccessor(doc, prim.attributes.POSITION).acc.count;
    return Uint32Array.from({length: n - (n % 3)}, (_, i) => i);
}

function samePrimitiveUpToOrder(where, cdoc, pdoc, cprim, pprim) {
    if ((cprim.mode ?? 4) !== 4 || cprim.indices === undefined || (pprim.indices === undefined && pprim.attributes?.POSITION === undefined)) return false;
    const streams = (doc, prim) => {
        const out = [];
        for (const sem of Object.keys(prim.attributes || {}).sort()) out.push([sem, prim.attributes[sem]]);
        (prim.targets || []).forEach((t, ti) => { for (const sem of Object.keys(t).sort()) out.push([`target${ti}/${sem}`, t[sem]]); });
        return out.map(([name, index]) => [name, readAccessor(doc, index)]);
    };
    const cs = streams(cdoc, cprim), ps = streams(pdoc, pprim);
    if (cs.length !== ps.length || cs.some(([n, a], i) => n !== ps[i][0] || layout(a).split(' x')[0] !== layout(ps[i][1]).split(' x')[0])) return false;
    const keys = (list) => {
        const n = list[0][1].acc.count;
        const out = new Array(n);
        for (let v = 0; v < n; ++v) {
            let k = '';
            for (const [, a] of list) {
                const size = a.bytes.length / a.acc.count;
                k += Buffer.from(a.bytes.buffer, a.bytes.byteOffset + v * size, size).toString('latin1');
            }
            out[v] = k;
        }
        return out;
    };
    const ck = keys(cs), pk = keys(ps);
    const tris = (doc, prim, k) => {
        const idx = triangleIndices(doc, prim);
        const out = [];
        for (let t = 0; t + 2 < idx.length; t += 3) {
            const r = [[idx[t], idx[t + 1], idx[t + 2]], [idx[t + 1], idx[t + 2], idx[t]], [idx[t + 2], idx[t], idx[t + 1]]]
                .map((c) => c.map((v) => k[v] ?? `<out of range ${v}>`).join('\u0001'));
            out.push(r.sort()[0]);
        }
        return out.sort();
    };
    const a = tris(cdoc, cprim, ck), b = tris(pdoc, pprim, pk);
    compared += cs.length + 1;
    if (!inOrder(cdoc, pdoc, cprim, pprim)) ++permuted;
    let differ = a.length !== b.length ? Math.abs(a.length - b.length) : 0;
    for (let i = 0; i < Math.min(a.length, b.length); ++i) if (a[i] !== b[i]) ++differ;
    if (differ) fail(where, `vertices reordered, and the triangles (as vertex data) differ from PLAIN's: ${differ} of ${b.length}`);
    if (ck.length > pk.length) fail(where, `COMPRESSED has ${ck.length} vertices, PLAIN ${pk.length}`);
    if (pprim.indices === undefined && new Set(ck).size !== ck.length) fail(where, 'PLAIN is unindexed, and COMPRESSED still has vertices equal in every byte');
    return true;
}

function inOrder(cdoc, pdoc, cprim, pprim) {
    const ca = cprim.attributes || {}, pa = pprim.attributes || {};
    for (const sem of Object.keys(pa)) {
        if (!(sem in ca)) return true;  // reported by the element-wise path
        const x = readAccessor(cdoc, ca[sem]), y = readAccessor(pdoc, pa[sem]);
        if (x.acc.count !== y.acc.count || (x.acc.componentType === y.acc.componentType && !equalBytes(x.bytes, y.bytes))) return false;
    }
    return true;
}

function comparePrimitive(where, cdoc, pdoc, cprim, pprim) {
    // Indexed triangles are compared as what they draw (vertex and triangle order may change:
    // meshoptimizer's vertex-cache order is not a fixed point, so a second pass can permute).
    // With --lossy, that holds for primitives whose attributes --quantize left as they were.
    const quantized = Object.keys(pprim.attributes || {}).some((sem) => sem in (cprim.attributes || {}) &&
        readAccessor(cdoc, cprim.attributes[sem]).acc.componentType !== readAccessor(pdoc, pprim.attributes[sem]).acc.componentType);
    if ((!lossy || !quantized) && samePrimitiveUpToOrder(where, cdoc, pdoc, cprim, pprim)) return;
    if (lossy && quantized && (cprim.mode ?? 4) === 4 && cprim.indices !== undefined) {
        // Quantized and reordered: only the shape of the data can be compared here (the C++
        // tests check the values against the lossless --meshopt output, which has the same order).
        const ci = readAccessor(cdoc, cprim.indices), pi = triangleIndices(pdoc, pprim);
        if (ci.acc.count !== pi.length) fail(where, `index count ${ci.acc.count} vs PLAIN ${pi.length}`);
        ++permuted;
        return;
    }
    const ca = cprim.attributes || {}, pa = pprim.attributes || {};
    for (const sem of new Set([...Object.keys(ca), ...Object.keys(pa)])) {
        if (!(sem in ca) || !(sem in pa)) fail(where, `attribute ${sem} only in ${sem in ca ? 'COMPRESSED' : 'PLAIN'}`);
        else compareAccessors(where, sem, cdoc, pdoc, ca[sem], pa[sem], true);
    }
    if ((cprim.mode ?? 4) !== (pprim.mode ?? 4)) fail(where, `mode ${cprim.mode ?? 4} vs PLAIN ${pprim.mode ?? 4}`);
    compareIndices(where, cdoc, pdoc, cprim, pprim);
    compareTargets(where, cdoc, pdoc, cprim, pprim);
}

function compareOptional(where, what, cdoc, pdoc, ci, pi) {
    if ((ci === undefined) !== (pi === undefined)) return fail(where, `${what} only in ${ci !== undefined ? 'COMPRESSED' : 'PLAIN'}`);
    if (ci !== undefined) compareAccessors(where, what, cdoc, pdoc, ci, pi);
}

// ---------------------------------------------------------------------------------------------

async function main() {
    const [cfile, pfile] = files;
    let cdoc, pdoc;
    try {
        cdoc = readGltf(cfile);
        pdoc = readGltf(pfile);
    } catch (e) {
        if (e instanceof Unreadable) { console.error(`meshopt_check.mjs: ${e.message}`); process.exit(2); }
        throw e;
    }
    const decoder = await loadMeshoptDecoder();
    await decoder.ready;
    const start = Date.now();

    // 1 + 2
    const stats = checkAndDecode(cdoc, decoder);
    const caccs = cdoc.json.accessors || [];
    let readable = 0;
    caccs.forEach((acc, i) => {
        try {
            const a = readAccessor(cdoc, i);
            ++readable;
            const view = acc.bufferView !== undefined ? (cdoc.json.bufferViews || [])[acc.bufferView] : undefined;
            const filter = view?.extensions?.EXT_meshopt_compression?.filter;
            // Filters are decoded with float math whose last-bit rounding differs between
            // meshoptimizer releases (the writer's 0.18 and this decoder): one unit of slack.
            if (!acc.sparse) minMaxCheck(`accessors[${i}]`, acc, a.values, a.n, filter && filter !== 'NONE' ? 1 : 0);
        } catch (e) {
            if (!(e instanceof CheckFailure)) throw e;
            fail(`accessors[${i}]`, e.message);
        }
    });

    // 3. meshes
    const cj = cdoc.json, pj = pdoc.json;
    const cm = cj.meshes || [], pm = pj.meshes || [];
    if (cm.length !== pm.length) fail('meshes', `COMPRESSED has ${cm.length} meshes, PLAIN ${pm.length}`);
    let prims = 0;
    for (let m = 0; m < Math.min(cm.length, pm.length); ++m) {
        const cps = cm[m].primitives || [], pps = pm[m].primitives || [];
        if (cps.length !== pps.length) fail(`mesh ${m}`, `${cps.length} primitives vs PLAIN ${pps.length}`);
        for (let i = 0; i < Math.min(cps.length, pps.length); ++i) {
            comparePrimitive(`mesh ${m}${cm[m].name ? ` "${cm[m].name}"` : ''} primitive ${i}`, cdoc, pdoc, cps[i], pps[i]);
            ++prims;
        }
    }
    // skins
    const cs = cj.skins || [], ps = pj.skins || [];
    if (cs.length !== ps.length) fail('skins', `COMPRESSED has ${cs.length} skins, PLAIN ${ps.length}`);
    for (let s = 0; s < Math.min(cs.length, ps.length); ++s) {
        const where = `skin ${s}`;
        if (JSON.stringify(cs[s].joints) !== JSON.stringify(ps[s].joints)) fail(where, 'joints differ from PLAIN');
        // --quantize folds the position dequantization of skinned meshes into the inverse bind
        // matrices: with --lossy only their count is compared (the C++ tests check the fold).
        if (lossy && cs[s].inverseBindMatrices !== undefined && ps[s].inverseBindMatrices !== undefined) {
            const x = readAccessor(cdoc, cs[s].inverseBindMatrices), y = readAccessor(pdoc, ps[s].inverseBindMatrices);
            if (x.acc.count !== y.acc.count || x.acc.type !== y.acc.type) fail(where, `inverseBindMatrices: COMPRESSED ${layout(x)} vs PLAIN ${layout(y)}`);
        } else {
            compareOptional(where, 'inverseBindMatrices', cdoc, pdoc, cs[s].inverseBindMatrices, ps[s].inverseBindMatrices);
        }
    }
    // animations
    const ca = cj.animations || [], pa = pj.animations || [];
    if (ca.length !== pa.length) fail('animations', `COMPRESSED has ${ca.length} animations, PLAIN ${pa.length}`);
    let samplers = 0;
    for (let a = 0; a < Math.min(ca.length, pa.length); ++a) {
        const csm = ca[a].samplers || [], psm = pa[a].samplers || [];
        if (csm.length !== psm.length) fail(`animation ${a}`, `${csm.length} samplers vs PLAIN ${psm.length}`);
        const chan = (x) => JSON.stringify((x.channels || []).map((c) => [c.sampler, c.target?.node, c.target?.path]));
        if (chan(ca[a]) !== chan(pa[a])) fail(`animation ${a}`, 'channels differ from PLAIN');
        for (let s = 0; s < Math.min(csm.length, psm.length); ++s) {
            const where = `animation ${a}${ca[a].name ? ` "${ca[a].name}"` : ''} sampler ${s}`;
            if ((csm[s].interpolation ?? 'LINEAR') !== (psm[s].interpolation ?? 'LINEAR')) fail(where, `interpolation ${csm[s].interpolation} vs PLAIN ${psm[s].interpolation}`);
            compareAccessors(where, 'input', cdoc, pdoc, csm[s].input, psm[s].input);
            compareAccessors(where, 'output', cdoc, pdoc, csm[s].output, psm[s].output, true);  // --quantize: rotations as shorts
            ++samplers;
        }
    }
    // EXT_mesh_gpu_instancing (node order is the same in both files)
    const cn = cj.nodes || [], pn = pj.nodes || [];
    if (cn.length === pn.length) {
        cn.forEach((node, i) => {
            const x = node.extensions?.EXT_mesh_gpu_instancing?.attributes || {};
            const y = pn[i].extensions?.EXT_mesh_gpu_instancing?.attributes || {};
            for (const sem of new Set([...Object.keys(x), ...Object.keys(y)])) compareOptional(`node ${i} EXT_mesh_gpu_instancing`, sem, cdoc, pdoc, x[sem], y[sem]);
        });
    } else fail('nodes', `COMPRESSED has ${cn.length} nodes, PLAIN ${pn.length}`);

    const secs = ((Date.now() - start) / 1000).toFixed(2);
    if (failures.length) {
        console.log(`meshopt_check: ${failures.length} failure(s) in ${cfile} vs ${pfile} (${secs} s)`);
        process.exit(1);
    }
    const kinds = [...stats.byKind].sort().map(([k, v]) => `${v} ${k}`).join(', ') || 'none';
    const ratio = stats.decodedBytes ? ` (${(100 * stats.compressedBytes / stats.decodedBytes).toFixed(1)}%)` : '';
    console.log(`meshopt_check: OK ${cfile} vs ${pfile}: ${stats.views} compressed views (${kinds}), ` +
        `${stats.compressedBytes} bytes decoded to ${stats.decodedBytes}${ratio}; ${readable} accessors read, ` +
        `${compared} accessors compared (${prims} primitives, ${cs.length} skins, ${samplers} animation samplers; ${rotated} triangles rotated, ${permuted} primitives with reordered vertices compared as triangles` +
        `${minMaxSlack ? `; ${minMaxSlack} filtered min/max one unit off this decoder's rounding` : ''})` +
        `${lossy ? ', --lossy' : ''} (${secs} s)`);
}

await main();
