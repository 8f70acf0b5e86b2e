// Writes the sample scenes of samples/ (issue 3): small glTF 2.0 files the project makes itself,
// with deterministic bytes (no time stamps, fixed key order, fixed float math).
//
//   make_samples OUT_DIR
//
// writes into OUT_DIR:
//   uv_sphere.glb           textured UV sphere; the u = 0/1 column and the poles are split into
//                           seam vertices (same position, different UV); NORMAL, TEXCOORD_0, an
//                           embedded 32x32 PNG, KHR_texture_transform, a camera, extras.
//   two_materials.gltf/.bin a bumpy plane as one mesh with two primitives (two materials) that
//                           meet along a shared column of positions; interleaved vertex data
//                           (byteStride 32), uint32 indices, external .bin.
//   skinned_cylinder.glb    an open cylinder skinned to a chain of 3 joints (JOINTS_0 u8,
//                           WEIGHTS_0 float, inverseBindMatrices) with a rotation animation.
//   morph_shape.glb         a torus with 2 morph targets (POSITION and NORMAL deltas), mesh
//                           weights, target names and an animation of the weights.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace {

using Json = nlohmann::ordered_json;

constexpr double kPi = 3.14159265358979323846;
constexpr int kFloat = 5126, kUnsignedByte = 5121, kUnsignedShort = 5123, kUnsignedInt = 5125;
constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

