// The document model's shared helpers and the Appender (contracts in document.h).
#include "document.h"

#include "meshopt_io.h"

#include <algorithm>
#include <cassert>
#include <cctype>
#include <cmath>
#include <cstring>

namespace gltflod {

std::string located(const std::string& file, const std::string& object, const std::string& message) {
    return object.empty() ? file + ": " + message : file + ": " + object + ": " + message;
}

void fail(ErrorKind kind, const std::string& file, const std::string& object, const std::string& message) {
    throw Error(kind, located(file, object, message));
}

std::string item(const char* array, int64_t i) { return std::string(array) + "[" + std::to_string(i) + "]"; }

int64_t accessorIndex(const Json& j) { return j.is_number_integer() ? j.get<int64_t>() : -1; }

Json& arrayMember(Json& json, const char* key) {
    if (!json.contains(key) || !json[key].is_array()) json[key] = Json::array();
    return json[key];
}

void addExtensionName(Json& json, const char* list, const char* name) {
    Json& names = arrayMember(json, list);
    for (const Json& e : names)
        if (e == name) return;
    names.push_back(name);
}

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

std::string folderOf(const std::string& path) {
    size_t slash = path.find_last_of('/');
    return slash == std::string::npos ? "" : path.substr(0, slash + 1);
}

int64_t setNumber(const std::string& name, const char* prefix) {
    if (!startsWith(name, prefix)) return -1;
    const char* p = name.c_str() + strlen(prefix);
    if (!*p) return -1;
    int64_t n = 0;
    for (; *p; ++p) {
        if (*p < '0' || *p > '9' || n > 1000) return -1;
        n = n * 10 + (*p - '0');
    }
    return n;
}

int64_t textureInfoSet(const Json& info) {
    int64_t set = 0;
    if (const Json* tc = member(info, "texCoord"))
        if (tc->is_number_integer()) set = tc->get<int64_t>();
    if (const Json* ext = member(info, "extensions"))
        if (const Json* tt = member(*ext, "KHR_texture_transform"))
            if (const Json* tc = member(*tt, "texCoord"))
                if (tc->is_number_integer()) set = tc->get<int64_t>();
    return set;
}

bool endsWith(const std::string& s, const char* suffix) {
    size_t n = strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

int64_t intMember(const Json& j, const char* key, int64_t fallback, const std::string& where) {
    const Json* v = member(j, key);
    if (!v) return fallback;
    if (!v->is_number_integer()) fail(ErrorKind::Input, where, "", std::string(key) + " is not an integer");
    return v->get<int64_t>();
}

std::string uriToPath(const std::string& uri) {
    std::string out;
    out.reserve(uri.size());
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size() && isxdigit(uint8_t(uri[i + 1])) && isxdigit(uint8_t(uri[i + 2]))) {
            out.push_back(char(std::stoi(uri.substr(i + 1, 2), nullptr, 16)));
            i += 2;
        } else {
            out.push_back(uri[i]);
        }
    }
    return out;
}

std::string uriFile(const std::string& dir, const std::string& uri, std::string* file) {
    // A scheme ("http:", "file:"): only relative paths and data: URIs name data of the asset.
    size_t colon = uri.find(':');
    if (colon != std::string::npos && colon > 0 && uri.find('/') > colon && isalpha(uint8_t(uri[0])))
        return "uri " + uri + " is not a relative file path";
    std::string rel = uriToPath(uri);
    if (rel.empty() || rel.find('\0') != std::string::npos) return "uri " + uri + " is not a file path";
    *file = rel[0] == '/' ? rel : dir + rel;
    return "";
}

uint32_t componentSize(int component_type) {
    switch (component_type) {
        case kGltfByte: case kGltfUnsignedByte: return 1;
        case kGltfShort: case kGltfUnsignedShort: return 2;
        case kGltfUnsignedInt: case kGltfFloat: return 4;
        default: return 0;
    }
}

uint32_t componentCount(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4" || type == "MAT2") return 4;
    if (type == "MAT3") return 9;
    if (type == "MAT4") return 16;
    return 0;
}

uint32_t elementSize(int component_type, const std::string& type) {
    uint32_t cs = componentSize(component_type), n = componentCount(type);
    if (type == "MAT2" && cs == 1) return 8;
    if (type == "MAT3" && cs == 1) return 12;
    if (type == "MAT3" && cs == 2) return 24;
    return cs * n;
}

