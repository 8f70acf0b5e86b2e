// Tests of the Draco codec module (src/gltf/draco_io.{h,cpp}):
//   - encode/decode round trips of a generated grid with POSITION, NORMAL, TEXCOORD_0, COLOR_0
//     (uint8 normalized), JOINTS_0 (uint8), WEIGHTS_0 and a custom _ATTR: every attribute of every
//     vertex within its quantization step (integers exact), the faces unchanged up to renumbering;
//   - sequential encoding keeps the point order (order_preserved, identical indices);
//   - an explicit quantization grid gives bit-identical positions to the shared vertices of two
//     meshes; values outside the grid are refused;
//   - the Khronos Box_Draco sample decodes to its accessors' counts;
//   - link hazard: libdraco.so (which also exports tinygltf) is not loaded, tinygltf symbols come
//     from libtinygltf, and tinygltf still loads a small GLB.
#include "draco_io.h"
#include "gltflod.h"
#include "e2e.h"  // corpusPresent
#include "mesh_load.h"

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <dlfcn.h>
#include <link.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using namespace gltflod;

namespace {

template <typename T>
std::vector<uint8_t> bytesOf(const std::vector<T>& v) {
    std::vector<uint8_t> out(v.size() * sizeof(T));
    if (!v.empty()) std::memcpy(out.data(), v.data(), out.size());
    return out;
}

template <typename T>
const T* as(const DracoAttribute& a) {
    return reinterpret_cast<const T*>(a.data.data());
}

DracoAttribute attribute(const std::string& semantic, int component_type, uint32_t count, bool normalized,
                         std::vector<uint8_t> data) {
    DracoAttribute a;
    a.semantic = semantic;
    a.component_type = component_type;
    a.component_count = count;
    a.normalized = normalized;
    a.data = std::move(data);
    return a;
}

// A wavy (nx+1) x (ny+1) vertex grid starting at column x0, two triangles per cell:
//
//   v(i,j+1) ---- v(i+1,j+1)
//      |        /    |
//      |      /      |
//      |    /        |
//   v(i,j) ------ v(i+1,j)
//
// Vertex (i,j) gets position (i+x0, wave, j) * 0.1, so two grids with overlapping columns share
// bit-identical vertices there.
struct Grid {
    uint32_t vertex_count = 0;
    std::vector<DracoAttribute> attributes;
    std::vector<uint32_t> indices;
};

Grid makeGrid(uint32_t nx, uint32_t ny, uint32_t x0 = 0) {
    Grid g;
    uint32_t w = nx + 1;
    g.vertex_count = w * (ny + 1);
    std::vector<float> pos, nrm, uv, weights, custom;
    std::vector<uint8_t> color, joints;
    for (uint32_t j = 0; j <= ny; ++j)
        for (uint32_t ii = 0; ii <= nx; ++ii) {
            float i = float(ii + x0);
            float x = 0.1f * i, z = 0.1f * float(j);
            float y = 0.05f * std::sin(x * 3.0f) * std::cos(z * 2.0f);
            pos.insert(pos.end(), {x, y, z});
            // Normal of y = f(x, z): (-df/dx, 1, -df/dz), normalized.
            float dx = 0.15f * std::cos(x * 3.0f) * std::cos(z * 2.0f);
            float dz = -0.1f * std::sin(x * 3.0f) * std::sin(z * 2.0f);
            float len = std::sqrt(dx * dx + 1.0f + dz * dz);
            nrm.insert(nrm.end(), {-dx / len, 1.0f / len, -dz / len});
            uv.insert(uv.end(), {i / 16.0f, float(j) / float(ny)});
            uint32_t id = uint32_t(i) + j * 31;
            color.insert(color.end(), {uint8_t(id * 7), uint8_t(id * 13), uint8_t(255 - id), 255});
            joints.insert(joints.end(), {uint8_t(id % 5), uint8_t(id % 3 + 5), 0, 0});
            float a = float(id % 10) / 10.0f;
            weights.insert(weights.end(), {a, 1.0f - a, 0.0f, 0.0f});
            custom.push_back(std::cos(float(id)) * 40.0f);
        }
    for (uint32_t j = 0; j < ny; ++j)
        for (uint32_t i = 0; i < nx; ++i) {
            uint32_t a = j * w + i, b = a + 1, c = a + w, d = c + 1;
            g.indices.insert(g.indices.end(), {a, b, d, a, d, c});
        }
    g.attributes.push_back(attribute("POSITION", kGltfFloat, 3, false, bytesOf(pos)));
    g.attributes.push_back(attribute("NORMAL", kGltfFloat, 3, false, bytesOf(nrm)));
    g.attributes.push_back(attribute("TEXCOORD_0", kGltfFloat, 2, false, bytesOf(uv)));
    g.attributes.push_back(attribute("COLOR_0", kGltfUnsignedByte, 4, true, color));
    g.attributes.push_back(attribute("JOINTS_0", kGltfUnsignedByte, 4, false, joints));
    g.attributes.push_back(attribute("WEIGHTS_0", kGltfFloat, 4, false, bytesOf(weights)));
    g.attributes.push_back(attribute("_ATTR", kGltfFloat, 1, false, bytesOf(custom)));
    return g;
}

// The allowed difference per component: one grid step (Draco rounds to the nearest, so half a
// step in theory) of the bounding box's largest extent; the octahedral grid for normals.
float tolerance(const DracoAttribute& a, uint32_t vertex_count, const DracoOptions& o) {
    if (a.component_type != kGltfFloat) return 0.0f;
    int bits = a.semantic == "POSITION"               ? o.position_bits
               : a.semantic == "NORMAL"               ? o.normal_bits
               : a.semantic.rfind("TEXCOORD_", 0) == 0 ? o.texcoord_bits
                                                      : o.generic_bits;
    if (a.quantization_bits >= 0) bits = a.quantization_bits;
    float levels = float((1u << bits) - 1u);
    if (a.semantic == "NORMAL") return 4.0f / levels;
    const float* v = as<float>(a);
    float range = 0.0f;
    for (uint32_t c = 0; c < a.component_count; ++c) {
        float lo = 1e30f, hi = -1e30f;
        for (uint32_t p = 0; p < vertex_count; ++p) {
            lo = std::min(lo, v[p * a.component_count + c]);
            hi = std::max(hi, v[p * a.component_count + c]);
        }
        range = std::max(range, hi - lo);
    }
    return range / levels * 1.0001f + 1e-7f;
}

// Whether decoded vertex q equals input vertex p in every attribute, within tolerance.
bool sameVertex(const Grid& g, const DracoDecoded& d, uint32_t p, uint32_t q, const std::vector<float>& tol,
                std::string* why = nullptr) {
    for (size_t i = 0; i < g.attributes.size(); ++i) {
        const DracoAttribute& a = g.attributes[i];
        const DracoAttribute& b = d.attributes[i];
        uint32_t n = a.component_count;
        for (uint32_t c = 0; c < n; ++c) {
            bool ok;
            float x, y;
            if (a.component_type == kGltfFloat) {
                x = as<float>(a)[p * n + c];
                y = as<float>(b)[q * n + c];
                ok = std::fabs(x - y) <= tol[i];
            } else {
                x = as<uint8_t>(a)[p * n + c];
                y = as<uint8_t>(b)[q * n + c];
                ok = x == y;
            }
            if (!ok) {
                if (why) *why = a.semantic + "[" + std::to_string(c) + "] " + std::to_string(x) + " vs " + std::to_string(y);
                return false;
            }
        }
    }
    return true;
}

// Maps each decoded point to the input vertex nearest in position (the grid spacing is far above
// the quantization step, so the match is unique). UINT32_MAX where none is within tolerance.
std::vector<uint32_t> matchPoints(const Grid& g, const DracoDecoded& d, float position_tol) {
    const float* in = as<float>(g.attributes[0]);
    const float* out = as<float>(d.attributes[0]);
    std::vector<uint32_t> map(d.point_count, UINT32_MAX);
    for (uint32_t q = 0; q < d.point_count; ++q)
        for (uint32_t p = 0; p < g.vertex_count; ++p) {
            bool near = true;
            for (int c = 0; c < 3; ++c) near = near && std::fabs(in[p * 3 + c] - out[q * 3 + c]) <= position_tol;
            if (near) {
                map[q] = p;
                break;
            }
        }
    return map;
}

// A face as its rotation starting at the smallest index (winding kept).
std::array<uint32_t, 3> canonical(uint32_t a, uint32_t b, uint32_t c) {
    if (b < a && b < c) return {b, c, a};
    if (c < a && c < b) return {c, a, b};
    return {a, b, c};
}

void checkRoundTrip(const Grid& g, const DracoEncoded& e, const DracoOptions& o) {
    REQUIRE(e.unique_ids.size() == g.attributes.size());
    REQUIRE(e.decoded.attributes.size() == g.attributes.size());
    CHECK(e.point_count == g.vertex_count);  // a closed-to-manifold grid: no point dropped or split
    CHECK(e.face_count * 3 == g.indices.size());
    std::vector<float> tol;
    for (const DracoAttribute& a : g.attributes) tol.push_back(tolerance(a, g.vertex_count, o));

    // The stand-alone decoder gives the same as the encoder's own check.
    std::vector<DracoRequest> requests;
    for (size_t i = 0; i < g.attributes.size(); ++i)
        requests.push_back({g.attributes[i].semantic, e.unique_ids[i], 0, 0, g.attributes[i].normalized});
    DracoDecoded d = decodeDracoMesh(e.bytes.data(), e.bytes.size(), requests);
    CHECK(d.point_count == e.point_count);
    CHECK(d.indices == e.decoded.indices);
    for (size_t i = 0; i < g.attributes.size(); ++i) {
        CHECK(d.attributes[i].semantic == g.attributes[i].semantic);
        CHECK(d.attributes[i].component_type == g.attributes[i].component_type);
        CHECK(d.attributes[i].component_count == g.attributes[i].component_count);
        CHECK(d.attributes[i].normalized == g.attributes[i].normalized);
        CHECK(d.attributes[i].data == e.decoded.attributes[i].data);
    }

    // Every decoded point is an input vertex with all its attributes; every face survives.
    std::vector<uint32_t> map = matchPoints(g, d, tol[0]);
    size_t bad = 0;
    std::string why;
    for (uint32_t q = 0; q < d.point_count; ++q)
        if (map[q] == UINT32_MAX || !sameVertex(g, d, map[q], q, tol, bad ? nullptr : &why)) ++bad;
    CHECK_MESSAGE(bad == 0, "first mismatch: " << why);
    std::vector<std::array<uint32_t, 3>> want, got;
    for (size_t f = 0; f + 2 < g.indices.size(); f += 3)
        want.push_back(canonical(g.indices[f], g.indices[f + 1], g.indices[f + 2]));
    for (size_t f = 0; f + 2 < d.indices.size(); f += 3) {
        uint32_t a = map[d.indices[f]], b = map[d.indices[f + 1]], c = map[d.indices[f + 2]];
        if (a != UINT32_MAX && b != UINT32_MAX && c != UINT32_MAX) got.push_back(canonical(a, b, c));
    }
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    CHECK(got == want);

    // POSITION bounds are those of the decoded data and close to the input's.
    REQUIRE(e.has_position_bounds);
    const float* in = as<float>(g.attributes[0]);
    for (int c = 0; c < 3; ++c) {
        float lo = 1e30f, hi = -1e30f;
        for (uint32_t p = 0; p < g.vertex_count; ++p) {
            lo = std::min(lo, in[p * 3 + c]);
            hi = std::max(hi, in[p * 3 + c]);
        }
        CHECK(std::fabs(e.position_min[c] - lo) <= tol[0]);
        CHECK(std::fabs(e.position_max[c] - hi) <= tol[0]);
    }
}

// ---- minimal GLB reading/writing for the sample and the tinygltf check ----------------------

struct Glb {
    nlohmann::json json;
    std::vector<uint8_t> bin;
};

std::vector<uint8_t> readFile(const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::vector<uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    uint32_t v;
    std::memcpy(&v, b.data() + at, 4);
    return v;
}

Glb parseGlb(const std::vector<uint8_t>& b) {
    Glb g;
    REQUIRE(b.size() >= 20);
    REQUIRE(u32(b, 0) == 0x46546C67u);  // "glTF"
    size_t at = 12;
    while (at + 8 <= b.size()) {
        uint32_t len = u32(b, at), type = u32(b, at + 4);
        REQUIRE(at + 8 + len <= b.size());
        if (type == 0x4E4F534Au) g.json = nlohmann::json::parse(b.begin() + long(at + 8), b.begin() + long(at + 8 + len));
        if (type == 0x004E4942u) g.bin.assign(b.begin() + long(at + 8), b.begin() + long(at + 8 + len));
        at += 8 + len;
    }
    return g;
}

void writeGlb(const std::string& path, const nlohmann::json& json, const std::vector<uint8_t>& bin) {
    std::string text = json.dump();
    while (text.size() % 4) text += ' ';
    std::vector<uint8_t> data = bin;
    while (data.size() % 4) data.push_back(0);
    auto put = [](std::ofstream& f, uint32_t v) { f.write(reinterpret_cast<const char*>(&v), 4); };
    std::ofstream f(path, std::ios::binary);
    put(f, 0x46546C67u);
    put(f, 2);
    put(f, uint32_t(12 + 8 + text.size() + 8 + data.size()));
    put(f, uint32_t(text.size()));
    put(f, 0x4E4F534Au);
    f.write(text.data(), long(text.size()));
    put(f, uint32_t(data.size()));
    put(f, 0x004E4942u);
    f.write(reinterpret_cast<const char*>(data.data()), long(data.size()));
}

uint32_t componentsOf(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    return 0;
}

int collectObjects(struct dl_phdr_info* info, size_t, void* data) {
    static_cast<std::vector<std::string>*>(data)->push_back(info->dlpi_name ? info->dlpi_name : "");
    return 0;
}

}  // namespace

