// Internal: LOD assembly. Level targets, kept levels and screen coverage (lod_chain.cpp); the
// levels of one mesh (mesh_levels.cpp); the LOD meshes, the MSFT_lod nodes and their weight
// channels in the document (lod_nodes.cpp).
#pragma once

#include "document.h"

#include <cstdint>
#include <cstddef>
#include <string>
#include <unordered_map>
#include <vector>

namespace gltflod {

// ---- Level chains (lod_chain.cpp) ----

// Triangle targets for a mesh of `triangles` triangles under options: strictly decreasing, each
// below `triangles` and at least options.min_triangles (and 1). May be empty.
std::vector<uint32_t> levelTargets(const LodOptions& options, uint32_t triangles);

// Which simplified levels to keep, as indices into `levels`: strictly fewer triangles than the
// previous kept level (the input first), at least min_triangles, and the chain ends before the
// first level whose error / bbox_diagonal exceeds max_error (when set); `cut` is that level.
struct KeptLevels {
    std::vector<size_t> levels;
    size_t cut = SIZE_MAX;
    bool ratio_cut = false;  // the cut is the cliff rule's (max_error_ratio), not the error cap's
};
KeptLevels keptLevels(const std::vector<LodLevel>& levels, uint32_t input_triangles, float bbox_diagonal,
                      const LodOptions& options);

// How many levels the options ask of a mesh of `triangles` triangles.
uint32_t levelsAsked(const LodOptions& options, uint32_t triangles);

// Why a chain has fewer levels than asked: reason is "error_cap", "error_ratio", "seams", "topology" or
// "min_triangles"; detail is one sentence naming the levels made and the cause.
struct ShortChain {
    std::string reason, detail;
};
ShortChain explainShortChain(const LodOptions& options, const std::vector<uint32_t>& targets,
                             const std::vector<LodLevel>& levels, const KeptLevels& kept, const SimplifyStats& stats,
                             float bbox_diagonal);

// MSFT_screencoverage for LOD0 and the levels with these errors (mesh units, nondecreasing), a
// level being acceptable when its error spans at most pixel_fraction of the viewport height:
// errors.size() + 1 strictly decreasing values in (0, 1], the last 0. See lod_chain.cpp.
std::vector<double> screenCoverage(const std::vector<float>& level_errors, float bounding_radius, double pixel_fraction);

// ---- The error cap's scale (error_cap.cpp) ----

// A node's column-major 4x4 local matrix (matrix, or TRS); identity where malformed.
void nodeLocalMatrix(const Json& node, double m[16]);

// Per mesh: the factor (>= 1) by which the error cap relative to the mesh's own diagonal is
// widened, so that it is the cap relative to the bounding-box diagonal of the whole scene as shown
// (node transforms applied), seen at the mesh's largest scale.
std::vector<float> capScales(const Document& doc, size_t mesh_count);

// ---- The levels of one mesh (mesh_levels.cpp) ----

// One vertex stream of a primitive: where it came from and its elements, as stored.
struct Stream {
    std::string name;     // attribute semantic
    int64_t source = -1;  // original accessor
    AccessorData data;
};

// One primitive of one LOD mesh.
struct LevelPrim {
    size_t prim = 0;             // index in the original mesh.primitives
    bool pass_through = false;   // points/lines (or no POSITION): the original primitive as is
    uint32_t vertex_count = 0;   // vertices the indices refer to
    uint32_t used_vertices = 0;  // of which the indices use
    std::vector<uint32_t> indices;
    std::vector<Stream> attributes;            // compacted levels only
    std::vector<std::vector<Stream>> targets;  // compacted levels only, per morph target
};

struct BuiltLevel {
    std::vector<LevelPrim> prims;
    LodLevelReport report;
    float error = 0;  // mesh units
};

struct MeshResult {
    bool has_triangles = false;
    MeshLodReport report;
    std::vector<BuiltLevel> levels;
    float radius = 0;
    std::vector<std::string> warnings;
    SimplifyStop stop = SimplifyStop::kReached;  // why the chain's greedy run ended (the report's short levels)
};

// The triangles of meshes[m]'s triangle primitives in one vertex space, primitive after
// primitive as processMesh joins them: x, y, z per vertex and three indices per triangle (strips
// and fans as lists). Points, lines and primitives without POSITION are left out. Throws Error
// naming the file and the primitive.
struct MeshTriangles {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
};
MeshTriangles meshTriangles(const Document& doc, size_t m);

// Simplifies meshes[m] of doc into the levels options ask for, under the error cap
// options.max_error * cap_scale relative to the mesh's diagonal (reads the document, never writes
// it; safe to run for several meshes at once). Throws Error naming the file and the mesh.
MeshResult processMesh(const Document& doc, size_t m, const LodOptions& options, float cap_scale);

// ---- LOD meshes and nodes (lod_nodes.cpp) ----

// Appends, in the order of `work`, the LOD meshes of every mesh that got levels (named
// <mesh>_LOD<k>; their streams become new accessors of doc, moved out of `results`) and
// records them in results[m].report; the meshes' warnings go to `warnings`. Returns, per mesh,
// the meshes[] indices of its levels.
std::vector<std::vector<int64_t>> appendLodMeshes(Document& doc, std::vector<MeshResult>& results, const std::vector<size_t>& work,
                                                  bool share_vertices, std::vector<std::string>& warnings);

// Gives every node in node_mesh (its mesh, or -1) whose mesh has levels an MSFT_lod chain: the
// mesh (with skin, weights, instancing) moves to a new last child <name>_LOD0 that carries
// MSFT_lod and MSFT_screencoverage; <name>_LOD1..n point at the LOD meshes and are in no scene.
// Morph weight channels follow the mesh to LOD0, with a copy per LOD node; MSFT_lod goes into
// extensionsUsed.
// pixel_fraction: LodOptions::pixel_error / viewport_height, for MSFT_screencoverage.
// as_nodes (--emit nodes): no MSFT_lod; <name>_LOD1..n are children of the node too, after LOD0,
// each with KHR_node_visibility {"visible": false} (in extensionsUsed, not required).
void attachLodNodes(Json& json, const std::vector<int64_t>& node_mesh, const std::vector<std::vector<int64_t>>& lod_meshes,
                    std::vector<MeshResult>& results, double pixel_fraction, bool as_nodes = false);

// --existing-lods merge: gives json.nodes[lod0] the chain MSFT_lod {ids: level_nodes} with
// extras MSFT_screencoverage and lod_errors from r's levels (their errors, mesh units, and
// r.radius) exactly as attachLodNodes derives them, fills r.report.levels' switching, and puts
// MSFT_lod in extensionsUsed. No node is added or moved.
// emit "nodes": no MSFT_lod; the level nodes (siblings of lod0 already) get KHR_node_visibility
// {"visible": false}, which goes in extensionsUsed, as attachLodNodes' layout. emit "files": only
// the report's switching; the JSON is left as it is (each level is a file of its own).
void attachAuthoredChain(Json& json, size_t lod0, const std::vector<int64_t>& level_nodes, MeshResult& r, double pixel_fraction,
                         const std::string& emit);

// ---- Authored chains (existing_lods.cpp, --existing-lods rebuild and merge) ----

// Drops every MSFT_lod chain of json before the run: the extension and the extras
// MSFT_screencoverage and lod_errors leave the LOD0 node, its level nodes are removed (those in
// no scene's tree, without children, not a joint; others only lose their mesh), node references
// renumbered (scenes, children, skins, animation channels; a channel on a removed node goes). In
// gltf-lod's own layout (a LOD0 node <parent name>_LOD0 without transform or children, under a
// node without a mesh) the mesh, skin, weights, instancing and weight channels go back to the
// parent, which so gets the new chain in the same layout. Returns the number of chains dropped.
size_t dropAuthoredChains(Json& json);

// --existing-lods merge, the decision: the groups of sibling nodes named <base>_LOD0, <base>_LOD1,
// ... (the names Unity's importer reads, as Blender, Maya and Unity exports write them; under one
// parent, or all scene roots), from the JSON alone, so that levelFileCount (--print-outputs) finds
// the groups the run merges. A group is refused (`refused` says why, naming the node) when it has no
// _LOD0, when two nodes claim one number, when LOD0 has no mesh or extras that are not an object,
// when a level node has children, a camera, an extension other than EXT_mesh_gpu_instancing and
// KHR_node_visibility (which a merged level loses: --emit nodes' layout hides the levels with it), no
// mesh, is a joint or animated (TRS, or any KHR_animation_pointer into it), has another local
// transform, skin or instancing than LOD0, is in a scene LOD0 is not in, or when a mesh of the group
// has no triangles (hasTriangles: counts, not data). With emit "files" also when a level is the
// target of a weights channel or its mesh has another number of morph targets than LOD0's: a level
// file shows the level's mesh on LOD0's node, with LOD0's weights. Nodes in an MSFT_lod chain
// already are not looked at; a lone _LOD0 is no group. Not validated JSON must not crash it (it may
// throw nlohmann's exceptions on malformed JSON, which the run refuses anyway).
struct NamedLodGroup {
    std::string base;
    int64_t parent = -1;            // the parent node, -1: the scenes' roots
    std::vector<size_t> nodes;      // in the order of their numbers: _LOD0 first when it is there
    std::vector<uint32_t> numbers;  // each node's <n>
    std::string refused;            // why the group is left as it is; empty: it is merged
};
struct NamedLodGroups {
    std::vector<NamedLodGroup> groups;  // in the order of each group's first node
    std::vector<std::string> near;      // nodes named like a level but not <name>_LOD<n> (Chair_lod1), as labels
};
NamedLodGroups namedLodGroups(const Json& json, const std::string& emit);

// --existing-lods merge: every group namedLodGroups accepts becomes one chain on the _LOD0 node,
// its levels the other nodes in the order of their numbers (gaps closed up, with a warning). Each
// level's error is measured against LOD0 in LOD0's mesh space (boundLevelErrors, the tolerance and
// floor of options.simplify, as gltf-lod's own levels are measured), and the coverage follows from
// it as for gltf-lod's levels (attachAuthoredChain). No mesh is changed. The layout follows
// options.emit:
// - msft_lod: MSFT_lod on _LOD0; the level nodes leave their parent's children (or the scenes'
//   roots): they are in no scene, as MSFT_lod wants.
// - nodes: --emit nodes' layout: the level nodes stay where they are (siblings of _LOD0, in the
//   scene), hidden by KHR_node_visibility {"visible": false}, and _LOD0 gets the same extras.
// - files: the level nodes leave the scene as for msft_lod and lose their mesh, skin, weights and
//   instancing (the node objects stay, so that no node reference moves); nothing is added to
//   _LOD0: writeLevelFiles shows level k's mesh on it in the k-th level file (MergedChains::meshes).
// A group whose meshes cannot be read or measured (after validation and hasTriangles hardly
// reachable: a mesh over 2^31 vertices, a distance that is not finite) is left as it is with a
// warning; with emit "files" it is an Input error, since levelFileCount counted it as merged. A
// level with no fewer triangles than the one before is kept in the names' order, with a warning.
// Returns one report per merged chain (the LOD0 mesh, its levels with errors in mesh units, `error`
// still relative to the LOD0 mesh's diagonal), the LOD0 nodes and each chain's meshes; warnings
// are appended.
struct MergedChains {
    std::vector<MeshLodReport> reports;
    std::vector<size_t> lod0_nodes;
    std::vector<std::vector<int64_t>> meshes;  // each chain's meshes, LOD0's first: authored, never simplified
};
MergedChains mergeNamedLods(Document& doc, const LodOptions& options, std::vector<std::string>& warnings);

// ---- One file per level (emit_files.cpp, --emit files) ----

// <output stem>_LOD<level><output extension>.
std::string levelFilePath(const std::string& output, size_t level);

struct ResolvedConfig;  // config.h

// --emit files (config.base.options.emit; 0 otherwise): how many level files a run on the input
// `path` writes, from its JSON as read (not validated: what is malformed is skipped, and nothing
// throws): the most levels any mesh a node shows asks for after its rules and hints (skipped
// meshes and, with --existing-lods keep, authored chains' meshes not counted), and with
// --existing-lods merge the levels of every group namedLodGroups accepts (their meshes not
// counted otherwise), found on a repaired copy (repairDocument), as the run finds them. The run writes
// exactly this many (a chain that ends sooner shows its coarsest level in the files after it), so
// that --print-outputs, which knows only the JSON, names every file a build system must declare.
size_t levelFileCount(const ResolvedConfig& config, const std::string& path, const Json& json);

// The JSON and buffers of level `level`'s file (0 = LOD0), from the emitted document: every node
// with levels shows node_levels[node][level - 1] (the coarsest it has when its chain is shorter):
// a made chain's LOD meshes on the node that showed the mesh, a merged chain's authored levels on
// its _LOD0 node (nodeLevels, pipeline.cpp). Meshes no node shows are dropped unless keep_mesh marks them (the input's meshes no
// node showed), and so are the accessors and bufferViews nothing refers to; the views left are
// packed into one buffer (no uri: the writer names it); meshopt views' compressed bytes go there
// too and their decoded layouts into one fallback buffer of the file's own (buffers[1], empty).
// With an extension gltf-lod does not know, nothing is dropped.
// `shared` (a .gltf output, sharedBuffer): a range whose bytes are in it is not packed but refers
// to it, as a buffer after the file's own and its fallback (shared_buffer; empty in `buffers`,
// byteLength set, no uri: the writer names it).
struct SourceRange {  // bytes of the emitted document: buffers[buffer][offset, offset + length)
    size_t buffer = 0;
    uint64_t offset = 0, length = 0;
};
struct SharedBuffer {
    std::vector<uint8_t> data;                                 // each range 4-aligned
    std::unordered_map<size_t, std::vector<uint64_t>> ranges;  // hash of the bytes -> offsets in data
};
struct LevelFile {
    Json json;
    std::vector<std::vector<uint8_t>> buffers;
    std::vector<SourceRange> packed;  // every range packed (shared or not), in the order of the views
    int64_t shared_buffer = -1;       // the index of the shared buffer in json and buffers, if used
};
LevelFile levelFile(const Json& json, const std::vector<std::vector<uint8_t>>& buffers, const std::vector<std::vector<int64_t>>& node_levels,
                    size_t level, const std::vector<uint8_t>& keep_mesh, const SharedBuffer* shared = nullptr);

// --emit files with a .gltf output: the bytes that two or more of the files use (`files`: each
// file's LevelFile::packed, the ranges of `buffers`), each once, whatever views they came from:
// equal bytes are found by comparing them (a hash only buckets them).
SharedBuffer sharedBuffer(const std::vector<std::vector<SourceRange>>& files, const std::vector<std::vector<uint8_t>>& buffers);
// The offset of bytes equal to p[0, n) in shared.data, -1 if there are none.
int64_t findShared(const SharedBuffer& shared, const uint8_t* p, uint64_t n);
// The shared buffer's file beside a .gltf `output`: <stem>_shared.bin (another name if an image
// of `json` has that one). A loader fetches a buffer whole, so the shared data has a file of its
// own: a level file that referred to LOD0's <stem>.bin would download LOD0's meshes.
std::string sharedBufferPath(const std::string& output, const Json& json);

}  // namespace gltflod
