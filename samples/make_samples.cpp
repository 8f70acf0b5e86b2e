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
// and six hard-surface test meshes (issue 8), as game and CAD exporters write them: each one
// mesh, one node, one scene, one material; closed ones are watertight by position and wound
// counter-clockwise seen from outside; hard edges split the vertices (same position, own normal).
//   panel_cutout.glb        a single-sided plane (z = 0, normal +z) 2 x 1 with a semicircular
//                           cutout (48 segments) in its lower long edge; a polar grid, 1728
//                           triangles; planar TEXCOORD_0, the 32x32 checker as baseColorTexture.
//   hex_bolt.glb            a hex bolt: flat-shaded hexagonal head, smooth cylindrical shank in 20
//                           rings, flat end cap; 2232 triangles, NORMAL only.
//   spur_gear.glb           a 16-tooth spur gear (trapezoid teeth, flat faces, smooth bore),
//                           tessellated front and back faces; 3072 triangles, NORMAL only.
//   box_hole.glb            a box with a round through-hole (smooth bore) between two opposite
//                           faces, all faces tessellated; 3072 triangles, NORMAL only.
//   icosphere_flat.glb      a flat-shaded icosphere (level 3, 1280 triangles): every triangle
//                           has three vertices of its own with its face normal; TEXCOORD_0, but
//                           the material has no texture.
//   bevel_cube_unwelded.glb a cube with a chamfer on every edge (1196 triangles), non-indexed:
//                           every corner its own vertex, NORMAL flat per face and chamfer,
//                           TEXCOORD_0, and a TANGENT per triangle that differs (by up to about
//                           0.5 degrees) between corners sharing a position, normal and UV; the
//                           material has a normalTexture (an embedded 32x32 rivet normal map).
// and six failure-class meshes (issue 18), flat-shaded like the game assets whose levels broke;
// each closed piece is its own shell (no vertex shared with another piece), as exporters write
// separate objects merged into one mesh:
//   post_on_base.glb        a thin round post (radius 0.03, 1.0 high, 12 sides, smooth) standing
//                           on a 1 x 0.1 x 1 base slab; 2 shells.
//   bevelled_slab.glb       a 2 x 0.12 x 2 slab with a 0.03 chamfer on its top edges; 1 shell.
//   door_box.glb            a 2 x 1.5 x 1 box with a 0.5 x 1.0 door opening through it, front to
//                           back, from the floor up; 1 shell of genus 1.
//   robot_head.glb          a flat-shaded "robot head": a 1 x 0.9 x 0.9 box, two eye boxes and
//                           four rivets standing proud of its front, an antenna post on top; 8
//                           shells.
//   finned_part.glb         a cylinder (radius 0.3, 0.6 high) with 8 radial fins 0.02 thick and
//                           0.25 deep; 9 shells.
//   brush_room.glb          a brush-style room: floor, ceiling and four walls, each a closed
//                           0.1-thick box whose big faces are split into coplanar pieces (a 4 x 4
//                           grid of quads, as a level editor's brush faces are); 6 shells.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cassert>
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
Vec3 add(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 scale(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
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

// An RGB PNG of `size` x `size` pixels; pixel(x, y, rgb) fills rgb[0..2].
template <class Pixel>
std::vector<uint8_t> rgbPng(int size, Pixel pixel) {
    std::vector<uint8_t> raw;
    for (int y = 0; y < size; ++y) {
        raw.push_back(0);  // filter: none
        for (int x = 0; x < size; ++x) {
            uint8_t rgb[3];
            pixel(x, y, rgb);
            raw.insert(raw.end(), rgb, rgb + 3);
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

std::vector<uint8_t> checkerPng(int size) {
    return rgbPng(size, [](int x, int y, uint8_t* rgb) {
        bool dark = ((x / 4) + (y / 4)) % 2;
        rgb[0] = dark ? 40 : uint8_t(200 + x);
        rgb[1] = dark ? 60 : uint8_t(120 + 3 * y);
        rgb[2] = dark ? 140 : 60;
    });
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

// ---------------------------------------------------------------------------------------------
// (e) hard-surface test meshes (issue 8): one mesh, one node, one scene, one material each
// ---------------------------------------------------------------------------------------------

// Points are computed in double and rounded to float once, by the same expression wherever two
// faces meet, so that the vertices of a hard edge are split but bit-identical in position.
struct Vec2d {
    double x, y;
};
Vec2d lerp(Vec2d a, Vec2d b, double t) { return {a.x * (1 - t) + b.x * t, a.y * (1 - t) + b.y * t}; }  // exact at t = 0, 1
double length(Vec2d a) { return std::sqrt(a.x * a.x + a.y * a.y); }

// Unit direction of ray i of n around a circle, exact on the axes.
Vec2d rayDir(int i, int n) {
    i %= n;
    if (4 * i % n == 0) {
        const Vec2d axis[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
        return axis[4 * i / n];
    }
    double a = 2 * kPi * i / n;
    return {std::cos(a), std::sin(a)};
}

// A point at radius r along a ray, the radius growing geometrically from r0 (t = 0) to r1
// (t = 1), so that rings of a polar grid keep their cells close to square.
double gradedRadius(double r0, double r1, double t) { return t == 1.0 ? r1 : r0 * std::pow(r1 / r0, t); }

// An indexed mesh under construction. Each flat face (or smooth group) makes its own vertices,
// so that two faces meeting at a hard edge share positions but not vertices.
struct HardMesh {
    std::vector<float> pos, nrm, uv;
    std::vector<uint16_t> idx;

    uint32_t vertex(Vec3 p, Vec3 n, float u = 0.0f, float v = 0.0f) {
        pos.insert(pos.end(), {p.x, p.y, p.z});
        nrm.insert(nrm.end(), {n.x, n.y, n.z});
        uv.insert(uv.end(), {u, v});
        return uint32_t(pos.size() / 3 - 1);
    }
    Vec3 normal(uint32_t i) const { return {nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]}; }
};
using IdGrid = std::vector<std::vector<uint32_t>>;

// Two triangles per cell of ids[row][column], the diagonals alternating so that the
// triangulation has no preferred direction, each wound to face along the vertex normals. A
// cell with a repeated id (a row holding one centre vertex: a fan) gives one triangle.
void quads(HardMesh& m, const IdGrid& ids) {
    for (size_t r = 0; r + 1 < ids.size(); ++r) {
        for (size_t c = 0; c + 1 < ids[r].size(); ++c) {
            uint32_t a = ids[r][c], b = ids[r][c + 1], d = ids[r + 1][c], e = ids[r + 1][c + 1];
            Vec3 out = add(add(m.normal(a), m.normal(b)), add(m.normal(d), m.normal(e)));
            auto emit = [&](uint32_t x, uint32_t y, uint32_t z) {
                if (x != y && y != z && x != z) triangle(m.idx, m.pos, x, y, z, out);
            };
            if ((r + c) % 2) {
                emit(a, b, e);
                emit(a, e, d);
            } else {
                emit(a, b, d);
                emit(b, e, d);
            }
        }
    }
}

// Writes a .glb of one mesh ("name") in one node of one scene with one material. Empty uv or
// tan leave that attribute out; a null idx writes a non-indexed primitive; a non-empty png
// becomes image 0 of texture 0 for the material to refer to.
bool writeSingleMesh(const std::string& path, const char* name, const std::vector<float>& pos, const std::vector<float>& nrm,
                     const std::vector<float>& uv, const std::vector<float>& tan, const std::vector<uint16_t>* idx,
                     const Json& material, const std::vector<uint8_t>& png, const char* image_name) {
    Builder g;
    Json prim;
    prim["attributes"]["POSITION"] = g.floats(pos, 3, "VEC3", kArrayBuffer, true);
    prim["attributes"]["NORMAL"] = g.floats(nrm, 3, "VEC3", kArrayBuffer);
    if (!uv.empty()) prim["attributes"]["TEXCOORD_0"] = g.floats(uv, 2, "VEC2", kArrayBuffer);
    if (!tan.empty()) prim["attributes"]["TANGENT"] = g.floats(tan, 4, "VEC4", kArrayBuffer);
    if (idx) prim["indices"] = g.indices(*idx);
    prim["material"] = 0;
    Json& d = g.doc;
    if (!png.empty()) {
        int png_view = g.bufferView(png.data(), png.size(), 0);
        d["textures"] = Json::array({{{"sampler", 0}, {"source", 0}}});
        d["samplers"] = Json::array({{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 10497}, {"wrapT", 10497}}});
        d["images"] = Json::array({{{"name", image_name}, {"bufferView", png_view}, {"mimeType", "image/png"}}});
    }
    d["scene"] = 0;
    d["scenes"] = Json::array({{{"nodes", {0}}}});
    d["nodes"] = Json::array({{{"name", name}, {"mesh", 0}}});
    d["meshes"] = Json::array({{{"name", name}, {"primitives", {prim}}}});
    d["materials"] = Json::array({material});
    return g.writeGlb(path);
}

bool writeHardMesh(const std::string& path, const char* name, const HardMesh& m, bool with_uv, const Json& material,
                   const std::vector<uint8_t>& png = {}, const char* image_name = nullptr) {
    assert(m.pos.size() / 3 <= 65536);
    return writeSingleMesh(path, name, m.pos, m.nrm, with_uv ? m.uv : std::vector<float>(), {}, &m.idx, material, png, image_name);
}

Vec3 toFloat(Vec2d p, double z) { return {float(p.x), float(p.y), float(z)}; }

// (e1) panel_cutout.glb: the plane z = 0 over [-1, 1] x [0, 1] less the half disc of radius
// 0.35 around the origin. The panel is star-shaped around the origin, so it is a polar grid: 48
// rays over the semicircle, each from the cutout to the panel's outline in 18 graded steps.
bool makePanelCutout(const std::string& dir) {
    const int segments = 48, rings = 18;
    const double half_w = 1.0, height = 1.0, radius = 0.35;
    HardMesh m;
    IdGrid ids(rings + 1);
    for (int i = 0; i <= segments; ++i) {
        Vec2d d = rayDir(i, 2 * segments);  // angle pi i / segments, exact at 0, 90, 180 degrees
        // Where the ray leaves the panel: the side edges or the top edge.
        double far = d.y * half_w >= std::fabs(d.x) * height ? height / d.y : half_w / std::fabs(d.x);
        for (int j = 0; j <= rings; ++j) {
            double r = gradedRadius(radius, far, double(j) / rings);
            Vec2d p = {r * d.x, r * d.y};
            if (j == rings) {  // exactly on the outline
                if (d.y * half_w >= std::fabs(d.x) * height) p.y = height;
                else p.x = std::copysign(half_w, d.x);
            }
            Vec3 q = toFloat(p, 0.0);
            ids[j].push_back(m.vertex(q, {0, 0, 1}, float((p.x + half_w) / (2 * half_w)), float(1.0 - p.y / height)));
        }
    }
    quads(m, ids);
    Json material = {{"name", "PaintedPanel"},
                     {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.6}}}};
    return writeHardMesh(dir + "/panel_cutout.glb", "PanelCutout", m, true, material, checkerPng(32), "checker");
}

// (e2) hex_bolt.glb: a M10x40-like bolt, y up, in units of the shank diameter: a hexagonal
// head (across flats 1.6, height 0.64, y in [0, 0.64]) on a shank of radius 0.5 down to y = -4.
// 36 rays around the axis, 6 per side of the hexagon, give every ring its points.
bool makeHexBolt(const std::string& dir) {
    const int rays = 36, top_rings = 4, under_rings = 2, side_rows = 3, shank_rows = 20, cap_rings = 3;
    const double apothem = 0.8, head_h = 0.64, shank_r = 0.5, length = 4.0;
    // Ray k in the xz plane (x = cos, z = -sin) and where it meets the hexagon (corners on rays 6j).
    auto ray = [&](int k) { return rayDir(k, rays); };
    auto hexagon = [&](int k) {
        int side = (k % rays) / 6;
        double off = 2 * kPi * (k % rays) / rays - (side + 0.5) * kPi / 3;
        Vec2d d = ray(k);
        double r = apothem / std::cos(off);
        return Vec2d{r * d.x, r * d.y};
    };
    auto at = [](Vec2d p, double y) { return Vec3{float(p.x), float(y), float(-p.y)}; };
    HardMesh m;
    // Head top (+y) and underside (-y, from the shank circle out to the hexagon), bottom cap.
    IdGrid top(top_rings + 1), under(under_rings + 1), cap(cap_rings + 1);
    uint32_t top_centre = m.vertex(at({0, 0}, head_h), {0, 1, 0});
    uint32_t cap_centre = m.vertex(at({0, 0}, -length), {0, -1, 0});
    for (int k = 0; k <= rays; ++k) {
        top[0].push_back(top_centre);
        cap[0].push_back(cap_centre);
        Vec2d d = ray(k), circle = {shank_r * d.x, shank_r * d.y};
        for (int j = 1; j <= top_rings; ++j)
            top[j].push_back(k == rays ? top[j][0] : m.vertex(at(lerp({0, 0}, hexagon(k), double(j) / top_rings), head_h), {0, 1, 0}));
        for (int j = 0; j <= under_rings; ++j)
            under[j].push_back(k == rays ? under[j][0] : m.vertex(at(lerp(circle, hexagon(k), double(j) / under_rings), 0.0), {0, -1, 0}));
        for (int j = 1; j <= cap_rings; ++j)
            cap[j].push_back(k == rays ? cap[j][0] : m.vertex(at(lerp({0, 0}, circle, double(j) / cap_rings), -length), {0, -1, 0}));
    }
    quads(m, top);
    quads(m, under);
    quads(m, cap);
    // The six flat sides of the head, each with its own vertices.
    for (int side = 0; side < 6; ++side) {
        Vec2d nd = rayDir(2 * side + 1, 12);
        Vec3 n = {float(nd.x), 0.0f, float(-nd.y)};
        IdGrid face(side_rows + 1);
        for (int r = 0; r <= side_rows; ++r)
            for (int k = 6 * side; k <= 6 * side + 6; ++k) face[r].push_back(m.vertex(at(hexagon(k), head_h * (double(r) / side_rows)), n));
        quads(m, face);
    }
    // The shank, smooth around, in rings along its length (y = +0 at the top, like the head's
    // underside, not -0).
    IdGrid shank(shank_rows + 1);
    for (int r = 0; r <= shank_rows; ++r) {
        for (int k = 0; k <= rays; ++k) {
            Vec2d d = ray(k);
            shank[r].push_back(k == rays ? shank[r][0]
                                         : m.vertex(at({shank_r * d.x, shank_r * d.y}, length * (double(-r) / shank_rows)), at(d, 0.0)));
        }
    }
    quads(m, shank);
    Json material = {{"name", "Steel"},
                     {"pbrMetallicRoughness", {{"baseColorFactor", {0.62, 0.62, 0.64, 1.0}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.35}}}};
    return writeHardMesh(dir + "/hex_bolt.glb", "HexBolt", m, false, material);
}

// (e3) spur_gear.glb: 16 trapezoid teeth on a disc of radius 1 (tip radius 1.22), a bore of
// radius 0.4, 0.3 thick along z. Rays every 5.625 degrees: ray 4t is the centre of tooth t,
// rays 4t -+ 1 the corners of its base (a regular 32-gon of radius 1), ray 4t + 2 the middle of
// the gap. The faces are the hub (a polar grid from the bore to the 32-gon) plus a 2 x 3 grid
// per tooth; the outline and the bore are extruded in 2 rows.
bool makeSpurGear(const std::string& dir) {
    const int teeth = 16, rays = 4 * teeth, hub_rings = 7, tooth_rows = 3, depth_rows = 2;
    const double root_r = 1.0, tip_r = 1.22, tip_half = 0.055, bore_r = 0.4, half_t = 0.15;
    std::vector<Vec2d> outer(rays);  // the 32-gon, sampled on every ray
    for (int i = 0; i < rays; ++i) {
        Vec2d d = rayDir(i, rays);
        double r = i % 2 ? root_r : root_r * std::cos(kPi / rays);
        outer[i] = {r * d.x, r * d.y};
    }
    // tooth[t][row][col]: row 0 on the base (rays 4t-1, 4t, 4t+1), row tooth_rows the tip.
    std::vector<std::vector<std::vector<Vec2d>>> tooth(teeth);
    for (int t = 0; t < teeth; ++t) {
        Vec2d d = rayDir(4 * t, rays), e = {-d.y, d.x};
        Vec2d tip0 = {tip_r * d.x - tip_half * e.x, tip_r * d.y - tip_half * e.y};
        Vec2d tip1 = {tip_r * d.x + tip_half * e.x, tip_r * d.y + tip_half * e.y};
        tooth[t].resize(tooth_rows + 1);
        for (int r = 0; r <= tooth_rows; ++r)
            for (int c = 0; c <= 2; ++c)
                tooth[t][r].push_back(r == 0 ? outer[(4 * t - 1 + c + rays) % rays]
                                             : lerp(outer[(4 * t - 1 + c + rays) % rays], lerp(tip0, tip1, c / 2.0), double(r) / tooth_rows));
    }
    HardMesh m;
    // Front (+z) and back (-z) faces: hub grid, then the teeth on its outer ring.
    for (double z : {half_t, -half_t}) {
        Vec3 n = {0, 0, z > 0 ? 1.0f : -1.0f};
        IdGrid hub(hub_rings + 1);
        for (int i = 0; i <= rays; ++i) {
            Vec2d d = rayDir(i, rays);
            for (int j = 0; j <= hub_rings; ++j) {
                if (i == rays) {
                    hub[j].push_back(hub[j][0]);
                    continue;
                }
                double r = gradedRadius(bore_r, length(outer[i]), double(j) / hub_rings);
                Vec2d p = j == hub_rings ? outer[i] : Vec2d{r * d.x, r * d.y};
                if (j == 0) p = {bore_r * d.x, bore_r * d.y};
                hub[j].push_back(m.vertex(toFloat(p, z), n));
            }
        }
        quads(m, hub);
        for (int t = 0; t < teeth; ++t) {
            IdGrid g(tooth_rows + 1);
            for (int c = 0; c <= 2; ++c) g[0].push_back(hub[hub_rings][(4 * t - 1 + c + rays) % rays]);
            for (int r = 1; r <= tooth_rows; ++r)
                for (int c = 0; c <= 2; ++c) g[r].push_back(m.vertex(toFloat(tooth[t][r][c], z), n));
            quads(m, g);
        }
    }
    // Side faces: the outline, counter-clockwise seen from +z, split into its straight pieces
    // (flank, tip, flank, gap per tooth); each piece is one flat face extruded along z.
    auto extrude = [&](const std::vector<Vec2d>& piece) {
        Vec2d a = piece.front(), b = piece.back();
        double l = std::hypot(b.x - a.x, b.y - a.y);
        Vec3 n = {float((b.y - a.y) / l), float(-(b.x - a.x) / l), 0.0f};
        IdGrid g(depth_rows + 1);
        for (int r = 0; r <= depth_rows; ++r) {
            double z = -half_t * (1 - double(r) / depth_rows) + half_t * (double(r) / depth_rows);
            for (const Vec2d& p : piece) g[r].push_back(m.vertex(toFloat(p, z), n));
        }
        quads(m, g);
    };
    for (int t = 0; t < teeth; ++t) {
        std::vector<Vec2d> flank0, tip, flank1;
        for (int r = 0; r <= tooth_rows; ++r) flank0.push_back(tooth[t][r][0]);
        for (int c = 0; c <= 2; ++c) tip.push_back(tooth[t][tooth_rows][c]);
        for (int r = tooth_rows; r >= 0; --r) flank1.push_back(tooth[t][r][2]);
        extrude(flank0);
        extrude(tip);
        extrude(flank1);
        extrude({outer[4 * t + 1], outer[4 * t + 2], outer[(4 * t + 3) % rays]});
    }
    // The bore, smooth, its normals towards the axis.
    IdGrid bore(depth_rows + 1);
    for (int r = 0; r <= depth_rows; ++r) {
        double z = -half_t * (1 - double(r) / depth_rows) + half_t * (double(r) / depth_rows);
        for (int i = 0; i <= rays; ++i) {
            Vec2d d = rayDir(i, rays);
            bore[r].push_back(i == rays ? bore[r][0] : m.vertex(toFloat({bore_r * d.x, bore_r * d.y}, z), {float(-d.x), float(-d.y), 0.0f}));
        }
    }
    quads(m, bore);
    Json material = {{"name", "Brass"},
                     {"pbrMetallicRoughness", {{"baseColorFactor", {0.78, 0.6, 0.3, 1.0}}, {"metallicFactor", 1.0}, {"roughnessFactor", 0.4}}}};
    return writeHardMesh(dir + "/spur_gear.glb", "SpurGear", m, false, material);
}

// (e4) box_hole.glb: the box [-1, 1]^2 x [-0.6, 0.6] with a bore of radius 0.45 along z. The
// front and back faces are polar grids of 64 rays (the square's corners on rays 8, 24, 40, 56)
// and 8 graded rings; the four sides and the bore have 4 rows along z.
bool makeBoxHole(const std::string& dir) {
    const int rays = 64, rings = 8, depth_rows = 4;
    const double half = 1.0, half_d = 0.6, hole_r = 0.45;
    std::vector<Vec2d> square(rays);
    for (int i = 0; i < rays; ++i) {
        Vec2d d = rayDir(i, rays);
        if (i % (rays / 4) == rays / 8) square[i] = {std::copysign(half, d.x), std::copysign(half, d.y)};
        else if (std::fabs(d.x) > std::fabs(d.y)) square[i] = {std::copysign(half, d.x), half * d.y / std::fabs(d.x)};
        else square[i] = {half * d.x / std::fabs(d.y), std::copysign(half, d.y)};
    }
    auto depth = [&](int r) { return -half_d * (1 - double(r) / depth_rows) + half_d * (double(r) / depth_rows); };
    HardMesh m;
    for (double z : {half_d, -half_d}) {
        Vec3 n = {0, 0, z > 0 ? 1.0f : -1.0f};
        IdGrid g(rings + 1);
        for (int i = 0; i <= rays; ++i) {
            Vec2d d = rayDir(i, rays);
            for (int j = 0; j <= rings; ++j) {
                if (i == rays) {
                    g[j].push_back(g[j][0]);
                    continue;
                }
                double r = gradedRadius(hole_r, length(square[i]), double(j) / rings);
                Vec2d p = j == rings ? square[i] : Vec2d{r * d.x, r * d.y};
                if (j == 0) p = {hole_r * d.x, hole_r * d.y};
                g[j].push_back(m.vertex(toFloat(p, z), n));
            }
        }
        quads(m, g);
    }
    for (int side = 0; side < 4; ++side) {
        Vec2d nd = rayDir(side, 4);
        Vec3 n = {float(nd.x), float(nd.y), 0.0f};
        IdGrid g(depth_rows + 1);
        for (int r = 0; r <= depth_rows; ++r)
            for (int i = side * rays / 4 - rays / 8; i <= side * rays / 4 + rays / 8; ++i)
                g[r].push_back(m.vertex(toFloat(square[(i + rays) % rays], depth(r)), n));
        quads(m, g);
    }
    IdGrid bore(depth_rows + 1);
    for (int r = 0; r <= depth_rows; ++r) {
        for (int i = 0; i <= rays; ++i) {
            Vec2d d = rayDir(i, rays);
            bore[r].push_back(i == rays ? bore[r][0] : m.vertex(toFloat({hole_r * d.x, hole_r * d.y}, depth(r)), {float(-d.x), float(-d.y), 0.0f}));
        }
    }
    quads(m, bore);
    Json material = {{"name", "GreyPlastic"},
                     {"pbrMetallicRoughness", {{"baseColorFactor", {0.45, 0.47, 0.5, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.55}}}};
    return writeHardMesh(dir + "/box_hole.glb", "BoxHole", m, false, material);
}

// (e5) icosphere_flat.glb: the unit icosahedron subdivided three times (midpoints pushed onto
// the sphere), 1280 triangles, each with three vertices of its own carrying its face normal and
// an equirectangular UV (unwrapped per triangle across u = 0/1; at the poles the mean u of the
// other two corners). The material has no texture.
bool makeIcosphereFlat(const std::string& dir) {
    const float t = 1.6180339887498949f;
    std::vector<Vec3> tris;  // three corners per triangle
    const Vec3 v[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                        {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    const int f[20][3] = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                          {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                          {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    for (const auto& face : f)
        for (int k = 0; k < 3; ++k) tris.push_back(normalize(v[face[k]]));
    for (int level = 0; level < 3; ++level) {
        std::vector<Vec3> next;
        // Midpoints are commutative in float, so an edge gets the same midpoint from both sides.
        auto mid = [](Vec3 a, Vec3 b) { return normalize(scale(add(a, b), 0.5f)); };
        for (size_t i = 0; i < tris.size(); i += 3) {
            Vec3 a = tris[i], b = tris[i + 1], c = tris[i + 2], ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
            for (Vec3 p : {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca}) next.push_back(p);
        }
        tris.swap(next);
    }
    HardMesh m;
    for (size_t i = 0; i < tris.size(); i += 3) {
        Vec3 p[3] = {tris[i], tris[i + 1], tris[i + 2]};
        Vec3 centre = add(add(p[0], p[1]), p[2]);
        if (dot(cross(sub(p[1], p[0]), sub(p[2], p[0])), centre) < 0) std::swap(p[1], p[2]);
        Vec3 n = normalize(cross(sub(p[1], p[0]), sub(p[2], p[0])));
        double u[3], w[3];
        bool pole[3];
        for (int k = 0; k < 3; ++k) {
            pole[k] = p[k].x == 0.0f && p[k].z == 0.0f;
            u[k] = pole[k] ? 0.0 : 0.5 + std::atan2(double(p[k].x), double(p[k].z)) / (2 * kPi);
            w[k] = std::acos(std::fmax(-1.0, std::fmin(1.0, double(p[k].y)))) / kPi;
        }
        double lo = 1, hi = 0;
        for (int k = 0; k < 3; ++k)
            if (!pole[k]) lo = std::fmin(lo, u[k]), hi = std::fmax(hi, u[k]);
        for (int k = 0; k < 3; ++k)
            if (!pole[k] && hi - lo > 0.5 && u[k] < 0.5) u[k] += 1.0;
        for (int k = 0; k < 3; ++k)
            if (pole[k]) u[k] = 0.5 * (u[(k + 1) % 3] + u[(k + 2) % 3]);
        for (int k = 0; k < 3; ++k) m.idx.push_back(uint16_t(m.vertex(p[k], n, float(u[k]), float(w[k]))));
    }
    Json material = {{"name", "FlatRed"},
                     {"pbrMetallicRoughness", {{"baseColorFactor", {0.8, 0.15, 0.1, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}}};
    return writeHardMesh(dir + "/icosphere_flat.glb", "IcosphereFlat", m, true, material);
}

// (e6) bevel_cube_unwelded.glb: the cube [-1, 1]^3 with a 45-degree chamfer of 0.1 on all 12
// edges: 6 faces (9 x 9 grids), 12 chamfer strips (9 x 1) and 8 corner triangles, each flat
// with its own normal. UVs: each piece is an island of an atlas, slightly stretched (as by an
// angle-based unwrap), so tangents computed per triangle differ from triangle to triangle. The
// file is non-indexed, every corner its own vertex with NORMAL, TEXCOORD_0 and that TANGENT;
// the material has a normal map.
bool makeBevelCubeUnwelded(const std::string& dir) {
    const int n = 9;
    const float b = 0.1f, h = 1.0f - b;
    auto coord = [&](int i) { return h * (float(2 * i - n) / float(n)); };  // exact -h, 0, h
    auto axis = [](int a, float s) {
        Vec3 e = {0, 0, 0};
        (a == 0 ? e.x : a == 1 ? e.y : e.z) = s;
        return e;
    };
    auto point = [](int a0, float c0, int a1, float c1, int a2, float c2) {
        float c[3];
        c[a0] = c0, c[a1] = c1, c[a2] = c2;
        return Vec3{c[0], c[1], c[2]};
    };
    HardMesh m;
    // One island: local coordinates (along e1, e2 from o), stretched, scaled into an atlas cell.
    auto island = [&](Vec3 p, Vec3 o, Vec3 e1, Vec3 e2, float cu, float cv, float phase, float* u, float* v) {
        float x = dot(sub(p, o), e1), y = dot(sub(p, o), e2);
        *u = cu + 0.12f * (x + 0.0075f * std::sin(2.5f * y + phase));
        *v = cv + 0.12f * (y + 0.0075f * std::sin(2.5f * x + 2.0f * phase));
    };
    int cell = 0;
    auto next_cell = [&](float* cu, float* cv) {
        *cu = 0.125f + 0.25f * float(cell % 4);
        *cv = 0.125f + 0.25f * float(cell / 4);
        ++cell;
    };
    // Faces.
    for (int a = 0; a < 3; ++a) {
        for (float s : {1.0f, -1.0f}) {
            int a1 = (a + 1) % 3, a2 = (a + 2) % 3;
            Vec3 nn = axis(a, s), e1 = axis(a1, s), e2 = axis(a2, 1.0f);
            float cu, cv;
            next_cell(&cu, &cv);
            IdGrid g(n + 1);
            for (int i = 0; i <= n; ++i) {
                for (int j = 0; j <= n; ++j) {
                    Vec3 p = point(a, s, a1, coord(j), a2, coord(i));
                    float u, v;
                    island(p, nn, e1, e2, cu, cv, float(cell), &u, &v);
                    g[i].push_back(m.vertex(p, nn, u, v));
                }
            }
            quads(m, g);
        }
    }
    // Chamfer strips, four to an atlas cell: the edge between faces (a, sa) and (c, sc) runs
    // along axis k.
    int strip = 0;
    float cu = 0, cv = 0;
    for (int k = 0; k < 3; ++k) {
        int a = (k + 1) % 3, c = (k + 2) % 3;
        for (float sa : {1.0f, -1.0f}) {
            for (float sc : {1.0f, -1.0f}) {
                if (strip % 4 == 0) next_cell(&cu, &cv);
                float sv = cv - 0.09375f + 0.0625f * float(strip % 4);
                ++strip;
                Vec3 nn = normalize(add(axis(a, sa), axis(c, sc))), e1 = axis(k, 1.0f), e2 = cross(nn, e1);
                Vec3 o = point(a, sa * (1.0f - 0.5f * b), c, sc * (1.0f - 0.5f * b), k, 0.0f);
                IdGrid g(2);
                for (int i = 0; i <= n; ++i) {
                    Vec3 p0 = point(a, sa, c, sc * h, k, coord(i)), p1 = point(a, sa * h, c, sc, k, coord(i));
                    float u, v;
                    island(p0, o, e1, e2, cu, sv, float(strip), &u, &v);
                    g[0].push_back(m.vertex(p0, nn, u, v));
                    island(p1, o, e1, e2, cu, sv, float(strip), &u, &v);
                    g[1].push_back(m.vertex(p1, nn, u, v));
                }
                quads(m, g);
            }
        }
    }
    // Corner triangles, eight to a cell.
    next_cell(&cu, &cv);
    int corner = 0;
    for (float sx : {1.0f, -1.0f}) {
        for (float sy : {1.0f, -1.0f}) {
            for (float sz : {1.0f, -1.0f}) {
                Vec3 nn = normalize({sx, sy, sz}), e1 = normalize(cross(nn, {0, 1, 0})), e2 = cross(nn, e1);
                Vec3 p[3] = {{sx, sy * h, sz * h}, {sx * h, sy, sz * h}, {sx * h, sy * h, sz}};
                Vec3 o = scale(add(add(p[0], p[1]), p[2]), 1.0f / 3.0f);
                float ccu = cu - 0.09375f + 0.0625f * float(corner % 4), ccv = cv - 0.0625f + 0.125f * float(corner / 4);
                uint32_t id[3];
                for (int q = 0; q < 3; ++q) {
                    float u, v;
                    island(p[q], o, e1, e2, ccu, ccv, float(corner), &u, &v);
                    id[q] = m.vertex(p[q], nn, u, v);
                }
                triangle(m.idx, m.pos, id[0], id[1], id[2], nn);
                ++corner;
            }
        }
    }
    // Unweld: every corner its own vertex; the tangent from its triangle's UV gradient,
    // orthogonal to the normal, w the handedness.
    std::vector<float> pos, nrm, uv, tan;
    for (size_t f = 0; f < m.idx.size(); f += 3) {
        uint32_t c[3] = {m.idx[f], m.idx[f + 1], m.idx[f + 2]};
        auto P = [&](int k) { return Vec3{m.pos[3 * c[k]], m.pos[3 * c[k] + 1], m.pos[3 * c[k] + 2]}; };
        auto U = [&](int k, int comp) { return m.uv[2 * c[k] + comp]; };
        Vec3 d1 = sub(P(1), P(0)), d2 = sub(P(2), P(0));
        float du1 = U(1, 0) - U(0, 0), dv1 = U(1, 1) - U(0, 1), du2 = U(2, 0) - U(0, 0), dv2 = U(2, 1) - U(0, 1);
        float r = 1.0f / (du1 * dv2 - du2 * dv1);
        Vec3 tu = scale(sub(scale(d1, dv2), scale(d2, dv1)), r), tv = scale(sub(scale(d2, du1), scale(d1, du2)), r);
        Vec3 nn = m.normal(c[0]);
        Vec3 tt = normalize(sub(tu, scale(nn, dot(nn, tu))));
        float w = dot(cross(nn, tt), tv) < 0 ? -1.0f : 1.0f;
        for (int k = 0; k < 3; ++k) {
            Vec3 p = P(k);
            pos.insert(pos.end(), {p.x, p.y, p.z});
            nrm.insert(nrm.end(), {nn.x, nn.y, nn.z});
            uv.insert(uv.end(), {U(k, 0), U(k, 1)});
            tan.insert(tan.end(), {tt.x, tt.y, tt.z, w});
        }
    }
    // The normal map: round rivets on a flat plate, tangent space (x right, y up).
    std::vector<uint8_t> png = rgbPng(32, [](int x, int y, uint8_t* rgb) {
        float dx = float(x % 16) - 7.5f, dy = 7.5f - float(y % 16), r2 = dx * dx + dy * dy;
        Vec3 nn = r2 < 25.0f ? normalize({dx, dy, std::sqrt(36.0f - r2)}) : Vec3{0, 0, 1};
        rgb[0] = uint8_t(std::lround(127.5f + 127.5f * nn.x));
        rgb[1] = uint8_t(std::lround(127.5f + 127.5f * nn.y));
        rgb[2] = uint8_t(std::lround(127.5f + 127.5f * nn.z));
    });
    Json material = {{"name", "BevelledMetal"},
                     {"normalTexture", {{"index", 0}}},
                     {"pbrMetallicRoughness", {{"baseColorFactor", {0.55, 0.57, 0.6, 1.0}}, {"metallicFactor", 0.8}, {"roughnessFactor", 0.4}}}};
    return writeSingleMesh(dir + "/bevel_cube_unwelded.glb", "BevelCubeUnwelded", pos, nrm, uv, tan, nullptr, material, png, "rivets_normal");
}


// ---------------------------------------------------------------------------------------------
// Failure-class meshes (issue 18). Every piece is flat-shaded per face (its own vertices with
// the face normal) except round sides, which are smooth; a piece shares no vertex with another.
// ---------------------------------------------------------------------------------------------

// One axis-aligned flat face: the plane coordinate `axis` = at, facing nsign along it, a grid
// over coordinate tables u (axis + 1) and v (axis + 2), cells (i, j) for which skip is true left
// out. Positions come from the tables alone, so faces that meet share bit-identical positions.
template <class Skip>
void addFace(HardMesh& m, int axis, float at, float nsign, const std::vector<float>& u, const std::vector<float>& v, Skip skip) {
    int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
    float nn[3] = {0, 0, 0};
    nn[axis] = nsign;
    Vec3 n = {nn[0], nn[1], nn[2]};
    std::vector<uint32_t> ids((u.size()) * v.size(), UINT32_MAX);
    auto id = [&](size_t i, size_t j) {
        uint32_t& slot = ids[j * u.size() + i];
        if (slot == UINT32_MAX) {
            float c[3];
            c[axis] = at, c[a1] = u[i], c[a2] = v[j];
            slot = m.vertex({c[0], c[1], c[2]}, n);
        }
        return slot;
    };
    for (size_t j = 0; j + 1 < v.size(); ++j)
        for (size_t i = 0; i + 1 < u.size(); ++i) {
            if (skip(i, j)) continue;
            uint32_t p00 = id(i, j), p10 = id(i + 1, j), p01 = id(i, j + 1), p11 = id(i + 1, j + 1);
            if ((i + j) % 2) {
                triangle(m.idx, m.pos, p00, p10, p11, n);
                triangle(m.idx, m.pos, p00, p11, p01, n);
            } else {
                triangle(m.idx, m.pos, p00, p10, p01, n);
                triangle(m.idx, m.pos, p10, p11, p01, n);
            }
        }
}

// n + 1 coordinates from a to b, exact at both ends.
std::vector<float> steps(float a, float b, int n) {
    std::vector<float> c;
    for (int i = 0; i <= n; ++i) c.push_back(i == n ? b : float(a + (double(b) - a) * i / n));
    return c;
}

// Concatenated coordinate tables (the shared end of one and start of the next once).
std::vector<float> joined(std::initializer_list<std::vector<float>> parts) {
    std::vector<float> c;
    for (const std::vector<float>& p : parts) c.insert(c.end(), c.empty() ? p.begin() : p.begin() + 1, p.end());
    return c;
}

const auto kNoSkip = [](size_t, size_t) { return false; };

// A box [lo, hi], each face a grid of n quads per axis, optionally turned by `angle` about y.
void addBox(HardMesh& m, Vec3 lo, Vec3 hi, const int n[3], double angle = 0) {
    size_t first = m.pos.size() / 3;
    float l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
    std::vector<float> coord[3];
    for (int a = 0; a < 3; ++a) coord[a] = steps(l[a], h[a], n[a]);
    for (int a = 0; a < 3; ++a)
        for (int side = 0; side < 2; ++side)
            addFace(m, a, side ? h[a] : l[a], side ? 1.0f : -1.0f, coord[(a + 1) % 3], coord[(a + 2) % 3], kNoSkip);
    if (angle == 0) return;
    float c = float(std::cos(angle)), s = float(std::sin(angle));
    for (size_t i = first; i < m.pos.size() / 3; ++i)
        for (std::vector<float>* arr : {&m.pos, &m.nrm}) {
            float x = (*arr)[3 * i], z = (*arr)[3 * i + 2];
            (*arr)[3 * i] = c * x + s * z;
            (*arr)[3 * i + 2] = -s * x + c * z;
        }
}

// A round post along y from y0 to y1 at (x, z): `sides` smooth side columns in `rows` rows, a
// flat top cap (a fan around a centre vertex) and a flat bottom cap.
void addPost(HardMesh& m, float x, float z, float radius, float y0, float y1, int sides, int rows) {
    IdGrid side(size_t(rows) + 1);
    std::vector<Vec3> ring;
    for (int i = 0; i < sides; ++i) {
        Vec2d d = rayDir(i, sides);
        ring.push_back({float(x + radius * d.x), 0.0f, float(z + radius * d.y)});
    }
    auto height = [&](int r) { return r == rows ? y1 : float(y0 + (double(y1) - y0) * r / rows); };
    for (int r = 0; r <= rows; ++r) {
        for (int i = 0; i <= sides; ++i) {
            if (i == sides) {
                side[r].push_back(side[r][0]);
                continue;
            }
            Vec2d d = rayDir(i, sides);
            side[r].push_back(m.vertex({ring[i].x, height(r), ring[i].z}, {float(d.x), 0.0f, float(d.y)}));
        }
    }
    quads(m, side);
    for (int top = 0; top < 2; ++top) {
        float y = top ? y1 : y0;
        Vec3 n = {0, top ? 1.0f : -1.0f, 0};
        uint32_t centre = m.vertex({x, y, z}, n);
        std::vector<uint32_t> rim;
        for (int i = 0; i < sides; ++i) rim.push_back(m.vertex({ring[i].x, y, ring[i].z}, n));
        for (int i = 0; i < sides; ++i) triangle(m.idx, m.pos, centre, rim[i], rim[(i + 1) % sides], n);
    }
}

Json flatMaterial(const char* name, double r, double g, double b) {
    return {{"name", name}, {"pbrMetallicRoughness", {{"baseColorFactor", {r, g, b, 1.0}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.6}}}};
}

// (f1) post_on_base.glb: a lamp post or a candle on its base.
bool makePostOnBase(const std::string& dir) {
    HardMesh m;
    const int base_n[3] = {8, 1, 8};
    addBox(m, {-0.5f, 0.0f, -0.5f}, {0.5f, 0.1f, 0.5f}, base_n);
    addPost(m, 0.0f, 0.0f, 0.03f, 0.1f, 1.1f, 12, 16);
    return writeHardMesh(dir + "/post_on_base.glb", "PostOnBase", m, false, flatMaterial("DarkMetal", 0.2, 0.2, 0.22));
}

// (f2) bevelled_slab.glb: a floor tile or a roof slab, y up: the box [-1, 1] x [0, 0.12] x
// [-1, 1] whose four top edges are chamfered by 0.03 (flat chamfer strips, flat corner pieces
// closing the top), every big face tessellated 8 x 8.
bool makeBevelledSlab(const std::string& dir) {
    const int n = 8;
    const float half = 1.0f, inner = 0.97f, top = 0.12f, shoulder = 0.09f;
    HardMesh m;
    std::vector<float> outer_c, inner_c;  // coordinates along a side: the outline and the top's
    for (int i = 0; i <= n; ++i) {
        outer_c.push_back(i == n ? half : float(-half + 2.0 * half * i / n));
        inner_c.push_back(i == n ? inner : float(-inner + 2.0 * inner * i / n));
    }
    // Top (y = top) over [-inner, inner]^2.
    IdGrid g(n + 1);
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) g[j].push_back(m.vertex({inner_c[i], top, inner_c[j]}, {0, 1, 0}));
    quads(m, g);
    // Bottom (y = 0) over [-half, half]^2.
    IdGrid b(n + 1);
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) b[j].push_back(m.vertex({outer_c[i], 0.0f, outer_c[j]}, {0, -1, 0}));
    quads(m, b);
    // Four sides: a wall from y = 0 to the shoulder, and a chamfer from the shoulder to the top.
    // Side k runs along x (k = 0: z = +half, 1: z = -half) or along z (2: x = +half, 3: x = -half).
    for (int k = 0; k < 4; ++k) {
        float sign = (k % 2) ? -1.0f : 1.0f;
        bool along_x = k < 2;
        auto at = [&](float along, float across, float y) {
            return along_x ? Vec3{along, y, sign * across} : Vec3{sign * across, y, along};
        };
        Vec3 wall_n = along_x ? Vec3{0, 0, sign} : Vec3{sign, 0, 0};
        Vec3 bevel_n = normalize(add(wall_n, {0, 1, 0}));
        IdGrid wall(2), bevel(2);
        for (int i = 0; i <= n; ++i) {
            wall[0].push_back(m.vertex(at(outer_c[i], half, 0.0f), wall_n));
            wall[1].push_back(m.vertex(at(outer_c[i], half, shoulder), wall_n));
        }
        // The chamfer strip: from the shoulder (the outline's coordinates) to the top's edge.
        for (int i = 0; i <= n; ++i) {
            bevel[0].push_back(m.vertex(at(outer_c[i], half, shoulder), bevel_n));
            bevel[1].push_back(m.vertex(at(inner_c[i], inner, top), bevel_n));
        }
        quads(m, wall);
        quads(m, bevel);
    }
    // Neighbouring chamfer strips meet along the diagonal from the outline's corner at the
    // shoulder to the top's corner, so the slab is closed without corner pieces.
    return writeHardMesh(dir + "/bevelled_slab.glb", "BevelledSlab", m, false, flatMaterial("Concrete", 0.6, 0.58, 0.55));
}

// (f3) door_box.glb: the box [-1, 1] x [0, 1.5] x [-0.5, 0.5] less the door opening
// |x| < 0.25, y < 1, through it along z: a wall with a doorway.
bool makeDoorBox(const std::string& dir) {
    HardMesh m;
    std::vector<float> xs = joined({steps(-1.0f, -0.25f, 3), steps(-0.25f, 0.25f, 2), steps(0.25f, 1.0f, 3)});
    std::vector<float> ys = joined({steps(0.0f, 1.0f, 4), steps(1.0f, 1.5f, 2)});
    std::vector<float> zs = steps(-0.5f, 0.5f, 2);
    auto door_x = [&](size_t i) { return xs[i] >= -0.25f && xs[i + 1] <= 0.25f; };
    auto door_y = [&](size_t j) { return ys[j + 1] <= 1.0f; };
    // Front and back (axis z: u = x, v = y).
    for (int side = 0; side < 2; ++side)
        addFace(m, 2, side ? 0.5f : -0.5f, side ? 1.0f : -1.0f, xs, ys, [&](size_t i, size_t j) { return door_x(i) && door_y(j); });
    // Floor and top (axis y: u = z, v = x), the floor cut by the doorway.
    addFace(m, 1, 0.0f, -1.0f, zs, xs, [&](size_t, size_t j) { return door_x(j); });
    addFace(m, 1, 1.5f, 1.0f, zs, xs, kNoSkip);
    // Ends (axis x: u = y, v = z).
    addFace(m, 0, -1.0f, -1.0f, ys, zs, kNoSkip);
    addFace(m, 0, 1.0f, 1.0f, ys, zs, kNoSkip);
    // The doorway: two jambs facing into it and the lintel facing down.
    std::vector<float> jamb_y = steps(0.0f, 1.0f, 4);
    addFace(m, 0, -0.25f, 1.0f, jamb_y, zs, kNoSkip);
    addFace(m, 0, 0.25f, -1.0f, jamb_y, zs, kNoSkip);
    addFace(m, 1, 1.0f, -1.0f, zs, steps(-0.25f, 0.25f, 2), kNoSkip);
    return writeHardMesh(dir + "/door_box.glb", "DoorBox", m, false, flatMaterial("Plaster", 0.85, 0.82, 0.75));
}

// (f4) robot_head.glb: a low-poly robot head as separate flat-shaded shells merged into one
// mesh: the head box, two eyes and four rivets sunk a little into its front (z = 0.45) and
// standing proud of it, an antenna post sunk into its top.
bool makeRobotHead(const std::string& dir) {
    HardMesh m;
    const int head_n[3] = {4, 4, 4}, eye_n[3] = {2, 1, 1}, rivet_n[3] = {1, 1, 1};
    addBox(m, {-0.5f, 0.0f, -0.45f}, {0.5f, 0.9f, 0.45f}, head_n);
    addBox(m, {-0.3f, 0.5f, 0.43f}, {-0.1f, 0.65f, 0.5f}, eye_n);
    addBox(m, {0.1f, 0.5f, 0.43f}, {0.3f, 0.65f, 0.5f}, eye_n);
    for (float x : {-0.4f, 0.36f})
        for (float y : {0.08f, 0.78f}) addBox(m, {x, y, 0.43f}, {x + 0.04f, y + 0.04f, 0.47f}, rivet_n);
    addPost(m, 0.0f, 0.0f, 0.02f, 0.88f, 1.2f, 8, 4);
    return writeHardMesh(dir + "/robot_head.glb", "RobotHead", m, false, flatMaterial("RobotWhite", 0.9, 0.9, 0.92));
}

// (f5) finned_part.glb: a cooling-fin part: a cylinder (radius 0.3, y in [0, 0.6], 32 smooth
// sides, flat caps) with 8 radial fins 0.02 thick reaching out to radius 0.55, sunk 0.02 into it.
bool makeFinnedPart(const std::string& dir) {
    HardMesh m;
    addPost(m, 0.0f, 0.0f, 0.3f, 0.0f, 0.6f, 32, 6);
    const int fin_n[3] = {4, 4, 1};
    for (int k = 0; k < 8; ++k)
        addBox(m, {0.28f, 0.05f, -0.01f}, {0.55f, 0.55f, 0.01f}, fin_n, kPi * k / 4);
    return writeHardMesh(dir + "/finned_part.glb", "FinnedPart", m, false, flatMaterial("Aluminium", 0.7, 0.72, 0.75));
}

// (f6) brush_room.glb: a room as a level editor builds it from brushes: floor, ceiling and four
// walls, each a closed box 0.1 thick, their big faces split into a 4 x 4 grid of coplanar quads.
bool makeBrushRoom(const std::string& dir) {
    HardMesh m;
    const int slab_n[3] = {4, 1, 4}, wall_x[3] = {1, 4, 4}, wall_z[3] = {4, 4, 1};
    addBox(m, {-2.0f, -0.1f, -2.0f}, {2.0f, 0.0f, 2.0f}, slab_n);
    addBox(m, {-2.0f, 2.5f, -2.0f}, {2.0f, 2.6f, 2.0f}, slab_n);
    addBox(m, {1.9f, 0.0f, -2.0f}, {2.0f, 2.5f, 2.0f}, wall_x);
    addBox(m, {-2.0f, 0.0f, -2.0f}, {-1.9f, 2.5f, 2.0f}, wall_x);
    addBox(m, {-1.9f, 0.0f, 1.9f}, {1.9f, 2.5f, 2.0f}, wall_z);
    addBox(m, {-1.9f, 0.0f, -2.0f}, {1.9f, 2.5f, -1.9f}, wall_z);
    return writeHardMesh(dir + "/brush_room.glb", "BrushRoom", m, false, flatMaterial("Brick", 0.6, 0.3, 0.25));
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
    ok = makePanelCutout(dir) && ok;
    ok = makeHexBolt(dir) && ok;
    ok = makeSpurGear(dir) && ok;
    ok = makeBoxHole(dir) && ok;
    ok = makeIcosphereFlat(dir) && ok;
    ok = makeBevelCubeUnwelded(dir) && ok;
    ok = makePostOnBase(dir) && ok;
    ok = makeBevelledSlab(dir) && ok;
    ok = makeDoorBox(dir) && ok;
    ok = makeRobotHead(dir) && ok;
    ok = makeFinnedPart(dir) && ok;
    ok = makeBrushRoom(dir) && ok;
    return ok ? 0 : 4;
}
