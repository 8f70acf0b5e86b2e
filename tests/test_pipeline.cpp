// End-to-end tests of the glTF pipeline, the LOD checks: runs the gltf-lod executable on samples/
// and on ../shared/models (and on Draco and meshopt inputs), then reads the outputs with the tests'
// own glTF reader (gltf_oracle.h) and checks them:
//   - exit codes (0 ok, 1 usage, 2 bad input, 3 unsupported, 4 cannot write), the input file is
//     never changed, an output path equal to the input is refused, no partial output on failure;
//   - the Khronos validator (tests/validate.mjs) reports no errors on any output;
//   - MSFT_lod layout: <name>_LOD0 child with the mesh, MSFT_lod.ids to <name>_LOD1..n nodes that
//     are in no scene, MSFT_screencoverage strictly decreasing to 0, extensionsUsed only;
//   - vertex subset: every LOD vertex, all attributes and morph deltas, equals byte for byte a
//     vertex of the original primitive;
//   - level triangle counts for --levels/--ratio, --ratios, --triangles, --min-triangles;
//   - round trip: everything but meshes, accessors, bufferViews, buffers, the nodes that got LODs,
//     asset.generator and extensionsUsed is unchanged (accessor-backed data compared by content);
//   - skins, morph targets, weights and weight animations on every LOD; no cracks between the
//     primitives of a mesh; byte-identical output for --jobs 1 and --jobs 4; --share-vertices.
// Compressed output is checked in test_compress.cpp; the harness (processes, tools) is e2e.h.
// Tests whose inputs are absent (../shared/models) or whose tools are missing (node, the validator
// module) skip with a MESSAGE.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "e2e.h"
#include "gltf_oracle.h"
#include "gltflod.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <unordered_set>
#include <vector>

using namespace e2e;

namespace {

const char* const kSampleFiles[] = {"uv_sphere.glb", "two_materials.gltf", "skinned_cylinder.glb", "morph_shape.glb"};
// Generated hard-surface meshes (issue 8), apart from kSampleFiles so the pipeline tests above
// do not run on them by default.
const char* const kHardSurfaceSamples[] = {"panel_cutout.glb", "hex_bolt.glb", "spur_gear.glb",
                                           "box_hole.glb", "icosphere_flat.glb", "bevel_cube_unwelded.glb",
                                           // issue 18's failure classes (test_failure_classes.cpp)
                                           "post_on_base.glb", "bevelled_slab.glb", "door_box.glb",
                                           "robot_head.glb", "finned_part.glb", "brush_room.glb"};

}  // namespace

namespace e2e {

std::vector<std::string> sampleFiles() { return {std::begin(kSampleFiles), std::end(kSampleFiles)}; }

bool samplesPresent() {
    for (const char* s : kSampleFiles)
        if (!fs::exists(sample(s))) return false;
    return true;
}

}  // namespace e2e

