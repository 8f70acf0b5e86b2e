// End-to-end tests of compressed output: every sample and corpus model is written as --draco,
// --draco-fallback, --meshopt, --quantize and --meshopt --quantize, and each output is checked
// against the plain output with gltf-lod's own reader, with independent decoders
// (tests/draco_check.mjs with npm draco3d, tests/meshopt_check.mjs with npm meshoptimizer) and
// with the Khronos validator.
#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include "document.h"  // gltf-lod's own reader, used only to decode EXT_meshopt_compression outputs
#include "e2e.h"
#include "gltf_oracle.h"
#include "gltf_model.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <future>
#include <functional>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace e2e;

// ---------------------------------------------------------------------------------------------
// Compressed output: --draco, --draco-fallback, --meshopt, --quantize
// ---------------------------------------------------------------------------------------------

namespace {

// tests/draco_check.mjs decodes with Google's npm draco3d, sharing no code with src/draco_io.cpp;
// tests/meshopt_check.mjs with meshoptimizer's own JavaScript decoder (npm meshoptimizer).
std::string dracoCheckCommand() { return nodeToolCommand(GLTFLOD_DRACO_CHECK); }
std::string meshoptCheckCommand() { return nodeToolCommand(GLTFLOD_MESHOPT_CHECK); }

bool dracoCheckAvailable() {
    static int available = -1;
    return toolAvailable(&available, dracoCheckCommand(), "npm draco3d", "the independent Draco decode checks");
}

bool meshoptCheckAvailable() {
    static int available = -1;
    return toolAvailable(&available, meshoptCheckCommand(), "npm meshoptimizer", "the independent meshopt decode checks");
}

// Runs shell commands two at a time (the machines have two cores); one Run per command, in order.
std::vector<Run> runParallel(const std::vector<std::string>& cmds, const fs::path& dir) {
    std::string script;
    for (size_t i = 0; i < cmds.size(); ++i) {
        std::string out = quote((dir / ("job" + std::to_string(i) + ".out")).string());
        script += "( " + cmds[i] + " ) > " + out + " 2>&1; echo $? > " + out + ".rc\n";
    }
    std::string file = (dir / "jobs.txt").string();
    writeBytes(file, script);
    runShell("tr '\\n' '\\0' < " + quote(file) + " | xargs -0 -P 2 -I{} sh -c {}");
    std::vector<Run> runs(cmds.size());
    for (size_t i = 0; i < cmds.size(); ++i) {
        fs::path out = dir / ("job" + std::to_string(i) + ".out");
        runs[i].out = readBytes(out);
        runs[i].code = std::atoi(readBytes(out.string() + ".rc").c_str());
    }
    return runs;
}

// One primitive as gltf-lod's reader decodes it (EXT_meshopt_compression included).
struct Decoded {
    std::map<std::string, gltflod::AccessorData> attributes;
    std::vector<std::map<std::string, gltflod::AccessorData>> targets;
    std::vector<uint32_t> indices;
};

// Reads a compressed output's values as decoded: no renormalized skin weights, so that a
// lossless check compares what the codec gives back.
gltflod::ReadLimits asDecoded() {
    gltflod::ReadLimits limits;
    limits.repair_decoded_weights = false;
    return limits;
}

std::vector<std::vector<Decoded>> decodeMeshes(const gltflod::Document& doc) {
    std::vector<std::vector<Decoded>> out;
    for (const auto& mesh : doc.json["meshes"]) {
        out.emplace_back();
        for (const auto& prim : mesh["primitives"]) {
            Decoded d;
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it)
                d.attributes[it.key()] = gltflod::readAccessor(doc, it.value().get<int64_t>(), it.key());
            if (prim.contains("targets"))
                for (const auto& t : prim["targets"]) {
                    d.targets.emplace_back();
                    for (auto it = t.begin(); it != t.end(); ++it)
                        d.targets.back()[it.key()] = gltflod::readAccessor(doc, it.value().get<int64_t>(), "target " + it.key());
                }
            if (prim.contains("indices"))
                d.indices = gltflod::indicesAsUint32(gltflod::readAccessor(doc, prim["indices"].get<int64_t>(), "indices"), "indices");
            out.back().push_back(std::move(d));
        }
    }
    return out;
}

// Triangles with the smallest corner first: the meshopt TRIANGLES codec may rotate corners.
std::vector<uint32_t> rotated(std::vector<uint32_t> idx) {
    for (size_t f = 0; f + 2 < idx.size(); f += 3) {
        uint32_t* t = &idx[f];
        while (t[0] > t[1] || t[0] > t[2]) std::rotate(t, t + 1, t + 3);
    }
    return idx;
}

// What a triangle primitive draws: its triangles, each corner the bytes of every attribute and
// morph target of its vertex, rotated to the smallest corner first, sorted. Invariant under the
// vertex and triangle reordering --meshopt applies before encoding.
std::vector<std::string> drawnTriangles(const Decoded& d) {
    std::vector<const gltflod::AccessorData*> streams;
    for (const auto& [name, a] : d.attributes) streams.push_back(&a);
    for (const auto& t : d.targets)
        for (const auto& [name, a] : t) streams.push_back(&a);
    size_t count = streams.empty() ? 0 : streams[0]->count;
    for (const gltflod::AccessorData* a : streams) REQUIRE(a->count == count);
    uint32_t top = d.indices.empty() ? 0 : *std::max_element(d.indices.begin(), d.indices.end());
    REQUIRE_MESSAGE((d.indices.empty() || top < count), "index " << top << " >= vertex count " << count);
    auto key = [&](uint32_t v) {
        std::string k;
        for (const gltflod::AccessorData* a : streams)
            k.append(reinterpret_cast<const char*>(a->bytes.data()) + size_t(v) * a->elem_size, a->elem_size);
        return k;
    };
    std::vector<uint32_t> idx = d.indices;  // unindexed: corners 0, 1, 2, ...
    if (idx.empty())
        for (uint32_t v = 0; v < count / 3 * 3; ++v) idx.push_back(v);
    std::vector<std::string> out;
    for (size_t f = 0; f + 2 < idx.size(); f += 3) {
        const std::string k[3] = {key(idx[f]), key(idx[f + 1]), key(idx[f + 2])};
        std::string r[3] = {k[0] + '|' + k[1] + '|' + k[2], k[1] + '|' + k[2] + '|' + k[0], k[2] + '|' + k[0] + '|' + k[1]};
        out.push_back(std::min({r[0], r[1], r[2]}));
    }
    std::sort(out.begin(), out.end());
    return out;
}

// --meshopt without --quantize is lossless: every mesh draws exactly the plain output's triangles
// (vertices may be permuted and unused ones dropped: see reorderForMeshopt), every skin and
// animation accessor decodes to the plain output's bytes.
void checkMeshoptLossless(const std::string& plain_path, const std::string& packed_path) {
    gltflod::Document plain = gltflod::readDocument(plain_path, asDecoded()), packed = gltflod::readDocument(packed_path, asDecoded());
    std::vector<std::vector<Decoded>> a = decodeMeshes(plain), b = decodeMeshes(packed);
    REQUIRE(a.size() == b.size());
    for (size_t m = 0; m < a.size(); ++m) {
        REQUIRE(a[m].size() == b[m].size());
        for (size_t p = 0; p < a[m].size(); ++p) {
            INFO("meshes[" << m << "].primitives[" << p << "]");
            REQUIRE(a[m][p].attributes.size() == b[m][p].attributes.size());
            for (const auto& entry : a[m][p].attributes) {
                const auto& name = entry.first;  // not a structured binding: clang 14 cannot capture those
                const auto& da = entry.second;
                INFO(name);
                REQUIRE(b[m][p].attributes.count(name));
                const gltflod::AccessorData& db = b[m][p].attributes.at(name);
                CHECK(da.component_type == db.component_type);
                CHECK(da.normalized == db.normalized);
                CHECK(db.count <= da.count);
            }
            REQUIRE(a[m][p].targets.size() == b[m][p].targets.size());
            if (a[m][p].indices.empty() && b[m][p].indices.empty()) {  // not reordered: element for element
                for (const auto& [name, da] : a[m][p].attributes) CHECK((da.bytes == b[m][p].attributes.at(name).bytes));
            } else {
                // Unindexed triangles get indices (corners equal in every byte merged): the same
                // triangles either way.
                CHECK(drawnTriangles(a[m][p]) == drawnTriangles(b[m][p]));
            }
        }
    }
    auto samplerBytes = [](const gltflod::Document& d) {
        std::vector<std::vector<uint8_t>> out;
        if (d.json.contains("animations"))
            for (const auto& anim : d.json["animations"])
                for (const auto& s : anim["samplers"])
                    for (const char* key : {"input", "output"}) out.push_back(gltflod::readAccessor(d, s[key].get<int64_t>(), key).bytes);
        if (d.json.contains("skins"))
            for (const auto& skin : d.json["skins"])
                if (skin.contains("inverseBindMatrices"))
                    out.push_back(gltflod::readAccessor(d, skin["inverseBindMatrices"].get<int64_t>(), "ibm").bytes);
        return out;
    };
    CHECK((samplerBytes(plain) == samplerBytes(packed)));
}

// D with A x D = B for column-major 4 x 4 matrices, checked to be translate(t) x uniform scale(s)
// (s and t are set from this one when first, else compared with them).
void solveDequantization(const double* A, const double* B, double* s, double t[3], bool first) {
    // Solve A * D = B column by column (Gauss-Jordan with partial pivoting; column-major).
    double M[4][8];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) {
            M[r][c] = A[c * 4 + r];
            M[r][4 + c] = B[c * 4 + r];
        }
    for (int c = 0; c < 4; ++c) {
        int piv = c;
        for (int r = c + 1; r < 4; ++r)
            if (std::fabs(M[r][c]) > std::fabs(M[piv][c])) piv = r;
        for (int k = 0; k < 8; ++k) std::swap(M[c][k], M[piv][k]);
        REQUIRE(std::fabs(M[c][c]) > 1e-12);
        for (int r = 0; r < 4; ++r) {
            if (r == c) continue;
            double f = M[r][c] / M[c][c];
            for (int k = 0; k < 8; ++k) M[r][k] -= f * M[c][k];
        }
    }
    double D[4][4];
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) D[r][c] = M[r][4 + c] / M[r][r];
    if (first) {
        *s = D[0][0];
        for (int r = 0; r < 3; ++r) t[r] = D[r][3];
    }
    double scale_tol = 1e-4 * std::fabs(*s), move_tol = 1e-4 * (std::fabs(t[0]) + std::fabs(t[1]) + std::fabs(t[2]) + 1e3 * std::fabs(*s));
    for (int r = 0; r < 3; ++r) {
        CHECK(std::fabs(D[r][r] - *s) <= scale_tol);
        CHECK(std::fabs(D[r][3] - t[r]) <= move_tol);
        for (int c = 0; c < 3; ++c)
            if (c != r) CHECK(std::fabs(D[r][c]) <= scale_tol);
        CHECK(std::fabs(D[3][r]) <= 1e-6);
    }
}

