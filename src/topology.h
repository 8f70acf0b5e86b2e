// Internal: welded corner-table topology used by the simplifier. Not part of the public API.
//
// Faces are stored as corners: corner c belongs to face c/3, and the face's corners run
// counter-clockwise c0 -> c1 -> c2. Each corner stores a wedge (an original vertex id); the
// topological vertex of a corner is remap[wedge], the lowest id with bit-identical position.
//
//                 v  (corner c)
//                / .
//   opp[prv(c)] /   .  opp[nxt(c)]: across edge (prev, v)
//  across (v,  /  f  .
//     next)   /       .
//        next --------- prev
//             opp[c]: the flap across the edge facing c
//
// corners[c].o is the corner facing the same welded edge from the other side, or kNone on a
// border or a non-manifold edge.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gltflod {

constexpr uint32_t kNone = UINT32_MAX;

inline uint32_t nxt(uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
inline uint32_t prv(uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }

// Vertex kinds decide which collapses are legal (see kindCanCollapse in simplify.cpp).
enum VertexKind : uint8_t {
    kManifold = 0,  // interior, one closed fan, no seam edge: may collapse onto any neighbour
    kBorder = 1,    // one open fan, two border edges, no seam edge: collapses along its border
    kSeam = 2,      // one closed fan, exactly two seam edges: collapses along its seam
    kLocked = 3,    // manifold fan that must not move (corner of seams/borders, user lock)
    kComplex = 4,   // non-manifold: neither moves nor receives collapses
};

struct WeldStats {
    uint32_t degenerate = 0;
    uint32_t duplicate = 0;
    uint32_t nonmanifold_edges = 0;  // edges with more than two faces or two faces of the same winding
};

// Fills remap[vertex_count]: every vertex maps to the lowest id with a bit-identical position
// (-0.0 and +0.0 count as one).
void weldPositions(uint32_t* remap, const float* positions, size_t vertex_count, size_t stride,
                   size_t* scratch_bytes);

// Copies the input triangles into corners, dropping triangles that repeat a welded vertex or
// copy another triangle exactly (the same ids in the same winding, any rotation). Zero-area
// triangles with three distinct positions and reversed copies are kept (they close T-junctions
// and two-sided flaps). Returns the face count.
size_t filterTriangles(std::vector<uint32_t>& corners, const uint32_t* indices, size_t index_count,
                       const uint32_t* remap, WeldStats& stats, size_t* scratch_bytes);

// A corner: its welded vertex, and the corner across the edge that faces it (kNone on a border
// or non-manifold edge).
struct Corner {
    uint32_t v;
    uint32_t o;
};

// Fills corners[].o for corners whose .v holds welded vertex ids, and marks vertices touched by
// non-manifold or inconsistently oriented edges in complex[vertex] = 1. The pairing runs on up to
// `threads` threads (0 = hardware threads); the result does not depend on it.
void buildOpposites(std::vector<Corner>& corners, size_t vertex_count, uint8_t* complex, WeldStats& stats,
                    size_t* scratch_bytes, unsigned threads = 1);

}  // namespace gltflod
