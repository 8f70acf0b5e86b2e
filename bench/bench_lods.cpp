// Benchmark for issue 8: gltf-lod --levels 4 against meshopt_simplify on game assets, the samples
// and the scans. For every input model:
//   1. gltflod::process() with levels = 4 (jobs = 1) writes a temp .glb; its report gives, per mesh
//      and level, the triangles reached and the level error the tool reports.
//   2. tinygltf (an independent reader: no code shared with the product) loads each original mesh
//      (every triangle primitive, mesh space, no node transforms) from the input, or, for Draco- or
//      meshopt-compressed inputs, the decoded LOD0 mesh from gltf-lod's output; and each LOD mesh
//      from the output's MSFT_lod chain.
//   3. meshopt_simplify runs at the triangle counts gltf-lod reached: "meshopt" on the whole mesh
//      (all primitives, vertices deduplicated on all attribute bytes with
//      meshopt_generateVertexRemapMulti, as gltfpack reindexes), options 0; "LockBorder" per
//      primitive with meshopt_SimplifyLockBorder and a per-primitive share of the count, as
//      gltfpack does for meshes it does not merge. Both with target_error FLT_MAX.
//   4. gltflod::compareSurfaces measures each result against the whole original mesh: symmetric
//      Hausdorff and RMS (% of the bounding-box diagonal) and the mean shading-normal deviation.
// Timing: gltf-lod's chains (MeshLodReport::simplify_ms) and the meshopt calls, runs alternated.
// Run with --help.
#include "bench_common.h"
#include "bench_gltf.h"
#include "gltflod.h"

#include <meshoptimizer.h>
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

struct Args {
    int runs = 1;
    uint32_t levels = 4;
    std::string out;  // empty: stdout
    std::string models = GLTFLOD_SHARED_MODELS;
    std::string samples = GLTFLOD_SAMPLES_DIR;
    std::string only;   // only models whose path contains this
    std::string label;  // appended to the section title in parentheses
    std::vector<std::string> notes;  // --note lines for the header
    double samples_per_face = 10;
    size_t max_samples = 300000;
    size_t min_samples = 20000;
    std::string command, cwd;
};

void usage() {
    fprintf(stderr,
            "usage: gltflod_bench_lods [options]\n"
            "  --runs N              timed runs, median reported; gltf-lod and meshopt alternate (default 1)\n"
            "  --levels N            levels asked of gltf-lod (default 4)\n"
            "  --out FILE            write the Markdown section into FILE, replacing its\n"
            "                        <!-- lods:begin/end --> block or appending one (default: stdout)\n"
            "  --only STR            only models whose path (e.g. gltf/kenney/alien.glb) contains STR\n"
            "  --models DIR          model corpus with gltf/ and scans/ (default: %s)\n"
            "  --samples DIR         sample folder (default: %s)\n"
            "  --label TEXT          appended to the section title, in parentheses\n"
            "  --note TEXT           an extra header line (repeatable)\n"
            "  --samples-per-face X  compareSurfaces density (default 10), capped by --max-samples\n"
            "  --max-samples N       per direction: samples_per_face = min(X, N / triangles) (default 300000)\n"
            "  --min-samples N       MetricOptions::min_samples (default 20000)\n",
            GLTFLOD_SHARED_MODELS, GLTFLOD_SAMPLES_DIR);
}

int parseArgs(int argc, char** argv, Args& a) {
    for (int i = 0; i < argc; ++i) {
        std::string s = argv[i];
        bool quote = s.find_first_of(" \"'") != std::string::npos;
        a.command += (i ? " " : "") + (quote ? "\"" + s + "\"" : s);
    }
    for (int i = 1; i < argc; ++i) {
        std::string s = argv[i];
        auto value = [&]() -> const char* {
            if (i + 1 >= argc) {
                fprintf(stderr, "%s needs a value\n", s.c_str());
                return nullptr;
            }
            return argv[++i];
        };
        const char* v = nullptr;
        if (s == "--runs" && (v = value())) a.runs = std::max(1, atoi(v));
        else if (s == "--levels" && (v = value())) a.levels = uint32_t(std::max(1, atoi(v)));
        else if (s == "--out" && (v = value())) a.out = v;
        else if (s == "--only" && (v = value())) a.only = v;
        else if (s == "--models" && (v = value())) a.models = v;
        else if (s == "--samples" && (v = value())) a.samples = v;
        else if (s == "--label" && (v = value())) a.label = v;
        else if (s == "--note" && (v = value())) a.notes.push_back(v);
        else if (s == "--samples-per-face" && (v = value())) a.samples_per_face = atof(v);
        else if (s == "--max-samples" && (v = value())) a.max_samples = size_t(std::max(1000.0, atof(v)));
        else if (s == "--min-samples" && (v = value())) a.min_samples = size_t(std::max(0.0, atof(v)));
        else {
            bool help = s == "--help" || s == "-h";
            if (!help) fprintf(stderr, "unknown or incomplete option: %s\n", s.c_str());
            usage();
            return help ? 0 : 2;
        }
    }
    return -1;
}

// ---------------------------------------------------------------------------------------------
// Reading meshes with tinygltf
// ---------------------------------------------------------------------------------------------

struct Prim {
    std::vector<float> positions;  // decoded, x,y,z per vertex
    std::vector<float> normals;    // decoded, x,y,z per vertex; empty without NORMAL
    std::vector<uint32_t> indices; // triangle list (strips and fans converted)
    // Every attribute and morph-target attribute of a vertex as stored (sparse applied), one
    // record_size record per vertex, and a layout string naming the streams and their formats.
    std::vector<uint8_t> records;
    size_t record_size = 0;
    std::string layout;

    size_t vertexCount() const { return positions.size() / 3; }
    size_t triangleCount() const { return indices.size() / 3; }
};

struct Mesh {
    std::vector<Prim> prims;
    size_t triangleCount() const {
        size_t n = 0;
        for (const Prim& p : prims) n += p.triangleCount();
        return n;
    }
    bool hasNormals() const {
        for (const Prim& p : prims)
            if (p.normals.empty()) return false;
        return !prims.empty();
    }
};