// A node's local matrix (column-major), from "matrix" or TRS.
void localMatrix(const Json& node, double* m) {
    if (node.contains("matrix")) {
        for (int i = 0; i < 16; ++i) m[i] = node["matrix"][size_t(i)].get<double>();
        return;
    }
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, sc[3] = {1, 1, 1};
    for (int k = 0; k < 3; ++k) {
        if (node.contains("translation")) t[k] = node["translation"][size_t(k)].get<double>();
        if (node.contains("scale")) sc[k] = node["scale"][size_t(k)].get<double>();
    }
    for (int k = 0; k < 4; ++k)
        if (node.contains("rotation")) q[k] = node["rotation"][size_t(k)].get<double>();
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                      {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                      {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
    for (int c = 0; c < 3; ++c) {
        for (int row = 0; row < 3; ++row) m[c * 4 + row] = r[row][c] * sc[c];
        m[c * 4 + 3] = 0;
    }
    for (int row = 0; row < 3; ++row) m[12 + row] = t[row];
    m[15] = 1;
}

// The dequantization folded into skin `skin` of q: D = inverse(IBM_ref[j]) x IBM_q[j] must be
// the same translate * uniform scale for every joint j. Sets *s and t.
void dequantizationFromSkin(const gltflod::Document& ref, const gltflod::Document& q, size_t skin, double* s, double t[3]) {
    auto matrices = [&](const gltflod::Document& d) {
        std::vector<double> m;
        const auto& sk = d.json["skins"][skin];
        REQUIRE(sk.contains("inverseBindMatrices"));
        gltflod::AccessorData a = gltflod::readAccessor(d, sk["inverseBindMatrices"].get<int64_t>(), "ibm");
        const float* f = reinterpret_cast<const float*>(a.bytes.data());
        m.assign(f, f + a.count * 16);
        return m;
    };
    std::vector<double> A = matrices(ref), B = matrices(q);
    REQUIRE(A.size() == B.size());
    for (size_t j = 0; j < A.size() / 16; ++j) {
        INFO("joint " << j);
        solveDequantization(&A[j * 16], &B[j * 16], s, t, j == 0);
    }
}

// A texture transform (KHR_texture_transform: uv' = offset + R(rotation) (scale uv)); identity
// when absent.
struct UvTransform {
    double o[2] = {0, 0}, s[2] = {1, 1}, r = 0;
    void apply(const double in[2], double out[2]) const {
        double x = s[0] * in[0], y = s[1] * in[1], c = std::cos(r), n = std::sin(r);
        out[0] = o[0] + c * x - n * y;
        out[1] = o[1] + n * x + c * y;
    }
    void invert(const double in[2], double out[2]) const {
        double x = in[0] - o[0], y = in[1] - o[1], c = std::cos(r), n = std::sin(r);
        out[0] = (c * x + n * y) / s[0];
        out[1] = (-n * x + c * y) / s[1];
    }
};

// The transforms of every textureInfo (an object under a key ending in "Texture", at any depth)
// of `material` reading texture coordinate set `set`, in walk order.
void uvTransforms(const Json& material, int64_t set, std::vector<UvTransform>& out) {
    if (!material.is_object()) return;
    for (auto it = material.begin(); it != material.end(); ++it) {
        if (!it.value().is_object()) continue;
        const std::string& k = it.key();
        if (k.size() > 7 && k.compare(k.size() - 7, 7, "Texture") == 0 && it.value().contains("index")) {
            const Json& info = it.value();
            const Json* tt = info.contains("extensions") && info["extensions"].contains("KHR_texture_transform")
                                 ? &info["extensions"]["KHR_texture_transform"] : nullptr;
            int64_t reads = info.value("texCoord", int64_t(0));
            if (tt && tt->contains("texCoord")) reads = (*tt)["texCoord"].get<int64_t>();
            if (reads == set) {
                UvTransform t;
                if (tt && tt->contains("offset")) t.o[0] = (*tt)["offset"][0].get<double>(), t.o[1] = (*tt)["offset"][1].get<double>();
                if (tt && tt->contains("scale")) t.s[0] = (*tt)["scale"][0].get<double>(), t.s[1] = (*tt)["scale"][1].get<double>();
                if (tt && tt->contains("rotation")) t.r = (*tt)["rotation"].get<double>();
                out.push_back(t);
            }
        }
        uvTransforms(it.value(), set, out);
    }
}

// KHR_mesh_quantization output against the plain output: positions (through the node transform
// of every node showing the mesh) within half a 14-bit step of the mesh group's grid, normals and
// tangents within half an 8-bit step, texture coordinates (as every texture shows them) within
// half a 12-bit step, weights within one 8-bit step and still summing to one, everything else
// unchanged. Returns the number of primitives whose positions were quantized.
size_t checkQuantized(const std::string& plain_path, const std::string& q_path) {
    gltflod::Document plain = gltflod::readDocument(plain_path, asDecoded()), q = gltflod::readDocument(q_path, asDecoded());
    Gltf raw(q_path);  // the JSON as written (readDocument removes the meshopt extension it decodes)
    const gltflod::Document& ref = plain;
    std::vector<std::vector<Decoded>> a = decodeMeshes(plain), b = decodeMeshes(q);
    REQUIRE(a.size() == b.size());
    size_t quantized_positions = 0;
    for (size_t m = 0; m < a.size(); ++m) {
        // The dequantization transform: the same on every node that shows mesh m.
        std::vector<const gltflod::Json*> nodes;
        std::vector<size_t> node_ids;
        if (q.json.contains("nodes"))
            for (size_t i = 0; i < q.json["nodes"].size(); ++i) {
                const auto& n = q.json["nodes"][i];
                if (n.contains("mesh") && n["mesh"].get<size_t>() == m) nodes.push_back(&n), node_ids.push_back(i);
            }
        for (size_t p = 0; p < a[m].size(); ++p) {
            INFO(q_path << " meshes[" << m << "].primitives[" << p << "]");
            CHECK(rotated(a[m][p].indices) == rotated(b[m][p].indices));
            double position_step = 0;
            for (const auto& entry : a[m][p].attributes) {
                const auto& name = entry.first;  // not a structured binding: clang 14 cannot capture those
                const auto& da = entry.second;
                INFO(name);
                REQUIRE(b[m][p].attributes.count(name));
                const gltflod::AccessorData& db = b[m][p].attributes.at(name);
                REQUIRE(da.count == db.count);
                if (db.component_type == da.component_type) {
                    CHECK((da.bytes == db.bytes));
                    continue;
                }
                REQUIRE(da.component_type == 5126);
                size_t n = da.count * da.components;
                const float* x = reinterpret_cast<const float*>(da.bytes.data());
                double worst = 0, tol = 0;
                if (name == "POSITION") {
                    REQUIRE(db.component_type == 5123);
                    CHECK_FALSE(db.normalized);
                    REQUIRE_FALSE(nodes.empty());
                    const gltflod::Json& t0 = *nodes[0];
                    double s = 0, t[3] = {0, 0, 0};
                    if (t0.contains("skin")) {
                        // Skinned: the dequantization D is folded into the inverse bind matrices,
                        // IBM' = IBM x D, the same D for every joint.
                        size_t skin = t0["skin"].get<size_t>();
                        for (const gltflod::Json* node : nodes) CHECK((*node)["skin"].get<size_t>() == skin);
                        dequantizationFromSkin(ref, q, skin, &s, t);
                    } else {
                        // Composed into each node's own transform: M_q = M_ref x D, the same D
                        // (translate x uniform scale) on every node showing the mesh.
                        for (size_t k = 0; k < nodes.size(); ++k) {
                            CHECK_FALSE(nodes[k]->contains("skin"));
                            double A[16], B[16];
                            localMatrix(ref.json["nodes"][node_ids[k]], A);
                            localMatrix(*nodes[k], B);
                            double sk = 0, tk[3];
                            solveDequantization(A, B, &sk, tk, true);
                            if (k == 0) {
                                s = sk;
                                for (int c = 0; c < 3; ++c) t[c] = tk[c];
                            }
                            CHECK(std::fabs(sk - s) <= 1e-4 * std::fabs(s));
                            for (int c = 0; c < 3; ++c) CHECK(std::fabs(tk[c] - t[c]) <= 1e-4 * (std::fabs(t[c]) + 1e3 * std::fabs(s)));
                        }
                    }
                    tol = 0.5 * s * 1.001 + 1e-6;
                    for (size_t i = 0; i < n; ++i) {
                        double v = gltflod::rawComponent(db, i / 3, uint32_t(i % 3)) * s + t[i % 3];
                        worst = std::max(worst, std::fabs(v - x[i]) - 1e-5 * std::fabs(x[i]));
                    }
                    position_step = s;
                    ++quantized_positions;
                } else if (name == "NORMAL" || name == "TANGENT") {
                    REQUIRE(db.component_type == 5120);
                    CHECK(db.normalized);
                    // With --meshopt the OCTAHEDRAL filter re-encodes the 8-bit vectors as two
                    // 8-bit octahedral coordinates (a second rounding): measured worst per component
                    // 0.0118 on the sphere, 0.0195 over the corpus (about 1.1 degrees).
                    const Json& acc = raw.doc["accessors"][raw.doc["meshes"][m]["primitives"][p]["attributes"][name].get<size_t>()];
                    const Json& view = raw.doc["bufferViews"][acc["bufferView"].get<size_t>()];
                    bool octahedral = view.contains("extensions") && view["extensions"].contains("EXT_meshopt_compression") &&
                                      view["extensions"]["EXT_meshopt_compression"].value("filter", std::string()) == "OCTAHEDRAL";
                    tol = octahedral ? 3.0 / 127 : 0.5 / 127 + 1e-6;
                    // Every normal/tangent --quantize made goes through the filter under --meshopt.
                    if (contains(raw.doc.value("extensionsUsed", Json()), "EXT_meshopt_compression")) CHECK(octahedral);
                    for (size_t i = 0; i < n; ++i) {
                        const float* e = x + i / da.components * da.components;
                        if (e[0] == 0 && e[1] == 0 && e[2] == 0) continue;  // a zero normal has no direction to keep
                        worst = std::max(worst, std::fabs(std::max(gltflod::rawComponent(db, i / da.components, uint32_t(i % da.components)) / 127.0, -1.0) - x[i]));
                    }
                } else if (name.rfind("WEIGHTS_", 0) == 0) {
                    // 8 bits, rounded so that each vertex keeps summing to one: less than one
                    // step per weight, and byte sums of exactly 255 where the floats summed to one.
                    REQUIRE(db.component_type == 5121);
                    CHECK(db.normalized);
                    tol = 1.0 / 255 + 1e-6;
                    size_t unit = 0, exact = 0;
                    for (size_t v = 0; v < da.count; ++v) {
                        double fs = 0, qs = 0;
                        for (uint32_t c = 0; c < 4; ++c) {
                            fs += x[v * 4 + c];
                            qs += gltflod::rawComponent(db, v, c);
                            worst = std::max(worst, std::fabs(gltflod::rawComponent(db, v, c) / 255.0 - x[v * 4 + c]));
                        }
                        if (a[m][p].attributes.count("WEIGHTS_1")) continue;  // sums span the sets
                        if (std::fabs(fs - 1) < 1e-3) {
                            ++unit;
                            exact += qs == 255;
                        }
                    }
                    CHECK(exact == unit);
                } else {
                    REQUIRE(name.rfind("TEXCOORD_", 0) == 0);
                    REQUIRE(db.component_type == 5123);
                    CHECK(db.normalized);
                    // What every texture reading the set shows: the output's value through the
                    // output material's transform, taken back through the input's (quantize.cpp:
                    // a grid of its own with a composed KHR_texture_transform, or the fixed [0, 1]
                    // grid without one). Half a step of 1 / 4095, or of range / 65535 past 16 tiles.
                    int64_t set = std::stoll(name.substr(9));
                    std::vector<UvTransform> tq, tr;
                    const Json& qprim = raw.doc["meshes"][m]["primitives"][p];
                    const Json& rprim = ref.json["meshes"][m]["primitives"][p];
                    if (qprim.contains("material")) uvTransforms(raw.doc["materials"][qprim["material"].get<size_t>()], set, tq);
                    if (rprim.contains("material")) uvTransforms(ref.json["materials"][rprim["material"].get<size_t>()], set, tr);
                    REQUIRE(tq.size() == tr.size());
                    if (tq.empty()) tq.emplace_back(), tr.emplace_back();
                    double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
                    for (size_t i = 0; i < n; ++i) lo[i % 2] = std::min(lo[i % 2], double(x[i])), hi[i % 2] = std::max(hi[i % 2], double(x[i]));
                    double range = std::max(hi[0] - lo[0], hi[1] - lo[1]);
                    tol = 0.5 * std::max(1.0 / 4095, range / 65535) + 1.0 / 65535;
                    for (size_t t = 0; t < tq.size(); ++t)
                        for (size_t v = 0; v < da.count; ++v) {
                            double k[2] = {gltflod::rawComponent(db, v, 0) / 65535.0, gltflod::rawComponent(db, v, 1) / 65535.0}, shown[2], back[2];
                            tq[t].apply(k, shown);
                            tr[t].invert(shown, back);
                            for (int c = 0; c < 2; ++c) worst = std::max(worst, std::fabs(back[c] - x[v * 2 + c]));
                        }
                }
                CHECK_MESSAGE(worst <= tol, "worst error " << worst << " > tolerance " << tol);
            }
            // Morph POSITION deltas of a quantized mesh: shorts (or bytes, when all fit) in the same
            // space, d / step; NORMAL and TANGENT deltas within [-1, 1]: normalized bytes.
            for (size_t t = 0; t < a[m][p].targets.size(); ++t)
                for (const auto& entry : a[m][p].targets[t]) {
                    const auto& name = entry.first;  // not a structured binding: clang 14 cannot capture those
                    const auto& da = entry.second;
                    INFO("target " << t << " " << name);
                    const gltflod::AccessorData& db = b[m][p].targets[t].at(name);
                    if (da.component_type == db.component_type) {
                        CHECK((da.bytes == db.bytes));
                        continue;
                    }
                    const float* x = reinterpret_cast<const float*>(da.bytes.data());
                    double worst = 0;
                    if (name == "NORMAL" || name == "TANGENT") {
                        REQUIRE(db.component_type == 5120);
                        CHECK(db.normalized);
                        for (size_t i = 0; i < da.count * 3; ++i)
                            worst = std::max(worst, std::fabs(gltflod::rawComponent(db, i / 3, uint32_t(i % 3)) / 127.0 - x[i]));
                        CHECK(worst <= 0.5 / 127 + 1e-6);
                        continue;
                    }
                    REQUIRE(name == "POSITION");
                    REQUIRE((db.component_type == 5122 || db.component_type == 5120));
                    CHECK_FALSE(db.normalized);
                    REQUIRE(position_step > 0);
                    for (size_t i = 0; i < da.count * 3; ++i)
                        worst = std::max(worst, std::fabs(gltflod::rawComponent(db, i / 3, uint32_t(i % 3)) * position_step - x[i]));
                    CHECK(worst <= 0.5 * position_step * 1.001 + 1e-6);
                }
        }
    }
    // Animation outputs: rotations may become normalized shorts (within half a 16-bit step),
    // everything else is unchanged.
    if (plain.json.contains("animations"))
        for (size_t k = 0; k < plain.json["animations"].size(); ++k)
            for (size_t i = 0; i < plain.json["animations"][k]["samplers"].size(); ++i) {
                INFO("animations[" << k << "].samplers[" << i << "]");
                const auto& sa = plain.json["animations"][k]["samplers"][i];
                const auto& sb = q.json["animations"][k]["samplers"][i];
                for (const char* key : {"input", "output"}) {
                    gltflod::AccessorData x = gltflod::readAccessor(plain, sa[key].get<int64_t>(), key);
                    gltflod::AccessorData y = gltflod::readAccessor(q, sb[key].get<int64_t>(), key);
                    REQUIRE(x.count == y.count);
                    if (x.component_type == y.component_type) {
                        CHECK((x.bytes == y.bytes));
                        continue;
                    }
                    REQUIRE(std::string(key) == "output");
                    REQUIRE(y.component_type == 5122);
                    CHECK(y.normalized);
                    double worst = 0;
                    const float* f = reinterpret_cast<const float*>(x.bytes.data());
                    for (size_t e = 0; e < x.count * 4; ++e)
                        worst = std::max(worst, std::fabs(gltflod::rawComponent(y, e / 4, uint32_t(e % 4)) / 32767.0 - f[e]));
                    CHECK(worst <= 0.5 / 32767 + 1e-6);
                }
            }
    return quantized_positions;
}

// Counts triangle-list primitives with and without KHR_draco_mesh_compression, and checks the
// accessors of the compressed ones: data (a bufferView) only with --draco-fallback.
std::pair<size_t, size_t> dracoPrimitives(const Gltf& g, bool fallback) {
    size_t with = 0, without = 0;
    for (const Json& mesh : g.arr("meshes"))
        for (const Json& prim : mesh["primitives"]) {
            if (prim.value("mode", 4) != 4) continue;
            bool draco = prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression");
            (draco ? with : without)++;
            if (!draco) continue;
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it)
                CHECK(g.doc["accessors"][it.value().get<size_t>()].contains("bufferView") == fallback);
            CHECK(g.doc["accessors"][prim["indices"].get<size_t>()].contains("bufferView") == fallback);
        }
    return {with, without};
}

struct Variant {
    const char* name;
    const char* args;
};
const Variant kVariants[] = {{"draco", "--draco"},
                             {"dracofb", "--draco --draco-fallback"},
                             {"meshopt", "--meshopt"},
                             {"quantize", "--quantize"},
                             {"meshoptq", "--meshopt --quantize"}};

// Every variant of one input, checked against the plain output; the file names go to `files`
// (input first, then plain and variants) for one validator run, and the independent Draco checks
// and meshopt checks (tests/*_check.mjs) to `checks` (run later, in parallel). --draco and --draco-fallback write the same Draco
// bitstreams (checked here), so the decoder check runs on the fallback output, which also checks
// the fallback data against the decoded data.
// Reuse::plain_output: the variants compress the plain output's chains (a second run with
// --levels 0, which keeps them as authored and compresses them as one group each) instead of
// simplifying the input again; the checks are the same, on the same chains. What they then no
// longer see is the codecs on the input's own accessors (its layout, Draco or quantized input) and
// on the levels as the run makes them: the cases that use it say why that is covered elsewhere.
enum class Reuse { none, plain_output };
void checkCompressedVariants(const std::string& input, const fs::path& dir, std::vector<std::vector<std::string>>& files,
                             std::vector<std::string>& checks, const std::set<std::string>& skip = {}, int levels = 3,
                             Reuse reuse = Reuse::none) {
    INFO(input);
    const std::string lv = "--levels " + std::to_string(levels);
    std::string plain = (dir / "plain.glb").string();
    // The runs are independent: start them all at once (CI time), check them in order. Over the
    // plain output, they start once it is written.
    std::vector<std::future<Run>> runs;
    runs.push_back(std::async(std::launch::async, [=] { return runOn(input, lv + " -q -o " + quote(plain)); }));
    auto startVariants = [&] {
        for (const Variant& v : kVariants) {
            if (skip.count(v.name)) continue;
            std::string args = " -o " + quote((dir / (std::string(v.name) + ".glb")).string()) + " " + v.args;
            if (reuse == Reuse::none) runs.push_back(std::async(std::launch::async, [=] { return runOn(input, lv + args); }));
            else runs.push_back(std::async(std::launch::async, [=] { return runOn(plain, "--levels 0" + args); }));
        }
    };
    if (reuse == Reuse::none) startVariants();
    size_t next_run = 0;
    Run r = runs[next_run++].get();
    REQUIRE_MESSAGE(r.code == 0, r.out);
    if (reuse != Reuse::none) startVariants();
    files.push_back({input, plain});
    std::vector<std::string> payloads;
    std::string meshopt_out;
    for (const Variant& v : kVariants) {
        INFO(v.args);
        if (skip.count(v.name)) continue;
        std::string out = (dir / (std::string(v.name) + ".glb")).string();
        Run c = runs[next_run++].get();
        REQUIRE_MESSAGE(c.code == 0, c.out);
        files.back().push_back(out);
        Gltf g(out);
        std::string name = v.name;
        if (name == "draco" || name == "dracofb") {
            bool fallback = name == "dracofb";
            CHECK(contains(g.doc.value("extensionsUsed", Json()), "KHR_draco_mesh_compression"));
            CHECK(contains(g.doc.value("extensionsRequired", Json()), "KHR_draco_mesh_compression") == !fallback);
            auto [with, without] = dracoPrimitives(g, fallback);
            CHECK(with > 0);
            // Every triangle primitive is compressed, unless a warning says why not.
            size_t warned = 0;
            for (size_t at = 0; (at = c.out.find("left uncompressed", at)) != std::string::npos; ++at) ++warned;
            CHECK_MESSAGE(without == warned, c.out);
            if (!fallback) payloads = dracoPayloads(g);
            else if (!skip.count("draco")) CHECK((payloads == dracoPayloads(g)));
            if (fallback && dracoCheckAvailable()) checks.push_back(dracoCheckCommand() + " " + quote(out) + " " + quote(plain));
        } else if (name == "meshopt") {
            CHECK(contains(g.doc.value("extensionsRequired", Json()), "EXT_meshopt_compression"));
            checkMeshoptLossless(plain, out);
            meshopt_out = out;
            if (meshoptCheckAvailable()) checks.push_back(meshoptCheckCommand() + " " + quote(out) + " " + quote(plain));
        } else {
            // --meshopt --quantize reorders like --meshopt (the order depends on the indices only),
            // so the lossless --meshopt output is its reference, element for element.
            checkQuantized(name == "meshoptq" && !meshopt_out.empty() ? meshopt_out : plain, out);
            if (name == "meshoptq") {
                CHECK(contains(g.doc.value("extensionsRequired", Json()), "EXT_meshopt_compression"));
                if (meshoptCheckAvailable()) checks.push_back(meshoptCheckCommand() + " --lossy " + quote(out) + " " + quote(plain));
            }
        }
    }
}

// The independent decoder checks; each prints "<name>_check: OK" on success.
void runDecoderChecks(const std::vector<std::string>& cmds, const fs::path& dir) {
    std::vector<Run> runs = runParallel(cmds, dir);
    size_t ok = 0;
    for (size_t i = 0; i < runs.size(); ++i) {
        CHECK_MESSAGE(runs[i].code == 0, cmds[i] << "\n" << runs[i].out);
        ok += runs[i].code == 0 && runs[i].out.find("_check: OK") != std::string::npos;
    }
    CHECK(ok == runs.size());
    MESSAGE(ok << " of " << runs.size() << " outputs passed the npm draco3d / meshoptimizer decode checks");
}

}  // namespace

