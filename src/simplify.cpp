// SESIMP: greedy half-edge collapse driven by normal field deviation.
//
//   M. Hussain, "Efficient decimation of polygonal models using normal field deviation",
//   Computers & Graphics (see ../shared/paper/sesimp-hussain.txt, sections 3 and 4).
//
// Cost of collapsing vs onto vt (Eq. 6): Cost(vs) = kappa(vs) * C(vs, vt), where
//   C(vs, vt)  = sum over surviving faces f of (|n_c| - n_c . n^_p)         (Eqs. 3-4)
//   kappa(vs)  = sum over interior edges e of FR_vs of w_e 2 A1 A2 (1 - n^1 . n^2)   (Eq. 5)
// with w_e = 2 for the spokes (both faces direct) and 1 for the link edges (one face a flap).
// Border and seam vertices use Eq. (9): (kappa + kappa_b)(C + C_b), Eqs. (7)-(8).
// Vertices, not half-edges, sit in a binary heap of size n with back-links; each keeps its best
// legal target. Beyond the paper, every collapse must keep the mesh valid: vertices are welded by
// position (attribute seams become wedges), and the link condition, duplicate faces, degenerate
// faces and fold-overs are checked before a collapse is accepted. Also beyond the paper:
//   - a geometric guard: heap keys are (bucket of a distance error, SESIMP cost), the distance
//     from per-vertex quadrics of the original planes (Garland & Heckbert 1997; border and seam
//     planes as in meshoptimizer) and the texture deviation (Cohen, Olano & Manocha 1998);
//   - attribute seams by class: soft attributes (shading) never lock; a corner that moves picks
//     the nearest wedge of its class and pays for what the pick changes.
// See docs/ARCHITECTURE.md.
#include "gltflod.h"
#include "face_bvh.h"
#include "parallel.h"
#include "sub_triangles.h"
#include "topology.h"

