// The pipeline: per mesh, gather the triangle primitives into one vertex space, run one SESIMP
// chain, split every level back into primitives and copy the bytes of the vertices each uses;
// then append the LOD accessors, meshes and nodes to the JSON tree and write it. Meshes are
// processed in parallel; everything that decides bytes of the output happens afterwards, in mesh
// index order, so the file is the same for any number of threads.
#include "attribute_seams.h"
#include "scene.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>
#include <numeric>
#include <thread>

namespace gltflod {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

bool endsWith(const std::string& s, const char* suffix) {
    size_t n = strlen(suffix);
    return s.size() >= n && s.compare(s.size() - n, n, suffix) == 0;
}

// One vertex stream of a primitive: where it came from and its elements, as stored.
struct Stream {
    std::string name;     // attribute semantic
    int64_t source = -1;  // original accessor
    AccessorData data;
};

// One primitive of one LOD mesh.
struct LevelPrim {
    size_t prim = 0;             // index in the original mesh.primitives
    bool pass_through = false;   // points/lines (or no POSITION): the original primitive as is
    uint32_t vertex_count = 0;   // vertices the indices refer to
    uint32_t used_vertices = 0;  // of which the indices use
    std::vector<uint32_t> indices;
    std::vector<Stream> attributes;            // compacted levels only
    std::vector<std::vector<Stream>> targets;  // compacted levels only, per morph target
};

struct BuiltLevel {
    std::vector<LevelPrim> prims;
    LodLevelReport report;
    float error = 0;  // mesh units
};

struct MeshResult {
    bool has_triangles = false;
    MeshLodReport report;
    std::vector<BuiltLevel> levels;
    float radius = 0;
    std::vector<std::string> warnings;
};

// A triangle primitive's place in the mesh's joint vertex space.
struct TriPrim {
    size_t prim;
    uint32_t base, vertex_count;
};

// Strips and fans become lists (glTF 2.0, "Primitive topology"); a list drops a partial triangle.
std::vector<uint32_t> triangleList(int64_t mode, const std::vector<uint32_t>& v) {
    std::vector<uint32_t> out;
    if (mode == 4) {
        out.assign(v.begin(), v.begin() + v.size() / 3 * 3);
    } else if (v.size() >= 3) {
        out.reserve((v.size() - 2) * 3);
        for (size_t i = 0; i + 2 < v.size(); ++i) {
            if (mode == 5) {
                out.insert(out.end(), {v[i], v[i + 1 + i % 2], v[i + 2 - i % 2]});
            } else {
                out.insert(out.end(), {v[i + 1], v[i + 2], v[0]});
            }
        }
    }
    return out;
}

// Decodes one attribute dictionary ({"POSITION": 3, ...}), checking each count.
std::vector<Stream> readStreams(const Document& doc, const Json& dict, size_t vertex_count, const std::string& where) {
    std::vector<Stream> out;
    if (!dict.is_object()) throw Error(ErrorKind::Input, doc.path + ": " + where + " is not an object");
    for (auto it = dict.begin(); it != dict.end(); ++it) {
        Stream s;
        s.name = it.key();
        if (!it.value().is_number_integer()) throw Error(ErrorKind::Input, doc.path + ": " + where + "." + s.name + " is not an accessor index");
        s.source = it.value().get<int64_t>();
        s.data = readAccessor(doc, s.source, where + "." + s.name);
        if (s.data.count != vertex_count)
            throw Error(ErrorKind::Input, doc.path + ": " + where + "." + s.name + ": accessor[" + std::to_string(s.source) + "] has " +
                                              std::to_string(s.data.count) + " elements, POSITION has " + std::to_string(vertex_count));
        out.push_back(std::move(s));
    }
    return out;
}

// Indices for a non-indexed primitive. Each vertex refers to the first vertex with the same bytes
// in every attribute and morph target, so that corners the exporter duplicated become one vertex
// the simplifier can move (distinct ids at every corner would make every edge a seam).
std::vector<uint32_t> sharedVertexIndices(const Document& doc, const Json& prim, size_t vertex_count, const std::string& where) {
    std::vector<Stream> streams = readStreams(doc, prim.at("attributes"), vertex_count, where + ".attributes");
    if (const Json* tg = member(prim, "targets")) {
        if (!tg->is_array()) throw Error(ErrorKind::Input, doc.path + ": " + where + ": targets is not an array");
        for (size_t k = 0; k < tg->size(); ++k) {
            std::vector<Stream> t = readStreams(doc, (*tg)[k], vertex_count, where + ".targets[" + std::to_string(k) + "]");
            for (Stream& s : t) streams.push_back(std::move(s));
        }
    }
    std::vector<meshopt_Stream> ms;
    for (const Stream& s : streams) ms.push_back({s.data.bytes.data(), s.data.elem_size, s.data.elem_size});
    std::vector<uint32_t> remap(vertex_count);
    size_t unique = meshopt_generateVertexRemapMulti(remap.data(), nullptr, vertex_count, vertex_count, ms.data(), ms.size());
    std::vector<uint32_t> first(unique, UINT32_MAX);
    std::vector<uint32_t> out(vertex_count);
    for (uint32_t i = 0; i < vertex_count; ++i) {
        if (first[remap[i]] == UINT32_MAX) first[remap[i]] = i;
        out[i] = first[remap[i]];
    }
    return out;
}

// The elements order[0..n) of a stream, bytes copied.
Stream gather(const Stream& s, const std::vector<uint32_t>& order) { return {s.name, s.source, gatherElements(s.data, order)}; }

const Json& meshJson(const Document& doc, size_t m) { return doc.json.at("meshes").at(m); }

std::string meshLabel(const Json& mesh, size_t m) {
    const Json* name = member(mesh, "name");
    return name && name->is_string() ? name->get<std::string>() : "mesh" + std::to_string(m);
}

// ---- The error cap's scale -------------------------------------------------------------------
// The cap (LodOptions::max_error) is relative to the bounding-box diagonal of the whole scene as
// shown (node transforms applied), seen in each mesh's own units; never tighter than relative to
// the mesh's own diagonal. A mesh that is a small part of an asset (an arm of a character, a
// wheel) is judged by what its error does to the asset, which is what a viewer sees.

struct Box {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    void add(const double p[3]) {
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
    bool empty() const { return !(lo[0] <= hi[0]); }
    double diagonal() const {
        if (empty()) return 0;
        double d = 0;
        for (int k = 0; k < 3; ++k) d += (hi[k] - lo[k]) * (hi[k] - lo[k]);
        return std::sqrt(d);
    }
};

// The numbers of a JSON array of exactly n finite numbers, or false.
bool numbers(const Json* j, size_t n, double* out) {
    if (!j || !j->is_array() || j->size() != n) return false;
    for (size_t i = 0; i < n; ++i) {
        if (!(*j)[i].is_number()) return false;
        out[i] = (*j)[i].get<double>();
        if (!std::isfinite(out[i])) return false;
    }
    return true;
}

// Column-major 4x4 local matrix of a node (matrix, or TRS); identity where malformed.
void localMatrix(const Json& node, double m[16]) {
    for (int i = 0; i < 16; ++i) m[i] = i % 5 == 0 ? 1 : 0;
    if (numbers(member(node, "matrix"), 16, m)) return;
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, sc[3] = {1, 1, 1};
    if (!numbers(member(node, "translation"), 3, t)) t[0] = t[1] = t[2] = 0;
    if (!numbers(member(node, "rotation"), 4, q)) q[0] = q[1] = q[2] = 0, q[3] = 1;
    if (!numbers(member(node, "scale"), 3, sc)) sc[0] = sc[1] = sc[2] = 1;
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                   2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                   2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) m[c * 4 + k] = r[c * 3 + k] * sc[c];
    m[12] = t[0], m[13] = t[1], m[14] = t[2];
}

void multiply(const double a[16], const double b[16], double out[16]) {
    for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) {
            double v = 0;
            for (int i = 0; i < 4; ++i) v += a[i * 4 + k] * b[c * 4 + i];
            out[c * 4 + k] = v;
        }
}

