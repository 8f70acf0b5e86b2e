// Surface deviation between two triangle meshes: Metro-like distances and a MeshDev-like mean
// normal deviation. docs/METRICS.md repeats these definitions.
//
// Sampling of a surface A, for the direction A -> B
//   N = max(min_samples, samples_per_face * max(Fa, Fb)), Fa and Fb being the triangle counts
//   (index_count / 3) of the two views. Metro's default is N = 10 * max(Fa, Fb) for both directions.
//   1. vertex samples: every distinct vertex position used by a sampled triangle of A.
//   2. edge samples: every distinct edge (endpoints compared by position) of a sampled triangle gets
//      evenly spaced interior points at a density of sqrt(rho_e) per length unit, with
//      rho_e = (N - vertex samples) / area(A); fractional counts carry over to the next edge.
//   3. face samples: the rest of the budget, but at least N / 10, at rho_f = budget / area(A) per
//      area unit; each triangle gets its share (fractions carried over to the next triangle) at
//      uniformly random points drawn from a generator seeded by MetricOptions::seed, the direction
//      and the triangle, so the set does not depend on threads or scheduling.
//   This is Metro 4.07's default scheme (vertex + edge + face sampling) except that Metro places the
//   face samples on a similar-triangles grid instead of at random.
//
// Distances, over all n samples p of A (vertex, edge and face samples, as Metro counts them)
//   d(p)      = exact Euclidean distance from p to the closest point of any triangle of B
//   hausdorff = max d(p);  mean = sum d(p) / n;  rms = sqrt(sum d(p)^2 / n).
//
// Mean normal deviation, over the face samples p of A only (a vertex or an edge has no single face)
//   t = the triangle of A that p was drawn on, u = the triangle of B holding the closest point of p
//   (exact ties, as at a shared vertex of B, go to the face whose normal is nearest to t's, then to
//   the earlier triangle of B); angle(p) = angle in [0, pi] between the unit
//   geometric normals of t and u, orientation included (a flipped face counts as pi);
//   mean_normal_deviation = mean of angle(p). A sample whose u has zero area is left out of this
//   mean. Face samples are area-weighted, so this is the area-weighted mean angle over A.
//
// Mean shading-normal deviation, only when both views have normals (MeshView::normals), else 0;
// over the same face samples p of A and the same u:
//   nA = the barycentric interpolation at p of the normals of t's three corners, nB = the same at
//   the closest point of p on u with u's three corners (normals are read per corner, from the
//   view's own vertex ids: welding by position does not merge them, so flat-shaded and seam
//   corners keep their own normals); shading(p) = angle in [0, pi] between nA and nB (the angle
//   between the normalized vectors; interpolated vectors are not normalized first, as a renderer
//   normalizes them per pixel); mean_shading_deviation = mean of shading(p). A sample whose u has
//   zero area, or where nA or nB is zero or not finite, is left out of this mean.
//
// Symmetric values: hausdorff, mean and rms are the larger of the two directions (Metro reports
// the larger max; the calibration takes the larger RMS too); the normal deviation is the average
// of the two directions, and so is the shading deviation. The *_pct values are 100 * value / bbox_diagonal, where bbox_diagonal is
// the diagonal of the axis-aligned box of the original's used vertices, without padding (Metro
// pads its box by 2% and measures both meshes; we do neither).
//
// Robustness
//   - A triangle with an index >= vertex_count or a non-finite coordinate is ignored entirely.
//   - Zero-area triangles are never sampled (nor are their vertices or edges, unless a sampled
//     triangle uses them too) but are still distance targets.
//   - A direction whose A has nothing to sample reports zeros and samples = 0.
//   - If A has samples but B has no triangle, that direction reports hausdorff = mean = rms =
//     +infinity and mean_normal_deviation = pi (mean_shading_deviation = pi too if A has normals
//     and B's view has a normal stream).
//   - pct values are 0 when bbox_diagonal is 0.
// Accumulation is in double; samples are processed in fixed chunks whose partial sums are combined
// in chunk order, so results are bit-identical from run to run and for any thread count.
#include "gltflod.h"
#include "parallel.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <numeric>
#include <system_error>
#include <thread>

namespace gltflod {
namespace {

constexpr uint32_t kNone = 0xffffffffu;
constexpr double kPi = 3.14159265358979323846;
constexpr size_t kMaxThreads = 2;
constexpr size_t kChunkSamples = 4096;  // samples per work chunk: small for balance, big for warm starts
constexpr uint32_t kLeafSize = 4;
constexpr size_t kMaxSamples = size_t(1) << 31;  // per direction; keeps every count in 32 bits
// boundBoth's budget of queries, at most: about 0.75 s of them on one thread. Above it the B&B
// cannot prove the bound anyway on a dense mesh (every shared-model level with more than 129k
// triangles between both sides ran out of its 2-a-triangle budget; bunny_1M's top bound stayed
// 27x the largest distance measured), so it ends with the estimate, from samples all over.
constexpr size_t kBoundQueries = size_t(1) << 18;
// After the measuring that such a mesh gets first, the heap's budget: on bunny_1M's four levels
// 2^16 and 2^18 more queries raised no level's largest distance measured.
constexpr size_t kBigBoundQueries = size_t(1) << 14;

struct V3 {
    double x, y, z;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline double length(V3 a) { return std::sqrt(dot(a, a)); }

// The valid triangles of a view, with vertices welded by exact position so that seams do not
// create extra edges or repeated vertex samples.
struct Mesh {
    std::vector<double> verts;   // x,y,z per welded vertex, in the order of their input indices
    std::vector<uint32_t> tris;  // 3 welded ids per valid triangle
    size_t face_count = 0;       // index_count / 3 of the view, as Metro counts faces
    bool has_normals = false;    // the view has a normal stream
    std::vector<float> normals;  // with one: x,y,z per corner of tris (per corner, not per welded vertex)

