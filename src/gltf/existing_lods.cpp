// --existing-lods rebuild: the input's MSFT_lod chains dropped before the run, so that their LOD0
// meshes get new chains; --existing-lods merge: <base>_LODn sibling nodes made into MSFT_lod
// chains with measured errors (contracts in lod.h).
#include "lod.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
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

// Each node's parent (-1: none), and whether it is a scene root or a skin's joint or skeleton.
struct NodeRoles {
    std::vector<int64_t> parent;
    std::vector<uint8_t> root, joint;
};

NodeRoles nodeRoles(const Json& json) {
    const Json& nodes = json["nodes"];
    size_t count = nodes.size();
    NodeRoles r{std::vector<int64_t>(count, -1), std::vector<uint8_t>(count, 0), std::vector<uint8_t>(count, 0)};
    for (size_t i = 0; i < count; ++i)
        for (const Json& c : nodes[i].value("children", Json::array()))
            if (nodeRef(c, count) >= 0) r.parent[size_t(nodeRef(c, count))] = int64_t(i);
    if (json.contains("scenes"))
        for (const Json& scene : json["scenes"])
            for (const Json& n : scene.value("nodes", Json::array()))
                if (nodeRef(n, count) >= 0) r.root[size_t(nodeRef(n, count))] = 1;
    if (json.contains("skins"))
        for (const Json& skin : json["skins"]) {
            for (const Json& n : skin.value("joints", Json::array()))
                if (nodeRef(n, count) >= 0) r.joint[size_t(nodeRef(n, count))] = 1;
            if (skin.contains("skeleton") && nodeRef(skin["skeleton"], count) >= 0) r.joint[size_t(nodeRef(skin["skeleton"], count))] = 1;
        }
    return r;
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

// <base>_LOD<n>, Unity's convention (its importer makes a LODGroup of <base>_LOD0, _LOD1, ...):
// the base (not empty) and n (one to three digits).
bool lodName(const std::string& name, std::string* base, uint32_t* level) {
    size_t at = name.rfind("_LOD");
    if (at == std::string::npos || at == 0) return false;
    size_t digits = name.size() - (at + 4);
    if (digits < 1 || digits > 3) return false;
    for (size_t i = at + 4; i < name.size(); ++i)
        if (!std::isdigit(static_cast<unsigned char>(name[i]))) return false;
    *base = name.substr(0, at);
    *level = uint32_t(std::stoul(name.substr(at + 4)));
    return true;
}

// A name that reads as a level but is not spelled <base>_LOD<n>: Chair_lod1, Chair.LOD1, Chair LOD1,
// Chair-Lod2 (no exporter we know writes these for LODs; they are reported, not merged).
bool nearLodName(const std::string& name) {
    size_t end = name.size(), d = end;
    while (d > 0 && std::isdigit(static_cast<unsigned char>(name[d - 1]))) --d;
    if (d == end || d < 5) return false;
    std::string lod = name.substr(d - 3, 3);
    for (char& c : lod) c = char(std::tolower(static_cast<unsigned char>(c)));
    char sep = name[d - 4];
    return lod == "lod" && (sep == '_' || sep == '.' || sep == ' ' || sep == '-');
}

// The local transforms agree to 1e-5 of their largest entry (at least 1).
bool sameTransform(const Json& a, const Json& b) {
    double ma[16], mb[16];
    nodeLocalMatrix(a, ma);
    nodeLocalMatrix(b, mb);
    double scale = 1;
    for (int i = 0; i < 16; ++i) scale = std::max({scale, std::fabs(ma[i]), std::fabs(mb[i])});
    for (int i = 0; i < 16; ++i)
        if (!(std::fabs(ma[i] - mb[i]) <= 1e-5 * scale)) return false;
    return true;
}

const Json* instancingOf(const Json& node) {
    const Json* ext = member(node, "extensions");
    return ext ? member(*ext, "EXT_mesh_gpu_instancing") : nullptr;
}

int64_t intOr(const Json& node, const char* key) {
    const Json* v = member(node, key);
    return v && v->is_number_integer() ? v->get<int64_t>() : -1;
}

float bboxDiagonal(const std::vector<float>& p) {
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i + 2 < p.size(); i += 3)
        for (int j = 0; j < 3; ++j) {
            lo[j] = std::min(lo[j], p[i + j]);
            hi[j] = std::max(hi[j], p[i + j]);
        }
    if (!(lo[0] <= hi[0])) return 0;
    return std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
}

