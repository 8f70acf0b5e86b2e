// Output compression (issue 4), run on the finished document: Draco per triangle primitive, then
// garbage collection and repacking of accessors and bufferViews, then EXT_meshopt_compression per
// bufferView. Contract in scene.h; the layout rules are in docs/ARCHITECTURE.md ("Compression").
#include "document.h"

#include "draco_io.h"
#include "meshopt_io.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <thread>

namespace gltflod {
namespace {

bool startsWith(const std::string& s, const char* prefix) { return s.rfind(prefix, 0) == 0; }

Json& arrayMember(Json& json, const char* key) {
    if (!json.contains(key) || !json[key].is_array()) json[key] = Json::array();
    return json[key];
}

void addExtensionName(Json& json, const char* list, const char* name) {
    Json& names = arrayMember(json, list);
    for (const Json& e : names)
        if (e == name) return;
    names.push_back(name);
}

int64_t accessorIndex(const Json& j) { return j.is_number_integer() ? j.get<int64_t>() : -1; }

// Runs fn(i) for i in [0, n) on `jobs` threads; fn must only touch slot i.
template <typename F>
void parallelFor(size_t n, unsigned jobs, F fn) {
    jobs = unsigned(std::min<size_t>(std::max(1u, jobs), std::max<size_t>(n, 1)));
    std::atomic<size_t> next{0};
    auto worker = [&]() {
        for (size_t i; (i = next.fetch_add(1)) < n;) fn(i);
    };
    if (jobs <= 1) return worker();
    std::vector<std::thread> threads;
    for (unsigned j = 0; j < jobs; ++j) threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
}

AccessorData fromDraco(const DracoAttribute& d, uint32_t count, const std::string& type) {
    AccessorData a;
    a.component_type = d.component_type;
    a.components = d.component_count;
    a.elem_size = uint32_t(gltfComponentSize(d.component_type)) * d.component_count;
    a.count = count;
    a.normalized = d.normalized;
    a.type = type;
    a.bytes = d.data;
    return a;
}

// Every mesh in exactly one group: the given groups, then one group per remaining mesh.
std::vector<MeshGroup> allGroups(const Json& json, const std::vector<MeshGroup>& groups) {
    size_t mesh_count = json.contains("meshes") ? json["meshes"].size() : 0;
    std::vector<MeshGroup> all;
    std::vector<uint8_t> grouped(mesh_count, 0);
    for (const MeshGroup& g : groups) {
        all.push_back(g);
        for (int64_t m : g) grouped[size_t(m)] = 1;
    }
    for (size_t m = 0; m < mesh_count; ++m)
        if (!grouped[m]) all.push_back({int64_t(m)});
    return all;
}

// Skin weights of one vertex (all WEIGHTS_n sets together) on the grid k / steps: each weight
// rounded down, then the units still missing go to the largest fractional parts (stable), so that
// the integers sum to `steps` exactly when the weights summed to one (within 1e-3); otherwise each
// weight is rounded to nearest. Every weight moves by less than one step.
void roundWeights(const std::vector<float>& w, double steps, std::vector<long>& q) {
    double sum = 0;
    for (float x : w) sum += x;
    bool unit = std::fabs(sum - 1.0) < 1e-3;
    q.assign(w.size(), 0);
    std::vector<size_t> order(w.size());
    long total = 0;
    for (size_t k = 0; k < w.size(); ++k) {
        double scaled = double(w[k]) * steps;
        q[k] = unit ? long(std::floor(scaled)) : long(std::round(scaled));
        total += q[k];
        order[k] = k;
    }
    if (!unit) return;
    auto frac = [&](size_t k) { return double(w[k]) * steps - std::floor(double(w[k]) * steps); };
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return frac(a) > frac(b); });
    for (size_t k = 0; total < long(steps) && k < order.size(); ++k, ++total) ++q[order[k]];
}

// ---------------------------------------------------------------------------------------------
// KHR_mesh_quantization
// ---------------------------------------------------------------------------------------------

constexpr uint32_t kPositionBits = 14, kTexcoordBits = 12;

// Float unit vectors (NORMAL VEC3, TANGENT VEC4) as normalized bytes: 8 bits, round to nearest.
AccessorData quantizeUnit(const AccessorData& a) {
    AccessorData q = a;
    q.component_type = kGltfByte;
    q.normalized = true;
    q.elem_size = a.components;
    q.bytes.assign(a.count * a.components, 0);
    for (size_t i = 0; i < a.count * a.components; ++i) {
        float x;
        memcpy(&x, &a.bytes[i * 4], 4);
        float v = std::round(std::max(-1.0f, std::min(1.0f, std::isfinite(x) ? x : 0.0f)) * 127.0f);
        q.bytes[i] = uint8_t(int8_t(v));
    }
    return q;
}

// Float texture coordinates in [0, 1] on a 12-bit grid, stored as normalized unsigned shorts
// (the grid value k becomes round(k * 65535 / 4095), so it decodes to k / 4095 within 2^-17).
// Coordinates outside [0, 1] would need a KHR_texture_transform on every material using them:
// those accessors stay float (returns false).
bool quantizeTexcoord(const AccessorData& a, AccessorData& q) {
    const float* v = reinterpret_cast<const float*>(a.bytes.data());
    size_t n = a.count * a.components;
    for (size_t i = 0; i < n; ++i)
        if (!(v[i] >= 0.0f && v[i] <= 1.0f)) return false;
    q = a;
    q.component_type = kGltfUnsignedShort;
    q.normalized = true;
    q.elem_size = 2 * a.components;
    q.bytes.assign(n * 2, 0);
    const double steps = double((1u << kTexcoordBits) - 1);
    for (size_t i = 0; i < n; ++i) {
        double k = std::round(double(v[i]) * steps);
        uint16_t x = uint16_t(std::round(k * 65535.0 / steps));
        memcpy(&q.bytes[i * 2], &x, 2);
    }
    return true;
}

// Float WEIGHTS_n of a primitive as normalized unsigned bytes (8 bits, core glTF), rounded by
// roundWeights over all sets together so every vertex's weights still sum to one. Sets already
// stored as integers, or with values outside [0, 1], stay as they are. Returns true when it
// quantized them.
bool quantizeWeightSets(const Document& doc, Json& prim, Appender& app, std::map<int64_t, int64_t>& done) {
    std::vector<std::string> names;
    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it)
        if (startsWith(it.key(), "WEIGHTS_")) names.push_back(it.key());
    if (names.empty()) return false;
    std::vector<int64_t> sources;
    std::vector<AccessorData> sets;
    for (const std::string& name : names) {
        int64_t a = accessorIndex(prim["attributes"][name]);
        if (done.count(a)) {  // the same accessors in another primitive: already quantized
            for (const std::string& n : names) prim["attributes"][n] = done.at(accessorIndex(prim["attributes"][n]));
            return true;
        }
        sources.push_back(a);
        sets.push_back(readAccessor(doc, a, "WEIGHTS"));
        const AccessorData& d = sets.back();
        if (d.component_type != kGltfFloat || d.components != 4 || d.count != sets[0].count) return false;
        const float* v = reinterpret_cast<const float*>(d.bytes.data());
        for (size_t i = 0; i < d.count * 4; ++i)
            if (!(v[i] >= 0.0f && v[i] <= 1.0f)) return false;
    }
    std::vector<AccessorData> q = sets;
    for (AccessorData& d : q) {
        d.component_type = kGltfUnsignedByte;
        d.normalized = true;
        d.elem_size = 4;
        d.bytes.assign(d.count * 4, 0);
    }
    std::vector<float> w;
    std::vector<long> k;
    for (size_t v = 0; v < sets[0].count; ++v) {
        w.clear();
        for (const AccessorData& d : sets)
            for (int c = 0; c < 4; ++c) w.push_back(reinterpret_cast<const float*>(d.bytes.data())[v * 4 + c]);
        roundWeights(w, 255.0, k);
        for (size_t s = 0; s < q.size(); ++s)
            for (int c = 0; c < 4; ++c) q[s].bytes[v * 4 + c] = uint8_t(std::min(255L, std::max(0L, k[s * 4 + c])));
    }
    for (size_t s = 0; s < q.size(); ++s) {
        const Json& src = doc.json["accessors"][size_t(sources[s])];
        int64_t n = app.attribute(q[s], src.contains("min") || src.contains("max"));
        done[sources[s]] = n;
        prim["attributes"][names[s]] = n;
    }
    return true;
}

