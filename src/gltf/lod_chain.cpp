// Level targets, which simplified levels make the chain, and MSFT_screencoverage.
#include "lod.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace gltflod {
namespace {

// Four significant digits keep the JSON readable; the values are thresholds, not measurements.
double round4(double v) {
    char text[32];
    snprintf(text, sizeof(text), "%.4g", v);
    return strtod(text, nullptr);
}

}  // namespace

std::vector<uint32_t> levelTargets(const LodOptions& options, uint32_t triangles) {
    std::vector<double> wanted;
    if (!options.triangles.empty()) {
        for (uint32_t t : options.triangles) wanted.push_back(t);
    } else if (!options.ratios.empty()) {
        for (float r : options.ratios) wanted.push_back(std::round(double(triangles) * r));
    } else {
        double f = 1.0;
        for (uint32_t k = 1; k <= options.levels; ++k) {
            f *= options.ratio;
            wanted.push_back(std::round(double(triangles) * f));
        }
    }
    std::sort(wanted.begin(), wanted.end(), [](double a, double b) { return a > b; });
    std::vector<uint32_t> out;
    uint32_t floor = std::max<uint32_t>(options.min_triangles, 1);
    for (double w : wanted) {
        if (w >= triangles || w < floor) continue;  // not below the mesh, or too small
        if (!out.empty() && uint32_t(w) >= out.back()) continue;
        out.push_back(uint32_t(w));
    }
    return out;
}

KeptLevels keptLevels(const std::vector<LodLevel>& levels, uint32_t input_triangles, float bbox_diagonal,
                      const LodOptions& options) {
    KeptLevels kept;
    uint32_t previous = input_triangles;
    for (size_t k = 0; k < levels.size(); ++k) {
        const LodLevel& l = levels[k];
        float relative = bbox_diagonal > 0 ? l.error / bbox_diagonal : 0.0f;
        // The first level over the limit ends the chain: a coarser one would only be used farther
        // away, where the finer one over the limit would already have been needed.
        if (options.max_error > 0 && relative > options.max_error) {
            kept.cut = k;
            break;
        }
        // A simplifier that got stuck repeats a level; a repeat adds nothing.
        if (l.triangle_count >= previous || l.triangle_count < std::max<uint32_t>(options.min_triangles, 1)) continue;
        // The cliff rule, on the measured errors (the simplifier kept to it on its own estimate):
        // a level more than max_error_ratio x the previous kept one ends the chain (a bound, x
        // the previous lower bound; an estimate, x the previous error). After a level with no
        // measurable error the next is capped as a first level is, by the simplifier.
        if (options.max_error_ratio > 0 && !kept.levels.empty() &&
            levels[kept.levels.back()].error > kFreeLevelError * bbox_diagonal &&
            l.error > options.max_error_ratio * cliffBasis(levels[kept.levels.back()], l) * 1.0001f) {
            kept.cut = k;
            kept.ratio_cut = true;
            break;
        }
        kept.levels.push_back(k);
        previous = l.triangle_count;
    }
    return kept;
}

uint32_t levelsAsked(const LodOptions& options, uint32_t triangles) {
    if (!options.triangles.empty()) {
        uint32_t n = 0;
        for (uint32_t t : options.triangles) n += t < triangles ? 1 : 0;
        return n;
    }
    if (!options.ratios.empty()) return uint32_t(options.ratios.size());
    return options.levels;
}

namespace {

std::string percent(double v) {
    char text[32];
    snprintf(text, sizeof(text), "%.3g%%", 100.0 * v);
    return text;
}

}  // namespace