TEST_CASE("draco: round trip of every attribute, edgebreaker at several speeds") {
    Grid g = makeGrid(12, 9);
    DracoOptions o;
    SUBCASE("speed 0") { o.speed = 0; }
    SUBCASE("speed 5 (default)") {}
    SUBCASE("speed 10") { o.speed = 10; }
    DracoEncoded e = encodeDracoMesh(g.vertex_count, g.attributes, g.indices, o);
    CHECK(!e.bytes.empty());
    CHECK(e.bytes.size() < g.vertex_count * (12 + 12 + 8 + 4 + 4 + 16 + 4));
    checkRoundTrip(g, e, o);
}

TEST_CASE("draco: sequential encoding keeps the point order") {
    Grid g = makeGrid(10, 7);
    DracoOptions o;
    o.sequential = true;
    SUBCASE("default bits") {}
    SUBCASE("fine bits") {
        o.position_bits = 20;
        o.normal_bits = 14;
    }
    SUBCASE("lossless floats") {
        for (DracoAttribute& a : g.attributes) a.quantization_bits = 0;
    }
    DracoEncoded e = encodeDracoMesh(g.vertex_count, g.attributes, g.indices, o);
    CHECK(e.order_preserved);
    CHECK(e.point_count == g.vertex_count);
    CHECK(e.decoded.indices == g.indices);
    std::vector<float> tol;
    for (const DracoAttribute& a : g.attributes)
        tol.push_back(a.quantization_bits == 0 ? 0.0f : tolerance(a, g.vertex_count, o));
    size_t bad = 0;
    std::string why;
    for (uint32_t p = 0; p < g.vertex_count; ++p)
        if (!sameVertex(g, e.decoded, p, p, tol, bad ? nullptr : &why)) ++bad;
    CHECK_MESSAGE(bad == 0, "first mismatch: " << why);
    if (o.position_bits == 14 && g.attributes[0].quantization_bits < 0) checkRoundTrip(g, e, o);
}

