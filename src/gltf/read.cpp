// Reading a glTF document without losing anything: the JSON tree is kept as parsed, buffers are
// loaded as bytes (GLB BIN chunk, external files, data: URIs), and accessors are decoded here
// (byteStride, sparse, normalized and quantized integers) rather than through tinygltf, whose
// model would drop what it does not know.
#include "document.h"

#include "draco_io.h"
#include "meshopt_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>

namespace gltflod {
namespace {

std::string idx(const char* array, int64_t i) { return std::string(array) + "[" + std::to_string(i) + "]"; }

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw Error(ErrorKind::Input, path + ": " + what); }

bool readFile(const std::string& file, std::vector<uint8_t>* data) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return false;
    in.seekg(0, std::ios::end);
    std::streamoff size = in.tellg();
    if (size < 0) return false;
    in.seekg(0, std::ios::beg);
    data->resize(size_t(size));
    if (size > 0) in.read(reinterpret_cast<char*>(data->data()), size);
    return bool(in);
}

uint32_t le32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }

// RFC 4648 base64 (padding optional, whitespace refused); false on a bad character.
bool decodeBase64(const char* s, size_t n, std::vector<uint8_t>* out) {
    int8_t table[256];
    memset(table, -1, sizeof(table));
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) table[uint8_t(alphabet[i])] = int8_t(i);
    while (n > 0 && s[n - 1] == '=') --n;
    out->clear();
    out->reserve(n * 3 / 4);
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = 0; i < n; ++i) {
        int8_t v = table[uint8_t(s[i])];
        if (v < 0) return false;
        acc = (acc << 6) | uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out->push_back(uint8_t(acc >> bits));
        }
    }
    return true;
}

// Loads the bytes a URI (data: or relative file) points to; false with *why set on failure.
bool loadUri(const Document& doc, const std::string& uri, std::vector<uint8_t>* data, std::string* why) {
    if (uri.compare(0, 5, "data:") == 0) {
        size_t comma = uri.find(',');
        if (comma == std::string::npos || uri.rfind(";base64", comma) == std::string::npos) {
            *why = "data: URI is not base64";
            return false;
        }
        if (!decodeBase64(uri.data() + comma + 1, uri.size() - comma - 1, data)) {
            *why = "data: URI has invalid base64";
            return false;
        }
        return true;
    }
    if (uri.find("://") != std::string::npos) {
        *why = "URI " + uri + " is not a relative file path";
        return false;
    }
    std::string file = doc.dir + uriToPath(uri);
    if (!readFile(file, data)) {
        *why = "cannot read " + file;
        return false;
    }
    return true;
}

}  // namespace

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