#include <algorithm>
#include <functional>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace gltflod {
namespace {

const float kInf = std::numeric_limits<float>::infinity();

struct Vec3 {
    float x, y, z;
};
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float length(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(Vec3 a) {
    float l = length(a);
    return l > 0 ? a * (1.0f / l) : a;
}

// Distance from p to triangle (a, b, c) (face_bvh.cpp).
inline float pointTriangleDistance(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
    return gltflod::pointTriangleDistance(&p.x, &a.x, &b.x, &c.x);
}

// The signed volume of the tetrahedron (origin, p0, p1, p2), in double: a closed shell's volume
// is the sum over its faces.
double tetraVolume(Vec3 p0, Vec3 p1, Vec3 p2) {
    return (double(p0.x) * (double(p1.y) * p2.z - double(p1.z) * p2.y) + double(p0.y) * (double(p1.z) * p2.x - double(p1.x) * p2.z) +
            double(p0.z) * (double(p1.x) * p2.y - double(p1.y) * p2.x)) / 6.0;
}

struct Candidate {
    float cost;  // C + C_b (+ the shading cost of attribute picks), the part that depends on the target
    uint32_t target;
    float error;  // the collapse's guard error, relative to the bounding-box diagonal
    float bound;  // a lower bound of error: the quadric distance and the vertex's reach
    bool lower;   // error holds only the bound (the collapse cannot fit the budget)
    bool seen;    // taken by evaluate's search in cost order
};

// A quadric of squared plane distances, stored relative to its vertex (which never moves under
// half-edge collapse), so that float keeps the precision of small offsets: q(x) = x'Ax + 2b'x + c
// for x = point - vertex, in units of the bounding-box diagonal; w is the total plane weight.
struct Quadric {
    float a00, a01, a02, a11, a12, a22, b0, b1, b2, c, w;
};

void addPlane(Quadric& q, Vec3 n, float d, float w) {
    q.a00 += w * n.x * n.x, q.a01 += w * n.x * n.y, q.a02 += w * n.x * n.z;
    q.a11 += w * n.y * n.y, q.a12 += w * n.y * n.z, q.a22 += w * n.z * n.z;
    q.b0 += w * n.x * d, q.b1 += w * n.y * d, q.b2 += w * n.z * d;
    q.c += w * d * d;
    q.w += w;
}

float quadricValue(const Quadric& q, Vec3 x) {
    float rx = q.a00 * x.x + q.a01 * x.y + q.a02 * x.z;
    float ry = q.a01 * x.x + q.a11 * x.y + q.a12 * x.z;
    float rz = q.a02 * x.x + q.a12 * x.y + q.a22 * x.z;
    return rx * x.x + ry * x.y + rz * x.z + 2 * (q.b0 * x.x + q.b1 * x.y + q.b2 * x.z) + q.c;
}

// dst += src, with src re-centred by delta = src's vertex - dst's vertex (x_src = x_dst - delta).
void addQuadric(Quadric& dst, const Quadric& src, Vec3 delta) {
    Vec3 ad = {src.a00 * delta.x + src.a01 * delta.y + src.a02 * delta.z,
               src.a01 * delta.x + src.a11 * delta.y + src.a12 * delta.z,
               src.a02 * delta.x + src.a12 * delta.y + src.a22 * delta.z};
    // q(x - d) = x'Ax + 2(b - Ad)'x + (d'Ad - 2b'd + c)
    dst.a00 += src.a00, dst.a01 += src.a01, dst.a02 += src.a02;
    dst.a11 += src.a11, dst.a12 += src.a12, dst.a22 += src.a22;
    dst.b0 += src.b0 - ad.x, dst.b1 += src.b1 - ad.y, dst.b2 += src.b2 - ad.z;
    dst.c += dot(ad, delta) - 2 * (src.b0 * delta.x + src.b1 * delta.y + src.b2 * delta.z) + src.c;
    dst.w += src.w;
}

// SimplifyOptions::surface_orientation: the folded area a run may leave, as a share of the input's
// area (issue 18's bar is 1 % of a level's area; levels rarely keep less than half the area).
const double kFoldAllowance = 0.0025;
// The guard's first budget, relative to the diagonal: about the float noise of planar collapses.
const float kGuardFloor = 1e-5f;
// Border and seam planes weigh this much per unit of edge length, as meshoptimizer's
// kBoundaryWeight: a border that moves sideways costs about as much as a face lifted off its plane.
const float kBoundaryWeight = 2.0f;

// A face on the collapsing edge: its wedges (hard class and actual id) at s and at t.
struct Dying {
    uint32_t hs, as, ht, at;
};

// The mesh state of a run: per face, per corner and per vertex. One Simplifier owns it; during a
// cluster phase, one worker Simplifier per cluster shares it, each touching only the faces and
// vertices of its own cluster (see clusterPhase).
struct MeshState {
    // Per face (corner = 3 * face + k).
    std::vector<Corner> corners;    // welded vertex (kNone for dead faces) and opposite corner;
                                    // interleaved, since every fan step reads both
    std::vector<uint32_t> wedges;   // hard wedge (class) of each corner, kept only when a seam
                                    // makes some differ from the welded vertex
    std::vector<uint32_t> actual;   // the vertex id each corner shows, kept only when some differs
                                    // from its hard wedge (soft attributes, equal classes)
    // Per vertex (indexed by original id; only welded representatives are used).
    std::vector<uint32_t> remap;
    std::vector<uint32_t> head;  // some live corner at the vertex, kNone when it has no face
    std::vector<uint8_t> kind;
    std::vector<float> input_normals;  // xyz per vertex
    std::vector<Quadric> quadrics;     // empty when the guard is off
    std::vector<float> reach;          // how far (relative) the surface a vertex absorbed may be from it
    // Removed vertices, tracked on the face they are nearest to among those that replaced their
    // surroundings (a linked list per face), with that distance: the guard's measured part.
    std::vector<uint32_t> face_points;  // per face: first tracked vertex, kNone
    std::vector<uint32_t> point_next;   // per vertex: next tracked vertex on the same face
    std::vector<float> point_dist;      // per vertex: its distance (mesh units) to that face
    std::vector<float> cost;
    std::vector<float> guard;  // guard error of the vertex's chosen collapse
    std::vector<uint8_t> bounded;  // 1: guard holds only a lower bound of it (evaluate)
    std::vector<uint32_t> target;
    std::vector<uint32_t> heap_pos;  // kNone, or (heap << 31) | index
    // Wedges of each welded vertex (all original ids at its position), for soft picks: ids
    // wedge_ids[wedge_start[v] .. wedge_start[v + 1]). Empty without vertex_attributes.
    std::vector<uint32_t> wedge_start, wedge_ids;
    // Complex (non-manifold) vertices never move, but may receive: their corners are listed here
    // (their fans are split at the non-manifold edges, so walking from one head misses faces).
    std::vector<uint32_t> complex_ids;                 // sorted
    std::vector<std::vector<uint32_t>> complex_corners;  // per complex vertex, live or dead
    FaceBvh surface;  // the input faces (SimplifyOptions::surface_orientation), read-only
    std::vector<uint8_t> on_surface;  // per vertex: 1 when it is a corner of a face of `surface`
    std::vector<float> fold_area;  // per face: the area of its folded samples (surface_orientation)
    // Closed shells (SimplifyOptions::volume_weight): per vertex its shell (connected component
    // of faces), per shell its input volume, its volume now and the scale that turns a relative
    // volume change into a guard error (0: an open, non-manifold or flat shell, never guarded).
    std::vector<uint32_t> shell;
    std::vector<double> shell_volume0, shell_volume;
    std::vector<float> shell_scale;
};

// The counters of a run's collapses and refusals, added into those of the run it is part of (a
// cluster worker's into its phase's, a run that went on from a held level into the chain's).
void addCollapseCounts(SimplifyStats& into, const SimplifyStats& from) {
    into.collapses += from.collapses;
    into.foldover_rejections += from.foldover_rejections;
    into.stale_pops += from.stale_pops;
    into.tracked_fold_rejections += from.tracked_fold_rejections;
    into.surface_fold_rejections += from.surface_fold_rejections;
}

class Simplifier {
public:
    // reference: the faces the surface-orientation rule measures folds against and whose area
    // its allowance is a share of (index_count entries), or null for the input itself. A run that
    // goes on from an earlier level passes the original.
    Simplifier(const uint32_t* indices, size_t index_count, const float* positions, size_t vertex_count,
               size_t stride, const SimplifyOptions& options, SimplifyStats& stats,
               const uint32_t* reference = nullptr, size_t reference_index_count = 0);
    std::vector<LodLevel> run(const uint32_t* targets, size_t target_count);
    float diagonal() const { return 1.0f / inv_diagonal_; }
    bool overlapping() const { return overlap_; }
    // The live faces as a level (at construction: the filtered input).
    LodLevel current() const {
        LodLevel level;
        snapshot(level);
        return level;
    }
    // Measures a level's error at its snapshot (mesh units), instead of the tracked distance.
    // Above reject_above it may stop at a distance measured over it (the level is refused).
    // Sets the level's error and error_lower; fine: at SimplifyOptions::fine_bound_tolerance.
    std::function<void(LodLevel&, double reject_above, bool fine)> measure_;
    // Under the cliff rule: the first level that came from an earlier state of the run (its
    // target's state was over the cap). The run ends there, since the state has gone past it;
    // simplifyChain goes on from that level. SIZE_MAX: none.
    size_t rewound_ = SIZE_MAX;
    bool overlap_ = false;  // the overlap probe refused the run (SimplifyStop::kOverlap)
    // A run that goes on from an earlier level (simplifyChain under the cliff rule): that level's
    // error and lower bound (relative to the diagonal), for the first level's cap. 0: none.
    float base_upper_ = 0, base_lower_ = 0;

private:
    // A worker of a cluster phase: shares primary's mesh state; its heaps, scratch, counters and
    // budget are its own.
    Simplifier(const Simplifier& primary, SimplifyStats& stats);

    std::unique_ptr<MeshState> own_;  // null in a worker
    MeshState& mesh_;
    // Inputs.
    const float* positions_;
    size_t stride_;
    size_t vertex_count_;
    SimplifyOptions options_;
    SimplifyStats& stats_;
    float cos_foldover_;
    float inv_diagonal_ = 1;  // guard errors are relative to the bounding-box diagonal
    float slack_ = 0;                 // SimplifyOptions::guard_slack; 0: the guard is off
    float budget_ = kGuardFloor;      // the guard's budget (relative); grows only when nothing fits
    // The cliff rule (SimplifyOptions::max_error_ratio): no collapse over this guard or measured
    // error (relative) while the current level is made; 0 = none. Set after each snapshot.
    float level_cap_ = 0;
    bool level_capped_ = false;  // greedyTo stopped at level_cap_
    float lo_[3] = {0, 0, 0}, hi_[3] = {0, 0, 0};  // bounding box of the used vertices

    // The mesh state (MeshState), by its old names.
    std::vector<Corner>& corners_ = mesh_.corners;
    std::vector<uint32_t>& wedges_ = mesh_.wedges;
    std::vector<uint32_t>& actual_ = mesh_.actual;
    std::vector<uint32_t>& remap_ = mesh_.remap;
    std::vector<uint32_t>& head_ = mesh_.head;
    std::vector<uint8_t>& kind_ = mesh_.kind;
    std::vector<float>& input_normals_ = mesh_.input_normals;
    std::vector<Quadric>& quadrics_ = mesh_.quadrics;
    std::vector<float>& reach_ = mesh_.reach;
    std::vector<uint32_t>& face_points_ = mesh_.face_points;
    std::vector<uint32_t>& point_next_ = mesh_.point_next;
    std::vector<float>& point_dist_ = mesh_.point_dist;
    std::vector<float>& cost_ = mesh_.cost;
    std::vector<float>& guard_ = mesh_.guard;
    std::vector<uint8_t>& bounded_ = mesh_.bounded;
    std::vector<uint32_t>& target_ = mesh_.target;
    std::vector<uint32_t>& heap_pos_ = mesh_.heap_pos;
    std::vector<uint32_t>& wedge_start_ = mesh_.wedge_start;
    std::vector<uint32_t>& wedge_ids_ = mesh_.wedge_ids;
    std::vector<uint32_t>& complex_ids_ = mesh_.complex_ids;
    std::vector<std::vector<uint32_t>>& complex_corners_ = mesh_.complex_corners;
    const FaceBvh& surface_ = mesh_.surface;
    std::vector<float>& fold_area_ = mesh_.fold_area;
    // surface_orientation: the folded area of the live faces, the most it may reach (a share of
    // the input's area), and the change the collapse measured last would make.
    double folded_total_ = 0, fold_allowance_ = 0, fold_delta_ = 0;
    std::vector<uint32_t>& shell_ = mesh_.shell;
    std::vector<double>& shell_volume0_ = mesh_.shell_volume0;
    std::vector<double>& shell_volume_ = mesh_.shell_volume;
    std::vector<float>& shell_scale_ = mesh_.shell_scale;
    Vec3 fan_normal_sum_ = {0, 0, 0};  // evaluate: the sum of the raw normals of s's fan
    FaceQuery surface_query_;  // scratch of the surface queries

    struct MovedFace {
        Vec3 a, b, n;
        uint32_t face;
        float fold;  // foldChange: the area of its folded samples
        bool on_surface;  // its corners are all corners of input faces (faceFold)
    };
    struct Placed {
        uint32_t point, face;
        float dist;
    };
    std::vector<MovedFace> moved_;  // scratch of measureTracked
    std::vector<Placed> placed_;    // measureTracked's placements, for attachTracked
    float placed_worst_ = 0;        // and their farthest distance, relative to the diagonal
    // Two heaps of vertices: heap 0 holds collapses within the guard's budget, keyed by SESIMP's
    // cost; heap 1 holds those over it, keyed by their guard error. Entries carry their key, so
    // sifting reads one array. A key may be lower than the vertex's current one (increases are
    // applied lazily when the vertex reaches the top).
    // A vertex is in at most one heap, so both share one array: heap 0 from the front, heap 1
    // from the back, in reverse (8 bytes per vertex for both, instead of two vectors growing
    // by doubling). The primary's array holds every vertex; during a cluster phase, when the
    // primary's heaps are empty, each worker takes the slice of it its interior needs.
    struct HeapEntry {
        float key;
        uint32_t v;
    };
    std::vector<HeapEntry> heap_own_;  // the array, unless lent by the primary
    HeapEntry* heap_data_ = nullptr;
    size_t heap_cap_ = 0;
    uint32_t heap_size_[2] = {0, 0};
    HeapEntry* heapBase(uint32_t h) { return h ? heap_data_ + heap_cap_ - 1 : heap_data_; }
    static ptrdiff_t heapStep(uint32_t h) { return h ? -1 : 1; }
    HeapEntry& heapAt(uint32_t h, uint32_t i) { return heapBase(h)[heapStep(h) * ptrdiff_t(i)]; }
    void heapPush(uint32_t h, HeapEntry e);
    // topologyAllows: the neighbours of s and whether t's fan reached each. A small list instead
    // of a stamp per vertex (4 bytes per vertex, and per worker).
    std::vector<uint32_t> near_;
    std::vector<uint8_t> near_counted_;
    float guard_max_ = 0;
    size_t live_faces_ = 0;

    // Cluster phases (clusterPhase). In a worker: region_[v] is the cluster whose interior v is
    // in (kNone: v stays put), region_id_ the worker's cluster. With defer_heap_ (the parallel
    // re-costing), evaluate only computes cost, guard error and target; the heaps are untouched.
    const uint32_t* region_ = nullptr;
    uint32_t region_id_ = kNone;
    bool defer_heap_ = false;
    bool current_ = false;  // every live vertex's cost, guard error and target are up to date
    std::vector<uint32_t> morton_;  // the input faces in the Morton order of their centroids
    size_t cluster_bytes_ = 0;      // peak extra memory of the cluster phases and face compaction
    size_t run_bytes_ = 0;          // the run's own arrays (the constructor's last phase)

    // Small scratch arrays, reused: never one container per vertex.
    std::vector<uint32_t> fan_, ring_, refresh_;
    std::vector<Candidate> candidates_;
    std::vector<uint32_t> fan_a_, fan_b_;
    std::vector<float> soa_;
    struct RawNormal {
        Vec3 r;
        float len;
    };
    std::vector<RawNormal> raw_;  // evaluate's fan faces
    std::vector<uint32_t> new_hard_, new_actual_;  // per fan face, after collapsing onto a target
    size_t stride4_ = 0;

    Vec3 pos(uint32_t wedge) const {
        Vec3 p;
        memcpy(&p, reinterpret_cast<const char*>(positions_) + size_t(wedge) * stride_, 12);
        return p;
    }
    uint32_t vert(uint32_t c) const { return corners_[c].v; }
    uint32_t wedge(uint32_t c) const { return wedges_.empty() ? corners_[c].v : wedges_[c]; }
    uint32_t actual(uint32_t c) const { return actual_.empty() ? wedge(c) : actual_[c]; }
    uint32_t classOf(uint32_t id) const { return options_.vertex_class ? options_.vertex_class[id] : id; }
    bool alive(uint32_t face) const { return corners_[face * 3].v != kNone; }
    // The cross product of the face's edges (2 x area x unit normal), from its first corner. It is
    // computed where it is needed rather than stored (12 bytes per face): the fan's positions are
    // loaded anyway, and always the same expression gives the same bits.
    Vec3 rawNormal(uint32_t face) const {
        Vec3 p0 = pos(corners_[face * 3].v), p1 = pos(corners_[face * 3 + 1].v), p2 = pos(corners_[face * 3 + 2].v);
        return cross(p1 - p0, p2 - p0);
    }
    // The same, for the face of corner c, given the positions at c, nxt(c) and prv(c): the face's
    // first corner decides the order, as in rawNormal.
    static Vec3 rawNormalAt(uint32_t c, Vec3 pc, Vec3 pn, Vec3 pp) {
        return c % 3 == 0 ? cross(pn - pc, pp - pc) : c % 3 == 1 ? cross(pc - pp, pn - pp) : cross(pp - pn, pc - pn);
    }
    // faceFold's tie tolerance for a face with edges e1, e2 from a corner: faces within it of the
    // nearest count as equally near. At most a tenth of the face's own size: one far outlier vertex
    // makes the diagonal so large that every face of the rest would be within 1e-5 of it, and
    // each query would visit them all.
    static float foldTolerance(float diagonal, Vec3 e1, Vec3 e2) {
        return std::min(1e-5f * diagonal, 0.1f * std::sqrt(std::max(dot(e1, e1), dot(e2, e2))));
    }
    Vec3 inputNormal(uint32_t v) const { return {input_normals_[v * 3], input_normals_[v * 3 + 1], input_normals_[v * 3 + 2]}; }
    float attributeDistance(uint32_t a, uint32_t b) const {
        const float* x = options_.vertex_attributes + size_t(a) * options_.attribute_count;
        const float* y = options_.vertex_attributes + size_t(b) * options_.attribute_count;
        float d = 0;
        for (size_t k = 0; k < options_.attribute_count; ++k) d += (x[k] - y[k]) * (x[k] - y[k]);
        return d;
    }

    bool gatherFan(uint32_t v);
    // Calls fn(corner) for every corner of v's fan reachable from its head: forward first, then,
    // for an open fan, backward from the head.
    template <typename F>
    void walkFan(uint32_t v, F&& fn) const {
        uint32_t start = head_[v], c = start;
        if (start == kNone) return;
        for (size_t guard = 0; guard < corners_.size(); ++guard) {
            fn(c);
            uint32_t o = corners_[nxt(c)].o;
            if (o == kNone) break;
            c = nxt(o);
            if (c == start) return;
        }
        c = start;
        for (size_t guard = 0; guard < corners_.size(); ++guard) {
            uint32_t o = corners_[prv(c)].o;
            if (o == kNone) break;
            c = prv(o);
            fn(c);
        }
    }
    bool seamAcross(uint32_t c) const;
    // Calls fn(corner) for every live corner of v: its fan, or every listed corner of a complex v.
    template <typename F>
    void forEachCorner(uint32_t v, F&& fn) const {
        if (kind_[v] != kComplex) return walkFan(v, fn);
        auto it = std::lower_bound(complex_ids_.begin(), complex_ids_.end(), v);
        if (it == complex_ids_.end() || *it != v) return;
        for (uint32_t c : complex_corners_[size_t(it - complex_ids_.begin())])
            if (corners_[c].v == v) fn(c);
    }
    uint32_t classify(const std::vector<uint8_t>& complex, const std::vector<uint32_t>& incident, uint32_t begin,
                      uint32_t end);
    void buildQuadrics();
    void buildWedgeLists();
    // exact: measure the guard error even when a bound shows it over the budget.
    void evaluate(uint32_t v, bool verify, bool exact = false);
    float candidateError(uint32_t s, uint32_t t);
    // The quadric part of the guard error of moving s (at ps) to pt, relative to the diagonal.
    float quadricError(uint32_t s, Vec3 ps, Vec3 pt) const {
        const Quadric& q = quadrics_[s];
        float e2 = q.w > 0 ? quadricValue(q, (pt - ps) * inv_diagonal_) / q.w : 0.0f;
        return std::sqrt(std::max(e2, 0.0f));
    }
    bool mapCorners(uint32_t t, float* shade_cost);
    float textureDeviation(uint32_t t) const;
    float vanishedChart() const;
    // After mapCorners: what the collapse moves of the attributes, relative to the diagonal: the
    // texture deviation (with UVs) and a vanishing chart (with hard seams).
    float attributeError(uint32_t t) const {
        float e = options_.vertex_uvs ? textureDeviation(t) : 0.0f;
        return wedges_.empty() ? e : std::max(e, vanishedChart());
    }
    float fanDistance(Vec3 p, uint32_t t) const;
    float measureTracked(uint32_t s, uint32_t t);
    size_t buildShells();  // returns the bytes it held at its peak
    void recomputeShellVolumes();
    // The volume part of the guard error of collapsing s onto t, given the sum of the raw normals
    // of s's fan, relative to the shell's input volume, times the shell's scale: the collapse's
    // own change (cumulative = false), or how far the shell's volume would then be from its input
    // volume (true). Re-costing uses the first, which depends on s's neighbourhood alone, so that
    // when a vertex is costed (eagerly, or lazily under the lazy guard) never changes the cost;
    // the top of the heap checks the second. 0 for an unguarded shell, and in cluster workers
    // (which share the volumes: recomputeShellVolumes follows each phase).
    float volumeError(uint32_t s, uint32_t t, Vec3 normal_sum, bool cumulative) const {
        if (shell_.empty() || !own_) return 0.0f;
        uint32_t c = shell_[s];
        if (shell_scale_[c] == 0) return 0.0f;
        double dv = volumeChange(s, t, normal_sum);
        double off = cumulative ? shell_volume_[c] + dv - shell_volume0_[c] : dv;
        return float(std::fabs(off) / std::fabs(shell_volume0_[c])) * shell_scale_[c];
    }
    // Moving s to t sweeps the tetrahedra (s, a, b, t) of its fan; V is linear in s, and over a
    // closed fan the sum of (a - s) x (b - s) is the sum of a x b, so dV = (t - s) . sum / 6.
    double volumeChange(uint32_t s, uint32_t t, Vec3 normal_sum) const {
        Vec3 d = pos(t) - pos(s);
        return (double(d.x) * normal_sum.x + double(d.y) * normal_sum.y + double(d.z) * normal_sum.z) / 6.0;
    }
    Vec3 fanNormalSum() const {
        Vec3 sum = {0, 0, 0};
        for (uint32_t c : fan_) sum = sum + rawNormal(c / 3);
        return sum;
    }
    double foldChange(Vec3 pt, double room);
    double faceFold(Vec3 pt, Vec3 a, Vec3 b, Vec3 n, bool on_surface);
    // Whether vertices a, b and c are all corners of input faces of surface_ (faceFold's shortcut).
    bool onSurface(uint32_t a, uint32_t b, uint32_t c) const {
        const std::vector<uint8_t>& on = mesh_.on_surface;
        return !on.empty() && on[a] && on[b] && on[c];
    }
    void attachTracked();
    bool topologyAllows(uint32_t s, uint32_t t);
    uint32_t faceCount(uint32_t v) const;
    bool gluesConsistently(uint32_t t, const uint32_t map_from[2], const uint32_t map_to[2]) const;
    bool keepsFacesValid(uint32_t t);
    float surviveCost(Vec3 pt, uint32_t t, size_t k, bool* folds) const;
    void collapse(uint32_t s, uint32_t t);
    void snapshot(LodLevel& level) const;
    void explainStop();
    bool greedyTo(size_t target, bool* capped);
    bool clusterPhase(uint32_t target);
    void buildMortonOrder();
    void compactFaces();
    void recostAll(const uint32_t* region);

    static bool heapLess(const HeapEntry& a, const HeapEntry& b) { return a.key < b.key || (a.key == b.key && a.v < b.v); }
    bool fits(float error) const {
        return slack_ == 0 || (error <= slack_ * budget_ && (options_.max_error <= 0 || error <= options_.max_error) &&
                               (level_cap_ <= 0 || error <= level_cap_));
    }
    float keyOf(uint32_t v, uint32_t h) const { return h == 0 ? cost_[v] : guard_[v]; }
    void heapSiftUp(uint32_t h, uint32_t i);
    void heapSiftDown(uint32_t h, uint32_t i);
    void heapUpdate(uint32_t v);
    void heapRemove(uint32_t v);
};

Simplifier::Simplifier(const uint32_t* indices, size_t index_count, const float* positions, size_t vertex_count,
                       size_t stride, const SimplifyOptions& options, SimplifyStats& stats,
                       const uint32_t* reference, size_t reference_index_count)
    : own_(new MeshState), mesh_(*own_), positions_(positions), stride_(stride), vertex_count_(vertex_count),
      options_(options), stats_(stats) {
    assert(stride >= 12 && index_count % 3 == 0);
    assert(vertex_count < kNone);
    // Under the cliff rule the lazy guard no longer takes the same collapses as measuring every
    // candidate (BrainStem's output differed; the cause is not found yet), so it is off there.
    if (options_.max_error_ratio > 0) options_.lazy_guard = false;
    assert(!options.vertex_attributes || options.attribute_count > 0);
    cos_foldover_ = std::cos(options.foldover_angle_deg * 3.14159265358979f / 180.0f);
    if (options.guard_slack > 0) slack_ = std::max(options.guard_slack, 1.0f);
    stats_.input_triangles = uint32_t(index_count / 3);

    // Scratch is allocated in phases so that the transient tables of welding and corner-table
    // construction never coexist with the heap arrays; working_bytes is the largest phase.
    size_t peak = 0;
    auto phase = [&peak](size_t bytes) { peak = std::max(peak, bytes); };
    remap_.resize(vertex_count);
    size_t weld_scratch = 0, filter_scratch = 0, opp_scratch = 0;
    weldPositions(remap_.data(), positions, vertex_count, stride, &weld_scratch);
    phase(remap_.size() * 4 + weld_scratch);
    WeldStats weld;
    std::vector<uint32_t> wedges;
    size_t face_count = filterTriangles(wedges, indices, index_count, remap_.data(), weld,
                                        &filter_scratch);
    phase(remap_.size() * 4 + wedges.capacity() * 4 + filter_scratch);
    corners_.resize(wedges.size());
    bool seams = false, picks = false;
    for (size_t c = 0; c < wedges.size(); ++c) {
        uint32_t id = wedges[c], hard = classOf(id);
        corners_[c].v = remap_[id];
        seams |= corners_[c].v != hard;
        picks |= hard != id;
    }
    if (picks) {
        actual_ = wedges;
        for (uint32_t& w : wedges) w = classOf(w);
    }
    if (seams) wedges_ = std::move(wedges);
    wedges = std::vector<uint32_t>();
    std::vector<uint8_t> complex(vertex_count, 0);
    buildOpposites(corners_, vertex_count, complex.data(), weld, &opp_scratch, options.threads);
    size_t base = remap_.size() * 4 + wedges_.capacity() * 4 + actual_.capacity() * 4 +
                  corners_.capacity() * sizeof(Corner) + complex.size();
    phase(base + opp_scratch);
    stats_.degenerate_input = weld.degenerate;
    stats_.duplicate_input = weld.duplicate;
    stats_.nonmanifold_edges = weld.nonmanifold_edges;

    // Big meshes build on their threads where the work is per face or per vertex (the result does
    // not depend on it); small ones on the calling thread.
    const size_t chunk = 1u << 16;
    live_faces_ = face_count;

    // Area-weighted input normal per vertex: the reference that no output face may turn against.
    input_normals_.assign(vertex_count * 3, 0.0f);
    head_.assign(vertex_count, kNone);
    std::vector<uint32_t> incident(vertex_count, 0);  // faces per vertex, for classification
    float lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
    Vec3 face_normal{};
    for (uint32_t c = 0; c < corners_.size(); ++c) {
        uint32_t v = vert(c);
        if (c % 3 == 0) face_normal = rawNormal(c / 3);
        if (head_[v] == kNone) {
            head_[v] = c;
            Vec3 p = pos(v);
            lo[0] = std::min(lo[0], p.x), lo[1] = std::min(lo[1], p.y), lo[2] = std::min(lo[2], p.z);
            hi[0] = std::max(hi[0], p.x), hi[1] = std::max(hi[1], p.y), hi[2] = std::max(hi[2], p.z);
        }
        incident[v]++;
        input_normals_[v * 3] += face_normal.x;
        input_normals_[v * 3 + 1] += face_normal.y;
        input_normals_[v * 3 + 2] += face_normal.z;
    }
    for (int k = 0; k < 3; ++k) lo_[k] = lo[k], hi_[k] = hi[k];
    float diagonal = face_count ? length(Vec3{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}) : 0.0f;
    if (options_.reference_diagonal > 0) diagonal = options_.reference_diagonal;
    inv_diagonal_ = diagonal > 0 && std::isfinite(diagonal) ? 1.0f / diagonal : 1.0f;
    // The surface BVH and the shells stay for the run; the phases from here on hold them.
    const size_t normals_phase = base + input_normals_.size() * 4 + head_.size() * 4 + incident.size() * 4;
    size_t lasting = 0;
    if (options_.surface_orientation && slack_ > 0) {
        std::vector<uint32_t> ids;
        if (reference) {
            ids.assign(reference, reference + reference_index_count);
        } else {
            ids.resize(corners_.size());
            for (size_t c = 0; c < ids.size(); ++c) ids[c] = corners_[c].v;
        }
        size_t bvh_scratch = 0;
        mesh_.on_surface.assign(vertex_count, 0);
        mesh_.surface = buildFaceBvh(ids.data(), ids.size() / 3, positions, stride, &bvh_scratch, mesh_.on_surface.data());
        phase(normals_phase + ids.size() * 4 + mesh_.surface.bytes() + mesh_.on_surface.capacity() + bvh_scratch);
        lasting += mesh_.surface.bytes() + mesh_.on_surface.capacity();
        double area = 0;
        for (size_t f = 0; f + 2 < ids.size(); f += 3)
            area += 0.5 * double(length(cross(pos(ids[f + 1]) - pos(ids[f]), pos(ids[f + 2]) - pos(ids[f]))));
        fold_allowance_ = kFoldAllowance * area;
        if (face_count >= kOverlapProbeFaces) {
            // The overlap probe (gltflod.h), at the first corner of evenly spaced faces, with
            // faceFold's tolerance.
            FaceQuery probe;
            for (uint32_t k = 0; k < kOverlapProbes; ++k) {
                uint32_t f = uint32_t(uint64_t(k) * face_count / kOverlapProbes);
                Vec3 p = pos(corners_[3 * f].v), a = pos(corners_[3 * f + 1].v), b = pos(corners_[3 * f + 2].v);
                Vec3 n = cross(a - p, b - p);
                float len = length(n);
                n = len > 0 ? n * (1.0f / len) : Vec3{0, 0, 1};
                float tol = foldTolerance(diagonal, a - p, b - p);
                probe.last = ~0u;
                nearestFaceAlignment(surface_, &p.x, &n.x, tol, probe);
            }
            stats_.probe_distances = probe.distances;
            overlap_ = probe.distances > overlapProbeMean(face_count) * kOverlapProbes;
        }
    }
    // After the diagonal: a shell's scale is relative to it.
    if (options_.volume_weight > 0 && options.guard_slack > 0) {
        phase(normals_phase + lasting + buildShells());
        lasting += shell_.capacity() * 4 + (shell_volume0_.capacity() + shell_volume_.capacity()) * 8 +
                   shell_scale_.capacity() * 4;
    }
    kind_.assign(vertex_count, kComplex);
    phase(normals_phase + lasting + kind_.size());
    {
        // Classification walks each vertex's fan with a worker's scratch arrays.
        size_t chunks = (vertex_count + chunk - 1) / chunk;
        std::vector<uint32_t> locked(chunks, 0);
        std::vector<SimplifyStats> unused(chunks);
        parallelFor(chunks, vertex_count >= 4 * chunk ? options.threads : 1, [&](size_t k) {
            Simplifier w(*this, unused[k]);
            locked[k] = w.classify(complex, incident, uint32_t(k * chunk), uint32_t(std::min(vertex_count, (k + 1) * chunk)));
        });
        uint32_t total = 0;
        for (uint32_t n : locked) total += n;
        if (options_.vertex_lock)
            for (uint32_t v = 0; v < vertex_count; ++v)
                if (options_.vertex_lock[v] && kind_[remap_[v]] != kComplex) kind_[remap_[v]] = kLocked;
        for (uint32_t v = 0; v < vertex_count; ++v)
            if (head_[v] != kNone && kind_[v] == kLocked) total++;
        stats_.locked_vertices = total;
    }
    incident = std::vector<uint32_t>();
    for (uint32_t v = 0; v < vertex_count; ++v)
        if (head_[v] != kNone && kind_[v] == kComplex) complex_ids_.push_back(v);
    complex_corners_.resize(complex_ids_.size());
    for (uint32_t c = 0; c < corners_.size(); ++c) {
        if (kind_[vert(c)] != kComplex) continue;
        auto it = std::lower_bound(complex_ids_.begin(), complex_ids_.end(), vert(c));
        complex_corners_[size_t(it - complex_ids_.begin())].push_back(c);
    }
    complex = std::vector<uint8_t>();
    if (options_.vertex_attributes && !actual_.empty()) buildWedgeLists();
    remap_ = std::vector<uint32_t>();  // classification and the wedge lists were its last use
    if (slack_ > 0) {
        buildQuadrics();
        reach_.assign(vertex_count, 0.0f);
    }
    // Removed vertices are tracked with or without the guard: their distances are the levels'
    // errors (LodLevel::error).
    face_points_.assign(face_count, kNone);
    if (!surface_.nodes.empty()) {
        fold_area_.assign(face_count, 0.0f);
        // Against a reference, the input's own faces may already be folded: they count from the
        // start, as the run's earlier collapses did.
        if (reference)
            for (uint32_t f = 0; f < face_count; ++f) {
                Vec3 p0 = pos(corners_[3 * f].v), p1 = pos(corners_[3 * f + 1].v), p2 = pos(corners_[3 * f + 2].v);
                Vec3 n = cross(p1 - p0, p2 - p0);
                if (!(dot(n, n) > 0)) continue;
                bool on = onSurface(corners_[3 * f].v, corners_[3 * f + 1].v, corners_[3 * f + 2].v);
                fold_area_[f] = float(faceFold(p0, p1, p2, normalize(n), on));
                folded_total_ += fold_area_[f];
            }
    }
    point_next_.assign(vertex_count, kNone);
    point_dist_.assign(vertex_count, 0.0f);

    cost_.assign(vertex_count, kInf);
    guard_.assign(vertex_count, 0.0f);
    bounded_.assign(vertex_count, 0);
    target_.assign(vertex_count, kNone);
    heap_pos_.assign(vertex_count, kNone);
    heap_own_.resize(vertex_count);
    heap_data_ = heap_own_.data();
    heap_cap_ = heap_own_.size();
    run_bytes_ = corners_.capacity() * sizeof(Corner) + wedges_.capacity() * 4 + actual_.capacity() * 4 +
                 input_normals_.size() * 4 + head_.size() * 4 + kind_.size() + quadrics_.size() * sizeof(Quadric) +
                 reach_.size() * 4 + cost_.size() * 4 + guard_.size() * 4 + bounded_.size() + target_.size() * 4 +
                 heap_cap_ * sizeof(HeapEntry) + heap_pos_.size() * 4 + face_points_.size() * 4 +
                 point_next_.size() * 4 + point_dist_.size() * 4 + wedge_start_.size() * 4 + wedge_ids_.size() * 4 +
                 mesh_.surface.bytes() + fold_area_.capacity() * 4 + shell_.capacity() * 4 +
                 (shell_volume0_.capacity() + shell_volume_.capacity()) * 8 + shell_scale_.capacity() * 4;
    phase(run_bytes_);
    stats_.working_bytes = peak;
}

Simplifier::Simplifier(const Simplifier& primary, SimplifyStats& stats)
    : mesh_(primary.mesh_), positions_(primary.positions_), stride_(primary.stride_),
      vertex_count_(primary.vertex_count_), options_(primary.options_), stats_(stats),
      cos_foldover_(primary.cos_foldover_), inv_diagonal_(primary.inv_diagonal_), slack_(primary.slack_),
      budget_(primary.budget_), level_cap_(primary.level_cap_), folded_total_(primary.folded_total_),
      fold_allowance_(primary.fold_allowance_) {}

// Does the hard wedge change across the edge facing corner prv(c), i.e. edge (vert(c), vert(nxt c))?
bool Simplifier::seamAcross(uint32_t c) const {
    uint32_t o = corners_[prv(c)].o;
    return o != kNone && (wedge(c) != wedge(prv(o)) || wedge(nxt(c)) != wedge(nxt(o)));
}

// Per-vertex quadrics: the planes of the faces around each vertex, weighted by sqrt(2 x area) (as
// meshoptimizer weighs them, so that face and edge planes scale alike), plus, for every border or
// hard-seam edge, the plane through the edge perpendicular to its face, weighted by
// kBoundaryWeight x edge length. Planes through the vertex itself have offset 0 in its frame.
// Big meshes split the vertices into one range per thread; each range takes its planes in corner
// order, as the one serial loop does, so every quadric is summed in the same order whatever the
// thread count.
void Simplifier::buildQuadrics() {
    quadrics_.assign(vertex_count_, Quadric{});
    const float s = inv_diagonal_;
    size_t parts = corners_.size() >= (size_t(3) << 18) ? threadCount(options_.threads) : 1;
    parallelFor(parts, unsigned(parts), [&](size_t part) {
        uint32_t lo = uint32_t(vertex_count_ * part / parts), hi = uint32_t(vertex_count_ * (part + 1) / parts);
        auto mine = [lo, hi](uint32_t v) { return v >= lo && v < hi; };
        uint32_t normal_of = kNone;  // the face whose normal r holds: once per face, not per corner
        Vec3 r{};
        for (uint32_t c = 0; c < corners_.size(); ++c) {
            uint32_t v = vert(c), f = c / 3;
            if (!mine(v) && !mine(vert(nxt(c)))) continue;
            bool border = corners_[prv(c)].o == kNone || seamAcross(c);
            if (!mine(v) && !border) continue;
            if (f != normal_of) r = rawNormal(f) * (s * s), normal_of = f;
            float len = length(r);
            if (!(len > 0)) continue;
            Vec3 n = r * (1.0f / len);
            if (mine(v)) addPlane(quadrics_[v], n, 0.0f, std::sqrt(len));
            // The edge (v, next) of this face, when it is a border or a hard seam: its plane goes
            // to both of its ends.
            if (!border) continue;
            uint32_t w = vert(nxt(c));
            Vec3 e = (pos(w) - pos(v)) * s;
            float el = length(e);
            if (!(el > 0)) continue;
            Vec3 m = normalize(cross(e, n));
            if (mine(v)) addPlane(quadrics_[v], m, 0.0f, kBoundaryWeight * el);
            if (mine(w)) addPlane(quadrics_[w], m, 0.0f, kBoundaryWeight * el);
        }
    });
}

// Lists every original id at each welded position, sorted by (class, id), for soft picks.
void Simplifier::buildWedgeLists() {
    wedge_start_.assign(vertex_count_ + 1, 0);
    for (uint32_t id = 0; id < vertex_count_; ++id) wedge_start_[remap_[id] + 1]++;
    for (size_t v = 0; v < vertex_count_; ++v) wedge_start_[v + 1] += wedge_start_[v];
    wedge_ids_.resize(vertex_count_);
    std::vector<uint32_t> fill(wedge_start_.begin(), wedge_start_.end() - 1);
    for (uint32_t id = 0; id < vertex_count_; ++id) wedge_ids_[fill[remap_[id]]++] = id;
    for (size_t v = 0; v < vertex_count_; ++v)
        std::sort(wedge_ids_.begin() + wedge_start_[v], wedge_ids_.begin() + wedge_start_[v + 1],
                  [&](uint32_t a, uint32_t b) { return classOf(a) < classOf(b) || (classOf(a) == classOf(b) && a < b); });
}

// Collects the corners around v in fan order into fan_, with each corner's next and prev vertex
// in fan_a_ / fan_b_. For an open fan, the first corner's edge (v, next) and the last corner's
// edge (prev, v) are the two border edges. Returns true for a closed fan.
bool Simplifier::gatherFan(uint32_t v) {
    fan_.clear();
    fan_a_.clear();
    fan_b_.clear();
    uint32_t start = head_[v];
    if (start == kNone) return false;
    // Walk forward across (prev, v); a closed fan ends back at the start after one turn.
    uint32_t c = start;
    for (size_t guard = 0; guard < corners_.size(); ++guard) {
        uint32_t n = nxt(c), p = prv(c);
        fan_.push_back(c);
        fan_a_.push_back(corners_[n].v);
        fan_b_.push_back(corners_[p].v);
        uint32_t o = corners_[n].o;
        if (o == kNone) break;
        c = nxt(o);
        if (c == start) return true;
    }
    // Open fan: collect the faces behind the start too, then put them first.
    size_t forward = fan_.size();
    c = start;
    for (size_t guard = 0; guard < corners_.size(); ++guard) {
        uint32_t o = corners_[prv(c)].o;
        if (o == kNone) break;
        c = prv(o);
        fan_.push_back(c);
        fan_a_.push_back(corners_[nxt(c)].v);
        fan_b_.push_back(corners_[prv(c)].v);
    }
    for (std::vector<uint32_t>* arr : {&fan_, &fan_a_, &fan_b_}) {
        std::reverse(arr->begin() + forward, arr->end());
        std::rotate(arr->begin(), arr->begin() + forward, arr->end());
    }
    return false;
}

// Classifies vertices [begin, end); returns how many of them are complex (the locked ones are
// counted once vertex_lock is applied).
uint32_t Simplifier::classify(const std::vector<uint8_t>& complex, const std::vector<uint32_t>& incident,
                              uint32_t begin, uint32_t end) {
    uint32_t locked = 0;
    for (uint32_t v = begin; v < end; ++v) {
        if (head_[v] == kNone) continue;  // not a welded representative, or unused
        if (complex[v]) {
            kind_[v] = kComplex;
            locked++;
            continue;
        }
        bool closed = gatherFan(v);
        if (fan_.size() != incident[v]) {  // several fans meet here: a bowtie vertex
            kind_[v] = kComplex;
            locked++;
            continue;
        }
        uint32_t seams = 0;
        for (uint32_t c : fan_) seams += seamAcross(c) ? 1 : 0;
        // A closed fan whose faces all share v's wedge is manifold for v's own attributes even if
        // a neighbour's wedges change across some edge (a half seam, as next to a pole with one
        // wedge per face); topologyAllows keeps those edges where they are.
        bool one_wedge = true;
        for (uint32_t c : fan_) one_wedge &= wedge(c) == wedge(fan_[0]);
        uint8_t k;
        if (seams == 0 || (closed && one_wedge))
            k = closed ? kManifold : (options_.lock_border ? kLocked : kBorder);
        else
            k = (closed && seams == 2) ? kSeam : kLocked;
        kind_[v] = k;
    }
    return locked;
}
// Link condition, duplicate faces and the wedge map of collapsing the centre of fan_ onto t.
bool Simplifier::topologyAllows(uint32_t s, uint32_t t) {
    size_t k = fan_.size();
    // In a fan, b of one face is a of the next, so the a's and the open ends are every neighbour.
    near_.clear();
    for (size_t i = 0; i < k; ++i) {
        near_.push_back(fan_a_[i]);
        if (fan_b_[i] != fan_a_[i + 1 < k ? i + 1 : 0]) near_.push_back(fan_b_[i]);
    }
    // A few neighbours are searched in place; many (a pole, a fan cap) sorted.
    const bool sorted = near_.size() > 24;
    if (sorted) {
        std::sort(near_.begin(), near_.end());
        near_.erase(std::unique(near_.begin(), near_.end()), near_.end());
    }
    near_counted_.assign(near_.size(), 0);
    auto slot = [&](uint32_t v) -> uint8_t* {
        if (sorted) {
            auto it = std::lower_bound(near_.begin(), near_.end(), v);
            return it != near_.end() && *it == v ? &near_counted_[size_t(it - near_.begin())] : nullptr;
        }
        for (size_t i = 0; i < near_.size(); ++i)  // the first copy of v, if listed twice
            if (near_[i] == v) return &near_counted_[i];
        return nullptr;
    };
    // Whether v is a neighbour of s that t's fan reached (a common neighbour).
    auto common_to_both = [&](uint32_t v) {
        const uint8_t* p = slot(v);
        return p && *p;
    };
    uint32_t removed = 0;
    uint32_t map_from[2] = {kNone, kNone}, map_to[2] = {kNone, kNone};
    for (size_t i = 0; i < k; ++i) {
        uint32_t a = fan_a_[i], b = fan_b_[i];
        if (a == t || b == t) {
            uint32_t c = fan_[i];
            if (removed == 2) return false;
            map_from[removed] = wedge(c);
            map_to[removed] = wedge(a == t ? nxt(c) : prv(c));
            removed++;
        }
    }
    // The wedge map must be a function and injective, or a seam would open or merge.
    if (removed == 2 && (map_from[0] == map_from[1]) != (map_to[0] == map_to[1])) return false;
    if (!wedges_.empty())
        for (uint32_t c : fan_) {
            uint32_t w = wedges_[c];
            if (w != map_from[0] && w != map_from[1]) return false;
        }
    // Common neighbours of s and t must be exactly the far vertices of the removed faces.
    uint32_t common = 0, t_faces = 0;
    auto count = [&](uint32_t v) {
        uint8_t* p = slot(v);
        if (p && !*p) *p = 1, common++;
    };
    forEachCorner(t, [&](uint32_t c) {
        t_faces++;
        count(vert(nxt(c)));
        count(vert(prv(c)));
    });
    if (common != removed) return false;
    if (!wedges_.empty() && !gluesConsistently(t, map_from, map_to)) return false;
    // A half seam at a manifold s (a neighbour whose wedge changes across edge s-a) may only merge
    // into the existing edge t-a: moving it elsewhere would move the seam.
    if (kind_[s] == kManifold && !wedges_.empty()) {
        for (size_t i = 0; i < k; ++i) {
            uint32_t c2 = fan_[i], o = corners_[prv(c2)].o;
            if (wedge(nxt(c2)) != wedge(nxt(o)) && !common_to_both(fan_a_[i])) return false;
        }
    }
    // Never delete the last face of t or of a far vertex: a component would vanish.
    if (k == removed) {
        if (t_faces == removed) return false;
        for (size_t i = 0; i < k; ++i) {
            uint32_t x = fan_a_[i] == t ? fan_b_[i] : fan_a_[i];
            if (faceCount(x) <= 1) return false;
        }
    }
    // A surviving face whose two other vertices are both common would duplicate a face of t if t
    // has a face on both of them (a valence-3 vertex on a closed patch, as a tetrahedron's apex).
    for (size_t i = 0; i < k; ++i) {
        uint32_t a = fan_a_[i], b = fan_b_[i];
        if (a == t || b == t) continue;
        if (!common_to_both(a) || !common_to_both(b)) continue;
        bool twin = false;
        forEachCorner(t, [&](uint32_t c) {
            uint32_t x = vert(nxt(c)), y = vert(prv(c));
            twin |= (x == a && y == b) || (x == b && y == a);
        });
        if (twin) return false;
    }
    return true;
}

// The corner of face (c's face) at welded vertex v, or kNone.
static inline uint32_t cornerAt(const std::vector<Corner>& corners, uint32_t c, uint32_t v) {
    uint32_t base = c - c % 3;
    for (uint32_t k = 0; k < 3; ++k)
        if (corners[base + k].v == v) return base + k;
    return kNone;
}

// Each dying face (s, t, x) glues its neighbours across (t, x) and (x, s) onto each other. Their
// new shared edge must keep the seam pattern of both edges it replaces, and a seam edge never
// turns into a border edge.
bool Simplifier::gluesConsistently(uint32_t t, const uint32_t map_from[2], const uint32_t map_to[2]) const {
    for (size_t i = 0; i < fan_.size(); ++i) {
        uint32_t c = fan_[i];
        bool t_next = fan_a_[i] == t;
        if (!t_next && fan_b_[i] != t) continue;
        uint32_t ct = t_next ? nxt(c) : prv(c), cx = t_next ? prv(c) : nxt(c);
        uint32_t x = corners_[cx].v;
        uint32_t oa = corners_[c].o, ob = corners_[ct].o;  // across (t, x) and across (x, s)
        uint32_t s = corners_[c].v;
        // Patterns: does each end of an edge keep its wedge across it? (t or s end, x end)
        bool pa_t = true, pa_x = true, pb_t = true, pb_x = true;
        uint32_t ta = kNone, xa = kNone, sb = kNone, xb = kNone;
        if (oa != kNone) {
            ta = wedges_[cornerAt(corners_, oa, t)];
            xa = wedges_[cornerAt(corners_, oa, x)];
            pa_t = ta == wedges_[ct];
            pa_x = xa == wedges_[cx];
        }
        if (ob != kNone) {
            sb = wedges_[cornerAt(corners_, ob, s)];
            xb = wedges_[cornerAt(corners_, ob, x)];
            pb_t = sb == wedges_[c];
            pb_x = xb == wedges_[cx];
        }
        if (oa != kNone && ob != kNone) {
            // The merged edge lies where (t, x) was. It may keep (t, x)'s pattern: a seam there
            // stays where it is, and a clean (x, s) only vanishes (a face next to a chart border
            // collapsing onto it). It may take (x, s)'s pattern only when s slides along its
            // seam: the seam x-s-t becomes the chord x-t, as a border loses an ear, and the
            // texture deviation measures what that moves. Anything else opens, cuts or moves a
            // seam, or a half seam (as at a pole with a wedge per face).
            uint32_t tb = sb == map_from[0] ? map_to[0] : sb == map_from[1] ? map_to[1] : kNone;
            if (tb == kNone) return false;
            bool p_t = ta == tb, p_x = xa == xb;
            bool keeps_tx = p_t == pa_t && p_x == pa_x, keeps_xs = p_t == pb_t && p_x == pb_x;
            if (!keeps_tx && !(keeps_xs && kind_[s] == kSeam)) return false;
        } else if (!(pa_t && pa_x && pb_t && pb_x)) {
            return false;  // a seam edge would become a border: a chart side would vanish
        }
    }
    return true;
}

// Number of faces around v reachable from its head corner.
uint32_t Simplifier::faceCount(uint32_t v) const {
    uint32_t n = 0;
    forEachCorner(v, [&](uint32_t) { n++; });
    return n;
}

// True when moving the centre of fan_ to t leaves every surviving face with a usable area and
// facing the same way as the input surface at its corners. The per-collapse fold-over test only
// bounds each step, so without this reference small turns could add up to a flip.
bool Simplifier::keepsFacesValid(uint32_t t) {
    Vec3 pt = pos(t), nt = inputNormal(t);
    for (size_t i = 0; i < fan_.size(); ++i) {
        uint32_t a = fan_a_[i], b = fan_b_[i];
        if (a == t || b == t) continue;
        Vec3 ea = pos(a) - pt, eb = pos(b) - pt;
        Vec3 nc = cross(ea, eb);
        // sin of the angle at t below 1e-6: too thin to keep a meaningful normal.
        if (!(dot(nc, nc) > 1e-12f * dot(ea, ea) * dot(eb, eb))) return false;
        Vec3 ref = nt + inputNormal(a) + inputNormal(b);
        // Strictly in front, with a margin for rounding: a face at right angles to its reference
        // is no better than a flipped one.
        if (!(dot(nc, ref) > 1e-3f * length(nc) * length(ref))) {
            stats_.foldover_rejections++;
            return false;
        }
    }
    return true;
}

// Sum of |n_c| - n_c . n^_p over the faces of the cached fan that survive moving its centre to pt
// (Eqs. 3-4). Sets *folds when a surviving face would turn by more than the fold-over angle or
// lose its area. Faces that contain t die with the collapse and count nothing.
float Simplifier::surviveCost(Vec3 pt, uint32_t t, size_t k, bool* folds) const {
    size_t kp = stride4_;
    const float *ax = &soa_[0], *ay = ax + kp, *az = ay + kp, *bx = az + kp, *by = bx + kp, *bz = by + kp;
    const float *nx = bz + kp, *ny = nx + kp, *nz = ny + kp;
    const uint32_t* fa = fan_a_.data();
    const uint32_t* fb = fan_b_.data();
#if defined(__SSE2__)
    // Four faces per step; padded entries have fa == kNone and are masked out.
    (void)k;
    __m128 px = _mm_set1_ps(pt.x), py = _mm_set1_ps(pt.y), pz = _mm_set1_ps(pt.z);
    __m128 cosf = _mm_set1_ps(cos_foldover_), zero = _mm_setzero_ps();
    __m128i tt = _mm_set1_epi32(int(t)), none = _mm_set1_epi32(-1);
    __m128 sum = zero, bad = zero;
    for (size_t i = 0; i < kp; i += 4) {
        __m128i ia = _mm_loadu_si128(reinterpret_cast<const __m128i*>(fa + i));
        __m128i ib = _mm_loadu_si128(reinterpret_cast<const __m128i*>(fb + i));
        __m128i dead = _mm_or_si128(_mm_or_si128(_mm_cmpeq_epi32(ia, tt), _mm_cmpeq_epi32(ib, tt)),
                                    _mm_cmpeq_epi32(ia, none));
        __m128 live = _mm_castsi128_ps(_mm_xor_si128(dead, none));
        __m128 eax = _mm_sub_ps(_mm_loadu_ps(ax + i), px), eay = _mm_sub_ps(_mm_loadu_ps(ay + i), py),
               eaz = _mm_sub_ps(_mm_loadu_ps(az + i), pz);
        __m128 ebx = _mm_sub_ps(_mm_loadu_ps(bx + i), px), eby = _mm_sub_ps(_mm_loadu_ps(by + i), py),
               ebz = _mm_sub_ps(_mm_loadu_ps(bz + i), pz);
        __m128 cx = _mm_sub_ps(_mm_mul_ps(eay, ebz), _mm_mul_ps(eaz, eby));
        __m128 cy = _mm_sub_ps(_mm_mul_ps(eaz, ebx), _mm_mul_ps(eax, ebz));
        __m128 cz = _mm_sub_ps(_mm_mul_ps(eax, eby), _mm_mul_ps(eay, ebx));
        __m128 len = _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(cx, cx), _mm_mul_ps(cy, cy)), _mm_mul_ps(cz, cz)));
        __m128 d = _mm_add_ps(_mm_add_ps(_mm_mul_ps(cx, _mm_loadu_ps(nx + i)), _mm_mul_ps(cy, _mm_loadu_ps(ny + i))),
                              _mm_mul_ps(cz, _mm_loadu_ps(nz + i)));
        sum = _mm_add_ps(sum, _mm_and_ps(live, _mm_sub_ps(len, d)));
        __m128 fold = _mm_or_ps(_mm_cmplt_ps(_mm_sub_ps(d, _mm_mul_ps(cosf, len)), zero), _mm_cmple_ps(len, zero));
        bad = _mm_or_ps(bad, _mm_and_ps(live, fold));
    }
    *folds = _mm_movemask_ps(bad) != 0;
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, sum);
    return (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]);
