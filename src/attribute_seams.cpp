// Vertex classes and soft attributes of a mesh for the simplifier (see attribute_seams.h).
#include "attribute_seams.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

namespace gltflod {
namespace {

// Component j of element i as the float the glTF spec defines (normalized integers scaled).
float asFloat(const SeamStream& a, size_t i, uint32_t j) {
    const uint8_t* p = a.bytes + i * a.elem_size;
    double v;
    switch (a.component) {
        case SeamComponent::kInt8: v = double(int8_t(p[j])); break;
        case SeamComponent::kUint8: v = double(p[j]); break;
        case SeamComponent::kInt16: { int16_t x; memcpy(&x, p + 2 * j, 2); v = x; break; }
        case SeamComponent::kUint16: { uint16_t x; memcpy(&x, p + 2 * j, 2); v = x; break; }
        case SeamComponent::kUint32: { uint32_t x; memcpy(&x, p + 4 * j, 4); v = x; break; }
        default: { float x; memcpy(&x, p + 4 * j, 4); v = x; break; }
    }
    if (a.normalized) {
        switch (a.component) {
            case SeamComponent::kInt8: v = std::max(v / 127.0, -1.0); break;
            case SeamComponent::kUint8: v /= 255.0; break;
            case SeamComponent::kInt16: v = std::max(v / 32767.0, -1.0); break;
            case SeamComponent::kUint16: v /= 65535.0; break;
            default: break;
        }
    }
    return float(v);
}

bool sameElement(const HardStream& h, size_t a, size_t b) {
    const SeamStream& d = h.stream;
    if (h.tolerance < 0) return memcmp(d.bytes + a * d.elem_size, d.bytes + b * d.elem_size, d.elem_size) == 0;
    for (uint32_t j = 0; j < d.components; ++j)
        if (!(std::fabs(asFloat(d, a, j) - asFloat(d, b, j)) <= h.tolerance)) return false;
    return true;
}

// Wedges at one position are compared with at most this many classes; beyond it (a pathological
// pile of vertices on one point) each further wedge is a class of its own, which only locks.
constexpr size_t kMaxClassesPerPosition = 64;

}  // namespace

SeamData buildSeamData(const std::vector<SeamPrimitive>& prims, const std::vector<float>& positions) {
    SeamData out;
    size_t n = positions.size() / 3;
    if (n == 0) return out;
    std::vector<uint32_t> prim_of(n, 0);
    bool any_normal = false, any_tangent = false, any_color = false, any_uv = false;
    for (size_t p = 0; p < prims.size(); ++p) {
        const SeamPrimitive& sp = prims[p];
        for (uint32_t i = 0; i < sp.vertex_count; ++i) prim_of[sp.base + i] = uint32_t(p);
        any_normal |= sp.normal.bytes != nullptr;
        any_tangent |= sp.tangent.bytes != nullptr;
        any_color |= sp.color.bytes != nullptr;
        any_uv |= sp.uv.bytes != nullptr;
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
                for (const HardStream& h : sp.hard)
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

    // Soft attributes, scaled so that a squared distance is a shading error: unit normals as they
    // are (|n1 - n2|^2 = 2 (1 - cos)), tangents at half that weight (they tilt a normal map's
    // detail, not the whole shading) with the handedness counted fully, colours in [0, 1].
    size_t normal_at = 0, tangent_at = any_normal ? 3 : 0, color_at = tangent_at + (any_tangent ? 4 : 0);
    out.attribute_count = color_at + (any_color ? 4 : 0);
    if (out.attribute_count) out.attributes.assign(n * out.attribute_count, 0.0f);
    if (any_uv) out.uvs.assign(n * 2, std::numeric_limits<float>::quiet_NaN());
    for (const SeamPrimitive& sp : prims) {
        for (uint32_t i = 0; i < sp.vertex_count; ++i) {
            float* a = out.attribute_count ? &out.attributes[size_t(sp.base + i) * out.attribute_count] : nullptr;
            if (const SeamStream& d = sp.normal; d.bytes && d.components >= 3) {
                float x = asFloat(d, i, 0), y = asFloat(d, i, 1), z = asFloat(d, i, 2);
                float l = std::sqrt(x * x + y * y + z * z);
                if (l > 0 && std::isfinite(l)) a[normal_at] = x / l, a[normal_at + 1] = y / l, a[normal_at + 2] = z / l;
            }
            if (const SeamStream& d = sp.tangent; d.bytes && d.components >= 4) {
                float x = asFloat(d, i, 0), y = asFloat(d, i, 1), z = asFloat(d, i, 2), w = asFloat(d, i, 3);
                float l = std::sqrt(x * x + y * y + z * z);
                if (l > 0 && std::isfinite(l)) {
                    const float s = std::sqrt(0.5f);
                    a[tangent_at] = s * x / l, a[tangent_at + 1] = s * y / l, a[tangent_at + 2] = s * z / l;
                    a[tangent_at + 3] = w < 0 ? -1.0f : 1.0f;
                }
            }
            if (const SeamStream& d = sp.color; d.bytes && d.components >= 3) {
                for (uint32_t k = 0; k < 4; ++k) {
                    float c = k < d.components ? asFloat(d, i, k) : 1.0f;
                    a[color_at + k] = std::isfinite(c) ? c : 0.0f;
                }
            }
            if (const SeamStream& d = sp.uv; d.bytes && d.components >= 2) {
                out.uvs[size_t(sp.base + i) * 2] = asFloat(d, i, 0);
                out.uvs[size_t(sp.base + i) * 2 + 1] = asFloat(d, i, 1);
            }
        }
    }
    return out;
}

}  // namespace gltflod
