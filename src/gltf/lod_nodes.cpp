// The LOD meshes, the MSFT_lod nodes and their weight channels (contract in lod.h).
#include "lod.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace gltflod {
namespace {

// The JSON of one LOD primitive: the original's properties (material, extras, extensions) with
// new attributes, targets and indices.
Json lodPrimitive(Document& doc, const Json& original, LevelPrim& lp, bool share) {
    Json prim = original;
    if (lp.pass_through) return prim;
    prim.erase("mode");  // TRIANGLES
    if (prim.contains("extensions")) {
        prim["extensions"].erase("KHR_draco_mesh_compression");  // describes the original's data only
        if (prim["extensions"].empty()) prim.erase("extensions");
    }
    if (!share) {
        for (Stream& s : lp.attributes)
            prim["attributes"][s.name] = addAttribute(doc, std::move(s.data), s.name == "POSITION" || hasBounds(doc, s.source));
        for (size_t k = 0; k < lp.targets.size(); ++k)
            for (Stream& s : lp.targets[k])
                prim["targets"][k][s.name] = addAttribute(doc, std::move(s.data), s.name == "POSITION" || hasBounds(doc, s.source));
    }
    prim["indices"] = addIndices(doc, lp.indices, lp.vertex_count);
    return prim;
}

// The errors (mesh units) that a chain's switching is derived from, one per level. Measured
// errors need not grow along a chain; a level is shown no closer than a finer one.
std::vector<float> switchingErrors(const MeshResult& r) {
    std::vector<float> errors_abs;
    for (const BuiltLevel& level : r.levels) errors_abs.push_back(std::max(level.error, errors_abs.empty() ? 0.0f : errors_abs.back()));
    return errors_abs;
}

// extras.lod_errors of a LOD0 node: LOD0's error (0) and then each level's, in the LOD0 node's
// own units, six significant digits. A client multiplies them by the node's world scale and shows
// a level from the distance where its error spans --pixel-error pixels (clients/, README).
Json lodErrorsJson(const std::vector<float>& errors_abs) {
    Json out = Json::array({0.0});
    for (float e : errors_abs) {
        char text[32];
        snprintf(text, sizeof(text), "%.6g", double(e));
        out.push_back(strtod(text, nullptr));
    }
    return out;
}

// The report's view of the switching, per level: the error used (mesh units), the coverage below
// which the level shows (MSFT_screencoverage[k - 1]) and the distance (mesh units) from which it
// shows for a 60 degree vertical field of view: where its error spans pixel_fraction of the
// viewport height, e / (2 d tan 30deg) = pixel_fraction.
void reportSwitching(MeshResult& r, double pixel_fraction) {
    if (r.levels.empty() || r.report.levels.size() != r.levels.size()) return;
    std::vector<float> errors_abs = switchingErrors(r);
    std::vector<double> coverage = screenCoverage(errors_abs, r.radius, pixel_fraction);
    const double tan30 = std::tan(30.0 * 3.14159265358979323846 / 180.0);
    for (size_t k = 0; k < r.levels.size(); ++k) {
        LodLevelReport& l = r.report.levels[k];
        l.error_abs = errors_abs[k];
        l.coverage = coverage[k];
        l.distance_fov60 = double(errors_abs[k]) / (2.0 * tan30 * pixel_fraction);
    }
}

// Lists the extension the chain's nodes use (MSFT_lod, or KHR_node_visibility for --emit nodes)
// in extensionsUsed, once.
void listLodExtension(Json& json, bool as_nodes) {
    const char* used = as_nodes ? "KHR_node_visibility" : "MSFT_lod";
    if (!json.contains("extensionsUsed")) json["extensionsUsed"] = Json::array();
    bool listed = false;
    for (const Json& e : json["extensionsUsed"]) listed |= e == used;
    if (!listed) json["extensionsUsed"].push_back(used);
}

}  // namespace

std::vector<std::vector<int64_t>> appendLodMeshes(Document& doc, std::vector<MeshResult>& results, const std::vector<size_t>& work,
                                                  bool share_vertices, std::vector<std::string>& warnings) {
    Json& json = doc.json;
    std::vector<std::vector<int64_t>> lod_meshes(results.size());
    for (size_t m : work) {
        MeshResult& r = results[m];
        warnings.insert(warnings.end(), r.warnings.begin(), r.warnings.end());
        if (!r.has_triangles) continue;
        const Json original = json["meshes"][m];
        // Streams are made coarsest level first, so that the output holds each level's views as
        // one byte range in that order (a loader can fetch the coarse levels first, one range
        // request each); the meshes stay in level order.
        std::vector<Json> level_meshes(r.levels.size());
        for (size_t k = r.levels.size(); k-- > 0;) {
            BuiltLevel& level = r.levels[k];
            Json mesh = original;
            mesh["name"] = r.report.name + "_LOD" + std::to_string(level.report.level);
            Json prims = Json::array();
            for (LevelPrim& lp : level.prims) prims.push_back(lodPrimitive(doc, original["primitives"][lp.prim], lp, share_vertices));
            mesh["primitives"] = std::move(prims);
            level_meshes[k] = std::move(mesh);
        }
        for (size_t k = 0; k < r.levels.size(); ++k) {
            json["meshes"].push_back(std::move(level_meshes[k]));
            lod_meshes[m].push_back(int64_t(json["meshes"].size()) - 1);
            r.report.levels.push_back(r.levels[k].report);
        }
    }
    return lod_meshes;
}

