// The command-line front end: help, version, usage errors and exit codes.
#include "e2e.h"
#include "gltf_oracle.h"

#include <doctest/doctest.h>

#include <cctype>
#include <cstring>
#include <filesystem>
#include <set>
#include <string>

using e2e::Run;
using e2e::runCli;

TEST_CASE("cli: --help and --version print to stdout and exit 0") {
    Run help = runCli("--help");
    CHECK(help.code == 0);
    CHECK(help.out.find("Usage: gltf-lod") != std::string::npos);
    Run version = runCli("--version");
    CHECK(version.code == 0);
    CHECK(version.out.find("gltf-lod 0.") == 0);
}

TEST_CASE("cli: usage errors exit 1") {
    CHECK(runCli("").code == 1);
    CHECK(runCli("--no-such-option scene.glb").code == 1);
}

TEST_CASE("cli: --progress=auto draws nothing when stderr is not a terminal; always draws; never does not") {
    if (!e2e::samplesPresent()) return;
    e2e::TempDir dir;
    const std::string run = e2e::quote(e2e::sample("uv_sphere.glb")) + " -q -o " + e2e::quote(dir / "o.glb");
    Run always = runCli(run + " --progress=always");
    CHECK(always.code == 0);
    CHECK(always.out.find("1/1 meshes") != std::string::npos);
    CHECK(always.out.find('\r') != std::string::npos);
    for (const char* quiet : {"--progress=auto", "--progress=never", ""}) {
        Run r = runCli(run + " " + quiet);  // popen: stderr is a pipe, as under Ninja
        CHECK(r.code == 0);
        CHECK_MESSAGE(r.out.empty(), quiet << ": " << r.out);
    }
    CHECK(runCli(run + " --progress=sometimes").code == 1);
}

namespace {
// two_materials.gltf (and its .bin) in `dir`, with an image whose file is missing: one warning.
std::string inputWithWarning(const e2e::TempDir& dir) {
    e2e::Json j = e2e::Json::parse(e2e::readBytes(e2e::sample("two_materials.gltf")));
    j["images"] = e2e::Json::array({{{"uri", "missing.png"}}});
    e2e::writeBytes(dir / "w.gltf", j.dump());
    std::filesystem::copy_file(e2e::sample("two_materials.bin"), dir / "two_materials.bin");
    return dir / "w.gltf";
}
}  // namespace

TEST_CASE("cli: --warnings-as-errors: a warning fails the file with exit 5, writes nothing, removes the stale output") {
    if (!e2e::samplesPresent()) return;
    e2e::TempDir dir;
    std::string input = inputWithWarning(dir);
    std::filesystem::create_directories(dir.path / "out");
    const std::string out = dir / "out/w.glb";
    // Without the flag: exit 0, the warning printed (also what gltf_lod_add_lods shows in a build log).
    Run plain = runCli(e2e::quote(input) + " -o " + e2e::quote(out));
    CHECK(plain.code == 0);
    CHECK(plain.out.find("Warning: " + input + ": images[0]: ") != std::string::npos);
    REQUIRE(std::filesystem::exists(out));
    // With it: exit 5, the warning in the error, the previous output and report removed, no temporary left.
    e2e::writeBytes(dir / "out/w.glb.json", "{}");
    Run strict = runCli(e2e::quote(input) + " -o " + e2e::quote(out) + " --report " + e2e::quote(dir / "out/w.glb.json") +
                        " -MD --warnings-as-errors -q");
    CHECK(strict.code == 5);
    CHECK(strict.out.find("Error: " + out + ": not written: --warnings-as-errors, and the run had 1 warning:") != std::string::npos);
    CHECK(strict.out.find("missing.png not found") != std::string::npos);
    CHECK(e2e::listDir(dir.path / "out").empty());
    // A file without warnings is unaffected.
    CHECK(runCli(e2e::quote(e2e::sample("uv_sphere.glb")) + " -q --warnings-as-errors -o " + e2e::quote(out)).code == 0);
    CHECK(runCli("--help").out.find("5 warnings with --warnings-as-errors") != std::string::npos);
}

