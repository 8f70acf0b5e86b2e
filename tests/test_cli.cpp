// The command-line front end: help, version, usage errors and exit codes.
#include "e2e.h"

#include <doctest/doctest.h>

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
