// Property checks for every level of a simplifier chain (STYLE.md 6.13).
//
//   simplifyAndCheck(mesh, targets, options)   runs gltflod::simplifyChain, checks determinism
//                                              and chain consistency, then everything below.
//   checkLodProperties(mesh, targets, levels, options, stats)   checks levels already computed.
//
// "Position" below means the welded vertex: all ids whose three position floats are
// bit-identical (-0.0 as +0.0), as the simplifier welds them. The kept input is the input without
// the triangles that repeat a position (degenerate) or copy an earlier triangle exactly (the same
// ids in the same winding: duplicate); zero-area triangles of three positions (T-junction
// slivers) and reversed copies (two-sided flaps) are kept.
// Each property is asserted for every level; a property of the form "X if the input had X"
// is only asserted when the kept input has X.
//
// Per level:
//  1. Sizes: indices.size() is 3 * triangle_count.
//  2. Vertex subset: every index is < vertex_count and is an id that some non-degenerate input
//     triangle uses (unused ids and ids used only by dropped degenerate triangles never appear),
//     and every id of level k+1 already appears in level k (collapses only remove vertices).
//  3. No degenerate faces: three distinct ids, three distinct positions, and nonzero area
//     (the cross product, in double, is not exactly zero).
//  4. Topology (welded edges):
//     - no edge with more than two faces, if the input had none;
//     - every directed edge at most once (consistent orientation), if the input was oriented;
//     - no border edge at all, if the input was closed (every edge in exactly two faces);
//     - every border edge joins two input border positions (interior vertices never become
//       border: border vertices move only along border edges);
//     - with lock_border, the border edges are exactly the input's border edges;
//     - Euler characteristic and number of connected components unchanged, if the input was a
//       closed 2-manifold (link condition: collapses preserve topology).
//  5. No flipped face. For an output face f with positions P0, P1, P2, the reference normal
//     is N(P0) + N(P1) + N(P2), where N(P) is the input surface's area-weighted normal at P: the
//     sum of the unnormalized cross products of the kept input faces at P (a face touching two
//     corners counts twice, as it weighs on both corners' normals). f's normal
//     must have a strictly positive dot product with it: f turned less than 90 degrees from the
//     input surface around its corners. This is fair: an output face that is an input face
//     passes whenever the input passes its own test, and a simplified face spanning a region
//     is compared with the whole neighbourhood of its corners, not with one input face.
//     It is strict: no tolerance and no skipping of small faces. The one exception: where the
//     input itself fails the test (an input face in the neighbourhood whose own normal has a
//     non-positive dot product with its own reference, i.e. the input is folded there, as a
//     mesh with noise larger than its edge length is), the output face is not checked and is
//     counted in CheckReport::flip_skipped.
//  6. Locked positions are present: endpoints of non-manifold input edges, non-manifold input
//     vertices (more than one fan), positions of vertex_lock ids, and with lock_border every
//     input border position.
//  7. Seams (positions with several ids among the kept input's triangles):
//     - every seam position still used keeps all its ids (each side of the seam is still there);
//     - the number of seam edges at every used position is unchanged (a seam edge is a welded
//       edge with two faces whose ids differ at an endpoint), so no seam is opened, cut or
//       ended somewhere new; at a junction of more than two it may only decrease;
//     - if across every input edge the two faces agree on the ids at both endpoints or at
//       neither, the output does too (a wedge moved to the wrong side breaks this).
// Along the chain:
//  8. triangle_count is non-increasing. Let prev be the previous level's count (the kept input
//     count for level 0). If prev <= target: the level equals the previous one (level 0: it is
//     the kept input). Else, if the level reached its target: target - 1 <= count <= target (a
//     collapse removes one or two faces). Else no legal collapse was left: the level equals the
//     end state of the run (simplifyChain with target 0), and so does every later level.
//  9. error is finite, >= 0, non-decreasing, and 0 while no collapse was made.
// 10. Stats: input_triangles, degenerate_input and duplicate_input match the input, the number
//     of non-manifold edges matches, locked_vertices covers the locked positions, and the faces
//     removed are between collapses and 2 * collapses.
// simplifyAndCheck also checks:
// 11. Determinism: a second run (without a stats pointer) gives byte-identical index buffers
//     (memcmp), equal counts and bit-identical errors.
// 12. Chain consistency: each level equals gltflod::simplify with that level's target alone
//     (the chain is one greedy run; a level is the run's state when it first reaches its target).
#pragma once

#include "meshes.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <sstream>
#include <string>
#include <unordered_map>
#include <utility>
#include <set>
#include <vector>