namespace {

// ---------------------------------------------------------------------------------------------
// Output checks
// ---------------------------------------------------------------------------------------------

// The LOD chain the pipeline wrote for one original node.
struct NodeLods {
    size_t node = 0;              // original node index (same in input and output)
    size_t lod0 = 0;              // output node <name>_LOD0
    std::vector<size_t> nodes;    // output nodes of LOD0..n (nodes[0] == lod0)
    std::vector<size_t> meshes;   // their meshes
    std::vector<size_t> triangles;
};

bool identityTrs(const Json& n) {
    if (n.contains("matrix") && n["matrix"] != Json({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1})) return false;
    if (n.contains("translation") && n["translation"] != Json({0, 0, 0})) return false;
    if (n.contains("rotation") && n["rotation"] != Json({0, 0, 0, 1})) return false;
    if (n.contains("scale") && n["scale"] != Json({1, 1, 1})) return false;
    return true;
}

std::set<size_t> sceneNodes(const Json& doc) {
    std::set<size_t> seen;
    std::vector<size_t> stack;
    if (doc.contains("scenes"))
        for (const Json& s : doc["scenes"])
            for (const Json& n : s.value("nodes", Json::array())) stack.push_back(n.get<size_t>());
    while (!stack.empty()) {
        size_t n = stack.back();
        stack.pop_back();
        if (!seen.insert(n).second) continue;
        for (const Json& c : doc["nodes"][n].value("children", Json::array())) stack.push_back(c.get<size_t>());
    }
    return seen;
}

// Checks the MSFT_lod layout and returns the chain of every node that had a mesh. `report` (the
// run's --report, when there is one) must say why a mesh of 16 triangles or more has no chain.
std::vector<NodeLods> checkLodStructure(const Gltf& in, const Gltf& out, const Json* report = nullptr) {
    std::vector<NodeLods> chains;
    const Json& in_nodes = in.arr("nodes");
    const Json& out_nodes = out.arr("nodes");
    REQUIRE(out_nodes.size() >= in_nodes.size());
    std::set<size_t> in_scene = sceneNodes(out.doc);
    std::set<size_t> added;
    bool any_chain = false;
    for (size_t i = 0; i < in_nodes.size(); ++i) {
        const Json& src = in_nodes[i];
        if (!src.contains("mesh")) continue;
        std::string name = src.value("name", std::string());
        INFO("node[" << i << "] \"" << name << "\"");
        const Json& dst = out_nodes[i];
        size_t src_triangles = in.meshTriangles(src["mesh"]);
        if (dst.contains("mesh") && dst.value("children", Json::array()) == src.value("children", Json::array())) {
            // A mesh too small for any level (the default --min-triangles 8 at ratio 0.5) may stay
            // as it was, without a chain; a bigger one only with a reason in the report (the cliff
            // rule keeps a low-poly mesh whose first level would already be a cliff as it is).
            if (src_triangles >= 16) {
                bool said = false;
                if (report)
                    for (const Json& m : report->value("meshes", Json::array()))
                        if (m.value("mesh", -1) == src["mesh"].get<int>())
                            said = m.value("levels", Json::array()).empty() && m.contains("short_reason");
                CHECK_MESSAGE(said, "a mesh of " << src_triangles << " triangles got no LOD chain, and no report says why");
            }
            continue;
        }
        CHECK_FALSE(dst.contains("mesh"));
        CHECK_FALSE(dst.contains("skin"));
        CHECK_FALSE(dst.contains("weights"));
        std::set<size_t> old_children;
        for (const Json& c : src.value("children", Json::array())) old_children.insert(c.get<size_t>());
        std::vector<size_t> fresh;
        for (const Json& c : dst.value("children", Json::array()))
            if (!old_children.count(c.get<size_t>())) fresh.push_back(c.get<size_t>());
        REQUIRE_MESSAGE(fresh.size() == 1, "expected exactly one new child <name>_LOD0");
        NodeLods ch;
        ch.node = i;
        ch.lod0 = fresh[0];
        REQUIRE(ch.lod0 >= in_nodes.size());
        REQUIRE(ch.lod0 < out_nodes.size());
        const Json& lod0 = out_nodes[ch.lod0];
        if (!name.empty()) CHECK(lod0.value("name", std::string()) == name + "_LOD0");
        CHECK(identityTrs(lod0));
        REQUIRE(lod0.contains("mesh"));
        ch.nodes.push_back(ch.lod0);
        Json ids = Json::array();
        if (lod0.contains("extensions") && lod0["extensions"].contains("MSFT_lod"))
            ids = lod0["extensions"]["MSFT_lod"].value("ids", Json::array());
        for (size_t k = 0; k < ids.size(); ++k) {
            size_t id = ids[k];
            REQUIRE(id < out_nodes.size());
            REQUIRE(id >= in_nodes.size());
            const Json& lod = out_nodes[id];
            if (!name.empty()) CHECK(lod.value("name", std::string()) == name + "_LOD" + std::to_string(k + 1));
            CHECK(identityTrs(lod));
            REQUIRE(lod.contains("mesh"));
            CHECK_MESSAGE(!in_scene.count(id), "LOD node " << id << " is in a scene's node tree");
            CHECK_FALSE(lod.contains("children"));
            ch.nodes.push_back(id);
        }
        // Screen coverage: ids.length + 1 strictly decreasing values ending in 0.
        if (!ids.empty()) {
            REQUIRE(lod0.contains("extras"));
            REQUIRE(lod0["extras"].contains("MSFT_screencoverage"));
            const Json& cov = lod0["extras"]["MSFT_screencoverage"];
            REQUIRE(cov.is_array());
            REQUIRE(cov.size() == ids.size() + 1);
            for (size_t k = 0; k + 1 < cov.size(); ++k) CHECK(cov[k].get<double>() > cov[k + 1].get<double>());
            CHECK(cov[0].get<double>() <= 1.0);  // a fraction of the viewport height, clamped to 1
            CHECK(cov.back().get<double>() == 0.0);
            // Each level's error in mesh units, LOD0's (0) first, nondecreasing.
            REQUIRE(lod0["extras"].contains("lod_errors"));
            const Json& errs = lod0["extras"]["lod_errors"];
            REQUIRE(errs.is_array());
            REQUIRE(errs.size() == ids.size() + 1);
            CHECK(errs[0].get<double>() == 0.0);
            for (size_t k = 0; k + 1 < errs.size(); ++k) CHECK(errs[k].get<double>() <= errs[k + 1].get<double>());
        }
        for (size_t n : ch.nodes) {
            CHECK_MESSAGE(added.insert(n).second, "LOD node " << n << " used by two chains");
            const Json& lod = out_nodes[n];
            ch.meshes.push_back(lod["mesh"].get<size_t>());
            // Skin and node weights move to every LOD node.
            if (src.contains("skin")) CHECK(lod.value("skin", Json()) == src["skin"]);
            else CHECK_FALSE(lod.contains("skin"));
            if (src.contains("weights")) CHECK(lod.value("weights", Json()) == src["weights"]);
            // Instancing attributes, compared by content.
            if (src.contains("extensions") && src["extensions"].contains("EXT_mesh_gpu_instancing")) {
                REQUIRE(lod.contains("extensions"));
                REQUIRE(lod["extensions"].contains("EXT_mesh_gpu_instancing"));
                const Json& a = src["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
                const Json& b = lod["extensions"]["EXT_mesh_gpu_instancing"]["attributes"];
                CHECK(a.size() == b.size());
                for (auto it = a.begin(); it != a.end(); ++it) {
                    REQUIRE(b.contains(it.key()));
                    CHECK(accessorDigest(in, it.value()) == accessorDigest(out, b[it.key()]));
                }
            }
        }
        // LOD meshes: same primitives (material, mode, attributes, targets) and weights.
        const Json& src_mesh = in.doc["meshes"][src["mesh"].get<size_t>()];
        for (size_t k = 0; k < ch.meshes.size(); ++k) {
            INFO("LOD" << k << " mesh[" << ch.meshes[k] << "]");
            const Json& m = out.doc["meshes"].at(ch.meshes[k]);
            if (k > 0 && src_mesh.contains("name")) CHECK(m.value("name", std::string()) == src_mesh["name"].get<std::string>() + "_LOD" + std::to_string(k));
            if (k == 0 && src_mesh.contains("extras")) CHECK(m.value("extras", Json()) == src_mesh["extras"]);
            CHECK(m.value("weights", Json()) == src_mesh.value("weights", Json()));
            REQUIRE(m["primitives"].size() == src_mesh["primitives"].size());
            for (size_t p = 0; p < m["primitives"].size(); ++p) {
                const Json& a = src_mesh["primitives"][p];
                const Json& b = m["primitives"][p];
                CHECK(b.value("material", Json()) == a.value("material", Json()));
                int ma = a.value("mode", 4), mb = b.value("mode", 4);
                CHECK(mb == (ma == 5 || ma == 6 ? 4 : ma));
                std::set<std::string> aa, ba;
                for (auto it = a["attributes"].begin(); it != a["attributes"].end(); ++it) aa.insert(it.key());
                for (auto it = b["attributes"].begin(); it != b["attributes"].end(); ++it) ba.insert(it.key());
                CHECK(aa == ba);
                REQUIRE(b.value("targets", Json::array()).size() == a.value("targets", Json::array()).size());
                for (size_t t = 0; t < a.value("targets", Json::array()).size(); ++t)
                    CHECK(b["targets"][t].size() == a["targets"][t].size());
            }
            ch.triangles.push_back(out.meshTriangles(ch.meshes[k]));
        }
        chains.push_back(ch);
        any_chain = true;
    }
    // Every added node belongs to a chain; MSFT_lod declared as used, never as required.
    CHECK(added.size() == out_nodes.size() - in_nodes.size());
    if (any_chain) {
        CHECK(contains(out.doc.value("extensionsUsed", Json()), "MSFT_lod"));
        CHECK_FALSE(contains(out.doc.value("extensionsRequired", Json()), "MSFT_lod"));
    }
    // Nodes sharing a mesh share the LOD meshes.
    for (size_t a = 0; a < chains.size(); ++a)
        for (size_t b = a + 1; b < chains.size(); ++b)
            if (in_nodes[chains[a].node]["mesh"] == in_nodes[chains[b].node]["mesh"])
                CHECK_MESSAGE(chains[a].meshes == chains[b].meshes, "nodes " << chains[a].node << " and " << chains[b].node << " share a mesh but not its LOD meshes");
    return chains;
}

// The bytes of vertex v of a primitive: every attribute, then every target's deltas, by name.
// With weight_ratios, the WEIGHTS_n sets count by their ratios instead (each weight over the
// vertex's sum, to 1e-4): what is left of a vertex's weights once gltf-lod renormalizes decoded
// ones (README, "Values").
struct VertexKeys {
    std::vector<std::string> names;  // "ATTR" and "target<t>/ATTR", sorted
    std::vector<AccessorData> data;
    std::vector<std::string> formats;
    size_t count = 0;
    bool weight_ratios = false;
    VertexKeys(const Gltf& g, const Json& prim, bool ratios = false) : weight_ratios(ratios) {
        std::map<std::string, size_t> acc;
        for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) acc[it.key()] = it.value();
        const Json targets = prim.value("targets", Json::array());
        for (size_t t = 0; t < targets.size(); ++t)
            for (auto it = targets[t].begin(); it != targets[t].end(); ++it)
                acc["target" + std::to_string(t) + "/" + it.key()] = it.value();
        for (const auto& [name, index] : acc) {
            names.push_back(name);
            data.push_back(g.accessor(index));
            formats.push_back(data.back().type + " " + std::to_string(data.back().component_type) + (data.back().normalized ? " n" : ""));
        }
        count = data.empty() ? 0 : data[0].count;
        for (const AccessorData& d : data) CHECK(d.count == count);
    }
    std::string key(size_t v) const {
        std::string k;
        std::vector<double> weights;
        for (size_t i = 0; i < data.size(); ++i) {
            const AccessorData& d = data[i];
            if (!weight_ratios || names[i].rfind("WEIGHTS_", 0) != 0) {
                k.append(d.bytes, v * d.elem_size, d.elem_size);
                continue;
            }
            for (size_t c = 0; c < 4; ++c) {
                const char* e = d.bytes.data() + v * d.elem_size;
                weights.push_back(d.component_type == 5126 ? double(d.floatAt(v, c))
                                  : d.component_type == 5123 ? (uint8_t(e[2 * c]) | uint8_t(e[2 * c + 1]) << 8) / 65535.0
                                                             : uint8_t(e[c]) / 255.0);
            }
        }
        double sum = 0;
        for (double w : weights) sum += w;
        for (double w : weights) k += std::to_string(sum > 0 ? std::lround(w / sum * 1e4) : 0) + ",";
        return k;
    }
};

// Every vertex of every LOD primitive equals, byte for byte, a vertex of the original primitive.
void checkVertexSubset(const Gltf& in, const Gltf& out, const std::vector<NodeLods>& chains, bool weight_ratios = false) {
    std::set<std::pair<size_t, size_t>> done;  // (input mesh, output mesh)
    for (const NodeLods& ch : chains) {
        size_t src_mesh = in.doc["nodes"][ch.node]["mesh"];
        for (size_t k = 0; k < ch.meshes.size(); ++k) {
            if (!done.insert({src_mesh, ch.meshes[k]}).second) continue;
            const Json& a_prims = in.doc["meshes"][src_mesh]["primitives"];
            const Json& b_prims = out.doc["meshes"][ch.meshes[k]]["primitives"];
            for (size_t p = 0; p < a_prims.size() && p < b_prims.size(); ++p) {
                INFO("mesh[" << src_mesh << "] primitive[" << p << "] LOD" << k << " (output mesh[" << ch.meshes[k] << "])");
                VertexKeys a(in, a_prims[p], weight_ratios), b(out, b_prims[p], weight_ratios);
                REQUIRE(a.names == b.names);
                CHECK(a.formats == b.formats);
                std::unordered_set<std::string> original;
                for (size_t v = 0; v < a.count; ++v) original.insert(a.key(v));
                size_t missing = 0, first_missing = 0;
                for (size_t v = 0; v < b.count; ++v)
                    if (!original.count(b.key(v)) && missing++ == 0) first_missing = v;
                CHECK_MESSAGE(missing == 0, missing << " of " << b.count << " vertices are not original vertices (first: " << first_missing << ")");
                size_t out_of_range = 0;
                for (uint32_t i : out.triangles(b_prims[p])) out_of_range += i >= b.count;
                CHECK(out_of_range == 0);
            }
        }
    }
}

// Whether a material reads TEXCOORD_0: a textureInfo (an object with "index") whose texCoord is 0.
bool readsTexcoord0(const Json& j) {
    if (j.is_object()) {
        if (j.contains("index") && j["index"].is_number_integer() && j.value("texCoord", 0) == 0) return true;
        for (auto it = j.begin(); it != j.end(); ++it)
            if (readsTexcoord0(it.value())) return true;
    } else if (j.is_array()) {
        for (const Json& e : j)
            if (readsTexcoord0(e)) return true;
    }
    return false;
}

// Texture charts survive (issue 23): in every level of every primitive whose material reads
// TEXCOORD_0, no face joins two texture charts of the original primitive (its three corners must
// have a chart in common), and every edge of a level that is a chart border (its faces disagree
// on a corner's texture coordinates, or it has one face) ends on chart-border positions of the
// original. A chart: original faces connected across edges whose two faces agree on position and
// texture coordinates at both ends. Corners are compared by position and TEXCOORD_0 bytes.
void checkChartsKept(const Gltf& in, const Gltf& out, const std::vector<NodeLods>& chains) {
    std::set<std::pair<size_t, size_t>> done;
    for (const NodeLods& ch : chains) {
        size_t src_mesh = in.doc["nodes"][ch.node]["mesh"];
        const Json& a_prims = in.doc["meshes"][src_mesh]["primitives"];
        for (size_t k = 1; k < ch.meshes.size(); ++k) {
            if (!done.insert({src_mesh, ch.meshes[k]}).second) continue;
            const Json& b_prims = out.doc["meshes"][ch.meshes[k]]["primitives"];
            for (size_t p = 0; p < a_prims.size() && p < b_prims.size(); ++p) {
                const Json& ap = a_prims[p];
                if (ap.value("mode", 4) != 4 || !ap["attributes"].contains("TEXCOORD_0") || !ap.contains("material")) continue;
                if (!readsTexcoord0(in.doc["materials"][ap["material"].get<size_t>()])) continue;
                INFO("mesh[" << src_mesh << "] primitive[" << p << "] LOD" << k << " (output mesh[" << ch.meshes[k] << "])");
                // Corner keys: position bytes + the texture coordinates, where those within 1/8192 of
                // an earlier pair at the same position count as that pair (gltf-lod's tolerance for
                // texture coordinates: such wedges are one for it); positions alone for borders.
                std::map<std::string, std::vector<std::array<float, 2>>> uv_reps;
                auto keys = [&](const Gltf& g, const Json& prim, std::vector<std::string>* corner, std::vector<std::string>* position) {
                    AccessorData pos = g.accessor(prim["attributes"]["POSITION"]), uv = g.accessor(prim["attributes"]["TEXCOORD_0"]);
                    auto value = [&](uint32_t i, size_t c) -> float {  // as the spec maps it
                        const char* q = uv.bytes.data() + i * uv.elem_size;
                        if (uv.component_type == 5126) return uv.floatAt(i, c);
                        if (uv.component_type == 5123) {
                            uint16_t x;
                            memcpy(&x, q + 2 * c, 2);
                            return uv.normalized ? x / 65535.0f : float(x);
                        }
                        if (uv.component_type == 5121) return uv.normalized ? uint8_t(q[c]) / 255.0f : float(uint8_t(q[c]));
                        if (uv.component_type == 5122) {
                            int16_t x;
                            memcpy(&x, q + 2 * c, 2);
                            return uv.normalized ? std::max(x / 32767.0f, -1.0f) : float(x);
                        }
                        return uv.normalized ? std::max(int8_t(q[c]) / 127.0f, -1.0f) : float(int8_t(q[c]));
                    };
                    for (uint32_t i : g.triangles(prim)) {
                        std::string at = pos.element(i);
                        std::array<float, 2> t = {value(i, 0), value(i, 1)};
                        std::vector<std::array<float, 2>>& reps = uv_reps[at];
                        size_t r = 0;
                        while (r < reps.size() && !(std::fabs(reps[r][0] - t[0]) <= 1.0f / 8192 && std::fabs(reps[r][1] - t[1]) <= 1.0f / 8192)) ++r;
                        if (r == reps.size()) reps.push_back(t);
                        position->push_back(at);
                        corner->push_back(at + std::to_string(r));
                    }
                };
                std::vector<std::string> ac, apos, bc, bpos;
                keys(in, ap, &ac, &apos);
                keys(out, b_prims[p], &bc, &bpos);
                // Original charts: union-find over faces across edges keyed by their corner keys.
                size_t nf = ac.size() / 3;
                std::vector<size_t> parent(nf);
                for (size_t f = 0; f < nf; ++f) parent[f] = f;
                std::function<size_t(size_t)> find = [&](size_t f) { return parent[f] == f ? f : parent[f] = find(parent[f]); };
                std::map<std::pair<std::string, std::string>, size_t> edge_face;
                std::map<std::pair<std::string, std::string>, int> position_edges;  // faces per position edge
                std::map<std::pair<std::string, std::string>, int> corner_edges;    // faces per corner edge
                auto ordered = [](const std::string& x, const std::string& y) { return x < y ? std::make_pair(x, y) : std::make_pair(y, x); };
                for (size_t f = 0; f < nf; ++f)
                    for (int e = 0; e < 3; ++e) {
                        auto key = ordered(ac[3 * f + e], ac[3 * f + (e + 1) % 3]);
                        auto it = edge_face.find(key);
                        if (it == edge_face.end())
                            edge_face[key] = f;
                        else
                            parent[find(f)] = find(it->second);
                        position_edges[ordered(apos[3 * f + e], apos[3 * f + (e + 1) % 3])]++;
                        corner_edges[key]++;
                    }
                std::map<std::string, std::set<size_t>> charts_of;  // corner key -> charts
                for (size_t c = 0; c < ac.size(); ++c) charts_of[ac[c]].insert(find(c / 3));
                // Chart-border positions of the original: ends of a position edge whose faces do
                // not share both corners (a seam), or that has one face (a border).
                std::set<std::string> border_positions;
                for (size_t f = 0; f < nf; ++f)
                    for (int e = 0; e < 3; ++e) {
                        int faces = position_edges[ordered(apos[3 * f + e], apos[3 * f + (e + 1) % 3])];
                        int same = corner_edges[ordered(ac[3 * f + e], ac[3 * f + (e + 1) % 3])];
                        if (faces != 2 || same != 2) border_positions.insert({apos[3 * f + e], apos[3 * f + (e + 1) % 3]});
                    }
                size_t joined = 0, first_joined = 0, moved = 0;
                std::map<std::pair<std::string, std::string>, int> out_position_edges, out_corner_edges;
                for (size_t f = 0; f < bc.size() / 3; ++f) {
                    std::set<size_t> common;
                    bool first = true, unknown = false;
                    for (int e = 0; e < 3; ++e) {
                        auto it = charts_of.find(bc[3 * f + e]);
                        if (it == charts_of.end()) {
                            unknown = true;  // not an original corner: the subset check reports it
                            break;
                        }
                        if (first) {
                            common = it->second;
                            first = false;
                        } else {
                            std::set<size_t> both;
                            std::set_intersection(common.begin(), common.end(), it->second.begin(), it->second.end(), std::inserter(both, both.end()));
                            common.swap(both);
                        }
                    }
                    if (!unknown && common.empty() && joined++ == 0) first_joined = f;
                    for (int e = 0; e < 3; ++e) {
                        out_position_edges[ordered(bpos[3 * f + e], bpos[3 * f + (e + 1) % 3])]++;
                        out_corner_edges[ordered(bc[3 * f + e], bc[3 * f + (e + 1) % 3])]++;
                    }
                }
                for (size_t f = 0; f < bc.size() / 3; ++f)
                    for (int e = 0; e < 3; ++e) {
                        const std::string &x = bpos[3 * f + e], &y = bpos[3 * f + (e + 1) % 3];
                        bool chart_border = out_position_edges[ordered(x, y)] != 2 || out_corner_edges[ordered(bc[3 * f + e], bc[3 * f + (e + 1) % 3])] != 2;
                        if (chart_border && (!border_positions.count(x) || !border_positions.count(y))) moved++;
                    }
                CHECK_MESSAGE(joined == 0, joined << " of " << bc.size() / 3 << " faces join two texture charts (first: face " << first_joined << ")");
                CHECK_MESSAGE(moved == 0, moved << " chart-border edge sides of the level end off the original's chart borders");
            }
        }
    }
}

// Replaces accessor and image references outside meshes by their content.
Json canonical(const Gltf& g, bool keep_image_uris) {
    Json d = g.doc;
    for (const char* key : {"meshes", "accessors", "bufferViews", "buffers", "nodes", "extensionsUsed", "animations"}) d.erase(key);
    if (d.contains("asset")) d["asset"].erase("generator");
    if (d.contains("skins"))
        for (Json& s : d["skins"])
            if (s.contains("inverseBindMatrices")) s["inverseBindMatrices"] = accessorDigest(g, s["inverseBindMatrices"]);
    if (d.contains("images"))
        for (size_t i = 0; i < d["images"].size(); ++i) {
            Json& im = d["images"][i];
            bool data_uri = im.contains("uri") && im["uri"].get<std::string>().compare(0, 5, "data:") == 0;
            if (!keep_image_uris || data_uri) {
                im.erase("uri");
                im.erase("mimeType");  // an embedded image gets one
            }
            im.erase("bufferView");
            im["bytes"] = imageDigest(g, i);
        }
    return d;
}

Json canonicalSampler(const Gltf& g, const Json& s) {
    Json c = s;
    c["input"] = accessorDigest(g, s["input"]);
    c["output"] = accessorDigest(g, s["output"]);
    return c;
}

// The input's nodes as gltf-lod's input repair leaves them (README, "untrusted input"): a node a
// scene lists that is not a root, and whose root no scene lists, is detached from its parent (what
// viewers draw: the scene's entry, without the parent's transform). Written here from the rule, not
// from the code, so that the node checks compare against what the output must hold.
Json repairedNodes(const Json& doc) {
    Json nodes = doc.value("nodes", Json::array());
    std::vector<size_t> parent(nodes.size(), SIZE_MAX);
    for (size_t p = 0; p < nodes.size(); ++p)
        for (const Json& c : nodes[p].value("children", Json::array())) parent[c.get<size_t>()] = p;
    std::set<size_t> listed;
    for (const Json& scene : doc.value("scenes", Json::array()))
        for (const Json& n : scene.value("nodes", Json::array())) listed.insert(n.get<size_t>());
    for (size_t n : listed) {
        if (parent[n] == SIZE_MAX) continue;
        size_t root = n;
        while (parent[root] != SIZE_MAX) root = parent[root];
        if (listed.count(root)) continue;
        Json& p = nodes[parent[n]];
        Json kept = Json::array();
        for (const Json& c : p["children"])
            if (c.get<size_t>() != n) kept.push_back(c);
        if (kept.empty()) p.erase("children");
        else p["children"] = kept;
    }
    return nodes;
}

// Everything but the mesh data and the nodes that got LODs is unchanged.
void checkRoundTrip(const Gltf& in, const Gltf& out, const std::vector<NodeLods>& chains, bool keep_image_uris = true) {
    Json a = canonical(in, keep_image_uris), b = canonical(out, keep_image_uris);
    std::set<std::string> keys;
    for (auto it = a.begin(); it != a.end(); ++it) keys.insert(it.key());
    for (auto it = b.begin(); it != b.end(); ++it) keys.insert(it.key());
    for (const std::string& k : keys) {
        INFO("top-level \"" << k << "\"");
        CHECK(a.value(k, Json()).dump() == b.value(k, Json()).dump());
    }
    // extensionsUsed: the input's plus MSFT_lod.
    for (const Json& e : in.doc.value("extensionsUsed", Json::array()))
        CHECK_MESSAGE(contains(out.doc.value("extensionsUsed", Json()), e.get<std::string>()), "extensionsUsed lost " << e);

    // Original nodes: unchanged apart from mesh, skin, weights, the new child and instancing.
    std::map<size_t, const NodeLods*> by_node;
    std::map<size_t, size_t> lod_owner;  // output LOD node -> original node
    for (const NodeLods& ch : chains) {
        by_node[ch.node] = &ch;
        for (size_t n : ch.nodes) lod_owner[n] = ch.node;
    }
    const Json in_nodes = repairedNodes(in.doc);
    for (size_t i = 0; i < in_nodes.size(); ++i) {
        INFO("node[" << i << "]");
        Json x = in_nodes[i], y = out.doc["nodes"][i];
        if (x.contains("mesh") && y.contains("mesh")) {  // a mesh left without a chain
            x.erase("mesh");
            y.erase("mesh");
        }
        if (by_node.count(i)) {
            for (Json* n : {&x, &y}) {
                for (const char* key : {"mesh", "skin", "weights"}) n->erase(key);
                if (n->contains("extensions")) {
                    (*n)["extensions"].erase("EXT_mesh_gpu_instancing");
                    if ((*n)["extensions"].empty()) n->erase("extensions");
                }
            }
            if (y.contains("children")) {
                Json kept = Json::array();
                for (const Json& c : y["children"])
                    if (c.get<size_t>() != by_node[i]->lod0) kept.push_back(c);
                if (kept.empty()) y.erase("children");
                else y["children"] = kept;
            }
        } else if (x.contains("extensions") && x["extensions"].contains("EXT_mesh_gpu_instancing")) {
            for (auto [n, g] : {std::pair<Json*, const Gltf*>{&x, &in}, {&y, &out}})
                for (auto& [key, acc] : (*n)["extensions"]["EXT_mesh_gpu_instancing"]["attributes"].items()) acc = accessorDigest(*g, acc);
        }
        CHECK(x.dump() == y.dump());
    }

    // Animations: samplers unchanged (by content); channels unchanged, except that a channel on
    // the morph weights of a node with LODs gets matching channels for its LOD nodes.
    const Json& in_anims = in.arr("animations");
    const Json& out_anims = out.arr("animations");
    REQUIRE(in_anims.size() == out_anims.size());
    for (size_t i = 0; i < in_anims.size(); ++i) {
        INFO("animation[" << i << "]");
        Json x = in_anims[i], y = out_anims[i];
        REQUIRE(x["samplers"].size() == y["samplers"].size());
        for (size_t s = 0; s < x["samplers"].size(); ++s)
            CHECK(canonicalSampler(in, x["samplers"][s]).dump() == canonicalSampler(out, y["samplers"][s]).dump());
        std::multiset<std::string> plain_in, plain_out;
        std::set<std::pair<size_t, size_t>> weights_in;  // (sampler, original node)
        std::set<std::pair<size_t, size_t>> weights_out;
        for (const Json& c : x["channels"]) {
            size_t node = c["target"].value("node", size_t(-1));
            if (c["target"]["path"] == "weights" && by_node.count(node)) weights_in.insert({c["sampler"], node});
            else plain_in.insert(c.dump());
        }
        for (const Json& c : y["channels"]) {
            size_t node = c["target"].value("node", size_t(-1));
            if (c["target"]["path"] == "weights" && (by_node.count(node) || lod_owner.count(node))) {
                size_t owner = lod_owner.count(node) ? lod_owner[node] : node;
                CHECK_MESSAGE(weights_in.count({c["sampler"], owner}), "unexpected weights channel " << c.dump());
                weights_out.insert({c["sampler"], node});
            } else {
                plain_out.insert(c.dump());
            }
        }
        CHECK(plain_in == plain_out);
        for (const auto& entry : weights_in) {
            const auto& sampler = entry.first;  // not a structured binding: clang 14 cannot capture those
            for (size_t lod : by_node[entry.second]->nodes)
                CHECK_MESSAGE(weights_out.count({sampler, lod}), "no weights channel for LOD node " << lod << " (sampler " << sampler << ")");
        }
        x.erase("samplers");
        x.erase("channels");
        y.erase("samplers");
        y.erase("channels");
        CHECK(x.dump() == y.dump());
    }
}

// Border positions shared by two primitives at LOD0 are shared at every level: the shared
// positions each side still uses are the same, and a border edge between two of them on one side
// is an edge on the other.
void checkNoCracks(const Gltf& in, const Gltf& out, const std::vector<NodeLods>& chains) {
    using Edge = std::pair<std::string, std::string>;
    struct Side {
        std::set<std::string> used;
        std::set<Edge> edges, border;
    };
    auto side = [](const Gltf& g, const Json& prim) {
        Side s;
        std::vector<uint32_t> tri = g.triangles(prim);
        if (tri.empty()) return s;
        AccessorData pos = g.accessor(prim["attributes"]["POSITION"]);
        std::map<Edge, int> count;
        for (size_t t = 0; t + 2 < tri.size(); t += 3) {
            for (int c = 0; c < 3; ++c) {
                std::string p = pos.element(tri[t + c]), q = pos.element(tri[t + (c + 1) % 3]);
                s.used.insert(p);
                if (p == q) continue;
                Edge e = p < q ? Edge{p, q} : Edge{q, p};
                s.edges.insert(e);
                ++count[e];
            }
        }
        for (const auto& [e, n] : count)
            if (n == 1) s.border.insert(e);
        return s;
    };
    std::set<size_t> done;
    for (const NodeLods& ch : chains) {
        size_t src_mesh = in.doc["nodes"][ch.node]["mesh"];
        if (!done.insert(src_mesh).second) continue;
        const Json& prims = in.doc["meshes"][src_mesh]["primitives"];
        // A mesh whose primitives together are closed stays closed at every level: every edge (by
        // position) has two faces, whichever primitives they belong to.
        auto unionBorder = [&](const Gltf& g, const Json& ps) {
            std::map<Edge, int> count;
            for (const Json& p : ps) {
                std::vector<uint32_t> tri = g.triangles(p);
                if (tri.empty()) continue;
                AccessorData pos = g.accessor(p["attributes"]["POSITION"]);
                for (size_t t = 0; t + 2 < tri.size(); t += 3)
                    for (int c = 0; c < 3; ++c) {
                        std::string u = pos.element(tri[t + c]), v = pos.element(tri[t + (c + 1) % 3]);
                        if (u != v) ++count[u < v ? Edge{u, v} : Edge{v, u}];
                    }
            }
            size_t open = 0;
            for (const auto& [e, n] : count) open += n == 1;
            return open;
        };
        if (unionBorder(in, prims) == 0)
            for (size_t k = 1; k < ch.meshes.size(); ++k) {
                INFO("mesh[" << src_mesh << "] at LOD" << k);
                CHECK_MESSAGE(unionBorder(out, out.doc["meshes"][ch.meshes[k]]["primitives"]) == 0,
                              "the closed mesh has border edges at this level: a crack or a hole");
            }
        if (prims.size() < 2) continue;
        std::vector<Side> base;
        for (const Json& p : prims) base.push_back(side(in, p));
        for (size_t a = 0; a < prims.size(); ++a) {
            for (size_t b = a + 1; b < prims.size(); ++b) {
                std::set<std::string> shared;
                std::set_intersection(base[a].used.begin(), base[a].used.end(), base[b].used.begin(), base[b].used.end(),
                                      std::inserter(shared, shared.end()));
                if (shared.empty()) continue;
                // The edge rule applies when it holds on the input. Where three or more primitives
                // meet, a border edge of x between positions shared with y may be closed by a third
                // primitive instead: it must then be an edge of one of the others.
                auto edgesMatch = [&](const Side& x, const Side& y, const std::vector<Side>* others) {
                    for (const Edge& e : x.border) {
                        if (!shared.count(e.first) || !shared.count(e.second) || y.edges.count(e)) continue;
                        bool closed = false;
                        if (others)
                            for (const Side& z : *others) closed |= &z != &x && &z != &y && z.edges.count(e);
                        if (!closed) return false;
                    }
                    return true;
                };
                bool edge_rule = edgesMatch(base[a], base[b], &base) && edgesMatch(base[b], base[a], &base);
                for (size_t k = 1; k < ch.meshes.size(); ++k) {
                    INFO("mesh[" << src_mesh << "] primitives " << a << " and " << b << " at LOD" << k);
                    const Json& lod_prims = out.doc["meshes"][ch.meshes[k]]["primitives"];
                    std::vector<Side> all;
                    for (const Json& p : lod_prims) all.push_back(side(out, p));
                    const Side &x = all[a], &y = all[b];
                    std::set<std::string> xs, ys;
                    for (const std::string& p : x.used)
                        if (shared.count(p)) xs.insert(p);
                    for (const std::string& p : y.used)
                        if (shared.count(p)) ys.insert(p);
                    CHECK_MESSAGE(xs == ys, xs.size() << " vs " << ys.size() << " shared positions in use (of " << shared.size() << ")");
                    if (edge_rule) CHECK_MESSAGE((edgesMatch(x, y, &all) && edgesMatch(y, x, &all)), "a border edge between shared positions is missing on the other side: crack");
                }
            }
        }
    }
}

// Level triangle counts: target t within 1% (or 2 triangles) for every chain.
void checkLevels(const std::vector<NodeLods>& chains, const std::function<std::vector<double>(size_t)>& targets) {
    for (const NodeLods& ch : chains) {
        size_t t0 = ch.triangles.at(0);
        std::vector<double> want = targets(t0);
        INFO("node[" << ch.node << "]: " << t0 << " triangles at LOD0");
        REQUIRE(ch.triangles.size() == want.size() + 1);
        for (size_t k = 0; k < want.size(); ++k) {
            INFO("LOD" << k + 1 << " has " << ch.triangles[k + 1] << " triangles, target " << want[k]);
            CHECK(std::fabs(double(ch.triangles[k + 1]) - want[k]) <= std::max(0.01 * want[k], 2.0));
        }
    }
}

std::vector<double> geometric(size_t t0, int levels, double ratio, double min_triangles = 8) {
    std::vector<double> t;
    for (int k = 1; k <= levels; ++k) {
        double n = double(t0) * std::pow(ratio, k);
        if (std::round(n) < min_triangles) break;  // the tool rounds a target before comparing
        t.push_back(n);
    }
    return t;
}

struct Checked {
    std::vector<NodeLods> chains;
    std::optional<Gltf> reference;  // the input as the checks saw it (Draco and meshopt decoded)
};

// Runs gltf-lod on input writing `output`, expects exit 0, and runs the structural checks.
bool hasDraco(const Gltf& g) {
    return contains(g.doc.value("extensionsRequired", Json()), "KHR_draco_mesh_compression") ||
           contains(g.doc.value("extensionsUsed", Json()), "KHR_draco_mesh_compression");
}

// The reference for checking the output of a Draco input. This test's reader does not decode
// Draco, and the input's accessors have no data; the tool decodes each Draco primitive into the
// primitive's own accessors (same indices) of LOD0, which the output keeps in place. So the
// reference is the input with accessors, bufferViews and buffers taken from the output and the
// extension removed: every LOD is then compared against the decoded vertices as written for
// LOD0. The decoding itself is checked against what the input declares: same vertex and index
// counts, same accessor layout, POSITION inside the declared bounds (up to 1% of the extent;
// quantization only moves values inward or by a fraction of a step).
Gltf dracoReference(const Gltf& in, const Gltf& out) {
    Gltf r = in;
    r.doc["accessors"] = out.doc["accessors"];
    r.doc["bufferViews"] = out.doc["bufferViews"];
    r.doc["buffers"] = out.doc["buffers"];
    r.buffers = out.buffers;
    for (const char* key : {"extensionsRequired", "extensionsUsed"}) {
        if (!r.doc.contains(key)) continue;
        Json kept = Json::array();
        for (const Json& e : r.doc[key])
            if (e != "KHR_draco_mesh_compression") kept.push_back(e);
        if (kept.empty()) r.doc.erase(key);
        else r.doc[key] = kept;
    }
    for (size_t m = 0; m < in.doc["meshes"].size(); ++m)
        for (size_t p = 0; p < in.doc["meshes"][m]["primitives"].size(); ++p) {
            const Json& ip = in.doc["meshes"][m]["primitives"][p];
            Json& rp = r.doc["meshes"][m]["primitives"][p];
            if (!ip.contains("extensions") || !ip["extensions"].contains("KHR_draco_mesh_compression")) continue;
            INFO("meshes[" << m << "].primitives[" << p << "]");
            rp["extensions"].erase("KHR_draco_mesh_compression");
            if (rp["extensions"].empty()) rp.erase("extensions");
            // The output's LOD0 primitive (the original mesh) has no Draco extension left.
            const Json& op = out.doc["meshes"][m]["primitives"][p];
            CHECK_FALSE((op.contains("extensions") && op["extensions"].contains("KHR_draco_mesh_compression")));
            for (auto it = ip["attributes"].begin(); it != ip["attributes"].end(); ++it) {
                const Json& ia = in.doc["accessors"][it->get<size_t>()];
                const Json& oa = out.doc["accessors"][op["attributes"][it.key()].get<size_t>()];
                INFO(it.key());
                CHECK(oa.contains("bufferView"));
                CHECK(oa["count"] == ia["count"]);
                CHECK(oa["type"] == ia["type"]);
                CHECK(oa["componentType"] == ia["componentType"]);
                if (it.key() == "POSITION" && ia.contains("min") && ia.contains("max")) {
                    for (size_t j = 0; j < 3; ++j) {
                        double lo = ia["min"][j], hi = ia["max"][j], tol = 0.01 * (hi - lo) + 1e-6;
                        CHECK(double(oa["min"][j]) >= lo - tol);
                        CHECK(double(oa["max"][j]) <= hi + tol);
                    }
                }
            }
            if (ip.contains("indices"))
                CHECK(out.doc["accessors"][op["indices"].get<size_t>()]["count"] == in.doc["accessors"][ip["indices"].get<size_t>()]["count"]);
        }
    return r;
}

bool hasMeshopt(const Gltf& g) {
    for (const char* x : kMeshoptExtensions)
        if (contains(g.doc.value("extensionsRequired", Json()), x) || contains(g.doc.value("extensionsUsed", Json()), x))
            return true;
    return false;
}

// The reference for checking the output of a meshopt input: the tool decodes every compressed
// bufferView in place (same bufferView index, now on decoded data) and leaves accessors alone, so
// the reference is the input with bufferViews and buffers taken from the output (whose first
// bufferViews are the input's, decoded) and the extension removed.
Gltf meshoptReference(const Gltf& in, const Gltf& out) {
    Gltf r = in;
    REQUIRE(out.arr("bufferViews").size() >= in.arr("bufferViews").size());
    r.doc["bufferViews"] = out.doc["bufferViews"];
    r.doc["buffers"] = out.doc["buffers"];
    r.buffers = out.buffers;
    for (size_t i = 0; i < in.arr("bufferViews").size(); ++i) {
        const Json& iv = in.doc["bufferViews"][i];
        const Json& ov = out.doc["bufferViews"][i];
        INFO("bufferView[" << i << "]");
        CHECK(ov["byteLength"] == iv["byteLength"]);
        CHECK(ov.value("byteStride", 0) == iv.value("byteStride", 0));
        for (const char* x : kMeshoptExtensions)
            CHECK_FALSE((ov.contains("extensions") && ov["extensions"].contains(x)));
    }
    for (const char* key : {"extensionsRequired", "extensionsUsed"}) {
        if (!r.doc.contains(key)) continue;
        Json kept = Json::array();
        for (const Json& e : r.doc[key])
            if (e != "EXT_meshopt_compression" && e != "KHR_meshopt_compression") kept.push_back(e);
        if (kept.empty()) r.doc.erase(key);
        else r.doc[key] = kept;
    }
    return r;
}

// --emit nodes: the output in the MSFT_lod layout it stands for, checked on the way. A chained
// node's new children are <name>_LOD0..n, LOD0 without KHR_node_visibility and LOD1..n with
// {"visible": false}; they are moved into LOD0's MSFT_lod ids (out of the node's children), so
// that checkLodStructure and the other checks apply as they are.
Gltf nodesAsMsftLod(const Gltf& in, Gltf out) {
    const Json& in_nodes = in.arr("nodes");
    Json& nodes = out.doc["nodes"];
    REQUIRE(nodes.size() >= in_nodes.size());
    bool any = false;
    for (size_t i = 0; i < in_nodes.size(); ++i) {
        if (!in_nodes[i].contains("mesh")) continue;
        INFO("node[" << i << "] (--emit nodes)");
        std::set<size_t> old_children;
        for (const Json& c : in_nodes[i].value("children", Json::array())) old_children.insert(c.get<size_t>());
        std::vector<size_t> fresh;
        Json kept = Json::array();
        for (const Json& c : nodes[i].value("children", Json::array())) {
            if (!old_children.count(c.get<size_t>()) && !fresh.empty()) {
                fresh.push_back(c.get<size_t>());
                continue;
            }
            if (!old_children.count(c.get<size_t>())) fresh.push_back(c.get<size_t>());
            kept.push_back(c);
        }
        if (fresh.empty()) continue;
        REQUIRE(fresh[0] < nodes.size());
        CHECK_FALSE(nodes[fresh[0]].value("extensions", Json::object()).contains("KHR_node_visibility"));
        CHECK_FALSE(nodes[fresh[0]].value("extensions", Json::object()).contains("MSFT_lod"));
        Json ids = Json::array();
        for (size_t k = 1; k < fresh.size(); ++k) {
            REQUIRE(fresh[k] < nodes.size());
            Json& lod = nodes[fresh[k]];
            CHECK(lod.value("extensions", Json::object()).value("KHR_node_visibility", Json::object()).value("visible", true) == false);
            if (lod.contains("extensions")) {
                lod["extensions"].erase("KHR_node_visibility");
                if (lod["extensions"].empty()) lod.erase("extensions");
            }
            ids.push_back(fresh[k]);
        }
        nodes[i]["children"] = kept;
        if (!ids.empty()) {
            nodes[fresh[0]]["extensions"]["MSFT_lod"]["ids"] = ids;
            any = true;
        }
    }
    Json used = Json::array();
    bool visibility = false;
    for (const Json& e : out.doc.value("extensionsUsed", Json::array())) {
        CHECK(e != "MSFT_lod");
        if (e == "KHR_node_visibility") visibility = true;
        else used.push_back(e);
    }
    CHECK(visibility == any);
    CHECK_FALSE(contains(out.doc.value("extensionsRequired", Json()), "KHR_node_visibility"));
    if (any) used.push_back("MSFT_lod");
    if (used.empty()) out.doc.erase("extensionsUsed");
    else out.doc["extensionsUsed"] = used;
    return out;
}

Checked processAndCheck(const std::string& input, const std::string& output, const std::string& options,
                        bool keep_image_uris = true) {
    // The run's report says why a mesh has no chain: the caller's (--report 'PATH', quoted as
    // quote() does), or one beside the run.
    TempDir report_dir;
    std::string report_path = report_dir / "report.json";
    size_t given = options.find("--report '");
    bool own_report = given == std::string::npos;
    if (!own_report) {
        size_t from = given + 10, to = options.find('\'', from);
        REQUIRE(to != std::string::npos);
        report_path = options.substr(from, to - from);
    }
    Run r = runOn(input, options + (own_report ? " --report " + quote(report_path) : ""));
    INFO("gltf-lod " << input << " " << options << "\n" << r.out);
    REQUIRE(r.code == 0);
    REQUIRE(fs::exists(output));
    Json report;
    if (fs::exists(report_path)) report = Json::parse(readBytes(report_path));
    Gltf out(output);
    if (options.find("--emit nodes") != std::string::npos) out = nodesAsMsftLod(Gltf(input), out);
    Gltf in(input);
    if (hasDraco(in)) {
        in = dracoReference(in, out);
        CHECK_FALSE(hasDraco(out));
        CHECK_FALSE(contains(out.doc.value("extensionsRequired", Json()), "KHR_draco_mesh_compression"));
    }
    if (hasMeshopt(in)) {
        in = meshoptReference(in, out);
        CHECK_FALSE(hasMeshopt(out));
    }
    Checked c;
    c.chains = checkLodStructure(in, out, report.is_object() ? &report : nullptr);
    checkVertexSubset(in, out, c.chains);
    checkChartsKept(in, out, c.chains);
    // A .glb output embeds its images (--images embed): the bytes are compared, not the URIs.
    checkRoundTrip(in, out, c.chains, keep_image_uris && !out.glb);
    checkNoCracks(in, out, c.chains);
    c.reference = in;
    return c;
}

// --emit files: `output` is LOD0 and <stem>_LOD<k><ext> level k, for k up to `asked`, the most
// levels a mesh asks for (so that --print-outputs knows the files before any work), whatever the
// chains of `expected` (the chains of the MSFT_lod output of the same run) reach. In level k's
// file every node that has a chain shows a mesh with the triangle count of that chain's level k
// (its last level when shorter), whose vertices are vertices of the reference's mesh and which has
// no crack; the nodes are the input's, no MSFT_lod. Returns every file written.
std::vector<std::string> checkLevelFiles(const Gltf& reference, const std::string& output, const std::vector<NodeLods>& expected,
                                         size_t asked, bool decoded = false) {
    size_t levels = asked;
    for (const NodeLods& ch : expected) REQUIRE(ch.meshes.size() - 1 <= asked);
    std::vector<std::string> files;
    const Json in_nodes = repairedNodes(reference.doc);
    for (size_t k = 0; k <= levels + 1; ++k) {
        std::string path = levelFilePath(output, k);
        INFO("level file " << path);
        if (k == levels + 1) {
            CHECK_FALSE(fs::exists(path));
            break;
        }
        REQUIRE(fs::exists(path));
        files.push_back(path);
        Gltf f(path);
        CHECK_FALSE(contains(f.doc.value("extensionsUsed", Json()), "MSFT_lod"));
        REQUIRE(f.arr("nodes").size() == in_nodes.size());
        for (size_t i = 0; i < in_nodes.size(); ++i) {
            Json a = in_nodes[i], b = f.doc["nodes"][i];
            CHECK(a.contains("mesh") == b.contains("mesh"));
            for (Json* n : {&a, &b}) {
                n->erase("mesh");
                if (n->contains("extensions")) (*n)["extensions"].erase("EXT_mesh_gpu_instancing");  // accessors renumbered
            }
            CHECK_MESSAGE(a.dump() == b.dump(), "node[" << i << "] changed");
        }
        std::vector<NodeLods> chains;
        for (const NodeLods& ch : expected) {
            NodeLods level;
            level.node = ch.node;
            size_t mesh = f.doc["nodes"][ch.node]["mesh"];
            level.meshes = {mesh, mesh};  // checkNoCracks compares levels 1.., the subset check every one
            size_t want = ch.triangles[std::min(k, ch.triangles.size() - 1)];
            CHECK_MESSAGE(f.meshTriangles(mesh) == want, "node[" << ch.node << "]: " << f.meshTriangles(mesh) << " triangles, the chain's level has " << want);
            chains.push_back(level);
        }
        // Decoded from meshopt by gltf-lod: its skin weights are renormalized where they did not
        // sum to 1 (RobotExpressive's), so those count by their ratios.
        checkVertexSubset(reference, f, chains, decoded);
        checkNoCracks(reference, f, chains);
    }
    return files;
}

// --emit files --meshopt: the checks of checkLevelFiles on each file of the run, decoded by a
// --levels 0 run into a folder beside it under the same name (this oracle reads no meshopt).
// test_compress.cpp compares the files with the plain run's through npm meshoptimizer's decoder
// and checks that their buffers are their own. Returns the meshopt files.
std::vector<std::string> checkMeshoptLevelFiles(const std::string& input, const std::string& output, const Checked& c, size_t asked,
                                                const std::string& args) {
    Run r = runOn(input, "-o " + quote(output) + " -q --emit files --meshopt " + args);
    INFO(r.out);
    REQUIRE(r.code == 0);
    fs::path decoded = output + ".decoded";
    fs::create_directory(decoded);
    std::vector<std::string> files;
    for (size_t k = 0; k <= asked + 1; ++k) {
        std::string f = levelFilePath(output, k);
        INFO(f);
        if (k == asked + 1) {
            CHECK_FALSE(fs::exists(f));
            break;
        }
        REQUIRE(fs::exists(f));
        CHECK(contains(Gltf(f).doc.value("extensionsRequired", Json()), "EXT_meshopt_compression"));
        Run rd = runOn(f, "-q --levels 0 -o " + quote((decoded / fs::path(f).filename()).string()));
        INFO(rd.out);
        REQUIRE(rd.code == 0);
        files.push_back(f);
    }
    checkLevelFiles(*c.reference, (decoded / fs::path(output).filename()).string(), c.chains, asked, true);
    return files;
}
}  // namespace

