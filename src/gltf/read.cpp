// Reading a glTF document without losing anything: the JSON tree is kept as parsed, buffers are
// loaded as bytes (GLB BIN chunk, external files, data: URIs), and accessors are decoded here
// (byteStride, sparse, normalized and quantized integers) rather than through tinygltf, whose
// model would drop what it does not know.
#include "document.h"

#include "decode.h"
#include "meshopt_io.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>

namespace gltflod {
namespace {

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
        if (!req->is_array()) fail(ErrorKind::Input, doc.path, "extensionsRequired", "is not an array");
        for (const Json& e : *req) {
            if (!e.is_string()) fail(ErrorKind::Input, doc.path, "extensionsRequired", "holds a non-string");
            std::string name = e.get<std::string>();
            if (name != "KHR_draco_mesh_compression" && name != "EXT_meshopt_compression" &&
                name != "KHR_meshopt_compression" && !passThroughExtension(name))
                fail(ErrorKind::Unsupported, doc.path, "", "requires unknown extension " + name);
        }
    }
}

void parseJson(Document* doc, const char* begin, const char* end) {
    try {
        doc->json = Json::parse(begin, end);
    } catch (const std::exception& e) {
        fail(ErrorKind::Input, doc->path, "", std::string("invalid JSON: ") + e.what());
    }
    if (!doc->json.is_object()) fail(ErrorKind::Input, doc->path, "", "the JSON is not an object");
}

}  // namespace

