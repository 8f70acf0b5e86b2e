// Internal: which vertices of a mesh are one for the simplifier's topology (classes) and what the
// soft attributes cost (SimplifyOptions::vertex_class, vertex_attributes, vertex_uvs).
//
// A mesh's triangle primitives share one vertex space (global id = primitive base + local id).
// Vertices at one position are wedges of one topological vertex. Per wedge:
//   - hard streams decide its class: wedges of one primitive that agree on every hard stream of
//     it (bytes, or numbers within a tolerance) are one class, and an edge whose sides disagree
//     on a class is a seam that only collapses along itself. Wedges of different primitives are
//     never one class, so borders between primitives (materials) never open.
//   - soft streams only cost: unit normals, tangents (xyz at half weight, the handedness w
//     fully), colours; a corner that moves takes the nearest wedge of its class.
//   - the uv stream (the texture coordinates the texture deviation is measured in).
// Which glTF attribute is which (and the tolerances) is decided by the glTF layer
// (src/gltf/mesh_levels.cpp); this file sees numbers only.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace gltflod {

enum class SeamComponent : uint8_t { kInt8, kUint8, kInt16, kUint16, kUint32, kFloat };

// One vertex stream: vertex_count elements of elem_size bytes, each `components` numbers stored
// one after the other as `component` (normalized integers are read as the glTF spec maps them:
// signed to [-1, 1], unsigned to [0, 1]).
struct SeamStream {
    const uint8_t* bytes = nullptr;  // null: absent
    uint32_t elem_size = 0, components = 0;
    SeamComponent component = SeamComponent::kFloat;
    bool normalized = false;
};

struct HardStream {
    SeamStream stream;
    float tolerance = -1;  // < 0: compare bytes; else every number within it
};

// One triangle primitive of the mesh.
struct SeamPrimitive {
    uint32_t base = 0, vertex_count = 0;
    std::vector<HardStream> hard;
    SeamStream normal, tangent, color, uv;  // soft streams and the texture coordinates; each may be absent
};

struct SeamData {
    std::vector<uint32_t> vertex_class;  // per global vertex; empty when every id is its own class
    std::vector<float> attributes;       // per global vertex, attribute_count floats; may be empty
    size_t attribute_count = 0;
    std::vector<float> uvs;              // per global vertex, 2 floats (NaN: no texture); may be empty
    size_t classes = 0;                  // distinct classes (for reports)
};

// positions: x,y,z per global vertex (what the simplifier welds).
SeamData buildSeamData(const std::vector<SeamPrimitive>& prims, const std::vector<float>& positions);

}  // namespace gltflod
