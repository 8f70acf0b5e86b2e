// Helper of bench/bench_speed.sh (issue 12): makes the big input meshes, times meshopt_simplify in
// process, measures the quality of gltf-lod's and gltfpack's outputs, and runs a command under a
// wall-clock and peak-RSS wrapper. One mode per invocation:
//
//   gltflod_bench_speed gen NAME OUT.glb       NAME: bunny_1M (two Loop steps of bunny_69k),
//                                              bumpy_sphere_2M, bumpy_sphere_5M, bumpy_sphere_20M
//   gltflod_bench_speed meshopt IN.glb RATIO RUNS [SAMPLES_PER_FACE]
//       meshopt_simplify to RATIO of the triangles, RUNS timed calls (one "ms" line each); with
//       SAMPLES_PER_FACE > 0 also the quality of the result ("quality" line, see below)
//   gltflod_bench_speed quality IN.glb OUT.glb lods|scene SAMPLES_PER_FACE
//       lods: every MSFT_lod level of the (single) LOD0 node of OUT; scene: every mesh instance of
//       OUT's scene with node transforms (gltfpack). Lines "quality NAME TRIS HAUSDORFF% RMS%".
//   gltflod_bench_speed chain IN.glb THREADS RUNS [CLUSTER_MIN]
//       simplifyChain in process, levels 1-4 at ratio 0.5 as gltf-lod --levels 4 asks for them
//       (default SimplifyOptions, SimplifyOptions::threads = THREADS, and cluster_min_triangles =
//       CLUSTER_MIN when given: 0 is the serial run), RUNS timed calls: one line
//       "chain WALL_MS CPU_MS" each (CPU: the process's user + system time during the call), then
//       "stats" (collapses, clusters, border collapses, working bytes per input vertex) and a
//       checksum of the levels ("levels" line: triangles and an FNV-1a hash of every index buffer)
//   gltflod_bench_speed exec RESULT -- CMD ARGS...
//       runs CMD, writes "WALL_MS MAXRSS_KIB EXIT CPU_MS" (user + system) into RESULT, exits with
//       CMD's code
//   gltflod_bench_speed about                  compiler and meshoptimizer versions
//
// The outputs of gltf-lod and gltfpack are read with tinygltf here, not with the library's
// loader, so that a bug in gltf-lod's reading or writing cannot hide itself.
#include "bench_common.h"
#include "bench_gltf.h"
#include "procedural.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cfloat>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace {

using gltflod::TriangleMesh;

// ---------------------------------------------------------------------------------------------
// Loop subdivision
// ---------------------------------------------------------------------------------------------

// Merges vertices with bit-identical positions (-0.0 = +0.0), so that a mesh stored with split
// vertices subdivides as one surface. Returns the mesh with the lowest-id survivor of each group.
TriangleMesh weld(const TriangleMesh& in) {
    size_t n = in.vertexCount();
    auto key = [&](uint32_t v, int c) {
        float f = in.positions[3 * size_t(v) + size_t(c)];
        if (f == 0.0f) f = 0.0f;
        uint32_t u;
        memcpy(&u, &f, 4);
        return u;
    };
    std::vector<uint32_t> order(n);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        for (int c = 0; c < 3; ++c)
            if (key(a, c) != key(b, c)) return key(a, c) < key(b, c);
        return a < b;
    });
    std::vector<uint32_t> remap(n), compact(n, UINT32_MAX);
    TriangleMesh out;
    for (size_t i = 0; i < n; ++i) {
        uint32_t v = order[i];
        bool same = i > 0 && key(v, 0) == key(order[i - 1], 0) && key(v, 1) == key(order[i - 1], 1) &&
                    key(v, 2) == key(order[i - 1], 2);
        remap[v] = same ? remap[order[i - 1]] : v;
    }
    for (uint32_t v = 0; v < n; ++v) {
        if (remap[v] != v) continue;
        compact[v] = uint32_t(out.vertexCount());
        out.positions.insert(out.positions.end(), &in.positions[3 * size_t(v)], &in.positions[3 * size_t(v) + 3]);
    }
    out.indices.resize(in.indices.size());
    for (size_t i = 0; i < in.indices.size(); ++i) out.indices[i] = compact[remap[in.indices[i]]];
    return out;
}

