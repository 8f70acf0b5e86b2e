// Authored LODs in the input (issue 19): chains already in the file are kept, never simplified
// again, and a run over gltf-lod's own output writes the same chains.
#include "e2e.h"
#include "gltf_oracle.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <vector>

using namespace e2e;

namespace {

// Every MSFT_lod chain of a file, by the LOD0 node's name: the triangle count of each level.
std::map<std::string, std::vector<size_t>> chainsByName(const Gltf& g) {
    std::map<std::string, std::vector<size_t>> chains;
    const Json& nodes = g.arr("nodes");
    for (size_t i = 0; i < nodes.size(); ++i) {
        const Json& n = nodes[i];
        if (!n.contains("extensions") || !n["extensions"].contains("MSFT_lod")) continue;
        std::vector<size_t> tris{g.meshTriangles(n["mesh"])};
        for (const Json& id : n["extensions"]["MSFT_lod"]["ids"]) tris.push_back(g.meshTriangles(nodes[id.get<size_t>()]["mesh"]));
        std::string name = n.value("name", "nodes[" + std::to_string(i) + "]");
        CHECK_MESSAGE(!chains.count(name), "two chains named " << name);
        chains[name] = tris;
    }
    return chains;
}

// Two outputs with the same chains (names, and triangles per level) and as many nodes and meshes;
// returns the first's chains.
std::map<std::string, std::vector<size_t>> checkSameChains(const Gltf& a, const Gltf& b) {
    std::map<std::string, std::vector<size_t>> ca = chainsByName(a), cb = chainsByName(b);
    REQUIRE(!ca.empty());
    CHECK(ca == cb);
    CHECK(a.arr("nodes").size() == b.arr("nodes").size());
    CHECK(a.arr("meshes").size() == b.arr("meshes").size());
    return ca;
}

size_t count(const std::string& text, const std::string& what) {
    size_t n = 0;
    for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
    return n;
}

// Runs gltf-lod on `input`, then on its output (args without -q, which would hide the warning), and checks that the second output has the same
// chains (names, level counts, triangle counts), meshes and nodes, with one line saying so.
void checkSecondRun(const std::string& input, const std::string& args) {
    INFO(input << " " << args);
    TempDir tmp;
    std::string first = tmp / ("first" + ext(input)), second = tmp / ("second" + ext(input));
    Run a = runOn(input, args + " -o " + quote(first));
    INFO(a.out);
    REQUIRE(a.code == 0);
    CHECK(count(a.out, "already ha") == 0);
    Run b = runOn(first, args + " -o " + quote(second) + " --report " + quote(tmp / "report.json"));
    INFO(b.out);
    REQUIRE(b.code == 0);
    if (args.find("--meshopt") != std::string::npos) {
        // This test's reader does not decode meshopt: gltf-lod --levels 0 does, keeping the chains.
        for (std::string* f : {&first, &second}) {
            std::string plain = *f + ".plain.glb";
            REQUIRE(runOn(*f, "-q --levels 0 -o " + quote(plain)).code == 0);
            *f = plain;
        }
    }
    Gltf g1(first), g2(second);
    checkSameChains(g1, g2);
    // One line names the kept chains.
    CHECK(count(b.out, "already ha") == 1);
    CHECK(b.out.find("kept as authored") != std::string::npos);
    // No mesh of the second run got levels of its own.
    Json report = Json::parse(readBytes(tmp / "report.json"));
    for (const Json& m : report["meshes"]) CHECK_MESSAGE(m["levels"].empty(), "mesh " << m["name"] << " was simplified again");
}

}  // namespace

TEST_CASE("existing lods: a second run over gltf-lod's output keeps every chain as it is") {
    REQUIRE(samplesPresent());
    for (const char* s : {"uv_sphere.glb", "two_materials.gltf", "morph_shape.glb", "skinned_cylinder.glb"}) {
        if (!fs::exists(sample(s))) continue;
        checkSecondRun(sample(s), "--levels 3");
    }
    checkSecondRun(sample("uv_sphere.glb"), "--levels 2 --draco");
    checkSecondRun(sample("uv_sphere.glb"), "--levels 2 --meshopt --quantize");
}

// A kept chain is one LOD group when the second run compresses it, as a chain made in the run is:
// Draco's grid per semantic and --quantize's position grid are the mesh's and its levels' together.
// Before, each kept mesh was its own group and the levels switched with a jump. The Draco grids are
// checked by tests/draco_check.mjs (npm draco3d): a tool-dependent case.
TEST_CASE("existing lods: recompressing a kept chain gives its meshes one quantization grid" * doctest::test_suite("corpus")) {
    REQUIRE(samplesPresent());
    TempDir tmp;
    for (const char* s : {"uv_sphere.glb", "two_materials.gltf", "skinned_cylinder.glb"}) {
        INFO(s);
        const std::string tag = s;
        std::string plain = tmp / (tag + ".plain.glb"), draco = tmp / (tag + ".draco.glb"), fresh = tmp / (tag + ".fresh.glb");
        std::string q = tmp / (tag + ".q.glb"), fresh_q = tmp / (tag + ".fresh-q.glb");
        REQUIRE(runOn(sample(s), "--levels 3 -q -o " + quote(plain)).code == 0);
        Run d = runOn(plain, "-q --draco --draco-fallback -o " + quote(draco));
        REQUIRE_MESSAGE(d.code == 0, d.out);
        static int available = -1;
        const std::string check = nodeToolCommand(GLTFLOD_DRACO_CHECK);
        if (toolAvailable(&available, check, "npm draco3d", "the Draco grid check of recompressed chains")) {
            Run c = runShell(check + " " + quote(draco) + " " + quote(plain));
            CHECK_MESSAGE(c.code == 0, c.out);
        }
        // The same Draco payloads as compressing the chain as it is made.
        REQUIRE(runOn(sample(s), "--levels 3 -q --draco --draco-fallback -o " + quote(fresh)).code == 0);
        Gltf a(draco), b(fresh);
        CHECK(!dracoPayloads(a).empty());
        CHECK((dracoPayloads(a) == dracoPayloads(b)));
        // --quantize: the same accessors (componentType, count, min, max) and nodes (the
        // dequantization transform) as quantizing the chain as it is made.
        REQUIRE(runOn(plain, "-q --quantize -o " + quote(q)).code == 0);
        REQUIRE(runOn(sample(s), "--levels 3 -q --quantize -o " + quote(fresh_q)).code == 0);
        Gltf gq(q), gf(fresh_q);
        CHECK(gq.arr("accessors") == gf.arr("accessors"));
        CHECK(gq.arr("nodes") == gf.arr("nodes"));
        checkValid({draco, q});
    }
}

