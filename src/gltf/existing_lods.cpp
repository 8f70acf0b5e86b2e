// --existing-lods rebuild: the input's MSFT_lod chains dropped before the run, so that their LOD0
// meshes get new chains (contract in lod.h).
#include "lod.h"

#include <set>

namespace gltflod {
namespace {

bool hasTransform(const Json& node) {
    for (const char* key : {"matrix", "translation", "rotation", "scale"})
        if (node.contains(key)) return true;
    return false;
}

// A node reference as an index, or -1 when it is not one (validateDocument checks most of them;
// this code must not crash on the others).
int64_t nodeRef(const Json& j, size_t count) {
    if (!j.is_number_integer()) return -1;
    int64_t n = j.get<int64_t>();
    return n >= 0 && size_t(n) < count ? n : -1;
}

std::string nameOf(const Json& node) { return node.contains("name") && node["name"].is_string() ? node["name"].get<std::string>() : ""; }

// The name attachLodNodes gives a LOD0 node's parent: its own, else node<index>.
std::string parentName(const Json& nodes, size_t p) {
    std::string name = nameOf(nodes[p]);
    return name.empty() ? "node" + std::to_string(p) : name;
}

// Removes the nodes `gone` marks and renumbers every node reference this tool knows: scenes,
// children, skins (joints, skeleton), animation channels (a channel on a removed node is dropped).
void removeNodes(Json& json, const std::vector<uint8_t>& gone) {
    std::vector<int64_t> remap(gone.size(), -1);
    Json kept = Json::array();
    for (size_t i = 0; i < gone.size(); ++i)
        if (!gone[i]) {
            remap[i] = int64_t(kept.size());
            kept.push_back(std::move(json["nodes"][i]));
        }
    json["nodes"] = std::move(kept);
    auto renumber = [&](Json& list) {
        Json out = Json::array();
        for (const Json& n : list) {
            int64_t i = nodeRef(n, remap.size());
            if (i >= 0 && remap[size_t(i)] >= 0) out.push_back(remap[size_t(i)]);
        }
        list = std::move(out);
    };
    if (json.contains("scenes"))
        for (Json& scene : json["scenes"])
            if (scene.contains("nodes")) renumber(scene["nodes"]);
    for (Json& node : json["nodes"])
        if (node.contains("children")) {
            renumber(node["children"]);
            if (node["children"].empty()) node.erase("children");
        }
    if (json.contains("skins"))
        for (Json& skin : json["skins"]) {
            if (skin.contains("joints")) renumber(skin["joints"]);
            if (skin.contains("skeleton")) {
                int64_t i = nodeRef(skin["skeleton"], remap.size());
                if (i >= 0 && remap[size_t(i)] >= 0) skin["skeleton"] = remap[size_t(i)];
                else skin.erase("skeleton");
            }
        }
    if (json.contains("animations"))
        for (Json& anim : json["animations"]) {
            if (!anim.contains("channels")) continue;
            Json out = Json::array();
            for (Json& c : anim["channels"]) {
                if (c.contains("target") && c["target"].contains("node")) {
                    int64_t i = nodeRef(c["target"]["node"], remap.size());
                    if (i < 0 || remap[size_t(i)] < 0) continue;
                    c["target"]["node"] = remap[size_t(i)];
                }
                out.push_back(std::move(c));
            }
            anim["channels"] = std::move(out);
        }
}

}  // namespace

size_t dropAuthoredChains(Json& json) {
    if (!json.contains("nodes")) return 0;
    Json& nodes = json["nodes"];
    size_t count = nodes.size();
    std::vector<int64_t> parent(count, -1);
    std::vector<uint8_t> pinned(count, 0);  // scene roots, skin joints and skeletons stay
    for (size_t i = 0; i < count; ++i)
        for (const Json& c : nodes[i].value("children", Json::array()))
            if (nodeRef(c, count) >= 0) parent[size_t(nodeRef(c, count))] = int64_t(i);
    if (json.contains("scenes"))
        for (const Json& scene : json["scenes"])
            for (const Json& n : scene.value("nodes", Json::array()))
                if (nodeRef(n, count) >= 0) pinned[size_t(nodeRef(n, count))] = 1;
    if (json.contains("skins"))
        for (const Json& skin : json["skins"]) {
            for (const Json& n : skin.value("joints", Json::array()))
                if (nodeRef(n, count) >= 0) pinned[size_t(nodeRef(n, count))] = 1;
            if (skin.contains("skeleton") && nodeRef(skin["skeleton"], count) >= 0) pinned[size_t(nodeRef(skin["skeleton"], count))] = 1;
        }
    auto removable = [&](size_t n) { return !pinned[n] && parent[n] < 0 && !nodes[n].contains("children"); };
    auto eraseIn = [](Json& node, const char* object, const char* key) {
        if (!node.contains(object)) return;
        node[object].erase(key);
        if (node[object].empty()) node.erase(object);
    };
    std::vector<uint8_t> gone(count, 0);
    std::vector<int64_t> moved_to(count, -1);
    size_t dropped = 0;
    for (size_t i = 0; i < count; ++i) {
        if (!nodes[i].contains("extensions") || !nodes[i]["extensions"].contains("MSFT_lod")) continue;
        ++dropped;
        Json ids = nodes[i]["extensions"]["MSFT_lod"].value("ids", Json::array());
        eraseIn(nodes[i], "extensions", "MSFT_lod");
        eraseIn(nodes[i], "extras", "MSFT_screencoverage");
        eraseIn(nodes[i], "extras", "lod_errors");
        for (const Json& id : ids) {
            if (nodeRef(id, count) < 0) continue;
            size_t n = size_t(nodeRef(id, count));
            if (n == i || gone[n]) continue;
            if (removable(n)) {
                gone[n] = 1;
            } else {  // in the scene or a joint: it stays, without the level's mesh
                for (const char* key : {"mesh", "skin", "weights"}) nodes[n].erase(key);
                eraseIn(nodes[n], "extensions", "EXT_mesh_gpu_instancing");
            }
        }
        // gltf-lod's own layout (a node without a mesh whose one new child <name>_LOD0, with no
        // transform or children of its own, holds the mesh): the mesh goes back to the parent, as
        // in the file gltf-lod read, so that the new chain has the same layout.
        int64_t p = parent[i];
        if (p >= 0 && !nodes[size_t(p)].contains("mesh") && !hasTransform(nodes[i]) && !nodes[i].contains("children") &&
            !pinned[i] && nameOf(nodes[i]) == parentName(nodes, size_t(p)) + "_LOD0") {
            Json& to = nodes[size_t(p)];
            for (const char* key : {"mesh", "skin", "weights"})
                if (nodes[i].contains(key)) to[key] = nodes[i][key];
            if (nodes[i].contains("extensions") && nodes[i]["extensions"].contains("EXT_mesh_gpu_instancing"))
                to["extensions"]["EXT_mesh_gpu_instancing"] = nodes[i]["extensions"]["EXT_mesh_gpu_instancing"];
            gone[i] = 1;
            moved_to[i] = p;
        }
    }
    if (!dropped) return 0;
    // Channels on a LOD0 node whose mesh went back to its parent follow the mesh.
    if (json.contains("animations"))
        for (Json& anim : json["animations"])
            if (anim.contains("channels"))
                for (Json& c : anim["channels"]) {
                    if (!c.contains("target") || !c["target"].contains("node")) continue;
                    int64_t n = nodeRef(c["target"]["node"], count);
                    if (n >= 0 && moved_to[size_t(n)] >= 0) c["target"]["node"] = moved_to[size_t(n)];
                }
    removeNodes(json, gone);
    // MSFT_lod leaves extensionsUsed when no node has it any more.
    bool any = false;
    for (const Json& node : json["nodes"]) any |= node.contains("extensions") && node["extensions"].contains("MSFT_lod");
    if (!any && json.contains("extensionsUsed")) {
        Json used = Json::array();
        for (const Json& e : json["extensionsUsed"])
            if (e != "MSFT_lod") used.push_back(e);
        if (used.empty()) json.erase("extensionsUsed");
        else json["extensionsUsed"] = used;
    }
    return dropped;
}

}  // namespace gltflod
