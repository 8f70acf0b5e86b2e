// The library on bytes in memory (processMemory) and the cancel flag (LodOptions::cancel,
// SimplifyOptions::cancel): an in-memory run gives the bytes a file run writes, reads external
// files through the resolver under the file input's rules, and a cancelled run writes nothing.
#include "compress.h"
#include "document.h"
#include "e2e.h"
#include "lod.h"
#include "meshes.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <atomic>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace e2e;
using lodtest::TestMesh;
using lodtest::bumpyGrid;

namespace {

std::vector<uint8_t> bytesOf(const std::string& s) { return std::vector<uint8_t>(s.begin(), s.end()); }

// An in-memory asset: the main file's bytes and its external files by the path the resolver gets.
struct Asset {
    std::string main;
    std::map<std::string, std::string> files;
    std::vector<std::string> asked;  // the paths the resolver was asked for, in order

    gltflod::MemoryInput input(const std::string& name) {
        gltflod::MemoryInput in;
        in.data = reinterpret_cast<const uint8_t*>(main.data());
        in.size = main.size();
        in.name = name;
        in.resolver = [this](const std::string& path, std::vector<uint8_t>* bytes, std::string* error) {
            asked.push_back(path);
            auto it = files.find(path);
            if (it == files.end()) {
                *error = "no such asset";
                return false;
            }
            *bytes = bytesOf(it->second);
            return true;
        };
        return in;
    }
    // The same asset as files in `dir`; returns the main file's path.
    std::string writeTo(const TempDir& dir, const std::string& name) const {
        for (const auto& [path, bytes] : files) {
            fs::create_directories(fs::path(dir / path).parent_path());
            writeBytes(dir / path, bytes);
        }
        writeBytes(dir / name, main);
        return dir / name;
    }
};

// two_materials.gltf with its .bin and, when `image`, one PNG texture, tex.png.
Asset twoMaterials(bool image) {
    Asset a;
    Json j = Json::parse(readBytes(sample("two_materials.gltf")));
    if (image) j["images"] = Json::array({{{"uri", "tex.png"}}});
    a.main = j.dump();
    a.files["two_materials.bin"] = readBytes(sample("two_materials.bin"));
    if (image) a.files["tex.png"] = kPng;
    return a;
}

// The options both kinds of run get: the output named, everything else the default.
gltflod::LodOptions optionsFor(const std::string& input, const std::string& output) {
    gltflod::LodOptions o;
    o.input = input;
    o.output = output;
    return o;
}

// The Error a call throws; kind 0 and no text when it throws none.
struct Thrown {
    int kind = 0;
    std::string what;
};
template <typename F>
Thrown thrown(F f) {
    try {
        f();
    } catch (const gltflod::Error& e) {
        return {int(e.kind), e.what()};
    }
    return {};
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("library: processMemory on a .glb gives the bytes process() writes") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string input = sample("uv_sphere.glb"), glb = readBytes(input);
    gltflod::LodReport file_report = gltflod::process(optionsFor(input, dir / "out.glb"));

    gltflod::MemoryInput in;
    in.data = reinterpret_cast<const uint8_t*>(glb.data());
    in.size = glb.size();
    in.name = "uv_sphere.glb";
    gltflod::MemoryOutput out;
    gltflod::LodReport report = gltflod::processMemory(in, optionsFor("", "out.glb"), &out);
    CHECK(out.bytes == bytesOf(readBytes(dir / "out.glb")));
    CHECK(out.files.empty());
    CHECK(report.input == "uv_sphere.glb");
    CHECK(report.output == "out.glb");
    CHECK(report.input_bytes == glb.size());
    CHECK(report.output_bytes == out.bytes.size());
    REQUIRE(report.meshes.size() == file_report.meshes.size());
    CHECK(report.meshes[0].levels.size() == file_report.meshes[0].levels.size());
    CHECK(listDir(dir.path) == std::set<std::string>{"out.glb"});  // the memory run wrote nothing

    SUBCASE("a .gltf output is its JSON and the .bin as named blobs") {
        gltflod::process(optionsFor(input, dir / "out.gltf"));
        gltflod::MemoryOutput gltf;
        gltflod::processMemory(in, optionsFor("", "out.gltf"), &gltf);
        CHECK(gltf.bytes == bytesOf(readBytes(dir / "out.gltf")));
        REQUIRE(gltf.files.size() == 1);
        CHECK(gltf.files[0].name == "out.bin");
        CHECK(gltf.files[0].bytes == bytesOf(readBytes(dir / "out.bin")));
    }
    SUBCASE("--emit files: the level files beside the output") {
        gltflod::LodOptions o = optionsFor(input, dir / "out.glb");
        o.emit = "files";
        gltflod::process(o);
        o.output = "out.glb";
        gltflod::MemoryOutput files;
        gltflod::processMemory(in, o, &files);
        CHECK(files.bytes == bytesOf(readBytes(dir / "out.glb")));
        REQUIRE(files.files.size() == 3);
        for (const gltflod::MemoryFile& f : files.files) {
            CAPTURE(f.name);
            REQUIRE(fs::exists(dir / f.name));
            CHECK(f.bytes == bytesOf(readBytes(dir / f.name)));
        }
    }
    SUBCASE("--emit files into .gltf: the level files, their .bin and the shared .bin") {
        gltflod::LodOptions o = optionsFor(input, dir / "out.gltf");
        o.emit = "files";
        gltflod::process(o);
        o.output = "out.gltf";
        gltflod::MemoryOutput files;
        gltflod::processMemory(in, o, &files);
        CHECK(files.bytes == bytesOf(readBytes(dir / "out.gltf")));
        std::set<std::string> names;
        for (const gltflod::MemoryFile& f : files.files) {
            CAPTURE(f.name);
            names.insert(f.name);
            REQUIRE(fs::exists(dir / f.name));
            CHECK(f.bytes == bytesOf(readBytes(dir / f.name)));
        }
        CHECK(names.count("out_shared.bin") == 1);
        CHECK(names.count("out_LOD2.bin") == 1);
    }
    SUBCASE("the default output name comes from the input's name") {
        gltflod::MemoryOutput named;
        CHECK(gltflod::processMemory(in, gltflod::LodOptions{}, &named).output == "uv_sphere.lod.glb");
        CHECK(named.bytes == out.bytes);
    }
    SUBCASE("a report file is refused: the memory run writes no file") {
        gltflod::LodOptions o = optionsFor("", "out.glb");
        o.report = dir / "report.json";
        CHECK(thrown([&] { gltflod::processMemory(in, o, &out); }).kind == int(gltflod::ErrorKind::Usage));
        CHECK(!fs::exists(dir / "report.json"));
    }
}

TEST_CASE("library: a .gltf in memory reads its .bin and image through the resolver") {
    if (!samplesPresent()) return;
    TempDir dir;
    Asset asset = twoMaterials(true);
    const std::string input = asset.writeTo(dir, "scene.gltf");
    fs::create_directories(dir.path / "out");
    gltflod::process(optionsFor(input, dir / "out/o.glb"));

    gltflod::MemoryOutput out;
    gltflod::LodReport report = gltflod::processMemory(asset.input("scene.gltf"), optionsFor("", "o.glb"), &out);
    CHECK(out.bytes == bytesOf(readBytes(dir / "out/o.glb")));  // the image embedded, as the file run does
    CHECK(out.files.empty());
    CHECK(asset.asked == std::vector<std::string>{"tex.png", "two_materials.bin"});
    CHECK(report.input_bytes == asset.main.size() + asset.files["two_materials.bin"].size() + kPng.size());

    SUBCASE("a .gltf output: JSON, .bin and the copied image") {
        gltflod::process(optionsFor(input, dir / "out/o.gltf"));
        gltflod::MemoryOutput gltf;
        gltflod::processMemory(asset.input("scene.gltf"), optionsFor("", "o.gltf"), &gltf);
        CHECK(gltf.bytes == bytesOf(readBytes(dir / "out/o.gltf")));
        std::map<std::string, std::vector<uint8_t>> files;
        for (const gltflod::MemoryFile& f : gltf.files) files[f.name] = f.bytes;
        CHECK(files == std::map<std::string, std::vector<uint8_t>>{{"o.bin", bytesOf(readBytes(dir / "out/o.bin"))},
                                                                   {"tex.png", bytesOf(kPng)}});
    }
    SUBCASE("--images keep leaves the image's uri as the input has it") {
        gltflod::LodOptions o = optionsFor("", "lods/o.gltf");
        o.images = "keep";
        gltflod::MemoryOutput gltf;
        gltflod::processMemory(asset.input("scene.gltf"), o, &gltf);
        Json j = Json::parse(std::string(gltf.bytes.begin(), gltf.bytes.end()));
        CHECK(j["images"][0]["uri"] == "tex.png");
        REQUIRE(gltf.files.size() == 1);
        CHECK(gltf.files[0].name == "o.bin");
    }
    SUBCASE("the resolver gets the uri percent-decoded and normalized") {
        Json j = Json::parse(asset.main);
        j["buffers"][0]["uri"] = "./sub/../two%5Fmaterials.bin";
        asset.main = j.dump();
        asset.asked.clear();
        gltflod::processMemory(asset.input("scene.gltf"), optionsFor("", "o.glb"), &out);
        CHECK(asset.asked == std::vector<std::string>{"tex.png", "two_materials.bin"});
    }
    SUBCASE("an image's bytes decide its type, as a file's do; one cut short is refused, named") {
        // The resolver's bytes (memory_images), not a file, are what repairImageTypes reads.
        Json j = Json::parse(asset.main);
        j["images"][0]["mimeType"] = "image/jpeg";
        asset.main = j.dump();
        gltflod::LodReport r = gltflod::processMemory(asset.input("scene.gltf"), optionsFor("", "o.glb"), &out);
        bool warned = false;
        for (const std::string& w : r.warnings)
            warned |= contains(w, "scene.gltf: images[0].mimeType: is \"image/jpeg\" but the image's bytes are image/png; set to image/png");
        CHECK(warned);
        REQUIRE(out.bytes.size() > 20);
        uint32_t json_length = uint32_t(out.bytes[12]) | uint32_t(out.bytes[13]) << 8 | uint32_t(out.bytes[14]) << 16 | uint32_t(out.bytes[15]) << 24;
        REQUIRE(out.bytes.size() >= 20 + size_t(json_length));
        Json glb = Json::parse(std::string(out.bytes.begin() + 20, out.bytes.begin() + 20 + json_length));
        CHECK(glb["images"][0]["mimeType"] == "image/png");
        asset.files["tex.png"] = kPng.substr(0, 33);
        gltflod::MemoryOutput kept;
        Thrown t = thrown([&] { gltflod::processMemory(asset.input("scene.gltf"), optionsFor("", "o.glb"), &kept); });
        CHECK(t.kind == int(gltflod::ErrorKind::Input));
        CHECK(t.what == "scene.gltf: images[0]: the PNG image tex.png (33 bytes) is cut short: it ends before its first IDAT chunk");
        CHECK(kept.bytes.empty());
    }
    SUBCASE("an image the resolver does not have is a warning, as a missing file is") {
        asset.files.erase("tex.png");
        gltflod::LodReport r = gltflod::processMemory(asset.input("scene.gltf"), optionsFor("", "o.glb"), &out);
        bool warned = false;
        for (const std::string& w : r.warnings) warned |= contains(w, "scene.gltf: images[0]: tex.png not found; reference kept");
        CHECK(warned);
    }
}

TEST_CASE("library: processMemory refuses what a file input would, naming the uri") {
    if (!samplesPresent()) return;
    Asset asset = twoMaterials(true);
    gltflod::MemoryOutput out;
    auto failure = [&](const gltflod::LodOptions& o) {
        out = gltflod::MemoryOutput{};
        out.bytes = {1, 2, 3};  // a failed run leaves the caller's output as it was
        Thrown t = thrown([&] { gltflod::processMemory(asset.input("scene.gltf"), o, &out); });
        if (t.kind) {
            CHECK(out.bytes == std::vector<uint8_t>{1, 2, 3});
            CHECK(out.files.empty());
        }
        return t;
    };
    const gltflod::LodOptions plain = optionsFor("", "o.glb");

    SUBCASE("the resolver fails") {
        asset.files.erase("two_materials.bin");
        Thrown t = failure(plain);
        CHECK(t.kind == int(gltflod::ErrorKind::Input));
        CHECK(t.what == "scene.gltf: buffers[0]: uri two_materials.bin: the resolver has no file two_materials.bin (no such asset)");
    }
    SUBCASE("no resolver") {
        gltflod::MemoryInput in = asset.input("scene.gltf");
        in.resolver = nullptr;
        Thrown t = thrown([&] { gltflod::processMemory(in, plain, &out); });
        CHECK(out.bytes.empty());
        CHECK(t.kind == int(gltflod::ErrorKind::Input));
        CHECK(contains(t.what, "buffers[0]: uri two_materials.bin: no resolver for external files"));
    }
    SUBCASE("the resolver gives more than the memory budget") {
        gltflod::LodOptions o = plain;
        o.max_memory = 2 << 20;  // the declared sizes fit (about 1 MB)
        REQUIRE(failure(o).kind == 0);  // as given, the run fits the budget
        asset.files["two_materials.bin"] += std::string(3 << 20, '\0');
        Thrown t = failure(o);
        CHECK(t.kind == int(gltflod::ErrorKind::Input));
        CHECK(contains(t.what, "scene.gltf: buffers[0]: uri two_materials.bin: the resolver gave 3279424 bytes"));
        CHECK(contains(t.what, "over the --max-memory budget"));
        asset.files["two_materials.bin"].resize(readBytes(sample("two_materials.bin")).size());
        asset.files["tex.png"] += std::string(3 << 20, '\0');
        t = failure(o);
        CHECK(t.kind == int(gltflod::ErrorKind::Input));
        CHECK(contains(t.what, "scene.gltf: images[0]: uri tex.png: the resolver gave"));
    }
    SUBCASE("the resolver gives less than byteLength") {
        asset.files["two_materials.bin"].resize(1000);
        Thrown t = failure(plain);
        CHECK(t.kind == int(gltflod::ErrorKind::Input));
        CHECK(t.what == "scene.gltf: buffers[0]: byteLength 133696 but uri two_materials.bin has only 1000 bytes");
    }
    SUBCASE("a uri out of the input's folder never reaches the resolver") {
        for (const char* uri : {"../two_materials.bin", "a/../../two_materials.bin", "/two_materials.bin"}) {
            CAPTURE(uri);
            Json j = Json::parse(asset.main);
            j["buffers"][0]["uri"] = uri;
            asset.main = j.dump();
            asset.asked.clear();
            Thrown t = failure(plain);
            CHECK(t.kind == int(gltflod::ErrorKind::Input));
            CHECK(t.what == "scene.gltf: buffers[0]: uri " + std::string(uri) + " is outside the input's folder (see --allow-external-uris)");
            CHECK(asset.asked.empty());
        }
        gltflod::LodOptions o = plain;
        o.allow_external_uris = true;
        asset.files["/two_materials.bin"] = asset.files["two_materials.bin"];
        CHECK(failure(o).kind == 0);
        CHECK(asset.asked == std::vector<std::string>{"tex.png", "/two_materials.bin"});
    }
}

namespace {

// two_materials with its mesh twice, each on a node of its own: two meshes to simplify.
Asset twoMeshes() {
    Asset a = twoMaterials(false);
    Json j = Json::parse(a.main);
    j["meshes"].push_back(j["meshes"][0]);
    j["meshes"][1]["name"] = "Second";
    j["nodes"].push_back({{"mesh", 1}, {"translation", {3, 0, 0}}});
    j["scenes"][0]["nodes"].push_back(j["nodes"].size() - 1);
    a.main = j.dump();
    return a;
}

}  // namespace

TEST_CASE("library: a cancelled run stops with ErrorKind::Cancelled and writes nothing") {
    if (!samplesPresent()) return;
    TempDir dir;
    Asset asset = twoMeshes();
    const std::string input = asset.writeTo(dir, "scene.gltf");
    std::atomic<bool> cancel{false};
    gltflod::LodOptions o = optionsFor(input, dir / "out.glb");
    o.report = dir / "report.json";
    o.cancel = &cancel;
    o.jobs = 1;  // one mesh after the other: the second starts after the first's progress call
    size_t calls = 0;
    REQUIRE(gltflod::process(o).meshes.size() == 2);  // not cancelled: both meshes, and the files
    REQUIRE(fs::exists(dir / "out.glb"));
    fs::remove(dir / "out.glb");
    fs::remove(dir / "report.json");
    const std::set<std::string> inputs = listDir(dir.path);

    SUBCASE("set before the run") {
        cancel = true;
        Thrown t = thrown([&] { gltflod::process(o); });
        CHECK(t.kind == int(gltflod::ErrorKind::Cancelled));
        CHECK(t.what == input + ": cancelled");
        gltflod::MemoryOutput out;
        gltflod::LodOptions m = optionsFor("", "out.glb");
        m.cancel = &cancel;
        t = thrown([&] { gltflod::processMemory(asset.input("scene.gltf"), m, &out); });
        CHECK(t.kind == int(gltflod::ErrorKind::Cancelled));
        CHECK(t.what == "scene.gltf: cancelled");
        CHECK(out.bytes.empty());
        CHECK(asset.asked.empty());  // stopped before reading
    }
    SUBCASE("set from the progress callback after the first mesh") {
        o.progress = [&](size_t, size_t) {
            ++calls;
            cancel = true;
        };
        Thrown t = thrown([&] { gltflod::process(o); });
        CHECK(t.kind == int(gltflod::ErrorKind::Cancelled));
        CHECK(t.what == input + ": cancelled");
        CHECK(calls == 1);  // the second mesh was not started
        cancel = false;
        calls = 0;
        gltflod::MemoryOutput out;
        gltflod::LodOptions m = optionsFor("", "out.glb");
        m.cancel = &cancel;
        m.jobs = 1;
        m.progress = o.progress;
        t = thrown([&] { gltflod::processMemory(asset.input("scene.gltf"), m, &out); });
        CHECK(t.kind == int(gltflod::ErrorKind::Cancelled));
        CHECK(calls == 1);
        CHECK(out.bytes.empty());
    }
    CHECK(listDir(dir.path) == inputs);  // no output, no report, no temporary file
}

TEST_CASE("library: a mesh's simplification gets the run's cancel flag") {
    if (!samplesPresent()) return;
    const std::string input = sample("uv_sphere.glb");
    gltflod::Document doc = gltflod::readDocument(input);
    std::atomic<bool> cancel{false};
    gltflod::LodOptions o;
    o.cancel = &cancel;
    o.jobs = 1;
    CHECK(!gltflod::processMesh(doc, 0, o, 1.0f).levels.empty());
    cancel = true;  // only the simplifier reads it in processMesh: it stops, and the mesh with it
    Thrown t = thrown([&] { gltflod::processMesh(doc, 0, o, 1.0f); });
    CHECK(t.kind == int(gltflod::ErrorKind::Cancelled));
    CHECK(t.what == input + ": cancelled");
}

TEST_CASE("library: SimplifyOptions::cancel stops the greedy run inside a simplification") {
    TestMesh g = bumpyGrid(100, 100, 3);  // 20,000 triangles: more than 4,096 collapses to the target
    const uint32_t target = 200;
    auto run = [&](const std::atomic<bool>* cancel, gltflod::SimplifyStats* stats) {
        gltflod::SimplifyOptions o;
        o.cancel = cancel;
        return gltflod::simplifyChain(g.indices.data(), g.indices.size(), g.positions.data(), g.vertexCount(), 12, &target, 1, o, stats);
    };
    std::atomic<bool> cancel{false};
    gltflod::SimplifyStats plain, stopped;
    std::vector<gltflod::LodLevel> levels = run(&cancel, &plain);
    CHECK(plain.stop == gltflod::SimplifyStop::kReached);
    CHECK(plain.collapses > 4096);
    REQUIRE(levels.size() == 1);
    CHECK(levels[0].triangle_count <= target);
    cancel = true;
    levels = run(&cancel, &stopped);
    CHECK(stopped.stop == gltflod::SimplifyStop::kCancelled);
    CHECK(stopped.collapses == 0);  // read before the first collapse
    REQUIRE(levels.size() == 1);
    CHECK(levels[0].triangle_count == g.triangleCount());
}

TEST_CASE("library: the cancel flag reaches compression (--draco, --meshopt) and the write") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string input = twoMeshes().writeTo(dir, "scene.gltf");
    const std::set<std::string> inputs = listDir(dir.path);
    for (const char* codec : {"draco", "meshopt"}) {
        CAPTURE(codec);
        std::atomic<bool> cancel{false};
        gltflod::LodOptions o = optionsFor(input, dir / "out.glb");
        o.draco = std::string(codec) == "draco";
        o.meshopt = !o.draco;
        o.report = dir / "report.json";
        o.cancel = &cancel;
        o.jobs = 1;
        // Set once simplification is over (the progress callback's last call): the run stops
        // with Cancelled and writes nothing.
        size_t calls = 0;
        o.progress = [&](size_t done, size_t total) {
            ++calls;
            if (done == total) cancel = true;
        };
        Thrown t = thrown([&] { gltflod::process(o); });
        CHECK(t.kind == int(gltflod::ErrorKind::Cancelled));
        CHECK(t.what == input + ": cancelled");
        CHECK(calls == 2);  // both meshes were simplified
        CHECK(listDir(dir.path) == inputs);  // no output, no report, no temporary file

        // compressDocument itself reads the flag: set, it stops before the first primitive is
        // encoded (no Draco payload, no meshopt view).
        gltflod::Document doc = gltflod::readDocument(input);
        const size_t views = doc.new_views.size();
        std::vector<std::string> warnings;
        cancel = true;
        t = thrown([&] { gltflod::compressDocument(doc, {{0}, {1}}, o, warnings); });
        CHECK(t.kind == int(gltflod::ErrorKind::Cancelled));
        CHECK(t.what == input + ": cancelled");
        CHECK(doc.new_views.size() == views);
        // And each long step on its own (each on the document as read), per primitive or accessor.
        gltflod::CompressStats none;
        if (o.draco) {
            gltflod::Document d = gltflod::readDocument(input);
            CHECK(thrown([&] { gltflod::dracoPass(d, {{0}, {1}}, o, warnings, none); }).kind == int(gltflod::ErrorKind::Cancelled));
            CHECK(d.new_views.size() == views);
            CHECK(none.draco_primitives == 0);
        } else {
            gltflod::Document d = gltflod::readDocument(input), e = gltflod::readDocument(input);
            CHECK(thrown([&] { gltflod::reorderForMeshopt(d, &cancel); }).kind == int(gltflod::ErrorKind::Cancelled));
            CHECK(thrown([&] { gltflod::repack(e, true, false, &cancel); }).kind == int(gltflod::ErrorKind::Cancelled));
        }
        // Not cancelled, the same call compresses both meshes.
        cancel = false;
        gltflod::Document again = gltflod::readDocument(input);
        gltflod::CompressStats stats = gltflod::compressDocument(again, {{0}, {1}}, o, warnings);
        CHECK((o.draco ? stats.draco_primitives : stats.meshopt_views) > 0);
    }
}
