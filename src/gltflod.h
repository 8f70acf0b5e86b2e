// gltf-lod: glTF level-of-detail generation with the SESIMP simplifier.
//
// Public interface of the library. Everything works on flat arrays: positions are float x3 with a
// byte stride, triangles are uint32 index triples. The library never prints and never exits; the
// simplifier core cannot fail (it stops early and reports what it reached), while file-level code
// throws gltflod::Error with a message that names the file and the glTF object.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace gltflod {

constexpr const char* kVersion = "0.1.0";

// What went wrong, for the command line's exit code (the values are the exit codes). Warnings:
// LodOptions::warnings_as_errors was set and the run had warnings (nothing was written).
// Cancelled: LodOptions::cancel was set (nothing was written; the command line never sets it).
enum class ErrorKind { Usage = 1, Input = 2, Unsupported = 3, Output = 4, Warnings = 5, Cancelled = 6 };

struct Error : std::runtime_error {
    using std::runtime_error::runtime_error;  // ErrorKind::Input
    Error(ErrorKind error_kind, const std::string& message) : std::runtime_error(message), kind(error_kind) {}
    ErrorKind kind = ErrorKind::Input;
};

// ---------------------------------------------------------------------------------------------
// Simplifier (src/simplify.cpp, topology in src/topology.cpp)
// ---------------------------------------------------------------------------------------------

// A value-initialized SimplifyOptions is a safe default.
struct SimplifyOptions {
    // Boundary preservation weight of Eq. (8); larger keeps borders and seams tighter.
    float lambda = 1.0f;
    // Reject a collapse that turns any surviving face normal by more than this angle (degrees).
    float foldover_angle_deg = 90.0f;
    // Never move a border vertex (a vertex on an edge with one face).
    bool lock_border = false;
    // Optional: vertex_count bytes; a nonzero entry locks that vertex (and every vertex with the
    // same position). May be null.
    const uint8_t* vertex_lock = nullptr;
    // After a collapse, also refresh the cost of the vertices whose flaps changed (the 2-ring),
    // not just those whose 1-ring changed. See docs/ARCHITECTURE.md for the measured effect.
    bool refresh_flaps = false;

    // Attribute-aware seams. Vertices (ids) at one position are the wedges of one topological
    // vertex; an edge is a seam, which only collapses along itself, where the wedges on its two
    // sides differ. With vertex_class, wedges are compared by class instead of by id.
    // - vertex_class: vertex_count entries, or null (every id is its own class). Two vertices at
    //   one position with the same value are one wedge for topology. The values must be vertex
    //   ids at that position (the usual choice: the lowest id of the class).
    const uint32_t* vertex_class = nullptr;
    // - vertex_attributes: vertex_count x attribute_count floats, or null: the attributes that
    //   shading sees (e.g. normal, tangent, colour), pre-scaled so that the squared Euclidean
    //   distance is the error of showing one vertex's values instead of another's. When a face
    //   corner moves onto a vertex of several wedges of its class, it takes the nearest of them, and
    //   what that costs beyond the change along the collapsed edge is added to the cost (Eq. 4's
    //   units: face area x squared distance).
    const float* vertex_attributes = nullptr;
    size_t attribute_count = 0;
    // - vertex_uvs: vertex_count x 2 floats (the texture coordinates a texture uses), or null.
    //   Feed the texture deviation into the geometric guard: how far (mesh units) the point of
    //   the texture that was at the removed vertex moves on the surface. NaN: no texture there.
    const float* vertex_uvs = nullptr;

