// What a run leaves on disk: --print-outputs names exactly the files the run then writes (every
// --images and --emit mode), a failed run removes the stale files at its output paths (never one
// it reads), and the temporary files a killed run left are removed by the next write.
#include "e2e.h"
#include "gltf_oracle.h"
#include "lod.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <map>
#include <set>
#include <sstream>
#include <string>

#include <sys/wait.h>
#include <unistd.h>

using namespace e2e;

namespace {

// A PID no process has: a child that has exited and been waited for.
pid_t deadPid() {
    pid_t pid = fork();
    REQUIRE(pid >= 0);
    if (pid == 0) _exit(0);
    int status = 0;
    REQUIRE(waitpid(pid, &status, 0) == pid);
    return pid;
}

}  // namespace

TEST_CASE("outputs: a write removes the temporary files a killed run left, not a live process's") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string out = dir / "out.gltf", report = dir / "report.json";
    const std::string dead = std::to_string(deadPid()), live = std::to_string(getpid());
    // As a SIGKILL leaves them: one for each kind of file the run writes through a temporary file.
    std::set<std::string> stale, kept;
    for (const std::string& file : {out, dir / "out.bin", report, out + ".d"}) {
        stale.insert(file + ".tmp-" + dead + "-AbC123");
        kept.insert(file + ".tmp-" + live + "-XyZ789");  // a write in progress, as far as anyone can tell
    }
    kept.insert(out + ".tmp-AbC123");             // not a name with a PID: not ours to judge
    kept.insert(dir / "other.glb.tmp-" + dead + "-AbC123");  // another file's
    for (const std::string& f : stale) writeBytes(f, "partial");
    for (const std::string& f : kept) writeBytes(f, "partial");
    Run r = runCli("-q " + quote(sample("two_materials.gltf")) + " -o " + quote(out) + " -MD --report " + quote(report));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    for (const std::string& f : stale) CHECK_MESSAGE(!fs::exists(f), f);
    for (const std::string& f : kept) CHECK_MESSAGE(fs::exists(f), f);
    // And the run's own temporary files are gone: only the outputs and the files above are left.
    std::set<std::string> expected = {"out.gltf", "out.bin", "report.json", "out.gltf.d"};
    for (const std::string& f : kept) expected.insert(fs::path(f).filename().string());
    CHECK(listDir(dir.path) == expected);
}

namespace {

// dir/<folder>/<name>.gltf: two_materials with its mesh on two nodes' meshes, a PNG and a KTX2
// texture (the KTX2 named by a texture's core source: embed cannot embed it and copies it).
// `second_levels`: the second mesh's extras hint asks for that many levels (0: no hint).
std::string texturedInput(const TempDir& dir, const std::string& folder, const std::string& name, int second_levels = 0) {
    fs::create_directories(dir.path / folder);
    Json j = Json::parse(readBytes(sample("two_materials.gltf")));
    j["images"] = Json::array({{{"uri", "tex.png"}}, {{"uri", "tex.ktx2"}}});
    j["textures"] = Json::array({{{"source", 0}}, {{"source", 1}}});
    j["meshes"].push_back(j["meshes"][0]);
    j["meshes"][1]["name"] = "Second";
    if (second_levels) j["meshes"][1]["extras"]["gltf-lod"]["levels"] = second_levels;
    j["nodes"].push_back({{"mesh", 1}, {"translation", {3, 0, 0}}});
    j["scenes"][0]["nodes"].push_back(j["nodes"].size() - 1);
    writeBytes(dir / (folder + "/" + name + ".gltf"), j.dump());
    fs::copy_file(sample("two_materials.bin"), dir / (folder + "/two_materials.bin"), fs::copy_options::overwrite_existing);
    writeBytes(dir / (folder + "/tex.png"), kPng);
    writeBytes(dir / (folder + "/tex.ktx2"), std::string("\xABKTX 20\xBB\r\n\x1A\n", 12));
    return dir / (folder + "/" + name + ".gltf");
}

}  // namespace