// ---------------------------------------------------------------------------------------------
// The samples themselves
// ---------------------------------------------------------------------------------------------

TEST_CASE("samples: make_samples reproduces samples/ byte for byte") {
    TempDir tmp;
    Run r = runShell(quote(GLTFLOD_MAKE_SAMPLES_PATH) + " " + quote(tmp.path.string()));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    std::set<std::string> made = listDir(tmp.path);
    CHECK(made == std::set<std::string>{"bevel_cube_unwelded.glb", "bevelled_slab.glb", "box_hole.glb", "brush_room.glb",
                                        "door_box.glb", "finned_part.glb", "hex_bolt.glb", "icosphere_flat.glb",
                                        "morph_shape.glb", "panel_cutout.glb", "post_on_base.glb", "robot_head.glb",
                                        "skinned_cylinder.glb", "spur_gear.glb", "two_materials.bin", "two_materials.gltf",
                                        "uv_sphere.glb"});
    for (const std::string& f : made) {
        INFO(f);
        REQUIRE(fs::exists(kSamples + "/" + f));
        CHECK(readBytes(tmp.path / f) == readBytes(kSamples + "/" + f));
        CHECK(fs::file_size(tmp.path / f) < 300 * 1024);
    }
}

TEST_CASE("samples: the Khronos validator reports no errors and no warnings" * doctest::test_suite("corpus")) {
    std::vector<std::string> files;
    for (const char* s : kSampleFiles) files.push_back(sample(s));
    for (const char* s : kHardSurfaceSamples) files.push_back(sample(s));
    for (const Validation& v : validate(files)) {
        CHECK_MESSAGE(v.errors == 0, v.text);
        CHECK_MESSAGE(v.warnings == 0, v.text);
    }
}