#else
    float cost = 0;
    bool fold = false;
    for (size_t i = 0; i < k; ++i) {
        if (fa[i] == t || fb[i] == t) continue;
        float eax = ax[i] - pt.x, eay = ay[i] - pt.y, eaz = az[i] - pt.z;
        float ebx = bx[i] - pt.x, eby = by[i] - pt.y, ebz = bz[i] - pt.z;
        float cx = eay * ebz - eaz * eby, cy = eaz * ebx - eax * ebz, cz = eax * eby - eay * ebx;
        float len = std::sqrt(cx * cx + cy * cy + cz * cz);
        float d = cx * nx[i] + cy * ny[i] + cz * nz[i];
        fold |= !(len > 0) || d - cos_foldover_ * len < 0;
        cost += len - d;
    }
    *folds = fold;
    return cost;
#endif
}


// Where each face of fan_ goes when its centre s collapses onto t: new_hard_[i] and
// new_actual_[i] for the surviving faces (kNone for the dying ones). A corner keeps the wedge
// pattern of the dying face on its side: the same actual wedge as a dying face's corner at s maps
// to that face's corner at t; a corner of the same class but another actual wedge (a soft seam,
// such as a flat-shading crease) takes the wedge of t in the mapped class nearest to what it
// showed, and *shade_cost gets area x (its squared distance - the one along the dying face's
// edge). Returns false when some corner's class has no image (a hard seam that would tear).
bool Simplifier::mapCorners(uint32_t t, float* shade_cost) {
    size_t k = fan_.size();
    new_hard_.resize(k);
    new_actual_.resize(k);
    Dying dying[2];
    uint32_t removed = 0;
    for (size_t i = 0; i < k; ++i) {
        new_hard_[i] = new_actual_[i] = kNone;
        if (fan_a_[i] != t && fan_b_[i] != t) continue;
        if (removed == 2) return false;
        uint32_t c = fan_[i], ct = fan_a_[i] == t ? nxt(c) : prv(c);
        dying[removed++] = {wedge(c), actual(c), wedge(ct), actual(ct)};
    }
    float shade = 0;
    Vec3 pt = pos(t);
    for (size_t i = 0; i < k; ++i) {
        if (fan_a_[i] == t || fan_b_[i] == t) continue;
        uint32_t c = fan_[i], h = wedge(c), a = actual(c);
        const Dying* same = nullptr;
        for (uint32_t j = 0; j < removed && !same; ++j)
            if (dying[j].as == a) same = &dying[j];
        if (same) {
            new_hard_[i] = same->ht;
            new_actual_[i] = same->at;
            continue;
        }
        for (uint32_t j = 0; j < removed && !same; ++j)
            if (dying[j].hs == h) same = &dying[j];
        if (!same) return false;
        new_hard_[i] = same->ht;
        new_actual_[i] = same->at;
        if (wedge_ids_.empty()) continue;
        // A soft seam: the nearest wedge of t's class, ties to the lower id.
        float best = kInf;
        for (uint32_t w = wedge_start_[t]; w < wedge_start_[t + 1]; ++w) {
            uint32_t id = wedge_ids_[w];
            if (classOf(id) != same->ht) continue;
            float d = attributeDistance(a, id);
            if (d < best) best = d, new_actual_[i] = id;
        }
        float along = attributeDistance(same->as, same->at);
        if (best > along) {
            float area = 0.5f * length(cross(pos(fan_a_[i]) - pt, pos(fan_b_[i]) - pt));
            shade += area * (best - along);
        }
    }
    *shade_cost = shade;
    return true;
}