// Why the positions of a group cannot take a dequantization node transform, or "".
// Groups whose meshes are shown with the same skin merged into one: a skin has one set of
// inverse bind matrices, so all its meshes must share the grid folded into them.
std::vector<MeshGroup> mergeBySkin(const Json& json, std::vector<MeshGroup> groups) {
    if (!json.contains("nodes") || !json.contains("skins")) return groups;
    std::vector<int64_t> group_of(json["meshes"].size(), -1);
    for (size_t g = 0; g < groups.size(); ++g)
        for (int64_t m : groups[g]) group_of[size_t(m)] = int64_t(g);
    std::vector<size_t> parent(groups.size());
    for (size_t g = 0; g < parent.size(); ++g) parent[g] = g;
    auto find = [&](size_t g) {
        while (parent[g] != g) g = parent[g] = parent[parent[g]];
        return g;
    };
    std::map<int64_t, size_t> skin_group;
    for (const Json& node : json["nodes"]) {
        if (!node.contains("mesh") || !node.contains("skin")) continue;
        int64_t g = group_of[size_t(node["mesh"].get<int64_t>())];
        auto [it, fresh] = skin_group.emplace(node["skin"].get<int64_t>(), size_t(g));
        if (!fresh) parent[find(size_t(g))] = find(it->second);
    }
    std::vector<MeshGroup> merged;
    std::map<size_t, size_t> slot;
    for (size_t g = 0; g < groups.size(); ++g) {
        size_t r = find(g);
        if (!slot.count(r)) {
            slot[r] = merged.size();
            merged.emplace_back();
        }
        MeshGroup& into = merged[slot[r]];
        into.insert(into.end(), groups[g].begin(), groups[g].end());
    }
    return merged;
}

// Why the positions of a group cannot be quantized, or "". Unskinned: the dequantization goes on
// the nodes showing the meshes (collected in *nodes). Skinned (skinning ignores node transforms):
// it is folded into the skin's inverse bind matrices (*skin), which needs every node showing the
// meshes to use that one skin and the skin to be used for nothing else.
std::string positionBlocker(const Json& json, const MeshGroup& group, std::vector<int64_t>* nodes, int64_t* skin) {
    *skin = -1;
    std::vector<uint8_t> in_group(json["meshes"].size(), 0);
    for (int64_t m : group) in_group[size_t(m)] = 1;
    for (int64_t m : group)
        for (const Json& prim : json["meshes"][size_t(m)]["primitives"])
            if (prim.contains("targets"))
                for (const Json& t : prim["targets"])
                    if (t.contains("POSITION")) {
                        const Json& acc = json["accessors"][size_t(accessorIndex(t["POSITION"]))];
                        if (acc.contains("sparse")) return "its morph targets are sparse";
                        if (acc.value("componentType", 0) != kGltfFloat) return "its morph targets are quantized already";
                    }
    if (!json.contains("nodes")) return "";
    const Json& all = json["nodes"];
    // An animated translation or scale would overwrite the dequantization transform.
    std::vector<uint8_t> animated(all.size(), 0);
    if (json.contains("animations"))
        for (const Json& anim : json["animations"])
            if (anim.contains("channels"))
                for (const Json& c : anim["channels"]) {
                    const Json* target = member(c, "target");
                    const Json* node = target ? member(*target, "node") : nullptr;
                    const Json* path = target ? member(*target, "path") : nullptr;
                    if (node && node->is_number_integer() && size_t(node->get<int64_t>()) < all.size() && path && *path != "weights")
                        animated[size_t(node->get<int64_t>())] = 1;
                }
    bool pointer_animations = false;
    if (const Json* used = member(json, "extensionsUsed"))
        for (const Json& e : *used) pointer_animations |= e == "KHR_animation_pointer";
    bool unskinned = false;
    for (size_t i = 0; i < all.size(); ++i) {
        const Json& node = all[i];
        bool shows = node.contains("mesh") && in_group[size_t(node["mesh"].get<int64_t>())];
        if (node.contains("skin") && !shows && *skin >= 0 && node["skin"].get<int64_t>() == *skin)
            return "its skin is shared with meshes outside its group";
        if (!shows) continue;
        if (node.contains("extensions") && node["extensions"].contains("EXT_mesh_gpu_instancing"))
            return "it is instanced (the node transform would apply after the instance transforms)";
        if (node.contains("skin")) {
            int64_t k = node["skin"].get<int64_t>();
            if (unskinned || (*skin >= 0 && *skin != k)) return "it is shown with different skins or without one";
            *skin = k;
            continue;  // skinned nodes' own transforms do not matter
        }
        if (*skin >= 0) return "it is shown with different skins or without one";
        unskinned = true;
        if (node.contains("extensions") && node["extensions"].contains("EXT_mesh_gpu_instancing"))
            return "it is instanced (the node transform would apply after the instance transforms)";
        for (const char* key : {"matrix", "translation", "rotation", "scale", "children"})
            if (node.contains(key)) return "nodes[" + std::to_string(i) + "] has a transform or children";
        if (animated[i] || pointer_animations) return "nodes[" + std::to_string(i) + "] may have an animated transform";
        if (node.contains("extensions") && node["extensions"].contains("MSFT_lod"))
            for (const Json& id : node["extensions"]["MSFT_lod"]["ids"]) {
                const Json& lod = all[size_t(id.get<int64_t>())];
                if (!lod.contains("mesh") || !in_group[size_t(lod["mesh"].get<int64_t>())])
                    return "nodes[" + std::to_string(i) + "] has MSFT_lod levels outside its mesh group";
            }
        nodes->push_back(int64_t(i));
    }
    if (*skin >= 0)
        for (const Json& node : all)
            if (node.contains("skin") && node["skin"].get<int64_t>() == *skin &&
                !(node.contains("mesh") && in_group[size_t(node["mesh"].get<int64_t>())]))
                return "its skin is shared with meshes outside its group";
    return "";
}

