// Named, hand-built test meshes for the simplifier tests (STYLE.md 6.12).
//
// Every generator is deterministic: the random ones take a seed and use their own splitmix64
// generator, never <random>'s distributions (whose output differs between standard libraries).
// Positions are float x3, packed (stride 12); triangles are uint32 triples, counter-clockwise
// seen from outside (closed meshes) or from +z (flat grids). Vertices that must weld share
// bit-identical positions: a duplicated vertex always copies the floats of its original.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

namespace lodtest {

struct TestMesh {
    std::string name;
    std::vector<float> positions;  // x,y,z per vertex
    std::vector<uint32_t> indices;

    size_t vertexCount() const { return positions.size() / 3; }
    uint32_t triangleCount() const { return uint32_t(indices.size() / 3); }
    uint32_t addVertex(float x, float y, float z) {
        positions.insert(positions.end(), {x, y, z});
        return uint32_t(vertexCount() - 1);
    }
    // A new id with the bit-identical position of vertex v (a wedge, as a UV or normal seam makes).
    uint32_t duplicateVertex(uint32_t v) {
        float p[3] = {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
        return addVertex(p[0], p[1], p[2]);
    }
    void addTriangle(uint32_t a, uint32_t b, uint32_t c) { indices.insert(indices.end(), {a, b, c}); }
    std::array<float, 3> position(uint32_t v) const {
        return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
    }
};

// ---------------------------------------------------------------------------------------------
// Deterministic randomness
// ---------------------------------------------------------------------------------------------

struct Rng {
    uint64_t state;
    explicit Rng(uint64_t seed) : state(seed * 0x9E3779B97F4A7C15ull + 0x632BE59BD9B4E019ull) {}
    uint64_t next() {  // splitmix64
        uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }  // [0, 1)
    double range(double lo, double hi) { return lo + (hi - lo) * uniform(); }
    uint32_t below(uint32_t n) { return uint32_t(next() % n); }
    // A uniformly distributed unit vector (rejection sampling in the unit ball).
    std::array<double, 3> direction() {
        for (;;) {
            double x = range(-1, 1), y = range(-1, 1), z = range(-1, 1), l2 = x * x + y * y + z * z;
            if (l2 > 1e-6 && l2 <= 1) {
                double l = std::sqrt(l2);
                return {x / l, y / l, z / l};
            }
        }
    }
};

// ---------------------------------------------------------------------------------------------
// Small helpers
// ---------------------------------------------------------------------------------------------

inline double bboxDiagonal(const TestMesh& m) {
    if (m.vertexCount() == 0) return 0;
    double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
    for (size_t v = 0; v < m.vertexCount(); ++v)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], double(m.positions[3 * v + k]));
            hi[k] = std::max(hi[k], double(m.positions[3 * v + k]));
        }
    double d2 = 0;
    for (int k = 0; k < 3; ++k) d2 += (hi[k] - lo[k]) * (hi[k] - lo[k]);
    return std::sqrt(d2);
}

inline void translate(TestMesh& m, float dx, float dy, float dz) {
    for (size_t v = 0; v < m.vertexCount(); ++v) {
        m.positions[3 * v] += dx;
        m.positions[3 * v + 1] += dy;
        m.positions[3 * v + 2] += dz;
    }
}

// Appends src to dst as a separate component; returns the id offset of src's vertices.
inline uint32_t append(TestMesh& dst, const TestMesh& src) {
    uint32_t base = uint32_t(dst.vertexCount());
    dst.positions.insert(dst.positions.end(), src.positions.begin(), src.positions.end());
    for (uint32_t i : src.indices) dst.indices.push_back(base + i);
    return base;
}

// Canonical id per vertex: the smallest id with a bit-identical position.
inline std::vector<uint32_t> weldByBits(const TestMesh& m) {
    size_t n = m.vertexCount();
    std::vector<uint32_t> order(n), weld(n);
    std::vector<std::array<uint32_t, 3>> bits(n);
    for (size_t v = 0; v < n; ++v) {
        memcpy(bits[v].data(), &m.positions[3 * v], 12);
        for (uint32_t& b : bits[v])
            if (b == 0x80000000u) b = 0;  // -0.0 is +0.0, as the simplifier welds
    }
    for (size_t v = 0; v < n; ++v) order[v] = uint32_t(v);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        return bits[a] != bits[b] ? bits[a] < bits[b] : a < b;
    });
    for (size_t i = 0; i < n; ++i)
        weld[order[i]] = (i > 0 && bits[order[i]] == bits[order[i - 1]]) ? weld[order[i - 1]] : order[i];
    return weld;
}

