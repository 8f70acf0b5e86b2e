// SimplifyStats::working_bytes against what the simplifier really holds: a counting operator new
// takes the peak of live heap bytes during simplifyChain. The figure is an issue-12 target (bytes
// per input vertex), so it must not leave arrays out (it once missed the tracked-vertex lists and
// the waiting heap, about 16 % of the peak) nor count what is not there.
#include "meshes.h"

#include <gltflod.h>

#include <doctest/doctest.h>
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#if defined(__SANITIZE_ADDRESS__)
#define GLTFLOD_COUNTING_NEW 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer)
#define GLTFLOD_COUNTING_NEW 0
#endif
#endif
#ifndef GLTFLOD_COUNTING_NEW
#define GLTFLOD_COUNTING_NEW 1
#endif

#if GLTFLOD_COUNTING_NEW
namespace {
std::atomic<int64_t> g_live{0}, g_peak{0};

void countAlloc(void* p) {
    if (!p) return;
    int64_t now = g_live.fetch_add(int64_t(malloc_usable_size(p)), std::memory_order_relaxed) +
                  int64_t(malloc_usable_size(p));
    int64_t peak = g_peak.load(std::memory_order_relaxed);
    while (now > peak && !g_peak.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
    }
}
void countFree(void* p) {
    if (p) g_live.fetch_sub(int64_t(malloc_usable_size(p)), std::memory_order_relaxed);
}
}  // namespace

// Every operator new of the test binary goes through these (the simplifier's vectors included).
void* operator new(size_t n) {
    void* p = std::malloc(n ? n : 1);
    if (!p) throw std::bad_alloc();
    countAlloc(p);
    return p;
}
void* operator new[](size_t n) { return operator new(n); }
void* operator new(size_t n, const std::nothrow_t&) noexcept {
    void* p = std::malloc(n ? n : 1);
    countAlloc(p);
    return p;
}
void* operator new[](size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept {
    countFree(p);
    std::free(p);
}
void operator delete[](void* p) noexcept { operator delete(p); }
void operator delete(void* p, size_t) noexcept { operator delete(p); }
void operator delete[](void* p, size_t) noexcept { operator delete(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { operator delete(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { operator delete(p); }

namespace {

struct Measured {
    gltflod::SimplifyStats stats;
    double peak = 0;    // peak live bytes during the call, above what was live before it
    double output = 0;  // the returned levels' index arrays
};

Measured measure(const lodtest::TestMesh& m, const gltflod::SimplifyOptions& options) {
    uint32_t n = m.triangleCount();
    std::vector<uint32_t> targets = {n / 2, n / 4, n / 8, n / 16};
    Measured r;
    int64_t base = g_live.load();
    g_peak.store(base);
    std::vector<gltflod::LodLevel> levels =
        gltflod::simplifyChain(m.indices.data(), m.indices.size(), m.positions.data(), m.vertexCount(), 12,
                               targets.data(), targets.size(), options, &r.stats);
    r.peak = double(g_peak.load() - base);
    for (const gltflod::LodLevel& l : levels) r.output += double(l.indices.capacity() * 4);
    return r;
}

}  // namespace
#endif

TEST_CASE("working_bytes accounts for the simplifier's peak heap use") {
#if !GLTFLOD_COUNTING_NEW
    MESSAGE("skipped: a sanitizer owns operator new in this build");
    return;
#else
    lodtest::TestMesh grid = lodtest::bumpyGrid(240, 240, 0.2f);  // 58k vertices, 115k triangles
    struct Case {
        const char* name;
        gltflod::SimplifyOptions options;
    };
    gltflod::SimplifyOptions serial;
    gltflod::SimplifyOptions clusters;
    clusters.cluster_min_triangles = 50000;  // the cluster path, at a test's size
    clusters.cluster_triangles = 16384;
    clusters.threads = 2;
    gltflod::SimplifyOptions no_guard;
    no_guard.guard_slack = 0;
    for (const Case& c : {Case{"serial", serial}, Case{"clusters", clusters}, Case{"no guard", no_guard}}) {
        std::string name = c.name;
        CAPTURE(name);
        Measured r = measure(grid, c.options);
        double reported = double(r.stats.working_bytes);
        double held = r.peak - r.output;  // the levels are the result, not working memory
        MESSAGE(name << ": working_bytes " << reported / double(grid.vertexCount()) << " B/vertex, peak heap "
                       << r.peak / double(grid.vertexCount()) << " B/vertex, of which levels "
                       << r.output / double(grid.vertexCount()));
        if (name == "clusters") CHECK(r.stats.clusters > 0);
        // Nothing big left out: at least 90 % of what was held at the peak besides the levels
        // (the rest: scratch, per-level snapshots, vector slack) ...
        CHECK(reported >= 0.9 * held);
        // ... and nothing counted that was never allocated.
        CHECK(reported <= r.peak);
    }
#endif
}
