// External images in the output (--images): embedded in a .glb by default, copied beside a .gltf
// in another folder, or kept where they are with the URIs rewritten; two different files copied
// onto one path are refused before anything is written.
#include "e2e.h"
#include "gltf_oracle.h"

#include <doctest/doctest.h>

#include <set>
#include <sstream>
#include <string>

using namespace e2e;

namespace {

// dir/<folder>/<name>.gltf: two_materials with one image, tex.png (holding `image`), beside it.
std::string texturedInput(const TempDir& dir, const std::string& folder, const std::string& name, const std::string& image = kPng) {
    fs::create_directories(dir.path / folder);
    Json j = Json::parse(readBytes(sample("two_materials.gltf")));
    j["images"] = Json::array({{{"uri", "tex.png"}}});
    writeBytes(dir / (folder + "/" + name + ".gltf"), j.dump());
    fs::copy_file(sample("two_materials.bin"), dir / (folder + "/two_materials.bin"));
    writeBytes(dir / (folder + "/tex.png"), image);
    return dir / (folder + "/" + name + ".gltf");
}

// The paths --print-outputs prints, one a line, as a set.
std::set<std::string> printedOutputs(const std::string& args) {
    Run r = runShell("( " + quote(GLTFLOD_CLI_PATH) + " " + args + " --print-outputs 2>/dev/null )");
    REQUIRE_MESSAGE(r.code == 0, r.out);
    return lineSet(r.out);
}

}  // namespace

TEST_CASE("images: a .glb output embeds its images by default; copy and keep on request") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string input = texturedInput(dir, "in", "scene");
    fs::create_directories(dir.path / "out");
    const std::string out = dir / "out/o.glb";
    SUBCASE("embed (default)") {
        Run r = runCli("-q " + quote(input) + " -o " + quote(out));
        REQUIRE_MESSAGE(r.code == 0, r.out);
        CHECK(listDir(dir.path / "out") == std::set<std::string>{"o.glb"});
        Gltf g(out);
        const Json& image = g.doc["images"][0];
        CHECK(!image.contains("uri"));
        CHECK(image["mimeType"] == "image/png");
        CHECK(image.contains("bufferView"));
        CHECK(g.imageBytes(0) == kPng);
        checkValid({out});
    }
    SUBCASE("keep") {
        REQUIRE(runCli("-q " + quote(input) + " -o " + quote(out) + " --images keep").code == 0);
        CHECK(listDir(dir.path / "out") == std::set<std::string>{"o.glb"});
        Gltf g(out);
        CHECK(g.doc["images"][0]["uri"] == "../in/tex.png");
        CHECK(g.imageBytes(0) == kPng);
    }
    SUBCASE("copy") {
        REQUIRE(runCli("-q " + quote(input) + " -o " + quote(out) + " --images copy").code == 0);
        CHECK(listDir(dir.path / "out") == std::set<std::string>{"o.glb", "tex.png"});
        CHECK(Gltf(out).doc["images"][0]["uri"] == "tex.png");
    }
    CHECK(runCli("-q " + quote(input) + " -o " + quote(out) + " --images link").code == 1);
}

TEST_CASE("images: copy refuses two different files onto one path before writing anything") {
    if (!samplesPresent()) return;
    TempDir dir;
    // As Fox.gltf and Truck.gltf each with a Texture.png, written to one folder.
    const std::string a = texturedInput(dir, "fox", "fox"), b = texturedInput(dir, "truck", "truck", kPng + "other");
    fs::create_directories(dir.path / "out");
    Run r = runCli("-q " + quote(a) + " " + quote(b) + " --out-dir " + quote(dir / "out") + " --format gltf");
    CHECK(r.code == 1);
    CHECK(r.out.find("the inputs " + a + " and " + b + " would both copy an image to " + dir / "out/tex.png") != std::string::npos);
    CHECK(listDir(dir.path / "out").empty());
    // Embedded (the .glb default), each output has its own texture.
    REQUIRE(runCli("-q " + quote(a) + " " + quote(b) + " --out-dir " + quote(dir / "out")).code == 0);
    CHECK(listDir(dir.path / "out") == std::set<std::string>{"fox.glb", "truck.glb"});
    CHECK(Gltf(dir / "out/fox.glb").imageBytes(0) == kPng);
    CHECK(Gltf(dir / "out/truck.glb").imageBytes(0) == kPng + "other");
}

