// The oracle: a small glTF reader of the tests' own (nlohmann-json plus raw accessor bytes),
// sharing no code with gltf-lod's reader, so that what the tool writes is checked by something
// that did not write it. JSON, buffers (GLB BIN, files, data: URIs) and raw accessor elements
// (byteStride, sparse); no decoding of compressed data.
#pragma once

#include "e2e.h"

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace e2e {

std::string base64Decode(const std::string& s, size_t from);
std::string percentDecode(const std::string& s);
uint32_t le32(const std::string& b, size_t at);
size_t componentSize(int type);
size_t componentCount(const std::string& type);

// Raw, tightly packed accessor elements (sparse substitution applied).
struct AccessorData {
    int component_type = 0;
    std::string type;
    bool normalized = false;
    size_t count = 0;
    size_t elem_size = 0;
    std::string bytes;  // count * elem_size
    std::string element(size_t i) const { return bytes.substr(i * elem_size, elem_size); }
    // One component as an unsigned integer (for indices and sparse indices).
    uint32_t uintAt(size_t i) const {
        const char* p = bytes.data() + i * elem_size;
        if (component_type == 5121) return uint8_t(p[0]);
        if (component_type == 5123) return uint32_t(uint8_t(p[0])) | uint32_t(uint8_t(p[1])) << 8;
        uint32_t v;
        memcpy(&v, p, 4);
        return v;
    }
    float floatAt(size_t i, size_t c) const {
        float v;
        memcpy(&v, bytes.data() + i * elem_size + c * 4, 4);
        return v;
    }
};

const char* const kMeshoptExtensions[] = {"EXT_meshopt_compression", "KHR_meshopt_compression"};

// A buffer tagged `extensions.{EXT,KHR}_meshopt_compression.fallback: true`.
bool isMeshoptFallback(const Json& b);

struct Gltf {
    fs::path path;
    Json doc;
    bool glb = false;
    std::vector<std::string> buffers;

    explicit Gltf(const fs::path& p) : path(p) {
        std::string bytes = readBytes(p);
        std::string bin;
        if (bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0) {
            glb = true;
            REQUIRE_MESSAGE(bytes.size() >= 20, p << ": GLB too short");
            REQUIRE_MESSAGE(le32(bytes, 4) == 2, p << ": GLB version");
            REQUIRE_MESSAGE(le32(bytes, 8) == bytes.size(), p << ": GLB length field");
            size_t at = 12;
            bool first = true;
            while (at + 8 <= bytes.size()) {
                uint32_t len = le32(bytes, at), type = le32(bytes, at + 4);
                REQUIRE_MESSAGE(at + 8 + len <= bytes.size(), p << ": GLB chunk overruns the file");
                if (first) {
                    REQUIRE_MESSAGE(type == 0x4E4F534Au, p << ": first GLB chunk is not JSON");
                    doc = Json::parse(bytes.substr(at + 8, len));
                } else if (type == 0x004E4942u) {
                    bin = bytes.substr(at + 8, len);
                }
                first = false;
                at += 8 + len;
            }
        } else {
            doc = Json::parse(bytes);
        }
        if (doc.contains("buffers")) {
            for (const Json& b : doc["buffers"]) {
                std::string data;
                if (isMeshoptFallback(b)) {  // no data to load: its views are meshopt-compressed
                    buffers.push_back(data);
                    continue;
                }
                if (!b.contains("uri")) {
                    data = bin;
                } else {
                    std::string uri = b["uri"];
                    if (uri.compare(0, 5, "data:") == 0)
                        data = base64Decode(uri, uri.find(',') + 1);
                    else
                        data = readBytes(p.parent_path() / percentDecode(uri));
                }
                REQUIRE_MESSAGE(data.size() >= b.value("byteLength", size_t(0)), p << ": buffer shorter than byteLength");
                buffers.push_back(data);
            }
        }
    }

    const Json& arr(const char* key) const {
        static const Json empty = Json::array();
        return doc.contains(key) ? doc[key] : empty;
    }

    std::string viewBytes(size_t view) const {
        const Json& v = doc["bufferViews"].at(view);
        const std::string& buf = buffers.at(v["buffer"].get<size_t>());
        size_t off = v.value("byteOffset", size_t(0)), len = v["byteLength"];
        REQUIRE_MESSAGE(off + len <= buf.size(), path << ": bufferView[" << view << "] out of its buffer");
        return buf.substr(off, len);
    }

    AccessorData accessor(size_t index) const {
        const Json& a = doc["accessors"].at(index);
        AccessorData d;
        d.component_type = a["componentType"];
        d.type = a["type"];
        d.normalized = a.value("normalized", false);
        d.count = a["count"];
        d.elem_size = componentSize(d.component_type) * componentCount(d.type);
        REQUIRE_MESSAGE(d.elem_size > 0, path << ": accessor[" << index << "] type");
        d.bytes.assign(d.count * d.elem_size, '\0');
        if (a.contains("bufferView")) {
            size_t view = a["bufferView"];
            const Json& v = doc["bufferViews"][view];
            size_t stride = v.value("byteStride", size_t(0));
            if (stride == 0) stride = d.elem_size;
            std::string vb = viewBytes(view);
            size_t off = a.value("byteOffset", size_t(0));
            REQUIRE_MESSAGE((d.count == 0 || off + (d.count - 1) * stride + d.elem_size <= vb.size()),
                            path << ": accessor[" << index << "] out of its bufferView");
            for (size_t i = 0; i < d.count; ++i) memcpy(&d.bytes[i * d.elem_size], vb.data() + off + i * stride, d.elem_size);
        }
        if (a.contains("sparse")) {
            const Json& s = a["sparse"];
            size_t n = s["count"];
            AccessorData idx;
            idx.component_type = s["indices"]["componentType"];
            idx.elem_size = componentSize(idx.component_type);
            std::string ib = viewBytes(s["indices"]["bufferView"]);
            idx.bytes = ib.substr(s["indices"].value("byteOffset", size_t(0)), n * idx.elem_size);
            std::string vb = viewBytes(s["values"]["bufferView"]);
            size_t voff = s["values"].value("byteOffset", size_t(0));
            for (size_t k = 0; k < n; ++k) {
                uint32_t at = idx.uintAt(k);
                REQUIRE(at < d.count);
                memcpy(&d.bytes[at * d.elem_size], vb.data() + voff + k * d.elem_size, d.elem_size);
            }
        }
        return d;
    }

    // The triangle list of a primitive (strips and fans converted); empty for points and lines.
    std::vector<uint32_t> triangles(const Json& prim) const {
        int mode = prim.value("mode", 4);
        std::vector<uint32_t> idx;
        if (prim.contains("indices")) {
            AccessorData a = accessor(prim["indices"]);
            for (size_t i = 0; i < a.count; ++i) idx.push_back(a.uintAt(i));
        } else {
            size_t n = accessor(prim["attributes"]["POSITION"]).count;
            for (size_t i = 0; i < n; ++i) idx.push_back(uint32_t(i));
        }
        std::vector<uint32_t> tri;
        if (mode == 4) {
            tri.assign(idx.begin(), idx.end() - idx.size() % 3);
        } else if (mode == 5) {
            for (size_t i = 2; i < idx.size(); ++i) {
                if (i % 2 == 0) tri.insert(tri.end(), {idx[i - 2], idx[i - 1], idx[i]});
                else tri.insert(tri.end(), {idx[i - 1], idx[i - 2], idx[i]});
            }
        } else if (mode == 6) {
            for (size_t i = 2; i < idx.size(); ++i) tri.insert(tri.end(), {idx[0], idx[i - 1], idx[i]});
        }
        return tri;
    }

    size_t meshTriangles(size_t mesh) const {
        size_t n = 0;
        for (const Json& p : doc["meshes"][mesh]["primitives"]) n += triangles(p).size() / 3;
        return n;
    }

    // Bytes of an image, wherever they are stored; "<missing>" for an absent external file.
    std::string imageBytes(size_t image) const {
        const Json& im = doc["images"][image];
        if (im.contains("bufferView")) return viewBytes(im["bufferView"]);
        std::string uri = im.value("uri", std::string());
        if (uri.compare(0, 5, "data:") == 0) return base64Decode(uri, uri.find(',') + 1);
        fs::path f = path.parent_path() / percentDecode(uri);
        return fs::exists(f) ? readBytes(f) : std::string("<missing>");
    }
};

// The files a glTF file consists of: itself plus, for .gltf, its external buffers and images.
std::vector<fs::path> gltfFiles(const fs::path& path);
uint64_t fnv1a(const std::string& s);
// An accessor described by content, so that renumbered accessors compare equal.
std::string accessorDigest(const Gltf& g, size_t index);
std::string imageDigest(const Gltf& g, size_t image);
bool contains(const Json& arr, const std::string& s);
// A GLB of this JSON and BIN chunk.
std::string glbBytes(const Json& doc, const std::string& bin);
// The bytes of every KHR_draco_mesh_compression payload, in mesh and primitive order.
std::vector<std::string> dracoPayloads(const Gltf& g);

}  // namespace e2e