// Texture deviation of collapsing fan_'s centre s onto t, after mapCorners: for each texture
// chart around s (hard wedge), the texture point uv(s) is shown, after the collapse, where the
// face whose new UV triangle holds it maps it (barycentric in UV, then in 3D); the deviation is
// its distance from s, the smallest over the faces holding it (all faces of the chart when none
// does). Constant-UV faces (palette charts) move no texture. Relative to the diagonal.
float Simplifier::textureDeviation(uint32_t t) const {
    const float* uv = options_.vertex_uvs;
    Vec3 ps = pos(fan_.empty() ? t : vert(fan_[0])), pt = pos(t);
    float worst = 0;
    size_t k = fan_.size();
    for (size_t i = 0; i < k; ++i) {
        if (new_hard_[i] == kNone) continue;
        uint32_t h = wedge(fan_[i]);
        bool first = true;
        for (size_t j = 0; j < i && first; ++j) first = !(new_hard_[j] != kNone && wedge(fan_[j]) == h);
        if (!first) continue;  // this chart was measured with an earlier face
        const float* q = uv + 2 * size_t(actual(fan_[i]));
        if (!(q[0] == q[0] && q[1] == q[1])) continue;  // no texture here
        float inside = kInf, any = kInf;
        for (size_t j = i; j < k; ++j) {
            if (new_hard_[j] == kNone || wedge(fan_[j]) != h) continue;
            uint32_t c = fan_[j];
            const float* ua = uv + 2 * size_t(actual(nxt(c)));
            const float* ub = uv + 2 * size_t(actual(prv(c)));
            const float* un = uv + 2 * size_t(new_actual_[j]);
            float e1x = ub[0] - ua[0], e1y = ub[1] - ua[1], e2x = un[0] - ua[0], e2y = un[1] - ua[1];
            float det = e1x * e2y - e1y * e2x;
            float scale = std::fabs(e1x) + std::fabs(e1y) + std::fabs(e2x) + std::fabs(e2y);
            float d;
            if (!(std::fabs(det) > 1e-7f * scale * scale)) {
                // Degenerate UV triangle: no texture moves when every UV is the same point.
                bool constant = scale == 0 && q[0] == ua[0] && q[1] == ua[1];
                if (!constant) continue;
                d = 0;
                inside = 0;
            } else {
                float qx = q[0] - ua[0], qy = q[1] - ua[1];
                float lb = (qx * e2y - qy * e2x) / det, ln = (e1x * qy - e1y * qx) / det, la = 1 - lb - ln;
                Vec3 p = pos(fan_a_[j]) * la + pos(fan_b_[j]) * lb + pt * ln;
                d = length(p - ps);
                if (la >= -1e-3f && lb >= -1e-3f && ln >= -1e-3f) inside = std::min(inside, d);
            }
            any = std::min(any, d);
        }
        float dev = inside != kInf ? inside : any;
        if (dev != kInf) worst = std::max(worst, dev);
    }
    return worst * inv_diagonal_;
}

// After mapCorners: a dying face whose chart keeps no face round s and ends at its far edge (a
// seam or a border) is a chart of its own, as a sliver chart of a scan's atlas, or a one-triangle
// material island, between a seam vertex's two seam edges. What it showed is shown nowhere after
// the collapse, and its neighbours' attributes stretch over its area: every point of it shows
// those of the chart across its nearest edge, so it counts as moved by its inradius (2 x area /
// perimeter), textured or not. Relative to the diagonal; 0 when no chart vanishes.
float Simplifier::vanishedChart() const {
    float worst = 0;
    size_t k = fan_.size();
    if (k == 0) return 0;
    Vec3 ps = pos(vert(fan_[0]));
    for (size_t i = 0; i < k; ++i) {
        if (new_hard_[i] != kNone) continue;
        uint32_t c = fan_[i], h = wedge(c);
        bool kept = false;
        for (size_t j = 0; j < k && !kept; ++j) kept = new_hard_[j] != kNone && wedge(fan_[j]) == h;
        if (kept || (corners_[c].o != kNone && !seamAcross(nxt(c)))) continue;  // an ear: the chart goes on
        Vec3 a = pos(fan_a_[i]), b = pos(fan_b_[i]);
        float perimeter = length(a - ps) + length(b - a) + length(ps - b);
        if (perimeter > 0) worst = std::max(worst, length(cross(a - ps, b - ps)) / perimeter);
    }
    return worst * inv_diagonal_;
}

