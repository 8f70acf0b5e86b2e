// Draco encode/decode for KHR_draco_mesh_compression; contract in draco_io.h. How libdraco is
// linked, and why, is explained once, in CMakeLists.txt.
#include "draco_io.h"

#include <draco/compression/config/compression_shared.h>
#include <draco/compression/decode.h>
#include <draco/compression/expert_encode.h>
#include <draco/core/decoder_buffer.h>
#include <draco/core/encoder_buffer.h>
#include <draco/mesh/mesh.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>

namespace gltflod {

namespace {

draco::DataType dracoType(int component_type) {
    switch (component_type) {
        case kGltfByte: return draco::DT_INT8;
        case kGltfUnsignedByte: return draco::DT_UINT8;
        case kGltfShort: return draco::DT_INT16;
        case kGltfUnsignedShort: return draco::DT_UINT16;
        case kGltfUnsignedInt: return draco::DT_UINT32;
        case kGltfFloat: return draco::DT_FLOAT32;
        default: return draco::DT_INVALID;
    }
}

// 0 for Draco types glTF has no component type for (they are converted to float on decode).
int gltfType(draco::DataType data_type) {
    switch (data_type) {
        case draco::DT_INT8: return kGltfByte;
        case draco::DT_UINT8: return kGltfUnsignedByte;
        case draco::DT_INT16: return kGltfShort;
        case draco::DT_UINT16: return kGltfUnsignedShort;
        case draco::DT_UINT32: return kGltfUnsignedInt;
        case draco::DT_FLOAT32: return kGltfFloat;
        default: return 0;
    }
}

// TANGENT goes in as GENERIC: Draco's TANGENT type is a transcoder-only bitstream extension that
// the released decoders (draco3d, three.js, Babylon) do not know.
draco::GeometryAttribute::Type dracoSemantic(const std::string& semantic) {
    if (semantic == "POSITION") return draco::GeometryAttribute::POSITION;
    if (semantic == "NORMAL") return draco::GeometryAttribute::NORMAL;
    if (startsWith(semantic, "TEXCOORD_")) return draco::GeometryAttribute::TEX_COORD;
    if (startsWith(semantic, "COLOR_")) return draco::GeometryAttribute::COLOR;
    return draco::GeometryAttribute::GENERIC;
}

int defaultBits(draco::GeometryAttribute::Type type, const DracoOptions& options) {
    switch (type) {
        case draco::GeometryAttribute::POSITION: return options.position_bits;
        case draco::GeometryAttribute::NORMAL: return options.normal_bits;
        case draco::GeometryAttribute::TEX_COORD: return options.texcoord_bits;
        case draco::GeometryAttribute::COLOR: return options.color_bits;
        default: return options.generic_bits;
    }
}

// How far a decoded float may be from its input: half a grid step in theory; a whole step plus
// float rounding leaves room for Draco's own grid being slightly wider than the bounding box.
// Normals go through the octahedral transform, whose step on the sphere is about twice the step
// of the square [-1,1]^2 grid.
float floatTolerance(const DracoAttribute& a, bool is_normal, int bits, uint32_t vertex_count) {
    const float* v = reinterpret_cast<const float*>(a.data.data());
    size_t n = size_t(vertex_count) * a.component_count;
    float magnitude = 0.0f;
    for (size_t i = 0; i < n; ++i) magnitude = std::max(magnitude, std::fabs(v[i]));
    float rounding = 1e-6f * std::max(magnitude, 1.0f);
    if (bits <= 0) return 0.0f;
    float levels = float((1u << bits) - 1u);
    if (is_normal) return 4.0f / levels + rounding;
    float range = a.quantization_range;
    if (a.quantization_origin.empty()) {
        range = 0.0f;
        for (uint32_t c = 0; c < a.component_count; ++c) {
            float lo = std::numeric_limits<float>::max(), hi = -lo;
            for (uint32_t i = 0; i < vertex_count; ++i) {
                lo = std::min(lo, v[size_t(i) * a.component_count + c]);
                hi = std::max(hi, v[size_t(i) * a.component_count + c]);
            }
            if (vertex_count) range = std::max(range, hi - lo);
        }
    }
    return range / levels + rounding;
}

// Copies one decoded attribute into glTF layout, converting when the requested type differs.
template <typename T>
void convertAttribute(const draco::PointAttribute& pa, uint32_t point_count, uint32_t components, uint8_t* out) {
    T* dst = reinterpret_cast<T*>(out);
    for (uint32_t p = 0; p < point_count; ++p) {
        draco::AttributeValueIndex avi = pa.mapped_index(draco::PointIndex(p));
        if (!pa.ConvertValue<T>(avi, int8_t(components), dst + size_t(p) * components))
            throw Error("Draco: cannot convert attribute values of unique id " + std::to_string(pa.unique_id()));
    }
}

void extractAttribute(const draco::PointAttribute& pa, uint32_t point_count, DracoAttribute& out) {
    size_t elem = componentSize(out.component_type) * out.component_count;
    out.data.assign(size_t(point_count) * elem, 0);
    // Same type and width: the attribute buffer already holds glTF bytes.
    if (gltfType(pa.data_type()) == out.component_type && uint32_t(pa.num_components()) == out.component_count) {
        for (uint32_t p = 0; p < point_count; ++p) {
            draco::AttributeValueIndex avi = pa.mapped_index(draco::PointIndex(p));
            std::memcpy(out.data.data() + size_t(p) * elem, pa.GetAddress(avi), elem);
        }
        return;
    }
    switch (out.component_type) {
        case kGltfByte: convertAttribute<int8_t>(pa, point_count, out.component_count, out.data.data()); break;
        case kGltfUnsignedByte: convertAttribute<uint8_t>(pa, point_count, out.component_count, out.data.data()); break;
        case kGltfShort: convertAttribute<int16_t>(pa, point_count, out.component_count, out.data.data()); break;
        case kGltfUnsignedShort: convertAttribute<uint16_t>(pa, point_count, out.component_count, out.data.data()); break;
        case kGltfUnsignedInt: convertAttribute<uint32_t>(pa, point_count, out.component_count, out.data.data()); break;
        default: convertAttribute<float>(pa, point_count, out.component_count, out.data.data()); break;
    }
}

std::unique_ptr<draco::Mesh> decodeMesh(const uint8_t* data, size_t size) {
    draco::DecoderBuffer buffer;
    buffer.Init(reinterpret_cast<const char*>(data), size);
    auto type = draco::Decoder::GetEncodedGeometryType(&buffer);
    if (!type.ok()) throw Error("Draco: not a Draco bitstream (" + type.status().error_msg_string() + ")");
    if (type.value() != draco::TRIANGULAR_MESH) throw Error("Draco: the bitstream is a point cloud, not a triangle mesh");
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
    if (!decoded.ok()) throw Error("Draco: cannot decode the mesh (" + decoded.status().error_msg_string() + ")");
    return std::move(decoded).value();
}

DracoDecoded fromDracoMesh(const draco::Mesh& mesh, const std::vector<DracoRequest>& requests) {
    DracoDecoded out;
    out.point_count = mesh.num_points();
    out.indices.resize(size_t(mesh.num_faces()) * 3);
    for (uint32_t f = 0; f < mesh.num_faces(); ++f) {
        const draco::Mesh::Face& face = mesh.face(draco::FaceIndex(f));
        for (int k = 0; k < 3; ++k) out.indices[size_t(f) * 3 + k] = face[k].value();
    }
    out.attributes.resize(requests.size());
    for (size_t i = 0; i < requests.size(); ++i) {
        const DracoRequest& r = requests[i];
        const draco::PointAttribute* pa = mesh.GetAttributeByUniqueId(uint32_t(r.unique_id));
        if (r.unique_id < 0 || !pa)
            throw Error("Draco: attribute " + r.semantic + ": no attribute with unique id " + std::to_string(r.unique_id));
        DracoAttribute& a = out.attributes[i];
        a.semantic = r.semantic;
        a.normalized = r.normalized;
        a.component_type = r.component_type ? r.component_type : gltfType(pa->data_type());
        if (a.component_type == 0) a.component_type = kGltfFloat;
        a.component_count = r.component_count ? r.component_count : uint32_t(pa->num_components());
        if (componentSize(a.component_type) == 0)
            throw Error("Draco: attribute " + r.semantic + ": invalid component type " + std::to_string(a.component_type));
        if (a.component_count < 1 || a.component_count > 4 || a.component_count != uint32_t(pa->num_components()))
            throw Error("Draco: attribute " + r.semantic + ": " + std::to_string(pa->num_components()) +
                        " components decoded, " + std::to_string(a.component_count) + " expected");
        extractAttribute(*pa, out.point_count, a);
    }
    return out;
}

// encodeDracoMesh's encoding half: out->bytes and out->unique_ids, and the quantization bits per
// attribute. Its own function so that the draco::Mesh, the encoder and its buffer are freed before
// the bytes are decoded again: two meshes' worth of Draco's data never coexist (peak memory).
void encodeBytes(uint32_t vertex_count, const std::vector<DracoAttribute>& attributes, const std::vector<uint32_t>& indices,
                 const DracoOptions& options, DracoEncoded* out, std::vector<int>* bits) {
    // One point per glTF vertex, faces as given: no deduplication, so the point ids are the
    // vertex ids (sequential encoding keeps them; edgebreaker renumbers).
    draco::Mesh mesh;
    mesh.set_num_points(vertex_count);
    size_t face_count = indices.size() / 3;
    mesh.SetNumFaces(face_count);
    for (size_t f = 0; f < face_count; ++f) {
        draco::Mesh::Face face;
        for (int k = 0; k < 3; ++k) face[k] = draco::PointIndex(indices[f * 3 + k]);
        mesh.SetFace(draco::FaceIndex(uint32_t(f)), face);
    }

    std::vector<int> attribute_ids(attributes.size());
    for (size_t i = 0; i < attributes.size(); ++i) {
        const DracoAttribute& a = attributes[i];
        draco::DataType dt = dracoType(a.component_type);
        size_t elem = componentSize(a.component_type) * a.component_count;
        std::string what = "Draco: attribute " + a.semantic + ": ";
        assert(dt != draco::DT_INVALID && a.component_count >= 1 && a.component_count <= 4 && a.data.size() == elem * vertex_count);
        draco::GeometryAttribute::Type type = dracoSemantic(a.semantic);
        draco::GeometryAttribute ga;
        ga.Init(type, nullptr, uint8_t(a.component_count), dt, a.normalized, int64_t(elem), 0);
        int id = mesh.AddAttribute(ga, true, vertex_count);
        if (id < 0) throw Error(what + "Draco refused the attribute");
        if (vertex_count) mesh.attribute(id)->buffer()->Write(0, a.data.data(), a.data.size());
        attribute_ids[i] = id;
        // Only float attributes are quantized; integer ones are stored losslessly.
        if (dt == draco::DT_FLOAT32) {
            (*bits)[i] = a.quantization_bits < 0 ? defaultBits(type, options) : a.quantization_bits;
            assert((*bits)[i] <= 30);
        }
        if (!a.quantization_origin.empty()) {
            assert(dt == draco::DT_FLOAT32 && type != draco::GeometryAttribute::NORMAL && (*bits)[i] > 0);
            assert(a.quantization_origin.size() == a.component_count && a.quantization_range > 0.0f);
            // Values outside the grid (e.g. not finite) would wrap in the quantizer, so refuse them.
            const float* v = reinterpret_cast<const float*>(a.data.data());
            float slack = 1e-6f * std::max(1.0f, a.quantization_range);
            for (uint32_t p = 0; p < vertex_count; ++p)
                for (uint32_t c = 0; c < a.component_count; ++c) {
                    float x = v[size_t(p) * a.component_count + c], o = a.quantization_origin[c];
                    if (!(x >= o - slack && x <= o + a.quantization_range + slack))
                        throw Error(what + "vertex " + std::to_string(p) + " lies outside the quantization grid");
                }
        }
    }

    // Share equal attribute values between points (the point count and ids stay): edgebreaker
    // finds the mesh's connectivity through shared POSITION values, so without this every
    // UV or normal seam would cut the mesh apart and cost ~35% more bytes (CesiumMilkTruck).
    if (!mesh.DeduplicateAttributeValues()) throw Error("Draco: attribute deduplication failed");
    draco::ExpertEncoder encoder(mesh);
    encoder.SetSpeedOptions(options.speed, options.speed);
    if (options.sequential) encoder.SetEncodingMethod(draco::MESH_SEQUENTIAL_ENCODING);
    for (size_t i = 0; i < attributes.size(); ++i) {
        const DracoAttribute& a = attributes[i];
        if ((*bits)[i] <= 0) continue;
        if (!a.quantization_origin.empty())
            encoder.SetAttributeExplicitQuantization(attribute_ids[i], (*bits)[i], int(a.component_count),
                                                     a.quantization_origin.data(), a.quantization_range);
        else
            encoder.SetAttributeQuantization(attribute_ids[i], (*bits)[i]);
    }
    draco::EncoderBuffer buffer;
    draco::Status status = encoder.EncodeToBuffer(&buffer);
    if (!status.ok()) throw Error("Draco: encoding failed (" + status.error_msg_string() + ")");

    out->bytes.assign(reinterpret_cast<const uint8_t*>(buffer.data()),
                      reinterpret_cast<const uint8_t*>(buffer.data()) + buffer.size());
    for (size_t i = 0; i < attributes.size(); ++i) out->unique_ids[i] = int(mesh.attribute(attribute_ids[i])->unique_id());
}
}  // namespace

DracoEncoded encodeDracoMesh(uint32_t vertex_count, const std::vector<DracoAttribute>& attributes,
                             const std::vector<uint32_t>& indices, const DracoOptions& options) {
    // Caller bugs, not properties of the data: see the contract in draco_io.h.
    assert(indices.size() % 3 == 0 && options.speed >= 0 && options.speed <= 10);
    assert(std::all_of(indices.begin(), indices.end(), [&](uint32_t idx) { return idx < vertex_count; }));

    DracoEncoded out;
    std::vector<int> bits(attributes.size(), 0);
    out.unique_ids.resize(attributes.size());
    encodeBytes(vertex_count, attributes, indices, options, &out, &bits);
    std::vector<DracoRequest> requests(attributes.size());
    for (size_t i = 0; i < attributes.size(); ++i)
        requests[i] = {attributes[i].semantic, out.unique_ids[i], attributes[i].component_type,
                       attributes[i].component_count, attributes[i].normalized};

    // Decode what was written: readers see these counts and values, not the input's.
    out.decoded = fromDracoMesh(*decodeMesh(out.bytes.data(), out.bytes.size()), requests);
    out.point_count = out.decoded.point_count;
    out.face_count = uint32_t(out.decoded.indices.size() / 3);

    for (size_t i = 0; i < attributes.size(); ++i) {
        const DracoAttribute& d = out.decoded.attributes[i];
        if (attributes[i].semantic != "POSITION" || d.component_type != kGltfFloat || d.component_count != 3) continue;
        out.has_position_bounds = out.point_count > 0;
        const float* v = reinterpret_cast<const float*>(d.data.data());
        for (int c = 0; c < 3; ++c) {
            out.position_min[c] = out.point_count ? std::numeric_limits<float>::max() : 0.0f;
            out.position_max[c] = out.point_count ? -std::numeric_limits<float>::max() : 0.0f;
        }
        for (uint32_t p = 0; p < out.point_count; ++p)
            for (int c = 0; c < 3; ++c) {
                out.position_min[c] = std::min(out.position_min[c], v[size_t(p) * 3 + c]);
                out.position_max[c] = std::max(out.position_max[c], v[size_t(p) * 3 + c]);
            }
        break;
    }

    // Same points in the same order: counts, indices, then every value within its step.
    out.order_preserved = out.point_count == vertex_count && out.decoded.indices == indices;
    for (size_t i = 0; i < attributes.size() && out.order_preserved; ++i) {
        const DracoAttribute& a = attributes[i];
        const DracoAttribute& d = out.decoded.attributes[i];
        if (a.component_type != kGltfFloat || bits[i] <= 0) {
            out.order_preserved = a.data == d.data;
            continue;
        }
        float tol = floatTolerance(a, dracoSemantic(a.semantic) == draco::GeometryAttribute::NORMAL, bits[i], vertex_count);
        const float* x = reinterpret_cast<const float*>(a.data.data());
        const float* y = reinterpret_cast<const float*>(d.data.data());
        for (size_t k = 0, n = size_t(vertex_count) * a.component_count; k < n; ++k)
            if (!(std::fabs(x[k] - y[k]) <= tol)) {
                out.order_preserved = false;
                break;
            }
    }
    return out;
}

DracoDecoded decodeDracoMesh(const uint8_t* data, size_t size, const std::vector<DracoRequest>& requests) {
    std::unique_ptr<draco::Mesh> mesh = decodeMesh(data, size);
    return fromDracoMesh(*mesh, requests);
}

}  // namespace gltflod