ShortChain explainShortChain(const LodOptions& options, const std::vector<uint32_t>& targets,
                             const std::vector<LodLevel>& levels, const KeptLevels& kept, const SimplifyStats& stats,
                             float bbox_diagonal) {
    ShortChain out;
    std::string made = kept.levels.empty() ? "no level" : "";
    for (size_t i = 0; i < kept.levels.size(); ++i)
        made += std::string(i ? ", " : "") + "LOD" + std::to_string(i + 1) + " " +
                std::to_string(levels[kept.levels[i]].triangle_count);
    if (!kept.levels.empty()) made += " triangles";
    if (stats.stop == SimplifyStop::kOverlap) {
        out.reason = "overlap";
        out.detail = made + "; not simplified: its faces overlap so much that a nearest-face query reads " +
                     std::to_string(stats.probe_distances / kOverlapProbes) + " of them on average (" +
                     std::to_string(overlapProbeMean(stats.input_triangles - stats.degenerate_input - stats.duplicate_input)) +
                     " at most at its size; a sound mesh reads a few dozen), " +
                     "which would make measuring its levels take time quadratic in its size (vertices far from the " +
                     "rest, as corrupt data has)";
    } else if (kept.cut < levels.size() && kept.ratio_cut) {
        const LodLevel& l = levels[kept.cut];
        const LodLevel& p = levels[kept.levels.back()];
        out.reason = "error_ratio";
        out.detail = made + "; the next level (" + std::to_string(l.triangle_count) + " triangles) would be " +
                     percent(bbox_diagonal > 0 ? l.error / bbox_diagonal : 0.0) + " of the mesh's bounding-box diagonal from the original, " +
                     "more than " + std::to_string(options.max_error_ratio).substr(0, 4) + " times the previous level's " +
                     percent(bbox_diagonal > 0 ? cliffBasis(p, l) / bbox_diagonal : 0.0) +
                     (l.error_bounded ? " (the least its error can be)" : "") + " (--max-error-ratio)";
    } else if (std::any_of(levels.begin() + long(std::min(levels.size(), kept.levels.empty() ? 0 : kept.levels.back() + 1)),
                           levels.end(), [&](const LodLevel& l) {
                               return l.ratio_capped &&
                                      (kept.levels.empty() || l.triangle_count >= levels[kept.levels.back()].triangle_count);
                           })) {
        // The simplifier's own cliff rule: a level after the last one kept could not lose a
        // triangle without its error passing the ratio, so it repeated that level (a kept level
        // that the rule held above its target says nothing about why the chain ends). With no level
        // kept, or after one with no measurable error, the cap was the first step's
        // (SimplifyOptions::first_level_error).
        out.reason = "error_ratio";
        bool first = kept.levels.empty() || !(levels[kept.levels.back()].error > kFreeLevelError * bbox_diagonal);
        if (first) {
            float cap = SimplifyOptions{}.first_level_error;
            out.detail = made + "; no collapse was left that keeps the " +
                         (kept.levels.empty() ? std::string("first level") : "next level (the first with a measurable error)") +
                         " within " + percent(cap) + " of the mesh's bounding-box diagonal from the original, the cap of a " +
                         "chain's first step under --max-error-ratio (gltfpack's default error limit is 1 % too)";
        } else {
            out.detail = made + "; no collapse was left that keeps the next level's error within " +
                         std::to_string(options.max_error_ratio).substr(0, 4) + " times the previous level's (--max-error-ratio)";
        }
    } else if (kept.cut < levels.size()) {
        const LodLevel& l = levels[kept.cut];
        out.reason = "error_cap";
        out.detail = made + "; the next level (" + std::to_string(l.triangle_count) + " triangles) would be " +
                     percent(bbox_diagonal > 0 ? l.error / bbox_diagonal : 0.0) +
                     " of the bounding-box diagonal from the original, above the error cap of " +
                     percent(options.max_error) + " (--max-error)";
    } else if (stats.stop == SimplifyStop::kErrorCap) {
        uint32_t reached = levels.empty() ? 0 : levels.back().triangle_count;
        out.reason = "error_cap";
        out.detail = made + "; the simplifier stopped at " + std::to_string(reached) +
                     " triangles, where every collapse left would move the surface by more than the error cap of " +
                     percent(options.max_error) + " of the bounding-box diagonal (--max-error)";
    } else if (stats.stop != SimplifyStop::kReached) {
        uint32_t reached = levels.empty() ? 0 : levels.back().triangle_count;
        out.reason = stats.stop == SimplifyStop::kSeams ? "seams" : "topology";
        out.detail = made + "; no legal collapse below " + std::to_string(reached) + " triangles: " +
                     std::to_string(stats.stuck_on_seams) + " of the " + std::to_string(stats.stuck_vertices) +
                     " remaining vertices are on attribute seams (texture chart, material, skin or morph borders)" +
                     (stats.stop == SimplifyStop::kSeams
                          ? ""
                          : "; the rest is held by the topology (borders, non-manifold edges, or collapses that "
                            "would fold or break the surface)");
    } else {
        out.reason = "min_triangles";
        out.detail = made + "; the other targets are below --min-triangles " + std::to_string(options.min_triangles) +
                     " (" + std::to_string(targets.size()) + " targets)";
    }
    return out;
}

// MSFT_screencoverage[i] is the smallest screen coverage at which LOD i is still shown, coverage
// being the fraction of the viewport height that the bounding sphere's diameter spans: a linear
// measure, as UnityGLTF feeds it to Unity's LODGroup (screenRelativeTransitionHeight). We switch
// from level i to level i+1 once level i+1's error, projected on the screen, is at most
// `pixel_fraction` of the viewport height (--pixel-error pixels at --viewport-height pixels). With
// the mesh's bounding sphere of radius r covering a fraction s of the viewport height, an error e
// in mesh units spans e * s / (2 r) of it, so level i+1 is acceptable when s <= 2 r f / e_{i+1}:
//     coverage[i] = min(1, 2 r f / max(e_{i+1}, 1e-6 r))   for i < n,   coverage[n] = 0.
// Clamped to 1: a level that is acceptable even when the object fills the viewport height takes
// over from there. Errors are nondecreasing along a chain, so the values decrease; equal values
// (equal errors, or several clamped to 1) are pushed apart by 10% so they strictly decrease.
std::vector<double> screenCoverage(const std::vector<float>& level_errors, float bounding_radius, double pixel_fraction) {
    double r = bounding_radius > 0 ? bounding_radius : 1.0;
    std::vector<double> out;
    for (size_t i = 0; i < level_errors.size(); ++i) {
        double e = std::max(double(level_errors[i]), 1e-6 * r);
        double v = round4(std::min(1.0, 2.0 * r * pixel_fraction / e));
        if (!out.empty() && v >= out.back()) v = round4(out.back() * 0.9);
        out.push_back(v);
    }
    out.push_back(0.0);
    return out;
}

}  // namespace gltflod