// The mesh a node shows, -1 when it shows none (or one out of range: the JSON may not be
// validated yet, see levelFileCount).
int64_t meshOf(const Json& json, const Json& node) {
    const Json* meshes = member(json, "meshes");
    int64_t m = intOr(node, "mesh");
    return meshes && meshes->is_array() && m >= 0 && size_t(m) < meshes->size() ? m : -1;
}

// The morph targets of meshes[m] (its first primitive's; glTF gives every primitive as many).
size_t morphTargets(const Json& json, int64_t m) {
    const Json* prims = m >= 0 ? member(json["meshes"][size_t(m)], "primitives") : nullptr;
    const Json* targets = prims && prims->is_array() && !prims->empty() ? member((*prims)[0], "targets") : nullptr;
    return targets && targets->is_array() ? targets->size() : 0;
}

// Whether meshes[m] has a triangle, from the counts in the JSON alone: a primitive meshTriangles
// reads (mode 4, 5 or 6, with POSITION) with three indices or more (three vertices when it has no
// indices). So the merge decides its groups without reading a mesh (namedLodGroups).
bool hasTriangles(const Json& json, int64_t m) {
    const Json* accessors = member(json, "accessors");
    const Json* prims = m >= 0 ? member(json["meshes"][size_t(m)], "primitives") : nullptr;
    if (!prims || !prims->is_array() || !accessors || !accessors->is_array()) return false;
    for (const Json& prim : *prims) {
        const Json* mode = member(prim, "mode");
        const int64_t md = mode && mode->is_number_integer() ? mode->get<int64_t>() : 4;
        const Json* attributes = member(prim, "attributes");
        const Json* pos = attributes ? member(*attributes, "POSITION") : nullptr;
        const Json* counted = member(prim, "indices") ? member(prim, "indices") : pos;
        if (md < 4 || md > 6 || !pos || !pos->is_number_integer() || !counted->is_number_integer()) continue;
        const int64_t a = counted->get<int64_t>();
        const Json* n = a >= 0 && size_t(a) < accessors->size() ? member((*accessors)[size_t(a)], "count") : nullptr;
        if (n && n->is_number_integer() && n->get<int64_t>() >= 3) return true;
    }
    return false;
}

// A node as messages name it: "Chair_LOD1" (nodes[3]).
std::string nodeLabel(const Json& nodes, size_t i) { return "\"" + nameOf(nodes[i]) + "\" (nodes[" + std::to_string(i) + "])"; }

std::string firstEight(const std::vector<std::string>& items) {
    std::string list;
    for (size_t k = 0; k < items.size() && k < 8; ++k) list += (k ? ", " : "") + items[k];
    if (items.size() > 8) list += ", ...";
    return list;
}

}  // namespace