TEST_CASE("outputs: --print-outputs names exactly the files the run writes, for every --images and --emit mode") {
    if (!samplesPresent()) return;
    TempDir dir;
    // The second mesh asks for 4 levels by a hint, the run for 2: four level files.
    const std::string input = texturedInput(dir, "in", "scene", 4);
    const std::string out = dir / "out";
    for (const char* format : {"glb", "gltf"})
        for (const char* images : {"embed", "copy", "keep"})
            for (const char* emit : {"msft_lod", "nodes", "files"}) {
                const std::string args = quote(input) + " -o " + quote(out + "/o." + format) + " --images " + images + " --emit " + emit +
                                         " --levels 2 -MD --report " + quote(out + "/r.json");
                CAPTURE(args);
                fs::remove_all(out);
                fs::create_directories(out);
                Run printed = runCli(args + " --print-outputs");
                REQUIRE_MESSAGE(printed.code == 0, printed.out);
                Run r = runCli("-q " + args);
                REQUIRE_MESSAGE(r.code == 0, r.out);
                CHECK(lineSet(printed.out) == filesUnder(out));
                if (std::string(emit) == "files") CHECK(filesUnder(out).count(out + "/o_LOD4." + format) == 1);
                if (std::string(images) == "embed") CHECK(filesUnder(out).count(out + "/tex.ktx2") == 1);  // not embeddable
            }
    // More levels asked than the chains reach (a 12-triangle mesh): the files are still the ones
    // named, the coarsest level repeated.
    fs::remove_all(out);
    fs::create_directories(out);
    const std::string args = quote(sample("uv_sphere.glb")) + " -o " + quote(out + "/s.glb") + " --emit files --levels 12";
    Run printed = runCli(args + " --print-outputs");
    REQUIRE_MESSAGE(printed.code == 0, printed.out);
    Run r = runCli(args);
    REQUIRE_MESSAGE(r.code == 0, r.out);
    CHECK(r.out.find("of 12 levels") != std::string::npos);  // the chain is shorter than asked
    CHECK(lineSet(printed.out) == filesUnder(out));
    CHECK(filesUnder(out).count(out + "/s_LOD12.glb") == 1);
    // A batch into one folder: both inputs' files (their images are the same files, so the
    // copies may share one path).
    fs::remove_all(out);
    const std::string other = texturedInput(dir, "in", "other");
    const std::string batch = quote(input) + " " + quote(other) + " --out-dir " + quote(out) + " --format gltf --emit files -MD";
    printed = runCli(batch + " --print-outputs");
    REQUIRE_MESSAGE(printed.code == 0, printed.out);
    r = runCli("-q " + batch);
    REQUIRE_MESSAGE(r.code == 0, r.out);
    CHECK(lineSet(printed.out) == filesUnder(out));
}

TEST_CASE("outputs: a failed run removes the stale files at its output paths, never a file it reads") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string input = texturedInput(dir, "in", "scene");
    const std::string out = dir / "out";
    fs::create_directories(out);
    const std::string args = quote(input) + " -o " + quote(out + "/o.gltf") + " --images copy --emit files --levels 2 -MD --report " +
                             quote(out + "/r.json");
    Run ok = runCli("-q " + args);
    REQUIRE_MESSAGE(ok.code == 0, ok.out);
    const std::set<std::string> written = filesUnder(out);
    REQUIRE(written.count(out + "/o.bin") == 1);
    REQUIRE(written.count(out + "/tex.png") == 1);
    REQUIRE(written.count(out + "/o_LOD2.bin") == 1);
    REQUIRE(written.count(out + "/o_shared.bin") == 1);
    writeBytes(out + "/unrelated.txt", "mine");
    const std::set<std::string> inputs = filesUnder(dir.path / "in");
    std::string bin = readBytes(dir / "in/two_materials.bin");
    // The next run fails on bad input (its .bin is cut short): everything the first one wrote at
    // these paths goes (output, .bin, level files and theirs, copied images, report, depfile).
    writeBytes(dir / "in/two_materials.bin", bin.substr(0, 1000));
    Run bad = runCli("-q " + args);
    CHECK(bad.code == 2);
    CHECK(filesUnder(out) == std::set<std::string>{out + "/unrelated.txt"});
    CHECK(filesUnder(dir.path / "in") == inputs);  // nothing it reads is removed
    writeBytes(dir / "in/two_materials.bin", bin);

    SUBCASE("an output path that is an input is not removed") {
        // The output in the input's folder: no copies, and the .bin path is the input's own
        // buffer's name (o.gltf -> two_materials.bin is not it; name the output so that it is).
        const std::string same = quote(input) + " -o " + quote(dir / "in/two_materials.gltf");
        Run r = runCli("-q " + same);
        CHECK(r.code == 1);  // refused before anything is written: the .bin would be the input's
        CHECK(filesUnder(dir.path / "in") == inputs);
    }
    SUBCASE("a batch: a copied image another input wrote stays") {
        // other.gltf beside scene.gltf, the same images, a .bin of its own.
        Json j = Json::parse(readBytes(input));
        j["buffers"][0]["uri"] = "other.bin";
        writeBytes(dir / "in/other.gltf", j.dump());
        writeBytes(dir / "in/other.bin", bin);
        const std::string batch = quote(input) + " " + quote(dir / "in/other.gltf") + " --out-dir " + quote(out) + " --format gltf";
        Run both = runCli("-q " + batch);
        REQUIRE_MESSAGE(both.code == 0, both.out);
        REQUIRE(filesUnder(out).count(out + "/other.bin") == 1);
        writeBytes(dir / "in/other.bin", bin.substr(0, 1000));
        Run one = runCli("-q " + batch);
        CHECK(one.code == 2);
        const std::set<std::string> left = filesUnder(out);
        CHECK(left.count(out + "/scene.gltf") == 1);
        CHECK(left.count(out + "/scene.bin") == 1);
        CHECK(left.count(out + "/tex.png") == 1);  // scene's copy, which other's would have been too
        CHECK(left.count(out + "/tex.ktx2") == 1);
        CHECK(left.count(out + "/other.gltf") == 0);
        CHECK(left.count(out + "/other.bin") == 0);
    }
}

