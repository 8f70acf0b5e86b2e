// Nearest-face queries for the simplifier's surface-orientation rule (face_bvh.h).
#include "face_bvh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace gltflod {
namespace {

constexpr uint32_t kLeaf = 4;  // faces per leaf at most

inline float dot3(const float* a, const float* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

inline float boxBoxDistance2(const float alo[3], const float ahi[3], const float blo[3], const float bhi[3]) {
    float d2 = 0;
    for (int a = 0; a < 3; ++a) {
        float d = blo[a] > ahi[a] ? blo[a] - ahi[a] : alo[a] > bhi[a] ? alo[a] - bhi[a] : 0.0f;
        d2 += d * d;
    }
    return d2;
}

inline float boxDistance2(const FaceBvh::Node& n, const float p[3]) {
    float d2 = 0;
    for (int a = 0; a < 3; ++a) {
        float d = p[a] < n.lo[a] ? n.lo[a] - p[a] : p[a] > n.hi[a] ? p[a] - n.hi[a] : 0.0f;
        d2 += d * d;
    }
    return d2;
}

}  // namespace

// Each branch returns |p - closest point|, the closest point summed as o + u v + x w in that
// order: the simplifier's guard distances depend on these exact bits.
float pointTriangleDistance(const float p[3], const float a[3], const float b[3], const float c[3]) {
    float ab[3], ac[3], ap[3];
    for (int k = 0; k < 3; ++k) ab[k] = b[k] - a[k], ac[k] = c[k] - a[k], ap[k] = p[k] - a[k];
    // |p - (o + u v + w x)| with the closest point o + u v + w x.
    auto from = [p](const float* o, const float* u, float v, const float* x, float w) {
        float d[3];
        for (int k = 0; k < 3; ++k) d[k] = p[k] - (o[k] + u[k] * v + x[k] * w);
        return std::sqrt(dot3(d, d));
    };
    auto to = [p](const float* o) {
        float d[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]};
        return std::sqrt(dot3(d, d));
    };
    float d1 = dot3(ab, ap), d2 = dot3(ac, ap);
    if (d1 <= 0 && d2 <= 0) return to(a);
    float bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]};
    float d3 = dot3(ab, bp), d4 = dot3(ac, bp);
    if (d3 >= 0 && d4 <= d3) return to(b);
    float vc = d1 * d4 - d3 * d2;
    const float zero[3] = {0, 0, 0};
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return from(a, ab, d1 / (d1 - d3), zero, 0);
    float cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
    float d5 = dot3(ab, cp), d6 = dot3(ac, cp);
    if (d6 >= 0 && d5 <= d6) return to(c);
    float vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return from(a, ac, d2 / (d2 - d6), zero, 0);
    float va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        float bc[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
        return from(b, bc, (d4 - d3) / ((d4 - d3) + (d5 - d6)), zero, 0);
    }
    float denom = 1.0f / (va + vb + vc);
    return from(a, ab, vb * denom, ac, vc * denom);
}