// A mesh's bounding box from its POSITION accessors' min/max (decoded data where they are
// missing or malformed).
Box meshBox(const Document& doc, const Json& mesh, size_t m) {
    Box box;
    const Json* prims = member(mesh, "primitives");
    if (!prims || !prims->is_array()) return box;
    for (size_t p = 0; p < prims->size(); ++p) {
        const Json* attrs = member((*prims)[p], "attributes");
        const Json* pos = attrs ? member(*attrs, "POSITION") : nullptr;
        if (!pos || !pos->is_number_integer()) continue;
        const Json* accessors = member(doc.json, "accessors");
        int64_t a = pos->get<int64_t>();
        if (!accessors || !accessors->is_array() || a < 0 || size_t(a) >= accessors->size()) continue;
        double lo[3], hi[3];
        const Json& acc = (*accessors)[size_t(a)];
        if (numbers(member(acc, "min"), 3, lo) && numbers(member(acc, "max"), 3, hi)) {
            box.add(lo);
            box.add(hi);
            continue;
        }
        std::string where = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "].attributes.POSITION";
        std::vector<float> f = positionsAsFloat(readAccessor(doc, a, where), doc.path + ": " + where);
        for (size_t i = 0; i + 2 < f.size(); i += 3) {
            double q[3] = {f[i], f[i + 1], f[i + 2]};
            if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) box.add(q);
        }
    }
    return box;
}

