// Draco codec for KHR_draco_mesh_compression. Internal header: flat, glTF-shaped data in and
// out, no Draco types, so the pipeline never sees draco::Mesh.
//
// Encoding builds the draco::Mesh directly (one point per glTF vertex, faces copied as given; no
// TriangleSoupMeshBuilder, which would deduplicate and reorder) and encodes it with
// draco::ExpertEncoder, quantization set per attribute. The result is decoded again, so the caller
// gets exactly what a reader will see: the decoded point and face counts, the dequantized
// POSITION bounds for the accessor min/max, the decoded data for a fallback, and whether the
// point order survived (needed for morph targets, which index points by position in the list).
#pragma once

#include "document.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gltflod {

// One vertex attribute, as a glTF accessor would describe it.
struct DracoAttribute {
    std::string semantic;          // "POSITION", "NORMAL", "TEXCOORD_0", "COLOR_0", "_CUSTOM", ...
    int component_type = kGltfFloat;  // kGltfByte..kGltfFloat
    uint32_t component_count = 3;  // 1..4 (SCALAR..VEC4)
    bool normalized = false;
    // vertex_count * component_count * componentSize(component_type) bytes, tightly packed.
    std::vector<uint8_t> data;
    // Encoding only. Quantization bits (1..30) for float attributes: -1 = the default for the
    // semantic (see DracoOptions), 0 = none (floats stored losslessly). Ignored for integer
    // attributes, which Draco always stores losslessly.
    int quantization_bits = -1;
    // Encoding only, float attributes. Explicit quantization grid: values must lie in
    // [origin, origin + range] per component; quantization_origin has component_count entries.
    // Share one grid between all levels and primitives of a mesh so that they quantize alike
    // (no cracks between primitives, no jumps between levels). Empty = Draco's own grid (the
    // attribute's bounding box).
    std::vector<float> quantization_origin;
    float quantization_range = 0.0f;
};

// A value-initialized DracoOptions is the glTF-Transform default.
struct DracoOptions {
    // Quantization bits by semantic, used when DracoAttribute::quantization_bits is -1.
    int position_bits = 14;
    int normal_bits = 10;
    int texcoord_bits = 12;
    int color_bits = 8;
    int generic_bits = 12;  // TANGENT, WEIGHTS_n and custom attributes (float ones)
    // 0 = best compression / slowest, 10 = fastest; used for both encode and decode speed.
    int speed = 5;
    // Force MESH_SEQUENTIAL_ENCODING (for primitives with morph targets: edgebreaker reorders
    // points, sequential encoding keeps them; DracoEncoded::order_preserved tells).
    bool sequential = false;
};

// A decoded Draco mesh in glTF layout. attributes[i].quantization_* are unused.
struct DracoDecoded {
    uint32_t point_count = 0;        // vertex count of every attribute
    std::vector<DracoAttribute> attributes;
    std::vector<uint32_t> indices;   // 3 * face count
};

struct DracoEncoded {
    std::vector<uint8_t> bytes;      // the bufferView content of KHR_draco_mesh_compression
    std::vector<int> unique_ids;     // per input attribute: the value for extension.attributes
    uint32_t point_count = 0;        // decoded points (accessor count)
    uint32_t face_count = 0;         // decoded faces (index accessor count = 3 * face_count)
    // Dequantized bounds of the decoded POSITION (the accessor min/max); has_position_bounds is
    // false without a float VEC3 POSITION.
    bool has_position_bounds = false;
    float position_min[3] = {0, 0, 0};
    float position_max[3] = {0, 0, 0};
    // True when the decoded mesh has the input's points in the input's order: same point and
    // face counts, identical indices, and every attribute of every point within its quantization
    // step of the input (integer attributes exact). Usually true for sequential encoding, usually
    // false for edgebreaker.
    bool order_preserved = false;
    // What a reader decodes, in the order of the input attributes (for --draco-fallback data).
    DracoDecoded decoded;
};

// Encodes one triangle primitive: vertex_count points, indices.size() / 3 faces. The arguments
// must be valid (a multiple of 3 indices, each < vertex_count; attributes of 1..4 components of
// a glTF component type, data sized as documented on DracoAttribute; at most 30 bits; an
// explicit grid only on a quantized float attribute other than NORMAL, with one origin per
// component and a positive range; speed 0..10): invalid ones are caller bugs, checked with
// assert. Throws gltflod::Error (message without file or glTF object; the caller prefixes
// those) when a value lies outside its explicit grid or when Draco fails.
DracoEncoded encodeDracoMesh(uint32_t vertex_count, const std::vector<DracoAttribute>& attributes,
                             const std::vector<uint32_t>& indices, const DracoOptions& options = {});

// What to take from a decoded Draco mesh: one entry per glTF attribute of the primitive, from
// KHR_draco_mesh_compression.attributes and the primitive's accessors.
struct DracoRequest {
    std::string semantic;
    int unique_id = -1;
    // The accessor's component type and count; 0 = as Draco stored them. Values are converted
    // when the stored type differs (integer to float as a normalized value if normalized is set).
    int component_type = 0;
    uint32_t component_count = 0;
    bool normalized = false;  // as declared by the glTF accessor, copied to the result
};

// Decodes a KHR_draco_mesh_compression bufferView (size bytes at data) into glTF-layout
// attributes (in request order) and triangle indices. Throws gltflod::Error when the data is not
// a Draco triangle mesh or a requested unique id is missing.
DracoDecoded decodeDracoMesh(const uint8_t* data, size_t size, const std::vector<DracoRequest>& requests);

}  // namespace gltflod