FaceBvh buildFaceBvh(const uint32_t* indices, size_t face_count, const float* positions, size_t stride,
                     size_t* scratch_bytes, uint8_t* on_face) {
    FaceBvh bvh;
    // The build holds only the kept faces' ids and centroids (16 bytes a face): corners are read
    // from `positions` when needed, and the tree's own arrays are written once, at the end.
    auto corners = [&](uint32_t f, float c[9]) {
        for (int k = 0; k < 3; ++k)
            memcpy(c + 3 * k, reinterpret_cast<const char*>(positions) + size_t(indices[3 * size_t(f) + k]) * stride, 12);
    };
    // The unit normal of corners c; false for a face of no area (or an overflowing one).
    auto unitNormal = [](const float c[9], float out[3]) {
        float e1[3] = {c[3] - c[0], c[4] - c[1], c[5] - c[2]}, e2[3] = {c[6] - c[0], c[7] - c[1], c[8] - c[2]};
        float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
        float len = std::sqrt(dot3(n, n));
        if (!(len > 0) || !std::isfinite(len)) return false;
        for (int a = 0; a < 3; ++a) out[a] = n[a] / len;
        return true;
    };
    std::vector<uint32_t> source;  // per kept face: its index among the input's
    std::vector<float> centroids;
    for (size_t f = 0; f < face_count; ++f) {
        float c[9], n[3];
        corners(uint32_t(f), c);
        if (!unitNormal(c, n)) continue;
        source.push_back(uint32_t(f));
        if (on_face)
            for (int k = 0; k < 3; ++k) on_face[indices[3 * f + k]] = 1;
        for (int a = 0; a < 3; ++a) centroids.push_back((c[a] + c[3 + a] + c[6 + a]) * (1.0f / 3.0f));
    }
    uint32_t n = uint32_t(source.size());
    if (n == 0) return bvh;
    std::vector<uint32_t> order(n);
    for (uint32_t f = 0; f < n; ++f) order[f] = f;
    bvh.nodes.reserve(2 * (n / kLeaf) + 2);
    bvh.nodes.push_back({{0, 0, 0}, {0, 0, 0}, 0, n, {0, 0, 0}, {0, 0, 0}});
    std::vector<uint32_t> stack{0};
    while (!stack.empty()) {
        uint32_t id = stack.back();
        stack.pop_back();
        uint32_t first = bvh.nodes[id].first, count = bvh.nodes[id].count;
        float lo[3], hi[3], clo[3], chi[3];
        for (int a = 0; a < 3; ++a) lo[a] = clo[a] = std::numeric_limits<float>::infinity(), hi[a] = chi[a] = -lo[a];
        for (uint32_t i = first; i < first + count; ++i) {
            uint32_t f = order[i];
            float c[9];
            corners(source[f], c);
            for (int a = 0; a < 3; ++a) {
                for (int k = 0; k < 3; ++k) {
                    lo[a] = std::min(lo[a], c[3 * k + a]);
                    hi[a] = std::max(hi[a], c[3 * k + a]);
                }
                clo[a] = std::min(clo[a], centroids[3 * f + a]);
                chi[a] = std::max(chi[a], centroids[3 * f + a]);
            }
        }
        memcpy(bvh.nodes[id].lo, lo, sizeof lo);
        memcpy(bvh.nodes[id].hi, hi, sizeof hi);
        if (count <= kLeaf) continue;
        int axis = 0;
        for (int a = 1; a < 3; ++a)
            if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
        uint32_t mid = first + count / 2;
        std::nth_element(order.begin() + first, order.begin() + mid, order.begin() + first + count,
                         [&](uint32_t x, uint32_t y) {
                             float kx = centroids[3 * x + axis], ky = centroids[3 * y + axis];
                             return kx < ky || (kx == ky && x < y);
                         });
        uint32_t child = uint32_t(bvh.nodes.size());
        bvh.nodes[id].first = child;
        bvh.nodes[id].count = 0;
        bvh.nodes.push_back({{0, 0, 0}, {0, 0, 0}, first, mid - first, {0, 0, 0}, {0, 0, 0}});
        bvh.nodes.push_back({{0, 0, 0}, {0, 0, 0}, mid, first + count - mid, {0, 0, 0}, {0, 0, 0}});
        stack.push_back(child);
        stack.push_back(child + 1);
    }
    if (scratch_bytes)
        *scratch_bytes = (source.capacity() + order.capacity() + stack.capacity()) * 4 + centroids.capacity() * 4;
    std::vector<float>().swap(centroids);
    bvh.corners.resize(size_t(n) * 9);
    bvh.normals.resize(size_t(n) * 3);
    for (uint32_t i = 0; i < n; ++i) {
        float* c = &bvh.corners[9 * size_t(i)];
        corners(source[order[i]], c);
        unitNormal(c, &bvh.normals[3 * size_t(i)]);
        for (float v : {c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8]}) bvh.scale = std::max(bvh.scale, std::fabs(v));
    }
    // Normal bounds from the leaves up: a node's children come after it in `nodes`. Rounding
    // each child's bounds outward and then taking their union gives the same steps as rounding
    // the union (floor and ceil are monotonic).
    for (size_t id = bvh.nodes.size(); id-- > 0;) {
        FaceBvh::Node& node = bvh.nodes[id];
        if (node.count == 0) {
            const FaceBvh::Node &l = bvh.nodes[node.first], &r = bvh.nodes[node.first + 1];
            for (int a = 0; a < 3; ++a) node.nlo[a] = std::min(l.nlo[a], r.nlo[a]), node.nhi[a] = std::max(l.nhi[a], r.nhi[a]);
            continue;
        }
        float nlo[3], nhi[3];
        for (int a = 0; a < 3; ++a) nlo[a] = std::numeric_limits<float>::infinity(), nhi[a] = -nlo[a];
        for (uint32_t f = node.first; f < node.first + node.count; ++f)
            for (int a = 0; a < 3; ++a) {
                nlo[a] = std::min(nlo[a], bvh.normals[3 * size_t(f) + a]);
                nhi[a] = std::max(nhi[a], bvh.normals[3 * size_t(f) + a]);
            }
        for (int a = 0; a < 3; ++a) {
            node.nlo[a] = int8_t(std::max(-127.0f, std::floor(nlo[a] * 127.0f) - 1.0f));
            node.nhi[a] = int8_t(std::min(127.0f, std::ceil(nhi[a] * 127.0f) + 1.0f));
        }
    }
    return bvh;
}