namespace {

void checkExtensions(const Document& doc) {
    if (const Json* req = member(doc.json, "extensionsRequired")) {
        if (!req->is_array()) fail(doc.path, "extensionsRequired is not an array");
        for (const Json& e : *req) {
            if (!e.is_string()) fail(doc.path, "extensionsRequired holds a non-string");
            std::string name = e.get<std::string>();
            if (name != "KHR_draco_mesh_compression" && name != "EXT_meshopt_compression" &&
                name != "KHR_meshopt_compression" && !passThroughExtension(name))
                throw Error(ErrorKind::Unsupported, doc.path + ": requires unknown extension " + name);
        }
    }
}

void parseJson(Document* doc, const char* begin, const char* end) {
    try {
        doc->json = Json::parse(begin, end);
    } catch (const std::exception& e) {
        fail(doc->path, std::string("invalid JSON: ") + e.what());
    }
    if (!doc->json.is_object()) fail(doc->path, "the JSON is not an object");
}

// Removes the names of a decoded compression extension from extensionsRequired/extensionsUsed
// (and the lists themselves when they end up empty): the document now reads as uncompressed.
void dropExtensionNames(Json& json, std::initializer_list<const char*> names) {
    for (const char* key : {"extensionsRequired", "extensionsUsed"}) {
        auto list = json.find(key);
        if (list == json.end() || !list->is_array()) continue;
        Json kept = Json::array();
        for (const Json& e : *list)
            if (std::none_of(names.begin(), names.end(), [&](const char* n) { return e == n; })) kept.push_back(e);
        if (kept.empty()) json.erase(key);
        else *list = std::move(kept);
    }
}

// Decodes every bufferView with EXT_meshopt_compression / KHR_meshopt_compression: the decoded
// bytes go into a new buffer (appended to doc->buffers and the JSON) and the bufferView is pointed
// at them (buffer, byteOffset, byteLength; byteStride kept). The extension is removed from the
// bufferViews and from extensionsUsed/extensionsRequired, so the document reads as uncompressed.
// Fallback buffers were not loaded (doc->buffers[i] is empty): they contribute nothing to the
// merged output buffer; a bufferView still on one fails the range check in readDocument.
void decodeMeshoptViews(Document* doc) {
    Json& json = doc->json;
    auto views = json.find("bufferViews");
    std::vector<uint8_t> bin;
    const int64_t buffer_index = int64_t(doc->buffers.size());
    if (views != json.end() && views->is_array()) {
        for (size_t i = 0; i < views->size(); ++i) {
            Json& v = (*views)[i];
            if (!findMeshoptExtension(v)) continue;
            std::string where = doc->path + ": " + idx("bufferViews", int64_t(i));
            std::vector<uint8_t> out;
            std::string why = decodeMeshoptBufferView(v, doc->buffers, where, out);
            if (!why.empty()) throw Error(ErrorKind::Input, why);
            if (out.empty()) throw Error(ErrorKind::Input, where + ": meshopt bufferView decodes to no data");
            while (bin.size() % 4) bin.push_back(0);
            size_t offset = bin.size();
            bin.insert(bin.end(), out.begin(), out.end());
            v["buffer"] = buffer_index;
            v["byteOffset"] = offset;
            v["byteLength"] = out.size();
            v["extensions"].erase("EXT_meshopt_compression");
            v["extensions"].erase("KHR_meshopt_compression");
            if (v["extensions"].empty()) v.erase("extensions");
        }
    }
    dropExtensionNames(json, {"EXT_meshopt_compression", "KHR_meshopt_compression"});
    appendBuffer(*doc, std::move(bin));
}

// Decodes every primitive with KHR_draco_mesh_compression into ordinary accessors: the decoded
// data goes into a new buffer (appended to doc->buffers and the JSON), one bufferView per
// stream, and the primitive's own accessors are pointed at it (a copy is made when an accessor
// was already filled by another Draco primitive). The extension is then removed from the
// primitives and from extensionsUsed/extensionsRequired: the document reads as uncompressed.
void decodeDracoPrimitives(Document* doc) {
    Json& json = doc->json;
    auto meshes = json.find("meshes");
    if (meshes == json.end() || !meshes->is_array()) return;
    std::vector<uint8_t> bin;
    const int64_t buffer_index = int64_t(doc->buffers.size());
    std::vector<bool> filled(json.contains("accessors") && json["accessors"].is_array() ? json["accessors"].size() : 0, false);
    bool any = false;
    // Appends a tightly packed (vertex elements padded to 4 bytes) bufferView; returns its index.
    auto addView = [&](const uint8_t* data, size_t count, size_t elem, bool vertex) {
        size_t stride = vertex ? (elem + 3) & ~size_t(3) : elem;
        while (bin.size() % 4) bin.push_back(0);
        size_t offset = bin.size();
        bin.resize(offset + count * stride, 0);
        for (size_t i = 0; i < count; ++i) memcpy(&bin[offset + i * stride], data + i * elem, elem);
        Json view = {{"buffer", buffer_index}, {"byteOffset", offset}, {"byteLength", count * stride}};
        if (vertex && stride != elem) view["byteStride"] = stride;
        view["target"] = vertex ? 34962 : 34963;
        if (!json.contains("bufferViews")) json["bufferViews"] = Json::array();
        json["bufferViews"].push_back(std::move(view));
        return int64_t(json["bufferViews"].size()) - 1;
    };
    // Points `slot` (an accessor index on the primitive) at new data, copying the accessor when
    // another Draco primitive already filled it.
    // min/max (when the accessor had them, or for POSITION) are recomputed from the decoded
    // values: the encoder's quantization moves them off the declared original bounds.
    auto setAccessor = [&](Json& slot, int64_t view, size_t count, const Json* model, const uint8_t* data,
                           bool bounds) {
        Json acc = model ? *model : Json::object();
        acc.erase("sparse");
        acc.erase("byteOffset");
        acc["bufferView"] = view;
        acc["count"] = count;
        if (bounds || acc.contains("min") || acc.contains("max")) {
            AccessorData a;
            a.component_type = int(acc["componentType"].get<int64_t>());
            a.type = acc["type"].get<std::string>();
            a.components = componentCount(a.type);
            a.elem_size = a.components * componentSize(a.component_type);
            a.count = count;
            a.bytes.assign(data, data + count * a.elem_size);
            setBounds(acc, a);
        }
        int64_t index = slot.is_number_integer() ? slot.get<int64_t>() : -1;
        if (index >= 0 && size_t(index) < filled.size() && !filled[size_t(index)]) {
            json["accessors"][size_t(index)] = std::move(acc);
        } else {
            json["accessors"].push_back(std::move(acc));
            index = int64_t(json["accessors"].size()) - 1;
            slot = index;
        }
        if (size_t(index) >= filled.size()) filled.resize(size_t(index) + 1, false);
        filled[size_t(index)] = true;
    };
    for (size_t m = 0; m < meshes->size(); ++m) {
        Json& mesh = (*meshes)[m];
        if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
        for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
            Json& prim = mesh["primitives"][p];
            if (!prim.is_object() || !prim.contains("extensions") || !prim["extensions"].is_object()) continue;
            auto ext_it = prim["extensions"].find("KHR_draco_mesh_compression");
            if (ext_it == prim["extensions"].end()) continue;
            any = true;
            const std::string where = doc->path + ": " + idx("meshes", int64_t(m)) + "." + idx("primitives", int64_t(p)) +
                                      ": KHR_draco_mesh_compression";
            auto bad = [&](const std::string& why) -> void { throw Error(ErrorKind::Input, where + ": " + why); };
            const Json& ext = *ext_it;
            if (!ext.is_object()) bad("not an object");
            if (intMember(prim, "mode", 4, where) != 4) bad("the primitive mode is not TRIANGLES");
            const Json* views = member(json, "bufferViews");
            int64_t bv = intMember(ext, "bufferView", -1, where);
            if (!views || !views->is_array() || bv < 0 || size_t(bv) >= views->size())
                bad("bufferView " + std::to_string(bv) + " out of range");
            const Json& view = (*views)[size_t(bv)];
            // readDocument checked that the view lies inside its buffer.
            const uint8_t* data = doc->buffers[size_t(intMember(view, "buffer", 0, where))].data() + intMember(view, "byteOffset", 0, where);
            size_t size = size_t(intMember(view, "byteLength", 0, where));
            const Json* attrs = member(ext, "attributes");
            if (!attrs || !attrs->is_object() || attrs->empty()) bad("attributes missing or empty");
            const Json* prim_attrs = member(prim, "attributes");
            const Json* accessors = member(json, "accessors");
            std::vector<DracoRequest> requests;
            for (auto it = attrs->begin(); it != attrs->end(); ++it) {
                if (!it->is_number_integer()) bad("attributes." + it.key() + " is not an integer");
                const Json* slot = prim_attrs ? member(*prim_attrs, it.key().c_str()) : nullptr;
                if (!slot || !slot->is_number_integer()) bad("attribute " + it.key() + " is not an attribute of the primitive");
                int64_t a = slot->get<int64_t>();
                if (!accessors || !accessors->is_array() || a < 0 || size_t(a) >= accessors->size())
                    bad("attribute " + it.key() + ": accessor[" + std::to_string(a) + "] out of range");
                const Json& acc = (*accessors)[size_t(a)];
                DracoRequest r;
                r.semantic = it.key();
                r.unique_id = int(it->get<int64_t>());
                r.component_type = int(intMember(acc, "componentType", 0, where));
                const Json* type = member(acc, "type");
                r.component_count = type && type->is_string() ? componentCount(type->get<std::string>()) : 0;
                if (!componentSize(r.component_type) || r.component_count < 1 || r.component_count > 4)
                    bad("attribute " + it.key() + ": accessor[" + std::to_string(a) + "] has an invalid componentType or type");
                const Json* norm = member(acc, "normalized");
                r.normalized = norm && norm->is_boolean() && norm->get<bool>();
                requests.push_back(r);
            }
            DracoDecoded decoded;
            try {
                decoded = decodeDracoMesh(data, size, requests);
            } catch (const std::exception& e) {
                bad(e.what());
            }
            if (decoded.point_count == 0 || decoded.indices.empty()) bad("the mesh is empty");
            for (uint32_t i : decoded.indices)
                if (i >= decoded.point_count) bad("index " + std::to_string(i) + " >= point count " + std::to_string(decoded.point_count));
            for (size_t k = 0; k < requests.size(); ++k) {
                const DracoAttribute& a = decoded.attributes[k];
                size_t elem = a.component_count * gltfComponentSize(a.component_type);
                if (elem == 0 || a.data.size() != size_t(decoded.point_count) * elem) bad("attribute " + a.semantic + ": decoded size mismatch");
                Json& slot = prim["attributes"][requests[k].semantic];
                const Json model = json["accessors"][size_t(slot.get<int64_t>())];
                if (intMember(model, "count", -1, where) != int64_t(decoded.point_count))
                    bad("attribute " + a.semantic + ": accessor count " + std::to_string(intMember(model, "count", -1, where)) +
                        " but the Draco mesh has " + std::to_string(decoded.point_count) + " points");
                setAccessor(slot, addView(a.data.data(), decoded.point_count, elem, true), decoded.point_count, &model,
                            a.data.data(), a.semantic == "POSITION");
            }
            // Indices, in the accessor's component type when every value fits.
            uint32_t max_index = *std::max_element(decoded.indices.begin(), decoded.indices.end());
            Json model = {{"componentType", 5125}, {"type", "SCALAR"}};
            if (prim.contains("indices")) {
                int64_t a = intMember(prim, "indices", -1, where);
                if (!json.contains("accessors") || a < 0 || size_t(a) >= json["accessors"].size())
                    bad("indices: accessor[" + std::to_string(a) + "] out of range");
                model = json["accessors"][size_t(a)];
                int64_t count = intMember(model, "count", -1, where);
                if (count != int64_t(decoded.indices.size()))
                    bad("indices: accessor count " + std::to_string(count) + " but the Draco mesh has " +
                        std::to_string(decoded.indices.size()) + " indices");
            } else {
                prim["indices"] = -1;
            }
            int ct = int(intMember(model, "componentType", 5125, where));
            if (ct == 5121 && max_index > 0xFE) ct = 5123;
            if (ct == 5123 && max_index > 0xFFFE) ct = 5125;
            if (ct != 5121 && ct != 5123) ct = 5125;
            model["componentType"] = ct;
            model["type"] = "SCALAR";
            model.erase("normalized");
            size_t cs = componentSize(ct);
            std::vector<uint8_t> ib(decoded.indices.size() * cs);
            for (size_t i = 0; i < decoded.indices.size(); ++i) {
                uint32_t v = decoded.indices[i];
                if (cs == 1) ib[i] = uint8_t(v);
                else if (cs == 2) { uint16_t s = uint16_t(v); memcpy(&ib[i * 2], &s, 2); }
                else memcpy(&ib[i * 4], &v, 4);
            }
            if (!json.contains("accessors")) json["accessors"] = Json::array();
            setAccessor(prim["indices"], addView(ib.data(), decoded.indices.size(), cs, false), decoded.indices.size(), &model, ib.data(), false);
            prim["extensions"].erase("KHR_draco_mesh_compression");
            if (prim["extensions"].empty()) prim.erase("extensions");
        }
    }
    if (!any && !json.contains("extensionsRequired")) return;
    dropExtensionNames(json, {"KHR_draco_mesh_compression"});
    appendBuffer(*doc, std::move(bin));
}

}  // namespace

