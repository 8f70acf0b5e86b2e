// Issue 18 benchmark, the measuring half (bench/shape_bench.sh runs the programs first): per mesh
// and level of `gltf-lod FILE --levels 4` (defaults), the shape of the level against the
// original: Hausdorff and RMS (gltflod::compareSurfaces), folded area (gltflod::foldedArea), new
// border and non-manifold edges (gltflod::newBorderEdges), the reported error beside the
// measured one, the step to the previous level; and, at the same level, gltfpack 1.3 plain and
// -sp (-si 0.5^k, run by the script) and meshopt_simplify in process at gltf-lod's reached count.
// The Markdown section replaces the <!-- shape:begin/end --> block of --out. Run with --help.
//
// Inputs (--list, one model a line, tab-separated): shown path, input file, work folder. The work
// folder holds what the script wrote: lod.glb + report.json (gltf-lod; lod.failed on a failure),
// gp_plain_<k>.glb and gp_sp_<k>.glb for k = 1..4 (gltfpack; gp.skipped with the reason when
// gltfpack cannot read the input).
#include "bench_common.h"
#include "bench_gltf.h"
#include "gltflod.h"

#include <meshoptimizer.h>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

constexpr uint32_t kLevels = 4;
const char* const kVariants[2] = {"plain", "sp"};

struct Args {
    std::string list, out, command, commit, gltfpack_version;
    std::vector<std::string> notes;
    size_t max_samples = 300000, min_samples = 20000;
    double samples_per_face = 10;
};

void usage() {
    fprintf(stderr,
            "usage: gltflod_shape_bench --list FILE [options]   (normally run by bench/shape_bench.sh)\n"
            "  --list FILE           models: shown<TAB>input<TAB>work folder, one a line\n"
            "  --out FILE            replace the <!-- shape:begin/end --> block of FILE (default: stdout)\n"
            "  --command TEXT        the command line shown in the header\n"
            "  --commit TEXT         the commit measured\n"
            "  --gltfpack TEXT       gltfpack's version line\n"
            "  --note TEXT           an extra header line (repeatable)\n"
            "  --max-samples N       compareSurfaces: samples_per_face = min(10, N / triangles) (default 300000)\n"
            "  --min-samples N       MetricOptions::min_samples (default 20000)\n");
}

// ---------------------------------------------------------------------------------------------
// Meshes read with tinygltf: every triangle primitive of a mesh, mesh space
// ---------------------------------------------------------------------------------------------

struct Prim {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    std::vector<std::vector<float>> attributes;  // every other attribute, decoded, name order
    std::vector<size_t> widths;                  // components of each
    std::string layout;
    size_t vertexCount() const { return positions.size() / 3; }
};

struct Mesh {
    std::vector<Prim> prims;
    std::vector<float> positions;  // all prims in one vertex space
    std::vector<uint32_t> indices;
    size_t triangles() const { return indices.size() / 3; }
    gltflod::MeshView view() const { return {positions.data(), positions.size() / 3, 12, indices.data(), indices.size()}; }
};

float component(const uint8_t* e, int type, bool normalized, int c) {
    switch (type) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            memcpy(&f, e + 4 * c, 4);
            return f;
        }
        case TINYGLTF_COMPONENT_TYPE_BYTE: return normalized ? std::max(float(int8_t(e[c])) / 127.0f, -1.0f) : float(int8_t(e[c]));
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

const uint8_t* viewBytes(const tinygltf::Model& m, int view, size_t offset, size_t count, size_t elem, size_t stride,
                         const std::string& where) {
    if (view < 0 || size_t(view) >= m.bufferViews.size()) throw std::runtime_error(where + ": bad bufferView");
    const tinygltf::BufferView& bv = m.bufferViews[size_t(view)];
    if (bv.buffer < 0 || size_t(bv.buffer) >= m.buffers.size()) throw std::runtime_error(where + ": bad buffer");
    const tinygltf::Buffer& b = m.buffers[size_t(bv.buffer)];
    if (bv.byteOffset + bv.byteLength > b.data.size() || (count && offset + (count - 1) * stride + elem > bv.byteLength))
        throw std::runtime_error(where + ": data out of range");
    return b.data.data() + bv.byteOffset + offset;
}

// An accessor as floats (count x components), sparse substitution applied.
std::vector<float> floats(const tinygltf::Model& m, int index, const std::string& where, size_t* width) {
    if (index < 0 || size_t(index) >= m.accessors.size()) throw std::runtime_error(where + ": bad accessor");
    const tinygltf::Accessor& a = m.accessors[size_t(index)];
    int comp = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    int n = tinygltf::GetNumComponentsInType(uint32_t(a.type));
    if (comp <= 0 || n <= 0) throw std::runtime_error(where + ": bad accessor type");
    size_t elem = size_t(comp) * size_t(n);
    std::vector<float> out(a.count * size_t(n), 0.0f);
    auto put = [&](size_t i, const uint8_t* e) {
        for (int c = 0; c < n; ++c) out[i * size_t(n) + size_t(c)] = component(e, a.componentType, a.normalized, c);
    };
    if (a.bufferView >= 0) {
        const tinygltf::BufferView& bv = m.bufferViews.at(size_t(a.bufferView));
        size_t stride = bv.byteStride ? bv.byteStride : elem;
        const uint8_t* src = viewBytes(m, a.bufferView, a.byteOffset, a.count, elem, stride, where);
        for (size_t i = 0; i < a.count; ++i) put(i, src + i * stride);
    }
    if (a.sparse.isSparse) {
        size_t count = size_t(a.sparse.count);
        int ic = tinygltf::GetComponentSizeInBytes(uint32_t(a.sparse.indices.componentType));
        const uint8_t* idx = viewBytes(m, a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), count,
                                       size_t(ic), size_t(ic), where);
        const uint8_t* val = viewBytes(m, a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), count, elem, elem, where);
        for (size_t i = 0; i < count; ++i) {
            uint32_t k = uint32_t(component(idx + i * size_t(ic), a.sparse.indices.componentType, false, 0));
            if (k >= a.count) throw std::runtime_error(where + ": sparse index out of range");
            put(k, val + i * elem);
        }
    }
    *width = size_t(n);
    return out;
}

