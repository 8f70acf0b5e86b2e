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