// Positions, normals and indices of a whole mesh in one vertex space, for compareSurfaces.
struct Flat {
    std::vector<float> positions, normals;  // normals empty: none
    std::vector<uint32_t> indices;
    size_t triangleCount() const { return indices.size() / 3; }
    gltflod::MeshView view() const {
        gltflod::MeshView v{positions.data(), positions.size() / 3, 12, indices.data(), indices.size()};
        if (!normals.empty()) v.normals = normals.data();
        return v;
    }
    void append(const std::vector<float>& p, const std::vector<float>& n, const std::vector<uint32_t>& idx,
                bool with_normals) {
        uint32_t base = uint32_t(positions.size() / 3);
        positions.insert(positions.end(), p.begin(), p.end());
        if (with_normals) normals.insert(normals.end(), n.begin(), n.end());
        for (uint32_t i : idx) indices.push_back(base + i);
    }
};

Flat flatten(const Mesh& m) {
    Flat f;
    bool normals = m.hasNormals();
    for (const Prim& p : m.prims) f.append(p.positions, p.normals, p.indices, normals);
    return f;
}

// The bytes of a bufferView range: element i of size elem at offset + i * stride, bounds checked.
const uint8_t* viewData(const tinygltf::Model& model, int view, size_t offset, size_t count, size_t elem,
                        size_t stride, const std::string& where) {
    if (view < 0 || view >= int(model.bufferViews.size())) throw std::runtime_error(where + ": bufferView out of range");
    const tinygltf::BufferView& bv = model.bufferViews[view];
    if (bv.buffer < 0 || bv.buffer >= int(model.buffers.size())) throw std::runtime_error(where + ": buffer out of range");
    const tinygltf::Buffer& buf = model.buffers[bv.buffer];
    if (bv.byteOffset + bv.byteLength > buf.data.size() ||
        (count > 0 && offset + (count - 1) * stride + elem > bv.byteLength))
        throw std::runtime_error(where + ": data runs past its bufferView or buffer");
    return buf.data.data() + bv.byteOffset + offset;
}

// An accessor's elements as stored, densified (sparse substitution applied; no bufferView: zeros).
std::vector<uint8_t> accessorBytes(const tinygltf::Model& model, int index, const std::string& where, size_t* elem_out) {
    if (index < 0 || index >= int(model.accessors.size())) throw std::runtime_error(where + ": accessor out of range");
    const tinygltf::Accessor& acc = model.accessors[index];
    int comp = tinygltf::GetComponentSizeInBytes(uint32_t(acc.componentType));
    int n = tinygltf::GetNumComponentsInType(uint32_t(acc.type));
    if (comp <= 0 || n <= 0) throw std::runtime_error(where + ": invalid componentType or type");
    size_t elem = size_t(comp) * size_t(n);
    std::vector<uint8_t> out(acc.count * elem, 0);
    if (acc.bufferView >= 0) {
        const tinygltf::BufferView& bv = model.bufferViews.at(size_t(acc.bufferView));
        size_t stride = bv.byteStride ? bv.byteStride : elem;
        const uint8_t* src = viewData(model, acc.bufferView, acc.byteOffset, acc.count, elem, stride, where);
        for (size_t i = 0; i < acc.count; ++i) memcpy(&out[i * elem], src + i * stride, elem);
    }
    if (acc.sparse.isSparse) {
        size_t count = size_t(acc.sparse.count);
        int icomp = tinygltf::GetComponentSizeInBytes(uint32_t(acc.sparse.indices.componentType));
        if (icomp != 1 && icomp != 2 && icomp != 4) throw std::runtime_error(where + ": bad sparse index type");
        const uint8_t* idx = viewData(model, acc.sparse.indices.bufferView, size_t(acc.sparse.indices.byteOffset), count,
                                      size_t(icomp), size_t(icomp), where + " (sparse indices)");
        const uint8_t* val = viewData(model, acc.sparse.values.bufferView, size_t(acc.sparse.values.byteOffset), count,
                                      elem, elem, where + " (sparse values)");
        for (size_t i = 0; i < count; ++i) {
            uint32_t k = icomp == 1 ? idx[i] : icomp == 2 ? uint32_t(idx[2 * i] | idx[2 * i + 1] << 8) : 0;
            if (icomp == 4) memcpy(&k, idx + 4 * i, 4);
            if (k >= acc.count) throw std::runtime_error(where + ": sparse index out of range");
            memcpy(&out[size_t(k) * elem], val + i * elem, elem);
        }
    }
    *elem_out = elem;
    return out;
}

// Component c of element i as float, normalized integers mapped as the glTF spec says.
float component(const uint8_t* e, int type, bool normalized, int c) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            memcpy(&f, e + 4 * c, 4);
            return f;
        }
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            float v = float(int8_t(e[c]));
            return normalized ? std::max(v / 127.0f, -1.0f) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? e[c] / 255.0f : float(e[c]);
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t s;
            memcpy(&s, e + 2 * c, 2);
            return normalized ? std::max(float(s) / 32767.0f, -1.0f) : float(s);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t s;
            memcpy(&s, e + 2 * c, 2);
            return normalized ? float(s) / 65535.0f : float(s);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t u;
            memcpy(&u, e + 4 * c, 4);
            return float(u);
        }
    }
    return 0;
}

std::vector<float> vec3Floats(const tinygltf::Model& model, int index, const std::string& where) {
    size_t elem = 0;
    std::vector<uint8_t> bytes = accessorBytes(model, index, where, &elem);
    const tinygltf::Accessor& acc = model.accessors[size_t(index)];
    if (acc.type != TINYGLTF_TYPE_VEC3) throw std::runtime_error(where + ": not VEC3");
    std::vector<float> out(acc.count * 3);
    for (size_t i = 0; i < acc.count; ++i)
        for (int c = 0; c < 3; ++c) out[3 * i + c] = component(&bytes[i * elem], acc.componentType, acc.normalized, c);
    return out;
}

// glTF 2.0 "Primitive topology": strips and fans become lists; a list drops a partial triangle.
std::vector<uint32_t> triangleList(int mode, const std::vector<uint32_t>& v) {
    std::vector<uint32_t> out;
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        out.assign(v.begin(), v.begin() + long(v.size() / 3 * 3));
    } else if (v.size() >= 3) {
        for (size_t i = 0; i + 2 < v.size(); ++i) {
            if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) out.insert(out.end(), {v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]});
            else out.insert(out.end(), {v[i + 1], v[i + 2], v[0]});
        }
    }
    return out;
}