// Area-weighted vertex normals (unnormalized sums of face cross products), per welded vertex and
// copied to every id of that position.
inline std::vector<std::array<double, 3>> weldedVertexNormals(const TestMesh& m) {
    std::vector<uint32_t> weld = weldByBits(m);
    std::vector<std::array<double, 3>> n(m.vertexCount(), {0, 0, 0});
    for (size_t f = 0; f + 2 < m.indices.size(); f += 3) {
        auto a = m.position(m.indices[f]), b = m.position(m.indices[f + 1]), c = m.position(m.indices[f + 2]);
        double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
        double w[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
        double cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
        for (int k = 0; k < 3; ++k)
            for (int j = 0; j < 3; ++j) n[weld[m.indices[f + k]]][j] += cr[j];
    }
    for (size_t v = 0; v < m.vertexCount(); ++v) n[v] = n[weld[v]];
    return n;
}

enum class Noise { AlongNormal, RandomDirection };

// Moves every welded vertex by a seeded random offset of length up to `amplitude`: along its
// area-weighted normal (signed, uniform in [-amplitude, amplitude]) or along a uniformly random
// direction (length uniform in [0, amplitude]). All ids of one position move together, so seams
// stay bit-identical and the mesh stays watertight by position.
inline void displace(TestMesh& m, uint64_t seed, double amplitude, Noise mode) {
    std::vector<uint32_t> weld = weldByBits(m);
    std::vector<std::array<double, 3>> normals = weldedVertexNormals(m);
    Rng rng(seed);
    std::vector<std::array<float, 3>> moved(m.vertexCount());
    for (size_t v = 0; v < m.vertexCount(); ++v) {
        if (weld[v] != v) continue;  // canonical ids come first in their position group
        std::array<double, 3> d;
        double len;
        if (mode == Noise::AlongNormal) {
            const auto& nv = normals[v];
            double l = std::sqrt(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2]);
            d = l > 0 ? std::array<double, 3>{nv[0] / l, nv[1] / l, nv[2] / l} : rng.direction();
            len = rng.range(-amplitude, amplitude);
        } else {
            d = rng.direction();
            len = rng.range(0, amplitude);
        }
        for (int k = 0; k < 3; ++k) moved[v][k] = float(m.positions[3 * v + k] + len * d[k]);
    }
    for (size_t v = 0; v < m.vertexCount(); ++v)
        for (int k = 0; k < 3; ++k) m.positions[3 * v + k] = moved[weld[v]][k];
}

// ---------------------------------------------------------------------------------------------
// Named meshes
// ---------------------------------------------------------------------------------------------

// A closed tetrahedron, outward winding. No edge can collapse: every collapse would leave two
// coincident faces.
//
//        3 (0,0,1)
//        |\.
//        | \ `.
//        |  \   `.
//        0---\----2 (0,1,0)
//         `.  \  /
//           `. \/
//              1 (1,0,0)
//   faces: 0 2 1 (z=0, facing -z), 0 1 3 (y=0), 0 3 2 (x=0), 1 2 3 (slanted)
inline TestMesh tetrahedron() {
    TestMesh m;
    m.name = "tetrahedron";
    m.addVertex(0, 0, 0);
    m.addVertex(1, 0, 0);
    m.addVertex(0, 1, 0);
    m.addVertex(0, 0, 1);
    m.addTriangle(0, 2, 1);
    m.addTriangle(0, 1, 3);
    m.addTriangle(0, 3, 2);
    m.addTriangle(1, 2, 3);
    return m;
}

inline uint32_t gridId(uint32_t n, uint32_t i, uint32_t j) { return j * (n + 1) + i; }

