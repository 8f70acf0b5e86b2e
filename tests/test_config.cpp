// Per-mesh settings: --config (versioned JSON, globs, rule order, unknown keys exit 1, a key for
// every level/simplifier/compression option), extras["gltf-lod"] hints and --ignore-extras, the
// precedence defaults < config defaults < command line < config rule < hint, and the report
// naming the source of each value.
#include "e2e.h"

#include "config.h"
#include "gltflod.h"

#include <algorithm>
#include <doctest/doctest.h>

#include <sstream>
#include <string>
#include <vector>

using namespace e2e;

namespace {

// A scene of four nodes showing uv_sphere.glb's one mesh four times, each through its own copy of
// the mesh, named Hero_A, SM_Tree_Oak, SM_Tree_Pine and (unnamed, node "Rock"). `hints` adds
// extras["gltf-lod"] to meshes by index.
std::string makeScene(const TempDir& dir, const Json& mesh_hints = Json::object(), const Json& node_hints = Json::object()) {
    // The .glb's JSON chunk, as a .gltf with the BIN chunk as an external .bin.
    std::string glb = readBytes(sample("uv_sphere.glb"));
    auto le32 = [&](size_t at) { return uint32_t(uint8_t(glb[at])) | uint32_t(uint8_t(glb[at + 1])) << 8 | uint32_t(uint8_t(glb[at + 2])) << 16 | uint32_t(uint8_t(glb[at + 3])) << 24; };
    uint32_t json_len = le32(12);
    Json j = Json::parse(glb.substr(20, json_len));
    size_t bin_at = 20 + json_len;
    uint32_t bin_len = le32(bin_at);
    writeBytes(dir / "scene.bin", glb.substr(bin_at + 8, bin_len));
    j["buffers"][0]["uri"] = "scene.bin";
    Json mesh = j["meshes"][0];
    const char* names[] = {"Hero_A", "SM_Tree_Oak", "SM_Tree_Pine", nullptr};
    const char* node_names[] = {"n0", "n1", "n2", "Rock"};
    j["meshes"] = Json::array();
    j["nodes"] = Json::array();
    j["scenes"] = Json::array({Json{{"nodes", Json::array()}}});
    for (int i = 0; i < 4; ++i) {
        Json m = mesh;
        if (names[i]) m["name"] = names[i];
        else m.erase("name");
        if (mesh_hints.contains(std::to_string(i))) m["extras"]["gltf-lod"] = mesh_hints[std::to_string(i)];
        j["meshes"].push_back(m);
        Json n = {{"name", node_names[i]}, {"mesh", i}, {"translation", {3.0 * i, 0, 0}}};
        if (node_hints.contains(std::to_string(i))) n["extras"]["gltf-lod"] = node_hints[std::to_string(i)];
        j["nodes"].push_back(n);
        j["scenes"][0]["nodes"].push_back(i);
    }
    j["scene"] = 0;
    writeBytes(dir / "scene.gltf", j.dump());
    return dir / "scene.gltf";
}

// Runs the CLI with a report; returns the report's meshes (empty on failure, with *code set).
Json runReport(const TempDir& dir, const std::string& input, const std::string& args, int* code = nullptr) {
    std::remove((dir / "r.json").c_str());
    Run r = runCli("-q " + quote(input) + " -o " + quote(dir / "out.glb") + " --report " + quote(dir / "r.json") + " " + args);
    if (code) *code = r.code;
    else REQUIRE_MESSAGE(r.code == 0, r.out);
    if (r.code != 0) return Json::array();
    return Json::parse(readBytes(dir / "r.json"))["meshes"];
}

std::string source(const Json& mesh, const char* key) { return mesh["settings"][key]["source"].get<std::string>(); }

}  // namespace

TEST_CASE("config: globs are whole-name and case-sensitive") {
    using gltflod::globMatch;
    CHECK(globMatch("SM_Tree_*", "SM_Tree_Oak"));
    CHECK(globMatch("SM_Tree_*", "SM_Tree_"));
    CHECK(!globMatch("SM_Tree_*", "sm_tree_oak"));
    CHECK(!globMatch("Tree", "SM_Tree_Oak"));
    CHECK(globMatch("*Tree*", "SM_Tree_Oak"));
    CHECK(globMatch("S?_*_O*k", "SM_Tree_Oak"));
    CHECK(!globMatch("S?_*_O*x", "SM_Tree_Oak"));
    CHECK(globMatch("*", ""));
    CHECK(!globMatch("?", ""));
    CHECK(globMatch("a*b*c", "aXbYbZc"));
}