// The independent decoders (node) are what this checks: a tool-dependent case.
// Runs check(sample path, a folder of its own, files, checks) on every sample, then the decoder
// checks it queued and the validator on the files it listed.
template <typename Check>
void checkEverySample(Check check) {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::vector<std::vector<std::string>> files;
    std::vector<std::string> checks;
    int n = 0;
    for (const std::string& name : sampleFiles()) {
        fs::path dir = tmp.path / std::to_string(n++);
        fs::create_directory(dir);
        check(sample(name.c_str()), dir, files, checks);
    }
    runDecoderChecks(checks, tmp.path);
    checkValidLikeInput(files);
}

TEST_CASE("compression: every sample as --draco, --draco-fallback, --meshopt, --quantize, --meshopt --quantize" *
          doctest::test_suite("corpus")) {
    checkEverySample([](const std::string& input, const fs::path& dir, std::vector<std::vector<std::string>>& files,
                        std::vector<std::string>& checks) { checkCompressedVariants(input, dir, files, checks); });
}

TEST_CASE("compression: every model in ../shared/models as --draco, --draco-fallback, --meshopt, --meshopt --quantize" *
          doctest::test_suite("corpus")) {
    std::vector<std::string> models = corpusModels();
    if (models.empty()) return;
    TempDir tmp;
    std::vector<std::vector<std::string>> files;
    std::vector<std::string> checks;
    int n = 0;
    for (const std::string& model : models) {
        fs::path dir = tmp.path / std::to_string(n++);
        fs::create_directory(dir);
        // --quantize alone is --meshopt --quantize without the lossless codec: samples only. A
        // model over kRepeatedRunTriangles gets one level (its codecs' ranges are those of its
        // mesh; the layout of longer chains is checked on the others) and no --draco, which
        // writes the bitstreams of --draco-fallback, the variant the independent decoder reads.
        // Its variants compress the plain output (Reuse::plain_output): each would simplify its
        // big meshes again (3 of the 4 simplifications, most of this case's time). The codecs on
        // an input's own layout (interleaved, sparse, Draco and quantized inputs, unknown
        // extensions) and on levels as they are made are checked on the smaller models, every
        // variant from the input.
        if (declaredTriangles(model) <= kRepeatedRunTriangles) checkCompressedVariants(model, dir, files, checks, {"quantize"});
        else checkCompressedVariants(model, dir, files, checks, {"quantize", "draco"}, 1, Reuse::plain_output);
    }
    runDecoderChecks(checks, tmp.path);
    checkValidLikeInput(files);
}

