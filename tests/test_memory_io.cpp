// The cancel flag inside a simplification (SimplifyOptions::cancel): a set flag stops the greedy
// run at its next check, every 4096 collapses.
#include "meshes.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <atomic>
#include <vector>

using lodtest::TestMesh;
using lodtest::bumpyGrid;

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