TEST_CASE("config: matching, rule order, skip, and the source of every value") {
    if (!samplesPresent()) return;
    TempDir dir;
    std::string scene = makeScene(dir);
    writeBytes(dir / "lod.json", R"({"version":1,"defaults":{"levels":4,"max_error":0.5,"lambda":2},
        "meshes":[{"match":"SM_Tree_*","ratios":[0.4,0.1],"lambda":3},
                  {"match":"*Pine","ratios":[0.2]},
                  {"match":"Hero*","skip":true},
                  {"match":"Rock","levels":1}]})");
    Json meshes = runReport(dir, scene, "--config " + quote(dir / "lod.json") + " --max-error 0.9 --max-error-ratio 0");
    REQUIRE(meshes.size() == 4);
    // Hero_A: skipped, by rule 2.
    CHECK(meshes[0]["skipped"] == true);
    CHECK(meshes[0]["levels"].empty());
    CHECK(source(meshes[0], "skip") == "config meshes[2]");
    // SM_Tree_Oak: rule 0's ratios and lambda; max_error from the command line over the defaults.
    CHECK(meshes[1]["levels"].size() == 2);
    CHECK(meshes[1]["settings"]["ratios"]["value"] == Json::array({0.4, 0.1}));
    CHECK(source(meshes[1], "ratios") == "config meshes[0]");
    CHECK(meshes[1]["settings"]["lambda"]["value"] == 3.0);
    CHECK(source(meshes[1], "lambda") == "config meshes[0]");
    CHECK(source(meshes[1], "max_error") == "command line");
    CHECK(source(meshes[1], "min_triangles") == "default");
    CHECK(!meshes[1]["settings"].contains("levels"));  // replaced by ratios
    // SM_Tree_Pine: both rules, the later one's ratios win field by field; lambda stays rule 0's.
    CHECK(meshes[2]["levels"].size() == 1);
    CHECK(meshes[2]["settings"]["ratios"]["value"] == Json::array({0.2}));
    CHECK(source(meshes[2], "ratios") == "config meshes[1]");
    CHECK(source(meshes[2], "lambda") == "config meshes[0]");
    // The unnamed mesh matches by its node's name, "Rock": levels 1 over the defaults' 4.
    CHECK(meshes[3]["levels"].size() == 1);
    CHECK(source(meshes[3], "levels") == "config meshes[3]");
    CHECK(meshes[3]["settings"]["lambda"]["value"] == 2.0);
    CHECK(source(meshes[3], "lambda") == "config defaults");
}

TEST_CASE("config: precedence defaults < config defaults < command line < rule < hint; --ignore-extras") {
    if (!samplesPresent()) return;
    TempDir dir;
    std::string scene = makeScene(dir, Json{{"1", {{"ratios", {0.3}}}}, {"0", {{"levels", 0}}}}, Json{{"2", {{"levels", 2}, {"lambda", 5}}}});
    writeBytes(dir / "lod.json", R"({"version":1,"defaults":{"levels":4,"min_triangles":20},"meshes":[{"match":"SM_Tree_*","levels":3}]})");
    const std::string cfg = "--config " + quote(dir / "lod.json");

    // Built-in default only.
    Json plain = runReport(dir, scene, "--ignore-extras");
    CHECK(plain[3]["levels"].size() == 3);
    CHECK(source(plain[3], "levels") == "default");
    // Config defaults over built-in.
    Json c = runReport(dir, scene, cfg + " --ignore-extras");
    CHECK(c[3]["levels"].size() == 4);
    CHECK(source(c[3], "levels") == "config defaults");
    CHECK(source(c[3], "min_triangles") == "config defaults");
    // Command line over config defaults, but under the rule.
    Json cl = runReport(dir, scene, cfg + " --ignore-extras --levels 2 --min-triangles 9");
    CHECK(cl[3]["levels"].size() == 2);
    CHECK(source(cl[3], "levels") == "command line");
    CHECK(source(cl[3], "min_triangles") == "command line");
    CHECK(cl[1]["levels"].size() == 3);
    CHECK(source(cl[1], "levels") == "config meshes[0]");
    // Hints over the rule: mesh 1's ratios, mesh 0's levels 0 (skip), node 2's levels and lambda.
    Json h = runReport(dir, scene, cfg + " --levels 2");
    CHECK(h[0]["skipped"] == true);
    CHECK(source(h[0], "skip") == "extras meshes[0]");
    CHECK(h[1]["levels"].size() == 1);
    CHECK(source(h[1], "ratios") == "extras meshes[1]");
    CHECK(h[2]["levels"].size() == 2);
    CHECK(source(h[2], "levels") == "extras nodes[2]");
    CHECK(h[2]["settings"]["lambda"]["value"] == 5.0);
    CHECK(source(h[3], "levels") == "command line");

    // A bad hint is bad input naming the file and the object.
    TempDir bad_dir;
    std::string bad = makeScene(bad_dir, Json{{"1", {{"ratios", "half"}}}});
    int code = 0;
    runReport(bad_dir, bad, "", &code);
    CHECK(code == 2);
    Run r = runCli("-q " + quote(bad) + " -o " + quote(bad_dir / "o.glb"));
    CHECK(r.out.find("meshes[1].extras[\"gltf-lod\"].ratios") != std::string::npos);
    CHECK(r.out.find(bad) != std::string::npos);
    CHECK(runCli("-q " + quote(bad) + " -o " + quote(bad_dir / "o.glb") + " --ignore-extras").code == 0);
}