struct LoopStats {
    size_t interior_edges = 0, boundary_edges = 0, nonmanifold_edges = 0, corner_vertices = 0;
};

// One step of Loop subdivision (C. Loop, "Smooth subdivision surfaces based on triangles", 1987):
// every triangle becomes four. Edge points: 3/8 (a + b) + 1/8 (c + d) on an edge with two faces
// (c, d the opposite vertices); the midpoint on a boundary edge (one face) and, as a crease, on a
// non-manifold edge. Vertex points: interior vertices of valence n move to
// (1 - n beta) v + beta sum(neighbours), beta = (5/8 - (3/8 + 1/4 cos(2 pi / n))^2) / n (Loop's
// original weights); vertices on exactly two boundary or crease edges to 3/4 v + 1/8 (b0 + b1);
// others (corners, non-manifold points) stay. Vertex ids are kept; edge point e gets id V + e;
// face f's children are 4f..4f+3 with the winding of f.
TriangleMesh loopSubdivide(const TriangleMesh& in, LoopStats* stats) {
    const size_t vertex_count = in.vertexCount(), face_count = in.indices.size() / 3;
    const uint32_t* tri = in.indices.data();
    // Half-edges sorted by their undirected edge, so that the faces of one edge are adjacent.
    std::vector<uint64_t> half(3 * face_count);
    for (size_t h = 0; h < half.size(); ++h) {
        uint32_t a = tri[h], b = tri[h - h % 3 + (h + 1) % 3];
        half[h] = uint64_t(std::min(a, b)) << 32 | std::max(a, b);
    }
    std::vector<uint32_t> order(half.size());
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) { return half[x] < half[y] || (half[x] == half[y] && x < y); });

    std::vector<uint32_t> edge_of(half.size());
    std::vector<double> edge_point;  // x,y,z per edge
    std::vector<double> nsum(3 * vertex_count, 0.0), bsum(3 * vertex_count, 0.0);
    std::vector<uint32_t> valence(vertex_count, 0), boundary(vertex_count, 0);
    const float* p = in.positions.data();
    for (size_t i = 0; i < order.size();) {
        size_t j = i;
        while (j < order.size() && half[order[j]] == half[order[i]]) ++j;
        uint32_t e = uint32_t(edge_point.size() / 3);
        uint32_t a = uint32_t(half[order[i]] >> 32), b = uint32_t(half[order[i]]);
        for (size_t k = i; k < j; ++k) edge_of[order[k]] = e;
        size_t faces = j - i;
        double pt[3];
        for (int c = 0; c < 3; ++c) pt[c] = 0.5 * (double(p[3 * size_t(a) + c]) + double(p[3 * size_t(b) + c]));
        if (faces == 2) {
            uint32_t opp[2];
            for (int k = 0; k < 2; ++k) {
                uint32_t h = order[i + size_t(k)];
                opp[k] = tri[h - h % 3 + (h + 2) % 3];
            }
            for (int c = 0; c < 3; ++c)
                pt[c] = 0.375 * (double(p[3 * size_t(a) + c]) + double(p[3 * size_t(b) + c])) +
                        0.125 * (double(p[3 * size_t(opp[0]) + c]) + double(p[3 * size_t(opp[1]) + c]));
            stats->interior_edges++;
        } else {
            (faces == 1 ? stats->boundary_edges : stats->nonmanifold_edges)++;
            for (int c = 0; c < 3; ++c) {
                bsum[3 * size_t(a) + c] += p[3 * size_t(b) + c];
                bsum[3 * size_t(b) + c] += p[3 * size_t(a) + c];
            }
            boundary[a]++;
            boundary[b]++;
        }
        for (int c = 0; c < 3; ++c) {
            nsum[3 * size_t(a) + c] += p[3 * size_t(b) + c];
            nsum[3 * size_t(b) + c] += p[3 * size_t(a) + c];
        }
        valence[a]++;
        valence[b]++;
        edge_point.insert(edge_point.end(), pt, pt + 3);
        i = j;
    }

    TriangleMesh out;
    const size_t edge_count = edge_point.size() / 3;
    out.positions.resize(3 * (vertex_count + edge_count));
    for (size_t v = 0; v < vertex_count; ++v) {
        double q[3];
        for (int c = 0; c < 3; ++c) q[c] = p[3 * v + c];
        if (boundary[v] == 0 && valence[v] > 0) {
            double n = valence[v], w = 0.375 + 0.25 * cos(2.0 * M_PI / n);
            double beta = (0.625 - w * w) / n;
            for (int c = 0; c < 3; ++c) q[c] = (1.0 - n * beta) * q[c] + beta * nsum[3 * v + size_t(c)];
        } else if (boundary[v] == 2) {
            for (int c = 0; c < 3; ++c) q[c] = 0.75 * q[c] + 0.125 * bsum[3 * v + size_t(c)];
        } else if (boundary[v] != 0) {
            stats->corner_vertices++;
        }
        for (int c = 0; c < 3; ++c) out.positions[3 * v + size_t(c)] = float(q[c]);
    }
    for (size_t e = 0; e < edge_count; ++e)
        for (int c = 0; c < 3; ++c) out.positions[3 * (vertex_count + e) + size_t(c)] = float(edge_point[3 * e + size_t(c)]);

    out.indices.resize(12 * face_count);
    for (size_t f = 0; f < face_count; ++f) {
        uint32_t a = tri[3 * f], b = tri[3 * f + 1], c = tri[3 * f + 2];
        uint32_t ab = uint32_t(vertex_count) + edge_of[3 * f], bc = uint32_t(vertex_count) + edge_of[3 * f + 1],
                 ca = uint32_t(vertex_count) + edge_of[3 * f + 2];
        const uint32_t children[12] = {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca};
        std::copy(children, children + 12, &out.indices[12 * f]);
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
// Plain .glb writer: float POSITION, uint32 indices, one mesh, one node
// ---------------------------------------------------------------------------------------------

void writeGlb(const TriangleMesh& mesh, const std::string& name, const std::string& path) {
    size_t vertex_count = mesh.vertexCount(), index_count = mesh.indices.size();
    float lo[3] = {FLT_MAX, FLT_MAX, FLT_MAX}, hi[3] = {-FLT_MAX, -FLT_MAX, -FLT_MAX};
    for (size_t v = 0; v < vertex_count; ++v)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], mesh.positions[3 * v + size_t(c)]);
            hi[c] = std::max(hi[c], mesh.positions[3 * v + size_t(c)]);
        }
    size_t pos_bytes = 12 * vertex_count, idx_bytes = 4 * index_count;
    std::string json = strf(
        "{\"asset\":{\"version\":\"2.0\",\"generator\":\"gltf-lod bench/bench_speed_tool.cpp\"},"
        "\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0,\"name\":\"%s\"}],"
        "\"meshes\":[{\"name\":\"%s\",\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1,\"mode\":4}]}],",
        name.c_str(), name.c_str());
    json += strf("\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":%zu,\"type\":\"VEC3\","
                 "\"min\":[%.9g,%.9g,%.9g],\"max\":[%.9g,%.9g,%.9g]},",
                 vertex_count, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    json += strf("{\"bufferView\":1,\"componentType\":5125,\"count\":%zu,\"type\":\"SCALAR\"}],", index_count);
    json += strf("\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":%zu,\"target\":34962},"
                 "{\"buffer\":0,\"byteOffset\":%zu,\"byteLength\":%zu,\"target\":34963}],",
                 pos_bytes, pos_bytes, idx_bytes);
    json += strf("\"buffers\":[{\"byteLength\":%zu}]}", pos_bytes + idx_bytes);
    while (json.size() % 4) json += ' ';
    size_t bin_bytes = pos_bytes + idx_bytes;  // multiple of 4
    uint64_t total = 12 + 8 + json.size() + 8 + bin_bytes;
    if (total > UINT32_MAX) throw std::runtime_error(path + ": mesh too big for one .glb");

    std::string tmp = path + ".tmp";
    FILE* f = fopen(tmp.c_str(), "wb");
    if (!f) throw std::runtime_error(tmp + ": cannot write");
    auto u32 = [&](uint32_t x) { fwrite(&x, 4, 1, f); };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(uint32_t(total));
    u32(uint32_t(json.size()));
    u32(0x4E4F534A);  // "JSON"
    fwrite(json.data(), 1, json.size(), f);
    u32(uint32_t(bin_bytes));
    u32(0x004E4942);  // "BIN"
    fwrite(mesh.positions.data(), 1, pos_bytes, f);
    fwrite(mesh.indices.data(), 1, idx_bytes, f);
    bool ok = !ferror(f);
    ok &= fclose(f) == 0;
    if (!ok || rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": write failed");
}

