// The level chain's pure functions (src/gltf/lod_chain.cpp) with exact expectations: which
// triangle targets a mesh gets, which simplified levels make the chain, how many were asked and
// why a chain is short, and the MSFT_screencoverage values.
#include "lod.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

using gltflod::LodLevel;
using gltflod::LodOptions;

namespace {

using Targets = std::vector<uint32_t>;
using Kept = std::vector<size_t>;

LodLevel level(uint32_t triangles, float error) {
    LodLevel l;
    l.triangle_count = triangles;
    l.error = error;
    l.error_lower = error;  // an exact error: its own lower bound
    return l;
}

}  // namespace

TEST_CASE("lod chain: level targets") {
    LodOptions o;
    SUBCASE("the default: 3 levels at ratio 0.5, rounded half away from zero") {
        CHECK(gltflod::levelTargets(o, 1000) == Targets{500, 250, 125});
        CHECK(gltflod::levelTargets(o, 1001) == Targets{501, 250, 125});
    }
    SUBCASE("levels below min_triangles (8) are dropped, and a mesh too small has none") {
        CHECK(gltflod::levelTargets(o, 20) == Targets{10});
        CHECK(gltflod::levelTargets(o, 12).empty());
        o.min_triangles = 0;  // still at least one triangle
        CHECK(gltflod::levelTargets(o, 12) == Targets{6, 3, 2});
        CHECK(gltflod::levelTargets(o, 2) == Targets{1});
    }
    SUBCASE("--ratios: any order, sorted decreasing; repeats after rounding dropped") {
        o.ratios = {0.3f, 0.6f};
        CHECK(gltflod::levelTargets(o, 1000) == Targets{600, 300});
        o.ratios = {0.51f, 0.5f, 0.1f};
        o.min_triangles = 1;
        CHECK(gltflod::levelTargets(o, 10) == Targets{5, 1});
    }
    SUBCASE("--triangles: counts not below the mesh and repeats are skipped") {
        o.triangles = {100, 2000, 100, 50, 1000};
        CHECK(gltflod::levelTargets(o, 1000) == Targets{100, 50});
        o.ratios = {0.9f};  // --triangles wins
        CHECK(gltflod::levelTargets(o, 1000) == Targets{100, 50});
    }
    SUBCASE("--levels and --ratio") {
        o.levels = 5;
        o.ratio = 0.25f;
        o.min_triangles = 1;
        CHECK(gltflod::levelTargets(o, 4096) == Targets{1024, 256, 64, 16, 4});
    }
}

TEST_CASE("lod chain: kept levels") {
    LodOptions o;
    o.max_error = 0;  // no cap unless a case sets one (the default cap is 5 %)
    SUBCASE("a level that repeats the previous count adds nothing; levels below min_triangles go") {
        std::vector<LodLevel> levels = {level(600, 0.01f), level(600, 0.02f), level(300, 0.03f), level(5, 0.04f)};
        CHECK(gltflod::keptLevels(levels, 1000, 1.0f, o).levels == Kept{0, 2});
        CHECK(gltflod::keptLevels(levels, 1000, 1.0f, o).cut == SIZE_MAX);
    }
    SUBCASE("a level not below the input is dropped") {
        std::vector<LodLevel> levels = {level(1000, 0.0f), level(400, 0.1f)};
        CHECK(gltflod::keptLevels(levels, 1000, 1.0f, o).levels == Kept{1});
    }
    SUBCASE("--max-error ends the chain before the first level above it, relative to the diagonal") {
        std::vector<LodLevel> levels = {level(500, 0.1f), level(250, 0.2f), level(125, 0.5f), level(60, 0.1f)};
        o.max_error = 0.1f;
        CHECK(gltflod::keptLevels(levels, 1000, 2.0f, o).levels == Kept{0, 1});
        CHECK(gltflod::keptLevels(levels, 1000, 2.0f, o).cut == 2);  // the level that ended it
        o.max_error = 0.0f;  // no limit
        CHECK(gltflod::keptLevels(levels, 1000, 2.0f, o).levels == Kept{0, 1, 2, 3});
        CHECK(gltflod::keptLevels(levels, 1000, 2.0f, o).cut == SIZE_MAX);
        o.max_error = 0.01f;
        CHECK(gltflod::keptLevels(levels, 1000, 2.0f, o).levels.empty());
        CHECK(gltflod::keptLevels(levels, 1000, 2.0f, o).cut == 0);
    }
    SUBCASE("the cliff rule: a level's error within ratio x the previous level's lower bound") {
        // With bounded errors, error_lower is the largest distance measured: H_k <= error_k and
        // error_lower_k-1 <= H_k-1, so the step between Hausdorff distances stays within 3x.
        // An estimate (a spent budget: error_bounded false) is held to ratio x the previous error.
        o.max_error_ratio = 3.0f;
        LodLevel first = level(500, 0.01f);
        first.error_lower = 0.008f;
        LodLevel bounded = level(250, 0.024f), estimate = level(250, 0.027f);
        bounded.error_bounded = true;
        CHECK(gltflod::keptLevels({first, bounded}, 1000, 1.0f, o).levels == Kept{0, 1});
        bounded.error = 0.027f;
        gltflod::KeptLevels k = gltflod::keptLevels({first, bounded}, 1000, 1.0f, o);
        CHECK(k.levels == Kept{0});  // within 3x the upper bound 0.01, not the lower 0.008
        CHECK(k.cut == 1);
        CHECK(k.ratio_cut);
        CHECK(gltflod::keptLevels({first, estimate}, 1000, 1.0f, o).levels == Kept{0, 1});
        first.error_lower = 0.01f;
        CHECK(gltflod::keptLevels({first, bounded}, 1000, 1.0f, o).levels == Kept{0, 1});
    }
    SUBCASE("a zero diagonal (one point) counts as zero error") {
        o.max_error = 0.01f;
        CHECK(gltflod::keptLevels({level(500, 1.0f)}, 1000, 0.0f, o).levels == Kept{0});
    }
}

