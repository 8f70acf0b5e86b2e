// The command-line front end: help, version, usage errors and exit codes.
#include <doctest/doctest.h>

#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace {

struct Run {
    int code;
    std::string out;
};

// Runs the CLI with arguments, capturing stdout (stderr goes to /dev/null).
Run runCli(const std::string& args) {
    std::string cmd = std::string("'") + GLTFLOD_CLI_PATH + "' " + args + " 2>/dev/null";
    FILE* p = popen(cmd.c_str(), "r");
    REQUIRE(p != nullptr);
    std::string out;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof(buf), p)) > 0) out.append(buf, n);
    int status = pclose(p);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, out};
}

}  // namespace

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