namespace lodtest {

// ---------------------------------------------------------------------------------------------
// Running the simplifier on a TestMesh
// ---------------------------------------------------------------------------------------------

inline std::vector<gltflod::LodLevel> runChain(const TestMesh& m, const std::vector<uint32_t>& targets,
                                               const gltflod::SimplifyOptions& options = {},
                                               gltflod::SimplifyStats* stats = nullptr) {
    return gltflod::simplifyChain(m.indices.data(), m.indices.size(), m.positions.data(), m.vertexCount(), 12,
                                  targets.data(), targets.size(), options, stats);
}

inline gltflod::LodLevel runOne(const TestMesh& m, uint32_t target, const gltflod::SimplifyOptions& options = {},
                                gltflod::SimplifyStats* stats = nullptr) {
    return gltflod::simplify(m.indices.data(), m.indices.size(), m.positions.data(), m.vertexCount(), 12, target,
                             options, stats);
}

// Targets as fractions of the input triangle count, e.g. {0.5, 0.25, 0.1, 0.01}.
inline std::vector<uint32_t> fractionTargets(const TestMesh& m, const std::vector<double>& fractions) {
    std::vector<uint32_t> t;
    for (double f : fractions) t.push_back(uint32_t(double(m.triangleCount()) * f));
    return t;
}

// A face as (a, b, c) rotated so that the smallest id comes first; orientation is kept.
inline std::array<uint32_t, 3> sortedTriple(const uint32_t* t) {
    std::array<uint32_t, 3> k = {t[0], t[1], t[2]};
    std::sort(k.begin(), k.end());
    return k;
}

inline std::array<uint32_t, 3> canonicalFace(uint32_t a, uint32_t b, uint32_t c) {
    if (b < a && b < c) return {b, c, a};
    if (c < a && c < b) return {c, a, b};
    return {a, b, c};
}

// The faces of an index buffer as a sorted list of canonical faces: equal lists mean the same
// triangles with the same orientation, in any order and any rotation.
inline std::vector<std::array<uint32_t, 3>> canonicalFaces(const std::vector<uint32_t>& indices) {
    std::vector<std::array<uint32_t, 3>> f;
    for (size_t i = 0; i + 2 < indices.size(); i += 3) f.push_back(canonicalFace(indices[i], indices[i + 1], indices[i + 2]));
    std::sort(f.begin(), f.end());
    return f;
}

inline std::vector<uint32_t> usedIds(const std::vector<uint32_t>& indices) {
    std::vector<uint32_t> u(indices);
    std::sort(u.begin(), u.end());
    u.erase(std::unique(u.begin(), u.end()), u.end());
    return u;
}

inline bool usesId(const std::vector<uint32_t>& indices, uint32_t id) {
    return std::find(indices.begin(), indices.end(), id) != indices.end();
}

inline uint64_t edgeKey(uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
}

// Collects violations of one property; one CHECK per property keeps failures readable and the
// checker fast on 100k-triangle meshes.
struct Violations {
    std::string what;
    size_t count = 0;
    std::string examples;
    explicit Violations(std::string w) : what(std::move(w)) {}
    template <class F>
    void add(F describe) {
        if (count++ < 4) examples += "\n      " + describe();
    }
    std::string report() const {
        return what + ": " + std::to_string(count) + " violation(s)" + examples + (count > 4 ? "\n      ..." : "");
    }
};
#define LODTEST_EXPECT_NONE(v) CHECK_MESSAGE((v).count == 0, (v).report())

inline std::string faceString(const std::vector<uint32_t>& idx, size_t f) {
    return "face " + std::to_string(f) + " (" + std::to_string(idx[3 * f]) + ", " + std::to_string(idx[3 * f + 1]) +
           ", " + std::to_string(idx[3 * f + 2]) + ")";
}

// ---------------------------------------------------------------------------------------------
// Topology of a face list, by welded position
// ---------------------------------------------------------------------------------------------

struct Topology {
    std::unordered_map<uint64_t, uint32_t> edge_faces;  // undirected welded edge -> face count
    size_t directed_repeats = 0;                        // directed welded edges seen again
    size_t nonmanifold_edges = 0;                       // edges with more than 2 faces
    size_t same_winding_edges = 0;                      // 2-face edges whose faces run the same way
    size_t border_edges = 0;                            // edges with 1 face
    size_t vertices = 0, faces = 0, components = 0;
    long long euler() const { return (long long)vertices - (long long)edge_faces.size() + (long long)faces; }
    uint32_t faceCount(uint32_t a, uint32_t b) const {
        auto it = edge_faces.find(edgeKey(a, b));
        return it == edge_faces.end() ? 0 : it->second;
    }
};

inline uint32_t findRoot(std::vector<uint32_t>& parent, uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
}

// faces: welded ids, 3 per face.
inline Topology analyzeTopology(const std::vector<uint32_t>& faces, size_t vertex_count) {
    Topology t;
    t.faces = faces.size() / 3;
    t.edge_faces.reserve(faces.size() * 2);
    std::vector<uint64_t> directed;
    directed.reserve(faces.size());
    std::vector<uint32_t> parent(vertex_count);
    std::iota(parent.begin(), parent.end(), 0u);
    std::vector<uint8_t> seen(vertex_count, 0);
    for (size_t f = 0; f < faces.size(); f += 3) {
        for (int k = 0; k < 3; ++k) {
            uint32_t a = faces[f + k], b = faces[f + (k + 1) % 3];
            t.edge_faces[edgeKey(a, b)]++;
            directed.push_back((uint64_t(a) << 32) | b);
            if (!seen[a]) {
                seen[a] = 1;
                t.vertices++;
            }
            uint32_t ra = findRoot(parent, a), rb = findRoot(parent, b);
            if (ra != rb) parent[ra] = rb;
        }
    }
    std::sort(directed.begin(), directed.end());
    for (size_t i = 1; i < directed.size(); ++i) t.directed_repeats += directed[i] == directed[i - 1];
    for (size_t i = 1; i < directed.size(); ++i)
        if (directed[i] == directed[i - 1] && (i < 2 || directed[i - 2] != directed[i])) {
            uint32_t a = uint32_t(directed[i] >> 32), b = uint32_t(directed[i]);
            t.same_winding_edges += t.faceCount(a, b) == 2;
        }
    for (auto& e : t.edge_faces) {
        t.nonmanifold_edges += e.second > 2;
        t.border_edges += e.second == 1;
    }
    for (uint32_t v = 0; v < vertex_count; ++v) t.components += seen[v] && findRoot(parent, v) == v;
    return t;
}

// ---------------------------------------------------------------------------------------------
// Seams: which ids a face uses at each welded vertex
// ---------------------------------------------------------------------------------------------

struct Seams {
    // welded vertex -> sorted distinct ids used there (only for positions with 2+ ids)
    std::unordered_map<uint32_t, std::vector<uint32_t>> wedges;
    std::unordered_map<uint32_t, uint32_t> degree;  // welded vertex -> number of seam edges at it
    size_t inconsistent_edges = 0;  // two-face edges whose faces agree at exactly one endpoint
    uint64_t first_inconsistent = 0;
};

// ids: the face list (original ids); weld: id -> welded id.
inline Seams analyzeSeams(const std::vector<uint32_t>& ids, const std::vector<uint32_t>& weld) {
    Seams s;
    std::vector<std::pair<uint32_t, uint32_t>> pairs;  // (welded, id)
    pairs.reserve(ids.size());
    for (uint32_t v : ids) pairs.push_back({weld[v], v});
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    for (size_t i = 0; i < pairs.size();) {
        size_t j = i;
        while (j < pairs.size() && pairs[j].first == pairs[i].first) ++j;
        if (j - i > 1) {
            auto& w = s.wedges[pairs[i].first];
            for (size_t k = i; k < j; ++k) w.push_back(pairs[k].second);
        }
        i = j;
    }
    if (s.wedges.empty()) return s;  // no position has two ids: no seam edge can exist
    struct Side {
        uint64_t key;
        uint32_t id_lo, id_hi;  // the face's ids at the endpoint with the smaller / larger welded id
    };
    std::vector<Side> sides;
    sides.reserve(ids.size());
    for (size_t f = 0; f + 2 < ids.size(); f += 3)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = ids[f + k], b = ids[f + (k + 1) % 3];
            if (weld[a] > weld[b]) std::swap(a, b);
            sides.push_back({edgeKey(weld[a], weld[b]), a, b});
        }
    std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) { return x.key < y.key; });
    for (size_t i = 0; i < sides.size();) {
        size_t j = i;
        while (j < sides.size() && sides[j].key == sides[i].key) ++j;
        if (j - i == 2) {
            bool lo = sides[i].id_lo == sides[i + 1].id_lo, hi = sides[i].id_hi == sides[i + 1].id_hi;
            if (!(lo && hi)) {
                s.degree[uint32_t(sides[i].key >> 32)]++;
                s.degree[uint32_t(sides[i].key)]++;
            }
            if (lo != hi && s.inconsistent_edges++ == 0) s.first_inconsistent = sides[i].key;
        }
        i = j;
    }
    return s;
}

