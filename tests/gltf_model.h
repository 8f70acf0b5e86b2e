// A glTF document built in a test: JSON plus the bytes of buffer 0, for the bad-input suites
// (tests/test_bad_input.cpp, tests/test_bad_input_data.cpp). Header-only.
#pragma once

#include "e2e.h"
#include "gltf_oracle.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace e2e {

inline std::string le32s(uint32_t v) {
    std::string s(4, '\0');
    for (int i = 0; i < 4; ++i) s[size_t(i)] = char(uint8_t(v >> (8 * i)));
    return s;
}

template <typename T>
std::string bytesOf(const std::vector<T>& v) {
    return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
}

struct Model {
    Json json = {{"asset", {{"version", "2.0"}}}};
    std::string bin;

    int view(const std::string& bytes, int target = 0, int stride = 0) {
        while (bin.size() % 4) bin.push_back('\0');
        Json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}};
        if (stride) v["byteStride"] = stride;
        if (target) v["target"] = target;
        bin += bytes;
        json["bufferViews"].push_back(v);
        return int(json["bufferViews"].size()) - 1;
    }
    int accessor(int view, int component_type, const char* type, size_t count, bool normalized = false) {
        Json a = {{"componentType", component_type}, {"type", type}, {"count", count}};
        if (view >= 0) a["bufferView"] = view;
        if (normalized) a["normalized"] = true;
        json["accessors"].push_back(a);
        return int(json["accessors"].size()) - 1;
    }
    // A float accessor in a view of its own, with min/max for VEC3 data, or for every type with
    // all_bounds (animation inputs need them too).
    int floats(const std::vector<float>& v, const char* type, int target = 34962, bool all_bounds = false) {
        size_t n = componentCount(type);
        int a = accessor(view(bytesOf(v), target), 5126, type, v.size() / n);
        if (!all_bounds && std::string(type) != "VEC3") return a;
        Json lo = Json::array(), hi = Json::array();
        for (size_t j = 0; j < n; ++j) {
            float l = INFINITY, h = -INFINITY;
            for (size_t i = j; i < v.size(); i += n) l = std::min(l, v[i]), h = std::max(h, v[i]);
            lo.push_back(l);
            hi.push_back(h);
        }
        json["accessors"][size_t(a)]["min"] = lo;
        json["accessors"][size_t(a)]["max"] = hi;
        return a;
    }
    int indices(const std::vector<uint32_t>& v) { return accessor(view(bytesOf(v), 34963), 5125, "SCALAR", v.size()); }
    // buffers[0] with `uri` ("" for a GLB BIN chunk); the JSON text.
    std::string text(const std::string& uri = "model.bin") {
        while (bin.size() % 4) bin.push_back('\0');
        Json b = {{"byteLength", bin.size()}};
        if (!uri.empty()) b["uri"] = uri;
        json["buffers"] = Json::array({b});
        return json.dump();
    }
    std::string glb() {
        std::string j = text("");
        while (j.size() % 4) j.push_back(' ');
        std::string out = "glTF" + le32s(2) + le32s(uint32_t(12 + 8 + j.size() + 8 + bin.size()));
        out += le32s(uint32_t(j.size())) + "JSON" + j;
        out += le32s(uint32_t(bin.size())) + std::string("BIN\0", 4) + bin;
        return out;
    }
    size_t vertices() const { return json["accessors"][0]["count"].get<size_t>(); }
};

}  // namespace e2e