TEST_CASE("draco: edgebreaker order is reported, not assumed") {
    // Edgebreaker renumbers the points in traversal order; on this grid that is not the identity.
    Grid g = makeGrid(12, 9);
    DracoEncoded e = encodeDracoMesh(g.vertex_count, g.attributes, g.indices, {});
    CHECK(e.point_count == g.vertex_count);
    CHECK(e.order_preserved == (e.decoded.indices == g.indices));
    MESSAGE("edgebreaker on a 12x9 grid: order_preserved = " << e.order_preserved);
}

TEST_CASE("draco: an explicit quantization grid gives shared vertices identical positions") {
    // Columns 0..8 and 6..14: columns 6..8 are in both meshes, with bit-identical input.
    Grid a = makeGrid(8, 6, 0), b = makeGrid(8, 6, 6);
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (const Grid* g : {&a, &b}) {
        const float* p = as<float>(g->attributes[0]);
        for (uint32_t v = 0; v < g->vertex_count; ++v)
            for (int c = 0; c < 3; ++c) {
                lo[c] = std::min(lo[c], p[v * 3 + c]);
                hi[c] = std::max(hi[c], p[v * 3 + c]);
            }
    }
    float range = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    for (Grid* g : {&a, &b}) {
        g->attributes[0].quantization_origin = {lo[0], lo[1], lo[2]};
        g->attributes[0].quantization_range = range;
    }
    DracoOptions o;
    SUBCASE("edgebreaker") {}
    SUBCASE("sequential") { o.sequential = true; }
    DracoEncoded ea = encodeDracoMesh(a.vertex_count, a.attributes, a.indices, o);
    DracoEncoded eb = encodeDracoMesh(b.vertex_count, b.attributes, b.indices, o);
    float step = range / float((1u << o.position_bits) - 1u) * 1.0001f;
    std::vector<uint32_t> ma = matchPoints(a, ea.decoded, step), mb = matchPoints(b, eb.decoded, step);
    // Input vertex (i, j) of b is (i + 6, j) of a; collect decoded positions per input vertex.
    std::vector<const float*> pa(a.vertex_count, nullptr), pb(b.vertex_count, nullptr);
    for (uint32_t q = 0; q < ea.point_count; ++q)
        if (ma[q] != UINT32_MAX) pa[ma[q]] = as<float>(ea.decoded.attributes[0]) + q * 3;
    for (uint32_t q = 0; q < eb.point_count; ++q)
        if (mb[q] != UINT32_MAX) pb[mb[q]] = as<float>(eb.decoded.attributes[0]) + q * 3;
    uint32_t shared = 0, identical = 0;
    for (uint32_t j = 0; j <= 6; ++j)
        for (uint32_t i = 0; i <= 2; ++i) {
            const float* x = pa[j * 9 + i + 6];
            const float* y = pb[j * 9 + i];
            REQUIRE(x);
            REQUIRE(y);
            ++shared;
            if (std::memcmp(x, y, 12) == 0) ++identical;
        }
    CHECK(shared == 21);
    CHECK(identical == shared);
    checkRoundTrip(a, ea, o);
    checkRoundTrip(b, eb, o);
    // Both report bounds on the same grid, so they are exact grid values.
    CHECK(ea.position_min[0] == pa[0][0]);
}

