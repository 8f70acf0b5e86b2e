// Hard and soft vertex attributes of a mesh for the simplifier (see attribute_seams.h).
#include "attribute_seams.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

namespace gltflod {
namespace {

// What a material reads: the texture coordinate sets of its textures (core and extensions, with
// KHR_texture_transform's override), whether it is lit and whether it needs tangents.
struct MaterialUse {
    std::vector<int64_t> texcoords;
    int64_t primary = -1;  // the base colour texture's set, else the lowest used
    bool normals = true;
    bool tangents = false;
};

int64_t texCoordOf(const Json& info) {
    int64_t set = 0;
    if (const Json* tc = member(info, "texCoord"))
        if (tc->is_number_integer()) set = tc->get<int64_t>();
    if (const Json* ext = member(info, "extensions"))
        if (const Json* tt = member(*ext, "KHR_texture_transform"))
            if (const Json* tc = member(*tt, "texCoord"))
                if (tc->is_number_integer()) set = tc->get<int64_t>();
    return set;
}

bool endsWith(const std::string& s, const char* suffix) {
    size_t n = strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// Every object under a key "...Texture" is a textureInfo; the walk is bounded by the depth
// limit, which materials never come near.
void walkMaterial(const Json& j, MaterialUse& use, int depth) {
    if (!j.is_object() || depth > 8) return;
    for (auto it = j.begin(); it != j.end(); ++it) {
        if (!it.value().is_object()) continue;
        if (endsWith(it.key(), "Texture")) {
            int64_t set = texCoordOf(it.value());
            if (set >= 0 && set < 64) use.texcoords.push_back(set);
            if (it.key() == "baseColorTexture" || it.key() == "diffuseTexture") use.primary = set;
            if (it.key() == "normalTexture" || it.key() == "clearcoatNormalTexture") use.tangents = true;
        }
        if (it.key() == "KHR_materials_anisotropy") use.tangents = true;
        walkMaterial(it.value(), use, depth + 1);
    }
}

MaterialUse materialUse(const Json* material) {
    MaterialUse use;
    if (!material || !material->is_object()) return use;
    walkMaterial(*material, use, 0);
    if (const Json* ext = member(*material, "extensions"))
        if (member(*ext, "KHR_materials_unlit")) use.normals = use.tangents = false;
    std::sort(use.texcoords.begin(), use.texcoords.end());
    use.texcoords.erase(std::unique(use.texcoords.begin(), use.texcoords.end()), use.texcoords.end());
    if (use.primary < 0 && !use.texcoords.empty()) use.primary = use.texcoords.front();
    return use;
}

// Component j of element i as the float the spec defines (normalized integers scaled).
float asFloat(const AccessorData& a, size_t i, uint32_t j) {
    double v = rawComponent(a, i, j);
    if (a.normalized) {
        switch (a.component_type) {
            case 5120: v = std::max(v / 127.0, -1.0); break;
            case 5121: v /= 255.0; break;
            case 5122: v = std::max(v / 32767.0, -1.0); break;
            case 5123: v /= 65535.0; break;
            default: break;
        }
    }
    return float(v);
}

// One attribute that tells wedges apart: exact bytes, or floats within a tolerance.
struct HardStream {
    const AccessorData* data;
    float tolerance;  // < 0: compare bytes
};

bool sameElement(const HardStream& h, size_t a, size_t b) {
    const AccessorData& d = *h.data;
    if (h.tolerance < 0) return memcmp(&d.bytes[a * d.elem_size], &d.bytes[b * d.elem_size], d.elem_size) == 0;
    for (uint32_t j = 0; j < d.components; ++j)
        if (!(std::fabs(asFloat(d, a, j) - asFloat(d, b, j)) <= h.tolerance)) return false;
    return true;
}

bool startsWith(const std::string& s, const char* prefix) { return s.compare(0, strlen(prefix), prefix) == 0; }

int64_t setNumber(const std::string& name, const char* prefix) {
    if (!startsWith(name, prefix)) return -1;
    const char* p = name.c_str() + strlen(prefix);
    if (!*p) return -1;
    int64_t n = 0;
    for (; *p; ++p) {
        if (*p < '0' || *p > '9' || n > 1000) return -1;
        n = n * 10 + (*p - '0');
    }
    return n;
}

// Wedges at one position are compared with at most this many classes; beyond it (a pathological
// pile of vertices on one point) each further wedge is a class of its own, which only locks.
constexpr size_t kMaxClassesPerPosition = 64;

}  // namespace

SeamData buildSeamData(const std::vector<SeamPrimitive>& prims, const std::vector<float>& positions, float diagonal,
                       bool keep_seams) {
    SeamData out;
    size_t n = positions.size() / 3;
    if (n == 0) return out;
    std::vector<uint32_t> prim_of(n, 0);
    std::vector<std::vector<HardStream>> hard(prims.size());
    std::vector<MaterialUse> uses(prims.size());
    bool any_normal = false, any_tangent = false, any_color = false, any_uv = false;
    for (size_t p = 0; p < prims.size(); ++p) {
        const SeamPrimitive& sp = prims[p];
        for (uint32_t i = 0; i < sp.vertex_count; ++i) prim_of[sp.base + i] = uint32_t(p);
        MaterialUse& use = uses[p];
        use = materialUse(sp.material);
        for (const auto& [name, data] : sp.attributes) {
            if (name == "POSITION") continue;
            if (keep_seams) {
                hard[p].push_back({data, -1.0f});
                continue;
            }
            int64_t uv = setNumber(name, "TEXCOORD_");
            if (uv >= 0) {
                if (std::binary_search(use.texcoords.begin(), use.texcoords.end(), uv)) hard[p].push_back({data, 1.0f / 8192});
                if (uv == use.primary) any_uv = true;
            } else if (startsWith(name, "JOINTS_") || startsWith(name, "_")) {
                hard[p].push_back({data, -1.0f});
            } else if (startsWith(name, "WEIGHTS_")) {
                hard[p].push_back({data, 1e-3f});
            } else if (name == "NORMAL") {
                any_normal |= use.normals;
            } else if (name == "TANGENT") {
                any_tangent |= use.tangents;
            } else if (name == "COLOR_0") {
                any_color = true;
            }
        }
        for (const auto& target : sp.targets)
            for (const auto& [name, data] : target)
                if (keep_seams)
                    hard[p].push_back({data, -1.0f});
                else if (name == "POSITION")
                    hard[p].push_back({data, 1e-5f * diagonal});
    }

    // Classes: group the vertices by exact position (bit patterns, as the simplifier welds), then
    // give each wedge the first earlier wedge of the group it is compatible with.
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    auto bits = [&](uint32_t v, int k) {
        uint32_t b;
        memcpy(&b, &positions[3 * size_t(v) + k], 4);
        return b == 0x80000000u ? 0u : b;  // -0.0 is +0.0, as the simplifier welds
    };
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        for (int k = 0; k < 3; ++k)
            if (bits(a, k) != bits(b, k)) return bits(a, k) < bits(b, k);
        return a < b;
    });
    out.vertex_class.resize(n);
    std::vector<uint32_t> reps;
    for (size_t i = 0; i < n;) {
        size_t j = i;
        while (j < n && bits(order[j], 0) == bits(order[i], 0) && bits(order[j], 1) == bits(order[i], 1) &&
               bits(order[j], 2) == bits(order[i], 2))
            ++j;
        reps.clear();
        for (size_t g = i; g < j; ++g) {
            uint32_t v = order[g], cls = v;
            for (uint32_t r : reps) {
                if (prim_of[r] != prim_of[v]) continue;
                const SeamPrimitive& sp = prims[prim_of[v]];
                bool same = true;
                for (const HardStream& h : hard[prim_of[v]])
                    if (!(same = sameElement(h, v - sp.base, r - sp.base))) break;
                if (same) {
                    cls = r;
                    break;
                }
            }
            if (cls == v && reps.size() < kMaxClassesPerPosition) reps.push_back(v);
            out.vertex_class[v] = cls;
            out.classes += cls == v ? 1 : 0;
        }
        i = j;
    }
    if (keep_seams) return out;