// inverseBindMatrices x D, D = translate(offset) * scale(s) the dequantization (column-major
// MAT4 floats); a skin without matrices gets D for every joint. The new accessor replaces the
// skin's reference (the old one stays for whatever else uses it).
void foldIntoSkin(Document& doc, int64_t skin, const PositionGrid& grid, Appender& app) {
    Json& sk = doc.json["skins"][size_t(skin)];
    size_t joints = sk["joints"].size();
    std::vector<float> m(joints * 16, 0.0f);
    if (sk.contains("inverseBindMatrices")) {
        AccessorData d = readAccessor(doc, accessorIndex(sk["inverseBindMatrices"]), "skins[" + std::to_string(skin) + "].inverseBindMatrices");
        if (d.component_type != kGltfFloat || d.type != "MAT4" || d.count < joints)
            throw Error(ErrorKind::Input, doc.path + ": skins[" + std::to_string(skin) + "]: inverseBindMatrices is not float MAT4 per joint");
        memcpy(m.data(), d.bytes.data(), joints * 64);
    } else {
        for (size_t j = 0; j < joints; ++j)
            for (int k = 0; k < 4; ++k) m[j * 16 + size_t(k) * 5] = 1.0f;
    }
    const double s = grid.node_scale;
    for (size_t j = 0; j < joints; ++j) {
        float* a = &m[j * 16];  // a[col * 4 + row]
        double t[4];
        for (int r = 0; r < 4; ++r)
            t[r] = double(a[12 + r]) + double(a[r]) * grid.offset[0] + double(a[4 + r]) * grid.offset[1] + double(a[8 + r]) * grid.offset[2];
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 4; ++r) a[c * 4 + r] = float(double(a[c * 4 + r]) * s);
        for (int r = 0; r < 4; ++r) a[12 + r] = float(t[r]);
    }
    AccessorData out;
    out.component_type = kGltfFloat;
    out.components = 16;
    out.elem_size = 64;
    out.count = joints;
    out.type = "MAT4";
    out.bytes.assign(reinterpret_cast<const uint8_t*>(m.data()), reinterpret_cast<const uint8_t*>(m.data()) + m.size() * 4);
    Json acc = Json::object();
    acc["bufferView"] = app.view(out.bytes.data(), 64, joints, 0);
    acc["componentType"] = kGltfFloat;
    acc["count"] = joints;
    acc["type"] = "MAT4";
    doc.json["accessors"].push_back(std::move(acc));
    sk["inverseBindMatrices"] = int64_t(doc.json["accessors"].size()) - 1;
}

// Rotation keyframes (float VEC4 outputs of "rotation" channels) as normalized shorts, which core
// glTF allows: 16 bits per component, half the bytes, error below 2^-16 per component. Samplers
// shared with other paths, or with CUBICSPLINE tangents outside [-1, 1], stay float. Returns the
// number of accessors quantized.
uint32_t quantizeRotations(Document& doc, Appender& app) {
    Json& json = doc.json;
    if (!json.contains("animations")) return 0;
    std::map<int64_t, int> kind;  // output accessor -> 1 rotation only, 2 also something else
    for (const Json& anim : json["animations"]) {
        if (!anim.contains("channels") || !anim.contains("samplers")) continue;
        for (const Json& c : anim["channels"]) {
            size_t si = size_t(c.value("sampler", int64_t(-1)));
            if (si >= anim["samplers"].size() || !c.contains("target")) continue;
            int64_t out = accessorIndex(anim["samplers"][si].value("output", Json()));
            bool rotation = c["target"].value("path", std::string()) == "rotation";
            int& k = kind[out];
            k = rotation && k != 2 ? 1 : 2;
        }
        for (const Json& sm : anim["samplers"])  // outputs used in no channel: leave them alone
            if (!kind.count(accessorIndex(sm.value("output", Json())))) kind[accessorIndex(sm.value("output", Json()))] = 2;
    }
    std::map<int64_t, int64_t> done;
    for (const auto& [a, k] : kind) {
        if (k != 1 || a < 0) continue;
        const Json& src = json["accessors"][size_t(a)];
        if (src.value("componentType", 0) != kGltfFloat || src.value("type", std::string()) != "VEC4") continue;
        AccessorData d = readAccessor(doc, a, "animation rotation output");
        const float* v = reinterpret_cast<const float*>(d.bytes.data());
        bool in_range = true;
        for (size_t i = 0; i < d.count * 4 && in_range; ++i) in_range = v[i] >= -1.0f && v[i] <= 1.0f;
        if (!in_range) continue;
        AccessorData q = d;
        q.component_type = kGltfShort;
        q.normalized = true;
        q.elem_size = 8;
        q.bytes.resize(d.count * 8);
        for (size_t i = 0; i < d.count * 4; ++i) {
            int16_t x = int16_t(std::round(v[i] * 32767.0f));
            memcpy(&q.bytes[i * 2], &x, 2);
        }
        Json acc = Json::object();
        acc["bufferView"] = app.view(q.bytes.data(), 8, q.count, 0);
        acc["componentType"] = kGltfShort;
        acc["normalized"] = true;
        acc["count"] = q.count;
        acc["type"] = "VEC4";
        json["accessors"].push_back(std::move(acc));
        done[a] = int64_t(json["accessors"].size()) - 1;
    }
    for (Json& anim : json["animations"])
        if (anim.contains("samplers"))
            for (Json& sm : anim["samplers"]) {
                auto it = done.find(accessorIndex(sm.value("output", Json())));
                if (it != done.end()) sm["output"] = it->second;
            }
    return uint32_t(done.size());
}

