// Property tests (STYLE.md 6.13): the checker of properties.h over every level of seeded random
// meshes and of real scans from the shared corpus.
#include "meshes.h"
#include "properties.h"

#include <gltflod.h>
#include "mesh_load.h"

#include <doctest/doctest.h>

#include <chrono>
#include <cstdio>
#include <string>

using namespace lodtest;
using gltflod::LodLevel;
using gltflod::SimplifyOptions;
using gltflod::SimplifyStats;

namespace {

const std::vector<double> kChain = {0.5, 0.25, 0.1, 0.01};

// Option sets the random meshes are run with; each mesh gets the defaults plus one of the others.
struct Variant {
    const char* name;
    SimplifyOptions options;
};
std::vector<Variant> variants() {
    std::vector<Variant> v(5);
    v[0].name = "defaults";
    v[1].name = "refresh_flaps";
    v[1].options.refresh_flaps = true;
    v[2].name = "lambda 0";
    v[2].options.lambda = 0.0f;
    v[3].name = "lock_border, lambda 10";
    v[3].options.lock_border = true;
    v[3].options.lambda = 10.0f;
    v[4].name = "foldover 45 degrees";
    v[4].options.foldover_angle_deg = 45.0f;
    return v;
}

std::vector<TestMesh> randomMeshes(uint64_t seed) {
    std::vector<TestMesh> out;
    out.push_back(noisyIcosphere(3, seed, 0.02));
    out.push_back(jitteredGrid(24, 16, seed, 0.6f));
    TestMesh seamed = jitteredGrid(18, 12, seed + 100, 0.4f);
    addGridSeam(seamed, 18, 12, 3 + uint32_t(seed % 12));
    out.push_back(seamed);
    TestMesh t = torus(36, 14);
    displace(t, seed, 0.01 * bboxDiagonal(t), Noise::RandomDirection);
    t.name += ",noisy seed " + std::to_string(seed);
    out.push_back(t);
    out.push_back(noisyCube(10, seed, seed % 2 ? Noise::AlongNormal : Noise::RandomDirection, 0.01));
    TestMesh cyl = uvSeamCylinder(20, 7, seed % 2 ? Caps::Separate : Caps::Shared);
    displace(cyl, seed, 0.01 * bboxDiagonal(cyl), Noise::AlongNormal);
    cyl.name += ",noisy seed " + std::to_string(seed);
    out.push_back(cyl);
    TestMesh cone = openCone(24, 6);
    displace(cone, seed, 0.01 * bboxDiagonal(cone), Noise::RandomDirection);
    cone.name += ",noisy seed " + std::to_string(seed);
    out.push_back(cone);
    return out;
}

// A random triangle soup: random positions (some repeated), random triangles over them,
// including degenerate, duplicate and non-manifold ones. Nothing but the checker's
// unconditional properties applies; it must not crash.
TestMesh randomSoup(uint64_t seed, uint32_t vertices, uint32_t triangles) {
    TestMesh m;
    m.name = "randomSoup(seed " + std::to_string(seed) + ")";
    Rng rng(seed);
    for (uint32_t v = 0; v < vertices; ++v) {
        if (v > 0 && rng.below(10) == 0)
            m.duplicateVertex(rng.below(v));
        else
            m.addVertex(float(rng.range(-1, 1)), float(rng.range(-1, 1)), float(rng.range(-1, 1)));
    }
    for (uint32_t t = 0; t < triangles; ++t) {
        uint32_t a = rng.below(vertices);
        // Mostly local triangles so that edges are shared, now and then a far one.
        uint32_t b = rng.below(8) ? (a + 1 + rng.below(6)) % vertices : rng.below(vertices);
        uint32_t c = rng.below(8) ? (a + 1 + rng.below(6)) % vertices : rng.below(vertices);
        m.addTriangle(a, b, c);
    }
    return m;
}

std::string modelPath(const char* relative) { return std::string(GLTFLOD_SHARED_MODELS) + "/" + relative; }

bool fileExists(const std::string& path) {
    FILE* f = fopen(path.c_str(), "rb");
    if (f) fclose(f);
    return f != nullptr;
}

}  // namespace

TEST_CASE("properties: seeded random meshes, every level of {50%, 25%, 10%, 1%}") {
    std::vector<Variant> vs = variants();
    for (uint64_t seed = 1; seed <= 4; ++seed) {
        std::vector<TestMesh> meshes = randomMeshes(seed);
        for (size_t i = 0; i < meshes.size(); ++i) {
            const TestMesh& m = meshes[i];
            std::vector<uint32_t> targets = fractionTargets(m, kChain);
            {
                INFO("options: defaults");
                simplifyAndCheck(m, targets, vs[0].options);
            }
            const Variant& v = vs[1 + (seed + i) % (vs.size() - 1)];
            INFO("options: " << std::string(v.name));
            simplifyAndCheck(m, targets, v.options, nullptr, {true, false});
        }
    }
}

TEST_CASE("properties: random triangle soups do not break the simplifier") {
    for (uint64_t seed = 1; seed <= 6; ++seed) {
        TestMesh m = randomSoup(seed, 120, 300);
        simplifyAndCheck(m, fractionTargets(m, {0.5, 0.1, 0.0}));
        SimplifyOptions o;
        o.lock_border = true;
        simplifyAndCheck(m, fractionTargets(m, {0.5, 0.0}), o, nullptr, {true, false});
    }
}

TEST_CASE("properties: real meshes from the shared corpus") {
    const char* files[] = {"scans/rocker-arm_20k.glb", "scans/bunny_69k.glb", "gltf/CesiumMan/glTF-Binary/CesiumMan.glb"};
    for (const char* file : files) {
        std::string path = modelPath(file);
        if (!fileExists(path)) {
            MESSAGE("skipped: " << path << " is absent (GLTFLOD_SHARED_MODELS = " << GLTFLOD_SHARED_MODELS << ")");
            continue;
        }
        INFO(path);
        gltflod::TriangleMesh loaded = gltflod::loadTriangleMesh(path);
        TestMesh m;
        m.name = file;
        m.positions = loaded.positions;
        m.indices = loaded.indices;
        REQUIRE(m.triangleCount() > 0);
        std::vector<uint32_t> targets = fractionTargets(m, kChain);

        // The stats are those of simplifyAndCheck's first run (the same chain, the same options):
        // no run of its own only for this message.
        auto t0 = std::chrono::steady_clock::now();
        SimplifyStats stats;
        CheckReport report;
        std::vector<LodLevel> levels = simplifyAndCheck(m, targets, {}, &stats, {}, &report);
        double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        MESSAGE(std::string(file) << ": " << m.triangleCount() << " triangles, chain {50%, 25%, 10%, 1%} and its checks in " << ms << " ms; "
                     << stats.collapses << " collapses, " << stats.foldover_rejections << " fold-over rejections, "
                     << stats.locked_vertices << " locked, " << stats.nonmanifold_edges << " non-manifold edges, "
                     << stats.degenerate_input << " degenerate + " << stats.duplicate_input << " duplicate input triangles");
        std::string counts;
        for (const LodLevel& l : levels) counts += " " + std::to_string(l.triangle_count) + " (error " + std::to_string(l.error) + ")";
        MESSAGE(std::string(file) << ": levels" << counts << "; flip test checked " << report.flip_checked << " faces, skipped "
                     << report.flip_skipped);
    }
}
