// What the Node.js test tools share (validate.mjs, draco_check.mjs, meshopt_check.mjs): finding
// their npm modules, and a small glTF reader (.glb/.gltf, buffers, raw accessor elements) of their
// own, so that the checks share no code with gltf-lod.
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';

// ---------------------------------------------------------------------------------------------
// npm modules

// The folders an npm module is searched from, in order: $GLTF_VALIDATOR_DIR, the --modules
// folders, the folder of the tools (tests/, for `npm install --prefix tests`), the working
// directory; each as an npm prefix (holding node_modules/) and as a node_modules folder itself.
// Yields { root, req }: a require() rooted at root (it looks in root/node_modules and its parents).
export function* moduleRequires(moduleDirs) {
    const candidates = [];
    if (process.env.GLTF_VALIDATOR_DIR) candidates.push(process.env.GLTF_VALIDATOR_DIR);
    candidates.push(...moduleDirs);
    candidates.push(path.dirname(fileURLToPath(import.meta.url)));
    candidates.push(process.cwd());
    for (const dir of candidates)
        for (const root of [dir, path.dirname(dir)])
            yield { root, req: createRequire(path.join(path.resolve(root), 'gltf-lod-tools-resolver.js')) };
}

// Prints where `module` was looked for and how to install it, and exits 3 (the tools' "not found").
export function moduleNotFound(tool, module, tried, install) {
    console.error(`${tool}: ${module} not found (looked from: ${[...new Set(tried)].join(', ')}); ` +
        `run npm install --prefix DIR ${install} and set GLTF_VALIDATOR_DIR=DIR or pass --modules DIR`);
    process.exit(3);
}

// ---------------------------------------------------------------------------------------------
// glTF reading

export class Unreadable extends Error {}   // file-level problem: exit 2
export class CheckFailure extends Error {} // malformed object met during a check: counts as a failure

// Check failures, printed as they come.
export const failures = [];
export function fail(where, message) {
    failures.push(`${where}: ${message}`);
    console.log(`FAIL ${where}: ${message}`);
}

export function parseDataUri(uri) {
    const m = /^data:[^,]*?(;base64)?,(.*)$/s.exec(uri);
    if (!m) throw new Unreadable(`bad data URI ${uri.slice(0, 40)}...`);
    return m[1] ? Buffer.from(m[2], 'base64') : Buffer.from(decodeURIComponent(m[2]), 'latin1');
}

// Returns { file, json, glbBin, buffers: [Uint8Array | null], decoded: Map, compressed } for a .glb
// or .gltf; external buffers are resolved relative to the file. Options:
//   skipBuffer(b)  buffers never loaded (meshopt fallback buffers): null;
//   lenient        a buffer without uri that is not the GLB BIN chunk is null, not unreadable;
//   compressed(bv) bufferViews whose bytes come from doc.decoded (index -> Uint8Array) instead.
export function readGltf(file, { skipBuffer = () => false, lenient = false, compressed = () => false } = {}) {
    let bytes;
    try {
        bytes = fs.readFileSync(file);
    } catch (e) {
        throw new Unreadable(`${file}: cannot read: ${e.message}`);
    }
    let json;
    let bin = null;
    if (bytes.length >= 12 && bytes.readUInt32LE(0) === 0x46546c67) { // 'glTF'
        if (bytes.readUInt32LE(4) !== 2) throw new Unreadable(`${file}: GLB version ${bytes.readUInt32LE(4)}`);
        const total = Math.min(bytes.readUInt32LE(8), bytes.length);
        for (let off = 12; off + 8 <= total;) {
            const len = bytes.readUInt32LE(off);
            const type = bytes.readUInt32LE(off + 4);
            const chunk = bytes.subarray(off + 8, off + 8 + len);
            if (chunk.length !== len) throw new Unreadable(`${file}: truncated GLB chunk at ${off}`);
            if (type === 0x4e4f534a && json === undefined) json = chunk.toString('utf8');   // 'JSON'
            else if (type === 0x004e4942 && bin === null) bin = new Uint8Array(chunk);      // 'BIN\0'
            off += 8 + len;
        }
        if (json === undefined) throw new Unreadable(`${file}: GLB without JSON chunk`);
    } else {
        json = bytes.toString('utf8');
    }
    try {
        json = JSON.parse(json);
    } catch (e) {
        throw new Unreadable(`${file}: bad JSON: ${e.message}`);
    }
    const buffers = (json.buffers || []).map((b, i) => {
        if (skipBuffer(b)) return null;
        if (b.uri === undefined) {
            if (i === 0 && bin) return bin;
            if (lenient) return null;
            throw new Unreadable(`${file}: buffers[${i}] has no uri and no GLB BIN chunk`);
        }
        if (b.uri.startsWith('data:')) return new Uint8Array(parseDataUri(b.uri));
        const p = path.resolve(path.dirname(file), decodeURIComponent(b.uri));
        try {
            return new Uint8Array(fs.readFileSync(p));
        } catch (e) {
            throw new Unreadable(`${file}: buffers[${i}] (${b.uri}): ${e.message}`);
        }
    });
    return { file, json, glbBin: bin, buffers, decoded: new Map(), compressed };
}

