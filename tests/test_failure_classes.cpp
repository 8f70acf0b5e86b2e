// Issue 18's failure classes on generated meshes (samples/make_samples.cpp, f1-f6): a thin post on
// a base, a bevelled slab, a box with a doorway, a separate-shell "robot head", a finned part and a
// brush-style room. Each runs through the command line as a user would, and its levels are read
// back and measured against LOD0 with the library's own shape metrics. At the end, one corpus
// model's chain against the cliff rule (issue 18, point 3).
//
// Two regimes:
//   - defaults: every shape has a lossless minimum (coplanar faces merged, collinear rows dropped),
//     and the chain goes there first: its levels measure 0 (Hausdorff) until the first lossy one,
//     which the cliff rule caps as a first level (1 % of the diagonal, gltfpack's default limit);
//     the slab and the doorway have nothing lossy within that and must end at their minimum
//     counts, worked out by hand below;
//   - forced (--max-error-ratio 0, 6 levels): lossy levels. No level may fold (foldedArea, 16
//     samples a face: the surface-orientation rule checks the same points and allows 0.25 % of
//     the input's area), open a border, lose a shell, or lose three quarters of a shell's volume.
#include "e2e.h"
#include "gltf_oracle.h"
#include "gltflod.h"

#include <doctest/doctest.h>

#include <map>
#include <numeric>

using namespace e2e;

namespace {

struct LevelMesh {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    gltflod::MeshView view() const { return {positions.data(), positions.size() / 3, 12, indices.data(), indices.size()}; }
};

// Every mesh of an output (mesh 0 is LOD0 for a one-mesh sample, mesh k its LODk), one primitive each.
std::vector<LevelMesh> readLevels(const std::string& path) {
    Gltf g(path);
    std::vector<LevelMesh> out;
    for (const Json& m : g.arr("meshes")) {
        LevelMesh lm;
        for (const Json& prim : m["primitives"]) {
            AccessorData pos = g.accessor(prim["attributes"]["POSITION"]);
            REQUIRE(pos.component_type == 5126);
            uint32_t base = uint32_t(lm.positions.size() / 3);
            for (size_t i = 0; i < pos.count; ++i)
                for (size_t c = 0; c < 3; ++c) lm.positions.push_back(pos.floatAt(i, c));
            for (uint32_t i : g.triangles(prim)) lm.indices.push_back(base + i);
        }
        out.push_back(std::move(lm));
    }
    return out;
}

// Shells: components of faces through shared positions (bit-identical), with their signed
// volumes and box centres (to match a level's shells with the input's).
struct Shell {
    double volume = 0;
    double centre[3] = {0, 0, 0};
};

std::vector<Shell> shellsOf(const LevelMesh& m) {
    std::map<std::array<float, 3>, uint32_t> ids;
    std::vector<uint32_t> weld(m.positions.size() / 3);
    for (size_t v = 0; v < weld.size(); ++v)
        weld[v] = ids.emplace(std::array<float, 3>{m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]}, uint32_t(ids.size())).first->second;
    std::vector<uint32_t> parent(ids.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    for (size_t f = 0; f + 2 < m.indices.size(); f += 3)
        for (int k = 1; k < 3; ++k) parent[find(weld[m.indices[f + k]])] = find(weld[m.indices[f]]);
    std::map<uint32_t, size_t> index;
    std::vector<Shell> shells;
    std::vector<std::array<double, 6>> box;
    for (size_t f = 0; f + 2 < m.indices.size(); f += 3) {
        uint32_t r = find(weld[m.indices[f]]);
        auto it = index.emplace(r, shells.size()).first;
        if (it->second == shells.size()) shells.emplace_back(), box.push_back({1e30, 1e30, 1e30, -1e30, -1e30, -1e30});
        const float* p[3];
        for (int k = 0; k < 3; ++k) p[k] = &m.positions[3 * size_t(m.indices[f + k])];
        Shell& s = shells[it->second];
        s.volume += (double(p[0][0]) * (double(p[1][1]) * p[2][2] - double(p[1][2]) * p[2][1]) +
                     double(p[0][1]) * (double(p[1][2]) * p[2][0] - double(p[1][0]) * p[2][2]) +
                     double(p[0][2]) * (double(p[1][0]) * p[2][1] - double(p[1][1]) * p[2][0])) / 6.0;
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) {
                box[it->second][a] = std::min(box[it->second][a], double(p[k][a]));
                box[it->second][3 + a] = std::max(box[it->second][3 + a], double(p[k][a]));
            }
    }
    for (size_t i = 0; i < shells.size(); ++i)
        for (int a = 0; a < 3; ++a) shells[i].centre[a] = 0.5 * (box[i][a] + box[i][3 + a]);
    return shells;
}

// Runs the command line on a sample and reads its levels back (at least LOD0 and one level).
std::vector<LevelMesh> runLevels(const char* sample_name, const std::string& options) {
    TempDir tmp;
    std::string out = tmp / "out.glb";
    Run r = runOn(sample(sample_name), options + " -o " + quote(out) + " -q");
    INFO(r.out);
    REQUIRE(r.code == 0);
    std::vector<LevelMesh> levels = readLevels(out);
    REQUIRE(levels.size() >= 2);
    return levels;
}

const char* const kFailureSamples[] = {"post_on_base.glb", "door_box.glb", "bevelled_slab.glb",
                                       "robot_head.glb", "finned_part.glb", "brush_room.glb"};

}  // namespace