size_t dropAuthoredChains(Json& json) {
    if (!json.contains("nodes")) return 0;
    Json& nodes = json["nodes"];
    size_t count = nodes.size();
    NodeRoles roles = nodeRoles(json);
    const std::vector<int64_t>& parent = roles.parent;
    std::vector<uint8_t> pinned(count, 0);  // scene roots, skin joints and skeletons stay
    for (size_t i = 0; i < count; ++i) pinned[i] = roles.root[i] | roles.joint[i];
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

NamedLodGroups namedLodGroups(const Json& json, const std::string& emit) {
    NamedLodGroups out;
    const Json* nodes_json = member(json, "nodes");
    if (!nodes_json || !nodes_json->is_array()) return out;
    const Json& nodes = *nodes_json;
    const size_t count = nodes.size();
    const bool as_nodes = emit == "nodes", files = emit == "files";
    NodeRoles roles = nodeRoles(json);
    const std::vector<int64_t>& parent = roles.parent;
    const std::vector<uint8_t>&root = roles.root, &joint = roles.joint;
    // animated: a channel other than weights moves the node; weighted: a weights channel drives it.
    std::vector<uint8_t> animated(count, 0), weighted(count, 0), chained(count, 0);
    if (json.contains("animations"))
        for (const Json& anim : json["animations"])
            for (const Json& c : anim.value("channels", Json::array())) {
                const Json* target = member(c, "target");
                const Json* node = target ? member(*target, "node") : nullptr;
                const Json* path = target ? member(*target, "path") : nullptr;
                if (node && nodeRef(*node, count) >= 0)
                    (path && *path == "weights" ? weighted : animated)[size_t(nodeRef(*node, count))] = 1;
                // KHR_animation_pointer: "/nodes/<n>/..." animates node n (its visibility, say).
                const Json* ext = target ? member(*target, "extensions") : nullptr;
                const Json* ptr = ext ? member(*ext, "KHR_animation_pointer") : nullptr;
                const Json* pointer = ptr ? member(*ptr, "pointer") : nullptr;
                if (pointer && pointer->is_string()) {
                    const std::string& text = pointer->get_ref<const std::string&>();
                    size_t n = 0, at = 7;
                    bool digits = text.compare(0, 7, "/nodes/") == 0 && at < text.size();
                    for (; digits && at < text.size() && text[at] != '/'; ++at) {
                        digits = std::isdigit(static_cast<unsigned char>(text[at])) && n < count;
                        n = n * 10 + size_t(text[at] - '0');
                    }
                    if (digits && at > 7 && n < count) animated[n] = 1;
                }
            }
    // Nodes of an MSFT_lod chain already (kept as authored) are not looked at.
    for (size_t i = 0; i < count; ++i) {
        const Json* ext = member(nodes[i], "extensions");
        const Json* lod = ext ? member(*ext, "MSFT_lod") : nullptr;
        if (!lod) continue;
        chained[i] = 1;
        if (const Json* ids = member(*lod, "ids"))
            if (ids->is_array())
                for (const Json& id : *ids)
                    if (nodeRef(id, count) >= 0) chained[size_t(nodeRef(id, count))] = 1;
    }

    // Groups: the same base name under the same parent (-1: the scenes' roots). Nodes in no scene
    // and no parent's children are not in a group.
    struct Level {
        uint32_t level;
        size_t node;
    };
    std::map<std::pair<int64_t, std::string>, std::vector<Level>> groups;
    for (size_t i = 0; i < count; ++i) {
        if (chained[i]) continue;
        std::string name = nameOf(nodes[i]), base;
        uint32_t level = 0;
        if (!lodName(name, &base, &level)) {
            if (nearLodName(name)) out.near.push_back(nodeLabel(nodes, i));
            continue;
        }
        int64_t key = parent[i] >= 0 ? parent[i] : root[i] ? -1 : -2;
        if (key == -2) continue;
        groups[{key, base}].push_back({level, i});
    }
    // In the order of each group's first node, so that messages and chains follow the file.
    std::vector<std::pair<size_t, const std::pair<const std::pair<int64_t, std::string>, std::vector<Level>>*>> order;
    for (const auto& g : groups) {
        size_t first = SIZE_MAX;
        for (const Level& l : g.second) first = std::min(first, l.node);
        order.push_back({first, &g});
    }
    std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });

    // What becomes of a level node's children, camera or light: hidden with it (--emit nodes), or
    // out of the scene with it.
    const std::string with_it = as_nodes ? ", which would be hidden with it" : ", which would leave the scene with it";
    for (const auto& entry : order) {
        NamedLodGroup g;
        g.parent = entry.second->first.first;
        g.base = entry.second->first.second;
        std::vector<Level> levels = entry.second->second;
        std::stable_sort(levels.begin(), levels.end(), [](const Level& a, const Level& b) { return a.level < b.level; });
        for (const Level& l : levels) {
            g.nodes.push_back(l.node);
            g.numbers.push_back(l.level);
        }
        std::string& why = g.refused;
        for (size_t k = 1; k < levels.size() && why.empty(); ++k)
            if (levels[k].level == levels[k - 1].level)
                why = nodeLabel(nodes, levels[k - 1].node) + " and " + nodeLabel(nodes, levels[k].node) + " are both level " +
                      std::to_string(levels[k].level);
        if (why.empty() && levels[0].level != 0) {
            std::string elsewhere;
            for (size_t i = 0; i < count && elsewhere.empty(); ++i)
                if (nameOf(nodes[i]) == g.base + "_LOD0") {
                    const char* where = chained[i] ? " has an MSFT_lod chain already)"
                                        : parent[i] < 0 && !root[i] ? " is in no scene)"
                                                                    : " is under another parent)";
                    elsewhere = " (" + nodeLabel(nodes, i) + where;
                }
            why = "no sibling \"" + g.base + "_LOD0\"" + elsewhere + ", the level every chain starts from";
        }
        if (why.empty() && levels.size() == 1) continue;  // a lone _LOD0: nothing to merge, an ordinary mesh
        const size_t lod0 = levels[0].node;
        const Json& n0 = nodes[lod0];
        const int64_t m0 = meshOf(json, n0);
        if (why.empty() && m0 < 0) why = nodeLabel(nodes, lod0) + " has no mesh";
        if (why.empty() && n0.contains("extras") && !n0["extras"].is_object())
            why = nodeLabel(nodes, lod0) + " has extras that are not an object";
        for (size_t k = 1; k < levels.size() && why.empty(); ++k) {
            const size_t n = levels[k].node;
            const Json& node = nodes[n];
            const std::string label = nodeLabel(nodes, n);
            if (meshOf(json, node) < 0) why = label + " has no mesh";
            else if (node.contains("children")) why = label + " has children" + with_it;
            else if (node.contains("camera")) why = label + " has a camera" + with_it;
            else if (joint[n]) why = label + " is a joint or a skeleton of a skin";
            else if (animated[n]) why = label + " is the target of an animation channel (other than weights)";
            else if (files && weighted[n])
                why = label + " is the target of a weights animation channel, which a level file, showing its mesh on " +
                      nodeLabel(nodes, lod0) + ", could not keep";
            else if (intOr(node, "skin") != intOr(n0, "skin")) why = label + " has another skin than " + nodeLabel(nodes, lod0);
            else if ((instancingOf(node) == nullptr) != (instancingOf(n0) == nullptr) ||
                     (instancingOf(node) && *instancingOf(node) != *instancingOf(n0)))
                why = label + " has other EXT_mesh_gpu_instancing than " + nodeLabel(nodes, lod0);
            else if (!sameTransform(node, n0))
                why = label + " has another local transform than " + nodeLabel(nodes, lod0) +
                      " (a runtime draws every level with LOD0's transform: give the nodes the same one)";
            else if (files && morphTargets(json, meshOf(json, node)) != morphTargets(json, m0))
                why = label + "'s mesh has " + std::to_string(morphTargets(json, meshOf(json, node))) + " morph targets and " +
                      nodeLabel(nodes, lod0) + "'s " + std::to_string(morphTargets(json, m0)) +
                      ": a level file shows the level on that node, with its weights";
            if (why.empty())
                if (const Json* ext = member(node, "extensions"))
                    for (auto it = ext->begin(); it != ext->end() && why.empty(); ++it)
                        if (it.key() != "EXT_mesh_gpu_instancing" && it.key() != "KHR_node_visibility")
                            why = label + " has " + it.key() + with_it;
            if (why.empty() && g.parent == -1 && json.contains("scenes"))
                for (const Json& scene : json["scenes"]) {
                    const Json roots = scene.value("nodes", Json::array());
                    bool has_level = false, has_lod0 = false;
                    for (const Json& r : roots) {
                        has_level |= nodeRef(r, count) == int64_t(n);
                        has_lod0 |= nodeRef(r, count) == int64_t(lod0);
                    }
                    if (has_level && !has_lod0) why = label + " is in a scene " + nodeLabel(nodes, lod0) + " is not in";
                }
        }
        for (size_t k = 0; k < levels.size() && why.empty(); ++k)
            if (!hasTriangles(json, meshOf(json, nodes[levels[k].node])))
                why = nodeLabel(nodes, levels[k].node) + "'s mesh has no triangles";
        out.groups.push_back(std::move(g));
    }
    return out;
}