TEST_CASE("cli: a failed file removes its previous output and report, never the input") {
    if (!e2e::samplesPresent()) return;
    e2e::TempDir dir;
    e2e::writeBytes(dir / "bad.glb", std::string("glTF\x02\0\0\0", 8) + "truncated");
    e2e::writeBytes(dir / "bad.lod.glb", "old output");
    e2e::writeBytes(dir / "r.json", "{}");
    Run r = runCli(e2e::quote(dir / "bad.glb") + " --report " + e2e::quote(dir / "r.json"));
    CHECK(r.code == 2);
    CHECK(e2e::listDir(dir.path) == std::set<std::string>{"bad.glb"});
}

TEST_CASE("cli: --out-dir is created; every output folder is checked before any work") {
    if (!e2e::samplesPresent()) return;
    e2e::TempDir dir;
    const std::string two = e2e::quote(e2e::sample("uv_sphere.glb")) + " " + e2e::quote(e2e::sample("two_materials.gltf"));
    Run made = runCli("-q " + two + " --out-dir " + e2e::quote(dir / "new/sub"));
    CHECK(made.code == 0);
    CHECK(e2e::listDir(dir.path / "new/sub") == std::set<std::string>{"uv_sphere.glb", "two_materials.glb"});
    // A report in a missing folder fails the batch before any file is processed: no output at all.
    std::filesystem::create_directories(dir.path / "out");
    Run r = runCli("-q " + two + " --out-dir " + e2e::quote(dir / "out") + " --report " + e2e::quote(dir / "missing/r.json"));
    CHECK(r.code == 4);
    CHECK(r.out.find(dir / "missing/r.json" + ": the folder " + dir / "missing/" + " does not exist") != std::string::npos);
    CHECK(e2e::listDir(dir.path / "out").empty());
    Run o = runCli("-q " + e2e::quote(e2e::sample("uv_sphere.glb")) + " -o " + e2e::quote(dir / "nowhere/o.glb"));
    CHECK(o.code == 4);
    CHECK(o.out.find("nowhere/ does not exist") != std::string::npos);
}

TEST_CASE("cli: bare --progress means always") {
    if (!e2e::samplesPresent()) return;
    e2e::TempDir dir;
    Run r = runCli(e2e::quote(e2e::sample("uv_sphere.glb")) + " -q --progress -o " + e2e::quote(dir / "o.glb"));
    CHECK(r.code == 0);
    CHECK(r.out.find("1/1 meshes") != std::string::npos);
}

TEST_CASE("cli: an unknown option suggests the nearest one") {
    Run r = runCli("--levles 3 scene.glb");
    CHECK(r.code == 1);
    CHECK(r.out.find("unknown option --levles (did you mean --levels?)") != std::string::npos);
    CHECK(runCli("--drako scene.glb").out.find("(did you mean --draco?)") != std::string::npos);
    CHECK(runCli("--warnings-as-error scene.glb").out.find("(did you mean --warnings-as-errors?)") != std::string::npos);
    Run far = runCli("--no-such-option scene.glb");
    CHECK(far.code == 1);
    CHECK(far.out.find("did you mean") == std::string::npos);
}

TEST_CASE("cli: --levels 0 rewrites and compresses the scene without adding levels") {
    if (!e2e::samplesPresent()) return;
    e2e::TempDir dir;
    const std::string input = e2e::sample("two_materials.gltf");
    Run r = runCli(e2e::quote(input) + " --levels 0 --draco -o " + e2e::quote(dir / "o.glb") + " --report " + e2e::quote(dir / "r.json"));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    e2e::Gltf in(input), out(dir / "o.glb");
    CHECK(out.doc["meshes"].size() == in.doc["meshes"].size());
    CHECK(out.doc["nodes"].size() == in.doc["nodes"].size());
    CHECK(out.doc.dump().find("MSFT_lod") == std::string::npos);
    for (const e2e::Json& p : out.doc["meshes"][0]["primitives"]) CHECK(p["extensions"].contains("KHR_draco_mesh_compression"));
    e2e::Json report = e2e::Json::parse(e2e::readBytes(dir / "r.json"));
    CHECK(report["meshes"][0]["skipped"] == true);
    e2e::checkValid({dir / "o.glb"});
}