// ---------------------------------------------------------------------------------------------
// --emit files with --meshopt: each level file a scene of its own
// ---------------------------------------------------------------------------------------------

namespace {

// A level file written with --meshopt holds only its own data: its own buffer is the compressed
// streams and raw views it uses, packed (gaps only to 4-byte alignment), and its fallback buffer
// is covered exactly by its compressed views' decoded layouts, none overlapping. A .gltf's files
// may also refer to their shared .bin (<stem>_shared.bin, bytes two or more files use): there a
// range only has to be inside it and 4-aligned. Returns how many views are compressed.
size_t checkOwnBuffers(const std::string& path) {
    INFO(path);
    auto endsWith = [](const std::string& s, const std::string& tail) {
        return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
    };
    Gltf g(path);
    const Json& buffers = g.arr("buffers");
    int64_t own = -1, fallback_buffer = -1, shared = -1;
    for (size_t b = 0; b < buffers.size(); ++b) {
        INFO("buffer " << b << ": " << buffers[b].dump());
        if (isMeshoptFallback(buffers[b])) {
            CHECK(fallback_buffer < 0);
            CHECK_FALSE(buffers[b].contains("uri"));
            fallback_buffer = int64_t(b);
        } else if (buffers[b].contains("uri") && endsWith(buffers[b]["uri"].get<std::string>(), "_shared.bin")) {
            CHECK(shared < 0);
            CHECK_FALSE(endsWith(path, ".glb"));
            shared = int64_t(b);
        } else {
            CHECK(own < 0);
            own = int64_t(b);
        }
    }
    REQUIRE(fallback_buffer >= 0);
    using Ranges = std::vector<std::pair<uint64_t, uint64_t>>;  // [begin, end)
    Ranges data, fallback;
    auto range = [](const Json& r) {
        uint64_t begin = r.value("byteOffset", uint64_t(0));
        return std::make_pair(begin, begin + r["byteLength"].get<uint64_t>());
    };
    auto data_range = [&](const Json& r) {
        const int64_t b = r["buffer"].get<int64_t>();
        if (b == shared) {
            const auto ab = range(r);
            CHECK(ab.first % 4 == 0);
            CHECK(ab.second <= buffers[size_t(shared)]["byteLength"].get<uint64_t>());
            return;
        }
        CHECK(b == own);
        data.push_back(range(r));
    };
    size_t compressed = 0;
    for (const Json& v : g.arr("bufferViews")) {
        if (v.contains("extensions") && v["extensions"].contains("EXT_meshopt_compression")) {
            ++compressed;
            CHECK(v["buffer"] == fallback_buffer);
            fallback.push_back(range(v));
            data_range(v["extensions"]["EXT_meshopt_compression"]);
        } else {
            data_range(v);
        }
    }
    auto packed = [](Ranges r, uint64_t length, const char* what) {
        INFO(what << ", byteLength " << length);
        std::sort(r.begin(), r.end());
        uint64_t end = 0;
        for (const auto& [begin, stop] : r) {
            CHECK(begin >= end);     // no overlap
            CHECK(begin - end < 4);  // no gap but the alignment
            end = stop;
        }
        CHECK(end <= length);
        CHECK(length - end < 4);
    };
    if (own >= 0) packed(data, buffers[size_t(own)]["byteLength"].get<uint64_t>(), "the file's own buffer");
    else CHECK(data.empty());
    packed(fallback, buffers[size_t(fallback_buffer)]["byteLength"].get<uint64_t>(), "the fallback buffer");
    CHECK(compressed > 0);
    return compressed;
}

// One input as --emit files plain, with --meshopt (as .glb and as .gltf) and with --meshopt
// --quantize (as the input's format); every level file of the meshopt runs is checked against the plain run's file of
// the same level (which test_pipeline.cpp checks for vertex subsets and cracks): the same meshes
// and nodes, the same triangles decoded (gltf-lod's reader here, npm meshoptimizer's decoder in
// `checks`), buffers of its own. The files go to `files` (input first) for the validator.
void checkMeshoptLevelFiles(const std::string& input, const fs::path& dir, const std::string& args,
                            std::vector<std::vector<std::string>>& files, std::vector<std::string>& checks) {
    INFO(input);
    const std::string plain = (dir / "plain.glb").string(), mo = (dir / "meshopt.glb").string(),
                      mo_gltf = (dir / "meshopt.gltf").string(), moq = (dir / ("meshoptq" + ext(input))).string();
    std::vector<std::string> cmds;
    for (const auto& [out, extra] : {std::pair<std::string, const char*>{plain, ""}, {mo, " --meshopt"}, {mo_gltf, " --meshopt"},
                                     {moq, " --meshopt --quantize"}})
        cmds.push_back(quote(GLTFLOD_CLI_PATH) + " " + quote(input) + " -q --emit files " + args + extra + " -o " + quote(out));
    fs::path jobs = dir / "jobs";
    fs::create_directory(jobs);
    std::vector<Run> runs = runParallel(cmds, jobs);
    for (size_t i = 0; i < runs.size(); ++i) REQUIRE_MESSAGE(runs[i].code == 0, cmds[i] << "\n" << runs[i].out);
    size_t levels = 0;
    while (fs::exists(levelFilePath(plain, levels + 1))) ++levels;
    REQUIRE(levels > 0);
    for (const std::string& out : {mo, mo_gltf, moq}) {
        CHECK(fs::exists(levelFilePath(out, levels)));
        CHECK_FALSE(fs::exists(levelFilePath(out, levels + 1)));
    }
    for (size_t k = 0; k <= levels; ++k) {
        const std::string p = levelFilePath(plain, k), a = levelFilePath(mo, k), b = levelFilePath(mo_gltf, k), q = levelFilePath(moq, k);
        INFO("level " << k << ": " << a);
        Gltf gp(p);
        for (const std::string& f : {a, b, q}) {
            INFO(f);
            checkOwnBuffers(f);
            Gltf g(f);
            CHECK(contains(g.doc.value("extensionsRequired", Json()), "EXT_meshopt_compression"));
            // The same meshes as the plain level file (each only what it shows), the same nodes.
            CHECK(g.arr("meshes").size() == gp.arr("meshes").size());
            CHECK(g.arr("materials").size() == gp.arr("materials").size());
            REQUIRE(g.arr("nodes").size() == gp.arr("nodes").size());
            for (size_t i = 0; i < gp.arr("nodes").size(); ++i) CHECK(g.doc["nodes"][i].value("mesh", -1) == gp.doc["nodes"][i].value("mesh", -1));
        }
        checkMeshoptLossless(p, a);
        checkMeshoptLossless(p, b);
        checkQuantized(a, q);
        if (meshoptCheckAvailable()) {
            checks.push_back(meshoptCheckCommand() + " " + quote(a) + " " + quote(p));
            checks.push_back(meshoptCheckCommand() + " " + quote(b) + " " + quote(p));
            checks.push_back(meshoptCheckCommand() + " --lossy " + quote(q) + " " + quote(p));
        }
        files.push_back({input, p, a, b, q});
    }
}

}  // namespace

