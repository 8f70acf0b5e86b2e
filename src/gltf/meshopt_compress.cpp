// EXT_meshopt_compression for --meshopt: vertex order for the codecs, then every view of the
// repacked document encoded (fallback buffer layout in meshopt_io.h).
#include "compress.h"

#include "draco_io.h"
#include "meshopt_io.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>

namespace gltflod {

// The meshopt codecs compress vertex-cache-ordered triangles over vertices in first-use order
// best (neighbouring vertices then have similar bytes, indices small deltas). The LOD levels are
// in that order already; LOD0 keeps its input order, which for scans is far from it. So every
// indexed triangle primitive whose vertex accessors no other primitive uses gets that order:
// vertices permuted (all attributes and morph targets alike, bytes unchanged), unused ones
// dropped. Returns the number of primitives reordered.
uint32_t reorderForMeshopt(Document& doc, std::set<int64_t>& unit_vectors) {
    Json& json = doc.json;
    if (!json.contains("meshes") || !json.contains("accessors")) return 0;
    std::vector<uint32_t> refs(json["accessors"].size(), 0);
    forEachAccessorRef(json, [&](Json& ref, uint8_t) {
        int64_t a = accessorIndex(ref);
        if (a >= 0 && size_t(a) < refs.size()) ++refs[size_t(a)];
    });
    std::vector<uint8_t> bin;
    int64_t buffer = int64_t(doc.buffers.size());
    arrayMember(json, "bufferViews");
    Appender app(json, bin, buffer);
    uint32_t reordered = 0;
    for (size_t m = 0; m < json["meshes"].size(); ++m)
        for (size_t p = 0; p < json["meshes"][m]["primitives"].size(); ++p) {
            Json& prim = json["meshes"][m]["primitives"][p];
            if (primitiveMode(prim) != kGltfTriangles || !prim.contains("indices") || !prim["attributes"].contains("POSITION")) continue;
            std::vector<Json*> streams;  // attribute and target references
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) streams.push_back(&it.value());
            if (prim.contains("targets"))
                for (Json& t : prim["targets"])
                    for (auto it = t.begin(); it != t.end(); ++it) streams.push_back(&it.value());
            bool own = refs[size_t(accessorIndex(prim["indices"]))] == 1;
            for (Json* ref : streams) own = own && refs[size_t(accessorIndex(*ref))] == 1;
            if (!own) continue;
            std::string where = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
            size_t vertex_count = size_t(json["accessors"][size_t(accessorIndex(prim["attributes"]["POSITION"]))]["count"].get<uint64_t>());
            std::vector<uint32_t> idx = indicesAsUint32(readAccessor(doc, accessorIndex(prim["indices"])), where);
            idx.resize(idx.size() / 3 * 3);
            bool in_range = !idx.empty();
            for (uint32_t v : idx) in_range = in_range && v < vertex_count;
            if (!in_range) continue;
            std::vector<uint32_t> cache(idx.size());
            meshopt_optimizeVertexCache(cache.data(), idx.data(), idx.size(), vertex_count);
            std::vector<uint32_t> remap(vertex_count);
            size_t used = meshopt_optimizeVertexFetchRemap(remap.data(), cache.data(), cache.size(), vertex_count);
            bool identity = used == vertex_count && cache == idx;
            for (size_t v = 0; identity && v < vertex_count; ++v) identity = remap[v] == v;
            if (identity) continue;
            std::vector<uint32_t> order(used);
            for (size_t v = 0; v < vertex_count; ++v)
                if (remap[v] != ~0u) order[remap[v]] = uint32_t(v);
            for (uint32_t& v : cache) v = remap[v];
            for (Json* ref : streams) {
                int64_t a = accessorIndex(*ref);
                AccessorData g = gatherElements(readAccessor(doc, a), order);
                const Json& src = json["accessors"][size_t(a)];
                *ref = app.attribute(g, hasBounds(src));
                if (unit_vectors.count(a)) unit_vectors.insert(ref->get<int64_t>());  // still an --quantize normal
            }
            prim["indices"] = app.indices(cache, uint32_t(used));
            ++reordered;
        }
    appendBuffer(doc, std::move(bin));
    return reordered;
}