// A flat open grid of n x m unit quads in the z=0 plane, vertex (i, j) at (i, j, 0) with id
// j*(n+1)+i, every quad split along the same diagonal; counter-clockwise seen from +z.
// (n+1)(m+1) vertices, 2nm triangles. Integer coordinates, so "on the border line" is exact.
//
//   j=2  6---7---8        quad (i,j): (i,j) (i+1,j) (i+1,j+1)
//        | / | / |                    (i,j) (i+1,j+1) (i,j+1)
//   j=1  3---4---5
//        | / | / |
//   j=0  0---1---2   (n = m = 2)
inline TestMesh quadGrid(uint32_t n, uint32_t m) {
    TestMesh g;
    g.name = "quadGrid(" + std::to_string(n) + "," + std::to_string(m) + ")";
    for (uint32_t j = 0; j <= m; ++j)
        for (uint32_t i = 0; i <= n; ++i) g.addVertex(float(i), float(j), 0.0f);
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t v00 = gridId(n, i, j), v10 = gridId(n, i + 1, j), v01 = gridId(n, i, j + 1),
                     v11 = gridId(n, i + 1, j + 1);
            g.addTriangle(v00, v10, v11);
            g.addTriangle(v00, v11, v01);
        }
    return g;
}

inline std::vector<uint32_t> gridCornerIds(uint32_t n, uint32_t m) {
    return {gridId(n, 0, 0), gridId(n, n, 0), gridId(n, 0, m), gridId(n, n, m)};
}

// quadGrid(n, m) with smooth height bumps in the interior: two raised cosine hills and a small
// dent. Every border vertex keeps z = 0 exactly (set explicitly, not through sin(pi) ~ 1e-16),
// so the border stays four straight lines.
//
//   +-----------------+   side view:   ___
//   |    (+)          |             __/   \__    _
//   |          (+)    |   z=0 ______/         \__/ \_______
//   |  (-)            |
//   +-----------------+
inline TestMesh bumpyGrid(uint32_t n, uint32_t m, float height) {
    TestMesh g = quadGrid(n, m);
    g.name = "bumpyGrid(" + std::to_string(n) + "," + std::to_string(m) + ")";
    const double pi = 3.14159265358979323846;
    auto hill = [&](double u, double v, double cu, double cv, double r) {
        double d = std::sqrt((u - cu) * (u - cu) + (v - cv) * (v - cv)) / r;
        return d < 1 ? 0.5 * (1 + std::cos(pi * d)) : 0.0;
    };
    for (uint32_t j = 1; j < m; ++j)
        for (uint32_t i = 1; i < n; ++i) {
            double u = double(i) / n, v = double(j) / m;
            double z = height * (hill(u, v, 0.35, 0.6, 0.3) + 0.7 * hill(u, v, 0.7, 0.35, 0.25) -
                                 0.5 * hill(u, v, 0.3, 0.25, 0.18));
            g.positions[3 * gridId(n, i, j) + 2] = float(z);
        }
    return g;
}

// A random open terrain: quadGrid(n, m) whose interior vertices are jittered in x and y by up
// to 0.3 of the spacing (border vertices only along their border line, corners stay), random
// heights in [-height, height] everywhere except the border, and a random diagonal per quad.
// No triangle is flipped in the xy projection.
//
//   +--+--+--+     quads split  / or \ at random
//   |\ | /| /|
//   +--+--+--+
inline TestMesh jitteredGrid(uint32_t n, uint32_t m, uint64_t seed, float height) {
    TestMesh g;
    g.name = "jitteredGrid(" + std::to_string(n) + "," + std::to_string(m) + ",seed " + std::to_string(seed) + ")";
    Rng rng(seed);
    for (uint32_t j = 0; j <= m; ++j)
        for (uint32_t i = 0; i <= n; ++i) {
            bool bi = i == 0 || i == n, bj = j == 0 || j == m;
            double x = i, y = j, z = 0;
            if (!bi) x += rng.range(-0.3, 0.3);
            if (!bj) y += rng.range(-0.3, 0.3);
            if (!bi && !bj) z = rng.range(-height, height);
            g.addVertex(float(x), float(y), float(z));
        }
    for (uint32_t j = 0; j < m; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t v00 = gridId(n, i, j), v10 = gridId(n, i + 1, j), v01 = gridId(n, i, j + 1),
                     v11 = gridId(n, i + 1, j + 1);
            if (rng.below(2)) {
                g.addTriangle(v00, v10, v11);
                g.addTriangle(v00, v11, v01);
            } else {
                g.addTriangle(v00, v10, v01);
                g.addTriangle(v10, v11, v01);
            }
        }
    return g;
}

