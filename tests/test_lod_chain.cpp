// The level chain's pure functions (src/gltf/lod_chain.cpp) with exact expectations: which
// triangle targets a mesh gets, which simplified levels make the chain, how many were asked and
// why a chain is short, and the MSFT_screencoverage values.
#include "lod.h"

#include <doctest/doctest.h>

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
    SUBCASE("targets below --min-triangles") {
        gltflod::KeptLevels kept;
        c.min_triangles = 200;
        gltflod::ShortChain why = gltflod::explainShortChain(c, targets, {}, kept, stats, 1.0f);
        CHECK(why.reason == "min_triangles");
        CHECK(why.detail == "no level; the other targets are below --min-triangles 200 (3 targets)");
    }
}

TEST_CASE("lod chain: MSFT_screencoverage") {
    // coverage[i] = (2 r / 1000 / max(e[i+1], 1e-6 r))^2, 4 significant digits, then 0.
    CHECK(gltflod::screenCoverage({}, 1.0f) == std::vector<double>{0.0});
    CHECK(gltflod::screenCoverage({0.001f, 0.01f}, 1.0f) == std::vector<double>{4.0, 0.04, 0.0});
    CHECK(gltflod::screenCoverage({0.002f}, 0.5f) == std::vector<double>{0.25, 0.0});
    // Equal errors are pushed 10% apart so that the values strictly decrease.
    CHECK(gltflod::screenCoverage({0.01f, 0.01f, 0.01f}, 1.0f) == std::vector<double>{0.04, 0.036, 0.0324, 0.0});
    // An exactly planar level (error 0) is capped at 1e-6 r: (2e-3 / 1e-6)^2.
    CHECK(gltflod::screenCoverage({0.0f}, 1.0f) == std::vector<double>{4e6, 0.0});
    // A mesh without extent is taken as radius 1.
    CHECK(gltflod::screenCoverage({0.001f}, 0.0f) == std::vector<double>{4.0, 0.0});
}
