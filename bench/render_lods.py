#!/usr/bin/python3
"""Renders every MSFT_lod level of a gltf-lod output side by side, as a client would show them.

Usage: /usr/bin/python3 bench/render_lods.py IN.glb|IN.gltf OUT.png [--size 320] [--views front,side,...]
           [--wire] [--yaw DEG --pitch DEG] [--columns N] [--ss 2] [--cull] [--fov 30] [--title TEXT]
           [--zoom F --pan=DX,DY]
Needs only python3 and numpy (Debian python3-numpy); PNG textures are decoded here with zlib.

What it draws. The scene's node hierarchy with node transforms (TRS or matrix), skins (rest pose),
default morph weights and EXT_mesh_gpu_instancing. Every node with extensions.MSFT_lod is a chain
[node, ids...]; column k shows every chain at its level k (a chain with fewer levels shows its last
one; the label says how many chains are short), so column 0 is the original scene. The LOD node
replaces the LOD0 node: its own transform and children, below LOD0's parent. Each column is
labelled with the triangles drawn (instances and nodes sharing a mesh each count).

Shading: per-pixel interpolated NORMAL (face normals when absent), Lambert plus ambient from one
light fixed to the camera (upper left), two-sided (back faces get the flipped normal; --cull culls
them for materials that are not doubleSided). Colour: baseColorFactor x COLOR_0 x baseColorTexture
(PNG only; perspective-correct TEXCOORD_n per texCoord, KHR_texture_transform, sampler wrap and
filter, mipmaps), alphaMode MASK and BLEND, KHR_materials_unlit. JPEG/KTX2/WebP or missing images
fall back to the factor, with a note on stderr. Lighting in linear space, sRGB output,
supersampled (--ss) and box filtered.

Reads .glb and .gltf with external .bin files and data: URIs, several buffers, float and
normalized or plain integer accessors (KHR_mesh_quantization), byteStride/byteOffset, sparse
accessors, uint8/16/32 or no indices, triangle lists, strips and fans. Draco- or meshopt-compressed
primitives are read only when their uncompressed fallback data is present (--draco-fallback).

Views (camera position, looking at the bounding box centre, +Y up, glTF's front is +Z): front
(+Z), back (-Z), right or side (+X), left (-X), top, bottom, 3q (yaw 35, pitch 20), 3q-back,
or YAW:PITCH in degrees; VIEW+wire overlays the wireframe (hidden lines removed) on that row,
--wire on every row. --yaw/--pitch add one such view. Each view is a row; every row's camera fits
all columns, so columns of a row are directly comparable; --zoom and --pan=DX,DY look closer.
"""
import argparse, base64, json, math, os, struct, sys, time, urllib.parse, zlib
import numpy as np

PROG = 'render_lods'


def note(msg):
    print(PROG + ': ' + msg, file=sys.stderr)


# --------------------------------------------------------------------------------------------
# PNG
# --------------------------------------------------------------------------------------------

_ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]


def _unfilter(ft, F, bpp):
    """Reverses PNG row filters. ft: (H,) filter types, F: (H, R) filtered bytes; bytes of one
    pixel are bpp apart. Rows with only None/Sub/Up filters go row by row (vectorized along the
    row); Average and Paeth depend on the left neighbour, so then the image is swept along
    anti-diagonals of pixels, vectorized over rows."""
    H, R = F.shape
    if np.any(ft > 4):
        raise ValueError('bad PNG filter type')
    U = R // bpp
    if not np.any(ft >= 3):
        out = np.empty((H, R), np.uint8)
        prev = np.zeros(R, np.uint8)
        for r in range(H):
            x, t = F[r], ft[r]
            if t == 0:
                cur = x
            elif t == 1:
                cur = np.cumsum(x.reshape(U, bpp), axis=0, dtype=np.uint8).reshape(R)
            else:
                cur = x + prev
            out[r] = cur
            prev = cur
        return out
    F3 = F.reshape(H, U, bpp).astype(np.int16)
    out = np.zeros((H + 1, U + 1, bpp), np.int16)
    ft = ft.astype(np.int16)
    for d in range(H + U - 1):
        r = np.arange(max(0, d - U + 1), min(H - 1, d) + 1)
        i = d - r
        a = out[r + 1, i]
        b = out[r, i + 1]
        c = out[r, i]
        t = ft[r][:, None]
        p = a + b - c
        pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
        paeth = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
        pred = np.where(t == 1, a, np.where(t == 2, b, np.where(t == 3, (a + b) >> 1, np.where(t == 4, paeth, 0))))
        out[r + 1, i + 1] = (F3[r, i] + pred) & 255
    return out[1:, 1:].reshape(H, R).astype(np.uint8)


def png_decode(data):
    """PNG bytes -> (H, W, 4) uint8 RGBA. All colour types, bit depths and Adam7 interlacing."""
    if data[:8] != b'\x89PNG\r\n\x1a\n':
        raise ValueError('not a PNG')
    pos, idat, plte, trns, hdr = 8, [], None, None, None
    while pos + 8 <= len(data):
        ln, typ = struct.unpack_from('>I4s', data, pos)
        body = data[pos + 8:pos + 8 + ln]
        pos += 12 + ln
        if typ == b'IHDR':
            hdr = struct.unpack('>IIBBBBB', body)
        elif typ == b'PLTE':
            plte = np.frombuffer(body, np.uint8).reshape(-1, 3)
        elif typ == b'tRNS':
            trns = body
        elif typ == b'IDAT':
            idat.append(body)
        elif typ == b'IEND':
            break
    if hdr is None:
        raise ValueError('PNG without IHDR')
    w, h, bd, ct, _, _, il = hdr
    ch = {0: 1, 2: 3, 3: 1, 4: 2, 6: 4}[ct]
    bits = ch * bd
    bpp = max(1, bits // 8)
    raw = zlib.decompress(b''.join(idat))
    samples = np.zeros((h, w, ch), np.uint16)
    off = 0
    for (x0, y0, dx, dy) in (_ADAM7 if il else [(0, 0, 1, 1)]):
        pw, ph = (w - x0 + dx - 1) // dx, (h - y0 + dy - 1) // dy
        if pw <= 0 or ph <= 0:
            continue
        rb = (pw * bits + 7) // 8
        block = np.frombuffer(raw, np.uint8, count=ph * (rb + 1), offset=off).reshape(ph, rb + 1)
        off += ph * (rb + 1)
        rows = _unfilter(block[:, 0], block[:, 1:], bpp)
        if bd == 16:
            s = rows.reshape(ph, pw, ch, 2).astype(np.uint16)
            s = (s[..., 0] << 8) | s[..., 1]
        elif bd == 8:
            s = rows.reshape(ph, pw, ch)
        else:
            bitsarr = np.unpackbits(rows, axis=1)[:, :pw * bd].reshape(ph, pw, bd)
            s = (bitsarr * (1 << np.arange(bd - 1, -1, -1))).sum(2).reshape(ph, pw, 1)
        samples[y0::dy, x0::dx] = s
    out = np.empty((h, w, 4), np.uint8)
    if ct == 3:
        idx = samples[..., 0]
        out[..., :3] = plte[np.minimum(idx, len(plte) - 1)]
        alpha = np.full(256, 255, np.uint8)
        if trns:
            alpha[:len(trns)] = np.frombuffer(trns, np.uint8)
        out[..., 3] = alpha[np.minimum(idx, 255)]
        return out
    maxv = (1 << bd) - 1
    s8 = (samples.astype(np.uint32) * 255 // maxv).astype(np.uint8)
    if ct in (0, 4):
        out[..., :3] = s8[..., :1]
    else:
        out[..., :3] = s8[..., :3]
    if ct in (4, 6):
        out[..., 3] = s8[..., -1]
    else:
        out[..., 3] = 255
        if trns:  # a single transparent colour key
            key = np.frombuffer(trns, '>u2')[:3 if ct == 2 else 1]
            out[..., 3] = np.where(np.all(samples[..., :len(key)] == key, axis=2), 0, 255)
    return out


def png_encode(path, rgb):
    """(H, W, 3) uint8 -> PNG file; per row the filter with the smallest sum of magnitudes."""
    h, w, _ = rgb.shape
    x = rgb.reshape(h, w * 3).astype(np.int16)
    a = np.zeros_like(x); a[:, 3:] = x[:, :-3]
    b = np.zeros_like(x); b[1:] = x[:-1]
    c = np.zeros_like(x); c[1:, 3:] = x[:-1, :-3]
    p = a + b - c
    pa, pb, pc = np.abs(p - a), np.abs(p - b), np.abs(p - c)
    paeth = np.where((pa <= pb) & (pa <= pc), a, np.where(pb <= pc, b, c))
    cands = np.stack([x, x - a, x - b, x - ((a + b) >> 1), x - paeth]) & 255
    score = np.abs(cands.astype(np.uint8).view(np.int8).astype(np.int32)).sum(2)
    best = score.argmin(0)
    rows = cands[best, np.arange(h)].astype(np.uint8)
    raw = np.concatenate([best.astype(np.uint8)[:, None], rows], axis=1).tobytes()

    def chunk(t, d):
        return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
                + chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))