// Per mesh: the factor (>= 1) by which the error cap relative to the mesh's own diagonal is
// widened, so that it is the cap relative to the scene's diagonal at the mesh's largest scale.
std::vector<float> capScales(const Document& doc, size_t mesh_count) {
    std::vector<float> out(mesh_count, 1.0f);
    const Json* meshes = member(doc.json, "meshes");
    const Json* nodes = member(doc.json, "nodes");
    const Json* scenes = member(doc.json, "scenes");
    if (!meshes || !nodes || !scenes || !nodes->is_array() || !scenes->is_array()) return out;
    std::vector<Box> boxes(mesh_count);
    std::vector<uint8_t> boxed(mesh_count, 0);
    std::vector<double> scale(mesh_count, 0.0);
    Box scene;
    // Depth-first over every scene; a node is visited once per path, and a depth limit stops
    // cycles in malformed files.
    struct Item {
        size_t node;
        double world[16];
        int depth;
    };
    std::vector<Item> stack;
    for (const Json& sc : *scenes) {
        const Json* roots = member(sc, "nodes");
        if (!roots || !roots->is_array()) continue;
        for (const Json& r : *roots) {
            if (!r.is_number_integer() || r.get<int64_t>() < 0 || size_t(r.get<int64_t>()) >= nodes->size()) continue;
            Item it;
            it.node = size_t(r.get<int64_t>());
            it.depth = 0;
            for (int i = 0; i < 16; ++i) it.world[i] = i % 5 == 0 ? 1 : 0;
            stack.push_back(it);
        }
    }
    size_t visits = 0;
    while (!stack.empty() && visits++ < 4 * nodes->size() + 64) {
        Item it = stack.back();
        stack.pop_back();
        const Json& node = (*nodes)[it.node];
        double local[16], world[16];
        localMatrix(node, local);
        multiply(it.world, local, world);
        const Json* mj = member(node, "mesh");
        if (mj && mj->is_number_integer() && mj->get<int64_t>() >= 0 && size_t(mj->get<int64_t>()) < mesh_count) {
            size_t m = size_t(mj->get<int64_t>());
            if (!boxed[m]) boxes[m] = meshBox(doc, (*meshes)[m], m), boxed[m] = 1;
            double s = 0;
            for (int c = 0; c < 3; ++c)
                s = std::max(s, std::sqrt(world[c * 4] * world[c * 4] + world[c * 4 + 1] * world[c * 4 + 1] +
                                          world[c * 4 + 2] * world[c * 4 + 2]));
            scale[m] = std::max(scale[m], s);
            if (!boxes[m].empty())
                for (int corner = 0; corner < 8; ++corner) {
                    double p[3] = {boxes[m].lo[0], boxes[m].lo[1], boxes[m].lo[2]};
                    for (int k = 0; k < 3; ++k)
                        if (corner >> k & 1) p[k] = boxes[m].hi[k];
                    double q[3];
                    for (int k = 0; k < 3; ++k) q[k] = world[k] * p[0] + world[4 + k] * p[1] + world[8 + k] * p[2] + world[12 + k];
                    if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) scene.add(q);
                }
        }
        const Json* children = member(node, "children");
        if (!children || !children->is_array() || it.depth >= 64) continue;
        for (const Json& c : *children) {
            if (!c.is_number_integer() || c.get<int64_t>() < 0 || size_t(c.get<int64_t>()) >= nodes->size()) continue;
            Item child;
            child.node = size_t(c.get<int64_t>());
            child.depth = it.depth + 1;
            memcpy(child.world, world, sizeof(world));
            stack.push_back(child);
        }
    }
    double scene_diagonal = scene.diagonal();
    for (size_t m = 0; m < mesh_count; ++m) {
        double own = boxes[m].diagonal();
        if (!(own > 0) || !(scale[m] > 0) || !std::isfinite(scene_diagonal)) continue;
        out[m] = float(std::max(1.0, scene_diagonal / scale[m] / own));
    }
    return out;
}

