// The byte layout of each MSFT_lod chain, for loaders that stream levels by HTTP range request
// (Babylon.js fetches one range per level: from the smallest start to the largest end of the
// level's buffer views): every level LOD1..n is one contiguous range holding no other level's or
// object's data, the ranges come coarsest level first, and LOD0's data after them. For
// meshopt-compressed views the range is the compressed bytes (the extension's byteOffset and
// byteLength), which is what a loader fetches. MSFT_lod appears in extensionsUsed only.
#include "e2e.h"
#include "gltf_oracle.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <map>
#include <string>
#include <vector>

using namespace e2e;

namespace {

struct Range {
    uint64_t begin = UINT64_MAX, end = 0;
};

// A view's bytes in buffer 0 (a meshopt view's compressed bytes, which its extension places);
// false for a view of another buffer.
bool rangeInBuffer0(const Json& view, Range* r) {
    const Json* where = &view;
    if (view.contains("extensions") && view["extensions"].contains("EXT_meshopt_compression"))
        where = &view["extensions"]["EXT_meshopt_compression"];
    if ((*where)["buffer"].get<int64_t>() != 0) return false;
    uint64_t at = where->value("byteOffset", uint64_t(0));
    *r = {at, at + (*where)["byteLength"].get<uint64_t>()};
    return true;
}

// The byte ranges in buffer 0 of the views a mesh uses.
std::vector<Range> meshViews(const Json& doc, size_t mesh) {
    std::vector<int64_t> views;
    auto accessor = [&](const Json& a) {
        const Json& acc = doc["accessors"][a.get<size_t>()];
        if (acc.contains("bufferView")) views.push_back(acc["bufferView"].get<int64_t>());
        if (acc.contains("sparse")) {
            views.push_back(acc["sparse"]["indices"]["bufferView"].get<int64_t>());
            views.push_back(acc["sparse"]["values"]["bufferView"].get<int64_t>());
        }
    };
    for (const Json& prim : doc["meshes"][mesh]["primitives"]) {
        for (auto& [name, a] : prim["attributes"].items()) accessor(a);
        if (prim.contains("indices")) accessor(prim["indices"]);
        if (prim.contains("targets"))
            for (const Json& t : prim["targets"])
                for (auto& [name, a] : t.items()) accessor(a);
        if (prim.contains("extensions") && prim["extensions"].contains("KHR_draco_mesh_compression"))
            views.push_back(prim["extensions"]["KHR_draco_mesh_compression"]["bufferView"].get<int64_t>());
    }
    std::vector<Range> out;
    Range r;
    for (int64_t v : views)
        if (rangeInBuffer0(doc["bufferViews"][size_t(v)], &r)) out.push_back(r);
    return out;
}

Range span(const std::vector<Range>& views) {
    Range r;
    for (const Range& v : views) {
        r.begin = std::min(r.begin, v.begin);
        r.end = std::max(r.end, v.end);
    }
    return r;
}

// Checks every chain of the output; returns how many levels were checked.
size_t checkLayout(const std::string& output) {
    Gltf g(output);
    const Json& doc = g.doc;
    CHECK(contains(doc["extensionsUsed"], "MSFT_lod"));
    bool required = doc.contains("extensionsRequired") && contains(doc["extensionsRequired"], "MSFT_lod");
    CHECK_FALSE(required);
    // Every view of buffer 0 with its byte range, to find foreign data inside a level's range.
    std::vector<Range> all;
    Range r;
    for (const Json& view : doc["bufferViews"])
        if (rangeInBuffer0(view, &r)) all.push_back(r);
    size_t checked = 0;
    for (const Json& node : doc["nodes"]) {
        if (!node.contains("extensions") || !node["extensions"].contains("MSFT_lod")) continue;
        std::vector<size_t> meshes = {node["mesh"].get<size_t>()};
        for (const Json& id : node["extensions"]["MSFT_lod"]["ids"]) meshes.push_back(doc["nodes"][id.get<size_t>()]["mesh"].get<size_t>());
        std::vector<Range> spans;
        for (size_t k = 0; k < meshes.size(); ++k) {
            std::vector<Range> own = meshViews(doc, meshes[k]);
            REQUIRE_MESSAGE(!own.empty(), output << ": LOD" << k << " has no data in buffer 0");
            Range s = span(own);
            spans.push_back(s);
            if (k == 0) continue;  // LOD0 is the input's data, in the input's layout
            // Contiguous: no view of anything else starts or ends inside the level's range.
            for (const Range& v : all) {
                bool mine = std::any_of(own.begin(), own.end(), [&](const Range& o) { return o.begin == v.begin && o.end == v.end; });
                bool outside = v.end <= s.begin || v.begin >= s.end;
                if (!mine) CHECK_MESSAGE(outside, output << ": LOD" << k << " [" << s.begin << ", " << s.end
                                                                              << ") holds foreign data [" << v.begin << ", " << v.end << ")");
            }
            ++checked;
        }
        // Coarsest first: LODn, ..., LOD1, then LOD0.
        for (size_t k = 1; k < spans.size(); ++k)
            CHECK_MESSAGE(spans[k].end <= spans[k - 1].begin, output << ": LOD" << k << " is not before LOD" << k - 1);
    }
    return checked;
}

}  // namespace

TEST_CASE("layout: each level's buffer views are one contiguous range, coarsest level first") {
    if (!samplesPresent()) return;
    TempDir dir;
    for (const std::string& name : sampleFiles()) {
        for (const char* args : {"", "--meshopt", "--meshopt --quantize", "--quantize", "--draco", "--draco --draco-fallback"}) {
            std::string out = dir / (fs::path(name).stem().string() + ".glb");
            Run r = runCli("-q " + quote(sample(name.c_str())) + " -o " + quote(out) + " --levels 3 " + args);
            REQUIRE_MESSAGE(r.code == 0, r.out);
            const std::string options = args;
            CAPTURE(options);
            CHECK(checkLayout(out) >= 2);
        }
    }
}
