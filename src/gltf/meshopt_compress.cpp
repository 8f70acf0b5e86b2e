// EXT_meshopt_compression for --meshopt: the vertex order the codecs want, decided on the streams
// before anything is written, and the encoding of one view, which repack applies to every view as
// it writes it (fallback buffer layout in meshopt_io.h).
#include "compress.h"

#include "meshopt_io.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cstring>

namespace gltflod {

// The meshopt codecs compress strip-like triangle orders over vertices in first-use order best
// (neighbouring vertices then have similar bytes, indices small deltas): gltfpack -cc orders by
// meshopt_optimizeVertexCacheStrip for that, at a slightly worse vertex cache hit rate, and so do
// we (FlightHelmet LOD0 with --quantize: 709 KB before, 677 KB after). LOD0 keeps its input order
// otherwise, which for scans is far from it, and the levels have the plain cache order. So every
// triangle primitive whose vertex accessors no other primitive uses gets that order (unindexed
// ones get indices first): vertices permuted (all attributes and morph targets alike, bytes
// unchanged), unused ones dropped. Runs before --quantize (compressDocument), which then
// quantizes the reordered streams. Returns the number of primitives reordered.
uint32_t reorderForMeshopt(Document& doc, const std::atomic<bool>* cancel) {
    Json& json = doc.json;
    if (!json.contains("meshes")) return 0;
    std::vector<uint32_t> refs(doc.input_accessors + doc.new_accessors.size(), 0);
    forEachAccessorRef(json, [&](Json& ref, uint8_t) {
        int64_t a = accessorIndex(ref);
        if (a >= 0 && size_t(a) < refs.size()) ++refs[size_t(a)];
    });
    uint32_t reordered = 0;
    for (size_t m = 0; m < json["meshes"].size(); ++m)
        for (size_t p = 0; p < json["meshes"][m]["primitives"].size(); ++p) {
            checkCancel(cancel, doc.path);
            Json& prim = json["meshes"][m]["primitives"][p];
            if (primitiveMode(prim) != kGltfTriangles || !prim["attributes"].contains("POSITION")) continue;
            const bool indexed = prim.contains("indices");
            std::vector<Json*> streams;  // attribute and target references
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) streams.push_back(&it.value());
            if (prim.contains("targets"))
                for (Json& t : prim["targets"])
                    for (auto it = t.begin(); it != t.end(); ++it) streams.push_back(&it.value());
            bool own = !indexed || refs[size_t(accessorIndex(prim["indices"]))] == 1;
            for (Json* ref : streams) own = own && refs[size_t(accessorIndex(*ref))] == 1;
            if (!own) continue;
            std::string where = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
            size_t vertex_count = elementCount(doc, accessorIndex(prim["attributes"]["POSITION"]));
            std::vector<uint32_t> idx;
            if (indexed) {
                idx = indicesAsUint32(elements(doc, accessorIndex(prim["indices"])), where);
            } else {
                // Unindexed (every corner its own vertex, as many exports): corners 0, 1, 2, ...
                idx.resize(vertex_count / 3 * 3);  // a trailing partial triangle draws nothing
                for (uint32_t v = 0; v < idx.size(); ++v) idx[v] = v;
            }
            idx.resize(idx.size() / 3 * 3);
            bool in_range = !idx.empty();
            for (uint32_t v : idx) in_range = in_range && v < vertex_count;
            if (!in_range) continue;
            // Vertices equal in every byte of every stream become one, the first of them, as
            // gltfpack reindexes: the codec then sees shared vertices (unindexed Fox LOD0: 20.0 KB
            // of mesh data before, 5.3 KB after, as gltfpack -cc). Still the same vertices, byte
            // for byte.
            std::vector<meshopt_Stream> ms;
            size_t key_size = 0;
            for (Json* ref : streams) {
                const AccessorData& d = elements(doc, accessorIndex(*ref));
                if (d.count != vertex_count || d.elem_size == 0) break;
                ms.push_back({d.bytes.data(), d.elem_size, d.elem_size});
                key_size += d.elem_size;
            }
            bool mergeable = ms.size() == streams.size();
            // meshoptimizer takes at most 16 streams (morph targets add two or three each), or one
            // of at most 256 bytes: past 16, the vertices' bytes go into one packed stream.
            std::vector<uint8_t> packed;
            if (mergeable && ms.size() > 16) {
                mergeable = key_size <= 256;
                if (mergeable) {
                    packed.resize(vertex_count * key_size);
                    for (size_t v = 0, at = 0; v < vertex_count; ++v)
                        for (const meshopt_Stream& st : ms) {
                            memcpy(&packed[at], static_cast<const uint8_t*>(st.data) + v * st.size, st.size);
                            at += st.size;
                        }
                    ms.assign(1, {packed.data(), key_size, key_size});
                }
            }
            if (mergeable) {
                std::vector<uint32_t> same(vertex_count), first(vertex_count, ~0u);
                meshopt_generateVertexRemapMulti(same.data(), idx.data(), idx.size(), vertex_count, ms.data(), ms.size());
                for (uint32_t& v : idx) {
                    if (first[same[v]] == ~0u) first[same[v]] = v;
                    v = first[same[v]];
                }
            } else if (!indexed) {
                continue;
            }
            std::vector<uint32_t> cache(idx.size());
            meshopt_optimizeVertexCacheStrip(cache.data(), idx.data(), idx.size(), vertex_count);
            std::vector<uint32_t> remap(vertex_count);
            size_t used = meshopt_optimizeVertexFetchRemap(remap.data(), cache.data(), cache.size(), vertex_count);
            bool identity = indexed && used == vertex_count && cache == idx;
            for (size_t v = 0; identity && v < vertex_count; ++v) identity = remap[v] == v;
            if (identity) continue;
            std::vector<uint32_t> order(used);
            for (size_t v = 0; v < vertex_count; ++v)
                if (remap[v] != ~0u) order[remap[v]] = uint32_t(v);
            for (uint32_t& v : cache) v = remap[v];
            for (Json* ref : streams) {
                int64_t a = accessorIndex(*ref);
                *ref = addAttribute(doc, gatherElements(elements(doc, a), order), hasBounds(doc, a));
            }
            prim["indices"] = addIndices(doc, cache, uint32_t(used));
            ++reordered;
        }
    return reordered;
}