int indexComponentType(uint32_t max_index, int narrowest) {
    if (narrowest == kGltfUnsignedByte && max_index < 0xFF) return kGltfUnsignedByte;
    if ((narrowest == kGltfUnsignedByte || narrowest == kGltfUnsignedShort) && max_index < 0xFFFF)
        return kGltfUnsignedShort;
    return kGltfUnsignedInt;
}

std::vector<uint8_t> packIndices(const std::vector<uint32_t>& indices, int component_type) {
    size_t cs = componentSize(component_type);
    std::vector<uint8_t> out(indices.size() * cs);
    for (size_t i = 0; i < indices.size(); ++i) {
        uint32_t v = indices[i];
        if (cs == 1) {
            out[i] = uint8_t(v);
        } else if (cs == 2) {
            uint16_t s = uint16_t(v);
            memcpy(&out[i * 2], &s, 2);
        } else {
            memcpy(&out[i * 4], &v, 4);
        }
    }
    return out;
}

int64_t primitiveMode(const Json& primitive) {
    const Json* mode = member(primitive, "mode");
    return mode && mode->is_number_integer() ? mode->get<int64_t>() : kGltfTriangles;
}

bool hasBounds(const Json& accessor) { return accessor.contains("min") || accessor.contains("max"); }

AccessorData gatherElements(const AccessorData& a, const std::vector<uint32_t>& order) {
    AccessorData out;
    out.component_type = a.component_type;
    out.components = a.components;
    out.elem_size = a.elem_size;
    out.normalized = a.normalized;
    out.type = a.type;
    out.count = order.size();
    out.bytes.resize(order.size() * a.elem_size);
    for (size_t i = 0; i < order.size(); ++i)
        memcpy(&out.bytes[i * a.elem_size], &a.bytes[size_t(order[i]) * a.elem_size], a.elem_size);
    return out;
}

void appendBuffer(Document& doc, std::vector<uint8_t> bin) {
    if (bin.empty()) return;
    while (bin.size() % 4) bin.push_back(0);
    if (!doc.json.contains("buffers") || !doc.json["buffers"].is_array()) doc.json["buffers"] = Json::array();
    doc.json["buffers"].push_back(Json{{"byteLength", bin.size()}});
    doc.buffers.push_back(std::move(bin));
}

// Extensions whose data this tool leaves untouched and whose presence does not change how it
// reads meshes; any other required extension is refused rather than silently broken.
bool passThroughExtension(const std::string& e) {
    static const char* known[] = {"KHR_mesh_quantization", "KHR_texture_transform", "KHR_texture_basisu",
                                  "KHR_lights_punctual", "KHR_materials_", "EXT_texture_webp", "EXT_texture_avif",
                                  "EXT_mesh_gpu_instancing", "KHR_xmp_json_ld", "MSFT_texture_dds", "MSFT_lod",
                                  "EXT_lights_image_based", "KHR_animation_pointer", "FB_ngon_encoding"};
    for (const char* k : known) {
        size_t n = strlen(k);
        if (k[n - 1] == '_' ? e.compare(0, n, k) == 0 : e == k) return true;
    }
    return false;
}

void setBounds(Json& accessor, const AccessorData& a) {
    Json mn = Json::array(), mx = Json::array();
    for (uint32_t j = 0; j < a.components; ++j) {
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = 0; i < a.count; ++i) {
            double v = rawComponent(a, i, j);
            lo = std::min(lo, v);
            hi = std::max(hi, v);
        }
        if (a.component_type == kGltfFloat) {
            mn.push_back(lo);
            mx.push_back(hi);
        } else {
            mn.push_back(int64_t(lo));
            mx.push_back(int64_t(hi));
        }
    }
    accessor["max"] = std::move(mx);
    accessor["min"] = std::move(mn);
}

