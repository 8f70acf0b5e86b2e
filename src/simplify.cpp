// PLACEHOLDER while the SESIMP core is written: returns the input for every level.
#include "gltflod.h"
namespace gltflod {
std::vector<LodLevel> simplifyChain(const uint32_t* indices, size_t index_count, const float*, size_t, size_t,
                                    const uint32_t*, size_t target_count, const SimplifyOptions&, SimplifyStats*) {
    std::vector<LodLevel> out(target_count);
    for (auto& l : out) { l.indices.assign(indices, indices + index_count); l.triangle_count = uint32_t(index_count / 3); }
    return out;
}
LodLevel simplify(const uint32_t* indices, size_t index_count, const float* positions, size_t vertex_count,
                  size_t positions_stride, uint32_t target_triangles, const SimplifyOptions& options, SimplifyStats* stats) {
    return simplifyChain(indices, index_count, positions, vertex_count, positions_stride, &target_triangles, 1, options, stats)[0];
}
}
