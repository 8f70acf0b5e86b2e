// KHR_mesh_quantization for --quantize: positions on one grid per mesh group (dequantization on
// the nodes or folded into the skin), normals and tangents as bytes, texture coordinates as
// shorts (on a grid per material class under a KHR_texture_transform), skin weights as bytes
// keeping their sum, rotation keyframes as shorts.
#include "compress.h"

#include "draco_io.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

namespace gltflod {
namespace {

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

// Morph target NORMAL / TANGENT deltas (float VEC3) as normalized bytes, round to nearest, when
// every value lies in [-1, 1] (KHR_mesh_quantization allows them; larger deltas stay float).
// The error, half of 1/127, is the base vectors' own. Not unit vectors: no octahedral filter.
bool quantizeUnitDeltas(const AccessorData& a, AccessorData& q) {
    if (a.components != 3) return false;
    const float* v = reinterpret_cast<const float*>(a.bytes.data());
    for (size_t i = 0; i < a.count * 3; ++i)
        if (!(v[i] >= -1.0f && v[i] <= 1.0f)) return false;
    q = a;
    q.component_type = kGltfByte;
    q.normalized = true;
    q.elem_size = 3;
    q.bytes.assign(a.count * 3, 0);
    for (size_t i = 0; i < a.count * 3; ++i) q.bytes[i] = uint8_t(int8_t(std::round(v[i] * 127.0f)));
    return true;
}

// Quantized POSITION deltas (signed shorts) as signed bytes when every value fits.
AccessorData narrowDeltas(const AccessorData& d) {
    size_t n = d.count * 3;
    std::vector<int16_t> k(n);
    memcpy(k.data(), d.bytes.data(), n * 2);
    for (int16_t x : k)
        if (x < -127 || x > 127) return d;
    AccessorData q = d;
    q.component_type = kGltfByte;
    q.elem_size = 3;
    q.bytes.resize(n);
    for (size_t i = 0; i < n; ++i) q.bytes[i] = uint8_t(int8_t(k[i]));
    return q;
}

// Float texture coordinates in [0, 1] on the fixed 12-bit grid, stored as normalized unsigned
// shorts (the grid value k becomes round(k * 65535 / 4095), so it decodes to k / 4095 within
// 2^-17), for the UVs planTexcoords (below) leaves without a grid of their own. Coordinates
// outside [0, 1] then stay float (returns false).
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

// Texture coordinates on a grid of their own, as gltfpack -cc has them: the grid values k are
// stored as they are (normalized unsigned shorts k / 65535) and a KHR_texture_transform on each
// texture reading the set maps them back (uv = offset + k x step). Small values compress far
// better than the spread round(k x 65535 / 4095) of the fixed [0, 1] grid (FlightHelmet's UVs:
// 154 KB before, 110 KB after, gltfpack 106 KB), and coordinates outside [0, 1] (tiling) are
// quantized too. The step is 1 / 4095, the fixed grid's (its points too, the offset snapped to
// it), or range / 65535 when the range is above 16: never coarser than that grid within 16 tiles.
struct UvGrid {
    double offset[2] = {0, 0}, step[2] = {0, 0};
};

// One grid per material class (materials sharing a UV accessor, or variants of one primitive)
// and set. A class set gets none, and keeps the fixed grid or floats, when the transform could
// be wrong or cannot be written: no texture of the class reads the set, a primitive without
// material or under two sets uses one of its accessors, one is not float VEC2 or has a value
// that is not finite, a morph target moves the set, or the document animates properties
// (KHR_animation_pointer, which could target a texture transform).
struct UvPlan {
    std::map<int64_t, UvGrid> accessors;                         // TEXCOORD accessor -> its grid
    std::map<std::pair<size_t, int64_t>, UvGrid> materials;      // (material, set) -> the grid
};

// Union-find: the root of i's class, halving the path on the way.
size_t findRoot(std::vector<size_t>& parent, size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
}

UvPlan planTexcoords(Document& doc) {
    UvPlan plan;
    Json& json = doc.json;
    if (!json.contains("materials") || !json["materials"].is_array()) return plan;
    if (const Json* used = member(json, "extensionsUsed"))
        for (const Json& e : *used)
            if (e == "KHR_animation_pointer") return plan;
    size_t materials = json["materials"].size();
    std::vector<size_t> parent(materials);
    for (size_t i = 0; i < materials; ++i) parent[i] = i;
    auto materialsOf = [&](const Json& prim) {
        std::vector<size_t> out;
        int64_t m = prim.contains("material") && prim["material"].is_number_integer() ? prim["material"].get<int64_t>() : -1;
        if (m >= 0 && size_t(m) < materials) out.push_back(size_t(m));
        if (const Json* ext = member(prim, "extensions"))
            if (const Json* var = member(*ext, "KHR_materials_variants"))
                if (const Json* maps = member(*var, "mappings"); maps && maps->is_array())
                    for (const Json& mp : *maps)
                        if (const Json* mm = member(mp, "material"); mm && mm->is_number_integer() && mm->get<int64_t>() >= 0 &&
                                                                      size_t(mm->get<int64_t>()) < materials)
                            out.push_back(size_t(mm->get<int64_t>()));
        return out;
    };
    // Classes: the materials of one primitive, and those of primitives sharing a UV accessor.
    std::map<int64_t, size_t> first_material;
    std::set<int64_t> bare;  // UV accessors a primitive without material uses
    for (const Json& mesh : json["meshes"])
        for (const Json& prim : mesh["primitives"]) {
            std::vector<size_t> ms = materialsOf(prim);
            for (size_t i = 1; i < ms.size(); ++i) parent[findRoot(parent, ms[i])] = findRoot(parent, ms[0]);
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                if (setNumber(it.key(), "TEXCOORD_") < 0) continue;
                int64_t a = accessorIndex(it.value());
                if (ms.empty()) {
                    bare.insert(a);
                    continue;
                }
                auto [f, fresh] = first_material.emplace(a, ms[0]);
                if (!fresh) parent[findRoot(parent, f->second)] = findRoot(parent, ms[0]);
            }
        }
    struct ClassSet {
        bool ok = true, read = false;
        double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
    };
    std::map<std::pair<size_t, int64_t>, ClassSet> sets;  // (class root, set)
    std::map<int64_t, std::pair<size_t, int64_t>> use;    // accessor -> its first class set
    for (const Json& mesh : json["meshes"])
        for (const Json& prim : mesh["primitives"]) {
            std::vector<size_t> ms = materialsOf(prim);
            if (ms.empty()) continue;
            size_t root = findRoot(parent, ms[0]);
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                int64_t set = setNumber(it.key(), "TEXCOORD_");
                if (set < 0) continue;
                int64_t a = accessorIndex(it.value());
                std::pair<size_t, int64_t> key{root, set};
                ClassSet& cs = sets[key];
                auto [u, fresh] = use.emplace(a, key);
                if (!fresh && u->second != key) cs.ok = sets[u->second].ok = false;  // neither gets a grid
                if (bare.count(a)) cs.ok = false;
            }
            if (prim.contains("targets"))
                for (const Json& t : prim["targets"])
                    for (auto it = t.begin(); it != t.end(); ++it)
                        if (int64_t set = setNumber(it.key(), "TEXCOORD_"); set >= 0) sets[{root, set}].ok = false;
        }
    for (size_t m = 0; m < materials; ++m)
        forEachTextureInfo(json["materials"][m], [&](const Json& info, const std::string&) {
            auto it = sets.find({findRoot(parent, m), textureInfoSet(info)});
            if (it != sets.end() && member(info, "index")) it->second.read = true;
        });
    for (const auto& [a, key] : use) {
        ClassSet& cs = sets[key];
        if (!cs.ok) continue;
        const AccessorData& d = elements(doc, a);
        if (d.component_type != kGltfFloat || d.components != 2) {
            cs.ok = false;
            continue;
        }
        const float* v = reinterpret_cast<const float*>(d.bytes.data());
        for (size_t i = 0; i < d.count * 2 && cs.ok; ++i) {
            if (!std::isfinite(v[i])) cs.ok = false;
            cs.lo[i % 2] = std::min(cs.lo[i % 2], double(v[i]));
            cs.hi[i % 2] = std::max(cs.hi[i % 2], double(v[i]));
        }
    }
    std::map<std::pair<size_t, int64_t>, UvGrid> grids;
    for (const auto& [key, cs] : sets) {
        if (!cs.ok || !cs.read || cs.lo[0] > cs.hi[0]) continue;
        UvGrid g;
        for (int c = 0; c < 2; ++c) {
            const double fine = 1.0 / double((1u << kTexcoordBits) - 1);
            g.offset[c] = std::floor(cs.lo[c] / fine) * fine;
            g.step[c] = fine;
            if ((cs.hi[c] - g.offset[c]) / fine > 65535.0 - 1.0) {  // more than 16 tiles: 16 bits over the range
                g.offset[c] = cs.lo[c];
                g.step[c] = (cs.hi[c] - cs.lo[c]) / 65535.0;
            }
        }
        grids.emplace(key, g);
    }
    for (const auto& [a, key] : use)
        if (auto g = grids.find(key); g != grids.end()) plan.accessors.emplace(a, g->second);
    for (size_t m = 0; m < materials; ++m)
        for (const auto& [key, g] : grids)
            if (key.first == findRoot(parent, m)) plan.materials.emplace(std::make_pair(m, key.second), g);
    return plan;
}