// Bytes of bufferView `index`: the decoded data for a compressed view, else the buffer range.
export function bufferViewBytes(doc, index) {
    const bv = (doc.json.bufferViews || [])[index];
    if (!bv) throw new CheckFailure(`bufferViews[${index}] does not exist`);
    if (doc.compressed(bv)) {
        const d = doc.decoded.get(index);
        if (!d) throw new CheckFailure(`bufferViews[${index}] (compressed) could not be decoded`);
        return { bv, bytes: d };
    }
    const buf = doc.buffers[bv.buffer];
    const start = bv.byteOffset || 0;
    if (!buf) throw new CheckFailure(`bufferViews[${index}] uses buffers[${bv.buffer}], which has no data`);
    if (start + bv.byteLength > buf.length) throw new CheckFailure(`bufferViews[${index}] is outside its buffer`);
    return { bv, bytes: buf.subarray(start, start + bv.byteLength) };
}

export const kComponents = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };
export const kTypedArray = { 5120: Int8Array, 5121: Uint8Array, 5122: Int16Array, 5123: Uint16Array, 5125: Uint32Array, 5126: Float32Array };

// Copies `count` elements of `elemSize` bytes from `bytes` (at `offset`, every `stride` bytes) into a
// tightly packed array, so that differently laid out accessors can be compared byte for byte.
export function gather(bytes, offset, stride, count, elemSize, what) {
    if (count > 0 && offset + stride * (count - 1) + elemSize > bytes.length) throw new CheckFailure(`${what} reads past its bufferView`);
    const out = new Uint8Array(count * elemSize);
    if (stride === elemSize) out.set(bytes.subarray(offset, offset + count * elemSize));
    else for (let i = 0; i < count; ++i) out.set(bytes.subarray(offset + i * stride, offset + i * stride + elemSize), i * elemSize);
    return out;
}

// Decodes accessor `index` into { acc, index, n, values: TypedArray of count*n, bytes: Uint8Array
// view of values }. Stored integers are kept as they are (normalized is not applied: gltf-lod must
// keep them bit-exact). Applies sparse substitution. (Matrix column padding for 1- and 2-byte
// MAT2/MAT3 is not handled: gltf-lod writes only float matrices.)
export function readAccessor(doc, index) {
    const acc = (doc.json.accessors || [])[index];
    const what = `accessors[${index}]`;
    if (!acc) throw new CheckFailure(`${what} does not exist`);
    const n = kComponents[acc.type];
    const T = kTypedArray[acc.componentType];
    if (!n || !T) throw new CheckFailure(`${what}: bad type ${acc.type}/${acc.componentType}`);
    const elemSize = n * T.BYTES_PER_ELEMENT;
    let bytes;
    if (acc.bufferView !== undefined) {
        const { bv, bytes: view } = bufferViewBytes(doc, acc.bufferView);
        bytes = gather(view, acc.byteOffset || 0, bv.byteStride || elemSize, acc.count, elemSize, what);
    } else {
        bytes = new Uint8Array(acc.count * elemSize); // zeros, unless sparse says otherwise
    }
    const values = new T(bytes.buffer, 0, acc.count * n);
    if (acc.sparse) {
        const s = acc.sparse;
        const IT = kTypedArray[s.indices.componentType];
        if (!IT) throw new CheckFailure(`${what}: bad sparse index componentType ${s.indices.componentType}`);
        const ib = bufferViewBytes(doc, s.indices.bufferView).bytes;
        const idx = new IT(gather(ib, s.indices.byteOffset || 0, IT.BYTES_PER_ELEMENT, s.count, IT.BYTES_PER_ELEMENT, `${what} sparse indices`).buffer);
        const vb = bufferViewBytes(doc, s.values.bufferView).bytes;
        const sv = new T(gather(vb, s.values.byteOffset || 0, elemSize, s.count, elemSize, `${what} sparse values`).buffer);
        for (let k = 0; k < s.count; ++k) {
            if (idx[k] >= acc.count) throw new CheckFailure(`${what}: sparse index ${idx[k]} >= count`);
            for (let c = 0; c < n; ++c) values[idx[k] * n + c] = sv[k * n + c];
        }
    }
    return { acc, index, n, values, bytes };
}

export function equalBytes(a, b) {
    if (a.length !== b.length) return false;
    return Buffer.compare(Buffer.from(a.buffer, a.byteOffset, a.length), Buffer.from(b.buffer, b.byteOffset, b.length)) === 0;
}

export const fmt = (x) => (Number.isInteger(x) ? String(x) : x.toPrecision(9));
export const fmtVec = (arr, e, n) => `(${Array.from(arr.subarray(e * n, e * n + n), fmt).join(', ')})`;
