// What a run leaves on disk: the temporary files a killed run left are removed by the next write.
#include "e2e.h"

#include <doctest/doctest.h>

#include <set>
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
