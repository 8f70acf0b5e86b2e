// Reading a glTF document without losing anything: the JSON tree is kept as parsed, buffers are
// loaded as bytes (GLB BIN chunk, external files, data: URIs), and accessors are decoded here
// (byteStride, sparse, normalized and quantized integers) rather than through tinygltf, whose
// model would drop what it does not know.
#include "document.h"

#include "decode.h"
#include "meshopt_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>

namespace gltflod {
namespace {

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

}  // namespace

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
            std::string where = item("buffers", int64_t(i));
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
            std::string where = path + ": " + item("bufferViews", int64_t(i));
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
    a.elem_size = elementSize(a.component_type, a.type);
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
        std::string vwhere = doc.path + ": " + item("bufferViews", bv);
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
        if (ict != kGltfUnsignedByte && ict != kGltfUnsignedShort && ict != kGltfUnsignedInt) fail(doc.path, at + ": sparse.indices componentType invalid");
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

std::vector<float> positionsAsFloat(const AccessorData& a, const std::string& where) {
    if (a.type != "VEC3") throw Error(ErrorKind::Input, where + ": POSITION is " + a.type + ", not VEC3");
    std::vector<float> out(a.count * 3);
    double scale = 1.0, lo = -1e300;
    if (a.normalized) {
        switch (a.component_type) {
            case kGltfByte: scale = 1.0 / 127; lo = -1; break;
            case kGltfUnsignedByte: scale = 1.0 / 255; break;
            case kGltfShort: scale = 1.0 / 32767; lo = -1; break;
            case kGltfUnsignedShort: scale = 1.0 / 65535; break;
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
    if (a.type != "SCALAR" || (a.component_type != kGltfUnsignedByte && a.component_type != kGltfUnsignedShort && a.component_type != kGltfUnsignedInt))
        throw Error(ErrorKind::Input, where + ": indices accessor is not unsigned byte/short/int SCALAR");
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) out[i] = uint32_t(rawComponent(a, i, 0));
    return out;
}

}  // namespace gltflod
