// Authored LODs in the input (issue 19): chains already in the file are kept, never simplified
// again, and a run over gltf-lod's own output writes the same chains.
#include "e2e.h"
#include "gltf_oracle.h"

#include <doctest/doctest.h>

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
    std::map<std::string, std::vector<size_t>> c1 = chainsByName(g1), c2 = chainsByName(g2);
    REQUIRE(!c1.empty());
    CHECK(c1 == c2);
    CHECK(g1.arr("nodes").size() == g2.arr("nodes").size());
    CHECK(g1.arr("meshes").size() == g2.arr("meshes").size());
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
    for (const char* s : {"uv_sphere.glb", "two_materials.gltf", "morph_shape.glb", "skinned_cylinder.glb"})
        for (const char* extra : {"", " --draco"}) {
            std::string input = sample(s), x = ext(input), tag = std::string(s) + (*extra ? ".draco" : "");
            INFO(tag);
            std::string first = tmp / (tag + ".first" + x), direct = tmp / (tag + ".direct" + x), rebuilt = tmp / (tag + ".rebuilt" + x);
            REQUIRE(runOn(input, "-q --levels 3 -o " + quote(first)).code == 0);
            // Two levels now: what a run of --levels 2 on the input writes, the same chains and no
            // mesh of the old chains left.
            REQUIRE(runOn(input, "-q --levels 2" + std::string(extra) + " -o " + quote(direct)).code == 0);
            Run r = runOn(first, "--levels 2 --existing-lods rebuild" + std::string(extra) + " -o " + quote(rebuilt));
            INFO(r.out);
            REQUIRE(r.code == 0);
            CHECK(r.out.find("1 MSFT_lod chain dropped") != std::string::npos);
            if (*extra) continue;  // this test's reader does not decode Draco: the plain run compares
            Gltf d(direct), b(rebuilt);
            std::map<std::string, std::vector<size_t>> cd = chainsByName(d), cb = chainsByName(b);
            REQUIRE(!cd.empty());
            for (const auto& [name, tris] : cd) CHECK(tris.size() == 3);
            CHECK(cd == cb);
            CHECK(d.arr("nodes").size() == b.arr("nodes").size());
            CHECK(d.arr("meshes").size() == b.arr("meshes").size());
            CHECK(d.arr("accessors").size() == b.arr("accessors").size());
            outputs.push_back(rebuilt);
        }
    for (const char* s : {"uv_sphere.glb", "two_materials.gltf", "morph_shape.glb", "skinned_cylinder.glb"}) {
        std::string x = ext(sample(s));
        outputs.push_back(tmp / (std::string(s) + ".draco.rebuilt" + x));
    }
    checkValid(outputs);
    CHECK(runCli(quote(sample("uv_sphere.glb")) + " -o " + quote(tmp / "x.glb") + " --existing-lods merge").code == 1);
}
