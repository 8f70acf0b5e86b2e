#!/usr/bin/env python3
"""Bytes of mesh data in a glTF file: the bufferViews that mesh primitives' accessors (attributes,
indices, morph targets) use, counted once each, at their EXT_meshopt_compression / KHR_draco
compressed length when compressed, and split by semantic. Images, animations and skins are not
counted, so two tools' outputs compare on geometry alone.

Usage: bench/mesh_bytes.py FILE.gltf|FILE.glb   -> one JSON line {"total": N, "by": {...},
"triangles": T}
"""
import json, struct, sys


def load(path):
    with open(path, 'rb') as f:
        data = f.read()
    if data[:4] == b'glTF':
        n, = struct.unpack_from('<I', data, 12)
        return json.loads(data[20:20 + n])
    return json.loads(data)


def main():
    j = load(sys.argv[1])
    views = j.get('bufferViews', [])
    accessors = j.get('accessors', [])
    seen, by, total, triangles = set(), {}, 0, 0

    def count(accessor, what):
        nonlocal total
        if not isinstance(accessor, int) or accessor >= len(accessors):
            return
        v = accessors[accessor].get('bufferView')
        if v is None or v in seen:
            return
        seen.add(v)
        view = views[v]
        ext = view.get('extensions', {}).get('EXT_meshopt_compression') or view.get('extensions', {}).get('KHR_meshopt_compression')
        n = ext['byteLength'] if ext else view['byteLength']
        by[what] = by.get(what, 0) + n
        total += n

    for mesh in j.get('meshes', []):
        for p in mesh.get('primitives', []):
            draco = p.get('extensions', {}).get('KHR_draco_mesh_compression')
            if draco is not None:
                v = draco.get('bufferView')
                if v is not None and v not in seen:
                    seen.add(v)
                    by['draco'] = by.get('draco', 0) + views[v]['byteLength']
                    total += views[v]['byteLength']
            if 'indices' in p:
                count(p['indices'], 'indices')
                if p.get('mode', 4) == 4:
                    triangles += accessors[p['indices']]['count'] // 3
            for k, a in p.get('attributes', {}).items():
                count(a, k.split('_')[0] if k[0] != '_' else 'custom')
            for t in p.get('targets', []):
                for k, a in t.items():
                    count(a, 'targets')
    print(json.dumps({'total': total, 'by': by, 'triangles': triangles}))


main()