TEST_CASE("compression: --emit files --meshopt on every sample: each level file decodes to the plain one's, buffers of its own" *
          doctest::test_suite("corpus")) {
    checkEverySample([](const std::string& input, const fs::path& dir, std::vector<std::vector<std::string>>& files,
                        std::vector<std::string>& checks) { checkMeshoptLevelFiles(input, dir, "", files, checks); });
}

// Textures (.gltf and .glb), skins, morph targets and animations, instancing, sparse accessors,
// quantized and Draco inputs.
TEST_CASE("compression: --emit files --meshopt on corpus models" * doctest::test_suite("corpus")) {
    const char* const models[] = {"gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf", "gltf/RobotExpressive/RobotExpressive.glb",
                                  "gltf/teapots_galore/glTF/teapots_galore.gltf", "gltf/SimpleSparseAccessor/glTF/SimpleSparseAccessor.gltf",
                                  "gltf/Lantern/glTF-Quantized/Lantern.gltf", "gltf/BoomBox/glTF-Draco/BoomBox.gltf",
                                  "gltf/kenney-city/building-small-c.glb"};
    TempDir tmp;
    std::vector<std::vector<std::string>> files;
    std::vector<std::string> checks;
    int n = 0;
    for (const char* m : models) {
        const std::string model = kModels + "/" + m;
        if (!corpusPresent(model)) continue;
        fs::path dir = tmp.path / std::to_string(n++);
        fs::create_directory(dir);
        checkMeshoptLevelFiles(model, dir, "--jobs 1", files, checks);  // two runs at a time
    }
    runDecoderChecks(checks, tmp.path);
    checkValidLikeInput(files);
}

TEST_CASE("compression: morph targets under Draco keep their vertex order") {
    REQUIRE(samplesPresent());
    std::vector<std::string> inputs = {sample("morph_shape.glb")};
    const std::string stress = kModels + "/gltf/MorphStressTest/glTF-Embedded/MorphStressTest.gltf";
    if (corpusPresent(stress)) inputs.push_back(stress);
    TempDir tmp;
    for (const std::string& input : inputs) {
        INFO(input);
        std::string out = tmp / "draco.glb";
        Run r = runOn(input, "--draco -o " + quote(out));
        REQUIRE(r.code == 0);
        Gltf g(out);
        size_t morph = 0, compressed = 0;
        for (const Json& mesh : g.arr("meshes"))
            for (const Json& prim : mesh["primitives"]) {
                if (!prim.contains("targets")) continue;
                ++morph;
                bool draco = prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression");
                compressed += draco;
                if (!draco) continue;
                // Targets stay ordinary accessors, indexed by the decoded point order.
                size_t points = g.doc["accessors"][prim["attributes"]["POSITION"].get<size_t>()]["count"];
                for (const Json& t : prim["targets"])
                    for (auto it = t.begin(); it != t.end(); ++it) CHECK(g.doc["accessors"][it.value().get<size_t>()]["count"] == points);
            }
        CHECK(morph > 0);
        // Either encoded in order (draco_check.mjs verifies the order in the variant tests) or
        // left uncompressed with a warning.
        size_t warned = 0;
        for (size_t at = 0; (at = r.out.find("did not keep the vertex order", at)) != std::string::npos; ++at) ++warned;
        CHECK(compressed + warned == morph);
        MESSAGE(input << ": " << compressed << " of " << morph << " morph primitives Draco-compressed in order");
    }
}

// Issue 22, item 0: RobotExpressive's hand has weights of 1.0000001 (float normalisation) in one
// primitive only; that primitive's weights stayed lossless while the other primitive and the
// levels went on the 12-bit grid: two grids in one mesh. Built here from the skinned sample: the
// mesh split into two primitives, the second with its own weights, one of them an ulp past 1.
TEST_CASE("compression: skin weights an ulp past 1 keep one grid for the mesh and its levels" * doctest::test_suite("corpus")) {
    REQUIRE(samplesPresent());
    Gltf in(sample("skinned_cylinder.glb"));
    Json doc = in.doc;
    REQUIRE(doc["meshes"].size() == 1);
    REQUIRE(doc["meshes"][0]["primitives"].size() == 1);
    Json prim = doc["meshes"][0]["primitives"][0];
    std::string bin = in.buffers.at(0);
    while (bin.size() % 4) bin += '\0';
    auto appendView = [&](const std::string& bytes) {
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}});
        bin += bytes;
        while (bin.size() % 4) bin += '\0';
        return doc["bufferViews"].size() - 1;
    };
    // Indices as uint32, split in two halves of whole triangles.
    AccessorData ind = in.accessor(prim["indices"]);
    std::vector<uint32_t> idx(ind.count);
    for (size_t i = 0; i < ind.count; ++i) {
        uint32_t v = 0;
        memcpy(&v, &ind.bytes[i * ind.elem_size], ind.elem_size);
        idx[i] = v;
    }
    size_t half = idx.size() / 6 * 3;
    REQUIRE(half > 0);
    std::string idx_bytes(reinterpret_cast<const char*>(idx.data()), idx.size() * 4);
    size_t idx_view = appendView(idx_bytes);
    Json a0 = {{"bufferView", idx_view}, {"componentType", 5125}, {"count", half}, {"type", "SCALAR"}};
    Json a1 = {{"bufferView", idx_view}, {"byteOffset", half * 4}, {"componentType", 5125}, {"count", idx.size() - half}, {"type", "SCALAR"}};
    doc["accessors"].push_back(a0);
    doc["accessors"].push_back(a1);
    size_t first = doc["accessors"].size() - 2;
    // The second primitive's weights: a copy, every vertex that has one full weight nudged to
    // 1.0000001 (the next float above 1).
    size_t wa = prim["attributes"]["WEIGHTS_0"];
    AccessorData w = in.accessor(wa);
    REQUIRE(w.component_type == 5126);
    std::vector<float> wf(w.count * 4);
    memcpy(wf.data(), w.bytes.data(), wf.size() * 4);
    const float above = std::nextafter(1.0f, 2.0f);
    size_t nudged = 0;
    for (float& x : wf)
        if (x == 1.0f) x = above, ++nudged;
    REQUIRE(nudged > 0);
    Json wacc = doc["accessors"][wa];
    wacc["bufferView"] = appendView(std::string(reinterpret_cast<const char*>(wf.data()), wf.size() * 4));
    wacc.erase("byteOffset");
    doc["accessors"].push_back(wacc);
    Json p0 = prim, p1 = prim;
    p0["indices"] = first;
    p1["indices"] = first + 1;
    p1["attributes"]["WEIGHTS_0"] = doc["accessors"].size() - 1;
    doc["meshes"][0]["primitives"] = Json::array({p0, p1});
    doc["buffers"][0]["byteLength"] = bin.size();
    TempDir tmp;
    std::string input = tmp / "two_prims.glb";
    {
        std::string text = doc.dump();
        while (text.size() % 4) text += ' ';
        auto u32 = [](uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); };
        writeBytes(input, "glTF" + u32(2) + u32(uint32_t(28 + text.size() + bin.size())) + u32(uint32_t(text.size())) + "JSON" + text +
                              u32(uint32_t(bin.size())) + std::string("BIN\0", 4) + bin);
    }
    std::string plain = tmp / "plain.glb", fb = tmp / "fb.glb", q = tmp / "q.glb";
    REQUIRE(runOn(input, "--levels 3 -q -o " + quote(plain)).code == 0);
    Run d = runOn(input, "--levels 3 -q --draco --draco-fallback -o " + quote(fb));
    REQUIRE_MESSAGE(d.code == 0, d.out);
    Run r = runOn(input, "--levels 3 -q --quantize -o " + quote(q));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    // --quantize: every primitive of every level has 8-bit weights.
    Gltf gq(q);
    size_t prims = 0;
    for (const Json& mesh : gq.arr("meshes"))
        for (const Json& pr : mesh["primitives"]) {
            const Json& acc = gq.doc["accessors"][pr["attributes"]["WEIGHTS_0"].get<size_t>()];
            CHECK(acc["componentType"] == 5121);
            CHECK(acc.value("normalized", false));
            ++prims;
        }
    CHECK(prims >= 4);  // two primitives, and at least one level
    // --draco: the independent decoder checks one grid per LOD group and semantic.
    if (dracoCheckAvailable()) {
        Run c = runShell(dracoCheckCommand() + " " + quote(fb) + " " + quote(plain));
        CHECK_MESSAGE(c.code == 0, c.out);
    }
    checkValid({plain, fb, q});
}

