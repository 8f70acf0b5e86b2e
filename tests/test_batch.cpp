// Batch mode: several inputs or @list files with --out-dir, --format, per-output -MD depfiles,
// the worst exit code, one bad file never stopping or corrupting the others, the report as one
// JSON array, byte-identical outputs for --jobs 1 and --jobs 4, and the usage errors.
#include "e2e.h"

#include "gltflod.h"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace e2e;

TEST_CASE("batch: a list with a corrupt and an unsupported input: worst exit code, every good output, no partial file") {
    if (!samplesPresent()) return;
    TempDir dir;
    writeBytes(dir / "corrupt.glb", std::string("glTF\x02\0\0\0", 8) + "truncated");
    Json future = Json::parse(readBytes(sample("two_materials.gltf")));
    future["asset"]["version"] = "3.0";
    writeBytes(dir / "future.gltf", future.dump());
    writeBytes(dir / "list.txt", "# assets\n" + sample("uv_sphere.glb") + "\n\n" + dir / "corrupt.glb" + "\r\n" +
                                     sample("two_materials.gltf") + "  \n" + dir / "future.gltf" + "\n" + sample("morph_shape.glb") + "\n");
    fs::create_directories(dir.path / "out");
    writeBytes(dir / "out/corrupt.glb.d", "stale: x\n");
    Run r = runCli("@" + quote(dir / "list.txt") + " --out-dir " + quote(dir / "out") + " -MD --report " + quote(dir / "r.json"));
    CHECK(r.code == 3);  // worst of 0, 2, 0, 3, 0
    CHECK(r.out.find("Error: " + dir / "corrupt.glb") != std::string::npos);
    CHECK(r.out.find("Error: " + dir / "future.gltf") != std::string::npos);
    CHECK(listDir(dir.path / "out") == std::set<std::string>{"uv_sphere.glb", "uv_sphere.glb.d", "two_materials.glb",
                                                              "two_materials.glb.d", "morph_shape.glb", "morph_shape.glb.d"});
    for (const char* name : {"uv_sphere.glb", "two_materials.glb", "morph_shape.glb"}) {
        std::string alone = dir / (std::string("alone_") + name);
        std::string input = sample(name);
        if (std::string(name) == "two_materials.glb") input = sample("two_materials.gltf");
        REQUIRE(runCli("-q " + quote(input) + " -o " + quote(alone)).code == 0);
        CHECK_MESSAGE(readBytes(dir / (std::string("out/") + name)) == readBytes(alone), name << " differs from its run alone");
    }
    CHECK(readBytes(dir / "out/two_materials.glb.d") ==
          gltflod::depfileText(dir / "out/two_materials.glb", {sample("two_materials.gltf"), sample("two_materials.bin")}, false));
    Json report = Json::parse(readBytes(dir / "r.json"));
    REQUIRE(report.is_array());
    REQUIRE(report.size() == 5);
    std::vector<int> codes;
    for (const Json& f : report) codes.push_back(f["exit_code"].get<int>());
    CHECK(codes == std::vector<int>{0, 2, 0, 3, 0});
    CHECK(report[0]["input"] == sample("uv_sphere.glb"));
    CHECK(report[0]["output"] == dir / "out/uv_sphere.glb");
    CHECK(report[0]["meshes"].size() == 1);
    CHECK(report[1]["error"].get<std::string>().find(dir / "corrupt.glb") == 0);
}