float nearestFaceAlignment(const FaceBvh& bvh, const float p[3], const float n[3], float tol, FaceQuery& q) {
    if (bvh.nodes.empty()) return 1.0f;
    auto distance = [&](uint32_t f) {
        const float* c = &bvh.corners[9 * size_t(f)];
        q.distances++;
        return pointTriangleDistance(p, c, c + 3, c + 6);
    };
    // Any face's distance bounds the nearest one's from above: the last query's nearest face is
    // usually this one's too, or next to it.
    uint32_t count = uint32_t(bvh.normals.size() / 3);
    float dmin = q.last < count ? distance(q.last) : std::numeric_limits<float>::infinity();
    // Every face within tol of the running minimum; those within tol of the final one are among
    // them whatever the order of the visit, and decide.
    q.near.clear();
    // A node's box distance goes on the stack with it: the pop compares it with the reach, which
    // can only have shrunk since the push. The tree splits at the median, so its depth is at most
    // log2 of the face count, and a visit holds at most one entry per level plus one.
    struct Entry {
        uint32_t node;
        float d2;  // squared distance from the query point to the node's box
    };
    Entry stack[64];
    int top = 0;
    stack[top++] = {0, boxDistance2(bvh.nodes[0], p)};
    // The distance to a face's plane bounds the distance to the face from below and costs one dot
    // product. The margin covers the rounding of both distances (a few ulps of the coordinates), so
    // a face the plane test skips is one the exact distance would have skipped too.
    float scale = std::max({bvh.scale, std::fabs(p[0]), std::fabs(p[1]), std::fabs(p[2])});
    const float margin = 64 * std::numeric_limits<float>::epsilon() * scale;
    while (top > 0) {
        Entry e = stack[--top];
        float reach = dmin + tol;
        if (e.d2 > reach * reach) continue;
        const FaceBvh::Node& node = bvh.nodes[e.node];
        if (node.count == 0) {
            float dl = boxDistance2(bvh.nodes[node.first], p), dr = boxDistance2(bvh.nodes[node.first + 1], p);
            // The nearer child is popped first.
            bool left_first = dl <= dr;
            float r2 = reach * reach;
            uint32_t nearer = left_first ? node.first : node.first + 1, farther = left_first ? node.first + 1 : node.first;
            float d_near = left_first ? dl : dr, d_far = left_first ? dr : dl;
            if (d_far <= r2) stack[top++] = {farther, d_far};
            if (d_near <= r2) stack[top++] = {nearer, d_near};
            continue;
        }
        for (uint32_t f = node.first; f < node.first + node.count; ++f) {
            const float* c = &bvh.corners[9 * size_t(f)];
            const float* fn = &bvh.normals[3 * size_t(f)];
            float ap[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
            if (std::fabs(dot3(ap, fn)) > dmin + tol + margin) continue;
            float d = distance(f);
            if (d > dmin + tol) continue;
            dmin = std::min(dmin, d);
            q.near.push_back({d, dot3(n, fn), f});
        }
    }
    float best_cos = -2.0f, nearest = std::numeric_limits<float>::infinity();
    uint32_t best_face = ~0u, nearest_face = ~0u;
    for (const FaceQuery::Candidate& c : q.near) {
        if (c.d > dmin + tol) continue;
        if (c.cos > best_cos || (c.cos == best_cos && c.face < best_face)) best_cos = c.cos, best_face = c.face;
        if (c.d < nearest || (c.d == nearest && c.face < nearest_face)) nearest = c.d, nearest_face = c.face;
    }
    q.last = nearest_face;
    return best_cos;
}

bool facingAwayWithin(const FaceBvh& bvh, const float lo[3], const float hi[3], const float n[3], float reach) {
    if (bvh.nodes.empty()) return false;
    const float r2 = reach * reach;
    uint32_t stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
        const FaceBvh::Node& node = bvh.nodes[stack[--top]];
        if (boxBoxDistance2(node.lo, node.hi, lo, hi) > r2) continue;
        // The least dot product of n with a normal in the node's component bounds; the bounds'
        // extra step (1/127 a component) covers the rounding of a face's own dot3.
        float least = 0;
        for (int a = 0; a < 3; ++a) least += std::min(n[a] * node.nlo[a], n[a] * node.nhi[a]) * (1.0f / 127.0f);
        if (least > 0) continue;
        if (node.count == 0) {
            stack[top++] = node.first;
            stack[top++] = node.first + 1;
            continue;
        }
        for (uint32_t f = node.first; f < node.first + node.count; ++f) {
            if (!(dot3(n, &bvh.normals[3 * size_t(f)]) < 0)) continue;
            const float* c = &bvh.corners[9 * size_t(f)];
            float flo[3], fhi[3];
            for (int a = 0; a < 3; ++a) {
                flo[a] = std::min(c[a], std::min(c[3 + a], c[6 + a]));
                fhi[a] = std::max(c[a], std::max(c[3 + a], c[6 + a]));
            }
            if (boxBoxDistance2(flo, fhi, lo, hi) <= r2) return true;
        }
    }
    return false;
}

}  // namespace gltflod