// Invalid arguments (indices out of range, data of the wrong size) are caller bugs, asserted in
// encodeDracoMesh; what the data can get wrong is refused with a reason.
TEST_CASE("draco: bad input is refused with a reason") {
    Grid g = makeGrid(3, 3);
    SUBCASE("value outside the explicit grid") {
        g.attributes[0].quantization_origin = {0.0f, 0.0f, 0.0f};
        g.attributes[0].quantization_range = 0.1f;
        CHECK_THROWS_WITH(encodeDracoMesh(g.vertex_count, g.attributes, g.indices),
                          doctest::Contains("outside the quantization grid"));
    }
    SUBCASE("a value that is not finite") {
        g.attributes[0].quantization_origin = {-10.0f, -10.0f, -10.0f};
        g.attributes[0].quantization_range = 20.0f;
        float nan = std::nanf("");
        memcpy(g.attributes[0].data.data() + 4, &nan, 4);
        CHECK_THROWS_WITH(encodeDracoMesh(g.vertex_count, g.attributes, g.indices), doctest::Contains("vertex 0 lies outside"));
    }
    SUBCASE("not a Draco bitstream") {
        std::vector<uint8_t> junk(64, 0x5a);
        CHECK_THROWS_AS(decodeDracoMesh(junk.data(), junk.size(), {}), Error);
    }
    SUBCASE("unknown unique id") {
        DracoEncoded e = encodeDracoMesh(g.vertex_count, g.attributes, g.indices);
        CHECK_THROWS_WITH(decodeDracoMesh(e.bytes.data(), e.bytes.size(), {{"NORMAL", 99, 0, 0, false}}),
                          doctest::Contains("unique id 99"));
    }
}