TEST_CASE("samples: what each sample is made of") {
    Gltf sphere(sample("uv_sphere.glb"));
    CHECK(sphere.glb);
    CHECK(sphere.meshTriangles(0) >= 2000);
    const Json& sp = sphere.doc["meshes"][0]["primitives"][0];
    CHECK(sp["attributes"].contains("NORMAL"));
    CHECK(sp["attributes"].contains("TEXCOORD_0"));
    CHECK(sphere.imageBytes(0).compare(0, 4, "\x89PNG") == 0);
    {  // UV seams: fewer distinct positions than vertices
        AccessorData pos = sphere.accessor(sp["attributes"]["POSITION"]);
        std::set<std::string> distinct;
        for (size_t i = 0; i < pos.count; ++i) distinct.insert(pos.element(i));
        CHECK(distinct.size() < pos.count);
    }
    Gltf two(sample("two_materials.gltf"));
    CHECK_FALSE(two.glb);
    REQUIRE(two.doc["meshes"][0]["primitives"].size() == 2);
    CHECK(two.doc["meshes"][0]["primitives"][0]["material"] != two.doc["meshes"][0]["primitives"][1]["material"]);
    CHECK(two.meshTriangles(0) >= 2000);
    Gltf skin(sample("skinned_cylinder.glb"));
    CHECK(skin.doc["skins"][0]["joints"].size() == 3);
    CHECK(skin.doc["skins"][0].contains("inverseBindMatrices"));
    CHECK(skin.doc["meshes"][0]["primitives"][0]["attributes"].contains("JOINTS_0"));
    CHECK(skin.doc["animations"][0]["channels"][0]["target"]["path"] == "rotation");
    CHECK(skin.meshTriangles(0) >= 2000);
    Gltf morph(sample("morph_shape.glb"));
    const Json& mp = morph.doc["meshes"][0]["primitives"][0];
    REQUIRE(mp["targets"].size() == 2);
    CHECK(mp["targets"][0].contains("POSITION"));
    CHECK(mp["targets"][0].contains("NORMAL"));
    CHECK(morph.doc["meshes"][0]["weights"].size() == 2);
    CHECK(morph.doc["animations"][0]["channels"][0]["target"]["path"] == "weights");
    CHECK(morph.meshTriangles(0) >= 2000);
}