// Distance from p (the collapsing vertex's position) to the faces of fan_ that survive a collapse
// onto t, as they will be; 0 when none survives.
float Simplifier::fanDistance(Vec3 p, uint32_t t) const {
    float best = kInf;
    Vec3 pt = pos(t);
    for (size_t i = 0; i < fan_.size(); ++i) {
        if (fan_a_[i] == t || fan_b_[i] == t) continue;
        best = std::min(best, pointTriangleDistance(p, pt, pos(fan_a_[i]), pos(fan_b_[i])));
    }
    return best == kInf ? 0.0f : best;
}

// The farthest that s and the removed vertices tracked on its faces will be from the faces that
// replace them when s collapses onto t (each to the nearest of them), relative to the diagonal.
// Each point's placement is kept in placed_, for attachTracked to apply if the collapse follows.
float Simplifier::measureTracked(uint32_t s, uint32_t t) {
    // The fan's surviving faces as they will be: corner positions and unit normal, so that a
    // face whose plane is already farther than the best one so far costs one dot product.
    Vec3 pt = pos(t);
    moved_.clear();
    for (size_t i = 0; i < fan_.size(); ++i) {
        if (fan_a_[i] == t || fan_b_[i] == t) continue;
        Vec3 a = pos(fan_a_[i]), b = pos(fan_b_[i]);
        moved_.push_back({a, b, normalize(cross(a - pt, b - pt)), fan_[i] / 3, 0.0f, onSurface(t, fan_a_[i], fan_b_[i])});
    }
    uint32_t s_vertex = vert(fan_[0]);
    placed_.clear();
    float worst = 0;
    bool folded = false;
    auto place = [&](uint32_t p) {
        Vec3 q = pos(p);
        float best = kInf;
        uint32_t face = kNone;
        Vec3 normal = {0, 0, 0};
        auto tryFace = [&](const MovedFace& m) {
            if (std::fabs(dot(m.n, q - pt)) >= best) return;
            float d = pointTriangleDistance(q, pt, m.a, m.b);
            if (d < best) best = d, face = m.face, normal = m.n;
        };
        // In fan order, the first nearest wins (ties matter: they decide later attachments).
        for (const MovedFace& m : moved_) tryFace(m);
        if (face == kNone) {
            // Every face of s dies (its last two): the points go to t's faces that do not touch
            // s, which the collapse leaves as they are.
            forEachCorner(t, [&](uint32_t c) {
                uint32_t a = vert(nxt(c)), b = vert(prv(c));
                if (a == s_vertex || b == s_vertex) return;
                float d = pointTriangleDistance(q, pt, pos(a), pos(b));
                if (d < best) best = d, face = c / 3, normal = cross(pos(a) - pt, pos(b) - pt);
            });
        }
        if (face == kNone) return;  // nothing would be left: the collapse is refused anyway
        // The surface a removed vertex stood for must not face away from the face it now sits
        // on: that is a slab flattened onto its other side, a thin part turned into a blade, a
        // shell folded (issue 18). Its input normal is the area-weighted sum of its faces'.
        if (options_.tracked_orientation && dot(normal, inputNormal(p)) < 0) folded = true;
        worst = std::max(worst, best);
        placed_.push_back({p, face, best});
    };
    place(s);
    for (uint32_t c : fan_)
        for (uint32_t p = face_points_[c / 3]; p != kNone; p = point_next_[p]) place(p);
    placed_worst_ = worst * inv_diagonal_;
    if (folded) {
        stats_.tracked_fold_rejections++;
        return kInf;  // never fits: the collapse waits until s's neighbourhood changes
    }
    if (!surface_.nodes.empty()) {
        double room = fold_allowance_ - folded_total_;
        fold_delta_ = foldChange(pt, room);
        if (fold_delta_ > 0 && fold_delta_ > room) {
            stats_.surface_fold_rejections++;
            return kInf;
        }
    }
    return placed_worst_;
}

// Shells: connected components of the input's faces (through shared welded vertices). A shell
// is guarded when it is closed (every edge has its opposite) and encloses a volume worth the
// name: at least 1e-3 of its area times its box diagonal (a flat double-sided card does not).
size_t Simplifier::buildShells() {
    std::vector<uint32_t> parent(vertex_count_);
    for (uint32_t v = 0; v < vertex_count_; ++v) parent[v] = v;
    auto find = [&](uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (uint32_t c = 0; c < corners_.size(); c += 3) {
        uint32_t a = find(vert(c)), b = find(vert(c + 1)), d = find(vert(c + 2));
        uint32_t r = std::min({a, b, d});
        parent[a] = parent[b] = parent[d] = r;
    }
    shell_.assign(vertex_count_, kNone);
    uint32_t shells = 0;
    for (uint32_t v = 0; v < vertex_count_; ++v) {
        uint32_t r = find(v);
        if (shell_[r] == kNone) shell_[r] = shells++;
        shell_[v] = shell_[r];
    }
    std::vector<uint8_t> open(shells, 0);
    std::vector<double> area(shells, 0.0);
    std::vector<float> lo(3 * size_t(shells), kInf), hi(3 * size_t(shells), -kInf);
    shell_volume0_.assign(shells, 0.0);
    for (uint32_t c = 0; c < corners_.size(); c += 3) {
        uint32_t sh = shell_[vert(c)];
        Vec3 p0 = pos(vert(c)), p1 = pos(vert(c + 1)), p2 = pos(vert(c + 2));
        Vec3 n = cross(p1 - p0, p2 - p0);
        area[sh] += 0.5 * double(length(n));
        shell_volume0_[sh] += tetraVolume(p0, p1, p2);
        for (int k = 0; k < 3; ++k) {
            if (corners_[c + k].o == kNone) open[sh] = 1;
            Vec3 p = pos(vert(c + k));
            float q[3] = {p.x, p.y, p.z};
            for (int a = 0; a < 3; ++a) lo[3 * sh + a] = std::min(lo[3 * sh + a], q[a]), hi[3 * sh + a] = std::max(hi[3 * sh + a], q[a]);
        }
    }
    shell_volume_ = shell_volume0_;
    shell_scale_.assign(shells, 0.0f);
    for (uint32_t sh = 0; sh < shells; ++sh) {
        Vec3 d = {hi[3 * sh] - lo[3 * sh], hi[3 * sh + 1] - lo[3 * sh + 1], hi[3 * sh + 2] - lo[3 * sh + 2]};
        double diag = double(length(d));
        if (open[sh] || !(std::fabs(shell_volume0_[sh]) >= 1e-3 * area[sh] * diag) || !(diag > 0)) continue;
        shell_scale_[sh] = float(options_.volume_weight * diag) * inv_diagonal_;
    }
    return parent.capacity() * 4 + shell_.capacity() * 4 + open.capacity() + area.capacity() * 8 +
           (lo.capacity() + hi.capacity()) * 4 + (shell_volume0_.capacity() + shell_volume_.capacity()) * 8 +
           shell_scale_.capacity() * 4;
}

// The shells' volumes from the live faces (after a cluster phase, whose workers do not track them).
void Simplifier::recomputeShellVolumes() {
    std::fill(shell_volume_.begin(), shell_volume_.end(), 0.0);
    for (uint32_t c = 0; c < corners_.size(); c += 3) {
        if (vert(c) == kNone) continue;
        Vec3 p0 = pos(vert(c)), p1 = pos(vert(c + 1)), p2 = pos(vert(c + 2));
        shell_volume_[shell_[vert(c)]] += tetraVolume(p0, p1, p2);
    }
}

// The change in folded area if the fan's surviving faces (moved_, their corner at pt) replace
// s's fan: a sample of a face is folded when the input face nearest to it points away from it.
// Samples are the centroids of the 16 quarter-size sub-triangles, as foldedArea samples at its
// default subdivision; each face's folded area goes into moved_[].fold. Every face of a level is
// an input face or was measured here when a collapse last changed it, so the level's folded area
// is the running total (folded_total_). Stops counting once the change exceeds room.
double Simplifier::foldChange(Vec3 pt, double room) {
    double before = 0, after = 0;
    for (uint32_t c : fan_) before += fold_area_[c / 3];
    for (MovedFace& m : moved_) {
        if (!(dot(m.n, m.n) > 0)) continue;  // a zero-area face has no side
        m.fold += float(faceFold(pt, m.a, m.b, m.n, m.on_surface));
        after += m.fold;
        if (after - before > room && after - before > 0) break;  // refused whatever the rest holds
    }
    return after - before;
}

// The folded area of face (pt, a, b) with unit normal n: its 16 samples (foldChange) whose nearest
// reference face points away from n. on_surface: its corners lie on input faces.
double Simplifier::faceFold(Vec3 pt, Vec3 a, Vec3 b, Vec3 n, bool on_surface) {
    // Faces within foldTolerance of the nearest count as equally near (float noise of points on
    // an input face); among them the best-aligned decides, so back-to-back faces never fold.
    constexpr uint32_t kSub = 4;
    const float inv = 1.0f / kSub;
    Vec3 e1 = a - pt, e2 = b - pt;
    const float tol = foldTolerance(diagonal(), e1, e2);
    float share = 0.5f * length(cross(e1, e2)) * inv * inv;
    if (on_surface) {
        // A sample's nearest input face is no farther than its nearest corner, which lies on one;
        // when no face pointing away from n comes that close (plus tol) to the face's box, no
        // sample can fold, and one walk of the tree answers for all 16 (most faces on a smooth
        // surface). The margin covers the rounding of the samples and of the distances.
        float reach = 0;
        forEachSubTriangleCentroid<float>(kSub, [&](float u, float v) {
            Vec3 p = pt + e1 * u + e2 * v;
            reach = std::max(reach, std::min({length(p - pt), length(p - a), length(p - b)}));
        });
        float scale = std::max({std::fabs(pt.x), std::fabs(pt.y), std::fabs(pt.z), std::fabs(a.x), std::fabs(a.y),
                                std::fabs(a.z), std::fabs(b.x), std::fabs(b.y), std::fabs(b.z), surface_.scale});
        const float margin = 64 * std::numeric_limits<float>::epsilon() * scale;
        reach = reach * (1 + 1e-5f) + tol + 2 * margin;
        float lo[3], hi[3];
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min({(&pt.x)[k], (&a.x)[k], (&b.x)[k]}) - margin;
            hi[k] = std::max({(&pt.x)[k], (&a.x)[k], (&b.x)[k]}) + margin;
        }
        if (std::isfinite(reach) && !facingAwayWithin(surface_, lo, hi, &n.x, reach)) return 0;
    }
    float fold = 0;
    forEachSubTriangleCentroid<float>(kSub, [&](float u, float v) {
        Vec3 p = pt + e1 * u + e2 * v;
        if (nearestFaceAlignment(surface_, &p.x, &n.x, tol, surface_query_) < 0) fold += share;
    });
    return fold;
}

// Moves the points that measureTracked placed onto their new faces; the collapse must follow.
void Simplifier::attachTracked() {
    for (uint32_t c : fan_) face_points_[c / 3] = kNone;
    if (!fold_area_.empty()) {
        for (uint32_t c : fan_) fold_area_[c / 3] = 0;
        for (const MovedFace& m : moved_) fold_area_[m.face] = m.fold;
        folded_total_ += fold_delta_;
    }
    for (const Placed& pl : placed_) {
        point_dist_[pl.point] = pl.dist;
        point_next_[pl.point] = face_points_[pl.face];
        face_points_[pl.face] = pl.point;
    }
}

