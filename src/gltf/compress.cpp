// Output compression: the order of the steps (contract in compress.h).
#include "compress.h"

#include <algorithm>
#include <cmath>

namespace gltflod {

std::vector<MeshGroup> allGroups(const Json& json, const std::vector<MeshGroup>& groups) {
    size_t mesh_count = json.contains("meshes") ? json["meshes"].size() : 0;
    std::vector<MeshGroup> all;
    std::vector<uint8_t> grouped(mesh_count, 0);
    for (const MeshGroup& g : groups) {
        all.push_back(g);
        for (int64_t m : g) grouped[size_t(m)] = 1;
    }
    for (size_t m = 0; m < mesh_count; ++m)
        if (!grouped[m]) all.push_back({int64_t(m)});
    return all;
}

void roundWeights(const std::vector<float>& w, double steps, std::vector<long>& q) {
    // Clamped first: weightOnGrid lets a few ulps past [0, 1] through.
    auto scaled = [&](size_t k) { return std::min(1.0, std::max(0.0, double(w[k]))) * steps; };
    double sum = 0;
    for (float x : w) sum += x;
    bool unit = std::fabs(sum - 1.0) < 1e-3;
    q.assign(w.size(), 0);
    std::vector<size_t> order(w.size());
    long total = 0;
    for (size_t k = 0; k < w.size(); ++k) {
        q[k] = unit ? long(std::floor(scaled(k))) : long(std::round(scaled(k)));
        total += q[k];
        order[k] = k;
    }
    if (!unit) return;
    auto frac = [&](size_t k) { return scaled(k) - std::floor(scaled(k)); };
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return frac(a) > frac(b); });
    for (size_t k = 0; total < long(steps) && k < order.size(); ++k, ++total) ++q[order[k]];
}

CompressStats compressDocument(Document& doc, const std::vector<MeshGroup>& groups, const LodOptions& options,
                               std::vector<std::string>& warnings) {
    Clock::time_point start = Clock::now();
    CompressStats stats;
    // LodOptions::cancel between the steps, and inside the long ones (dracoPass, reorderForMeshopt
    // and repack, per primitive or accessor): a cancelled run stops here rather than after the
    // whole scene is compressed.
    checkCancel(options.cancel, doc.path);
    std::string unknown = unknownExtension(doc.json);
    // Before quantizing: the vertex order (and which corners of an unindexed primitive merge)
    // then depends on the exact bytes alone, the same as with --meshopt by itself.
    if (options.meshopt && unknown.empty()) reorderForMeshopt(doc, options.cancel);
    checkCancel(options.cancel, doc.path);
    if (options.quantize) quantizePass(doc, groups, warnings, stats);
    checkCancel(options.cancel, doc.path);
    if (options.draco) dracoPass(doc, groups, options, warnings, stats);
    checkCancel(options.cancel, doc.path);
    if (!unknown.empty()) {
        // Renumbering could break that extension's references: keep every object and byte.
        warnings.push_back(located(doc.path, "", "extension " + unknown + " may refer to accessors or bufferViews: unused data is kept" +
                                                     (options.meshopt ? " and EXT_meshopt_compression is not applied" : "")));
        emitAppended(doc);
    } else {
        stats.meshopt_views = repack(doc, options.meshopt, options.quantize, options.cancel);
    }
    stats.ms = msSince(start);
    return stats;
}

}  // namespace gltflod