void quantizePass(Document& doc, const std::vector<MeshGroup>& groups, std::vector<std::string>& warnings, CompressStats& stats,
                  std::set<int64_t>* unit_vectors) {
    Json& json = doc.json;
    if (!json.contains("meshes")) return;
    std::vector<uint8_t> bin;
    int64_t buffer = int64_t(doc.buffers.size());
    arrayMember(json, "bufferViews");
    arrayMember(json, "accessors");
    Appender app(json, bin, buffer);
    bool any = false;
    for (const MeshGroup& group : mergeBySkin(json, allGroups(json, groups))) {
        std::vector<int64_t> nodes;
        int64_t skin = -1;
        std::string blocker = positionBlocker(json, group, &nodes, &skin);
        // One position grid for the whole group: levels and primitive borders stay crack free.
        std::vector<float> all_positions;
        std::map<int64_t, AccessorData> positions;
        for (int64_t m : group)
            for (const Json& prim : json["meshes"][size_t(m)]["primitives"]) {
                if (!prim["attributes"].contains("POSITION")) continue;
                int64_t a = accessorIndex(prim["attributes"]["POSITION"]);
                if (positions.count(a)) continue;
                AccessorData d = readAccessor(doc, a, "meshes[" + std::to_string(m) + "] POSITION");
                if (d.component_type != kGltfFloat) {
                    blocker = "its positions are quantized already";
                    continue;
                }
                all_positions.insert(all_positions.end(), reinterpret_cast<const float*>(d.bytes.data()),
                                     reinterpret_cast<const float*>(d.bytes.data()) + d.count * 3);
                positions.emplace(a, std::move(d));
            }
        // A mesh no node shows has nowhere to put the dequantization transform.
        bool quantize_positions = blocker.empty() && !all_positions.empty() && (!nodes.empty() || skin >= 0);
        PositionGrid grid;
        if (quantize_positions) grid = positionGrid(all_positions.data(), all_positions.size() / 3, 12, kPositionBits);
        all_positions = {};
        // Morph target POSITION deltas live in the same (quantized) space: d / step, as shorts.
        std::map<int64_t, AccessorData> deltas;
        if (quantize_positions)
            for (int64_t m : group)
                for (const Json& prim : json["meshes"][size_t(m)]["primitives"])
                    if (prim.contains("targets"))
                        for (const Json& t : prim["targets"])
                            if (t.contains("POSITION") && !deltas.count(accessorIndex(t["POSITION"]))) {
                                int64_t a = accessorIndex(t["POSITION"]);
                                AccessorData d = readAccessor(doc, a, "morph target POSITION");
                                const float* v = reinterpret_cast<const float*>(d.bytes.data());
                                AccessorData q = d;
                                q.component_type = kGltfShort;
                                q.elem_size = 6;
                                q.bytes.assign(d.count * 6, 0);
                                for (size_t i = 0; i < d.count * 3; ++i) {
                                    double x = std::round(double(v[i]) / grid.node_scale);
                                    if (!(std::fabs(x) <= 32767.0)) {
                                        blocker = "its morph target deltas exceed the 16-bit range of the position grid";
                                        break;
                                    }
                                    int16_t k = int16_t(x);
                                    memcpy(&q.bytes[i * 2], &k, 2);
                                }
                                deltas.emplace(a, std::move(q));
                            }
        if (!blocker.empty()) quantize_positions = false;
        if (!blocker.empty() && !positions.empty()) {
            const Json& first = json["meshes"][size_t(group[0])];
            std::string name = first.contains("name") && first["name"].is_string() ? first["name"].get<std::string>() : "";
            warnings.push_back(doc.path + ": meshes[" + std::to_string(group[0]) + "] \"" + name + "\": positions not quantized because " + blocker);
        }

        std::map<int64_t, int64_t> done;  // old accessor -> new, for accessors shared by primitives
        bool group_quantized = false;
        for (int64_t m : group)
            for (Json& prim : json["meshes"][size_t(m)]["primitives"]) {
                if (quantizeWeightSets(doc, prim, app, done)) group_quantized = true;
                if (quantize_positions && prim.contains("targets"))
                    for (Json& t : prim["targets"]) {
                        if (!t.contains("POSITION")) continue;
                        int64_t a = accessorIndex(t["POSITION"]);
                        if (!done.count(a)) done[a] = app.attribute(deltas.at(a), true);
                        t["POSITION"] = done.at(a);
                    }
                for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                    const std::string& sem = it.key();
                    int64_t a = accessorIndex(it.value());
                    if (auto d = done.find(a); d != done.end()) {
                        it.value() = d->second;
                        continue;
                    }
                    bool unit = sem == "NORMAL" || sem == "TANGENT";
                    if (!(sem == "POSITION" && quantize_positions) && !unit && !startsWith(sem, "TEXCOORD_")) continue;
                    const Json& src = json["accessors"][size_t(a)];
                    if (src.value("componentType", 0) != kGltfFloat) continue;
                    bool bounds = sem == "POSITION" || src.contains("min") || src.contains("max");
                    AccessorData q;
                    if (sem == "POSITION") {
                        const AccessorData& d = positions.at(a);
                        std::vector<uint16_t> q4 = quantizePositions(reinterpret_cast<const float*>(d.bytes.data()), d.count, 12, grid);
                        q = d;
                        q.component_type = kGltfUnsignedShort;
                        q.elem_size = 6;
                        q.bytes.resize(d.count * 6);
                        for (size_t i = 0; i < d.count; ++i) memcpy(&q.bytes[i * 6], &q4[i * 4], 6);
                    } else {
                        AccessorData d = readAccessor(doc, a, "meshes[" + std::to_string(m) + "]." + sem);
                        if (unit) {
                            if (d.components != (sem == "NORMAL" ? 3u : 4u)) continue;
                            q = quantizeUnit(d);
                        } else if (!quantizeTexcoord(d, q)) {
                            continue;
                        }
                    }
                    int64_t n = app.attribute(q, bounds);
                    if (unit) unit_vectors->insert(n);
                    done[a] = n;
                    it.value() = n;
                    group_quantized = true;
                }
            }
        if (quantize_positions && skin >= 0) foldIntoSkin(doc, skin, grid, app);
        if (quantize_positions)
            for (int64_t n : nodes) {
                Json& node = json["nodes"][size_t(n)];
                node["translation"] = {grid.offset[0], grid.offset[1], grid.offset[2]};
                node["scale"] = {grid.node_scale, grid.node_scale, grid.node_scale};
            }
        if (group_quantized) {
            stats.quantized_meshes += uint32_t(group.size());
            any = true;
        }
    }
    stats.quantized_rotations = quantizeRotations(doc, app);
    appendBuffer(doc, std::move(bin));
    if (any) {
        // Integer attributes are not core glTF: a reader must know the extension.
        addExtensionName(json, "extensionsUsed", "KHR_mesh_quantization");
        addExtensionName(json, "extensionsRequired", "KHR_mesh_quantization");
    }
}

// ---------------------------------------------------------------------------------------------
// Draco
// ---------------------------------------------------------------------------------------------

struct DracoJob {
    int64_t mesh = 0;
    size_t prim = 0;
    std::string where;  // "file: meshes[m].primitives[p]"
    uint32_t vertex_count = 0;
    std::vector<DracoAttribute> attributes;  // in the order of the primitive's attributes
    std::vector<std::string> types;          // accessor type per attribute ("VEC3", ...)
    std::vector<uint8_t> had_bounds;         // the source accessor carried min/max
    std::vector<uint32_t> indices;
    std::vector<uint32_t> order;  // compaction: new vertex -> old vertex; empty = every vertex used
    bool has_targets = false;
    DracoOptions options;
    DracoEncoded result;
    std::string error;
};

// Float skin weights on the fixed grid k / (2^bits - 1) of [0, 1], rounded by roundWeights over
// all WEIGHTS_n sets together: the decoded weights then sum to one within float rounding, as the
// spec and the validator want, where independent rounding leaves sums like 1.00012. Weights
// outside [0, 1] (invalid) stay lossless.
void snapWeights(std::vector<DracoAttribute>& attributes, int bits) {
    std::vector<DracoAttribute*> sets;
    for (DracoAttribute& a : attributes)
        if (startsWith(a.semantic, "WEIGHTS_") && a.component_type == kGltfFloat) sets.push_back(&a);
    if (sets.empty()) return;
    for (DracoAttribute* a : sets)
        for (size_t i = 0; i < a->data.size() / 4; ++i) {
            float w;
            memcpy(&w, &a->data[i * 4], 4);
            if (!(w >= 0.0f && w <= 1.0f)) {
                for (DracoAttribute* b : sets) b->quantization_bits = 0;
                return;
            }
        }
    const double steps = double((1u << bits) - 1);
    size_t n = sets[0]->data.size() / (4 * sets[0]->component_count);
    std::vector<float> w;
    std::vector<long> q;
    for (size_t v = 0; v < n; ++v) {
        w.clear();
        for (DracoAttribute* a : sets)
            for (uint32_t c = 0; c < a->component_count; ++c) w.push_back(reinterpret_cast<float*>(a->data.data())[v * a->component_count + c]);
        roundWeights(w, steps, q);
        size_t k = 0;
        for (DracoAttribute* a : sets)
            for (uint32_t c = 0; c < a->component_count; ++c) reinterpret_cast<float*>(a->data.data())[v * a->component_count + c] = float(double(q[k++]) / steps);
    }
    for (DracoAttribute* a : sets) {
        a->quantization_bits = bits;
        a->quantization_origin.assign(a->component_count, 0.0f);
        a->quantization_range = 1.0f;
    }
}