// u -> k = round((u - offset) / step), stored as the normalized unsigned short k.
AccessorData quantizeTexcoordOnGrid(const AccessorData& a, const UvGrid& g) {
    AccessorData q = a;
    q.component_type = kGltfUnsignedShort;
    q.normalized = true;
    q.elem_size = 4;
    q.bytes.assign(a.count * 4, 0);
    const float* v = reinterpret_cast<const float*>(a.bytes.data());
    for (size_t i = 0; i < a.count * 2; ++i) {
        double k = std::round((double(v[i]) - g.offset[i % 2]) / g.step[i % 2]);
        uint16_t x = uint16_t(std::min(65535.0, std::max(0.0, k)));
        memcpy(&q.bytes[i * 2], &x, 2);
    }
    return q;
}

// A JSON number, or fallback when it is something else.
double numberOr(const Json& j, double fallback) { return j.is_number() ? j.get<double>() : fallback; }

// Composes the grid's dequantization (uv = offset + k / 65535 x 65535 step) under each texture
// transform of the material that reads the set: glTF's T(uv) = O + R (S uv) becomes
// (O + R (S offset)) + R ((S 65535 step) k / 65535), the rotation kept.
void writeUvTransforms(Json& material, size_t m, const UvPlan& plan) {
    forEachTextureInfo(material, [&](Json& info, const std::string&) {
        auto it = plan.materials.find({m, textureInfoSet(info)});
        if (it == plan.materials.end()) return;
        const UvGrid& g = it->second;
        Json& tt = info["extensions"]["KHR_texture_transform"];
        if (!tt.is_object()) tt = Json::object();
        double o[2] = {0, 0}, sc[2] = {1, 1}, r = 0;
        if (const Json* off = member(tt, "offset"); off && off->is_array() && off->size() == 2)
            o[0] = numberOr((*off)[0], 0), o[1] = numberOr((*off)[1], 0);
        if (const Json* s = member(tt, "scale"); s && s->is_array() && s->size() == 2) sc[0] = numberOr((*s)[0], 1), sc[1] = numberOr((*s)[1], 1);
        if (const Json* rot = member(tt, "rotation")) r = numberOr(*rot, 0);
        double so[2] = {sc[0] * g.offset[0], sc[1] * g.offset[1]};
        double c = std::cos(r), s = std::sin(r);
        tt["offset"] = {o[0] + c * so[0] - s * so[1], o[1] + s * so[0] + c * so[1]};
        tt["scale"] = {sc[0] * g.step[0] * 65535.0, sc[1] * g.step[1] * 65535.0};
    });
}