// Every triangle primitive (TRIANGLES, strips, fans) of mesh m that has POSITION.
Mesh readMesh(const tinygltf::Model& model, size_t m, const std::string& file) {
    Mesh mesh;
    if (m >= model.meshes.size()) throw std::runtime_error(file + ": meshes[" + std::to_string(m) + "] missing");
    const tinygltf::Mesh& gm = model.meshes[m];
    for (size_t pi = 0; pi < gm.primitives.size(); ++pi) {
        const tinygltf::Primitive& gp = gm.primitives[pi];
        std::string where = file + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(pi) + "]";
        int mode = gp.mode < 0 ? TINYGLTF_MODE_TRIANGLES : gp.mode;
        if (mode < TINYGLTF_MODE_TRIANGLES) continue;
        auto pos = gp.attributes.find("POSITION");
        if (pos == gp.attributes.end()) continue;
        Prim p;
        p.positions = vec3Floats(model, pos->second, where + ".POSITION");
        size_t count = p.vertexCount();
        auto nrm = gp.attributes.find("NORMAL");
        if (nrm != gp.attributes.end()) p.normals = vec3Floats(model, nrm->second, where + ".NORMAL");
        if (!p.normals.empty() && p.normals.size() != p.positions.size())
            throw std::runtime_error(where + ": NORMAL and POSITION counts differ");

        std::vector<uint32_t> v;
        if (gp.indices >= 0) {
            size_t elem = 0;
            std::vector<uint8_t> bytes = accessorBytes(model, gp.indices, where + ".indices", &elem);
            const tinygltf::Accessor& acc = model.accessors[size_t(gp.indices)];
            v.resize(acc.count);
            for (size_t i = 0; i < acc.count; ++i) {
                v[i] = uint32_t(component(&bytes[i * elem], acc.componentType, false, 0));
                if (v[i] >= count) throw std::runtime_error(where + ": index out of range");
            }
        } else {
            v.resize(count);
            for (size_t i = 0; i < count; ++i) v[i] = uint32_t(i);
        }
        p.indices = triangleList(mode, v);

        // Raw records: attributes in name order, then each morph target's attributes.
        std::vector<std::pair<std::string, int>> streams(gp.attributes.begin(), gp.attributes.end());
        for (size_t t = 0; t < gp.targets.size(); ++t)
            for (const auto& kv : gp.targets[t]) streams.push_back({"target" + std::to_string(t) + "." + kv.first, kv.second});
        std::vector<std::vector<uint8_t>> data;
        std::vector<size_t> sizes;
        for (const auto& s : streams) {
            size_t elem = 0;
            data.push_back(accessorBytes(model, s.second, where + "." + s.first, &elem));
            if (data.back().size() != count * elem) throw std::runtime_error(where + "." + s.first + ": count differs from POSITION");
            const tinygltf::Accessor& acc = model.accessors[size_t(s.second)];
            sizes.push_back(elem);
            p.layout += s.first + ":" + std::to_string(acc.componentType) + ":" + std::to_string(acc.type) +
                        (acc.normalized ? "n" : "") + ";";
            p.record_size += elem;
        }
        p.records.resize(count * p.record_size);
        for (size_t i = 0; i < count; ++i) {
            size_t off = i * p.record_size;
            for (size_t s = 0; s < data.size(); ++s) {
                memcpy(&p.records[off], &data[s][i * sizes[s]], sizes[s]);
                off += sizes[s];
            }
        }
        mesh.prims.push_back(std::move(p));
    }
    return mesh;
}

bool compressedInput(const tinygltf::Model& model) {
    for (const std::string& e : model.extensionsUsed)
        if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression" || e == "KHR_meshopt_compression") return true;
    return false;
}

// The LOD meshes of mesh m in the output: the MSFT_lod ids of the node showing m, else the
// meshes named <name>_LOD<k>.
std::vector<int> lodMeshes(const tinygltf::Model& out, size_t m, const std::string& name, size_t levels) {
    for (const tinygltf::Node& node : out.nodes) {
        if (node.mesh != int(m)) continue;
        auto ext = node.extensions.find("MSFT_lod");
        if (ext == node.extensions.end() || !ext->second.Has("ids")) continue;
        const tinygltf::Value& ids = ext->second.Get("ids");
        std::vector<int> meshes;
        for (size_t k = 0; k < ids.ArrayLen(); ++k) {
            int id = ids.Get(int(k)).GetNumberAsInt();
            if (id < 0 || id >= int(out.nodes.size())) break;
            meshes.push_back(out.nodes[size_t(id)].mesh);
        }
        if (meshes.size() == levels) return meshes;
    }
    std::vector<int> meshes;
    for (size_t k = 1; k <= levels; ++k)
        for (size_t i = 0; i < out.meshes.size(); ++i)
            if (out.meshes[i].name == name + "_LOD" + std::to_string(k)) {
                meshes.push_back(int(i));
                break;
            }
    return meshes;
}

// ---------------------------------------------------------------------------------------------
// meshopt, as gltfpack uses it
// ---------------------------------------------------------------------------------------------

// A deduplicated vertex space for meshopt_simplify.
struct Indexed {
    std::vector<float> positions, normals;
    std::vector<uint32_t> indices;
    bool fallback_dedupe = false;  // records too wide for meshopt_generateVertexRemapMulti
};