TEST_CASE("existing lods: a second run keeps the chains of a corpus model" * doctest::test_suite("corpus")) {
    const std::string truck = kModels + "/gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf";
    if (!corpusPresent(truck)) return;
    checkSecondRun(truck, "--levels 4");
    // --existing-lods rebuild over it: what --levels 2 on the input writes.
    TempDir tmp;
    std::string first = tmp / "first.gltf", direct = tmp / "direct.gltf", rebuilt = tmp / "rebuilt.gltf";
    REQUIRE(runOn(truck, "-q --levels 4 -o " + quote(first)).code == 0);
    REQUIRE(runOn(truck, "-q --levels 2 -o " + quote(direct)).code == 0);
    REQUIRE(runOn(first, "-q --levels 2 --existing-lods rebuild -o " + quote(rebuilt)).code == 0);
    Gltf d(direct), b(rebuilt);
    CHECK(chainsByName(d) == chainsByName(b));
    CHECK(d.arr("nodes").size() == b.arr("nodes").size());
    CHECK(d.arr("meshes").size() == b.arr("meshes").size());
    CHECK(d.arr("accessors").size() == b.arr("accessors").size());
    checkValid({rebuilt});
}

TEST_CASE("existing lods: --existing-lods rebuild drops the old chains and builds them again from LOD0") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::vector<std::string> outputs;
    for (const char* s : {"uv_sphere.glb", "two_materials.gltf", "morph_shape.glb", "skinned_cylinder.glb"}) {
        // The first run (three levels, no codec) is the same for both rebuilds below: made once.
        std::string input = sample(s), x = ext(input), first = tmp / (std::string(s) + ".first" + x);
        REQUIRE(runOn(input, "-q --levels 3 -o " + quote(first)).code == 0);
        for (const char* extra : {"", " --draco", " --meshopt"}) {
            std::string tag = std::string(s) + (*extra ? "." + std::string(extra + 3) : "");  // .draco, .meshopt
            INFO(tag);
            std::string direct = tmp / (tag + ".direct" + x), rebuilt = tmp / (tag + ".rebuilt" + x);
            // Two levels now: what a run of --levels 2 on the input writes, the same chains and no
            // mesh of the old chains left.
            REQUIRE(runOn(input, "-q --levels 2" + std::string(extra) + " -o " + quote(direct)).code == 0);
            Run r = runOn(first, "--levels 2 --existing-lods rebuild" + std::string(extra) + " -o " + quote(rebuilt));
            INFO(r.out);
            REQUIRE(r.code == 0);
            CHECK(r.out.find("1 MSFT_lod chain dropped") != std::string::npos);
            Gltf d(direct), b(rebuilt);
            if (std::string(extra) == " --meshopt") {
                // The old levels' meshes dropped with their data: the fallback buffer as big as
                // the direct run's (this test's reader does not decode meshopt).
                CHECK(d.arr("meshes").size() == b.arr("meshes").size());
                CHECK(d.arr("accessors").size() == b.arr("accessors").size());
                REQUIRE(b.arr("buffers").size() == 2);
                CHECK(b.doc["buffers"][1]["byteLength"] == d.doc["buffers"][1]["byteLength"]);
                outputs.push_back(rebuilt);
            }
            if (*extra) continue;  // this test's reader decodes neither codec: the plain run compares
            std::map<std::string, std::vector<size_t>> cd = checkSameChains(d, b);
            for (const auto& [name, tris] : cd) CHECK(tris.size() == 3);
            CHECK(d.arr("accessors").size() == b.arr("accessors").size());
            outputs.push_back(rebuilt);
        }
    }
    for (const char* s : {"uv_sphere.glb", "two_materials.gltf", "morph_shape.glb", "skinned_cylinder.glb"}) {
        std::string x = ext(sample(s));
        outputs.push_back(tmp / (std::string(s) + ".draco.rebuilt" + x));
    }
    checkValid(outputs);
}

// ---- --existing-lods merge: <name>_LODn sibling nodes made into one MSFT_lod chain ----

namespace {

// A small scene built in the test: flat square grids in z = 0 over [0, 1]^2 as meshes, nodes
// named as exporters name authored levels.
struct Scene {
    Json json = {{"asset", {{"version", "2.0"}}},
                 {"scene", 0},
                 {"scenes", Json::array({Json::object({{"nodes", Json::array()}})})},
                 {"nodes", Json::array()},
                 {"meshes", Json::array()},
                 {"materials", Json::array({Json{{"name", "wood"}}})},
                 {"accessors", Json::array()},
                 {"bufferViews", Json::array()}};
    std::string bin;

    size_t view(const std::string& bytes, int target) {
        while (bin.size() % 4) bin += '\0';
        json["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", bytes.size()}, {"target", target}});
        bin += bytes;
        return json["bufferViews"].size() - 1;
    }

    // An n x n grid of quads (two triangles each): (n + 1)^2 vertices, row-major; the centre
    // vertex (n even) raised by `lift`. Returns the mesh index.
    size_t grid(const std::string& name, int n, float lift = 0, bool skinned = false) {
        std::vector<float> p;
        for (int y = 0; y <= n; ++y)
            for (int x = 0; x <= n; ++x) {
                bool centre = 2 * x == n && 2 * y == n;
                p.insert(p.end(), {float(x) / float(n), float(y) / float(n), centre ? lift : 0.0f});
            }
        std::vector<uint16_t> idx;
        for (int y = 0; y < n; ++y)
            for (int x = 0; x < n; ++x) {
                uint16_t a = uint16_t(y * (n + 1) + x), b = uint16_t(a + 1), c = uint16_t(a + n + 1), d = uint16_t(c + 1);
                idx.insert(idx.end(), {a, b, d, a, d, c});
            }
        std::string pb(p.size() * 4, '\0'), ib(idx.size() * 2, '\0');
        memcpy(&pb[0], p.data(), pb.size());
        memcpy(&ib[0], idx.data(), ib.size());
        float zmax = std::max(0.0f, lift), zmin = std::min(0.0f, lift);
        json["accessors"].push_back({{"bufferView", view(pb, 34962)}, {"componentType", 5126}, {"count", p.size() / 3}, {"type", "VEC3"},
                                     {"min", {0.0, 0.0, zmin}}, {"max", {1.0, 1.0, zmax}}});
        size_t pos = json["accessors"].size() - 1;
        json["accessors"].push_back({{"bufferView", view(ib, 34963)}, {"componentType", 5123}, {"count", idx.size()}, {"type", "SCALAR"}});
        size_t ind = json["accessors"].size() - 1;
        Json attributes = {{"POSITION", pos}};
        if (skinned) {  // every vertex on joint 0 with weight 1
            size_t count = p.size() / 3;
            std::string joints(count * 4, '\0'), weights(count * 16, '\0');
            const float one = 1.0f;
            for (size_t v = 0; v < count; ++v) memcpy(&weights[v * 16], &one, 4);
            json["accessors"].push_back({{"bufferView", view(joints, 34962)}, {"componentType", 5121}, {"count", count}, {"type", "VEC4"}});
            attributes["JOINTS_0"] = json["accessors"].size() - 1;
            json["accessors"].push_back({{"bufferView", view(weights, 34962)}, {"componentType", 5126}, {"count", count}, {"type", "VEC4"}});
            attributes["WEIGHTS_0"] = json["accessors"].size() - 1;
        }
        json["meshes"].push_back({{"name", name}, {"primitives", Json::array({Json{{"attributes", attributes}, {"indices", ind}, {"material", 0}}})}});
        return json["meshes"].size() - 1;
    }

    // A node showing `mesh` (-1: none), a child of `parent` (-1: a root of scene 0).
    size_t node(const std::string& name, int64_t mesh, int64_t parent = -1) {
        Json n = {{"name", name}};
        if (mesh >= 0) n["mesh"] = mesh;
        json["nodes"].push_back(n);
        size_t i = json["nodes"].size() - 1;
        if (parent >= 0) json["nodes"][size_t(parent)]["children"].push_back(i);
        else json["scenes"][0]["nodes"].push_back(i);
        return i;
    }

    std::string write(const TempDir& dir, const std::string& name) {
        Json j = json;
        while (bin.size() % 4) bin += '\0';
        j["buffers"] = Json::array({Json{{"byteLength", bin.size()}}});
        std::string path = dir / name;
        writeBytes(path, glbBytes(j, bin));
        return path;
    }
};

