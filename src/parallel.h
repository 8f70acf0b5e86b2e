// The one thread pool of gltf-lod (issue 9): parallelFor. It lives in the core, so that the
// simplifier (src/simplify.cpp) and the glTF tool (src/gltf/, through document.h) share it.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace gltflod {

// Runs fn(i) for i in [0, n) on `jobs` threads (0 = hardware threads); fn must only touch slot i.
// Which thread runs which i is not fixed: results must not depend on it.
template <typename F>
void parallelFor(size_t n, unsigned jobs, F fn) {
    if (jobs == 0) jobs = std::max(1u, std::thread::hardware_concurrency());
    jobs = unsigned(std::min<size_t>(jobs, std::max<size_t>(n, 1)));
    std::atomic<size_t> next{0};
    auto worker = [&]() {
        for (size_t i; (i = next.fetch_add(1)) < n;) fn(i);
    };
    if (jobs <= 1) return worker();
    std::vector<std::thread> threads;
    for (unsigned j = 0; j < jobs; ++j) threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
}

}  // namespace gltflod