// --emit files into .gltf: the bytes that two or more of the files use are in one <stem>_shared.bin
// that each of them refers to; what only one file uses is in its own .bin. Compared with the same
// run into .glb (which cannot share: each file embeds all it uses), each file is the same scene
// with the same data, and fewer bytes are written.
TEST_CASE("outputs: --emit files into .gltf writes the bytes several files use once, in <stem>_shared.bin" *
          doctest::test_suite("corpus")) {
    // Animations and skins in every file; CesiumMan's texture is in a bufferView (a .glb input).
    const char* const models[] = {"gltf/Fox/glTF/Fox.gltf", "gltf/CesiumMan/glTF-Binary/CesiumMan.glb",
                                  "gltf/CesiumMilkTruck/glTF/CesiumMilkTruck.gltf"};
    TempDir tmp;
    std::vector<std::vector<std::string>> sets;
    int n = 0;
    for (const char* m : models) {
        const std::string model = kModels + "/" + m;
        if (!corpusPresent(model)) continue;
        for (const char* extra : {"", " --share-vertices"}) {
            INFO(model << std::string(extra));
            const fs::path dir = tmp.path / std::to_string(n++);
            fs::create_directories(dir / "glb");
            const std::string out = dir / "o.gltf", ref = dir / "glb/o.glb";
            for (const std::string& o : {out, ref}) {
                Run r = runCli("-q " + quote(model) + " --levels 4 --emit files" + extra + " -o " + quote(o));
                REQUIRE_MESSAGE(r.code == 0, r.out);
            }
            const fs::path shared = dir / "o_shared.bin";
            REQUIRE(fs::exists(shared));
            const uint64_t shared_size = fs::file_size(shared);
            CHECK(shared_size > 0);
            std::map<std::string, std::set<size_t>> own;        // the bytes of a view in a file's own .bin -> the files
            std::map<uint64_t, std::set<size_t>> shared_users;  // a view's offset in the shared .bin -> the files
            uint64_t alone = 0, written = shared_size;          // the views' bytes each file holds alone; the .bin files'
            std::vector<std::string> set = {model};
            for (size_t k = 0; k <= 4; ++k) {
                const std::string path = levelFilePath(out, k), own_bin = fs::path(path).stem().string() + ".bin";
                INFO(path);
                set.push_back(path);
                Gltf g(path), r(levelFilePath(ref, k));
                // Every file shows the animations: every one refers to the shared .bin.
                int64_t shared_index = -1;
                for (size_t b = 0; b < g.arr("buffers").size(); ++b) {
                    const Json& buffer = g.doc["buffers"][b];
                    REQUIRE(buffer.contains("uri"));
                    if (buffer["uri"] == "o_shared.bin") {
                        shared_index = int64_t(b);
                        CHECK(buffer["byteLength"] == shared_size);
                    } else {
                        CHECK(buffer["uri"] == own_bin);
                    }
                }
                CHECK(shared_index >= 0);
                for (size_t v = 0; v < g.arr("bufferViews").size(); ++v) {
                    const Json& view = g.doc["bufferViews"][v];
                    const uint64_t offset = view.value("byteOffset", uint64_t(0));
                    CHECK(offset % 4 == 0);
                    const std::string bytes = g.viewBytes(v);
                    alone += (bytes.size() + 3) & ~size_t(3);
                    if (view["buffer"] == shared_index) shared_users[offset].insert(k);
                    else own[bytes].insert(k);
                }
                // The same scene as the .glb run's file: the same JSON but where the bytes are,
                // the same accessor data and images.
                for (const char* key : {"nodes", "meshes", "materials", "skins", "animations", "accessors", "textures"})
                    CHECK_MESSAGE(g.doc.value(key, Json()) == r.doc.value(key, Json()), key);
                REQUIRE(g.arr("accessors").size() == r.arr("accessors").size());
                for (size_t a = 0; a < g.arr("accessors").size(); ++a) CHECK_MESSAGE(g.accessor(a).bytes == r.accessor(a).bytes, "accessor " << a);
                REQUIRE(g.arr("images").size() == r.arr("images").size());
                for (size_t i = 0; i < g.arr("images").size(); ++i) CHECK(g.imageBytes(i) == r.imageBytes(i));
                REQUIRE(fs::exists(dir / own_bin));  // --print-outputs names it, even when all its data is shared
                written += fs::file_size(dir / own_bin);
            }
            // The shared .bin holds only what two files or more use, and no two files' own .bin hold
            // the same view's bytes.
            for (const auto& u : shared_users) CHECK_MESSAGE(u.second.size() >= 2, "the shared range at " << u.first);
            for (const auto& o : own) CHECK_MESSAGE(o.second.size() == 1, o.first.size() << " bytes in the own .bin of several files");
            CHECK(written < alone);
            MESSAGE(model << std::string(extra) << ": .bin bytes " << alone << " alone, " << written << " shared");
            sets.push_back(set);
        }
    }
    checkValidLikeInput(sets);
}

