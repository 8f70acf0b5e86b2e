// Dependency output: the Make escaping (exact strings), and the depfiles the CLI writes as the two
// real consumers read them: Ninja (`deps = gcc`, then `ninja -t deps` and rebuild decisions: a
// missing image keeps the asset dirty until it exists, a touched dependency re-runs it) and
// GNU make (`make -p`, whose database lists every phony -MP rule as a target of its own). Paths
// with spaces, '#', '$', a backslash before a space, non-ASCII and percent-encoded URIs; a missing
// image; the lifetime (written on success only, a stale one removed, CR/LF refused before any
// output is written); --print-deps in both formats.
#include "e2e.h"

#include "gltflod.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

using namespace e2e;

namespace {

// A tool on PATH: otherwise a MESSAGE, or a failure under GLTFLOD_REQUIRE_VALIDATOR (CI).
bool haveTool(const char* name) {
    Run r = runShell(std::string("command -v ") + name);
    if (r.code == 0) return true;
    if (getenv("GLTFLOD_REQUIRE_VALIDATOR")) FAIL_CHECK(name << " is required but not on PATH");
    else MESSAGE("skipping the " << name << " checks: " << name << " is not on PATH");
    return false;
}

std::vector<std::string> lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) out.push_back(line);
    return out;
}

// A .gltf (two_materials.gltf's meshes) whose buffer and images have the names a depfile must
// escape, in folder `dir`; returns the dependencies relative to `dir`, in depfile order.
std::vector<std::string> makeTrickyScene(const TempDir& dir) {
    Json j = Json::parse(readBytes(sample("two_materials.gltf")));
    fs::create_directories(dir.path / "data files");
    fs::create_directories(dir.path / "tex");
    fs::copy_file(sample("two_materials.bin"), dir.path / "data files" / "m\xc3\xbcsh $1#.bin");
    j["buffers"][0]["uri"] = "data%20files/m%C3%BCsh%20$1%23.bin";
    writeBytes(dir.path / "tex" / "a b.png", "not decoded");
    writeBytes(dir.path / "back\\ slash.png", "not decoded");
    j["images"] = Json::array({Json{{"uri", "tex/a%20b.png"}}, Json{{"uri", "missing%20image.png"}},
                               Json{{"uri", "back%5C%20slash.png"}}, Json{{"uri", "data:image/png;base64,AAAA"}},
                               Json{{"uri", "tex/a b.png"}}});
    writeBytes(dir.path / "my scene#1.gltf", j.dump());
    return {"my scene#1.gltf", "data files/m\xc3\xbcsh $1#.bin", "tex/a b.png", "missing image.png", "back\\ slash.png"};
}

std::string ninjaEscape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '$' || c == ' ' || c == ':') out += '$';
        out += c;
    }
    return out;
}

}  // namespace

TEST_CASE("depfile: Make escaping as clang does it") {
    CHECK(gltflod::makeEscape("plain/path-1_x.glb") == "plain/path-1_x.glb");
    CHECK(gltflod::makeEscape("a b") == "a\\ b");
    CHECK(gltflod::makeEscape("a\tb") == "a\\\tb");
    CHECK(gltflod::makeEscape("a\\ b") == "a\\\\\\ b");      // backslash before a space doubled, then escaped
    CHECK(gltflod::makeEscape("a\\\\ b") == "a\\\\\\\\\\ b");  // two become four, plus one
    CHECK(gltflod::makeEscape("a\\b") == "a\\b");            // not before a space: as is
    CHECK(gltflod::makeEscape("x#1") == "x\\#1");
    CHECK(gltflod::makeEscape("$(shell_rm)") == "$$(shell_rm)");
    CHECK(gltflod::makeEscape("C:/a%20b,c(1)&'\"=~!@[].bin") == "C:/a%20b,c(1)&'\"=~!@[].bin");
    CHECK(gltflod::makeEscape("m\xc3\xbcsh.bin") == "m\xc3\xbcsh.bin");
    for (const char* bad : {"a\nb", "a\rb"}) {
        try {
            gltflod::makeEscape(bad);
            FAIL("no error for a line break");
        } catch (const gltflod::Error& e) {
            CHECK(e.kind == gltflod::ErrorKind::Input);
            CHECK(std::string(e.what()).find("depfile") != std::string::npos);
        }
    }
    CHECK_THROWS_AS(gltflod::makeEscape(std::string("a\0b", 3)), gltflod::Error);

    CHECK(gltflod::depfileText("out.glb", {"in.gltf", "in.bin", "t x.png"}, false) ==
          "out.glb: \\\n  in.gltf \\\n  in.bin \\\n  t\\ x.png\n");
    CHECK(gltflod::depfileText("o$.glb", {"in.gltf", "in.bin"}, true) == "o$$.glb: \\\n  in.gltf \\\n  in.bin\nin.bin:\n");
    CHECK(gltflod::dependencyListText({"b", "a b", "b", "#"}) == "#\na b\nb\n");
}

