// EXT_meshopt_compression / KHR_meshopt_compression bufferView codec, see meshopt_io.h and the
// extension spec (KhronosGroup/glTF extensions/2.0/Vendor/EXT_meshopt_compression, "JSON schema
// updates" for the validity rules, Appendix A for the bitstreams, Appendix B for the filters).
#include "meshopt_io.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>

namespace gltflod {

namespace {

const char* const kExtNames[] = {"KHR_meshopt_compression", "EXT_meshopt_compression"};

// Reads an optional non-negative integer property; "" on success.
std::string readUint(const Json& obj, const char* key, bool required, uint64_t& value, const std::string& where) {
    auto it = obj.find(key);
    if (it == obj.end()) {
        if (required) return located(where, "", std::string(key) + " is missing");
        return "";
    }
    if (it->is_number_unsigned()) {
        value = it->get<uint64_t>();
        return "";
    }
    if (it->is_number_integer() && it->get<int64_t>() >= 0) {
        value = uint64_t(it->get<int64_t>());
        return "";
    }
    return located(where, "", std::string(key) + " is not a non-negative integer");
}

std::string hex(unsigned v) {
    const char* digits = "0123456789abcdef";
    std::string s = "0x";
    s += digits[(v >> 4) & 15];
    s += digits[v & 15];
    return s;
}

}  // namespace

std::string meshoptStrideRule(MeshoptMode mode, MeshoptFilter filter, uint64_t stride) {
    if (mode == MeshoptMode::Attributes) {
        if (stride == 0 || stride % 4 != 0 || stride > 256)
            return "byteStride " + std::to_string(stride) + " is not a multiple of 4 in 4..256 (mode ATTRIBUTES)";
    } else {
        if (stride != 2 && stride != 4)
            return "byteStride " + std::to_string(stride) + " must be 2 or 4 (mode " + meshoptModeName(mode) + ")";
        if (filter != MeshoptFilter::None)
            return std::string("filter ") + meshoptFilterName(filter) + " is not allowed with mode " + meshoptModeName(mode);
    }
    if (filter == MeshoptFilter::Octahedral && stride != 4 && stride != 8)
        return "byteStride " + std::to_string(stride) + " must be 4 or 8 (filter OCTAHEDRAL)";
    if (filter == MeshoptFilter::Quaternion && stride != 8)
        return "byteStride " + std::to_string(stride) + " must be 8 (filter QUATERNION)";
    // EXPONENTIAL: a multiple of 4, already implied by mode ATTRIBUTES.
    return "";
}

namespace {

Json extensionJson(size_t byte_length, size_t stride, size_t count, MeshoptMode mode, MeshoptFilter filter) {
    Json ext = Json::object();
    ext["buffer"] = 0;
    ext["byteOffset"] = 0;
    ext["byteLength"] = byte_length;
    ext["byteStride"] = stride;
    ext["mode"] = meshoptModeName(mode);
    ext["count"] = count;
    if (filter != MeshoptFilter::None) ext["filter"] = meshoptFilterName(filter);
    return ext;
}

}  // namespace

const char* meshoptModeName(MeshoptMode mode) {
    switch (mode) {
        case MeshoptMode::Attributes: return "ATTRIBUTES";
        case MeshoptMode::Triangles: return "TRIANGLES";
        case MeshoptMode::Indices: return "INDICES";
    }
    return "?";
}

const char* meshoptFilterName(MeshoptFilter filter) {
    switch (filter) {
        case MeshoptFilter::None: return "NONE";
        case MeshoptFilter::Octahedral: return "OCTAHEDRAL";
        case MeshoptFilter::Quaternion: return "QUATERNION";
        case MeshoptFilter::Exponential: return "EXPONENTIAL";
    }
    return "?";
}

// ---------------------------------------------------------------------------------------------
// Decoding
// ---------------------------------------------------------------------------------------------

const Json* findMeshoptExtension(const Json& buffer_view, const char** extension_name) {
    if (!buffer_view.is_object()) return nullptr;
    auto exts = buffer_view.find("extensions");
    if (exts == buffer_view.end() || !exts->is_object()) return nullptr;
    for (const char* name : kExtNames) {
        auto it = exts->find(name);
        if (it != exts->end()) {
            if (extension_name) *extension_name = name;
            return &*it;
        }
    }
    return nullptr;
}

bool isMeshoptFallbackBuffer(const Json& buffer) {
    if (!buffer.is_object()) return false;
    auto exts = buffer.find("extensions");
    if (exts == buffer.end() || !exts->is_object()) return false;
    for (const char* name : kExtNames) {
        auto it = exts->find(name);
        if (it == exts->end() || !it->is_object()) continue;
        auto fb = it->find("fallback");
        if (fb != it->end() && fb->is_boolean() && fb->get<bool>()) return true;
    }
    return false;
}

std::string parseMeshoptView(const Json& buffer_view, const std::string& where, MeshoptView& view) {
    view = MeshoptView{};
    const char* name = nullptr;
    const Json* ext = findMeshoptExtension(buffer_view, &name);
    if (!ext) return located(where, "", "has no EXT_meshopt_compression or KHR_meshopt_compression extension");
    view.extension_name = name;
    if (!ext->is_object()) return located(where, "", std::string(name) + " is not an object");
    const std::string at = located(where, "", name);

    uint64_t buffer = 0, stride = 0;
    std::string err;
    if (!(err = readUint(*ext, "buffer", true, buffer, at)).empty()) return err;
    if (!(err = readUint(*ext, "byteOffset", false, view.byte_offset, at)).empty()) return err;
    if (!(err = readUint(*ext, "byteLength", true, view.byte_length, at)).empty()) return err;
    if (!(err = readUint(*ext, "byteStride", true, stride, at)).empty()) return err;
    if (!(err = readUint(*ext, "count", true, view.count, at)).empty()) return err;
    if (buffer > UINT32_MAX) return located(at, "", "buffer " + std::to_string(buffer) + " is out of range");
    view.buffer = uint32_t(buffer);

    auto mode = ext->find("mode");
    if (mode == ext->end()) return located(at, "", "mode is missing");
    if (!mode->is_string()) return located(at, "", "mode is not a string");
    const std::string mode_name = mode->get<std::string>();
    if (mode_name == "ATTRIBUTES") view.mode = MeshoptMode::Attributes;
    else if (mode_name == "TRIANGLES") view.mode = MeshoptMode::Triangles;
    else if (mode_name == "INDICES") view.mode = MeshoptMode::Indices;
    else return located(at, "", "unknown mode \"" + mode_name + "\"");

    auto filter = ext->find("filter");
    if (filter != ext->end()) {
        if (!filter->is_string()) return located(at, "", "filter is not a string");
        const std::string filter_name = filter->get<std::string>();
        if (filter_name == "NONE") view.filter = MeshoptFilter::None;
        else if (filter_name == "OCTAHEDRAL") view.filter = MeshoptFilter::Octahedral;
        else if (filter_name == "QUATERNION") view.filter = MeshoptFilter::Quaternion;
        else if (filter_name == "EXPONENTIAL") view.filter = MeshoptFilter::Exponential;
        else if (filter_name == "COLOR")
            return located(at, "", "filter COLOR (KHR_meshopt_compression) is not supported by meshoptimizer " +
                   std::to_string(MESHOPTIMIZER_VERSION / 1000) + "." + std::to_string(MESHOPTIMIZER_VERSION % 1000 / 10));
        else return located(at, "", "unknown filter \"" + filter_name + "\"");
    }

    if (!(err = meshoptStrideRule(view.mode, view.filter, stride)).empty()) return located(at, "", err);
    view.byte_stride = uint32_t(stride);
    if (view.mode == MeshoptMode::Triangles && view.count % 3 != 0)
        return located(at, "", "count " + std::to_string(view.count) + " is not a multiple of 3 (mode TRIANGLES)");

    // The parent bufferView: its byteLength is the decoded size, its byteStride (if any) matches.
    uint64_t view_length = 0, view_stride = 0;
    if (!(err = readUint(buffer_view, "byteLength", true, view_length, where)).empty()) return err;
    if (buffer_view.contains("byteStride")) {
        if (!(err = readUint(buffer_view, "byteStride", true, view_stride, where)).empty()) return err;
        if (view_stride != stride)
            return located(where, "", "byteStride " + std::to_string(view_stride) + " differs from " + name + ".byteStride " +
                   std::to_string(stride));
    }
    if (view.count > view_length / stride || view.count * stride != view_length)
        return located(at, "", "count " + std::to_string(view.count) + " x byteStride " + std::to_string(stride) + " != bufferView.byteLength " +
               std::to_string(view_length));
    return "";
}

std::string decodeMeshopt(const MeshoptView& view, const uint8_t* source, size_t source_size, const std::string& where,
                          std::vector<uint8_t>& out) {
    out.clear();
    const std::string at = located(where, "", view.extension_name);
    const uint64_t stride = view.byte_stride, count = view.count;
    // Re-check what parseMeshoptView guarantees, so a hand-filled MeshoptView cannot reach an
    // assert inside meshoptimizer.
    std::string err = meshoptStrideRule(view.mode, view.filter, stride);
    if (!err.empty()) return located(at, "", err);
    if (view.mode == MeshoptMode::Triangles && count % 3 != 0) return located(at, "", "count is not a multiple of 3");
    if (count > std::numeric_limits<uint64_t>::max() / 256 / stride) return located(at, "", "count " + std::to_string(count) + " is too large");

    if (view.byte_offset > source_size || view.byte_length > source_size - view.byte_offset)
        return located(at, "", "byteOffset " + std::to_string(view.byte_offset) + " + byteLength " + std::to_string(view.byte_length) +
               " exceeds buffer " + std::to_string(view.buffer) + " (" + std::to_string(source_size) + " bytes)");
    if (view.byte_length == 0) return located(at, "", "byteLength is 0");
    const uint8_t* data = source + view.byte_offset;
    const size_t length = size_t(view.byte_length);

    // Plausibility of the decoded size before allocating it: the attribute codec spends at least
    // 2 header bits per byte per group of 16 elements (decoded <= 64 x compressed), the triangle
    // codec one code byte per triangle, the index codec at least one byte per index. A bogus
    // count cannot make us allocate gigabytes for a few compressed bytes.
    const uint64_t decoded_size = count * stride;
    uint64_t max_decoded = 0;
    if (view.mode == MeshoptMode::Attributes) max_decoded = 64 * uint64_t(length);
    else if (view.mode == MeshoptMode::Triangles) max_decoded = 3 * stride * uint64_t(length);
    else max_decoded = stride * uint64_t(length);
    if (decoded_size > max_decoded)
        return located(at, "", std::to_string(view.byte_length) + " compressed bytes cannot hold " + std::to_string(count) +
               " elements of " + std::to_string(stride) + " bytes (data truncated or count wrong)");

    // Check the header byte ourselves: meshoptimizer's error codes do not say what is wrong.
    const unsigned header = data[0];
    const char* codec = nullptr;
    unsigned expected = 0, max_version = 0;
    if (view.mode == MeshoptMode::Attributes) codec = "attribute", expected = 0xa0, max_version = 0;
    else if (view.mode == MeshoptMode::Triangles) codec = "triangle", expected = 0xe0, max_version = 1;
    else codec = "index sequence", expected = 0xd0, max_version = 1;
    if ((header & 0xf0) != expected)
        return located(at, "", "header byte " + hex(header) + " is not a meshopt " + codec + " stream (mode " + meshoptModeName(view.mode) + ")");
    if ((header & 0x0f) > max_version)
        return located(at, "", std::string() + codec + " codec version " + std::to_string(header & 0x0f) + " is not supported by meshoptimizer " +
               std::to_string(MESHOPTIMIZER_VERSION / 1000) + "." + std::to_string(MESHOPTIMIZER_VERSION % 1000 / 10) +
               " (the newest it decodes is " + std::to_string(max_version) + ")");

    out.resize(size_t(decoded_size));
    int rc = 0;
    const char* function = "";
    if (view.mode == MeshoptMode::Attributes) {
        function = "meshopt_decodeVertexBuffer";
        rc = meshopt_decodeVertexBuffer(out.data(), size_t(count), size_t(stride), data, length);
    } else if (view.mode == MeshoptMode::Triangles) {
        function = "meshopt_decodeIndexBuffer";
        rc = meshopt_decodeIndexBuffer(out.data(), size_t(count), size_t(stride), data, length);
    } else {
        function = "meshopt_decodeIndexSequence";
        rc = meshopt_decodeIndexSequence(out.data(), size_t(count), size_t(stride), data, length);
    }
    if (rc != 0) {
        out.clear();
        return located(at, "", std::string("malformed or truncated ") + codec + " data (" + function + " returned " + std::to_string(rc) + ")");
    }

    // Filters run in place on the decoded elements (Appendix B).
    switch (view.filter) {
        case MeshoptFilter::None: break;
        case MeshoptFilter::Octahedral: meshopt_decodeFilterOct(out.data(), size_t(count), size_t(stride)); break;
        case MeshoptFilter::Quaternion: meshopt_decodeFilterQuat(out.data(), size_t(count), size_t(stride)); break;
        case MeshoptFilter::Exponential: meshopt_decodeFilterExp(out.data(), size_t(count), size_t(stride)); break;
    }
    return "";
}

std::string decodeMeshoptBufferView(const Json& buffer_view, const std::vector<std::vector<uint8_t>>& buffers,
                                    const std::string& where, std::vector<uint8_t>& out) {
    out.clear();
    MeshoptView view;
    std::string err = parseMeshoptView(buffer_view, where, view);
    if (!err.empty()) return err;
    if (view.buffer >= buffers.size())
        return located(where, "", std::string() + view.extension_name + ".buffer " + std::to_string(view.buffer) + " does not exist (" +
               std::to_string(buffers.size()) + " buffers)");
    const std::vector<uint8_t>& source = buffers[view.buffer];
    return decodeMeshopt(view, source.data(), source.size(), where, out);
}

// ---------------------------------------------------------------------------------------------
// Encoding
// ---------------------------------------------------------------------------------------------

MeshoptEncoded encodeMeshoptAttributes(const void* bytes, size_t count, size_t stride, MeshoptFilter filter) {
    assert(meshoptStrideRule(MeshoptMode::Attributes, filter, stride).empty() && count > 0 && bytes);
    MeshoptEncoded result;
    result.bytes.resize(meshopt_encodeVertexBufferBound(count, stride));
    size_t size = meshopt_encodeVertexBuffer(result.bytes.data(), result.bytes.size(), bytes, count, stride);
    assert(size > 0);  // the buffer has the bound's size
    result.bytes.resize(size);
    result.extension = extensionJson(size, stride, count, MeshoptMode::Attributes, filter);
    return result;
}

MeshoptEncoded encodeMeshoptIndices(const uint32_t* indices, size_t count, size_t index_size, MeshoptMode mode) {
    assert(mode != MeshoptMode::Attributes && meshoptStrideRule(mode, MeshoptFilter::None, index_size).empty() && count > 0 && indices);
    assert(mode != MeshoptMode::Triangles || count % 3 == 0);
    uint32_t max_index = *std::max_element(indices, indices + count);
    assert(index_size == 4 || max_index <= 0xffff);
    const size_t vertex_count = size_t(max_index) + 1;
    // The extension's bitstreams are index version 1; 0.18 writes version 0 unless told.
    static std::once_flag version_once;
    std::call_once(version_once, [] { meshopt_encodeIndexVersion(1); });

    MeshoptEncoded result;
    size_t size = 0;
    if (mode == MeshoptMode::Triangles) {
        result.bytes.resize(meshopt_encodeIndexBufferBound(count, vertex_count));
        size = meshopt_encodeIndexBuffer(result.bytes.data(), result.bytes.size(), indices, count);
    } else {
        result.bytes.resize(meshopt_encodeIndexSequenceBound(count, vertex_count));
        size = meshopt_encodeIndexSequence(result.bytes.data(), result.bytes.size(), indices, count);
    }
    assert(size > 0);  // the buffer has the bound's size
    result.bytes.resize(size);
    result.extension = extensionJson(size, index_size, count, mode, MeshoptFilter::None);
    return result;
}

MeshoptFiltered filterMeshoptAttributes(const float* data, size_t count, size_t stride, MeshoptFilter filter, int bits) {
    assert(filter != MeshoptFilter::None && meshoptStrideRule(MeshoptMode::Attributes, filter, stride).empty() && count > 0 && data);
    assert(bits >= (filter == MeshoptFilter::Quaternion ? 4 : 1) &&
           bits <= (filter == MeshoptFilter::Octahedral ? (stride == 4 ? 8 : 16) : filter == MeshoptFilter::Quaternion ? 16 : 24));
    MeshoptFiltered result;
    result.encoded.resize(count * stride);
    switch (filter) {
        case MeshoptFilter::Octahedral: meshopt_encodeFilterOct(result.encoded.data(), count, stride, bits, data); break;
        case MeshoptFilter::Quaternion: meshopt_encodeFilterQuat(result.encoded.data(), count, stride, bits, data); break;
        case MeshoptFilter::Exponential: meshopt_encodeFilterExp(result.encoded.data(), count, stride, bits, data); break;
        case MeshoptFilter::None: break;
    }
    result.decoded = result.encoded;
    switch (filter) {
        case MeshoptFilter::Octahedral: meshopt_decodeFilterOct(result.decoded.data(), count, stride); break;
        case MeshoptFilter::Quaternion: meshopt_decodeFilterQuat(result.decoded.data(), count, stride); break;
        case MeshoptFilter::Exponential: meshopt_decodeFilterExp(result.decoded.data(), count, stride); break;
        case MeshoptFilter::None: break;
    }
    return result;
}

}  // namespace gltflod