int modeGen(const std::string& name, const std::string& out) {
    Clock::time_point t0 = Clock::now();
    TriangleMesh mesh;
    std::string how;
    if (name == "bunny_1M") {
        std::string src = std::string(GLTFLOD_SHARED_MODELS) + "/scans/bunny_69k.glb";
        TriangleMesh base = weld(gltflod::loadTriangleMesh(src));
        mesh = base;
        how = strf("two Loop subdivision steps of scans/bunny_69k.glb (%zu vertices, %zu triangles after welding)",
                   base.vertexCount(), base.indices.size() / 3);
        for (int step = 0; step < 2; ++step) {
            LoopStats ls;
            mesh = loopSubdivide(mesh, &ls);
            how += strf("; step %d: %zu interior, %zu boundary, %zu non-manifold edges, %zu corner vertices kept", step + 1,
                        ls.interior_edges, ls.boundary_edges, ls.nonmanifold_edges, ls.corner_vertices);
        }
    } else if (name.rfind("bumpy_sphere_", 0) == 0) {
        double millions = atof(name.c_str() + strlen("bumpy_sphere_"));
        if (millions <= 0) throw std::runtime_error("bad mesh name " + name);
        uint32_t freq = bumpySphereFrequency(uint64_t(millions * 1e6));
        mesh = makeBumpySphere(freq);
        ManifoldCheck mc = checkClosedManifold(mesh);
        how = strf("bench/procedural.cpp makeBumpySphere(%u)%s", freq,
                   mc.closed_manifold && mc.outward ? ", closed manifold sphere" : (", NOT closed: " + mc.problem).c_str());
    } else {
        throw std::runtime_error("unknown mesh " + name + " (bunny_1M, bumpy_sphere_<millions>M)");
    }
    writeGlb(mesh, name, out);
    printf("%s: %zu vertices, %zu triangles, generated in %.1f s: %s\n", name.c_str(), mesh.vertexCount(),
           mesh.indices.size() / 3, msSince(t0) / 1000.0, how.c_str());
    return 0;
}