size_t nodeNamed(const Gltf& g, const std::string& name) {
    const Json& nodes = g.arr("nodes");
    for (size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i].value("name", "") == name) return i;
    FAIL("no node " << name);
    return 0;
}

std::vector<std::string> idNames(const Gltf& g, const std::string& lod0) {
    std::vector<std::string> out;
    const Json& n = g.arr("nodes")[nodeNamed(g, lod0)];
    for (const Json& id : n["extensions"]["MSFT_lod"]["ids"]) out.push_back(g.arr("nodes")[id.get<size_t>()].value("name", ""));
    return out;
}

bool contains(const Json& list, size_t i) {
    for (const Json& x : list)
        if (x == i) return true;
    return false;
}

// Four significant digits, as lod_chain.cpp writes MSFT_screencoverage.
double round4(double v) {
    char text[32];
    snprintf(text, sizeof(text), "%.4g", v);
    return strtod(text, nullptr);
}

// MSFT_screencoverage as lod_chain.cpp's screenCoverage derives it from lod_errors (gltf-lod's own
// levels' rule): round4(min(1, 2 r pixel_fraction / e)), pushed below an equal predecessor.
std::vector<double> expectedCoverage(const Json& lod_errors, double radius, double pixel_fraction) {
    std::vector<double> out;
    for (size_t k = 1; k < lod_errors.size(); ++k) {
        double e = std::max(lod_errors[k].get<double>(), 1e-6 * radius);
        double v = round4(std::min(1.0, 2.0 * radius * pixel_fraction / e));
        if (!out.empty() && v >= out.back()) v = round4(out.back() * 0.9);
        out.push_back(v);
    }
    out.push_back(0.0);
    return out;
}

// Chair (a parent with Chair_LOD0: 4 x 4 grid, Chair_LOD1: 2 x 2 with the centre raised by kLift,
// Chair_LOD2: 1 x 1) and Table_LOD0 / Table_LOD1 at the scene's root, plus an ordinary Box.
constexpr float kLift = 0.05f;
Scene chairScene() {
    Scene s;
    size_t chair = s.node("Chair", -1);
    s.json["nodes"][chair]["translation"] = {2.0, 0.0, 0.0};
    s.node("Chair_LOD0", int64_t(s.grid("chair_hi", 4)), int64_t(chair));
    s.node("Chair_LOD1", int64_t(s.grid("chair_mid", 2, kLift)), int64_t(chair));
    s.node("Chair_LOD2", int64_t(s.grid("chair_lo", 1)), int64_t(chair));
    s.node("Table_LOD0", int64_t(s.grid("table_hi", 8)));
    s.node("Table_LOD1", int64_t(s.grid("table_lo", 2)));
    s.node("Box", int64_t(s.grid("box", 8)));
    return s;
}

}  // namespace

TEST_CASE("existing lods merge: _LODn siblings become one MSFT_lod chain on _LOD0, with measured errors and coverage") {
    TempDir tmp;
    Scene s = chairScene();
    std::string in = s.write(tmp, "chairs.glb"), out = tmp / "out.glb", report_path = tmp / "report.json";
    Run r = runOn(in, "--existing-lods merge -o " + quote(out) + " --report " + quote(report_path));
    INFO(r.out);
    REQUIRE(r.code == 0);
    // One line says how many chains were merged, and nothing calls them "already" chains.
    CHECK(count(r.out, "merged into MSFT_lod") == 1);
    CHECK(r.out.find("2 _LODn chains merged into MSFT_lod (\"Chair_LOD0\" (nodes[1]) with 2 levels, \"Table_LOD0\" (nodes[4]) with 1 level)") !=
          std::string::npos);
    CHECK(count(r.out, "already ha") == 0);
    CHECK(count(r.out, "not merged") == 0);
    // The summary lines name the authored nodes; the error is relative to the scene's diagonal
    // (sqrt(10): the chair at x = 2..3 beside the table and the box), as for made levels.
    CHECK(r.out.find("mesh[0] \"chair_hi\" lod1: 32 => 8 tris (1.58% error)") != std::string::npos);
    CHECK(r.out.find("authored: node \"Chair_LOD1\" (--existing-lods merge)") != std::string::npos);

    Gltf g(out);
    const Json& nodes = g.arr("nodes");
    // The authored meshes are the chain, as they are: Chair 32 / 8 / 2, Table 128 / 8 triangles.
    std::map<std::string, std::vector<size_t>> chains = chainsByName(g);
    CHECK(chains["Chair_LOD0"] == std::vector<size_t>{32, 8, 2});
    CHECK(chains["Table_LOD0"] == std::vector<size_t>{128, 8});
    CHECK(idNames(g, "Chair_LOD0") == std::vector<std::string>{"Chair_LOD1", "Chair_LOD2"});
    CHECK(idNames(g, "Table_LOD0") == std::vector<std::string>{"Table_LOD1"});
    // The level nodes left the scene (their parent's children, the scene's roots); LOD0 stayed.
    const Json& chair = nodes[nodeNamed(g, "Chair")];
    CHECK(chair["children"] == Json::array({nodeNamed(g, "Chair_LOD0")}));
    CHECK(chair["translation"] == Json::array({2.0, 0.0, 0.0}));
    const Json& roots = g.doc["scenes"][0]["nodes"];
    CHECK(contains(roots, nodeNamed(g, "Table_LOD0")));
    CHECK(!contains(roots, nodeNamed(g, "Table_LOD1")));
    // Nothing lost: every input node and mesh is there, materials on every primitive; only the
    // ordinary Box got generated levels (its 3 meshes and nodes: <Box>_LOD0.._LOD3).
    CHECK(nodes.size() == s.json["nodes"].size() + 4);
    CHECK(g.arr("meshes").size() == s.json["meshes"].size() + 3);
    for (const char* m : {"chair_hi", "chair_mid", "chair_lo", "table_hi", "table_lo"}) {
        bool found = false;
        for (const Json& mesh : g.arr("meshes"))
            if (mesh.value("name", "") == m) found = mesh["primitives"][0].value("material", -1) == 0;
        CHECK_MESSAGE(found, m);
    }
    CHECK(chains.count("Box_LOD0") == 1);
    CHECK(chains["Box_LOD0"].size() == 4);

    // Measured errors: Chair_LOD1 is the flat grid with its centre raised by kLift, so its
    // symmetric Hausdorff distance to LOD0 is kLift (the bound, an upper bound within 30 %, meets
    // its lower bound here: the raised vertex's distance); Chair_LOD2 lies on LOD0 (0), made
    // nondecreasing along the chain as every chain's switching errors are; Table_LOD1 lies on
    // Table_LOD0.
    const Json& chair0 = nodes[nodeNamed(g, "Chair_LOD0")];
    const Json& errors = chair0["extras"]["lod_errors"];
    REQUIRE(errors.size() == 3);
    CHECK(errors[0] == 0.0);
    CHECK(errors[1].get<double>() == doctest::Approx(kLift).epsilon(1e-5));
    CHECK(errors[2] == errors[1]);
    const double pixel_fraction = 1.0 / 1080.0, chair_radius = std::sqrt(2.0) / 2;
    CHECK(chair0["extras"]["MSFT_screencoverage"] == Json(expectedCoverage(errors, chair_radius, pixel_fraction)));
    const Json& table0 = nodes[nodeNamed(g, "Table_LOD0")];
    CHECK(table0["extras"]["lod_errors"][1].get<double>() <= 1e-4 * std::sqrt(2.0));
    CHECK(table0["extras"]["MSFT_screencoverage"] == Json(expectedCoverage(table0["extras"]["lod_errors"], std::sqrt(2.0) / 2, pixel_fraction)));
    CHECK(contains(g.doc["extensionsUsed"], std::string("MSFT_lod")));

    // The report lists the merged levels with their errors, coverage and nodes.
    Json report = Json::parse(readBytes(report_path));
    const Json* chair_report = nullptr;
    for (const Json& m : report["meshes"])
        if (m["name"] == "chair_hi") chair_report = &m;
    REQUIRE(chair_report);
    CHECK((*chair_report)["merged"] == true);
    CHECK((*chair_report)["triangles"] == 32);
    REQUIRE((*chair_report)["levels"].size() == 2);
    for (size_t k = 0; k < 2; ++k) {
        const Json& l = (*chair_report)["levels"][k];
        CHECK(l["level"] == k + 1);
        CHECK(l["node"] == "Chair_LOD" + std::to_string(k + 1));
        CHECK(l["triangles"] == (k == 0 ? 8 : 2));
        CHECK(l["coverage"].get<double>() == doctest::Approx(chair0["extras"]["MSFT_screencoverage"][k].get<double>()));
        CHECK(l["error_abs"].get<double>() == doctest::Approx(errors[k + 1].get<double>()).epsilon(1e-5));
    }
    CHECK((*chair_report)["levels"][0]["error_mesh_units"].get<double>() == doctest::Approx(errors[1].get<double>()).epsilon(1e-5));
    CHECK((*chair_report)["levels"][1]["error_mesh_units"].get<double>() <= 1e-4 * std::sqrt(2.0));
    checkValid({out});

    // Compressed, the same chains, and valid.
    std::string draco = tmp / "draco.glb";
    Run d = runOn(in, "-q --existing-lods merge --draco -o " + quote(draco));
    INFO(d.out);
    CHECK(d.code == 0);
    checkValid({draco});
}

