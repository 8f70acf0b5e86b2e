// --emit files: one complete file per level (contract in lod.h); accessor references are
// compress.h's forEachAccessorRef. Level k's file is the scene with
// every chained node showing its level k (or the coarsest it has), and only what that
// file uses: meshes, accessors and bufferViews nothing refers to are dropped and the views that
// are left are packed into one buffer (with --meshopt, plus a fallback buffer of the file's own).
// With a .gltf output the bytes that two or more of the files use go once into a shared buffer
// (sharedBuffer) that each of those files refers to.
#include "compress.h"
#include "lod.h"
#include "meshopt_io.h"

#include <cstring>
#include <string_view>
#include <unordered_map>

namespace gltflod {
namespace {

// Every bufferView reference: accessors (and their sparse parts), images, Draco payloads.
template <typename F>
void forEachViewRef(Json& json, F fn) {
    auto ref = [&](Json& j, const char* key) {
        if (j.is_object() && j.contains(key) && j[key].is_number_integer()) fn(j[key]);
    };
    if (json.contains("accessors"))
        for (Json& a : json["accessors"]) {
            ref(a, "bufferView");
            if (a.contains("sparse")) {
                ref(a["sparse"]["indices"], "bufferView");
                ref(a["sparse"]["values"], "bufferView");
            }
        }
    if (json.contains("images"))
        for (Json& image : json["images"]) ref(image, "bufferView");
    if (json.contains("meshes"))
        for (Json& mesh : json["meshes"])
            for (Json& prim : mesh["primitives"])
                if (prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression"))
                    ref(prim["extensions"]["KHR_draco_mesh_compression"], "bufferView");
}

// Drops the elements of json[key] that `used` does not mark and renumbers the references.
template <typename Refs>
void dropUnused(Json& json, const char* key, const std::vector<uint8_t>& used, Refs refs) {
    std::vector<int64_t> remap(used.size(), -1);
    Json kept = Json::array();
    for (size_t i = 0; i < used.size(); ++i)
        if (used[i]) {
            remap[i] = int64_t(kept.size());
            kept.push_back(std::move(json[key][i]));
        }
    json[key] = std::move(kept);
    refs(json, [&](Json& j) { j = remap[j.get<size_t>()]; });
    if (json[key].empty()) json.erase(key);
}

// Only to bucket ranges: equal bytes are always compared.
size_t hashBytes(const uint8_t* p, uint64_t n) { return std::hash<std::string_view>()(std::string_view(reinterpret_cast<const char*>(p), size_t(n))); }

}  // namespace

std::string levelFilePath(const std::string& output, size_t level) {
    size_t dot = output.rfind('.');
    return output.substr(0, dot) + "_LOD" + std::to_string(level) + output.substr(dot);
}

std::string sharedBufferPath(const std::string& output, const Json& json) {
    const std::string dir = folderOf(output), stem = output.substr(dir.size(), output.rfind('.') - dir.size());
    std::string name = stem + "_shared.bin";
    // As the writer names a .bin: never the name of an image the files refer to.
    auto taken = [&](const std::string& n) {
        if (const Json* images = member(json, "images"); images && images->is_array())
            for (const Json& im : *images)
                if (const Json* uri = member(im, "uri"))
                    if (uri->is_string() && uriToPath(uri->get<std::string>()) == n) return true;
        return false;
    };
    while (taken(name)) name = stem + "_shared.lod" + std::to_string(name.size()) + ".bin";
    return dir + name;
}

SharedBuffer sharedBuffer(const std::vector<std::vector<SourceRange>>& files, const std::vector<std::vector<uint8_t>>& buffers) {
    struct Seen {
        SourceRange range;
        size_t file;
        bool shared;
    };
    std::vector<Seen> seen;  // distinct bytes, in the order first met
    std::unordered_map<size_t, std::vector<size_t>> bucket;  // hash -> seen
    auto bytes = [&](const SourceRange& r) { return buffers[r.buffer].data() + r.offset; };
    auto same = [&](const SourceRange& a, const SourceRange& b) {
        if (a.length != b.length) return false;
        return (a.buffer == b.buffer && a.offset == b.offset) || memcmp(bytes(a), bytes(b), size_t(a.length)) == 0;
    };
    for (size_t k = 0; k < files.size(); ++k)
        for (const SourceRange& r : files[k]) {
            if (!r.length) continue;
            std::vector<size_t>& b = bucket[hashBytes(bytes(r), r.length)];
            size_t found = SIZE_MAX;
            for (size_t i : b)
                if (same(seen[i].range, r)) {
                    found = i;
                    break;
                }
            if (found == SIZE_MAX) {
                b.push_back(seen.size());
                seen.push_back({r, k, false});
            } else if (seen[found].file != k) {
                seen[found].shared = true;
            }
        }
    // Each range 4-aligned, as levelFile packs a file's own (accessors need at most 4).
    SharedBuffer s;
    for (const Seen& e : seen) {
        if (!e.shared) continue;
        s.data.resize((s.data.size() + 3) & ~size_t(3));
        s.ranges[hashBytes(bytes(e.range), e.range.length)].push_back(s.data.size());
        s.data.insert(s.data.end(), bytes(e.range), bytes(e.range) + e.range.length);
    }
    s.data.resize((s.data.size() + 3) & ~size_t(3));
    return s;
}

int64_t findShared(const SharedBuffer& shared, const uint8_t* p, uint64_t n) {
    if (!n) return -1;
    auto it = shared.ranges.find(hashBytes(p, n));
    if (it == shared.ranges.end()) return -1;
    for (uint64_t at : it->second)
        if (at + n <= shared.data.size() && memcmp(shared.data.data() + at, p, size_t(n)) == 0) return int64_t(at);
    return -1;
}

LevelFile levelFile(const Json& json, const std::vector<std::vector<uint8_t>>& buffers, const std::vector<std::vector<int64_t>>& node_levels,
                    size_t level, const std::vector<uint8_t>& keep_mesh, const SharedBuffer* shared) {
    LevelFile f;
    f.json = json;
    Json& j = f.json;
    for (size_t i = 0; i < node_levels.size() && level > 0; ++i) {
        const std::vector<int64_t>& lods = node_levels[i];
        if (!lods.empty()) j["nodes"][i]["mesh"] = lods[std::min(level, lods.size()) - 1];
    }
    if (!unknownExtension(j).empty()) {  // its references are unknown: nothing is dropped
        f.buffers = buffers;
        return f;
    }
    Json unpruned = j;
    // Meshes: those a node shows, and the input's own that no node showed.
    size_t mesh_count = j.contains("meshes") ? j["meshes"].size() : 0;
    std::vector<uint8_t> used_mesh(mesh_count, 0);
    for (size_t m = 0; m < mesh_count && m < keep_mesh.size(); ++m) used_mesh[m] = keep_mesh[m];
    if (j.contains("nodes"))
        for (const Json& node : j["nodes"])
            if (node.contains("mesh")) used_mesh[node["mesh"].get<size_t>()] = 1;
    if (mesh_count)
        dropUnused(j, "meshes", used_mesh, [](Json& doc, auto fn) {
            if (doc.contains("nodes"))
                for (Json& node : doc["nodes"])
                    if (node.contains("mesh")) fn(node["mesh"]);
        });
    // Accessors, then bufferViews, that something still refers to.
    size_t accessor_count = j.contains("accessors") ? j["accessors"].size() : 0;
    std::vector<uint8_t> used_accessor(accessor_count, 0);
    forEachAccessorRef(j, [&](Json& r, Use) { used_accessor[r.get<size_t>()] = 1; });
    if (accessor_count)
        dropUnused(j, "accessors", used_accessor, [](Json& doc, auto fn) { forEachAccessorRef(doc, [&](Json& r, Use) { fn(r); }); });
    size_t view_count = j.contains("bufferViews") ? j["bufferViews"].size() : 0;
    std::vector<uint8_t> used_view(view_count, 0);
    forEachViewRef(j, [&](Json& r) { used_view[r.get<size_t>()] = 1; });
    if (view_count) dropUnused(j, "bufferViews", used_view, [](Json& doc, auto fn) { forEachViewRef(doc, fn); });
    // The views left, packed into one buffer at 4-byte aligned offsets. A meshopt view brings its
    // compressed bytes (the extension's range) instead, and its decoded layout moves into this
    // file's own fallback buffer, packed the same way, so that each file's fallback covers only its
    // views. A view whose bytes are not in memory cannot be packed: then nothing is dropped.
    const Json* buffers_json = member(json, "buffers");
    auto isFallback = [&](size_t b) {
        return b < buffers.size() && buffers[b].empty() && buffers_json && b < buffers_json->size() &&
               isMeshoptFallbackBuffer((*buffers_json)[b]);
    };
    auto inMemory = [&](const Json& range) {
        size_t b = range["buffer"].get<size_t>();
        uint64_t end = range.value("byteOffset", uint64_t(0)) + range["byteLength"].get<uint64_t>();
        return b < buffers.size() && end <= buffers[b].size();
    };
    const Json* fallback_json = nullptr;  // the first fallback buffer a view uses: the file's own copies it
    if (j.contains("bufferViews"))
        for (Json& view : j["bufferViews"]) {
            const char* name = nullptr;
            bool packable = inMemory(view);
            if (!packable && findMeshoptExtension(view, &name) && isFallback(view["buffer"].get<size_t>())) {
                packable = inMemory(view["extensions"][name]);
                if (!fallback_json) fallback_json = &(*buffers_json)[view["buffer"].get<size_t>()];
            }
            if (!packable) {
                f.json = std::move(unpruned);
                f.buffers = buffers;
                return f;
            }
        }
    std::vector<uint8_t> data;
    uint64_t fallback = 0;
    // The shared buffer comes after the file's own and its fallback buffer.
    const int64_t shared_index = fallback_json ? 2 : 1;
    bool uses_shared = false;
    auto pack = [&](Json& range) {
        const size_t b = range["buffer"].get<size_t>();
        const std::vector<uint8_t>& src = buffers[b];
        uint64_t offset = range.value("byteOffset", uint64_t(0)), length = range["byteLength"].get<uint64_t>();
        f.packed.push_back({b, offset, length});
        if (int64_t at = shared ? findShared(*shared, src.data() + offset, length) : -1; at >= 0) {
            range["buffer"] = shared_index;
            range["byteOffset"] = at;
            uses_shared = true;
            return;
        }
        data.resize((data.size() + 3) & ~size_t(3));
        range["buffer"] = 0;
        range["byteOffset"] = data.size();
        data.insert(data.end(), src.begin() + int64_t(offset), src.begin() + int64_t(offset + length));
    };
    if (j.contains("bufferViews"))
        for (Json& view : j["bufferViews"]) {
            const char* name = nullptr;
            if (!findMeshoptExtension(view, &name) || !isFallback(view["buffer"].get<size_t>())) {
                pack(view);
                if (view["byteOffset"] == 0) view.erase("byteOffset");
                continue;
            }
            pack(view["extensions"][name]);
            fallback = (fallback + 3) & ~uint64_t(3);
            view["buffer"] = 1;
            view["byteOffset"] = fallback;
            fallback += view["byteLength"].get<uint64_t>();
        }
    data.resize((data.size() + 3) & ~size_t(3));
    j.erase("buffers");
    if (!data.empty() || fallback_json || uses_shared) {  // buffer 0 (perhaps empty: the writer drops it) keeps the numbers
        j["buffers"] = Json::array({Json{{"byteLength", data.size()}}});
        f.buffers.push_back(std::move(data));
    }
    if (fallback_json) {
        Json fallback_buffer = *fallback_json;
        fallback_buffer["byteLength"] = fallback;
        j["buffers"].push_back(std::move(fallback_buffer));
        f.buffers.emplace_back();  // no data: the writer keeps it a buffer of its own
    }
    if (uses_shared) {
        j["buffers"].push_back(Json{{"byteLength", shared->data.size()}});  // the writer gives it its uri
        f.buffers.emplace_back();                                            // written once, by writeLevelFiles
        f.shared_buffer = shared_index;
    }
    return f;
}

}  // namespace gltflod