// Splits grid column i = column (0 < column < n) into an attribute seam from the bottom border
// to the top border: the faces right of the column use new ids with bit-identical positions.
// Works on quadGrid/bumpyGrid/jitteredGrid meshes of width n (before any other change).
//
//   +---+---a|a'--+---+     a and a' : same position, two ids (a wedge pair)
//   |   |   ||    |   |     faces left of the line use a, faces right of it use a'
//   +---+---b|b'--+---+
inline void addGridSeam(TestMesh& g, uint32_t n, uint32_t m, uint32_t column) {
    std::vector<uint32_t> dup(m + 1);
    for (uint32_t j = 0; j <= m; ++j) dup[j] = g.duplicateVertex(gridId(n, column, j));
    for (size_t f = 0; f < g.indices.size(); f += 3) {
        // A face is right of the column when its x-index range is [column, column+1].
        uint32_t min_i = UINT32_MAX;
        for (int k = 0; k < 3; ++k) min_i = std::min(min_i, g.indices[f + k] % (n + 1));
        if (min_i != column) continue;
        for (int k = 0; k < 3; ++k) {
            uint32_t v = g.indices[f + k];
            if (v % (n + 1) == column) g.indices[f + k] = dup[v / (n + 1)];
        }
    }
    g.name += "+seam";
}

// A closed cube [-1,1]^3 whose 6 faces are each an n x n grid of quads (2 triangles each), all
// split along the same diagonal direction in their face's (u, v) frame: 12 n^2 triangles
// (n = 32: 12288, as in the paper's Fig. 4). Positions are -1 + 2 k / n for integer k, so
// shared edge and corner vertices are bit-identical. welded = true: each position has one id
// (6 n^2 + 2 vertices). welded = false: every cube face has its own ids, as a glTF cube with
// flat normals does (the 12 cube edges are normal seams: 2 ids per edge vertex, 3 per corner);
// still watertight by position.
//
//          +-------+        each face, in its (u, v) frame:
//         /  +z   /|           +--+--+
//        +-------+ |           | /| /|
//        |       |+x           +--+--+
//        |  -y   | +           | /| /|
//        |       |/            +--+--+
//        +-------+
inline TestMesh subdividedCube(uint32_t n, bool welded = true) {
    TestMesh c;
    c.name = std::string("subdividedCube(") + std::to_string(n) + (welded ? ")" : ",split faces)");
    std::map<std::array<uint32_t, 3>, uint32_t> lattice;  // lattice point -> id, when welded
    auto coord = [&](uint32_t k) { return float(-1.0 + 2.0 * double(k) / double(n)); };
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
            int u = (axis + 1) % 3, w = (axis + 2) % 3;  // cross(e_u, e_w) = e_axis
            std::vector<uint32_t> ids((n + 1) * (n + 1));
            for (uint32_t b = 0; b <= n; ++b)
                for (uint32_t a = 0; a <= n; ++a) {
                    std::array<uint32_t, 3> p;
                    p[axis] = side ? n : 0;
                    p[u] = a;
                    p[w] = b;
                    uint32_t id;
                    auto it = welded ? lattice.find(p) : lattice.end();
                    if (it != lattice.end()) {
                        id = it->second;
                    } else {
                        id = c.addVertex(coord(p[0]), coord(p[1]), coord(p[2]));
                        if (welded) lattice[p] = id;
                    }
                    ids[b * (n + 1) + a] = id;
                }
            for (uint32_t b = 0; b < n; ++b)
                for (uint32_t a = 0; a < n; ++a) {
                    uint32_t v00 = ids[b * (n + 1) + a], v10 = ids[b * (n + 1) + a + 1],
                             v01 = ids[(b + 1) * (n + 1) + a], v11 = ids[(b + 1) * (n + 1) + a + 1];
                    if (side) {  // normal +e_axis
                        c.addTriangle(v00, v10, v11);
                        c.addTriangle(v00, v11, v01);
                    } else {  // normal -e_axis
                        c.addTriangle(v00, v11, v10);
                        c.addTriangle(v00, v01, v11);
                    }
                }
        }
    return c;
}

// The ids at the 8 cube corners (|x| = |y| = |z| = 1); 8 ids when welded, 24 when split.
inline std::vector<uint32_t> cubeCornerIds(const TestMesh& cube) {
    std::vector<uint32_t> out;
    for (uint32_t v = 0; v < cube.vertexCount(); ++v) {
        auto p = cube.position(v);
        if (std::fabs(p[0]) == 1 && std::fabs(p[1]) == 1 && std::fabs(p[2]) == 1) out.push_back(v);
    }
    return out;
}