namespace {

// Every primitive accessor of the mesh named `name` (POSITION, the other attributes, indices), as
// digests of their bytes; empty when no mesh has the name.
std::vector<std::string> meshDigests(const Gltf& g, const std::string& name) {
    std::vector<std::string> out;
    for (const Json& mesh : g.arr("meshes")) {
        if (mesh.value("name", "") != name) continue;
        for (const Json& prim : mesh["primitives"]) {
            for (const auto& a : prim["attributes"].items()) out.push_back(a.key() + " " + accessorDigest(g, a.value().get<size_t>()));
            if (prim.contains("indices")) out.push_back("indices " + accessorDigest(g, prim["indices"].get<size_t>()));
        }
    }
    return out;
}

bool hidden(const Json& node) {
    return node.contains("extensions") && node["extensions"].contains("KHR_node_visibility") &&
           node["extensions"]["KHR_node_visibility"] == Json{{"visible", false}};
}

}  // namespace

TEST_CASE("existing lods merge --emit nodes: authored _LODn siblings written in --emit nodes' layout, with measured errors") {
    TempDir tmp;
    Scene s = chairScene();
    std::string in = s.write(tmp, "chairs.glb"), out = tmp / "out.glb", msft = tmp / "msft.glb", report_path = tmp / "report.json";
    Run r = runOn(in, "--existing-lods merge --emit nodes -o " + quote(out) + " --report " + quote(report_path));
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("2 _LODn chains merged in --emit nodes' layout (\"Chair_LOD0\" (nodes[1]) with 2 levels, \"Table_LOD0\" (nodes[4]) with 1 level)") !=
          std::string::npos);
    CHECK(count(r.out, "not merged") == 0);
    CHECK(count(r.out, "already ha") == 0);
    REQUIRE(runOn(in, "-q --existing-lods merge -o " + quote(msft)).code == 0);

    Gltf g(out), input(in), m(msft);
    const Json& nodes = g.arr("nodes");
    // No MSFT_lod anywhere: the layout --emit nodes writes, KHR_node_visibility used, not required.
    for (const Json& n : nodes) CHECK(!(n.contains("extensions") && n["extensions"].contains("MSFT_lod")));
    CHECK(!contains(g.doc.value("extensionsUsed", Json::array()), std::string("MSFT_lod")));
    CHECK(contains(g.doc["extensionsUsed"], std::string("KHR_node_visibility")));
    CHECK(!contains(g.doc.value("extensionsRequired", Json::array()), std::string("KHR_node_visibility")));
    // The authored siblings stay where they were, in the scene; LOD1..n hidden, LOD0 shown.
    const Json& chair = nodes[nodeNamed(g, "Chair")];
    CHECK(chair["children"] == Json::array({nodeNamed(g, "Chair_LOD0"), nodeNamed(g, "Chair_LOD1"), nodeNamed(g, "Chair_LOD2")}));
    CHECK(chair["translation"] == Json::array({2.0, 0.0, 0.0}));
    const Json& roots = g.doc["scenes"][0]["nodes"];
    CHECK(contains(roots, nodeNamed(g, "Table_LOD0")));
    CHECK(contains(roots, nodeNamed(g, "Table_LOD1")));
    for (const char* name : {"Chair_LOD0", "Table_LOD0"}) CHECK_MESSAGE(!hidden(nodes[nodeNamed(g, name)]), name);
    for (const char* name : {"Chair_LOD1", "Chair_LOD2", "Table_LOD1"}) CHECK_MESSAGE(hidden(nodes[nodeNamed(g, name)]), name);
    // The measured errors and coverage on _LOD0, the same as the MSFT_lod merge writes.
    for (const char* name : {"Chair_LOD0", "Table_LOD0"}) {
        INFO(name);
        const Json& e = nodes[nodeNamed(g, name)]["extras"];
        const Json& em = m.arr("nodes")[nodeNamed(m, name)]["extras"];
        CHECK(e["lod_errors"] == em["lod_errors"]);
        CHECK(e["MSFT_screencoverage"] == em["MSFT_screencoverage"]);
    }
    const Json& errors = nodes[nodeNamed(g, "Chair_LOD0")]["extras"]["lod_errors"];
    REQUIRE(errors.size() == 3);
    CHECK(errors[1].get<double>() == doctest::Approx(kLift).epsilon(1e-5));
    // The authored meshes, byte for byte, on the nodes that showed them; nothing simplified them
    // again. Only the ordinary Box got generated levels, in the same layout: Box_LOD0..3 under Box.
    const std::vector<std::pair<const char*, const char*>> shown = {
        {"Chair_LOD0", "chair_hi"}, {"Chair_LOD1", "chair_mid"}, {"Chair_LOD2", "chair_lo"}, {"Table_LOD0", "table_hi"}, {"Table_LOD1", "table_lo"}};
    for (const auto& p : shown) {
        INFO(p.first);
        const Json& n = nodes[nodeNamed(g, p.first)];
        REQUIRE(n.contains("mesh"));
        CHECK(g.arr("meshes")[n["mesh"].get<size_t>()].value("name", "") == p.second);
        CHECK(!meshDigests(g, p.second).empty());
        CHECK(meshDigests(g, p.second) == meshDigests(input, p.second));
    }
    CHECK(nodes.size() == s.json["nodes"].size() + 4);
    CHECK(g.arr("meshes").size() == s.json["meshes"].size() + 3);
    const Json& box = nodes[nodeNamed(g, "Box")];
    CHECK(!box.contains("mesh"));
    REQUIRE(box.contains("children"));
    REQUIRE(box["children"].size() == 4);
    for (size_t k = 0; k < 4; ++k) {
        const Json& level = nodes[box["children"][k].get<size_t>()];
        CHECK(level.value("name", "") == "Box_LOD" + std::to_string(k));
        CHECK(hidden(level) == (k > 0));
    }
    CHECK(nodes[box["children"][0].get<size_t>()]["extras"]["lod_errors"].size() == 4);

    // The report: the merged chain's levels with their nodes; no authored mesh got levels.
    Json report = Json::parse(readBytes(report_path));
    for (const Json& mesh : report["meshes"]) {
        const std::string name = mesh["name"].get<std::string>();
        if (name == "chair_hi") {
            CHECK(mesh["merged"] == true);
            REQUIRE(mesh["levels"].size() == 2);
            CHECK(mesh["levels"][0]["node"] == "Chair_LOD1");
            CHECK(mesh["levels"][1]["node"] == "Chair_LOD2");
        } else if (name != "box" && name != "table_hi") {
            CHECK_MESSAGE(mesh["levels"].empty(), "mesh " << name << " was simplified");
        }
    }

    // Merging the output again in the same layout finds the same chains and writes the same nodes.
    std::string again = tmp / "again.glb", draco = tmp / "draco.glb";
    REQUIRE(runOn(out, "-q --existing-lods merge --emit nodes -o " + quote(again)).code == 0);
    Gltf ga(again);
    for (const char* name : {"Chair", "Chair_LOD0", "Chair_LOD1", "Chair_LOD2", "Table_LOD0", "Table_LOD1"})
        CHECK_MESSAGE(ga.arr("nodes")[nodeNamed(ga, name)] == nodes[nodeNamed(g, name)], name);
    // Compressed: valid, no error the input does not have.
    Run d = runOn(in, "-q --existing-lods merge --emit nodes --draco -o " + quote(draco));
    INFO(d.out);
    CHECK(d.code == 0);
    checkValidLikeInput({{in, out, again, draco}});
}

