// EXT_meshopt_compression / KHR_meshopt_compression codec (src/gltf/meshopt_io.h): round trips
// of attribute and index buffers through the bufferView JSON a loader sees, every filter against
// meshopt_decodeFilter* applied directly, and bad inputs that must return an error naming the
// bufferView without crashing.
#include <meshopt_io.h>

#include <meshoptimizer.h>

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <random>

using gltflod::Json;
using gltflod::MeshoptEncoded;
using gltflod::MeshoptFilter;
using gltflod::MeshoptMode;

namespace {

const char* const kWhere = "scene.glb: bufferView[7]";

// A document-like setup: buffer 0 holds `prefix` junk bytes, then the compressed data, then
// junk; the bufferView points at a fallback buffer 1 and carries the extension.
struct Fixture {
    std::vector<std::vector<uint8_t>> buffers;
    Json view;
};

Fixture place(const MeshoptEncoded& enc, size_t decoded_size, size_t prefix = 5,
              const char* ext_name = "EXT_meshopt_compression", bool view_stride = false) {
    Fixture f;
    f.buffers.resize(2);
    f.buffers[0].assign(prefix, 0x5a);
    f.buffers[0].insert(f.buffers[0].end(), enc.bytes.begin(), enc.bytes.end());
    f.buffers[0].insert(f.buffers[0].end(), 7, 0xa5);
    Json ext = enc.extension;
    ext["buffer"] = 0;
    ext["byteOffset"] = prefix;
    f.view = Json::object();
    f.view["buffer"] = 1;
    f.view["byteLength"] = decoded_size;
    if (view_stride) f.view["byteStride"] = ext["byteStride"];
    f.view["extensions"][ext_name] = ext;
    return f;
}

std::string decode(const Fixture& f, std::vector<uint8_t>& out) {
    return gltflod::decodeMeshoptBufferView(f.view, f.buffers, kWhere, out);
}

// Smoothly varying attribute bytes (what the codec is built for) with some zero padding.
std::vector<uint8_t> attributeBytes(size_t count, size_t stride, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<uint8_t> bytes(count * stride);
    for (size_t i = 0; i < count; ++i)
        for (size_t b = 0; b < stride; ++b)
            bytes[i * stride + b] = b % 4 == 3 ? 0 : uint8_t(i * (b + 1) / 3 + (rng() % 5));
    return bytes;
}

std::vector<float> unitVectors(size_t count, uint32_t seed, bool quaternions) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> n(0.0f, 1.0f);
    std::vector<float> v(count * 4);
    for (size_t i = 0; i < count; ++i) {
        float x = n(rng), y = n(rng), z = n(rng), w = quaternions ? n(rng) : 0.0f;
        float len = std::sqrt(x * x + y * y + z * z + w * w);
        if (len == 0.0f) x = 1.0f, len = 1.0f;
        v[i * 4 + 0] = x / len, v[i * 4 + 1] = y / len, v[i * 4 + 2] = z / len;
        v[i * 4 + 3] = quaternions ? w / len : (i % 2 ? 1.0f : -1.0f);  // tangent sign
    }
    return v;
}

// A (w+1) x (h+1) grid as a triangle list, vertex ids offset by `base`.
std::vector<uint32_t> gridTriangles(uint32_t w, uint32_t h, uint32_t base) {
    std::vector<uint32_t> idx;
    for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) {
            uint32_t a = base + y * (w + 1) + x, b = a + 1, c = a + w + 1, d = c + 1;
            idx.insert(idx.end(), {a, b, d, a, d, c});
        }
    return idx;
}

std::vector<uint8_t> asBytes(const std::vector<uint32_t>& indices, size_t index_size) {
    std::vector<uint8_t> out(indices.size() * index_size);
    for (size_t i = 0; i < indices.size(); ++i) {
        if (index_size == 2) {
            uint16_t v = uint16_t(indices[i]);
            std::memcpy(&out[i * 2], &v, 2);
        } else {
            std::memcpy(&out[i * 4], &indices[i], 4);
        }
    }
    return out;
}

void applyDecodeFilter(std::vector<uint8_t>& bytes, size_t count, size_t stride, MeshoptFilter filter) {
    if (filter == MeshoptFilter::Octahedral) meshopt_decodeFilterOct(bytes.data(), count, stride);
    if (filter == MeshoptFilter::Quaternion) meshopt_decodeFilterQuat(bytes.data(), count, stride);
    if (filter == MeshoptFilter::Exponential) meshopt_decodeFilterExp(bytes.data(), count, stride);
}

}  // namespace

