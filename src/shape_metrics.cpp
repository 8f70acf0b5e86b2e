// Shape metrics of a simplified level against its original (issue 18): folded area and cracks.
// gltflod.h states the contracts; docs/METRICS.md repeats the definitions.
//
// Folded area
//   Every non-zero-area face of the level is cut into s x s similar sub-triangles (s =
//   FoldOptions::subdivisions); the centroid of each is one sample carrying area / s^2. For each
//   sample p, u = the non-zero-area face of the original nearest to p (exact Euclidean distance to
//   the triangle; faces within 16 float steps of the original's largest |coordinate| (16 x
//   FLT_EPSILON x it; at least 1e-9 x its bounding-box diagonal) of the nearest count as
//   equally near, and among them the one whose unit normal is closest to the level face's wins, so
//   that coincident back-to-back faces of the input are no fold). The sample is folded when
//   dot(n_level, n_u) < 0. folded_area = sum of the folded samples' areas.
//
// New border edges
//   Positions are welded bit-identically (after -0 -> +0) over both meshes together; a triangle
//   with an index out of range, a non-finite coordinate or two corners at one welded vertex is
//   left out. An edge (unordered pair of welded vertices) with one face is a border edge, with
//   more than two a non-manifold edge.
#include "gltflod.h"
#include "sub_triangles.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