TEST_CASE("config: unknown keys and bad values are usage errors naming the file and the key") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string in = quote(sample("uv_sphere.glb")) + " -o " + quote(dir / "o.glb") + " --config " + quote(dir / "c.json");
    struct Case {
        const char* json;
        const char* names;
    };
    for (const Case& c : {Case{R"({"version":1,"defaults":{"level":3}})", "defaults.level: unknown key"},
                          Case{R"({"version":1,"mesh":[]})", "mesh: unknown key"},
                          Case{R"({"defaults":{}})", "version"},
                          Case{R"({"version":2})", "version: must be 1"},
                          Case{R"({"version":1,"meshes":[{"match":"*","ratio":0.5,"tris":[1]}]})", "meshes[0].tris: unknown key"},
                          Case{R"({"version":1,"meshes":[{"ratios":[0.5]}]})", "meshes[0].match"},
                          Case{R"({"version":1,"meshes":[{"match":"*","draco":true}]})", "meshes[0].draco: applies to the whole file"},
                          Case{R"({"version":1,"defaults":{"levels":"4"}})", "defaults.levels: must be a whole number"},
                          Case{R"({"version":1,"defaults":{"levels":2,"ratios":[0.5]}})", "give one"}}) {
        writeBytes(dir / "c.json", c.json);
        Run r = runCli(in);
        CHECK_MESSAGE(r.code == 1, c.json << ": " << r.out);
        CHECK_MESSAGE(r.out.find(dir / "c.json") != std::string::npos, r.out);
        CHECK_MESSAGE(r.out.find(c.names) != std::string::npos, c.json << ": " << r.out);
        CHECK(!fs::exists(dir / "o.glb"));
    }
    writeBytes(dir / "c.json", "{not json");
    CHECK(runCli(in).code == 2);
    CHECK(runCli(quote(sample("uv_sphere.glb")) + " --config " + quote(dir / "absent.json")).code == 2);
}

TEST_CASE("config: every level, simplifier and compression option of --help has a config key") {
    if (!samplesPresent()) return;
    TempDir dir;
    std::string help = runCli("--help").out;
    // The options listed under Levels:, Compression ... and Simplifier: in --help.
    std::vector<std::string> flags;
    std::string section;
    std::istringstream lines(help);
    std::string line;
    while (std::getline(lines, line)) {
        if (!line.empty() && line[0] != ' ') section = line.substr(0, line.find_first_of(" :("));
        if (section != "Levels" && section != "Compression" && section != "Simplifier") continue;
        // Every "--word-word" on the line.
        for (size_t at = line.find("--"); at != std::string::npos; at = line.find("--", at + 2)) {
            size_t end = at + 2;
            while (end < line.size() && ((line[end] >= 'a' && line[end] <= 'z') || line[end] == '-')) ++end;
            if (end > at + 2 && line[at + 2] != '-') flags.push_back(line.substr(at, end - at));
            at = end - 2;
        }
    }
    CHECK(flags.size() >= 19);
    for (const std::string& flag : flags) {
        std::string key = flag.substr(2);
        for (char& c : key) c = c == '-' ? '_' : c;
        // A defaults entry of the right type must be accepted (the value is checked later).
        Json value = key == "ratios" ? Json::array({0.5}) : key == "triangles" ? Json::array({10}) : Json(1);
        bool flag_only = key == "share_vertices" || key == "draco" || key == "draco_fallback" || key == "meshopt" ||
                         key == "quantize" || key == "lock_border" || key == "keep_seams";
        if (flag_only) value = false;
        if (key == "ratio") value = 0.5;
        writeBytes(dir / "c.json", Json{{"version", 1}, {"defaults", {{key, value}}}}.dump());
        Run r = runCli("-q " + quote(sample("uv_sphere.glb")) + " -o " + quote(dir / "o.glb") + " --config " + quote(dir / "c.json"));
        CHECK_MESSAGE(r.code == 0, flag << ": " << r.out);
    }
}

TEST_CASE("config: the config file is a dependency") {
    if (!samplesPresent()) return;
    TempDir dir;
    writeBytes(dir / "c.json", R"({"version":1})");
    Run r = runCli(quote(sample("uv_sphere.glb")) + " --config " + quote(dir / "c.json") + " --print-deps=list");
    // --print-deps=list is sorted: which comes first depends on where the checkout and /tmp are.
    std::vector<std::string> expected = {dir / "c.json", sample("uv_sphere.glb")};
    std::sort(expected.begin(), expected.end());
    CHECK(r.out == expected[0] + "\n" + expected[1] + "\n");
}