// Deduplicates the vertices of prims (one vertex space, primitives one after the other) on
// every stored attribute byte; vertices of primitives with different layouts never merge.
Indexed reindex(const std::vector<const Prim*>& prims, bool with_normals) {
    std::vector<std::string> layouts;
    size_t record = 0, vertices = 0, index_count = 0;
    for (const Prim* p : prims) {
        if (std::find(layouts.begin(), layouts.end(), p->layout) == layouts.end()) layouts.push_back(p->layout);
        record = std::max(record, p->record_size);
        vertices += p->vertexCount();
        index_count += p->indices.size();
    }
    record += 4;  // layout id
    std::vector<uint8_t> records(vertices * record, 0);
    std::vector<float> positions, normals;
    std::vector<uint32_t> indices;
    indices.reserve(index_count);
    size_t base = 0;
    for (const Prim* p : prims) {
        uint32_t layout = uint32_t(std::find(layouts.begin(), layouts.end(), p->layout) - layouts.begin());
        for (size_t v = 0; v < p->vertexCount(); ++v) {
            uint8_t* r = &records[(base + v) * record];
            memcpy(r, &p->records[v * p->record_size], p->record_size);
            memcpy(r + record - 4, &layout, 4);
        }
        positions.insert(positions.end(), p->positions.begin(), p->positions.end());
        if (with_normals) normals.insert(normals.end(), p->normals.begin(), p->normals.end());
        for (uint32_t i : p->indices) indices.push_back(uint32_t(base) + i);
        base += p->vertexCount();
    }

    Indexed out;
    std::vector<unsigned int> remap(vertices);
    size_t unique = 0;
    size_t stream_count = (record + 255) / 256;
    if (stream_count <= 16) {
        std::vector<meshopt_Stream> streams;
        for (size_t off = 0; off < record; off += 256)
            streams.push_back({records.data() + off, std::min<size_t>(256, record - off), record});
        unique = meshopt_generateVertexRemapMulti(remap.data(), indices.data(), indices.size(), vertices, streams.data(),
                                                  streams.size());
    } else {
        // More than 16 x 256 bytes per vertex: the same remap (first use order) by hashing.
        out.fallback_dedupe = true;
        std::unordered_map<std::string, unsigned int> seen;
        std::fill(remap.begin(), remap.end(), ~0u);
        for (uint32_t i : indices) {
            if (remap[i] != ~0u) continue;
            std::string key(reinterpret_cast<const char*>(&records[size_t(i) * record]), record);
            auto it = seen.emplace(key, unsigned(seen.size())).first;
            remap[i] = it->second;
        }
        unique = seen.size();
    }
    out.positions.resize(unique * 3);
    meshopt_remapVertexBuffer(out.positions.data(), positions.data(), vertices, 12, remap.data());
    if (with_normals) {
        out.normals.resize(unique * 3);
        meshopt_remapVertexBuffer(out.normals.data(), normals.data(), vertices, 12, remap.data());
    }
    out.indices.resize(indices.size());
    meshopt_remapIndexBuffer(out.indices.data(), indices.data(), indices.size(), remap.data());
    return out;
}

size_t simplifyWith(const Indexed& m, uint32_t target, unsigned options, std::vector<uint32_t>& dst) {
    dst.resize(m.indices.size());
    size_t n = meshopt_simplify(dst.data(), m.indices.data(), m.indices.size(), m.positions.data(),
                                m.positions.size() / 3, 12, size_t(target) * 3, FLT_MAX, options, nullptr);
    dst.resize(n);
    return n / 3;
}