TEST_CASE("meshopt attributes round trip, strides 4..64") {
    for (size_t stride = 4; stride <= 64; stride += 4) {
        for (size_t count : {size_t(1), size_t(15), size_t(16), size_t(17), size_t(1000), size_t(3001)}) {
            CAPTURE(stride);
            CAPTURE(count);
            std::vector<uint8_t> bytes = attributeBytes(count, stride, uint32_t(stride * 131 + count));
            MeshoptEncoded enc = gltflod::encodeMeshoptAttributes(bytes.data(), count, stride);
            REQUIRE(!enc.bytes.empty());
            CHECK(enc.bytes[0] == 0xa0);
            CHECK(enc.extension["byteLength"] == enc.bytes.size());
            CHECK(enc.extension["byteStride"] == stride);
            CHECK(enc.extension["count"] == count);
            CHECK(enc.extension["mode"] == "ATTRIBUTES");
            CHECK(!enc.extension.contains("filter"));
            Fixture f = place(enc, bytes.size(), count % 2 ? 0 : 5, count % 3 ? "EXT_meshopt_compression" : "KHR_meshopt_compression",
                              count == 17);
            std::vector<uint8_t> out;
            REQUIRE(decode(f, out) == "");
            CHECK(out == bytes);
        }
    }
    // Compression actually happens on smooth data.
    std::vector<uint8_t> big = attributeBytes(10000, 16, 1);
    CHECK(gltflod::encodeMeshoptAttributes(big.data(), 10000, 16).bytes.size() < big.size() / 2);
}

TEST_CASE("meshopt index buffers round trip, TRIANGLES and INDICES, uint16 and uint32") {
    for (MeshoptMode mode : {MeshoptMode::Triangles, MeshoptMode::Indices}) {
        for (size_t index_size : {size_t(2), size_t(4)}) {
            for (uint32_t side : {1u, 7u, 60u}) {
                CAPTURE(int(mode));
                CAPTURE(index_size);
                CAPTURE(side);
                std::vector<uint32_t> idx = gridTriangles(side, side + 1, index_size == 4 ? 70000u : 0u);
                if (mode == MeshoptMode::Indices) idx.pop_back();  // any length, e.g. a line strip
                MeshoptEncoded enc = gltflod::encodeMeshoptIndices(idx.data(), idx.size(), index_size, mode);
                CHECK(enc.bytes[0] == (mode == MeshoptMode::Triangles ? 0xe1 : 0xd1));  // the EXT spec's headers
                CHECK(enc.extension["mode"] == gltflod::meshoptModeName(mode));
                CHECK(enc.extension["byteStride"] == index_size);
                CHECK(enc.extension["count"] == idx.size());
                Fixture f = place(enc, idx.size() * index_size, 3);
                std::vector<uint8_t> out;
                REQUIRE(decode(f, out) == "");
                if (mode == MeshoptMode::Indices) {
                    CHECK(out == asBytes(idx, index_size));
                } else {
                    // Same triangles in the same order and winding, each possibly rotated.
                    REQUIRE(out.size() == idx.size() * index_size);
                    std::vector<uint32_t> got(idx.size());
                    for (size_t i = 0; i < idx.size(); ++i) {
                        if (index_size == 2) {
                            uint16_t v;
                            std::memcpy(&v, &out[i * 2], 2);
                            got[i] = v;
                        } else {
                            std::memcpy(&got[i], &out[i * 4], 4);
                        }
                    }
                    size_t same = 0;
                    for (size_t t = 0; t < idx.size(); t += 3) {
                        const uint32_t* a = &idx[t];
                        const uint32_t* b = &got[t];
                        for (int r = 0; r < 3; ++r)
                            if (a[0] == b[r] && a[1] == b[(r + 1) % 3] && a[2] == b[(r + 2) % 3]) {
                                ++same;
                                break;
                            }
                    }
                    CHECK(same == idx.size() / 3);
                }
            }
        }
    }
}