TEST_CASE("samples: the hard-surface meshes are what they claim") {
    struct V3 {
        double x, y, z;
        double operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
        bool operator==(const V3& o) const { return x == o.x && y == o.y && z == o.z; }
        bool operator!=(const V3& o) const { return !(*this == o); }
    };
    auto sub = [](V3 a, V3 b) { return V3{a[0] - b[0], a[1] - b[1], a[2] - b[2]}; };
    auto dot = [](V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; };
    auto cross = [](V3 a, V3 b) { return V3{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; };
    auto len = [&](V3 a) { return std::sqrt(dot(a, a)); };
    auto unit = [&](V3 a) {
        double l = len(a);
        return V3{a[0] / l, a[1] / l, a[2] / l};
    };

    // One sample read back: its one primitive, the vertices welded by bit-identical position.
    struct Sample {
        Gltf g;
        Json prim, material;
        AccessorData pos, nrm;
        std::vector<uint32_t> tri, weld;  // weld[v]: the position id of vertex v
        size_t positions = 0;
        std::map<std::pair<uint32_t, uint32_t>, int> half_edges;  // directed, by position id

        explicit Sample(const std::string& name) : g(sample(name.c_str())) {
            REQUIRE(g.glb);
            REQUIRE(g.arr("scenes").size() == 1);
            REQUIRE(g.arr("nodes").size() == 1);
            REQUIRE(g.arr("meshes").size() == 1);
            REQUIRE(g.arr("materials").size() == 1);
            CHECK(g.doc["scenes"][0]["nodes"] == Json::array({0}));
            CHECK(g.doc["nodes"][0]["mesh"] == 0);
            REQUIRE(g.doc["meshes"][0]["primitives"].size() == 1);
            prim = g.doc["meshes"][0]["primitives"][0];
            CHECK(prim.value("mode", 4) == 4);
            REQUIRE(prim.value("material", -1) == 0);
            material = g.doc["materials"][0];
            size_t pi = prim["attributes"]["POSITION"];
            pos = g.accessor(pi);
            nrm = g.accessor(prim["attributes"]["NORMAL"]);
            REQUIRE(pos.component_type == 5126);
            REQUIRE(nrm.count == pos.count);
            tri = g.triangles(prim);
            // POSITION min/max are set and are the bounds of the data.
            const Json& a = g.doc["accessors"][pi];
            REQUIRE(a.contains("min"));
            REQUIRE(a.contains("max"));
            for (size_t c = 0; c < 3; ++c) {
                float lo = pos.floatAt(0, c), hi = lo;
                for (size_t i = 0; i < pos.count; ++i) lo = std::min(lo, pos.floatAt(i, c)), hi = std::max(hi, pos.floatAt(i, c));
                CHECK(a["min"][c].get<float>() == lo);
                CHECK(a["max"][c].get<float>() == hi);
            }
            std::map<std::string, uint32_t> ids;
            for (size_t i = 0; i < pos.count; ++i) weld.push_back(ids.emplace(pos.element(i), uint32_t(ids.size())).first->second);
            positions = ids.size();
            for (size_t f = 0; f < tri.size(); f += 3)
                for (int k = 0; k < 3; ++k) ++half_edges[{weld[tri[f + k]], weld[tri[f + (k + 1) % 3]]}];
        }
        size_t triangles() const { return tri.size() / 3; }
        V3 p(size_t v) const { return {pos.floatAt(v, 0), pos.floatAt(v, 1), pos.floatAt(v, 2)}; }
        V3 n(size_t v) const { return {nrm.floatAt(v, 0), nrm.floatAt(v, 1), nrm.floatAt(v, 2)}; }
        // V - E + F of the welded surface.
        long euler() const {
            std::set<std::pair<uint32_t, uint32_t>> edges;
            for (const auto& [e, count] : half_edges) edges.insert({std::min(e.first, e.second), std::max(e.first, e.second)});
            return long(positions) - long(edges.size()) + long(triangles());
        }
        // Directed edges whose reverse is absent (the border, for an oriented surface).
        std::vector<std::pair<uint32_t, uint32_t>> border() const {
            std::vector<std::pair<uint32_t, uint32_t>> b;
            for (const auto& [e, count] : half_edges)
                if (!half_edges.count({e.second, e.first})) b.push_back(e);
            return b;
        }
        // Every half-edge once, and its reverse present: closed, edge-manifold and consistently wound.
        bool closedOriented() const {
            for (const auto& [e, count] : half_edges)
                if (count != 1 || !half_edges.count({e.second, e.first})) return false;
            return true;
        }
    };
    auto faceNormal = [&](const Sample& m, size_t f) {
        V3 a = m.p(m.tri[f]), b = m.p(m.tri[f + 1]), c = m.p(m.tri[f + 2]);
        return unit(cross(sub(b, a), sub(c, a)));
    };
    auto volume = [&](const Sample& m) {
        double v = 0;
        for (size_t f = 0; f < m.tri.size(); f += 3) v += dot(m.p(m.tri[f]), cross(m.p(m.tri[f + 1]), m.p(m.tri[f + 2]))) / 6;
        return v;
    };
    // The largest distance between a corner's NORMAL and its triangle's normal: small when the
    // winding follows the normals and no vertex is shared across a hard edge.
    auto cornerDeviation = [&](const Sample& m) {
        double worst = 0;
        for (size_t f = 0; f < m.tri.size(); f += 3)
            for (int k = 0; k < 3; ++k) worst = std::max(worst, len(sub(m.n(m.tri[f + k]), faceNormal(m, f))));
        return worst;
    };
    // Triangles whose three corners carry the same NORMAL bytes (flat shading).
    auto flatTriangles = [&](const Sample& m) {
        size_t n = 0;
        for (size_t f = 0; f < m.tri.size(); f += 3)
            n += m.nrm.element(m.tri[f]) == m.nrm.element(m.tri[f + 1]) && m.nrm.element(m.tri[f]) == m.nrm.element(m.tri[f + 2]);
        return n;
    };
    // Positions with more than one NORMAL: the vertices split along hard edges.
    auto splitPositions = [&](const Sample& m) {
        std::map<uint32_t, std::set<std::string>> normals;
        for (size_t v = 0; v < m.pos.count; ++v) normals[m.weld[v]].insert(m.nrm.element(v));
        size_t n = 0;
        for (const auto& [p, s] : normals) n += s.size() > 1;
        return n;
    };
    // Distinct NORMALs of flat triangles whose normal is perpendicular to axis `axis`.
    auto sideNormals = [&](const Sample& m, int axis) {
        std::set<std::string> s;
        for (size_t f = 0; f < m.tri.size(); f += 3)
            if (m.nrm.element(m.tri[f]) == m.nrm.element(m.tri[f + 1]) && m.nrm.element(m.tri[f]) == m.nrm.element(m.tri[f + 2]) &&
                std::fabs(m.n(m.tri[f])[axis]) < 1e-6)
                s.insert(m.nrm.element(m.tri[f]));
        return s.size();
    };
    // The vertices of the triangles with NORMAL (0, 0, 1) that are not on the border of that face.
    auto frontInterior = [&](const Sample& m) {
        std::map<std::pair<uint32_t, uint32_t>, int> edges;
        std::set<uint32_t> all, border;
        for (size_t f = 0; f < m.tri.size(); f += 3) {
            if (m.n(m.tri[f]) != V3{0, 0, 1}) continue;
            for (int k = 0; k < 3; ++k) {
                uint32_t a = m.tri[f + k], b = m.tri[f + (k + 1) % 3];
                ++edges[{std::min(a, b), std::max(a, b)}];
                all.insert(a);
            }
        }
        for (const auto& [e, count] : edges)
            if (count == 1) border.insert({e.first, e.second});
        return all.size() - border.size();
    };
    auto normalsUnit = [&](const Sample& m) {
        for (size_t v = 0; v < m.nrm.count; ++v)
            if (std::fabs(len(m.n(v)) - 1) > 1e-6) return false;
        return true;
    };
    auto isPng = [&](const Sample& m, const Json& texture_info) {
        size_t source = m.g.doc["textures"].at(texture_info["index"].get<size_t>())["source"];
        return m.g.imageBytes(source).compare(0, 4, "\x89PNG") == 0;
    };

    SUBCASE("panel_cutout: one planar, single-sided, textured panel with a semicircular cutout") {
        Sample m("panel_cutout.glb");
        CHECK(m.triangles() == 1728);
        CHECK(m.pos.count == 931);
        CHECK(m.positions == 931);
        CHECK(m.euler() == 1);  // a disc
        CHECK(normalsUnit(m));
        CHECK(flatTriangles(m) == 1728);
        for (size_t v = 0; v < m.pos.count; ++v) {
            CHECK(m.p(v)[2] == 0.0);
            CHECK(m.n(v) == V3{0, 0, 1});
        }
        for (size_t f = 0; f < m.tri.size(); f += 3) CHECK(faceNormal(m, f)[2] > 0.999999);  // counter-clockwise from +z
        // Planar mapping: u follows x over [-1, 1], v = 1 - y.
        REQUIRE(m.prim["attributes"].contains("TEXCOORD_0"));
        AccessorData uv = m.g.accessor(m.prim["attributes"]["TEXCOORD_0"]);
        for (size_t v = 0; v < uv.count; ++v) {
            CHECK(uv.floatAt(v, 0) == doctest::Approx((m.p(v)[0] + 1) / 2).epsilon(1e-6));
            CHECK(uv.floatAt(v, 1) == doctest::Approx(1 - m.p(v)[1]).epsilon(1e-6));
        }
        REQUIRE(m.material["pbrMetallicRoughness"].contains("baseColorTexture"));
        CHECK(isPng(m, m.material["pbrMetallicRoughness"]["baseColorTexture"]));
        // The border is one loop: 48 segments on the semicircle of radius 0.35 around the
        // origin, the rest on the rectangle [-1, 1] x [0, 1].
        auto border = m.border();
        CHECK(border.size() == 132);
        std::map<uint32_t, uint32_t> next;
        std::map<uint32_t, size_t> vertex_of;
        for (const auto& e : border) next[e.first] = e.second;
        for (size_t v = 0; v < m.pos.count; ++v) vertex_of[m.weld[v]] = v;
        REQUIRE(next.size() == border.size());
        std::vector<uint32_t> loop = {border[0].first};
        while (next[loop.back()] != loop[0] && loop.size() <= border.size()) loop.push_back(next[loop.back()]);
        CHECK(loop.size() == border.size());
        size_t on_circle = 0, run = 0, longest = 0;
        for (size_t k = 0; k < 2 * loop.size(); ++k) {  // twice round, for a run across the start
            V3 p = m.p(vertex_of[loop[k % loop.size()]]);
            bool circle = std::fabs(len(p) - 0.35) < 1e-6 && p[1] >= 0;
            if (k < loop.size()) {
                on_circle += circle;
                if (!circle) CHECK((std::fabs(p[0]) == 1.0 || p[1] == 0.0 || p[1] == 1.0));
            }
            run = circle ? run + 1 : 0;
            longest = std::max(longest, run);
        }
        CHECK(on_circle == 49);
        CHECK(longest == 49);  // consecutive: the loop follows the semicircle
    }

    SUBCASE("hex_bolt: a closed bolt, flat-shaded head split at every hard edge, smooth shank") {
        Sample m("hex_bolt.glb");
        CHECK(m.triangles() == 2232);
        CHECK(m.pos.count == 1286);
        CHECK(m.positions == 1118);
        CHECK(m.closedOriented());
        CHECK(m.euler() == 2);
        CHECK(volume(m) == doctest::Approx(4.5446).epsilon(1e-4));  // > 0: wound outwards
        CHECK(normalsUnit(m));
        CHECK(cornerDeviation(m) < 0.09);  // the shank's smooth normals: 5 degrees off its facets
        CHECK(flatTriangles(m) == 2232 - 36 * 20 * 2);
        CHECK(sideNormals(m, 1) == 6);     // the head's six sides
        CHECK(splitPositions(m) == 156);   // 4 rims of 36, 2 inner points on each of 6 head edges
        for (size_t v = 0; v < m.pos.count; ++v) {
            V3 p = m.p(v), n = m.n(v);
            if (p[1] < 0 && std::fabs(n[1]) < 1e-6) {  // shank side: the radial direction
                CHECK(n[0] == doctest::Approx(p[0] / 0.5).epsilon(1e-6));
                CHECK(n[2] == doctest::Approx(p[2] / 0.5).epsilon(1e-6));
            }
        }
        CHECK_FALSE(m.prim["attributes"].contains("TEXCOORD_0"));
    }

    SUBCASE("spur_gear: a closed 16-tooth gear with a bore, flat faces split, faces tessellated") {
        Sample m("spur_gear.glb");
        CHECK(m.triangles() == 3072);
        CHECK(m.pos.count == 2176);
        CHECK(m.positions == 1536);
        CHECK(m.closedOriented());
        CHECK(m.euler() == 0);  // one hole: the bore
        CHECK(volume(m) > 0);
        CHECK(normalsUnit(m));
        CHECK(cornerDeviation(m) < 0.05);
        CHECK(flatTriangles(m) == 3072 - 64 * 2 * 2);  // all but the bore
        CHECK(sideNormals(m, 2) == 16 * 4);            // flank, tip, flank, gap per tooth
        CHECK(splitPositions(m) == 512);
        CHECK(frontInterior(m) == 432);  // not fans: 432 of the front face's 656 vertices inside
    }

    SUBCASE("box_hole: a closed box with a round through-hole, hard edges split, faces tessellated") {
        Sample m("box_hole.glb");
        CHECK(m.triangles() == 3072);
        CHECK(m.pos.count == 1812);
        CHECK(m.positions == 1536);
        CHECK(m.closedOriented());
        CHECK(m.euler() == 0);  // genus 1
        CHECK(volume(m) > 0);
        CHECK(normalsUnit(m));
        CHECK(cornerDeviation(m) < 0.05);
        CHECK(flatTriangles(m) == 3072 - 64 * 4 * 2);  // all but the bore
        CHECK(sideNormals(m, 2) == 4);
        CHECK(splitPositions(m) == 268);
        CHECK(frontInterior(m) == 448);
    }

    SUBCASE("icosphere_flat: 1280 triangles, three vertices of their own each, face normals") {
        Sample m("icosphere_flat.glb");
        CHECK(m.triangles() == 1280);
        CHECK(m.pos.count == 3840);
        CHECK(m.positions == 642);
        REQUIRE(m.prim.contains("indices"));
        std::vector<int> uses(m.pos.count, 0);
        for (uint32_t v : m.tri) ++uses[v];
        CHECK(std::count(uses.begin(), uses.end(), 1) == 3840);
        CHECK(m.closedOriented());
        CHECK(m.euler() == 2);
        CHECK(volume(m) > 0);
        CHECK(normalsUnit(m));
        CHECK(flatTriangles(m) == 1280);
        CHECK(cornerDeviation(m) < 1e-6);  // every triangle's NORMALs are its face normal
        CHECK(splitPositions(m) == 642);   // every edge is a normal seam
        for (size_t v = 0; v < m.pos.count; ++v) CHECK(len(m.p(v)) == doctest::Approx(1.0).epsilon(1e-6));
        CHECK(m.prim["attributes"].contains("TEXCOORD_0"));
        // A material without textures.
        CHECK_FALSE(m.g.doc.contains("textures"));
        CHECK_FALSE(m.g.doc.contains("images"));
        CHECK(m.material.dump().find("Texture") == std::string::npos);
    }

    SUBCASE("bevel_cube_unwelded: non-indexed, per-triangle tangents, normal map") {
        Sample m("bevel_cube_unwelded.glb");
        CHECK_FALSE(m.prim.contains("indices"));
        CHECK(m.triangles() == 1196);
        CHECK(m.pos.count == 3 * m.triangles());
        CHECK(m.positions == 600);
        CHECK(m.closedOriented());
        CHECK(m.euler() == 2);
        CHECK(volume(m) > 0);
        CHECK(normalsUnit(m));
        CHECK(flatTriangles(m) == 1196);
        CHECK(cornerDeviation(m) < 1e-6);
        std::set<std::string> normals;
        for (size_t v = 0; v < m.nrm.count; ++v) normals.insert(m.nrm.element(v));
        CHECK(normals.size() == 6 + 12 + 8);  // faces, chamfers, corners
        CHECK(splitPositions(m) == 216);      // the 36 border positions of each face
        REQUIRE(m.prim["attributes"].contains("TEXCOORD_0"));
        REQUIRE(m.prim["attributes"].contains("TANGENT"));
        AccessorData uv = m.g.accessor(m.prim["attributes"]["TEXCOORD_0"]);
        AccessorData tan = m.g.accessor(m.prim["attributes"]["TANGENT"]);
        REQUIRE(tan.type == "VEC4");
        REQUIRE(tan.count == m.pos.count);
        for (size_t v = 0; v < tan.count; ++v) {
            V3 t = {tan.floatAt(v, 0), tan.floatAt(v, 1), tan.floatAt(v, 2)};
            CHECK(std::fabs(tan.floatAt(v, 3)) == 1.0f);
            CHECK(len(t) == doctest::Approx(1.0).epsilon(1e-6));
            CHECK(std::fabs(dot(t, m.n(v))) < 1e-6);
        }
        // Corners at one position with the same NORMAL and TEXCOORD_0 carry different TANGENTs
        // (computed per triangle), all within a degree of each other.
        std::map<std::string, std::vector<size_t>> at_position;
        for (size_t v = 0; v < m.pos.count; ++v) at_position[m.pos.element(v)].push_back(v);
        size_t differing = 0;
        double worst = 0;
        for (const auto& [p, vs] : at_position)
            for (size_t i : vs)
                for (size_t j : vs)
                    if (i < j && m.nrm.element(i) == m.nrm.element(j) && uv.element(i) == uv.element(j) && tan.element(i) != tan.element(j)) {
                        ++differing;
                        V3 ti = {tan.floatAt(i, 0), tan.floatAt(i, 1), tan.floatAt(i, 2)}, tj = {tan.floatAt(j, 0), tan.floatAt(j, 1), tan.floatAt(j, 2)};
                        worst = std::max(worst, len(sub(ti, tj)));
                    }
        CHECK(differing > 1000);
        CHECK(worst > 0.001);
        CHECK(worst < 0.0175);  // 1 degree
        REQUIRE(m.material.contains("normalTexture"));
        CHECK(isPng(m, m.material["normalTexture"]));
    }
}

// ---------------------------------------------------------------------------------------------
// The pipeline on the samples
// ---------------------------------------------------------------------------------------------

TEST_CASE("pipeline: every sample with the default options") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::vector<std::string> outputs;
    for (const char* s : kSampleFiles) {
        INFO(std::string(s));
        std::string out = tmp / (fs::path(s).stem().string() + ".out" + ext(s));
        Checked c = processAndCheck(sample(s), out, "-o " + quote(out) + " -q");
        checkLevels(c.chains, [](size_t t0) { return geometric(t0, 3, 0.5); });
        outputs.push_back(out);
    }
    checkValid(outputs);
}

