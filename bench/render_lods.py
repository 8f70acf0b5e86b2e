# Looks at LODs as a user would: a flat-shaded z-buffer render of every triangle mesh of a .glb
# written by gltf-lod (LOD0 first, then its levels), side by side in one PNG.
# Usage: /usr/bin/python3 bench/render_lods.py OUT.glb OUT.png   (needs Debian's python3-numpy)
# Only reads what gltf-lod writes: float POSITION, uint8/16/32 indices, one GLB buffer.
import json, struct, sys, zlib
import numpy as np

def load_glb(path):
    b = open(path, 'rb').read()
    jl = struct.unpack_from('<I', b, 12)[0]
    js = json.loads(b[20:20 + jl])
    off = 20 + jl
    bl = struct.unpack_from('<I', b, off)[0]
    return js, b[off + 8: off + 8 + bl]

def accessor(js, binb, i):
    a = js['accessors'][i]; bv = js['bufferViews'][a['bufferView']]
    comp = {5126: ('f', 4), 5125: ('I', 4), 5123: ('H', 2), 5121: ('B', 1)}[a['componentType']]
    n = {'SCALAR': 1, 'VEC2': 2, 'VEC3': 3, 'VEC4': 4}[a['type']]
    stride = bv.get('byteStride', comp[1] * n)
    start = bv.get('byteOffset', 0) + a.get('byteOffset', 0)
    dt = np.dtype('<' + comp[0])
    out = np.zeros((a['count'], n), dtype=dt)
    for k in range(n):
        out[:, k] = np.ndarray((a['count'],), dtype=dt, buffer=binb, offset=start + k * comp[1], strides=(stride,))
    return out

def render(P, T, W=360, H=360, rot=(0.3, -0.6)):
    P = P.astype(np.float64)
    c = (P.max(0) + P.min(0)) / 2; s = (P.max(0) - P.min(0)).max()
    P = (P - c) / s
    ax, ay = rot
    Rx = np.array([[1, 0, 0], [0, np.cos(ax), -np.sin(ax)], [0, np.sin(ax), np.cos(ax)]])
    Ry = np.array([[np.cos(ay), 0, np.sin(ay)], [0, 1, 0], [-np.sin(ay), 0, np.cos(ay)]])
    P = P @ (Ry @ Rx).T
    img = np.full((H, W), 255.0); zb = np.full((H, W), -1e9)
    X = (P[:, 0] * 0.9 + 0.5) * W; Y = (0.5 - P[:, 1] * 0.9) * H; Z = P[:, 2]
    for t in T:
        a, b, cc = t
        n = np.cross(P[b] - P[a], P[cc] - P[a]); ln = np.linalg.norm(n)
        if ln == 0: continue
        shade = abs(n[2] / ln) * 200 + 30
        xs = [X[a], X[b], X[cc]]; ys = [Y[a], Y[b], Y[cc]]
        x0, x1 = int(max(min(xs), 0)), int(min(max(xs) + 1, W)); y0, y1 = int(max(min(ys), 0)), int(min(max(ys) + 1, H))
        if x0 >= x1 or y0 >= y1: continue
        gx, gy = np.meshgrid(np.arange(x0, x1) + 0.5, np.arange(y0, y1) + 0.5)
        d = (ys[1] - ys[2]) * (xs[0] - xs[2]) + (xs[2] - xs[1]) * (ys[0] - ys[2])
        if d == 0: continue
        l0 = ((ys[1] - ys[2]) * (gx - xs[2]) + (xs[2] - xs[1]) * (gy - ys[2])) / d
        l1 = ((ys[2] - ys[0]) * (gx - xs[2]) + (xs[0] - xs[2]) * (gy - ys[2])) / d
        l2 = 1 - l0 - l1
        m = (l0 >= 0) & (l1 >= 0) & (l2 >= 0)
        z = l0 * Z[a] + l1 * Z[b] + l2 * Z[cc]
        sub = zb[y0:y1, x0:x1]; m &= z > sub
        sub[m] = z[m]; img[y0:y1, x0:x1][m] = shade
    return img

def png(path, img):
    h, w = img.shape
    raw = b''.join(b'\x00' + bytes(np.clip(row, 0, 255).astype(np.uint8)) for row in img)
    def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
    open(path, 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 0, 0, 0, 0)) + chunk(b'IDAT', zlib.compress(raw)) + chunk(b'IEND', b''))

js, binb = load_glb(sys.argv[1])
imgs = []
for mi, mesh in enumerate(js['meshes']):
    P_all = []; T_all = []; base = 0
    for prim in mesh['primitives']:
        if prim.get('mode', 4) != 4: continue
        P = accessor(js, binb, prim['attributes']['POSITION'])
        I = accessor(js, binb, prim['indices']).reshape(-1, 3).astype(np.int64)
        P_all.append(P); T_all.append(I + base); base += len(P)
    if not P_all: continue
    P = np.concatenate(P_all); T = np.concatenate(T_all)
    print(mesh.get('name'), len(T), 'tris')
    imgs.append(render(P, T))
png(sys.argv[2], np.concatenate(imgs, axis=1))