// Compresses the views of a repacked document. The compressed streams and the raw views go into
// buffer 0; the views' own buffer becomes the fallback buffer 1, which has no data (see
// meshopt_io.h for the layout the extension prescribes).
void meshoptPass(Document& doc, const std::vector<ViewInfo>& info, bool filters, CompressStats& stats) {
    Json& json = doc.json;
    if (!json.contains("bufferViews")) return;
    Json& views = json["bufferViews"];
    std::vector<uint8_t> bin;
    uint64_t fallback = 0;
    const std::vector<uint8_t>& old = doc.buffers[0];
    auto align = [](std::vector<uint8_t>& b) {
        while (b.size() % 4) b.push_back(0);
    };
    for (size_t v = 0; v < views.size(); ++v) {
        Json& view = views[v];
        uint64_t offset = view.value("byteOffset", uint64_t(0)), length = view["byteLength"].get<uint64_t>();
        const uint8_t* data = old.data() + offset;
        const ViewInfo& vi = info[v];
        MeshoptEncoded enc;
        bool compressed = false;
        if (filters && vi.unit_vectors && vi.elem == 4 && vi.count > 0) {
            // --quantize: 8-bit normals/tangents through the OCTAHEDRAL filter (8 bits): two octahedral
            // coordinates instead of three components compress better. The accessor then holds
            // the filter's decoded form, which the parent view describes (the fallback has no data).
            std::vector<float> f(size_t(vi.count) * 4);
            for (size_t i = 0; i < f.size(); ++i) f[i] = std::max(-1.0f, float(int8_t(data[i])) / 127.0f);
            int components = json["accessors"][size_t(vi.accessor)]["type"] == "VEC4" ? 4 : 3;
            if (components == 3)
                for (size_t i = 0; i < size_t(vi.count); ++i) f[i * 4 + 3] = 0.0f;
            MeshoptFiltered filtered = filterMeshoptAttributes(f.data(), size_t(vi.count), 4, MeshoptFilter::Octahedral, 8);
            Json& acc = json["accessors"][size_t(vi.accessor)];
            if (hasBounds(acc)) {  // bounds of what a reader decodes
                AccessorData d;
                d.component_type = kGltfByte;
                d.components = uint32_t(components);
                d.elem_size = uint32_t(components);
                d.count = size_t(vi.count);
                d.normalized = true;
                d.type = components == 4 ? "VEC4" : "VEC3";
                d.bytes.resize(d.count * d.elem_size);
                for (size_t i = 0; i < d.count; ++i) memcpy(&d.bytes[i * d.elem_size], &filtered.decoded[i * 4], d.elem_size);
                setBounds(acc, d);
            }
            enc = encodeMeshoptAttributes(filtered.encoded.data(), size_t(vi.count), 4, MeshoptFilter::Octahedral);
            compressed = true;
        } else if ((vi.use & kVertex) || ((vi.use & kData) && vi.elem % 4 == 0)) {
            if (vi.elem % 4 == 0 && vi.elem <= 256 && vi.count > 0) {
                enc = encodeMeshoptAttributes(data, size_t(vi.count), vi.elem);
                compressed = true;
            }
        } else if (vi.use & (kTriangleIndices | kOtherIndices)) {
            if ((vi.elem == 2 || vi.elem == 4) && vi.count > 0) {
                std::vector<uint32_t> idx(size_t(vi.count));
                for (size_t i = 0; i < idx.size(); ++i) {
                    if (vi.elem == 2) {
                        uint16_t x;
                        memcpy(&x, data + 2 * i, 2);
                        idx[i] = x;
                    } else {
                        memcpy(&idx[i], data + 4 * i, 4);
                    }
                }
                bool triangles = vi.use == kTriangleIndices && vi.count % 3 == 0;
                enc = encodeMeshoptIndices(idx.data(), idx.size(), vi.elem, triangles ? MeshoptMode::Triangles : MeshoptMode::Indices);
                compressed = true;
            }
        }
        if (!compressed) {
            align(bin);
            view["byteOffset"] = bin.size();
            bin.insert(bin.end(), data, data + length);
            continue;
        }
        align(bin);
        enc.extension["buffer"] = 0;
        enc.extension["byteOffset"] = bin.size();
        bin.insert(bin.end(), enc.bytes.begin(), enc.bytes.end());
        fallback = (fallback + 3) & ~uint64_t(3);
        view["buffer"] = 1;
        view["byteOffset"] = fallback;
        fallback += length;
        view["extensions"]["EXT_meshopt_compression"] = std::move(enc.extension);
        ++stats.meshopt_views;
    }
    align(bin);
    if (!stats.meshopt_views) return;
    for (Json& view : views)
        if (!view.contains("extensions")) view["buffer"] = 0;
    json["buffers"][0]["byteLength"] = bin.size();
    json["buffers"].push_back(Json{{"byteLength", fallback}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
    doc.buffers = {std::move(bin), {}};
    // The fallback buffer holds no data, so a reader without the extension cannot show the file.
    addExtensionName(json, "extensionsUsed", "EXT_meshopt_compression");
    addExtensionName(json, "extensionsRequired", "EXT_meshopt_compression");
}

}  // namespace gltflod