// The generated hard-surface meshes (samples/make_samples.cpp): game and CAD exports whose
// every hard edge splits the vertices, where a position-welded simplifier that treats every
// attribute difference as a seam does nothing.
TEST_CASE("pipeline: hard-surface samples simplify, keep their outlines and stay closed") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::vector<std::string> outputs;
    std::map<std::string, Checked> checked;
    for (const char* s : kHardSurfaceSamples) {
        INFO(std::string(s));
        std::string out = tmp / (fs::path(s).stem().string() + ".out.glb");
        checked[s] = processAndCheck(sample(s), out, "-o " + quote(out) + " -q --levels 4");
        REQUIRE(checked[s].chains.size() == 1);
        outputs.push_back(out);
    }
    checkValid(outputs);
    // Flat shading (a normal per face) and per-corner tangents are not seams: half the triangles
    // go at the first level.
    for (const char* s : {"icosphere_flat.glb", "bevel_cube_unwelded.glb"}) {
        INFO(s);
        const NodeLods& ch = checked[s].chains[0];
        REQUIRE(ch.triangles.size() >= 2);
        CHECK(ch.triangles[1] * 2 <= ch.triangles[0]);
    }
    // The panel's semicircular cutout (radius 0.35 around the origin, in the edge y = 0 of the
    // 2 x 1 panel) keeps its outline at 25 %: every original cutout vertex is within 1 % of the
    // diagonal of the level's border, and every level border edge on the cutout is within 1 % of
    // the circle.
    {
        Gltf out(tmp / "panel_cutout.out.glb");
        const NodeLods& ch = checked["panel_cutout.glb"].chains[0];
        REQUIRE(ch.meshes.size() >= 3);
        const double r = 0.35, limit = 0.01 * std::sqrt(5.0);
        Gltf in(sample("panel_cutout.glb"));
        auto border = [](const Gltf& g, size_t mesh) {
            const Json& prim = g.doc["meshes"][mesh]["primitives"][0];
            std::vector<uint32_t> tri = g.triangles(prim);
            AccessorData pos = g.accessor(prim["attributes"]["POSITION"]);
            auto p = [&](uint32_t i) {
                float v[3];
                memcpy(v, pos.bytes.data() + size_t(i) * pos.elem_size, 12);
                return std::array<double, 3>{v[0], v[1], v[2]};
            };
            std::map<std::pair<std::string, std::string>, std::pair<std::array<double, 3>, std::array<double, 3>>> edges;
            std::map<std::pair<std::string, std::string>, int> count;
            for (size_t t = 0; t + 2 < tri.size(); t += 3)
                for (int c = 0; c < 3; ++c) {
                    uint32_t a = tri[t + c], b = tri[t + (c + 1) % 3];
                    std::string ka = pos.element(a), kb = pos.element(b);
                    auto key = ka < kb ? std::make_pair(ka, kb) : std::make_pair(kb, ka);
                    ++count[key];
                    edges[key] = {p(a), p(b)};
                }
            std::vector<std::pair<std::array<double, 3>, std::array<double, 3>>> out_edges;
            for (const auto& [k, n] : count)
                if (n == 1) out_edges.push_back(edges[k]);
            return out_edges;
        };
        auto on_cutout = [&](const std::array<double, 3>& q) { return std::fabs(std::hypot(q[0], q[1]) - r) < 1e-4; };
        auto segment_distance = [](const std::array<double, 3>& q, const std::array<double, 3>& a, const std::array<double, 3>& b) {
            double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, aq[3] = {q[0] - a[0], q[1] - a[1], q[2] - a[2]};
            double len2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
            double t = len2 > 0 ? std::max(0.0, std::min(1.0, (aq[0] * ab[0] + aq[1] * ab[1] + aq[2] * ab[2]) / len2)) : 0.0;
            double d[3] = {aq[0] - t * ab[0], aq[1] - t * ab[1], aq[2] - t * ab[2]};
            return std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
        };
        auto original = border(in, 0), level = border(out, ch.meshes[2]);
        INFO("LOD2: " << ch.triangles[2] << " of " << ch.triangles[0] << " triangles");
        CHECK(double(ch.triangles[2]) <= 0.26 * double(ch.triangles[0]));
        size_t cutout_vertices = 0;
        double worst_vertex = 0, worst_edge = 0;
        for (const auto& e : original)
            for (const auto& q : {e.first, e.second}) {
                if (!on_cutout(q)) continue;
                ++cutout_vertices;
                double best = INFINITY;
                for (const auto& f : level) best = std::min(best, segment_distance(q, f.first, f.second));
                worst_vertex = std::max(worst_vertex, best);
            }
        for (const auto& f : level) {
            if (!on_cutout(f.first) || !on_cutout(f.second)) continue;
            std::array<double, 3> m = {(f.first[0] + f.second[0]) / 2, (f.first[1] + f.second[1]) / 2, 0};
            worst_edge = std::max(worst_edge, r - std::hypot(m[0], m[1]));
        }
        CHECK(cutout_vertices >= 2 * 49);  // each cutout vertex is on two border edges
        CHECK_MESSAGE(worst_vertex <= limit, "an original cutout vertex is " << worst_vertex << " from the level's border");
        CHECK_MESSAGE(worst_edge <= limit, "a level border edge on the cutout cuts " << worst_edge << " into it");
    }
}

TEST_CASE("pipeline: default output name is <input>.lod.glb beside the input") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string in = tmp / "uv_sphere.glb";
    fs::copy_file(sample("uv_sphere.glb"), in);
    Run r = runOn(in, "-q");
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(listDir(tmp.path) == std::set<std::string>{"uv_sphere.glb", "uv_sphere.lod.glb"});
    CHECK(Gltf(tmp / "uv_sphere.lod.glb").glb);
}

TEST_CASE("pipeline: -o picks the format (.glb -> .gltf and .gltf -> .glb)") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string a = tmp / "sphere.gltf", b = tmp / "plane.glb";
    processAndCheck(sample("uv_sphere.glb"), a, "-o " + quote(a) + " -q", false);
    processAndCheck(sample("two_materials.gltf"), b, "-o " + quote(b) + " -q", false);
    CHECK_FALSE(Gltf(a).glb);
    CHECK(Gltf(b).glb);
    checkValid({a, b});
}

TEST_CASE("pipeline: level options") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::vector<std::string> outputs;
    int n = 0;
    auto run = [&](const char* s, const std::string& options, const std::function<std::vector<double>(size_t)>& targets) {
        INFO(std::string(s) << " " << options);
        std::string out = tmp / ("levels" + std::to_string(n++) + ext(s));
        // The cliff rule would end levels above their targets; this case checks the targets.
        Checked c = processAndCheck(sample(s), out, "-o " + quote(out) + " -q --max-error-ratio 0 " + options);
        checkLevels(c.chains, targets);
        outputs.push_back(out);
    };
    // The sphere's poles are seam junctions (one wedge per pole face) and stay; its targets stay at
    // 200 and above, the plane's go down to 144.
    for (const char* s : {"uv_sphere.glb", "two_materials.gltf"}) {
        bool plane = std::string(s) == "two_materials.gltf";
        if (plane) run(s, "--levels 5 --ratio 0.5", [](size_t t0) { return geometric(t0, 5, 0.5); });
        run(s, "--levels 2 --ratio 0.3", [](size_t t0) { return geometric(t0, 2, 0.3); });
        if (plane) run(s, "--levels 10 --ratio 0.5 --min-triangles 100", [](size_t t0) { return geometric(t0, 10, 0.5, 100); });
        else run(s, "--levels 10 --ratio 0.5 --min-triangles 200", [](size_t t0) { return geometric(t0, 10, 0.5, 200); });
        run(s, "--ratios 0.5,0.25,0.1", [](size_t t0) { return std::vector<double>{0.5 * t0, 0.25 * t0, 0.1 * t0}; });
        // A level that is not below the mesh's own count is skipped.
        run(s, "--triangles 100000,2000,500", [](size_t) { return std::vector<double>{2000, 500}; });
    }
    checkValid(outputs);
}

TEST_CASE("pipeline: --max-error keeps every level within it and ends the chain there") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    auto levels = [&](const std::string& options) {
        std::string out = tmp / "me.glb", report = tmp / "me.json";
        Run r = runOn(sample("uv_sphere.glb"), "-q -o " + quote(out) + " --report " + quote(report) + " " + options);
        REQUIRE_MESSAGE(r.code == 0, r.out);
        nlohmann::json j = nlohmann::json::parse(readBytes(report));
        return j["meshes"][0]["levels"];
    };
    nlohmann::json all = levels("--levels 4");
    REQUIRE(all.size() == 4);
    // Errors (relative to the bounding-box diagonal) grow along the chain; cut between 2 and 3.
    double e2 = all[1]["error"].get<double>(), e3 = all[2]["error"].get<double>();
    REQUIRE(e2 < e3);
    double limit = 0.5 * (e2 + e3);
    nlohmann::json cut = levels("--levels 4 --max-error " + std::to_string(limit));
    // The first two levels are as before; the simplifier then stops where the next collapse would
    // exceed the cap, which may make one more level between the second and the third.
    REQUIRE(cut.size() >= 2);
    CHECK(cut.size() <= 3);
    for (size_t k = 0; k < 2; ++k) CHECK(cut[k]["triangles"] == all[k]["triangles"]);
    if (cut.size() == 3) {
        CHECK(cut[2]["triangles"].get<int>() < all[1]["triangles"].get<int>());
        CHECK(cut[2]["triangles"].get<int>() > all[2]["triangles"].get<int>());
    }
    for (const auto& l : cut) CHECK(l["error"].get<double>() <= limit);
    // --max-error 0 lifts the default cap of 5 %.
    CHECK(levels("--levels 4 --max-error 0").size() == 4);
}

TEST_CASE("pipeline: extras.lod_errors and the report's coverage and distance_fov60 per level") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string out = tmp / "me.glb", report = tmp / "me.json";
    // Not the defaults (1 px of 1080), so that both reach the values.
    Run r = runOn(sample("uv_sphere.glb"), "-q -o " + quote(out) + " --report " + quote(report) +
                                              " --levels 3 --pixel-error 2 --viewport-height 720");
    REQUIRE_MESSAGE(r.code == 0, r.out);
    Json levels = Json::parse(readBytes(report))["meshes"][0]["levels"];
    REQUIRE(levels.size() == 3);
    Gltf g(out);
    const Json* lod0 = nullptr;
    for (const Json& n : g.doc["nodes"])
        if (n.contains("extensions") && n["extensions"].contains("MSFT_lod")) lod0 = &n;
    REQUIRE(lod0);
    const Json& errs = (*lod0)["extras"]["lod_errors"];
    const Json& cov = (*lod0)["extras"]["MSFT_screencoverage"];
    REQUIRE(errs.size() == 4);
    // The sphere's mesh spans [-1, 1]^3: the bounding sphere's radius is half the box diagonal.
    const double diagonal = 2.0 * std::sqrt(3.0), radius = diagonal / 2, fraction = 2.0 / 720.0;
    const double tan30 = std::tan(30.0 * 3.14159265358979323846 / 180.0);
    double running = 0;
    size_t unclamped = 0;
    for (size_t k = 0; k < 3; ++k) {
        INFO("LOD" << k + 1);
        const Json& l = levels[k];
        // error_abs: the measured error (relative to the diagonal in "error"), made nondecreasing.
        running = std::max(running, l["error"].get<double>() * diagonal);
        double e = l["error_abs"].get<double>();
        CHECK(e > 0);
        CHECK(e == doctest::Approx(running).epsilon(1e-4));
        CHECK(errs[k + 1].get<double>() == doctest::Approx(e).epsilon(1e-5));
        CHECK(l["coverage"].get<double>() == cov[k].get<double>());
        // From distance_fov60 on, the error spans at most 2 px of 720 at 60 degrees.
        double d = l["distance_fov60"].get<double>();
        CHECK(e / (2.0 * d * tan30) == doctest::Approx(fraction).epsilon(1e-6));
        // Unity's reading of the coverage (the sphere's diameter as a fraction of the viewport
        // height, r / (d tan(fov/2))) gives the same distance where it is not clamped to 1.
        double c = cov[k].get<double>();
        if (c < 1.0 && (k == 0 || c < 0.9 * cov[k - 1].get<double>())) {
            ++unclamped;
            CHECK(radius / (c * tan30) == doctest::Approx(d).epsilon(1e-3));
        }
    }
    CHECK(unclamped >= 1);
}

TEST_CASE("pipeline: skins, morph targets and their animations on every LOD") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string skin_out = tmp / "skin.glb", morph_out = tmp / "morph.glb";
    Checked skin = processAndCheck(sample("skinned_cylinder.glb"), skin_out, "-o " + quote(skin_out) + " -q --levels 3");
    Checked morph = processAndCheck(sample("morph_shape.glb"), morph_out, "-o " + quote(morph_out) + " -q --levels 3");
    Gltf s(skin_out), m(morph_out);
    REQUIRE(skin.chains.size() == 1);
    REQUIRE(skin.chains[0].nodes.size() == 4);
    for (size_t node : skin.chains[0].nodes) {
        CHECK(s.doc["nodes"][node].value("skin", -1) == 0);
        const Json& prim = s.doc["meshes"][s.doc["nodes"][node]["mesh"].get<size_t>()]["primitives"][0];
        CHECK(prim["attributes"].contains("JOINTS_0"));
        CHECK(prim["attributes"].contains("WEIGHTS_0"));
    }
    CHECK(s.doc["skins"].size() == 1);
    CHECK(s.doc["animations"][0]["channels"].size() == 2);

    REQUIRE(morph.chains.size() == 1);
    REQUIRE(morph.chains[0].nodes.size() == 4);
    std::set<size_t> animated;
    for (const Json& c : m.doc["animations"][0]["channels"])
        if (c["target"]["path"] == "weights") {
            CHECK(c["sampler"] == 0);
            animated.insert(c["target"]["node"].get<size_t>());
        }
    for (size_t node : morph.chains[0].nodes) {
        const Json& mesh = m.doc["meshes"][m.doc["nodes"][node]["mesh"].get<size_t>()];
        CHECK(mesh["primitives"][0]["targets"].size() == 2);
        CHECK(mesh["weights"] == Json({0.0, 0.0}));
        CHECK_MESSAGE(animated.count(node), "LOD node " << node << " has no weights channel");
    }
    checkValid({skin_out, morph_out});
}

TEST_CASE("pipeline: no cracks between the two materials at any level") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string out = tmp / "plane.gltf";
    Checked c = processAndCheck(sample("two_materials.gltf"), out, "-o " + quote(out) + " -q --levels 6 --ratio 0.5");
    checkLevels(c.chains, [](size_t t0) { return geometric(t0, 6, 0.5); });
    // Make sure the check had something to check: the primitives share positions at every level.
    Gltf g(out);
    for (size_t k = 1; k < c.chains.at(0).meshes.size(); ++k) {
        const Json& prims = g.doc["meshes"][c.chains[0].meshes[k]]["primitives"];
        std::set<std::string> a, b, both;
        for (int p = 0; p < 2; ++p) {
            AccessorData pos = g.accessor(prims[p]["attributes"]["POSITION"]);
            for (uint32_t i : g.triangles(prims[p])) (p ? b : a).insert(pos.element(i));
        }
        std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::inserter(both, both.end()));
        CHECK(both.size() >= 2);
    }
}

namespace {

// Runs `in` with --jobs 1, --jobs 4 and --jobs 4 again (side by side: the runs are independent,
// and a shared machine only adds to what --jobs 4 must not depend on), each into a folder of its
// own under tmp; the three must write the same bytes (a .gltf output: its .bin too).
void checkSameBytesForJobs(const std::string& in, const TempDir& tmp, int& n) {
    INFO(in);
    std::vector<fs::path> dirs;
    std::vector<std::future<Run>> runs;
    for (const char* jobs : {"1", "4", "4"}) {
        fs::path dir = tmp.path / std::to_string(n++);
        fs::create_directory(dir);
        std::string args = "-o " + quote((dir / ("out" + ext(in))).string()) + " -q --levels 3 --jobs " + jobs;
        dirs.push_back(dir);
        runs.push_back(std::async(std::launch::async, [in, args] { return runOn(in, args); }));
    }
    std::vector<std::string> bytes;
    for (size_t k = 0; k < runs.size(); ++k) {
        Run r = runs[k].get();
        INFO(r.out);
        REQUIRE(r.code == 0);
        std::string all;
        for (const std::string& f : listDir(dirs[k])) all += f + "\n" + readBytes(dirs[k] / f);
        bytes.push_back(all);
    }
    CHECK_MESSAGE(bytes[0] == bytes[1], "--jobs 1 and --jobs 4 differ");
    CHECK_MESSAGE(bytes[1] == bytes[2], "two runs with --jobs 4 differ");
}

}  // namespace

TEST_CASE("pipeline: the output is byte-identical for --jobs 1 and --jobs 4 and across runs") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    int n = 0;
    for (const char* s : kSampleFiles) checkSameBytesForJobs(sample(s), tmp, n);
    for (const char* s : kHardSurfaceSamples) checkSameBytesForJobs(sample(s), tmp, n);
}