TEST_CASE("cli: --levels 0 on the command line, a config rule's levels still apply to its meshes") {
    if (!e2e::samplesPresent()) return;
    e2e::TempDir dir;
    e2e::writeBytes(dir / "lod.json", R"({"version":1,"meshes":[{"match":"*","levels":2}]})");
    Run r = runCli(e2e::quote(e2e::sample("uv_sphere.glb")) + " -q --levels 0 --config " + e2e::quote(dir / "lod.json") + " -o " +
                   e2e::quote(dir / "o.glb") + " --report " + e2e::quote(dir / "r.json"));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    e2e::Json report = e2e::Json::parse(e2e::readBytes(dir / "r.json"));
    CHECK(report["meshes"][0]["levels"].size() == 2);
    CHECK(!report["meshes"][0].contains("skipped"));
}

TEST_CASE("cli: - reads a .glb from stdin, -o - writes one to stdout (summary on stderr); nothing on stdout on failure") {
    if (!e2e::samplesPresent()) return;
    e2e::TempDir dir;
    const std::string cli = e2e::quote(GLTFLOD_CLI_PATH), input = e2e::quote(e2e::sample("uv_sphere.glb"));
    // The same bytes as a run on files.
    REQUIRE(runCli("-q " + input + " -o " + e2e::quote(dir / "file.glb")).code == 0);
    Run piped = e2e::runShell("( " + cli + " - -o - --report " + e2e::quote(dir / "r.json") + " < " + input + " > " +
                              e2e::quote(dir / "piped.glb") + " 2> " + e2e::quote(dir / "err.txt") + " )");
    REQUIRE_MESSAGE(piped.code == 0, e2e::readBytes(dir / "err.txt"));
    CHECK(e2e::readBytes(dir / "piped.glb") == e2e::readBytes(dir / "file.glb"));
    CHECK(e2e::readBytes(dir / "err.txt").find("wrote - (") != std::string::npos);
    e2e::Json report = e2e::Json::parse(e2e::readBytes(dir / "r.json"));
    CHECK(report["input"] == "-");
    CHECK(report["output"] == "-");
    e2e::checkValid({dir / "piped.glb"});
    // A file from stdin, and stdout from a file.
    REQUIRE(e2e::runShell("( " + cli + " -q - -o " + e2e::quote(dir / "from_stdin.glb") + " < " + input + " )").code == 0);
    CHECK(e2e::readBytes(dir / "from_stdin.glb") == e2e::readBytes(dir / "file.glb"));
    REQUIRE(e2e::runShell("( " + cli + " -q " + input + " -o - > " + e2e::quote(dir / "to_stdout.glb") + " )").code == 0);
    CHECK(e2e::readBytes(dir / "to_stdout.glb") == e2e::readBytes(dir / "file.glb"));

    // Not a .glb on stdin: exit 2 naming -, nothing on stdout, nothing left in the temporary folder.
    std::filesystem::create_directories(dir.path / "tmp");
    e2e::writeBytes(dir / "tmp/.keep", "");
    Run notglb = e2e::runShell("( TMPDIR=" + e2e::quote(dir / "tmp") + " " + cli + " - -o - < " + e2e::quote(e2e::sample("two_materials.gltf")) +
                               " > " + e2e::quote(dir / "none.glb") + " )");
    CHECK(notglb.code == 2);
    CHECK(notglb.out.find("-: standard input is not a binary glTF") != std::string::npos);
    CHECK(e2e::readBytes(dir / "none.glb").empty());
    CHECK(e2e::listDir(dir.path / "tmp") == std::set<std::string>{".keep"});
    // A corrupt .glb: its error names -, not the spooled file.
    std::string bytes = e2e::readBytes(e2e::sample("uv_sphere.glb"));
    e2e::writeBytes(dir / "cut.glb", bytes.substr(0, bytes.size() / 2));
    Run cut = e2e::runShell("( " + cli + " - -o - < " + e2e::quote(dir / "cut.glb") + " > " + e2e::quote(dir / "none.glb") + " )");
    CHECK(cut.code == 2);
    CHECK(cut.out.find("Error: -: ") != std::string::npos);
    CHECK(cut.out.find("gltf-lod-") == std::string::npos);
    CHECK(e2e::readBytes(dir / "none.glb").empty());
    // Usage: - needs -o; -o - takes a .glb with embedded images only; no depfile.
    CHECK(e2e::runShell("( " + cli + " - < " + input + " )").code == 1);
    CHECK(runCli(input + " -o - --format gltf").code == 1);
    CHECK(runCli(input + " -o - --images copy").code == 1);
    CHECK(runCli(input + " -o - --emit files").code == 1);
    CHECK(e2e::runShell("( " + cli + " - -o " + e2e::quote(dir / "x.glb") + " -MD < " + input + " )").code == 1);
    // The report is never a file the run reads, and a failed run removes its previous one.
    std::filesystem::copy_file(e2e::sample("uv_sphere.glb"), dir / "in.glb");
    Run onto_input = e2e::runShell("( " + cli + " " + e2e::quote(dir / "in.glb") + " -o - --report " + e2e::quote(dir / "in.glb") + " > /dev/null )");
    CHECK(onto_input.code == 1);
    CHECK(onto_input.out.find("the report would overwrite a file the run reads") != std::string::npos);
    CHECK(e2e::readBytes(dir / "in.glb") == e2e::readBytes(e2e::sample("uv_sphere.glb")));
    REQUIRE(e2e::readBytes(dir / "r.json").size() > 0);
    Run failed = e2e::runShell("( " + cli + " - -o - --report " + e2e::quote(dir / "r.json") + " < " + e2e::quote(dir / "cut.glb") + " > /dev/null )");
    CHECK(failed.code == 2);
    CHECK(!std::filesystem::exists(dir / "r.json"));
}