MeshResult processMesh(const Document& doc, size_t m, const LodOptions& options, float cap_scale) {
    MeshResult r;
    const Json& mesh = meshJson(doc, m);
    std::string where = "meshes[" + std::to_string(m) + "]";
    r.report.mesh = uint32_t(m);
    r.report.name = meshLabel(mesh, m);
    const Json* prims = member(mesh, "primitives");
    if (!prims || !prims->is_array() || prims->empty()) throw Error(ErrorKind::Input, doc.path + ": " + where + ": no primitives");

    // Joint vertex space: global id = primitive base + local index, so that the simplifier sees
    // borders between primitives as seams (same positions, different ids) and keeps them closed.
    std::vector<TriPrim> tris;
    std::vector<float> positions;
    std::vector<uint32_t> indices;
    for (size_t p = 0; p < prims->size(); ++p) {
        const Json& prim = (*prims)[p];
        std::string pwhere = where + ".primitives[" + std::to_string(p) + "]";
        int64_t mode = intMember(prim, "mode", 4, doc.path + ": " + pwhere);
        if (mode < 0 || mode > 6) throw Error(ErrorKind::Input, doc.path + ": " + pwhere + ": mode " + std::to_string(mode) + " invalid");
        const Json* attrs = member(prim, "attributes");
        if (!attrs || !attrs->is_object()) throw Error(ErrorKind::Input, doc.path + ": " + pwhere + ": no attributes");
        if (mode < 4) continue;
        const Json* pos = member(*attrs, "POSITION");
        if (!pos || !pos->is_number_integer()) {
            r.warnings.push_back(doc.path + ": " + pwhere + ": triangles without POSITION, passed through unchanged");
            continue;
        }
        AccessorData pa = readAccessor(doc, pos->get<int64_t>(), pwhere + ".attributes.POSITION");
        std::vector<float> pf = positionsAsFloat(pa, doc.path + ": " + pwhere);
        std::vector<uint32_t> local;
        if (const Json* ind = member(prim, "indices")) {
            if (!ind->is_number_integer()) throw Error(ErrorKind::Input, doc.path + ": " + pwhere + ": indices is not an integer");
            local = indicesAsUint32(readAccessor(doc, ind->get<int64_t>(), pwhere + ".indices"), doc.path + ": " + pwhere);
            for (uint32_t v : local)
                if (v >= pa.count)
                    throw Error(ErrorKind::Input, doc.path + ": " + pwhere + ": indices accessor[" + std::to_string(ind->get<int64_t>()) + "]: index " +
                                                      std::to_string(v) + " >= vertex count " + std::to_string(pa.count));
        } else {
            local = sharedVertexIndices(doc, prim, pa.count, pwhere);
        }
        local = triangleList(mode, local);
        size_t base = positions.size() / 3;
        if (base + pa.count > UINT32_MAX / 2)
            throw Error(ErrorKind::Unsupported, doc.path + ": " + where + ": more than 2^31 vertices");
        positions.insert(positions.end(), pf.begin(), pf.end());
        for (uint32_t v : local) indices.push_back(uint32_t(base) + v);
        tris.push_back({p, uint32_t(base), uint32_t(pa.count)});
    }
    if (tris.empty()) return r;
    r.has_triangles = true;
    uint32_t triangles = uint32_t(indices.size() / 3);
    size_t vertex_count = positions.size() / 3;
    r.report.triangles = triangles;
    r.report.vertices = uint32_t(vertex_count);

    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < vertex_count; ++i)
        for (int j = 0; j < 3; ++j) {
            lo[j] = std::min(lo[j], positions[i * 3 + j]);
            hi[j] = std::max(hi[j], positions[i * 3 + j]);
        }
    float diagonal = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    r.radius = diagonal / 2;  // bounding sphere: the bbox's circumscribed sphere

    std::vector<uint32_t> targets = levelTargets(options, triangles);
    if (targets.empty()) {
        r.report.levels_asked = levelsAsked(options, triangles);
        r.report.short_reason = "min_triangles";
        r.warnings.push_back(doc.path + ": " + where + " \"" + r.report.name + "\": " + std::to_string(triangles) +
                             " triangles, no level to make (every target is below --min-triangles " +
                             std::to_string(options.min_triangles) + " or not below the mesh)");
        return r;
    }

    // Each triangle primitive's streams, decoded once: the seam analysis reads them, and the
    // levels copy their elements.
    std::vector<std::vector<Stream>> prim_attrs(tris.size());
    std::vector<std::vector<std::vector<Stream>>> prim_targets(tris.size());
    std::vector<SeamPrimitive> seam_prims(tris.size());
    const Json* materials = member(doc.json, "materials");
    for (size_t t = 0; t < tris.size(); ++t) {
        const Json& prim = (*prims)[tris[t].prim];
        std::string pwhere = where + ".primitives[" + std::to_string(tris[t].prim) + "]";
        prim_attrs[t] = readStreams(doc, prim.at("attributes"), tris[t].vertex_count, pwhere + ".attributes");
        if (const Json* tg = member(prim, "targets")) {
            if (!tg->is_array()) throw Error(ErrorKind::Input, doc.path + ": " + pwhere + ": targets is not an array");
            for (size_t k = 0; k < tg->size(); ++k)
                prim_targets[t].push_back(
                    readStreams(doc, (*tg)[k], tris[t].vertex_count, pwhere + ".targets[" + std::to_string(k) + "]"));
        }
        SeamPrimitive& sp = seam_prims[t];
        sp.base = tris[t].base;
        sp.vertex_count = tris[t].vertex_count;
        int64_t material = intMember(prim, "material", -1, doc.path + ": " + pwhere);
        if (material >= 0) {
            if (!materials || !materials->is_array() || size_t(material) >= materials->size())
                throw Error(ErrorKind::Input, doc.path + ": " + pwhere + ": material " + std::to_string(material) + " out of range");
            sp.material = &(*materials)[size_t(material)];
        }
        for (const Stream& st : prim_attrs[t]) sp.attributes.push_back({st.name, &st.data});
        for (const std::vector<Stream>& target : prim_targets[t]) {
            sp.targets.emplace_back();
            for (const Stream& st : target) sp.targets.back().push_back({st.name, &st.data});
        }
    }
    SeamData seams = buildSeamData(seam_prims, positions, diagonal, options.keep_seams);

    SimplifyOptions so = options.simplify;
    so.vertex_lock = nullptr;
    so.vertex_class = seams.vertex_class.empty() ? nullptr : seams.vertex_class.data();
    so.vertex_attributes = seams.attributes.empty() ? nullptr : seams.attributes.data();
    so.attribute_count = seams.attributes.empty() ? 0 : seams.attribute_count;
    so.vertex_uvs = seams.uvs.empty() ? nullptr : seams.uvs.data();
    so.max_error = options.max_error * cap_scale;
    Clock::time_point start = Clock::now();
    LodOptions capped = options;
    capped.max_error = options.max_error * cap_scale;
    SimplifyStats stats;
    std::vector<LodLevel> chain;
    KeptLevels kept_levels;
    // The guard's error is an estimate; the cap applies to the measured one. When a level comes
    // out above the cap, a run with a tighter guard cap stops earlier and may keep a level within
    // it: a few tries, keeping the one with the most levels (the first of equals).
    for (int attempt = 0; attempt < 6; ++attempt) {
        SimplifyStats st;
        std::vector<LodLevel> c = simplifyChain(indices.data(), indices.size(), positions.data(), vertex_count, 12,
                                                targets.data(), targets.size(), so, &st);
        KeptLevels k = keptLevels(c, triangles, diagonal, capped);
        if (attempt == 0 || k.levels.size() > kept_levels.levels.size()) {
            chain = std::move(c);
            kept_levels = std::move(k);
            stats = st;
        }
        if (kept_levels.cut == SIZE_MAX || so.max_error <= 0) break;
        so.max_error *= 0.8f;
    }
    r.report.simplify_ms = msSince(start);
    const std::vector<size_t>& kept = kept_levels.levels;
    r.report.levels_asked = levelsAsked(options, triangles);
    if (kept.size() < r.report.levels_asked) {
        ShortChain why = explainShortChain(capped, targets, chain, kept_levels, stats, diagonal);
        r.report.short_reason = why.reason;
        r.warnings.push_back(doc.path + ": " + where + " \"" + r.report.name + "\": " + std::to_string(kept.size()) + " of " +
                             std::to_string(r.report.levels_asked) + " levels: " + why.detail);
    }
    if (kept.empty()) return r;
    indices = {};
    positions = {};
    seams = {};
    seam_prims = {};
    if (options.share_vertices) {
        prim_attrs = {};
        prim_targets = {};
    }

    std::vector<uint32_t> bases;
    for (const TriPrim& t : tris) bases.push_back(t.base);
    uint32_t level_number = 0;
    for (size_t k : kept) {
        Clock::time_point build_start = Clock::now();
        const LodLevel& level = chain[k];
        BuiltLevel out;
        out.error = level.error;
        // Faces back to their primitives by the id range of their vertices.
        std::vector<std::vector<uint32_t>> local(tris.size());
        size_t stray = 0;
        for (size_t f = 0; f + 2 < level.indices.size(); f += 3) {
            uint32_t a = level.indices[f];
            size_t t = size_t(std::upper_bound(bases.begin(), bases.end(), a) - bases.begin()) - 1;
            uint32_t b0 = tris[t].base, b1 = b0 + tris[t].vertex_count;
            uint32_t b = level.indices[f + 1], c = level.indices[f + 2];
            if (b < b0 || b >= b1 || c < b0 || c >= b1) {
                ++stray;
                continue;
            }
            local[t].insert(local[t].end(), {a - b0, b - b0, c - b0});
        }
        if (stray)
            r.warnings.push_back(doc.path + ": " + where + ": " + std::to_string(stray) + " faces across primitives dropped");

        size_t t = 0;
        for (size_t p = 0; p < prims->size(); ++p) {
            LevelPrim lp;
            lp.prim = p;
            if (t >= tris.size() || tris[t].prim != p) {
                lp.pass_through = true;
                out.prims.push_back(std::move(lp));
                continue;
            }
            std::vector<uint32_t>& idx = local[t];
            uint32_t vc = tris[t].vertex_count;
            if (!idx.empty()) {
                lp.indices.resize(idx.size());
                meshopt_optimizeVertexCache(lp.indices.data(), idx.data(), idx.size(), vc);
                if (options.share_vertices) {
                    std::vector<uint8_t> seen(vc, 0);
                    for (uint32_t v : lp.indices) lp.used_vertices += seen[v] ? 0 : (seen[v] = 1);
                    lp.vertex_count = vc;
                } else {
                    std::vector<uint32_t> remap(vc);
                    size_t unique = meshopt_optimizeVertexFetchRemap(remap.data(), lp.indices.data(), lp.indices.size(), vc);
                    std::vector<uint32_t> order(unique);
                    for (uint32_t v = 0; v < vc; ++v)
                        if (remap[v] != ~0u) order[remap[v]] = v;
                    for (uint32_t& v : lp.indices) v = remap[v];
                    lp.vertex_count = lp.used_vertices = uint32_t(unique);
                    for (const Stream& s : prim_attrs[t]) lp.attributes.push_back(gather(s, order));
                    for (const std::vector<Stream>& target : prim_targets[t]) {
                        lp.targets.emplace_back();
                        for (const Stream& s : target) lp.targets.back().push_back(gather(s, order));
                    }
                }
                out.report.triangles += uint32_t(lp.indices.size() / 3);
                out.report.vertices += lp.used_vertices;
                out.prims.push_back(std::move(lp));
            }
            ++t;
        }
        out.report.level = ++level_number;
        out.report.target = targets[k];
        out.report.error = diagonal > 0 ? level.error / diagonal : 0.0f;
        out.report.build_ms = msSince(build_start);
        r.levels.push_back(std::move(out));
    }
    return r;
}