// ---------------------------------------------------------------------------------------------
// Independent reading of outputs (tinygltf)
// ---------------------------------------------------------------------------------------------

// Element i of accessor index as raw bytes (no sparse accessors: neither writer makes them).
const uint8_t* element(const tinygltf::Model& model, int index, size_t i, size_t elem, const std::string& where) {
    if (index < 0 || size_t(index) >= model.accessors.size()) throw std::runtime_error(where + ": bad accessor");
    const tinygltf::Accessor& acc = model.accessors[size_t(index)];
    if (acc.sparse.isSparse) throw std::runtime_error(where + ": sparse accessor");
    if (acc.bufferView < 0 || size_t(acc.bufferView) >= model.bufferViews.size()) throw std::runtime_error(where + ": bad bufferView");
    const tinygltf::BufferView& bv = model.bufferViews[size_t(acc.bufferView)];
    const tinygltf::Buffer& buf = model.buffers.at(size_t(bv.buffer));
    size_t stride = bv.byteStride ? bv.byteStride : elem;
    size_t off = bv.byteOffset + acc.byteOffset + i * stride;
    if (i >= acc.count || off + elem > bv.byteOffset + bv.byteLength || bv.byteOffset + bv.byteLength > buf.data.size())
        throw std::runtime_error(where + ": data out of range");
    return buf.data.data() + off;
}