double rawComponent(const AccessorData& a, size_t i, uint32_t j) {
    uint32_t cs = componentSize(a.component_type);
    // Offset of component j inside a (possibly column-padded) element. Only MAT2 and MAT3 of
    // bytes or shorts are padded; every other element is its components back to back, which
    // skips the type's name (this runs once per value of every accessor the validator reads).
    size_t offset = i * a.elem_size + size_t(j) * cs;
    if (a.elem_size != a.components * cs) {
        uint32_t rows = a.type == "MAT2" ? 2 : a.type == "MAT3" ? 3 : a.type == "MAT4" ? 4 : a.components;
        uint32_t column_bytes = a.elem_size / (a.components / rows);
        offset = i * a.elem_size + (j / rows) * column_bytes + (j % rows) * cs;
    }
    const uint8_t* p = &a.bytes[offset];
    switch (a.component_type) {
        case kGltfByte: return double(int8_t(p[0]));
        case kGltfUnsignedByte: return double(p[0]);
        case kGltfShort: { int16_t v; memcpy(&v, p, 2); return v; }
        case kGltfUnsignedShort: { uint16_t v; memcpy(&v, p, 2); return v; }
        case kGltfUnsignedInt: { uint32_t v; memcpy(&v, p, 4); return v; }
        default: { float v; memcpy(&v, p, 4); return v; }
    }
}

double componentValue(const AccessorData& a, size_t i, uint32_t j) {
    double v = rawComponent(a, i, j);
    if (!a.normalized) return v;
    switch (a.component_type) {
        case kGltfByte: return std::max(v / 127, -1.0);
        case kGltfUnsignedByte: return v / 255;
        case kGltfShort: return std::max(v / 32767, -1.0);
        case kGltfUnsignedShort: return v / 65535;
        default: return v;
    }
}


std::vector<uint8_t> viewLayout(const uint8_t* data, size_t elem, size_t count, int target, size_t* stride) {
    *stride = target == kGltfArrayBuffer ? (elem + 3) & ~size_t(3) : elem;
    std::vector<uint8_t> out(*stride * count, 0);
    for (size_t i = 0; i < count; ++i) memcpy(&out[i * *stride], data + i * elem, elem);
    return out;
}

int64_t Appender::view(const uint8_t* data, size_t elem, size_t count, int target, Stride stride_rule) {
    while (bin_.size() % 4) bin_.push_back(0);
    size_t stride;
    std::vector<uint8_t> bytes = viewLayout(data, elem, count, target, &stride);
    size_t offset = bin_.size();
    bin_.insert(bin_.end(), bytes.begin(), bytes.end());
    Json v = Json::object();
    v["buffer"] = buffer_;
    v["byteOffset"] = offset;
    v["byteLength"] = stride * count;
    if (target == kGltfArrayBuffer && (stride_rule == Stride::Always || stride != elem)) v["byteStride"] = stride;
    if (target) v["target"] = target;
    arrayMember(json_, "bufferViews").push_back(std::move(v));
    return int64_t(json_["bufferViews"].size()) - 1;
}

int64_t Appender::meshoptView(MeshoptEncoded encoded, size_t stride, size_t count, int target, int64_t fallback_buffer,
                              uint64_t* fallback_offset) {
    while (bin_.size() % 4) bin_.push_back(0);
    encoded.extension["buffer"] = buffer_;  // the placeholders keep the spec's key order
    encoded.extension["byteOffset"] = bin_.size();
    bin_.insert(bin_.end(), encoded.bytes.begin(), encoded.bytes.end());
    *fallback_offset = (*fallback_offset + 3) & ~uint64_t(3);
    Json v = Json::object();
    v["buffer"] = fallback_buffer;
    v["byteOffset"] = *fallback_offset;
    v["byteLength"] = stride * count;
    if (target == kGltfArrayBuffer) v["byteStride"] = stride;
    if (target) v["target"] = target;
    v["extensions"]["EXT_meshopt_compression"] = std::move(encoded.extension);
    *fallback_offset += stride * count;
    arrayMember(json_, "bufferViews").push_back(std::move(v));
    return int64_t(json_["bufferViews"].size()) - 1;
}

Json Appender::accessorJson(const AccessorData& a, int64_t view, const AccessorData* bounds) {
    Json acc = Json::object();
    if (view != kNoView) acc["bufferView"] = view;
    acc["componentType"] = a.component_type;
    if (a.normalized) acc["normalized"] = true;
    acc["count"] = a.count;
    acc["type"] = a.type;
    if (bounds && bounds->count > 0) setBounds(acc, *bounds);
    return acc;
}