struct Vec3 {
    float x, y, z;
};
Vec3 sub(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 normalize(Vec3 a) {
    float l = std::sqrt(dot(a, a));
    return {a.x / l, a.y / l, a.z / l};
}

// Collects the binary buffer and the JSON of one glTF file.
struct Builder {
    Json doc;
    std::vector<uint8_t> bin;

    Builder() {
        doc["asset"] = {{"version", "2.0"},
                        {"generator", "gltf-lod samples/make_samples.cpp"},
                        {"copyright", "gltf-lod project, CC0 1.0"}};
    }

    void align() {
        while (bin.size() % 4) bin.push_back(0);
    }

    int bufferView(const void* data, size_t size, int target, int byte_stride = 0) {
        align();
        Json v = {{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", size}};
        if (byte_stride) v["byteStride"] = byte_stride;
        if (target) v["target"] = target;
        const uint8_t* p = static_cast<const uint8_t*>(data);
        bin.insert(bin.end(), p, p + size);
        doc["bufferViews"].push_back(v);
        return int(doc["bufferViews"].size()) - 1;
    }

    int accessor(int view, size_t byte_offset, int component_type, size_t count, const char* type,
                 Json min = nullptr, Json max = nullptr) {
        Json a = {{"bufferView", view}};
        if (byte_offset) a["byteOffset"] = byte_offset;
        a["componentType"] = component_type;
        a["count"] = count;
        a["type"] = type;
        if (!min.is_null()) a["min"] = min;
        if (!max.is_null()) a["max"] = max;
        doc["accessors"].push_back(a);
        return int(doc["accessors"].size()) - 1;
    }

    // A tightly packed float accessor of `components` floats per element in its own view.
    int floats(const std::vector<float>& v, int components, const char* type, int target, bool bounds = false) {
        int view = bufferView(v.data(), v.size() * 4, target);
        Json min = nullptr, max = nullptr;
        if (bounds) boundsOf(v.data(), v.size() / components, components, components, min, max);
        return accessor(view, 0, kFloat, v.size() / components, type, min, max);
    }

    static void boundsOf(const float* p, size_t count, int components, int stride_floats, Json& min, Json& max) {
        min = Json::array();
        max = Json::array();
        for (int c = 0; c < components; ++c) {
            float lo = p[c], hi = p[c];
            for (size_t i = 0; i < count; ++i) {
                lo = std::fmin(lo, p[i * stride_floats + c]);
                hi = std::fmax(hi, p[i * stride_floats + c]);
            }
            min.push_back(double(lo));
            max.push_back(double(hi));
        }
    }

    template <class T>
    int indices(const std::vector<T>& idx) {
        int view = bufferView(idx.data(), idx.size() * sizeof(T), kElementArrayBuffer);
        return accessor(view, 0, sizeof(T) == 2 ? kUnsignedShort : kUnsignedInt, idx.size(), "SCALAR");
    }

    bool writeGlb(const std::string& path) {
        align();
        doc["buffers"] = Json::array({{{"byteLength", bin.size()}}});
        std::string json = doc.dump();
        while (json.size() % 4) json.push_back(' ');
        auto u32 = [](std::string& s, uint32_t v) {
            for (int i = 0; i < 4; ++i) s.push_back(char((v >> (8 * i)) & 0xff));
        };
        std::string out;
        u32(out, 0x46546C67u);  // "glTF"
        u32(out, 2);
        u32(out, uint32_t(12 + 8 + json.size() + 8 + bin.size()));
        u32(out, uint32_t(json.size()));
        u32(out, 0x4E4F534Au);  // "JSON"
        out += json;
        u32(out, uint32_t(bin.size()));
        u32(out, 0x004E4942u);  // "BIN\0"
        out.append(reinterpret_cast<const char*>(bin.data()), bin.size());
        return writeFile(path, out);
    }

    bool writeGltf(const std::string& dir, const std::string& name) {
        align();
        doc["buffers"] = Json::array({{{"uri", name + ".bin"}, {"byteLength", bin.size()}}});
        std::string b(reinterpret_cast<const char*>(bin.data()), bin.size());
        return writeFile(dir + "/" + name + ".gltf", doc.dump(2) + "\n") && writeFile(dir + "/" + name + ".bin", b);
    }

    static bool writeFile(const std::string& path, const std::string& bytes) {
        FILE* f = fopen(path.c_str(), "wb");
        if (!f) {
            fprintf(stderr, "make_samples: cannot write %s\n", path.c_str());
            return false;
        }
        bool ok = fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
        ok = fclose(f) == 0 && ok;
        if (!ok) fprintf(stderr, "make_samples: cannot write %s\n", path.c_str());
        return ok;
    }
};

// ---------------------------------------------------------------------------------------------
// A tiny PNG, written by hand: RGB, zlib with stored (uncompressed) blocks.
// ---------------------------------------------------------------------------------------------

uint32_t crc32(const uint8_t* p, size_t n, uint32_t crc = 0) {
    crc = ~crc;
    for (size_t i = 0; i < n; ++i) {
        crc ^= p[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

std::vector<uint8_t> checkerPng(int size) {
    std::vector<uint8_t> raw;
    for (int y = 0; y < size; ++y) {
        raw.push_back(0);  // filter: none
        for (int x = 0; x < size; ++x) {
            bool dark = ((x / 4) + (y / 4)) % 2;
            raw.push_back(dark ? 40 : uint8_t(200 + x));
            raw.push_back(dark ? 60 : uint8_t(120 + 3 * y));
            raw.push_back(dark ? 140 : 60);
        }
    }
    // zlib stream: header, stored blocks of at most 65535 bytes, adler32.
    std::vector<uint8_t> z = {0x78, 0x01};
    for (size_t at = 0; at < raw.size() || at == 0;) {
        size_t n = std::min<size_t>(65535, raw.size() - at);
        bool last = at + n == raw.size();
        z.push_back(last ? 1 : 0);
        z.push_back(uint8_t(n & 0xff));
        z.push_back(uint8_t(n >> 8));
        z.push_back(uint8_t(~n & 0xff));
        z.push_back(uint8_t((~n >> 8) & 0xff));
        z.insert(z.end(), raw.begin() + at, raw.begin() + at + n);
        at += n;
        if (last) break;
    }
    uint32_t a = 1, b = 0;
    for (uint8_t c : raw) {
        a = (a + c) % 65521;
        b = (b + a) % 65521;
    }
    uint32_t adler = (b << 16) | a;
    for (int i = 3; i >= 0; --i) z.push_back(uint8_t(adler >> (8 * i)));

    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    auto chunk = [&](const char* type, const std::vector<uint8_t>& data) {
        uint32_t n = uint32_t(data.size());
        for (int i = 3; i >= 0; --i) png.push_back(uint8_t(n >> (8 * i)));
        std::vector<uint8_t> td(type, type + 4);
        td.insert(td.end(), data.begin(), data.end());
        png.insert(png.end(), td.begin(), td.end());
        uint32_t c = crc32(td.data(), td.size());
        for (int i = 3; i >= 0; --i) png.push_back(uint8_t(c >> (8 * i)));
    };
    std::vector<uint8_t> ihdr;
    for (int k = 0; k < 2; ++k)
        for (int i = 3; i >= 0; --i) ihdr.push_back(uint8_t(uint32_t(size) >> (8 * i)));
    ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8-bit RGB, deflate, no filter, no interlace
    chunk("IHDR", ihdr);
    chunk("IDAT", z);
    chunk("IEND", {});
    return png;
}

// Appends triangle (a, b, c), wound so that its normal points along `outward`.
template <class T>
void triangle(std::vector<T>& idx, const std::vector<float>& pos, uint32_t a, uint32_t b, uint32_t c, Vec3 outward) {
    auto p = [&](uint32_t i) { return Vec3{pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]}; };
    Vec3 n = cross(sub(p(b), p(a)), sub(p(c), p(a)));
    if (dot(n, outward) < 0) std::swap(b, c);
    idx.push_back(T(a));
    idx.push_back(T(b));
    idx.push_back(T(c));
}

// ---------------------------------------------------------------------------------------------
// (a) uv_sphere.glb
// ---------------------------------------------------------------------------------------------

bool makeUvSphere(const std::string& dir) {
    const int segments = 64, rings = 32;
    const float radius = 1.0f;
    std::vector<float> pos, nrm, uv;
    // Row i (latitude), column j (longitude, j = segments repeats column 0 with u = 1). The pole
    // rows hold one vertex per column at the exact pole, each with its own u: seams.
    for (int i = 0; i <= rings; ++i) {
        for (int j = 0; j <= segments; ++j) {
            Vec3 p;
            if (i == 0 || i == rings) {
                p = {0.0f, i == 0 ? radius : -radius, 0.0f};
            } else {
                double theta = kPi * i / rings, phi = 2 * kPi * (j % segments) / segments;
                p = {float(radius * std::sin(theta) * std::cos(phi)), float(radius * std::cos(theta)),
                     float(-radius * std::sin(theta) * std::sin(phi))};
            }
            Vec3 n = normalize(p);
            pos.insert(pos.end(), {p.x, p.y, p.z});
            nrm.insert(nrm.end(), {n.x, n.y, n.z});
            float u = (i == 0 || i == rings) ? (j + 0.5f) / segments : float(j) / segments;
            uv.insert(uv.end(), {u, float(i) / rings});
        }
    }
    auto id = [&](int i, int j) { return uint32_t(i * (segments + 1) + j); };
    std::vector<uint16_t> idx;
    for (int i = 0; i < rings; ++i) {
        for (int j = 0; j < segments; ++j) {
            uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            Vec3 out = {pos[3 * b] + pos[3 * d], pos[3 * b + 1] + pos[3 * d + 1], pos[3 * b + 2] + pos[3 * d + 2]};
            if (i != 0) triangle(idx, pos, a, b, d, out);
            if (i != rings - 1) triangle(idx, pos, b, c, d, out);
        }
    }

    Builder g;
    Json prim;
    prim["attributes"]["POSITION"] = g.floats(pos, 3, "VEC3", kArrayBuffer, true);
    prim["attributes"]["NORMAL"] = g.floats(nrm, 3, "VEC3", kArrayBuffer);
    prim["attributes"]["TEXCOORD_0"] = g.floats(uv, 2, "VEC2", kArrayBuffer);
    prim["indices"] = g.indices(idx);
    prim["material"] = 0;
    prim["mode"] = 4;
    std::vector<uint8_t> png = checkerPng(32);
    int png_view = g.bufferView(png.data(), png.size(), 0);

    Json& d = g.doc;
    d["extensionsUsed"] = {"KHR_texture_transform"};
    d["scene"] = 0;
    d["scenes"] = Json::array({{{"name", "Scene"}, {"nodes", {0, 1}}, {"extras", {{"purpose", "gltf-lod sample"}}}}});
    d["nodes"] = Json::array({{{"name", "Sphere"}, {"mesh", 0}, {"translation", {0.0, 0.5, 0.0}},
                               {"extras", {{"note", "seams at u = 0/1 and at both poles"}}}},
                              {{"name", "Camera"}, {"camera", 0}, {"translation", {0.0, 0.5, 4.0}}}});
    d["cameras"] = Json::array(
        {{{"name", "Camera"}, {"type", "perspective"}, {"perspective", {{"yfov", 0.7}, {"znear", 0.05}, {"zfar", 100.0}, {"aspectRatio", 1.5}}}}});
    d["meshes"] = Json::array({{{"name", "Sphere"}, {"primitives", {prim}}}});
    Json tex_info = {{"index", 0}, {"extensions", {{"KHR_texture_transform", {{"scale", {2.0, 1.0}}}}}}};
    d["materials"] = Json::array({{{"name", "Checker"},
                                   {"pbrMetallicRoughness",
                                    {{"baseColorTexture", tex_info}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.8}}}}});
    d["textures"] = Json::array({{{"sampler", 0}, {"source", 0}}});
    d["samplers"] = Json::array({{{"magFilter", 9728}, {"minFilter", 9986}, {"wrapS", 10497}, {"wrapT", 33071}}});
    d["images"] = Json::array({{{"name", "checker"}, {"bufferView", png_view}, {"mimeType", "image/png"}}});
    return g.writeGlb(dir + "/uv_sphere.glb");
}

// ---------------------------------------------------------------------------------------------
// (b) two_materials.gltf + two_materials.bin
// ---------------------------------------------------------------------------------------------

float bump(float x, float z) { return 0.08f * std::sin(3.0f * x) * std::cos(2.0f * z) + 0.03f * std::sin(7.0f * x + 5.0f * z); }

bool makeTwoMaterials(const std::string& dir) {
    const int n = 48, split = 24;  // n x n quads over [-1, 1]^2; columns [0, split] and [split, n]
    Builder g;
    Json prims = Json::array();
    for (int part = 0; part < 2; ++part) {
        int c0 = part == 0 ? 0 : split, c1 = part == 0 ? split : n, cols = c1 - c0 + 1;
        // Interleaved POSITION, NORMAL, TEXCOORD_0: 32 bytes per vertex.
        std::vector<float> v, pos;
        for (int r = 0; r <= n; ++r) {
            for (int c = c0; c <= c1; ++c) {
                float x = -1.0f + 2.0f * c / n, z = -1.0f + 2.0f * r / n, y = bump(x, z);
                const float h = 1e-3f;
                Vec3 nn = normalize({-(bump(x + h, z) - bump(x - h, z)) / (2 * h), 1.0f,
                                     -(bump(x, z + h) - bump(x, z - h)) / (2 * h)});
                v.insert(v.end(), {x, y, z, nn.x, nn.y, nn.z, float(c) / n, float(r) / n});
                pos.insert(pos.end(), {x, y, z});
            }
        }
        std::vector<uint32_t> idx;
        for (int r = 0; r < n; ++r) {
            for (int c = 0; c < cols - 1; ++c) {
                uint32_t a = r * cols + c, b = a + 1, d = a + cols, e = d + 1;
                // Alternate the diagonal so the grid has no preferred direction.
                if ((r + c + c0) % 2) {
                    triangle(idx, pos, a, b, e, {0, 1, 0});
                    triangle(idx, pos, a, e, d, {0, 1, 0});
                } else {
                    triangle(idx, pos, a, b, d, {0, 1, 0});
                    triangle(idx, pos, b, e, d, {0, 1, 0});
                }
            }
        }
        size_t count = v.size() / 8;
        int view = g.bufferView(v.data(), v.size() * 4, kArrayBuffer, 32);
        Json min, max;
        Builder::boundsOf(v.data(), count, 3, 8, min, max);
        Json prim;
        prim["attributes"]["POSITION"] = g.accessor(view, 0, kFloat, count, "VEC3", min, max);
        prim["attributes"]["NORMAL"] = g.accessor(view, 12, kFloat, count, "VEC3");
        prim["attributes"]["TEXCOORD_0"] = g.accessor(view, 24, kFloat, count, "VEC2");
        prim["indices"] = g.indices(idx);
        prim["material"] = part;
        prims.push_back(prim);
    }
    Json& d = g.doc;
    d["scene"] = 0;
    d["scenes"] = Json::array({{{"nodes", {0}}}});
    d["nodes"] = Json::array({{{"name", "Plane"}, {"mesh", 0}, {"rotation", {0.0, 0.38268343236508984, 0.0, 0.9238795325112867}},
                               {"scale", {2.0, 2.0, 2.0}}}});
    d["meshes"] = Json::array({{{"name", "BumpyPlane"}, {"primitives", prims}, {"extras", {{"materials", "left red, right blue"}}}}});
    d["materials"] = Json::array({{{"name", "Red"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.1, 0.1, 1.0}}, {"metallicFactor", 0.0}}}},
                                  {{"name", "Blue"}, {"doubleSided", true},
                                   {"pbrMetallicRoughness", {{"baseColorFactor", {0.1, 0.2, 0.8, 1.0}}, {"roughnessFactor", 0.3}}}}});
    return g.writeGltf(dir, "two_materials");
}

// ---------------------------------------------------------------------------------------------
// (c) skinned_cylinder.glb
// ---------------------------------------------------------------------------------------------

bool makeSkinnedCylinder(const std::string& dir) {
    const int segments = 48, rings = 60;
    const float radius = 0.3f, height = 3.0f;
    std::vector<float> pos, nrm, uv, weights;
    std::vector<uint8_t> joints;
    for (int i = 0; i <= rings; ++i) {
        float y = height * i / rings;
        // Joints sit at y = 0, 1, 2; blend linearly between the two nearest.
        float w[3] = {0, 0, 0};
        if (y >= 2.0f) {
            w[2] = 1.0f;
        } else {
            int k = int(y);
            float t = y - float(k);
            w[k] = 1.0f - t;
            w[k + 1] = t;
        }
        for (int j = 0; j <= segments; ++j) {
            double phi = 2 * kPi * (j % segments) / segments;
            float cx = float(std::cos(phi)), sz = float(-std::sin(phi));
            pos.insert(pos.end(), {radius * cx, y, radius * sz});
            Vec3 n = normalize({cx, 0.0f, sz});
            nrm.insert(nrm.end(), {n.x, n.y, n.z});
            uv.insert(uv.end(), {float(j) / segments, 1.0f - float(i) / rings});
            // Up to two influences; a slot with zero weight gets joint 0, as the validator wants.
            uint8_t jj[4] = {0, 0, 0, 0};
            float ww[4] = {0, 0, 0, 0};
            for (int k = 0, slot = 0; k < 3; ++k) {
                if (w[k] == 0.0f) continue;
                jj[slot] = uint8_t(k);
                ww[slot++] = w[k];
            }
            joints.insert(joints.end(), jj, jj + 4);
            weights.insert(weights.end(), ww, ww + 4);
        }
    }
    std::vector<uint16_t> idx;
    auto id = [&](int i, int j) { return uint32_t(i * (segments + 1) + j); };
    for (int i = 0; i < rings; ++i) {
        for (int j = 0; j < segments; ++j) {
            uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            Vec3 out = {pos[3 * a] + pos[3 * c], 0.0f, pos[3 * a + 2] + pos[3 * c + 2]};
            triangle(idx, pos, a, b, c, out);
            triangle(idx, pos, a, c, d, out);
        }
    }
    Builder g;
    Json prim;
    prim["attributes"]["POSITION"] = g.floats(pos, 3, "VEC3", kArrayBuffer, true);
    prim["attributes"]["NORMAL"] = g.floats(nrm, 3, "VEC3", kArrayBuffer);
    prim["attributes"]["TEXCOORD_0"] = g.floats(uv, 2, "VEC2", kArrayBuffer);
    int jv = g.bufferView(joints.data(), joints.size(), kArrayBuffer);
    prim["attributes"]["JOINTS_0"] = g.accessor(jv, 0, kUnsignedByte, joints.size() / 4, "VEC4");
    prim["attributes"]["WEIGHTS_0"] = g.floats(weights, 4, "VEC4", kArrayBuffer);
    prim["indices"] = g.indices(idx);
    prim["material"] = 0;

    // Joint k is at (0, k, 0) in the bind pose: its inverse bind matrix translates by -k.
    std::vector<float> ibm;
    for (int k = 0; k < 3; ++k) ibm.insert(ibm.end(), {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, float(-k), 0, 1});
    int ibm_acc = g.floats(ibm, 16, "MAT4", 0);

    // Bend: Mid and Top rotate about z by 0 -> 30 -> 0 degrees (Top the other way) over 2 s.
    std::vector<float> times = {0.0f, 1.0f, 2.0f};
    int time_acc = g.floats(times, 1, "SCALAR", 0, true);
    float s = float(std::sin(kPi / 12)), c = float(std::cos(kPi / 12));
    std::vector<float> rot_mid = {0, 0, 0, 1, 0, 0, s, c, 0, 0, 0, 1};
    std::vector<float> rot_top = {0, 0, 0, 1, 0, 0, -s, c, 0, 0, 0, 1};
    int mid_acc = g.floats(rot_mid, 4, "VEC4", 0);
    int top_acc = g.floats(rot_top, 4, "VEC4", 0);

    Json& d = g.doc;
    d["scene"] = 0;
    d["scenes"] = Json::array({{{"nodes", {0, 1}}}});
    d["nodes"] = Json::array({{{"name", "Cylinder"}, {"mesh", 0}, {"skin", 0}},
                              {{"name", "Root"}, {"children", {2}}},
                              {{"name", "Mid"}, {"translation", {0.0, 1.0, 0.0}}, {"children", {3}}},
                              {{"name", "Top"}, {"translation", {0.0, 1.0, 0.0}}}});
    d["skins"] = Json::array({{{"name", "Chain"}, {"inverseBindMatrices", ibm_acc}, {"joints", {1, 2, 3}}, {"skeleton", 1}}});
    d["meshes"] = Json::array({{{"name", "Cylinder"}, {"primitives", {prim}}}});
    d["materials"] = Json::array({{{"name", "Skin"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.7, 0.5, 1.0}}}}}});
    d["animations"] = Json::array(
        {{{"name", "Bend"},
          {"channels", {{{"sampler", 0}, {"target", {{"node", 2}, {"path", "rotation"}}}},
                        {{"sampler", 1}, {"target", {{"node", 3}, {"path", "rotation"}}}}}},
          {"samplers", {{{"input", time_acc}, {"output", mid_acc}, {"interpolation", "LINEAR"}},
                        {{"input", time_acc}, {"output", top_acc}, {"interpolation", "LINEAR"}}}}}});
    return g.writeGlb(dir + "/skinned_cylinder.glb");
}