// Appends the TRIANGLES primitives of mesh m (float POSITION, any index type), transformed by the
// column-major 4x4 matrix xf, to out.
void appendMesh(const tinygltf::Model& model, size_t m, const double* xf, TriangleMesh& out, const std::string& file) {
    const tinygltf::Mesh& gm = model.meshes.at(m);
    for (size_t pi = 0; pi < gm.primitives.size(); ++pi) {
        const tinygltf::Primitive& gp = gm.primitives[pi];
        std::string where = file + ": meshes[" + std::to_string(m) + "].primitives[" + std::to_string(pi) + "]";
        if (gp.mode >= 0 && gp.mode != TINYGLTF_MODE_TRIANGLES) throw std::runtime_error(where + ": not TRIANGLES");
        auto pos = gp.attributes.find("POSITION");
        if (pos == gp.attributes.end()) continue;
        const tinygltf::Accessor& pa = model.accessors.at(size_t(pos->second));
        if (pa.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT || pa.type != TINYGLTF_TYPE_VEC3)
            throw std::runtime_error(where + ": POSITION is not float VEC3 (quantized?)");
        uint32_t base = uint32_t(out.vertexCount());
        for (size_t i = 0; i < pa.count; ++i) {
            float q[3];
            memcpy(q, element(model, pos->second, i, 12, where + ".POSITION"), 12);
            for (int r = 0; r < 3; ++r)
                out.positions.push_back(float(xf[r] * q[0] + xf[4 + r] * q[1] + xf[8 + r] * q[2] + xf[12 + r]));
        }
        if (gp.indices < 0) {
            for (size_t i = 0; i < pa.count / 3 * 3; ++i) out.indices.push_back(base + uint32_t(i));
            continue;
        }
        const tinygltf::Accessor& ia = model.accessors.at(size_t(gp.indices));
        size_t size = size_t(tinygltf::GetComponentSizeInBytes(uint32_t(ia.componentType)));
        for (size_t i = 0; i < ia.count / 3 * 3; ++i) {
            const uint8_t* e = element(model, gp.indices, i, size, where + ".indices");
            uint32_t v = size == 1 ? e[0] : size == 2 ? uint32_t(e[0] | e[1] << 8) : 0;
            if (size == 4) memcpy(&v, e, 4);
            if (v >= pa.count) throw std::runtime_error(where + ": index out of range");
            out.indices.push_back(base + v);
        }
    }
}

void nodeMatrix(const tinygltf::Node& n, double* m) {
    if (n.matrix.size() == 16) {
        std::copy(n.matrix.begin(), n.matrix.end(), m);
        return;
    }
    double t[3] = {0, 0, 0}, s[3] = {1, 1, 1}, q[4] = {0, 0, 0, 1};
    for (size_t i = 0; i < n.translation.size() && i < 3; ++i) t[i] = n.translation[i];
    for (size_t i = 0; i < n.scale.size() && i < 3; ++i) s[i] = n.scale[i];
    for (size_t i = 0; i < n.rotation.size() && i < 4; ++i) q[i] = n.rotation[i];
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                   2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                   2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
    for (int c = 0; c < 3; ++c) {
        for (int rr = 0; rr < 3; ++rr) m[4 * c + rr] = r[3 * c + rr] * s[c];
        m[4 * c + 3] = 0;
    }
    m[12] = t[0], m[13] = t[1], m[14] = t[2], m[15] = 1;
}

void walk(const tinygltf::Model& model, int node, const double* parent, TriangleMesh& out, const std::string& file, int depth) {
    if (node < 0 || size_t(node) >= model.nodes.size() || depth > 64) throw std::runtime_error(file + ": bad node tree");
    const tinygltf::Node& n = model.nodes[size_t(node)];
    double local[16], world[16];
    nodeMatrix(n, local);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) {
            double v = 0;
            for (int k = 0; k < 4; ++k) v += parent[4 * k + r] * local[4 * c + k];
            world[4 * c + r] = v;
        }
    if (n.mesh >= 0) appendMesh(model, size_t(n.mesh), world, out, file);
    for (int child : n.children) walk(model, child, world, out, file, depth + 1);
}