// subdividedCube(n) with every vertex displaced by seeded noise of up to 3% of the bounding box
// diagonal (the paper's Fig. 4 (b)), along the vertex normal or along random directions.
// 3% of the diagonal (0.104) is larger than the grid spacing at n = 32 (0.0625): the
// random-direction variant has folded input triangles, and the along-normal variant is a height
// field so steep (slopes up to ~70 degrees) that most of its faces fail the flip test of
// properties.h against their own neighbourhood (that test then skips them).
inline TestMesh noisyCube(uint32_t n, uint64_t seed, Noise mode, double fraction_of_diagonal = 0.03) {
    TestMesh c = subdividedCube(n);
    displace(c, seed, fraction_of_diagonal * bboxDiagonal(c), mode);
    c.name = std::string("noisyCube(") + std::to_string(n) + (mode == Noise::AlongNormal ? ",normal" : ",random") +
             ",seed " + std::to_string(seed) + ")";
    return c;
}

enum class Caps { None, Shared, Separate };

// A cylinder of radius 1 around the z axis, z in [-1, 1], `segments` columns and `rings` rows of
// side quads. Column c sits at angle 2 pi c / segments; the side has segments+1 columns of ids,
// and column `segments` copies column 0's floats: the line at angle 0 is a UV seam (same
// positions, different ids on its two sides).
//   Caps::None     open tube (two border loops).
//   Caps::Shared   closed: each cap is a fan around a centre vertex, using the side's ring ids
//                  (column 0's ids at angle 0), so the vertical seam ends on the cap rims.
//   Caps::Separate closed: each cap has its own rim ids (a normal seam along both rims, as a
//                  glTF cylinder with flat caps has); the rim positions at angle 0 carry three ids.
// Closed variants are watertight by position (a topological sphere).
//
//   side, unrolled:         seam                seam
//                            |                   |
//   ring r+1   (0,r+1)---(1,r+1)--- ... ---(seg,r+1)      (seg, r) == (0, r) by position
//                |      /    |                 |
//   ring r     (0,r)------(1,r)---- ... ---(seg,r)
//   top cap (Separate):  centre fan over its own rim ids  t0 t1 ... t(seg-1)
inline TestMesh uvSeamCylinder(uint32_t segments, uint32_t rings, Caps caps = Caps::Separate) {
    TestMesh m;
    const char* cap_name = caps == Caps::None ? "open" : caps == Caps::Shared ? "shared caps" : "separate caps";
    m.name = "uvSeamCylinder(" + std::to_string(segments) + "," + std::to_string(rings) + "," + cap_name + ")";
    const double pi = 3.14159265358979323846;
    auto side = [&](uint32_t c, uint32_t r) { return r * (segments + 1) + c; };
    for (uint32_t r = 0; r <= rings; ++r)
        for (uint32_t c = 0; c <= segments; ++c) {
            if (c == segments) {
                m.duplicateVertex(side(0, r));
                continue;
            }
            double a = 2 * pi * c / segments;
            m.addVertex(float(std::cos(a)), float(std::sin(a)), float(-1.0 + 2.0 * r / rings));
        }
    for (uint32_t r = 0; r < rings; ++r)
        for (uint32_t c = 0; c < segments; ++c) {
            m.addTriangle(side(c, r), side(c + 1, r), side(c + 1, r + 1));
            m.addTriangle(side(c, r), side(c + 1, r + 1), side(c, r + 1));
        }
    if (caps == Caps::None) return m;
    for (int top = 0; top < 2; ++top) {
        uint32_t r = top ? rings : 0;
        std::vector<uint32_t> rim(segments);
        for (uint32_t c = 0; c < segments; ++c)
            rim[c] = caps == Caps::Shared ? side(c, r) : m.duplicateVertex(side(c, r));
        uint32_t centre = m.addVertex(0.0f, 0.0f, top ? 1.0f : -1.0f);
        for (uint32_t c = 0; c < segments; ++c) {
            uint32_t a = rim[c], b = rim[(c + 1) % segments];
            if (top)
                m.addTriangle(centre, a, b);
            else
                m.addTriangle(centre, b, a);
        }
    }
    return m;
}

