// Minimal triangle-mesh loader for tests and benchmarks (contract in mesh_load.h). The full
// scene pipeline (every attribute, every extension) lives in src/gltf/read.cpp.
#include "mesh_load.h"

#include <tiny_gltf.h>

#include <cstdio>
#include <cstring>

namespace gltflod {
namespace {

bool endsWith(const std::string& s, const char* suffix) {
    size_t n = strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// Decompresses a .gz file with the system gzip, which every Debian machine has.
std::vector<unsigned char> gunzipFile(const std::string& path) {
    std::string cmd = "gzip -dc '" + path + "'";
    FILE* pipe = popen(cmd.c_str(), "r");
    if (!pipe) throw Error(path + ": cannot run gzip");
    std::vector<unsigned char> data;
    unsigned char buf[1 << 16];
    size_t n;
    while ((n = fread(buf, 1, sizeof(buf), pipe)) > 0) data.insert(data.end(), buf, buf + n);
    if (pclose(pipe) != 0 || data.empty()) throw Error(path + ": gzip could not decompress the file");
    return data;
}

// Returns a pointer to element i of an accessor; the caller checked the bounds.
const unsigned char* accessorData(const tinygltf::Model& model, const tinygltf::Accessor& acc,
                                  const std::string& path, const std::string& what, size_t* stride) {
    if (acc.sparse.isSparse) throw Error(path + ": " + what + ": sparse accessors are not supported here");
    if (acc.bufferView < 0 || acc.bufferView >= int(model.bufferViews.size()))
        throw Error(path + ": " + what + ": bufferView " + std::to_string(acc.bufferView) + " out of range");
    const tinygltf::BufferView& bv = model.bufferViews[acc.bufferView];
    if (bv.buffer < 0 || bv.buffer >= int(model.buffers.size()))
        throw Error(path + ": " + what + ": buffer " + std::to_string(bv.buffer) + " out of range");
    const tinygltf::Buffer& buf = model.buffers[bv.buffer];
    int elem = tinygltf::GetComponentSizeInBytes(acc.componentType) * tinygltf::GetNumComponentsInType(acc.type);
    if (elem <= 0) throw Error(path + ": " + what + ": invalid component type or type");
    size_t s = bv.byteStride ? bv.byteStride : size_t(elem);
    size_t begin = bv.byteOffset + acc.byteOffset;
    if (acc.count > 0 && (bv.byteOffset + bv.byteLength > buf.data.size() ||
                          acc.byteOffset + (acc.count - 1) * s + elem > bv.byteLength))
        throw Error(path + ": " + what + ": data runs past the end of its bufferView or buffer");
    *stride = s;
    return buf.data.data() + begin;
}

}  // namespace

TriangleMesh loadTriangleMesh(const std::string& path) {
    tinygltf::TinyGLTF loader;
    tinygltf::Model model;
    std::string err, warn;
    bool ok;
    if (endsWith(path, ".gz")) {
        std::vector<unsigned char> data = gunzipFile(path);
        ok = loader.LoadBinaryFromMemory(&model, &err, &warn, data.data(), unsigned(data.size()));
    } else if (endsWith(path, ".gltf")) {
        ok = loader.LoadASCIIFromFile(&model, &err, &warn, path);
    } else {
        ok = loader.LoadBinaryFromFile(&model, &err, &warn, path);
    }
    if (!ok) throw Error(path + ": " + (err.empty() ? std::string("cannot load glTF") : err));
    for (const std::string& ext : model.extensionsRequired)
        throw Error(path + ": requires extension " + ext + ", which this loader does not support");

    TriangleMesh out;
    for (size_t mi = 0; mi < model.meshes.size(); ++mi) {
        const tinygltf::Mesh& mesh = model.meshes[mi];
        for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
            const tinygltf::Primitive& prim = mesh.primitives[pi];
            std::string where = "meshes[" + std::to_string(mi) + "].primitives[" + std::to_string(pi) + "]";
            if (prim.mode != TINYGLTF_MODE_TRIANGLES && prim.mode != -1) continue;
            auto it = prim.attributes.find("POSITION");
            if (it == prim.attributes.end()) throw Error(path + ": " + where + ": no POSITION attribute");
            if (it->second < 0 || it->second >= int(model.accessors.size()))
                throw Error(path + ": " + where + ": POSITION accessor " + std::to_string(it->second) + " out of range");
            const tinygltf::Accessor& pacc = model.accessors[it->second];
            if (pacc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || pacc.type != TINYGLTF_TYPE_VEC3)
                throw Error(path + ": " + where + ": POSITION accessor " + std::to_string(it->second) +
                            " is not float VEC3");
            size_t pstride;
            const unsigned char* pdata = accessorData(model, pacc, path, where + " POSITION", &pstride);
            uint32_t base = uint32_t(out.positions.size() / 3);
            for (size_t i = 0; i < pacc.count; ++i) {
                float p[3];
                memcpy(p, pdata + i * pstride, 12);
                out.positions.insert(out.positions.end(), p, p + 3);
            }
            if (prim.indices < 0) {
                for (size_t i = 0; i + 2 < pacc.count; i += 3)
                    for (int k = 0; k < 3; ++k) out.indices.push_back(base + uint32_t(i + k));
                continue;
            }
            if (prim.indices >= int(model.accessors.size()))
                throw Error(path + ": " + where + ": indices accessor " + std::to_string(prim.indices) + " out of range");
            const tinygltf::Accessor& iacc = model.accessors[prim.indices];
            size_t istride;
            const unsigned char* idata = accessorData(model, iacc, path, where + " indices", &istride);
            size_t first = out.indices.size();
            for (size_t i = 0; i < iacc.count; ++i) {
                uint32_t v;
                switch (iacc.componentType) {
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = idata[i * istride]; break;
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { uint16_t s; memcpy(&s, idata + i * istride, 2); v = s; break; }
                    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: memcpy(&v, idata + i * istride, 4); break;
                    default: throw Error(path + ": " + where + ": indices accessor " + std::to_string(prim.indices) +
                                         " has an invalid component type");
                }
                if (v >= pacc.count)
                    throw Error(path + ": " + where + ": index " + std::to_string(v) + " out of range (" +
                                std::to_string(pacc.count) + " vertices)");
                out.indices.push_back(base + v);
            }
            out.indices.resize(first + (out.indices.size() - first) / 3 * 3);
        }
    }
    if (out.indices.empty()) throw Error(path + ": no triangle primitive found");
    return out;
}

}  // namespace gltflod