TEST_CASE("meshopt filters: the decoder reproduces meshopt_decodeFilter* of the reference") {
    struct Case {
        MeshoptFilter filter;
        size_t stride;
        int bits;
    };
    const Case cases[] = {
        {MeshoptFilter::Octahedral, 4, 8},   {MeshoptFilter::Octahedral, 4, 6},   {MeshoptFilter::Octahedral, 8, 16},
        {MeshoptFilter::Octahedral, 8, 10},  {MeshoptFilter::Quaternion, 8, 12},  {MeshoptFilter::Quaternion, 8, 16},
        {MeshoptFilter::Quaternion, 8, 4},   {MeshoptFilter::Exponential, 4, 15}, {MeshoptFilter::Exponential, 12, 24},
        {MeshoptFilter::Exponential, 16, 8},
    };
    const size_t count = 777;
    for (const Case& c : cases) {
        CAPTURE(gltflod::meshoptFilterName(c.filter));
        CAPTURE(c.stride);
        CAPTURE(c.bits);
        std::vector<float> data;
        if (c.filter == MeshoptFilter::Exponential) {
            std::mt19937 rng(7);
            std::uniform_real_distribution<float> u(-1000.0f, 1000.0f);
            data.resize(count * c.stride / 4);
            for (float& v : data) v = u(rng) * (rng() % 3 == 0 ? 1e-3f : 1.0f);
        } else {
            data = unitVectors(count, 11, c.filter == MeshoptFilter::Quaternion);
        }
        // Reference: encode with meshopt_encodeFilter*, then decode the filter directly.
        std::vector<uint8_t> reference(count * c.stride);
        if (c.filter == MeshoptFilter::Octahedral) meshopt_encodeFilterOct(reference.data(), count, c.stride, c.bits, data.data());
        if (c.filter == MeshoptFilter::Quaternion) meshopt_encodeFilterQuat(reference.data(), count, c.stride, c.bits, data.data());
        if (c.filter == MeshoptFilter::Exponential) meshopt_encodeFilterExp(reference.data(), count, c.stride, c.bits, data.data());
        std::vector<uint8_t> filtered = reference;
        applyDecodeFilter(reference, count, c.stride, c.filter);

        gltflod::MeshoptFiltered fl = gltflod::filterMeshoptAttributes(data.data(), count, c.stride, c.filter, c.bits);
        CHECK(fl.encoded == filtered);
        CHECK(fl.decoded == reference);

        MeshoptEncoded enc = gltflod::encodeMeshoptAttributes(fl.encoded.data(), count, c.stride, c.filter);
        CHECK(enc.extension["filter"] == gltflod::meshoptFilterName(c.filter));
        Fixture f = place(enc, count * c.stride, 9, "KHR_meshopt_compression", true);
        std::vector<uint8_t> out;
        REQUIRE(decode(f, out) == "");
        CHECK(out == reference);

        // And the decoded values are close to the input (sanity of the whole chain).
        double worst = 0;
        for (size_t i = 0; i < count; ++i) {
            if (c.filter == MeshoptFilter::Exponential) {
                for (size_t k = 0; k < c.stride / 4; ++k) {
                    float v;
                    std::memcpy(&v, &out[i * c.stride + k * 4], 4);
                    float mag = 0;
                    for (size_t j = 0; j < c.stride / 4; ++j) mag = std::max(mag, std::fabs(data[i * c.stride / 4 + j]));
                    worst = std::max(worst, std::fabs(double(v) - data[i * c.stride / 4 + k]) / std::max(mag, 1e-30f));
                }
            } else if (c.stride == 4) {
                for (size_t k = 0; k < 3; ++k)
                    worst = std::max(worst, std::fabs(int8_t(out[i * 4 + k]) / 127.0 - data[i * 4 + k]));
            } else {
                int16_t q[4];
                std::memcpy(q, &out[i * 8], 8);
                size_t n = c.filter == MeshoptFilter::Quaternion ? 4 : 3;
                // A quaternion and its negation are the same rotation.
                double sign = 1;
                if (n == 4) {
                    double dot = 0;
                    for (size_t k = 0; k < 4; ++k) dot += q[k] / 32767.0 * data[i * 4 + k];
                    sign = dot < 0 ? -1 : 1;
                }
                for (size_t k = 0; k < n; ++k) worst = std::max(worst, std::fabs(sign * q[k] / 32767.0 - data[i * 4 + k]));
            }
        }
        const double tolerance = c.filter == MeshoptFilter::Exponential ? std::ldexp(2.0, -c.bits) + 1e-6 : 3.0 / (1 << (c.bits - 1)) + 0.01;
        CHECK(worst <= tolerance);
    }
}