// The same on the corpus model with the most meshes (59): a case of the suite "corpus" (its ctest
// entry fails without the corpus), out of the fast entry, where it took 9 of its 150 s of CPU.
TEST_CASE("pipeline: the output is byte-identical for --jobs 1 and --jobs 4 and across runs on BrainStem (59 meshes)" *
          doctest::test_suite("corpus")) {
    std::string brainstem = kModels + "/gltf/BrainStem/glTF-Binary/BrainStem.glb";
    if (!corpusPresent(brainstem)) return;
    TempDir tmp;
    int n = 0;
    checkSameBytesForJobs(brainstem, tmp, n);
}

TEST_CASE("pipeline: --share-vertices keeps LOD0's vertex accessors and makes a smaller file") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string plain = tmp / "plain.glb", shared = tmp / "shared.glb";
    processAndCheck(sample("uv_sphere.glb"), plain, "-o " + quote(plain) + " -q --levels 3");
    Checked c = processAndCheck(sample("uv_sphere.glb"), shared, "-o " + quote(shared) + " -q --levels 3 --share-vertices");
    CHECK(fs::file_size(shared) < fs::file_size(plain));
    Gltf g(shared);
    REQUIRE(c.chains.size() == 1);
    const Json& lod0 = g.doc["meshes"][c.chains[0].meshes[0]]["primitives"][0];
    for (size_t k = 1; k < c.chains[0].meshes.size(); ++k) {
        const Json& p = g.doc["meshes"][c.chains[0].meshes[k]]["primitives"][0];
        CHECK(p["attributes"] == lod0["attributes"]);
        CHECK(p["indices"] != lod0["indices"]);
    }
    checkLevels(c.chains, [](size_t t0) { return geometric(t0, 3, 0.5); });
    checkValid({shared});
}

// ---------------------------------------------------------------------------------------------
// Exit codes and failure hygiene
// ---------------------------------------------------------------------------------------------

TEST_CASE("pipeline: exit codes, input never changed, no partial output") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string sphere = tmp / "sphere.glb";
    fs::copy_file(sample("uv_sphere.glb"), sphere);
    std::string out = tmp / "out.glb";

    // Each failing run must leave the folder as it was: no output, no temporary file.
    auto expectFailure = [&](const std::string& input, const std::string& args, int code, const char* what) {
        std::set<std::string> before = listDir(tmp.path);
        Run r = runOn(input, args);
        INFO(std::string(what) << ": gltf-lod " << input << " " << args << "\n" << r.out);
        CHECK(r.code == code);
        CHECK(listDir(tmp.path) == before);
        return r;
    };

    SUBCASE("usage errors exit 1") {
        expectFailure(sphere, "-o " + quote(out) + " --no-such-option", 1, "unknown option");
        expectFailure(sphere, "-o " + quote(out) + " --levels", 1, "missing value");
        expectFailure(sphere, "-o " + quote(out) + " --levels many", 1, "bad number");
        expectFailure(sphere, "-o " + quote(out) + " --ratio", 1, "missing value");
    }
    SUBCASE("bad input exits 2") {
        std::string bytes = readBytes(sphere);
        std::string truncated = tmp / "truncated.glb", garbage = tmp / "garbage.glb", empty = tmp / "empty.glb";
        writeBytes(truncated, bytes.substr(0, bytes.size() / 2));
        std::string junk;
        for (int i = 0; i < 4096; ++i) junk.push_back(char((i * 2654435761u) >> 13));
        writeBytes(garbage, junk);
        writeBytes(empty, "");
        expectFailure(truncated, "-o " + quote(out), 2, "truncated GLB");
        expectFailure(garbage, "-o " + quote(out), 2, "garbage");
        expectFailure(empty, "-o " + quote(out), 2, "empty file");
        expectFailure(tmp / "no_such_file.glb", "-o " + quote(out), 2, "missing input");
    }
    SUBCASE("an index out of range exits 2 and names the accessor") {
        fs::copy_file(sample("two_materials.gltf"), tmp / "bad.gltf");
        fs::copy_file(sample("two_materials.bin"), tmp / "two_materials.bin");
        Gltf g(tmp / "bad.gltf");
        size_t acc = g.doc["meshes"][0]["primitives"][1]["indices"];
        const Json& a = g.doc["accessors"][acc];
        REQUIRE(a["componentType"] == 5125);
        const Json& v = g.doc["bufferViews"][a["bufferView"].get<size_t>()];
        size_t at = v.value("byteOffset", size_t(0)) + a.value("byteOffset", size_t(0)) + 4 * 7;
        uint32_t vertex_count = g.doc["accessors"][g.doc["meshes"][0]["primitives"][1]["attributes"]["POSITION"].get<size_t>()]["count"];
        std::string bin = g.buffers[0];
        memcpy(&bin[at], &vertex_count, 4);
        writeBytes(tmp / "two_materials.bin", bin);
        Run r = expectFailure(tmp / "bad.gltf", "-o " + quote(tmp / "bad.lod.gltf"), 2, "index out of range");
        CHECK(r.out.find("bad.gltf") != std::string::npos);
        bool names_accessor = r.out.find("accessors[" + std::to_string(acc) + "]") != std::string::npos ||
                              r.out.find("accessor[" + std::to_string(acc) + "]") != std::string::npos;
        CHECK_MESSAGE(names_accessor, "the message should name accessor[" << acc << "]");
    }
    SUBCASE("a required extension the tool does not know exits 3 and names it") {
        Json doc = Json::parse(readBytes(sample("two_materials.gltf")));
        doc["extensionsUsed"] = {"EXT_gltflod_test_unknown"};
        doc["extensionsRequired"] = {"EXT_gltflod_test_unknown"};
        writeBytes(tmp / "required.gltf", doc.dump());
        fs::copy_file(sample("two_materials.bin"), tmp / "two_materials.bin");
        Run r = expectFailure(tmp / "required.gltf", "-o " + quote(tmp / "required.lod.gltf"), 3, "unknown required extension");
        CHECK(r.out.find("EXT_gltflod_test_unknown") != std::string::npos);
    }
    SUBCASE("an output path equal to the input is refused") {
        std::string before = readBytes(sphere);
        Run r = runOn(sphere, "-o " + quote(sphere));
        INFO(r.out);
        CHECK(r.code != 0);
        CHECK(readBytes(sphere) == before);
        std::string dotted = (tmp.path / "." / "sphere.glb").string();
        r = runOn(sphere, "-o " + quote(dotted));
        CHECK(r.code != 0);
        CHECK(readBytes(sphere) == before);
        CHECK(listDir(tmp.path) == std::set<std::string>{"sphere.glb"});
    }
    SUBCASE("an output that cannot be written exits 4") {
        expectFailure(sphere, "-o " + quote(tmp / "no_such_dir/out.glb"), 4, "missing output folder");
    }
}

// readDocument validates every reference the tool follows (the trust boundary): a defect is exit
// 2 with "file: object: message", never a crash or a raw JSON exception, with or without the
// compression steps that follow nodes, skins and animations.
TEST_CASE("pipeline: malformed references exit 2 and name the file and the object") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    fs::copy_file(sample("two_materials.bin"), tmp / "two_materials.bin");
    const Json good = Json::parse(readBytes(sample("two_materials.gltf")));
    struct Case {
        const char* what;
        std::function<void(Json&)> spoil;
        const char* object;  // what the message must name
    };
    // A second node showing the mesh, in the scene.
    auto extraNode = [](Json& d, Json node) {
        d["nodes"].push_back(std::move(node));
        d["scenes"][0]["nodes"].push_back(d["nodes"].size() - 1);
    };
    const std::vector<Case> cases = {
        {"MSFT_lod without ids (was SIGSEGV with --quantize)",
         [&](Json& d) { extraNode(d, {{"mesh", 0}, {"extensions", {{"MSFT_lod", Json::object()}}}}); }, "nodes[1].extensions.MSFT_lod"},
        {"MSFT_lod ids not integers", [&](Json& d) { extraNode(d, {{"mesh", 0}, {"extensions", {{"MSFT_lod", {{"ids", {"x"}}}}}}}); },
         "nodes[1].extensions.MSFT_lod.ids[0]"},
        {"a skin that is a string (was a raw json.exception with --quantize)",
         [&](Json& d) { extraNode(d, {{"mesh", 0}, {"skin", "zero"}}); }, "nodes[1].skin"},
        {"a skin out of range", [&](Json& d) { d["nodes"][0]["skin"] = 3; }, "nodes[0].skin"},
        {"children not an array", [&](Json& d) { d["nodes"][0]["children"] = 1; }, "nodes[0].children"},
        {"a mesh out of range", [&](Json& d) { d["nodes"][0]["mesh"] = 7; }, "nodes[0].mesh"},
        {"an attribute that is not an index", [&](Json& d) { d["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = "n"; },
         "meshes[0].primitives[0].attributes.NORMAL"},
        {"indices out of range", [&](Json& d) { d["meshes"][0]["primitives"][1]["indices"] = 99; }, "meshes[0].primitives[1].indices"},
        {"a joint out of range", [&](Json& d) { d["skins"] = Json::array({{{"joints", {0, 5}}}}); }, "skins[0].joints[1]"},
        {"an animation channel on a missing sampler",
         [&](Json& d) {
             d["animations"] = Json::array({{{"samplers", Json::array()}, {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "scale"}}}}}}}});
         },
         "animations[0].channels[0].sampler"},
        {"an accessor whose data runs past its bufferView", [&](Json& d) { d["accessors"][0]["count"] = 1000000; }, "accessors[0]"},
    };
    for (const Case& c : cases)
        for (const char* args : {"-q", "--quantize -q", "--meshopt --quantize -q", "--draco -q"}) {
            INFO(c.what << " with " << args);
            Json doc = good;
            c.spoil(doc);
            writeBytes(tmp / "bad.gltf", doc.dump());
            std::string out = tmp / "bad.lod.glb";
            Run r = runOn(tmp / "bad.gltf", std::string(args) + " -o " + quote(out));
            INFO(r.out);
            CHECK(r.code == 2);
            CHECK(r.out.find(std::string("bad.gltf: ") + c.object + ":") != std::string::npos);
            CHECK(r.out.find("json.exception") == std::string::npos);
            CHECK_FALSE(fs::exists(out));
        }
}

// ---------------------------------------------------------------------------------------------
// The real-model corpus (../shared/models)
// ---------------------------------------------------------------------------------------------

// Fails under GLTFLOD_REQUIRE_CORPUS when the corpus is absent, also for the corpus cases that
// cannot say so themselves (the core's: test_metrics.cpp, test_properties.cpp).
TEST_CASE("corpus: ../shared/models is present" * doctest::test_suite("corpus")) {
    if (corpusPresent()) CHECK_FALSE(corpusModels().empty());
}

// Every .glb and .gltf of the corpus (gzip-compressed .glb.gz files are refused by gltf-lod).
namespace {

// The cliff rule in a report: no level's error_ratio (to the previous level's error) above
// `ratio`, and the ratio is what the errors say. After a level with no measurable error (gltflod::kFreeLevelError) the
// next is capped as a first level is, at 1 % of the diagonal (the level error bounds it).
void checkCliffRule(const Json& report, double ratio) {
    for (const Json& m : report["meshes"]) {
        const Json& levels = m["levels"];
        for (size_t k = 1; k < levels.size(); ++k) {
            INFO("mesh " << m["mesh"] << " \"" << m["name"].get<std::string>() << "\" LOD" << k + 1);
            double e = levels[k]["error"].get<double>(), prev = levels[k - 1]["error"].get<double>();
            double r = levels[k]["error_ratio"].get<double>();
            if (prev <= gltflod::kFreeLevelError) {
                CHECK(e <= 0.01 * 1.001);  // the cap applies to the measured level error
                continue;
            }
            CHECK(r <= ratio * 1.001);
            CHECK(r == doctest::Approx(e / prev).epsilon(1e-4));
        }
    }
}

}  // namespace

TEST_CASE("pipeline: the cliff rule: no level's error above 3x the previous one's, and the report says where it held a level") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    // The spur gear's teeth go at once: without the rule its fourth level is 12x the third.
    std::string out = tmp / "gear.glb", report = tmp / "gear.json";
    REQUIRE(runOn(sample("spur_gear.glb"), "-q --levels 4 --max-error-ratio 0 -o " + quote(out) + " --report " + quote(report)).code == 0);
    Json free = Json::parse(readBytes(report))["meshes"][0]["levels"];
    double worst = 0;
    for (size_t k = 1; k < free.size(); ++k) worst = std::max(worst, free[k]["error_ratio"].get<double>());
    MESSAGE("spur gear without the rule: worst step " << worst << "x over " << free.size() << " levels");
    REQUIRE(worst > 3.0);
    Run r = runOn(sample("spur_gear.glb"), "--levels 4 -o " + quote(out) + " --report " + quote(report));
    REQUIRE(r.code == 0);
    Json j = Json::parse(readBytes(report));
    checkCliffRule(j, 3.0);
    const Json& m = j["meshes"][0];
    bool held = false;
    for (const Json& l : m["levels"]) held |= l["ratio_capped"].get<bool>();
    // Either a level ended above its target, or the chain ended with the rule as its reason.
    CHECK((held || m.value("short_reason", "") == "error_ratio"));
    if (m.value("short_reason", "") == "error_ratio") CHECK(r.out.find("--max-error-ratio") != std::string::npos);
    // Every sample, with the default rule.
    for (const std::string& name : sampleFiles()) {
        INFO(name);
        std::string o = tmp / ("s" + ext(name)), rep = tmp / "s.json";
        REQUIRE(runOn(sample(name.c_str()), "-q --levels 5 -o " + quote(o) + " --report " + quote(rep)).code == 0);
        checkCliffRule(Json::parse(readBytes(rep)), 3.0);
    }
}

// A level the cliff rule takes from an earlier state of the run (the state at its target measured
// over the cap) used to end the chain: the run had gone past it, so every later level was over its
// cap too. The run now goes on from that level. On the finned part at the defaults the first lossy
// level is such a level (the lossless minimum comes first, then the fins' cylinder loses sides);
// a level after it must have fewer triangles, within the rule (checkCliffRule).
TEST_CASE("pipeline: a level the cliff rule held above its target does not end the chain") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string out = tmp / "fins.glb", report = tmp / "fins.json";
    REQUIRE(runOn(sample("finned_part.glb"), "-q --levels 4 -o " + quote(out) + " --report " + quote(report)).code == 0);
    Json j = Json::parse(readBytes(report));
    checkCliffRule(j, 3.0);
    const Json& levels = j["meshes"][0]["levels"];
    size_t held = SIZE_MAX;
    for (size_t k = 0; k < levels.size() && held == SIZE_MAX; ++k)
        if (levels[k]["ratio_capped"].get<bool>() && levels[k]["triangles"].get<uint32_t>() > levels[k]["target"].get<uint32_t>()) held = k;
    INFO(levels.dump());
    REQUIRE(held != SIZE_MAX);
    REQUIRE(held + 1 < levels.size());
    CHECK(levels[held + 1]["triangles"].get<uint32_t>() < levels[held]["triangles"].get<uint32_t>());
    CHECK(levels[held + 1]["error"].get<double>() > levels[held]["error"].get<double>());
}

