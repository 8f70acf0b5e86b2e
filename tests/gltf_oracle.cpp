// The tests' own glTF reader (declarations in gltf_oracle.h).
#include "gltf_oracle.h"

#include <algorithm>
#include <cstring>
#include <sstream>

namespace e2e {

std::string base64Decode(const std::string& s, size_t from) {
    auto val = [](char c) -> int {
        if (c >= 'A' && c <= 'Z') return c - 'A';
        if (c >= 'a' && c <= 'z') return c - 'a' + 26;
        if (c >= '0' && c <= '9') return c - '0' + 52;
        if (c == '+' || c == '-') return 62;
        if (c == '/' || c == '_') return 63;
        return -1;
    };
    std::string out;
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = from; i < s.size(); ++i) {
        int v = val(s[i]);
        if (v < 0) continue;
        acc = (acc << 6) | uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out.push_back(char((acc >> bits) & 0xff));
        }
    }
    return out;
}

std::string percentDecode(const std::string& s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '%' && i + 2 < s.size()) {
            out.push_back(char(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
            i += 2;
        } else {
            out.push_back(s[i]);
        }
    }
    return out;
}

uint32_t le32(const std::string& b, size_t at) {
    uint32_t v = 0;
    for (int i = 3; i >= 0; --i) v = (v << 8) | uint8_t(b[at + i]);
    return v;
}

size_t componentSize(int type) {
    switch (type) {
    case 5120: case 5121: return 1;
    case 5122: case 5123: return 2;
    case 5125: case 5126: return 4;
    default: return 0;
    }
}

size_t componentCount(const std::string& type) {
    static const std::map<std::string, size_t> n = {{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4},
                                                    {"MAT2", 4},   {"MAT3", 9}, {"MAT4", 16}};
    auto it = n.find(type);
    return it == n.end() ? 0 : it->second;
}

// A buffer tagged `extensions.{EXT,KHR}_meshopt_compression.fallback: true`.
bool isMeshoptFallback(const Json& b) {
    if (!b.contains("extensions") || !b["extensions"].is_object()) return false;
    for (const char* x : kMeshoptExtensions)
        if (b["extensions"].contains(x) && b["extensions"][x].value("fallback", false)) return true;
    return false;
}

std::vector<fs::path> gltfFiles(const fs::path& path) {
    std::vector<fs::path> files = {path};
    if (ext(path.string()) != ".gltf" || !fs::exists(path)) return files;
    Json doc = Json::parse(readBytes(path), nullptr, false);
    if (doc.is_discarded()) return files;
    for (const char* key : {"buffers", "images"})
        if (doc.contains(key))
            for (const Json& b : doc[key])
                if (b.contains("uri") && b["uri"].get<std::string>().compare(0, 5, "data:") != 0)
                    files.push_back(path.parent_path() / percentDecode(b["uri"]));
    return files;
}

uint64_t fnv1a(const std::string& s) {
    uint64_t h = 1469598103934665603ull;
    for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
    return h;
}

// An accessor described by content, so that renumbered accessors compare equal.
std::string accessorDigest(const Gltf& g, size_t index) {
    AccessorData d = g.accessor(index);
    const Json& a = g.doc["accessors"][index];
    std::ostringstream s;
    s << "accessor " << d.type << " " << d.component_type << (d.normalized ? " normalized" : "") << " x" << d.count
      << " #" << std::hex << fnv1a(d.bytes);
    if (a.contains("min")) s << " min" << a["min"].dump();
    if (a.contains("max")) s << " max" << a["max"].dump();
    return s.str();
}

std::string imageDigest(const Gltf& g, size_t image) {
    std::ostringstream s;
    s << "image #" << std::hex << fnv1a(g.imageBytes(image));
    return s.str();
}

bool contains(const Json& arr, const std::string& s) {
    return arr.is_array() && std::find(arr.begin(), arr.end(), Json(s)) != arr.end();
}

std::string glbBytes(const Json& doc, const std::string& bin) {
    std::string json = doc.dump();
    while (json.size() % 4) json += ' ';
    std::string b = bin;
    while (b.size() % 4) b += '\0';
    auto u32 = [](std::string& s, uint32_t v) {
        for (int i = 0; i < 4; ++i) s += char((v >> (8 * i)) & 0xff);
    };
    std::string out = "glTF";
    u32(out, 2);
    u32(out, uint32_t(12 + 8 + json.size() + (b.empty() ? 0 : 8 + b.size())));
    u32(out, uint32_t(json.size()));
    u32(out, 0x4E4F534Au);
    out += json;
    if (!b.empty()) {
        u32(out, uint32_t(b.size()));
        u32(out, 0x004E4942u);
        out += b;
    }
    return out;
}

std::vector<std::string> dracoPayloads(const Gltf& g) {
    std::vector<std::string> out;
    for (const Json& mesh : g.arr("meshes"))
        for (const Json& prim : mesh["primitives"])
            if (prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression"))
                out.push_back(g.viewBytes(prim["extensions"]["KHR_draco_mesh_compression"]["bufferView"]));
    return out;
}

}  // namespace e2e