TEST_CASE("meshopt decoding: bad JSON returns an error naming the bufferView") {
    std::vector<uint8_t> bytes = attributeBytes(100, 8, 3);
    MeshoptEncoded enc = gltflod::encodeMeshoptAttributes(bytes.data(), 100, 8);
    const Fixture good = place(enc, bytes.size());
    std::vector<uint8_t> out;
    REQUIRE(decode(good, out) == "");

    auto expectError = [&](const Fixture& f, const char* fragment) {
        std::vector<uint8_t> o(3, 1);
        std::string err = decode(f, o);
        CAPTURE(err);
        CHECK(err.rfind(kWhere, 0) == 0);
        CHECK(err.find(fragment) != std::string::npos);
        CHECK(o.empty());
    };
    auto with = [&](const char* key, Json value) {
        Fixture f = good;
        f.view["extensions"]["EXT_meshopt_compression"][key] = value;
        return f;
    };
    auto without = [&](const char* key) {
        Fixture f = good;
        f.view["extensions"]["EXT_meshopt_compression"].erase(key);
        return f;
    };

    SUBCASE("wrong stride") {
        expectError(with("byteStride", 6), "byteStride 6");
        expectError(with("byteStride", 0), "byteStride 0");
        expectError(with("byteStride", 260), "byteStride 260");
    }
    SUBCASE("count mismatch") {
        expectError(with("count", 99), "!= bufferView.byteLength 800");
        expectError(with("count", uint64_t(1) << 62), "!= bufferView.byteLength");
        Fixture f = good;
        f.view["byteLength"] = 808;
        expectError(f, "!= bufferView.byteLength 808");
    }
    SUBCASE("parent byteStride differs") {
        Fixture f = good;
        f.view["byteStride"] = 12;
        expectError(f, "byteStride 12 differs");
    }
    SUBCASE("missing or mistyped properties") {
        expectError(without("buffer"), "buffer is missing");
        expectError(without("byteLength"), "byteLength is missing");
        expectError(without("byteStride"), "byteStride is missing");
        expectError(without("count"), "count is missing");
        expectError(without("mode"), "mode is missing");
        expectError(with("byteOffset", -1), "byteOffset is not a non-negative integer");
        expectError(with("count", 100.5), "count is not a non-negative integer");
        expectError(with("mode", 1), "mode is not a string");
        expectError(with("mode", "LINES"), "unknown mode");
        expectError(with("filter", "SMOOTH"), "unknown filter");
        expectError(with("filter", "COLOR"), "COLOR");
        Fixture f = good;
        f.view.erase("byteLength");
        expectError(f, "byteLength is missing");
        Fixture g = good;
        g.view["extensions"]["EXT_meshopt_compression"] = 3;
        expectError(g, "not an object");
    }
    SUBCASE("filter and stride rules") {
        Fixture o = with("byteStride", 12);
        o.view["extensions"]["EXT_meshopt_compression"]["filter"] = "OCTAHEDRAL";
        o.view["extensions"]["EXT_meshopt_compression"]["count"] = 66;
        o.view["byteLength"] = 792;
        expectError(o, "must be 4 or 8 (filter OCTAHEDRAL)");
        Fixture q = with("byteStride", 4);
        q.view["extensions"]["EXT_meshopt_compression"]["filter"] = "QUATERNION";
        q.view["extensions"]["EXT_meshopt_compression"]["count"] = 200;
        expectError(q, "must be 8 (filter QUATERNION)");
        Fixture t = with("mode", "TRIANGLES");
        expectError(t, "must be 2 or 4 (mode TRIANGLES)");
        Fixture t2 = with("mode", "INDICES");
        t2.view["extensions"]["EXT_meshopt_compression"]["byteStride"] = 4;
        t2.view["extensions"]["EXT_meshopt_compression"]["count"] = 200;
        t2.view["extensions"]["EXT_meshopt_compression"]["filter"] = "EXPONENTIAL";
        expectError(t2, "not allowed with mode INDICES");
        Fixture t3 = with("mode", "TRIANGLES");
        t3.view["extensions"]["EXT_meshopt_compression"]["byteStride"] = 2;
        t3.view["extensions"]["EXT_meshopt_compression"]["count"] = 400;
        expectError(t3, "not a multiple of 3");
    }
    SUBCASE("ranges outside the buffer") {
        expectError(with("byteOffset", 1000000), "exceeds buffer 0");
        expectError(with("byteLength", enc.bytes.size() + 100), "exceeds buffer 0");
        expectError(with("byteOffset", uint64_t(-1) - 2), "exceeds buffer 0");
        expectError(with("buffer", 2), ".buffer 2 does not exist");
        expectError(with("byteLength", 0), "byteLength is 0");
    }
    SUBCASE("wrong stream") {
        // Attribute data declared as triangles: the header byte tells.
        Fixture t = with("mode", "TRIANGLES");
        t.view["extensions"]["EXT_meshopt_compression"]["byteStride"] = 4;
        t.view["extensions"]["EXT_meshopt_compression"]["count"] = 3;
        t.view["byteLength"] = 12;
        expectError(t, "is not a meshopt triangle stream");
        // The vertex codec version 1 of KHR_meshopt_compression, which 0.18 cannot decode.
        Fixture v = good;
        v.buffers[0][5] = 0xa1;
        expectError(v, "codec version 1 is not supported");
        // A huge count for a few bytes is refused before allocating.
        Fixture h = with("count", uint64_t(1) << 40);
        h.view["byteLength"] = (uint64_t(1) << 40) * 8;
        expectError(h, "cannot hold");
    }
}

