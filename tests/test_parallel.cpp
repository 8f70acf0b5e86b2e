// Parallel simplification of one mesh (SimplifyOptions::threads and the cluster phases of
// src/simplify.cpp, docs/ARCHITECTURE.md "Spatial clusters"): the output does not depend on the
// thread count, and the levels keep the properties of properties.h (vertex subsets, tracked errors
// never below the exact vertex distance, decreasing counts). The cluster thresholds are lowered so
// that meshes of a few 10k faces take the cluster path and the test stays fast.
#include "meshes.h"
#include "properties.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <cstring>
#include <future>

using namespace lodtest;
using gltflod::LodLevel;
using gltflod::SimplifyOptions;
using gltflod::SimplifyStats;

namespace {

SimplifyOptions clusterOptions(unsigned threads) {
    SimplifyOptions o;
    o.cluster_min_triangles = 10000;
    o.cluster_triangles = 6000;
    o.threads = threads;
    return o;
}

bool sameLevels(const std::vector<LodLevel>& a, const std::vector<LodLevel>& b) {
    if (a.size() != b.size()) return false;
    for (size_t k = 0; k < a.size(); ++k) {
        if (a[k].indices != b[k].indices || a[k].triangle_count != b[k].triangle_count) return false;
        if (memcmp(&a[k].error, &b[k].error, sizeof(float)) != 0) return false;
        if (memcmp(&a[k].guard_error, &b[k].guard_error, sizeof(float)) != 0) return false;
    }
    return true;
}

std::vector<TestMesh> clusterMeshes() {
    std::vector<TestMesh> meshes;
    meshes.push_back(noisyIcosphere(6, 7, 0.002));  // 81920 faces, closed
    TestMesh grid = jitteredGrid(150, 120, 11, 0.4f);  // 36000 faces, open, with a UV seam
    addGridSeam(grid, 150, 120, 57);
    meshes.push_back(grid);
    return meshes;
}

}  // namespace

TEST_CASE("parallel: the cluster path gives byte-identical levels for 1, 2 and 4 threads, and they keep every property") {
    for (const TestMesh& m : clusterMeshes()) {
        INFO("mesh: " << m.name);
        std::vector<uint32_t> targets = fractionTargets(m, {0.5, 0.25, 0.125, 0.0625});
        // The 2- and 4-thread runs go on a thread of their own beside the 1-thread run (runChain
        // makes no doctest checks; the thread counts are the simplifier's either way).
        SimplifyStats many_stats[2];
        std::future<std::vector<LodLevel>> many[2];
        for (int i = 0; i < 2; ++i)
            many[i] = std::async(std::launch::async, [&m, &targets, &many_stats, i] {
                return runChain(m, targets, clusterOptions(i ? 4u : 2u), &many_stats[i]);
            });
        SimplifyStats one_stats;
        std::vector<LodLevel> one = runChain(m, targets, clusterOptions(1), &one_stats);
        CHECK_MESSAGE(one_stats.clusters >= 4, "the cluster path engaged (" << one_stats.clusters << " clusters)");
        CHECK(one_stats.border_collapses > 0);
        CHECK(one_stats.border_collapses < one_stats.collapses);
        for (int i = 0; i < 2; ++i) {
            unsigned threads = i ? 4u : 2u;
            INFO("threads " << threads);
            const SimplifyStats& st = many_stats[i];
            std::vector<LodLevel> other = many[i].get();
            CHECK_MESSAGE(sameLevels(one, other), "the levels differ from those of one thread");
            CHECK(st.collapses == one_stats.collapses);
            CHECK(st.clusters == one_stats.clusters);
            CHECK(st.stale_pops == one_stats.stale_pops);
            CHECK(st.foldover_rejections == one_stats.foldover_rejections);
        }
        // Every level reaches its target, is a vertex subset of the one before, and its tracked
        // error is never below the exact distance of the original's vertices to it.
        for (size_t k = 0; k < targets.size(); ++k) CHECK(one[k].triangle_count <= targets[k]);
        checkLodProperties(m, targets, one, clusterOptions(1), &one_stats);
    }
}

TEST_CASE("parallel: below cluster_min_triangles the thread count changes nothing and no cluster is made") {
    TestMesh m = noisyIcosphere(5, 3, 0.002);  // 20480 faces, below the default threshold
    std::vector<uint32_t> targets = fractionTargets(m, {0.5, 0.1});
    SimplifyOptions serial, threaded;
    threaded.threads = 4;
    SimplifyStats a, b;
    std::vector<LodLevel> x = runChain(m, targets, serial, &a), y = runChain(m, targets, threaded, &b);
    CHECK(sameLevels(x, y));
    CHECK(a.clusters == 0);
    CHECK(b.clusters == 0);
    CHECK(a.border_collapses == 0);
}