    // Geometric guard next to SESIMP's ranking. Every candidate collapse has a guard error e: the
    // distance (RMS over the planes it absorbed) from per-vertex quadrics of the original faces
    // plus border and seam planes, or the texture deviation if larger; relative to the
    // bounding-box diagonal. The run keeps a budget B, starting at 1e-5: collapses with
    // e <= guard_slack x B are ranked by SESIMP's cost; the others wait. When none fits, B rises
    // to the smallest waiting e. So no collapse moves the surface by more than the budget allows
    // while one that fits remains, and among those SESIMP decides. 0 turns the guard off (the
    // paper's ranking alone); values below 1 count as 1.
    float guard_slack = 1.4f;
    // With the guard on: never take a collapse whose guard error exceeds this (relative to the
    // bounding-box diagonal); the run stops there (SimplifyStop::kErrorCap). 0 = no cap.
    float max_error = 0.0f;
    // LodLevel::error: false (default) gives the tracked distance of the removed vertices (each
    // kept on the face nearest it among those that replaced its surroundings): a one-sided
    // distance from the original's vertices to the level, never below the exact one, at no extra
    // cost. true measures the symmetric distance instead (measureLevelErrors: BVH queries, about
    // as long as the simplification on big meshes).
    bool exact_error = false;
    // With the guard on: refuse a collapse after which a removed vertex (tracked on the face
    // nearest it) sits on a face that points away from its own input normal: a slab flattened
    // onto its other side, a thin part turned into a blade, a shell folded.
    bool tracked_orientation = true;
    // Refuse a collapse after which a new face points away from the input face nearest to it,
    // sampled at the centroids of its four half-size sub-triangles (the folded area of
    // foldedArea, which samples 16): a face bridging a gap, a recess or a thin part, a shell
    // pushed through its other side. One BVH over the input faces (about 40 bytes a face).
    bool surface_orientation = true;
    // With the guard on: a closed shell's volume change counts in the guard error, as
    // volume_weight x |V - V0| / |V0| x the shell's box diagonal (relative to the mesh's): a
    // collapse that flattens a slab or thins a post ranks behind those that keep volumes. Open,
    // non-manifold and flat shells are not guarded. 0 = off.
    float volume_weight = 0.25f;
    // LodLevel::error as boundLevelErrors measures it at each snapshot: an upper bound of the
    // symmetric Hausdorff distance, within (1 + bound_tolerance) of it above bound_floor
    // (relative to the bounding-box diagonal). Takes precedence over exact_error.
    bool bound_error = false;
    float bound_tolerance = 0.3f;
    // Under the cliff rule, each level kept and each level about to be refused is measured again
    // within (1 + fine_bound_tolerance): the cap is ratio x the previous level's lower bound, so
    // the slack of the bound would otherwise come off every step the rule allows.
    float fine_bound_tolerance = 0.05f;
    float bound_floor = 1e-4f;
    // The cliff rule: no level's error above max_error_ratio x the larger of the previous level's
    // error and error_ratio_floor (relative to the bounding-box diagonal). A level that would
    // have to go past it to reach its target ends where it is (LodLevel::ratio_capped), and the
    // next level starts from there. 0 = off. Needs the guard (guard_slack > 0).
    float max_error_ratio = 0.0f;
    float error_ratio_floor = 0.0f;
    // Under the cliff rule, the first level's cap: the larger of max_error_ratio x
    // error_ratio_floor and this (relative to the diagonal; gltfpack's default error limit is
    // 1 % of a mesh's extent). A level after one with no measurable error (at most
    // kFreeLevelError) gets this cap too: it is the chain's first real step.
    float first_level_error = 0.01f;
    // The bounding-box diagonal that relative options and errors refer to; 0: the input's. A run
    // that goes on from an earlier level (simplifyChain under the cliff rule) keeps the original's.
    float reference_diagonal = 0.0f;
    // With the guard on, a re-costing first takes a cheap lower bound of each candidate's guard
    // error (its quadric distance and the vertex's reach) and measures the fan distances only
    // where the bound may fit the budget (docs/ARCHITECTURE.md, "The guard error is measured
    // lazily"). The collapses are the same either way: false measures every candidate, the
    // reference the tests compare with. Not used under the cliff rule (max_error_ratio > 0):
    // there the two took different collapses on BrainStem, a defect not found yet.
    bool lazy_guard = true;

    // Parallel simplification of one big mesh (docs/ARCHITECTURE.md, "Spatial clusters"). When the
    // input has at least cluster_min_triangles faces (0 = never), every level whose start has at
    // least 2 x cluster_triangles live faces is made in two steps: the live faces, in the Morton
    // order of the input faces' centroids, are cut into floor(live / cluster_triangles) clusters,
    // whose interiors are simplified independently (vertices within one ring of another cluster
    // stay put) to a bit above their share of the level's target, then one serial greedy pass
    // over the whole mesh finishes the level across the cluster borders. The partition depends on
    // the mesh only: the output is the same for every thread count.
    uint32_t cluster_min_triangles = 300000;
    uint32_t cluster_triangles = 65536;
    // Threads for the clusters of one mesh (and the re-costing after them); 0 = hardware
    // threads. The output never depends on it. Meshes below cluster_min_triangles use one thread.
    unsigned threads = 1;
    // Optional: read every 4096 collapses; once true the run stops where it is, its levels are
    // the mesh as reached (not measured) and SimplifyStats::stop is kCancelled. May be set from
    // another thread.
    const std::atomic<bool>* cancel = nullptr;
};

struct LodLevel {
    std::vector<uint32_t> indices;  // triangle list, original vertex ids only
    uint32_t triangle_count = 0;    // = indices.size() / 3
    // Measured error in mesh units: by default the farthest removed vertex from the face it is
    // tracked on (a one-sided distance, original vertices to the level, never below the exact
    // one); with SimplifyOptions::exact_error, measureLevelErrors (symmetric).
    float error = 0.0f;
    // With bound_error, the largest distance measured (mesh units): a lower bound of the
    // Hausdorff distance (the bound itself below bound_floor, where it stops refining); otherwise
    // the error. The cliff rule caps a bounded level at ratio x the previous level's, so that the
    // step between their Hausdorff distances keeps the ratio whatever the bounds' slack.
    float error_lower = 0.0f;
    // error is an upper bound of the symmetric Hausdorff distance (bound_error, its budget not spent).
    bool error_bounded = false;
    // Under the cliff rule: error and error_lower come from the bound at fine_bound_tolerance.
    bool fine_error = false;
    // The largest guard error (relative to the bounding-box diagonal) among the collapses that
    // made this level: the bucket bound the level stayed within.
    float guard_error = 0.0f;
    // The cliff rule (SimplifyOptions::max_error_ratio) ended this level above its target.
    bool ratio_capped = false;
};

// What the cliff rule scales a level's cap from: the previous level's lower bound when the
// level's error is a bound, else the previous level's error (like with like). Simplifier::run
// keeps the same rule on relative errors.
inline float cliffBasis(const LodLevel& previous, const LodLevel& level) {
    return level.error_bounded ? previous.error_lower : previous.error;
}