TEST_CASE("lod chain: levels asked and why a chain is short") {
    LodOptions o;
    o.levels = 4;
    CHECK(gltflod::levelsAsked(o, 1000) == 4);
    o.ratios = {0.5f, 0.25f};
    CHECK(gltflod::levelsAsked(o, 1000) == 2);
    o.triangles = {2000, 500, 1000, 100};  // only the counts below the mesh are asked
    CHECK(gltflod::levelsAsked(o, 1000) == 2);

    LodOptions c;
    c.max_error = 0.05f;
    std::vector<uint32_t> targets = {500, 250, 125};
    std::vector<LodLevel> levels = {level(500, 0.01f), level(250, 0.2f)};
    gltflod::SimplifyStats stats;
    SUBCASE("a level above the cap") {
        gltflod::KeptLevels kept = gltflod::keptLevels(levels, 1000, 1.0f, c);
        REQUIRE(kept.cut == 1);
        gltflod::ShortChain why = gltflod::explainShortChain(c, targets, levels, kept, stats, 1.0f);
        CHECK(why.reason == "error_cap");
        CHECK(why.detail ==
              "LOD1 500 triangles; the next level (250 triangles) would be 20% of the bounding-box diagonal from the "
              "original, above the error cap of 5% (--max-error)");
    }
    SUBCASE("the simplifier stopped at the cap") {
        gltflod::KeptLevels kept;
        kept.levels = {0, 1};
        stats.stop = gltflod::SimplifyStop::kErrorCap;
        gltflod::ShortChain why = gltflod::explainShortChain(c, targets, levels, kept, stats, 1.0f);
        CHECK(why.reason == "error_cap");
        CHECK(why.detail ==
              "LOD1 500, LOD2 250 triangles; the simplifier stopped at 250 triangles, where every collapse "
              "left would move the surface by more than the error cap of 5% of the bounding-box diagonal (--max-error)");
    }
    SUBCASE("seams and topology") {
        gltflod::KeptLevels kept;
        kept.levels = {0};
        stats.stuck_vertices = 10;
        stats.stuck_on_seams = 4;
        stats.stop = gltflod::SimplifyStop::kSeams;
        gltflod::ShortChain why = gltflod::explainShortChain(c, targets, {level(500, 0.01f)}, kept, stats, 1.0f);
        CHECK(why.reason == "seams");
        CHECK(why.detail ==
              "LOD1 500 triangles; no legal collapse below 500 triangles: 4 of the 10 remaining vertices are on attribute "
              "seams (texture chart, material, skin or morph borders)");
        stats.stop = gltflod::SimplifyStop::kTopology;
        why = gltflod::explainShortChain(c, targets, {level(500, 0.01f)}, kept, stats, 1.0f);
        CHECK(why.reason == "topology");
        CHECK(why.detail.find("; the rest is held by the topology") != std::string::npos);
    }
    SUBCASE("the simplifier's cliff rule held the chain") {
        // A level repeated with ratio_capped: the simplifier found no collapse within its cap.
        // The first step's cap is 1 % (SimplifyOptions::first_level_error), whatever the pixel
        // error and viewport; after a level with an error, ratio x that error.
        c.max_error_ratio = 3.0f;
        c.pixel_error = 1.0f;
        c.viewport_height = 100;  // 1 px is 1 % of the diagonal here: no floor under the ratio
        LodLevel held = level(1000, 0.0f);
        held.ratio_capped = true;
        gltflod::KeptLevels none;
        gltflod::ShortChain why = gltflod::explainShortChain(c, targets, {held}, none, stats, 1.0f);
        CHECK(why.reason == "error_ratio");
        CHECK(why.detail ==
              "no level; no collapse was left that keeps the first level within 1% of the mesh's bounding-box diagonal "
              "from the original, the cap of a chain's first step under --max-error-ratio (gltfpack's default error "
              "limit is 1 % too)");
        gltflod::KeptLevels one;
        one.levels = {0};
        LodLevel again = level(500, 0.0f);
        again.ratio_capped = true;
        why = gltflod::explainShortChain(c, targets, {level(500, 0.0f), again}, one, stats, 1.0f);
        CHECK(why.detail.find("LOD1 500 triangles; no collapse was left that keeps the next level (the first with a "
                              "measurable error) within 1% of") == 0);
        again.error = 0.01f;
        why = gltflod::explainShortChain(c, targets, {level(500, 0.01f), again}, one, stats, 1.0f);
        CHECK(why.reason == "error_ratio");
        CHECK(why.detail ==
              "LOD1 500 triangles; no collapse was left that keeps the next level's error within 3.00 times the "
              "previous level's (--max-error-ratio)");
        // A kept level the rule held above its target is not why the chain ends: here the
        // simplifier stopped at the error cap after LOD2 (Fox: LOD1 held at 300 of 288, LOD3 at 132
        // by the 5 % cap, was reported as "error_ratio").
        LodLevel first = level(600, 0.01f);
        first.ratio_capped = true;
        gltflod::KeptLevels two;
        two.levels = {0, 1};
        stats.stop = gltflod::SimplifyStop::kErrorCap;
        why = gltflod::explainShortChain(c, targets, {first, level(250, 0.03f), level(250, 0.03f)}, two, stats, 1.0f);
        CHECK(why.reason == "error_cap");
        CHECK(why.detail ==
              "LOD1 600, LOD2 250 triangles; the simplifier stopped at 250 triangles, where every collapse left would "
              "move the surface by more than the error cap of 5% of the bounding-box diagonal (--max-error)");
    }
    SUBCASE("targets below --min-triangles") {
        gltflod::KeptLevels kept;
        c.min_triangles = 200;
        gltflod::ShortChain why = gltflod::explainShortChain(c, targets, {}, kept, stats, 1.0f);
        CHECK(why.reason == "min_triangles");
        CHECK(why.detail == "no level; the other targets are below --min-triangles 200 (3 targets)");
    }
}

