// Welding, triangle filtering and corner-table construction for the simplifier.
// Hash tables are open-addressed with power-of-two sizes and quadratic probing (as meshoptimizer's
// hashLookup2), so building costs a few flat arrays and no per-vertex containers.
#include "topology.h"
#include "parallel.h"

#include <cassert>
#include <cstring>

namespace gltflod {
namespace {

inline uint32_t hashBits(const uint32_t* k, int n) {
    // MurmurHash2-style mixing of a few 32-bit words.
    const uint32_t m = 0x5bd1e995;
    uint32_t h = 0x9747b28c;
    for (int i = 0; i < n; ++i) {
        uint32_t w = k[i] * m;
        w ^= w >> 24;
        w *= m;
        h = h * m ^ w;
    }
    h ^= h >> 13;
    h *= m;
    h ^= h >> 15;
    return h;
}

size_t tableSize(size_t count) {
    size_t size = 1;
    while (size < count + count / 4 + 1) size *= 2;
    return size;
}

// The position's bits with -0.0 as +0.0: exporters write both for one point (Kenney models do),
// and a weld that told them apart would open the surface there.
inline void positionBits(uint32_t out[3], const float* positions, size_t stride, uint32_t v) {
    memcpy(out, reinterpret_cast<const char*>(positions) + size_t(v) * stride, 12);
    for (int k = 0; k < 3; ++k)
        if (out[k] == 0x80000000u) out[k] = 0;
}

// The triangle rotated so that its smallest id comes first; the winding is kept.
inline void canonicalRotation(const uint32_t* t, uint32_t out[3]) {
    int m = t[1] < t[0] ? (t[2] < t[1] ? 2 : 1) : (t[2] < t[0] ? 2 : 0);
    for (int k = 0; k < 3; ++k) out[k] = t[(m + k) % 3];
}

}  // namespace

void weldPositions(uint32_t* remap, const float* positions, size_t vertex_count, size_t stride,
                   size_t* scratch_bytes) {
    size_t size = tableSize(vertex_count);
    std::vector<uint32_t> table(size, kNone);
    *scratch_bytes = size * sizeof(uint32_t);
    for (size_t i = 0; i < vertex_count; ++i) {
        uint32_t key[3];
        positionBits(key, positions, stride, uint32_t(i));
        size_t bucket = hashBits(key, 3) & (size - 1);
        for (size_t probe = 0;; ++probe) {
            uint32_t& slot = table[bucket];
            if (slot == kNone) {
                slot = uint32_t(i);
                remap[i] = uint32_t(i);
                break;
            }
            uint32_t other[3];
            positionBits(other, positions, stride, slot);
            if (memcmp(key, other, 12) == 0) {
                remap[i] = slot;
                break;
            }
            bucket = (bucket + probe + 1) & (size - 1);
        }
    }
}

size_t filterTriangles(std::vector<uint32_t>& corners, const uint32_t* indices, size_t index_count,
                       const uint32_t* remap, WeldStats& stats, size_t* scratch_bytes) {
    size_t face_count = index_count / 3;
    corners.clear();
    corners.reserve(face_count * 3);
    size_t size = tableSize(face_count);
    std::vector<uint32_t> table(size, kNone);
    *scratch_bytes = size * sizeof(uint32_t);
    for (size_t f = 0; f < face_count; ++f) {
        const uint32_t* w = indices + f * 3;
        uint32_t v[3] = {remap[w[0]], remap[w[1]], remap[w[2]]};
        if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]) {
            stats.degenerate++;
            continue;
        }
        // A zero-area triangle with three distinct positions stays: exporters use such slivers to
        // close T-junctions, and without it the surface would open along them (it dies with the
        // first collapse of its edge; until then it is invisible, as in the input).
        // Duplicates are exact copies: the same vertex ids in the same winding (any rotation). A
        // reversed copy is the other side of a two-sided sheet or flap, and a copy at the same
        // positions with other ids may be another primitive's face: dropping either would open
        // the surface, so they stay (their shared edges are then non-manifold, or a closed pair).
        uint32_t key[3];
        canonicalRotation(w, key);
        size_t bucket = hashBits(key, 3) & (size - 1);
        bool duplicate = false;
        for (size_t probe = 0;; ++probe) {
            uint32_t slot = table[bucket];
            if (slot == kNone) {
                table[bucket] = uint32_t(corners.size() / 3);
                break;
            }
            uint32_t o[3];
            canonicalRotation(&corners[slot * 3], o);
            if (o[0] == key[0] && o[1] == key[1] && o[2] == key[2]) {
                duplicate = true;
                break;
            }
            bucket = (bucket + probe + 1) & (size - 1);
        }
        if (duplicate) {
            stats.duplicate++;
            continue;
        }
        corners.insert(corners.end(), w, w + 3);
    }
    return corners.size() / 3;
}