// Why a chain stopped before a target (SimplifyStats::stop).
enum class SimplifyStop : uint8_t {
    kReached = 0,     // every target was reached
    kTopology = 1,    // no legal collapse left; most remaining vertices are locked by topology
                      // (non-manifold, bowties, borders, or collapses that would break the mesh)
    kSeams = 2,       // no legal collapse left; most remaining vertices are on attribute seams
                      // (UV chart borders, primitive borders, other hard attributes)
    kErrorCap = 3,    // every collapse left would exceed SimplifyOptions::max_error
    kCancelled = 4,   // SimplifyOptions::cancel was set during the run: discard the levels
    kOverlap = 5,     // not simplified: the faces overlap so much that every distance the run
                      // measures would read most of them (a mesh of at least kOverlapProbeFaces
                      // faces; SimplifyStats::probe_distances)
};

// A level whose error is at most this (relative to the bounding-box diagonal) shows the input
// again, as far as the chain's errors go: the cliff rule measures the next step from LOD0, as for
// the first level (bench/shape_bench.sh leaves steps from such levels out of its ratios too).
constexpr float kFreeLevelError = 1e-5f;

// The overlap probe (SimplifyStop::kOverlap): on a mesh of at least kOverlapProbeFaces faces with
// the surface-orientation rule, kOverlapProbes nearest-face queries at vertices spread over the
// input; a mean above overlapProbeMean(faces) point-to-face distances per query refuses the run.
// A sound mesh reads a few dozen (the faces at the vertex); a mesh with many vertices flung far
// from the rest (corrupt data) reads most of its faces per query, which would make the run's
// fold rule and level-error bound quadratic (a 1.5 MB file held the tool for minutes). The run's
// distances grow as faces x mean, so the limit is 2^28 / faces, and never below 256.
constexpr size_t kOverlapProbeFaces = 4096;
constexpr uint32_t kOverlapProbes = 64;
constexpr uint64_t overlapProbeMean(size_t faces) {
    return faces > 0 && (uint64_t(1) << 28) / faces > 256 ? (uint64_t(1) << 28) / faces : 256;
}

struct SimplifyStats {
    uint32_t input_triangles = 0;
    uint32_t degenerate_input = 0;     // input triangles with a repeated position, left out
    uint32_t duplicate_input = 0;      // input triangles repeating another's vertex set, left out
    uint32_t nonmanifold_edges = 0;    // edges with more than two faces or two faces of the same
                                       // winding (their vertices get locked)
    uint32_t locked_vertices = 0;      // topological vertices that may never move
    uint32_t collapses = 0;            // half-edge collapses performed
    uint32_t foldover_rejections = 0;  // candidate collapses refused by the hard fold-over check
    uint32_t ratio_capped_levels = 0;  // levels the cliff rule ended above their target
    uint32_t tracked_fold_rejections = 0;  // collapses refused by SimplifyOptions::tracked_orientation
    uint32_t surface_fold_rejections = 0;  // collapses refused by SimplifyOptions::surface_orientation
    uint32_t stale_pops = 0;           // heap pops whose stored collapse had become illegal
    size_t working_bytes = 0;          // peak scratch memory of the simplifier, in bytes
    uint32_t clusters = 0;             // spatial clusters simplified on their own, summed over the
                                       // levels (0: the whole run was one serial greedy run)
    uint32_t border_collapses = 0;     // of collapses: those of the serial passes after clusters
    SimplifyStop stop = SimplifyStop::kReached;
    uint32_t stuck_vertices = 0;       // when stopped early: vertices left with faces
    uint32_t stuck_on_seams = 0;       // of which on attribute seams (seam or seam-locked)
    uint64_t probe_distances = 0;      // the overlap probe's distances (0: not probed)
};

// Simplifies a triangle mesh with SESIMP and returns one level per entry of target_triangles.
// - indices: index_count uint32 values (a multiple of 3), each < vertex_count.
// - positions: vertex_count float x3, positions_stride bytes apart (>= 12).
// - target_triangles: target_count decreasing triangle counts.
// The whole chain comes from one greedy run: level k is a snapshot of the live faces taken when
// the face count first reaches target_triangles[k]. When no legal collapse is left, the remaining
// levels get the mesh as reached (triangle_count then exceeds the target).
// Degenerate and duplicate input triangles are dropped from every level, including level 0.
std::vector<LodLevel> simplifyChain(const uint32_t* indices, size_t index_count, const float* positions,
                                    size_t vertex_count, size_t positions_stride,
                                    const uint32_t* target_triangles, size_t target_count,
                                    const SimplifyOptions& options = {}, SimplifyStats* stats = nullptr);

// Convenience: one level.
LodLevel simplify(const uint32_t* indices, size_t index_count, const float* positions, size_t vertex_count,
                  size_t positions_stride, uint32_t target_triangles, const SimplifyOptions& options = {},
                  SimplifyStats* stats = nullptr);

// ---------------------------------------------------------------------------------------------
// Metrics (src/metrics.cpp)
// ---------------------------------------------------------------------------------------------

// A triangle mesh seen through flat arrays; nothing is owned.
struct MeshView {
    const float* positions = nullptr;
    size_t vertex_count = 0;
    size_t positions_stride = 12;  // bytes
    const uint32_t* indices = nullptr;
    size_t index_count = 0;
    // Optional per-vertex shading normals (float x3, normals_stride bytes apart), read per corner,
    // for mean_shading_deviation. May be null.
    const float* normals = nullptr;
    size_t normals_stride = 12;  // bytes
};

