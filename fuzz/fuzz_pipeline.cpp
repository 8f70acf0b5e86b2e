// libFuzzer target over the whole tool: read -> validate -> decode -> LOD -> compress -> write.
// The input is a .glb or .gltf file (a .gltf has only data: URIs to follow); options come from a
// hash of the input, so every input replays the same way. The files live in a private folder
// under /dev/shm (memory) when it exists. A gltflod::Error (any exit code) is a correct answer;
// anything else (a crash, a sanitizer report, a std::exception that is not an Error, such as a
// raw json.exception, a hang or an allocation over libFuzzer's -rss_limit_mb) is a finding.
//
// LLVMFuzzerCustomMutator is structure-aware: it parses the glTF JSON (and the GLB chunks) and
// mutates the tree (indices to boundary values, types swapped, keys dropped or added from the
// glTF vocabulary, arrays grown), or writes extreme floats into the BIN chunk; otherwise, and
// when the input is not glTF, libFuzzer's byte mutations.
#include "fuzz_options.h"
#include "gltflod.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

using Json = nlohmann::ordered_json;

extern "C" size_t LLVMFuzzerMutate(uint8_t* data, size_t size, size_t max_size);

namespace {

std::string workDir() {
    static std::string dir;
    if (dir.empty()) {
        std::string base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
        dir = base + "/gltflod-fuzz-" + std::to_string(getpid());
        std::filesystem::create_directories(dir);
        atexit([] {
            std::error_code ec;
            std::filesystem::remove_all(dir, ec);
        });
    }
    return dir;
}

uint32_t le32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
void put32(std::string& s, uint32_t v) {
    for (int i = 0; i < 4; ++i) s.push_back(char(uint8_t(v >> (8 * i))));
}

// The pieces of a glTF file: JSON text and, for a GLB, the BIN chunk.
struct Parts {
    bool glb = false;
    std::string json, bin;
};

bool split(const uint8_t* data, size_t size, Parts* p) {
    if (size >= 20 && memcmp(data, "glTF", 4) == 0) {
        p->glb = true;
        size_t json_len = le32(data + 12);
        if (json_len > size - 20 || le32(data + 16) != 0x4E4F534A) return false;
        p->json.assign(reinterpret_cast<const char*>(data + 20), json_len);
        size_t pos = 20 + ((json_len + 3) & ~size_t(3));
        if (pos + 8 <= size) {
            size_t bin_len = std::min<size_t>(le32(data + pos), size - pos - 8);
            p->bin.assign(reinterpret_cast<const char*>(data + pos + 8), bin_len);
        }
        return true;
    }
    p->json.assign(reinterpret_cast<const char*>(data), size);
    return true;
}

std::string join(const Parts& p) {
    if (!p.glb) return p.json;
    std::string j = p.json, bin = p.bin;
    while (j.size() % 4) j.push_back(' ');
    while (bin.size() % 4) bin.push_back('\0');
    std::string out = "glTF";
    put32(out, 2);
    put32(out, uint32_t(12 + 8 + j.size() + (bin.empty() ? 0 : 8 + bin.size())));
    put32(out, uint32_t(j.size()));
    put32(out, 0x4E4F534A);
    out += j;
    if (!bin.empty()) {
        put32(out, uint32_t(bin.size()));
        put32(out, 0x004E4942);
        out += bin;
    }
    return out;
}

const char* const kKeys[] = {"bufferView", "byteOffset", "byteLength", "byteStride", "count", "componentType", "type", "buffer",
                             "indices", "mode", "POSITION", "NORMAL", "TANGENT", "TEXCOORD_0", "JOINTS_0", "WEIGHTS_0", "targets",
                             "weights", "mesh", "skin", "children", "nodes", "sparse", "min", "max", "normalized", "uri",
                             "inverseBindMatrices", "joints", "sampler", "input", "output", "matrix", "scale", "translation",
                             "rotation", "extensions", "extras", "material", "MSFT_lod", "ids", "KHR_draco_mesh_compression",
                             "EXT_meshopt_compression", "KHR_mesh_quantization", "attributes", "primitives", "filter"};

Json randomValue(std::mt19937& rng, const Json& old) {
    static const int64_t ints[] = {-1, 0, 1, 2, 3, 4, 5, 6, 7, 255, 256, 5120, 5121, 5122, 5123, 5125, 5126, 34962, 34963,
                                   65535, 65536, 2147483647, 4294967295ll, 4294967296ll, 400000000, -2147483648ll};
    switch (rng() % 10) {
        case 0: return ints[rng() % (sizeof(ints) / sizeof(ints[0]))];
        case 1: return old.is_number_integer() ? Json(old.get<int64_t>() + int64_t(rng() % 5) - 2) : Json(int64_t(rng() % 8));
        case 2: return std::vector<double>{1.7e38, -1.7e38, 1e300, -0.0, 1e-45, 3.5}[rng() % 6];
        case 3: return std::vector<const char*>{"VEC3", "SCALAR", "MAT4", "VEC2", "VEC4", "MAT2", "MAT3", "x", "", "../secret.bin",
                                                "data:application/octet-stream;base64,AAAA", "/etc/hostname", "%2e%2e/x.bin"}[rng() % 13];
        case 4: return nullptr;
        case 5: return Json::array({int64_t(rng() % 4), int64_t(rng() % 4)});
        case 6: return Json::object();
        case 7: return bool(rng() & 1);
        case 8: return Json::array();
        default: return int64_t(rng() % 16);
    }
}

// Every value of the tree, iteratively (the input may be deep).
void collect(Json& root, std::vector<Json*>* out) {
    std::vector<Json*> stack = {&root};
    while (!stack.empty() && out->size() < 100000) {
        Json* j = stack.back();
        stack.pop_back();
        out->push_back(j);
        if (j->is_structured())
            for (auto& child : *j) stack.push_back(&child);
    }
}

bool mutateJson(Json& root, std::mt19937& rng) {
    std::vector<Json*> all;
    collect(root, &all);
    if (all.empty()) return false;
    Json& j = *all[rng() % all.size()];
    switch (rng() % 6) {
        case 0:
        case 1:
            if (&j == &root) return false;
            j = randomValue(rng, j);
            return true;
        case 2:
            if (j.is_object() && !j.empty()) {
                auto it = j.begin();
                std::advance(it, long(rng() % j.size()));
                j.erase(it.key());
                return true;
            }
            if (j.is_array() && !j.empty()) {
                j.erase(j.begin() + long(rng() % j.size()));
                return true;
            }
            return false;
        case 3:
            if (j.is_object()) {
                j[kKeys[rng() % (sizeof(kKeys) / sizeof(kKeys[0]))]] = randomValue(rng, Json());
                return true;
            }
            return false;
        case 4:
            if (j.is_array() && !j.empty()) {  // duplicate an element (a second primitive, node, accessor)
                Json copy = j[rng() % j.size()];
                j.push_back(std::move(copy));
                return true;
            }
            return false;
        default:
            if (j.is_number_integer()) {
                j = j.get<int64_t>() ^ (int64_t(1) << (rng() % 33));
                return true;
            }
            if (j.is_number_float()) {
                j = j.get<double>() * std::vector<double>{1e30, -1, 0, 1e-30}[rng() % 4];
                return true;
            }
            return false;
    }
}

void mutateBin(std::string& bin, std::mt19937& rng) {
    if (bin.size() < 4) return;
    static const uint32_t patterns[] = {0x7f7fffff, 0xff7fffff, 0x7fc00000, 0x7f800000, 0xffffffff, 0x00000000, 0x80000000, 0x0000ffff};
    size_t n = 1 + rng() % 4;
    for (size_t k = 0; k < n; ++k) {
        size_t at = (rng() % (bin.size() / 4)) * 4;
        uint32_t v = patterns[rng() % (sizeof(patterns) / sizeof(patterns[0]))];
        memcpy(&bin[at], &v, 4);
    }
}

}  // namespace