// Per-primitive targets that sum to `total`, in proportion to each primitive's triangles
// (largest remainder).
std::vector<uint32_t> shareTargets(const std::vector<size_t>& tris, uint32_t total) {
    size_t all = 0;
    for (size_t t : tris) all += t;
    std::vector<uint32_t> out(tris.size(), 0);
    if (all == 0) return out;
    std::vector<std::pair<double, size_t>> rest;
    uint32_t given = 0;
    for (size_t i = 0; i < tris.size(); ++i) {
        double exact = double(total) * double(tris[i]) / double(all);
        out[i] = uint32_t(std::floor(exact));
        given += out[i];
        rest.push_back({exact - out[i], i});
    }
    std::stable_sort(rest.begin(), rest.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    for (size_t k = 0; given < total && k < rest.size(); ++k, ++given) ++out[rest[k].second];
    return out;
}

// ---------------------------------------------------------------------------------------------
// One model
// ---------------------------------------------------------------------------------------------

struct Method {
    uint32_t tris = 0;
    bool short_of_target = false;  // meshopt stopped above the count it was asked for (†)
    bool below_target = false;     // meshopt went below 90 % of it (↓)
    gltflod::SurfaceDeviation dev;
    bool comparable() const { return !short_of_target && !below_target; }
};

struct LevelRow {
    uint32_t level = 0, target = 0;  // gltf-lod's level number and its own target
    uint32_t asked = 0;              // gltf-lod's reached count, asked of meshopt
    float reported_error = 0;        // LodLevelReport::error, relative to the diagonal
    Method lod, mo, lb;
};

struct MeshRun {
    uint32_t mesh = 0;
    std::string name;
    uint32_t triangles = 0;
    bool normals = false;
    std::vector<uint32_t> targets, reached;  // per level made
    std::string warning;                     // the tool's warnings about this mesh
    std::vector<LevelRow> rows;              // compared levels
    std::vector<double> simplify_ms, meshopt_ms, lockborder_ms;  // per run
    // Inputs of the runs, freed after the metrics.
    Flat original;
    std::vector<Flat> lods;
    Indexed whole;
    std::vector<Indexed> per_prim;
    std::vector<size_t> prim_tris;
    std::vector<std::vector<uint32_t>> mo_out;               // per level
    std::vector<std::vector<std::vector<uint32_t>>> lb_out;  // per level, per primitive
};

struct ModelResult {
    std::string path;      // as shown: samples/..., gltf/..., scans/...
    std::string original;  // where the original meshes were read from
    std::string error;     // non-empty: skipped
    std::vector<MeshRun> meshes;
    std::vector<double> total_ms;  // LodReport::total_ms per run
    std::vector<std::string> notes;
    double metrics_ms = 0;
};

gltflod::MetricOptions metricOptions(const Args& a, size_t triangles) {
    gltflod::MetricOptions mo;
    mo.samples_per_face = std::min(a.samples_per_face, double(a.max_samples) / double(std::max<size_t>(triangles, 1)));
    mo.min_samples = a.min_samples;
    return mo;
}

// The tool's warnings that name mesh m ("meshes[m]").
std::string meshWarnings(const gltflod::LodReport& report, uint32_t m) {
    std::string key = "meshes[" + std::to_string(m) + "]", out;
    for (const std::string& w : report.warnings)
        if (w.find(key) != std::string::npos) out += (out.empty() ? "" : " / ") + w;
    return out;
}

// One timed pass of every meshopt call of a model (plain, then LockBorder per primitive).
void runMeshopt(std::vector<MeshRun>& meshes) {
    for (MeshRun& mr : meshes) {
        if (mr.rows.empty()) continue;
        double plain = 0, locked = 0;
        mr.mo_out.resize(mr.rows.size());
        mr.lb_out.resize(mr.rows.size());
        for (size_t k = 0; k < mr.rows.size(); ++k) {
            LevelRow& r = mr.rows[k];
            Clock::time_point t0 = Clock::now();
            r.mo.tris = uint32_t(simplifyWith(mr.whole, r.asked, 0, mr.mo_out[k]));
            plain += msSince(t0);
            std::vector<uint32_t> targets = shareTargets(mr.prim_tris, r.asked);
            mr.lb_out[k].resize(mr.per_prim.size());
            r.lb.tris = 0;
            t0 = Clock::now();
            for (size_t p = 0; p < mr.per_prim.size(); ++p)
                r.lb.tris += uint32_t(simplifyWith(mr.per_prim[p], targets[p], meshopt_SimplifyLockBorder, mr.lb_out[k][p]));
            locked += msSince(t0);
            r.mo.short_of_target = r.mo.tris > r.asked;
            r.lb.short_of_target = r.lb.tris > r.asked;
            r.mo.below_target = r.mo.tris < 0.9 * r.asked;
            r.lb.below_target = r.lb.tris < 0.9 * r.asked;
        }
        mr.meshopt_ms.push_back(plain);
        mr.lockborder_ms.push_back(locked);
    }
}

ModelResult benchModel(const std::string& shown, const std::string& path, const fs::path& tmp, const Args& a) {
    ModelResult res;
    res.path = shown;
    std::error_code ec;
    fs::remove_all(tmp, ec);
    fs::create_directories(tmp, ec);
    gltflod::LodOptions lo;
    lo.input = path;
    lo.output = (tmp / "out.glb").string();
    lo.levels = a.levels;
    lo.jobs = 1;
    gltflod::LodReport report;
    try {
        report = gltflod::process(lo);
    } catch (const std::exception& e) {
        res.error = std::string("gltf-lod failed: ") + e.what();
        return res;
    }
    res.total_ms.push_back(report.total_ms);

    tinygltf::Model out, in;
    bool from_input = false;
    try {
        out = loadModel(lo.output);
    } catch (const std::exception& e) {
        res.error = std::string("cannot read gltf-lod's output: ") + e.what();
        return res;
    }
    try {
        in = loadModel(path);
        from_input = !compressedInput(in);
    } catch (const std::exception& e) {
        res.notes.push_back(std::string("tinygltf cannot load the input (") + e.what() +
                            "), so the originals are gltf-lod's decoded LOD0 meshes");
    }
    res.original = from_input ? "input" : "gltf-lod's output (LOD0, decoded)";

    for (const gltflod::MeshLodReport& mrep : report.meshes) {
        MeshRun mr;
        mr.mesh = mrep.mesh;
        mr.name = mrep.name;
        mr.triangles = mrep.triangles;
        mr.simplify_ms.push_back(mrep.simplify_ms);
        for (const gltflod::LodLevelReport& l : mrep.levels) {
            mr.targets.push_back(l.target);
            mr.reached.push_back(l.triangles);
        }
        if (mrep.levels.size() < a.levels) mr.warning = meshWarnings(report, mrep.mesh);
        if (!mrep.levels.empty()) try {
                Mesh original = readMesh(from_input ? in : out, mrep.mesh, from_input ? path : lo.output);
                if (original.triangleCount() != mrep.triangles)
                    res.notes.push_back(strf("meshes[%u] \"%s\": tinygltf reads %zu triangles, gltf-lod's report %u",
                                             mrep.mesh, mrep.name.c_str(), original.triangleCount(), mrep.triangles));
                std::vector<int> lods = lodMeshes(out, mrep.mesh, mrep.name, mrep.levels.size());
                if (lods.size() != mrep.levels.size())
                    throw std::runtime_error(strf("%zu of %zu LOD meshes found in the output", lods.size(), mrep.levels.size()));
                mr.normals = original.hasNormals();
                mr.original = flatten(original);
                std::vector<const Prim*> all;
                for (const Prim& p : original.prims) {
                    all.push_back(&p);
                    mr.per_prim.push_back(reindex({&p}, mr.normals));
                    mr.prim_tris.push_back(p.triangleCount());
                }
                mr.whole = reindex(all, mr.normals);
                if (mr.whole.fallback_dedupe)
                    res.notes.push_back(strf("meshes[%u]: vertex records over 4096 bytes, deduplicated by hashing", mrep.mesh));
                for (size_t k = 0; k < mrep.levels.size(); ++k) {
                    LevelRow r;
                    r.level = mrep.levels[k].level;
                    r.target = mrep.levels[k].target;
                    r.asked = mrep.levels[k].triangles;
                    r.reported_error = mrep.levels[k].error;
                    Mesh lod = readMesh(out, size_t(lods[k]), lo.output);
                    r.lod.tris = uint32_t(lod.triangleCount());
                    if (r.lod.tris != r.asked)
                        res.notes.push_back(strf("meshes[%u] level %u: the output has %u triangles, the report says %u",
                                                 mrep.mesh, r.level, r.lod.tris, r.asked));
                    mr.lods.push_back(flatten(lod));
                    if (mr.normals && mr.lods.back().normals.empty()) throw std::runtime_error("a LOD mesh has no normals");
                    mr.rows.push_back(r);
                }
            } catch (const std::exception& e) {
                res.notes.push_back(strf("meshes[%u] \"%s\": not compared: %s", mrep.mesh, mrep.name.c_str(), e.what()));
                mr.rows.clear();
                mr.lods.clear();
            }
        res.meshes.push_back(std::move(mr));
    }

    // Timed runs, alternated: gltf-lod (run 0 above), meshopt, gltf-lod, meshopt, ...
    runMeshopt(res.meshes);
    for (int run = 1; run < a.runs; ++run) {
        try {
            gltflod::LodReport again = gltflod::process(lo);
            res.total_ms.push_back(again.total_ms);
            for (const gltflod::MeshLodReport& mrep : again.meshes)
                for (MeshRun& mr : res.meshes)
                    if (mr.mesh == mrep.mesh) mr.simplify_ms.push_back(mrep.simplify_ms);
        } catch (const std::exception& e) {
            res.notes.push_back(std::string("timing run failed: ") + e.what());
            break;
        }
        runMeshopt(res.meshes);
    }

    // Metrics, untimed: each result against the whole original mesh.
    Clock::time_point t0 = Clock::now();
    for (MeshRun& mr : res.meshes) {
        if (mr.rows.empty()) continue;
        gltflod::MetricOptions mopt = metricOptions(a, mr.original.triangleCount());
        gltflod::MeshView original = mr.original.view();
        for (size_t k = 0; k < mr.rows.size(); ++k) {
            LevelRow& r = mr.rows[k];
            r.lod.dev = gltflod::compareSurfaces(original, mr.lods[k].view(), mopt);
            Flat mo;
            mo.append(mr.whole.positions, mr.whole.normals, mr.mo_out[k], mr.normals);
            r.mo.dev = gltflod::compareSurfaces(original, mo.view(), mopt);
            Flat lb;
            for (size_t p = 0; p < mr.per_prim.size(); ++p)
                lb.append(mr.per_prim[p].positions, mr.per_prim[p].normals, mr.lb_out[k][p], mr.normals);
            r.lb.dev = gltflod::compareSurfaces(original, lb.view(), mopt);
        }
        mr.original = {};
        mr.lods.clear();
        mr.whole = {};
        mr.per_prim.clear();
        mr.mo_out.clear();
        mr.lb_out.clear();
    }
    res.metrics_ms = msSince(t0);
    fs::remove_all(tmp, ec);
    return res;
}

// ---------------------------------------------------------------------------------------------
// Report
// ---------------------------------------------------------------------------------------------

std::string fmtPct(double v) {
    if (!std::isfinite(v)) return "inf";
    return v < 1 ? strf("%.4f", v) : v < 10 ? strf("%.3f", v) : strf("%.2f", v);
}
std::string fmtRad(double v) { return strf("%.3f", v); }

// gltf-lod's Hausdorff no higher than the other's; differences below kTiePct (% of the diagonal,
// far below anything visible) count as ties, and ratios add it on both sides so that a level
// that stayed exact (H = 0) does not give an infinite ratio.
constexpr double kTiePct = 1e-3;
bool noWorse(const Method& lod, const Method& other) { return lod.dev.hausdorff_pct <= other.dev.hausdorff_pct + kTiePct; }
double hausdorffRatio(const Method& lod, const Method& other) {
    return (lod.dev.hausdorff_pct + kTiePct) / (other.dev.hausdorff_pct + kTiePct);
}

std::string modelName(const std::string& shown) {
    std::string f = fs::path(shown).filename().string();
    size_t dot = f.find('.');
    return dot == std::string::npos ? f : f.substr(0, dot);
}

std::string escapeCell(std::string s) {
    for (size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
    return s;
}

std::string loadAverage() {
    std::ifstream f("/proc/loadavg");
    std::string first;
    f >> first;
    return first.empty() ? "unknown" : first;
}

std::string renderReport(const std::vector<ModelResult>& models, const std::vector<std::string>& notes, const Args& a,
                         double total_s, const std::string& load_start) {
    std::ostringstream o;
    o << "<!-- lods:begin -->\n";
    o << "## Game assets: gltf-lod --levels " << a.levels << " vs meshopt_simplify"
      << (a.label.empty() ? "" : " (" + a.label + ")") << "\n\n";
    o << "- Date: " << utcNow() << "\n";
    o << machineLines("timed code is single-threaded: gltf-lod with jobs = 1 and meshopt; compareSurfaces, untimed, "
                      "uses 2 threads");
    o << "- Compiler: " << compilerVersion()
#ifdef NDEBUG
      << " (NDEBUG, optimized build)"
#else
      << " (assertions on: not an optimized build, times are not representative)"
#endif
      << "\n";
    o << "- meshoptimizer: " << meshoptVersion() << "\n";
    o << "- gltf-lod: " << gltflod::kVersion << "\n";
    o << "- Cores: " << fileField("/proc/cpuinfo", "cpu cores") << " physical; load average (1 min) " << load_start
      << " at the start, " << loadAverage() << " at the end (/proc/loadavg; other jobs on the machine inflate times)\n";
    for (const std::string& n : a.notes) o << "- " << n << "\n";
    o << "- Command: `" << a.command << "`" << (a.cwd.empty() ? "" : " (in `" + a.cwd + "`)") << strf("; whole run %.0f s\n", total_s);
    o << strf("- Times: median of %d run%s, wall clock; gltf-lod and meshopt runs alternate. *gltf-lod ms* is the sum "
              "of MeshLodReport::simplify_ms (one greedy run per mesh makes all its levels), *meshopt ms* the sum of the "
              "meshopt_simplify calls (one per level), *LockBorder ms* the same per primitive; over the compared "
              "meshes only.\n",
              a.runs, a.runs == 1 ? "" : "s");
    o << strf("- Metrics: gltflod::compareSurfaces, whole LOD mesh against the whole original mesh (every triangle "
              "primitive, mesh space). Samples per direction: max(%zu, s x triangles) with s = min(%g, %zu / triangles "
              "of the original), so meshes above %.0f triangles get fewer than %g per face (a 69k-triangle mesh %.1f, "
              "268k %.1f).\n",
              a.min_samples, a.samples_per_face, a.max_samples, double(a.max_samples) / a.samples_per_face,
              a.samples_per_face, double(a.max_samples) / 69451.0, double(a.max_samples) / 268686.0);
    o << "\n";
    o << "gltf-lod: `gltflod::process()` with `levels = " << a.levels << "`, every other option at its default "
         "(what `gltf-lod FILE --levels " << a.levels << "` does), output read back with tinygltf through the MSFT_lod "
         "chain. meshopt: `meshopt_simplify(..., target_index_count = 3 x (gltf-lod's count), target_error = FLT_MAX)` "
         "on the whole mesh (all primitives in one vertex space, vertices deduplicated on every attribute byte with "
         "`meshopt_generateVertexRemapMulti`, options 0); LockBorder: the same per primitive with "
         "`meshopt_SimplifyLockBorder` and a share of the count proportional to the primitive's triangles (as gltfpack "
         "does for meshes it does not merge). Distances are symmetric (the larger direction) in % of the original's "
         "bounding-box diagonal; *shading dev* is `mean_shading_deviation` (radians, interpolated vertex normals, mean of "
         "both directions; – when the mesh has no NORMAL). *reported* is LodLevelReport::error in % of the diagonal, "
         "beside the measured Hausdorff. † meshopt stopped above the asked count, ↓ it went below 90 % of it: compared at "
         "the count it reached. "
         "‡ gltf-lod stopped above 110 % of its own target.\n\n";

    // ---- summary
    o << "### Summary\n\n";
    o << "Levels: made of asked (" << a.levels << " per triangle mesh); within 10 %: reached <= 1.1 x gltf-lod's target. "
         "H <=: levels where gltf-lod's Hausdorff is no higher (ties within " << kTiePct << " % of the diagonal). "
         "H ratio: gltf-lod / other, (H + " << kTiePct << " %) on both sides, median and worst over the levels without † or ↓. "
         "†: levels where meshopt (LockBorder) stopped above the asked count, ↓: where it went below 90 % of it; both "
         "are compared at the count reached, and the counts in parentheses leave them out.\n\n";
    o << "| model | triangle meshes | meshes with " << a.levels << " levels | levels made / asked | within 10 % of target "
         "| levels compared | meshopt † / LockBorder † | meshopt ↓ / LockBorder ↓ | H <= meshopt | H <= LockBorder "
         "| H ratio vs meshopt, median (worst) | H ratio vs LockBorder, median (worst) | gltf-lod ms | meshopt ms "
         "| LockBorder ms |\n";
    o << "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const ModelResult& m : models) {
        if (!m.error.empty()) {
            o << "| " << m.path << " | " << escapeCell(m.error) << " | | | | | | | | | | | | | |\n";
            continue;
        }
        size_t full = 0, made = 0, within = 0, compared = 0, le_mo = 0, le_lb = 0, short_mo = 0, short_lb = 0;
        size_t le_mo_full = 0, le_lb_full = 0;  // among the levels where meshopt (LockBorder) hit the count
        size_t below_mo = 0, below_lb = 0, apart_mo = 0, apart_lb = 0;
        std::vector<double> r_mo, r_lb;
        std::vector<double> gl_ms, mo_ms, lb_ms;
        size_t runs = 0;
        for (const MeshRun& mr : m.meshes) {
            full += mr.reached.size() >= a.levels;
            made += mr.reached.size();
            for (size_t k = 0; k < mr.reached.size(); ++k) within += mr.reached[k] <= 1.1 * mr.targets[k];
            for (const LevelRow& r : mr.rows) {
                ++compared;
                short_mo += r.mo.short_of_target;
                short_lb += r.lb.short_of_target;
                below_mo += r.mo.below_target;
                below_lb += r.lb.below_target;
                apart_mo += !r.mo.comparable();
                apart_lb += !r.lb.comparable();
                le_mo += noWorse(r.lod, r.mo);
                le_lb += noWorse(r.lod, r.lb);
                le_mo_full += r.mo.comparable() && noWorse(r.lod, r.mo);
                le_lb_full += r.lb.comparable() && noWorse(r.lod, r.lb);
                if (r.mo.comparable()) r_mo.push_back(hausdorffRatio(r.lod, r.mo));
                if (r.lb.comparable()) r_lb.push_back(hausdorffRatio(r.lod, r.lb));
            }
            if (!mr.rows.empty()) runs = std::max(runs, mr.meshopt_ms.size());
        }
        for (size_t run = 0; run < runs; ++run) {
            double g = 0, p = 0, l = 0;
            for (const MeshRun& mr : m.meshes) {
                if (mr.rows.empty()) continue;
                g += run < mr.simplify_ms.size() ? mr.simplify_ms[run] : 0;
                p += run < mr.meshopt_ms.size() ? mr.meshopt_ms[run] : 0;
                l += run < mr.lockborder_ms.size() ? mr.lockborder_ms[run] : 0;
            }
            gl_ms.push_back(g), mo_ms.push_back(p), lb_ms.push_back(l);
        }
        // "a / n", and among the levels where the method hit the count, when it missed some.
        auto count = [&](size_t le, size_t le_full, size_t apart) {
            std::string c = strf("%zu / %zu", le, compared);
            if (apart) c += strf(" (%zu / %zu without † ↓)", le_full, compared - apart);
            return c;
        };
        auto ratios = [](const std::vector<double>& v) {
            if (v.empty()) return std::string("–");
            return strf("%.2f (%.2f)", median(v), *std::max_element(v.begin(), v.end()));
        };
        o << "| " << m.path << " | " << m.meshes.size() << " | " << full << " | " << made << " / "
          << m.meshes.size() * a.levels << " | " << within << " | " << compared << " | " << short_mo << " / " << short_lb
          << " | " << below_mo << " / " << below_lb << " | " << count(le_mo, le_mo_full, apart_mo) << " | "
          << count(le_lb, le_lb_full, apart_lb) << " | "
          << ratios(r_mo) << " | " << ratios(r_lb) << " | "
          << (runs ? fmtMs(median(gl_ms)) : "–") << " | " << (runs ? fmtMs(median(mo_ms)) : "–") << " | "
          << (runs ? fmtMs(median(lb_ms)) : "–") << " |\n";
    }
    o << "\n";

    // ---- short chains
    o << "### Meshes with fewer than " << a.levels << " levels\n\n";
    bool any = false;
    for (const ModelResult& m : models)
        for (const MeshRun& mr : m.meshes) {
            if (mr.reached.size() >= a.levels) continue;
            any = true;
            std::string reached;
            for (size_t k = 0; k < mr.reached.size(); ++k)
                reached += (k ? ", " : "") + strf("%u of target %u", mr.reached[k], mr.targets[k]);
            o << "- " << m.path << ": meshes[" << mr.mesh << "] \"" << mr.name << "\" (" << mr.triangles << " tris): "
              << mr.reached.size() << " level" << (mr.reached.size() == 1 ? "" : "s")
              << (reached.empty() ? "" : " (" + reached + ")") << "; "
              << (mr.warning.empty() ? std::string("**no warning**") : "warning: `" + mr.warning + "`") << "\n";
        }
    if (!any) o << "(none)\n";
    o << "\n";

    // ---- per model
    o << "### Per mesh and level\n\n";
    for (const ModelResult& m : models) {
        bool rows = false;
        for (const MeshRun& mr : m.meshes) rows |= !mr.rows.empty();
        if (!rows) continue;
        o << "#### " << m.path << "\n\n";
        o << "Originals read from " << m.original << ".\n\n";
        o << "| model | mesh | level | target tris | gltf-lod tris | meshopt tris | LockBorder tris "
             "| Hausdorff % gltf-lod / meshopt / LockBorder | RMS % gltf-lod / meshopt / LockBorder "
             "| shading dev rad gltf-lod / meshopt / LockBorder | gltf-lod reported % | reported / measured Hausdorff |\n";
        o << "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
        std::string name = modelName(m.path);
        for (const MeshRun& mr : m.meshes)
            for (const LevelRow& r : mr.rows) {
                auto mark = [](const Method& x) {
                    return x.short_of_target ? std::string(" †") : x.below_target ? std::string(" ↓") : std::string();
                };
                auto shade = [&](const Method& x) { return mr.normals ? fmtRad(x.dev.mean_shading_deviation) : std::string("–"); };
                double reported = 100.0 * double(r.reported_error);
                bool over = r.asked > 1.1 * r.target;
                o << "| " << name << " | " << escapeCell(strf("[%u] %s", mr.mesh, mr.name.c_str())) << " | " << r.level
                  << " | " << r.target << " | " << r.asked << (over ? " ‡" : "") << " | " << r.mo.tris << mark(r.mo)
                  << " | " << r.lb.tris << mark(r.lb) << " | " << fmtPct(r.lod.dev.hausdorff_pct) << " / "
                  << fmtPct(r.mo.dev.hausdorff_pct) << mark(r.mo) << " / " << fmtPct(r.lb.dev.hausdorff_pct) << mark(r.lb)
                  << " | " << fmtPct(r.lod.dev.rms_pct) << " / " << fmtPct(r.mo.dev.rms_pct) << " / "
                  << fmtPct(r.lb.dev.rms_pct) << " | " << shade(r.lod) << " / " << shade(r.mo) << " / " << shade(r.lb)
                  << " | " << fmtPct(reported) << " | "
                  << (r.lod.dev.hausdorff_pct > kTiePct ? strf("%.2f", reported / r.lod.dev.hausdorff_pct) : std::string("–"))
                  << " |\n";
            }
        o << "\n";
    }

    // ---- notes
    o << "### Inputs and notes\n\n";
    for (const std::string& n : notes) o << "- " << n << "\n";
    for (const ModelResult& m : models)
        for (const std::string& n : m.notes) o << "- " << m.path << ": " << escapeCell(n) << "\n";
    o << strf("- Peak RSS of the benchmark process: %.0f MiB.\n", peakRssMiB());
    o << "<!-- lods:end -->\n";
    return o.str();
}

// Replaces the <!-- lods:begin/end --> block of path, or appends it at the end.
bool writeSection(const std::string& path, const std::string& block) {
    const std::string begin = "<!-- lods:begin -->", end = "<!-- lods:end -->";
    std::string text;
    {
        std::ifstream in(path);
        text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    size_t b = text.find(begin), e = text.find(end);
    if (b != std::string::npos && e != std::string::npos && e > b) {
        size_t stop = e + end.size();
        if (stop < text.size() && text[stop] == '\n') ++stop;
        text.replace(b, stop - b, block);
    } else {
        if (!text.empty() && text.back() != '\n') text += "\n";
        if (!text.empty()) text += "\n";
        text += block;
    }
    std::ofstream f(path);
    f << text;
    return bool(f);
}

bool selected(const Args& a, const std::string& shown) { return a.only.empty() || shown.find(a.only) != std::string::npos; }

bool meshFile(const std::string& f) { return endsWith(f, ".glb") || endsWith(f, ".gltf"); }

}  // namespace

int main(int argc, char** argv) {
    Args a;
    int rc = parseArgs(argc, argv, a);
    if (rc >= 0) return rc;
    char cwd[4096];
    if (getcwd(cwd, sizeof(cwd))) a.cwd = cwd;

    // Inputs: samples/, then ../shared/models/gltf (recursively), then the scans.
    std::vector<std::pair<std::string, std::string>> inputs;  // shown, path
    std::vector<std::string> notes;
    std::error_code ec;
    auto add = [&](const std::string& prefix, const fs::path& root, bool recursive) {
        std::vector<std::string> files;
        if (recursive) {
            for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
                if (it->is_regular_file()) files.push_back(fs::relative(it->path(), root).string());
        } else {
            for (const auto& e : fs::directory_iterator(root, ec))
                if (e.is_regular_file()) files.push_back(e.path().filename().string());
        }
        std::sort(files.begin(), files.end());
        for (const std::string& f : files) {
            if (endsWith(f, ".glb.gz")) {
                if (selected(a, prefix + f)) notes.push_back(prefix + f + ": skipped (gzip; gltf-lod reads .glb and .gltf)");
                continue;
            }
            if (!meshFile(f)) continue;
            if (f.find(".lod.") != std::string::npos) continue;  // gltf-lod outputs left beside the samples
            std::string shown = prefix + f;
            if (selected(a, shown)) inputs.push_back({shown, (root / f).string()});
        }
    };
    if (fs::is_directory(a.samples, ec)) add("samples/", a.samples, false);
    else notes.push_back("sample folder " + a.samples + " not found");
    fs::path models(a.models);
    if (fs::is_directory(models / "gltf", ec) || fs::is_directory(models / "scans", ec)) {
        add("gltf/", models / "gltf", true);
        add("scans/", models / "scans", false);
    } else {
        notes.push_back("model corpus " + models.string() + " not found: only samples/ ran");
        progress("%s not found: skipping the shared models, running samples/ only", models.string().c_str());
    }
    if (!a.only.empty()) notes.push_back("--only " + a.only + ": models whose path does not contain it were skipped");
    if (inputs.empty()) progress("no input selected");

    std::string load_start = loadAverage();
    char tmpl[] = "/tmp/gltflod_bench_lods.XXXXXX";
    const char* tmp = mkdtemp(tmpl);
    if (!tmp) {
        progress("cannot create a temporary folder");
        return 1;
    }
    std::vector<ModelResult> results;
    for (size_t i = 0; i < inputs.size(); ++i) {
        Clock::time_point t0 = Clock::now();
        results.push_back(benchModel(inputs[i].first, inputs[i].second, fs::path(tmp) / "model", a));
        const ModelResult& r = results.back();
        size_t rows = 0;
        for (const MeshRun& mr : r.meshes) rows += mr.rows.size();
        progress("%zu/%zu %s: %s%zu meshes, %zu levels compared, %.1f s (metrics %.1f s)", i + 1, inputs.size(),
                 r.path.c_str(), r.error.empty() ? "" : (r.error + "; ").c_str(), r.meshes.size(), rows,
                 msSince(t0) / 1000.0, r.metrics_ms / 1000.0);
    }
    fs::remove_all(tmp, ec);

    std::string md = renderReport(results, notes, a, msSince(g_start) / 1000.0, load_start);
    if (a.out.empty()) {
        std::cout << md;
    } else if (!writeSection(a.out, md)) {
        progress("cannot write %s", a.out.c_str());
        return 1;
    } else {
        progress("section written to %s", a.out.c_str());
    }
    return 0;
}
