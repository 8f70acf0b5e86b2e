// Internal: output compression (--quantize, --draco, --meshopt) as a plan on the streams the run
// holds in memory (Document::new_accessors): every step decides on streams and makes new ones;
// nothing is written until repack emits each surviving stream once. compress.cpp orders the
// steps; each has a file of its own: quantize.cpp (KHR_mesh_quantization), draco_compress.cpp
// (KHR_draco_mesh_compression), meshopt_compress.cpp (vertex order and the EXT_meshopt_compression
// encoding of a view), repack.cpp (the emission). The layout rules are in docs/ARCHITECTURE.md
// ("Compression").
#pragma once

#include "document.h"
#include "meshopt_io.h"

#include <cstdint>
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

// Applies options.draco / options.meshopt / options.quantize to the run's document (its JSON, its
// input buffers and the LOD streams in doc.new_accessors) and emits it: every triangle primitive
// of every mesh is encoded, then accessors and bufferViews nothing refers to are dropped and
// every stream is written once (one tightly packed view per accessor) into buffer 0, plus the
// meshopt fallback buffer. `groups` lists the meshes that share one grid (a mesh and its LOD
// meshes); meshes in no group get their own. Warnings are appended.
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

// A float skin weight that can go on a grid of [0, 1]. Exporters that normalise in float leave
// weights a few ulps outside it (RobotExpressive has 1.0000001); those round onto the grid's end
// like any other value. Farther out the data is not a weight, and the sets stay lossless.
inline bool weightOnGrid(float w) { return w >= -1e-6f && w <= 1.0f + 1e-6f; }

// quantize.cpp: groups whose meshes nodes show with the same skin, merged into one (in the order
// of their first group): a skin has one set of inverse bind matrices, so all its meshes must
// share the position grid folded into them.
std::vector<MeshGroup> mergeBySkin(const Json& json, std::vector<MeshGroup> groups);

// ---- The steps, in the order compressDocument runs them ----

// quantize.cpp: KHR_mesh_quantization, decided per mesh group on the streams (one position grid
// per group); the quantized streams are new accessors, the 8-bit NORMAL and TANGENT ones marked
// unit_vectors for meshopt's OCTAHEDRAL filter.
void quantizePass(Document& doc, const std::vector<MeshGroup>& groups, std::vector<std::string>& warnings, CompressStats& stats);

// draco_compress.cpp: every triangle primitive as KHR_draco_mesh_compression (one grid per group
// and semantic); the decoded streams are new accessors, the payloads new views. options.cancel is
// read before each primitive is prepared and before each is encoded (one encode, once started,
// runs to its end: Draco's encoder has no way to be interrupted).
void dracoPass(Document& doc, const std::vector<MeshGroup>& groups, const LodOptions& options, std::vector<std::string>& warnings,
               CompressStats& stats);

// How an accessor is referenced.
enum Use : uint8_t { kVertex = 1, kTriangleIndices = 2, kOtherIndices = 4, kData = 8 };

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

// meshopt_compress.cpp: vertex-cache and first-use order for every indexed triangle primitive
// whose streams no other primitive uses (the reordered streams are new accessors); returns the
// number reordered. `cancel` (LodOptions::cancel) is read before each primitive.
uint32_t reorderForMeshopt(Document& doc, const std::atomic<bool>* cancel = nullptr);

// meshopt_compress.cpp: the EXT_meshopt_compression encoding of one view: count elements of
// `stride` bytes at data (the layout viewLayout gives), the one accessor on it used as `use`.
// `octahedral` (the 8-bit NORMAL/TANGENT stream itself, or null) asks for the OCTAHEDRAL filter,
// applied when the stride is 4; *filtered then receives what a reader decodes, which the
// accessor's min/max describe. False when the view stays as it is (8-bit indices, strides the
// codec does not take, no elements).
bool encodeMeshoptView(const uint8_t* data, size_t stride, size_t count, uint8_t use, const AccessorData* octahedral,
                       MeshoptEncoded* out, AccessorData* filtered);

// repack.cpp, the emission of every compressed run: drops every accessor and bufferView nothing
// refers to and writes the rest, input and new, once each, in id order, into one buffer: one
// tightly packed view per accessor (vertex views with a 4-aligned byteStride), sparse accessors
// without a base view kept sparse, image and Draco views copied as they are. With `meshopt`,
// every view the codec takes is EXT_meshopt_compression-encoded as it is written (with
// `filters`, --quantize's unit vectors through OCTAHEDRAL), its layout in the fallback buffer 1.
// Returns the number of views encoded. `cancel` (LodOptions::cancel) is read before each accessor
// is written (and so before each meshopt encoding): a cancelled run throws Error(Cancelled).
uint32_t repack(Document& doc, bool meshopt, bool filters, const std::atomic<bool>* cancel = nullptr);

// ---------------------------------------------------------------------------------------------
// Position quantization for --quantize (KHR_mesh_quantization)
// ---------------------------------------------------------------------------------------------
//
// Node-transform convention: quantized positions are q = round((p - offset) / range * (2^bits-1))
// per component, returned as unsigned short x4 (w = 0); the accessor is an unsigned short VEC3
// whose view pads each element to 8 bytes, 4-aligned as vertex attributes must be. The dequantization is a node transform, uniform so that normals and
// tangents stay correct: D = translate(offset) x scale(node_scale), composed into the node's own
// transform (M becomes M x D).
//   - unnormalized (default, as gltfpack): the accessor is UNSIGNED_SHORT, normalized false,
//     node_scale = range / (2^bits - 1);
//   - normalized: UNSIGNED_SHORT, normalized true (decoded q / 65535),
//     node_scale = range * 65535 / (2^bits - 1).
// The transform goes on the nodes that show the mesh group, when they have no children and no
// animated transform (the <name>_LOD0 and _LODk nodes the pipeline made have neither), so every
// level gets the same transform; one grid per mesh group (computed over all primitives and levels)
// keeps levels and primitive borders crack free. Accessor min/max are the quantized integers.
// Morph target POSITION deltas use the same scale without the offset (signed short). Skinned
// meshes ignore node transforms: there the dequantization is folded into inverseBindMatrices
// instead (or positions stay float). See positionBlocker in quantize.cpp and ARCHITECTURE.md.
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