    // Soft attributes, scaled so that a squared distance is a shading error: unit normals as they
    // are (|n1 - n2|^2 = 2 (1 - cos)), tangents at half that weight (they tilt a normal map's
    // detail, not the whole shading) with the handedness counted fully, colours in [0, 1].
    size_t normal_at = 0, tangent_at = any_normal ? 3 : 0, color_at = tangent_at + (any_tangent ? 4 : 0);
    out.attribute_count = color_at + (any_color ? 4 : 0);
    if (out.attribute_count) out.attributes.assign(n * out.attribute_count, 0.0f);
    if (any_uv) out.uvs.assign(n * 2, std::numeric_limits<float>::quiet_NaN());
    for (size_t p = 0; p < prims.size(); ++p) {
        const SeamPrimitive& sp = prims[p];
        const MaterialUse& use = uses[p];
        for (const auto& [name, data] : sp.attributes) {
            const AccessorData& d = *data;
            for (uint32_t i = 0; i < sp.vertex_count; ++i) {
                float* a = out.attribute_count ? &out.attributes[size_t(sp.base + i) * out.attribute_count] : nullptr;
                if (name == "NORMAL" && any_normal && use.normals && d.components >= 3) {
                    float x = asFloat(d, i, 0), y = asFloat(d, i, 1), z = asFloat(d, i, 2);
                    float l = std::sqrt(x * x + y * y + z * z);
                    if (l > 0 && std::isfinite(l)) a[normal_at] = x / l, a[normal_at + 1] = y / l, a[normal_at + 2] = z / l;
                } else if (name == "TANGENT" && any_tangent && use.tangents && d.components >= 4) {
                    float x = asFloat(d, i, 0), y = asFloat(d, i, 1), z = asFloat(d, i, 2), w = asFloat(d, i, 3);
                    float l = std::sqrt(x * x + y * y + z * z);
                    if (l > 0 && std::isfinite(l)) {
                        const float s = std::sqrt(0.5f);
                        a[tangent_at] = s * x / l, a[tangent_at + 1] = s * y / l, a[tangent_at + 2] = s * z / l;
                        a[tangent_at + 3] = w < 0 ? -1.0f : 1.0f;
                    }
                } else if (name == "COLOR_0" && any_color && d.components >= 3) {
                    for (uint32_t k = 0; k < 4; ++k) {
                        float c = k < d.components ? asFloat(d, i, k) : 1.0f;
                        a[color_at + k] = std::isfinite(c) ? c : 0.0f;
                    }
                } else if (any_uv && use.primary >= 0 && name == "TEXCOORD_" + std::to_string(use.primary) &&
                           d.components >= 2) {
                    out.uvs[size_t(sp.base + i) * 2] = asFloat(d, i, 0);
                    out.uvs[size_t(sp.base + i) * 2 + 1] = asFloat(d, i, 1);
                }
            }
        }
    }
    return out;
}

}  // namespace gltflod