extern "C" size_t LLVMFuzzerCustomMutator(uint8_t* data, size_t size, size_t max_size, unsigned int seed) {
    std::mt19937 rng(seed);
    Parts parts;
    if (rng() % 8 != 0 && split(data, size, &parts)) {
        Json root = Json::parse(parts.json, nullptr, false);
        if (!root.is_discarded() && root.is_object()) {
            bool changed = false;
            int rounds = 1 + int(rng() % 3);
            for (int r = 0; r < rounds; ++r) {
                if (parts.glb && !parts.bin.empty() && rng() % 4 == 0) {
                    mutateBin(parts.bin, rng);
                    changed = true;
                } else {
                    changed |= mutateJson(root, rng);
                }
            }
            if (changed) {
                parts.json = root.dump();
                std::string out = join(parts);
                if (out.size() <= max_size) {
                    memcpy(data, out.data(), out.size());
                    return out.size();
                }
            }
        }
    }
    return LLVMFuzzerMutate(data, size, max_size);
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string dir = workDir();
    bool glb = size >= 4 && memcmp(data, "glTF", 4) == 0;
    std::string input = dir + (glb ? "/in.glb" : "/in.gltf");
    FILE* f = fopen(input.c_str(), "wb");
    if (!f) abort();
    if (size) fwrite(data, 1, size, f);
    fclose(f);

    gltflod::LodOptions o = gltflod_fuzz::options(data, size, input, dir);
    try {
        gltflod::process(o);
    } catch (const gltflod::Error&) {
        // A clear refusal is a correct answer.
    } catch (const std::exception& e) {
        fprintf(stderr, "not a gltflod::Error: %s\n", e.what());
        abort();
    }
    return 0;
}