void Simplifier::evaluate(uint32_t s, bool verify, bool exact) {
    // A cluster worker re-costs only the interior of its cluster: the vertices it may move.
    if (region_ && region_[s] != region_id_) return;
    cost_[s] = kInf;
    guard_[s] = 0;
    bounded_[s] = 0;
    target_[s] = kNone;
    if (kind_[s] >= kLocked || head_[s] == kNone) return heapRemove(s);
    gatherFan(s);
    size_t k = fan_.size();

    // Candidate targets: any neighbour for interior vertices; the two border or seam neighbours
    // otherwise, since collapsing across a border or seam would distort or tear it.
    candidates_.clear();
    uint32_t line[2] = {kNone, kNone};  // border or seam neighbours
    if (kind_[s] == kManifold) {
        candidates_.resize(k);
        for (size_t i = 0; i < k; ++i) candidates_[i] = {0, fan_a_[i], 0, 0, false, false};
    } else if (kind_[s] == kBorder) {
        line[0] = fan_a_.front();
        line[1] = fan_b_[k - 1];
    } else {
        uint32_t n = 0;
        for (size_t i = 0; i < k; ++i) {
            if (seamAcross(fan_[i])) {
                if (n < 2) line[n] = fan_a_[i];
                n++;
            }
        }
        if (n != 2) return heapRemove(s);
    }
    float kappa_b = 0;
    Vec3 ps = pos(s);
    if (kind_[s] != kManifold) {
        if (line[0] == line[1]) return heapRemove(s);
        // Eq. (8): kappa_b = (L_sr L_st)^2 (lambda + D3), D3 = 1 - v^_sr . v^_ts; symmetric in r, t.
        Vec3 sr = pos(line[0]) - ps, st = pos(line[1]) - ps;
        float lsr = length(sr), lst = length(st);
        float d3 = 1.0f + dot(sr, st) / (lsr * lst);
        kappa_b = (lsr * lst) * (lsr * lst) * (options_.lambda + d3);
        candidates_.push_back({0, line[0], 0, 0, false, false});
        candidates_.push_back({0, line[1], 0, 0, false, false});
    }

    // A vertex with no collapse within the guard's budget waits in heap 1 under its smallest
    // guard error. A lower bound of that error costs one quadric per candidate; when even the
    // bound is over the budget, the vertex waits under the bound, and its exact error (fan
    // distances and SESIMP costs) is measured only when it reaches the top of heap 1 (greedyTo).
    // Since the bound never exceeds the error, the budgets and the collapses stay the same.
    // Measured candidate by candidate, the same bound spares the fan distance of a candidate that
    // cannot fit (below).
    bool bounds = options_.lazy_guard && !verify && !exact && !quadrics_.empty();
    if (bounds) {
        float bound = kInf;
        uint32_t arg = kNone;
        for (Candidate& cand : candidates_) {
            // The term candidateError takes the maximum with, so the bound is never above it.
            float e = quadricError(s, ps, pos(cand.target));
            cand.bound = std::max(e, reach_[s]);
            if (e < bound) bound = e, arg = cand.target;
        }
        bound = std::max(bound, reach_[s]);
        if (arg != kNone && !fits(bound)) {
            guard_[s] = bound;
            target_[s] = arg;
            bounded_[s] = 1;
            return heapUpdate(s);
        }
    }

    // Cache the fan's positions and normals as flat arrays, padded to a multiple of 4 with
    // entries that never count: every candidate reads them all, 4 faces at a time.
    size_t kp = (k + 3) & ~size_t(3);
    stride4_ = kp;
    soa_.resize(kp * 10);
    fan_a_.resize(kp);
    fan_b_.resize(kp);
    for (size_t i = k; i < kp; ++i) {
        fan_a_[i] = fan_b_[i] = kNone;
        for (size_t f = 0; f < 9; ++f) soa_[f * kp + i] = 0.0f;
    }
    float *ax = &soa_[0], *ay = ax + kp, *az = ay + kp, *bx = az + kp, *by = bx + kp, *bz = by + kp;
    float *nx = bz + kp, *ny = nx + kp, *nz = ny + kp, *ar = nz + kp;
    // The fan's raw normals, from the positions at hand: the corners (c, nxt c, prv c) show
    // (s, a, b). The normals come first, since the spoke term of a face reads the next one's.
    raw_.resize(k);
    for (size_t i = 0; i < k; ++i) {
        Vec3 pa = pos(fan_a_[i]), pb = pos(fan_b_[i]);
        Vec3 r = rawNormalAt(fan_[i], ps, pa, pb);
        float len = length(r);
        raw_[i] = {r, len};
        // A zero-area face (a T-junction sliver) has no normal: any area it gains reads as a fold.
        Vec3 n = len > 0 ? r * (1.0f / len) : Vec3{0, 0, 0};
        ax[i] = pa.x, ay[i] = pa.y, az[i] = pa.z;
        bx[i] = pb.x, by[i] = pb.y, bz[i] = pb.z;
        nx[i] = n.x, ny[i] = n.y, nz[i] = n.z;
        ar[i] = 0.5f * len;
    }
    fan_normal_sum_ = {0, 0, 0};
    for (size_t i = 0; i < k; ++i) fan_normal_sum_ = fan_normal_sum_ + raw_[i].r;
    float kappa = 0;
    for (size_t i = 0; i < k; ++i) {
        uint32_t c = fan_[i];
        Vec3 r = raw_[i].r;
        float len = raw_[i].len;
        // kappa(s), Eq. (5): spokes weigh 2, link edges (face to flap) weigh 1. With raw normals
        // r = 2A n^, 2 A1 A2 (1 - n^1.n^2) = (|r1||r2| - r1.r2) / 2.
        uint32_t spoke = corners_[nxt(c)].o, flap = corners_[c].o;
        if (spoke != kNone) {
            // Across the spoke (s, b) lies the next face of the fan, unless the fan is open there.
            size_t j = i + 1 < k ? i + 1 : 0;
            bool next = spoke / 3 == fan_[j] / 3;
            Vec3 q = next ? raw_[j].r : rawNormal(spoke / 3);
            kappa += len * (next ? raw_[j].len : length(q)) - dot(r, q);
        }
        if (flap != kNone) {
            // The flap runs the link edge the other way: its corners (flap, nxt, prv) show
            // (far, b, a) unless the input's orientation flips there.
            bool usual = corners_[nxt(flap)].v == fan_b_[i] && corners_[prv(flap)].v == fan_a_[i];
            Vec3 pa = {ax[i], ay[i], az[i]}, pb = {bx[i], by[i], bz[i]};
            Vec3 q = usual ? rawNormalAt(flap, pos(corners_[flap].v), pb, pa) : rawNormal(flap / 3);
            kappa += 0.5f * (len * length(q) - dot(r, q));
        }
    }
    // C(s, t) over the surviving faces, Eqs. (3)-(4), and the hard fold-over test.
    const uint32_t* fa = fan_a_.data();
    const uint32_t* fb = fan_b_.data();
    bool attributes = !actual_.empty() || options_.vertex_uvs;
    for (Candidate& cand : candidates_) {
        uint32_t t = cand.target;
        Vec3 pt = pos(t);
        bool folds = false;
        float cost = surviveCost(pt, t, k, &folds);
        if (folds) {
            stats_.foldover_rejections++;
            cost = kInf;
        }
        if (cost != kInf && kind_[s] != kManifold) {
            // Eq. (7): C_b = A_fr (D1 + D2), per side of a seam. f_b is the face on (s, t) that
            // dies, f_r the face on (s, r) on the same side (same wedge of s).
            uint32_t r = t == line[0] ? line[1] : line[0];
            Vec3 pr = pos(r);
            float d2 = 1.0f - dot(normalize(ps - pr), normalize(pt - pr));
            for (size_t ib = 0; ib < k; ++ib) {
                if (fa[ib] != t && fb[ib] != t) continue;
                for (size_t ir = 0; ir < k; ++ir) {
                    if (wedge(fan_[ir]) != wedge(fan_[ib]) || (fa[ir] != r && fb[ir] != r)) continue;
                    float d1 = 1.0f - (nx[ir] * nx[ib] + ny[ir] * ny[ib] + nz[ir] * nz[ib]);
                    cost += ar[ir] * (d1 + d2);
                }
            }
        }
        if (cost != kInf && attributes) {
            float shade = 0;
            if (!mapCorners(t, &shade))
                cost = kInf;
            else
                cost += shade;
        }
        cand.cost = cost;
        cand.error = -1;  // measured lazily, by candidateError
        cand.lower = false;
        cand.seen = false;
    }
    // Best target: the cheapest candidate within the guard's budget, ties by vertex id; when none
    // fits, the one with the smallest guard error. With verify, the best that also passes the
    // face and topology checks; without, those run only when the vertex reaches the top of the
    // heap (most vertices are re-costed many times before that). The key is then a lower bound of
    // the verified one, which keeps the greedy order exact.
    // The guard error (a point-to-fan distance per candidate) is the costly part, so candidates
    // are measured in the order of their cost and the first that fits ends the search: only a
    // vertex with nothing within the budget measures them all. The choice is the same as
    // measuring every candidate first.
    auto cheaper = [](const Candidate& a, const Candidate& b) {
        return a.cost < b.cost || (a.cost == b.cost && a.target < b.target);
    };
    if (!options_.lazy_guard)
        for (Candidate& cand : candidates_)
            if (cand.cost != kInf) cand.error = candidateError(s, cand.target);
    for (;;) {
        Candidate* best = nullptr;
        for (;;) {
            Candidate* next = nullptr;
            for (Candidate& cand : candidates_)
                if (cand.cost != kInf && !cand.seen && (!next || cheaper(cand, *next))) next = &cand;
            if (!next) break;
            next->seen = true;
            if (next->error < 0) {
                if (bounds && !fits(next->bound)) {
                    next->error = next->bound;
                    next->lower = true;
                    continue;
                }
                next->error = candidateError(s, next->target);
            }
            if (!next->lower && fits(next->error)) {
                best = next;  // every cheaper candidate is measured and over the budget
                break;
            }
        }
        if (!best) {
            // Nothing fits (every candidate is measured or bounded over the budget): the smallest
            // guard error. Where a bound could be below it, the vertex waits under the smallest
            // bound, as above.
            auto smaller = [&](const Candidate& x, const Candidate& y) {
                return x.error < y.error || (x.error == y.error && cheaper(x, y));
            };
            float low = kInf;
            uint32_t low_target = kNone;
            for (Candidate& cand : candidates_) {
                if (cand.cost == kInf) continue;
                if (cand.lower) {
                    if (cand.error < low) low = cand.error, low_target = cand.target;
                } else if (!best || smaller(cand, *best)) {
                    best = &cand;
                }
            }
            if (low_target != kNone && (!best || low <= best->error)) {
                guard_[s] = low;
                target_[s] = low_target;
                bounded_[s] = 1;
                return heapUpdate(s);
            }
        }
        if (!best) return heapRemove(s);
        // With verify, the orientation rules of measureTracked too (their kInf): a vertex that
        // comes back refused (greedyTo) takes its next legal target instead of waiting.
        if (!verify || (keepsFacesValid(best->target) && topologyAllows(s, best->target) &&
                        measureTracked(s, best->target) != kInf)) {
            cost_[s] = (kappa + kappa_b) * best->cost;
            guard_[s] = best->error;
            target_[s] = best->target;
            return heapUpdate(s);
        }
        best->cost = kInf;
    }
}

// The guard error of collapsing fan_'s centre s onto t, relative to the diagonal: the quadric
// distance, the reach of what s absorbed plus s's distance to the fan as it will be, with UVs the
// texture deviation, and with hard seams what a vanishing chart moves. 0 when the guard is off.
float Simplifier::candidateError(uint32_t s, uint32_t t) {
    if (quadrics_.empty()) return 0;
    Vec3 ps = pos(s), pt = pos(t);
    float error = std::max(quadricError(s, ps, pt), reach_[s] + fanDistance(ps, t) * inv_diagonal_);
    if (options_.vertex_uvs || !wedges_.empty()) {
        float unused_shade;
        if (mapCorners(t, &unused_shade)) error = std::max(error, attributeError(t));
    }
    return std::max(error, volumeError(s, t, fan_normal_sum_, false));
}

// Collapses s onto t; fan_ must hold the fan of s, and measureTracked(s, t) must have just run.
void Simplifier::collapse(uint32_t s, uint32_t t) {
    float unused_shade;
    bool mapped = mapCorners(t, &unused_shade);
    assert(mapped);
    (void)mapped;
    if (!quadrics_.empty()) {
        Vec3 ps = pos(s), pt = pos(t);
        float reach = reach_[s] + fanDistance(ps, t) * inv_diagonal_;
        float error = std::max(quadricError(s, ps, pt), reach);
        error = std::max(error, attributeError(t));
        error = std::max(error, placed_worst_);
        if (!shell_.empty() && own_) {
            Vec3 sum = fanNormalSum();
            error = std::max(error, volumeError(s, t, sum, true));
            shell_volume_[shell_[s]] += volumeChange(s, t, sum);
        }
        guard_max_ = std::max(guard_max_, error);
        reach_[t] = std::max(reach_[t], reach);
        addQuadric(quadrics_[t], quadrics_[s], (ps - pt) * inv_diagonal_);
    }
    attachTracked();
    ring_.clear();
    uint32_t removed_faces[2], removed = 0;
    uint32_t glue[4] = {kNone, kNone, kNone, kNone};  // faces next to the dead ones, to repair heads
    for (uint32_t c : fan_) {
        uint32_t a = vert(nxt(c)), b = vert(prv(c));
        ring_.push_back(a);
        if (a != t && b != t) continue;
        uint32_t ct = a == t ? nxt(c) : prv(c);
        removed_faces[removed] = c / 3;
        // The dead face's outer edges (t, x) and (x, s) fold onto each other: glue their faces.
        uint32_t o_tx = corners_[c].o, o_xs = corners_[ct].o;
        if (o_tx != kNone) corners_[o_tx].o = o_xs;
        if (o_xs != kNone) corners_[o_xs].o = o_tx;
        glue[removed * 2] = o_tx;
        glue[removed * 2 + 1] = o_xs;
        removed++;
    }
    if (kind_[s] == kBorder) ring_.push_back(vert(prv(fan_.back())));
    for (uint32_t i = 0; i < removed; ++i) {
        uint32_t f = removed_faces[i];
        corners_[f * 3].v = corners_[f * 3 + 1].v = corners_[f * 3 + 2].v = kNone;
        corners_[f * 3].o = corners_[f * 3 + 1].o = corners_[f * 3 + 2].o = kNone;
    }
    live_faces_ -= removed;

    // Surviving faces take t's wedges as mapCorners chose them.
    uint32_t any = kNone;
    std::vector<uint32_t>* listed = nullptr;
    if (kind_[t] == kComplex) {
        auto it = std::lower_bound(complex_ids_.begin(), complex_ids_.end(), t);
        listed = &complex_corners_[size_t(it - complex_ids_.begin())];
    }
    for (size_t i = 0; i < fan_.size(); ++i) {
        uint32_t c = fan_[i], f = c / 3;
        if (!alive(f)) continue;
        corners_[c].v = t;
        if (!wedges_.empty()) wedges_[c] = new_hard_[i];
        if (!actual_.empty()) actual_[c] = new_actual_[i];
        if (listed) listed->push_back(c);
        any = c;
    }

    // Heads that pointed into dead faces move to a live corner of the same vertex.
    head_[s] = kNone;
    auto repair = [&](uint32_t v) {
        if (head_[v] != kNone && alive(head_[v] / 3)) return;
        head_[v] = kNone;
        if (v == t && any != kNone) {
            head_[v] = any;
            return;
        }
        for (uint32_t g : glue) {
            if (g == kNone) continue;
            uint32_t base = g - g % 3;
            for (uint32_t k = 0; k < 3; ++k)
                if (vert(base + k) == v) {
                    head_[v] = base + k;
                    return;
                }
        }
    };
    repair(t);
    for (uint32_t v : ring_) repair(v);
    stats_.collapses++;
}

void Simplifier::snapshot(LodLevel& level) const {
    level.indices.clear();
    level.indices.reserve(live_faces_ * 3);
    for (size_t f = 0; f < corners_.size() / 3; ++f)
        if (alive(uint32_t(f)))
            for (uint32_t k = 0; k < 3; ++k) level.indices.push_back(actual(uint32_t(f * 3 + k)));
    level.triangle_count = uint32_t(level.indices.size() / 3);
    level.guard_error = guard_max_;
    // Every removed vertex sits on a live face at its tracked distance; live ones are at 0.
    float worst = 0;
    for (float d : point_dist_) worst = std::max(worst, d);
    level.error = worst;
    level.error_lower = worst;
    level.error_bounded = level.fine_error = false;
}

// No legal collapse is left: count what holds the remaining vertices (SimplifyStats::stop).
void Simplifier::explainStop() {
    uint32_t left = 0, seams = 0;
    for (uint32_t v = 0; v < vertex_count_; ++v) {
        if (head_[v] == kNone) continue;
        left++;
        if (kind_[v] == kComplex) continue;
        bool on_seam = false;
        walkFan(v, [&](uint32_t c) { on_seam |= seamAcross(c); });
        seams += on_seam ? 1 : 0;
    }
    stats_.stuck_vertices = left;
    stats_.stuck_on_seams = seams;
    stats_.stop = 2 * seams > left ? SimplifyStop::kSeams : SimplifyStop::kTopology;
}

// The greedy loop: collapses until at most `target` faces are live. Returns false when no legal
// collapse is left before that; *capped then says whether the error cap stopped it.
bool Simplifier::greedyTo(size_t target, bool* capped) {
    std::vector<uint32_t>& ring = ring_;
    std::vector<uint32_t>& refresh = refresh_;
    while (live_faces_ > target) {
        // SimplifyOptions::cancel, read every 4096 collapses (a relaxed load: the stop need not be
        // exact). run() then ends as when no collapse is left; simplifyChain sets the stop reason.
        if (options_.cancel && (stats_.collapses & 4095) == 0 && options_.cancel->load(std::memory_order_relaxed)) return false;
        // Only the primary compacts: a cluster worker shares the arrays with the others.
        if (own_ && 2 * live_faces_ < corners_.size() / 3) compactFaces();
        if (heap_size_[0] == 0) {
            // Nothing fits the guard's budget: raise it to the smallest waiting error (times the
            // slack), and let every collapse that now fits be re-costed into heap 0.
            if (heap_size_[1] == 0) return false;
            uint32_t w = heapAt(1, 0).v;
            if (bounded_[w]) {  // its key is a bound: measure it, then look again
                evaluate(w, false, true);
                continue;
            }
            if (heapAt(1, 0).key < guard_[w]) {
                heapAt(1, 0).key = guard_[w];
                heapSiftDown(1, 0);
                continue;
            }
            if (!(guard_[w] < kInf)) return false;  // only refused collapses wait (tracked_orientation)
            if (options_.max_error > 0 && guard_[w] > options_.max_error) {
                *capped = true;  // every collapse left would exceed the cap
                return false;
            }
            if (level_cap_ > 0 && guard_[w] > level_cap_) {
                level_capped_ = true;  // the level ends here; the next one may go further
                return false;
            }
            budget_ = std::max(budget_, guard_[w]);
            while (heap_size_[1] > 0 && fits(heapAt(1, 0).key)) {
                uint32_t v = heapAt(1, 0).v;
                if (heapAt(1, 0).key < guard_[v]) {
                    heapAt(1, 0).key = guard_[v];
                    heapSiftDown(1, 0);
                    continue;
                }
                heapRemove(v);
                evaluate(v, false);
            }
            continue;
        }
        uint32_t s = heapAt(0, 0).v;
        if (heapAt(0, 0).key < cost_[s]) {  // a lazily raised cost: re-sift and look again
            heapAt(0, 0).key = cost_[s];
            heapSiftDown(0, 0);
            continue;
        }
        uint32_t t = target_[s];
        // Check the collapse now: the face and topology tests were deferred (evaluate), and the
        // link of t may have changed since s was costed.
        gatherFan(s);
        if (!keepsFacesValid(t) || !topologyAllows(s, t)) {
            stats_.stale_pops++;
            evaluate(s, true);
            continue;
        }
        // The guard's estimate is a prediction; the removed vertices near s say how far the
        // surface really goes. A collapse that no longer fits the budget waits with that error.
        float measured = measureTracked(s, t);
        if (measured == kInf) {
            // An orientation rule refuses t: s takes its best target that passes them all, or
            // leaves the heap until its neighbourhood changes.
            evaluate(s, true);
            continue;
        }
        if (!shell_.empty()) measured = std::max(measured, volumeError(s, t, fanNormalSum(), true));
        if (!quadrics_.empty()) {
            if (measured > guard_[s]) {
                guard_[s] = measured;
                if (!fits(measured)) {
                    heapUpdate(s);
                    continue;
                }
            }
        }
        heapRemove(s);
        collapse(s, t);
        cost_[s] = kInf;
        target_[s] = kNone;

        // Re-cost every vertex whose 1-ring changed: t and the old neighbours of s.
        refresh.assign(ring.begin(), ring.end());
        refresh.push_back(t);
        if (options_.refresh_flaps) {
            size_t n = refresh.size();
            for (size_t i = 0; i < n; ++i) {
                gatherFan(refresh[i]);
                refresh.insert(refresh.end(), fan_a_.begin(), fan_a_.end());  // made unique below
            }
        }
        std::sort(refresh.begin(), refresh.end());
        refresh.erase(std::unique(refresh.begin(), refresh.end()), refresh.end());
        for (uint32_t v : refresh) evaluate(v, false);
    }
    return true;
}