void buildOpposites(std::vector<Corner>& corners, size_t vertex_count, uint8_t* complex, WeldStats& stats,
                    size_t* scratch_bytes, unsigned threads) {
    size_t corner_count = corners.size();
    // CSR of half-edges by source vertex: the edge facing corner c runs from vertex(nxt(c)) to
    // vertex(prv(c)).
    std::vector<uint32_t> offsets(vertex_count + 1, 0);
    std::vector<uint32_t> edges(corner_count);
    *scratch_bytes = (offsets.size() * 2 + edges.size()) * sizeof(uint32_t);  // + the fill cursor
    auto vert = [&](uint32_t c) { return corners[c].v; };
    for (uint32_t c = 0; c < corner_count; ++c) offsets[vert(nxt(c)) + 1]++;
    for (size_t v = 0; v < vertex_count; ++v) offsets[v + 1] += offsets[v];
    {
        std::vector<uint32_t> fill(offsets.begin(), offsets.end() - 1);
        for (uint32_t c = 0; c < corner_count; ++c) edges[fill[vert(nxt(c))]++] = c;
    }
    // Each corner's pairing reads the CSR and writes only its own opposite: in chunks, each with
    // its own count and list of complex vertices, merged in chunk order.
    const size_t chunk = 1u << 16;
    size_t chunks = (corner_count + chunk - 1) / chunk;
    std::vector<uint32_t> nonmanifold(chunks, 0);
    std::vector<std::vector<uint32_t>> complex_ids(chunks);
    parallelFor(chunks, corner_count >= 4 * chunk ? threads : 1, [&](size_t k) {
        uint32_t end = uint32_t(std::min(corner_count, (k + 1) * chunk));
        for (uint32_t c = uint32_t(k * chunk); c < end; ++c) {
            uint32_t a = vert(nxt(c)), b = vert(prv(c));
            uint32_t twin = kNone, twins = 0, same = 0;
            bool first = true;  // c is the lowest corner on this undirected edge: count the edge once
            for (uint32_t i = offsets[b]; i < offsets[b + 1]; ++i)
                if (vert(prv(edges[i])) == a) {
                    twin = edges[i];
                    twins++;
                    first &= edges[i] > c;
                }
            for (uint32_t i = offsets[a]; i < offsets[a + 1]; ++i)
                if (vert(prv(edges[i])) == b) {
                    same++;
                    first &= edges[i] >= c;
                }
            if (same == 1 && twins <= 1) {
                corners[c].o = twin;
            } else {
                // More than two faces, or two faces with the same winding: lock both ends.
                corners[c].o = kNone;
                complex_ids[k].push_back(a);
                complex_ids[k].push_back(b);
                if (first) nonmanifold[k]++;
            }
        }
    });
    for (size_t k = 0; k < chunks; ++k) {
        stats.nonmanifold_edges += nonmanifold[k];
        for (uint32_t v : complex_ids[k]) complex[v] = 1;
    }
    // A pairing must be mutual; with twins > 1 seen from one side only, drop it on both.
    for (uint32_t c = 0; c < corner_count; ++c)
        if (corners[c].o != kNone && corners[corners[c].o].o != c) {
            complex[vert(nxt(c))] = complex[vert(prv(c))] = 1;
            corners[c].o = kNone;
        }
}

}  // namespace gltflod
