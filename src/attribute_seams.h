// Internal: which vertex attributes of a mesh make seams for the simplifier and which only cost.
//
// A mesh's triangle primitives share one vertex space (global id = primitive base + local id).
// Vertices at one position are wedges of one topological vertex. Per wedge:
//   - hard attributes decide its class (SimplifyOptions::vertex_class): wedges of one class are
//     one for topology, and an edge whose sides disagree on a class is a seam that only
//     collapses along itself. Hard: the primitive (so borders between materials never open),
//     the texture coordinates some texture of the material reads (within 1/8192), JOINTS_n
//     (exact) and WEIGHTS_n (within 1/1000), morph-target POSITION deltas (within 1e-5 of the
//     mesh's diagonal) and custom attributes (_NAME, exact).
//   - soft attributes only cost (SimplifyOptions::vertex_attributes): NORMAL (not with
//     KHR_materials_unlit), TANGENT when the material has a normal map or anisotropy, COLOR_0.
//     A corner that moves takes the nearest wedge of its class, so a flat-shading crease or a
//     per-corner tangent never locks a vertex.
//   - everything else (texture coordinates no texture reads, COLOR_1+, ...) plays no part; a
//     level may show any of the wedges such attributes tell apart, byte for byte.
// With keep_seams, every difference in any attribute or target byte is a hard seam (the strict
// behaviour of earlier versions) and nothing is soft.
#pragma once

#include "scene.h"

#include <string>
#include <utility>
#include <vector>

namespace gltflod {

// One triangle primitive of the mesh, as the pipeline read it.
struct SeamPrimitive {
    const Json* material = nullptr;  // null: the default material
    uint32_t base = 0, vertex_count = 0;
    std::vector<std::pair<std::string, const AccessorData*>> attributes;
    std::vector<std::vector<std::pair<std::string, const AccessorData*>>> targets;
};

struct SeamData {
    std::vector<uint32_t> vertex_class;  // per global vertex; empty when every id is its own class
    std::vector<float> attributes;       // per global vertex, attribute_count floats; may be empty
    size_t attribute_count = 0;
    std::vector<float> uvs;              // per global vertex, 2 floats (NaN: no texture); may be empty
    size_t classes = 0;                  // distinct classes (for reports)
};

// positions: x,y,z per global vertex (what the simplifier welds); diagonal: of the mesh.
SeamData buildSeamData(const std::vector<SeamPrimitive>& prims, const std::vector<float>& positions, float diagonal,
                       bool keep_seams);

}  // namespace gltflod