// Three triangles (and more) on one edge, plus a bowtie vertex. Two components:
//  * a "book": a straight spine s0-s1-s2-s3 on the x axis shared (same ids) by three pages,
//    each page a 3 x 2 quad grid leaving the spine at 90, 210 and 330 degrees around x. The
//    three spine edges have three faces each (non-manifold); the spine is straight, so a face
//    made of three spine vertices would have zero area.
//  * a bowtie: two fans of three triangles each, touching only at vertex c (non-manifold
//    vertex), around x = 10.
//
//   book, end view (x axis into the page):    bowtie, top view (fans sharing only c):
//            page 0                              a0 .           . b3
//              |                                 a1 -- \     / -- b2
//          spine s0..s3                                  c
//            /   \                                a2 -- /     \ -- b1
//       page 1   page 2                          a3 '           ' b0
// Vertex ids: spine 0..3, then 8 per page, then c, a0..a3, b0..b3.
inline TestMesh nonManifoldFan() {
    TestMesh m;
    m.name = "nonManifoldFan";
    const double pi = 3.14159265358979323846;
    for (uint32_t i = 0; i < 4; ++i) m.addVertex(float(i), 0.0f, 0.0f);
    for (int page = 0; page < 3; ++page) {
        double ang = pi / 2 + page * 2 * pi / 3;
        float dy = float(std::cos(ang)), dz = float(std::sin(ang));
        uint32_t ids[3][4];
        for (uint32_t i = 0; i < 4; ++i) ids[0][i] = i;
        for (uint32_t j = 1; j <= 2; ++j)
            for (uint32_t i = 0; i < 4; ++i)
                ids[j][i] = m.addVertex(float(i), dy * 0.8f * float(j), dz * 0.8f * float(j));
        for (uint32_t j = 0; j < 2; ++j)
            for (uint32_t i = 0; i < 3; ++i) {
                m.addTriangle(ids[j][i], ids[j][i + 1], ids[j + 1][i + 1]);
                m.addTriangle(ids[j][i], ids[j + 1][i + 1], ids[j + 1][i]);
            }
    }
    uint32_t c = m.addVertex(10.0f, 0.0f, 0.0f);
    uint32_t a[4], b[4];
    for (int k = 0; k < 4; ++k) {
        double aa = pi * (120.0 + 40.0 * k) / 180.0, ab = pi * (-60.0 + 40.0 * k) / 180.0;
        a[k] = m.addVertex(float(10.0 + std::cos(aa)), float(std::sin(aa)), 0.0f);
        b[k] = m.addVertex(float(10.0 + std::cos(ab)), float(std::sin(ab)), 0.0f);
    }
    for (int k = 0; k < 3; ++k) {
        m.addTriangle(c, a[k], a[k + 1]);
        m.addTriangle(c, b[k], b[k + 1]);
    }
    return m;
}

// Vertex c of nonManifoldFan(), the bowtie centre.
inline uint32_t nonManifoldFanBowtieId() { return 4 + 3 * 8; }