bool hasBounds(const Json& json, int64_t accessor) {
    const Json& a = json["accessors"][size_t(accessor)];
    return a.contains("min") || a.contains("max");
}

// The JSON of one LOD primitive: the original's properties (material, extras, extensions) with
// new attributes, targets and indices.
Json lodPrimitive(const Json& original, const LevelPrim& lp, Appender& out, const Json& json, bool share) {
    Json prim = original;
    if (lp.pass_through) return prim;
    prim.erase("mode");  // TRIANGLES
    if (prim.contains("extensions")) {
        prim["extensions"].erase("KHR_draco_mesh_compression");  // describes the original's data only
        if (prim["extensions"].empty()) prim.erase("extensions");
    }
    if (!share) {
        for (const Stream& s : lp.attributes)
            prim["attributes"][s.name] = out.attribute(s.data, s.name == "POSITION" || hasBounds(json, s.source));
        for (size_t k = 0; k < lp.targets.size(); ++k)
            for (const Stream& s : lp.targets[k])
                prim["targets"][k][s.name] = out.attribute(s.data, s.name == "POSITION" || hasBounds(json, s.source));
    }
    prim["indices"] = out.indices(lp.indices, lp.vertex_count);
    return prim;
}

// glTF 2.0 forbids byteStride on the bufferViews of animation sampler and inverse-bind-matrix
// accessors, yet exporters write it (the Fox sample). When the stride equals the element size the
// data is tightly packed anyway, so dropping it changes no byte and clears the validator error.
void dropRedundantStrides(Json& json) {
    if (!json.contains("accessors") || !json.contains("bufferViews")) return;
    const Json& accessors = json["accessors"];
    std::vector<uint8_t> no_stride(accessors.size(), 0);
    auto mark = [&](const Json* a) {
        if (a && a->is_number_integer() && a->get<int64_t>() >= 0 && size_t(a->get<int64_t>()) < accessors.size())
            no_stride[size_t(a->get<int64_t>())] = 1;
    };
    if (const Json* anims = member(json, "animations"))
        for (const Json& anim : *anims)
            if (const Json* samplers = member(anim, "samplers"))
                for (const Json& sm : *samplers) {
                    mark(member(sm, "input"));
                    mark(member(sm, "output"));
                }
    if (const Json* skins = member(json, "skins"))
        for (const Json& skin : *skins) mark(member(skin, "inverseBindMatrices"));
    Json& views = json["bufferViews"];
    // A view qualifies when every accessor on it is such an accessor with a tight stride.
    std::vector<int8_t> ok(views.size(), -1);
    for (size_t i = 0; i < accessors.size(); ++i) {
        const Json* bv = member(accessors[i], "bufferView");
        if (!bv || !bv->is_number_integer() || bv->get<int64_t>() < 0 || size_t(bv->get<int64_t>()) >= views.size()) continue;
        size_t v = size_t(bv->get<int64_t>());
        const Json* stride = member(views[v], "byteStride");
        const Json* type = member(accessors[i], "type");
        uint32_t elem = componentSize(int(accessors[i].value("componentType", 0))) *
                        componentCount(type && type->is_string() ? type->get<std::string>() : "");
        bool tight = stride && stride->is_number_integer() && stride->get<int64_t>() == int64_t(elem);
        ok[v] = int8_t(ok[v] != 0 && no_stride[i] && tight);
    }
    for (size_t v = 0; v < views.size(); ++v)
        if (ok[v] == 1) views[v].erase("byteStride");
}