// Float WEIGHTS_n of a primitive as normalized unsigned bytes (8 bits, core glTF), rounded by
// roundWeights over all sets together so every vertex's weights still sum to one. Sets already
// stored as integers, or with values outside [0, 1], stay as they are. Returns true when it
// quantized them.
bool quantizeWeightSets(Document& doc, Json& prim, std::map<int64_t, int64_t>& done) {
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
        sets.push_back(elements(doc, a));
        const AccessorData& d = sets.back();
        if (d.component_type != kGltfFloat || d.components != 4 || d.count != sets[0].count) return false;
        const float* v = reinterpret_cast<const float*>(d.bytes.data());
        for (size_t i = 0; i < d.count * 4; ++i)
            if (!weightOnGrid(v[i])) return false;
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
        int64_t n = addAttribute(doc, q[s], hasBounds(doc, sources[s]));
        done[sources[s]] = n;
        prim["attributes"][names[s]] = n;
    }
    return true;
}

// Whether every float WEIGHTS_n of every primitive of the group can go on the 8-bit grid: the
// group's weights are quantized all together or not at all, one grid per mesh and its levels.
bool groupWeightsOnGrid(Document& doc, const MeshGroup& group) {
    for (int64_t m : group)
        for (const Json& prim : doc.json["meshes"][size_t(m)]["primitives"]) {
            if (!prim.contains("attributes")) continue;
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                if (!startsWith(it.key(), "WEIGHTS_")) continue;
                const AccessorData& d = elements(doc, accessorIndex(it.value()));
                if (d.component_type != kGltfFloat) continue;
                const float* v = reinterpret_cast<const float*>(d.bytes.data());
                for (size_t i = 0; i < d.count * d.components; ++i)
                    if (!weightOnGrid(v[i])) return false;
            }
        }
    return true;
}