# --------------------------------------------------------------------------------------------
# glTF reading
# --------------------------------------------------------------------------------------------

_COMP = {5120: 'i1', 5121: 'u1', 5122: 'i2', 5123: 'u2', 5125: 'u4', 5126: 'f4'}
_NCOMP = {'SCALAR': 1, 'VEC2': 2, 'VEC3': 3, 'VEC4': 4, 'MAT2': 4, 'MAT3': 9, 'MAT4': 16}
_NORM = {5120: 127.0, 5121: 255.0, 5122: 32767.0, 5123: 65535.0}


class RenderError(Exception):
    pass


def srgb_to_linear(c):
    c = np.asarray(c, np.float32)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(c):
    c = np.clip(c, 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055)


class Texture:
    """A decoded image (linear RGB, alpha) with its mip chain and sampler state."""

    def __init__(self, rgba8, sampler):
        lut = srgb_to_linear(np.arange(256) / 255.0)
        img = np.empty(rgba8.shape, np.float32)
        img[..., :3] = lut[rgba8[..., :3]]
        img[..., 3] = rgba8[..., 3] / 255.0
        self.levels = [img]
        minf = sampler.get('minFilter')
        self.mip = minf is None or minf in (9984, 9985, 9986, 9987)
        self.nearest = sampler.get('magFilter') == 9728
        self.wrap = (sampler.get('wrapS', 10497), sampler.get('wrapT', 10497))
        if self.mip:
            while max(img.shape[:2]) > 1:
                h, w = img.shape[:2]
                h2, w2 = max(1, h // 2), max(1, w // 2)
                img = img[:h2 * (h // h2), :w2 * (w // w2)].reshape(h2, h // h2, w2, w // w2, 4).mean((1, 3))
                self.levels.append(img.astype(np.float32))

    @staticmethod
    def _wrap(i, n, mode):
        if mode == 33071:  # CLAMP_TO_EDGE
            return np.clip(i, 0, n - 1)
        if mode == 33648:  # MIRRORED_REPEAT
            m = np.mod(i, 2 * n)
            return np.where(m < n, m, 2 * n - 1 - m)
        return np.mod(i, n)

    def sample(self, uv, lod):
        """uv (n, 2), lod (n,) log2 of texels per pixel at level 0 -> (n, 4)."""
        out = np.empty((len(uv), 4), np.float32)
        lev = np.zeros(len(uv), np.int64)
        if self.mip:
            lev = np.clip(np.round(np.nan_to_num(lod, nan=0.0, posinf=99, neginf=0)), 0, len(self.levels) - 1).astype(np.int64)
        for L in np.unique(lev):
            sel = np.nonzero(lev == L)[0]
            img = self.levels[L]
            h, w = img.shape[:2]
            u = uv[sel, 0] * w
            v = uv[sel, 1] * h
            if self.nearest and L == 0:
                xi = self._wrap(np.floor(u).astype(np.int64), w, self.wrap[0])
                yi = self._wrap(np.floor(v).astype(np.int64), h, self.wrap[1])
                out[sel] = img[yi, xi]
                continue
            u -= 0.5; v -= 0.5
            x0 = np.floor(u); y0 = np.floor(v)
            fx = (u - x0)[:, None].astype(np.float32); fy = (v - y0)[:, None].astype(np.float32)
            x0 = x0.astype(np.int64); y0 = y0.astype(np.int64)
            xa, xb = self._wrap(x0, w, self.wrap[0]), self._wrap(x0 + 1, w, self.wrap[0])
            ya, yb = self._wrap(y0, h, self.wrap[1]), self._wrap(y0 + 1, h, self.wrap[1])
            out[sel] = ((img[ya, xa] * (1 - fx) + img[ya, xb] * fx) * (1 - fy)
                        + (img[yb, xa] * (1 - fx) + img[yb, xb] * fx) * fy)
        return out


def _image_kind(b):
    if b[:8] == b'\x89PNG\r\n\x1a\n':
        return 'PNG'
    if b[:3] == b'\xff\xd8\xff':
        return 'JPEG'
    if b[:12] == b'\xabKTX 20\xbb\r\n\x1a\n':
        return 'KTX2'
    if b[:4] == b'RIFF' and b[8:12] == b'WEBP':
        return 'WebP'
    return 'unknown format'


class Doc:
    def __init__(self, path):
        self.path = path
        self.dir = os.path.dirname(os.path.abspath(path))
        data = open(path, 'rb').read()
        glb_bin = None
        if data[:4] == b'glTF':
            length = struct.unpack_from('<I', data, 8)[0]
            pos, js = 12, None
            while pos + 8 <= min(length, len(data)):
                cl, ct = struct.unpack_from('<II', data, pos)
                if ct == 0x4E4F534A:
                    js = json.loads(data[pos + 8:pos + 8 + cl])
                elif ct == 0x004E4942 and glb_bin is None:
                    glb_bin = data[pos + 8:pos + 8 + cl]
                pos += 8 + cl
            if js is None:
                raise RenderError(path + ': GLB without a JSON chunk')
        else:
            js = json.loads(data.decode('utf-8-sig'))
        self.js = js
        self.buffers = []
        for i, b in enumerate(js.get('buffers', [])):
            if 'uri' in b:
                try:
                    self.buffers.append(self._uri(b['uri']))
                except OSError as e:
                    raise RenderError('buffer %d: %s' % (i, e))
            elif i == 0 and glb_bin is not None:
                self.buffers.append(glb_bin)
            else:
                self.buffers.append(None)  # e.g. an EXT_meshopt_compression fallback buffer
        self._acc = {}
        self._tex = {}
        self._img = {}
        self._noted = set()

    def _uri(self, uri):
        if uri.startswith('data:'):
            head, _, payload = uri.partition(',')
            return base64.b64decode(payload) if head.endswith(';base64') else urllib.parse.unquote_to_bytes(payload)
        with open(os.path.join(self.dir, urllib.parse.unquote(uri)), 'rb') as f:
            return f.read()

    def _view(self, i):
        bv = self.js['bufferViews'][i]
        if 'EXT_meshopt_compression' in bv.get('extensions', {}) or 'KHR_meshopt_compression' in bv.get('extensions', {}):
            buf = self.buffers[bv['buffer']]
            if buf is None:
                raise RenderError('bufferView %d is meshopt-compressed without fallback data; render an output '
                                  'written without --meshopt' % i)
        buf = self.buffers[bv['buffer']]
        if buf is None:
            raise RenderError('bufferView %d: buffer %d has no data' % (i, bv['buffer']))
        return bv, buf

    def accessor(self, i, ints=False):
        """Accessor i as float64 (count, ncomp), normalized integers mapped to [-1, 1]/[0, 1];
        with ints=True the raw integer values."""
        key = (i, ints)
        if key in self._acc:
            return self._acc[key]
        a = self.js['accessors'][i]
        ct, n, count = a['componentType'], _NCOMP[a['type']], a['count']
        dt = np.dtype('<' + _COMP[ct])
        if 'bufferView' in a:
            bv, buf = self._view(a['bufferView'])
            stride = bv.get('byteStride') or dt.itemsize * n
            start = bv.get('byteOffset', 0) + a.get('byteOffset', 0)
            if count and start + stride * (count - 1) + dt.itemsize * n > len(buf):
                raise RenderError('accessor %d runs past the end of its buffer' % i)
            out = np.ndarray((count, n), dt, buffer=buf, offset=start, strides=(stride, dt.itemsize)).copy()
        else:
            out = np.zeros((count, n), dt)
        sp = a.get('sparse')
        if sp:
            si = sp['indices']; sv = sp['values']
            bv, buf = self._view(si['bufferView'])
            idt = np.dtype('<' + _COMP[si['componentType']])
            idx = np.frombuffer(buf, idt, sp['count'], bv.get('byteOffset', 0) + si.get('byteOffset', 0))
            bv, buf = self._view(sv['bufferView'])
            vals = np.frombuffer(buf, dt, sp['count'] * n, bv.get('byteOffset', 0) + sv.get('byteOffset', 0))
            out[idx.astype(np.int64)] = vals.reshape(-1, n)
        if ints:
            res = out.astype(np.int64)
        else:
            res = out.astype(np.float64)
            if a.get('normalized') and ct in _NORM:
                res = np.maximum(res / _NORM[ct], -1.0)
        self._acc[key] = res
        return res

    def note_once(self, key, msg):
        if key not in self._noted:
            self._noted.add(key)
            note(msg)

    def texture(self, ti):
        """Texture index -> Texture, or None (with a note) when it cannot be shown. Images are
        decoded once; textures sharing an image and a sampler share the Texture."""
        js = self.js
        tex = js['textures'][ti]
        src = tex.get('source')
        if src is None:
            exts = ', '.join(tex.get('extensions', {})) or 'no source'
            self.note_once(('tex', ti), 'texture %d has only %s (no PNG/JPEG source); using baseColorFactor' % (ti, exts))
            return None
        key = (src, tex.get('sampler'))
        if key in self._tex:
            return self._tex[key]
        if src not in self._img:
            self._img[src] = self._decode(src)
        rgba = self._img[src]
        res = None
        if rgba is not None:
            res = Texture(rgba, js['samplers'][tex['sampler']] if 'sampler' in tex else {})
        self._tex[key] = res
        return res

    def _decode(self, src):
        im = self.js['images'][src]
        uri = im.get('uri', '')
        name = (uri[:60] if not uri.startswith('data:') else 'data: URI') or im.get('name') or 'bufferView %s' % im.get('bufferView')
        try:
            if 'uri' in im:
                data = self._uri(uri)
            else:
                bv, buf = self._view(im['bufferView'])
                data = buf[bv.get('byteOffset', 0):bv.get('byteOffset', 0) + bv['byteLength']]
            kind = _image_kind(data)
            if kind != 'PNG':
                note('image %d (%s) is %s, not decoded; using baseColorFactor' % (src, name, kind))
                return None
            t0 = time.time()
            rgba = png_decode(data)
            note('decoded image %d (%s, %dx%d) in %.2f s' % (src, name, rgba.shape[1], rgba.shape[0], time.time() - t0))
            return rgba
        except (OSError, RenderError) as e:
            note('image %d (%s) missing (%s); using baseColorFactor' % (src, name, e))
        except (ValueError, KeyError, zlib.error, IndexError, struct.error) as e:
            note('image %d (%s) could not be decoded (%s); using baseColorFactor' % (src, name, e))
        return None


def quat_matrix(q):
    """(n, 4) xyzw quaternions -> (n, 3, 3)."""
    q = np.asarray(q, np.float64).reshape(-1, 4)
    q = q / np.maximum(np.linalg.norm(q, axis=1, keepdims=True), 1e-30)
    x, y, z, w = q.T
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], 1)


def trs_matrix(t, r, s):
    """(n,3), (n,4), (n,3) -> (n, 4, 4)."""
    t = np.asarray(t, np.float64).reshape(-1, 3); s = np.asarray(s, np.float64).reshape(-1, 3)
    n = max(len(t), len(s), len(np.asarray(r).reshape(-1, 4)))
    m = np.zeros((n, 4, 4))
    m[:, :3, :3] = quat_matrix(r) * s[:, None, :]
    m[:, :3, 3] = t
    m[:, 3, 3] = 1
    return m


def node_local(nd):
    if 'matrix' in nd:
        return np.array(nd['matrix'], np.float64).reshape(4, 4).T
    return trs_matrix(nd.get('translation', [0, 0, 0]), nd.get('rotation', [0, 0, 0, 1]), nd.get('scale', [1, 1, 1]))[0]


def normal_matrix(m3):
    """Cofactor matrix of (..., 3, 3): the inverse transpose up to a positive factor."""
    a, b, c = m3[..., :, 0], m3[..., :, 1], m3[..., :, 2]
    cof = np.stack([np.cross(b, c), np.cross(c, a), np.cross(a, b)], -1)
    det = np.einsum('...i,...i->...', a, np.cross(b, c))
    return cof * np.where(det < 0, -1.0, 1.0)[..., None, None]


def _unit(v):
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    return v / np.where(n > 1e-30, n, 1.0)


class Material:
    def __init__(self, doc, m):
        pbr = m.get('pbrMetallicRoughness', {})
        self.name = m.get('name', '')
        self.factor = np.array(pbr.get('baseColorFactor', [1, 1, 1, 1]), np.float32)
        self.mode = m.get('alphaMode', 'OPAQUE')
        self.cutoff = m.get('alphaCutoff', 0.5)
        self.double = bool(m.get('doubleSided', False))
        ext = m.get('extensions', {})
        self.unlit = 'KHR_materials_unlit' in ext
        trans = ext.get('KHR_materials_transmission', {}).get('transmissionFactor', 0.0)
        if trans > 0 and self.mode == 'OPAQUE':  # glass: shown as see-through, no refraction
            self.mode = 'BLEND'
            self.factor = self.factor * np.array([1, 1, 1, 1 - 0.8 * trans], np.float32)
        # emission from the factor alone (an emissive texture is not decoded, so it is left out)
        self.emissive = np.zeros(3, np.float32)
        if 'emissiveTexture' not in m:
            strength = ext.get('KHR_materials_emissive_strength', {}).get('emissiveStrength', 1.0)
            self.emissive = np.array(m.get('emissiveFactor', [0, 0, 0]), np.float32) * strength
        self.tex = None
        self.texcoord = 0
        self.xform = None
        bct = pbr.get('baseColorTexture')
        if bct is not None:
            self.tex = doc.texture(bct['index'])
            self.texcoord = bct.get('texCoord', 0)
            tt = bct.get('extensions', {}).get('KHR_texture_transform')
            if tt:
                self.texcoord = tt.get('texCoord', self.texcoord)
                o = tt.get('offset', [0, 0]); r = tt.get('rotation', 0.0); s = tt.get('scale', [1, 1])
                cr, sr = math.cos(r), math.sin(r)
                T = np.array([[1, 0, o[0]], [0, 1, o[1]], [0, 0, 1]])
                R = np.array([[cr, -sr, 0], [sr, cr, 0], [0, 0, 1]])  # the extension's GLSL, column-major
                S = np.array([[s[0], 0, 0], [0, s[1], 0], [0, 0, 1]])
                self.xform = T @ R @ S


# --------------------------------------------------------------------------------------------
# Scene assembly: one triangle soup (corner arrays) per column
# --------------------------------------------------------------------------------------------

def _triangles(mode, idx):
    if mode == 4:
        n = len(idx) // 3 * 3
        return idx[:n].reshape(-1, 3)
    if mode == 5:  # strip, alternate winding
        if len(idx) < 3:
            return np.zeros((0, 3), np.int64)
        k = np.arange(len(idx) - 2)
        t = np.stack([idx[k], idx[k + 1], idx[k + 2]], 1)
        odd = (k % 2) == 1
        t[odd] = t[odd][:, [1, 0, 2]]
        return t
    if mode == 6:  # fan
        if len(idx) < 3:
            return np.zeros((0, 3), np.int64)
        k = np.arange(1, len(idx) - 1)
        return np.stack([np.full(len(k), idx[0]), idx[k], idx[k + 1]], 1)
    return None


class Scene:
    def __init__(self, doc, cull=False):
        self.doc = doc
        js = doc.js
        self.nodes = js.get('nodes', [])
        self.materials = [Material(doc, m) for m in js.get('materials', [])] + [Material(doc, {})]
        self.cull = cull
        parent = {}
        for i, nd in enumerate(self.nodes):
            for c in nd.get('children', []):
                parent[c] = i
        self.parent = parent
        self._world = {}
        self._prims = {}
        lod_nodes = set()
        for nd in self.nodes:
            lod_nodes.update(nd.get('extensions', {}).get('MSFT_lod', {}).get('ids', []))
        scenes = js.get('scenes', [])
        if scenes:
            self.roots = scenes[js.get('scene', 0)].get('nodes', [])
        else:
            self.roots = [i for i in range(len(self.nodes)) if i not in parent and i not in lod_nodes]
        self.chains = []
        seen = set()

        def collect(i):
            if i in seen:
                return
            seen.add(i)
            ids = self.nodes[i].get('extensions', {}).get('MSFT_lod', {}).get('ids')
            if ids:
                self.chains.append([i] + list(ids))
            for c in self.nodes[i].get('children', []):
                collect(c)
        for r in self.roots:
            collect(r)
        self.levels = max([len(c) for c in self.chains] or [1])

    def world(self, i):
        """World matrix of node i in the static hierarchy (for skin joints)."""
        if i not in self._world:
            m = node_local(self.nodes[i])
            if i in self.parent:
                m = self.world(self.parent[i]) @ m
            self._world[i] = m
        return self._world[i]

    def _prim(self, mi, pi, weights):
        key = (mi, pi, weights)
        if key in self._prims:
            return self._prims[key]
        doc = self.doc
        mesh = doc.js['meshes'][mi]
        prim = mesh['primitives'][pi]
        mode = prim.get('mode', 4)
        attrs = prim.get('attributes', {})
        res = None
        if mode in (4, 5, 6) and 'POSITION' in attrs:
            ext = prim.get('extensions', {})
            try:
                P = doc.accessor(attrs['POSITION'])
            except RenderError as e:
                raise RenderError('mesh %d %r primitive %d: %s' % (mi, mesh.get('name', ''), pi, e))
            if 'KHR_draco_mesh_compression' in ext and 'bufferView' not in doc.js['accessors'][attrs['POSITION']]:
                raise RenderError('mesh %d %r primitive %d is Draco-compressed without fallback data; render an output '
                                  'written without --draco or with --draco-fallback' % (mi, mesh.get('name', ''), pi))
            N = doc.accessor(attrs['NORMAL']) if 'NORMAL' in attrs else None
            if weights and prim.get('targets'):
                P = P.copy()
                N = None if N is None else N.copy()
                for w, tg in zip(weights, prim['targets']):
                    if w == 0:
                        continue
                    if 'POSITION' in tg:
                        P += w * doc.accessor(tg['POSITION'])
                    if N is not None and 'NORMAL' in tg:
                        N += w * doc.accessor(tg['NORMAL'])
            if 'indices' in prim:
                idx = doc.accessor(prim['indices'], ints=True)[:, 0]
            else:
                idx = np.arange(len(P))
            T = _triangles(mode, idx)
            if len(T) and (T.max() >= len(P) or T.min() < 0):
                raise RenderError('mesh %d primitive %d: index out of range' % (mi, pi))
            mat = prim.get('material', len(self.materials) - 1)
            m = self.materials[mat]
            C = None
            if 'COLOR_0' in attrs:
                C = doc.accessor(attrs['COLOR_0'])
                if C.shape[1] == 3:
                    C = np.concatenate([C, np.ones((len(C), 1))], 1)
            UV = None
            if m.tex is not None:
                name = 'TEXCOORD_%d' % m.texcoord
                if name in attrs:
                    UV = doc.accessor(attrs[name])
                    if m.xform is not None:
                        UV = UV @ m.xform[:2, :2].T + m.xform[:2, 2]
                else:
                    doc.note_once(('uv', mi, pi), 'mesh %d primitive %d has no %s for its texture; using the factor' % (mi, pi, name))
            skin = None
            if 'JOINTS_0' in attrs and 'WEIGHTS_0' in attrs:
                J = [doc.accessor(attrs['JOINTS_0'], ints=True)]
                Wt = [doc.accessor(attrs['WEIGHTS_0'])]
                k = 1
                while 'JOINTS_%d' % k in attrs and 'WEIGHTS_%d' % k in attrs:
                    J.append(doc.accessor(attrs['JOINTS_%d' % k], ints=True))
                    Wt.append(doc.accessor(attrs['WEIGHTS_%d' % k]))
                    k += 1
                skin = (np.concatenate(J, 1), np.concatenate(Wt, 1))
            res = dict(P=P, N=N, T=T, C=C, UV=UV, mat=mat, skin=skin)
        self._prims[key] = res
        return res

    def _skin_matrices(self, si, J, Wt):
        sk = self.doc.js['skins'][si]
        joints = sk['joints']
        if 'inverseBindMatrices' in sk:
            ibm = self.doc.accessor(sk['inverseBindMatrices']).reshape(-1, 4, 4).transpose(0, 2, 1)
        else:
            ibm = np.tile(np.eye(4), (len(joints), 1, 1))
        jm = np.stack([self.world(j) for j in joints]) @ ibm
        s = Wt.sum(1, keepdims=True)
        Wn = Wt / np.where(s > 0, s, 1)
        return np.einsum('vk,vkij->vij', Wn, jm[np.clip(J, 0, len(joints) - 1)])

    def column(self, k):
        """Triangle soup of the scene with every chain at level k."""
        parts = []
        short = 0
        nodes = self.nodes

        def walk(i, parent_world, depth):
            nonlocal short
            if depth > 256:
                raise RenderError('node hierarchy too deep or cyclic')
            nd = nodes[i]
            ids = nd.get('extensions', {}).get('MSFT_lod', {}).get('ids')
            if ids:
                chain = [i] + list(ids)
                if k >= len(chain):
                    short += 1
                i = chain[min(k, len(chain) - 1)]
                nd = nodes[i]
            W = parent_world @ node_local(nd)
            if 'mesh' in nd:
                self._draw(nd, W, parts)
            for c in nd.get('children', []):
                walk(c, W, depth + 1)
        for r in self.roots:
            walk(r, np.eye(4), 0)
        return Soup(parts, self.materials), short

    def _draw(self, nd, W, parts):
        mesh = self.doc.js['meshes'][nd['mesh']]
        weights = tuple(nd.get('weights', mesh.get('weights', [])))
        inst = nd.get('extensions', {}).get('EXT_mesh_gpu_instancing', {}).get('attributes')
        if inst:
            a = self.doc.accessor
            n = max(len(a(v)) for v in inst.values())
            t = a(inst['TRANSLATION']) if 'TRANSLATION' in inst else np.zeros((n, 3))
            r = a(inst['ROTATION']) if 'ROTATION' in inst else np.tile([0, 0, 0, 1.0], (n, 1))
            s = a(inst['SCALE']) if 'SCALE' in inst else np.ones((n, 3))
            mats = W @ trs_matrix(t, r, s)
        else:
            mats = W[None]
        for pi in range(len(mesh['primitives'])):
            pr = self._prim(nd['mesh'], pi, weights)
            if pr is None or len(pr['T']) == 0:
                continue
            if pr['skin'] is not None and 'skin' in nd:
                M = self._skin_matrices(nd['skin'], *pr['skin'])  # the node's own transform is ignored
                P = np.einsum('vij,vj->vi', M[:, :3, :3], pr['P']) + M[:, :3, 3]
                N = None if pr['N'] is None else np.einsum('vij,vj->vi', normal_matrix(M[:, :3, :3]), pr['N'])
                parts.append((P, N, pr, False))
                continue
            for M in mats:
                P = pr['P'] @ M[:3, :3].T + M[:3, 3]
                N = None if pr['N'] is None else pr['N'] @ normal_matrix(M[:3, :3]).T
                parts.append((P, N, pr, np.linalg.det(M[:3, :3]) < 0))


class Soup:
    """Per-corner arrays of all triangles of one column."""

    def __init__(self, parts, materials):
        Ps, Ns, hasN, UVs, Cs, Ms, uvok = [], [], [], [], [], [], []
        for P, N, pr, mirrored in parts:
            T = pr['T']
            if mirrored:
                T = T[:, [0, 2, 1]]
            n = len(T)
            Ps.append(P[T])
            Ns.append(N[T].astype(np.float32) if N is not None else np.zeros((n, 3, 3), np.float32))
            hasN.append(np.full(n, N is not None))
            UVs.append(pr['UV'][T].astype(np.float32) if pr['UV'] is not None else np.zeros((n, 3, 2), np.float32))
            uvok.append(np.full(n, pr['UV'] is not None))
            Cs.append(pr['C'][T].astype(np.float32) if pr['C'] is not None else np.ones((n, 3, 4), np.float32))
            Ms.append(np.full(n, pr['mat'], np.int32))
        self.materials = materials
        if not Ps:
            self.P = np.zeros((0, 3, 3)); self.N = np.zeros((0, 3, 3), np.float32); self.hasN = np.zeros(0, bool)
            self.UV = np.zeros((0, 3, 2), np.float32); self.uvok = np.zeros(0, bool)
            self.C = np.zeros((0, 3, 4), np.float32); self.M = np.zeros(0, np.int32)
        else:
            self.P = np.concatenate(Ps); self.N = np.concatenate(Ns); self.hasN = np.concatenate(hasN)
            self.UV = np.concatenate(UVs); self.uvok = np.concatenate(uvok)
            self.C = np.concatenate(Cs); self.M = np.concatenate(Ms)
        self.count = len(self.P)


# --------------------------------------------------------------------------------------------
# Camera, rasterizer, shading
# --------------------------------------------------------------------------------------------

VIEWS = {'front': (0, 0), 'back': (180, 0), 'right': (90, 0), 'side': (90, 0), 'left': (-90, 0),
         'top': (0, 90), 'bottom': (0, -90), '3q': (35, 20), '3q-back': (215, 20)}
LIGHT = _unit(np.array([-0.45, 0.6, 0.65]))  # camera space: x right, y up, z towards the viewer
AMBIENT, DIFFUSE = 0.22, 0.7  # white lit head-on: 0.92
BACKGROUND = np.array([0.80, 0.82, 0.85])  # sRGB


class Camera:
    def __init__(self, yaw, pitch, center, radius, fov):
        y, p = math.radians(yaw), math.radians(pitch)
        d = np.array([math.sin(y) * math.cos(p), math.sin(p), math.cos(y) * math.cos(p)])
        f = -d
        right = np.cross(f, [0, 1, 0])
        if np.linalg.norm(right) < 1e-6:  # straight up or down: keep the model's front at the bottom/top
            right = np.array([math.cos(y), 0, -math.sin(y)])
        right = _unit(right)
        up = np.cross(right, f)
        self.R = np.stack([right, up, d])  # rows: camera x, y, z (z towards the viewer)
        dist = radius / math.sin(math.radians(fov) / 2) * 1.02 + 1e-9
        self.eye = center + d * dist
        self.scale = 1.0
        self.cx = self.cy = 0.0

    def project(self, P):
        """(..., 3) world -> camera-space points, screen x/y (unscaled tangents), depth."""
        Pc = (P - self.eye) @ self.R.T
        depth = -Pc[..., 2]
        safe = np.where(depth > 1e-12, depth, 1e-12)
        return Pc, Pc[..., 0] / safe, Pc[..., 1] / safe, depth

    def fit(self, soups, W, H, margin=0.04, zoom=1.0, pan=(0.0, 0.0)):
        """Frames all soups; zoom magnifies about the framed centre, pan moves the view by
        fractions of the image (x right, y up)."""
        lo, hi = np.full(2, np.inf), np.full(2, -np.inf)
        for s in soups:
            if s.count == 0:
                continue
            _, sx, sy, _ = self.project(s.P)
            lo = np.minimum(lo, [sx.min(), sy.min()]); hi = np.maximum(hi, [sx.max(), sy.max()])
        if not np.all(np.isfinite(lo)):
            return
        ext = np.maximum(hi - lo, 1e-12)
        self.scale = min(W * (1 - 2 * margin) / ext[0], H * (1 - 2 * margin) / ext[1])
        self.cx, self.cy = (hi + lo) / 2
        self.scale *= zoom
        self.cx += pan[0] * W / self.scale
        self.cy += pan[1] * H / self.scale


def rasterize(X, Y, W, H, budget=1 << 21):
    """Triangles (T, 3) in pixel coordinates (y down) -> fragments at pixel centres covered by a
    triangle: (triangle, pixel index, barycentrics (n, 3)). Triangles are grouped by the
    power-of-two size of their pixel bounding box and each group is tested at once."""
    xmin = np.clip(np.ceil(X.min(1) - 0.5), 0, W).astype(np.int64)
    xmax = np.clip(np.floor(X.max(1) - 0.5), -1, W - 1).astype(np.int64)
    ymin = np.clip(np.ceil(Y.min(1) - 0.5), 0, H).astype(np.int64)
    ymax = np.clip(np.floor(Y.max(1) - 0.5), -1, H - 1).astype(np.int64)
    bw, bh = xmax - xmin + 1, ymax - ymin + 1
    x0, x1, x2 = X[:, 0], X[:, 1], X[:, 2]
    y0, y1, y2 = Y[:, 0], Y[:, 1], Y[:, 2]
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    ok = (bw > 0) & (bh > 0) & (np.abs(area) > 1e-12) & np.isfinite(area)
    inv = np.where(ok, 1.0 / np.where(ok, area, 1.0), 0.0)
    # barycentric l_i(p) = a_i * px + b_i * py + c_i, with the pixel relative to (xmin, ymin)
    ox, oy = xmin + 0.5, ymin + 0.5
    coef = []
    for (xa, ya, xb, yb) in ((x1, y1, x2, y2), (x2, y2, x0, y0)):
        a = -(yb - ya) * inv
        b = (xb - xa) * inv
        c = ((xa - ox) * (yb - ya) - (ya - oy) * (xb - xa)) * inv
        coef.append((a, b, c))
    tri_out, pix_out, l_out = [], [], []
    kx = np.ceil(np.log2(np.maximum(bw, 1))).astype(np.int64)
    ky = np.ceil(np.log2(np.maximum(bh, 1))).astype(np.int64)
    key = np.where(ok, kx * 64 + ky, -1)
    order = np.argsort(key, kind='stable')
    ks = key[order]
    bounds = np.flatnonzero(np.diff(ks)) + 1
    for grp in np.split(order, bounds):
        if len(grp) == 0 or key[grp[0]] < 0:
            continue
        gw, gh = 1 << int(kx[grp[0]]), 1 << int(ky[grp[0]])
        chunk = max(1, budget // (gw * gh))
        dx = np.arange(gw, dtype=np.float64)[None, None, :]
        dy = np.arange(gh, dtype=np.float64)[None, :, None]
        for s in range(0, len(grp), chunk):
            t = grp[s:s + chunk]
            e = lambda c: (c[0][t][:, None, None] * dx + c[1][t][:, None, None] * dy + c[2][t][:, None, None])
            l0 = e(coef[0])
            l1 = e(coef[1])
            inside = (l0 >= 0) & (l1 >= 0) & (l0 + l1 <= 1)
            inside &= (dx < bw[t][:, None, None]) & (dy < bh[t][:, None, None])
            ti, yy, xx = np.nonzero(inside)
            if len(ti) == 0:
                continue
            L0, L1 = l0[ti, yy, xx], l1[ti, yy, xx]
            tri = t[ti]
            tri_out.append(tri)
            pix_out.append((ymin[tri] + yy) * W + xmin[tri] + xx)
            l_out.append(np.stack([L0, L1, 1 - L0 - L1], 1))
    if not tri_out:
        return np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros((0, 3))
    return np.concatenate(tri_out), np.concatenate(pix_out), np.concatenate(l_out)


def nearest_per_pixel(pix, z):
    """Indices of the fragment with the largest z (nearest) for each pixel covered."""
    if len(pix) == 0:
        return np.zeros(0, np.int64)
    zn = (z - z.min()) / max(z.max() - z.min(), 1e-300)
    order = np.argsort(pix + 0.999 * (1 - zn))
    p = pix[order]
    first = np.ones(len(p), bool)
    first[1:] = p[1:] != p[:-1]
    return order[first]


class ViewRender:
    """One column's soup seen by one camera, at the supersampled resolution."""

    def __init__(self, soup, cam, W, H, ss, wire, cull):
        self.soup, self.W, self.H, self.ss = soup, W, H, ss
        Pc, sx, sy, depth = cam.project(soup.P)
        X = (sx - cam.cx) * cam.scale + W / 2
        Y = H / 2 - (sy - cam.cy) * cam.scale
        self.X, self.Y = X, Y
        self.q = 1.0 / np.maximum(depth, 1e-12)
        areaup = (X[:, 1] - X[:, 0]) * (Y[:, 0] - Y[:, 2]) - (X[:, 2] - X[:, 0]) * (Y[:, 0] - Y[:, 1])
        self.front = areaup > 0
        mats = soup.materials
        keep = np.all(depth > 0, axis=1)
        if cull:
            double = np.array([m.double for m in mats])
            keep &= self.front | double[soup.M]
        self.Ncam = soup.N @ cam.R.T.astype(np.float32)
        fn = np.cross(Pc[:, 1] - Pc[:, 0], Pc[:, 2] - Pc[:, 0])
        self.face = _unit(fn).astype(np.float32)
        # altitude of each vertex over its opposite edge, in pixels (for the wireframe)
        e = [np.hypot(X[:, (i + 2) % 3] - X[:, (i + 1) % 3], Y[:, (i + 2) % 3] - Y[:, (i + 1) % 3]) for i in range(3)]
        self.alt = np.abs(areaup)[:, None] / np.maximum(np.stack(e, 1), 1e-12)
        self.wire = wire
        # mip level per triangle: log2 of the longer screen-space UV gradient, in level-0 texels
        self.lod = np.zeros(soup.count)
        texsize = np.array([m.tex.levels[0].shape[1::-1] if m.tex is not None else (1, 1) for m in mats], np.float64)
        if soup.count:
            ts = texsize[soup.M]
            du = (soup.UV[:, 1:] - soup.UV[:, :1]) * ts[:, None, :]  # (T, 2 edges, 2 uv)
            ds = np.stack([X[:, 1:] - X[:, :1], Y[:, 1:] - Y[:, :1]], 2)  # (T, 2 edges, 2 xy)
            det = ds[:, 0, 0] * ds[:, 1, 1] - ds[:, 0, 1] * ds[:, 1, 0]
            det = np.where(np.abs(det) > 1e-12, det, 1e-12)
            # d(uv)/dx and d(uv)/dy from the two edges
            gx = (du[:, 0] * ds[:, 1, 1:2] - du[:, 1] * ds[:, 0, 1:2]) / det[:, None]
            gy = (du[:, 1] * ds[:, 0, 0:1] - du[:, 0] * ds[:, 1, 0:1]) / det[:, None]
            g = np.maximum(np.linalg.norm(gx, axis=1), np.linalg.norm(gy, axis=1))
            with np.errstate(divide='ignore'):
                self.lod = np.log2(np.maximum(g, 1e-12))
        self.keep = keep

    def weights(self, tri, l):
        w = l * self.q[tri]
        return w / np.maximum(w.sum(1, keepdims=True), 1e-300)

    def base_color(self, tri, l):
        """Linear RGBA of the base colour at each fragment."""
        s = self.soup
        w = self.weights(tri, l)
        fac = np.stack([m.factor for m in s.materials])
        col = fac[s.M[tri]] * np.einsum('ni,nic->nc', w, s.C[tri])
        mids = s.M[tri]
        for mi in np.unique(mids):
            m = s.materials[mi]
            if m.tex is None:
                continue
            sel = np.nonzero((mids == mi) & s.uvok[tri])[0]
            if len(sel) == 0:
                continue
            t = tri[sel]
            uv = np.einsum('ni,nic->nc', w[sel], s.UV[t])
            col[sel] *= m.tex.sample(uv, self.lod[t])
        return col

    def shade(self, tri, l):
        s = self.soup
        w = self.weights(tri, l)
        col = self.base_color(tri, l)
        n = np.einsum('ni,nic->nc', w, self.Ncam[tri])
        ln = np.linalg.norm(n, axis=1)
        flat = (~s.hasN[tri]) | (ln < 1e-6)
        n = np.where(flat[:, None], self.face[tri], n / np.maximum(ln, 1e-30)[:, None])
        n = np.where(self.front[tri][:, None], n, -n)
        lam = AMBIENT + DIFFUSE * np.clip(n @ LIGHT, 0, 1)
        unlit = np.array([m.unlit for m in s.materials])[s.M[tri]]
        lam = np.where(unlit, 1.0, lam)
        rgb = col[:, :3] * lam[:, None] + np.stack([m.emissive for m in s.materials])[s.M[tri]]
        if self.wire:
            d = (l * self.alt[tri]).min(1)
            on = d < 0.55 * self.ss
            lum = rgb @ np.array([0.2126, 0.7152, 0.0722])
            ink = np.where(lum[:, None] > 0.06, rgb * 0.1, 0.3)  # dark lines, grey on dark surfaces
            rgb = np.where(on[:, None], 0.2 * rgb + 0.8 * ink, rgb)
        return rgb, col[:, 3]

    def image(self):
        W, H, s = self.W, self.H, self.soup
        img = np.tile(srgb_to_linear(BACKGROUND), (H * W, 1)).astype(np.float64)
        if s.count == 0:
            return img.reshape(H, W, 3)
        idx = np.nonzero(self.keep)[0]
        X, Y = self.X[idx], self.Y[idx]
        tri, pix, l = rasterize(X, Y, W, H)
        tri = idx[tri]
        z = np.einsum('ni,ni->n', l, self.q[tri])
        modes = np.array([{'MASK': 1, 'BLEND': 2}.get(m.mode, 0) for m in s.materials])[s.M[tri]]
        if np.any(modes == 1):  # alpha test before the depth test
            sel = np.nonzero(modes == 1)[0]
            a = self.base_color(tri[sel], l[sel])[:, 3]
            cut = np.array([m.cutoff for m in s.materials])[s.M[tri[sel]]]
            drop = np.zeros(len(tri), bool)
            drop[sel[a < cut]] = True
            tri, pix, l, z, modes = tri[~drop], pix[~drop], l[~drop], z[~drop], modes[~drop]
        opaque = np.nonzero(modes != 2)[0]
        win = opaque[nearest_per_pixel(pix[opaque], z[opaque])]
        zbuf = np.full(H * W, -np.inf)
        zbuf[pix[win]] = z[win]
        rgb, _ = self.shade(tri[win], l[win])
        img[pix[win]] = rgb
        blend = np.nonzero((modes == 2))[0]
        blend = blend[z[blend] > zbuf[pix[blend]]]
        if len(blend):
            rgb, a = self.shade(tri[blend], l[blend])
            zn = (z[blend] - z[blend].min()) / max(np.ptp(z[blend]), 1e-300)
            order = np.argsort(pix[blend] + 0.999 * zn)  # per pixel, far to near
            p = pix[blend][order]
            start = np.ones(len(p), bool)
            start[1:] = p[1:] != p[:-1]
            grp = np.cumsum(start) - 1
            rank = np.arange(len(p)) - np.flatnonzero(start)[grp]
            for r in range(int(rank.max()) + 1):
                k = order[rank == r]
                pp = pix[blend][k]
                img[pp] = img[pp] * (1 - a[k, None]) + rgb[k] * a[k, None]
        return img.reshape(H, W, 3)


# --------------------------------------------------------------------------------------------
# Text (5x7 bitmap font)
# --------------------------------------------------------------------------------------------

_FONT = {
    ' ': '00000000000000', '0': '0E11131519110E', '1': '040C040404040E', '2': '0E11010204081F',
    '3': '1F02040201110E', '4': '02060A121F0202', '5': '1F101E0101110E', '6': '0608101E11110E',
    '7': '1F010204080808', '8': '0E11110E11110E', '9': '0E11110F01020C', 'A': '0E1111111F1111',
    'B': '1E11111E11111E', 'C': '0E11101010110E', 'D': '1C12111111121C', 'E': '1F10101E10101F',
    'F': '1F10101E101010', 'G': '0E11101711110F', 'H': '1111111F111111', 'I': '0E04040404040E',
    'J': '0702020202120C', 'K': '11121418141211', 'L': '1010101010101F', 'M': '111B1515111111',
    'N': '11111915131111', 'O': '0E11111111110E', 'P': '1E11111E101010', 'Q': '0E11111115120D',
    'R': '1E11111E141211', 'S': '0F10100E01011E', 'T': '1F040404040404', 'U': '1111111111110E',
    'V': '11111111110A04', 'W': '1111111515150A', 'X': '11110A040A1111', 'Y': '1111110A040404',
    'Z': '1F01020408101F', 'a': '00000E010F110F', 'b': '1010161911111E', 'c': '00000E1010110E',
    'd': '01010D1311110F', 'e': '00000E111F100E', 'f': '0609081C080808', 'g': '00000F1111110F010E',
    'h': '10101619111111', 'i': '04000C0404040E', 'j': '02000602020202120C', 'k': '10101214181412',
    'l': '0C04040404040E', 'm': '00001A15151111', 'n': '00001619111111', 'o': '00000E1111110E',
    'p': '00001E1111111E1010', 'q': '00000F1111110F0101', 'r': '00001619101010', 's': '00000E100E011E',
    't': '08081C08080906', 'u': '0000111111130D', 'v': '00001111110A04', 'w': '0000111115150A',
    'x': '0000110A040A11', 'y': '0000111111110F010E', 'z': '00001F0204081F', '.': '00000000000C0C',
    ',': '00000000000C0C0408', ':': '000C0C000C0C00', ';': '000C0C000C0C040800', '-': '0000001F000000',
    '/': '00010204081000', '(': '02040808080402', ')': '08040202020408', '%': '18190204081303',
    '=': '00001F001F0000', '+': '0004041F040400', '_': '0000000000001F', '*': '0004150E150400',
    '#': '0A0A1F0A1F0A0A', '<': '02040810080402', '>': '08040201020408', '?': '0E110102040004',
    '!': '04040404000004', "'": '0C040800000000', '[': '0E08080808080E', ']': '0E02020202020E',
    '&': '0C121408151209', '"': '0A0A0A00000000', '|': '04040404040404', '@': '0E11171517100E',
    '^': '040A1100000000', '~': '00000815020000', '$': '040F140E051E04', '\\': '00100804020100',
}


def text_width(s, scale):
    return len(s) * 6 * scale


def draw_text(img, x, y, s, scale=2, color=(30, 30, 30), maxw=None):
    """Draws s at (x, y); with maxw, at a smaller scale or cut short to fit that width."""
    if maxw is not None:
        while scale > 1 and text_width(s, scale) > maxw:
            scale -= 1
        if text_width(s, scale) > maxw:
            s = s[:max(0, maxw // (6 * scale))]
    H, W = img.shape[:2]
    for ch in s:
        g = _FONT.get(ch, _FONT['?'])
        rows = [int(g[2 * r:2 * r + 2], 16) for r in range(len(g) // 2)]  # 7 rows, or 9 with descenders
        bm = np.array([[(rv >> (4 - c)) & 1 for c in range(5)] for rv in rows], bool)
        bm = np.kron(bm, np.ones((scale, scale), bool))
        h, w = bm.shape
        x0, y0 = max(x, 0), max(y, 0)
        x1, y1 = min(x + w, W), min(y + h, H)
        if x1 > x0 and y1 > y0:
            sub = img[y0:y1, x0:x1]
            sub[bm[y0 - y:y1 - y, x0 - x:x1 - x]] = color
        x += 6 * scale


# --------------------------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------------------------

def parse_views(a):
    """-> [(name, (yaw, pitch), wire)]; a view written VIEW+wire gets the wireframe overlay."""
    views = []
    for tok in (a.views.split(',') if a.views else []):
        tok = tok.strip()
        if not tok:
            continue
        base, plus, opt = tok.partition('+')
        if plus and opt != 'wire':
            raise SystemExit('%s: unknown view option %r in %r (only +wire)' % (PROG, opt, tok))
        wire = a.wire or bool(plus)
        try:
            if base in VIEWS:
                views.append((tok, VIEWS[base], wire))
            elif ':' in base:
                yw, pt = base.split(':', 1)
                views.append((tok, (float(yw), float(pt)), wire))
            else:
                raise ValueError
        except ValueError:
            raise SystemExit('%s: unknown view %r (known: %s, or YAW:PITCH)' % (PROG, tok, ', '.join(VIEWS)))
    if a.yaw is not None or a.pitch is not None:
        yw = a.yaw if a.yaw is not None else 0.0
        pt = a.pitch if a.pitch is not None else 0.0
        views.append(('yaw %g pitch %g' % (yw, pt), (yw, pt), a.wire))
    if not views:
        views = [('3q', VIEWS['3q'], a.wire)]
    return views


def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split('\n')[0],
                                 epilog='See the top of this file for what is supported.')
    ap.add_argument('input', help='.glb or .gltf written by gltf-lod (any glTF 2.0 file works)')
    ap.add_argument('output', help='PNG to write')
    ap.add_argument('--size', type=int, default=320, help='cell width and height in pixels (default 320)')
    ap.add_argument('--views', help='comma-separated views, one row each (default 3q): ' + ', '.join(VIEWS)
                    + ', or YAW:PITCH; VIEW+wire overlays the wireframe on that row only')
    ap.add_argument('--yaw', type=float, help='add a view from this yaw (degrees, from +Z towards +X)')
    ap.add_argument('--pitch', type=float, help='... and this pitch (degrees, up)')
    ap.add_argument('--wire', action='store_true', help='overlay the visible triangle edges on every row')
    ap.add_argument('--columns', type=int, help='levels to show (default: the longest chain); '
                    'columns past a chain\'s end show its last level')
    ap.add_argument('--ss', type=int, default=2, help='supersampling factor per axis (default 2)')
    ap.add_argument('--cull', action='store_true', help='cull back faces of materials that are not doubleSided')
    ap.add_argument('--fov', type=float, default=30.0, help='vertical field of view in degrees (default 30)')
    ap.add_argument('--title', help='header text (default: the input file name)')
    ap.add_argument('--zoom', type=float, default=1.0, help='magnify the fitted view (default 1)')
    ap.add_argument('--pan', default='0,0', help='with --zoom: move the view by DX,DY fractions of the cell (x right, y up)')
    a = ap.parse_args(argv)
    try:
        pan = tuple(float(v) for v in a.pan.split(','))
        assert len(pan) == 2
    except (ValueError, AssertionError):
        raise SystemExit('%s: --pan wants DX,DY' % PROG)
    views = parse_views(a)
    t0 = time.time()
    try:
        doc = Doc(a.input)
        scene = Scene(doc, a.cull)
        ncol = a.columns or scene.levels
        if not scene.chains:
            note('%s has no MSFT_lod chain: every column shows the same scene' % a.input)
        soups, shorts = [], []
        for k in range(ncol):
            sp, short = scene.column(k)
            soups.append(sp); shorts.append(short)
    except (RenderError, OSError, ValueError, KeyError, IndexError) as e:
        print('%s: %s: %s' % (PROG, a.input, e), file=sys.stderr)
        return 1
    t_load = time.time() - t0
    S, ss = a.size, max(1, a.ss)
    allP = np.concatenate([s.P.reshape(-1, 3) for s in soups if s.count] or [np.zeros((1, 3))])
    lo, hi = allP.min(0), allP.max(0)
    center, radius = (lo + hi) / 2, max(np.linalg.norm(hi - lo) / 2, 1e-9)
    label_scale = 2 if S >= 200 else 1
    lh = 10 * label_scale  # 7 rows, 2 of descender, 1 of spacing
    head = lh + 6
    lab = 2 * lh + 6
    sheet = np.full((head + lab + S * len(views), S * ncol, 3), 255, np.uint8)
    title = a.title if a.title is not None else os.path.basename(a.input)
    draw_text(sheet, 6, 4, title, label_scale)
    names = ', '.join(v[0] for v in views)
    w = text_width('views: ' + names, 1)
    draw_text(sheet, S * ncol - w - 6, 4 + 7 * label_scale - 7, 'views: ' + names, 1, (90, 90, 90))
    nch = len(scene.chains)

    def count(n):
        return '%.2fM' % (n / 1e6) if n >= 10 ** 6 else format(n, ',')
    lines = []
    for k, sp in enumerate(soups):
        if k == 0:
            extra = 'original' if nch else 'no LOD chains'
        elif shorts[k]:
            extra = '%d/%d chains short' % (shorts[k], nch)
        else:
            extra = ''
        lines.append(('L%d  %s tris' % (k, count(sp.count)), extra))
        print('L%d: %d triangles%s' % (k, sp.count, ' (%d of %d chains short)' % (shorts[k], nch) if shorts[k] else ''))
    fit = label_scale
    while fit > 1 and max(text_width(t, fit) for l in lines for t in l) > S - 8:
        fit -= 1  # one scale for all labels
    for k, (first, extra) in enumerate(lines):
        x = k * S + 6
        draw_text(sheet, x, head + 2, first, fit, maxw=S - 8)
        if extra:
            col = (190, 40, 30) if k and shorts[k] else (90, 90, 90)
            draw_text(sheet, x, head + 2 + lh, extra, fit, col, maxw=S - 8)
    t1 = time.time()
    for r, (vname, (yaw, pitch), wire) in enumerate(views):
        cam = Camera(yaw, pitch, center, radius, a.fov)
        cam.fit(soups, S * ss, S * ss, zoom=a.zoom, pan=pan)
        for k, sp in enumerate(soups):
            tc = time.time()
            img = ViewRender(sp, cam, S * ss, S * ss, ss, wire, a.cull).image()
            img = img.reshape(S, ss, S, ss, 3).mean((1, 3))
            out = np.round(linear_to_srgb(img) * 255).astype(np.uint8)
            y0 = head + lab + r * S
            sheet[y0:y0 + S, k * S:(k + 1) * S] = out
            print('  view %s L%d rendered in %.2f s' % (vname, k, time.time() - tc))
        if len(views) > 1:
            draw_text(sheet, 4, head + lab + r * S + 3, vname, 1, (90, 90, 90))
    sheet[head + lab:, ::S][:, 1:] = 200  # thin column separators
    png_encode(a.output, sheet)
    print('wrote %s (%dx%d, %d KB): load %.2f s, render %.2f s' % (a.output, sheet.shape[1], sheet.shape[0],
          os.path.getsize(a.output) // 1024, t_load, time.time() - t1))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