TEST_CASE("batch: outputs are byte-identical for --jobs 1 and --jobs 4; --format gltf") {
    if (!samplesPresent()) return;
    TempDir dir;
    std::string inputs;
    for (const std::string& s : sampleFiles()) inputs += " " + quote(sample(s.c_str()));
    fs::create_directories(dir.path / "j1");
    fs::create_directories(dir.path / "j4");
    REQUIRE(runCli("-q" + inputs + " --out-dir " + quote(dir / "j1") + " --jobs 1").code == 0);
    REQUIRE(runCli("-q" + inputs + " --out-dir " + quote(dir / "j4") + " --jobs 4").code == 0);
    std::set<std::string> names = listDir(dir.path / "j1"), expected;
    for (const std::string& s : sampleFiles()) expected.insert(fs::path(s).stem().string() + ".glb");
    CHECK(names == expected);
    CHECK(listDir(dir.path / "j4") == names);
    for (const std::string& n : names) CHECK_MESSAGE(readBytes(dir.path / "j1" / n) == readBytes(dir.path / "j4" / n), n);

    fs::create_directories(dir.path / "g");
    REQUIRE(runCli("-q " + quote(sample("uv_sphere.glb")) + " " + quote(sample("two_materials.gltf")) + " --format gltf --out-dir " +
                   quote(dir / "g"))
                .code == 0);
    CHECK(listDir(dir.path / "g") == std::set<std::string>{"uv_sphere.gltf", "uv_sphere.bin", "two_materials.gltf", "two_materials.bin"});
}

TEST_CASE("batch: usage errors") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string two = quote(sample("uv_sphere.glb")) + " " + quote(sample("morph_shape.glb"));
    for (const std::string& extra : {std::string("-o x.glb"), std::string("--depfile x.d"), std::string("-MD -MT t"),
                                     std::string("--out-dir " + quote(dir.path.string()) + " --format obj")}) {
        Run r = runCli(two + " " + extra);
        CHECK_MESSAGE(r.code == 1, extra << ": " << r.out);
    }
    // Two inputs that would write one output.
    Run same = runCli(quote(sample("uv_sphere.glb")) + " " + quote(sample("uv_sphere.glb")) + " --out-dir " + quote(dir.path.string()));
    CHECK(same.code == 1);
    CHECK(same.out.find("would both write") != std::string::npos);
    CHECK(runCli("@" + quote(dir / "no-such-list.txt") + " --out-dir " + quote(dir.path.string())).code == 2);
    CHECK(listDir(dir.path).empty());
}

// Besides their outputs, two inputs must not write one file among the others each writes: o's
// shared .bin is o_shared's .bin, o's level file is o_LOD1's output. Refused before any work,
// naming both inputs; --print-outputs refuses the same plan.
TEST_CASE("batch: two inputs whose .bin, shared .bin or level files clash are a usage error naming both") {
    if (!samplesPresent()) return;
    TempDir dir;
    fs::create_directories(dir.path / "in");
    for (const char* name : {"o.glb", "o_shared.glb", "o_LOD1.glb"})
        fs::copy_file(sample("uv_sphere.glb"), dir / (std::string("in/") + name));
    const std::string out = dir / "out", o = dir / "in/o.glb";
    struct Case {
        std::string other, args, clash, what;
    };
    for (const Case& c : {Case{dir / "in/o_shared.glb", "--emit files --format gltf", "o_shared.bin",
                               "(the level files' shared .bin of " + o + ", the output's .bin of " + dir / "in/o_shared.glb" + ")"},
                          Case{dir / "in/o_LOD1.glb", "--emit files", "o_LOD1.glb",
                               "(a level file (--emit files) of " + o + ", the output of " + dir / "in/o_LOD1.glb" + ")"}}) {
        const std::string args = quote(o) + " " + quote(c.other) + " --out-dir " + quote(out) + " " + c.args;
        CAPTURE(args);
        for (const char* mode : {"", " --print-outputs"}) {
            Run r = runCli(args + mode);
            CHECK(r.code == 1);
            const std::string message = "the inputs " + o + " and " + c.other + " would both write " + out + "/" + c.clash + " " + c.what;
            CHECK_MESSAGE(r.out.find(message) != std::string::npos, r.out);
        }
        CHECK(filesUnder(out).empty());
    }
    // Without --emit files the same names write distinct files.
    Run r = runCli("-q " + quote(o) + " " + quote(dir / "in/o_LOD1.glb") + " " + quote(dir / "in/o_shared.glb") + " --out-dir " + quote(out) +
                   " --format gltf");
    CHECK_MESSAGE(r.code == 0, r.out);
    CHECK(filesUnder(out).size() == 6);
}
