// Internal: nearest-face queries on a fixed triangle set, in float. The simplifier keeps one over
// its input surface, so that a collapse can ask which way the original faces next to its new
// faces point (SimplifyOptions::surface_orientation). Not part of the public API.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gltflod {

struct FaceBvh {
    // A box over faces [first, first + count) in leaf order; an inner node has count 0 and its
    // children at first and first + 1 (stored together).
    struct Node {
        float lo[3], hi[3];
        uint32_t first, count;
        // Bounds of the unit normals' components under the node, in 127ths, rounded outward by
        // one more step (facingAwayWithin prunes the nodes all of whose faces face one way).
        int8_t nlo[3], nhi[3];
    };
    std::vector<Node> nodes;
    std::vector<float> corners;  // 9 per face, in leaf order
    std::vector<float> normals;  // unit, 3 per face, in leaf order
    float scale = 0;             // the largest |coordinate| of a corner: the size of rounding errors
    size_t bytes() const { return nodes.capacity() * sizeof(Node) + (corners.capacity() + normals.capacity()) * 4; }
};

// The faces (3 vertex ids each into positions, `stride` bytes apart) with non-zero area.
// *scratch_bytes (when given): the most the build holds besides the result. on_face (when
// given, one entry per vertex id): set to 1 for every corner of a face the tree holds.
FaceBvh buildFaceBvh(const uint32_t* indices, size_t face_count, const float* positions, size_t stride,
                     size_t* scratch_bytes = nullptr, uint8_t* on_face = nullptr);

// Distance from p to triangle (a, b, c): closest point by Voronoi regions (Ericson, RTCD 5.1.5).
float pointTriangleDistance(const float p[3], const float a[3], const float b[3], const float c[3]);

// Scratch of nearestFaceAlignment, and the nearest face of its last query: queries at points
// close together (the samples of one face) start from it, which prunes most of the tree at once.
struct FaceQuery {
    struct Candidate {
        float d, cos;
        uint32_t face;
    };
    std::vector<Candidate> near;
    uint32_t last = ~0u;  // leaf-order index of the last query's nearest face
    uint64_t distances = 0;  // point-to-face distances computed by the queries so far
};

// The face nearest to p; among the faces within `tol` of the nearest distance, the one whose unit
// normal is closest to `n` (so that back-to-back faces of the input never read as a fold; ties go
// to the first in leaf order). Returns the dot product of that face's normal with n, or 1 when the
// set is empty. The answer depends on p, n and tol only, not on q's last face.
float nearestFaceAlignment(const FaceBvh& bvh, const float p[3], const float n[3], float tol, FaceQuery& q);

// Whether a face whose unit normal points away from n (dot3(n, normal) < 0, as
// nearestFaceAlignment computes it) has its bounding box within `reach` of the box [lo, hi].
// false proves that nearestFaceAlignment returns at least 0 at every point of the box whose
// nearest face is within reach - tol of it: every face it weighs there faces n's way.
bool facingAwayWithin(const FaceBvh& bvh, const float lo[3], const float hi[3], const float n[3], float reach);

}  // namespace gltflod