namespace {

// The name of the mesh the node named `node` shows ("" when it shows none).
std::string shownMesh(const Gltf& g, const std::string& node) {
    const Json& n = g.arr("nodes")[nodeNamed(g, node)];
    return n.contains("mesh") ? g.arr("meshes")[n["mesh"].get<size_t>()].value("name", "") : "";
}

// Whether node i is in the tree of the default scene.
bool inScene(const Gltf& g, size_t i) {
    std::vector<size_t> todo;
    for (const Json& r : g.doc["scenes"][g.doc.value("scene", 0)]["nodes"]) todo.push_back(r.get<size_t>());
    while (!todo.empty()) {
        size_t n = todo.back();
        todo.pop_back();
        if (n == i) return true;
        for (const Json& c : g.arr("nodes")[n].value("children", Json::array())) todo.push_back(c.get<size_t>());
    }
    return false;
}

}  // namespace

TEST_CASE("existing lods merge --emit files: authored _LODn siblings become one file per level, beside made chains") {
    TempDir tmp;
    Scene s = chairScene();
    // Dots_LOD3 shows points: a group left as it is, decided from the JSON as --print-outputs
    // counts the files (not merged, it would ask for a third level file with --levels 1).
    for (int k = 0; k < 4; ++k) s.node("Dots_LOD" + std::to_string(k), int64_t(s.grid("dots" + std::to_string(k), 8 >> k)));
    s.json["meshes"][s.json["meshes"].size() - 1]["primitives"][0]["mode"] = 0;
    const std::string in = s.write(tmp, "chairs.glb");
    const Gltf input(in);
    const std::vector<std::string> authored = {"chair_hi", "chair_mid", "chair_lo", "table_hi", "table_lo"};
    // The made chains (Box, Dots_LOD0..2) shorter than the Chair's two authored levels, and longer.
    for (size_t levels : {1, 3})
        for (const char* format : {"glb", "gltf"}) {
            const fs::path dir = tmp.path / (std::to_string(levels) + format);
            fs::create_directories(dir);
            const std::string out = (dir / (std::string("o.") + format)).string();
            const std::string args = quote(in) + " --existing-lods merge --emit files --levels " + std::to_string(levels) + " -o " + quote(out);
            CAPTURE(args);
            Run printed = runCli(args + " --print-outputs");
            REQUIRE_MESSAGE(printed.code == 0, printed.out);
            Run r = runCli(args);
            REQUIRE_MESSAGE(r.code == 0, r.out);
            CHECK(lineSet(printed.out) == filesUnder(dir));
            CHECK(r.out.find("2 _LODn chains merged into one file per level (--emit files: \"Chair_LOD0\" (nodes[1]) with 2 levels, "
                             "\"Table_LOD0\" (nodes[4]) with 1 level)") != std::string::npos);
            CHECK(r.out.find("\"Dots_LOD3\" (nodes[10])'s mesh has no triangles") != std::string::npos);
            // As many level files as the longest chain has levels, made or merged.
            const size_t files = std::max<size_t>(levels, 2);
            CHECK(fs::exists(levelFilePath(out, files)));
            CHECK(!fs::exists(levelFilePath(out, files + 1)));
            std::vector<std::string> written;
            for (size_t k = 0; k <= files; ++k) {
                INFO("level file " << k);
                written.push_back(levelFilePath(out, k));
                Gltf g(written.back());
                // _LOD0 shows level k's authored mesh (the coarsest after the chain's end), byte for
                // byte; no file holds an authored mesh it does not show.
                const std::string chair = authored[std::min<size_t>(k, 2)], table = authored[3 + std::min<size_t>(k, 1)];
                CHECK(shownMesh(g, "Chair_LOD0") == chair);
                CHECK(shownMesh(g, "Table_LOD0") == table);
                for (const std::string& m : authored) {
                    CAPTURE(m);
                    if (m == chair || m == table) CHECK((!meshDigests(g, m).empty() && meshDigests(g, m) == meshDigests(input, m)));
                    else CHECK(meshDigests(g, m).empty());
                }
                // The other level nodes are out of the scene and show nothing.
                for (const char* level : {"Chair_LOD1", "Chair_LOD2", "Table_LOD1"}) {
                    CAPTURE(level);
                    CHECK(!inScene(g, nodeNamed(g, level)));
                    CHECK(shownMesh(g, level).empty());
                }
                CHECK(inScene(g, nodeNamed(g, "Chair_LOD0")));
                CHECK(inScene(g, nodeNamed(g, "Table_LOD0")));
                // The made chains beside them, one level per file, the coarsest repeated.
                CHECK(shownMesh(g, "Box") == (k == 0 ? std::string("box") : "box_LOD" + std::to_string(std::min(k, levels))));
                CHECK(shownMesh(g, "Dots_LOD0") == (k == 0 ? std::string("dots0") : "dots0_LOD" + std::to_string(std::min(k, levels))));
                CHECK(shownMesh(g, "Dots_LOD3") == "dots3");
                for (const Json& n : g.arr("nodes")) CHECK(!n.contains("extensions"));
                CHECK(!g.doc.contains("extensionsUsed"));
            }
            checkValid(written);
        }
}