    size_t triCount() const { return tris.size() / 3; }
    V3 vert(uint32_t v) const { return {verts[3 * v], verts[3 * v + 1], verts[3 * v + 2]}; }
    V3 corner(size_t t, int k) const { return vert(tris[3 * t + k]); }
    double area(size_t t) const {
        return 0.5 * length(cross(corner(t, 1) - corner(t, 0), corner(t, 2) - corner(t, 0)));
    }
};

// id_to_welded, when given, receives per input vertex id its welded vertex (kNone when no kept
// triangle uses it).
Mesh prepareMesh(const MeshView& view, std::vector<uint32_t>* id_to_welded = nullptr) {
    Mesh mesh;
    if (id_to_welded) id_to_welded->assign(view.vertex_count, kNone);
    mesh.face_count = view.index_count / 3;
    mesh.has_normals = view.normals != nullptr;
    if (!view.positions || !view.indices || view.vertex_count == 0) return mesh;
    const unsigned char* base = reinterpret_cast<const unsigned char*>(view.positions);
    size_t stride = view.positions_stride ? view.positions_stride : 12;
    auto position = [&](uint32_t v, float out[3]) { memcpy(out, base + size_t(v) * stride, 12); };

    // Keep triangles whose indices are in range and whose coordinates are finite.
    std::vector<uint32_t> tris;
    tris.reserve(mesh.face_count * 3);
    for (size_t t = 0; t < mesh.face_count; ++t) {
        const uint32_t* tri = view.indices + 3 * t;
        bool ok = true;
        for (int k = 0; k < 3 && ok; ++k) {
            if (tri[k] >= view.vertex_count) {
                ok = false;
                break;
            }
            float p[3];
            position(tri[k], p);
            ok = std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
        }
        if (ok) tris.insert(tris.end(), tri, tri + 3);
    }
    if (tris.empty()) return mesh;

    // Normals per corner, from the view's vertex ids, before welding merges the seam corners.
    if (mesh.has_normals) {
        const unsigned char* nbase = reinterpret_cast<const unsigned char*>(view.normals);
        size_t nstride = view.normals_stride ? view.normals_stride : 12;
        mesh.normals.resize(tris.size() * 3);
        for (size_t c = 0; c < tris.size(); ++c) memcpy(&mesh.normals[3 * c], nbase + size_t(tris[c]) * nstride, 12);
    }

    // Used vertices in index order, then weld: sort by position (ties by index) so the first of each
    // group is its smallest index, which keeps the input's (usually spatially coherent) order.
    std::vector<uint32_t> local(view.vertex_count, kNone);  // input vertex -> position in `used`
    for (uint32_t v : tris) local[v] = 0;
    std::vector<uint32_t> used;
    for (size_t v = 0; v < view.vertex_count; ++v)
        if (local[v] != kNone) {
            local[v] = uint32_t(used.size());
            used.push_back(uint32_t(v));
        }
    std::vector<float> pos(used.size() * 3);
    for (size_t i = 0; i < used.size(); ++i) position(used[i], &pos[3 * i]);
    std::vector<uint32_t> by_pos(used.size());
    std::iota(by_pos.begin(), by_pos.end(), 0u);
    std::sort(by_pos.begin(), by_pos.end(), [&](uint32_t a, uint32_t b) {
        for (int k = 0; k < 3; ++k)
            if (pos[3 * a + k] != pos[3 * b + k]) return pos[3 * a + k] < pos[3 * b + k];
        return a < b;
    });
    std::vector<uint32_t> rep(used.size());  // position into `used` of the group's first member
    for (size_t i = 0; i < by_pos.size(); ++i) {
        uint32_t cur = by_pos[i];
        uint32_t prev = i > 0 ? by_pos[i - 1] : cur;
        bool same = i > 0 && pos[3 * cur] == pos[3 * prev] && pos[3 * cur + 1] == pos[3 * prev + 1] &&
                    pos[3 * cur + 2] == pos[3 * prev + 2];
        rep[cur] = same ? rep[by_pos[i - 1]] : cur;
    }
    std::vector<uint32_t> welded(used.size(), kNone);
    for (size_t i = 0; i < used.size(); ++i) {
        if (rep[i] != i) continue;
        welded[i] = uint32_t(mesh.verts.size() / 3);
        for (int k = 0; k < 3; ++k) mesh.verts.push_back(pos[3 * i + k]);
    }
    for (size_t i = 0; i < used.size(); ++i) welded[i] = welded[rep[i]];
    mesh.tris.resize(tris.size());
    for (size_t i = 0; i < tris.size(); ++i) mesh.tris[i] = welded[local[tris[i]]];
    if (id_to_welded) {
        for (size_t v = 0; v < view.vertex_count; ++v)
            if (local[v] != kNone) (*id_to_welded)[v] = welded[local[v]];
    }
    return mesh;
}

// Exact closest point on a triangle (Ericson, Real-Time Collision Detection, 5.1.5).
V3 closestOnTriangle(V3 p, V3 a, V3 b, V3 c) {
    V3 ab = b - a, ac = c - a, ap = p - a;
    double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    V3 bp = p - b;
    double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
    V3 cp = p - c;
    double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

V3 closestOnSegment(V3 p, V3 a, V3 b) {
    V3 ab = b - a;
    double len2 = dot(ab, ab);
    if (len2 <= 0) return a;
    double t = std::min(1.0, std::max(0.0, dot(p - a, ab) / len2));
    return a + ab * t;
}

// Bounding volume hierarchy over the triangles of B (object-median splits, small leaves). Boxes and
// triangles are float, which holds the input exactly; all distance arithmetic is double. Each node
// holds the boxes of both its children, so one cache line decides the descent.
struct Bvh {
    struct Node {
        float box[2][6];     // per child: lo xyz, hi xyz
        uint32_t index[2];   // per child: first slot of a leaf, or the child node
        uint32_t count[2];   // per child: slots of a leaf; 0 for an inner node
    };
    std::vector<Node> nodes;    // nodes[0] is the root
    std::vector<float> tri;        // 9 floats per slot, in leaf order
    std::vector<uint8_t> flat;     // zero-area slot: its closest point comes from its three edges
    std::vector<double> plane;     // per slot: unit normal and offset (all zero for a flat slot)
    std::vector<uint32_t> source;  // per slot: the triangle's position in B's index order

    V3 corner(uint32_t slot, int k) const {
        const float* f = &tri[9 * size_t(slot) + 3 * k];
        return {f[0], f[1], f[2]};
    }
    V3 normal(uint32_t slot) const {
        const double* n = &plane[4 * size_t(slot)];
        return {n[0], n[1], n[2]};
    }
    double dist2(V3 p, uint32_t slot) const {
        V3 a = corner(slot, 0), b = corner(slot, 1), c = corner(slot, 2);
        if (!flat[slot]) {
            V3 d = p - closestOnTriangle(p, a, b, c);
            return dot(d, d);
        }
        V3 d0 = p - closestOnSegment(p, a, b), d1 = p - closestOnSegment(p, b, c), d2 = p - closestOnSegment(p, c, a);
        return std::min(dot(d0, d0), std::min(dot(d1, d1), dot(d2, d2)));
    }
    static double boxDist2(const float* box, V3 p) {
        double dx = std::max(0.0, std::max(double(box[0]) - p.x, p.x - double(box[3])));
        double dy = std::max(0.0, std::max(double(box[1]) - p.y, p.y - double(box[4])));
        double dz = std::max(0.0, std::max(double(box[2]) - p.z, p.z - double(box[5])));
        return dx * dx + dy * dy + dz * dz;
    }
};

Bvh buildBvh(const Mesh& mesh) {
    Bvh bvh;
    uint32_t n = uint32_t(mesh.triCount());
    if (n == 0) return bvh;
    std::vector<float> tri(9 * size_t(n));
    std::vector<float> centroid(3 * size_t(n));
    for (size_t t = 0; t < n; ++t) {
        for (int k = 0; k < 9; ++k) tri[9 * t + k] = float(mesh.verts[3 * mesh.tris[3 * t + k / 3] + k % 3]);
        for (int a = 0; a < 3; ++a) centroid[3 * t + a] = (tri[9 * t + a] + tri[9 * t + 3 + a] + tri[9 * t + 6 + a]) / 3.0f;
    }
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);

    // Writes the box of order[begin, end) into `box` and returns where to split it, or 0 for a leaf.
    auto examine = [&](uint32_t begin, uint32_t end, float* box) -> uint32_t {
        float clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (int a = 0; a < 3; ++a) box[a] = INFINITY, box[3 + a] = -INFINITY;
        for (uint32_t i = begin; i < end; ++i) {
            const float* f = &tri[9 * size_t(order[i])];
            const float* c = &centroid[3 * size_t(order[i])];
            for (int k = 0; k < 9; ++k) {
                box[k % 3] = std::min(box[k % 3], f[k]);
                box[3 + k % 3] = std::max(box[3 + k % 3], f[k]);
            }
            for (int a = 0; a < 3; ++a) clo[a] = std::min(clo[a], c[a]), chi[a] = std::max(chi[a], c[a]);
        }
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
        if (end - begin <= kLeafSize || !(chi[axis] > clo[axis])) return 0;
        uint32_t mid = begin + (end - begin) / 2;
        std::nth_element(order.begin() + begin, order.begin() + mid, order.begin() + end, [&](uint32_t a, uint32_t b) {
            float ca = centroid[3 * size_t(a) + axis], cb = centroid[3 * size_t(b) + axis];
            return ca < cb || (ca == cb && a < b);
        });
        return mid;
    };
    struct Task {
        uint32_t node, begin, end;  // an inner node whose two children cover order[begin, end)
        uint32_t mid;
    };
    bvh.nodes.reserve(2 * size_t(n) / kLeafSize + 2);
    bvh.nodes.push_back({});
    float root_box[6];
    uint32_t root_mid = examine(0, n, root_box);
    std::vector<Task> tasks;
    if (root_mid) {
        tasks.push_back({0, 0, n, root_mid});
    } else {  // one leaf: both children of the root are that leaf (testing it twice changes nothing)
        Bvh::Node& root = bvh.nodes[0];
        for (int side = 0; side < 2; ++side) {
            memcpy(root.box[side], root_box, sizeof(root_box));
            root.index[side] = 0;
            root.count[side] = n;
        }
    }
    while (!tasks.empty()) {
        Task task = tasks.back();
        tasks.pop_back();
        uint32_t range[2][2] = {{task.begin, task.mid}, {task.mid, task.end}};
        for (int side = 0; side < 2; ++side) {
            float box[6];
            uint32_t mid = examine(range[side][0], range[side][1], box);
            uint32_t child = 0;
            if (mid) {
                child = uint32_t(bvh.nodes.size());
                bvh.nodes.push_back({});
                tasks.push_back({child, range[side][0], range[side][1], mid});
            }
            Bvh::Node& node = bvh.nodes[task.node];  // after the push_back
            memcpy(node.box[side], box, sizeof(box));
            node.index[side] = mid ? child : range[side][0];
            node.count[side] = mid ? 0 : range[side][1] - range[side][0];
        }
    }
    bvh.tri.resize(9 * size_t(n));
    bvh.flat.resize(n);
    bvh.plane.resize(4 * size_t(n));
    bvh.source = order;
    for (uint32_t s = 0; s < n; ++s) {
        memcpy(&bvh.tri[9 * size_t(s)], &tri[9 * size_t(order[s])], 36);
        V3 e = cross(bvh.corner(s, 1) - bvh.corner(s, 0), bvh.corner(s, 2) - bvh.corner(s, 0));
        double len = length(e);
        bvh.flat[s] = len > 0 ? 0 : 1;
        if (len > 0) {
            e = e * (1.0 / len);
            double* pl = &bvh.plane[4 * size_t(s)];
            pl[0] = e.x, pl[1] = e.y, pl[2] = e.z, pl[3] = dot(e, bvh.corner(s, 0));
        }
    }
    return bvh;
}

struct Nearest {
    double d2 = INFINITY;
    uint32_t slot = kNone;  // on entry: a hint (the previous answer) that gives an early upper bound
};

// Whether slot s should replace slot cur when both are exactly as near. With the sample's normal,
// the better-aligned face wins (at a shared vertex of B every incident face is exactly as near, and
// B's orientation there is best described by the face closest to A's); then the earlier triangle.
bool preferOnTie(const Bvh& bvh, uint32_t s, uint32_t cur, const V3* normal) {
    if (cur == kNone) return true;
    if (normal) {
        double align_s = bvh.flat[s] ? -2.0 : dot(*normal, bvh.normal(s));
        double align_cur = bvh.flat[cur] ? -2.0 : dot(*normal, bvh.normal(cur));
        if (align_s != align_cur) return align_s > align_cur;
    }
    return bvh.source[s] < bvh.source[cur];
}

// The nearest triangle of B to p, exact ties settled by preferOnTie, whatever the hint: the hint
// only tightens pruning, so answers do not depend on query order or on the tree's layout.
void nearest(const Bvh& bvh, V3 p, const V3* normal, Nearest& best) {
    best.d2 = best.slot == kNone ? INFINITY : bvh.dist2(p, best.slot);
    // Slightly loose pruning so that rounding in the box distance never skips an exact tie.
    auto bound = [&]() { return best.d2 * (1.0 + 1e-9); };
    struct Entry {
        uint32_t index, count;  // count > 0: a leaf's slots; 0: an inner node
        double d2;
    };
    Entry stack[128];
    int top = 0;
    stack[top++] = {0, 0, 0.0};
    while (top > 0) {
        Entry e = stack[--top];
        if (e.d2 > bound()) continue;
        if (e.count) {
            for (uint32_t s = e.index; s < e.index + e.count; ++s) {
                // The plane's distance is a lower bound and much cheaper than the closest point.
                const double* pl = &bvh.plane[4 * size_t(s)];
                double to_plane = pl[0] * p.x + pl[1] * p.y + pl[2] * p.z - pl[3];
                if (to_plane * to_plane > bound()) continue;
                double d2 = bvh.dist2(p, s);
                if (d2 < best.d2 || (d2 == best.d2 && preferOnTie(bvh, s, best.slot, normal))) {
                    best.d2 = d2;
                    best.slot = s;
                }
            }
            continue;
        }
        const Bvh::Node& node = bvh.nodes[e.index];
        double d0 = Bvh::boxDist2(node.box[0], p), d1 = Bvh::boxDist2(node.box[1], p);
        int near = d1 < d0 ? 1 : 0;
        double d_near = near ? d1 : d0, d_far = near ? d0 : d1;
        // Push the farther child first so that the nearer one is searched first.
        if (d_far <= bound()) stack[top++] = {node.index[1 - near], node.count[1 - near], d_far};
        if (d_near <= bound()) stack[top++] = {node.index[near], node.count[near], d_near};
    }
}

uint64_t mix64(uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}

// splitmix64: tiny, fast and good enough for sample placement.
struct Rng {
    uint64_t state;
    double uniform() {
        state += 0x9e3779b97f4a7c15ull;
        return double(mix64(state) >> 11) * (1.0 / 9007199254740992.0);
    }
};

// Partial sums of one chunk of samples.
struct Acc {
    double max = 0, sum = 0, sum2 = 0, angle_sum = 0, shading_sum = 0;
    uint64_t n = 0, angle_n = 0, shading_n = 0;
};

// Barycentric interpolation of three corner normals (9 floats), not normalized.
V3 interpolateNormal(const float* corners, double w0, double w1, double w2) {
    return V3{corners[0], corners[1], corners[2]} * w0 + V3{corners[3], corners[4], corners[5]} * w1 +
           V3{corners[6], corners[7], corners[8]} * w2;
}

bool usableNormal(V3 n) {
    double l2 = dot(n, n);
    return l2 > 0 && std::isfinite(l2);
}

// Barycentric weights of q, a point on triangle (a, b, c) (Ericson 3.4).
void barycentric(V3 q, V3 a, V3 b, V3 c, double w[3]) {
    V3 v0 = b - a, v1 = c - a, v2 = q - a;
    double d00 = dot(v0, v0), d01 = dot(v0, v1), d11 = dot(v1, v1), d20 = dot(v2, v0), d21 = dot(v2, v1);
    double denom = d00 * d11 - d01 * d01;
    w[1] = (d11 * d20 - d01 * d21) / denom;
    w[2] = (d00 * d21 - d01 * d20) / denom;
    w[0] = 1.0 - w[1] - w[2];
}

struct Chunk {
    enum Kind : uint8_t { kVertices, kEdges, kFaces } kind;
    uint32_t begin, end;  // item range: welded vertices, edges or sampled triangles
};

// The sample set of surface A (see the top of the file) and how it is split into chunks.
struct SamplePlan {
    std::vector<uint32_t> vertices;       // welded vertex ids
    std::vector<uint64_t> edges;          // (lo << 32) | hi welded ids
    std::vector<uint32_t> edge_samples;   // interior points per edge
    std::vector<uint32_t> faces;          // sampled triangle ids
    std::vector<uint32_t> face_samples;   // random points per sampled triangle
    std::vector<Chunk> chunks;
    size_t total = 0;
};

SamplePlan planSamples(const Mesh& a, size_t target) {
    SamplePlan plan;
    double area = 0;
    std::vector<uint8_t> vertex_used(a.verts.size() / 3, 0);
    for (size_t t = 0; t < a.triCount(); ++t) {
        double ta = a.area(t);
        if (!(ta > 0)) continue;
        area += ta;
        plan.faces.push_back(uint32_t(t));
        for (int k = 0; k < 3; ++k) {
            uint32_t v0 = a.tris[3 * t + k], v1 = a.tris[3 * t + (k + 1) % 3];
            vertex_used[v0] = 1;
            if (v0 != v1) plan.edges.push_back(uint64_t(std::min(v0, v1)) << 32 | std::max(v0, v1));
        }
    }
    if (plan.faces.empty()) return plan;
    for (uint32_t v = 0; v < vertex_used.size(); ++v)
        if (vertex_used[v]) plan.vertices.push_back(v);
    std::sort(plan.edges.begin(), plan.edges.end());
    plan.edges.erase(std::unique(plan.edges.begin(), plan.edges.end()), plan.edges.end());

    size_t used = plan.vertices.size();
    double rest = target > used ? double(target - used) : 0.0;
    double per_length = std::sqrt(rest / area);
    plan.edge_samples.resize(plan.edges.size());
    double carry = 0;
    for (size_t e = 0; e < plan.edges.size(); ++e) {
        V3 p0 = a.vert(uint32_t(plan.edges[e] >> 32)), p1 = a.vert(uint32_t(plan.edges[e]));
        carry += length(p1 - p0) * per_length;
        double whole = std::floor(carry);
        plan.edge_samples[e] = uint32_t(whole);
        carry -= whole;
        used += plan.edge_samples[e];
    }
    double budget = std::max(target > used ? double(target - used) : 0.0, double(target) / 10.0);
    double per_area = budget / area;
    plan.face_samples.resize(plan.faces.size());
    carry = 0;
    for (size_t f = 0; f < plan.faces.size(); ++f) {
        carry += a.area(plan.faces[f]) * per_area;
        double whole = std::floor(carry);
        plan.face_samples[f] = uint32_t(whole);
        carry -= whole;
        used += plan.face_samples[f];
    }
    plan.total = used;

    auto split = [&](Chunk::Kind kind, size_t count, auto samples_of) {
        size_t begin = 0, in_chunk = 0;
        for (size_t i = 0; i < count; ++i) {
            in_chunk += samples_of(i);
            if (in_chunk >= kChunkSamples || i + 1 == count) {
                if (in_chunk) plan.chunks.push_back({kind, uint32_t(begin), uint32_t(i + 1)});
                begin = i + 1;
                in_chunk = 0;
            }
        }
    };
    split(Chunk::kVertices, plan.vertices.size(), [](size_t) { return size_t(1); });
    split(Chunk::kEdges, plan.edges.size(), [&](size_t e) { return size_t(plan.edge_samples[e]); });
    split(Chunk::kFaces, plan.faces.size(), [&](size_t f) { return size_t(plan.face_samples[f]); });
    return plan;
}

// b_normals: B's corner normals (9 floats per triangle of B, in B's order) when both meshes have
// normals, else null.
Acc runChunk(const Mesh& a, const SamplePlan& plan, const Chunk& chunk, const Bvh& bvh, const float* b_normals,
             uint64_t seed) {
    Acc acc;
    Nearest hit;
    auto measure = [&](V3 p, const V3* normal) {
        nearest(bvh, p, normal, hit);
        double d = std::sqrt(hit.d2);
        acc.max = std::max(acc.max, d);
        acc.sum += d;
        acc.sum2 += hit.d2;
        ++acc.n;
    };
    switch (chunk.kind) {
        case Chunk::kVertices:
            for (uint32_t i = chunk.begin; i < chunk.end; ++i) measure(a.vert(plan.vertices[i]), nullptr);
            break;
        case Chunk::kEdges:
            for (uint32_t e = chunk.begin; e < chunk.end; ++e) {
                V3 p0 = a.vert(uint32_t(plan.edges[e] >> 32)), p1 = a.vert(uint32_t(plan.edges[e]));
                uint32_t k = plan.edge_samples[e];
                for (uint32_t i = 1; i <= k; ++i) measure(p0 + (p1 - p0) * (double(i) / double(k + 1)), nullptr);
            }
            break;
        case Chunk::kFaces:
            for (uint32_t f = chunk.begin; f < chunk.end; ++f) {
                uint32_t t = plan.faces[f];
                V3 p0 = a.corner(t, 0), e1 = a.corner(t, 1) - p0, e2 = a.corner(t, 2) - p0;
                V3 n = cross(e1, e2);
                n = n * (1.0 / length(n));
                Rng rng{mix64(seed ^ mix64(uint64_t(t) + 1))};
                for (uint32_t i = 0; i < plan.face_samples[f]; ++i) {
                    double r1 = rng.uniform(), r2 = rng.uniform();
                    if (r1 + r2 > 1) {
                        r1 = 1 - r1;
                        r2 = 1 - r2;
                    }
                    V3 p = p0 + e1 * r1 + e2 * r2;
                    measure(p, &n);
                    if (bvh.flat[hit.slot]) continue;
                    V3 m = bvh.normal(hit.slot);
                    acc.angle_sum += std::atan2(length(cross(n, m)), dot(n, m));
                    ++acc.angle_n;
                    if (!b_normals) continue;
                    // Shading normals: A's at the sample, B's at the closest point of the same face u.
                    V3 na = interpolateNormal(&a.normals[9 * size_t(t)], 1.0 - r1 - r2, r1, r2);
                    V3 c0 = bvh.corner(hit.slot, 0), c1 = bvh.corner(hit.slot, 1), c2 = bvh.corner(hit.slot, 2);
                    double w[3];
                    barycentric(closestOnTriangle(p, c0, c1, c2), c0, c1, c2, w);
                    V3 nb = interpolateNormal(b_normals + 9 * size_t(bvh.source[hit.slot]), w[0], w[1], w[2]);
                    if (!usableNormal(na) || !usableNormal(nb)) continue;
                    acc.shading_sum += std::atan2(length(cross(na, nb)), dot(na, nb));
                    ++acc.shading_n;
                }
            }
            break;
    }
    return acc;
}

// b_mesh: the mesh b was built from, for its normals.
// Runs `work` (which takes chunks from a shared counter until none is left) on up to
// kMaxThreads threads, the calling one included; with no thread to be had, the calling thread
// does it all, with the same result.
template <class Work>
void runWorkers(size_t chunks, const Work& work) {
    size_t threads = std::min<size_t>({kMaxThreads, size_t(threadCount(0)), chunks});
    std::vector<std::thread> helpers;
    try {
        for (size_t i = 1; i < threads; ++i) helpers.emplace_back(work);
    } catch (const std::system_error&) {
    }
    work();
    for (std::thread& t : helpers) t.join();
}

// fn(c, begin, end) for each chunk c of [0, n) in pieces of `chunk` items, on runWorkers'
// threads; fn must write only chunk c's slots.
template <class Fn>
void forChunks(size_t n, size_t chunk, const Fn& fn) {
    size_t chunks = (n + chunk - 1) / chunk;
    std::atomic<size_t> next{0};
    runWorkers(chunks, [&]() {
        for (size_t c; (c = next.fetch_add(1)) < chunks;) fn(c, c * chunk, std::min(n, (c + 1) * chunk));
    });
}

// Per welded vertex, whether a triangle of non-zero area uses it: vertices only zero-area
// triangles use are not on the surface (as in compareSurfaces).
std::vector<uint8_t> surfaceVertices(const Mesh& a) {
    std::vector<uint8_t> on_surface(a.verts.size() / 3, 0);
    for (size_t t = 0; t < a.triCount(); ++t)
        if (a.area(t) > 0)
            for (int k = 0; k < 3; ++k) on_surface[a.tris[3 * t + k]] = 1;
    return on_surface;
}

OneSidedDistance oneSided(const Mesh& a, const Mesh& b_mesh, const Bvh& b, size_t target, uint64_t seed) {
    OneSidedDistance out;
    SamplePlan plan = planSamples(a, target);
    out.samples = plan.total;
    if (plan.total == 0) return out;
    bool shading = a.has_normals && b_mesh.has_normals;
    if (b.nodes.empty()) {
        out.hausdorff = out.mean = out.rms = std::numeric_limits<double>::infinity();
        out.mean_normal_deviation = kPi;
        if (shading) out.mean_shading_deviation = kPi;
        return out;
    }
    const float* b_normals = shading ? b_mesh.normals.data() : nullptr;
    std::vector<Acc> parts(plan.chunks.size());
    std::atomic<size_t> next{0};
    auto work = [&]() {
        for (size_t c; (c = next.fetch_add(1)) < plan.chunks.size();) parts[c] = runChunk(a, plan, plan.chunks[c], b, b_normals, seed);
    };
    runWorkers(plan.chunks.size(), work);

    Acc all;
    for (const Acc& p : parts) {
        all.max = std::max(all.max, p.max);
        all.sum += p.sum;
        all.sum2 += p.sum2;
        all.angle_sum += p.angle_sum;
        all.shading_sum += p.shading_sum;
        all.n += p.n;
        all.angle_n += p.angle_n;
        all.shading_n += p.shading_n;
    }
    out.hausdorff = all.max;
    out.mean = all.sum / double(all.n);
    out.rms = std::sqrt(all.sum2 / double(all.n));
    out.mean_normal_deviation = all.angle_n ? all.angle_sum / double(all.angle_n) : 0.0;
    out.mean_shading_deviation = all.shading_n ? all.shading_sum / double(all.shading_n) : 0.0;
    return out;
}

double bboxDiagonal(const Mesh& mesh) {
    if (mesh.verts.empty()) return 0;
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < mesh.verts.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], mesh.verts[i]);
        hi[i % 3] = std::max(hi[i % 3], mesh.verts[i]);
    }
    return length(V3{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
}

// Barycentric weights of the fixed points measured on each level triangle: the centroid, the
// three edge midpoints and three points between the centroid and the corners.
constexpr double kFacePoints[7][3] = {{1 / 3.0, 1 / 3.0, 1 / 3.0}, {0.5, 0.5, 0}, {0, 0.5, 0.5}, {0.5, 0, 0.5},
                                      {2 / 3.0, 1 / 6.0, 1 / 6.0}, {1 / 6.0, 2 / 3.0, 1 / 6.0}, {1 / 6.0, 1 / 6.0, 2 / 3.0}};

// Largest distance from a fixed point set of A (its welded vertices, or kFacePoints on each
// triangle) to surface B. Chunks run on up to kMaxThreads threads; the maximum does not depend on
// the order.
// skip (optional): per item (welded vertex, or triangle), nonzero to leave it out: a vertex the
// other surface shares, a triangle that is also one of the other's.
double farthest(const Mesh& a, const Bvh& b, bool face_points, const std::vector<uint8_t>* skip = nullptr) {
    std::vector<uint8_t> on_surface;
    if (!face_points) on_surface = surfaceVertices(a);
    if (b.nodes.empty()) return a.tris.empty() ? 0.0 : std::numeric_limits<double>::infinity();
    size_t items = face_points ? a.triCount() : a.verts.size() / 3;
    const size_t kChunk = 2048;
    std::vector<double> part((items + kChunk - 1) / kChunk, 0.0);
    forChunks(items, kChunk, [&](size_t c, size_t begin, size_t end) {
        Nearest hit;
        double worst = 0;
        for (size_t i = begin; i < end; ++i) {
            if (skip && (*skip)[i]) continue;
            if (!face_points) {
                if (!on_surface[i]) continue;
                nearest(b, a.vert(uint32_t(i)), nullptr, hit);
                worst = std::max(worst, hit.d2);
                continue;
            }
            V3 p0 = a.corner(i, 0), p1 = a.corner(i, 1), p2 = a.corner(i, 2);
            for (const double* w : kFacePoints) {
                nearest(b, p0 * w[0] + p1 * w[1] + p2 * w[2], nullptr, hit);
                worst = std::max(worst, hit.d2);
            }
        }
        part[c] = worst;
    });
    double worst = 0;
    for (double d : part) worst = std::max(worst, d);
    return std::sqrt(worst);
}

}  // namespace

namespace {

// The original's side of a level comparison, prepared once for every level: its welded mesh, the
// weld of its vertex ids, its BVH, and its triangles as sorted welded vertex sets (in order, and
// sorted for lookups).
struct Original {
    MeshView view;
    std::vector<uint32_t> weld;
    Mesh mesh;
    Bvh bvh;
    std::vector<uint32_t> vertex_slot;  // vertexSlots(mesh, bvh)
    std::vector<std::array<uint32_t, 3>> sorted_faces;  // every triangle's welded ids, ascending
};

// Triangle t's welded vertex ids in ascending order: the key that matches a face of one mesh to
// the same face of another, whatever its winding's first corner.
std::array<uint32_t, 3> faceKey(const Mesh& m, size_t t) {
    std::array<uint32_t, 3> f = {m.tris[3 * t], m.tris[3 * t + 1], m.tris[3 * t + 2]};
    std::sort(f.begin(), f.end());
    return f;
}

// Per welded vertex of the mesh: the first slot of its BVH whose triangle uses it (kNone: none).
std::vector<uint32_t> vertexSlots(const Mesh& mesh, const Bvh& bvh) {
    std::vector<uint32_t> slots(mesh.verts.size() / 3, kNone);
    for (uint32_t s = 0; s < bvh.source.size(); ++s)
        for (int k = 0; k < 3; ++k) {
            uint32_t v = mesh.tris[3 * size_t(bvh.source[s]) + k];
            if (slots[v] == kNone) slots[v] = s;
        }
    return slots;
}

void prepareOriginal(const MeshView& view, Original& o) {
    o.view = view;
    o.mesh = prepareMesh(view, &o.weld);
    o.bvh = buildBvh(o.mesh);
    o.vertex_slot = vertexSlots(o.mesh, o.bvh);
    o.sorted_faces.resize(o.mesh.triCount());
    for (size_t t = 0; t < o.mesh.triCount(); ++t) o.sorted_faces[t] = faceKey(o.mesh, t);
    std::sort(o.sorted_faces.begin(), o.sorted_faces.end());
}

// What a level (welded as b, level_weld its weld) shares with the original, each at distance 0
// from the other surface: the original's vertices it keeps (a_shared), its own vertices that are
// the original's (b_shared), its faces that are original faces by welded vertex set (b_face), and
// the original's faces it keeps (a_face). Level views index the original's vertex array
// (LodLevel), so ids map through both welds; other views share nothing.
struct LevelMatch {
    std::vector<uint8_t> a_shared, b_shared, a_face, b_face;
    std::vector<uint32_t> b_to_a;  // per welded level vertex: the original's (kNone: not shared)
};

LevelMatch matchLevel(const Original& o, const MeshView& l, const Mesh& b, const std::vector<uint32_t>& level_weld) {
    const Mesh& a = o.mesh;
    LevelMatch m;
    m.a_shared.assign(a.verts.size() / 3, 0);
    m.b_shared.assign(b.verts.size() / 3, 0);
    m.a_face.assign(a.triCount(), 0);
    m.b_face.assign(b.triCount(), 0);
    bool same_vertices = l.positions == o.view.positions && l.vertex_count == o.view.vertex_count &&
                         l.positions_stride == o.view.positions_stride;
    std::vector<uint32_t>& b_to_a = m.b_to_a;
    b_to_a.assign(b.verts.size() / 3, kNone);
    if (!same_vertices) return m;
    for (size_t v = 0; v < l.vertex_count; ++v)
        if (level_weld[v] != kNone && o.weld[v] != kNone) {
            m.a_shared[o.weld[v]] = 1;
            b_to_a[level_weld[v]] = o.weld[v];
        }
    for (size_t v = 0; v < b_to_a.size(); ++v) m.b_shared[v] = b_to_a[v] != kNone;
    std::vector<std::array<uint32_t, 3>> kept;
    for (size_t t = 0; t < b.triCount(); ++t) {
        std::array<uint32_t, 3> f = {b_to_a[b.tris[3 * t]], b_to_a[b.tris[3 * t + 1]], b_to_a[b.tris[3 * t + 2]]};
        std::sort(f.begin(), f.end());
        m.b_face[t] = f[0] != kNone && std::binary_search(o.sorted_faces.begin(), o.sorted_faces.end(), f);
        if (m.b_face[t]) kept.push_back(f);
    }
    std::sort(kept.begin(), kept.end());
    for (size_t t = 0; t < a.triCount(); ++t) m.a_face[t] = std::binary_search(kept.begin(), kept.end(), faceKey(a, t));
    return m;
}

std::vector<double> levelDistances(const MeshView& original, const MeshView* levels, size_t level_count, bool both) {
    std::vector<double> out(level_count, 0.0);
    if (level_count == 0) return out;
    Original o;
    prepareOriginal(original, o);
    for (size_t k = 0; k < level_count; ++k) {
        std::vector<uint32_t> level_weld;
        Mesh b = prepareMesh(levels[k], &level_weld);
        LevelMatch m = matchLevel(o, levels[k], b, level_weld);
        out[k] = farthest(o.mesh, buildBvh(b), false, &m.a_shared);
        if (both) out[k] = std::max(out[k], farthest(b, o.bvh, true, &m.b_face));
    }
    return out;
}

// ---- Bounded Hausdorff distance (boundLevelErrors) ----

// Distance from p to the nearest triangle of B (one BVH query); *slot gets that triangle.
// hint: a triangle likely near p (kNone: none), for an early bound on the search.
double distanceTo(const Bvh& b, V3 p, uint32_t* slot, uint32_t hint = kNone) {
    Nearest hit;
    hit.slot = hint;
    nearest(b, p, nullptr, hit);
    *slot = hit.slot;
    return std::sqrt(hit.d2);
}

// An upper bound of the largest distance from a point of one surface to the other, over both
// directions at once (side 0: A's triangles to B, side 1: B's to A). The distance to a surface is
// 1-Lipschitz, so on a piece P of a triangle it is at most the largest distance of P's corners plus
// P's covering radius (every point of P is within longest edge / sqrt(3) of a corner), and at most
// the distance of P's centroid plus the centroid's farthest corner; the distance to one triangle
// F of the other surface is convex, so on P it is at most its largest value at P's corners (F: the
// triangle nearest a corner or the centroid). Branch and bound on the maximum: the pieces sit in
// one heap by bound, and only the top one is refined (its centroid measured, then split in four at
// its edge midpoints), until the top bound is within `tolerance` of the largest distance measured
// anywhere (`lower` to start with) or below `floor`, or a budget of queries proportional to the
// meshes (at most kBoundQueries) is spent. The top bound is then the answer: every other piece is
// bounded below it. The heap runs on one thread, in a fixed order, and the measuring before it
// (a mesh too big for the budget) has one answer whatever the order: the result never depends on
// the thread count.
struct BoundSide {
    const Mesh* mesh;
    const Bvh* other;
    const std::vector<double>* vertex_d;
    const std::vector<uint32_t>* vertex_slot;
    const std::vector<uint8_t>* skip_face;
    // Per vertex shared with the other surface (its slot kNone): a triangle of the other surface
    // at it, a hint for the queries next to it only (kNone: none).
    const std::vector<uint32_t>* shared_hint;
};

// info gets the largest distance measured (a lower bound of the distance) and whether the answer
// is a bound (not an estimate, nor a refusal's distance).
double boundBoth(const BoundSide sides[2], double lower, double tolerance, double floor, double reject_above,
                 LevelErrorBound::Info* info) {
    info->lower = lower;
    info->bounded = true;
    for (int k = 0; k < 2; ++k)
        if (sides[k].other->nodes.empty() && !sides[k].mesh->tris.empty()) return std::numeric_limits<double>::infinity();
    constexpr int kMaxDepth = 10;
    const double kCover = 1.0 / std::sqrt(3.0);
    struct Piece {
        V3 p[3];
        double d[3];
        // The triangle of the other surface nearest each corner, or for a shared corner (hinted
        // bit set) a triangle at it (or kNone): a hint for the queries, never a bound.
        uint32_t slot[3];
        uint8_t side, depth, measured;  // measured: the centroid bound is in the piece's heap entry
        uint8_t hinted;                 // bit k: slot[k] is only a hint
    };
    // The heap holds 16-byte entries; the pieces stay put in `pieces`. id: insertion order, for
    // ties, and the same id when a measured piece goes back.
    struct Entry {
        double bound;
        uint32_t id, piece;
    };
    auto less = [](const Entry& x, const Entry& y) { return x.bound < y.bound || (x.bound == y.bound && x.id > y.id); };
    auto cornerBound = [&](const Piece& q) {
        const Bvh& b = *sides[q.side].other;
        double best = std::numeric_limits<double>::infinity();
        for (int i = 0; i < 3; ++i) {
            if (q.slot[i] == kNone || (q.hinted >> i & 1)) continue;
            double m = 0;
            for (int k = 0; k < 3 && m < best; ++k) m = std::max(m, b.dist2(q.p[k], q.slot[i]));
            best = std::min(best, m);
        }
        return std::sqrt(best);
    };
    auto cheapBound = [&](const Piece& q) {
        double dmax = std::max(q.d[0], std::max(q.d[1], q.d[2]));
        double e = std::max(length(q.p[1] - q.p[0]), std::max(length(q.p[2] - q.p[1]), length(q.p[0] - q.p[2])));
        return std::min(dmax + kCover * e, cornerBound(q));
    };
    // The bound a measured centroid gives a piece: its distance dc (nearest triangle `slot`) plus
    // the centroid's farthest corner, or the corners' farthest from that triangle (convexity).
    auto centreBound = [&](const Piece& q, V3 centre, double dc, uint32_t slot) {
        double reach = 0, convex = 0;
        for (int k = 0; k < 3; ++k) {
            reach = std::max(reach, length(q.p[k] - centre));
            convex = std::max(convex, sides[q.side].other->dist2(q.p[k], slot));
        }
        return std::min(dc + reach, std::sqrt(convex));
    };
    // The first nearest triangle among corners i, j, k, or else the first triangle at one.
    auto hintOf = [](const Piece& q, int i, int j, int k) {
        for (int c : {i, j, k})
            if (q.slot[c] != kNone && !(q.hinted >> c & 1)) return q.slot[c];
        for (int c : {i, j, k})
            if (q.slot[c] != kNone) return q.slot[c];
        return kNone;
    };
    auto facePiece = [&](int k, size_t t) {
        const Mesh& a = *sides[k].mesh;
        Piece q;
        for (int c = 0; c < 3; ++c) {
            uint32_t v = a.tris[3 * t + c];
            q.p[c] = a.vert(v);
            q.d[c] = (*sides[k].vertex_d)[v];
            q.slot[c] = (*sides[k].vertex_slot)[v];
        }
        q.hinted = 0;
        for (int c = 0; c < 3; ++c)
            if (q.slot[c] == kNone) {
                q.slot[c] = (*sides[k].shared_hint)[a.tris[3 * t + c]];
                q.hinted |= uint8_t(1 << c);
            }
        q.side = uint8_t(k);
        q.depth = 0;
        q.measured = 0;
        return q;
    };
    size_t work = 0;
    for (int k = 0; k < 2; ++k) work += sides[k].mesh->triCount();
    const bool big = 2 * work + 4096 > kBoundQueries;
    const size_t budget = big ? kBigBoundQueries : 2 * work + 4096;
    // Every pop but the last spends a query, and the faces' pieces pop in the heap's order, so
    // only the first budget + 1 of them in that order can ever be refined: the rest are never
    // stored (a heap of the best so far, its worst on top, replaced as better ones come).
    const size_t keep = budget + 1;
    std::vector<Entry> heap;
    double seen = lower;
    // Side 1's faces (whose corners are shared, so say nothing) are first measured all over, in
    // parallel: each at its centroid, which gives its first bound as a pop would, and each edge
    // at its midpoint once (from the face that has it in ascending order). An estimate the budget
    // ends with then rests on samples everywhere, not on the biggest faces only. Small meshes too:
    // their budget also runs out where the error is small against the faces, and the farthest
    // point is often a level edge's midpoint that the heap never reached (CesiumMan's LOD2: 0.083 %
    // of the diagonal found without this, 0.101 % with it and by Metro-style sampling).
    std::vector<double> centre_bound;
    {
        const Mesh& a = *sides[1].mesh;
        centre_bound.assign(a.triCount(), std::numeric_limits<double>::infinity());
        const size_t kChunk = 4096;
        std::vector<double> chunk_max((a.triCount() + kChunk - 1) / kChunk, 0.0);
        forChunks(a.triCount(), kChunk, [&](size_t c, size_t begin, size_t end) {
            double far = 0;
            for (size_t t = begin; t < end; ++t) {
                if ((*sides[1].skip_face)[t] || !(a.area(t) > 0)) continue;
                Piece q = facePiece(1, t);
                V3 centre = (q.p[0] + q.p[1] + q.p[2]) * (1.0 / 3.0);
                uint32_t slot;
                double dc = distanceTo(*sides[1].other, centre, &slot, hintOf(q, 0, 1, 2));
                centre_bound[t] = centreBound(q, centre, dc, slot);
                far = std::max(far, dc);
                for (int k = 0; k < 3; ++k) {
                    if (!(a.tris[3 * t + k] < a.tris[3 * t + (k + 1) % 3])) continue;
                    uint32_t ms;
                    far = std::max(far, distanceTo(*sides[1].other, (q.p[k] + q.p[(k + 1) % 3]) * 0.5, &ms, slot));
                }
            }
            chunk_max[c] = far;
        });
        for (double d : chunk_max) seen = std::max(seen, d);
        info->lower = seen;
        if (seen > reject_above) {
            info->bounded = false;
            return seen;
        }
    }
    const double threshold = std::max((1.0 + tolerance) * seen, floor);
    // The faces' first bounds, in parallel chunks. A face's id is its position over side 0 then
    // side 1 (the ties' order), and the children's ids come after them all. Each worker keeps the
    // best `keep` of what it saw (a heap, its worst on top, replaced as better ones come); the best
    // `keep` overall are among their union, and the order is total, so the chunks' order cannot
    // change what is kept.
    const size_t n0 = sides[0].mesh->triCount(), total = n0 + sides[1].mesh->triCount();
    {
        auto worse = [&](const Entry& x, const Entry& y) { return less(y, x); };
        const size_t kChunk = 4096;
        size_t chunks = (total + kChunk - 1) / kChunk;
        std::atomic<size_t> next{0};
        std::mutex merge;
        auto run = [&]() {
            std::vector<Entry> best;
            for (size_t c; (c = next.fetch_add(1)) < chunks;)
                for (size_t g = c * kChunk; g < std::min(total, (c + 1) * kChunk); ++g) {
                    int k = g < n0 ? 0 : 1;
                    size_t t = k ? g - n0 : g;
                    const Mesh& a = *sides[k].mesh;
                    if ((*sides[k].skip_face)[t] || !(a.area(t) > 0)) continue;
                    Entry e{cheapBound(facePiece(k, t)), uint32_t(g), uint32_t(t) | uint32_t(k) << 31};
                    if (k == 1) e.bound = std::min(e.bound, centre_bound[t]);
                    if (!(e.bound > threshold)) continue;
                    if (best.size() < keep) {
                        best.push_back(e);
                        if (best.size() == keep) std::make_heap(best.begin(), best.end(), worse);
                    } else if (less(best.front(), e)) {
                        std::pop_heap(best.begin(), best.end(), worse);
                        best.back() = e;
                        std::push_heap(best.begin(), best.end(), worse);
                    }
                }
            std::lock_guard<std::mutex> lock(merge);
            heap.insert(heap.end(), best.begin(), best.end());
        };
        runWorkers(chunks, run);
        // One layout whatever the threads did: best first.
        std::sort(heap.begin(), heap.end(), worse);
        if (heap.size() > keep) heap.resize(keep);
    }
    uint32_t next_id = uint32_t(total);
    std::vector<Piece> pieces;
    pieces.reserve(heap.size());
    for (Entry& e : heap) {
        pieces.push_back(facePiece(int(e.piece >> 31), e.piece & 0x7fffffffu));
        if (pieces.back().side == 1) pieces.back().measured = 1;  // at its centroid, above
        e.piece = uint32_t(pieces.size() - 1);
    }
    std::make_heap(heap.begin(), heap.end(), less);
    size_t queries = 0;
    const double kLoose = 1.3;
    auto query = [&](int side, V3 p, uint32_t* slot, uint32_t hint) {
        ++queries;
        double d = distanceTo(*sides[side].other, p, slot, hint);
        seen = std::max(seen, d);
        info->lower = seen;
        return d;
    };
    while (!heap.empty()) {
        if (seen > reject_above) {
            info->bounded = false;
            return seen;
        }
        std::pop_heap(heap.begin(), heap.end(), less);
        Entry top = heap.back();
        heap.pop_back();
        Piece& q = pieces[top.piece];
        if (top.bound <= std::max((1.0 + tolerance) * seen, floor)) return std::max(top.bound, seen);
        // Out of budget: the top bound is still an upper bound, but may be loose where big faces
        // lie over a finely curved original (the Lipschitz part needs samples about as close as
        // the error). Capped at kLoose x the largest distance measured, it is then an estimate.
        if (queries >= budget || (q.depth >= kMaxDepth && q.measured)) {
            info->bounded = top.bound <= kLoose * seen;
            return std::min(top.bound, kLoose * seen);
        }
        if (!q.measured) {
            V3 centre = (q.p[0] + q.p[1] + q.p[2]) * (1.0 / 3.0);
            uint32_t slot;
            double dc = query(q.side, centre, &slot, hintOf(q, 0, 1, 2));
            top.bound = std::min(top.bound, centreBound(q, centre, dc, slot));
            q.measured = 1;
            heap.push_back(top);
            std::push_heap(heap.begin(), heap.end(), less);
            continue;
        }
        const Piece parent = q;  // its slot takes the first child
        V3 m[3] = {(parent.p[0] + parent.p[1]) * 0.5, (parent.p[1] + parent.p[2]) * 0.5, (parent.p[2] + parent.p[0]) * 0.5};
        double md[3];
        uint32_t ms[3];
        for (int k = 0; k < 3; ++k)
            md[k] = query(parent.side, m[k], &ms[k], hintOf(parent, k, (k + 1) % 3, (k + 2) % 3));
        const V3 cp[4][3] = {{parent.p[0], m[0], m[2]}, {m[0], parent.p[1], m[1]}, {m[2], m[1], parent.p[2]}, {m[0], m[1], m[2]}};
        const double cd[4][3] = {{parent.d[0], md[0], md[2]}, {md[0], parent.d[1], md[1]}, {md[2], md[1], parent.d[2]}, {md[0], md[1], md[2]}};
        const uint32_t cs[4][3] = {{parent.slot[0], ms[0], ms[2]}, {ms[0], parent.slot[1], ms[1]}, {ms[2], ms[1], parent.slot[2]}, {ms[0], ms[1], ms[2]}};
        // A child's corner k that is the parent's corner j keeps j's hinted bit.
        const uint8_t ch[4] = {uint8_t(parent.hinted & 1), uint8_t(parent.hinted & 2), uint8_t(parent.hinted & 4), 0};
        for (int c = 0; c < 4; ++c) {
            Piece child;
            for (int k = 0; k < 3; ++k) child.p[k] = cp[c][k], child.d[k] = cd[c][k], child.slot[k] = cs[c][k];
            child.hinted = ch[c];
            child.side = parent.side;
            child.depth = uint8_t(parent.depth + 1);
            child.measured = 0;
            uint32_t at = top.piece;
            if (c > 0) {
                at = uint32_t(pieces.size());
                pieces.push_back(child);
            } else {
                pieces[at] = child;
            }
            // A piece of the parent is within the parent's bound.
            heap.push_back({std::min(cheapBound(child), top.bound), next_id++, at});
            std::push_heap(heap.begin(), heap.end(), less);
        }
    }
    return seen;
}

// Distance of every welded vertex of A (on its surface, not shared with B) to B, and the
// triangle of B nearest it (kNone where not measured).
std::vector<double> vertexDistances(const Mesh& a, const Bvh& b, const std::vector<uint8_t>& shared, std::vector<uint32_t>& slots) {
    std::vector<double> d(a.verts.size() / 3, 0.0);
    slots.assign(d.size(), kNone);
    if (b.nodes.empty()) return d;
    std::vector<uint8_t> on_surface = surfaceVertices(a);
    forChunks(d.size(), 2048, [&](size_t, size_t begin, size_t end) {
        uint32_t hint = kNone;  // vertices come in the input's (spatially coherent) order
        for (size_t i = begin; i < end; ++i) {
            if (shared[i] || !on_surface[i]) continue;
            d[i] = distanceTo(b, a.vert(uint32_t(i)), &slots[i], hint);
            hint = slots[i];
        }
    });
    return d;
}

}  // namespace

std::vector<double> measureLevelErrors(const MeshView& original, const MeshView* levels, size_t level_count) {
    return levelDistances(original, levels, level_count, true);
}

std::vector<double> measureVertexDistances(const MeshView& original, const MeshView* levels, size_t level_count) {
    return levelDistances(original, levels, level_count, false);
}

// The original's side of boundLevelErrors, prepared once for every level.
struct LevelErrorBound::State {
    Original original;
    double tolerance = 0.1, floor = 0;
};

LevelErrorBound::LevelErrorBound(const MeshView& original, double tolerance, double floor) : state_(new State) {
    state_->tolerance = tolerance;
    state_->floor = floor;
    prepareOriginal(original, state_->original);
}

LevelErrorBound::~LevelErrorBound() = default;

double LevelErrorBound::operator()(const MeshView& l, double reject_above, Info* info, double tolerance) const {
    const State& st = *state_;
    Info ignored;
    if (!info) info = &ignored;
    *info = Info{};
    const Mesh& a = st.original.mesh;
    const Bvh& original_bvh = st.original.bvh;
    std::vector<uint32_t> level_weld;
    Mesh b = prepareMesh(l, &level_weld);
    LevelMatch m = matchLevel(st.original, l, b, level_weld);
    Bvh level_bvh = buildBvh(b);
    if (level_bvh.nodes.empty()) return a.tris.empty() ? 0.0 : std::numeric_limits<double>::infinity();
    if (original_bvh.nodes.empty()) return b.tris.empty() ? 0.0 : std::numeric_limits<double>::infinity();
    std::vector<uint32_t> a_slot, b_slot;
    std::vector<double> a_d = vertexDistances(a, level_bvh, m.a_shared, a_slot);
    std::vector<double> b_d = vertexDistances(b, original_bvh, m.b_shared, b_slot);
    double lower = 0;
    for (double d : a_d) lower = std::max(lower, d);
    for (double d : b_d) lower = std::max(lower, d);
    info->lower = lower;
    if (lower > reject_above) {
        info->bounded = false;
        return lower;
    }
    // Hints at the shared vertices: a triangle of the other surface that uses the same vertex.
    std::vector<uint32_t> level_slot = vertexSlots(b, level_bvh);
    std::vector<uint32_t> a_hint(a.verts.size() / 3, kNone), b_hint(b.verts.size() / 3, kNone);
    for (size_t v = 0; v < m.b_to_a.size(); ++v)
        if (m.b_to_a[v] != kNone) {
            a_hint[m.b_to_a[v]] = level_slot[v];
            b_hint[v] = st.original.vertex_slot[m.b_to_a[v]];
        }
    const BoundSide sides[2] = {{&a, &level_bvh, &a_d, &a_slot, &m.a_face, &a_hint},
                                {&b, &original_bvh, &b_d, &b_slot, &m.b_face, &b_hint}};
    return std::max(lower, boundBoth(sides, lower, tolerance >= 0 ? tolerance : st.tolerance, st.floor, reject_above, info));
}

std::vector<double> boundLevelErrors(const MeshView& original, const MeshView* levels, size_t level_count, double tolerance,
                                     double floor) {
    std::vector<double> out(level_count, 0.0);
    if (level_count == 0) return out;
    LevelErrorBound bound(original, tolerance, floor);
    for (size_t k = 0; k < level_count; ++k) out[k] = bound(levels[k]);
    return out;
}

SurfaceDeviation compareSurfaces(const MeshView& original, const MeshView& simplified, const MetricOptions& options) {
    Mesh a = prepareMesh(original), b = prepareMesh(simplified);
    double wanted = options.samples_per_face * double(std::max(a.face_count, b.face_count));
    size_t target = std::max(options.min_samples, wanted > 0 ? size_t(std::min(wanted, double(kMaxSamples))) : size_t(0));
    target = std::min(target, kMaxSamples);

    SurfaceDeviation out;
    out.forward = oneSided(a, b, buildBvh(b), target, options.seed);
    out.backward = oneSided(b, a, buildBvh(a), target, mix64(options.seed + 1));
    out.bbox_diagonal = bboxDiagonal(a);
    out.hausdorff = std::max(out.forward.hausdorff, out.backward.hausdorff);
    out.mean = std::max(out.forward.mean, out.backward.mean);
    out.rms = std::max(out.forward.rms, out.backward.rms);
    out.mean_normal_deviation = 0.5 * (out.forward.mean_normal_deviation + out.backward.mean_normal_deviation);
    out.mean_shading_deviation = 0.5 * (out.forward.mean_shading_deviation + out.backward.mean_shading_deviation);
    if (out.bbox_diagonal > 0) {
        out.hausdorff_pct = 100.0 * out.hausdorff / out.bbox_diagonal;
        out.mean_pct = 100.0 * out.mean / out.bbox_diagonal;
        out.rms_pct = 100.0 * out.rms / out.bbox_diagonal;
    }
    return out;
}

}  // namespace gltflod