TEST_CASE("compression: option errors exit 1") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::string out = tmp / "out.glb";
    for (const char* args : {"--draco --meshopt", "--draco --quantize", "--draco-fallback", "--draco --draco-position-bits 0",
                             "--draco --draco-normal-bits 31", "--draco --draco-speed 11", "--draco --draco-texcoord-bits x"}) {
        INFO(args);
        Run r = runOn(sample("uv_sphere.glb"), std::string(args) + " -o " + quote(out));
        CHECK(r.code == 1);
        CHECK_FALSE(fs::exists(out));
    }
}

TEST_CASE("compression: Draco bits and speed change the output as asked; .gltf outputs") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    auto size = [&](const std::string& args, const std::string& name) {
        std::string out = tmp / name;
        Run r = runOn(sample("uv_sphere.glb"), args + " -q -o " + quote(out));
        REQUIRE_MESSAGE(r.code == 0, r.out);
        return fs::file_size(out);
    };
    uintmax_t p14 = size("--draco", "p14.glb"), p10 = size("--draco --draco-position-bits 10", "p10.glb");
    uintmax_t p18 = size("--draco --draco-position-bits 18", "p18.glb");
    CHECK(p10 < p14);
    CHECK(p14 < p18);
    uintmax_t n6 = size("--draco --draco-normal-bits 6", "n6.glb"), t8 = size("--draco --draco-texcoord-bits 8", "t8.glb");
    CHECK(n6 < p14);
    CHECK(t8 < p14);
    CHECK(size("--draco --draco-speed 0", "s0.glb") <= size("--draco --draco-speed 10", "s10.glb"));
    if (dracoCheckAvailable()) {
        std::string plain = tmp / "plain.glb";
        REQUIRE(runOn(sample("uv_sphere.glb"), "-q -o " + quote(plain)).code == 0);
        for (const char* f : {"p10.glb", "p18.glb", "n6.glb", "t8.glb"}) {
            Run d = runShell(dracoCheckCommand() + " " + quote(tmp / f) + " " + quote(plain));
            CHECK_MESSAGE(d.code == 0, d.out);
        }
    }
    // .gltf + .bin outputs: buffer 0 is the .bin; the meshopt fallback buffer has no uri.
    std::vector<std::string> outs;
    for (const char* args : {"--draco", "--meshopt", "--meshopt --quantize"}) {
        INFO(args);
        fs::path dir = tmp.path / ("gltf" + std::to_string(outs.size()));
        fs::create_directory(dir);
        std::string out = (dir / "out.gltf").string();
        Run r = runOn(sample("two_materials.gltf"), std::string(args) + " -q -o " + quote(out));
        REQUIRE_MESSAGE(r.code == 0, r.out);
        Gltf g(out);
        REQUIRE(g.arr("buffers").size() >= 1);
        CHECK(g.doc["buffers"][0].contains("uri"));
        for (size_t b = 1; b < g.arr("buffers").size(); ++b) {
            CHECK(isMeshoptFallback(g.doc["buffers"][b]));
            CHECK_FALSE(g.doc["buffers"][b].contains("uri"));
        }
        outs.push_back(out);
    }
    checkValid(outs);
}

TEST_CASE("compression: gltf-lod reads its own compressed outputs back") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::vector<std::string> outs;
    for (const char* args : {"--draco", "--meshopt --quantize"}) {
        INFO(args);
        std::string first = tmp / "first.glb", second = tmp / ("second" + std::to_string(outs.size()) + ".glb");
        REQUIRE(runOn(sample("two_materials.gltf"), std::string(args) + " -q -o " + quote(first)).code == 0);
        // The LOD0 nodes already carry MSFT_lod: they are left as is; the data decodes and is re-encoded.
        Run r = runOn(first, std::string(args) + " -o " + quote(second));
        CHECK_MESSAGE(r.code == 0, r.out);
        outs.push_back(second);
    }
    checkValid(outs);
}

// An extension gltf-lod does not know may refer to accessors or bufferViews by index: nothing of
// the input is renumbered or dropped, the new streams are appended after it, and --meshopt is not
// applied.
TEST_CASE("compression: an unknown extension in use keeps the input's accessors and views where they were") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    fs::copy_file(sample("two_materials.bin"), tmp / "two_materials.bin");
    Json doc = Json::parse(readBytes(sample("two_materials.gltf")));
    doc["extensionsUsed"] = {"EXT_gltflod_test_unknown"};
    writeBytes(tmp / "unknown.gltf", doc.dump());
    Gltf in(tmp / "unknown.gltf");
    std::vector<std::string> outs;
    for (const char* args : {"--quantize", "--meshopt --quantize", "--draco", "--draco --draco-fallback"}) {
        INFO(args);
        std::string out = tmp / ("out" + std::to_string(outs.size()) + ".glb");
        Run r = runOn(tmp / "unknown.gltf", std::string(args) + " -o " + quote(out));
        REQUIRE_MESSAGE(r.code == 0, r.out);
        CHECK(r.out.find("EXT_gltflod_test_unknown may refer to accessors or bufferViews: unused data is kept") != std::string::npos);
        Gltf g(out);
        REQUIRE(g.arr("accessors").size() > in.arr("accessors").size());
        for (size_t a = 0; a < in.arr("accessors").size(); ++a) {
            INFO("accessors[" << a << "]");
            CHECK(accessorDigest(g, a) == accessorDigest(in, a));
        }
        CHECK_FALSE(contains(g.arr("extensionsUsed"), "EXT_meshopt_compression"));
        outs.push_back(out);
    }
    checkValid(outs);
}