namespace {

// The Error process() throws; kind 0 when it throws none.
struct Thrown {
    int kind = 0;
    std::string what;
};
Thrown processError(const gltflod::LodOptions& o) {
    try {
        gltflod::process(o);
    } catch (const gltflod::Error& e) {
        return {int(e.kind), e.what()};
    }
    return {};
}

}  // namespace

TEST_CASE("outputs: --emit files into .gltf: a failed write removes the shared .bin with the level files") {
    if (!samplesPresent()) return;
    TempDir dir;
    // A missing image is a warning in every file: with --warnings-as-errors the first level file
    // fails, after the shared .bin was written.
    fs::create_directories(dir.path / "in");
    fs::create_directories(dir.path / "out");
    Json j = Json::parse(readBytes(sample("two_materials.gltf")));
    j["images"] = Json::array({{{"uri", "missing.png"}}});
    j["textures"] = Json::array({{{"source", 0}}});
    writeBytes(dir / "in/scene.gltf", j.dump());
    fs::copy_file(sample("two_materials.bin"), dir / "in/two_materials.bin");
    gltflod::LodOptions o;
    o.input = dir / "in/scene.gltf";
    o.output = dir / "out/o.gltf";
    o.emit = "files";
    o.levels = 2;
    o.warnings_as_errors = true;
    CHECK(processError(o).kind == int(gltflod::ErrorKind::Warnings));
    CHECK(filesUnder(dir.path / "out").empty());
    o.warnings_as_errors = false;
    gltflod::process(o);
    CHECK(filesUnder(dir.path / "out").count(dir / "out/o_shared.bin") == 1);
}