TEST_CASE("draco: decodes the Box_Draco sample to its accessors' counts" * doctest::test_suite("corpus")) {
    std::string path = std::string(GLTFLOD_SHARED_MODELS) + "/gltf/Box_Draco/glTF-Binary/Box_Draco.glb";
    if (!e2e::corpusPresent(path)) return;
    Glb glb = parseGlb(readFile(path));
    const nlohmann::json& j = glb.json;
    int primitives = 0;
    for (const auto& mesh : j["meshes"])
        for (const auto& prim : mesh["primitives"]) {
            if (!prim.contains("extensions") || !prim["extensions"].contains("KHR_draco_mesh_compression")) continue;
            const auto& ext = prim["extensions"]["KHR_draco_mesh_compression"];
            const auto& view = j["bufferViews"][ext["bufferView"].get<size_t>()];
            size_t offset = view.value("byteOffset", size_t(0)), length = view["byteLength"].get<size_t>();
            REQUIRE(offset + length <= glb.bin.size());
            std::vector<DracoRequest> requests;
            std::vector<const nlohmann::json*> accessors;
            for (const auto& [semantic, id] : ext["attributes"].items()) {
                const auto& acc = j["accessors"][prim["attributes"][semantic].get<size_t>()];
                requests.push_back({semantic, id.get<int>(), acc["componentType"].get<int>(),
                                    componentsOf(acc["type"].get<std::string>()), acc.value("normalized", false)});
                accessors.push_back(&acc);
            }
            DracoDecoded d = decodeDracoMesh(glb.bin.data() + offset, length, requests);
            const auto& iacc = j["accessors"][prim["indices"].get<size_t>()];
            CHECK(d.indices.size() == iacc["count"].get<size_t>());
            for (uint32_t idx : d.indices) CHECK(idx < d.point_count);
            REQUIRE(d.attributes.size() == requests.size());
            for (size_t i = 0; i < requests.size(); ++i) {
                const nlohmann::json& acc = *accessors[i];
                const DracoAttribute& a = d.attributes[i];
                CHECK(d.point_count == acc["count"].get<uint32_t>());
                CHECK(a.data.size() == size_t(d.point_count) * a.component_count * componentSize(a.component_type));
                if (a.component_type != kGltfFloat || !acc.contains("min")) continue;
                // Decoded values lie within the accessor bounds (which describe decoded data).
                for (uint32_t p = 0; p < d.point_count; ++p)
                    for (uint32_t c = 0; c < a.component_count; ++c) {
                        float v = as<float>(a)[p * a.component_count + c];
                        CHECK(v >= acc["min"][c].get<float>() - 1e-4f);
                        CHECK(v <= acc["max"][c].get<float>() + 1e-4f);
                    }
            }
            ++primitives;
        }
    CHECK(primitives > 0);
}