// Float attributes other than NORMAL (octahedral, a per-value transform) and WEIGHTS (a fixed
// grid, see snapWeights) are quantized on an explicit grid shared by the whole mesh group.
bool usesGrid(const DracoAttribute& a) {
    return a.component_type == kGltfFloat && a.semantic != "NORMAL" && !startsWith(a.semantic, "WEIGHTS_");
}

// Reads one triangle primitive into a job; returns false (with *skip set when worth a warning)
// when it cannot go into Draco.
bool prepareDracoJob(const Document& doc, int64_t m, size_t p, const LodOptions& options, DracoJob& job, std::string* skip) {
    const Json& prim = doc.json["meshes"][size_t(m)]["primitives"][p];
    job.mesh = m;
    job.prim = p;
    job.where = doc.path + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
    std::string rel = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
    int64_t mode = prim.contains("mode") && prim["mode"].is_number_integer() ? prim["mode"].get<int64_t>() : 4;
    if (mode < 4) return false;  // points and lines: not triangle primitives
    if (mode != 4) {
        *skip = job.where + ": triangle strip/fan left uncompressed (Draco takes triangle lists)";
        return false;
    }
    const Json* attrs = member(prim, "attributes");
    if (!attrs || !attrs->is_object() || !member(*attrs, "POSITION")) return false;
    if (const Json* ext = member(prim, "extensions"))
        if (member(*ext, "KHR_draco_mesh_compression")) return false;

    const Json& accessors = doc.json["accessors"];
    for (auto it = attrs->begin(); it != attrs->end(); ++it) {
        int64_t source = accessorIndex(it.value());
        AccessorData a = readAccessor(doc, source, rel + ".attributes." + it.key());
        if (a.components < 1 || a.components > 4 || a.type.compare(0, 3, "MAT") == 0) {
            *skip = job.where + ": attribute " + it.key() + " of type " + a.type + " cannot go into Draco; primitive left uncompressed";
            return false;
        }
        if (job.attributes.empty()) job.vertex_count = uint32_t(a.count);
        if (a.count != job.vertex_count) throw Error(ErrorKind::Input, job.where + ": attribute " + it.key() + " count differs from POSITION");
        DracoAttribute d;
        d.semantic = it.key();
        d.component_type = a.component_type;
        d.component_count = a.components;
        d.normalized = a.normalized;
        d.data = std::move(a.bytes);
        const Json& acc = accessors[size_t(source)];
        job.options.sequential |= acc.contains("sparse");
        job.had_bounds.push_back(acc.contains("min") || acc.contains("max"));
        job.types.push_back(a.type);
        job.attributes.push_back(std::move(d));
    }
    snapWeights(job.attributes, options.draco_generic_bits);
    // POSITION first: decoders and viewers commonly expect it as the first attribute.
    for (size_t i = 1; i < job.attributes.size(); ++i)
        if (job.attributes[i].semantic == "POSITION") {
            std::swap(job.attributes[0], job.attributes[i]);
            std::swap(job.types[0], job.types[i]);
            std::swap(job.had_bounds[0], job.had_bounds[i]);
        }
    if (const Json* ind = member(prim, "indices")) {
        job.indices = indicesAsUint32(readAccessor(doc, accessorIndex(*ind), rel + ".indices"), job.where);
    } else {
        job.indices.resize(job.vertex_count);
        for (uint32_t i = 0; i < job.vertex_count; ++i) job.indices[i] = i;
    }
    job.indices.resize(job.indices.size() / 3 * 3);
    for (uint32_t v : job.indices)
        if (v >= job.vertex_count) throw Error(ErrorKind::Input, job.where + ": index " + std::to_string(v) + " out of range");
    if (job.indices.empty()) return false;
    if (const Json* tg = member(prim, "targets")) job.has_targets = tg->is_array() && !tg->empty();
    // Morph targets address vertices by their place in the list: only sequential coding keeps it.
    job.options.sequential |= job.has_targets;

    // Vertices no face uses would be dropped or kept depending on the coder; compact them away
    // first so the point count is the same either way (targets are gathered alike).
    std::vector<uint32_t> remap(job.vertex_count, UINT32_MAX);
    for (uint32_t v : job.indices)
        if (remap[v] == UINT32_MAX) remap[v] = 0;
    uint32_t used = 0;
    for (uint32_t v = 0; v < job.vertex_count; ++v)
        if (remap[v] == 0) {
            remap[v] = used++;
            job.order.push_back(v);
        }
    if (used == job.vertex_count) {
        job.order.clear();
    } else {
        for (uint32_t& v : job.indices) v = remap[v];
        for (DracoAttribute& d : job.attributes) {
            size_t elem = d.data.size() / job.vertex_count;
            std::vector<uint8_t> data(size_t(used) * elem);
            for (uint32_t i = 0; i < used; ++i) memcpy(&data[i * elem], &d.data[size_t(job.order[i]) * elem], elem);
            d.data = std::move(data);
        }
        job.vertex_count = used;
    }

    job.options.position_bits = options.draco_position_bits;
    job.options.normal_bits = options.draco_normal_bits;
    job.options.texcoord_bits = options.draco_texcoord_bits;
    job.options.color_bits = options.draco_color_bits;
    job.options.generic_bits = options.draco_generic_bits;
    job.options.speed = options.draco_speed;
    return true;
}

// One grid per (semantic, component count) over every job of a group: origin = the minimum per
// component, range = the largest extent (Draco's grid is a cube of that side).
void setGroupGrids(std::vector<DracoJob*>& group) {
    struct Box {
        std::vector<float> lo, hi;
    };
    std::map<std::pair<std::string, uint32_t>, Box> boxes;
    for (DracoJob* job : group)
        for (const DracoAttribute& a : job->attributes) {
            if (!usesGrid(a)) continue;
            Box& b = boxes[{a.semantic, a.component_count}];
            if (b.lo.empty()) {
                b.lo.assign(a.component_count, std::numeric_limits<float>::max());
                b.hi.assign(a.component_count, -std::numeric_limits<float>::max());
            }
            const float* v = reinterpret_cast<const float*>(a.data.data());
            size_t n = a.data.size() / 4 / a.component_count;
            for (size_t i = 0; i < n; ++i)
                for (uint32_t c = 0; c < a.component_count; ++c) {
                    float x = v[i * a.component_count + c];
                    if (!std::isfinite(x)) continue;
                    b.lo[c] = std::min(b.lo[c], x);
                    b.hi[c] = std::max(b.hi[c], x);
                }
        }
    for (DracoJob* job : group)
        for (DracoAttribute& a : job->attributes) {
            if (!usesGrid(a)) continue;
            const Box& b = boxes[{a.semantic, a.component_count}];
            float range = 0.0f;
            for (uint32_t c = 0; c < a.component_count; ++c) range = std::max(range, b.hi[c] - b.lo[c]);
            if (!(range > 0.0f) || !std::isfinite(range)) continue;  // constant or empty: Draco's own grid
            a.quantization_origin = b.lo;
            a.quantization_range = range;
        }
}