Document readDocument(const std::string& path) {
    Document doc;
    doc.path = path;
    size_t slash = path.find_last_of('/');
    doc.dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
    doc.input_files.push_back(path);

    std::vector<uint8_t> file;
    if (!readFile(path, &file)) fail(ErrorKind::Input, path, "", "cannot read the file");
    std::vector<uint8_t> bin;
    bool has_bin = false;
    if (file.size() >= 2 && file[0] == 0x1f && file[1] == 0x8b)
        fail(ErrorKind::Unsupported, path, "", "gzip-compressed file; decompress it first");
    if (file.size() >= 4 && memcmp(file.data(), "glTF", 4) == 0) {
        // GLB: 12-byte header, a JSON chunk, an optional BIN chunk (unknown chunks are skipped).
        if (file.size() < 20) fail(ErrorKind::Input, path, "", "GLB header truncated");
        if (le32(&file[4]) != 2) fail(ErrorKind::Input, path, "", "GLB version " + std::to_string(le32(&file[4])) + " is not 2");
        size_t length = std::min<size_t>(le32(&file[8]), file.size());
        size_t pos = 12;
        bool has_json = false;
        while (pos + 8 <= length) {
            size_t chunk = le32(&file[pos]);
            uint32_t type = le32(&file[pos + 4]);
            pos += 8;
            if (chunk > length - pos) fail(ErrorKind::Input, path, "", "GLB chunk runs past the end of the file");
            if (!has_json) {
                if (type != 0x4E4F534A) fail(ErrorKind::Input, path, "", "the first GLB chunk is not JSON");
                parseJson(&doc, reinterpret_cast<const char*>(&file[pos]), reinterpret_cast<const char*>(&file[pos + chunk]));
                has_json = true;
            } else if (type == 0x004E4942 && !has_bin) {
                bin.assign(file.begin() + pos, file.begin() + pos + chunk);
                has_bin = true;
            }
            pos += (chunk + 3) & ~size_t(3);
        }
        if (!has_json) fail(ErrorKind::Input, path, "", "GLB has no JSON chunk");
    } else {
        parseJson(&doc, reinterpret_cast<const char*>(file.data()), reinterpret_cast<const char*>(file.data() + file.size()));
    }
    file.clear();
    file.shrink_to_fit();

    const Json* asset = member(doc.json, "asset");
    const Json* version = asset ? member(*asset, "version") : nullptr;
    if (!version || !version->is_string()) fail(ErrorKind::Input, path, "", "asset.version is missing");
    if (version->get<std::string>().compare(0, 2, "2.") != 0)
        fail(ErrorKind::Unsupported, path, "", "glTF version " + version->get<std::string>() + " is not 2.x");
    checkExtensions(doc);

    // Buffers: the first may be the GLB BIN chunk (no uri); the rest come from their URIs.
    if (const Json* buffers = member(doc.json, "buffers")) {
        if (!buffers->is_array()) fail(ErrorKind::Input, path, "buffers", "is not an array");
        for (size_t i = 0; i < buffers->size(); ++i) {
            const Json& b = (*buffers)[i];
            std::string where = item("buffers", int64_t(i));
            int64_t length = intMember(b, "byteLength", -1, located(path, "", where));
            if (length < 1) fail(ErrorKind::Input, path, where, "byteLength missing or < 1");
            std::vector<uint8_t> data;
            const Json* uri = member(b, "uri");
            if (isMeshoptFallbackBuffer(b)) {
                // Never loaded: every view on it is decoded from its extension (decodeMeshoptViews),
                // and the empty data contributes nothing to the merged output buffer.
                doc.buffers.emplace_back();
                continue;
            }
            if (!uri) {
                if (i != 0 || !has_bin) fail(ErrorKind::Input, path, where, "no uri and no GLB BIN chunk");
                data = std::move(bin);
            } else {
                if (!uri->is_string()) fail(ErrorKind::Input, path, where, "uri is not a string");
                std::string why;
                if (!loadUri(doc, uri->get<std::string>(), &data, &why)) fail(ErrorKind::Input, path, where, why);
                if (uri->get<std::string>().compare(0, 5, "data:") != 0) doc.input_files.push_back(doc.dir + uriToPath(uri->get<std::string>()));
            }
            if (data.size() < size_t(length))
                fail(ErrorKind::Input, path, where, "byteLength " + std::to_string(length) + " but only " + std::to_string(data.size()) + " bytes");
            data.resize(size_t(length));
            doc.buffers.push_back(std::move(data));
        }
    }

    // meshopt views first: afterwards they point at decoded data like any other view.
    decodeMeshoptViews(&doc);

    // bufferViews must lie inside their buffers; the writer remaps them.
    if (const Json* views = member(doc.json, "bufferViews")) {
        if (!views->is_array()) fail(ErrorKind::Input, path, "bufferViews", "is not an array");
        for (size_t i = 0; i < views->size(); ++i) {
            const Json& v = (*views)[i];
            std::string where = item("bufferViews", int64_t(i));
            const std::string at = located(path, "", where);  // "file: bufferViews[i]", for intMember
            int64_t buffer = intMember(v, "buffer", -1, at);
            int64_t offset = intMember(v, "byteOffset", 0, at);
            int64_t length = intMember(v, "byteLength", -1, at);
            if (buffer < 0 || size_t(buffer) >= doc.buffers.size()) fail(ErrorKind::Input, path, where, "buffer " + std::to_string(buffer) + " out of range");
            if (doc.buffers[size_t(buffer)].empty() && isMeshoptFallbackBuffer(doc.json["buffers"][size_t(buffer)]))
                fail(ErrorKind::Input, path, where, "refers to buffer " + std::to_string(buffer) +
                                                        ", a meshopt fallback buffer without data, but has no meshopt extension");
            if (offset < 0 || length < 1 || uint64_t(offset) + uint64_t(length) > doc.buffers[size_t(buffer)].size())
                fail(ErrorKind::Input, path, where, "byteOffset/byteLength outside buffer " + std::to_string(buffer));
        }
    }
    decodeDracoPrimitives(&doc);
    validateDocument(doc);
    doc.input_accessors = doc.json.contains("accessors") ? doc.json["accessors"].size() : 0;
    doc.input_views = doc.json.contains("bufferViews") ? doc.json["bufferViews"].size() : 0;
    return doc;
}