TEST_CASE("failure classes: at the defaults the levels are lossless down to the first lossy one, which stays within 1 %, and the slab and the doorway end at their minimum") {
    // The minimum of each, by hand. Slab: top 2, bottom 2, four walls and four chamfers 2 each = 20.
    // Door box: front and back are U-shaped octagons (6 each), the floor two rectangles (4), the top
    // 2, the ends 4, the jambs 4 and the lintel 2 = 28.
    const std::map<std::string, size_t> minimum = {{"bevelled_slab.glb", 20}, {"door_box.glb", 28}};
    for (const char* sample_name : kFailureSamples) {
        std::string name = sample_name;
        CAPTURE(name);
        std::vector<LevelMesh> levels = runLevels(sample_name, "--levels 6");
        bool lossless = true;  // so far
        for (size_t k = 1; k < levels.size(); ++k) {
            CAPTURE(k);
            gltflod::SurfaceDeviation d = gltflod::compareSurfaces(levels[0].view(), levels[k].view());
            if (lossless && d.hausdorff_pct >= 1e-4) {
                lossless = false;
                // The first lossy level: within the first level's cap (the reported error bounds
                // the Hausdorff distance from above, and the cap applies to it).
                CHECK(d.hausdorff_pct < 1.0);
            }
            // No level folds, lossy or not (the forced case below holds the other shape bars).
            gltflod::FoldedArea folds = gltflod::foldedArea(levels[0].view(), levels[k].view());
            CHECK(folds.folded_area <= 0.0025 * 1.05 * folds.original_area);
        }
        auto it = minimum.find(name);
        if (it != minimum.end()) CHECK(levels.back().indices.size() / 3 == it->second);
    }
}

TEST_CASE("failure classes: forced lossy levels neither fold, open, lose a shell nor flatten one") {
    for (const char* sample_name : kFailureSamples) {
        std::string name = sample_name;
        CAPTURE(name);
        std::vector<LevelMesh> levels = runLevels(sample_name, "--levels 6 --max-error-ratio 0");
        std::vector<Shell> input = shellsOf(levels[0]);
        for (size_t k = 1; k < levels.size(); ++k) {
            CAPTURE(k);
            CAPTURE(levels[k].indices.size() / 3);
            // The surface-orientation rule lets a run leave folded samples over at most 0.25 % of
            // the input's area (its allowance), measured at these very samples (5 % for the tie
            // tolerance, which differs: 1e-5 of the diagonal there, 1e-9 here).
            gltflod::FoldedArea folds = gltflod::foldedArea(levels[0].view(), levels[k].view());
            CHECK(folds.folded_area <= 0.0025 * 1.05 * folds.original_area);
            gltflod::BorderEdges borders = gltflod::newBorderEdges(levels[0].view(), levels[k].view());
            CHECK(borders.new_border_edges == 0);
            std::vector<Shell> shells = shellsOf(levels[k]);
            REQUIRE(shells.size() == input.size());
            // A shell keeps a quarter of its volume: below the count that keeps every shell intact
            // (the robot head's 112), coarse shapes take over (an octagonal post turned into a
            // triangular prism keeps 46 %, a box cut to a wedge 50 %), but a flattened slab, a
            // needle or a shell folded flat keeps next to nothing. With fewer than 12 triangles a
            // shell (a box's count), some shell must go flat, and the bar does not apply.
            if (levels[k].indices.size() / 3 < 12 * input.size()) continue;
            for (const Shell& s : input) {
                const Shell* best = nullptr;
                double best_d = 1e30;
                for (const Shell& t : shells) {
                    double d = 0;
                    for (int a = 0; a < 3; ++a) d += (s.centre[a] - t.centre[a]) * (s.centre[a] - t.centre[a]);
                    if (d < best_d) best_d = d, best = &t;
                }
                REQUIRE(best);
                CAPTURE(s.volume);
                CHECK(best->volume / s.volume >= 0.25);
            }
        }
    }
}

// The cliff rule as the shape bench measures it, on a corpus model whose levels are all budget
// estimates of the level bound: CesiumMan's LOD2 was 3.21x its LOD1 (compareSurfaces' Hausdorff)
// while their estimates were 2.76x apart, because the bound never measured LOD2's farthest point,
// a level edge's midpoint (metrics.cpp, boundBoth's first measuring of every level face).
TEST_CASE("failure classes: CesiumMan's chain has no step over 3x in measured Hausdorff distance" * doctest::test_suite("corpus")) {
    const std::string model = kModels + "/gltf/CesiumMan/glTF-Binary/CesiumMan.glb";
    if (!corpusPresent()) {
        MESSAGE("skipped: " << model << " is absent");
        return;
    }
    TempDir tmp;
    std::string out = tmp / "out.glb";
    Run r = runOn(model, "--levels 4 -o " + quote(out) + " -q");
    INFO(r.out);
    REQUIRE(r.code == 0);
    std::vector<LevelMesh> levels = readLevels(out);  // one mesh: meshes[k] is LODk
    REQUIRE(levels.size() == 5);
    double previous = 0;
    for (size_t k = 1; k < levels.size(); ++k) {
        CAPTURE(k);
        gltflod::MetricOptions dense;  // 4x Metro's density: the default's 10 a face found 2.97x
        dense.samples_per_face = 40;
        double h = gltflod::compareSurfaces(levels[0].view(), levels[k].view(), dense).hausdorff_pct;
        MESSAGE("CesiumMan LOD" << k << ": " << levels[k].indices.size() / 3 << " triangles, Hausdorff " << h << " %");
        if (previous > 1e-3) CHECK(h <= 3.0 * previous);
        previous = h;
    }
}