TEST_CASE("cli: the man page (docs/gltf-lod.1) names every option --help names") {
    std::string page = e2e::readBytes(std::string(GLTFLOD_TESTS_DIR) + "/../docs/gltf-lod.1");
    REQUIRE(!page.empty());
    // roff writes a hyphen that must stay one as "\-".
    for (size_t at = page.find("\\-"); at != std::string::npos; at = page.find("\\-", at)) page.erase(at, 1);
    Run help = runCli("--help");
    REQUIRE(help.code == 0);
    std::set<std::string> options;
    for (size_t i = 0; i + 1 < help.out.size(); ++i) {
        // An option: "-" after a blank, "(" or ",", then a letter or a second "-".
        if (help.out[i] != '-' || (i > 0 && !strchr(" (,", help.out[i - 1]))) continue;
        size_t j = i + 1;
        if (help.out[j] == '-') ++j;
        if (!isalpha(static_cast<unsigned char>(help.out[j]))) continue;
        while (j < help.out.size() && (isalnum(static_cast<unsigned char>(help.out[j])) || help.out[j] == '-')) ++j;
        std::string option = help.out.substr(i, j - i);
        while (option.back() == '-') option.pop_back();
        options.insert(option);
    }
    CHECK(options.size() > 40);
    CHECK(options.count("--print-outputs") == 1);
    for (const std::string& option : options) {
        CAPTURE(option);
        CHECK(page.find(option) != std::string::npos);
    }
}

TEST_CASE("cli: a fatal signal while reading stdin leaves no temporary folder") {
    e2e::TempDir dir;
    std::filesystem::create_directories(dir.path / "tmp");
    const std::string tmp = e2e::quote(dir / "tmp");
    // stdin stays open (a FIFO this shell holds), so gltf-lod is still spooling it when SIGTERM
    // comes; the kill waits until the spool file exists, so the handler is known to be installed.
    const std::string fifo = e2e::quote(dir / "in.fifo");
    Run r = e2e::runShell("( export TMPDIR=" + tmp + "; mkfifo " + fifo + "; " + e2e::quote(GLTFLOD_CLI_PATH) + " - -o - < " + fifo +
                          " > /dev/null & pid=$!; exec 3> " + fifo + "; printf glTF >&3; for i in $(seq 200); do ls " + tmp +
                          "/gltf-lod-*/stdin.glb > /dev/null 2>&1 && break; sleep 0.05; done; ls " + tmp +
                          "/gltf-lod-*/stdin.glb; kill -TERM $pid; wait $pid; echo \"exit $?\"; exec 3>&- )");
    CAPTURE(r.out);
    CHECK(r.out.find("/stdin.glb\n") != std::string::npos);  // it was spooling
    CHECK(r.out.find("exit 143") != std::string::npos);      // and died of the signal
    CHECK(e2e::listDir(dir.path / "tmp").empty());
}
