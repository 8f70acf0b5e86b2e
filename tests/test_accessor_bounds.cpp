// The trust boundary at its exact edges (issue 23, point 4): for every component type and element
// type, an accessor that ends exactly at its bufferView's end is accepted and one byte more is
// refused; with and without byteStride; for sparse indices and values; a view against its buffer
// and a buffer against its file (external .bin, GLB BIN chunk). The expected sizes are computed
// here from the glTF specification (3.6.2.4 data alignment: matrix columns padded to 4 bytes),
// not taken from document.h.
#include "document.h"

#include <doctest/doctest.h>

#include <cstdio>
#include <unistd.h>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using gltflod::Json;
namespace fs = std::filesystem;

namespace {

const int kComponentTypes[] = {5120, 5121, 5122, 5123, 5125, 5126};
const char* const kTypes[] = {"SCALAR", "VEC2", "VEC3", "VEC4", "MAT2", "MAT3", "MAT4"};

size_t specComponentSize(int ct) { return ct == 5120 || ct == 5121 ? 1 : ct == 5122 || ct == 5123 ? 2 : 4; }

// Bytes of one element as laid out in a buffer: a matrix column starts on a 4-byte boundary.
size_t specElementSize(int ct, const std::string& type) {
    size_t c = specComponentSize(ct);
    if (type == "SCALAR") return c;
    if (type == "VEC2") return 2 * c;
    if (type == "VEC3") return 3 * c;
    if (type == "VEC4") return 4 * c;
    size_t rows = type == "MAT2" ? 2 : type == "MAT3" ? 3 : 4;
    size_t column = (rows * c + 3) & ~size_t(3);
    return rows * column;
}

struct TempDir {
    fs::path dir;
    TempDir() {
        static int serial = 0;
        dir = fs::temp_directory_path() / ("gltflod_bounds_" + std::to_string(::getpid()) + "_" + std::to_string(serial++));
        fs::create_directories(dir);
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
};

void writeBytes(const fs::path& p, const std::string& bytes) {
    std::ofstream out(p, std::ios::binary);
    out << bytes;
}

// Reads `json` as model.gltf beside model.bin (bin_bytes zero bytes, unless `bin_bytes` < 0: no
// file). "" when accepted, else the error message.
std::string readWith(const Json& json, size_t bin_bytes, const std::string& head = "") {
    TempDir t;
    std::string bin(bin_bytes, '\0');
    bin.replace(0, head.size(), head);  // the first bytes, when given
    writeBytes(t.dir / "model.bin", bin);
    writeBytes(t.dir / "model.gltf", json.dump());
    try {
        gltflod::readDocument((t.dir / "model.gltf").string());
    } catch (const gltflod::Error& e) {
        CHECK(e.kind == gltflod::ErrorKind::Input);
        return e.what();
    }
    return "";
}

const size_t kBuffer = 4096;

// One buffer of kBuffer bytes; bufferViews[0] at byteOffset 8 of `view_length` bytes (and
// `stride` when not 0); accessors[0] of `count` elements at byteOffset 4 of it.
Json oneAccessor(int ct, const char* type, size_t count, size_t view_length, size_t stride) {
    Json view = {{"buffer", 0}, {"byteOffset", 8}, {"byteLength", view_length}};
    if (stride) view["byteStride"] = stride;
    return Json{{"asset", {{"version", "2.0"}}},
                {"buffers", Json::array({Json{{"byteLength", kBuffer}, {"uri", "model.bin"}}})},
                {"bufferViews", Json::array({view})},
                {"accessors", Json::array({Json{{"bufferView", 0}, {"byteOffset", 4}, {"componentType", ct}, {"type", type},
                                                {"count", count}}})}};
}

}  // namespace

TEST_CASE("bounds: an accessor ending at its view's end is accepted, one byte more is refused") {
    const size_t count = 3;
    for (int ct : kComponentTypes)
        for (const char* type : kTypes) {
            size_t elem = specElementSize(ct, type);
            // Tightly packed, and with a byteStride 4 bytes wider than the element (4-aligned).
            for (size_t stride : {size_t(0), ((elem + 3) & ~size_t(3)) + 4}) {
                CAPTURE(ct);
                CAPTURE(type);
                CAPTURE(stride);
                size_t step = stride ? stride : elem;
                size_t end = 4 + (count - 1) * step + elem;  // the last element's last byte + 1
                CHECK(readWith(oneAccessor(ct, type, count, end, stride), kBuffer) == "");
                std::string why = readWith(oneAccessor(ct, type, count, end - 1, stride), kBuffer);
                CHECK(why.find("accessors[0]") != std::string::npos);
                CHECK(why.find("past the end of bufferViews[0]") != std::string::npos);
                // One element: the end is byteOffset + elem whatever the stride.
                CHECK(readWith(oneAccessor(ct, type, 1, 4 + elem, stride), kBuffer) == "");
                CHECK(readWith(oneAccessor(ct, type, 1, 4 + elem - 1, stride), kBuffer) != "");
            }
        }
}

namespace {

// accessors[0]: 8 VEC3 floats without a bufferView, sparse with k entries: indices of index_ct
// in bufferViews[0] (byteOffset 0 in the view, `index_length` bytes), values in bufferViews[1]
// (`value_length` bytes); each sparse part at byteOffset 4 of its view.
Json sparseAccessor(int index_ct, size_t k, size_t index_length, size_t value_length) {
    Json views = Json::array({Json{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", index_length}},
                              Json{{"buffer", 0}, {"byteOffset", 1024}, {"byteLength", value_length}}});
    Json sparse = {{"count", k},
                   {"indices", {{"bufferView", 0}, {"byteOffset", 4}, {"componentType", index_ct}}},
                   {"values", {{"bufferView", 1}, {"byteOffset", 4}}}};
    return Json{{"asset", {{"version", "2.0"}}},
                {"buffers", Json::array({Json{{"byteLength", kBuffer}, {"uri", "model.bin"}}})},
                {"bufferViews", views},
                {"accessors", Json::array({Json{{"componentType", 5126}, {"type", "VEC3"}, {"count", 8}, {"sparse", sparse}}})}};
}

}  // namespace

TEST_CASE("bounds: sparse indices and values end at their views' ends, one byte more is refused") {
    const size_t k = 3, values = 4 + k * 12;
    for (int ict : {5121, 5123, 5125}) {
        CAPTURE(ict);
        size_t indices = 4 + k * specComponentSize(ict);
        CHECK(readWith(sparseAccessor(ict, k, indices, values), kBuffer) == "");
        std::string why = readWith(sparseAccessor(ict, k, indices - 1, values), kBuffer);
        CHECK(why.find("accessors[0].sparse.indices") != std::string::npos);
        why = readWith(sparseAccessor(ict, k, indices, values - 1), kBuffer);
        CHECK(why.find("accessors[0].sparse.values") != std::string::npos);
    }
}

TEST_CASE("bounds: a view ending at its buffer's end is accepted, one byte more is refused") {
    auto doc = [](size_t offset, size_t length) {
        return Json{{"asset", {{"version", "2.0"}}},
                    {"buffers", Json::array({Json{{"byteLength", kBuffer}, {"uri", "model.bin"}}})},
                    {"bufferViews", Json::array({Json{{"buffer", 0}, {"byteOffset", offset}, {"byteLength", length}}})}};
    };
    CHECK(readWith(doc(0, kBuffer), kBuffer) == "");
    CHECK(readWith(doc(100, kBuffer - 100), kBuffer) == "");
    std::string why = readWith(doc(100, kBuffer - 99), kBuffer);
    CHECK(why.find("bufferViews[0]") != std::string::npos);
    CHECK(why.find("outside buffer 0") != std::string::npos);
    CHECK(readWith(doc(0, kBuffer + 1), kBuffer) != "");
}

TEST_CASE("bounds: a buffer ending at its file's end is accepted, one byte more is refused") {
    auto doc = [](size_t length) {
        return Json{{"asset", {{"version", "2.0"}}},
                    {"buffers", Json::array({Json{{"byteLength", length}, {"uri", "model.bin"}}})},
                    {"bufferViews", Json::array({Json{{"buffer", 0}, {"byteLength", 16}}})}};
    };
    SUBCASE("an external .bin") {
        CHECK(readWith(doc(100), 100) == "");
        std::string why = readWith(doc(101), 100);
        CHECK(why.find("buffers[0]") != std::string::npos);
        CHECK(why.find("byteLength 101") != std::string::npos);
    }
    SUBCASE("the GLB BIN chunk") {
        auto le32 = [](uint32_t v) {
            std::string s(4, '\0');
            for (int i = 0; i < 4; ++i) s[size_t(i)] = char(uint8_t(v >> (8 * i)));
            return s;
        };
        auto glb = [&](size_t byte_length, size_t chunk) {
            Json j = {{"asset", {{"version", "2.0"}}},
                      {"buffers", Json::array({Json{{"byteLength", byte_length}}})},
                      {"bufferViews", Json::array({Json{{"buffer", 0}, {"byteLength", 16}}})}};
            std::string text = j.dump();
            while (text.size() % 4) text.push_back(' ');
            std::string out = "glTF" + le32(2) + le32(uint32_t(12 + 8 + text.size() + 8 + chunk));
            out += le32(uint32_t(text.size())) + "JSON" + text;
            out += le32(uint32_t(chunk)) + std::string("BIN\0", 4) + std::string(chunk, '\0');
            TempDir t;
            writeBytes(t.dir / "model.glb", out);
            try {
                gltflod::readDocument((t.dir / "model.glb").string());
            } catch (const gltflod::Error& e) {
                return std::string(e.what());
            }
            return std::string();
        };
        CHECK(glb(64, 64) == "");
        CHECK(glb(61, 64) == "");  // a BIN chunk may be padded past its buffer
        std::string why = glb(65, 64);
        CHECK(why.find("buffers[0]") != std::string::npos);
        CHECK(why.find("GLB BIN chunk") != std::string::npos);
    }
}

TEST_CASE("bounds: a sparse part's view with a byteStride is refused (glTF 2.0: sparse views MUST NOT have one)") {
    // elementsInView would bound the sparse part with the stride while readAccessor reads it
    // tightly packed (issue 23's note). The views are long enough for the strided layout too, so
    // only the stride is wrong.
    const size_t k = 3;
    Json doc = sparseAccessor(5125, k, 4 + (k - 1) * 8 + 4, 4 + k * 12);
    doc["bufferViews"][0]["byteStride"] = 8;
    CHECK(readWith(doc, kBuffer).find("accessors[0].sparse.indices: bufferViews[0] has a byteStride") != std::string::npos);
    doc = sparseAccessor(5125, k, 4 + k * 4, 4 + (k - 1) * 16 + 12);
    doc["bufferViews"][1]["byteStride"] = 16;
    CHECK(readWith(doc, kBuffer).find("accessors[0].sparse.values: bufferViews[1] has a byteStride") != std::string::npos);
}

TEST_CASE("bounds: a sparse index below the accessor's count is accepted, one equal to it refused; so is a sparse count above it") {
    // sparseAccessor: 8 elements; the indices (u8) at byte 4 of bufferViews[0], at buffer byte 0.
    const size_t k = 3;
    auto indices = [](uint8_t last) { return std::string("\0\0\0\0", 4) + std::string{char(0), char(1), char(last)}; };
    CHECK(readWith(sparseAccessor(5121, k, 4 + k, 4 + k * 12), kBuffer, indices(7)) == "");
    std::string why = readWith(sparseAccessor(5121, k, 4 + k, 4 + k * 12), kBuffer, indices(8));
    CHECK(why.find("accessors[0].sparse.indices") != std::string::npos);
    CHECK(why.find("index 8 >= count 8") != std::string::npos);
    // sparse.count may be the accessor's count (8), not more.
    CHECK(readWith(sparseAccessor(5121, 8, 4 + 8, 4 + 8 * 12), kBuffer) == "");
    why = readWith(sparseAccessor(5121, 9, 4 + 9, 4 + 9 * 12), kBuffer);
    CHECK(why.find("accessors[0].sparse") != std::string::npos);
    CHECK(why.find("count missing or out of range") != std::string::npos);
}