TEST_CASE("depfile: the files a run reads, percent-decoded, a missing image included") {
    TempDir dir;
    std::vector<std::string> rel = makeTrickyScene(dir);
    std::vector<std::string> expected;
    for (const std::string& r : rel) expected.push_back(dir / r);
    CHECK(gltflod::listDependencies(dir / "my scene#1.gltf") == expected);
    expected.push_back(dir / "lod.json");
    CHECK(gltflod::listDependencies(dir / "my scene#1.gltf", dir / "lod.json") == expected);
    // A GLB: its JSON chunk; no buffer file.
    CHECK(gltflod::listDependencies(sample("uv_sphere.glb")) == std::vector<std::string>{sample("uv_sphere.glb")});
    CHECK_THROWS_AS(gltflod::listDependencies(dir / "absent.gltf"), gltflod::Error);

    // process() reports the same list; the missing image stays a warning.
    gltflod::LodOptions o;
    o.input = dir / "my scene#1.gltf";
    o.output = dir / "out.glb";
    gltflod::LodReport report = gltflod::process(o);
    expected.pop_back();
    CHECK(report.dependencies == expected);
    bool warned = false;
    for (const std::string& w : report.warnings) warned |= w.find("missing image.png not found") != std::string::npos;
    CHECK(warned);
}

TEST_CASE("depfile: Ninja reads the depfile back (ninja -t deps) and rebuilds on the right files") {
    if (!samplesPresent() || !haveTool("ninja")) return;
    TempDir dir;
    std::vector<std::string> deps = makeTrickyScene(dir);
    const std::string out = "out dir/lod $1#.glb";
    fs::create_directories(dir.path / "out dir");
    writeBytes(dir.path / "run.sh", quote(GLTFLOD_CLI_PATH) + " -q " + quote(deps[0]) + " -o " + quote(out) + " -MD\n");
    writeBytes(dir.path / "build.ninja", "rule lod\n  command = sh run.sh\n  depfile = $out.d\n  deps = gcc\nbuild " +
                                             ninjaEscape(out) + ": lod\n");
    const std::string ninja = "cd " + quote(dir.path.string()) + " && ninja";
    Run first = runShell(ninja);
    REQUIRE_MESSAGE(first.code == 0, first.out);
    Run recorded = runShell(ninja + " -t deps");
    std::vector<std::string> got;
    std::string header;
    for (const std::string& l : lines(recorded.out)) {
        if (l.compare(0, 4, "    ") == 0) got.push_back(l.substr(4));
        else if (!l.empty()) header = l;
    }
    CHECK_MESSAGE(header.compare(0, out.size() + 1, out + ":") == 0, recorded.out);
    CHECK_MESSAGE(header.find("VALID") != std::string::npos, recorded.out);
    CHECK_MESSAGE(got == deps, recorded.out);

    // While the image is missing the asset is out of date on every build: Ninja (like make with
    // -MP) takes a missing dependency as dirty. Creating it triggers one more run, then none.
    Run missing = runShell(ninja + " -d explain");
    CHECK_MESSAGE(missing.out.find(deps[3] + " is dirty") != std::string::npos, missing.out);
    writeBytes(dir.path / deps[3], "now it exists");
    CHECK(runShell(ninja).out.find("no work to do") == std::string::npos);
    CHECK(runShell(ninja).out.find("no work to do") != std::string::npos);
    for (const std::string& touched : {deps[1], deps[2], deps[4], deps[0]}) {
        runShell("sleep 0.01; touch " + quote(dir / touched));
        Run again = runShell(ninja + " -d explain");
        CHECK_MESSAGE(again.out.find("no work to do") == std::string::npos, touched << ": " << again.out);
        CHECK(runShell(ninja).out.find("no work to do") != std::string::npos);
    }
    writeBytes(dir.path / "unrelated.png", "x");
    CHECK(runShell(ninja).out.find("no work to do") != std::string::npos);
}