// The node's local transform M becomes M x D, D = translate(offset) x scale(s) the
// dequantization. A matrix is multiplied out; for TRS, T R S translate(o) s = translate(T + R (S o))
// R (S s), so the rotation stays and the node keeps TRS form (and its validity).
void composeDequantization(Json& node, const PositionGrid& grid) {
    const double s = grid.node_scale, o[3] = {grid.offset[0], grid.offset[1], grid.offset[2]};
    if (const Json* mj = member(node, "matrix"); mj && mj->is_array() && mj->size() == 16) {
        double m[16];
        for (int i = 0; i < 16; ++i) m[i] = numberOr((*mj)[size_t(i)], 0);  // column-major
        double t[3];
        for (int r = 0; r < 3; ++r) t[r] = m[12 + r] + m[r] * o[0] + m[4 + r] * o[1] + m[8 + r] * o[2];
        Json out = Json::array();
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 4; ++r) out.push_back(m[c * 4 + r] * s);
        out.insert(out.end(), {t[0], t[1], t[2], m[15]});
        node["matrix"] = out;
        return;
    }
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, sc[3] = {1, 1, 1};
    if (const Json* j = member(node, "translation"); j && j->is_array() && j->size() == 3)
        for (int k = 0; k < 3; ++k) t[k] = numberOr((*j)[size_t(k)], 0);
    if (const Json* j = member(node, "rotation"); j && j->is_array() && j->size() == 4)
        for (int k = 0; k < 4; ++k) q[k] = numberOr((*j)[size_t(k)], k == 3 ? 1 : 0);
    if (const Json* j = member(node, "scale"); j && j->is_array() && j->size() == 3)
        for (int k = 0; k < 3; ++k) sc[k] = numberOr((*j)[size_t(k)], 1);
    // v = S o rotated by the unit quaternion (x, y, z, w): v + 2 w (u x v) + 2 u x (u x v).
    double v[3] = {sc[0] * o[0], sc[1] * o[1], sc[2] * o[2]}, u[3] = {q[0], q[1], q[2]}, w = q[3];
    double c1[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    double c2[3] = {u[1] * c1[2] - u[2] * c1[1], u[2] * c1[0] - u[0] * c1[2], u[0] * c1[1] - u[1] * c1[0]};
    for (int k = 0; k < 3; ++k) t[k] += v[k] + 2 * w * c1[k] + 2 * c2[k];
    node["translation"] = {t[0], t[1], t[2]};
    node["scale"] = {sc[0] * s, sc[1] * s, sc[2] * s};
}