// The accessors of one encoded primitive, and its JSON.
void applyDracoJob(Document& doc, DracoJob& job, Appender& app, bool fallback) {
    Json& json = doc.json;
    Json& prim = json["meshes"][size_t(job.mesh)]["primitives"][job.prim];
    const DracoEncoded& enc = job.result;
    Json ext_attributes = Json::object();
    for (size_t i = 0; i < job.attributes.size(); ++i) {
        const DracoAttribute& d = enc.decoded.attributes[i];
        AccessorData a = fromDraco(d, enc.point_count, job.types[i]);
        Json acc = Json::object();
        if (fallback) acc["bufferView"] = app.view(a.bytes.data(), a.elem_size, a.count, 34962);
        acc["componentType"] = a.component_type;
        if (a.normalized) acc["normalized"] = true;
        acc["count"] = a.count;
        acc["type"] = a.type;
        if ((d.semantic == "POSITION" || job.had_bounds[i]) && a.count > 0) setBounds(acc, a);
        arrayMember(json, "accessors").push_back(std::move(acc));
        prim["attributes"][d.semantic] = int64_t(json["accessors"].size()) - 1;
        ext_attributes[d.semantic] = enc.unique_ids[i];
    }
    // Keep the primitive's attribute order (POSITION was moved first for the encoder only).
    Json ordered = Json::object();
    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) ordered[it.key()] = ext_attributes[it.key()];
    {
        Json acc = Json::object();
        const std::vector<uint32_t>& idx = enc.decoded.indices;
        bool small = enc.point_count <= 65535;
        if (fallback) {
            if (small) {
                std::vector<uint16_t> s(idx.begin(), idx.end());
                acc["bufferView"] = app.view(reinterpret_cast<const uint8_t*>(s.data()), 2, s.size(), 34963);
            } else {
                acc["bufferView"] = app.view(reinterpret_cast<const uint8_t*>(idx.data()), 4, idx.size(), 34963);
            }
        }
        acc["componentType"] = small ? 5123 : 5125;
        acc["count"] = idx.size();
        acc["type"] = "SCALAR";
        arrayMember(json, "accessors").push_back(std::move(acc));
        prim["indices"] = int64_t(json["accessors"].size()) - 1;
    }
    // Compacted vertices: the targets are gathered the same way (bytes copied).
    if (!job.order.empty() && prim.contains("targets")) {
        for (Json& target : prim["targets"])
            for (auto it = target.begin(); it != target.end(); ++it) {
                AccessorData g = gatherElements(readAccessor(doc, accessorIndex(it.value()), job.where + ".targets." + it.key()), job.order);
                const Json& src = json["accessors"][size_t(accessorIndex(it.value()))];
                it.value() = app.attribute(g, it.key() == "POSITION" || src.contains("min") || src.contains("max"));
            }
    }
    Json ext = Json::object();
    ext["bufferView"] = app.view(enc.bytes.data(), 1, enc.bytes.size(), 0);
    ext["attributes"] = std::move(ordered);
    prim["extensions"]["KHR_draco_mesh_compression"] = std::move(ext);
}

void dracoPass(Document& doc, const std::vector<MeshGroup>& groups, const LodOptions& options, std::vector<std::string>& warnings,
               CompressStats& stats) {
    Json& json = doc.json;
    if (!json.contains("meshes") || !json["meshes"].is_array()) return;
    std::vector<MeshGroup> all = allGroups(json, groups);

    std::vector<DracoJob> jobs;
    std::vector<size_t> job_group;
    for (size_t g = 0; g < all.size(); ++g)
        for (int64_t m : all[g]) {
            const Json& prims = json["meshes"][size_t(m)]["primitives"];
            for (size_t p = 0; p < prims.size(); ++p) {
                DracoJob job;
                std::string skip;
                if (prepareDracoJob(doc, m, p, options, job, &skip)) {
                    jobs.push_back(std::move(job));
                    job_group.push_back(g);
                } else if (!skip.empty()) {
                    warnings.push_back(skip);
                    ++stats.uncompressed_primitives;
                }
            }
        }
    for (size_t g = 0; g < all.size(); ++g) {
        std::vector<DracoJob*> members;
        for (size_t j = 0; j < jobs.size(); ++j)
            if (job_group[j] == g) members.push_back(&jobs[j]);
        setGroupGrids(members);
    }

    // Big primitives first, so that the last thread does not start the biggest one alone.
    std::vector<size_t> by_size(jobs.size());
    for (size_t j = 0; j < jobs.size(); ++j) by_size[j] = j;
    std::stable_sort(by_size.begin(), by_size.end(), [&](size_t a, size_t b) { return jobs[a].indices.size() > jobs[b].indices.size(); });
    unsigned threads = options.jobs ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
    parallelFor(jobs.size(), threads, [&](size_t k) {
        DracoJob& job = jobs[by_size[k]];
        try {
            job.result = encodeDracoMesh(job.vertex_count, job.attributes, job.indices, job.options);
        } catch (const std::exception& e) {
            job.error = e.what();
        }
    });

    // Results in document order, so the file does not depend on the thread count.
    std::vector<uint8_t> bin;
    int64_t buffer = int64_t(doc.buffers.size());
    arrayMember(json, "bufferViews");
    Appender app(json, bin, buffer);
    for (DracoJob& job : jobs) {
        if (!job.error.empty()) {
            warnings.push_back(job.where + ": " + job.error + "; primitive left uncompressed");
            ++stats.uncompressed_primitives;
            continue;
        }
        if (job.has_targets && !job.result.order_preserved) {
            warnings.push_back(job.where + ": Draco did not keep the vertex order its morph targets need; primitive left uncompressed");
            ++stats.uncompressed_primitives;
            continue;
        }
        applyDracoJob(doc, job, app, options.draco_fallback);
        job.result = DracoEncoded();
        ++stats.draco_primitives;
    }
    appendBuffer(doc, std::move(bin));
    if (stats.draco_primitives) {
        addExtensionName(json, "extensionsUsed", "KHR_draco_mesh_compression");
        if (!options.draco_fallback) addExtensionName(json, "extensionsRequired", "KHR_draco_mesh_compression");
    }
}

// ---------------------------------------------------------------------------------------------
// Garbage collection and repacking
// ---------------------------------------------------------------------------------------------

enum Use : uint8_t { kVertex = 1, kTriangleIndices = 2, kOtherIndices = 4, kData = 8 };

// What one repacked bufferView holds, for the meshopt pass.
struct ViewInfo {
    uint8_t use = 0;    // Use bits of its one accessor; 0 = raw bytes (images, sparse, Draco)
    uint32_t elem = 0;  // element size in bytes (the stride for vertex views)
    uint64_t count = 0;
    int component_type = 0;
    bool unit_vectors = false;  // an 8-bit NORMAL or TANGENT from --quantize: the OCTAHEDRAL filter fits
    int64_t accessor = -1;      // the accessor on it (new numbering)
};