void checkOptions(const LodOptions& o) {
    auto usage = [](const std::string& what) { throw Error(ErrorKind::Usage, what); };
    if (o.input.empty()) usage("no input file");
    if (!o.ratios.empty() && !o.triangles.empty()) usage("--ratios and --triangles cannot be combined");
    if (o.ratios.empty() && o.triangles.empty() && (o.levels < 1 || !(o.ratio > 0 && o.ratio < 1)))
        usage("--levels must be at least 1 and --ratio between 0 and 1 (exclusive)");
    for (float r : o.ratios)
        if (!(r > 0 && r < 1)) usage("every --ratios value must be between 0 and 1 (exclusive)");
    for (uint32_t t : o.triangles)
        if (t == 0) usage("every --triangles value must be at least 1");
    if (!(o.max_error >= 0)) usage("--max-error must not be negative");
    if (!(o.simplify.lambda >= 0)) usage("--lambda must not be negative");
    if (!(o.simplify.foldover_angle_deg > 0 && o.simplify.foldover_angle_deg <= 180))
        usage("--foldover-angle must be in (0, 180] degrees");
    if (o.draco && o.meshopt) usage("--draco and --meshopt cannot be combined");
    if (o.draco && o.quantize) usage("--quantize does not go with --draco (Draco quantizes on its own; see --draco-position-bits)");
    if (o.draco_fallback && !o.draco) usage("--draco-fallback needs --draco");
    for (auto [bits, name] : {std::pair<int, const char*>{o.draco_position_bits, "--draco-position-bits"},
                              {o.draco_normal_bits, "--draco-normal-bits"}, {o.draco_texcoord_bits, "--draco-texcoord-bits"},
                              {o.draco_color_bits, "--draco-color-bits"}, {o.draco_generic_bits, "--draco-generic-bits"}})
        if (bits < 1 || bits > 30) usage(std::string(name) + " must be between 1 and 30");
    if (o.draco_speed < 0 || o.draco_speed > 10) usage("--draco-speed must be between 0 and 10");
    if (!o.output.empty() && !endsWith(o.output, ".glb") && !endsWith(o.output, ".gltf"))
        usage("the output file must end in .glb or .gltf: " + o.output);
}

}  // namespace

std::string defaultOutputPath(const std::string& input) {
    if (endsWith(input, ".glb")) return input.substr(0, input.size() - 4) + ".lod.glb";
    if (endsWith(input, ".gltf")) return input.substr(0, input.size() - 5) + ".lod.gltf";
    return input + ".lod.glb";
}