// A write that fails after some files are in place (the run's short-chain warning with
// --warnings-as-errors fails the output, written last, after every level file) removes everything
// the run wrote: the shared .bin, the level files and their .bin, the copied images; and only that.
TEST_CASE("outputs: --emit files into .gltf: a write that fails midway removes every file the run wrote, and only those") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string input = texturedInput(dir, "in", "scene");
    const fs::path out = dir.path / "out";
    fs::create_directories(out);
    writeBytes(out / "unrelated.txt", "mine");
    writeBytes(out / "o_LOD13.gltf", "not this run's");  // a path the run does not write
    gltflod::LodOptions o;
    o.input = input;
    o.output = (out / "o.gltf").string();
    o.emit = "files";
    o.levels = 12;  // the chains reach 9: a warning
    o.warnings_as_errors = true;
    const Thrown failed = processError(o);
    CHECK(failed.kind == int(gltflod::ErrorKind::Warnings));
    CHECK(failed.what.find("o.gltf: not written") != std::string::npos);
    CHECK(filesUnder(out) == std::set<std::string>{(out / "unrelated.txt").string(), (out / "o_LOD13.gltf").string()});
    // What the same run writes when it succeeds: the files above are among them.
    o.warnings_as_errors = false;
    gltflod::process(o);
    const std::set<std::string> written = filesUnder(out);
    for (const char* f : {"o_LOD12.gltf", "o_LOD12.bin", "o_LOD1.bin", "o_shared.bin", "tex.png", "tex.ktx2"})
        CHECK_MESSAGE(written.count((out / f).string()) == 1, std::string(f));

    // A batch: b fails after a wrote the images b copies too; a's copies stay (the level files copy
    // no image: only the output's all-or-nothing write does).
    const std::string b = texturedInput(dir, "in", "b", 12);
    fs::remove_all(out);
    Run r = runCli("-q --jobs 1 --warnings-as-errors --emit files --format gltf --out-dir " + quote(out.string()) + " " + quote(input) + " " +
                   quote(b));
    CHECK(r.code == 5);
    const std::set<std::string> left = filesUnder(out);
    for (const char* f : {"scene.gltf", "scene_LOD3.gltf", "scene_shared.bin", "tex.png", "tex.ktx2"})
        CHECK_MESSAGE(left.count((out / f).string()) == 1, std::string(f));
    for (const std::string& f : left) CHECK_MESSAGE(fs::path(f).filename().string().rfind("b", 0) != 0, f);
}

// sharedBuffer: equal bytes in two files or more, once, wherever they were; bytes are compared
// (not hashes), one file's repeats are not shared, and each range starts 4-aligned.
TEST_CASE("outputs: the shared buffer holds each range two files use once, found by its bytes") {
    using gltflod::SourceRange;
    const std::string a = "AAAAaaaa", b = "BBBBbbbb", c = "CCCCcccc", d = "DDDDdd", e = "DDDDde";
    const std::string bytes = a + b + a + c + d + "xx" + d + "xx" + e + "xx";  // offsets 0 8 16 24 32 40 48
    const std::vector<std::vector<uint8_t>> buffers = {std::vector<uint8_t>(bytes.begin(), bytes.end())};
    const std::vector<std::vector<SourceRange>> files = {
        {{0, 0, 8}, {0, 8, 8}, {0, 32, 6}},    // a, b, d
        {{0, 16, 8}, {0, 24, 8}, {0, 40, 6}},  // a again (other bytes, the same), c, d again
        {{0, 24, 8}, {0, 48, 6}},              // c, e (d's length, one byte differs)
        {{0, 8, 8}, {0, 8, 8}},                // b twice in one file
    };
    const gltflod::SharedBuffer s = gltflod::sharedBuffer(files, buffers);
    // a, b (files 0 and 3), c and d, in the order met, each 4-aligned: 8 + 8 + 6 + 2 + 8.
    CHECK(std::string(s.data.begin(), s.data.end()) == a + b + d + std::string(2, '\0') + c);
    auto find = [&](const std::string& x) { return gltflod::findShared(s, reinterpret_cast<const uint8_t*>(x.data()), x.size()); };
    CHECK(find(a) == 0);
    CHECK(find(b) == 8);
    CHECK(find(d) == 16);
    CHECK(find(c) == 24);
    CHECK(find(e) == -1);
    CHECK(find("AAAA") == -1);
    CHECK(gltflod::sharedBuffer({files[3]}, buffers).data.empty());  // one file's repeats stay its own
}