// A level file shows a level's mesh on _LOD0's node, with its weights and weight channels: with
// --emit files a level a weights channel drives, or whose mesh has another number of morph targets,
// is left as it is (from the JSON, as --print-outputs counts); --emit msft_lod merges both.
TEST_CASE("existing lods merge --emit files: levels with other morph targets or their own weights channel are left as they are") {
    TempDir tmp;
    Scene s;
    // One morph target (a zero displacement) on mesh m.
    auto morph = [&](size_t m) {
        const size_t count = s.json["accessors"][s.json["meshes"][m]["primitives"][0]["attributes"]["POSITION"].get<size_t>()]["count"];
        s.json["accessors"].push_back({{"bufferView", s.view(std::string(count * 12, '\0'), 34962)}, {"componentType", 5126}, {"count", count},
                                       {"type", "VEC3"}, {"min", {0.0, 0.0, 0.0}}, {"max", {0.0, 0.0, 0.0}}});
        s.json["meshes"][m]["primitives"][0]["targets"] = Json::array({Json{{"POSITION", s.json["accessors"].size() - 1}}});
        return int64_t(m);
    };
    const size_t good0 = s.node("Good_LOD0", morph(s.grid("good_hi", 4)));
    s.node("Good_LOD1", morph(s.grid("good_lo", 2)));
    const size_t morph0 = s.node("Morph_LOD0", morph(s.grid("morph_hi", 4)));
    s.node("Morph_LOD1", int64_t(s.grid("morph_lo", 2)));  // no morph target
    s.node("Weighted_LOD0", morph(s.grid("weighted_hi", 4)));
    const size_t weighted1 = s.node("Weighted_LOD1", morph(s.grid("weighted_lo", 2)));
    // Weight channels on Good_LOD0 (which its levels' files keep), Morph_LOD0 and Weighted_LOD1.
    std::vector<float> times = {0.0f, 1.0f}, weights = {0.0f, 1.0f};
    std::string tb(8, '\0'), wb(8, '\0');
    memcpy(&tb[0], times.data(), 8);
    memcpy(&wb[0], weights.data(), 8);
    s.json["accessors"].push_back(
        {{"bufferView", s.view(tb, 0)}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0.0}}, {"max", {1.0}}});
    s.json["bufferViews"].back().erase("target");
    s.json["accessors"].push_back({{"bufferView", s.view(wb, 0)}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}});
    s.json["bufferViews"].back().erase("target");
    const size_t acc = s.json["accessors"].size();
    Json channels = Json::array();
    for (size_t n : {good0, morph0, weighted1}) channels.push_back({{"sampler", 0}, {"target", {{"node", n}, {"path", "weights"}}}});
    s.json["animations"] = Json::array({Json{{"samplers", Json::array({Json{{"input", acc - 2}, {"output", acc - 1}}})}, {"channels", channels}}});
    const std::string in = s.write(tmp, "morphs.glb");
    fs::create_directories(tmp.path / "out");
    const std::string out = tmp / "out/o.glb", args = quote(in) + " --existing-lods merge --emit files --levels 1 -o " + quote(out);
    Run printed = runCli(args + " --print-outputs");
    REQUIRE_MESSAGE(printed.code == 0, printed.out);
    Run r = runCli(args);
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(lineSet(printed.out) == filesUnder(tmp.path / "out"));
    CHECK(r.out.find("1 _LODn chain merged into one file per level (--emit files: \"Good_LOD0\" (nodes[0]) with 1 level)") != std::string::npos);
    CHECK(r.out.find("\"Morph_LOD1\" (nodes[3])'s mesh has 0 morph targets and \"Morph_LOD0\" (nodes[2])'s 1") != std::string::npos);
    CHECK(r.out.find("\"Weighted_LOD1\" (nodes[5]) is the target of a weights animation channel") != std::string::npos);
    Gltf level(levelFilePath(out, 1));
    CHECK(shownMesh(level, "Good_LOD0") == "good_lo");
    CHECK(level.doc["animations"][0]["channels"].size() == 3);  // Good_LOD0's drives good_lo there
    checkValid({out, levelFilePath(out, 1)});
    // MSFT_lod keeps each level's own node: all three merge.
    Run msft = runCli(quote(in) + " --existing-lods merge --levels 1 -o " + quote(tmp / "msft.glb"));
    CHECK(msft.code == 0);
    CHECK(msft.out.find("3 _LODn chains merged into MSFT_lod") != std::string::npos);
}

TEST_CASE("existing lods merge: a second run with defaults keeps the merged chains as they are") {
    TempDir tmp;
    std::string in = chairScene().write(tmp, "chairs.glb"), first = tmp / "first.glb", second = tmp / "second.glb";
    REQUIRE(runOn(in, "-q --existing-lods merge -o " + quote(first)).code == 0);
    Run b = runOn(first, "-o " + quote(second) + " --report " + quote(tmp / "report.json"));
    INFO(b.out);
    REQUIRE(b.code == 0);
    CHECK(count(b.out, "already ha") == 1);
    CHECK(b.out.find("kept as authored") != std::string::npos);
    Gltf g1(first), g2(second);
    CHECK(chainsByName(g1) == chainsByName(g2));
    CHECK(g1.arr("nodes") == g2.arr("nodes"));
    CHECK(g1.arr("meshes").size() == g2.arr("meshes").size());
    CHECK(g1.arr("accessors").size() == g2.arr("accessors").size());
    Json report = Json::parse(readBytes(tmp / "report.json"));
    for (const Json& m : report["meshes"]) CHECK_MESSAGE(m["levels"].empty(), "mesh " << m["name"] << " was simplified again");
    // Merging again finds nothing new.
    std::string third = tmp / "third.glb";
    Run c = runOn(first, "--existing-lods merge -o " + quote(third));
    INFO(c.out);
    REQUIRE(c.code == 0);
    CHECK(c.out.find("no <name>_LOD0, <name>_LOD1... sibling nodes merged") != std::string::npos);
    CHECK(Gltf(third).arr("nodes") == g1.arr("nodes"));
    checkValid({second, third});
}