// ---------------------------------------------------------------------------------------------
// (d) morph_shape.glb
// ---------------------------------------------------------------------------------------------

// Torus point at (u, v) in [0, 1)^2 with morph weights w0 (inflate) and w1 (twist) fully applied.
Vec3 torusPoint(double u, double v, int target) {
    const double major = 1.0, minor = 0.35;
    double a = 2 * kPi * u, b = 2 * kPi * v;
    double r = minor;
    if (target == 0) r *= 1.0 + 0.4 * (0.5 + 0.5 * std::sin(3 * a));  // inflate, 3 lobes
    double x = (major + r * std::cos(b)) * std::cos(a), y = r * std::sin(b), z = -(major + r * std::cos(b)) * std::sin(a);
    if (target == 1) {  // twist about y, by an angle growing with height
        double t = 1.2 * y;
        double xr = x * std::cos(t) - z * std::sin(t), zr = x * std::sin(t) + z * std::cos(t);
        x = xr;
        z = zr;
        y *= 1.5;
    }
    return {float(x), float(y), float(z)};
}

// The normal from central differences; the parametrization keeps one orientation over the whole
// (smoothly deformed) torus, so one sign, fixed on the base torus, points every normal outwards.
Vec3 torusNormal(double u, double v, int target) {
    const double h = 1e-4;
    auto raw = [&](double uu, double vv, int t) {
        return cross(sub(torusPoint(uu + h, vv, t), torusPoint(uu - h, vv, t)),
                     sub(torusPoint(uu, vv + h, t), torusPoint(uu, vv - h, t)));
    };
    float sign = raw(0.0, 0.0, -1).x > 0 ? 1.0f : -1.0f;  // at (u, v) = 0 outward is +x
    Vec3 n = normalize(raw(u, v, target));
    return {sign * n.x, sign * n.y, sign * n.z};
}