// Visits every accessor reference this tool knows: fn(json value holding the index, use).
template <typename F>
void forEachAccessorRef(Json& json, F fn) {
    if (json.contains("meshes"))
        for (Json& mesh : json["meshes"]) {
            if (!mesh.contains("primitives")) continue;
            for (Json& prim : mesh["primitives"]) {
                int64_t mode = prim.contains("mode") && prim["mode"].is_number_integer() ? prim["mode"].get<int64_t>() : 4;
                if (prim.contains("attributes"))
                    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) fn(it.value(), kVertex);
                if (prim.contains("targets"))
                    for (Json& t : prim["targets"])
                        for (auto it = t.begin(); it != t.end(); ++it) fn(it.value(), kVertex);
                if (prim.contains("indices")) fn(prim["indices"], mode == 4 ? kTriangleIndices : kOtherIndices);
            }
        }
    if (json.contains("skins"))
        for (Json& skin : json["skins"])
            if (skin.contains("inverseBindMatrices")) fn(skin["inverseBindMatrices"], kData);
    if (json.contains("animations"))
        for (Json& anim : json["animations"])
            if (anim.contains("samplers"))
                for (Json& s : anim["samplers"]) {
                    if (s.contains("input")) fn(s["input"], kData);
                    if (s.contains("output")) fn(s["output"], kData);
                }
    if (json.contains("nodes"))
        for (Json& node : json["nodes"]) {
            if (!node.contains("extensions") || !node["extensions"].contains("EXT_mesh_gpu_instancing")) continue;
            Json& inst = node["extensions"]["EXT_mesh_gpu_instancing"];
            if (inst.contains("attributes"))
                for (auto it = inst["attributes"].begin(); it != inst["attributes"].end(); ++it) fn(it.value(), kData);
        }
}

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

// The bytes of bufferViews[v] (checked by the reader).
const uint8_t* viewBytes(const Document& doc, int64_t v, uint64_t* length) {
    const Json& view = doc.json["bufferViews"][size_t(v)];
    size_t b = size_t(view["buffer"].get<int64_t>());
    uint64_t offset = view.contains("byteOffset") ? view["byteOffset"].get<uint64_t>() : 0;
    *length = view["byteLength"].get<uint64_t>();
    if (b >= doc.buffers.size() || offset + *length > doc.buffers[b].size())
        throw Error(ErrorKind::Input, doc.path + ": bufferViews[" + std::to_string(v) + "] lies outside its buffer");
    return doc.buffers[b].data() + offset;
}

// Drops every accessor and bufferView nothing refers to and rewrites the data into one buffer:
// one tightly packed view per accessor (vertex views with a 4-aligned byteStride), sparse
// accessors without a base view kept sparse, image and Draco views copied as they are.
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
        if (offset + length > view_length) throw Error(ErrorKind::Input, doc.path + ": bufferViews[" + std::to_string(old_view) + "] too short");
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
            uint64_t elem = uint64_t(componentSize(int(acc["componentType"].get<int64_t>()))) * componentCount(acc["type"].get<std::string>());
            sp["indices"]["bufferView"] = raw(sp["indices"]["bufferView"].get<int64_t>(), ioff, n * componentSize(ict));
            sp["indices"].erase("byteOffset");
            sp["values"]["bufferView"] = raw(sp["values"]["bufferView"].get<int64_t>(), voff, n * elem);
            sp["values"].erase("byteOffset");
        } else if (acc.contains("bufferView")) {
            AccessorData d = readAccessor(doc, int64_t(a), where);
            acc.erase("sparse");  // densified: its base view may be shared with other data
            acc.erase("byteOffset");
            int target = (use[a] & kVertex) ? 34962 : (use[a] & (kTriangleIndices | kOtherIndices)) ? 34963 : 0;
            acc["bufferView"] = app.view(d.bytes.data(), d.elem_size, d.count, target);
            ViewInfo vi;
            vi.use = use[a];
            vi.elem = target == 34962 ? (d.elem_size + 3) & ~3u : d.elem_size;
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

// ---------------------------------------------------------------------------------------------
// EXT_meshopt_compression
// ---------------------------------------------------------------------------------------------

// The meshopt codecs compress vertex-cache-ordered triangles over vertices in first-use order
// best (neighbouring vertices then have similar bytes, indices small deltas). The LOD levels are
// in that order already; LOD0 keeps its input order, which for scans is far from it. So every
// indexed triangle primitive whose vertex accessors no other primitive uses gets that order:
// vertices permuted (all attributes and morph targets alike, bytes unchanged), unused ones
// dropped. Returns the number of primitives reordered.
uint32_t reorderForMeshopt(Document& doc, std::set<int64_t>& unit_vectors) {
    Json& json = doc.json;
    if (!json.contains("meshes") || !json.contains("accessors")) return 0;
    std::vector<uint32_t> refs(json["accessors"].size(), 0);
    forEachAccessorRef(json, [&](Json& ref, uint8_t) {
        int64_t a = accessorIndex(ref);
        if (a >= 0 && size_t(a) < refs.size()) ++refs[size_t(a)];
    });
    std::vector<uint8_t> bin;
    int64_t buffer = int64_t(doc.buffers.size());
    arrayMember(json, "bufferViews");
    Appender app(json, bin, buffer);
    uint32_t reordered = 0;
    for (size_t m = 0; m < json["meshes"].size(); ++m)
        for (size_t p = 0; p < json["meshes"][m]["primitives"].size(); ++p) {
            Json& prim = json["meshes"][m]["primitives"][p];
            if (prim.value("mode", 4) != 4 || !prim.contains("indices") || !prim["attributes"].contains("POSITION")) continue;
            std::vector<Json*> streams;  // attribute and target references
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) streams.push_back(&it.value());
            if (prim.contains("targets"))
                for (Json& t : prim["targets"])
                    for (auto it = t.begin(); it != t.end(); ++it) streams.push_back(&it.value());
            bool own = refs[size_t(accessorIndex(prim["indices"]))] == 1;
            for (Json* ref : streams) own = own && refs[size_t(accessorIndex(*ref))] == 1;
            if (!own) continue;
            std::string where = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "]";
            size_t vertex_count = size_t(json["accessors"][size_t(accessorIndex(prim["attributes"]["POSITION"]))]["count"].get<uint64_t>());
            std::vector<uint32_t> idx = indicesAsUint32(readAccessor(doc, accessorIndex(prim["indices"]), where + ".indices"), where);
            idx.resize(idx.size() / 3 * 3);
            bool in_range = !idx.empty();
            for (uint32_t v : idx) in_range = in_range && v < vertex_count;
            if (!in_range) continue;
            std::vector<uint32_t> cache(idx.size());
            meshopt_optimizeVertexCache(cache.data(), idx.data(), idx.size(), vertex_count);
            std::vector<uint32_t> remap(vertex_count);
            size_t used = meshopt_optimizeVertexFetchRemap(remap.data(), cache.data(), cache.size(), vertex_count);
            bool identity = used == vertex_count && cache == idx;
            for (size_t v = 0; identity && v < vertex_count; ++v) identity = remap[v] == v;
            if (identity) continue;
            std::vector<uint32_t> order(used);
            for (size_t v = 0; v < vertex_count; ++v)
                if (remap[v] != ~0u) order[remap[v]] = uint32_t(v);
            for (uint32_t& v : cache) v = remap[v];
            for (Json* ref : streams) {
                int64_t a = accessorIndex(*ref);
                AccessorData g = gatherElements(readAccessor(doc, a, where), order);
                const Json& src = json["accessors"][size_t(a)];
                *ref = app.attribute(g, src.contains("min") || src.contains("max"));
                if (unit_vectors.count(a)) unit_vectors.insert(ref->get<int64_t>());  // still an --quantize normal
            }
            prim["indices"] = app.indices(cache, uint32_t(used));
            ++reordered;
        }
    appendBuffer(doc, std::move(bin));
    return reordered;
}