TEST_CASE("lod chain: MSFT_screencoverage") {
    // coverage[i] = min(1, 2 r f / max(e[i+1], 1e-6 r)), 4 significant digits, then 0; f = pixel
    // error / viewport height (here 1/1000).
    const double f = 1e-3;
    CHECK(gltflod::screenCoverage({}, 1.0f, f) == std::vector<double>{0.0});
    CHECK(gltflod::screenCoverage({0.001f, 0.01f}, 1.0f, f) == std::vector<double>{1.0, 0.2, 0.0});  // 2 clamped to 1
    CHECK(gltflod::screenCoverage({0.002f}, 0.5f, f) == std::vector<double>{0.5, 0.0});
    // Linear in the pixel error and in 1 / viewport height: 1 px at 1080 px.
    CHECK(gltflod::screenCoverage({0.01f}, 1.0f, 1.0 / 1080) == std::vector<double>{0.1852, 0.0});
    CHECK(gltflod::screenCoverage({0.01f}, 1.0f, 2.0 / 1080) == std::vector<double>{0.3704, 0.0});
    // Equal values (equal errors, or several clamped to 1) are pushed 10% apart: strictly decreasing.
    CHECK(gltflod::screenCoverage({0.01f, 0.01f, 0.01f}, 1.0f, f) == std::vector<double>{0.2, 0.18, 0.162, 0.0});
    CHECK(gltflod::screenCoverage({0.0001f, 0.0005f}, 1.0f, f) == std::vector<double>{1.0, 0.9, 0.0});
    // An exactly planar level (error 0) is capped at 1e-6 r, then clamped.
    CHECK(gltflod::screenCoverage({0.0f}, 1.0f, f) == std::vector<double>{1.0, 0.0});
    // A mesh without extent is taken as radius 1.
    CHECK(gltflod::screenCoverage({0.004f}, 0.0f, f) == std::vector<double>{0.5, 0.0});
}