int64_t intMember(const Json& j, const char* key, int64_t fallback, const std::string& where) {
    const Json* v = member(j, key);
    if (!v) return fallback;
    if (!v->is_number_integer()) throw Error(ErrorKind::Input, where + ": " + key + " is not an integer");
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

uint32_t componentSize(int component_type) {
    switch (component_type) {
        case 5120: case 5121: return 1;
        case 5122: case 5123: return 2;
        case 5125: case 5126: return 4;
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

Document readDocument(const std::string& path) {
    Document doc;
    doc.path = path;
    size_t slash = path.find_last_of('/');
    doc.dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    doc.input_files.push_back(path);

    std::vector<uint8_t> file;
    if (!readFile(path, &file)) fail(path, "cannot read the file");
    std::vector<uint8_t> bin;
    bool has_bin = false;
    if (file.size() >= 2 && file[0] == 0x1f && file[1] == 0x8b)
        throw Error(ErrorKind::Unsupported, path + ": gzip-compressed file; decompress it first");
    if (file.size() >= 4 && memcmp(file.data(), "glTF", 4) == 0) {
        // GLB: 12-byte header, a JSON chunk, an optional BIN chunk (unknown chunks are skipped).
        if (file.size() < 20) fail(path, "GLB header truncated");
        if (le32(&file[4]) != 2) fail(path, "GLB version " + std::to_string(le32(&file[4])) + " is not 2");
        size_t length = std::min<size_t>(le32(&file[8]), file.size());
        size_t pos = 12;
        bool has_json = false;
        while (pos + 8 <= length) {
            size_t chunk = le32(&file[pos]);
            uint32_t type = le32(&file[pos + 4]);
            pos += 8;
            if (chunk > length - pos) fail(path, "GLB chunk runs past the end of the file");
            if (!has_json) {
                if (type != 0x4E4F534A) fail(path, "the first GLB chunk is not JSON");
                parseJson(&doc, reinterpret_cast<const char*>(&file[pos]), reinterpret_cast<const char*>(&file[pos + chunk]));
                has_json = true;
            } else if (type == 0x004E4942 && !has_bin) {
                bin.assign(file.begin() + pos, file.begin() + pos + chunk);
                has_bin = true;
            }
            pos += (chunk + 3) & ~size_t(3);
        }
        if (!has_json) fail(path, "GLB has no JSON chunk");
    } else {
        parseJson(&doc, reinterpret_cast<const char*>(file.data()), reinterpret_cast<const char*>(file.data() + file.size()));
    }
    file.clear();
    file.shrink_to_fit();

    const Json* asset = member(doc.json, "asset");
    const Json* version = asset ? member(*asset, "version") : nullptr;
    if (!version || !version->is_string()) fail(path, "asset.version is missing");
    if (version->get<std::string>().compare(0, 2, "2.") != 0)
        throw Error(ErrorKind::Unsupported, path + ": glTF version " + version->get<std::string>() + " is not 2.x");
    checkExtensions(doc);

    // Buffers: the first may be the GLB BIN chunk (no uri); the rest come from their URIs.
    if (const Json* buffers = member(doc.json, "buffers")) {
        if (!buffers->is_array()) fail(path, "buffers is not an array");
        for (size_t i = 0; i < buffers->size(); ++i) {
            const Json& b = (*buffers)[i];
            std::string where = idx("buffers", int64_t(i));
            int64_t length = intMember(b, "byteLength", -1, path + ": " + where);
            if (length < 1) fail(path, where + ": byteLength missing or < 1");
            std::vector<uint8_t> data;
            const Json* uri = member(b, "uri");
            if (isMeshoptFallbackBuffer(b)) {
                // Never loaded: every view on it is decoded from its extension (decodeMeshoptViews),
                // and the empty data contributes nothing to the merged output buffer.
                doc.buffers.emplace_back();
                continue;
            }
            if (!uri) {
                if (i != 0 || !has_bin) fail(path, where + ": no uri and no GLB BIN chunk");
                data = std::move(bin);
            } else {
                if (!uri->is_string()) fail(path, where + ": uri is not a string");
                std::string why;
                if (!loadUri(doc, uri->get<std::string>(), &data, &why)) fail(path, where + ": " + why);
                if (uri->get<std::string>().compare(0, 5, "data:") != 0) doc.input_files.push_back(doc.dir + uriToPath(uri->get<std::string>()));
            }
            if (data.size() < size_t(length))
                fail(path, where + ": byteLength " + std::to_string(length) + " but only " + std::to_string(data.size()) + " bytes");
            data.resize(size_t(length));
            doc.buffers.push_back(std::move(data));
        }
    }

    // meshopt views first: afterwards they point at decoded data like any other view.
    decodeMeshoptViews(&doc);

    // bufferViews must lie inside their buffers; the writer remaps them.
    if (const Json* views = member(doc.json, "bufferViews")) {
        if (!views->is_array()) fail(path, "bufferViews is not an array");
        for (size_t i = 0; i < views->size(); ++i) {
            const Json& v = (*views)[i];
            std::string where = path + ": " + idx("bufferViews", int64_t(i));
            int64_t buffer = intMember(v, "buffer", -1, where);
            int64_t offset = intMember(v, "byteOffset", 0, where);
            int64_t length = intMember(v, "byteLength", -1, where);
            if (buffer < 0 || size_t(buffer) >= doc.buffers.size())
                throw Error(ErrorKind::Input, where + ": buffer " + std::to_string(buffer) + " out of range");
            if (doc.buffers[size_t(buffer)].empty() && isMeshoptFallbackBuffer(doc.json["buffers"][size_t(buffer)]))
                throw Error(ErrorKind::Input, where + ": refers to buffer " + std::to_string(buffer) +
                                                  ", a meshopt fallback buffer without data, but has no meshopt extension");
            if (offset < 0 || length < 1 || uint64_t(offset) + uint64_t(length) > doc.buffers[size_t(buffer)].size())
                throw Error(ErrorKind::Input, where + ": byteOffset/byteLength outside buffer " + std::to_string(buffer));
        }
    }
    decodeDracoPrimitives(&doc);
    return doc;
}

AccessorData readAccessor(const Document& doc, int64_t index, const std::string& where) {
    const Json* accessors = member(doc.json, "accessors");
    if (!accessors || !accessors->is_array() || index < 0 || size_t(index) >= accessors->size())
        fail(doc.path, where + ": accessor[" + std::to_string(index) + "] out of range");
    const Json& acc = (*accessors)[size_t(index)];
    std::string at = where + ": accessor[" + std::to_string(index) + "]";
    std::string full = doc.path + ": " + at;

    AccessorData a;
    a.component_type = int(intMember(acc, "componentType", 0, full));
    const Json* type = member(acc, "type");
    if (type && type->is_string()) a.type = type->get<std::string>();
    a.components = componentCount(a.type);
    uint32_t cs = componentSize(a.component_type);
    if (!cs || !a.components) fail(doc.path, at + ": invalid componentType or type");
    // Matrix columns start on 4-byte boundaries (glTF 2.0, "Data Alignment").
    if (a.type == "MAT2" && cs == 1) a.elem_size = 8;
    else if (a.type == "MAT3" && cs == 1) a.elem_size = 12;
    else if (a.type == "MAT3" && cs == 2) a.elem_size = 24;
    else a.elem_size = cs * a.components;
    const Json* norm = member(acc, "normalized");
    a.normalized = norm && norm->is_boolean() && norm->get<bool>();
    int64_t count = intMember(acc, "count", -1, full);
    if (count < 1 || count > int64_t(UINT32_MAX)) fail(doc.path, at + ": count missing or out of range");
    a.count = size_t(count);
    a.bytes.assign(a.count * a.elem_size, 0);  // no bufferView: zeros (then sparse)

    const Json* views = member(doc.json, "bufferViews");
    // Returns the bytes of bufferView `bv` and its stride, checked against the view.
    auto viewData = [&](int64_t bv, int64_t offset, size_t n, size_t elem, size_t* stride, const char* what) {
        if (!views || bv < 0 || size_t(bv) >= views->size())
            fail(doc.path, at + ": " + what + "bufferView " + std::to_string(bv) + " out of range");
        const Json& v = (*views)[size_t(bv)];
        std::string vwhere = doc.path + ": " + idx("bufferViews", bv);
        int64_t s = intMember(v, "byteStride", 0, vwhere);
        if (s != 0 && (s < int64_t(elem) || s > 252)) fail(doc.path, at + ": byteStride " + std::to_string(s) + " invalid for elements of " + std::to_string(elem) + " bytes");
        *stride = s ? size_t(s) : elem;
        int64_t length = intMember(v, "byteLength", 0, vwhere);
        if (offset < 0 || uint64_t(offset) + uint64_t(n - 1) * *stride + elem > uint64_t(length))
            fail(doc.path, at + ": " + what + "data runs past the end of bufferView " + std::to_string(bv));
        // readDocument checked that the view lies inside its buffer.
        return doc.buffers[size_t(intMember(v, "buffer", 0, vwhere))].data() + intMember(v, "byteOffset", 0, vwhere) + offset;
    };

    if (const Json* bv = member(acc, "bufferView")) {
        if (!bv->is_number_integer()) fail(doc.path, at + ": bufferView is not an integer");
        size_t stride;
        const uint8_t* src = viewData(bv->get<int64_t>(), intMember(acc, "byteOffset", 0, full), a.count, a.elem_size, &stride, "");
        for (size_t i = 0; i < a.count; ++i) memcpy(&a.bytes[i * a.elem_size], src + i * stride, a.elem_size);
    }

    if (const Json* sparse = member(acc, "sparse")) {
        int64_t n = intMember(*sparse, "count", -1, full + ".sparse");
        const Json* ind = member(*sparse, "indices");
        const Json* val = member(*sparse, "values");
        if (n < 1 || size_t(n) > a.count || !ind || !val) fail(doc.path, at + ": invalid sparse");
        int ict = int(intMember(*ind, "componentType", 0, full));
        uint32_t ics = componentSize(ict);
        if (ict != 5121 && ict != 5123 && ict != 5125) fail(doc.path, at + ": sparse.indices componentType invalid");
        size_t istride, vstride;
        const uint8_t* isrc = viewData(intMember(*ind, "bufferView", -1, full), intMember(*ind, "byteOffset", 0, full),
                                       size_t(n), ics, &istride, "sparse.indices ");
        const uint8_t* vsrc = viewData(intMember(*val, "bufferView", -1, full), intMember(*val, "byteOffset", 0, full),
                                       size_t(n), a.elem_size, &vstride, "sparse.values ");
        for (size_t k = 0; k < size_t(n); ++k) {
            const uint8_t* p = isrc + k * ics;  // sparse indices are tightly packed
            uint32_t i = ics == 1 ? p[0] : ics == 2 ? uint32_t(p[0] | p[1] << 8) : le32(p);
            if (i >= a.count) fail(doc.path, at + ": sparse index " + std::to_string(i) + " >= count " + std::to_string(a.count));
            memcpy(&a.bytes[size_t(i) * a.elem_size], vsrc + k * a.elem_size, a.elem_size);
        }
    }
    return a;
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
        if (a.component_type == 5126) {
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
    // Offset of component j inside a (possibly column-padded) element.
    uint32_t rows = a.type == "MAT2" ? 2 : a.type == "MAT3" ? 3 : a.type == "MAT4" ? 4 : a.components;
    uint32_t column_bytes = a.elem_size / (a.components / rows);
    const uint8_t* p = &a.bytes[i * a.elem_size + (j / rows) * column_bytes + (j % rows) * cs];
    switch (a.component_type) {
        case 5120: return double(int8_t(p[0]));
        case 5121: return double(p[0]);
        case 5122: { int16_t v; memcpy(&v, p, 2); return v; }
        case 5123: { uint16_t v; memcpy(&v, p, 2); return v; }
        case 5125: { uint32_t v; memcpy(&v, p, 4); return v; }
        default: { float v; memcpy(&v, p, 4); return v; }
    }
}

std::vector<float> positionsAsFloat(const AccessorData& a, const std::string& where) {
    if (a.type != "VEC3") throw Error(ErrorKind::Input, where + ": POSITION is " + a.type + ", not VEC3");
    std::vector<float> out(a.count * 3);
    double scale = 1.0, lo = -1e300;
    if (a.normalized) {
        switch (a.component_type) {
            case 5120: scale = 1.0 / 127; lo = -1; break;
            case 5121: scale = 1.0 / 255; break;
            case 5122: scale = 1.0 / 32767; lo = -1; break;
            case 5123: scale = 1.0 / 65535; break;
            default: break;
        }
    }
    for (size_t i = 0; i < a.count; ++i)
        for (uint32_t j = 0; j < 3; ++j) {
            float v = float(std::max(rawComponent(a, i, j) * scale, lo));
            if (!std::isfinite(v)) throw Error(ErrorKind::Input, where + ": POSITION " + std::to_string(i) + " is not finite");
            out[i * 3 + j] = v;
        }
    return out;
}

std::vector<uint32_t> indicesAsUint32(const AccessorData& a, const std::string& where) {
    if (a.type != "SCALAR" || (a.component_type != 5121 && a.component_type != 5123 && a.component_type != 5125))
        throw Error(ErrorKind::Input, where + ": indices accessor is not unsigned byte/short/int SCALAR");
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) out[i] = uint32_t(rawComponent(a, i, 0));
    return out;
}

}  // namespace gltflod