TEST_CASE("meshopt decoding: truncated and corrupted data never crash") {
    std::vector<uint8_t> attr = attributeBytes(300, 12, 5);
    std::vector<uint32_t> tris = gridTriangles(10, 10, 0);
    std::vector<uint32_t> seq(tris.begin(), tris.end() - 1);
    struct Stream {
        MeshoptEncoded enc;
        size_t decoded_size;
    };
    const Stream streams[] = {
        {gltflod::encodeMeshoptAttributes(attr.data(), 300, 12), attr.size()},
        {gltflod::encodeMeshoptIndices(tris.data(), tris.size(), 2, MeshoptMode::Triangles), tris.size() * 2},
        {gltflod::encodeMeshoptIndices(seq.data(), seq.size(), 4, MeshoptMode::Indices), seq.size() * 4},
    };
    for (const Stream& s : streams) {
        CAPTURE(s.enc.extension.dump());
        const size_t n = s.enc.bytes.size();
        // Truncation by any amount (the caller's byteLength shorter than the stream) is an error.
        for (size_t cut = 1; cut < n; cut += (cut < 64 ? 1 : 37)) {
            Fixture f = place(s.enc, s.decoded_size, 2);
            f.view["extensions"]["EXT_meshopt_compression"]["byteLength"] = n - cut;
            std::vector<uint8_t> out;
            std::string err = decode(f, out);
            CAPTURE(cut);
            CHECK(err.rfind(kWhere, 0) == 0);
            CHECK(out.empty());
        }
        // Random corruption after the header: an error or garbage, but within bounds.
        std::mt19937 rng(42);
        for (int trial = 0; trial < 200; ++trial) {
            Fixture f = place(s.enc, s.decoded_size, 2);
            for (int k = 0; k < 1 + trial % 8; ++k) f.buffers[0][2 + 1 + rng() % (n - 1)] = uint8_t(rng());
            std::vector<uint8_t> out;
            std::string err = decode(f, out);
            CHECK((err.empty() ? out.size() == s.decoded_size : out.empty()));
        }
    }
}

TEST_CASE("meshopt decoding: a hand-filled MeshoptView is checked too") {
    std::vector<uint8_t> bytes = attributeBytes(40, 16, 9);
    MeshoptEncoded enc = gltflod::encodeMeshoptAttributes(bytes.data(), 40, 16);
    gltflod::MeshoptView v;
    v.byte_length = enc.bytes.size();
    v.byte_stride = 16;
    v.count = 40;
    std::vector<uint8_t> out;
    CHECK(gltflod::decodeMeshopt(v, enc.bytes.data(), enc.bytes.size(), kWhere, out) == "");
    CHECK(out == bytes);
    v.count = uint64_t(-1) / 8;
    CHECK(gltflod::decodeMeshopt(v, enc.bytes.data(), enc.bytes.size(), kWhere, out).find("too large") != std::string::npos);
    v.count = 40;
    v.byte_stride = 10;
    CHECK(gltflod::decodeMeshopt(v, enc.bytes.data(), enc.bytes.size(), kWhere, out).find("byteStride 10") != std::string::npos);
    v.byte_stride = 16;
    v.filter = MeshoptFilter::Quaternion;
    CHECK(gltflod::decodeMeshopt(v, enc.bytes.data(), enc.bytes.size(), kWhere, out).find("QUATERNION") != std::string::npos);
    CHECK(out.empty());
}

