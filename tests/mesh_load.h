// A plain triangle-mesh loader for the tests and benchmarks: positions and indices only, read
// with tinygltf, an independent reader that shares no code with gltf-lod's own (src/gltf/read.cpp).
// Not part of the library: only the tests and benchmarks link it (target gltflod_mesh_load).
#pragma once

#include <gltflod.h>

#include <cstdint>
#include <string>
#include <vector>

namespace gltflod {

struct TriangleMesh {
    std::vector<float> positions;  // x,y,z per vertex
    std::vector<uint32_t> indices;
    size_t vertexCount() const { return positions.size() / 3; }
    MeshView view() const { return {positions.data(), positions.size() / 3, 12, indices.data(), indices.size()}; }
};

// Loads every TRIANGLES primitive of every mesh of a .glb, .gltf or gzip-compressed .glb.gz file
// (float positions, any index type or none), concatenated, without node transforms.
// Throws Error naming the file and the glTF object on bad or unsupported input.
TriangleMesh loadTriangleMesh(const std::string& path);

}  // namespace gltflod