// ---------------------------------------------------------------------------------------------
// The input, analysed once
// ---------------------------------------------------------------------------------------------

struct InputAnalysis {
    const TestMesh* mesh = nullptr;
    size_t vertex_count = 0;
    std::vector<uint32_t> weld;
    std::vector<uint8_t> used;  // id used by a non-degenerate input triangle
    std::vector<uint32_t> kept;  // kept triangles (ids), 3 per face, input order
    uint32_t degenerate = 0, zero_area = 0, dup_exact = 0, dup_by_ids = 0, dup_by_positions = 0;
    Topology topo;
    bool vertex_manifold = true;
    bool closed_manifold = false;
    std::vector<uint8_t> border_pos;  // welded id on a border edge
    std::vector<uint64_t> border_edges;  // sorted welded keys
    std::vector<uint8_t> nonmanifold_pos;  // endpoint of a non-manifold edge or non-manifold vertex
    size_t nonmanifold_pos_count = 0;
    Seams seams;
    std::vector<double> normal;  // 3 per kept face: unnormalized cross product
    std::vector<uint32_t> inc_offset, inc_face;  // CSR: welded id -> kept faces touching it
    std::vector<uint8_t> folded;  // kept face failing its own flip test
    size_t folded_count = 0;
    double diagonal = 0;
    std::set<std::array<uint32_t, 3>> zero_area_faces;  // welded, sorted: zero-area input slivers
};

