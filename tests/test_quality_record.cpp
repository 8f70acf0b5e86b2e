// Recorded quality figures (issue 23, point 2): every scan of the corpus and a set of game assets,
// simplified to fixed fractions, with per level: triangles, Hausdorff and RMS distance
// (compareSurfaces, % of the diagonal), mean normal deviation (radians) and folded area
// (foldedArea, fraction of the level). tests/data/quality.json holds the figures; a run that
// makes any of them worse by more than 2 % (plus a small absolute floor, for figures near 0)
// fails. Lowering a figure is fine; raising a recorded one needs a commit that says why.
//
// Regenerate (after a change to the simplifier or the metrics, with the reason in the commit):
//   GLTFLOD_RECORD_QUALITY=tests/data/quality.json ./build/gltflod_tests -tc='quality: *'
// (from the repository root; the case then writes the file instead of comparing).
#include "e2e.h"
#include "mesh_load.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <atomic>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

using e2e::Json;

namespace {

const char* const kRecorded[] = {
    "scans/rocker-arm_20k.glb", "scans/bunny_69k.glb",     "scans/armadillo_86k.glb", "scans/horse_97k.glb",
    "scans/dragon_100k.glb",    "scans/nefertiti_100k.glb", "scans/igea_268k.glb.gz",
    "gltf/CesiumMan/glTF-Binary/CesiumMan.glb", "gltf/BrainStem/glTF-Binary/BrainStem.glb", "gltf/DragonCaustics/dragon.glb",
    "gltf/RobotExpressive/RobotExpressive.glb", "gltf/PalmTree/PalmTree.gltf", "gltf/zdm2/zdm2.glb",
};
const double kFractions[] = {0.5, 0.25, 0.1, 0.03};
const double kTolerance = 0.02;
// Sampling: the figures only have to be the same on every run and move with the levels, not
// match Metro's density (compareSurfaces' default of 10 samples a face is what bench/ reports).
// 2 samples a face (at least 20,000 a direction, as bench/shape_bench.sh) and 4 fold samples a
// face took this case from 85 to 45 CPU-s on the 2-core VM (2026-12-24; the simplifications are
// about 30 of them). Against this record, the mutants S2-sign and S1-flap of scripts/mutants.txt
// (C(s, t) with the sign flipped, kappa without its flap term) fail 103 and 25 of its checks.
const double kSamplesPerFace = 2.0;
const size_t kMinSamples = 20000;
const uint32_t kFoldSubdivisions = 2;

struct Floors {  // absolute slack for figures at or near 0
    double pct = 1e-4, radians = 1e-4, fraction = 1e-5;
};

Json measure(const std::string& path) {
    gltflod::TriangleMesh m = gltflod::loadTriangleMesh(path);
    std::vector<uint32_t> targets;
    uint32_t n = uint32_t(m.indices.size() / 3);
    for (double f : kFractions) targets.push_back(uint32_t(f * n));
    std::vector<gltflod::LodLevel> levels = gltflod::simplifyChain(m.indices.data(), m.indices.size(), m.positions.data(),
                                                                   m.vertexCount(), 12, targets.data(), targets.size());
    Json out = Json::array();
    for (const gltflod::LodLevel& l : levels) {
        gltflod::MeshView level{m.positions.data(), m.vertexCount(), 12, l.indices.data(), l.indices.size()};
        gltflod::MetricOptions mo;
        mo.samples_per_face = kSamplesPerFace;
        mo.min_samples = kMinSamples;
        gltflod::FoldOptions fo;
        fo.subdivisions = kFoldSubdivisions;
        gltflod::SurfaceDeviation d = gltflod::compareSurfaces(m.view(), level, mo);
        gltflod::FoldedArea f = gltflod::foldedArea(m.view(), level, fo);
        out.push_back({{"triangles", l.triangle_count},
                       {"hausdorff_pct", d.hausdorff_pct},
                       {"rms_pct", d.rms_pct},
                       {"normal_deviation", d.mean_normal_deviation},
                       {"folded_fraction", f.fraction}});
    }
    return out;
}

}  // namespace

TEST_CASE("quality: recorded per-level figures of the scans and game assets do not get worse" * doctest::test_suite("corpus")) {
    if (!e2e::corpusPresent()) return;
    const char* record = std::getenv("GLTFLOD_RECORD_QUALITY");
    std::string recorded_path = std::string(GLTFLOD_TESTS_DIR) + "/data/quality.json";
    Json recorded;
    if (!record) {
        std::ifstream in(recorded_path);
        REQUIRE_MESSAGE(in.good(), recorded_path << " is missing (see the top of test_quality_record.cpp)");
        in >> recorded;
    }
    Json now = {{"fractions", Json::array()}, {"tolerance", kTolerance}, {"models", Json::object()}};
    for (double f : kFractions) now["fractions"].push_back(f);
    Floors floors;
    // The models are measured two at a time (the case is the last of its ctest entry, which runs
    // alone at the end of ctest -j2), then checked in order; measure() makes no doctest checks.
    std::vector<std::string> paths;
    for (const char* file : kRecorded) {
        std::string path = std::string(e2e::kModels) + "/" + file;
        paths.push_back(e2e::corpusPresent(path) ? path : std::string());
    }
    std::vector<Json> measured(paths.size());
    std::vector<std::exception_ptr> failed(paths.size());  // rethrown below, where doctest sees it
    std::atomic<size_t> next{0};
    auto work = [&] {
        for (size_t i; (i = next.fetch_add(1)) < paths.size();) try {
                if (!paths[i].empty()) measured[i] = measure(paths[i]);
            } catch (...) {
                failed[i] = std::current_exception();
            }
    };
    std::thread helper(work);
    work();
    helper.join();
    for (size_t i = 0; i < paths.size(); ++i) {
        const char* file = kRecorded[i];
        if (paths[i].empty()) continue;
        const std::string model = file;  // CAPTURE of a const char* shows the pointer
        CAPTURE(model);
        if (failed[i]) std::rethrow_exception(failed[i]);
        const Json& levels = measured[i];
        now["models"][file] = levels;
        if (record) continue;
        REQUIRE_MESSAGE(recorded["models"].contains(file), file << " has no recorded figures: regenerate " << recorded_path);
        const Json& was = recorded["models"][file];
        REQUIRE(was.size() == levels.size());
        for (size_t k = 0; k < levels.size(); ++k) {
            CAPTURE(k);
            auto check = [&](const char* key, double floor) {
                double a = levels[k][key].get<double>(), b = was[k][key].get<double>();
                CHECK_MESSAGE(a <= b * (1 + kTolerance) + floor, model << " level " << k + 1 << " " << std::string(key) << " " << a << " (recorded " << b << ")");
                if (a < b * (1 - 5 * kTolerance) - floor)
                    MESSAGE(model << " level " << k + 1 << " " << std::string(key) << " improved: " << a << " (recorded " << b << "): regenerate");
            };
            check("triangles", 0.0);
            check("hausdorff_pct", floors.pct);
            check("rms_pct", floors.pct);
            check("normal_deviation", floors.radians);
            check("folded_fraction", floors.fraction);
        }
    }
    if (record) {
        std::ofstream out(record);
        out << now.dump(1) << "\n";
        REQUIRE(out.good());
        MESSAGE("recorded " << std::string(record));
    }
}