MergedChains mergeNamedLods(Document& doc, const LodOptions& options, std::vector<std::string>& warnings) {
    MergedChains out;
    Json& json = doc.json;
    const std::string tag = " (--existing-lods merge)";
    const bool as_nodes = options.emit == "nodes", files = options.emit == "files";
    if (!json.contains("nodes") || !json["nodes"].is_array()) {
        warnings.push_back(doc.path + ": no <name>_LOD0, <name>_LOD1... sibling nodes to merge" + tag);
        return out;
    }
    const NamedLodGroups found = namedLodGroups(json, options.emit);
    if (!found.near.empty())
        warnings.push_back(doc.path + ": " + std::to_string(found.near.size()) + " node" + (found.near.size() == 1 ? "" : "s") +
                           " named like a level but not <name>_LOD<n> (" + firstEight(found.near) +
                           "): not merged, the convention is Unity's: _LOD and the number" + tag);
    Json& nodes = json["nodes"];
    const size_t count = nodes.size();

    const double pixel_fraction = double(options.pixel_error) / double(options.viewport_height);
    std::vector<std::string> merged;
    bool dropped_visibility = false;
    for (const NamedLodGroup& g : found.groups) {
        std::vector<std::string> labels;
        for (size_t n : g.nodes) labels.push_back(nodeLabel(nodes, n));
        auto refuse = [&](const std::string& why) {
            warnings.push_back(doc.path + ": " + firstEight(labels) +
                               (as_nodes || files ? " not merged into a chain: " : " not merged into an MSFT_lod chain: ") + why +
                               "; the nodes are left as they are" + tag);
        };
        if (!g.refused.empty()) {
            refuse(g.refused);
            continue;
        }
        // --emit files: the groups were decided from the JSON (namedLodGroups), as --print-outputs
        // counts the level files; one whose meshes then cannot be measured cannot be left as it is.
        auto unmeasured = [&](const std::string& why) {
            if (files)
                fail(ErrorKind::Input, doc.path, "",
                     firstEight(labels) + ": " + why +
                         "; --existing-lods merge --emit files decides its chains from the JSON alone, so that --print-outputs names "
                         "the level files (rename the nodes to leave them as they are)");
            refuse(why);
        };
        const size_t lod0 = g.nodes[0];
        const int64_t m0 = intOr(nodes[lod0], "mesh");
        // The levels measured against LOD0, in LOD0's mesh space (the transforms are the same).
        std::vector<MeshTriangles> tris(g.nodes.size());
        try {
            for (size_t k = 0; k < g.nodes.size(); ++k) tris[k] = meshTriangles(doc, size_t(intOr(nodes[g.nodes[k]], "mesh")));
        } catch (const Error& e) {
            unmeasured(std::string("its meshes cannot be read: ") + e.what());
            continue;
        }
        std::vector<MeshView> views(g.nodes.size());
        for (size_t k = 0; k < g.nodes.size(); ++k) {
            views[k].positions = tris[k].positions.data();
            views[k].vertex_count = tris[k].positions.size() / 3;
            views[k].indices = tris[k].indices.data();
            views[k].index_count = tris[k].indices.size();
        }
        const float diagonal = bboxDiagonal(tris[0].positions);
        std::vector<double> errors = boundLevelErrors(views[0], views.data() + 1, views.size() - 1, options.simplify.bound_tolerance,
                                                      double(options.simplify.bound_floor) * diagonal);
        std::string why;
        for (size_t k = 0; k < errors.size() && why.empty(); ++k)
            if (!std::isfinite(errors[k])) why = nodeLabel(nodes, g.nodes[k + 1]) + " has no measurable distance to LOD0";
        if (!why.empty()) {
            unmeasured(why);
            continue;
        }

        MeshResult r;
        r.has_triangles = true;
        r.radius = diagonal / 2;  // as processMesh: the bbox's circumscribed sphere
        const Json& mesh0 = json["meshes"][size_t(m0)];
        r.report.mesh = uint32_t(m0);
        r.report.name = mesh0.contains("name") && mesh0["name"].is_string() ? mesh0["name"].get<std::string>() : "mesh" + std::to_string(m0);
        r.report.triangles = uint32_t(tris[0].indices.size() / 3);
        r.report.vertices = uint32_t(tris[0].positions.size() / 3);
        r.report.nodes = 1;
        r.report.levels_asked = uint32_t(g.nodes.size() - 1);
        r.report.merged = true;
        std::vector<int64_t> ids;
        std::vector<std::string> notes;
        for (size_t k = 1; k < g.nodes.size(); ++k) {
            BuiltLevel b;
            b.error = float(errors[k - 1]);
            b.report.level = uint32_t(k);
            b.report.triangles = b.report.target = uint32_t(tris[k].indices.size() / 3);
            b.report.vertices = uint32_t(tris[k].positions.size() / 3);
            b.report.error_mesh_units = b.error;
            b.report.error = diagonal > 0 ? b.error / diagonal : 0.0f;
            b.report.node = nameOf(nodes[g.nodes[k]]);
            r.report.levels.push_back(b.report);
            r.levels.push_back(std::move(b));
            ids.push_back(int64_t(g.nodes[k]));
            if (g.numbers[k] != k)
                notes.push_back("level " + std::to_string(k) + " is " + nodeLabel(nodes, g.nodes[k]) + " (no \"" + g.base + "_LOD" +
                                std::to_string(g.numbers[k - 1] + 1) + "\"): the numbers' gaps closed up");
            if (tris[k].indices.size() >= tris[k - 1].indices.size())
                notes.push_back(nodeLabel(nodes, g.nodes[k]) + " has " + std::to_string(tris[k].indices.size() / 3) +
                                " triangles, no fewer than the " + std::to_string(tris[k - 1].indices.size() / 3) + " of " +
                                nodeLabel(nodes, g.nodes[k - 1]) + ": kept in the names' order");
        }
        for (const std::string& note : notes) warnings.push_back(doc.path + ": \"" + g.base + "\" chain: " + note + tag);
        std::vector<int64_t> chain_meshes = {m0};
        for (int64_t id : ids) chain_meshes.push_back(intOr(nodes[size_t(id)], "mesh"));
        out.meshes.push_back(std::move(chain_meshes));
        out.lod0_nodes.push_back(lod0);
        merged.push_back(nodeLabel(nodes, lod0) + " with " + std::to_string(ids.size()) + " level" + (ids.size() == 1 ? "" : "s"));
        if (!as_nodes) {
            // The level nodes leave the scene: a runtime shows them through LOD0's MSFT_lod only,
            // or (--emit files) in their own file, on LOD0's node.
            auto drop = [&](Json& list, size_t n) {
                Json kept = Json::array();
                for (const Json& c : list)
                    if (nodeRef(c, count) != int64_t(n)) kept.push_back(c);
                list = std::move(kept);
            };
            for (int64_t id : ids) {
                // KHR_node_visibility hid the level in the scene (--emit nodes' layout): in no scene,
                // shown through MSFT_lod, it would only hide the level where a runtime reads it.
                Json& level = nodes[size_t(id)];
                if (level.contains("extensions") && level["extensions"].contains("KHR_node_visibility")) {
                    level["extensions"].erase("KHR_node_visibility");
                    if (level["extensions"].empty()) level.erase("extensions");
                    dropped_visibility = true;
                }
                if (files) {
                    // Nothing shows the node any more (the level files show its mesh on LOD0's node):
                    // without its mesh, no file holds the level's data unless it shows it. The node
                    // stays, so that no reference to a node moves.
                    for (const char* key : {"mesh", "skin", "weights"}) level.erase(key);
                    if (level.contains("extensions")) {
                        level["extensions"].erase("EXT_mesh_gpu_instancing");
                        if (level["extensions"].empty()) level.erase("extensions");
                    }
                }
                if (g.parent >= 0) {
                    Json& p = nodes[size_t(g.parent)];
                    drop(p["children"], size_t(id));
                    if (p["children"].empty()) p.erase("children");
                } else {
                    for (Json& scene : json["scenes"])
                        if (scene.contains("nodes")) drop(scene["nodes"], size_t(id));
                }
            }
        }
        attachAuthoredChain(json, lod0, ids, r, pixel_fraction, options.emit);
        out.reports.push_back(std::move(r.report));
    }
    if (dropped_visibility) {  // KHR_node_visibility leaves the extension lists when no node has it any more
        bool any = false;
        for (const Json& node : nodes) any |= node.contains("extensions") && node["extensions"].contains("KHR_node_visibility");
        for (const char* list : {"extensionsUsed", "extensionsRequired"}) {
            if (any || !json.contains(list)) continue;
            Json kept = Json::array();
            for (const Json& e : json[list])
                if (e != "KHR_node_visibility") kept.push_back(e);
            if (kept.empty()) json.erase(list);
            else json[list] = std::move(kept);
        }
    }
    if (merged.empty())
        warnings.push_back(doc.path + ": no <name>_LOD0, <name>_LOD1... sibling nodes merged" + tag);
    else
        warnings.push_back(doc.path + ": " + std::to_string(merged.size()) + " _LODn chain" + (merged.size() == 1 ? "" : "s") +
                           (as_nodes ? " merged in --emit nodes' layout ("
                            : files  ? " merged into one file per level (--emit files: "
                                     : " merged into MSFT_lod (") +
                           firstEight(merged) +
                           "): the authored meshes kept as they are, not simplified and no level generated for them" + tag);
    return out;
}

}  // namespace gltflod
