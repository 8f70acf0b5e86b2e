// Internal: output compression (--quantize, --draco, --meshopt), run on the finished document.
// compress.cpp orders the steps; each has a file of its own: quantize.cpp
// (KHR_mesh_quantization), draco_compress.cpp (KHR_draco_mesh_compression), repack.cpp (unused
// accessors and bufferViews dropped, data repacked), meshopt_compress.cpp (vertex order for the
// codec, EXT_meshopt_compression). The layout rules are in docs/ARCHITECTURE.md ("Compression").
#pragma once

#include "document.h"

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace gltflod {

// The meshes[] indices that share one quantization grid: a mesh and its LOD meshes.
using MeshGroup = std::vector<int64_t>;

struct CompressStats {
    uint32_t draco_primitives = 0;         // encoded with KHR_draco_mesh_compression
    uint32_t uncompressed_primitives = 0;  // triangle primitives left as they were (warned)
    uint32_t meshopt_views = 0;            // bufferViews with EXT_meshopt_compression
    uint32_t quantized_meshes = 0;         // meshes with attributes quantized (KHR_mesh_quantization)
    uint32_t quantized_rotations = 0;      // animation rotation outputs as normalized shorts
    double ms = 0;
};

// Applies options.draco / options.meshopt / options.quantize to the finished document (doc.json
// and doc.buffers, one entry per JSON buffer): every triangle primitive of every mesh is encoded,
// then accessors and bufferViews nothing refers to are dropped and the data is repacked (one
// tightly packed view per accessor) into buffer 0, plus the meshopt fallback buffer. `groups`
// lists the meshes that share one grid; meshes in no group get their own. Warnings are appended.
CompressStats compressDocument(Document& doc, const std::vector<MeshGroup>& groups, const LodOptions& options,
                               std::vector<std::string>& warnings);

// ---- Shared by the steps (compress.cpp) ----

// Every mesh in exactly one group: the given groups, then one group per remaining mesh.
std::vector<MeshGroup> allGroups(const Json& json, const std::vector<MeshGroup>& groups);

// Skin weights of one vertex (all WEIGHTS_n sets together) on the grid k / steps: each weight
// rounded down, then the units still missing go to the largest fractional parts (stable), so that
// the integers sum to `steps` exactly when the weights summed to one (within 1e-3); otherwise each
// weight is rounded to nearest. Every weight moves by less than one step.
void roundWeights(const std::vector<float>& w, double steps, std::vector<long>& q);

// ---- The steps, in the order compressDocument runs them ----

// quantize.cpp: KHR_mesh_quantization. unit_vectors receives the accessors made of NORMAL and
// TANGENT (8-bit, for meshopt's OCTAHEDRAL filter).
void quantizePass(Document& doc, const std::vector<MeshGroup>& groups, std::vector<std::string>& warnings, CompressStats& stats,
                  std::set<int64_t>* unit_vectors);

// draco_compress.cpp: every triangle primitive as KHR_draco_mesh_compression.
void dracoPass(Document& doc, const std::vector<MeshGroup>& groups, const LodOptions& options, std::vector<std::string>& warnings,
               CompressStats& stats);

// repack.cpp
enum Use : uint8_t { kVertex = 1, kTriangleIndices = 2, kOtherIndices = 4, kData = 8 };

// What one repacked bufferView holds, for the meshopt pass.
struct ViewInfo {
    uint8_t use = 0;    // Use bits of its one accessor; 0 = raw bytes (images, sparse, Draco)
    uint32_t elem = 0;  // element size in bytes (the stride for vertex views)
    uint64_t count = 0;
    int component_type = 0;
    bool unit_vectors = false;  // an 8-bit NORMAL or TANGENT from --quantize: the OCTAHEDRAL filter fits
    int64_t accessor = -1;      // the accessor on it (new numbering)
};

// Visits every accessor reference this tool knows: fn(json value holding the index, use).
template <typename F>
void forEachAccessorRef(Json& json, F fn) {
    if (json.contains("meshes"))
        for (Json& mesh : json["meshes"]) {
            if (!mesh.contains("primitives")) continue;
            for (Json& prim : mesh["primitives"]) {
                int64_t mode = primitiveMode(prim);
                if (prim.contains("attributes"))
                    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) fn(it.value(), kVertex);
                if (prim.contains("targets"))
                    for (Json& t : prim["targets"])
                        for (auto it = t.begin(); it != t.end(); ++it) fn(it.value(), kVertex);
                if (prim.contains("indices")) fn(prim["indices"], mode == kGltfTriangles ? kTriangleIndices : kOtherIndices);
            }
        }
    if (json.contains("skins"))
        for (Json& skin : json["skins"])
            if (skin.contains("inverseBindMatrices")) fn(skin["inverseBindMatrices"], kData);
    if (json.contains("animations"))
        for (Json& anim : json["animations"])
            if (anim.contains("samplers"))
                for (Json& s : anim["samplers"]) {
                    if (s.contains("input")) fn(s["input"], kData);
                    if (s.contains("output")) fn(s["output"], kData);
                }
    if (json.contains("nodes"))
        for (Json& node : json["nodes"]) {
            if (!node.contains("extensions") || !node["extensions"].contains("EXT_mesh_gpu_instancing")) continue;
            Json& inst = node["extensions"]["EXT_mesh_gpu_instancing"];
            if (inst.contains("attributes"))
                for (auto it = inst["attributes"].begin(); it != inst["attributes"].end(); ++it) fn(it.value(), kData);
        }
}