TEST_CASE("existing lods merge: gaps close up and levels out of order keep the names' order, each with a warning") {
    TempDir tmp;
    Scene s;
    s.node("Gap_LOD0", int64_t(s.grid("gap_hi", 4)));
    s.node("Gap_LOD2", int64_t(s.grid("gap_lo", 1)));
    s.node("Odd_LOD0", int64_t(s.grid("odd_hi", 4)));
    s.node("Odd_LOD1", int64_t(s.grid("odd_lo", 1)));
    s.node("Odd_LOD2", int64_t(s.grid("odd_mid", 2)));
    std::string in = s.write(tmp, "odd.glb"), out = tmp / "out.glb";
    Run r = runOn(in, "--existing-lods merge -o " + quote(out));
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("\"Gap\" chain: level 1 is \"Gap_LOD2\" (nodes[1]) (no \"Gap_LOD1\"): the numbers' gaps closed up") != std::string::npos);
    CHECK(r.out.find("\"Odd\" chain: \"Odd_LOD2\" (nodes[4]) has 8 triangles, no fewer than the 2 of \"Odd_LOD1\" (nodes[3]): kept in the names' order") !=
          std::string::npos);
    CHECK(r.out.find("2 _LODn chains merged") != std::string::npos);
    Gltf g(out);
    CHECK(idNames(g, "Gap_LOD0") == std::vector<std::string>{"Gap_LOD2"});
    CHECK(idNames(g, "Odd_LOD0") == std::vector<std::string>{"Odd_LOD1", "Odd_LOD2"});
    std::map<std::string, std::vector<size_t>> chains = chainsByName(g);
    CHECK(chains["Odd_LOD0"] == std::vector<size_t>{32, 2, 8});
    // The coverage still falls along the chain.
    const Json& cov = g.arr("nodes")[nodeNamed(g, "Odd_LOD0")]["extras"]["MSFT_screencoverage"];
    REQUIRE(cov.size() == 3);
    CHECK(cov[0].get<double>() > cov[1].get<double>());
    CHECK(cov[2] == 0.0);
    checkValid({out});
}

TEST_CASE("existing lods merge: odd groups are left as they are, each with a warning naming the node and why") {
    TempDir tmp;
    Scene s;
    // Index:                                            0..
    s.node("Lone_LOD1", int64_t(s.grid("lone", 2)));  // no _LOD0
    size_t p1 = s.node("P1", -1), p2 = s.node("P2", -1);
    s.node("Split_LOD0", int64_t(s.grid("split_hi", 4)), int64_t(p1));
    s.node("Split_LOD1", int64_t(s.grid("split_lo", 2)), int64_t(p2));  // another parent
    s.node("Kids_LOD0", int64_t(s.grid("kids_hi", 4)));
    size_t kids1 = s.node("Kids_LOD1", int64_t(s.grid("kids_lo", 2)));
    s.node("Kid", -1, int64_t(kids1));  // a child of a level
    s.node("Cam_LOD0", int64_t(s.grid("cam_hi", 4)));
    size_t cam1 = s.node("Cam_LOD1", int64_t(s.grid("cam_lo", 2)));
    s.json["cameras"] = Json::array({Json{{"type", "perspective"}, {"perspective", {{"yfov", 1.0}, {"znear", 0.1}}}}});
    s.json["nodes"][cam1]["camera"] = 0;
    s.node("Moved_LOD0", int64_t(s.grid("moved_hi", 4)));
    size_t moved1 = s.node("Moved_LOD1", int64_t(s.grid("moved_lo", 2)));
    s.json["nodes"][moved1]["translation"] = {1.5, 0.0, 0.0};  // side by side, as in an editor
    s.node("Lamp_LOD0", int64_t(s.grid("lamp_hi", 4)));
    size_t lamp1 = s.node("Lamp_LOD1", int64_t(s.grid("lamp_lo", 2)));
    s.json["extensions"]["KHR_lights_punctual"]["lights"] = Json::array({Json{{"type", "point"}}});
    s.json["extensionsUsed"] = Json::array({"KHR_lights_punctual"});
    s.json["nodes"][lamp1]["extensions"]["KHR_lights_punctual"]["light"] = 0;
    s.node("Twice_LOD0", int64_t(s.grid("twice_hi", 4)));
    s.node("Twice_LOD1", int64_t(s.grid("twice_a", 2)));
    s.node("Twice_LOD1", int64_t(s.grid("twice_b", 2)));
    s.node("Low_lod0", int64_t(s.grid("low_hi", 4)));
    s.node("Low_lod1", int64_t(s.grid("low_lo", 2)));
    s.json["nodes"].push_back({{"name", "Orphan_LOD0"}, {"mesh", s.grid("orphan_hi", 4)}});  // in no scene
    s.node("Orphan_LOD1", int64_t(s.grid("orphan_lo", 2)));
    std::string in = s.write(tmp, "odd.glb"), out = tmp / "out.glb";
    // --levels 0: no mesh gets levels of gltf-lod's, so that the nodes can be compared as they are.
    Run r = runOn(in, "--existing-lods merge --levels 0 -o " + quote(out));
    INFO(r.out);
    REQUIRE(r.code == 0);
    for (const char* why : {"\"Lone_LOD1\" (nodes[0]) not merged into an MSFT_lod chain: no sibling \"Lone_LOD0\", the level every chain starts from",
                            "\"Split_LOD1\" (nodes[4]) not merged into an MSFT_lod chain: no sibling \"Split_LOD0\" (\"Split_LOD0\" (nodes[3]) is under another parent)",
                            "\"Kids_LOD1\" (nodes[6]) has children, which would leave the scene with it",
                            "\"Cam_LOD1\" (nodes[9]) has a camera",
                            "\"Moved_LOD1\" (nodes[11]) has another local transform than \"Moved_LOD0\" (nodes[10])",
                            "\"Lamp_LOD1\" (nodes[13]) has KHR_lights_punctual",
                            "\"Twice_LOD1\" (nodes[15]) and \"Twice_LOD1\" (nodes[16]) are both level 1",
                            "2 nodes named like a level but not <name>_LOD<n> (\"Low_lod0\" (nodes[17]), \"Low_lod1\" (nodes[18]))",
                            "no sibling \"Orphan_LOD0\" (\"Orphan_LOD0\" (nodes[19]) is in no scene)",
                            "no <name>_LOD0, <name>_LOD1... sibling nodes merged"})
        CHECK_MESSAGE(r.out.find(why) != std::string::npos, why);
    CHECK(count(r.out, "the nodes are left as they are") == 8);
    Gltf g(out);
    // Left as they are: the same nodes, scenes and meshes, no chain anywhere.
    CHECK(g.arr("nodes") == s.json["nodes"]);
    CHECK(g.doc["scenes"] == s.json["scenes"]);
    CHECK(g.arr("meshes").size() == s.json["meshes"].size());
    CHECK(chainsByName(g).empty());
    checkValid({out});
}