// An index accessor (unsigned byte, short or int scalars, no sparse) as uint32.
std::vector<uint32_t> integers(const tinygltf::Model& m, int index, const std::string& where) {
    if (index < 0 || size_t(index) >= m.accessors.size()) throw std::runtime_error(where + ": bad accessor");
    const tinygltf::Accessor& a = m.accessors[size_t(index)];
    int comp = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
    if ((comp != 1 && comp != 2 && comp != 4) || a.type != TINYGLTF_TYPE_SCALAR || a.sparse.isSparse || a.bufferView < 0)
        throw std::runtime_error(where + ": unsupported index accessor");
    const tinygltf::BufferView& bv = m.bufferViews.at(size_t(a.bufferView));
    size_t stride = bv.byteStride ? bv.byteStride : size_t(comp);
    const uint8_t* src = viewBytes(m, a.bufferView, a.byteOffset, a.count, size_t(comp), stride, where);
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) {
        const uint8_t* e = src + i * stride;
        if (comp == 1) out[i] = e[0];
        else if (comp == 2) out[i] = uint32_t(e[0] | e[1] << 8);
        else memcpy(&out[i], e, 4);
    }
    return out;
}

Mesh readMesh(const tinygltf::Model& model, size_t mi, const std::string& file) {
    if (mi >= model.meshes.size()) throw std::runtime_error(file + ": no meshes[" + std::to_string(mi) + "]");
    Mesh mesh;
    const tinygltf::Mesh& gm = model.meshes[mi];
    for (size_t pi = 0; pi < gm.primitives.size(); ++pi) {
        const tinygltf::Primitive& gp = gm.primitives[pi];
        std::string where = file + ": meshes[" + std::to_string(mi) + "].primitives[" + std::to_string(pi) + "]";
        int mode = gp.mode < 0 ? TINYGLTF_MODE_TRIANGLES : gp.mode;
        auto pos = gp.attributes.find("POSITION");
        if (mode < TINYGLTF_MODE_TRIANGLES || pos == gp.attributes.end()) continue;
        Prim p;
        size_t w = 0;
        p.positions = floats(model, pos->second, where + ".POSITION", &w);
        if (w != 3) throw std::runtime_error(where + ": POSITION is not VEC3");
        for (const auto& kv : gp.attributes) {  // std::map: name order
            if (kv.first == "POSITION") continue;
            p.attributes.push_back(floats(model, kv.second, where + "." + kv.first, &w));
            p.widths.push_back(w);
            p.layout += kv.first + ":" + std::to_string(w) + ";";
            if (p.attributes.back().size() != p.vertexCount() * w) throw std::runtime_error(where + ": attribute counts differ");
        }
        std::vector<uint32_t> v;
        if (gp.indices >= 0) {
            v = integers(model, gp.indices, where + ".indices");
            for (uint32_t i : v)
                if (i >= p.vertexCount()) throw std::runtime_error(where + ": index out of range");
        } else {
            v.resize(p.vertexCount());
            for (size_t i = 0; i < v.size(); ++i) v[i] = uint32_t(i);
        }
        if (mode == TINYGLTF_MODE_TRIANGLES) {
            p.indices.assign(v.begin(), v.begin() + long(v.size() / 3 * 3));
        } else {
            for (size_t i = 0; i + 2 < v.size(); ++i) {
                if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) p.indices.insert(p.indices.end(), {v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]});
                else p.indices.insert(p.indices.end(), {v[i + 1], v[i + 2], v[0]});
            }
        }
        uint32_t base = uint32_t(mesh.positions.size() / 3);
        mesh.positions.insert(mesh.positions.end(), p.positions.begin(), p.positions.end());
        for (uint32_t i : p.indices) mesh.indices.push_back(base + i);
        mesh.prims.push_back(std::move(p));
    }
    return mesh;
}

bool compressedInput(const tinygltf::Model& model) {
    for (const std::string& e : model.extensionsUsed)
        if (e == "KHR_draco_mesh_compression" || e == "EXT_meshopt_compression" || e == "KHR_meshopt_compression") return true;
    return false;
}

// gltf-lod's LOD meshes of mesh m: the MSFT_lod ids of a node showing m.
std::vector<int> lodMeshes(const tinygltf::Model& out, size_t m) {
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
        return meshes;
    }
    return {};
}

// gltfpack's mesh for input mesh m: through the name of the first input node that shows m (with
// -kn gltfpack keeps named nodes and their meshes); -1 when there is none or the name is not
// unique in the output.
int gltfpackMesh(const tinygltf::Model& in, const tinygltf::Model& out, size_t m, std::string* why) {
    for (size_t ni = 0; ni < in.nodes.size(); ++ni) {
        const tinygltf::Node& n = in.nodes[ni];
        if (n.mesh != int(m)) continue;
        if (n.name.empty()) {
            // An unnamed node: the node at the same index when gltfpack kept the node list.
            if (out.nodes.size() == in.nodes.size() && out.nodes[ni].mesh >= 0 && out.nodes[ni].name.empty())
                return out.nodes[ni].mesh;
            *why = "the node showing it has no name and the output's nodes differ";
            return -1;
        }
        int found = -1, hits = 0;
        for (const tinygltf::Node& o : out.nodes)
            if (o.name == n.name && o.mesh >= 0) found = o.mesh, ++hits;
        if (hits == 1) return found;
        *why = strf("%d output nodes named \"%s\" with a mesh", hits, n.name.c_str());
        return -1;
    }
    *why = "no node shows it";
    return -1;
}