TEST_CASE("compression: --quantize puts the dequantization on a node only when nothing else moves it") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    Gltf g(sample("uv_sphere.glb"));
    REQUIRE(g.glb);
    // The sphere's node without its own transform, and no level (every --triangles value is above
    // the mesh's count), so the mesh stays on that node.
    Json doc = g.doc;
    doc["nodes"][0].erase("translation");
    std::string bin = g.buffers[0];
    while (bin.size() % 4) bin += '\0';
    auto put = [&](float v) { bin.append(reinterpret_cast<const char*>(&v), 4); };
    size_t at = bin.size();
    for (float v : {0.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f}) put(v);
    doc["buffers"][0]["byteLength"] = bin.size();
    size_t views = doc["bufferViews"].size(), accessors = doc["accessors"].size();
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at}, {"byteLength", 8}});
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", at + 8}, {"byteLength", 24}});
    doc["accessors"].push_back({{"bufferView", views}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0.0}}, {"max", {1.0}}});
    doc["accessors"].push_back({{"bufferView", views + 1}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}});
    Json animated = doc;
    animated["animations"] = Json::array({{{"samplers", {{{"input", accessors}, {"output", accessors + 1}}}},
                                           {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}}}});
    // A node with its own TRS (a rotation and a non-uniform scale): the dequantization D is
    // composed into it (M x D keeps TRS form), which checkQuantized measures against the plain
    // output through both nodes' matrices; one with a matrix likewise; one with a child is left.
    const double h = std::sqrt(0.5);
    Json trs = doc, matrix = doc, parent = doc;
    trs["nodes"][0]["translation"] = {1.0, -2.0, 3.0};
    trs["nodes"][0]["rotation"] = {0.0, h, 0.0, h};
    trs["nodes"][0]["scale"] = {1.0, 2.0, 0.5};
    matrix["nodes"][0]["matrix"] = {0.0, 0.0, -2.0, 0.0, 0.0, 3.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 5.0, 6.0, 7.0, 1.0};
    parent["nodes"].push_back({{"name", "child"}});
    parent["nodes"][0]["children"] = {parent["nodes"].size() - 1};
    for (const auto& variant : {std::pair<const char*, const Json*>{"trs", &trs}, {"matrix", &matrix}, {"parent", &parent}}) {
        const char* name = variant.first;  // not a structured binding: clang 14 cannot capture those
        const Json* d = variant.second;
        INFO(name);
        std::string input = tmp / (std::string(name) + ".glb"), plain = tmp / (std::string(name) + ".plain.glb"), out = tmp / (std::string(name) + ".q.glb");
        writeBytes(input, glbBytes(*d, bin));
        for (const auto& [file, args] : {std::pair<std::string, const char*>{plain, ""}, {out, "--quantize"}}) {
            Run r = runOn(input, std::string("--triangles 100000 ") + args + " -o " + quote(file));
            REQUIRE_MESSAGE(r.code == 0, r.out);
            if (std::string(name) == "parent" && *args) CHECK(r.out.find("nodes[0] has children") != std::string::npos);
        }
        CHECK(checkQuantized(plain, out) == (std::string(name) == "parent" ? 0u : 1u));
        Gltf q(out);
        if (std::string(name) == "trs") CHECK(q.doc["nodes"][0]["rotation"] == trs["nodes"][0]["rotation"]);
        if (std::string(name) == "matrix") CHECK_FALSE(q.doc["nodes"][0].contains("scale"));
        checkValid({out});
    }
    for (bool animate : {false, true}) {
        INFO((animate ? "animated" : "still"));
        std::string input = tmp / (animate ? "animated.glb" : "still.glb"), out = tmp / (animate ? "animated.q.glb" : "still.q.glb");
        writeBytes(input, glbBytes(animate ? animated : doc, bin));
        Run r = runOn(input, "--triangles 100000 --quantize -o " + quote(out));
        REQUIRE_MESSAGE(r.code == 0, r.out);
        Gltf q(out);
        const Json& node = q.doc["nodes"][0];
        int position_type = q.doc["accessors"][q.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"].get<size_t>()]["componentType"];
        if (animate) {
            CHECK(position_type == 5126);
            CHECK_FALSE(node.contains("scale"));
            CHECK(r.out.find("may have an animated transform") != std::string::npos);
        } else {
            CHECK(position_type == 5123);
            CHECK(node.contains("scale"));
            CHECK(node.contains("translation"));
        }
        // Normals are quantized either way: they need no transform.
        CHECK(q.doc["accessors"][q.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"].get<size_t>()]["componentType"] == 5120);
        checkValid({out});
    }
}

// ---------------------------------------------------------------------------------------------
// The compression grids on small hand-built inputs, with exact expectations (docs/MUTATION.md)
// ---------------------------------------------------------------------------------------------

namespace {

// An n x n grid of quads (two triangles each), vertex (i, j) = (i, j) / n in [0, 1]^2.
std::vector<uint32_t> gridIndices(uint32_t n) {
    std::vector<uint32_t> idx;
    for (uint32_t j = 0; j < n; ++j)
        for (uint32_t i = 0; i < n; ++i) {
            uint32_t a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
            idx.insert(idx.end(), {a, b, d, a, d, c});
        }
    return idx;
}

struct FloatAttribute {
    std::string name, type;  // "POSITION", "VEC3"
    std::vector<float> values;
};

// One mesh of one indexed triangle primitive on node 0, as a GLB. With `skinned`, JOINTS_0
// (0, 1, 0, 0) in every vertex is added and node 0 has skin 0, whose joints are node 1 and its
// child node 2: a WEIGHTS_0 may weigh joints 0 and 1, each named once with a non-zero weight
// (ACCESSOR_JOINTS_INDEX_DUPLICATE otherwise).
std::string smallGlb(const std::vector<FloatAttribute>& attributes, const std::vector<uint32_t>& indices, bool skinned) {
    Json doc = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0}}}}}};
    std::string bin;
    Json prim = {{"mode", 4}, {"attributes", Json::object()}};
    auto view = [&](const void* data, size_t bytes, int target) {
        doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes}, {"target", target}});
        bin.append(static_cast<const char*>(data), bytes);
        while (bin.size() % 4) bin += '\0';
        return doc["bufferViews"].size() - 1;
    };
    size_t count = 0;
    for (const FloatAttribute& a : attributes) {
        size_t k = a.type == "VEC2" ? 2 : a.type == "VEC3" ? 3 : 4;
        count = a.values.size() / k;
        Json lo = Json::array(), hi = Json::array();
        for (size_t c = 0; c < k; ++c) {
            float mn = a.values[c], mx = a.values[c];
            for (size_t v = 0; v < count; ++v) mn = std::min(mn, a.values[v * k + c]), mx = std::max(mx, a.values[v * k + c]);
            lo.push_back(mn), hi.push_back(mx);
        }
        size_t bv = view(a.values.data(), a.values.size() * 4, 34962);
        doc["accessors"].push_back({{"bufferView", bv}, {"componentType", 5126}, {"count", count}, {"type", a.type}, {"min", lo}, {"max", hi}});
        prim["attributes"][a.name] = doc["accessors"].size() - 1;
    }
    if (skinned) {
        std::vector<uint8_t> joints(count * 4, 0);
        for (size_t v = 0; v < count; ++v) joints[v * 4 + 1] = 1;
        size_t bv = view(joints.data(), joints.size(), 34962);
        doc["accessors"].push_back({{"bufferView", bv}, {"componentType", 5121}, {"count", count}, {"type", "VEC4"}});
        prim["attributes"]["JOINTS_0"] = doc["accessors"].size() - 1;
    }
    size_t iv = view(indices.data(), indices.size() * 4, 34963);
    doc["accessors"].push_back({{"bufferView", iv}, {"componentType", 5125}, {"count", indices.size()}, {"type", "SCALAR"}});
    prim["indices"] = doc["accessors"].size() - 1;
    doc["meshes"] = Json::array({{{"primitives", Json::array({prim})}}});
    doc["nodes"] = Json::array({{{"mesh", 0}}});
    if (skinned) {
        doc["nodes"][0]["skin"] = 0;
        doc["nodes"].push_back({{"name", "joint"}, {"children", {2}}});
        doc["nodes"].push_back({{"name", "joint1"}});
        doc["scenes"][0]["nodes"].push_back(1);
        doc["skins"] = Json::array({{{"joints", {1, 2}}}});
    }
    doc["buffers"] = Json::array({{{"byteLength", bin.size()}}});
    return glbBytes(doc, bin);
}

// Whether every primitive of every mesh of the output is Draco-compressed.
bool allDraco(const Gltf& g) {
    size_t n = 0;
    for (const Json& mesh : g.arr("meshes"))
        for (const Json& prim : mesh["primitives"]) {
            if (!prim.contains("extensions") || !prim["extensions"].contains("KHR_draco_mesh_compression")) return false;
            ++n;
        }
    return n > 0;
}

}  // namespace

TEST_CASE("compression: --quantize rounds a texture coordinate's 12-bit grid value k to round(k * 65535 / 4095)") {
    // quantize.cpp: u in [0, 1] becomes k = round(u * 4095), stored as the normalized ushort
    // round(k * 65535 / 4095) (so that it decodes to k / 4095 within 2^-17). k * 65535 / 4095 =
    // 16 k + k / 273, so for k mod 273 >= 137 rounding and truncating differ by one: k = 200 is
    // stored as 3201 (3200.73 rounded), not 3200. The grid's u, v values are k / 4095 for the k
    // below (and one value off the grid, 0.3, float 0.3 is k = 1228.50005 -> 1229 -> 19668.502 -> 19669).
    TempDir tmp;
    const uint32_t n = 4;
    const uint32_t ku[n + 1] = {0, 200, 1500, 2600, 4095}, kv[n + 1] = {150, 410, 1000, 3333, 4000};
    std::vector<float> pos, uv;
    for (uint32_t j = 0; j <= n; ++j)
        for (uint32_t i = 0; i <= n; ++i) {
            pos.insert(pos.end(), {float(i), float(j), 0.1f * float((i * 7 + j * 3) % 5)});
            uv.push_back(i == 3 && j == 3 ? 0.3f : float(ku[i] / 4095.0));
            uv.push_back(float(kv[j] / 4095.0));
        }
    std::string input = tmp / "uv.glb", out = tmp / "uv.q.glb";
    writeBytes(input, smallGlb({{"POSITION", "VEC3", pos}, {"TEXCOORD_0", "VEC2", uv}}, gridIndices(n), false));
    Run r = runOn(input, "--triangles 100000 --quantize -o " + quote(out));  // no level: every vertex stays
    REQUIRE_MESSAGE(r.code == 0, r.out);
    // The expected stored pairs, in any order (the output may reorder vertices).
    std::vector<std::pair<uint32_t, uint32_t>> want, got;
    auto stored = [](uint32_t k) { return uint32_t(std::lround(double(k) * 65535.0 / 4095.0)); };
    for (uint32_t j = 0; j <= n; ++j)
        for (uint32_t i = 0; i <= n; ++i) want.push_back({i == 3 && j == 3 ? 19669u : stored(ku[i]), stored(kv[j])});
    CHECK(stored(200) == 3201);
    Gltf q(out);
    const Json& prim = q.doc["meshes"][0]["primitives"][0];
    e2e::AccessorData t = q.accessor(prim["attributes"]["TEXCOORD_0"]);
    REQUIRE(t.component_type == 5123);
    REQUIRE(t.normalized);
    REQUIRE(t.count == want.size());
    for (size_t v = 0; v < t.count; ++v) {
        uint16_t x[2];
        memcpy(x, t.bytes.data() + v * t.elem_size, 4);
        got.push_back({x[0], x[1]});
    }
    std::sort(want.begin(), want.end());
    std::sort(got.begin(), got.end());
    CHECK(got == want);
}

