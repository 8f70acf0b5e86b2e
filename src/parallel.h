// The one thread pool of gltf-lod (issue 9): parallelFor. It lives in the core, so that the
// simplifier (src/simplify.cpp) and the glTF tool (src/gltf/, through document.h) share it.
#pragma once

#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace gltflod {

// A thread count as options give it: 0 = the hardware threads (at least 1).
inline unsigned threadCount(unsigned jobs) { return jobs ? jobs : std::max(1u, std::thread::hardware_concurrency()); }

// Runs fn(i) for i in [0, n) on `jobs` threads (0 = hardware threads); fn must only touch slot i.
// Which thread runs which i is not fixed: results must not depend on it.
template <typename F>
void parallelFor(size_t n, unsigned jobs, F fn) {
    jobs = unsigned(std::min<size_t>(threadCount(jobs), std::max<size_t>(n, 1)));
    std::atomic<size_t> next{0};
    auto worker = [&]() {
        for (size_t i; (i = next.fetch_add(1)) < n;) fn(i);
    };
    if (jobs <= 1) return worker();
    std::vector<std::thread> threads;
    for (unsigned j = 0; j < jobs; ++j) threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
}

// parallelFor with a memory gate: task i (taken in index order) starts only when the costs of
// the tasks running plus cost[i] fit in `budget`, or when nothing runs. The outputs do not
// depend on it; only how many big tasks overlap does.
template <typename F>
void parallelForWithin(size_t n, unsigned jobs, const std::vector<uint64_t>& cost, uint64_t budget, F fn) {
    jobs = unsigned(std::min<size_t>(threadCount(jobs), std::max<size_t>(n, 1)));
    if (jobs <= 1) {
        for (size_t i = 0; i < n; ++i) fn(i);
        return;
    }
    std::mutex mutex;
    std::condition_variable freed;
    size_t next = 0;
    uint64_t running = 0;
    auto worker = [&]() {
        for (;;) {
            size_t i;
            {
                std::unique_lock<std::mutex> lock(mutex);
                if (next >= n) return;
                i = next++;
                freed.wait(lock, [&] { return running == 0 || running + cost[i] <= budget; });
                running += cost[i];
            }
            fn(i);
            {
                std::lock_guard<std::mutex> lock(mutex);
                running -= cost[i];
            }
            freed.notify_all();
        }
    };
    std::vector<std::thread> threads;
    for (unsigned j = 0; j < jobs; ++j) threads.emplace_back(worker);
    for (std::thread& t : threads) t.join();
}

}  // namespace gltflod