// Why the positions of a group cannot be quantized, or "". Unskinned: the dequantization goes on
// the nodes showing the meshes (collected in *nodes). Skinned (skinning ignores node transforms):
// it is folded into the skin's inverse bind matrices (*skin), which needs every node showing the
// meshes to use that one skin and the skin to be used for nothing else.
std::string positionBlocker(const Document& doc, const MeshGroup& group, std::vector<int64_t>* nodes, int64_t* skin) {
    const Json& json = doc.json;
    *skin = -1;
    std::vector<uint8_t> in_group(json["meshes"].size(), 0);
    for (int64_t m : group) in_group[size_t(m)] = 1;
    for (int64_t m : group)
        for (const Json& prim : json["meshes"][size_t(m)]["primitives"])
            if (prim.contains("targets"))
                for (const Json& t : prim["targets"])
                    if (t.contains("POSITION")) {
                        int64_t a = accessorIndex(t["POSITION"]);
                        if (isSparse(doc, a)) return "its morph targets are sparse";
                        if (componentType(doc, a) != kGltfFloat) return "its morph targets are quantized already";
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
        // The dequantization is composed into the node's own transform (composeDequantization);
        // children would inherit it, and an animation would overwrite it.
        if (node.contains("children")) return "nodes[" + std::to_string(i) + "] has children";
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
void foldIntoSkin(Document& doc, int64_t skin, const PositionGrid& grid) {
    Json& sk = doc.json["skins"][size_t(skin)];
    size_t joints = sk["joints"].size();
    std::vector<float> m(joints * 16, 0.0f);
    if (sk.contains("inverseBindMatrices")) {
        // Float MAT4, at least one per joint (validateDocument).
        const AccessorData& d = elements(doc, accessorIndex(sk["inverseBindMatrices"]));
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
    sk["inverseBindMatrices"] = addAccessor(doc, std::move(out), 0, false);
}

// Rotation keyframes (float VEC4 outputs of "rotation" channels) as normalized shorts, which core
// glTF allows: 16 bits per component, half the bytes, error below 2^-16 per component. Samplers
// shared with other paths, with CUBICSPLINE tangents outside [-1, 1], or of implicit zeros stay
// float. Returns the number of accessors quantized.
uint32_t quantizeRotations(Document& doc) {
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
        if (componentType(doc, a) != kGltfFloat) continue;
        // Without a bufferView the keys are implicit zeros (plus sparse values), which the
        // validator does not read as quaternions; written into a view they would be, and a zero
        // quaternion is not unit length. Left as they are.
        if (!member(json["accessors"][size_t(a)], "bufferView")) continue;
        const AccessorData& d = elements(doc, a);
        if (d.type != "VEC4") continue;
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
        done[a] = addAccessor(doc, std::move(q), 0, false);
    }
    for (Json& anim : json["animations"])
        if (anim.contains("samplers"))
            for (Json& sm : anim["samplers"]) {
                auto it = done.find(accessorIndex(sm.value("output", Json())));
                if (it != done.end()) sm["output"] = it->second;
            }
    return uint32_t(done.size());
}

}  // namespace

std::vector<MeshGroup> mergeBySkin(const Json& json, std::vector<MeshGroup> groups) {
    if (!json.contains("nodes") || !json.contains("skins")) return groups;
    std::vector<int64_t> group_of(json["meshes"].size(), -1);
    for (size_t g = 0; g < groups.size(); ++g)
        for (int64_t m : groups[g]) group_of[size_t(m)] = int64_t(g);
    std::vector<size_t> parent(groups.size());
    for (size_t g = 0; g < parent.size(); ++g) parent[g] = g;
    auto find = [&](size_t g) { return findRoot(parent, g); };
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

void quantizePass(Document& doc, const std::vector<MeshGroup>& groups, std::vector<std::string>& warnings, CompressStats& stats) {
    Json& json = doc.json;
    if (!json.contains("meshes")) return;
    bool any = false;
    const UvPlan uv_plan = planTexcoords(doc);
    for (const MeshGroup& group : mergeBySkin(json, allGroups(json, groups))) {
        std::vector<int64_t> nodes;
        int64_t skin = -1;
        std::string blocker = positionBlocker(doc, group, &nodes, &skin);
        // One position grid for the whole group: levels and primitive borders stay crack free.
        std::vector<float> all_positions;
        std::map<int64_t, const AccessorData*> positions;
        for (int64_t m : group)
            for (const Json& prim : json["meshes"][size_t(m)]["primitives"]) {
                if (!prim["attributes"].contains("POSITION")) continue;
                int64_t a = accessorIndex(prim["attributes"]["POSITION"]);
                if (positions.count(a)) continue;
                const AccessorData& d = elements(doc, a);
                if (d.component_type != kGltfFloat) {
                    blocker = "its positions are quantized already";
                    continue;
                }
                all_positions.insert(all_positions.end(), reinterpret_cast<const float*>(d.bytes.data()),
                                     reinterpret_cast<const float*>(d.bytes.data()) + d.count * 3);
                positions.emplace(a, &d);
            }
        // A mesh no node shows has nowhere to put the dequantization transform.
        bool quantize_positions = blocker.empty() && !all_positions.empty() && (!nodes.empty() || skin >= 0);
        PositionGrid grid;
        if (quantize_positions) grid = positionGrid(all_positions.data(), all_positions.size() / 3, 12, kPositionBits);
        all_positions = {};
        // Morph target POSITION deltas live in the same (quantized) space: d / step, as shorts, or
        // as bytes when every value fits (as gltfpack).
        std::map<int64_t, AccessorData> deltas;
        if (quantize_positions)
            for (int64_t m : group)
                for (const Json& prim : json["meshes"][size_t(m)]["primitives"])
                    if (prim.contains("targets"))
                        for (const Json& t : prim["targets"])
                            if (t.contains("POSITION") && !deltas.count(accessorIndex(t["POSITION"]))) {
                                int64_t a = accessorIndex(t["POSITION"]);
                                const AccessorData& d = elements(doc, a);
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
                                if (blocker.empty()) q = narrowDeltas(q);
                                deltas.emplace(a, std::move(q));
                            }
        if (!blocker.empty()) quantize_positions = false;
        if (!blocker.empty() && !positions.empty()) {
            const Json& first = json["meshes"][size_t(group[0])];
            std::string name = first.contains("name") && first["name"].is_string() ? first["name"].get<std::string>() : "";
            warnings.push_back(located(doc.path, item("meshes", group[0]) + " \"" + name + "\"", "positions not quantized because " + blocker));
        }

        std::map<int64_t, int64_t> done;  // old accessor -> new, for accessors shared by primitives
        // Morph deltas apart: one accessor may be both a POSITION and a target's POSITION (the
        // positions and their deltas are different streams then).
        std::map<int64_t, int64_t> done_deltas, done_unit_deltas;
        bool group_quantized = false;
        const bool weights = groupWeightsOnGrid(doc, group);
        for (int64_t m : group)
            for (Json& prim : json["meshes"][size_t(m)]["primitives"]) {
                if (weights && quantizeWeightSets(doc, prim, done)) group_quantized = true;
                if (quantize_positions && prim.contains("targets"))
                    for (Json& t : prim["targets"]) {
                        if (!t.contains("POSITION")) continue;
                        int64_t a = accessorIndex(t["POSITION"]);
                        if (!done_deltas.count(a)) done_deltas[a] = addAttribute(doc, deltas.at(a), true);
                        t["POSITION"] = done_deltas.at(a);
                        group_quantized = true;
                    }
                if (prim.contains("targets"))
                    for (Json& t : prim["targets"])
                        for (const char* sem : {"NORMAL", "TANGENT"}) {
                            if (!t.contains(sem)) continue;
                            int64_t a = accessorIndex(t[sem]);
                            if (auto d = done_unit_deltas.find(a); d != done_unit_deltas.end()) {
                                t[sem] = d->second;
                                continue;
                            }
                            if (componentType(doc, a) != kGltfFloat) continue;
                            AccessorData q;
                            if (!quantizeUnitDeltas(elements(doc, a), q)) continue;
                            done_unit_deltas[a] = addAttribute(doc, std::move(q), hasBounds(doc, a));
                            t[sem] = done_unit_deltas.at(a);
                            group_quantized = true;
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
                    if (componentType(doc, a) != kGltfFloat) continue;
                    bool bounds = sem == "POSITION" || hasBounds(doc, a);
                    AccessorData q;
                    if (sem == "POSITION") {
                        const AccessorData& d = *positions.at(a);
                        std::vector<uint16_t> q4 = quantizePositions(reinterpret_cast<const float*>(d.bytes.data()), d.count, 12, grid);
                        q = d;
                        q.component_type = kGltfUnsignedShort;
                        q.elem_size = 6;
                        q.bytes.resize(d.count * 6);
                        for (size_t i = 0; i < d.count; ++i) memcpy(&q.bytes[i * 6], &q4[i * 4], 6);
                    } else {
                        const AccessorData& d = elements(doc, a);
                        if (unit) {
                            if (d.components != (sem == "NORMAL" ? 3u : 4u)) continue;
                            q = quantizeUnit(d);
                        } else if (auto g = uv_plan.accessors.find(a); g != uv_plan.accessors.end()) {
                            q = quantizeTexcoordOnGrid(d, g->second);
                        } else if (!quantizeTexcoord(d, q)) {
                            continue;
                        }
                    }
                    int64_t n = addAttribute(doc, std::move(q), bounds);
                    newAccessor(doc, n).unit_vectors = unit;
                    done[a] = n;
                    it.value() = n;
                    group_quantized = true;
                }
            }
        if (quantize_positions && skin >= 0) foldIntoSkin(doc, skin, grid);
        if (quantize_positions)
            for (int64_t n : nodes) composeDequantization(json["nodes"][size_t(n)], grid);
        if (group_quantized) {
            stats.quantized_meshes += uint32_t(group.size());
            any = true;
        }
    }
    if (!uv_plan.accessors.empty()) {
        for (size_t m = 0; m < json["materials"].size(); ++m) writeUvTransforms(json["materials"][m], m, uv_plan);
        addExtensionName(json, "extensionsUsed", "KHR_texture_transform");
    }
    stats.quantized_rotations = quantizeRotations(doc);
    if (any) {
        // Integer attributes are not core glTF: a reader must know the extension.
        addExtensionName(json, "extensionsUsed", "KHR_mesh_quantization");
        addExtensionName(json, "extensionsRequired", "KHR_mesh_quantization");
    }
}

// ---------------------------------------------------------------------------------------------
// Position quantization
// ---------------------------------------------------------------------------------------------

PositionGrid positionGrid(const float* positions, size_t vertex_count, size_t positions_stride, uint32_t bits, bool normalized) {
    assert(bits >= 1 && bits <= 16 && positions_stride >= 12);
    PositionGrid grid;
    grid.bits = bits;
    grid.normalized = normalized;
    if (vertex_count == 0) return grid;
    float lo[3], hi[3];
    const uint8_t* base = reinterpret_cast<const uint8_t*>(positions);
    for (size_t i = 0; i < vertex_count; ++i) {
        float p[3];
        std::memcpy(p, base + i * positions_stride, sizeof(p));
        for (int k = 0; k < 3; ++k) {
            lo[k] = i == 0 ? p[k] : std::min(lo[k], p[k]);
            hi[k] = i == 0 ? p[k] : std::max(hi[k], p[k]);
        }
    }
    float range = 0.0f;
    for (int k = 0; k < 3; ++k) {
        grid.offset[k] = lo[k];
        range = std::max(range, hi[k] - lo[k]);
    }
    grid.range = range;
    const double steps = double((1u << bits) - 1);
    // A zero range (one point) keeps scale 1: every q is 0 and the offset alone places it.
    double unit = range > 0.0f ? double(range) / steps : 1.0;
    grid.node_scale = float(normalized ? unit * 65535.0 : unit);
    return grid;
}

std::vector<uint16_t> quantizePositions(const float* positions, size_t vertex_count, size_t positions_stride,
                                        const PositionGrid& grid) {
    assert(grid.bits >= 1 && grid.bits <= 16 && positions_stride >= 12);
    std::vector<uint16_t> q(vertex_count * 4, 0);
    const double steps = double((1u << grid.bits) - 1);
    const double inv = grid.range > 0.0f ? steps / double(grid.range) : 0.0;
    const uint8_t* base = reinterpret_cast<const uint8_t*>(positions);
    for (size_t i = 0; i < vertex_count; ++i) {
        float p[3];
        std::memcpy(p, base + i * positions_stride, sizeof(p));
        for (int k = 0; k < 3; ++k) {
            double v = std::round((double(p[k]) - double(grid.offset[k])) * inv);
            if (!(v >= 0.0)) v = 0.0;  // also NaN
            q[i * 4 + k] = uint16_t(std::min(v, steps));
        }
    }
    return q;
}

}  // namespace gltflod