namespace gltflod {
namespace {

struct D3 {
    double x, y, z;
};
inline D3 operator+(D3 a, D3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline D3 operator-(D3 a, D3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline D3 operator*(D3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline D3 cross(D3 a, D3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// Reads the valid triangles of a view (indices in range, finite coordinates) as corner positions.
struct Triangles {
    std::vector<D3> corners;  // 3 per triangle
    size_t count() const { return corners.size() / 3; }
};

bool readPosition(const MeshView& v, uint32_t i, D3& out) {
    if (i >= v.vertex_count) return false;
    float p[3];
    size_t stride = v.positions_stride ? v.positions_stride : 12;
    memcpy(p, reinterpret_cast<const unsigned char*>(v.positions) + size_t(i) * stride, 12);
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) return false;
    out = {p[0], p[1], p[2]};
    return true;
}

Triangles readTriangles(const MeshView& v) {
    Triangles t;
    if (!v.positions || !v.indices) return t;
    t.corners.reserve(v.index_count / 3 * 3);
    for (size_t f = 0; f + 3 <= v.index_count; f += 3) {
        D3 c[3];
        if (!readPosition(v, v.indices[f], c[0]) || !readPosition(v, v.indices[f + 1], c[1]) ||
            !readPosition(v, v.indices[f + 2], c[2]))
            continue;
        t.corners.insert(t.corners.end(), c, c + 3);
    }
    return t;
}

// Closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5: Voronoi
// regions of the vertices, then the edges, then the face).
D3 closestPoint(D3 p, D3 a, D3 b, D3 c) {
    D3 ab = b - a, ac = c - a, ap = p - a;
    double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    D3 bp = p - b;
    double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
    D3 cp = p - c;
    double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

// A bounding volume hierarchy over the original's non-zero-area faces: median splits on the
// longest axis of the centroids' box, leaves of at most kLeaf faces, children stored together.
constexpr uint32_t kLeaf = 4;

struct Bvh {
    struct Node {
        double lo[3], hi[3];
        uint32_t first = 0, count = 0;  // leaf: faces[first, first + count); inner: count = 0
        uint32_t child = 0;             // inner: children child, child + 1
    };
    std::vector<Node> nodes;
    std::vector<uint32_t> faces;  // face ids in leaf order
    std::vector<D3> corners;      // 3 per face id
    std::vector<D3> normals;      // unit, per face id
    double scale = 0;             // the largest |coordinate| of a corner: the size of rounding errors
};

Bvh buildBvh(const Triangles& tris) {
    Bvh bvh;
    for (size_t f = 0; f < tris.count(); ++f) {
        const D3* c = &tris.corners[3 * f];
        D3 n = cross(c[1] - c[0], c[2] - c[0]);
        double len = std::sqrt(dot(n, n));
        if (!(len > 0) || !std::isfinite(len)) continue;
        bvh.corners.insert(bvh.corners.end(), c, c + 3);
        bvh.normals.push_back(n * (1.0 / len));
        for (int k = 0; k < 3; ++k)
            bvh.scale = std::max({bvh.scale, std::fabs(c[k].x), std::fabs(c[k].y), std::fabs(c[k].z)});
    }
    uint32_t n = uint32_t(bvh.normals.size());
    if (n == 0) return bvh;
    std::vector<D3> centroid(n);
    for (uint32_t f = 0; f < n; ++f)
        centroid[f] = (bvh.corners[3 * f] + bvh.corners[3 * f + 1] + bvh.corners[3 * f + 2]) * (1.0 / 3.0);
    bvh.faces.resize(n);
    for (uint32_t f = 0; f < n; ++f) bvh.faces[f] = f;
    bvh.nodes.reserve(2 * (n / kLeaf + 1));
    bvh.nodes.push_back({});
    bvh.nodes[0].first = 0;
    bvh.nodes[0].count = n;
    std::vector<uint32_t> stack{0};
    while (!stack.empty()) {
        uint32_t id = stack.back();
        stack.pop_back();
        uint32_t first = bvh.nodes[id].first, count = bvh.nodes[id].count;
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        double clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (uint32_t i = first; i < first + count; ++i) {
            uint32_t f = bvh.faces[i];
            for (int k = 0; k < 3; ++k) {
                const D3& p = bvh.corners[3 * f + k];
                double v[3] = {p.x, p.y, p.z};
                for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
            }
            double c[3] = {centroid[f].x, centroid[f].y, centroid[f].z};
            for (int a = 0; a < 3; ++a) clo[a] = std::min(clo[a], c[a]), chi[a] = std::max(chi[a], c[a]);
        }
        Bvh::Node& node = bvh.nodes[id];
        memcpy(node.lo, lo, sizeof lo);
        memcpy(node.hi, hi, sizeof hi);
        if (count <= kLeaf) continue;
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
        uint32_t mid = first + count / 2;
        auto key = [&](uint32_t f) { return axis == 0 ? centroid[f].x : axis == 1 ? centroid[f].y : centroid[f].z; };
        std::nth_element(bvh.faces.begin() + first, bvh.faces.begin() + mid, bvh.faces.begin() + first + count,
                         [&](uint32_t x, uint32_t y) { return key(x) < key(y) || (key(x) == key(y) && x < y); });
        uint32_t child = uint32_t(bvh.nodes.size());
        bvh.nodes[id].child = child;
        bvh.nodes[id].count = 0;
        Bvh::Node left, right;
        left.first = first, left.count = mid - first;
        right.first = mid, right.count = first + count - mid;
        bvh.nodes.push_back(left);
        bvh.nodes.push_back(right);
        stack.push_back(child);
        stack.push_back(child + 1);
    }
    return bvh;
}

double boxDistance2(const Bvh::Node& n, D3 p) {
    double v[3] = {p.x, p.y, p.z}, d2 = 0;
    for (int a = 0; a < 3; ++a) {
        double d = v[a] < n.lo[a] ? n.lo[a] - v[a] : v[a] > n.hi[a] ? v[a] - n.hi[a] : 0;
        d2 += d * d;
    }
    return d2;
}

// Scratch of nearestFace: the faces found near the current minimum.
struct NearScratch {
    std::vector<std::pair<double, uint32_t>> close;  // (distance, face)
};

// The face of the BVH nearest to p; among faces within tol of the nearest distance, the one whose
// normal is closest to `normal` (then the lower face id). UINT32_MAX when the BVH is empty.
// hint (a face id, or UINT32_MAX) only tightens pruning: its distance bounds the nearest one from
// above, every face within tol of the nearest is still visited, and the choice among them is made
// once the nearest distance is known, so the answer does not depend on the hint or on the order
// of the traversal. Neighbouring samples share their nearest face: the last answer is a good hint.
// The traversal is face_bvh.cpp's nearestFaceAlignment in double (see there for the stack and
// the plane test).
uint32_t nearestFace(const Bvh& bvh, D3 p, D3 normal, double tol, uint32_t hint, NearScratch& scratch) {
    if (bvh.nodes.empty()) return UINT32_MAX;
    auto distance = [&](uint32_t f) {
        D3 q = closestPoint(p, bvh.corners[3 * f], bvh.corners[3 * f + 1], bvh.corners[3 * f + 2]);
        return std::sqrt(dot(p - q, p - q));
    };
    double dmin = hint != UINT32_MAX ? distance(hint) : INFINITY;
    std::vector<std::pair<double, uint32_t>>& close = scratch.close;
    close.clear();
    struct Entry {
        uint32_t node;
        double d2;
    };
    Entry stack[64];  // median splits: depth at most log2 of the face count
    int top = 0;
    stack[top++] = {0, boxDistance2(bvh.nodes[0], p)};
    double scale = std::max({bvh.scale, std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
    const double margin = 64 * std::numeric_limits<double>::epsilon() * scale;
    while (top > 0) {
        Entry e = stack[--top];
        double reach = dmin + tol;
        if (e.d2 > reach * reach) continue;
        const Bvh::Node& node = bvh.nodes[e.node];
        if (node.count == 0) {
            double dl = boxDistance2(bvh.nodes[node.child], p), dr = boxDistance2(bvh.nodes[node.child + 1], p);
            double r2 = reach * reach;
            // The nearer child is popped first.
            bool left_first = dl <= dr;
            uint32_t nearer = left_first ? node.child : node.child + 1, farther = left_first ? node.child + 1 : node.child;
            double d_near = left_first ? dl : dr, d_far = left_first ? dr : dl;
            if (d_far <= r2) stack[top++] = {farther, d_far};
            if (d_near <= r2) stack[top++] = {nearer, d_near};
            continue;
        }
        for (uint32_t i = node.first; i < node.first + node.count; ++i) {
            uint32_t f = bvh.faces[i];
            if (std::fabs(dot(bvh.normals[f], p - bvh.corners[3 * f])) > dmin + tol + margin) continue;
            double d = distance(f);
            dmin = std::min(dmin, d);
            if (d <= dmin + tol) close.push_back({d, f});
        }
    }
    uint32_t best = UINT32_MAX;
    double best_cos = -INFINITY;
    for (const auto& [d, f] : close) {
        if (d > dmin + tol) continue;
        double c = dot(normal, bvh.normals[f]);
        if (c > best_cos || (c == best_cos && f < best)) best = f, best_cos = c;
    }
    return best;
}

double diagonalOf(const Triangles& t) {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (const D3& p : t.corners) {
        double v[3] = {p.x, p.y, p.z};
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], v[a]), hi[a] = std::max(hi[a], v[a]);
    }
    if (t.corners.empty()) return 0;
    D3 d{hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
    return std::sqrt(dot(d, d));
}

// ---- edges

struct WeldedEdges {
    std::vector<uint64_t> borders;      // sorted (lo << 32 | hi) welded ids, one face
    std::vector<uint64_t> nonmanifold;  // sorted, more than two faces
};

uint32_t canonicalBits(float f) {
    f += 0.0f;  // -0 -> +0
    uint32_t u;
    memcpy(&u, &f, 4);
    return u;
}

// Welded ids of the vertices of both views in one space: ids[0] for a's vertices, ids[1] for b's
// (UINT32_MAX for a vertex with a non-finite coordinate).
void weldTogether(const MeshView* views[2], std::vector<uint32_t> ids[2]) {
    struct Key {
        uint32_t bits[3];
        uint32_t view, vertex;
    };
    std::vector<Key> keys;
    for (int s = 0; s < 2; ++s) {
        const MeshView& v = *views[s];
        ids[s].assign(v.positions ? v.vertex_count : 0, UINT32_MAX);
        for (uint32_t i = 0; i < ids[s].size(); ++i) {
            D3 p;
            if (!readPosition(v, i, p)) continue;
            keys.push_back({{canonicalBits(float(p.x)), canonicalBits(float(p.y)), canonicalBits(float(p.z))}, uint32_t(s), i});
        }
    }
    std::sort(keys.begin(), keys.end(), [](const Key& x, const Key& y) {
        return std::lexicographical_compare(x.bits, x.bits + 3, y.bits, y.bits + 3);
    });
    uint32_t next = 0;
    for (size_t k = 0; k < keys.size(); ++k) {
        if (k > 0 && !std::equal(keys[k].bits, keys[k].bits + 3, keys[k - 1].bits)) ++next;
        ids[keys[k].view][keys[k].vertex] = next;
    }
}

WeldedEdges weldedEdges(const MeshView& v, const std::vector<uint32_t>& ids, uint32_t* faces_out) {
    std::vector<uint64_t> edges;
    uint32_t faces = 0;
    if (v.indices)
        for (size_t f = 0; f + 3 <= v.index_count; f += 3) {
            uint32_t w[3];
            bool ok = true;
            for (int k = 0; k < 3 && ok; ++k) {
                uint32_t i = v.indices[f + k];
                ok = i < ids.size() && ids[i] != UINT32_MAX;
                if (ok) w[k] = ids[i];
            }
            if (!ok || w[0] == w[1] || w[1] == w[2] || w[2] == w[0]) continue;
            ++faces;
            for (int k = 0; k < 3; ++k) {
                uint32_t a = w[k], b = w[(k + 1) % 3];
                edges.push_back(uint64_t(std::min(a, b)) << 32 | std::max(a, b));
            }
        }
    std::sort(edges.begin(), edges.end());
    WeldedEdges out;
    for (size_t i = 0; i < edges.size();) {
        size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        if (j - i == 1) out.borders.push_back(edges[i]);
        else if (j - i > 2) out.nonmanifold.push_back(edges[i]);
        i = j;
    }
    *faces_out = faces;
    return out;
}

double segmentDistance2(D3 p, D3 a, D3 b) {
    D3 ab = b - a, ap = p - a;
    double len2 = dot(ab, ab);
    double t = len2 > 0 ? std::min(1.0, std::max(0.0, dot(ap, ab) / len2)) : 0;
    D3 d = ap - ab * t;
    return dot(d, d);
}

// Original border segments, each stored with its lower x first and sorted by that x, so that a
// query skips those whose x range is farther than the best distance so far.
struct SegmentIndex {
    std::vector<std::pair<D3, D3>> segs;  // first.x <= second.x, sorted by first.x
    std::vector<double> max_len;          // the largest x extent of the segments up to each index

    void build(std::vector<std::pair<D3, D3>> s) {
        for (auto& sg : s)
            if (sg.second.x < sg.first.x) std::swap(sg.first, sg.second);
        std::sort(s.begin(), s.end(), [](const std::pair<D3, D3>& p, const std::pair<D3, D3>& q) { return p.first.x < q.first.x; });
        segs = std::move(s);
        double run = 0;
        for (const auto& sg : segs) max_len.push_back(run = std::max(run, sg.second.x - sg.first.x));
    }

    double distance(D3 p) const {
        double best = INFINITY;
        if (segs.empty()) return best;
        // From the first segment starting at or right of p.x: rightwards until they start farther
        // than the best distance, leftwards until none before can reach back to within it.
        size_t mid = size_t(std::lower_bound(segs.begin(), segs.end(), p.x,
                                             [](const std::pair<D3, D3>& s, double x) { return s.first.x < x; }) -
                            segs.begin());
        for (size_t i = mid; i < segs.size(); ++i) {
            if (segs[i].first.x - p.x > std::sqrt(best)) break;
            best = std::min(best, segmentDistance2(p, segs[i].first, segs[i].second));
        }
        for (size_t i = mid; i-- > 0;) {
            // Every segment up to i ends at or before its first.x + max_len[i] <= this one's.
            if (p.x - (segs[i].first.x + max_len[i]) > std::sqrt(best)) break;
            best = std::min(best, segmentDistance2(p, segs[i].first, segs[i].second));
        }
        return std::sqrt(best);
    }
};

uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

}  // namespace

FoldedArea foldedArea(const MeshView& original, const MeshView& level, const FoldOptions& options) {
    FoldedArea r;
    Triangles orig = readTriangles(original), lev = readTriangles(level);
    for (size_t f = 0; f < orig.count(); ++f) {
        const D3* c = &orig.corners[3 * f];
        D3 n = cross(c[1] - c[0], c[2] - c[0]);
        r.original_area += 0.5 * std::sqrt(dot(n, n));
    }
    Bvh bvh = buildBvh(orig);
    // The original's coordinates are floats: two faces whose distances differ by a few float
    // steps of its largest coordinate are as near as its data can say (a doubled sheet a few
    // ulps apart is coincident), so the tie tolerance is 16 such steps, and at least 1e-9 of the
    // diagonal.
    double tol = std::max(1e-9 * diagonalOf(orig), 16.0 * double(std::numeric_limits<float>::epsilon()) * bvh.scale);
    uint32_t s = std::max<uint32_t>(1, options.subdivisions);
    double inv = 1.0 / double(s);
    NearScratch scratch;
    uint32_t hint = UINT32_MAX;
    for (size_t f = 0; f < lev.count(); ++f) {
        const D3* c = &lev.corners[3 * f];
        D3 e1 = c[1] - c[0], e2 = c[2] - c[0];
        D3 n = cross(e1, e2);
        double len = std::sqrt(dot(n, n));
        if (!(len > 0) || !std::isfinite(len)) continue;
        double area = 0.5 * len;
        D3 unit = n * (1.0 / len);
        ++r.faces;
        r.level_area += area;
        if (bvh.nodes.empty()) continue;
        uint32_t folded = 0;
        forEachSubTriangleCentroid<double>(s, [&](double u, double v) {
            D3 p = c[0] + e1 * u + e2 * v;
            uint32_t near = nearestFace(bvh, p, unit, tol, hint, scratch);
            if (near != UINT32_MAX && dot(unit, bvh.normals[near]) < 0) ++folded;
            hint = near;
        });
        if (folded) {
            ++r.folded_faces;
            r.folded_area += area * double(folded) * inv * inv;
        }
    }
    r.fraction = r.level_area > 0 ? r.folded_area / r.level_area : 0;
    r.fraction_of_original = r.original_area > 0 ? r.folded_area / r.original_area : 0;
    return r;
}

BorderEdges newBorderEdges(const MeshView& original, const MeshView& level) {
    BorderEdges r;
    const MeshView* views[2] = {&original, &level};
    std::vector<uint32_t> ids[2];
    weldTogether(views, ids);
    uint32_t faces = 0;
    WeldedEdges a = weldedEdges(original, ids[0], &faces);
    WeldedEdges b = weldedEdges(level, ids[1], &faces);
    r.original_border_edges = uint32_t(a.borders.size());
    r.level_border_edges = uint32_t(b.borders.size());
    r.original_nonmanifold_edges = uint32_t(a.nonmanifold.size());
    r.level_nonmanifold_edges = uint32_t(b.nonmanifold.size());

    // The original's border vertices and border loops (components of its border-edge graph).
    uint32_t welded = 0;
    for (int s = 0; s < 2; ++s)
        for (uint32_t id : ids[s])
            if (id != UINT32_MAX) welded = std::max(welded, id + 1);
    std::vector<uint32_t> parent(welded);
    for (uint32_t i = 0; i < welded; ++i) parent[i] = i;
    std::vector<uint8_t> on_border(welded, 0);
    for (uint64_t e : a.borders) {
        uint32_t x = uint32_t(e >> 32), y = uint32_t(e);
        on_border[x] = on_border[y] = 1;
        uint32_t rx = findRoot(parent, x), ry = findRoot(parent, y);
        if (rx != ry) parent[std::max(rx, ry)] = std::min(rx, ry);
    }
    // Welded positions, for the gaps.
    std::vector<D3> at(welded);
    for (int s = 0; s < 2; ++s)
        for (uint32_t i = 0; i < ids[s].size(); ++i)
            if (ids[s][i] != UINT32_MAX) readPosition(*views[s], i, at[ids[s][i]]);
    std::vector<std::pair<D3, D3>> border;
    for (uint64_t e : a.borders) border.push_back({at[uint32_t(e >> 32)], at[uint32_t(e)]});
    SegmentIndex index;
    index.build(std::move(border));
    for (uint64_t e : b.borders) {
        if (std::binary_search(a.borders.begin(), a.borders.end(), e)) continue;
        ++r.new_border_edges;
        uint32_t x = uint32_t(e >> 32), y = uint32_t(e);
        if (!on_border[x] || !on_border[y] || findRoot(parent, x) != findRoot(parent, y)) ++r.opened_border_edges;
        // The gap: how far the new border edge is from the original's border, at 9 points.
        double gap = 0;
        for (int k = 0; k <= 8; ++k) gap = std::max(gap, index.distance(at[x] + (at[y] - at[x]) * (k / 8.0)));
        r.max_border_gap = std::max(r.max_border_gap, gap);
    }
    for (uint64_t e : b.nonmanifold)
        r.new_nonmanifold_edges += !std::binary_search(a.nonmanifold.begin(), a.nonmanifold.end(), e);
    return r;
}

}  // namespace gltflod