std::vector<LodLevel> Simplifier::run(const uint32_t* targets, size_t target_count) {
    std::vector<LodLevel> levels(target_count);
    size_t next = 0;
    const bool rule = options_.max_error_ratio > 0 && slack_ > 0;
    // Earlier states of the run between the last level and this one (the cliff rule's fallback).
    std::vector<LodLevel> candidates;
    LodLevel input;  // the input's state, the first level's fallback under the cliff rule
    const uint32_t input_triangles = uint32_t(live_faces_);
    // Level k from the current state: its snapshot and error (bounded when a measure is set).
    // Under the cliff rule a level whose error passes the cap is replaced by the coarsest earlier
    // candidate within it, or else by the previous level (a repeat, which the chain drops).
    const float first_cap = std::max(options_.max_error_ratio * options_.error_ratio_floor, options_.first_level_error);
    // The previous level as the cap sees it (relative errors); none: the first level's cap. A
    // level whose error is a bound must keep within ratio x the previous level's lower bound (its
    // largest distance measured), so that the step between their Hausdorff distances keeps the
    // ratio whatever the bounds' slack; an estimate (a spent budget) within ratio x the previous
    // upper one, like with like. level_cap_, the guard's and the refusals', is ratio x the upper.
    struct Previous {
        bool none = true;
        float upper = 0, lower = 0;
        size_t level = SIZE_MAX;  // in `levels`, to measure again finely; SIZE_MAX: another run's
    } prev;
    if (base_upper_ > kFreeLevelError) prev = {false, base_upper_, base_lower_, SIZE_MAX};
    auto ratioCap = [&](float basis) { return options_.max_error_ratio * std::max(basis, options_.error_ratio_floor); };
    auto guardCap = [&] { return prev.none ? first_cap : ratioCap(prev.upper); };
    auto capFor = [&](const LodLevel& level) {
        return prev.none ? first_cap : ratioCap(level.error_bounded ? prev.lower : prev.upper);
    };
    auto within = [&](const LodLevel& level) { return level.error * inv_diagonal_ <= capFor(level) * 1.0001f; };
    // A level over the guard's cap is never kept, so its measuring may stop once a distance
    // measured passes it (by a margin over within's rounding).
    auto measureLevel = [&](LodLevel& level, size_t k, bool fine) {
        if (k > 0 && level.indices == levels[k - 1].indices) {
            level.error = levels[k - 1].error;  // a stuck run repeats a level, and its error
            level.error_lower = levels[k - 1].error_lower;
            level.error_bounded = levels[k - 1].error_bounded;
            level.fine_error = levels[k - 1].fine_error;
        } else if (measure_) {
            double reject = rule && level_cap_ > 0 ? double(level_cap_) * 1.001 * double(diagonal())
                                                   : std::numeric_limits<double>::infinity();
            measure_(level, reject, fine);
            level.fine_error = fine;
        }
    };
    // Measured finely; a bound kept over an estimate (a budget the fine tolerance spent).
    auto refine = [&](LodLevel& level, size_t k) {
        LodLevel coarse = level;
        measureLevel(level, k, true);
        if (coarse.error_bounded && !level.error_bounded) {
            level.error = coarse.error, level.error_lower = coarse.error_lower, level.error_bounded = true;
        }
    };
    // Before a bound refuses a level, the previous level and then this one are measured again
    // finely: the coarse bounds' slack alone must not refuse it. Only such refusals pay for it.
    auto fits = [&](LodLevel& level, size_t k) {
        if (within(level)) return true;
        // The first level's cap is a limit of its own, not a ratio: a level starts a chain only
        // when its coarse bound is within it (refined, the robot's head left its lossless
        // stall at 1 % and went on to 8 % of its diagonal, its eyes turned to wedges).
        if (!measure_ || !level.error_bounded || prev.none) return false;
        if (prev.level != SIZE_MAX && !levels[prev.level].fine_error) {
            refine(levels[prev.level], prev.level);
            prev.upper = levels[prev.level].error * inv_diagonal_;
            prev.lower = levels[prev.level].error_lower * inv_diagonal_;
            if (within(level)) return true;
        }
        if (level.error_lower * inv_diagonal_ > capFor(level) * 1.0001f || level.fine_error) return false;
        refine(level, k);
        return within(level);
    };
    auto takeLevel = [&](size_t k) {
        LodLevel& level = levels[k];
        snapshot(level);
        measureLevel(level, k, false);
        if (rule && !fits(level, k)) {
            bool found = false;
            uint32_t before = k > 0 ? levels[k - 1].triangle_count : input_triangles;
            for (size_t j = candidates.size(); j-- > 0 && !found;) {
                measureLevel(candidates[j], k, false);
                if (fits(candidates[j], k)) {
                    level = std::move(candidates[j]);
                    found = true;
                }
            }
            if (found && measure_ && level.triangle_count < before && rewound_ == SIZE_MAX) rewound_ = k;
            if (!found) level = k > 0 ? levels[k - 1] : input;  // a repeat, which the chain drops
            level.ratio_capped = true;
        } else if (rule && level_capped_) {
            level.ratio_capped = true;
        }
        if (level.ratio_capped) stats_.ratio_capped_levels++;
        candidates.clear();
        if (rule) {
            // After a level with no measurable error the next one is capped as the first is.
            if (level.error * inv_diagonal_ <= kFreeLevelError)
                prev = Previous{};
            else
                prev = {false, level.error * inv_diagonal_, level.error_lower * inv_diagonal_, k};
            level_cap_ = guardCap();
        }
    };
    auto takeSnapshots = [&] {
        while (next < target_count && live_faces_ <= targets[next]) takeLevel(next++);
    };
    // The first level is capped too (LOD0's error is 0), at the larger of ratio x the floor and
    // first_level_error: a chain starts with what is nearly free, and a mesh with nothing of the
    // kind (a low-poly prop at half its triangles) has no level rather than a broken one.
    if (rule) {
        snapshot(input);
        input.error = 0;
        input.error_lower = 0;
        candidates.push_back(input);
        level_cap_ = guardCap();
    }
    takeSnapshots();
    if (next == target_count) return levels;

    // Big meshes go level by level through cluster phases (clusterPhase); the others, and the
    // levels too small for two clusters, are one serial greedy run.
    bool clustered = options_.cluster_min_triangles > 0 && options_.cluster_triangles > 0 &&
                     live_faces_ >= options_.cluster_min_triangles;
    bool capped = false;
    // Candidates per level under the cliff rule: states at face counts spaced geometrically
    // between the last level and the target, measured only when the target's state passes it.
    constexpr int kCandidates = 6;
    while (next < target_count) {
        bool phase = clustered && clusterPhase(targets[next]);
        if (!phase && !current_) {
            // Initial costs; each evaluation inserts its vertex into the heap.
            for (uint32_t v = 0; v < vertex_count_; ++v) {
                if (kind_[v] >= kLocked || head_[v] == kNone) continue;
                evaluate(v, false);
            }
        }
        current_ = true;
        uint32_t before = stats_.collapses;
        level_capped_ = false;
        bool more = true;
        if (rule && level_cap_ > 0) {
            // Two more just above the target (9 % and 4.5 %): a level held there is still within
            // 10 % of what was asked.
            double from = double(live_faces_), to = double(targets[next]);
            size_t counts[kCandidates + 1];
            for (int i = 1; i < kCandidates; ++i) counts[i - 1] = size_t(from * std::pow(to / from, double(i) / kCandidates));
            counts[kCandidates - 1] = size_t(to * 1.09);
            counts[kCandidates] = size_t(to * 1.045);
            std::sort(counts, counts + kCandidates + 1, std::greater<size_t>());
            for (size_t count : counts) {
                if (count <= targets[next] || count >= live_faces_) continue;
                more = greedyTo(count, &capped);
                if (!more) break;
                candidates.emplace_back();
                snapshot(candidates.back());
            }
        }
        if (more) more = greedyTo(targets[next], &capped);
        if (phase) stats_.border_collapses += stats_.collapses - before;
        if (!more && level_capped_) {
            // The cliff rule ended this level above its target: take it as it is, and let the
            // next level go up to its own cap.
            takeLevel(next++);
        } else {
            if (!more) break;
            takeSnapshots();
        }
        if (rewound_ != SIZE_MAX && next < target_count) {
            // The state is past the level just taken: the rest is simplifyChain's next run.
            while (next < target_count) levels[next++] = levels[rewound_];
            return levels;
        }
    }
    // No legal collapse is left: the remaining levels get the mesh as reached.
    if (next < target_count) {
        // The stop's reason counts the collapses waiting over the cap: those waiting under a
        // bound may have no legal collapse at all, so measure them first.
        std::vector<uint32_t> waiting;
        for (uint32_t i = 0; i < heap_size_[1]; ++i)
            if (bounded_[heapAt(1, i).v]) waiting.push_back(heapAt(1, i).v);
        for (uint32_t v : waiting) evaluate(v, false, true);
        explainStop();
        // The cap is the reason when the collapses it refused could have moved a good part of
        // what is left; a few over it beside a mesh held by its seams or topology are not.
        if (capped && 4 * heap_size_[1] >= stats_.stuck_vertices) stats_.stop = SimplifyStop::kErrorCap;
    }
    while (next < target_count) takeLevel(next++);
    if (cluster_bytes_) stats_.working_bytes = std::max(stats_.working_bytes, run_bytes_ + cluster_bytes_);
    return levels;
}

// Spreads the low 10 bits of x to every third bit (Morton codes).
static inline uint32_t spreadBits(uint32_t x) {
    x &= 0x3ffu;
    x = (x | (x << 16)) & 0x030000ffu;
    x = (x | (x << 8)) & 0x0300f00fu;
    x = (x | (x << 4)) & 0x030c30c3u;
    x = (x | (x << 2)) & 0x09249249u;
    return x;
}

// The live faces in the Morton order of their centroids on a 1024^3 grid over the bounding cube,
// ties by face id: the cluster phases cut this order into runs.
void Simplifier::buildMortonOrder() {
    size_t faces = corners_.size() / 3;
    // One scale for the three axes (a cube around the box): per-axis scales would let the noise
    // of a thin axis (a flat terrain's heights) scramble the order.
    float extent = std::max(hi_[0] - lo_[0], std::max(hi_[1] - lo_[1], hi_[2] - lo_[2]));
    float unit = extent > 0 && std::isfinite(extent) ? 1023.0f / extent : 0.0f;
    float scale[3] = {unit, unit, unit};
    // Keys (code, face) are unique, so the sorted order is the same however it is sorted: here in
    // two halves at once, then merged. Dead faces get the largest key and are cut off.
    std::vector<uint64_t> keys(faces);
    const size_t chunk = 1u << 16;
    parallelFor((faces + chunk - 1) / chunk, options_.threads, [&](size_t i) {
        uint32_t end = uint32_t(std::min(faces, (i + 1) * chunk));
        for (uint32_t f = uint32_t(i * chunk); f < end; ++f) {
            if (!alive(f)) {
                keys[f] = ~uint64_t(0);
                continue;
            }
            Vec3 c = (pos(vert(f * 3)) + pos(vert(f * 3 + 1)) + pos(vert(f * 3 + 2))) * (1.0f / 3.0f);
            float q[3] = {(c.x - lo_[0]) * scale[0], (c.y - lo_[1]) * scale[1], (c.z - lo_[2]) * scale[2]};
            uint32_t code = 0;
            for (int k = 0; k < 3; ++k) {
                float x = q[k] >= 0 ? std::min(q[k], 1023.0f) : 0.0f;  // NaN goes to 0 too
                code |= spreadBits(uint32_t(x)) << k;
            }
            keys[f] = uint64_t(code) << 32 | f;
        }
    });
    size_t half = faces / 2;
    parallelFor(2, options_.threads, [&](size_t i) {
        std::sort(keys.begin() + long(i ? half : 0), i ? keys.end() : keys.begin() + long(half));
    });
    std::inplace_merge(keys.begin(), keys.begin() + long(half), keys.end());
    morton_.resize(live_faces_);
    for (size_t i = 0; i < live_faces_; ++i) morton_[i] = uint32_t(keys[i]);
}

static inline uint32_t popcount64(uint64_t x) {
#if defined(__GNUC__)
    return uint32_t(__builtin_popcountll(x));
#else
    uint32_t n = 0;
    for (; x; x &= x - 1) n++;
    return n;
#endif
}

// Renumbers the live faces 0, 1, ... in their order and drops the dead ones from every per-face
// and per-corner array and from every stored corner or face id (opposites, heads, the corner
// lists of complex vertices, the Morton order); the arrays keep their capacity. Face ids only
// order the snapshot and the Morton keys, and both keep their order, so the run goes on exactly
// as before: the point is locality (at LOD4 of a 1.1M-triangle mesh, 6 % of the faces are alive,
// spread over the whole array).
void Simplifier::compactFaces() {
    // In place: a live face only moves down. Its new id is its rank among the live faces, read
    // from a bit per face and a count per 64 faces (a fifth of a byte per face, where a table of
    // new ids would add 8 bytes per vertex to the run's peak).
    size_t faces = corners_.size() / 3, words = (faces + 63) / 64;
    std::vector<uint64_t> bits(words, 0);
    std::vector<uint32_t> before(words, 0);
    for (size_t f = 0; f < faces; ++f)
        if (alive(uint32_t(f))) bits[f / 64] |= uint64_t(1) << (f % 64);
    uint32_t live = 0;
    for (size_t w = 0; w < words; ++w) before[w] = live, live += popcount64(bits[w]);
    auto isLive = [&](uint32_t f) { return (bits[f / 64] >> (f % 64)) & 1; };
    auto rank = [&](uint32_t f) {
        return before[f / 64] + popcount64(bits[f / 64] & ((uint64_t(1) << (f % 64)) - 1));
    };
    auto corner = [&](uint32_t c) { return c == kNone || !isLive(c / 3) ? kNone : rank(c / 3) * 3 + c % 3; };
    for (uint32_t f = 0; f < faces; ++f) {
        if (!isLive(f)) continue;
        uint32_t n = rank(f);
        face_points_[n] = face_points_[f];
        if (!fold_area_.empty()) fold_area_[n] = fold_area_[f];
        for (uint32_t k = 0; k < 3; ++k) {
            uint32_t c = f * 3 + k, d = n * 3 + k;
            // A live corner's opposite is live: a dying face's neighbours are glued to each other.
            assert(corners_[c].o == kNone || isLive(corners_[c].o / 3));
            corners_[d] = {corners_[c].v, corner(corners_[c].o)};
            if (!wedges_.empty()) wedges_[d] = wedges_[c];
            if (!actual_.empty()) actual_[d] = actual_[c];
        }
    }
    cluster_bytes_ = std::max(cluster_bytes_, bits.capacity() * 8 + before.capacity() * 4);
    corners_.resize(size_t(live) * 3);
    face_points_.resize(live);
    if (!fold_area_.empty()) fold_area_.resize(live);
    if (!wedges_.empty()) wedges_.resize(size_t(live) * 3);
    if (!actual_.empty()) actual_.resize(size_t(live) * 3);
    for (uint32_t& h : head_) h = corner(h);
    for (std::vector<uint32_t>& list : complex_corners_) {
        size_t kept = 0;
        for (uint32_t c : list)
            if (isLive(c / 3)) list[kept++] = corner(c);
        list.resize(kept);
    }
    size_t kept = 0;
    for (uint32_t f : morton_)
        if (isLive(f)) morton_[kept++] = rank(f);
    morton_.resize(kept);
}