// An extension in use that may refer to accessors, bufferViews or buffers in ways this tool does
// not follow; "" when there is none.
std::string unknownExtension(const Json& json);

// Drops every accessor and bufferView nothing refers to and rewrites the data into one buffer:
// one tightly packed view per accessor (vertex views with a 4-aligned byteStride), sparse
// accessors without a base view kept sparse, image and Draco views copied as they are.
std::vector<ViewInfo> repack(Document& doc, const std::set<int64_t>& unit_vectors);

// meshopt_compress.cpp: vertex-cache and first-use order for every indexed triangle primitive
// whose vertex accessors no other primitive uses; returns the number reordered.
uint32_t reorderForMeshopt(Document& doc, std::set<int64_t>& unit_vectors);
// EXT_meshopt_compression on every view of a repacked document.
void meshoptPass(Document& doc, const std::vector<ViewInfo>& info, bool filters, CompressStats& stats);

// ---------------------------------------------------------------------------------------------
// Position quantization for --quantize (KHR_mesh_quantization)
// ---------------------------------------------------------------------------------------------
//
// Node-transform convention: quantized positions are q = round((p - offset) / range * (2^bits-1))
// per component, stored as unsigned short x4 (w = 0, so the byteStride is 8, 4-aligned as vertex
// attributes must be). The dequantization is a node transform, uniform so that normals and
// tangents stay correct: translation = offset, scale = node_scale on all three axes.
//   - unnormalized (default, as gltfpack): the accessor is UNSIGNED_SHORT, normalized false,
//     node_scale = range / (2^bits - 1);
//   - normalized: UNSIGNED_SHORT, normalized true (decoded q / 65535),
//     node_scale = range * 65535 / (2^bits - 1).
// The transform goes on a NEW child node that holds the mesh (the original node keeps its TRS and
// children, which must not be scaled); with MSFT_lod, every level node gets the same transform,
// and one grid per mesh (computed over all primitives) keeps levels and primitive borders crack
// free. Accessor min/max are the quantized integers. Morph target POSITION deltas use the same
// scale without the offset (signed short). Skinned meshes ignore node transforms: there the
// dequantization has to be folded into inverseBindMatrices instead (or positions left float).
struct PositionGrid {
    float offset[3] = {0.0f, 0.0f, 0.0f};  // bounding-box minimum
    float range = 0.0f;                    // largest bounding-box extent (0 for a single point)
    float node_scale = 1.0f;               // see above
    uint32_t bits = 14;
    bool normalized = false;
};

// The grid of vertex_count float x3 positions, positions_stride bytes apart; 1 <= bits <= 16.
PositionGrid positionGrid(const float* positions, size_t vertex_count, size_t positions_stride, uint32_t bits = 14,
                          bool normalized = false);

// Quantizes on `grid` (positions outside its box are clamped): 4 uint16 per vertex, w = 0.
std::vector<uint16_t> quantizePositions(const float* positions, size_t vertex_count, size_t positions_stride,
                                        const PositionGrid& grid);

}  // namespace gltflod