LodReport process(const LodOptions& options) {
    Clock::time_point start = Clock::now();
    checkOptions(options);
    LodReport report;
    report.input = options.input;
    report.output = options.output.empty() ? defaultOutputPath(options.input) : options.output;
    {
        std::error_code ec;
        if (std::filesystem::equivalent(report.input, report.output, ec))
            throw Error(ErrorKind::Usage, report.output + ": the output path is the input file");
    }

    Document doc = readDocument(options.input);
    report.input_bytes = 0;
    {
        std::error_code ec;
        report.input_bytes = std::filesystem::file_size(options.input, ec);
    }
    Json& json = doc.json;
    const Json* meshes = member(json, "meshes");
    const Json* nodes = member(json, "nodes");
    size_t mesh_count = meshes && meshes->is_array() ? meshes->size() : 0;
    size_t node_count = nodes && nodes->is_array() ? nodes->size() : 0;
    if (meshes && !meshes->is_array()) throw Error(ErrorKind::Input, doc.path + ": meshes is not an array");
    if (nodes && !nodes->is_array()) throw Error(ErrorKind::Input, doc.path + ": nodes is not an array");

    // Which meshes nodes use; each is simplified once however many nodes share it.
    std::vector<int64_t> node_mesh(node_count, -1);
    std::vector<uint8_t> used(mesh_count, 0);
    for (size_t i = 0; i < node_count; ++i) {
        const Json& node = (*nodes)[i];
        std::string where = doc.path + ": nodes[" + std::to_string(i) + "]";
        int64_t m = intMember(node, "mesh", -1, where);
        if (!member(node, "mesh")) continue;
        if (m < 0 || size_t(m) >= mesh_count) throw Error(ErrorKind::Input, where + ": mesh " + std::to_string(m) + " out of range");
        const Json* ext = member(node, "extensions");
        if (ext && member(*ext, "MSFT_lod")) {
            doc.warnings.push_back(where + ": already has MSFT_lod, left as is");
            continue;
        }
        node_mesh[i] = m;
        used[size_t(m)] = 1;
    }
    std::vector<size_t> work;
    for (size_t m = 0; m < mesh_count; ++m)
        if (used[m]) work.push_back(m);

    // Meshes in parallel; results land in per-mesh slots and errors are rethrown in mesh order.
    std::vector<float> cap_scales = options.max_error > 0 ? capScales(doc, mesh_count) : std::vector<float>(mesh_count, 1.0f);
    std::vector<MeshResult> results(mesh_count);
    std::vector<std::exception_ptr> errors(mesh_count);
    std::atomic<size_t> next{0};
    std::mutex progress_mutex;
    size_t done = 0;
    auto worker = [&]() {
        for (size_t w; (w = next.fetch_add(1)) < work.size();) {
            size_t m = work[w];
            try {
                results[m] = processMesh(doc, m, options, cap_scales[m]);
            } catch (...) {
                errors[m] = std::current_exception();
            }
            std::lock_guard<std::mutex> lock(progress_mutex);
            ++done;
            if (options.progress) options.progress(done, work.size());
        }
    };
    unsigned jobs = options.jobs ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
    jobs = unsigned(std::min<size_t>(jobs, std::max<size_t>(work.size(), 1)));
    if (jobs <= 1) {
        worker();
    } else {
        std::vector<std::thread> threads;
        for (unsigned j = 0; j < jobs; ++j) threads.emplace_back(worker);
        for (std::thread& t : threads) t.join();
    }
    for (size_t m : work)
        if (errors[m]) std::rethrow_exception(errors[m]);

    // Append LOD meshes (with their accessors) in mesh order.
    std::vector<uint8_t> bin;
    int64_t buffer = int64_t(doc.buffers.size());
    for (const char* key : {"accessors", "bufferViews", "meshes", "nodes"})
        if (!json.contains(key)) json[key] = Json::array();
    Appender out(json, bin, buffer);
    std::vector<std::vector<int64_t>> lod_meshes(mesh_count);
    for (size_t m : work) {
        MeshResult& r = results[m];
        report.warnings.insert(report.warnings.end(), r.warnings.begin(), r.warnings.end());
        if (!r.has_triangles) continue;
        const Json original = json["meshes"][m];
        for (const BuiltLevel& level : r.levels) {
            Json mesh = original;
            mesh["name"] = r.report.name + "_LOD" + std::to_string(level.report.level);
            Json prims = Json::array();
            for (const LevelPrim& lp : level.prims)
                prims.push_back(lodPrimitive(original["primitives"][lp.prim], lp, out, json, options.share_vertices));
            mesh["primitives"] = std::move(prims);
            json["meshes"].push_back(std::move(mesh));
            lod_meshes[m].push_back(int64_t(json["meshes"].size()) - 1);
            r.report.levels.push_back(level.report);
        }
    }

    // Nodes: the mesh (with skin, weights, instancing) moves to a child <name>_LOD0 that carries
    // MSFT_lod; <name>_LOD1..n point at the LOD meshes and are in no scene.
    std::vector<int64_t> lod0_of(node_count, -1);
    std::vector<std::vector<int64_t>> lods_of(node_count);
    for (size_t i = 0; i < node_count; ++i) {
        if (node_mesh[i] < 0 || lod_meshes[size_t(node_mesh[i])].empty()) continue;
        size_t m = size_t(node_mesh[i]);
        const MeshResult& r = results[m];
        ++results[m].report.nodes;
        Json& node = json["nodes"][i];
        std::string name = node.contains("name") && node["name"].is_string() ? node["name"].get<std::string>() : "node" + std::to_string(i);
        Json ext_instancing;
        if (node.contains("extensions") && node["extensions"].contains("EXT_mesh_gpu_instancing")) {
            ext_instancing = node["extensions"]["EXT_mesh_gpu_instancing"];
            node["extensions"].erase("EXT_mesh_gpu_instancing");
            if (node["extensions"].empty()) node.erase("extensions");
        }
        Json lod0 = Json::object();
        lod0["name"] = name + "_LOD0";
        lod0["mesh"] = node["mesh"];
        for (const char* key : {"skin", "weights"})
            if (node.contains(key)) lod0[key] = node[key];
        node.erase("mesh");
        node.erase("skin");
        node.erase("weights");

        int64_t lod0_index = int64_t(json["nodes"].size());
        std::vector<int64_t> ids;
        for (size_t k = 0; k < lod_meshes[m].size(); ++k) ids.push_back(lod0_index + 1 + int64_t(k));
        if (!ext_instancing.is_null()) lod0["extensions"]["EXT_mesh_gpu_instancing"] = ext_instancing;
        lod0["extensions"]["MSFT_lod"]["ids"] = ids;
        std::vector<float> errors_abs;
        // Measured errors need not grow along a chain; a level is shown no closer than a finer one.
        for (const BuiltLevel& level : r.levels)
            errors_abs.push_back(std::max(level.error, errors_abs.empty() ? 0.0f : errors_abs.back()));
        lod0["extras"]["MSFT_screencoverage"] = screenCoverage(errors_abs, r.radius);
        node["children"].push_back(lod0_index);
        json["nodes"].push_back(lod0);
        lod0_of[i] = lod0_index;
        for (size_t k = 0; k < lod_meshes[m].size(); ++k) {
            Json lod = Json::object();
            lod["name"] = name + "_LOD" + std::to_string(k + 1);
            lod["mesh"] = lod_meshes[m][k];
            for (const char* key : {"skin", "weights"})
                if (lod0.contains(key)) lod[key] = lod0[key];
            if (!ext_instancing.is_null()) lod["extensions"]["EXT_mesh_gpu_instancing"] = ext_instancing;
            json["nodes"].push_back(std::move(lod));
            lods_of[i].push_back(ids[k]);
        }
    }

    // Morph weight animations follow the mesh to LOD0, with copies for every LOD node that share
    // the sampler. Transform channels stay on the original node.
    if (json.contains("animations") && json["animations"].is_array()) {
        for (Json& anim : json["animations"]) {
            if (!anim.contains("channels") || !anim["channels"].is_array()) continue;
            Json& channels = anim["channels"];
            size_t original_count = channels.size();
            for (size_t c = 0; c < original_count; ++c) {
                const Json* target = member(channels[c], "target");
                if (!target) continue;
                const Json* path = member(*target, "path");
                const Json* node = member(*target, "node");
                if (!path || !node || *path != "weights" || !node->is_number_integer()) continue;
                int64_t n = node->get<int64_t>();
                if (n < 0 || size_t(n) >= node_count || lod0_of[size_t(n)] < 0) continue;
                channels[c]["target"]["node"] = lod0_of[size_t(n)];
                for (int64_t lod : lods_of[size_t(n)]) {
                    Json copy = channels[c];
                    copy["target"]["node"] = lod;
                    channels.push_back(std::move(copy));
                }
            }
        }
    }

    bool any_lod = false;
    for (size_t i = 0; i < node_count; ++i) any_lod |= lod0_of[i] >= 0;
    if (any_lod) {
        if (!json.contains("extensionsUsed")) json["extensionsUsed"] = Json::array();
        bool listed = false;
        for (const Json& e : json["extensionsUsed"]) listed |= e == "MSFT_lod";
        if (!listed) json["extensionsUsed"].push_back("MSFT_lod");
    }
    json["asset"]["generator"] = std::string("gltf-lod ") + kVersion;
    for (const char* key : {"accessors", "bufferViews", "meshes", "nodes"})
        if (json[key].empty()) json.erase(key);

    dropRedundantStrides(json);
    appendBuffer(doc, std::move(bin));
    report.warnings.insert(report.warnings.begin(), doc.warnings.begin(), doc.warnings.end());
    if (options.draco || options.meshopt || options.quantize) {
        // A mesh and its levels share one quantization grid: no jumps when the level switches.
        std::vector<MeshGroup> groups;
        for (size_t m : work) {
            if (lod_meshes[m].empty()) continue;
            groups.push_back({int64_t(m)});
            groups.back().insert(groups.back().end(), lod_meshes[m].begin(), lod_meshes[m].end());
        }
        CompressStats cs = compressDocument(doc, groups, options, report.warnings);
        report.compress_ms = cs.ms;
        report.draco_primitives = cs.draco_primitives;
        report.meshopt_views = cs.meshopt_views;
        report.quantized_meshes = cs.quantized_meshes;
    }
    report.output_bytes = writeDocument(doc, json, doc.buffers, report.output, &report.warnings);
    for (size_t m : work)
        if (results[m].has_triangles) report.meshes.push_back(std::move(results[m].report));
    report.total_ms = msSince(start);
    return report;
}