// A simplified mesh made of the original's vertices lies inside the original's box: the check
// that gltfpack's mesh is this mesh, in the same space (no node transform baked in).
bool insideBox(const Mesh& original, const Mesh& level) {
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (uint32_t i : original.indices)
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], original.positions[3 * i + a]), hi[a] = std::max(hi[a], original.positions[3 * i + a]);
    double d = std::sqrt(double(hi[0] - lo[0]) * (hi[0] - lo[0]) + double(hi[1] - lo[1]) * (hi[1] - lo[1]) +
                         double(hi[2] - lo[2]) * (hi[2] - lo[2]));
    double tol = 1e-4 * d;
    for (uint32_t i : level.indices)
        for (int a = 0; a < 3; ++a)
            if (level.positions[3 * i + a] < lo[a] - tol || level.positions[3 * i + a] > hi[a] + tol) return false;
    return true;
}

// ---------------------------------------------------------------------------------------------
// meshopt_simplify in process: the whole mesh, vertices deduplicated on every attribute value
// (primitives of different layouts never merge), options 0, target_error FLT_MAX
// ---------------------------------------------------------------------------------------------

struct Indexed {
    std::vector<float> positions;
    std::vector<uint32_t> indices;
};

Indexed reindex(const Mesh& mesh) {
    std::vector<std::string> layouts;
    size_t width = 3;
    for (const Prim& p : mesh.prims) {
        if (std::find(layouts.begin(), layouts.end(), p.layout) == layouts.end()) layouts.push_back(p.layout);
        size_t w = 3;
        for (size_t x : p.widths) w += x;
        width = std::max(width, w);
    }
    width += 1;  // layout id
    size_t vertices = mesh.positions.size() / 3;
    std::vector<float> records(vertices * width, 0.0f);
    size_t base = 0;
    for (const Prim& p : mesh.prims) {
        float layout = float(std::find(layouts.begin(), layouts.end(), p.layout) - layouts.begin());
        for (size_t v = 0; v < p.vertexCount(); ++v) {
            float* r = &records[(base + v) * width];
            memcpy(r, &p.positions[3 * v], 12);
            size_t off = 3;
            for (size_t a = 0; a < p.attributes.size(); ++a) {
                memcpy(r + off, &p.attributes[a][v * p.widths[a]], p.widths[a] * 4);
                off += p.widths[a];
            }
            r[width - 1] = layout;
        }
        base += p.vertexCount();
    }
    std::vector<unsigned int> remap(vertices);
    size_t unique = meshopt_generateVertexRemap(remap.data(), mesh.indices.data(), mesh.indices.size(), records.data(),
                                                vertices, width * 4);
    Indexed out;
    out.positions.resize(unique * 3);
    meshopt_remapVertexBuffer(out.positions.data(), mesh.positions.data(), vertices, 12, remap.data());
    out.indices.resize(mesh.indices.size());
    meshopt_remapIndexBuffer(out.indices.data(), mesh.indices.data(), mesh.indices.size(), remap.data());
    return out;
}

// ---------------------------------------------------------------------------------------------
// One model
// ---------------------------------------------------------------------------------------------

struct Peer {
    bool present = false;
    uint32_t tris = 0;
    double hausdorff = 0, rms = 0;  // % of the diagonal
    double folded = -1;             // % of the level's area; measured for gltfpack -sp only
    gltflod::BorderEdges edges;     // new border edges against the original; gltfpack -sp only
};

struct Row {
    uint32_t level = 0, target = 0, reached = 0;
    double hausdorff = 0, rms = 0;  // %
    gltflod::FoldedArea fold;
    gltflod::BorderEdges edges;
    double reported = 0;  // %
    double diagonal = 0;  // the original's bounding-box diagonal (mesh units), the unit of the %s
    Peer gp[2], mo;
};

struct MeshResult {
    uint32_t mesh = 0;
    std::string name;
    uint32_t triangles = 0, levels_asked = 0;
    std::string short_reason;
    std::vector<uint32_t> targets, reached;  // per level made
    std::vector<Row> rows;                   // measured levels
    std::string note;
};

struct ModelResult {
    std::string shown, error;
    bool sample = false;
    std::vector<MeshResult> meshes;
    std::vector<std::string> notes;
    double seconds = 0;
};

gltflod::MetricOptions metricOptions(const Args& a, size_t triangles) {
    gltflod::MetricOptions mo;
    mo.samples_per_face = std::min(a.samples_per_face, double(a.max_samples) / double(std::max<size_t>(triangles, 1)));
    mo.min_samples = a.min_samples;
    return mo;
}

