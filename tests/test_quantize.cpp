// The compression steps' pure functions (src/gltf/quantize.cpp, compress.cpp) with exact
// expectations: skin weight rounding, mesh groups and their merging by skin, and the position grid.
#include "compress.h"

#include <doctest/doctest.h>

#include <cmath>
#include <vector>

using gltflod::Json;
using gltflod::MeshGroup;

TEST_CASE("quantize: skin weights keep their sum (largest remainder)") {
    std::vector<long> q;
    SUBCASE("rounded down, then the missing units to the largest fractions, ties in order") {
        // 127.5, 63.75, 63.75, 0: 253 after rounding down; the two .75 get the two missing units.
        gltflod::roundWeights({0.5f, 0.25f, 0.25f, 0.0f}, 255.0, q);
        CHECK(q == std::vector<long>{127, 64, 64, 0});
        gltflod::roundWeights({1.0f, 0.0f, 0.0f, 0.0f}, 255.0, q);
        CHECK(q == std::vector<long>{255, 0, 0, 0});
        // Three equal thirds of 255 = 85 each, no remainder.
        gltflod::roundWeights({1.0f / 3, 1.0f / 3, 1.0f / 3, 0.0f}, 255.0, q);
        CHECK(q == std::vector<long>{85, 85, 85, 0});
    }
    SUBCASE("all sets of a vertex together (WEIGHTS_0 and WEIGHTS_1)") {
        // x 4095: 2047.5, 1023.75, 511.875, 255.9375 x 2 are 4091 after rounding down; the four
        // missing units go to the largest fractions (the .9375 ones, .875, .75), not to the .5.
        gltflod::roundWeights({0.5f, 0.25f, 0.125f, 0.0625f, 0.0625f, 0.0f, 0.0f, 0.0f}, 4095.0, q);
        CHECK(q == std::vector<long>{2047, 1024, 512, 256, 256, 0, 0, 0});
    }
    SUBCASE("a few ulps outside [0, 1] are on the grid and round onto its ends") {
        const float above = std::nextafter(1.0f, 2.0f), below = -std::nextafter(0.0f, 1.0f);
        CHECK(gltflod::weightOnGrid(above));
        CHECK(gltflod::weightOnGrid(below));
        CHECK_FALSE(gltflod::weightOnGrid(1.001f));
        CHECK_FALSE(gltflod::weightOnGrid(-0.001f));
        gltflod::roundWeights({above, below, 0.0f, 0.0f}, 255.0, q);
        CHECK(q == std::vector<long>{255, 0, 0, 0});
        gltflod::roundWeights({above, 0.5f, 0.0f, 0.0f}, 4095.0, q);  // not a unit sum: nearest
        CHECK(q == std::vector<long>{4095, 2048, 0, 0});
    }
    SUBCASE("weights that do not sum to one are rounded value by value") {
        gltflod::roundWeights({0.2f, 0.2f, 0.0f, 0.0f}, 255.0, q);
        CHECK(q == std::vector<long>{51, 51, 0, 0});
    }
}

TEST_CASE("compress: every mesh in one group") {
    Json json = Json::parse(R"({"meshes": [{}, {}, {}, {}]})");
    CHECK(gltflod::allGroups(json, {{0, 2}}) == std::vector<MeshGroup>{{0, 2}, {1}, {3}});
    CHECK(gltflod::allGroups(json, {}) == std::vector<MeshGroup>{{0}, {1}, {2}, {3}});
    CHECK(gltflod::allGroups(Json::object(), {}).empty());
}

TEST_CASE("quantize: groups shown with one skin are merged (skin grouping)") {
    // Meshes 0 and 1 are one group (a mesh and its LOD), mesh 2 shares skin 0 with it, mesh 3 has
    // skin 1, mesh 4 no skin.
    Json json = Json::parse(R"({
        "meshes": [{}, {}, {}, {}, {}],
        "skins": [{"joints": [0]}, {"joints": [0]}],
        "nodes": [{"mesh": 0, "skin": 0}, {"mesh": 2, "skin": 0}, {"mesh": 3, "skin": 1}, {"mesh": 4}, {"mesh": 1, "skin": 0}]
    })");
    std::vector<MeshGroup> groups = {{0, 1}, {2}, {3}, {4}};
    CHECK(gltflod::mergeBySkin(json, groups) == std::vector<MeshGroup>{{0, 1, 2}, {3}, {4}});
    // Two skins that meet in one group join all their groups.
    json["nodes"].push_back(Json::parse(R"({"mesh": 3, "skin": 0})"));
    CHECK(gltflod::mergeBySkin(json, groups) == std::vector<MeshGroup>{{0, 1, 2, 3}, {4}});
    // Without skins nothing merges.
    json.erase("skins");
    CHECK(gltflod::mergeBySkin(json, groups) == groups);
}

TEST_CASE("quantize: the position grid and quantized positions") {
    std::vector<float> p = {-1.0f, 2.0f, 0.5f, 3.0f, 2.5f, 0.0f, 0.25f, 4.0f, -2.0f, 1.0f, 1.0f, 1.0f};
    for (bool normalized : {false, true}) {
        gltflod::PositionGrid g = gltflod::positionGrid(p.data(), 4, 12, 14, normalized);
        CHECK(g.offset[0] == -1.0f);
        CHECK(g.offset[1] == 1.0f);
        CHECK(g.offset[2] == -2.0f);
        CHECK(g.range == 4.0f);
        std::vector<uint16_t> q = gltflod::quantizePositions(p.data(), 4, 12, g);
        REQUIRE(q.size() == 16);
        const double step = 4.0 / 16383.0;
        for (size_t i = 0; i < 4; ++i) {
            CHECK(q[i * 4 + 3] == 0);
            for (size_t k = 0; k < 3; ++k) {
                CHECK(q[i * 4 + k] <= 16383);
                double decoded = (normalized ? q[i * 4 + k] / 65535.0 : double(q[i * 4 + k])) * g.node_scale + g.offset[k];
                CHECK(std::fabs(decoded - p[i * 3 + k]) <= step / 2 + 1e-5);
            }
        }
    }
    // round((p - offset) * (2^14 - 1) / range): the extremes land on 0 and 16383, halves round up.
    gltflod::PositionGrid g = gltflod::positionGrid(p.data(), 4, 12);
    std::vector<uint16_t> q = gltflod::quantizePositions(p.data(), 4, 12, g);
    CHECK(q == std::vector<uint16_t>{0, 4096, 10239, 0, 16383, 6144, 8192, 0, 5120, 12287, 0, 0, 8192, 0, 12287, 0});
    float one[3] = {1.0f, 2.0f, 3.0f};
    gltflod::PositionGrid single = gltflod::positionGrid(one, 1, 12);
    CHECK(gltflod::quantizePositions(one, 1, 12, single) == std::vector<uint16_t>{0, 0, 0, 0});
}