std::string elementsInView(const Document& doc, int64_t view, int64_t offset, size_t n, size_t elem, const uint8_t** data,
                           size_t* stride) {
    const Json& v = doc.json["bufferViews"][size_t(view)];
    const Json* s = member(v, "byteStride");
    if (s && !s->is_number_integer()) return item("bufferViews", view) + ": byteStride is not an integer";
    int64_t byte_stride = s ? s->get<int64_t>() : 0;
    if (byte_stride != 0 && (byte_stride < int64_t(elem) || byte_stride > 252))
        return "byteStride " + std::to_string(byte_stride) + " invalid for elements of " + std::to_string(elem) + " bytes";
    *stride = byte_stride ? size_t(byte_stride) : elem;
    // readDocument checked byteOffset and byteLength of every view, and that it lies inside its buffer.
    uint64_t length = v["byteLength"].get<uint64_t>();
    if (uint64_t(offset) + uint64_t(n - 1) * *stride + elem > length)
        return "data runs past the end of bufferViews[" + std::to_string(view) + "]";
    *data = doc.buffers[v["buffer"].get<size_t>()].data() + v.value("byteOffset", uint64_t(0)) + offset;
    return "";
}

AccessorData readAccessor(const Document& doc, int64_t index) {
    // validateDocument checked everything that is followed here.
    const Json& acc = doc.json["accessors"][size_t(index)];
    AccessorData a;
    a.component_type = int(acc["componentType"].get<int64_t>());
    a.type = acc["type"].get<std::string>();
    a.components = componentCount(a.type);
    a.elem_size = elementSize(a.component_type, a.type);
    a.normalized = acc.value("normalized", false);
    a.count = acc["count"].get<size_t>();
    a.bytes.assign(a.count * a.elem_size, 0);  // no bufferView: zeros (then sparse)
    auto elements = [&](const Json& owner, size_t n, size_t elem, size_t* stride) {
        const uint8_t* data = nullptr;
        std::string why = elementsInView(doc, owner["bufferView"].get<int64_t>(), owner.value("byteOffset", int64_t(0)), n, elem, &data, stride);
        assert(why.empty());
        return data;
    };
    if (acc.contains("bufferView")) {
        size_t stride;
        const uint8_t* src = elements(acc, a.count, a.elem_size, &stride);
        for (size_t i = 0; i < a.count; ++i) memcpy(&a.bytes[i * a.elem_size], src + i * stride, a.elem_size);
    }
    if (const Json* sparse = member(acc, "sparse")) {
        size_t n = (*sparse)["count"].get<size_t>();
        const Json& ind = (*sparse)["indices"];
        uint32_t ics = componentSize(int(ind["componentType"].get<int64_t>()));
        size_t istride, vstride;
        const uint8_t* isrc = elements(ind, n, ics, &istride);
        const uint8_t* vsrc = elements((*sparse)["values"], n, a.elem_size, &vstride);
        for (size_t k = 0; k < n; ++k) {
            uint32_t i = 0;
            memcpy(&i, isrc + k * ics, ics);  // sparse indices are tightly packed, little endian
            memcpy(&a.bytes[size_t(i) * a.elem_size], vsrc + k * a.elem_size, a.elem_size);
        }
    }
    return a;
}

std::vector<float> positionsAsFloat(const AccessorData& a, const std::string& where) {
    if (a.type != "VEC3") fail(ErrorKind::Input, where, "", "POSITION is " + a.type + ", not VEC3");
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
            if (!std::isfinite(v)) fail(ErrorKind::Input, where, "", "POSITION " + std::to_string(i) + " is not finite");
            out[i * 3 + j] = v;
        }
    return out;
}

std::vector<uint32_t> indicesAsUint32(const AccessorData& a, const std::string& where) {
    if (a.type != "SCALAR" || (a.component_type != kGltfUnsignedByte && a.component_type != kGltfUnsignedShort && a.component_type != kGltfUnsignedInt))
        fail(ErrorKind::Input, where, "", "indices accessor is not unsigned byte/short/int SCALAR");
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) out[i] = uint32_t(rawComponent(a, i, 0));
    return out;
}

}  // namespace gltflod