// One level's cluster phase: the live faces, in Morton order, are cut into K runs of equal size
// (K = live / cluster_triangles, from the mesh alone, never from the thread count). A vertex is in
// the interior of cluster c when all its faces and all its neighbours' faces are in c: collapsing
// it reads and writes only c's faces and c's vertices, so the clusters run at once, each its own
// worker on the shared mesh state, and each one's result does not depend on the others or on the
// threads. Every other vertex stays put. Each cluster removes its share of the faces to go,
// leaving a margin (twice the border vertices times the level's reduction) for the serial pass
// that follows, which re-costs the vertices between clusters and finishes the level across the
// borders. Returns
// false (nothing done) when the level is too small for two clusters or within the margin.
bool Simplifier::clusterPhase(uint32_t target) {
    size_t live = live_faces_;
    size_t k_clusters = live / options_.cluster_triangles;
    if (k_clusters < 2 || live <= target) return false;
    if (morton_.empty()) buildMortonOrder();
    // Dead faces make up most of the per-face arrays at the coarse levels, where the live ones
    // then sit one per cache line: drop them first (the live faces keep their order).
    if (2 * live_faces_ < corners_.size() / 3) compactFaces();
    const uint32_t kBusy = 0x80000000u, kMixed = 0xfffffffeu;
    std::vector<uint32_t> region(vertex_count_, kNone);
    std::vector<size_t> faces_in(k_clusters, 0);
    // The cluster of a face: its rank among the live faces in Morton order, cut into equal runs.
    size_t rank = 0;
    for (uint32_t f : morton_) {
        if (!alive(f)) continue;
        uint32_t c = uint32_t(rank++ * k_clusters / live);
        faces_in[c]++;
        for (uint32_t k = 0; k < 3; ++k) {
            uint32_t& o = region[vert(f * 3 + k)];
            o = o == kNone || o == c ? c : kMixed;
        }
    }
    // Every vertex of a face that is not wholly inside one cluster's owned vertices is busy.
    rank = 0;
    for (uint32_t f : morton_) {
        if (!alive(f)) continue;
        uint32_t c = uint32_t(rank++ * k_clusters / live);
        uint32_t* o[3] = {&region[vert(f * 3)], &region[vert(f * 3 + 1)], &region[vert(f * 3 + 2)]};
        if ((*o[0] & ~kBusy) == c && (*o[1] & ~kBusy) == c && (*o[2] & ~kBusy) == c) continue;
        for (uint32_t* x : o) *x |= kBusy;
    }
    std::vector<std::vector<uint32_t>> interior(k_clusters);
    size_t border = 0, listed = 0;
    for (uint32_t v = 0; v < vertex_count_; ++v) {
        bool movable = head_[v] != kNone && kind_[v] < kLocked;
        if (region[v] & kBusy) {  // busy, mixed or unused
            region[v] = kNone;
            border += movable ? 1 : 0;
            continue;
        }
        if (movable) interior[region[v]].push_back(v), listed++;
    }
    double reduction = 1.0 - double(target) / double(live);
    // At least two faces per cluster, so that the clusters' last collapses (one may remove a face
    // more than its goal) never take the level below its target.
    size_t margin = std::max(size_t(2.0 * double(border) * reduction), 2 * k_clusters);
    if (live <= size_t(target) + margin) return false;
    size_t remove = live - target - margin;

    heap_size_[0] = heap_size_[1] = 0;
    std::fill(heap_pos_.begin(), heap_pos_.end(), kNone);
    std::vector<size_t> slice(k_clusters + 1, 0);  // each worker's part of the primary's heap array
    for (size_t c = 0; c < k_clusters; ++c) slice[c + 1] = slice[c] + interior[c].size();
    assert(slice[k_clusters] <= heap_cap_);  // interiors are disjoint
    struct Outcome {
        SimplifyStats stats;
        size_t live = 0, bytes = 0;
        float budget = 0, guard_max = 0;
    };
    std::vector<Outcome> out(k_clusters);
    parallelFor(k_clusters, options_.threads, [&](size_t c) {
        Outcome& o = out[c];
        Simplifier w(*this, o.stats);
        w.region_ = region.data();
        w.region_id_ = uint32_t(c);
        w.live_faces_ = faces_in[c];
        // Each cluster may fold its share of what is left of the allowance (by faces), so that
        // the clusters together stay within it whatever their order.
        w.fold_allowance_ = folded_total_ + (fold_allowance_ - folded_total_) * double(faces_in[c]) / double(live);
        w.heap_data_ = heap_data_ + slice[c];
        w.heap_cap_ = interior[c].size();
        // After the first pass every live vertex's collapse is current (each collapse re-costs
        // what it changes, and recostAll what the workers could not), so a worker only files
        // them; the first phase costs them.
        for (uint32_t v : interior[c]) {
            if (!current_)
                w.evaluate(v, false);
            else if (target_[v] != kNone)
                w.heapUpdate(v);
        }
        size_t goal = faces_in[c] - size_t(double(remove) * double(faces_in[c]) / double(live));
        bool capped = false;
        w.greedyTo(goal, &capped);
        o.live = w.live_faces_;
        o.budget = w.budget_;
        o.guard_max = w.guard_max_;
        o.bytes = w.heap_own_.capacity() * sizeof(HeapEntry);  // 0 unless its slice overflowed
    });
    size_t live_after = 0, worker_bytes = 0;
    float budget = kInf;
    for (const Outcome& o : out) {
        live_after += o.live;
        budget = std::min(budget, o.budget);
        guard_max_ = std::max(guard_max_, o.guard_max);
        addCollapseCounts(stats_, o.stats);
        worker_bytes = std::max(worker_bytes, o.bytes);
    }
    live_faces_ = live_after;
    std::fill(heap_pos_.begin(), heap_pos_.end(), kNone);  // the workers' heaps are gone
    // The serial pass starts from the lowest budget any cluster reached: no collapse it takes
    // fits a budget that one of the clusters did not need.
    budget_ = std::max(budget_, budget);
    stats_.clusters += uint32_t(k_clusters);
    // Workers alive at once: one per thread (the scratch arrays of a worker are small).
    unsigned threads = threadCount(options_.threads);
    cluster_bytes_ = std::max(cluster_bytes_, morton_.capacity() * 4 + region.capacity() * 4 + listed * 4 +
                                                  std::min<size_t>(threads, k_clusters) * (sizeof(Simplifier) + worker_bytes));
    if (!shell_.empty()) recomputeShellVolumes();
    if (!fold_area_.empty()) {
        folded_total_ = 0;
        for (uint32_t f = 0; f < fold_area_.size(); ++f)
            if (alive(f)) folded_total_ += fold_area_[f];
    }
    recostAll(region.data());
    current_ = true;
    return true;
}

// Re-costs the vertices between clusters for a serial pass, in parallel (an evaluation reads the
// mesh and writes only its own vertex's cost, guard error and target), then fills the heaps in
// vertex order, as the serial run's initial costing does. The interior vertices keep what their
// workers last computed: their fans are the workers' own, so nothing changed them since. (A
// collapse costed under a lower budget keeps its choice, as in a serial run.)
void Simplifier::recostAll(const uint32_t* region) {
    const size_t per_chunk = 8192;
    size_t chunks = (vertex_count_ + per_chunk - 1) / per_chunk;
    std::vector<SimplifyStats> st(chunks);
    parallelFor(chunks, options_.threads, [&](size_t i) {
        Simplifier w(*this, st[i]);
        w.defer_heap_ = true;
        uint32_t end = uint32_t(std::min(vertex_count_, (i + 1) * per_chunk));
        for (uint32_t v = uint32_t(i * per_chunk); v < end; ++v) {
            // A cluster's workers kept its interior current; the vertices between clusters
            // (region kNone) are the ones whose fans changed unseen.
            if (kind_[v] >= kLocked || head_[v] == kNone || region[v] != kNone) continue;
            w.evaluate(v, false);
        }
    });
    for (const SimplifyStats& s : st) stats_.foldover_rejections += s.foldover_rejections;
    for (uint32_t v = 0; v < vertex_count_; ++v) {
        if (kind_[v] >= kLocked || head_[v] == kNone || target_[v] == kNone) continue;
        heapUpdate(v);
    }
}

void Simplifier::heapSiftUp(uint32_t h, uint32_t i) {
    HeapEntry* base = heapBase(h);
    ptrdiff_t step = heapStep(h);
    auto heap = [&](uint32_t j) -> HeapEntry& { return base[step * ptrdiff_t(j)]; };
    HeapEntry e = heap(i);
    while (i > 0) {
        uint32_t parent = (i - 1) / 4;
        if (!heapLess(e, heap(parent))) break;
        heap(i) = heap(parent);
        heap_pos_[heap(i).v] = h << 31 | i;
        i = parent;
    }
    heap(i) = e;
    heap_pos_[e.v] = h << 31 | i;
}

void Simplifier::heapSiftDown(uint32_t h, uint32_t i) {
    HeapEntry* base = heapBase(h);
    ptrdiff_t step = heapStep(h);
    auto heap = [&](uint32_t j) -> HeapEntry& { return base[step * ptrdiff_t(j)]; };
    HeapEntry e = heap(i);
    uint32_t n = heap_size_[h];
    for (;;) {
        // A 4-ary heap: half the depth of a binary one, and the four children sit in one or two cache lines.
        uint32_t first = 4 * i + 1;
        if (first >= n) break;
        uint32_t child = first, last = std::min(first + 4, n);
        for (uint32_t c = first + 1; c < last; ++c)
            if (heapLess(heap(c), heap(child))) child = c;
        if (!heapLess(heap(child), e)) break;
        heap(i) = heap(child);
        heap_pos_[heap(i).v] = h << 31 | i;
        i = child;
    }
    heap(i) = e;
    heap_pos_[e.v] = h << 31 | i;
}

// Appends e to heap h (sifted by the caller). A full array (never expected: the primary's holds
// every vertex, a worker's slice its interior) moves to a larger one of its own, heap 1 to the
// new back.
void Simplifier::heapPush(uint32_t h, HeapEntry e) {
    if (heap_size_[0] + heap_size_[1] == heap_cap_) {
        std::vector<HeapEntry> grown(std::max<size_t>(16, 2 * heap_cap_));
        std::copy(heap_data_, heap_data_ + heap_size_[0], grown.begin());
        std::copy(heap_data_ + heap_cap_ - heap_size_[1], heap_data_ + heap_cap_, grown.end() - heap_size_[1]);
        heap_own_.swap(grown);
        heap_data_ = heap_own_.data();
        heap_cap_ = heap_own_.size();
    }
    heapAt(h, heap_size_[h]++) = e;
}

// Puts v into the heap its guard error belongs to, or lowers its key there. A higher key is left
// as it is: the pop notices and re-sifts, which saves most of the sifting since costs mostly grow.
void Simplifier::heapUpdate(uint32_t v) {
    if (defer_heap_) return;
    uint32_t h = fits(guard_[v]) ? 0 : 1;
    if (heap_pos_[v] != kNone && heap_pos_[v] >> 31 != h) heapRemove(v);
    HeapEntry e = {keyOf(v, h), v};
    if (heap_pos_[v] == kNone) {
        heapPush(h, e);
        heapSiftUp(h, heap_size_[h] - 1);
        return;
    }
    uint32_t i = heap_pos_[v] & 0x7fffffffu;
    if (heapLess(e, heapAt(h, i))) {
        heapAt(h, i) = e;
        heapSiftUp(h, i);
    }
}

void Simplifier::heapRemove(uint32_t v) {
    if (defer_heap_) return;
    if (heap_pos_[v] == kNone) return;
    uint32_t h = heap_pos_[v] >> 31, i = heap_pos_[v] & 0x7fffffffu;
    heap_pos_[v] = kNone;
    HeapEntry last = heapAt(h, --heap_size_[h]);
    if (last.v == v) return;
    heapAt(h, i) = last;
    heap_pos_[last.v] = h << 31 | i;
    heapSiftUp(h, i);
    heapSiftDown(h, heap_pos_[last.v] & 0x7fffffffu);
}

}  // namespace

std::vector<LodLevel> simplifyChain(const uint32_t* indices, size_t index_count, const float* positions,
                                    size_t vertex_count, size_t positions_stride, const uint32_t* target_triangles,
                                    size_t target_count, const SimplifyOptions& options, SimplifyStats* stats) {
    SimplifyStats local;
    SimplifyStats& st = stats ? *stats : local;
    st = SimplifyStats{};
    std::vector<LodLevel> levels;
    float diagonal = 0;
    std::unique_ptr<LevelErrorBound> bound;
    bool nothing = false;  // set by the constructor's filtering: a mesh of degenerate triangles only
    std::function<void(LodLevel&, double, bool)> measure;
    size_t from = SIZE_MAX;
    {
        Simplifier simplifier(indices, index_count, positions, vertex_count, positions_stride, options, st);
        nothing = st.input_triangles == st.degenerate_input + st.duplicate_input;
        if (simplifier.overlapping()) {
            // Every level is the input, unmeasured: measuring would be as slow as simplifying.
            st.stop = SimplifyStop::kOverlap;
            return std::vector<LodLevel>(target_count, simplifier.current());
        }
        if (options.bound_error) {
            MeshView original{positions, vertex_count, positions_stride, indices, index_count};
            const double floor = double(options.bound_floor) * simplifier.diagonal();
            bound.reset(new LevelErrorBound(original, options.bound_tolerance, floor));
            measure = [&, floor](LodLevel& level, double reject_above, bool fine) {
                level.error = level.error_lower = 0;
                level.error_bounded = true;
                if (nothing || (options.cancel && options.cancel->load())) return;  // cancelled: discarded
                MeshView view{positions, vertex_count, positions_stride, level.indices.data(), level.indices.size()};
                LevelErrorBound::Info info;
                double upper = (*bound)(view, reject_above, &info, fine ? double(options.fine_bound_tolerance) : -1.0);
                double lower = info.lower;
                level.error_bounded = info.bounded;
                // Rounded up to float: a bound met exactly (the farthest point a vertex) must not
                // come out below the distance. The lower one rounds down.
                float up = float(upper);
                level.error = double(up) < upper ? std::nextafter(up, std::numeric_limits<float>::infinity()) : up;
                if (upper <= floor) lower = upper;
                float low = float(lower);
                level.error_lower = std::min(level.error, double(low) > lower ? std::nextafter(low, 0.0f) : low);
            };
            simplifier.measure_ = measure;
        }
        levels = simplifier.run(target_triangles, target_count);
        diagonal = simplifier.diagonal();
        from = simplifier.rewound_;
    }
    // Under the cliff rule a level taken from an earlier state ends the run there (the state went
    // past it, so nothing after it could keep within its cap): the next run starts from that
    // level, once the last one is gone, with its errors measured against the original and a cap
    // of ratio x that level's error, on the original's scale. Its guard starts over from the
    // level's own planes.
    while (from != SIZE_MAX && from + 1 < target_count && !(options.cancel && options.cancel->load())) {
        const LodLevel& base = levels[from];  // the next run writes only the levels after it
        SimplifyOptions o = options;
        o.reference_diagonal = diagonal;
        float relative = diagonal > 0 ? base.error / diagonal : 0.0f;
        if (relative > kFreeLevelError) o.first_level_error = o.max_error_ratio * std::max(relative, o.error_ratio_floor);
        SimplifyStats more;
        Simplifier next(base.indices.data(), base.indices.size(), positions, vertex_count, positions_stride, o, more, indices,
                        index_count);
        next.measure_ = measure;
        next.base_upper_ = relative;
        next.base_lower_ = diagonal > 0 ? base.error_lower / diagonal : 0.0f;
        std::vector<LodLevel> rest = next.run(target_triangles + from + 1, target_count - from - 1);
        for (size_t i = 0; i < rest.size(); ++i) levels[from + 1 + i] = std::move(rest[i]);
        addCollapseCounts(st, more);
        st.ratio_capped_levels += more.ratio_capped_levels;
        st.working_bytes = std::max(st.working_bytes, more.working_bytes);
        st.clusters += more.clusters;
        st.border_collapses += more.border_collapses;
        st.stop = more.stop;
        st.stuck_vertices = more.stuck_vertices;
        st.stuck_on_seams = more.stuck_on_seams;
        from = next.rewound_ == SIZE_MAX ? SIZE_MAX : from + 1 + next.rewound_;
    }
    if (options.cancel && options.cancel->load()) st.stop = SimplifyStop::kCancelled;
    if (options.exact_error && !options.bound_error && !levels.empty() && st.stop != SimplifyStop::kCancelled) {
        // Measured, not estimated: a level repeated by a stuck run repeats its error.
        MeshView original{positions, vertex_count, positions_stride, indices, index_count};
        std::vector<MeshView> views;
        std::vector<size_t> which;
        for (size_t k = 0; k < levels.size(); ++k) {
            if (k > 0 && levels[k].indices == levels[k - 1].indices) {
                which.push_back(which.back());
                continue;
            }
            which.push_back(views.size());
            views.push_back({positions, vertex_count, positions_stride, levels[k].indices.data(), levels[k].indices.size()});
        }
        std::vector<double> errors = measureLevelErrors(original, views.data(), views.size());
        // Below float resolution of the mesh's extent a distance is rounding (face points are
        // interpolated in double); a mesh of only degenerate triangles has nothing to measure.
        for (size_t k = 0; k < levels.size(); ++k) {
            float e = float(errors[which[k]]);
            levels[k].error = levels[k].error_lower = e > 1e-7f * diagonal && !nothing ? e : 0.0f;
        }
    }
    return levels;
}

LodLevel simplify(const uint32_t* indices, size_t index_count, const float* positions, size_t vertex_count,
                  size_t positions_stride, uint32_t target_triangles, const SimplifyOptions& options,
                  SimplifyStats* stats) {
    return simplifyChain(indices, index_count, positions, vertex_count, positions_stride, &target_triangles, 1,
                         options, stats)[0];
}

}  // namespace gltflod