std::string readText(const fs::path& p) {
    std::ifstream f(p);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

ModelResult benchModel(const std::string& shown, const std::string& input, const fs::path& dir, const Args& a) {
    ModelResult res;
    res.shown = shown;
    res.sample = shown.rfind("samples/", 0) == 0;
    std::error_code ec;
    if (fs::exists(dir / "lod.failed", ec) || !fs::exists(dir / "report.json", ec)) {
        std::string log = readText(dir / "lod.log");
        while (!log.empty() && (log.back() == '\n' || log.back() == '\r')) log.pop_back();
        res.error = "gltf-lod failed: " + log.substr(log.size() > 300 ? log.size() - 300 : 0);
        return res;
    }
    Json report = Json::parse(readText(dir / "report.json"));
    std::string lod_path = (dir / "lod.glb").string();
    tinygltf::Model out, in;
    out = loadModel(lod_path);
    bool from_input = false;
    try {
        in = loadModel(input);
        from_input = !compressedInput(in);
    } catch (const std::exception& e) {
        res.notes.push_back(std::string("tinygltf cannot load the input (") + e.what() + ")");
    }
    if (!from_input) res.notes.push_back("originals are gltf-lod's decoded LOD0 meshes (the input is compressed or unreadable)");

    // gltfpack outputs, loaded once.
    std::unique_ptr<tinygltf::Model> gp[2][kLevels];
    std::string gp_skip = readText(dir / "gp.skipped");
    if (!gp_skip.empty()) {
        while (!gp_skip.empty() && gp_skip.back() == '\n') gp_skip.pop_back();
        res.notes.push_back("gltfpack skipped: " + gp_skip);
    } else {
        for (int v = 0; v < 2; ++v)
            for (uint32_t k = 0; k < kLevels; ++k) {
                fs::path p = dir / strf("gp_%s_%u.glb", kVariants[v], k + 1);
                if (!fs::exists(p, ec)) {
                    std::string log = readText(dir / strf("gp_%s_%u.log", kVariants[v], k + 1));
                    while (!log.empty() && (log.back() == '\n' || log.back() == '\r')) log.pop_back();
                    size_t nl = log.rfind('\n');
                    if (nl != std::string::npos) log = log.substr(nl + 1);
                    res.notes.push_back(strf("gltfpack %s -si %g wrote no output: %s", kVariants[v], std::pow(0.5, k + 1),
                                             log.empty() ? "(no message)" : log.c_str()));
                    continue;
                }
                try {
                    gp[v][k] = std::make_unique<tinygltf::Model>(loadModel(p.string()));
                } catch (const std::exception& e) {
                    res.notes.push_back(e.what());
                }
            }
    }

    for (const Json& jm : report.at("meshes")) {
        MeshResult mr;
        mr.mesh = jm.at("mesh").get<uint32_t>();
        mr.name = jm.value("name", "");
        mr.triangles = jm.value("triangles", 0u);
        mr.levels_asked = jm.value("levels_asked", 0u);
        mr.short_reason = jm.value("short_reason", "");
        std::vector<double> reported;
        for (const Json& jl : jm.at("levels")) {
            mr.targets.push_back(jl.at("target").get<uint32_t>());
            mr.reached.push_back(jl.at("triangles").get<uint32_t>());
            // Mesh units where the report has them (the report's "error" is relative to the
            // scene's diagonal since issue 20): converted below with the original's diagonal, the
            // unit of H. Older reports: relative to the mesh's diagonal, as a negative marker.
            if (jl.contains("error_mesh_units")) reported.push_back(jl.at("error_mesh_units").get<double>());
            else reported.push_back(-100.0 * jl.at("error").get<double>());
        }
        if (jm.value("skipped", false) || mr.reached.empty()) {
            res.meshes.push_back(std::move(mr));
            continue;
        }
        try {
            Mesh original = readMesh(from_input ? in : out, mr.mesh, from_input ? input : lod_path);
            if (original.triangles() != mr.triangles)
                mr.note = strf("tinygltf reads %zu triangles, the report %u; ", original.triangles(), mr.triangles);
            std::vector<int> lods = lodMeshes(out, mr.mesh);
            if (lods.size() != mr.reached.size())
                throw std::runtime_error(strf("%zu of %zu LOD meshes found in the output", lods.size(), mr.reached.size()));
            gltflod::MeshView ov = original.view();
            gltflod::MetricOptions mopt = metricOptions(a, original.triangles());
            Indexed whole = reindex(original);
            std::vector<uint32_t> dst;
            for (size_t k = 0; k < lods.size(); ++k) {
                Row r;
                r.level = uint32_t(k + 1);
                r.target = mr.targets[k];
                r.reached = mr.reached[k];
                Mesh lod = readMesh(out, size_t(lods[k]), lod_path);
                gltflod::SurfaceDeviation d = gltflod::compareSurfaces(ov, lod.view(), mopt);
                r.hausdorff = d.hausdorff_pct, r.rms = d.rms_pct, r.diagonal = d.bbox_diagonal;
                r.reported = reported[k] >= 0 ? (d.bbox_diagonal > 0 ? 100.0 * reported[k] / d.bbox_diagonal : 0.0) : -reported[k];
                r.fold = gltflod::foldedArea(ov, lod.view());
                r.edges = gltflod::newBorderEdges(ov, lod.view());
                // meshopt at our reached count
                dst.resize(whole.indices.size());
                size_t n = meshopt_simplify(dst.data(), whole.indices.data(), whole.indices.size(), whole.positions.data(),
                                            whole.positions.size() / 3, 12, size_t(r.reached) * 3, FLT_MAX, 0, nullptr);
                gltflod::MeshView mv{whole.positions.data(), whole.positions.size() / 3, 12, dst.data(), n};
                gltflod::SurfaceDeviation md = gltflod::compareSurfaces(ov, mv, mopt);
                r.mo = {true, uint32_t(n / 3), md.hausdorff_pct, md.rms_pct, -1, {}};
                // gltfpack at the same level
                for (int v = 0; v < 2 && from_input; ++v) {
                    if (k >= kLevels || !gp[v][k]) continue;
                    std::string why;
                    int gm = gltfpackMesh(in, *gp[v][k], mr.mesh, &why);
                    if (gm < 0) {
                        if (mr.note.find("gltfpack") == std::string::npos) mr.note += "gltfpack mesh not mapped: " + why + "; ";
                        continue;
                    }
                    Mesh g = readMesh(*gp[v][k], size_t(gm), "gltfpack output");
                    if (!insideBox(original, g) || g.triangles() > original.triangles()) {
                        if (mr.note.find("outside") == std::string::npos) mr.note += "a gltfpack mesh lies outside the original's box (not compared); ";
                        continue;
                    }
                    gltflod::SurfaceDeviation gd = gltflod::compareSurfaces(ov, g.view(), mopt);
                    r.gp[v] = {true, uint32_t(g.triangles()), gd.hausdorff_pct, gd.rms_pct, -1, {}};
                    if (v == 1) {
                        r.gp[v].folded = 100.0 * gltflod::foldedArea(ov, g.view()).fraction;
                        r.gp[v].edges = gltflod::newBorderEdges(ov, g.view());
                    }
                }
                mr.rows.push_back(r);
            }
        } catch (const std::exception& e) {
            mr.note += std::string("not measured: ") + e.what();
            mr.rows.clear();
        }
        res.meshes.push_back(std::move(mr));
    }
    return res;
}

// ---------------------------------------------------------------------------------------------
// Report
// ---------------------------------------------------------------------------------------------

constexpr double kTiePct = 1e-3;  // Hausdorff differences below this (% of the diagonal) are ties
constexpr double kGapPct = 0.1;    // a border gap over this (% of the diagonal) is about 1 px at full view

// The widest border gap of a level, % of the diagonal (infinite: the original had no border).
double gapPct(const gltflod::BorderEdges& e, double diagonal) {
    if (e.new_border_edges == 0) return 0;
    return diagonal > 0 ? 100.0 * e.max_border_gap / diagonal : 0.0;
}

std::string gapCell(double pct) { return std::isinf(pct) ? std::string("no original border") : strf("%.3f %%", pct); }

std::string pct(double v) {
    if (!std::isfinite(v)) return "inf";
    return v < 1 ? strf("%.4f", v) : v < 10 ? strf("%.3f", v) : strf("%.2f", v);
}

std::string cell(std::string s) {
    for (size_t i = 0; (i = s.find('|', i)) != std::string::npos; i += 2) s.replace(i, 1, "\\|");
    return s;
}

// The better gltfpack variant (lower Hausdorff) among those within +-25 % of our count; -1: none.
int comparableGltfpack(const Row& r) {
    int best = -1;
    for (int v = 0; v < 2; ++v) {
        const Peer& p = r.gp[v];
        if (!p.present || p.tris < 0.75 * r.reached || p.tris > 1.25 * r.reached) continue;
        if (best < 0 || p.hausdorff < r.gp[best].hausdorff) best = v;
    }
    return best;
}

bool within(uint32_t reached, uint32_t target, double slack) { return reached <= (1.0 + slack) * target; }

std::string peerCell(const Peer& p) { return p.present ? strf("%u / %s", p.tris, pct(p.hausdorff).c_str()) : "–"; }

std::string render(const std::vector<ModelResult>& models, const Args& a, double seconds) {
    std::ostringstream o;
    o << "<!-- shape:begin -->\n";
    o << "## Shape of the levels (issue 18): folds, cracks, Hausdorff against gltfpack 1.3 and meshopt_simplify\n\n";
    o << "- Date: " << utcNow() << "\n";
    o << machineLines("gltf-lod runs with its default --jobs, up to 3 programs at once; compareSurfaces uses 2 threads");
    o << "- Compiler: " << compilerVersion()
#ifdef NDEBUG
      << " (NDEBUG, optimized build)"
#else
      << " (assertions on)"
#endif
      << "\n";
    o << "- Commit: " << (a.commit.empty() ? "unknown" : a.commit) << "; gltf-lod " << gltflod::kVersion << "\n";
    o << "- meshoptimizer (in process): " << meshoptVersion() << "\n";
    o << "- gltfpack: " << (a.gltfpack_version.empty() ? "unknown" : a.gltfpack_version) << " (npm package gltfpack)\n";
    for (const std::string& n : a.notes) o << "- " << n << "\n";
    o << "- Command: `" << a.command << "`" << strf("; measuring %.0f s\n", seconds);
    o << "- Methods. **gltf-lod**: `gltf-lod FILE --levels 4 -o OUT --report R.json`, every other option at its default; "
         "levels read back with tinygltf through MSFT_lod. **gltfpack** and **-sp**: `gltfpack -i FILE -o OUT -si 0.5^k "
         "-noq -kn -km` (k = 1..4), plain and with `-sp`, default `-se 0.01`; output meshes mapped to input meshes through "
         "the name of the node that shows them (gltfpack keeps named nodes, their meshes and their order with -kn), "
         "or for an unnamed node the node at the same index when the output has the input's node count; checked: the "
         "mapped mesh must lie inside the original's box and have no more triangles. gltfpack cannot read Draco or meshopt input: "
         "those models have no gltfpack columns. **meshopt**: `meshopt_simplify(target = 3 x gltf-lod's reached count, "
         "FLT_MAX, options 0)` on the whole mesh, vertices deduplicated on every attribute value.\n";
    o << "- Columns. *H*, *RMS*: gltflod::compareSurfaces, symmetric (the larger direction), % of the original mesh's "
         "bounding-box diagonal, samples per direction max(" << a.min_samples << ", min(10, " << a.max_samples
      << " / triangles) x triangles). *folded %*: gltflod::foldedArea (16 samples a face) as % of the level's area. "
         "*new border (opened)*: gltflod::newBorderEdges, border edges of the level that are not border edges of the "
         "original, and in parentheses those that open the surface (an end off the original's border, or ends on two "
         "border loops), then after / the widest gap between a new border edge and the original's border (% of the "
         "diagonal; BorderEdges::max_border_gap); *new nm*: new non-manifold edges. *reported*: the report's level error (error_mesh_units, as % "
         "of the same diagonal as H) in %, *rep/H* reported over measured Hausdorff. "
         "*step*: H over the previous level's H. Peers: triangles / H %; *-sp folded %* and *-sp new border (opened)*: "
         "foldedArea and newBorderEdges of gltfpack -sp's level, for scale.\n\n";

    // ---- summary
    size_t sp_levels = 0, sp_over_fold = 0, sp_with_new = 0, sp_with_opened = 0;
    size_t levels = 0, corpus_levels = 0, over_fold = 0, with_new = 0, with_opened = 0, with_nm = 0;
    size_t vs_gp = 0, vs_gp_over = 0, vs_mo = 0, vs_mo_over = 0, mo_stalled = 0, steps = 0, steps_over = 0, corpus_steps = 0,
           corpus_steps_over = 0, steps_from_exact = 0, rep_n = 0, rep_low = 0, rep_high = 0;
    double worst_fold = 0, worst_gap = 0;
    std::string worst_fold_where, worst_gap_where;
    size_t with_gap = 0, with_gap_small = 0, sp_with_gap = 0, sp_with_gap_small = 0;
    for (const ModelResult& m : models)
        for (const MeshResult& mr : m.meshes)
            for (size_t k = 0; k < mr.rows.size(); ++k) {
                const Row& r = mr.rows[k];
                ++levels;
                corpus_levels += !m.sample;
                double f = 100.0 * r.fold.fraction;
                over_fold += f > 1.0;
                if (f > worst_fold) worst_fold = f, worst_fold_where = strf("%s [%u] LOD%u", m.shown.c_str(), mr.mesh, r.level);
                if (r.gp[1].present) {
                    ++sp_levels, sp_over_fold += r.gp[1].folded > 1.0;
                    sp_with_new += r.gp[1].edges.new_border_edges > 0;
                    sp_with_opened += r.gp[1].edges.opened_border_edges > 0;
                }
                double gap = gapPct(r.edges, r.diagonal);
                with_gap += gap > kGapPct, with_gap_small += gap > kGapPct / 10;
                if (gap > worst_gap) worst_gap = gap, worst_gap_where = strf("%s [%u] LOD%u", m.shown.c_str(), mr.mesh, r.level);
                if (r.gp[1].present) {
                    double sg = gapPct(r.gp[1].edges, r.diagonal);
                    sp_with_gap += sg > kGapPct, sp_with_gap_small += sg > kGapPct / 10;
                }
                with_new += r.edges.new_border_edges > 0;
                with_opened += r.edges.opened_border_edges > 0;
                with_nm += r.edges.new_nonmanifold_edges > 0;
                int g = comparableGltfpack(r);
                if (g >= 0) {
                    ++vs_gp;
                    vs_gp_over += r.hausdorff > 1.1 * r.gp[g].hausdorff + kTiePct;
                } else if (r.mo.present && r.mo.tris <= 1.25 * r.reached) {
                    ++vs_mo;
                    vs_mo_over += r.hausdorff > 1.1 * r.mo.hausdorff + kTiePct;
                } else if (r.mo.present) {
                    ++mo_stalled;  // meshopt stopped over 25 % above our count: no peer at our count
                }
                if (k > 0 && mr.rows[k - 1].hausdorff <= kTiePct) ++steps_from_exact;
                if (k > 0 && mr.rows[k - 1].hausdorff > kTiePct) {
                    bool over = r.hausdorff > 3.0 * mr.rows[k - 1].hausdorff;
                    ++steps, steps_over += over;
                    if (!m.sample) ++corpus_steps, corpus_steps_over += over;
                }
                if (r.hausdorff > kTiePct) {
                    ++rep_n;
                    double q = r.reported / r.hausdorff;
                    rep_low += q < 1.0;
                    rep_high += q > 1.5;
                }
            }
    o << "### Summary per issue-18 target\n\n";
    o << strf("Measured: %zu levels (%zu in ../shared/models, %zu in samples/).\n\n", levels, corpus_levels, levels - corpus_levels);
    o << strf("- **Folds** (target 0 levels over 1 %% folded area): **%zu** of %zu levels over 1 %%; the worst %.2f %% (%s). "
              "No exemption applied: foldedArea of an input against itself is 0 by construction. For scale: %zu of "
              "the %zu gltfpack -sp levels measured (any count) are over 1 %%.\n",
              over_fold, levels, worst_fold, worst_fold_where.empty() ? "–" : worst_fold_where.c_str(), sp_over_fold,
              sp_levels);
    o << strf("- **Cracks** (target 0 new border edges): **%zu** of %zu levels have new border edges; %zu have opened "
              "ones (an end off the original's border, or across two border loops); %zu have new non-manifold edges. "
              "For scale: %zu of the %zu gltfpack -sp levels measured have new border edges, %zu opened ones.\n",
              with_new, levels, with_opened, with_nm, sp_with_new, sp_levels, sp_with_opened);
    o << strf("  - **Gaps:** how far a new border edge lies from the original's border (BorderEdges::max_border_gap, "
              "%% of the diagonal): what opens between the mesh and whatever its border met. **%zu** of %zu levels "
              "have a gap over %g %% (about 1 px with the object filling a 1080 px view), %zu over %g %%; the worst "
              "%s (%s). gltfpack -sp: %zu and %zu of %zu. A chord of a straight border has no gap.\n",
              with_gap, levels, kGapPct, with_gap_small, kGapPct / 10, gapCell(worst_gap).c_str(),
              worst_gap_where.empty() ? "–" : worst_gap_where.c_str(), sp_with_gap, sp_with_gap_small, sp_levels);
    o << strf("- **Hausdorff** (target: none above 1.1x the better gltfpack variant within +-25 %% of our count, else "
              "meshopt at our count): **%zu** of %zu levels above 1.1x gltfpack; **%zu** of %zu levels (no comparable "
              "gltfpack count) above 1.1x meshopt. Differences below %g %% of the diagonal are ties. %zu levels have no "
              "peer to compare with: gltfpack has no count within 25 %% and meshopt stopped more than 25 %% above ours.\n",
              vs_gp_over, vs_gp, vs_mo_over, vs_mo, kTiePct, mo_stalled);
    o << strf("- **Cliffs** (target 0 steps over 3x in the shared corpus, measured Hausdorff): **%zu** of %zu steps in "
              "../shared/models over 3x (%zu of %zu with the samples); %zu steps from a level with H <= %g %% "
              "(no ratio) left out.\n",
              corpus_steps_over, corpus_steps, steps_over, steps, steps_from_exact, kTiePct);
    o << strf("- **Reported error** (target reported / measured Hausdorff in [1.0, 1.5]): **%zu** of %zu levels outside "
              "(%zu below 1.0, %zu above 1.5; levels with H <= %g %% left out).\n",
              rep_low + rep_high, rep_n, rep_low, rep_high, kTiePct);

    // Named assets.
    auto find = [&](const std::string& key) -> const ModelResult* {
        for (const ModelResult& m : models)
            if (m.shown.find(key) != std::string::npos) return &m;
        return nullptr;
    };
    auto largest = [](const ModelResult& m) -> const MeshResult* {
        const MeshResult* best = nullptr;
        for (const MeshResult& mr : m.meshes)
            if (!best || mr.triangles > best->triangles) best = &mr;
        return best;
    };
    auto levelsWithin = [](const MeshResult& mr, double slack) {
        size_t n = 0;
        for (size_t k = 0; k < mr.reached.size(); ++k) n += within(mr.reached[k], mr.targets[k], slack);
        return n;
    };
    auto counts = [](const MeshResult& mr) {
        std::string s;
        for (size_t k = 0; k < mr.reached.size(); ++k) s += (k ? ", " : "") + strf("%u/%u", mr.reached[k], mr.targets[k]);
        return s.empty() ? std::string("no levels") : s;
    };
    if (const ModelResult* z = find("zdm2/zdm2.glb"); z && largest(*z)) {
        const MeshResult& mr = *largest(*z);
        std::string h3 = mr.rows.size() >= 3 ? pct(mr.rows[2].hausdorff) + " %" : std::string("no LOD3");
        o << strf("- **zdm2** (target: 4 levels within 25 %% of target, LOD3 Hausdorff <= 1.5 %%): **%zu** of 4 levels "
                  "within 25 %% (reached/target: %s), LOD3 Hausdorff **%s**.\n",
                  levelsWithin(mr, 0.25), counts(mr).c_str(), h3.c_str());
    } else {
        o << "- **zdm2**: not in this run.\n";
    }
    o << "- **Chains** (target: at least 3 of 4 levels within 10 % of target):";
    const char* named[4][2] = {{"DragonCaustics/dragon.glb", "DragonCaustics"},
                               {"Fox/glTF/Fox.gltf", "Fox"},
                               {"chr_knight/chr_knight.glb", "chr_knight"},
                               {"CesiumMilkTruck/glTF/CesiumMilkTruck.gltf", "CesiumMilkTruck body (its largest mesh)"}};
    for (int i = 0; i < 4; ++i) {
        const ModelResult* m = find(named[i][0]);
        const MeshResult* mr = m ? largest(*m) : nullptr;
        if (!mr) {
            o << strf(" %s not in this run%s", named[i][1], i < 3 ? ";" : ".\n");
            continue;
        }
        o << strf(" %s **%zu** of 4 (%s)%s", named[i][1], levelsWithin(*mr, 0.10), counts(*mr).c_str(), i < 3 ? ";" : ".\n");
    }
    o << "\n";

    // ---- per model
    o << "### Per mesh and level\n\n";
    o << "| model | mesh | level | asked | reached | H % | RMS % | folded % | new border (opened) / gap % | new nm | reported % "
         "| rep/H | step | gltfpack tris / H % | -sp tris / H % | -sp folded % | -sp new border (opened) / gap % | meshopt tris / H % |\n";
    o << "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const ModelResult& m : models) {
        if (!m.error.empty()) {
            o << "| " << m.shown << " | " << cell(m.error) << " |||||||||||||||||\n";
            continue;
        }
        for (const MeshResult& mr : m.meshes) {
            std::string mesh = cell(strf("[%u] %s", mr.mesh, mr.name.c_str()));
            if (mr.rows.empty()) {
                o << "| " << m.shown << " | " << mesh << " | – | | | | | | | | | | | | | | | |\n";
                continue;
            }
            for (size_t k = 0; k < mr.rows.size(); ++k) {
                const Row& r = mr.rows[k];
                std::string step = k == 0 ? "–"
                                   : mr.rows[k - 1].hausdorff > kTiePct
                                       ? strf("%.2f", r.hausdorff / mr.rows[k - 1].hausdorff)
                                       : std::string("–");
                std::string rep = r.hausdorff > kTiePct ? strf("%.2f", r.reported / r.hausdorff) : std::string("–");
                o << "| " << m.shown << " | " << mesh << " | " << r.level << " | " << r.target << " | " << r.reached << " | "
                  << pct(r.hausdorff) << " | " << pct(r.rms) << " | " << strf("%.2f", 100.0 * r.fold.fraction) << " | "
                  << r.edges.new_border_edges << " (" << r.edges.opened_border_edges << ")"
                  << (r.edges.new_border_edges ? strf(" / %.3f", gapPct(r.edges, r.diagonal)) : std::string())
                  << " | " << r.edges.new_nonmanifold_edges
                  << " | " << pct(r.reported) << " | " << rep << " | " << step << " | " << peerCell(r.gp[0]) << " | "
                  << peerCell(r.gp[1]) << " | " << (r.gp[1].present ? strf("%.2f", r.gp[1].folded) : std::string("–"))
                  << " | "
                  << (r.gp[1].present ? strf("%u (%u)", r.gp[1].edges.new_border_edges, r.gp[1].edges.opened_border_edges) +
                                            (r.gp[1].edges.new_border_edges
                                                 ? strf(" / %.3f", gapPct(r.gp[1].edges, r.diagonal))
                                                 : std::string())
                                      : std::string("–"))
                  << " | " << peerCell(r.mo) << " |\n";
            }
        }
    }
    o << "\n### Notes\n\n";
    bool any = false;
    for (const ModelResult& m : models) {
        for (const std::string& n : m.notes) o << "- " << m.shown << ": " << cell(n) << "\n", any = true;
        for (const MeshResult& mr : m.meshes) {
            if (!mr.note.empty()) o << "- " << m.shown << " meshes[" << mr.mesh << "]: " << cell(mr.note) << "\n", any = true;
            if (mr.reached.size() < mr.levels_asked)
                o << "- " << m.shown << " meshes[" << mr.mesh << "] \"" << cell(mr.name) << "\": " << mr.reached.size() << " of "
                  << mr.levels_asked << " levels (" << (mr.short_reason.empty() ? "no reason given" : mr.short_reason) << ")\n",
                    any = true;
        }
    }
    if (!any) o << "(none)\n";
    o << strf("- Peak RSS of the measuring process: %.0f MiB.\n", peakRssMiB());
    o << "<!-- shape:end -->\n";
    return o.str();
}