TEST_CASE("existing lods merge: skins, joints and animated levels") {
    TempDir tmp;
    Scene s;
    size_t bone = s.node("Bone", -1);
    size_t other = s.node("OtherBone", -1);
    s.json["skins"] = Json::array({Json{{"joints", {bone}}}, Json{{"joints", {other}}}});
    // Same skin on both: merged, each node keeping it.
    size_t same0 = s.node("Same_LOD0", int64_t(s.grid("same_hi", 4, 0, true)));
    size_t same1 = s.node("Same_LOD1", int64_t(s.grid("same_lo", 2, 0, true)));
    s.json["nodes"][same0]["skin"] = 0;
    s.json["nodes"][same1]["skin"] = 0;
    // Another skin on the level: left as it is.
    size_t skin0 = s.node("Skin_LOD0", int64_t(s.grid("skin_hi", 4, 0, true)));
    size_t skin1 = s.node("Skin_LOD1", int64_t(s.grid("skin_lo", 2, 0, true)));
    s.json["nodes"][skin0]["skin"] = 0;
    s.json["nodes"][skin1]["skin"] = 1;
    // A level that is a joint, and one a translation channel moves: left as they are.
    s.node("Joint_LOD0", int64_t(s.grid("joint_hi", 4)));
    size_t joint1 = s.node("Joint_LOD1", int64_t(s.grid("joint_lo", 2)));
    s.json["skins"].push_back({{"joints", {joint1}}});
    s.node("Anim_LOD0", int64_t(s.grid("anim_hi", 4)));
    size_t anim1 = s.node("Anim_LOD1", int64_t(s.grid("anim_lo", 2)));
    std::vector<float> times = {0.0f, 1.0f}, moves = {0, 0, 0, 0, 1, 0};
    std::string tb(8, '\0'), mb(24, '\0');
    memcpy(&tb[0], times.data(), 8);
    memcpy(&mb[0], moves.data(), 24);
    s.json["accessors"].push_back({{"bufferView", s.view(tb, 0)}, {"componentType", 5126}, {"count", 2}, {"type", "SCALAR"}, {"min", {0.0}}, {"max", {1.0}}});
    s.json["bufferViews"].back().erase("target");
    s.json["accessors"].push_back({{"bufferView", s.view(mb, 0)}, {"componentType", 5126}, {"count", 2}, {"type", "VEC3"}});
    s.json["bufferViews"].back().erase("target");
    size_t acc = s.json["accessors"].size();
    s.json["animations"] = Json::array({Json{{"samplers", Json::array({Json{{"input", acc - 2}, {"output", acc - 1}}})},
                                             {"channels", Json::array({Json{{"sampler", 0}, {"target", {{"node", anim1}, {"path", "translation"}}}}})}}});
    std::string in = s.write(tmp, "skins.glb"), out = tmp / "out.glb";
    Run r = runOn(in, "--existing-lods merge --levels 0 -o " + quote(out));
    INFO(r.out);
    REQUIRE(r.code == 0);
    CHECK(r.out.find("1 _LODn chain merged into MSFT_lod (\"Same_LOD0\" (nodes[2]) with 1 level)") != std::string::npos);
    CHECK(r.out.find("\"Skin_LOD1\" (nodes[5]) has another skin than \"Skin_LOD0\" (nodes[4])") != std::string::npos);
    CHECK(r.out.find("\"Joint_LOD1\" (nodes[7]) is a joint or a skeleton of a skin") != std::string::npos);
    CHECK(r.out.find("\"Anim_LOD1\" (nodes[9]) is the target of an animation channel (other than weights)") != std::string::npos);
    Gltf g(out);
    CHECK(idNames(g, "Same_LOD0") == std::vector<std::string>{"Same_LOD1"});
    CHECK(g.arr("nodes")[same1]["skin"] == 0);
    CHECK(g.arr("nodes")[same0]["skin"] == 0);
    CHECK(!contains(g.doc["scenes"][0]["nodes"], same1));
    // The others as they were; the animation and both skins kept.
    for (size_t n : {skin0, skin1, size_t(6), joint1, size_t(8), anim1}) {
        CHECK(g.arr("nodes")[n] == s.json["nodes"][n]);
        CHECK(contains(g.doc["scenes"][0]["nodes"], n));
    }
    CHECK(g.doc["skins"] == s.json["skins"]);
    CHECK(g.doc["animations"][0]["channels"] == s.json["animations"][0]["channels"]);
    checkValid({out});
}

TEST_CASE("existing lods merge: --emit nodes' layout merges back into the chain --emit msft_lod writes") {
    REQUIRE(samplesPresent());
    TempDir tmp;
    std::vector<std::string> outputs;
    for (const char* s : {"uv_sphere.glb", "two_materials.gltf", "morph_shape.glb", "skinned_cylinder.glb"}) {
        std::string input = sample(s), x = ext(input);
        INFO(s);
        std::string as_nodes = tmp / (std::string(s) + ".nodes" + x), direct = tmp / (std::string(s) + ".direct" + x),
                    merged = tmp / (std::string(s) + ".merged" + x);
        REQUIRE(runOn(input, "-q --levels 3 --emit nodes -o " + quote(as_nodes)).code == 0);
        REQUIRE(runOn(input, "-q --levels 3 -o " + quote(direct)).code == 0);
        Run r = runOn(as_nodes, "--existing-lods merge -o " + quote(merged));
        INFO(r.out);
        REQUIRE(r.code == 0);
        CHECK(count(r.out, "not merged") == 0);
        Gltf d(direct), m(merged);
        std::map<std::string, std::vector<size_t>> cd = checkSameChains(d, m);
        CHECK(!contains(m.doc.value("extensionsUsed", Json::array()), std::string("KHR_node_visibility")));
        for (const auto& chain : cd) {  // not a structured binding: clang 14 cannot capture those (INFO)
            const std::string& name = chain.first;
            const Json& lm = m.arr("nodes")[nodeNamed(m, name)];
            const Json& ld = d.arr("nodes")[nodeNamed(d, name)];
            CHECK(idNames(m, name) == idNames(d, name));
            // Measured again, without the vertices a made level shares with LOD0: both are bounds
            // from above within 30 % of the largest distance measured, so within 1.3x of each other
            // (on these four samples they came out equal to lod_errors' six digits).
            const Json &em = lm["extras"]["lod_errors"], &ed = ld["extras"]["lod_errors"];
            REQUIRE(em.size() == ed.size());
            for (size_t k = 1; k < em.size(); ++k) {
                INFO(name << " lod" << k << ": merged " << em[k] << ", made " << ed[k]);
                CHECK(em[k].get<double>() <= 1.3 * ed[k].get<double>() + 1e-9);
                CHECK(ed[k].get<double>() <= 1.3 * em[k].get<double>() + 1e-9);
            }
        }
        outputs.push_back(merged);
    }
    checkValid(outputs);
}