inline std::array<double, 3> triangleCross(const TestMesh& m, uint32_t a, uint32_t b, uint32_t c) {
    auto pa = m.position(a), pb = m.position(b), pc = m.position(c);
    double u[3] = {double(pb[0]) - pa[0], double(pb[1]) - pa[1], double(pb[2]) - pa[2]};
    double w[3] = {double(pc[0]) - pa[0], double(pc[1]) - pa[1], double(pc[2]) - pa[2]};
    return {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
}

// Sum of the area-weighted input normals at the welded vertices p[0..2].
inline std::array<double, 3> referenceNormal(const InputAnalysis& in, const uint32_t p[3], std::vector<uint32_t>& stamp,
                                             uint32_t stamp_value, bool* touches_folded) {
    (void)stamp;
    (void)stamp_value;
    std::array<double, 3> r = {0, 0, 0};
    *touches_folded = false;
    for (int k = 0; k < 3; ++k)
        for (uint32_t i = in.inc_offset[p[k]]; i < in.inc_offset[p[k] + 1]; ++i) {
            uint32_t g = in.inc_face[i];
            for (int j = 0; j < 3; ++j) r[j] += in.normal[3 * g + j];
            if (!in.folded.empty() && in.folded[g]) *touches_folded = true;
        }
    return r;
}

inline InputAnalysis analyzeInput(const TestMesh& m) {
    InputAnalysis in;
    in.mesh = &m;
    in.vertex_count = m.vertexCount();
    in.weld = weldByBits(m);
    in.used.assign(in.vertex_count, 0);
    in.diagonal = bboxDiagonal(m);
    // Degenerate and duplicate triangles, in input order (the first copy is the one kept).
    std::vector<std::array<uint32_t, 3>> by_pos, by_id;
    std::vector<size_t> candidates;
    for (size_t f = 0; f + 2 < m.indices.size(); f += 3) {
        const uint32_t* t = &m.indices[f];
        if (t[0] >= in.vertex_count || t[1] >= in.vertex_count || t[2] >= in.vertex_count) continue;
        uint32_t a = in.weld[t[0]], b = in.weld[t[1]], c = in.weld[t[2]];
        if (a == b || b == c || a == c) {
            in.degenerate++;
            continue;
        }
        auto cr = triangleCross(m, t[0], t[1], t[2]);
        if (cr[0] == 0 && cr[1] == 0 && cr[2] == 0) {
            in.zero_area++;
            uint32_t wt[3] = {a, b, c};
            in.zero_area_faces.insert(sortedTriple(wt));
        }
        for (int k = 0; k < 3; ++k) in.used[t[k]] = 1;
        candidates.push_back(f);
    }
    // Find duplicates with a sort, keeping the first occurrence.
    // exact: the same ids in the same winding (any rotation), what the simplifier drops.
    auto dedup = [&](bool welded, bool exact = false) {
        std::vector<std::pair<std::array<uint32_t, 3>, size_t>> keys;
        for (size_t f : candidates) {
            std::array<uint32_t, 3> k;
            for (int j = 0; j < 3; ++j) k[j] = welded ? in.weld[m.indices[f + j]] : m.indices[f + j];
            if (exact)
                k = canonicalFace(k[0], k[1], k[2]);
            else
                std::sort(k.begin(), k.end());
            keys.push_back({k, f});
        }
        std::sort(keys.begin(), keys.end());
        std::vector<uint8_t> dup(m.indices.size() / 3 + 1, 0);
        uint32_t count = 0;
        for (size_t i = 1; i < keys.size(); ++i)
            if (keys[i].first == keys[i - 1].first) {
                dup[keys[i].second / 3] = 1;
                count++;
            }
        return std::make_pair(count, dup);
    };
    auto exact = dedup(false, true);
    auto ids = dedup(false);
    auto pos = dedup(true);
    in.dup_exact = exact.first;
    in.dup_by_ids = ids.first;
    in.dup_by_positions = pos.first;
    for (size_t f : candidates)
        if (!exact.second[f / 3]) in.kept.insert(in.kept.end(), &m.indices[f], &m.indices[f] + 3);

    std::vector<uint32_t> welded(in.kept.size());
    for (size_t i = 0; i < in.kept.size(); ++i) welded[i] = in.weld[in.kept[i]];
    in.topo = analyzeTopology(welded, in.vertex_count);

    // Border and non-manifold positions.
    in.border_pos.assign(in.vertex_count, 0);
    in.nonmanifold_pos.assign(in.vertex_count, 0);
    for (auto& e : in.topo.edge_faces) {
        uint32_t a = uint32_t(e.first >> 32), b = uint32_t(e.first);
        if (e.second == 1) {
            in.border_pos[a] = in.border_pos[b] = 1;
            in.border_edges.push_back(e.first);
        }
        if (e.second > 2) in.nonmanifold_pos[a] = in.nonmanifold_pos[b] = 1;
    }
    std::sort(in.border_edges.begin(), in.border_edges.end());

    // CSR of faces per welded vertex, and face normals.
    size_t nf = in.kept.size() / 3;
    in.inc_offset.assign(in.vertex_count + 1, 0);
    for (uint32_t w : welded) in.inc_offset[w + 1]++;
    for (size_t v = 0; v < in.vertex_count; ++v) in.inc_offset[v + 1] += in.inc_offset[v];
    in.inc_face.resize(welded.size());
    {
        std::vector<uint32_t> fill(in.inc_offset.begin(), in.inc_offset.end() - 1);
        for (size_t i = 0; i < welded.size(); ++i) in.inc_face[fill[welded[i]]++] = uint32_t(i / 3);
    }
    in.normal.resize(3 * nf);
    for (size_t f = 0; f < nf; ++f) {
        auto cr = triangleCross(m, in.kept[3 * f], in.kept[3 * f + 1], in.kept[3 * f + 2]);
        for (int j = 0; j < 3; ++j) in.normal[3 * f + j] = cr[j];
    }

    // Non-manifold vertices: the faces around a position form more than one fan when joined
    // across the edges at that position that have exactly two faces.
    for (uint32_t v = 0; v < in.vertex_count; ++v) {
        uint32_t b = in.inc_offset[v], e = in.inc_offset[v + 1];
        if (e - b < 2) continue;
        std::vector<std::pair<uint32_t, uint32_t>> spokes;  // (other vertex, local face)
        for (uint32_t i = b; i < e; ++i) {
            uint32_t f = in.inc_face[i];
            for (int k = 0; k < 3; ++k) {
                uint32_t o = welded[3 * f + k];
                if (o != v) spokes.push_back({o, i - b});
            }
        }
        std::sort(spokes.begin(), spokes.end());
        std::vector<uint32_t> parent(e - b);
        std::iota(parent.begin(), parent.end(), 0u);
        for (size_t i = 0; i + 1 < spokes.size(); ++i)
            if (spokes[i].first == spokes[i + 1].first && in.topo.faceCount(v, spokes[i].first) == 2) {
                uint32_t x = findRoot(parent, spokes[i].second), y = findRoot(parent, spokes[i + 1].second);
                if (x != y) parent[x] = y;
            }
        uint32_t fans = 0;
        for (uint32_t i = 0; i < e - b; ++i) fans += findRoot(parent, i) == i;
        if (fans > 1) {
            in.vertex_manifold = false;
            in.nonmanifold_pos[v] = 1;
        }
    }
    for (uint8_t x : in.nonmanifold_pos) in.nonmanifold_pos_count += x;
    in.closed_manifold = nf > 0 && in.topo.border_edges == 0 && in.topo.nonmanifold_edges == 0 && in.vertex_manifold;
    in.seams = analyzeSeams(in.kept, in.weld);

    // Where the input fails its own flip test, the test is not meaningful.
    in.folded.assign(nf, 0);
    std::vector<uint32_t> stamp(nf, UINT32_MAX);
    for (size_t f = 0; f < nf; ++f) {
        uint32_t p[3] = {welded[3 * f], welded[3 * f + 1], welded[3 * f + 2]};
        bool dummy;
        auto r = referenceNormal(in, p, stamp, uint32_t(f), &dummy);
        double d = r[0] * in.normal[3 * f] + r[1] * in.normal[3 * f + 1] + r[2] * in.normal[3 * f + 2];
        if (!(d > 0)) {
            in.folded[f] = 1;
            in.folded_count++;
        }
    }
    return in;
}

// What the checker saw, for tests that want to print or assert more.
struct CheckReport {
    size_t flip_checked = 0, flip_skipped = 0;
    bool stuck = false;           // some level did not reach its target
    size_t stuck_level = SIZE_MAX;
};

// ---------------------------------------------------------------------------------------------
// One level
// ---------------------------------------------------------------------------------------------

// Per face of ids (3 per face): its chart, a root face of the faces joined to it across edges
// whose two faces agree on both ids.
inline std::vector<uint32_t> chartsByIds(const std::vector<uint32_t>& ids) {
    size_t nf = ids.size() / 3;
    std::vector<uint32_t> parent(nf);
    std::iota(parent.begin(), parent.end(), 0u);
    std::vector<std::pair<uint64_t, uint32_t>> edges;  // (id pair, face)
    edges.reserve(ids.size());
    for (size_t f = 0; f < nf; ++f)
        for (int k = 0; k < 3; ++k) {
            uint32_t a = ids[3 * f + k], b = ids[3 * f + (k + 1) % 3];
            edges.push_back({edgeKey(std::min(a, b), std::max(a, b)), uint32_t(f)});
        }
    std::sort(edges.begin(), edges.end());
    for (size_t i = 1; i < edges.size(); ++i)
        if (edges[i].first == edges[i - 1].first) {
            uint32_t x = findRoot(parent, edges[i].second), y = findRoot(parent, edges[i - 1].second);
            if (x != y) parent[x] = y;
        }
    std::vector<uint32_t> out(nf);
    for (size_t f = 0; f < nf; ++f) out[f] = findRoot(parent, uint32_t(f));
    return out;
}

// user_locked: per welded position, nonzero if vertex_lock locks some id at it.
inline void checkLevel(const InputAnalysis& in, const gltflod::LodLevel& level, const gltflod::SimplifyOptions& options,
                       const std::vector<uint8_t>& user_locked, CheckReport* report) {
    const TestMesh& m = *in.mesh;
    const std::vector<uint32_t>& idx = level.indices;

    // 1. Sizes.
    REQUIRE(idx.size() % 3 == 0);
    CHECK(level.triangle_count == idx.size() / 3);

    // 2. Vertex subset.
    Violations subset("index out of range or not used by a non-degenerate input triangle");
    for (size_t i = 0; i < idx.size(); ++i)
        if (idx[i] >= in.vertex_count || !in.used[idx[i]])
            subset.add([&] { return "index " + std::to_string(i) + " = " + std::to_string(idx[i]); });
    LODTEST_EXPECT_NONE(subset);
    if (subset.count) return;  // the rest would read out of bounds

    // 3. No degenerate faces.
    Violations degen("degenerate output face (repeated id, repeated position or zero area)");
    size_t nf = idx.size() / 3;
    std::vector<uint32_t> welded(idx.size());
    for (size_t i = 0; i < idx.size(); ++i) welded[i] = in.weld[idx[i]];
    for (size_t f = 0; f < nf; ++f) {
        const uint32_t* t = &idx[3 * f];
        const uint32_t* w = &welded[3 * f];
        auto cr = triangleCross(m, t[0], t[1], t[2]);
        if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2])
            degen.add([&] { return faceString(idx, f) + ": repeated id"; });
        else if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2])
            degen.add([&] { return faceString(idx, f) + ": repeated position"; });
        else if (cr[0] == 0 && cr[1] == 0 && cr[2] == 0 && !in.zero_area_faces.count(sortedTriple(w)))
            degen.add([&] { return faceString(idx, f) + ": zero area (collinear), and not an input sliver"; });
    }
    LODTEST_EXPECT_NONE(degen);

    // 4. Topology.
    Topology topo = analyzeTopology(welded, in.vertex_count);
    if (in.topo.nonmanifold_edges == 0)
        CHECK_MESSAGE(topo.nonmanifold_edges == 0, "edge-manifold input, but " << topo.nonmanifold_edges
                                                                                << " output edges have more than 2 faces");
    if (in.topo.directed_repeats == 0)
        CHECK_MESSAGE(topo.directed_repeats == 0, "consistently oriented input, but " << topo.directed_repeats
                                                                                      << " directed output edges repeat");
    if (in.closed_manifold && nf > 0)
        CHECK_MESSAGE(topo.border_edges == 0, "closed input, but the output has " << topo.border_edges << " border edges");
    Violations new_border("output border edge with an endpoint that was not on the input border");
    std::vector<uint64_t> out_border;
    for (auto& e : topo.edge_faces)
        if (e.second == 1) {
            out_border.push_back(e.first);
            uint32_t a = uint32_t(e.first >> 32), b = uint32_t(e.first);
            if (!in.border_pos[a] || !in.border_pos[b])
                new_border.add([&] {
                    return "edge between positions " + std::to_string(a) + " and " + std::to_string(b) + " (input border: " +
                           std::to_string(int(in.border_pos[a])) + ", " + std::to_string(int(in.border_pos[b])) + ")";
                });
        }
    LODTEST_EXPECT_NONE(new_border);
    if (options.lock_border) {
        std::sort(out_border.begin(), out_border.end());
        CHECK_MESSAGE(out_border == in.border_edges, "lock_border: the output has " << out_border.size()
                                                                                    << " border edges, the input had "
                                                                                    << in.border_edges.size()
                                                                                    << " (or they differ)");
    }
    if (in.closed_manifold && nf > 0) {
        CHECK_MESSAGE(topo.euler() == in.topo.euler(), "closed 2-manifold input: Euler characteristic changed from "
                                                           << in.topo.euler() << " to " << topo.euler());
        CHECK_MESSAGE(topo.components == in.topo.components, "closed 2-manifold input: components changed from "
                                                                 << in.topo.components << " to " << topo.components);
    }

    // 5. No flipped face.
    Violations flips("output face flipped against the input surface around its corners");
    std::vector<uint32_t> stamp(in.kept.size() / 3, UINT32_MAX);
    for (size_t f = 0; f < nf; ++f) {
        uint32_t p[3] = {welded[3 * f], welded[3 * f + 1], welded[3 * f + 2]};
        bool folded = false;
        auto r = referenceNormal(in, p, stamp, uint32_t(f), &folded);
        if (folded) {
            if (report) report->flip_skipped++;
            continue;
        }
        if (report) report->flip_checked++;
        auto n = triangleCross(m, idx[3 * f], idx[3 * f + 1], idx[3 * f + 2]);
        double d = n[0] * r[0] + n[1] * r[1] + n[2] * r[2];
        if (!(d > 0))
            flips.add([&] {
                double ln = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), lr = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
                double ang = (ln > 0 && lr > 0) ? std::acos(std::max(-1.0, std::min(1.0, d / (ln * lr)))) * 180 / 3.14159265358979 : -1;
                std::ostringstream s;
                s << faceString(idx, f) << " is " << ang << " degrees from its reference normal";
                return s.str();
            });
    }
    LODTEST_EXPECT_NONE(flips);

    // 6. Locked positions are present.
    std::vector<uint8_t> present(in.vertex_count, 0);
    for (uint32_t w : welded) present[w] = 1;
    Violations locked("locked position missing from the output");
    for (uint32_t v = 0; v < in.vertex_count; ++v) {
        if (in.weld[v] != v || in.inc_offset[v] == in.inc_offset[v + 1]) continue;  // canonical, used by kept faces
        const char* why = nullptr;
        if (in.nonmanifold_pos[v]) why = "non-manifold";
        if (options.lock_border && in.border_pos[v]) why = "border with lock_border";
        if (user_locked[v]) why = "vertex_lock";
        if (why && !present[v]) {
            auto p = m.position(v);
            locked.add([&] {
                std::ostringstream s;
                s << "position " << v << " (" << p[0] << ", " << p[1] << ", " << p[2] << "): " << why;
                return s.str();
            });
        }
    }
    LODTEST_EXPECT_NONE(locked);

    // 7. Seams.
    if (!in.seams.wedges.empty()) {
        Seams out = analyzeSeams(idx, in.weld);
        // A side may go only with its whole chart: a chart (input faces joined across edges whose
        // two faces agree on both ids) none of whose faces the level keeps, as a one-triangle chart
        // between a seam vertex's seam edges that a collapse deletes. A level face is the chart's
        // when all three of its ids are (a vertex subset keeps each face within one chart). An id
        // is exempt when every chart it belongs to is gone.
        std::vector<uint32_t> chart = chartsByIds(in.kept);
        std::vector<std::vector<uint32_t>> charts_of(in.vertex_count);  // id -> its charts
        for (size_t c = 0; c < in.kept.size(); ++c) {
            std::vector<uint32_t>& list = charts_of[in.kept[c]];
            if (std::find(list.begin(), list.end(), chart[c / 3]) == list.end()) list.push_back(chart[c / 3]);
        }
        std::vector<uint8_t> id_used(in.vertex_count, 0), chart_alive(in.kept.size() / 3, 0);
        for (uint32_t v : idx) id_used[v] = 1;
        auto has = [&](uint32_t id, uint32_t ch) {
            return std::find(charts_of[id].begin(), charts_of[id].end(), ch) != charts_of[id].end();
        };
        for (size_t f = 0; f + 2 < idx.size(); f += 3)
            for (uint32_t ch : charts_of[idx[f]])
                if (has(idx[f + 1], ch) && has(idx[f + 2], ch)) chart_alive[ch] = 1;
        std::vector<uint8_t> id_alive_chart(in.vertex_count, 0);  // some chart of the id survives
        for (uint32_t v = 0; v < in.vertex_count; ++v)
            for (uint32_t ch : charts_of[v]) id_alive_chart[v] |= chart_alive[ch];
        Violations sides("seam position still used, but not with all its ids (a side of the seam is gone, its chart not)");
        for (auto& w : in.seams.wedges) {
            if (!present[w.first]) continue;
            auto it = out.wedges.find(w.first);
            std::vector<uint32_t> have = it == out.wedges.end() ? std::vector<uint32_t>() : it->second;
            std::vector<uint32_t> expected;
            for (uint32_t id : w.second)
                if (id_used[id] || id_alive_chart[id]) expected.push_back(id);
            if (expected.size() < 2) expected.clear();  // analyzeSeams lists positions with 2+ ids
            if (have != expected)
                sides.add([&] {
                    std::string s = "position " + std::to_string(w.first) + ": input ids";
                    for (uint32_t id : w.second) s += " " + std::to_string(id);
                    s += ", output ids";
                    if (have.empty()) s += " (one)";
                    for (uint32_t id : have) s += " " + std::to_string(id);
                    return s;
                });
        }
        LODTEST_EXPECT_NONE(sides);
        Violations degree("number of seam edges at a position changed (a seam was opened, cut or extended)");
        auto deg = [](const Seams& s, uint32_t v) {
            auto it = s.degree.find(v);
            return it == s.degree.end() ? 0u : it->second;
        };
        // At a junction of more than two seam edges (a pole with one wedge per face) the count may
        // only go down, as half-seam edges there merge when the ring around it is simplified.
        for (uint32_t v = 0; v < in.vertex_count; ++v)
            if (present[v] && in.weld[v] == v && deg(in.seams, v) != deg(out, v) &&
                !(deg(in.seams, v) > 2 && deg(out, v) < deg(in.seams, v)))
                degree.add([&] {
                    return "position " + std::to_string(v) + ": " + std::to_string(deg(in.seams, v)) + " seam edges in the input, " +
                           std::to_string(deg(out, v)) + " in the output";
                });
        LODTEST_EXPECT_NONE(degree);
        if (in.seams.inconsistent_edges == 0)
            CHECK_MESSAGE(out.inconsistent_edges == 0,
                          out.inconsistent_edges << " output edges have faces that agree on the ids at one endpoint "
                                                    "but not at the other (a wedge on the wrong side), e.g. positions "
                                                 << (out.first_inconsistent >> 32) << "-" << uint32_t(out.first_inconsistent));
    }
}

