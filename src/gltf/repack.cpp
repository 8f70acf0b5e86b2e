// Garbage collection and repacking for every compressed output: accessors nothing refers to are
// dropped, the rest get one tightly packed bufferView each in one buffer.
#include "compress.h"

#include <cassert>

namespace gltflod {
namespace {

// The bytes of bufferViews[v] (which readDocument checked lies inside its buffer).
const uint8_t* viewBytes(const Document& doc, int64_t v, uint64_t* length) {
    const Json& view = doc.json["bufferViews"][size_t(v)];
    *length = view["byteLength"].get<uint64_t>();
    return doc.buffers[view["buffer"].get<size_t>()].data() + view.value("byteOffset", uint64_t(0));
}

}  // namespace

// An extension in use that may refer to accessors, bufferViews or buffers in ways this tool does
// not follow; "" when there is none.
std::string unknownExtension(const Json& json) {
    if (const Json* used = member(json, "extensionsUsed"))
        for (const Json& e : *used) {
            if (!e.is_string()) continue;
            std::string name = e.get<std::string>();
            if (name != "KHR_draco_mesh_compression" && name != "EXT_meshopt_compression" && !passThroughExtension(name))
                return name;
        }
    return "";
}

std::vector<ViewInfo> repack(Document& doc, const std::set<int64_t>& unit_vectors) {
    Json& json = doc.json;
    size_t accessor_count = json.contains("accessors") ? json["accessors"].size() : 0;
    std::vector<uint8_t> use(accessor_count, 0);
    forEachAccessorRef(json, [&](Json& ref, uint8_t u) {
        int64_t a = accessorIndex(ref);
        if (a >= 0 && size_t(a) < accessor_count) use[size_t(a)] |= u;
    });
    // The 8-bit normals and tangents --quantize wrote, if used as nothing else.
    std::vector<int8_t> unit(accessor_count, 0);
    for (int64_t a : unit_vectors)
        if (a >= 0 && size_t(a) < accessor_count) unit[size_t(a)] = 1;
    std::vector<int64_t> new_index(accessor_count, -1);
    Json old_accessors = json.contains("accessors") ? json["accessors"] : Json::array();
    Json accessors = Json::array();
    Json views = Json::array();
    std::vector<uint8_t> bin;
    std::vector<ViewInfo> info;
    Json scratch = Json::object();
    scratch["bufferViews"] = Json::array();
    Appender app(scratch, bin, 0);
    auto raw = [&](int64_t old_view, uint64_t offset, uint64_t length) {
        uint64_t view_length = 0;
        const uint8_t* data = viewBytes(doc, old_view, &view_length);
        assert(offset + length <= view_length);  // sparse data inside its view (validateDocument)
        int64_t v = app.view(data + offset, 1, size_t(length), 0);
        info.push_back(ViewInfo{});
        return v;
    };
    for (size_t a = 0; a < accessor_count; ++a) {
        if (!use[a]) continue;
        Json acc = old_accessors[a];
        std::string where = "accessors[" + std::to_string(a) + "]";
        if (acc.contains("sparse") && !acc.contains("bufferView")) {
            // Kept sparse (morph targets are often mostly zero): indices and values copied.
            Json& sp = acc["sparse"];
            uint64_t n = sp["count"].get<uint64_t>();
            int ict = int(sp["indices"]["componentType"].get<int64_t>());
            uint64_t ioff = sp["indices"].value("byteOffset", uint64_t(0)), voff = sp["values"].value("byteOffset", uint64_t(0));
            uint64_t elem = elementSize(int(acc["componentType"].get<int64_t>()), acc["type"].get<std::string>());
            sp["indices"]["bufferView"] = raw(sp["indices"]["bufferView"].get<int64_t>(), ioff, n * componentSize(ict));
            sp["indices"].erase("byteOffset");
            sp["values"]["bufferView"] = raw(sp["values"]["bufferView"].get<int64_t>(), voff, n * elem);
            sp["values"].erase("byteOffset");
        } else if (acc.contains("bufferView")) {
            AccessorData d = readAccessor(doc, int64_t(a));
            acc.erase("sparse");  // densified: its base view may be shared with other data
            acc.erase("byteOffset");
            int target = (use[a] & kVertex) ? kGltfArrayBuffer : (use[a] & (kTriangleIndices | kOtherIndices)) ? kGltfElementArrayBuffer : 0;
            acc["bufferView"] = app.view(d.bytes.data(), d.elem_size, d.count, target);
            ViewInfo vi;
            vi.use = use[a];
            vi.elem = target == kGltfArrayBuffer ? (d.elem_size + 3) & ~3u : d.elem_size;
            vi.count = d.count;
            vi.component_type = d.component_type;
            vi.unit_vectors = unit[a] == 1 && (use[a] == kVertex);
            vi.accessor = int64_t(accessors.size());
            info.push_back(vi);
        }
        new_index[a] = int64_t(accessors.size());
        accessors.push_back(std::move(acc));
    }
    if (json.contains("images"))
        for (Json& im : json["images"])
            if (im.contains("bufferView")) {
                int64_t v = im["bufferView"].get<int64_t>();
                uint64_t length = 0;
                viewBytes(doc, v, &length);
                im["bufferView"] = raw(v, 0, length);
            }
    if (json.contains("meshes"))
        for (Json& mesh : json["meshes"])
            for (Json& prim : mesh["primitives"])
                if (prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression")) {
                    Json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
                    int64_t v = ext["bufferView"].get<int64_t>();
                    uint64_t length = 0;
                    viewBytes(doc, v, &length);
                    ext["bufferView"] = raw(v, 0, length);
                }
    forEachAccessorRef(json, [&](Json& ref, uint8_t) {
        int64_t a = accessorIndex(ref);
        if (a >= 0 && size_t(a) < accessor_count) ref = new_index[size_t(a)];
    });
    while (bin.size() % 4) bin.push_back(0);
    if (accessors.empty()) json.erase("accessors");
    else json["accessors"] = std::move(accessors);
    if (scratch["bufferViews"].empty()) json.erase("bufferViews");
    else json["bufferViews"] = std::move(scratch["bufferViews"]);
    Json buffer = json.contains("buffers") && !json["buffers"].empty() ? json["buffers"][0] : Json::object();
    buffer.erase("uri");
    buffer.erase("extensions");
    buffer["byteLength"] = bin.size();
    if (bin.empty()) {
        json.erase("buffers");
        doc.buffers.clear();
    } else {
        json["buffers"] = Json::array({buffer});
        doc.buffers.assign(1, std::move(bin));
    }
    return info;
}

}  // namespace gltflod