// A geodesic unit sphere: an icosahedron with every triangle split into 4, `level` times
// (20 * 4^level triangles, 10 * 4^level + 2 vertices), welded, outward winding.
inline TestMesh icosphere(uint32_t level) {
    TestMesh m;
    m.name = "icosphere(" + std::to_string(level) + ")";
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<std::array<double, 3>> p = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                                            {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    std::vector<std::array<uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                              {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                              {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                              {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    auto unit = [](std::array<double, 3> v) {
        double l = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
        return std::array<double, 3>{v[0] / l, v[1] / l, v[2] / l};
    };
    for (auto& v : p) v = unit(v);
    for (uint32_t l = 0; l < level; ++l) {
        std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
        auto middle = [&](uint32_t a, uint32_t b) {
            auto key = std::make_pair(std::min(a, b), std::max(a, b));
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            p.push_back(unit({p[a][0] + p[b][0], p[a][1] + p[b][1], p[a][2] + p[b][2]}));
            return mid[key] = uint32_t(p.size() - 1);
        };
        std::vector<std::array<uint32_t, 3>> next;
        for (auto& tri : f) {
            uint32_t ab = middle(tri[0], tri[1]), bc = middle(tri[1], tri[2]), ca = middle(tri[2], tri[0]);
            next.push_back({tri[0], ab, ca});
            next.push_back({tri[1], bc, ab});
            next.push_back({tri[2], ca, bc});
            next.push_back({ab, bc, ca});
        }
        f.swap(next);
    }
    for (auto& v : p) m.addVertex(float(v[0]), float(v[1]), float(v[2]));
    for (auto& tri : f) m.addTriangle(tri[0], tri[1], tri[2]);
    return m;
}

// icosphere(level) with seeded radial noise of up to `fraction` of the radius.
inline TestMesh noisyIcosphere(uint32_t level, uint64_t seed, double fraction) {
    TestMesh m = icosphere(level);
    displace(m, seed, fraction, Noise::AlongNormal);
    m.name = "noisyIcosphere(" + std::to_string(level) + ",seed " + std::to_string(seed) + ")";
    return m;
}

// A closed torus (genus 1, Euler characteristic 0) around the z axis: major radius R, tube
// radius r, `segments` x `rings` quads, welded, outward winding.
//
//   (i, j): angle i around z, angle j around the tube; both wrap around.
inline TestMesh torus(uint32_t segments, uint32_t rings, float R = 1.0f, float r = 0.35f) {
    TestMesh m;
    m.name = "torus(" + std::to_string(segments) + "," + std::to_string(rings) + ")";
    const double pi = 3.14159265358979323846;
    for (uint32_t j = 0; j < rings; ++j)
        for (uint32_t i = 0; i < segments; ++i) {
            double th = 2 * pi * i / segments, ph = 2 * pi * j / rings;
            double rad = R + r * std::cos(ph);
            m.addVertex(float(rad * std::cos(th)), float(rad * std::sin(th)), float(r * std::sin(ph)));
        }
    auto id = [&](uint32_t i, uint32_t j) { return (j % rings) * segments + (i % segments); };
    for (uint32_t j = 0; j < rings; ++j)
        for (uint32_t i = 0; i < segments; ++i) {
            m.addTriangle(id(i, j), id(i + 1, j), id(i + 1, j + 1));
            m.addTriangle(id(i, j), id(i + 1, j + 1), id(i, j + 1));
        }
    return m;
}

// An open cone: apex (0,0,1) over a circular border of radius 1 at z = 0, with `rings` bands of
// `segments` quads (the first band is a fan around the apex). Outward winding; one border loop.
//
//            apex
//           / |  \        ring k at z = 1 - k/rings, radius k/rings
//         r1--r1--r1
//        /    |     \.
//      r2----r2-----r2    <- border (ring `rings`)
inline TestMesh openCone(uint32_t segments, uint32_t rings) {
    TestMesh m;
    m.name = "openCone(" + std::to_string(segments) + "," + std::to_string(rings) + ")";
    const double pi = 3.14159265358979323846;
    uint32_t apex = m.addVertex(0, 0, 1);
    for (uint32_t k = 1; k <= rings; ++k)
        for (uint32_t s = 0; s < segments; ++s) {
            double a = 2 * pi * s / segments, t = double(k) / rings;
            m.addVertex(float(t * std::cos(a)), float(t * std::sin(a)), float(1 - t));
        }
    auto id = [&](uint32_t k, uint32_t s) { return k == 0 ? apex : 1 + (k - 1) * segments + s % segments; };
    for (uint32_t s = 0; s < segments; ++s) m.addTriangle(apex, id(1, s), id(1, s + 1));
    for (uint32_t k = 1; k < rings; ++k)
        for (uint32_t s = 0; s < segments; ++s) {
            m.addTriangle(id(k, s), id(k + 1, s), id(k + 1, s + 1));
            m.addTriangle(id(k, s), id(k + 1, s + 1), id(k, s + 1));
        }
    return m;
}

// Several separate components in one mesh, far apart:
//   icosphere(2) at the origin, subdividedCube(4) at x = +4, tetrahedron at x = -4,
//   bumpyGrid(6, 6) (scaled to 2 x 2) at y = +4.
// componentRanges gives each component's [first, last) vertex ids, in that order.
struct Components {
    TestMesh mesh;
    std::vector<std::pair<uint32_t, uint32_t>> ranges;
    std::vector<std::string> names;
};
inline Components multipleComponents() {
    Components c;
    c.mesh.name = "multipleComponents";
    auto add = [&](TestMesh part) {
        uint32_t base = append(c.mesh, part);
        c.ranges.push_back({base, uint32_t(c.mesh.vertexCount())});
        c.names.push_back(part.name);
    };
    add(icosphere(2));
    TestMesh cube = subdividedCube(4);
    translate(cube, 4, 0, 0);
    add(cube);
    TestMesh tet = tetrahedron();
    translate(tet, -4, 0, 0);
    add(tet);
    TestMesh grid = bumpyGrid(6, 6, 1.5f);
    for (float& x : grid.positions) x /= 3.0f;
    translate(grid, -1, 4, 0);
    add(grid);
    return c;
}

}  // namespace lodtest