TEST_CASE("compression: --quantize puts textured UVs on a grid of their own under a composed KHR_texture_transform") {
    // quantize.cpp planTexcoords: four 4 x 4 grids.
    //   mesh 0: material 0, UVs tiled over [-2.5, 3.7] x [-1.25, 2.5]; material 0's base colour
    //           texture has a transform with a rotation, its normal texture none;
    //   mesh 1: material 0 too, UVs in [0.2, 0.4]: one grid for the class, over both meshes;
    //   mesh 2: no material: the fixed [0, 1] grid, round(round(u x 4095) x 65535 / 4095);
    //   mesh 3: material 1, whose primitive has a morph target moving TEXCOORD_0: the fixed grid,
    //           and material 1 gets no transform.
    // Every texture must show what it showed (checkQuantized through both materials' transforms),
    // and the stored values of meshes 0 and 1 are the small grid values k = round((u - offset) x 4095).
    TempDir tmp;
    const uint32_t n = 4;
    Model m;
    std::vector<uint32_t> idx = gridIndices(n);
    auto grid = [&](double u0, double u1, double v0, double v1, int material, bool morph) {
        std::vector<float> pos, uv, duv;
        for (uint32_t j = 0; j <= n; ++j)
            for (uint32_t i = 0; i <= n; ++i) {
                pos.insert(pos.end(), {float(i), float(j), 0.1f * float((i * 7 + j * 3) % 5)});
                uv.insert(uv.end(), {float(u0 + (u1 - u0) * i / n), float(v0 + (v1 - v0) * j / n)});
                duv.insert(duv.end(), {0.01f, 0.0f});
            }
        Json prim = {{"attributes", {{"POSITION", m.floats(pos, "VEC3")}, {"TEXCOORD_0", m.floats(uv, "VEC2")}}}, {"indices", m.indices(idx)}};
        if (material >= 0) prim["material"] = material;
        if (morph) prim["targets"] = Json::array({Json{{"TEXCOORD_0", m.floats(duv, "VEC2")}}});
        Json mesh = {{"primitives", Json::array({prim})}};
        if (morph) mesh["weights"] = {0.5};
        m.json["meshes"].push_back(mesh);
        m.json["nodes"].push_back({{"mesh", m.json["meshes"].size() - 1}});
    };
    grid(-2.5, 3.7, -1.25, 2.5, 0, false);
    grid(0.2, 0.4, 0.2, 0.4, 0, false);
    grid(0.1, 0.9, 0.3, 0.7, -1, false);
    grid(0.1, 0.9, 0.3, 0.7, 1, true);
    m.json["scenes"] = Json::array({Json{{"nodes", {0, 1, 2, 3}}}});
    m.json["scene"] = 0;
    m.json["images"] = Json::array({Json{{"uri", "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg=="}}});
    m.json["textures"] = Json::array({Json{{"source", 0}}});
    Json rotated = {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.1, 0.2}}, {"rotation", 0.7}, {"scale", {2.0, 3.0}}}}}}};
    m.json["materials"] = Json::array({Json{{"pbrMetallicRoughness", {{"baseColorTexture", rotated}}}, {"normalTexture", {{"index", 0}}}},
                                       Json{{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}});
    m.json["extensionsUsed"] = {"KHR_texture_transform"};
    std::string input = tmp / "uv.glb", plain = tmp / "uv.plain.glb", out = tmp / "uv.q.glb";
    writeBytes(input, m.glb());
    for (const auto& [file, args] : {std::pair<std::string, const char*>{plain, ""}, {out, "--quantize"}}) {
        Run r = runOn(input, std::string("--triangles 100000 ") + args + " -o " + quote(file));  // no level: every vertex stays
        REQUIRE_MESSAGE(r.code == 0, r.out);
    }
    checkQuantized(plain, out);
    checkValidLikeInput({{input, plain, out}});
    Gltf q(out);
    CHECK(contains(q.doc["extensionsUsed"], "KHR_texture_transform"));
    const Json& mat0 = q.doc["materials"][0];
    const Json& base = mat0["pbrMetallicRoughness"]["baseColorTexture"]["extensions"]["KHR_texture_transform"];
    const Json& normal = mat0["normalTexture"]["extensions"]["KHR_texture_transform"];
    CHECK(base["rotation"].get<double>() == 0.7);
    CHECK(!normal.contains("rotation"));
    // The class's grid: step 1 / 4095 from offset floor(-2.5 x 4095) / 4095 (u) and floor(-1.25 x 4095) / 4095 (v).
    const double step = 1.0 / 4095, ou = std::floor(-2.5 * 4095) / 4095, ov = std::floor(-1.25 * 4095) / 4095;
    CHECK(normal["scale"][0].get<double>() == doctest::Approx(step * 65535).epsilon(1e-9));
    CHECK(normal["scale"][1].get<double>() == doctest::Approx(step * 65535).epsilon(1e-9));
    CHECK(normal["offset"][0].get<double>() == doctest::Approx(ou).epsilon(1e-9));
    CHECK(normal["offset"][1].get<double>() == doctest::Approx(ov).epsilon(1e-9));
    CHECK(base["scale"][0].get<double>() == doctest::Approx(2 * step * 65535).epsilon(1e-9));
    CHECK(!q.doc["materials"][1]["pbrMetallicRoughness"]["baseColorTexture"].contains("extensions"));
    auto stored = [&](size_t mesh) { return q.accessor(q.doc["meshes"][mesh]["primitives"][0]["attributes"]["TEXCOORD_0"]); };
    for (size_t mesh = 0; mesh < 4; ++mesh) {
        INFO("mesh " << mesh);
        e2e::AccessorData t = stored(mesh);
        REQUIRE(t.component_type == 5123);
        REQUIRE(t.normalized);
        e2e::AccessorData src = Gltf(input).accessor(m.json["meshes"][mesh]["primitives"][0]["attributes"]["TEXCOORD_0"]);
        std::multiset<std::pair<long, long>> want, got;
        for (size_t v = 0; v < t.count; ++v) {
            uint16_t x[2];
            float u[2];
            memcpy(x, t.bytes.data() + v * t.elem_size, 4);
            memcpy(u, src.bytes.data() + v * src.elem_size, 8);
            got.insert({x[0], x[1]});
            if (mesh < 2) want.insert({std::lround((u[0] - ou) / step), std::lround((u[1] - ov) / step)});
            else want.insert({std::lround(std::round(u[0] * 4095.0) * 65535.0 / 4095.0), std::lround(std::round(u[1] * 4095.0) * 65535.0 / 4095.0)});
        }
        CHECK(got == want);
    }
}

TEST_CASE("compression: --draco positions share one grid whose side is the group's widest extent, here y") {
    // A 6 x 6 grid bent along x (z = 2 x^2), extents 1 (x), 10 (y) and 2 (z), and its levels: one mesh group, one
    // explicit Draco grid for POSITION (draco_compress.cpp: origin = the group's minimum per
    // component, side = its largest extent, 10). Every primitive is compressed (a grid whose side
    // is the x extent would leave y values outside it: refused, left uncompressed), and every
    // decoded position is within half a step, 10 / (2^14 - 1) / 2, of an input vertex per
    // component (SESIMP's levels keep input positions).
    TempDir tmp;
    const uint32_t n = 6;
    std::vector<float> pos;
    for (uint32_t j = 0; j <= n; ++j)
        for (uint32_t i = 0; i <= n; ++i)
            pos.insert(pos.end(), {float(i) / n, 10.0f * float(j) / n - 5.0f, 2.0f * float(i * i) / float(n * n)});
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t v = 0; v < pos.size() / 3; ++v)
        for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], pos[v * 3 + c]), hi[c] = std::max(hi[c], pos[v * 3 + c]);
    REQUIRE(hi[1] - lo[1] == 10.0f);
    REQUIRE(hi[0] - lo[0] < hi[1] - lo[1]);
    REQUIRE(hi[2] - lo[2] < hi[1] - lo[1]);
    std::string input = tmp / "tall.glb", out = tmp / "tall.draco.glb";
    writeBytes(input, smallGlb({{"POSITION", "VEC3", pos}}, gridIndices(n), false));
    Run r = runOn(input, "--levels 2 --draco -o " + quote(out));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    CHECK_MESSAGE(r.out.find("left uncompressed") == std::string::npos, r.out);
    Gltf raw(out);
    CHECK(allDraco(raw));
    CHECK(raw.arr("meshes").size() >= 2);  // the mesh and at least one level: a group of several
    gltflod::Document d = gltflod::readDocument(out);
    const double half = 10.0 / 16383.0 / 2 * 1.001 + 1e-6;
    size_t checked = 0;
    for (const auto& mesh : d.json["meshes"])
        for (const auto& prim : mesh["primitives"]) {
            gltflod::AccessorData a = gltflod::readAccessor(d, prim["attributes"]["POSITION"].get<int64_t>());
            REQUIRE(a.component_type == 5126);
            const float* p = reinterpret_cast<const float*>(a.bytes.data());
            for (size_t v = 0; v < a.count; ++v) {
                bool near = false;
                for (size_t u = 0; u < pos.size() / 3 && !near; ++u)
                    near = std::fabs(p[v * 3] - pos[u * 3]) <= half && std::fabs(p[v * 3 + 1] - pos[u * 3 + 1]) <= half &&
                           std::fabs(p[v * 3 + 2] - pos[u * 3 + 2]) <= half;
                CHECK_MESSAGE(near, "decoded vertex " << v << " (" << p[v * 3] << ", " << p[v * 3 + 1] << ", " << p[v * 3 + 2]
                                                      << ") is not within half a grid step of an input vertex");
                ++checked;
            }
        }
    CHECK(checked > (n + 1) * (n + 1));
}

TEST_CASE("compression: --draco skin weights are on the grid k / (2^12 - 1), rounded to keep their sum") {
    // Every vertex weighs joints (0, 1, 0, 0) by (0.75, 0.25, 0, 0). Draco's weights are snapped
    // to k / 4095 (12 bits, draco_generic_bits) by largest remainder: 0.75 * 4095 = 3071.25 and
    // 0.25 * 4095 = 1023.75 floor to 3071 + 1023 = 4094, and the one step left goes to the larger
    // remainder, so the decoded weights are exactly 3071 / 4095 and 1024 / 4095. (On a grid of
    // 4094 steps the snapped 3071 / 4094 would decode as 3072 / 4095.)
    TempDir tmp;
    const uint32_t n = 3;
    std::vector<float> pos, weights;
    for (uint32_t j = 0; j <= n; ++j)
        for (uint32_t i = 0; i <= n; ++i) {
            pos.insert(pos.end(), {float(i), float(j), 0.25f * float((i + 2 * j) % 3)});
            weights.insert(weights.end(), {0.75f, 0.25f, 0.0f, 0.0f});
        }
    std::string input = tmp / "skinned.glb", out = tmp / "skinned.draco.glb";
    writeBytes(input, smallGlb({{"POSITION", "VEC3", pos}, {"WEIGHTS_0", "VEC4", weights}}, gridIndices(n), true));
    Run r = runOn(input, "--triangles 100000 --draco -o " + quote(out));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    Gltf raw(out);
    REQUIRE(allDraco(raw));
    gltflod::Document d = gltflod::readDocument(out);
    const auto& prim = d.json["meshes"][0]["primitives"][0];
    gltflod::AccessorData w = gltflod::readAccessor(d, prim["attributes"]["WEIGHTS_0"].get<int64_t>());
    REQUIRE(w.component_type == 5126);
    REQUIRE(w.count == pos.size() / 3);
    const float* x = reinterpret_cast<const float*>(w.bytes.data());
    for (size_t v = 0; v < w.count; ++v) {
        CAPTURE(v);
        CHECK(std::fabs(x[v * 4] - 3071.0 / 4095.0) < 1e-6);
        CHECK(std::fabs(x[v * 4 + 1] - 1024.0 / 4095.0) < 1e-6);
        CHECK(x[v * 4 + 2] == 0.0f);
        CHECK(x[v * 4 + 3] == 0.0f);
    }
}