TEST_CASE("images: a KTX2 image that a texture's core source names is copied, not embedded") {
    if (!samplesPresent()) return;
    TempDir dir;
    // glTF allows only PNG and JPEG as a texture's "source" once the MIME type is explicit (as a
    // bufferView image's must be), so this reference stays a URI (AnisotropyBarnLamp has such).
    fs::create_directories(dir.path / "in");
    fs::create_directories(dir.path / "out");
    Json j = Json::parse(readBytes(sample("two_materials.gltf")));
    j["images"] = Json::array({{{"uri", "tex.ktx2"}}, {{"uri", "tex.png"}}});
    j["textures"] = Json::array({{{"source", 0}}, {{"source", 1}}});
    writeBytes(dir / "in/scene.gltf", j.dump());
    fs::copy_file(sample("two_materials.bin"), dir / "in/two_materials.bin");
    writeBytes(dir / "in/tex.ktx2", std::string("\xABKTX 20\xBB\r\n\x1A\n", 12));
    writeBytes(dir / "in/tex.png", kPng);
    Run r = runCli("-q " + quote(dir / "in/scene.gltf") + " -o " + quote(dir / "out/o.glb"));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    CHECK(listDir(dir.path / "out") == std::set<std::string>{"o.glb", "tex.ktx2"});
    // What a build rule must declare: the copy too.
    CHECK(printedOutputs(quote(dir / "in/scene.gltf") + " -o " + quote(dir / "out/o.glb")) ==
          std::set<std::string>{dir / "out/o.glb", dir / "out/tex.ktx2"});
    Gltf g(dir / "out/o.glb");
    CHECK(g.doc["images"][0]["uri"] == "tex.ktx2");
    CHECK(g.doc["images"][1]["mimeType"] == "image/png");
    CHECK(!g.doc["images"][1].contains("uri"));
    // Two inputs each with a different tex.ktx2 into one folder: refused before anything is written.
    fs::create_directories(dir.path / "in2");
    writeBytes(dir / "in2/scene2.gltf", j.dump());
    fs::copy_file(sample("two_materials.bin"), dir / "in2/two_materials.bin");
    writeBytes(dir / "in2/tex.ktx2", std::string("\xABKTX 20\xBB\r\n\x1A\nother", 17));
    writeBytes(dir / "in2/tex.png", kPng);
    fs::remove_all(dir.path / "out");
    Run both = runCli("-q " + quote(dir / "in/scene.gltf") + " " + quote(dir / "in2/scene2.gltf") + " --out-dir " + quote(dir / "out"));
    CHECK(both.code == 1);
    CHECK(both.out.find("would both copy an image to " + dir / "out/tex.ktx2") != std::string::npos);
    CHECK(listDir(dir.path / "out").empty());
}

// An embedded image's mimeType is its bytes' type where the validator reads one (the full
// signature, in at least 14 bytes: imageMagicType), else its file's extension (imageMimeType).
// Bytes that only start as a PNG's do, or a signature in fewer than 14 bytes, show no type: named
// .png the image is embedded as a PNG, named otherwise it is copied, not embedded (a bufferView's
// image needs a mimeType), and the output is valid either way.
TEST_CASE("images: bytes that only begin like a PNG, or a signature in under 14 bytes, get their type from the file name") {
    if (!samplesPresent()) return;
    const std::string kHalfSignature = std::string("\x89PNG", 4) + "0123456789ab", kShort = std::string("\x89PNG\r\n\x1a\n", 8) + "01234";
    // One input, four images: each of the two byte strings named .dat and .png.
    const std::vector<std::pair<std::string, std::string>> images = {
        {"half.dat", kHalfSignature}, {"half.png", kHalfSignature}, {"short.dat", kShort}, {"short.png", kShort}};
    TempDir dir;
    fs::create_directories(dir.path / "in");
    fs::create_directories(dir.path / "out");
    Json j = Json::parse(readBytes(sample("two_materials.gltf")));
    j["images"] = Json::array();
    j["textures"] = Json::array();
    for (const auto& [name, bytes] : images) {
        j["images"].push_back({{"uri", name}});
        j["textures"].push_back({{"source", j["textures"].size()}});
        writeBytes(dir / ("in/" + name), bytes);
    }
    writeBytes(dir / "in/scene.gltf", j.dump());
    fs::copy_file(sample("two_materials.bin"), dir / "in/two_materials.bin");
    Run r = runCli("-q " + quote(dir / "in/scene.gltf") + " -o " + quote(dir / "out/o.glb"));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    CHECK(listDir(dir.path / "out") == std::set<std::string>{"o.glb", "half.dat", "short.dat"});
    Gltf g(dir / "out/o.glb");
    for (size_t i = 0; i < images.size(); ++i) {
        const std::string &name = images[i].first, &bytes = images[i].second;
        CAPTURE(name);
        const Json& image = g.doc["images"][i];
        if (ext(name) == ".png") {
            CHECK(image["mimeType"] == "image/png");
            CHECK(g.imageBytes(i) == bytes);
        } else {
            CHECK(image == Json{{"uri", name}});
        }
    }
    checkValid({dir / "out/o.glb"});
}

TEST_CASE("images: --print-outputs lists exactly the files the run then writes (what a build system declares)") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string input = texturedInput(dir, "in", "scene");
    const std::string out = dir / "out";
    fs::create_directories(out);
    struct Case {
        const char* args;
        std::set<std::string> expected;
    };
    const Case cases[] = {
        {"-o OUT/o.gltf", {out + "/o.gltf", out + "/o.bin", out + "/tex.png"}},  // .gltf: copy by default
        {"-o OUT/o.gltf --images embed", {out + "/o.gltf", out + "/o.bin"}},
        {"-o OUT/o.gltf --images keep", {out + "/o.gltf", out + "/o.bin"}},
        {"-o OUT/o.glb", {out + "/o.glb"}},
        {"-o OUT/o.glb --images copy -MD --report OUT/r.json", {out + "/o.glb", out + "/o.glb.d", out + "/tex.png", out + "/r.json"}},
    };
    for (const Case& c : cases) {
        CAPTURE(c.args);
        std::string args = c.args;
        args.replace(args.find("OUT"), 3, quote(out));
        if (args.find("OUT") != std::string::npos) args.replace(args.find("OUT"), 3, quote(out));
        CHECK(printedOutputs(quote(input) + " " + args) == c.expected);
        Run r = runCli("-q " + quote(input) + " " + args);
        REQUIRE_MESSAGE(r.code == 0, r.out);
        CHECK(filesUnder(out) == c.expected);
        fs::remove_all(out);
        fs::create_directories(out);
    }
    // A file whose JSON cannot be read: that file's error, exit 2.
    writeBytes(dir / "bad.gltf", "{");
    Run bad = runCli(quote(dir / "bad.gltf") + " --print-outputs");
    CHECK(bad.code == 2);
    CHECK(bad.out.find("bad.gltf") != std::string::npos);
}
