// Internal: the glTF document as read (JSON tree kept as is, buffer bytes loaded), accessor
// decoding, and the writer. The pipeline edits the JSON by appending objects only, so every
// property this tool does not know survives by construction.
#pragma once

#include "gltflod.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace gltflod {

// Insertion-ordered, so the output keeps the input's key order.
using Json = nlohmann::ordered_json;

struct Document {
    std::string path;  // as given, used in messages
    std::string dir;   // folder of the input, for relative URIs ("" = current folder)
    Json json;
    std::vector<std::vector<uint8_t>> buffers;  // buffers[i] holds exactly buffers[i].byteLength bytes (empty for a meshopt fallback buffer)
    std::vector<std::string> input_files;  // the file and every external buffer file read
    std::vector<std::string> warnings;
};

// Reads a .gltf (external or data: URIs) or .glb file. Checks the structure this tool relies on
// (buffers, bufferViews) and the required extensions. Throws Error naming the file and object.
Document readDocument(const std::string& path);

// The elements of one accessor, decoded densely (sparse substitution applied), bytes as stored.
struct AccessorData {
    int component_type = 0;   // 5120..5126
    uint32_t components = 0;  // per element: 1 for SCALAR ... 16 for MAT4
    uint32_t elem_size = 0;   // bytes per element, with the matrix column padding of the spec
    size_t count = 0;
    bool normalized = false;
    std::string type;            // "SCALAR", "VEC3", ...
    std::vector<uint8_t> bytes;  // count * elem_size
};

// Byte size of a component type, 0 when invalid.
uint32_t componentSize(int component_type);
// Components of an accessor type ("VEC3" -> 3), 0 when invalid.
uint32_t componentCount(const std::string& type);

// Decodes accessors[index]; `where` names the referring object for messages.
AccessorData readAccessor(const Document& doc, int64_t index, const std::string& where);

// The elements order[0..n) of a, bytes copied (compaction and reordering of vertex streams).
AccessorData gatherElements(const AccessorData& a, const std::vector<uint32_t>& order);

// Component j of element i as a number: the stored value, not normalized.
double rawComponent(const AccessorData& a, size_t i, uint32_t j);
// Sets accessor.min / accessor.max to the stored values of a (integers as integers, as the spec
// wants also for normalized accessors).
void setBounds(Json& accessor, const AccessorData& a);

// Positions as float x3 (normalized integers mapped per the glTF spec). Requires a VEC3 accessor.
std::vector<float> positionsAsFloat(const AccessorData& a, const std::string& where);

// Index values as uint32 (unsigned byte/short/int SCALAR).
std::vector<uint32_t> indicesAsUint32(const AccessorData& a, const std::string& where);

// Writes the document: every buffer (doc.buffers, one per JSON buffer) is merged into one
// buffer, bufferViews are remapped, and the result goes to out_path as .glb (one BIN chunk) or
// .gltf (+ <stem>.bin beside it). External images are copied beside a .gltf/.glb written to
// another folder, keeping their relative paths. Every file goes through a temporary file renamed
// at the end. Throws Error(ErrorKind::Output) when it cannot write; adds warnings to `warnings`.
// Returns the size of the main output file in bytes.
uint64_t writeDocument(const Document& doc, const Json& json, const std::vector<std::vector<uint8_t>>& buffers,
                       const std::string& out_path, std::vector<std::string>* warnings);

// Helpers for messages and lookups on a const JSON tree (never inserts).
inline const Json* member(const Json& j, const char* key) {
    if (!j.is_object()) return nullptr;
    auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
}
// An integer member, or `fallback` when absent; throws when present but not an integer.
int64_t intMember(const Json& j, const char* key, int64_t fallback, const std::string& where);

// Percent-decodes a relative URI into a file path.
std::string uriToPath(const std::string& uri);

// Appends `bin` (padded to 4 bytes) as a new buffer of the document: doc.buffers and the JSON.
// Nothing when bin is empty.
void appendBuffer(Document& doc, std::vector<uint8_t> bin);

// True for the extensions gltf-lod passes through untouched: known, and known to refer to no
// accessor, bufferView or buffer by index (EXT_mesh_gpu_instancing's accessors are followed).
bool passThroughExtension(const std::string& name);

// Appends bufferViews and accessors to a JSON tree and their bytes to one buffer (index `buffer`,
// bytes in `bin`). Every view starts on a 4-byte boundary; vertex views (target 34962) always get
// a byteStride, padded to a multiple of 4 (glTF 2.0, "Data Alignment").
class Appender {
public:
    Appender(Json& json, std::vector<uint8_t>& bin, int64_t buffer) : json_(json), bin_(bin), buffer_(buffer) {}
    // A view of count elements of elem bytes; target 34962 (vertices), 34963 (indices) or 0.
    int64_t view(const uint8_t* data, size_t elem, size_t count, int target);
    // A vertex attribute accessor; min/max (as stored, per the spec) when asked.
    int64_t attribute(const AccessorData& a, bool with_bounds);
    // An index accessor: unsigned short when vertex_count <= 65535 (below the restart value).
    int64_t indices(const std::vector<uint32_t>& idx, uint32_t vertex_count);

private:
    Json& json_;
    std::vector<uint8_t>& bin_;
    int64_t buffer_;
};

// ---- Output compression (src/compress.cpp) ----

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

// ---- Level chains (src/lod_chain.cpp) ----

// Triangle targets for a mesh of `triangles` triangles under options: strictly decreasing, each
// below `triangles` and at least options.min_triangles (and 1). May be empty.
std::vector<uint32_t> levelTargets(const LodOptions& options, uint32_t triangles);

// Which simplified levels to keep, as indices into `levels`: strictly fewer triangles than the
// previous kept level (the input first), at least min_triangles, and the chain ends before the
// first level whose error / bbox_diagonal exceeds max_error (when set); `cut` is that level.
struct KeptLevels {
    std::vector<size_t> levels;
    size_t cut = SIZE_MAX;
};
KeptLevels keptLevels(const std::vector<LodLevel>& levels, uint32_t input_triangles, float bbox_diagonal,
                      const LodOptions& options);

// How many levels the options ask of a mesh of `triangles` triangles.
uint32_t levelsAsked(const LodOptions& options, uint32_t triangles);

// Why a chain has fewer levels than asked: reason is "error_cap", "seams", "topology" or
// "min_triangles"; detail is one sentence naming the levels made and the cause.
struct ShortChain {
    std::string reason, detail;
};
ShortChain explainShortChain(const LodOptions& options, const std::vector<uint32_t>& targets,
                             const std::vector<LodLevel>& levels, const KeptLevels& kept, const SimplifyStats& stats,
                             float bbox_diagonal);

// MSFT_screencoverage for LOD0 and the levels with these errors (mesh units, nondecreasing):
// errors.size() + 1 strictly decreasing values, the last 0. See lod_chain.cpp for the formula.
std::vector<double> screenCoverage(const std::vector<float>& level_errors, float bounding_radius);

}  // namespace gltflod