int64_t Appender::accessor(const AccessorData& a, int target, const AccessorData* bounds) {
    int64_t v = target == kNoView ? kNoView : view(a.bytes.data(), a.elem_size, a.count, target);
    return add(accessorJson(a, v, bounds));
}

int64_t Appender::add(Json accessor) {
    arrayMember(json_, "accessors").push_back(std::move(accessor));
    return int64_t(json_["accessors"].size()) - 1;
}

// ---- Accessors by id ----

const AccessorData& elements(Document& doc, int64_t id) {
    if (size_t(id) >= doc.input_accessors) return newAccessor(doc, id).data;
    if (doc.decoded.size() < doc.input_accessors) doc.decoded.resize(doc.input_accessors);
    std::unique_ptr<AccessorData>& d = doc.decoded[size_t(id)];
    if (!d) d = std::make_unique<AccessorData>(readAccessor(doc, id));
    return *d;
}

void releaseElements(Document& doc, int64_t id) {
    if (id >= 0 && size_t(id) < doc.decoded.size()) doc.decoded[size_t(id)].reset();
}

size_t elementCount(const Document& doc, int64_t id) {
    if (size_t(id) >= doc.input_accessors) return doc.new_accessors[size_t(id) - doc.input_accessors].data.count;
    return doc.json["accessors"][size_t(id)]["count"].get<size_t>();
}

int componentType(const Document& doc, int64_t id) {
    if (size_t(id) >= doc.input_accessors) return doc.new_accessors[size_t(id) - doc.input_accessors].data.component_type;
    return int(doc.json["accessors"][size_t(id)]["componentType"].get<int64_t>());
}

bool hasBounds(const Document& doc, int64_t id) {
    if (size_t(id) >= doc.input_accessors) return doc.new_accessors[size_t(id) - doc.input_accessors].bounds;
    return hasBounds(doc.json["accessors"][size_t(id)]);
}

bool isSparse(const Document& doc, int64_t id) {
    return size_t(id) < doc.input_accessors && doc.json["accessors"][size_t(id)].contains("sparse");
}

NewAccessor& newAccessor(Document& doc, int64_t id) {
    assert(id >= 0 && size_t(id) >= doc.input_accessors && size_t(id) - doc.input_accessors < doc.new_accessors.size());
    return doc.new_accessors[size_t(id) - doc.input_accessors];
}

int64_t addAccessor(Document& doc, AccessorData data, int target, bool bounds) {
    NewAccessor a;
    a.data = std::move(data);
    a.target = target;
    a.bounds = bounds;
    doc.new_accessors.push_back(std::move(a));
    return int64_t(doc.input_accessors + doc.new_accessors.size() - 1);
}

int64_t addIndices(Document& doc, const std::vector<uint32_t>& indices, uint32_t vertex_count, int target) {
    AccessorData a;
    a.component_type = indexComponentType(vertex_count ? vertex_count - 1 : 0);
    a.components = 1;
    a.elem_size = componentSize(a.component_type);
    a.count = indices.size();
    a.type = "SCALAR";
    if (target != kNoView) a.bytes = packIndices(indices, a.component_type);
    return addAccessor(doc, std::move(a), target, false);
}

int64_t addView(Document& doc, std::vector<uint8_t> bytes) {
    doc.new_views.push_back(std::move(bytes));
    return int64_t(doc.input_views + doc.new_views.size() - 1);
}

void emitAppended(Document& doc) {
    std::vector<uint8_t> bin;
    Appender out(doc.json, bin, int64_t(doc.buffers.size()));
    for (NewAccessor& a : doc.new_accessors) {
        out.accessor(a.data, a.target, a.bounds ? &a.data : nullptr);
        a.data = AccessorData();
    }
    for (std::vector<uint8_t>& v : doc.new_views) {
        out.view(v.data(), 1, v.size(), 0);
        v = {};
    }
    doc.new_accessors.clear();
    doc.new_views.clear();
    doc.input_accessors = doc.json.contains("accessors") ? doc.json["accessors"].size() : 0;
    doc.input_views = doc.json.contains("bufferViews") ? doc.json["bufferViews"].size() : 0;
    if (!bin.empty()) doc.first_buffer = int64_t(doc.buffers.size());
    appendBuffer(doc, std::move(bin));
}

}  // namespace gltflod