// Compresses the views of a repacked document. The compressed streams and the raw views go into
// buffer 0; the views' own buffer becomes the fallback buffer 1, which has no data (see
// meshopt_io.h for the layout the extension prescribes).
void meshoptPass(Document& doc, const std::vector<ViewInfo>& info, bool filters, CompressStats& stats) {
    Json& json = doc.json;
    if (!json.contains("bufferViews")) return;
    Json& views = json["bufferViews"];
    std::vector<uint8_t> bin;
    uint64_t fallback = 0;
    const std::vector<uint8_t>& old = doc.buffers[0];
    auto align = [](std::vector<uint8_t>& b) {
        while (b.size() % 4) b.push_back(0);
    };
    for (size_t v = 0; v < views.size(); ++v) {
        Json& view = views[v];
        uint64_t offset = view.value("byteOffset", uint64_t(0)), length = view["byteLength"].get<uint64_t>();
        const uint8_t* data = old.data() + offset;
        const ViewInfo& vi = info[v];
        MeshoptEncoded enc;
        bool compressed = false;
        if (filters && vi.unit_vectors && vi.elem == 4 && vi.count > 0) {
            // --quantize: 8-bit normals/tangents through the OCTAHEDRAL filter (8 bits): two octahedral
            // coordinates instead of three components compress better. The accessor then holds
            // the filter's decoded form, which the parent view describes (the fallback has no data).
            std::vector<float> f(size_t(vi.count) * 4);
            for (size_t i = 0; i < f.size(); ++i) f[i] = std::max(-1.0f, float(int8_t(data[i])) / 127.0f);
            int components = json["accessors"][size_t(vi.accessor)]["type"] == "VEC4" ? 4 : 3;
            if (components == 3)
                for (size_t i = 0; i < size_t(vi.count); ++i) f[i * 4 + 3] = 0.0f;
            MeshoptFiltered filtered = filterMeshoptAttributes(f.data(), size_t(vi.count), 4, MeshoptFilter::Octahedral, 8);
            Json& acc = json["accessors"][size_t(vi.accessor)];
            if (acc.contains("min") || acc.contains("max")) {  // bounds of what a reader decodes
                AccessorData d;
                d.component_type = kGltfByte;
                d.components = uint32_t(components);
                d.elem_size = uint32_t(components);
                d.count = size_t(vi.count);
                d.normalized = true;
                d.type = components == 4 ? "VEC4" : "VEC3";
                d.bytes.resize(d.count * d.elem_size);
                for (size_t i = 0; i < d.count; ++i) memcpy(&d.bytes[i * d.elem_size], &filtered.decoded[i * 4], d.elem_size);
                setBounds(acc, d);
            }
            enc = encodeMeshoptAttributes(filtered.encoded.data(), size_t(vi.count), 4, MeshoptFilter::Octahedral);
            compressed = true;
        } else if ((vi.use & kVertex) || ((vi.use & kData) && vi.elem % 4 == 0)) {
            if (vi.elem % 4 == 0 && vi.elem <= 256 && vi.count > 0) {
                enc = encodeMeshoptAttributes(data, size_t(vi.count), vi.elem);
                compressed = true;
            }
        } else if (vi.use & (kTriangleIndices | kOtherIndices)) {
            if ((vi.elem == 2 || vi.elem == 4) && vi.count > 0) {
                std::vector<uint32_t> idx(size_t(vi.count));
                for (size_t i = 0; i < idx.size(); ++i) {
                    if (vi.elem == 2) {
                        uint16_t x;
                        memcpy(&x, data + 2 * i, 2);
                        idx[i] = x;
                    } else {
                        memcpy(&idx[i], data + 4 * i, 4);
                    }
                }
                bool triangles = vi.use == kTriangleIndices && vi.count % 3 == 0;
                enc = encodeMeshoptIndices(idx.data(), idx.size(), vi.elem, triangles ? MeshoptMode::Triangles : MeshoptMode::Indices);
                compressed = true;
            }
        }
        if (!compressed) {
            align(bin);
            view["byteOffset"] = bin.size();
            bin.insert(bin.end(), data, data + length);
            continue;
        }
        align(bin);
        enc.extension["buffer"] = 0;
        enc.extension["byteOffset"] = bin.size();
        bin.insert(bin.end(), enc.bytes.begin(), enc.bytes.end());
        fallback = (fallback + 3) & ~uint64_t(3);
        view["buffer"] = 1;
        view["byteOffset"] = fallback;
        fallback += length;
        view["extensions"]["EXT_meshopt_compression"] = std::move(enc.extension);
        ++stats.meshopt_views;
    }
    align(bin);
    if (!stats.meshopt_views) return;
    for (Json& view : views)
        if (!view.contains("extensions")) view["buffer"] = 0;
    json["buffers"][0]["byteLength"] = bin.size();
    json["buffers"].push_back(Json{{"byteLength", fallback}, {"extensions", {{"EXT_meshopt_compression", {{"fallback", true}}}}}});
    doc.buffers = {std::move(bin), {}};
    // The fallback buffer holds no data, so a reader without the extension cannot show the file.
    addExtensionName(json, "extensionsUsed", "EXT_meshopt_compression");
    addExtensionName(json, "extensionsRequired", "EXT_meshopt_compression");
}

}  // namespace

CompressStats compressDocument(Document& doc, const std::vector<MeshGroup>& groups, const LodOptions& options,
                               std::vector<std::string>& warnings) {
    auto start = std::chrono::steady_clock::now();
    CompressStats stats;
    std::set<int64_t> unit_vectors;  // accessors --quantize made of NORMAL / TANGENT
    if (options.quantize) quantizePass(doc, groups, warnings, stats, &unit_vectors);
    if (options.draco) dracoPass(doc, groups, options, warnings, stats);
    std::string unknown = unknownExtension(doc.json);
    if (!unknown.empty()) {
        // Renumbering could break that extension's references: keep every object and byte.
        warnings.push_back(doc.path + ": extension " + unknown +
                           " may refer to accessors or bufferViews: unused data is kept" +
                           (options.meshopt ? " and EXT_meshopt_compression is not applied" : ""));
    } else {
        if (options.meshopt) reorderForMeshopt(doc, unit_vectors);
        std::vector<ViewInfo> info = repack(doc, unit_vectors);
        if (options.meshopt && !doc.buffers.empty()) meshoptPass(doc, info, options.quantize, stats);
    }
    stats.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return stats;
}

}  // namespace gltflod