struct MetricOptions {
    // Samples per direction: max(min_samples, samples_per_face * the larger triangle count of the
    // two meshes), spread like Metro's default over the vertices, the edges and (area-weighted) the
    // faces of the sampled surface; 10 is Metro's default. See metrics.cpp for the exact scheme.
    double samples_per_face = 10.0;
    size_t min_samples = 100000;
    uint64_t seed = 0x5e51a9u;  // places the face samples
};

// One-sided distances from the samples of surface A to surface B, in mesh units.
struct OneSidedDistance {
    double hausdorff = 0;  // max
    double mean = 0;
    double rms = 0;
    double mean_normal_deviation = 0;  // radians, see metrics.cpp for the exact definition
    // Radians: interpolated shading normals of A and B at each face sample and its closest point;
    // 0 unless both views have normals (see metrics.cpp).
    double mean_shading_deviation = 0;
    size_t samples = 0;
};

struct SurfaceDeviation {
    OneSidedDistance forward;   // original -> simplified
    OneSidedDistance backward;  // simplified -> original
    double bbox_diagonal = 0;   // of the original, unpadded
    // Symmetric values: the larger of the two directions (as Metro reports them).
    double hausdorff = 0, mean = 0, rms = 0;
    double mean_normal_deviation = 0;  // mean of the two directions, radians
    double mean_shading_deviation = 0;  // mean of the two directions, radians; 0 without normals
    // The same as % of bbox_diagonal.
    double hausdorff_pct = 0, mean_pct = 0, rms_pct = 0;
};

SurfaceDeviation compareSurfaces(const MeshView& original, const MeshView& simplified,
                                 const MetricOptions& options = {});

// The measured error of each simplified level against its original, in mesh units: the larger of
// (a) the farthest vertex of the original's surface (vertices only zero-area triangles use do not
// count) from the level's surface and (b) the farthest of seven
// fixed points on each level triangle (centroid, edge midpoints, three inner points) from the
// original surface. A symmetric Hausdorff distance on a fixed, deterministic point set: no random
// samples, so it can be a little below compareSurfaces' hausdorff, never above the true distance.
// Returns level_count values (+infinity for a level without triangles when the original has some).
std::vector<double> measureLevelErrors(const MeshView& original, const MeshView* levels, size_t level_count);

// Part (a) of measureLevelErrors alone: the farthest vertex of the original's surface from each
// level's surface, in mesh units (what the simplifier's tracked LodLevel::error bounds from above).
std::vector<double> measureVertexDistances(const MeshView& original, const MeshView* levels, size_t level_count);

// The symmetric Hausdorff distance between each level and its original, in mesh units, from
// above: never below the true distance (so never below what Metro or compareSurfaces sample)
// when the refinement converges, and then within (1 + tolerance) of the largest distance it
// measured (or at most `floor`, mesh units). Distances are 1-Lipschitz and the distance to one
// triangle is convex, so sampled distances plus the sampling radius bound a whole triangle;
// branch and bound refines only the pieces that could hold the maximum, within a budget of
// about two nearest-point queries per triangle of the two meshes. Out of budget the result is
// the smaller of the bound reached and 1.3 x the largest distance measured: an estimate then,
// where big level faces lie over a finely curved original (docs/ARCHITECTURE.md, "Level
// error"). Level views index the original's vertex array, as LodLevel does.
std::vector<double> boundLevelErrors(const MeshView& original, const MeshView* levels, size_t level_count,
                                     double tolerance = 0.1, double floor = 0.0);