const double kIdentity[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

struct Quality {
    std::string name;
    size_t triangles = 0;
    double hausdorff_pct = 0, rms_pct = 0;
};

Quality measure(const TriangleMesh& original, const TriangleMesh& level, const std::string& name, double samples_per_face) {
    gltflod::MetricOptions mo;
    mo.samples_per_face = samples_per_face;
    mo.min_samples = 20000;
    gltflod::SurfaceDeviation d = gltflod::compareSurfaces(original.view(), level.view(), mo);
    return {name, level.indices.size() / 3, d.hausdorff_pct, d.rms_pct};
}

void printQuality(const Quality& q) {
    printf("quality %s %zu %.6f %.6f\n", q.name.c_str(), q.triangles, q.hausdorff_pct, q.rms_pct);
    fflush(stdout);
}

int modeQuality(const std::string& in, const std::string& out, const std::string& kind, double samples_per_face) {
    TriangleMesh original = gltflod::loadTriangleMesh(in);
    tinygltf::Model model = loadModel(out);
    if (kind == "scene") {
        TriangleMesh all;
        int scene = model.defaultScene >= 0 ? model.defaultScene : 0;
        if (size_t(scene) >= model.scenes.size()) throw std::runtime_error(out + ": no scene");
        for (int n : model.scenes[size_t(scene)].nodes) walk(model, n, kIdentity, all, out, 0);
        printQuality(measure(original, all, "scene", samples_per_face));
        return 0;
    }
    // lods: the one node with an MSFT_lod chain; its levels are the nodes the ids name (the
    // inputs here are one mesh on one node without a transform).
    int found = 0;
    for (const tinygltf::Node& node : model.nodes) {
        auto ext = node.extensions.find("MSFT_lod");
        if (ext == node.extensions.end() || !ext->second.Has("ids")) continue;
        ++found;
        const tinygltf::Value& ids = ext->second.Get("ids");
        for (size_t k = 0; k < ids.ArrayLen(); ++k) {
            int id = ids.Get(int(k)).GetNumberAsInt();
            if (id < 0 || size_t(id) >= model.nodes.size() || model.nodes[size_t(id)].mesh < 0)
                throw std::runtime_error(out + ": MSFT_lod id " + std::to_string(id) + " names no mesh node");
            TriangleMesh level;
            appendMesh(model, size_t(model.nodes[size_t(id)].mesh), kIdentity, level, out);
            printQuality(measure(original, level, "LOD" + std::to_string(k + 1), samples_per_face));
        }
    }
    if (found != 1) throw std::runtime_error(out + ": expected one node with MSFT_lod, found " + std::to_string(found));
    return 0;
}

// ---------------------------------------------------------------------------------------------
// meshopt_simplify in process
// ---------------------------------------------------------------------------------------------

int modeMeshopt(const std::string& in, double ratio, int runs, double samples_per_face) {
    TriangleMesh mesh = gltflod::loadTriangleMesh(in);
    size_t target = size_t(double(mesh.indices.size() / 3) * ratio) * 3;
    std::vector<uint32_t> dst(mesh.indices.size());
    size_t n = 0;
    for (int r = 0; r < runs; ++r) {
        Clock::time_point t0 = Clock::now();
        n = meshopt_simplify(dst.data(), mesh.indices.data(), mesh.indices.size(), mesh.positions.data(),
                             mesh.vertexCount(), 12, target, FLT_MAX, 0, nullptr);
        printf("ms %.3f\n", msSince(t0));
        fflush(stdout);
    }
    printf("triangles %zu of target %zu\n", n / 3, target / 3);
    if (samples_per_face > 0) {
        TriangleMesh level;
        level.positions = mesh.positions;
        level.indices.assign(dst.begin(), dst.begin() + long(n));
        printQuality(measure(mesh, level, "meshopt", samples_per_face));
    }
    return 0;
}

// ---------------------------------------------------------------------------------------------
// chain: simplifyChain in process, on THREADS threads
// ---------------------------------------------------------------------------------------------

double processCpuMs() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return 1e3 * double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-3 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
}