TEST_CASE("depfile: GNU make reads the depfile back (make -p)") {
    if (!samplesPresent() || !haveTool("make")) return;
    TempDir dir;
    std::vector<std::string> deps = makeTrickyScene(dir);
    const std::string out = "lod $1#.glb";
    Run r = runShell("cd " + quote(dir.path.string()) + " && " + quote(GLTFLOD_CLI_PATH) + " -q " + quote(deps[0]) + " -o " +
                     quote(out) + " -MF deps.d -MP");
    REQUIRE_MESSAGE(r.code == 0, r.out);
    writeBytes(dir.path / "Makefile", "include deps.d\n");
    Run db = runShell("cd " + quote(dir.path.string()) + " && make -p -q -f Makefile 2>&1");
    // make -p prints each file it knows as "name:" (unescaped); the phony rules make every
    // dependency but the input a target of its own, and the output's rule lists them all.
    std::vector<std::string> all = lines(db.out);
    auto has = [&](const std::string& line) { return std::find(all.begin(), all.end(), line) != all.end(); };
    std::string joined;
    for (const std::string& d : deps) joined += " " + d;
    CHECK_MESSAGE(has(out + ":" + joined), db.out.substr(0, 2000));
    for (size_t i = 1; i < deps.size(); ++i) CHECK_MESSAGE(has(deps[i] + ":"), deps[i]);
}

TEST_CASE("depfile: lifetime, CR/LF refused, --print-deps") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string in = sample("two_materials.gltf");
    const std::string d = dir / "out.glb.d";

    // -MD: OUTPUT.d, the output as the target, the input and its .bin.
    Run ok = runCli("-q " + quote(in) + " -o " + quote(dir / "out.glb") + " -MD");
    REQUIRE(ok.code == 0);
    CHECK(readBytes(d) == gltflod::depfileText(dir / "out.glb", {in, sample("two_materials.bin")}, false));
    // --print-deps prints what the run wrote, without processing.
    Run printed = runCli(quote(in) + " -o " + quote(dir / "out.glb") + " --print-deps");
    CHECK(printed.code == 0);
    CHECK(printed.out == readBytes(d));
    CHECK(runCli("-M " + quote(in) + " -o " + quote(dir / "other.glb")).out ==
          gltflod::depfileText(dir / "other.glb", {in, sample("two_materials.bin")}, false));
    Run list = runCli(quote(in) + " --print-deps=list");
    CHECK(list.out == sample("two_materials.bin") + "\n" + in + "\n");
    CHECK(!fs::exists(sample("two_materials.lod.glb")));
    CHECK(!fs::exists(sample("two_materials.lod.gltf")));
    // -MT and -MP.
    REQUIRE(runCli("-q " + quote(in) + " -o " + quote(dir / "out.glb") + " --depfile " + quote(dir / "x.d") +
                   " -MT 'my target' --depfile-phony")
                .code == 0);
    CHECK(readBytes(dir / "x.d") == gltflod::depfileText("my target", {in, sample("two_materials.bin")}, true));

    // A failed run leaves no depfile: the stale one is removed.
    writeBytes(dir / "bad.glb", "glTF garbage");
    writeBytes(dir / "bad.lod.glb.d", "stale: dep\n");
    Run bad = runCli(quote(dir / "bad.glb") + " -MD");
    CHECK(bad.code == 2);
    CHECK(bad.out.find(dir / "bad.glb") != std::string::npos);
    CHECK(!fs::exists(dir / "bad.lod.glb.d"));
    CHECK(!fs::exists(dir / "bad.lod.glb"));
    // A report in a missing folder fails the run (exit 4) before any work; the stale depfile goes.
    writeBytes(d, "stale: dep\n");
    Run no_report = runCli("-q " + quote(in) + " -o " + quote(dir / "out.glb") + " -MD --report " + quote(dir / "no/such/r.json"));
    CHECK(no_report.code == 4);
    CHECK(!fs::exists(d));

    // A path with a line feed cannot go into a depfile: exit 2 before any output is written.
    Json j = Json::parse(readBytes(in));
    fs::copy_file(sample("two_materials.bin"), dir.path / "line\nbreak.bin");
    j["buffers"][0]["uri"] = "line%0Abreak.bin";
    writeBytes(dir / "nl.gltf", j.dump());
    Run nl = runCli(quote(dir / "nl.gltf") + " -o " + quote(dir / "nl.glb") + " -MD");
    CHECK(nl.code == 2);
    CHECK(nl.out.find("line\\nbreak.bin") != std::string::npos);
    CHECK(!fs::exists(dir / "nl.glb"));
    CHECK(!fs::exists(dir / "nl.glb.d"));
    CHECK(runCli(quote(dir / "nl.gltf") + " -o " + quote(dir / "nl.glb") + " -q").code == 0);  // without a depfile it is fine

    // Usage errors.
    CHECK(runCli(quote(in) + " -MP").code == 1);
    CHECK(runCli(quote(in) + " -MD --depfile x.d").code == 1);
    CHECK(runCli(quote(in) + " --depfile").code == 1);
}
