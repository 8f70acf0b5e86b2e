// Per mesh: gather the triangle primitives into one vertex space, run one SESIMP chain, split
// every level back into primitives and copy the bytes of the vertices each uses. Meshes are
// processed in parallel (pipeline.cpp); nothing here writes to the document.
#include "lod.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

namespace gltflod {
namespace {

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
    // Not meshopt_generateVertexRemapMulti: it asserts at most 16 streams (8 morph targets of
    // POSITION and NORMAL are 18) and, in Debian's build, a vertex count that is a multiple of 3.
    // Vertices sorted by their bytes (then id): equal vertices are consecutive, lowest id first.
    auto compare = [&](uint32_t a, uint32_t b) {
        for (const Stream& s : streams) {
            size_t e = s.data.elem_size;
            if (int c = memcmp(s.data.bytes.data() + a * e, s.data.bytes.data() + b * e, e)) return c;
        }
        return 0;
    };
    std::vector<uint32_t> order(vertex_count);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) {
        int c = compare(a, b);
        return c != 0 ? c < 0 : a < b;
    });
    std::vector<uint32_t> out(vertex_count);
    for (size_t i = 0; i < vertex_count; ++i)
        out[order[i]] = i > 0 && compare(order[i - 1], order[i]) == 0 ? out[order[i - 1]] : order[i];
    return out;
}

// The elements order[0..n) of a stream, bytes copied.
Stream gather(const Stream& s, const std::vector<uint32_t>& order) { return {s.name, s.source, gatherElements(s.data, order)}; }

const Json& meshJson(const Document& doc, size_t m) { return doc.json.at("meshes").at(m); }

std::string meshLabel(const Json& mesh, size_t m) {
    const Json* name = member(mesh, "name");
    return name && name->is_string() ? name->get<std::string>() : "mesh" + std::to_string(m);
}

}  // namespace

MeshResult processMesh(const Document& doc, size_t m, const LodOptions& options) {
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

    std::vector<uint32_t> targets = levelTargets(options, triangles);
    if (targets.empty()) {
        r.warnings.push_back(doc.path + ": " + where + " \"" + r.report.name + "\": " + std::to_string(triangles) +
                             " triangles, no level to make");
        return r;
    }

    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < vertex_count; ++i)
        for (int j = 0; j < 3; ++j) {
            lo[j] = std::min(lo[j], positions[i * 3 + j]);
            hi[j] = std::max(hi[j], positions[i * 3 + j]);
        }
    float diagonal = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
    r.radius = diagonal / 2;  // bounding sphere: the bbox's circumscribed sphere

    SimplifyOptions so = options.simplify;
    so.vertex_lock = nullptr;
    Clock::time_point start = Clock::now();
    std::vector<LodLevel> chain = simplifyChain(indices.data(), indices.size(), positions.data(), vertex_count, 12, targets.data(),
                                                targets.size(), so);
    r.report.simplify_ms = msSince(start);
    std::vector<size_t> kept = keptLevels(chain, triangles, diagonal, options);
    if (kept.empty()) {
        r.warnings.push_back(doc.path + ": " + where + " \"" + r.report.name + "\": " + std::to_string(triangles) +
                             " triangles, no level to make (the simplifier found no smaller mesh within the limits)");
        return r;
    }
    indices = {};
    positions = {};

    // Each triangle primitive's streams, decoded once for all levels (compacting copies them).
    std::vector<std::vector<Stream>> prim_attrs(tris.size());
    std::vector<std::vector<std::vector<Stream>>> prim_targets(tris.size());
    if (!options.share_vertices) {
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
        }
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

}  // namespace gltflod
