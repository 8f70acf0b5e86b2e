// Internal: where a face is sampled for its folded area (foldedArea in src/shape_metrics.cpp and
// the simplifier's surface-orientation rule, Simplifier::faceFold), so that the metric and the
// rule look at the same points.
#pragma once

#include <cstdint>

namespace gltflod {

// The centroids of the s x s sub-triangles of a face cut into s steps along both edges from its
// first corner, as weights (u, v) of those two edges: (i + 1/3, j + 1/3) / s for the s(s+1)/2
// upright ones, then per (i, j) (i + 2/3, j + 2/3) / s for the s(s-1)/2 inverted ones. T is the
// precision the caller computes in.
template <typename T, typename F>
inline void forEachSubTriangleCentroid(uint32_t s, F&& fn) {
    const T inv = T(1) / T(s);
    for (uint32_t j = 0; j < s; ++j)
        for (uint32_t i = 0; i + j < s; ++i)
            for (int up = 0; up < 2; ++up) {
                if (up == 1 && i + j + 1 >= s) continue;
                const T o = up ? T(2) / T(3) : T(1) / T(3);
                fn((T(i) + o) * inv, (T(j) + o) * inv);
            }
}

}  // namespace gltflod