bool makeMorphShape(const std::string& dir) {
    const int nu = 64, nv = 32;
    std::vector<float> pos, nrm, dpos[2], dnrm[2];
    for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) {
            double u = double(i) / nu, v = double(j) / nv;
            Vec3 p = torusPoint(u, v, -1), n = torusNormal(u, v, -1);
            pos.insert(pos.end(), {p.x, p.y, p.z});
            nrm.insert(nrm.end(), {n.x, n.y, n.z});
            for (int t = 0; t < 2; ++t) {
                Vec3 dp = sub(torusPoint(u, v, t), p), dn = sub(torusNormal(u, v, t), n);
                dpos[t].insert(dpos[t].end(), {dp.x, dp.y, dp.z});
                dnrm[t].insert(dnrm[t].end(), {dn.x, dn.y, dn.z});
            }
        }
    }
    std::vector<uint32_t> idx;
    auto id = [&](int i, int j) { return uint32_t((i % nu) * nv + (j % nv)); };
    for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) {
            uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
            Vec3 out = {nrm[3 * a] + nrm[3 * c], nrm[3 * a + 1] + nrm[3 * c + 1], nrm[3 * a + 2] + nrm[3 * c + 2]};
            triangle(idx, pos, a, b, c, out);
            triangle(idx, pos, a, c, d, out);
        }
    }
    Builder g;
    Json prim;
    prim["attributes"]["POSITION"] = g.floats(pos, 3, "VEC3", kArrayBuffer, true);
    prim["attributes"]["NORMAL"] = g.floats(nrm, 3, "VEC3", kArrayBuffer);
    prim["indices"] = g.indices(idx);
    prim["material"] = 0;
    for (int t = 0; t < 2; ++t)
        prim["targets"].push_back({{"POSITION", g.floats(dpos[t], 3, "VEC3", kArrayBuffer, true)},
                                   {"NORMAL", g.floats(dnrm[t], 3, "VEC3", kArrayBuffer)}});

    // Weights animation: (0,0) -> (1,0) -> (0,1) -> (0,0) over 3 s.
    std::vector<float> times = {0.0f, 1.0f, 2.0f, 3.0f};
    std::vector<float> values = {0, 0, 1, 0, 0, 1, 0, 0};
    int time_acc = g.floats(times, 1, "SCALAR", 0, true);
    int value_acc = g.floats(values, 1, "SCALAR", 0);

    Json& d = g.doc;
    d["scene"] = 0;
    d["scenes"] = Json::array({{{"nodes", {0}}}});
    d["nodes"] = Json::array({{{"name", "Shape"}, {"mesh", 0}, {"scale", {1.5, 1.5, 1.5}}}});
    d["meshes"] = Json::array({{{"name", "Torus"}, {"primitives", {prim}}, {"weights", {0.0, 0.0}},
                                {"extras", {{"targetNames", {"Inflate", "Twist"}}}}}});
    d["materials"] = Json::array({{{"name", "Clay"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.6, 0.6, 0.55, 1.0}}, {"metallicFactor", 0.0}}}}});
    d["animations"] = Json::array({{{"name", "Morph"},
                                    {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "weights"}}}}}},
                                    {"samplers", {{{"input", time_acc}, {"output", value_acc}, {"interpolation", "LINEAR"}}}}}});
    return g.writeGlb(dir + "/morph_shape.glb");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        fprintf(stderr, "usage: make_samples OUT_DIR\n");
        return 1;
    }
    std::string dir = argv[1];
    bool ok = makeUvSphere(dir);
    ok = makeTwoMaterials(dir) && ok;
    ok = makeSkinnedCylinder(dir) && ok;
    ok = makeMorphShape(dir) && ok;
    return ok ? 0 : 4;
}