TEST_CASE("pipeline: every model in ../shared/models" * doctest::test_suite("corpus")) {
    std::vector<std::string> models = corpusModels();
    if (models.empty()) return;
    TempDir tmp;
    std::vector<std::string> ins, outs;
    std::vector<std::pair<size_t, std::string>> emitted;  // (model, an --emit nodes/files, --existing-lods or second-run output)
    int n = 0;
    for (const std::string& model : models) {
        INFO(model);
        fs::path dir = tmp.path / std::to_string(n++);
        fs::create_directory(dir);
        std::string out = (dir / ("out" + ext(model))).string();
        std::string report = (dir / "report.json").string();
        Checked c = processAndCheck(model, out, "-o " + quote(out) + " -q --jobs 2 --report " + quote(report));
        // A run over the output (stem, extra options) that must write the same chains, with as many
        // nodes and meshes as the first output.
        auto rerun = [&](const char* stem, const std::string& options) {
            std::string path = (dir / (stem + ext(model))).string();
            Run r = runOn(out, "-o " + quote(path) + " -q --jobs 2" + options);
            INFO(r.out);
            REQUIRE(r.code == 0);
            Gltf first(out), again(path);
            Json first_report = Json::parse(readBytes(report));  // why a mesh has no chain: the same in both
            std::vector<NodeLods> chains = checkLodStructure(*c.reference, again, &first_report);
            REQUIRE(chains.size() == c.chains.size());
            for (size_t k = 0; k < c.chains.size(); ++k) CHECK(chains[k].triangles == c.chains[k].triangles);
            CHECK(again.arr("nodes").size() == first.arr("nodes").size());
            CHECK(again.arr("meshes").size() == first.arr("meshes").size());
            emitted.push_back({ins.size(), path});
        };
        // The same run as --emit nodes and --emit files: the same levels, the same checks (on the
        // models of up to kRepeatedRunTriangles; the bigger ones add simplification time only).
        if (declaredTriangles(model) <= kRepeatedRunTriangles) {
            std::string nodes_out = (dir / ("nodes" + ext(model))).string();
            Checked cn = processAndCheck(model, nodes_out, "-o " + quote(nodes_out) + " -q --jobs 2 --emit nodes");
            REQUIRE(cn.chains.size() == c.chains.size());
            for (size_t k = 0; k < c.chains.size(); ++k) CHECK(cn.chains[k].triangles == c.chains[k].triangles);
            emitted.push_back({ins.size(), nodes_out});
            std::string files_out = (dir / ("files" + ext(model))).string();
            Run rf = runOn(model, "-o " + quote(files_out) + " -q --jobs 2 --emit files");
            INFO(rf.out);
            REQUIRE(rf.code == 0);
            // The default --levels (3) for every mesh: three level files when a node draws a mesh.
            size_t asked = 0;
            for (const Json& node : c.reference->arr("nodes")) asked = node.contains("mesh") ? 3 : asked;
            for (const std::string& f : checkLevelFiles(*c.reference, files_out, c.chains, asked)) emitted.push_back({ins.size(), f});
            // --existing-lods merge on the input (no _LODn groups in the corpus: nothing merges, and
            // the run is the default one) and rebuild on the output (the old chains dropped, the
            // same ones built again from LOD0, in the layout a first run gives): the same checks.
            std::string merged_out = (dir / ("merged" + ext(model))).string();
            Checked cm = processAndCheck(model, merged_out, "-o " + quote(merged_out) + " -q --jobs 2 --existing-lods merge");
            REQUIRE(cm.chains.size() == c.chains.size());
            for (size_t k = 0; k < c.chains.size(); ++k) CHECK(cm.chains[k].triangles == c.chains[k].triangles);
            emitted.push_back({ins.size(), merged_out});
            rerun("rebuilt", " --existing-lods rebuild");
        }
        // A second run over the output (--existing-lods keep, the default) writes the same chains.
        rerun("again", "");
        checkCliffRule(Json::parse(readBytes(report)), 3.0);
        for (const NodeLods& ch : c.chains) {
            INFO("node[" << ch.node << "] triangles per level");
            for (size_t k = 1; k < ch.triangles.size(); ++k) CHECK(ch.triangles[k] < ch.triangles[k - 1]);
            CHECK(ch.triangles.size() <= geometric(ch.triangles[0], 3, 0.5).size() + 1);
            for (size_t k = 1; k < ch.triangles.size(); ++k) {
                double target = double(ch.triangles[0]) * std::pow(0.5, double(k));
                if (ch.triangles[k] > target * 1.01 + 2)
                    MESSAGE(model << " node[" << ch.node << "] LOD" << k << ": " << ch.triangles[k] << " triangles, target " << target << " (topological minimum?)");
                CHECK(double(ch.triangles[k]) <= std::max(target * 1.01 + 2, double(ch.triangles[k - 1])));
            }
        }
        ins.push_back(model);
        outs.push_back(out);
    }
    // The validator: an output has no error the input does not already have (two inputs lack an
    // image file, and a few carry errors of their own, e.g. unnormalized skin weights).
    std::vector<std::string> all = ins;
    all.insert(all.end(), outs.begin(), outs.end());
    std::vector<Validation> v = validate(all);
    for (size_t i = 0; i < v.size() / 2; ++i) checkNoNewErrors(v[i], v[i + ins.size()], outs[i]);
    // The --emit nodes and files outputs: the same rule.
    std::vector<std::string> files;
    for (const auto& e : emitted) files.push_back(e.second);
    std::vector<Validation> ve = validate(files);
    MESSAGE(files.size() << " --emit nodes/files, --existing-lods merge/rebuild and second-run outputs validated");
    for (size_t i = 0; i < ve.size() && v.size() == 2 * ins.size(); ++i) checkNoNewErrors(v[emitted[i].first], ve[i], emitted[i].second);
}

TEST_CASE("pipeline: --emit nodes and --emit files (also with --meshopt) on every sample") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::vector<std::string> outputs;
    for (const char* s : kSampleFiles) {
        INFO(std::string(s));
        std::string stem = fs::path(s).stem().string();
        std::string out = tmp / (stem + ".out" + ext(s));
        Checked c = processAndCheck(sample(s), out, "-o " + quote(out) + " -q");
        std::string nodes_out = tmp / (stem + ".nodes" + ext(s));
        Checked cn = processAndCheck(sample(s), nodes_out, "-o " + quote(nodes_out) + " -q --emit nodes");
        REQUIRE(cn.chains.size() == c.chains.size());
        for (size_t k = 0; k < c.chains.size(); ++k) CHECK(cn.chains[k].triangles == c.chains[k].triangles);
        std::string files_out = tmp / (stem + ".files" + ext(s));
        Run r = runOn(sample(s), "-o " + quote(files_out) + " -q --emit files");
        INFO(r.out);
        REQUIRE(r.code == 0);
        std::vector<std::string> files = checkLevelFiles(*c.reference, files_out, c.chains, 3);
        CHECK(files.size() == 4);  // LOD0 and the three levels of every sample
        outputs.push_back(nodes_out);
        outputs.insert(outputs.end(), files.begin(), files.end());
        std::string meshopt_out = tmp / (stem + ".meshopt" + ext(s));
        std::vector<std::string> mo = checkMeshoptLevelFiles(sample(s), meshopt_out, c, 3, "");
        outputs.insert(outputs.end(), mo.begin(), mo.end());
    }
    checkValid(outputs);
    // A usage error for a mode that does not exist.
    CHECK(runCli(quote(sample("uv_sphere.glb")) + " -o " + quote(tmp / "x.glb") + " --emit lods").code == 1);
    CHECK(runCli(quote(sample("uv_sphere.glb")) + " -o " + quote(tmp / "x.glb") + " --existing-lods drop").code == 1);
}

// --emit files --meshopt on a few corpus models (textures, skins and morphs, instancing, a Draco
// input): the level-file checks on the decoded files; the validator as in the corpus case.
TEST_CASE("pipeline: --emit files --meshopt on corpus models" * doctest::test_suite("corpus")) {
    TempDir tmp;
    std::vector<std::string> ins, files;
    std::vector<size_t> input_of;
    for (const char* m : {"gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf", "gltf/RobotExpressive/RobotExpressive.glb",
                          "gltf/teapots_galore/glTF/teapots_galore.gltf", "gltf/BoomBox/glTF-Draco/BoomBox.gltf"}) {
        const std::string model = kModels + "/" + m;
        if (!corpusPresent(model)) continue;
        INFO(model);
        fs::path dir = tmp.path / std::to_string(ins.size());
        fs::create_directory(dir);
        std::string out = (dir / ("out" + ext(model))).string();
        Checked c = processAndCheck(model, out, "-o " + quote(out) + " -q --jobs 2");
        for (const std::string& f : checkMeshoptLevelFiles(model, (dir / ("meshopt" + ext(model))).string(), c, 3, "--jobs 2")) {
            files.push_back(f);
            input_of.push_back(ins.size());
        }
        ins.push_back(model);
    }
    std::vector<Validation> vi = validate(ins), vf = validate(files);
    for (size_t i = 0; i < vf.size() && vi.size() == ins.size(); ++i) checkNoNewErrors(vi[input_of[i]], vf[i], files[i]);
    MESSAGE(files.size() << " --emit files --meshopt files validated");
}

TEST_CASE("pipeline: a corrupted Draco payload exits 2 and names KHR_draco_mesh_compression" * doctest::test_suite("corpus")) {
    const std::string box = kModels + "/gltf/Box_Draco/glTF-Binary/Box_Draco.glb";
    if (!corpusPresent(box)) return;
    TempDir tmp;
    std::string bytes = readBytes(box);
    REQUIRE(bytes.size() >= 20);
    uint32_t json_len = le32(bytes, 12);
    Json doc = Json::parse(bytes.substr(20, json_len));
    const Json& ext = doc["meshes"][0]["primitives"][0]["extensions"]["KHR_draco_mesh_compression"];
    const Json& view = doc["bufferViews"][ext["bufferView"].get<size_t>()];
    size_t bin_data = 20 + json_len + 8;  // the BIN chunk's data
    size_t at = bin_data + view.value("byteOffset", size_t(0));
    size_t length = view["byteLength"];
    REQUIRE(at + length <= bytes.size());
    struct Case { const char* what; size_t from, to; };
    for (const Case& c : {Case{"header overwritten", 0, 16}, Case{"payload overwritten", length / 4, length}}) {
        INFO(c.what);
        std::string bad = bytes;
        for (size_t i = c.from; i < c.to; ++i) bad[at + i] = char(0xA5 ^ (i * 131));
        std::string input = tmp / "corrupt.glb", out = tmp / "corrupt.lod.glb";
        writeBytes(input, bad);
        Run r = runOn(input, "-o " + quote(out));
        INFO(r.out);
        CHECK(r.code == 2);
        CHECK(r.out.find("corrupt.glb") != std::string::npos);
        CHECK(r.out.find("meshes[0].primitives[0]") != std::string::npos);
        CHECK(r.out.find("KHR_draco_mesh_compression") != std::string::npos);
        CHECK_FALSE(fs::exists(out));
    }
}

// ---------------------------------------------------------------------------------------------
// meshopt-compressed inputs (EXT_meshopt_compression, made with gltfpack)
// ---------------------------------------------------------------------------------------------

namespace {

// gltfpack (Debian package gltfpack) makes the meshopt inputs. Missing: skip, but fail where CI
// requires the external tools (GLTFLOD_REQUIRE_VALIDATOR).
bool gltfpackAvailable() {
    bool ok = runShell("command -v gltfpack").code == 0;
    if (!ok && getenv("GLTFLOD_REQUIRE_VALIDATOR")) FAIL_CHECK("gltfpack is required but not installed");
    if (!ok) MESSAGE("skipping: gltfpack is not installed");
    return ok;
}

}  // namespace

namespace {

// gltfpack -c, -cc and -cf on each input, then gltf-lod on the packed files: decoded, simplified
// and valid.
void checkMeshoptInputs(const std::vector<std::string>& inputs) {
    TempDir tmp;
    std::vector<std::string> outputs;
    for (const std::string& input : inputs) {
        for (const char* mode : {"-c", "-cc", "-cf"}) {
            std::string stem = fs::path(input).stem().string() + mode;
            std::string packed = tmp / (stem + ".glb"), out = tmp / (stem + ".lod.glb");
            Run p = runShell("gltfpack -i " + quote(input) + " -o " + quote(packed) + " " + mode);
            INFO(input << " gltfpack " << mode << "\n" << p.out);
            REQUIRE(p.code == 0);
            Gltf packed_doc(packed);
            REQUIRE(contains(packed_doc.doc.value("extensionsUsed", Json()), "EXT_meshopt_compression"));
            Checked c = processAndCheck(packed, out, "-o " + quote(out) + " -q");
            REQUIRE_FALSE(c.chains.empty());
            checkLevels(c.chains, [](size_t t0) { return geometric(t0, 3, 0.5); });
            outputs.push_back(out);
        }
    }
    checkValid(outputs);
}

}  // namespace

TEST_CASE("pipeline: meshopt-compressed inputs (gltfpack -c, -cc, -cf) are decoded" * doctest::test_suite("corpus")) {
    REQUIRE(samplesPresent());
    if (!gltfpackAvailable()) return;
    std::vector<std::string> inputs;
    for (const char* s : kSampleFiles) inputs.push_back(sample(s));
    checkMeshoptInputs(inputs);
}

// The same on a scan: a case of its own, which the sanitizer pass of .ci/run leaves out (there its
// three simplifications of 69k triangles took 20 of the case's 27 s of CPU).
TEST_CASE("pipeline: meshopt-compressed inputs (gltfpack -c, -cc, -cf) are decoded: the bunny scan" * doctest::test_suite("corpus")) {
    if (!gltfpackAvailable()) return;
    const std::string bunny = kModels + "/scans/bunny_69k.glb";
    if (!corpusPresent(bunny)) return;
    checkMeshoptInputs({bunny});
}

TEST_CASE("pipeline: a corrupted or truncated meshopt payload exits 2 and names the bufferView" * doctest::test_suite("corpus")) {
    REQUIRE(samplesPresent());
    if (!gltfpackAvailable()) return;
    TempDir tmp;
    std::string packed = tmp / "packed.glb";
    Run p = runShell("gltfpack -i " + quote(sample("uv_sphere.glb")) + " -o " + quote(packed) + " -c");
    REQUIRE_MESSAGE(p.code == 0, p.out);
    Gltf g(packed);
    REQUIRE(g.glb);
    size_t view = SIZE_MAX;
    for (size_t i = 0; i < g.arr("bufferViews").size() && view == SIZE_MAX; ++i) {
        const Json& v = g.doc["bufferViews"][i];
        if (v.contains("extensions") && v["extensions"].contains("EXT_meshopt_compression")) view = i;
    }
    REQUIRE(view != SIZE_MAX);
    const Json ext = g.doc["bufferViews"][view]["extensions"]["EXT_meshopt_compression"];
    REQUIRE(ext["buffer"] == 0);
    size_t at = ext.value("byteOffset", size_t(0)), length = ext["byteLength"];
    const std::string name = "bufferViews[" + std::to_string(view) + "]";
    struct Case { const char* what; bool truncate; size_t from, to; };
    for (const Case& c : {Case{"header overwritten", false, 0, 4}, Case{"payload overwritten", false, 0, length},
                          Case{"truncated", true, 0, 0}}) {
        INFO(c.what);
        Json doc = g.doc;
        std::string bin = g.buffers[0];
        if (c.truncate) {
            doc["bufferViews"][view]["extensions"]["EXT_meshopt_compression"]["byteLength"] = length / 2;
        } else {
            for (size_t i = c.from; i < c.to; ++i) bin[at + i] = char(0xA5 ^ (i * 131));
        }
        std::string input = tmp / "corrupt.glb", out = tmp / "corrupt.lod.glb";
        writeBytes(input, glbBytes(doc, bin));
        Run r = runOn(input, "-o " + quote(out));
        INFO(r.out);
        CHECK(r.code == 2);
        CHECK(r.out.find("corrupt.glb") != std::string::npos);
        CHECK(r.out.find(name) != std::string::npos);
        CHECK_FALSE(fs::exists(out));
    }
}