// ---------------------------------------------------------------------------------------------
// A whole chain
// ---------------------------------------------------------------------------------------------

inline void checkLodProperties(const TestMesh& input, const std::vector<uint32_t>& targets,
                               const std::vector<gltflod::LodLevel>& levels, const gltflod::SimplifyOptions& options = {},
                               const gltflod::SimplifyStats* stats = nullptr, CheckReport* report = nullptr) {
    INFO("mesh: " << input.name << " (" << input.triangleCount() << " triangles, " << input.vertexCount() << " vertices)");
    REQUIRE(levels.size() == targets.size());
    InputAnalysis in = analyzeInput(input);
    uint32_t kept = uint32_t(in.kept.size() / 3);
    std::vector<uint8_t> user_locked(in.vertex_count, 0);
    size_t locked_positions = 0;  // used positions that may never move
    for (uint32_t id = 0; id < in.vertex_count; ++id)
        if (options.vertex_lock && options.vertex_lock[id]) user_locked[in.weld[id]] = 1;
    for (uint32_t v = 0; v < in.vertex_count; ++v)
        if (in.weld[v] == v && in.inc_offset[v] < in.inc_offset[v + 1])
            locked_positions += in.nonmanifold_pos[v] || user_locked[v] || (options.lock_border && in.border_pos[v]);

    // 10. Stats that depend only on the input.
    if (stats) {
        CHECK(stats->input_triangles == input.triangleCount());
        CHECK(stats->degenerate_input == in.degenerate);
        CHECK(stats->duplicate_input == in.dup_exact);
        if (stats->degenerate_input == in.degenerate && stats->duplicate_input == in.dup_exact)
            CHECK(stats->nonmanifold_edges == in.topo.nonmanifold_edges + in.topo.same_winding_edges);
        // The simplifier's own count of what it kept, when its stats are plausible.
        if (stats->input_triangles == input.triangleCount() &&
            stats->degenerate_input + stats->duplicate_input <= stats->input_triangles)
            kept = stats->input_triangles - stats->degenerate_input - stats->duplicate_input;
        CHECK_MESSAGE(stats->locked_vertices >= locked_positions,
                      "at least " << locked_positions << " used positions are locked (non-manifold, vertex_lock, lock_border)");
    }

    std::vector<gltflod::LodLevel> end_state;  // simplifyChain with target 0, computed when needed
    auto endState = [&]() -> const gltflod::LodLevel& {
        if (end_state.empty()) {
            std::vector<uint32_t> zero = {0};
            end_state = runChain(input, zero, options);
        }
        return end_state[0];
    };
    uint32_t prev = kept;
    std::vector<uint32_t> prev_ids;
    for (size_t k = 0; k < levels.size(); ++k) {
        const gltflod::LodLevel& level = levels[k];
        INFO("level " << k << " (target " << targets[k] << ", got " << level.triangle_count << " triangles)");
        checkLevel(in, level, options, user_locked, report);

        // 8. Counts along the chain.
        CHECK(level.triangle_count <= prev);
        if (prev <= targets[k]) {
            if (k == 0) {
                CHECK_MESSAGE(level.triangle_count == kept, "target above the input: the kept input is expected");
                auto faces = canonicalFaces(level.indices), input_faces = canonicalFaces(in.kept);
                CHECK_MESSAGE(faces == input_faces, "target above the input: level 0 is not the kept input");
            } else {
                CHECK_MESSAGE(canonicalFaces(level.indices) == canonicalFaces(levels[k - 1].indices),
                              "the previous level already met this target, so this level should equal it");
            }
        } else if (level.triangle_count <= targets[k]) {
            CHECK_MESSAGE(int64_t(level.triangle_count) >= int64_t(targets[k]) - 1,
                          "the level went more than one face below its target");
        } else {
            if (report && !report->stuck) {
                report->stuck = true;
                report->stuck_level = k;
            }
            const gltflod::LodLevel& end = endState();
            CHECK_MESSAGE(canonicalFaces(level.indices) == canonicalFaces(end.indices),
                          "the level stopped above its target, but the run with target 0 went further (it has "
                              << end.triangle_count << " triangles): a legal collapse was left");
            for (size_t j = k + 1; j < levels.size(); ++j)
                CHECK_MESSAGE(canonicalFaces(levels[j].indices) == canonicalFaces(level.indices),
                              "level " << j << " differs from the stuck level " << k);
        }

        // Vertex subset of the previous level.
        std::vector<uint32_t> ids = usedIds(level.indices);
        if (k > 0) {
            Violations grew("id used in this level but not in the previous level");
            for (uint32_t id : ids)
                if (!std::binary_search(prev_ids.begin(), prev_ids.end(), id))
                    grew.add([&] { return "id " + std::to_string(id); });
            LODTEST_EXPECT_NONE(grew);
        }

        // 9. Error.
        CHECK(std::isfinite(level.error));
        CHECK(level.error >= 0.0f);
        // The error is measured (a distance need not grow along a chain, so only the guard's
        // bound is monotone): the tracked one-sided distance is never below the exact distance
        // of the original's vertices to the level, and the exact mode is measureLevelErrors.
        if (k > 0) CHECK_MESSAGE(level.guard_error >= levels[k - 1].guard_error, "guard error decreased along the chain");
        {
            gltflod::MeshView lv{input.positions.data(), input.vertexCount(), 12, level.indices.data(), level.indices.size()};
            gltflod::MeshView ov{input.positions.data(), input.vertexCount(), 12, input.indices.data(), input.indices.size()};
            if (options.exact_error && level.error != 0.0f)
                CHECK_MESSAGE(level.error == float(gltflod::measureLevelErrors(ov, &lv, 1)[0]),
                              "the level's error is not its measured distance");
            if (!options.exact_error && lv.index_count != 0) {
                double exact = gltflod::measureVertexDistances(ov, &lv, 1)[0];
                CHECK_MESSAGE(double(level.error) >= exact * (1 - 1e-5) - 1e-7 * in.diagonal,
                              "the tracked error " << level.error << " is below the exact vertex distance " << exact);
            }
        }
        if (level.triangle_count == kept) CHECK_MESSAGE(level.error == 0.0f, "no collapse was made, yet error is nonzero");

        prev = level.triangle_count;
        prev_ids.swap(ids);
    }

    // 10. Collapses remove one or two faces each; the last level is the end of the run.
    if (stats && !levels.empty()) {
        uint64_t removed = kept - levels.back().triangle_count;
        CHECK_MESSAGE(removed >= stats->collapses, removed << " faces removed by " << stats->collapses << " collapses");
        CHECK_MESSAGE(removed <= 2ull * stats->collapses, removed << " faces removed by " << stats->collapses << " collapses");
    }
}