namespace {

// How the two readers that use MSFT_screencoverage pick a level.
// three.js, takahirox/three-gltf-extensions loaders/MSFT_lod/MSFT_lod.js: the values are used only
// when there are ids.length + 1 of them; level L >= 1 is added to a THREE.LOD at distance
// 1 / coverage[L - 1] (LOD0 at 0), and THREE.LOD.update shows the last level whose distance the
// camera distance reaches. -1 when the plugin would ignore the values.
int threeJsLevel(const std::vector<double>& coverage, size_t ids, double camera_distance) {
    if (coverage.size() != ids + 1) return -1;
    int shown = 0;
    for (size_t level = 1; level <= ids; ++level)
        if (camera_distance >= 1.0 / coverage[level - 1]) shown = int(level);
        else break;
    return shown;
}
// UnityGLTF, Runtime/Scripts/SceneImporter/ImporterLODs.cs: coverage[i] becomes LOD i's
// screenRelativeTransitionHeight; Unity's LODGroup shows the first LOD whose transition height the
// object's screen-relative height reaches (the last, 0, is never culled).
size_t unityLevel(const std::vector<double>& coverage, double relative_height) {
    for (size_t i = 0; i < coverage.size(); ++i)
        if (relative_height >= coverage[i]) return i;
    return coverage.size() - 1;
}

}  // namespace

TEST_CASE("lod chain: MSFT_screencoverage as three.js's MSFT_lod plugin and UnityGLTF read it") {
    // A bunny-like chain: radius 0.12, level errors growing from 0.0002 to 0.01 (mesh units),
    // 1 pixel at 1080 pixels.
    const float r = 0.12f;
    const std::vector<float> errors = {0.0002f, 0.0006f, 0.002f, 0.01f};
    const double pixels = 1.0, height = 1080.0;
    const std::vector<double> cov = gltflod::screenCoverage(errors, r, pixels / height);
    REQUIRE(cov.size() == errors.size() + 1);
    for (size_t i = 0; i + 1 < cov.size(); ++i) {
        CHECK(cov[i] > 0.0);
        CHECK(cov[i] <= 1.0);
        CHECK(cov[i] > cov[i + 1]);
    }
    CHECK(cov.back() == 0.0);

    // three.js: the plugin reads the values (count ids + 1), every level gets a finite distance,
    // the distances grow, and a camera closer than 1 unit shows LOD0 (the old area values put
    // LOD1 at 0.32 units on the bunny).
    CHECK(threeJsLevel(cov, errors.size(), 0.0) == 0);
    CHECK(threeJsLevel(cov, errors.size(), 0.99) == 0);
    for (size_t level = 1; level <= errors.size(); ++level) {
        double d = 1.0 / cov[level - 1];
        CHECK(std::isfinite(d));
        CHECK(d >= 1.0);
        CHECK(threeJsLevel(cov, errors.size(), d) == int(level));
    }
    CHECK(threeJsLevel(cov, errors.size(), 1e9) == int(errors.size()));

    // Unity: an object spanning the whole viewport height shows LOD0 (the old values needed it
    // to span three screens); and at any screen height the level shown has at most `pixels` of
    // projected error, error e spanning e * h / (2 r) of the viewport height.
    CHECK(unityLevel(cov, 1.0) == 0);
    for (double h = 1.0; h > 1e-4; h *= 0.93) {
        size_t level = unityLevel(cov, h);
        double e = level == 0 ? 0.0 : double(errors[level - 1]);
        CHECK_MESSAGE(e * h / (2.0 * r) * height <= pixels * 1.0005, "height " << h << " shows LOD" << level);
        // And it is the coarsest such level, but where a value was clamped to 1 (at full height
        // LOD0 shows) or pushed 10% below an equal one.
        if (level < errors.size() && cov[level] < 1.0) CHECK(double(errors[level]) * h / (2.0 * r) * height > pixels * 0.9995);
    }
}
