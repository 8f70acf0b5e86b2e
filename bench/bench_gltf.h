// The benchmarks' independent glTF reader: tinygltf, images skipped. Shared by bench_lods.cpp and
// bench_speed_tool.cpp, which read gltf-lod's outputs back without the tool's own reader.
#pragma once

#include "bench_common.h"

#include <tiny_gltf.h>

#include <stdexcept>
#include <string>

inline bool benchNoImages(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int,
                          void*) {
    return true;  // images are never needed here (some are missing, some are KTX2)
}

// Loads a .gltf or .glb; throws std::runtime_error naming the file when tinygltf cannot.
inline tinygltf::Model loadModel(const std::string& path) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(benchNoImages, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    bool ok = endsWith(path, ".gltf") ? loader.LoadASCIIFromFile(&model, &err, &warn, path)
                                      : loader.LoadBinaryFromFile(&model, &err, &warn, path);
    if (!ok) throw std::runtime_error(path + ": tinygltf: " + (err.empty() ? std::string("cannot load") : err));
    return model;
}