bool writeSection(const std::string& path, const std::string& block) {
    const std::string begin = "<!-- shape:begin -->", end = "<!-- shape:end -->";
    std::string text = readText(path);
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

}  // namespace

int main(int argc, char** argv) {
    Args a;
    for (int i = 1; i < argc; ++i) {
        std::string s = argv[i];
        auto value = [&]() -> const char* { return i + 1 < argc ? argv[++i] : nullptr; };
        const char* v = nullptr;
        if (s == "--list" && (v = value())) a.list = v;
        else if (s == "--out" && (v = value())) a.out = v;
        else if (s == "--command" && (v = value())) a.command = v;
        else if (s == "--commit" && (v = value())) a.commit = v;
        else if (s == "--gltfpack" && (v = value())) a.gltfpack_version = v;
        else if (s == "--note" && (v = value())) a.notes.push_back(v);
        else if (s == "--max-samples" && (v = value())) a.max_samples = size_t(std::max(1000.0, atof(v)));
        else if (s == "--min-samples" && (v = value())) a.min_samples = size_t(std::max(0.0, atof(v)));
        else {
            bool help = s == "--help" || s == "-h";
            if (!help) fprintf(stderr, "unknown or incomplete option: %s\n", s.c_str());
            usage();
            return help ? 0 : 2;
        }
    }
    if (a.list.empty()) {
        usage();
        return 2;
    }
    std::ifstream list(a.list);
    std::string line;
    std::vector<std::array<std::string, 3>> inputs;
    while (std::getline(list, line)) {
        std::array<std::string, 3> f;
        size_t p = 0;
        for (int k = 0; k < 3; ++k) {
            size_t t = k < 2 ? line.find('\t', p) : std::string::npos;
            f[size_t(k)] = line.substr(p, t == std::string::npos ? std::string::npos : t - p);
            p = t == std::string::npos ? line.size() : t + 1;
        }
        if (!f[0].empty()) inputs.push_back(f);
    }
    std::vector<ModelResult> results;
    for (size_t i = 0; i < inputs.size(); ++i) {
        Clock::time_point t0 = Clock::now();
        try {
            results.push_back(benchModel(inputs[i][0], inputs[i][1], inputs[i][2], a));
        } catch (const std::exception& e) {
            ModelResult r;
            r.shown = inputs[i][0];
            r.error = e.what();
            results.push_back(r);
        }
        results.back().seconds = msSince(t0) / 1000.0;
        progress("%zu/%zu %s: %.1f s%s", i + 1, inputs.size(), inputs[i][0].c_str(), results.back().seconds,
                 results.back().error.empty() ? "" : (" (" + results.back().error + ")").c_str());
    }
    std::string md = render(results, a, msSince(g_start) / 1000.0);
    if (a.out.empty()) {
        std::cout << md;
    } else if (!writeSection(a.out, md)) {
        progress("cannot write %s", a.out.c_str());
        return 1;
    }
    return 0;
}