// Invalid encoder arguments are caller bugs (asserted); the rule the encoder asserts and the
// decoder reports is meshoptStrideRule.
TEST_CASE("meshopt stride rules: legal combinations pass, the others say what is wrong") {
    using gltflod::meshoptStrideRule;
    CHECK(meshoptStrideRule(MeshoptMode::Attributes, MeshoptFilter::None, 4) == "");
    CHECK(meshoptStrideRule(MeshoptMode::Attributes, MeshoptFilter::None, 256) == "");
    CHECK(meshoptStrideRule(MeshoptMode::Attributes, MeshoptFilter::Octahedral, 8) == "");
    CHECK(meshoptStrideRule(MeshoptMode::Attributes, MeshoptFilter::Quaternion, 8) == "");
    CHECK(meshoptStrideRule(MeshoptMode::Triangles, MeshoptFilter::None, 2) == "");
    CHECK(meshoptStrideRule(MeshoptMode::Indices, MeshoptFilter::None, 4) == "");
    CHECK(meshoptStrideRule(MeshoptMode::Attributes, MeshoptFilter::None, 6) ==
          "byteStride 6 is not a multiple of 4 in 4..256 (mode ATTRIBUTES)");
    CHECK(meshoptStrideRule(MeshoptMode::Attributes, MeshoptFilter::None, 260) ==
          "byteStride 260 is not a multiple of 4 in 4..256 (mode ATTRIBUTES)");
    CHECK(meshoptStrideRule(MeshoptMode::Triangles, MeshoptFilter::None, 3) == "byteStride 3 must be 2 or 4 (mode TRIANGLES)");
    CHECK(meshoptStrideRule(MeshoptMode::Indices, MeshoptFilter::Octahedral, 4) == "filter OCTAHEDRAL is not allowed with mode INDICES");
    CHECK(meshoptStrideRule(MeshoptMode::Attributes, MeshoptFilter::Octahedral, 12) == "byteStride 12 must be 4 or 8 (filter OCTAHEDRAL)");
    CHECK(meshoptStrideRule(MeshoptMode::Attributes, MeshoptFilter::Quaternion, 4) == "byteStride 4 must be 8 (filter QUATERNION)");
}

TEST_CASE("meshopt fallback buffers and extension lookup") {
    Json b = Json::parse(R"({"byteLength": 100, "extensions": {"EXT_meshopt_compression": {"fallback": true}}})");
    CHECK(gltflod::isMeshoptFallbackBuffer(b));
    CHECK(gltflod::isMeshoptFallbackBuffer(Json::parse(R"({"byteLength": 1, "extensions": {"KHR_meshopt_compression": {"fallback": true}}})")));
    CHECK(!gltflod::isMeshoptFallbackBuffer(Json::parse(R"({"byteLength": 100})")));
    CHECK(!gltflod::isMeshoptFallbackBuffer(Json::parse(R"({"byteLength": 1, "extensions": {"EXT_meshopt_compression": {}}})")));
    const char* name = nullptr;
    Json v = Json::parse(R"({"buffer": 0, "byteLength": 4, "extensions": {"EXT_meshopt_compression": {"buffer": 1}}})");
    CHECK(gltflod::findMeshoptExtension(v, &name) != nullptr);
    CHECK(std::string(name) == "EXT_meshopt_compression");
    CHECK(gltflod::findMeshoptExtension(Json::parse(R"({"buffer": 0, "byteLength": 4})")) == nullptr);
    std::vector<uint8_t> out;
    CHECK(gltflod::decodeMeshoptBufferView(Json::parse(R"({"buffer": 0, "byteLength": 4})"), {}, kWhere, out).find("has no") !=
          std::string::npos);
}