TEST_CASE("draco: link hazard, one tinygltf and no libdraco.so") {
    // libdraco.so exports tinygltf symbols too; were it loaded, tinygltf calls could bind to its
    // copy (another tinygltf version) instead of libtinygltf's. Draco must come from libdraco.a.
    std::vector<std::string> objects;
    dl_iterate_phdr(collectObjects, &objects);
    bool tinygltf_loaded = false;
    for (const std::string& name : objects) {
        CHECK_MESSAGE(name.find("libdraco") == std::string::npos, "loaded: " << name);
        if (name.find("libtinygltf") != std::string::npos) tinygltf_loaded = true;
    }
    // The loader entry point, where it is exported, comes from libtinygltf (or the executable).
    void* sym = dlsym(RTLD_DEFAULT,
                      "_ZN8tinygltf8TinyGLTF20LoadBinaryFromMemoryEPNS_5ModelEPNSt7__cxx1112basic_stringIcSt11"
                      "char_traitsIcESaIcEEES9_PKhjRKS8_j");
    if (sym) {
        Dl_info info{};
        REQUIRE(dladdr(sym, &info) != 0);
        std::string owner = info.dli_fname ? info.dli_fname : "";
        CHECK_MESSAGE(owner.find("libdraco") == std::string::npos, "tinygltf from " << owner);
        if (tinygltf_loaded) CHECK_MESSAGE(owner.find("libtinygltf") != std::string::npos, "tinygltf from " << owner);
    } else {
        MESSAGE("tinygltf's loader is not exported dynamically; only the libdraco.so check applies");
    }

    // tinygltf still works in a program that also runs Draco: encode, then load a one-triangle GLB.
    Grid g = makeGrid(1, 1);
    CHECK(encodeDracoMesh(g.vertex_count, g.attributes, g.indices).point_count == 4);
    std::vector<float> pos = {0, 0, 0, 1, 0, 0, 0, 1, 0};
    std::vector<uint16_t> idx = {0, 1, 2, 0};  // padded to 4 bytes
    std::vector<uint8_t> bin = bytesOf(pos);
    std::vector<uint8_t> ib = bytesOf(idx);
    bin.insert(bin.end(), ib.begin(), ib.end());
    nlohmann::json j = {
        {"asset", {{"version", "2.0"}}},
        {"buffers", {{{"byteLength", bin.size()}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 36}},
                         {{"buffer", 0}, {"byteOffset", 36}, {"byteLength", 6}}}},
        {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                        {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
                       {{"bufferView", 1}, {"componentType", 5123}, {"count", 3}, {"type", "SCALAR"}}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 1}}}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"scenes", {{{"nodes", {0}}}}},
        {"scene", 0}};
    std::string path = (std::filesystem::temp_directory_path() / "gltflod_test_draco_tinygltf.glb").string();
    writeGlb(path, j, bin);
    TriangleMesh m = loadTriangleMesh(path);
    std::remove(path.c_str());
    CHECK(m.vertexCount() == 3);
    CHECK(m.indices == std::vector<uint32_t>{0, 1, 2});
    CHECK(m.positions == pos);
}