int modeChain(const std::string& in, unsigned threads, int runs, long cluster_min) {
    TriangleMesh mesh = gltflod::loadTriangleMesh(in);
    uint32_t n = uint32_t(mesh.indices.size() / 3);
    std::vector<uint32_t> targets;
    for (int k = 1; k <= 4; ++k) targets.push_back(uint32_t(std::lround(double(n) * std::pow(0.5, k))));
    gltflod::SimplifyOptions options;
    options.threads = threads;
    if (cluster_min >= 0) options.cluster_min_triangles = uint32_t(cluster_min);
    gltflod::SimplifyStats stats;
    std::vector<gltflod::LodLevel> levels;
    for (int r = 0; r < runs; ++r) {
        double cpu0 = processCpuMs();
        Clock::time_point t0 = Clock::now();
        levels = gltflod::simplifyChain(mesh.indices.data(), mesh.indices.size(), mesh.positions.data(), mesh.vertexCount(),
                                        12, targets.data(), targets.size(), options, &stats);
        printf("chain %.1f %.1f\n", msSince(t0), processCpuMs() - cpu0);
        fflush(stdout);
    }
    printf("stats collapses %u clusters %u border_collapses %u working_bytes_per_vertex %.1f\n", stats.collapses,
           stats.clusters, stats.border_collapses, double(stats.working_bytes) / double(mesh.vertexCount()));
    printf("levels");
    for (const gltflod::LodLevel& l : levels) {
        uint64_t h = 1469598103934665603ull;
        for (uint32_t i : l.indices) h = (h ^ i) * 1099511628211ull;
        printf(" %u:%016llx", l.triangle_count, (unsigned long long)h);
    }
    printf("\n");
    return 0;
}

// ---------------------------------------------------------------------------------------------
// exec: wall time and peak RSS of one command
// ---------------------------------------------------------------------------------------------

int modeExec(const std::string& result, char** argv) {
    Clock::time_point t0 = Clock::now();
    pid_t pid = fork();
    if (pid < 0) throw std::runtime_error("fork failed");
    if (pid == 0) {
        execvp(argv[0], argv);
        fprintf(stderr, "cannot run %s: %s\n", argv[0], strerror(errno));
        _exit(127);
    }
    int status = 0;
    rusage ru{};
    if (wait4(pid, &status, 0, &ru) != pid) throw std::runtime_error("wait4 failed");
    double ms = msSince(t0);
    int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    FILE* f = fopen(result.c_str(), "w");
    if (!f) throw std::runtime_error(result + ": cannot write");
    double cpu_ms = 1e3 * double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) + 1e-3 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec);
    fprintf(f, "%.3f %ld %d %.3f\n", ms, ru.ru_maxrss, code, cpu_ms);  // ru_maxrss: KiB on Linux
    fclose(f);
    return code;
}

// The compiler and meshoptimizer this helper (and so the in-process meshopt timing) was built with.
int modeAbout() {
    printf("compiler %s\nmeshoptimizer %s\n", compilerVersion().c_str(), meshoptVersion().c_str());
    return 0;
}

int usage() {
    fprintf(stderr,
            "usage: gltflod_bench_speed gen NAME OUT.glb\n"
            "       gltflod_bench_speed meshopt IN.glb RATIO RUNS [SAMPLES_PER_FACE]\n"
            "       gltflod_bench_speed quality IN.glb OUT.glb lods|scene SAMPLES_PER_FACE\n"
            "       gltflod_bench_speed chain IN.glb THREADS RUNS [CLUSTER_MIN]\n"
            "       gltflod_bench_speed exec RESULT -- CMD [ARGS...]\n"
            "       gltflod_bench_speed about\n"
            "(a helper of bench/bench_speed.sh; see the top of bench/bench_speed_tool.cpp)\n");
    return 1;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) return usage();
    std::string mode = argv[1];
    try {
        if (mode == "about" && argc == 2) return modeAbout();
        if (mode == "gen" && argc == 4) return modeGen(argv[2], argv[3]);
        if (mode == "meshopt" && (argc == 5 || argc == 6))
            return modeMeshopt(argv[2], atof(argv[3]), std::max(1, atoi(argv[4])), argc == 6 ? atof(argv[5]) : 0.0);
        if (mode == "quality" && argc == 6) return modeQuality(argv[2], argv[3], argv[4], atof(argv[5]));
        if (mode == "chain" && (argc == 5 || argc == 6))
            return modeChain(argv[2], unsigned(atoi(argv[3])), std::max(1, atoi(argv[4])), argc == 6 ? atol(argv[5]) : -1);
        if (mode == "exec" && argc >= 5 && std::string(argv[3]) == "--") return modeExec(argv[2], argv + 4);
    } catch (const std::exception& e) {
        fprintf(stderr, "gltflod_bench_speed %s: %s\n", mode.c_str(), e.what());
        return 2;
    }
    return usage();
}