void attachLodNodes(Json& json, const std::vector<int64_t>& node_mesh, const std::vector<std::vector<int64_t>>& lod_meshes,
                    std::vector<MeshResult>& results, double pixel_fraction, bool as_nodes) {
    size_t node_count = node_mesh.size();
    for (MeshResult& r : results) reportSwitching(r, pixel_fraction);
    // Nodes: the mesh (with skin, weights, instancing) moves to a child <name>_LOD0 that carries
    // MSFT_lod; <name>_LOD1..n point at the LOD meshes and are in no scene.
    std::vector<int64_t> lod0_of(node_count, -1);
    std::vector<std::vector<int64_t>> lods_of(node_count);
    for (size_t i = 0; i < node_count; ++i) {
        if (node_mesh[i] < 0 || lod_meshes[size_t(node_mesh[i])].empty()) continue;
        size_t m = size_t(node_mesh[i]);
        const MeshResult& r = results[m];
        ++results[m].report.nodes;
        Json& node = json["nodes"][i];
        std::string name = node.contains("name") && node["name"].is_string() ? node["name"].get<std::string>() : "node" + std::to_string(i);
        Json ext_instancing;
        if (node.contains("extensions") && node["extensions"].contains("EXT_mesh_gpu_instancing")) {
            ext_instancing = node["extensions"]["EXT_mesh_gpu_instancing"];
            node["extensions"].erase("EXT_mesh_gpu_instancing");
            if (node["extensions"].empty()) node.erase("extensions");
        }
        Json lod0 = Json::object();
        lod0["name"] = name + "_LOD0";
        lod0["mesh"] = node["mesh"];
        for (const char* key : {"skin", "weights"})
            if (node.contains(key)) lod0[key] = node[key];
        node.erase("mesh");
        node.erase("skin");
        node.erase("weights");

        int64_t lod0_index = int64_t(json["nodes"].size());
        std::vector<int64_t> ids;
        for (size_t k = 0; k < lod_meshes[m].size(); ++k) ids.push_back(lod0_index + 1 + int64_t(k));
        if (!ext_instancing.is_null()) lod0["extensions"]["EXT_mesh_gpu_instancing"] = ext_instancing;
        if (!as_nodes) lod0["extensions"]["MSFT_lod"]["ids"] = ids;
        std::vector<float> errors_abs = switchingErrors(r);
        lod0["extras"]["MSFT_screencoverage"] = screenCoverage(errors_abs, r.radius, pixel_fraction);
        lod0["extras"]["lod_errors"] = lodErrorsJson(errors_abs);
        node["children"].push_back(lod0_index);
        json["nodes"].push_back(lod0);
        lod0_of[i] = lod0_index;
        for (size_t k = 0; k < lod_meshes[m].size(); ++k) {
            Json lod = Json::object();
            lod["name"] = name + "_LOD" + std::to_string(k + 1);
            lod["mesh"] = lod_meshes[m][k];
            for (const char* key : {"skin", "weights"})
                if (lod0.contains(key)) lod[key] = lod0[key];
            if (!ext_instancing.is_null()) lod["extensions"]["EXT_mesh_gpu_instancing"] = ext_instancing;
            if (as_nodes) {
                // --emit nodes: a sibling of LOD0, hidden where KHR_node_visibility is read.
                lod["extensions"]["KHR_node_visibility"]["visible"] = false;
                json["nodes"][i]["children"].push_back(ids[k]);  // not `node`: the push_backs move it
            }
            json["nodes"].push_back(std::move(lod));
            lods_of[i].push_back(ids[k]);
        }
    }

    // Morph weight animations follow the mesh to LOD0, with copies for every LOD node that share
    // the sampler. Transform channels stay on the original node.
    if (json.contains("animations") && json["animations"].is_array()) {
        for (Json& anim : json["animations"]) {
            if (!anim.contains("channels") || !anim["channels"].is_array()) continue;
            Json& channels = anim["channels"];
            size_t original_count = channels.size();
            for (size_t c = 0; c < original_count; ++c) {
                const Json* target = member(channels[c], "target");
                if (!target) continue;
                const Json* path = member(*target, "path");
                const Json* node = member(*target, "node");
                if (!path || !node || *path != "weights" || !node->is_number_integer()) continue;
                int64_t n = node->get<int64_t>();
                if (n < 0 || size_t(n) >= node_count || lod0_of[size_t(n)] < 0) continue;
                channels[c]["target"]["node"] = lod0_of[size_t(n)];
                for (int64_t lod : lods_of[size_t(n)]) {
                    Json copy = channels[c];
                    copy["target"]["node"] = lod;
                    channels.push_back(std::move(copy));
                }
            }
        }
    }

    bool any_lod = false;
    for (size_t i = 0; i < node_count; ++i) any_lod |= lod0_of[i] >= 0;
    if (any_lod) {
        listLodExtension(json, as_nodes);
    }
}

void attachAuthoredChain(Json& json, size_t lod0, const std::vector<int64_t>& level_nodes, MeshResult& r, double pixel_fraction,
                         const std::string& emit) {
    reportSwitching(r, pixel_fraction);
    if (emit == "files") return;  // each level a file of its own: no node switches
    const bool as_nodes = emit == "nodes";
    std::vector<float> errors_abs = switchingErrors(r);
    Json& node = json["nodes"][lod0];
    if (as_nodes) {
        for (int64_t id : level_nodes) json["nodes"][size_t(id)]["extensions"]["KHR_node_visibility"] = Json{{"visible", false}};
    } else {
        node["extensions"]["MSFT_lod"]["ids"] = level_nodes;
    }
    node["extras"]["MSFT_screencoverage"] = screenCoverage(errors_abs, r.radius, pixel_fraction);
    node["extras"]["lod_errors"] = lodErrorsJson(errors_abs);
    listLodExtension(json, as_nodes);
}

}  // namespace gltflod