struct CheckOptions {
    bool determinism = true;        // run twice and compare
    bool chain_consistency = true;  // compare each level with simplify(target) alone
};

// Runs the chain, checks determinism and chain consistency, then every property above.
inline std::vector<gltflod::LodLevel> simplifyAndCheck(const TestMesh& m, const std::vector<uint32_t>& targets,
                                                       const gltflod::SimplifyOptions& options = {},
                                                       gltflod::SimplifyStats* stats_out = nullptr,
                                                       const CheckOptions& check = {}, CheckReport* report = nullptr) {
    std::string target_list;
    for (uint32_t t : targets) target_list += " " + std::to_string(t);
    INFO("mesh: " << m.name << ", targets:" << target_list);
    gltflod::SimplifyStats stats;
    std::vector<gltflod::LodLevel> levels = runChain(m, targets, options, &stats);
    REQUIRE(levels.size() == targets.size());
    if (check.determinism) {
        std::vector<gltflod::LodLevel> again = runChain(m, targets, options, nullptr);
        REQUIRE(again.size() == levels.size());
        for (size_t k = 0; k < levels.size(); ++k) {
            INFO("determinism, level " << k);
            CHECK(again[k].triangle_count == levels[k].triangle_count);
            bool same = again[k].indices.size() == levels[k].indices.size() &&
                        (levels[k].indices.empty() || memcmp(again[k].indices.data(), levels[k].indices.data(),
                                                             levels[k].indices.size() * sizeof(uint32_t)) == 0);
            CHECK_MESSAGE(same, "a second run gave a different index buffer");
            CHECK_MESSAGE(memcmp(&again[k].error, &levels[k].error, sizeof(float)) == 0,
                          "a second run gave a different error: " << levels[k].error << " vs " << again[k].error);
        }
    }
    if (check.chain_consistency) {
        for (size_t k = 0; k < levels.size(); ++k) {
            INFO("chain consistency, level " << k << " (target " << targets[k] << ")");
            gltflod::LodLevel one = runOne(m, targets[k], options);
            CHECK(one.triangle_count == levels[k].triangle_count);
            CHECK_MESSAGE(canonicalFaces(one.indices) == canonicalFaces(levels[k].indices),
                          "simplify(target) alone differs from the chain's level");
            CHECK(one.error == levels[k].error);
        }
    }
    checkLodProperties(m, targets, levels, options, &stats, report);
    if (stats_out) *stats_out = stats;
    return levels;
}

}  // namespace lodtest
