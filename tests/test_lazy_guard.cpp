// The lazy guard (SimplifyOptions::lazy_guard, docs/ARCHITECTURE.md "The guard error is measured
// lazily"): lower bounds let a re-costing skip the fan distances of candidates, or of whole
// vertices, that cannot fit the guard's budget. It must take exactly the collapses that measuring
// every candidate takes: same levels, errors and counters, on the serial and the cluster path, with
// the error cap, locked borders and attribute seams, and through the whole pipeline.
#include "e2e.h"
#include "meshes.h"
#include "properties.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <cstring>
#include <fstream>
#include <future>
#include <iterator>

using namespace lodtest;
using namespace e2e;
using gltflod::LodLevel;
using gltflod::SimplifyOptions;
using gltflod::SimplifyStats;

namespace {

void checkSameLevels(const std::vector<LodLevel>& lazy, const std::vector<LodLevel>& reference) {
    REQUIRE(lazy.size() == reference.size());
    for (size_t k = 0; k < lazy.size(); ++k) {
        INFO("level " << k);
        CHECK(lazy[k].triangle_count == reference[k].triangle_count);
        CHECK(lazy[k].indices == reference[k].indices);
        CHECK(std::memcmp(&lazy[k].error, &reference[k].error, sizeof(float)) == 0);
        CHECK(std::memcmp(&lazy[k].guard_error, &reference[k].guard_error, sizeof(float)) == 0);
    }
}

// Runs m both ways and compares; returns the lazy run's stats. The reference runs on a thread of
// its own beside the lazy run (runChain makes no doctest checks): the same two runs, in about half
// the wall time when the test binary has the machine to itself.
SimplifyStats compareRuns(const TestMesh& m, const std::vector<uint32_t>& targets, SimplifyOptions o) {
    o.lazy_guard = false;
    SimplifyStats reference_stats;
    std::future<std::vector<LodLevel>> reference_run =
        std::async(std::launch::async, [&m, &targets, o, &reference_stats] { return runChain(m, targets, o, &reference_stats); });
    o.lazy_guard = true;
    SimplifyStats lazy_stats;
    std::vector<LodLevel> lazy = runChain(m, targets, o, &lazy_stats);
    std::vector<LodLevel> reference = reference_run.get();
    checkSameLevels(lazy, reference);
    CHECK(lazy_stats.collapses == reference_stats.collapses);
    CHECK(lazy_stats.border_collapses == reference_stats.border_collapses);
    CHECK(lazy_stats.stop == reference_stats.stop);
    CHECK(lazy_stats.stuck_vertices == reference_stats.stuck_vertices);
    return lazy_stats;
}

std::string fileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// The bytes of the .glb that process() writes for input, with the lazy guard on or off.
std::string processedBytes(const std::string& input, const TempDir& dir, bool lazy) {
    gltflod::LodOptions o;
    o.input = input;
    o.output = dir / (std::string(lazy ? "lazy" : "reference") + ".glb");
    o.simplify.lazy_guard = lazy;
    // The simplifier measures every candidate under the cliff rule (SimplifyOptions::lazy_guard),
    // so the lazy guard is compared without it.
    o.max_error_ratio = 0;
    gltflod::process(o);
    return fileBytes(o.output);
}

}  // namespace

TEST_CASE("lazy guard: the same levels as measuring every candidate") {
    std::vector<TestMesh> meshes;
    meshes.push_back(noisyIcosphere(5, 3, 0.004));  // closed, curved: most re-costings wait
    TestMesh grid = jitteredGrid(90, 70, 5, 0.4f);    // open, with a UV seam
    addGridSeam(grid, 90, 70, 31);
    meshes.push_back(grid);
    meshes.push_back(uvSeamCylinder(48, 24));
    meshes.push_back(noisyCube(24, 9, Noise::AlongNormal));
    for (const TestMesh& m : meshes) {
        INFO("mesh: " << m.name);
        std::vector<uint32_t> to_min = {0};
        std::vector<uint32_t> chain = fractionTargets(m, {0.5, 0.25, 0.1, 0.02});
        SUBCASE("defaults, a chain and down to the minimum") {
            compareRuns(m, chain, {});
            compareRuns(m, to_min, {});
        }
        SUBCASE("an error cap that stops the run") {
            SimplifyOptions o;
            o.max_error = 0.002f;
            compareRuns(m, to_min, o);
        }
        SUBCASE("locked borders and a wider slack") {
            SimplifyOptions o;
            o.lock_border = true;
            o.guard_slack = 3.0f;
            compareRuns(m, chain, o);
        }
        SUBCASE("the cluster path, on 2 threads") {
            SimplifyOptions o;
            o.cluster_min_triangles = 2000;
            o.cluster_triangles = 1000;
            o.threads = 2;
            SimplifyStats stats = compareRuns(m, chain, o);
            CHECK(stats.clusters > 0);
        }
    }
}

TEST_CASE("lazy guard: the bounds spare work where nothing fits") {
    // Not a timing: the reference measures a fan distance per candidate, the lazy run skips the
    // vertices whose bound is over the budget, so it must evaluate no more and fold-check fewer
    // candidates (the survive pass is skipped with the fan distances).
    TestMesh m = noisyIcosphere(5, 3, 0.004);
    std::vector<uint32_t> to_min = {0};
    SimplifyOptions o;
    o.lazy_guard = false;
    SimplifyStats reference;
    runChain(m, to_min, o, &reference);
    o.lazy_guard = true;
    SimplifyStats lazy;
    runChain(m, to_min, o, &lazy);
    CHECK(lazy.collapses == reference.collapses);
    CHECK(lazy.foldover_rejections < reference.foldover_rejections);
}

TEST_CASE("lazy guard: every sample gives the same file as the reference") {
    if (!samplesPresent()) return;
    TempDir dir;
    for (const std::string& name : sampleFiles()) {
        INFO("sample: " << name);
        const std::string input = sample(name.c_str());
        std::string out[2];
        for (int lazy = 0; lazy < 2; ++lazy) out[lazy] = processedBytes(input, dir, lazy == 1);
        CHECK(!out[0].empty());
        CHECK(out[0] == out[1]);
    }
}

TEST_CASE("lazy guard: the corpus models up to 30,000 triangles give the same file as the reference" *
          doctest::test_suite("corpus")) {
    std::vector<std::string> models = corpusModels();
    TempDir dir;
    size_t compared = 0;
    for (const std::string& input : models) {
        INFO("model: " << input);
        // The reference measures every candidate: the scans would take most of CI's time, and the
        // bounds are the same code on any size (the serial and cluster paths are compared on
        // generated meshes above).
        if (declaredTriangles(input) > kRepeatedRunTriangles) continue;
        ++compared;
        std::string out[2];
        bool failed[2] = {false, false};
        for (int lazy = 0; lazy < 2; ++lazy) {
            try {
                out[lazy] = processedBytes(input, dir, lazy == 1);
            } catch (const gltflod::Error&) {
                failed[lazy] = true;  // refused input (e.g. an unknown required extension): both must refuse
            }
        }
        CHECK(failed[0] == failed[1]);
        CHECK(out[0] == out[1]);
    }
    MESSAGE(compared << " of " << models.size() << " corpus models compared");
    CHECK(compared > 0);
}