std::string reportJson(const LodReport& report) {
    Json j = Json::object();
    j["input"] = report.input;
    j["output"] = report.output;
    j["input_bytes"] = report.input_bytes;
    j["output_bytes"] = report.output_bytes;
    uint64_t in_tris = 0, out_tris = 0;
    Json meshes = Json::array();
    for (const MeshLodReport& m : report.meshes) {
        Json jm = Json::object();
        jm["mesh"] = m.mesh;
        jm["name"] = m.name;
        jm["triangles"] = m.triangles;
        jm["vertices"] = m.vertices;
        jm["nodes"] = m.nodes;
        jm["simplify_ms"] = m.simplify_ms;
        jm["levels_asked"] = m.levels_asked;
        if (!m.short_reason.empty()) jm["short_reason"] = m.short_reason;
        Json levels = Json::array();
        in_tris += m.triangles;
        for (const LodLevelReport& l : m.levels) {
            levels.push_back(Json{{"level", l.level},
                                  {"target", l.target},
                                  {"triangles", l.triangles},
                                  {"vertices", l.vertices},
                                  {"error", l.error},
                                  {"build_ms", l.build_ms}});
            out_tris += l.triangles;
        }
        jm["levels"] = std::move(levels);
        meshes.push_back(std::move(jm));
    }
    j["meshes"] = std::move(meshes);
    j["totals"] = Json{{"meshes", report.meshes.size()},
                       {"input_triangles", in_tris},
                       {"lod_triangles", out_tris},
                       {"time_ms", report.total_ms}};
    j["compression"] = Json{{"time_ms", report.compress_ms},
                            {"draco_primitives", report.draco_primitives},
                            {"meshopt_views", report.meshopt_views},
                            {"quantized_meshes", report.quantized_meshes}};
    j["warnings"] = report.warnings;
    return j.dump(2) + "\n";
}

}  // namespace gltflod