// The same, one level at a time against an original prepared once (the simplifier measures each
// level at its snapshot). The original's arrays must outlive it.
class LevelErrorBound {
public:
    LevelErrorBound(const MeshView& original, double tolerance = 0.1, double floor = 0.0);
    ~LevelErrorBound();
    LevelErrorBound(const LevelErrorBound&) = delete;
    LevelErrorBound& operator=(const LevelErrorBound&) = delete;
    // reject_above (mesh units): once a distance measured passes it, the level fails any cap at
    // reject_above and the answer is that distance, a lower bound (the heap is skipped).
    // info (optional): the largest distance measured, a lower bound of the distance, and whether
    // the answer is an upper bound (false: the estimate of a spent budget, or a refusal's distance).
    // tolerance: instead of the constructor's when not negative.
    struct Info {
        double lower = 0;
        bool bounded = true;
    };
    double operator()(const MeshView& level, double reject_above = std::numeric_limits<double>::infinity(),
                      Info* info = nullptr, double tolerance = -1) const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

// ---------------------------------------------------------------------------------------------
// Shape metrics: folds and cracks of a level against its original (src/shape_metrics.cpp, issue 18)
// ---------------------------------------------------------------------------------------------

struct FoldOptions {
    // Each level face is cut into subdivisions x subdivisions similar sub-triangles; the centroid
    // of each is one sample standing for 1 / subdivisions^2 of the face's area (0 counts as 1).
    uint32_t subdivisions = 4;
};

struct FoldedArea {
    double level_area = 0;     // total area of the level's non-zero-area faces (mesh units^2)
    double original_area = 0;  // total area of the original's faces
    double folded_area = 0;    // the part of level_area whose samples are folded (below)
    double fraction = 0;       // folded_area / level_area; 0 when level_area is 0
    double fraction_of_original = 0;  // folded_area / original_area; 0 when original_area is 0
    uint32_t faces = 0;         // non-zero-area level faces measured
    uint32_t folded_faces = 0;  // of which with at least one folded sample
};

// The folded part of a level: a sample point p of a level face is folded when the face's normal
// and the normal of the original face nearest to p point away from each other (dot < 0). Nearest:
// exact distance to the original's non-zero-area triangles; faces within 16 x FLT_EPSILON x the
// original's largest |coordinate| (at least 1e-9 x its bounding-box diagonal) of the nearest
// distance are equally near: the input is float data, and faces closer than a few of its float
// steps are coincident. Of those the one whose normal is closest to the level face's is taken (so
// coincident back-to-back input faces, also when rounding set them a few ulps apart, are not
// folds; an input measured against itself gives 0). Zero-area level faces are skipped. Triangles
// with an index out of range or a non-finite coordinate are ignored. The original without
// non-zero-area faces gives folded_area 0. Single-threaded; about subdivisions^2 nearest-face
// queries per level face.
FoldedArea foldedArea(const MeshView& original, const MeshView& level, const FoldOptions& options = {});

struct BorderEdges {
    uint32_t original_border_edges = 0, level_border_edges = 0;
    // Border edges of the level that are not border edges of the original (literally), ...
    uint32_t new_border_edges = 0;
    // ... and of those, the ones that open the surface: an endpoint that is not on the original's
    // border, or endpoints on two different border loops of the original. The rest are chords of
    // one original border loop (a border collapse that shortens the border), not cracks.
    uint32_t opened_border_edges = 0;
    // The largest distance (mesh units) from a new border edge to the original's border edges,
    // sampled at 9 evenly spaced points of each new edge (ends included): how wide a gap opens
    // where the mesh meets what its border touched. A chord of a straight border has 0; a
    // corner cut off a tile has about the corner's height over the chord. INFINITY when the
    // original has no border and the level has new border edges.
    double max_border_gap = 0;
    uint32_t original_nonmanifold_edges = 0, level_nonmanifold_edges = 0;
    uint32_t new_nonmanifold_edges = 0;  // non-manifold edges of the level not non-manifold in the original
};

// Edges of the level against the original, both welded by position bit for bit (-0 == +0) in one
// vertex space: an edge (an unordered pair of welded vertices) is a border edge with one face and
// non-manifold with more than two. Triangles with an index out of range, a non-finite coordinate
// or two corners at one welded position are left out. Orientation is not looked at.
BorderEdges newBorderEdges(const MeshView& original, const MeshView& level);

// ---------------------------------------------------------------------------------------------
// The glTF LOD pipeline (src/gltf/, drawn in docs/ARCHITECTURE.md)
// ---------------------------------------------------------------------------------------------

// A value-initialized LodOptions (plus input) is the default run: 3 levels at ratio 0.5.
struct LodOptions {
    std::string input;   // .gltf or .glb
    std::string output;  // .gltf or .glb; empty = <input stem>.lod.<input extension> beside the input
    // Level targets, as fractions of each mesh's triangle count: levels k = 1..N get ratio^k ...
    uint32_t levels = 3;
    float ratio = 0.5f;
    // ... or explicit fractions (non-empty replaces levels/ratio) ...
    std::vector<float> ratios;
    // ... or absolute triangle counts (non-empty replaces both); a level not below the mesh's own
    // count is skipped. At most one of ratios and triangles may be non-empty.
    std::vector<uint32_t> triangles;
    // A chain ends before the first level whose measured error, relative to the scene's
    // bounding-box diagonal (every mesh as its nodes place it), exceeds max_error. 0 = no limit.
    float max_error = 0.05f;
    // The cliff rule: no level's error above max_error_ratio x the previous level's (or, when
    // that is smaller, x the error that is pixel_error pixels with the mesh filling the viewport
    // height). A level that would go past it ends above its target. 0 = off.
    float max_error_ratio = 3.0f;
    // Levels that would fall below this many triangles are dropped.
    uint32_t min_triangles = 8;
    // MSFT_screencoverage: a level is shown once its error, projected, spans at most pixel_error
    // pixels of a viewport viewport_height pixels high (coverage = fraction of the viewport height
    // the bounding sphere's diameter spans; see docs/ARCHITECTURE.md).
    float pixel_error = 1.0f;
    uint32_t viewport_height = 1080;
    SimplifyOptions simplify;     // vertex_lock and the vertex_* attribute arrays are ignored (the
                                  // pipeline derives the attribute seams from each material)
    // Every difference in any vertex attribute is a seam that only collapses along itself (the
    // strict behaviour of gltf-lod 0.1): no soft attributes, no tolerance, unused ones count.
    bool keep_seams = false;
    bool share_vertices = false;  // every level reuses the original vertex accessors
    // How the levels are written (README, "Engines without MSFT_lod"): "msft_lod" (empty: the
    // default) MSFT_lod chains; "nodes" children <name>_LOD0..n of each mesh's node, LOD1..n with
    // KHR_node_visibility {"visible": false}, no MSFT_lod; "files" the output holds LOD0 and
    // <output stem>_LOD<k>.<ext> beside it level k, each a complete scene (not with meshopt).
    std::string emit;
    // Nodes of the input that already have MSFT_lod: "keep" (empty: the default) their chains as
    // they are, never simplified again (also where another node shows one of their meshes), with
    // one warning naming them; "rebuild" drops the old chains (level nodes and meshes) and builds
    // new ones from each LOD0 (dropAuthoredChains); "merge" also makes sibling nodes named
    // <name>_LOD0, <name>_LOD1, ... into MSFT_lod chains with measured errors (mergeNamedLods),
    // their meshes never simplified.
    std::string existing_lods;
    unsigned jobs = 0;            // worker threads; 0 = hardware threads. Output is identical for any value.
    // Compression of every mesh in the output, LOD0 included (at most one of draco and meshopt).
    bool draco = false;           // KHR_draco_mesh_compression on every triangle primitive
    bool draco_fallback = false;  // keep uncompressed data (what the decoder yields) as a fallback
    // Draco quantization bits for float attributes (defaults as glTF-Transform) and speed 0..10.
    // WEIGHTS_n use the generic bits, rounded so that every vertex's weights still sum to one.
    int draco_position_bits = 14, draco_normal_bits = 10, draco_texcoord_bits = 12, draco_color_bits = 8,
        draco_generic_bits = 12, draco_speed = 5;
    bool meshopt = false;   // EXT_meshopt_compression on vertex, index and animation data
    bool quantize = false;  // KHR_mesh_quantization: positions 14 bits, normals 8, UVs 12 (not with draco)
    // Memory budget in bytes: an input whose declared sizes (buffers, accessors without data,
    // about bytes_per_vertex working memory per vertex simplified, Draco's coder tables) need more
    // is refused before anything is allocated for it. 0 = half the machine's RAM.
    uint64_t max_memory = 0;
    // Buffer and image uris outside the input's folder (absolute paths, "..", symbolic links out
    // of it) are read only when this is set; otherwise they are an input error.
    bool allow_external_uris = false;
    // Optional: the statistics (reportJson) are written here, in the same all-or-nothing step as
    // the output: when either cannot be written, neither is.
    std::string report;
    // External images (not data: URIs) in the output: "embed" them in the output's buffer (the
    // default for .glb), "copy" them beside an output in another folder (the default for
    // .gltf), or "keep" the files where they are, the URIs rewritten relative to the output.
    std::string images;
    // Any warning (LodReport::warnings) fails the run with Error(ErrorKind::Warnings), listing
    // them, before anything is written, as a compiler's -Werror does.
    bool warnings_as_errors = false;
    // Optional: called after each mesh is simplified, serialized (never two calls at once).
    std::function<void(size_t meshes_done, size_t mesh_count)> progress;
    // Optional: once *cancel is true, the run stops with Error(ErrorKind::Cancelled) and writes
    // nothing. Read before the input is read, before each mesh, inside each simplification (as
    // SimplifyOptions::cancel), between primitives in compression (a Draco encode, once started,
    // runs to its end) and before each file is written; set it from any thread or `progress`.
    const std::atomic<bool>* cancel = nullptr;
    // A depfile will be written: a dependency whose path holds CR, LF or NUL (Make cannot say it)
    // is an Input error before anything is written.
    bool check_dependency_paths = false;
    // Settings in layers (src/gltf/config.h), lowest to highest: these fields' built-in defaults <
    // the config file's "defaults" < the fields named in set_keys (the command line) < the config's
    // "meshes" rules matching a mesh < the mesh's (then its first node's) extras["gltf-lod"] hints.
    // The keys are the option names without "--", '-' as '_' (levels, max_error, draco_speed, ...).
    // An empty set_keys means: every field that differs from its built-in default.
    std::string config;                 // a JSON config file (docs: README "Configuration"), "" = none
    std::vector<std::string> set_keys;  // the keys these options set explicitly
    bool ignore_extras = false;         // extras["gltf-lod"] hints are not read
};

struct LodLevelReport {
    uint32_t level = 0;      // 1..n
    uint32_t target = 0;     // requested triangles
    uint32_t triangles = 0;  // reached
    uint32_t vertices = 0;   // vertices the level's primitives use (compacted count)
    // Measured (LodLevel::error) relative to the scene's bounding-box diagonal, the unit of
    // LodOptions::max_error; and the same distance in the mesh's own (POSITION) units.
    float error = 0.0f;
    float error_mesh_units = 0.0f;
    // error / the larger of the previous level's error and the cliff rule's floor (the error of
    // pixel_error px with the mesh filling the viewport height): what max_error_ratio limits.
    // 0 for the first level.
    float error_ratio = 0.0f;
    // The cliff rule (LodOptions::max_error_ratio) ended this level above its target.
    bool ratio_capped = false;
    double build_ms = 0;     // splitting, vertex cache and fetch optimization, attribute copies
    // triangles misses target by more than 10 %: short_level, and short_reason says why the
    // simplifier stopped above it ("seams", "topology", "error_cap", or "not_reached").
    bool short_level = false;
    std::string short_reason;
    // How the level switches (the chain's: errors made nondecreasing along it). error_abs: mesh
    // units (extras.lod_errors[level]); coverage: MSFT_screencoverage[level - 1], the fraction of
    // the viewport height below which the level shows; distance_fov60: mesh units, the camera
    // distance from which the level shows for a 60 degree vertical field of view, where error_abs
    // spans pixel_error pixels of viewport_height.
    float error_abs = 0.0f;
    double coverage = 0;
    double distance_fov60 = 0;
    // --existing-lods merge: the authored node that shows the level (its _LODn name); empty for
    // a level gltf-lod made.
    std::string node;
};

// Where a setting of a mesh came from: "default", "config defaults", "command line",
// "config meshes[i]" or "extras meshes[m]" / "extras nodes[n]".
struct SettingSource {
    std::string key;
    std::string value;  // JSON text
    std::string source;
};

struct MeshLodReport {
    uint32_t mesh = 0;  // index in meshes[]
    std::string name;
    uint32_t triangles = 0;  // input triangles of the mesh's triangle primitives
    uint32_t vertices = 0;   // input vertices of those primitives
    uint32_t nodes = 0;      // nodes that got the chain
    double simplify_ms = 0;  // the one greedy run that produced every level, measuring included
    std::vector<LodLevelReport> levels;  // empty: the mesh got no LOD (see warnings)
    uint32_t levels_asked = 0;
    // Why levels.size() < levels_asked: "error_cap", "error_ratio", "seams", "topology" or "min_triangles"
    // (one warning says more); empty when every level was made.
    std::string short_reason;
    bool skipped = false;                // a config rule or hint said skip (or levels 0); triangles,
                                         // vertices and nodes are then 0
    std::vector<SettingSource> settings;  // the per-mesh settings and their sources
    // --existing-lods merge: the levels are authored _LODn nodes made into a chain (measured, not
    // made); target is then the level's own triangle count and simplify_ms 0.
    bool merged = false;
};

struct LodReport {
    std::string input, output;
    std::vector<MeshLodReport> meshes;  // meshes with triangle primitives, in index order
    std::vector<std::string> warnings;
    // input_bytes: every file of the input (the .gltf or .glb, its external buffers and images);
    // output_bytes: the main output file (.glb, or .gltf without .bin/images).
    uint64_t input_bytes = 0, output_bytes = 0;
    double total_ms = 0;
    double compress_ms = 0;  // encoding for draco/meshopt/quantize, repacking included
    uint32_t draco_primitives = 0, meshopt_views = 0, quantized_meshes = 0;
    // Every file the run read (see listDependencies), in the order a depfile lists them.
    std::vector<std::string> dependencies;
};

// Runs the pipeline: reads options.input, adds an MSFT_lod chain to every node with a triangle
// mesh and writes options.output (see docs/ARCHITECTURE.md for the layout). The input is never
// modified and no partial output is ever left behind. Throws Error with the kind set: Usage for
// bad options, Input for a malformed file (every defect names the file and the glTF object),
// Unsupported for an unknown required extension or a glTF version other than 2.x, Output when the
// output cannot be written.
LodReport process(const LodOptions& options);

// ---------------------------------------------------------------------------------------------
// The pipeline on bytes in memory (src/gltf/pipeline.cpp), for an engine importer or an editor
// plug-in that holds the asset: nothing is read from or written to the filesystem, except the
// config file when LodOptions::config names one.
// ---------------------------------------------------------------------------------------------

// Gives the bytes of an external file of an in-memory input: `path` is a buffer's or image's uri
// (not a data: uri) percent-decoded and normalized, relative to the input ("tex/a b.png" for
// "./tex/a%20b.png"). Returns false, *error optionally set, when there is no such file. A uri
// outside the input's folder ("..", absolute) never reaches it unless allow_external_uris is set.
using UriResolver = std::function<bool(const std::string& path, std::vector<uint8_t>* bytes, std::string* error)>;

struct MemoryInput {
    const uint8_t* data = nullptr;  // a .glb, or a .gltf's JSON text (told apart by the first bytes);
    size_t size = 0;                // not copied: it must outlive the call
    // Stands for the input's path: in messages, the report's "input", and the default output
    // name (defaultOutputPath).
    std::string name = "memory.glb";
    UriResolver resolver;  // empty: every external uri is an Input error naming it
};

// A file of the output, as a file run would write it beside the main output.
struct MemoryFile {
    std::string name;  // relative to the main output: the path its uri in the output names
    std::vector<uint8_t> bytes;
};

struct MemoryOutput {
    std::vector<uint8_t> bytes;      // the .glb, or the .gltf's JSON text
    std::vector<MemoryFile> files;   // a .gltf's .bin, copied images, --emit files' level files
};

// process() on bytes in memory: reads `input` (its external files through input.resolver, under
// the rules of a file input: uris confined to the input's folder unless allow_external_uris, every
// declared size and every file the resolver gives within max_memory) and fills *output, byte for
// byte what process() writes for the same files. options.input is not used (input.name stands for
// it); options.output only names the output: its extension picks .glb or .gltf and its stem the
// .bin's name (empty: defaultOutputPath(input.name)); options.report must be empty (reportJson of
// the returned report gives it). Images: "embed" (the .glb default) puts them in the output,
// "copy" (the .gltf default) in output->files, "keep" leaves their uris as the input has them.
// Throws as process() does; *output is changed only when the run succeeds.
LodReport processMemory(const MemoryInput& input, const LodOptions& options, MemoryOutput* output);

// The version of docs/report.schema.json the report follows (its "schema_version").
constexpr int kReportSchemaVersion = 1;

// The report as JSON text (per mesh and level: triangles, vertices, error, time; totals), as
// docs/report.schema.json describes it.
std::string reportJson(const LodReport& report);

// Default output path for an input: "dir/scene.glb" -> "dir/scene.lod.glb".
std::string defaultOutputPath(const std::string& input);

// ---------------------------------------------------------------------------------------------
// Build-system integration: dependency output (src/gltf/depfile.cpp)
// ---------------------------------------------------------------------------------------------

// Every file a run on `input` reads, found without processing it: the input as given, then each
// buffer and image URI that is not a data: URI (percent-decoded, resolved against the input's
// folder; URIs with a scheme are not files), buffers first, in index order, then `config` when
// not empty; no duplicates. A missing buffer or image is still listed, so that creating it
// triggers a rebuild. Throws Error(Input) when the input cannot be read or its JSON parsed.
std::vector<std::string> listDependencies(const std::string& input, const std::string& config = "");

// A path in Make syntax, as clang writes it, which GNU make and Ninja both read back unchanged:
// a space or tab gets a backslash (the backslashes directly before it doubled), '#' becomes "\#",
// '$' becomes "$$"; everything else as is. Throws Error(Input) naming the path when it holds CR,
// LF or NUL, which a depfile cannot represent.
std::string makeEscape(const std::string& path);

// A depfile: one rule "target: dep..." with one dependency a line (" \" continued); with
// `phony`, an empty rule "dep:" for every dependency but the first (the input), as -MP does, so
// that deleting a file does not break the build.
std::string depfileText(const std::string& target, const std::vector<std::string>& deps, bool phony);

// The dependencies one path a line, sorted, no duplicates (--print-deps=list).
std::string dependencyListText(std::vector<std::string> deps);

// Writes `text` to `path` through a temporary file in the same folder (`<path>.tmp-<pid>-XXXXXX`),
// renamed when complete: readers see the old file or the whole new one. Throws Error(Output)
// naming the path.
void writeFileAtomically(const std::string& path, const std::string& text);

// Installs handlers for SIGINT, SIGTERM, SIGHUP and SIGQUIT that remove the temporary files
// (`<file>.tmp-<pid>-XXXXXX`) of writes still in progress, then die of the signal as before. For
// programs (the CLI calls it); the library installs nothing itself. SIGKILL cannot be caught: the
// files it leaves are removed by the next write of the same file, whose temporary file names a
// process that no longer exists.
void installTemporaryFileCleanup();

// ---------------------------------------------------------------------------------------------
// A command-line run: one input or a batch, depfiles and the report (src/gltf/run.cpp)
// ---------------------------------------------------------------------------------------------

struct RunOptions {
    LodOptions lod;                   // for every file; input and output are set per file
    // Processed in this order (expandInputs resolves @lists). "-": a .glb read from standard input
    // (one input; it needs output; its external URIs are not found, so it must be self-contained;
    // no depfile).
    std::vector<std::string> inputs;
    // -o: one input only. "-": a .glb written to standard output once it is complete (nothing is
    // written there when the run fails); the report's "output" is then "-".
    std::string output;
    std::string out_dir;              // outputs go to out_dir/<input stem>.<format>
    std::string format;               // "glb", "gltf", or "" (glb with out_dir, else the input's)
    std::string depfile;              // --depfile/-MF: one input only
    bool depfile_per_output = false;  // -MD: <output>.d for every output
    std::string depfile_target;       // --depfile-target/-MT: one input only; default the output path
    bool depfile_phony = false;       // --depfile-phony/-MP
    std::string report;               // JSON report: an object for one input, an array for several
};

struct FileRun {
    std::string input, output;
    std::string depfile;  // "" when none is asked for
    int exit_code = 0;    // 0, or the ErrorKind value of the failure
    std::string error;    // the message of the failure
    LodReport report;     // when exit_code == 0
};

struct RunResult {
    std::vector<FileRun> files;  // in input order
    int exit_code = 0;           // the worst (largest) per-file exit code, or the report's failure
    std::string error;           // a failure of the whole run (the report), "" when none
    std::string text;            // --print-deps output meant for stdout
};

// "@list.txt" arguments are replaced by the paths the list holds, one a line (blank lines and
// lines starting with '#' skipped, trailing blanks and CR dropped; paths relative to the current
// folder). Throws Error(Input) naming a list that cannot be read.
std::vector<std::string> expandInputs(const std::vector<std::string>& args);

// The output path of `input` under the options (-o, --out-dir, --format, or the default).
std::string outputPathFor(const RunOptions& options, const std::string& input);

// Processes every input, up to lod.jobs files at once (each meshes on its share of the threads;
// the outputs are the same for any jobs), reporting them in input order; a failed file never
// stops the others, and never leaves an
// output or a depfile (a stale one is removed). Then writes the report, then the depfiles of the
// files that succeeded (each atomically). Throws Error(Usage) for options that do not fit the
// inputs (-o, --depfile or --depfile-target with several inputs, two inputs with one output).
// `on_file` is called after each file, in order.
RunResult run(const RunOptions& options, const std::function<void(const FileRun&)>& on_file = {});

// --print-deps: the dependencies of every input without processing it, as a depfile rule per
// input (`make`) or one sorted list of them all (`list`). With --depfile or -MD the rules go to
// those files (atomically) instead of RunResult::text.
RunResult printDependencies(const RunOptions& options, bool list);

// --print-outputs: every file a run of the options would write, found from the inputs' JSON
// without processing them, one path a line, sorted (RunResult::text): each output, a .gltf's .bin,
// the copied images (--images copy, and what embed cannot embed), depfiles, the report, and each
// --emit files level file with its .bin (as many as the most levels a mesh asks for, whatever its
// chain reaches). A file whose JSON cannot be read is a failure of that file (its exit code and error).
RunResult printOutputs(const RunOptions& options);

}  // namespace gltflod