bool encodeMeshoptView(const uint8_t* data, size_t stride, size_t count, uint8_t use, const AccessorData* octahedral,
                       MeshoptEncoded* out, AccessorData* filtered) {
    if (count == 0) return false;
    if (octahedral && stride == 4) {
        // --quantize: 8-bit normals/tangents through the OCTAHEDRAL filter (8 bits): two octahedral
        // coordinates instead of three components compress better. The accessor then holds
        // the filter's decoded form, which the parent view describes (the fallback has no data).
        std::vector<float> f(count * 4);
        for (size_t i = 0; i < f.size(); ++i) f[i] = std::max(-1.0f, float(int8_t(data[i])) / 127.0f);
        uint32_t components = octahedral->components;
        if (components == 3)
            for (size_t i = 0; i < count; ++i) f[i * 4 + 3] = 0.0f;
        MeshoptFiltered filter = filterMeshoptAttributes(f.data(), count, 4, MeshoptFilter::Octahedral, 8);
        // What a reader decodes, for the accessor's min/max.
        *filtered = *octahedral;
        for (size_t i = 0; i < count; ++i) memcpy(&filtered->bytes[i * components], &filter.decoded[i * 4], components);
        *out = encodeMeshoptAttributes(filter.encoded.data(), count, 4, MeshoptFilter::Octahedral);
        return true;
    }
    if ((use & kVertex) || ((use & kData) && stride % 4 == 0)) {
        if (stride % 4 != 0 || stride > 256) return false;
        *out = encodeMeshoptAttributes(data, count, stride);
        return true;
    }
    if (use & (kTriangleIndices | kOtherIndices)) {
        if (stride != 2 && stride != 4) return false;  // 8-bit indices stay as they are
        std::vector<uint32_t> idx(count);
        for (size_t i = 0; i < count; ++i) {
            if (stride == 2) {
                uint16_t x;
                memcpy(&x, data + 2 * i, 2);
                idx[i] = x;
            } else {
                memcpy(&idx[i], data + 4 * i, 4);
            }
        }
        bool triangles = use == kTriangleIndices && count % 3 == 0;
        *out = encodeMeshoptIndices(idx.data(), idx.size(), stride, triangles ? MeshoptMode::Triangles : MeshoptMode::Indices);
        return true;
    }
    return false;
}

}  // namespace gltflod
