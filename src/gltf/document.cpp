// Appending views and accessors to a JSON tree (contract in scene.h).
#include "document.h"

#include <cstring>

namespace gltflod {

int64_t Appender::view(const uint8_t* data, size_t elem, size_t count, int target) {
    while (bin_.size() % 4) bin_.push_back(0);
    size_t stride = target == 34962 ? (elem + 3) & ~size_t(3) : elem;
    size_t offset = bin_.size();
    bin_.resize(offset + stride * count, 0);
    for (size_t i = 0; i < count; ++i) memcpy(&bin_[offset + i * stride], data + i * elem, elem);
    Json v = Json::object();
    v["buffer"] = buffer_;
    v["byteOffset"] = offset;
    v["byteLength"] = stride * count;
    if (target == 34962) v["byteStride"] = stride;
    if (target) v["target"] = target;
    json_["bufferViews"].push_back(std::move(v));
    return int64_t(json_["bufferViews"].size()) - 1;
}

int64_t Appender::attribute(const AccessorData& a, bool with_bounds) {
    Json acc = Json::object();
    acc["bufferView"] = view(a.bytes.data(), a.elem_size, a.count, 34962);
    acc["componentType"] = a.component_type;
    if (a.normalized) acc["normalized"] = true;
    acc["count"] = a.count;
    acc["type"] = a.type;
    if (with_bounds && a.count > 0) setBounds(acc, a);
    json_["accessors"].push_back(std::move(acc));
    return int64_t(json_["accessors"].size()) - 1;
}

int64_t Appender::indices(const std::vector<uint32_t>& idx, uint32_t vertex_count) {
    Json acc = Json::object();
    if (vertex_count <= 65535) {
        std::vector<uint16_t> small(idx.begin(), idx.end());
        acc["bufferView"] = view(reinterpret_cast<const uint8_t*>(small.data()), 2, small.size(), 34963);
        acc["componentType"] = 5123;
    } else {
        acc["bufferView"] = view(reinterpret_cast<const uint8_t*>(idx.data()), 4, idx.size(), 34963);
        acc["componentType"] = 5125;
    }
    acc["count"] = idx.size();
    acc["type"] = "SCALAR";
    json_["accessors"].push_back(std::move(acc));
    return int64_t(json_["accessors"].size()) - 1;
}

}  // namespace gltflod
