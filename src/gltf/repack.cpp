// The output of every compressed run: accessors nothing refers to are dropped (the input's
// replaced data, the compressed bytes of decoded input), and every other stream, input or new,
// is written once into one tightly packed bufferView of its own in one buffer, meshopt-encoded
// with --meshopt: first the LOD levels of every chain, coarsest first, one byte range per level
// (streams and Draco payloads), then the other streams in id order.
#include "compress.h"

#include "meshopt_io.h"

#include <cassert>

namespace gltflod {
namespace {

// The bytes of bufferView id v: an input view (which readDocument checked lies inside its
// buffer) or a new one.
const uint8_t* viewBytes(const Document& doc, int64_t v, uint64_t* length) {
    if (size_t(v) >= doc.input_views) {
        const std::vector<uint8_t>& bytes = doc.new_views[size_t(v) - doc.input_views];
        *length = bytes.size();
        return bytes.data();
    }
    const Json& view = doc.json["bufferViews"][size_t(v)];
    *length = view["byteLength"].get<uint64_t>();
    return doc.buffers[view["buffer"].get<size_t>()].data() + view.value("byteOffset", uint64_t(0));
}

// The meshes of every MSFT_lod chain's levels LOD1..n, coarsest first, chain by chain in node
// order (each mesh once): repack writes their streams first, so each level is one byte range and
// the coarse levels come first, ahead of LOD0 and everything else.
std::vector<size_t> levelMeshesCoarsestFirst(const Json& json) {
    std::vector<size_t> order;
    const Json* nodes = member(json, "nodes");
    const Json* meshes = member(json, "meshes");
    if (!nodes || !meshes) return order;
    std::vector<uint8_t> seen(meshes->size(), 0);
    for (const Json& node : *nodes) {
        const Json* ext = member(node, "extensions");
        const Json* lod = ext ? member(*ext, "MSFT_lod") : nullptr;
        const Json* ids = lod ? member(*lod, "ids") : nullptr;
        if (!ids || !ids->is_array()) continue;
        for (size_t k = ids->size(); k-- > 0;) {
            const Json& id = (*ids)[k];
            if (!id.is_number_integer() || id.get<int64_t>() < 0 || size_t(id.get<int64_t>()) >= nodes->size()) continue;
            const Json* mesh = member((*nodes)[id.get<size_t>()], "mesh");
            if (!mesh || !mesh->is_number_integer() || mesh->get<int64_t>() < 0 || size_t(mesh->get<int64_t>()) >= meshes->size()) continue;
            size_t m = mesh->get<size_t>();
            if (!seen[m]) order.push_back(m);
            seen[m] = 1;
        }
    }
    return order;
}

// The accessors a mesh's primitives refer to, in order: attributes, indices, morph targets.
template <typename F>
void forEachMeshAccessor(const Json& mesh, F fn) {
    const Json* prims = member(mesh, "primitives");
    if (!prims) return;
    for (const Json& prim : *prims) {
        if (const Json* attrs = member(prim, "attributes"))
            for (const Json& a : *attrs) fn(accessorIndex(a));
        if (const Json* ind = member(prim, "indices")) fn(accessorIndex(*ind));
        if (const Json* targets = member(prim, "targets"))
            for (const Json& t : *targets)
                for (const Json& a : t) fn(accessorIndex(a));
    }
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

uint32_t repack(Document& doc, bool meshopt, bool filters, const std::atomic<bool>* cancel) {
    Json& json = doc.json;
    const size_t input_count = doc.input_accessors, accessor_count = doc.input_accessors + doc.new_accessors.size();
    std::vector<uint8_t> use(accessor_count, 0);
    forEachAccessorRef(json, [&](Json& ref, uint8_t u) {
        int64_t a = accessorIndex(ref);
        if (a >= 0 && size_t(a) < accessor_count) use[size_t(a)] |= u;
    });
    std::vector<int64_t> new_index(accessor_count, -1);
    Json accessors = Json::array();
    std::vector<uint8_t> bin;
    Json scratch = Json::object();
    scratch["bufferViews"] = Json::array();
    Appender app(scratch, bin, 0);
    // With --meshopt every view is encoded as it is written when the codec takes it: the
    // compressed bytes go into buffer 0, the view's decoded layout into the fallback buffer 1.
    uint64_t fallback = 0;
    uint32_t compressed = 0;
    auto raw = [&](int64_t old_view, uint64_t offset, uint64_t length) {
        uint64_t view_length = 0;
        const uint8_t* data = viewBytes(doc, old_view, &view_length);
        assert(offset + length <= view_length);  // sparse data inside its view (validateDocument)
        return app.view(data + offset, 1, size_t(length), 0);
    };
    // One accessor's elements as a view; *bounds becomes what its min/max describe.
    auto stream = [&](const AccessorData& d, uint8_t u, bool unit_vectors, AccessorData* filtered, const AccessorData** bounds) {
        int target = (u & kVertex) ? kGltfArrayBuffer : (u & (kTriangleIndices | kOtherIndices)) ? kGltfElementArrayBuffer : 0;
        *bounds = &d;
        MeshoptEncoded enc;
        size_t stride;
        if (meshopt) {
            std::vector<uint8_t> layout = viewLayout(d.bytes.data(), d.elem_size, d.count, target, &stride);
            const AccessorData* octahedral = filters && unit_vectors && u == kVertex ? &d : nullptr;
            if (encodeMeshoptView(layout.data(), stride, d.count, u, octahedral, &enc, filtered)) {
                if (octahedral && stride == 4) *bounds = filtered;
                ++compressed;
                return app.meshoptView(std::move(enc), stride, d.count, target, 1, &fallback);
            }
        }
        return app.view(d.bytes.data(), d.elem_size, d.count, target);
    };
    auto emitAccessor = [&](size_t a) {
        checkCancel(cancel, doc.path);  // each accessor is one meshopt encoding at most
        new_index[a] = int64_t(accessors.size());
        AccessorData filtered;
        const AccessorData* bounds = nullptr;
        if (a >= input_count) {
            // A stream gltf-lod made: written here, once.
            NewAccessor& n = doc.new_accessors[a - input_count];
            int64_t v = n.target == kNoView ? kNoView : stream(n.data, use[a], n.unit_vectors, &filtered, &bounds);
            accessors.push_back(Appender::accessorJson(n.data, v, n.bounds ? (bounds ? bounds : &n.data) : nullptr));
            n.data = AccessorData();
            return;
        }
        Json acc = json["accessors"][a];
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
            acc.erase("sparse");  // densified: its base view may be shared with other data
            acc.erase("byteOffset");
            acc["bufferView"] = stream(elements(doc, int64_t(a)), use[a], false, &filtered, &bounds);
        }
        accessors.push_back(std::move(acc));
    };
    auto emitDraco = [&](Json& mesh) {
        for (Json& prim : mesh["primitives"])
            if (prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression")) {
                Json& ext = prim["extensions"]["KHR_draco_mesh_compression"];
                int64_t v = ext["bufferView"].get<int64_t>();
                uint64_t length = 0;
                viewBytes(doc, v, &length);
                ext["bufferView"] = raw(v, 0, length);
            }
    };
    // Emission order: the LOD levels of every chain, coarsest first, each level's streams and
    // Draco payloads together (one byte range per level); then the other streams in id order,
    // images, the other meshes' Draco payloads.
    const std::vector<size_t> level_meshes = levelMeshesCoarsestFirst(json);
    std::vector<uint8_t> placed(accessor_count, 0), level_mesh(json.contains("meshes") ? json["meshes"].size() : 0, 0);
    for (size_t m : level_meshes) {
        forEachMeshAccessor(json["meshes"][m], [&](int64_t a) {
            if (a >= 0 && size_t(a) < accessor_count && use[size_t(a)] && !placed[size_t(a)]) {
                placed[size_t(a)] = 1;
                emitAccessor(size_t(a));
            }
        });
        emitDraco(json["meshes"][m]);
        level_mesh[m] = 1;
    }
    for (size_t a = 0; a < accessor_count; ++a)
        if (use[a] && !placed[a]) emitAccessor(a);
    if (json.contains("images"))
        for (Json& im : json["images"])
            if (im.contains("bufferView")) {
                int64_t v = im["bufferView"].get<int64_t>();
                uint64_t length = 0;
                viewBytes(doc, v, &length);
                im["bufferView"] = raw(v, 0, length);
            }
    for (size_t m = 0; m < level_mesh.size(); ++m)
        if (!level_mesh[m]) emitDraco(json["meshes"][m]);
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
    if (compressed) {
        json["buffers"].push_back(Json{{"byteLength", fallback}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
        doc.buffers.emplace_back();
        // The fallback buffer holds no data, so a reader without the extension cannot show the file.
        addExtensionName(json, "extensionsUsed", "EXT_meshopt_compression");
        addExtensionName(json, "extensionsRequired", "EXT_meshopt_compression");
    }
    doc.new_accessors.clear();
    doc.new_views.clear();
    doc.decoded.clear();
    doc.input_accessors = json.contains("accessors") ? json["accessors"].size() : 0;
    doc.input_views = json.contains("bufferViews") ? json["bufferViews"].size() : 0;
    return compressed;
}

}  // namespace gltflod
