// The options of one fuzz run, a function of the input's bytes: shared by the fuzz target and by
// the replay of the kept findings in tests/test_fuzz_replay.cpp, so a finding replays the same way.
#pragma once

#include "gltflod.h"

#include <cstddef>
#include <cstdint>
#include <string>

namespace gltflod_fuzz {

inline uint64_t fnv(const uint8_t* data, size_t size) {
    uint64_t h = 14695981039346656037ull;
    for (size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 1099511628211ull;
    return h;
}

// `input` holds the bytes; the output goes into `dir`.
inline gltflod::LodOptions options(const uint8_t* data, size_t size, const std::string& input, const std::string& dir) {
    uint64_t h = fnv(data, size);
    gltflod::LodOptions o;
    o.input = input;
    o.output = dir + ((h >> 8) & 1 ? "/out.gltf" : "/out.glb");
    o.jobs = 1;
    o.levels = 2;
    o.max_memory = uint64_t(512) << 20;  // below libFuzzer's -rss_limit_mb=2048
    switch (h % 6) {
        case 0: break;
        case 1: o.draco = true; break;
        case 2: o.meshopt = true; o.quantize = true; break;
        case 3: o.quantize = true; break;
        case 4: o.meshopt = true; o.share_vertices = true; break;
        default: o.draco = true; o.draco_fallback = true; break;
    }
    return o;
}

}  // namespace gltflod_fuzz
