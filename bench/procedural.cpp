#include "procedural.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <vector>

namespace {

struct Vec3 {
    double x, y, z;
};
Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(Vec3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
Vec3 normalize(Vec3 a) { return a * (1.0 / std::sqrt(dot(a, a))); }

// splitmix64: a fixed generator, so the mesh is the same on every compiler and standard library
// (std:: distributions are implementation-defined).
struct Rng {
    uint64_t s;
    double next() {  // uniform in [0, 1)
        uint64_t z = (s += 0x9e3779b97f4a7c15ull);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
        z ^= z >> 31;
        return double(z >> 11) * (1.0 / 9007199254740992.0);
    }
    double range(double lo, double hi) { return lo + (hi - lo) * next(); }
    Vec3 direction() {
        for (;;) {
            Vec3 v{range(-1, 1), range(-1, 1), range(-1, 1)};
            double l2 = dot(v, v);
            if (l2 > 1e-4 && l2 <= 1) return v * (1.0 / std::sqrt(l2));
        }
    }
};

struct Lobe {
    Vec3 center;
    double amplitude, width;
};
struct Wave {
    Vec3 axis;
    double frequency, phase, amplitude;
};

// Radius as a function of direction: big bumps and dents plus three octaves of sine waves along
// random axes. The negative amplitudes add up to well under 1, so the radius stays positive and
// the displaced sphere cannot fold through itself.
struct Displacement {
    std::vector<Lobe> lobes;
    std::vector<Wave> waves;

    Displacement() {
        Rng rng{0x6a09e667f3bcc909ull};
        for (int i = 0; i < 14; ++i)
            lobes.push_back({rng.direction(), rng.range(-0.10, 0.22), rng.range(0.015, 0.12)});
        const double octaves[3][2] = {{5.0, 0.035}, {17.0, 0.012}, {53.0, 0.004}};  // frequency, amplitude
        for (const auto& o : octaves)
            for (int i = 0; i < 4; ++i)
                waves.push_back({rng.direction(), o[0] * rng.range(0.8, 1.25), rng.range(0, 6.283185307179586),
                                 o[1] * rng.range(0.7, 1.0)});
    }

    double radius(Vec3 d) const {
        double r = 1.0;
        for (const Lobe& l : lobes) r += l.amplitude * std::exp(-(1.0 - dot(d, l.center)) / l.width);
        for (const Wave& w : waves) r += w.amplitude * std::sin(w.frequency * dot(d, w.axis) + w.phase);
        return r;
    }
};

}  // namespace

uint32_t bumpySphereFrequency(uint64_t triangles) {
    return std::max<uint32_t>(1, uint32_t(std::lround(std::sqrt(double(triangles) / 20.0))));
}

gltflod::TriangleMesh makeBumpySphere(uint32_t k) {
    k = std::max<uint32_t>(k, 1);
    const double t = (1.0 + std::sqrt(5.0)) / 2.0;
    const std::array<Vec3, 12> corner = {{{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                          {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                          {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}}};
    // Counter-clockwise seen from outside.
    const uint32_t face[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                  {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                  {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                  {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};

    // Vertex ids: 12 corners, then k-1 per icosahedron edge (stepping from its lower corner id),
    // then (k-1)(k-2)/2 per face interior. Shared corners and edges get one id each, which is
    // what keeps the mesh closed.
    std::vector<Vec3> dir;
    dir.reserve(size_t(10) * k * k + 2);
    for (Vec3 c : corner) dir.push_back(c);

    std::vector<std::array<uint32_t, 2>> edges;  // (lo, hi) corner ids, sorted
    for (const auto& f : face)
        for (int e = 0; e < 3; ++e) {
            uint32_t a = f[e], b = f[(e + 1) % 3];
            edges.push_back({std::min(a, b), std::max(a, b)});
        }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());  // 30

    std::vector<uint32_t> edge_base(edges.size());
    for (size_t e = 0; e < edges.size(); ++e) {
        edge_base[e] = uint32_t(dir.size());
        Vec3 a = corner[edges[e][0]], b = corner[edges[e][1]];
        for (uint32_t s = 1; s < k; ++s) dir.push_back(a + (b - a) * (double(s) / k));
    }
    // Vertex at step s (0..k) from corner u toward corner v.
    auto edgeVertex = [&](uint32_t u, uint32_t v, uint32_t s) -> uint32_t {
        if (s == 0) return u;
        if (s == k) return v;
        std::array<uint32_t, 2> key{std::min(u, v), std::max(u, v)};
        size_t e = size_t(std::lower_bound(edges.begin(), edges.end(), key) - edges.begin());
        return edge_base[e] + (u < v ? s : k - s) - 1;
    };

    gltflod::TriangleMesh mesh;
    mesh.indices.reserve(size_t(60) * k * k);
    std::vector<uint32_t> grid;  // (k+1) x (k+1), only i + j <= k used
    for (const auto& f : face) {
        const uint32_t A = f[0], B = f[1], C = f[2];
        grid.assign(size_t(k + 1) * (k + 1), 0);
        auto at = [&](uint32_t i, uint32_t j) -> uint32_t& { return grid[size_t(i) * (k + 1) + j]; };
        for (uint32_t i = 0; i <= k; ++i)
            for (uint32_t j = 0; i + j <= k; ++j) {
                if (j == 0) at(i, j) = edgeVertex(A, B, i);
                else if (i == 0) at(i, j) = edgeVertex(A, C, j);
                else if (i + j == k) at(i, j) = edgeVertex(B, C, j);
                else {
                    at(i, j) = uint32_t(dir.size());
                    Vec3 a = corner[A], b = corner[B], c = corner[C];
                    dir.push_back(a + (b - a) * (double(i) / k) + (c - a) * (double(j) / k));
                }
            }
        // Grid (i, j) is the affine image of face (A, B, C), so these keep its winding.
        for (uint32_t i = 0; i < k; ++i)
            for (uint32_t j = 0; i + j < k; ++j) {
                mesh.indices.insert(mesh.indices.end(), {at(i, j), at(i + 1, j), at(i, j + 1)});
                if (i + j + 1 < k) mesh.indices.insert(mesh.indices.end(), {at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)});
            }
    }

    const Displacement disp;
    mesh.positions.resize(dir.size() * 3);
    for (size_t v = 0; v < dir.size(); ++v) {
        Vec3 d = normalize(dir[v]);
        Vec3 p = d * disp.radius(d);
        mesh.positions[3 * v + 0] = float(p.x);
        mesh.positions[3 * v + 1] = float(p.y);
        mesh.positions[3 * v + 2] = float(p.z);
    }
    return mesh;
}

ManifoldCheck checkClosedManifold(const gltflod::TriangleMesh& mesh) {
    ManifoldCheck r;
    const size_t nv = mesh.vertexCount(), nf = mesh.indices.size() / 3;
    const uint32_t* idx = mesh.indices.data();
    r.vertices = nv;
    r.faces = nf;
    auto fail = [&](std::string why) {
        if (r.problem.empty()) r.problem = std::move(why);
        return r;
    };
    if (nv == 0 || nf == 0) return fail("empty mesh");
    if (mesh.indices.size() % 3 != 0) return fail("index count not a multiple of 3");
    for (size_t i = 0; i < mesh.indices.size(); ++i)
        if (idx[i] >= nv) return fail("index out of range");

    // Duplicated positions: a seam stored twice would look closed by index but be torn in space.
    std::vector<uint32_t> order(nv);
    std::iota(order.begin(), order.end(), 0u);
    const float* p = mesh.positions.data();
    auto key = [&](uint32_t v) { return std::array<float, 3>{p[3 * v], p[3 * v + 1], p[3 * v + 2]}; };
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
    for (size_t i = 1; i < nv; ++i)
        if (key(order[i]) == key(order[i - 1])) return fail("duplicated vertex position");

    // Every directed edge once and its reverse present: each edge has exactly two faces, wound
    // oppositely (so the winding is consistent).
    std::vector<uint64_t> directed;
    directed.reserve(nf * 3);
    for (size_t f = 0; f < nf; ++f) {
        const uint32_t* t = idx + 3 * f;
        if (t[0] == t[1] || t[1] == t[2] || t[2] == t[0]) return fail("degenerate triangle");
        for (int e = 0; e < 3; ++e) directed.push_back(uint64_t(t[e]) << 32 | t[(e + 1) % 3]);
    }
    std::sort(directed.begin(), directed.end());
    for (size_t i = 1; i < directed.size(); ++i)
        if (directed[i] == directed[i - 1]) return fail("edge used twice in the same direction");
    for (uint64_t d : directed) {
        uint64_t rev = (d << 32) | (d >> 32);
        if (!std::binary_search(directed.begin(), directed.end(), rev)) return fail("open (border) edge");
    }
    r.edges = directed.size() / 2;

    // Connected (over vertices that faces use; an unused vertex counts as its own component).
    std::vector<uint32_t> parent(nv);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](uint32_t v) {
        while (parent[v] != v) v = parent[v] = parent[parent[v]];
        return v;
    };
    for (size_t f = 0; f < nf; ++f)
        for (int e = 1; e < 3; ++e) parent[find(idx[3 * f + e])] = find(idx[3 * f]);
    for (size_t v = 0; v < nv; ++v)
        if (find(uint32_t(v)) != find(0)) return fail("more than one connected component or unused vertex");

    // With the above, chi = 2 means a sphere: a pinched (non-manifold) vertex would lower it.
    r.euler = (long long)nv - (long long)r.edges + (long long)nf;
    if (r.euler != 2) return fail("Euler characteristic " + std::to_string(r.euler) + ", not 2");
    r.closed_manifold = true;

    double volume6 = 0;  // six times the signed volume
    for (size_t f = 0; f < nf; ++f) {
        const float* a = p + 3 * idx[3 * f];
        const float* b = p + 3 * idx[3 * f + 1];
        const float* c = p + 3 * idx[3 * f + 2];
        volume6 += dot(Vec3{a[0], a[1], a[2]}, cross(Vec3{b[0], b[1], b[2]}, Vec3{c[0], c[1], c[2]}));
    }
    r.outward = volume6 > 0;
    if (!r.outward) return fail("winding faces inward (negative volume)");
    return r;
}
