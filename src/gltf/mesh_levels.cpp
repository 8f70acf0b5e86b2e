// Per mesh: gather the triangle primitives into one vertex space, run one SESIMP chain, split
// every level back into primitives and copy the bytes of the vertices each uses. Meshes are
// processed in parallel (pipeline.cpp); nothing here writes to the document.
#include "attribute_seams.h"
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


// ---- What the seam analysis sees (attribute_seams.h) ----------------------------------------
// Which attributes of a primitive are hard (make seams), which are soft (only cost) and which play
// no part, from the attribute semantics and the material:
//   - hard: the texture coordinates some texture of the material reads (within 1/8192), JOINTS_n
//     (exact) and WEIGHTS_n (within 1/1000), morph-target POSITION deltas (within 1e-5 of the
//     mesh's diagonal) and custom attributes (_NAME, exact); the primitive itself (its own
//     vertex range), so that borders between materials never open.
//   - soft: NORMAL (not with KHR_materials_unlit), TANGENT when the material has a normal map or
//     anisotropy, COLOR_0; and the material's primary texture coordinates for the texture
//     deviation.
//   - everything else (texture coordinates no texture reads, COLOR_1+, ...) plays no part; a
//     level may show any of the wedges such attributes tell apart, byte for byte.
// With keep_seams, every difference in any attribute or target byte is a hard seam (the strict
// behaviour of earlier versions) and nothing is soft.

// What a material reads: the texture coordinate sets of its textures (core and extensions, with
// KHR_texture_transform's override), whether it is lit and whether it needs tangents.
struct MaterialUse {
    std::vector<int64_t> texcoords;
    int64_t primary = -1;  // the base colour texture's set, else the lowest used
    bool normals = true;
    bool tangents = false;
};

MaterialUse materialUse(const Json* material) {
    MaterialUse use;
    if (!material || !material->is_object()) return use;
    forEachTextureInfo(*material, [&](const Json& info, const std::string& key) {
        int64_t set = textureInfoSet(info);
        if (set >= 0 && set < 64) use.texcoords.push_back(set);
        if (key == "baseColorTexture" || key == "diffuseTexture") use.primary = set;
        if (key == "normalTexture" || key == "clearcoatNormalTexture") use.tangents = true;
    });
    if (const Json* ext = member(*material, "extensions")) {
        if (member(*ext, "KHR_materials_anisotropy")) use.tangents = true;
        if (member(*ext, "KHR_materials_unlit")) use.normals = use.tangents = false;
    }
    std::sort(use.texcoords.begin(), use.texcoords.end());
    use.texcoords.erase(std::unique(use.texcoords.begin(), use.texcoords.end()), use.texcoords.end());
    if (use.primary < 0 && !use.texcoords.empty()) use.primary = use.texcoords.front();
    return use;
}

SeamStream seamStream(const AccessorData& a) {
    SeamStream s;
    s.bytes = a.bytes.data();
    s.elem_size = a.elem_size;
    s.components = a.components;
    s.normalized = a.normalized;
    switch (a.component_type) {
        case kGltfByte: s.component = SeamComponent::kInt8; break;
        case kGltfUnsignedByte: s.component = SeamComponent::kUint8; break;
        case kGltfShort: s.component = SeamComponent::kInt16; break;
        case kGltfUnsignedShort: s.component = SeamComponent::kUint16; break;
        case kGltfUnsignedInt: s.component = SeamComponent::kUint32; break;
        default: s.component = SeamComponent::kFloat; break;
    }
    return s;
}

// One triangle primitive for buildSeamData: its streams classified by semantic and material.
SeamPrimitive seamPrimitive(const Json* material, uint32_t base, uint32_t vertex_count, const std::vector<Stream>& attributes,
                            const std::vector<std::vector<Stream>>& targets, float diagonal, bool keep_seams) {
    SeamPrimitive sp;
    sp.base = base;
    sp.vertex_count = vertex_count;
    MaterialUse use = materialUse(material);
    for (const Stream& st : attributes) {
        const std::string& name = st.name;
        if (name == "POSITION") continue;
        SeamStream s = seamStream(st.data);
        if (keep_seams) {
            sp.hard.push_back({s, -1.0f});
            continue;
        }
        int64_t uv = setNumber(name, "TEXCOORD_");
        if (uv >= 0) {
            if (std::binary_search(use.texcoords.begin(), use.texcoords.end(), uv)) sp.hard.push_back({s, 1.0f / 8192});
            if (uv == use.primary) sp.uv = s;
        } else if (startsWith(name, "JOINTS_") || startsWith(name, "_")) {
            sp.hard.push_back({s, -1.0f});
        } else if (startsWith(name, "WEIGHTS_")) {
            sp.hard.push_back({s, 1e-3f});
        } else if (name == "NORMAL") {
            if (use.normals) sp.normal = s;
        } else if (name == "TANGENT") {
            if (use.tangents) sp.tangent = s;
        } else if (name == "COLOR_0") {
            sp.color = s;
        }
    }
    for (const std::vector<Stream>& target : targets)
        for (const Stream& st : target)
            if (keep_seams)
                sp.hard.push_back({seamStream(st.data), -1.0f});
            else if (st.name == "POSITION")
                sp.hard.push_back({seamStream(st.data), 1e-5f * diagonal});
    return sp;
}

// Appends a triangle primitive (mode 4-6) to one joint vertex space: its positions as floats, and
// its triangles as indices past the vertices already there. A non-indexed primitive shares the
// vertices its exporter duplicated (sharedVertexIndices). Returns the primitive's vertex count.
size_t appendTriangles(const Document& doc, const Json& prim, int64_t mode, const Json& pos, const std::string& pwhere,
                       const std::string& where, std::vector<float>* positions, std::vector<uint32_t>* indices) {
    AccessorData pa = readAccessor(doc, pos.get<int64_t>(), pwhere + ".attributes.POSITION");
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
    size_t base = positions->size() / 3;
    if (base + pa.count > UINT32_MAX / 2) throw Error(ErrorKind::Unsupported, doc.path + ": " + where + ": more than 2^31 vertices");
    positions->insert(positions->end(), pf.begin(), pf.end());
    for (uint32_t v : local) indices->push_back(uint32_t(base) + v);
    return pa.count;
}

}  // namespace

MeshTriangles meshTriangles(const Document& doc, size_t m) {
    MeshTriangles out;
    const Json& mesh = meshJson(doc, m);
    std::string where = "meshes[" + std::to_string(m) + "]";
    const Json* prims = member(mesh, "primitives");
    if (!prims || !prims->is_array()) return out;
    for (size_t p = 0; p < prims->size(); ++p) {
        const Json& prim = (*prims)[p];
        std::string pwhere = where + ".primitives[" + std::to_string(p) + "]";
        int64_t mode = intMember(prim, "mode", 4, doc.path + ": " + pwhere);
        const Json* attrs = member(prim, "attributes");
        const Json* pos = attrs && attrs->is_object() ? member(*attrs, "POSITION") : nullptr;
        if (mode < 4 || mode > 6 || !pos || !pos->is_number_integer()) continue;
        appendTriangles(doc, prim, mode, *pos, pwhere, where, &out.positions, &out.indices);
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
        size_t base = positions.size() / 3;
        size_t count = appendTriangles(doc, prim, mode, *pos, pwhere, where, &positions, &indices);
        tris.push_back({p, uint32_t(base), uint32_t(count)});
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
        int64_t material = prim.value("material", int64_t(-1));  // in range (validateDocument)
        seam_prims[t] = seamPrimitive(material >= 0 ? &(*materials)[size_t(material)] : nullptr, tris[t].base, tris[t].vertex_count,
                                      prim_attrs[t], prim_targets[t], diagonal, options.keep_seams);
    }
    SeamData seams = buildSeamData(seam_prims, positions);

    SimplifyOptions so = options.simplify;
    so.vertex_lock = nullptr;
    // A big mesh is simplified on the threads process() gave it (LodOptions::jobs is this mesh's
    // share here); its output is the same for any count.
    so.threads = options.jobs;
    so.cancel = options.cancel;
    so.vertex_class = seams.vertex_class.empty() ? nullptr : seams.vertex_class.data();
    so.vertex_attributes = seams.attributes.empty() ? nullptr : seams.attributes.data();
    so.attribute_count = seams.attributes.empty() ? 0 : seams.attribute_count;
    so.vertex_uvs = seams.uvs.empty() ? nullptr : seams.uvs.data();
    so.max_error = options.max_error * cap_scale;
    // Each level's error is an upper bound of its symmetric Hausdorff distance, measured at its
    // snapshot; the cliff rule ends a level before its error passes max_error_ratio x the last.
    so.bound_error = true;
    so.max_error_ratio = options.max_error_ratio;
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
        if (st.stop == SimplifyStop::kCancelled) checkCancel(options.cancel, doc.path);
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
    r.stop = stats.stop;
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
    // The levels are built at once, each into its own slot, on the mesh's threads.
    std::vector<BuiltLevel> built(kept.size());
    std::vector<std::string> stray_warnings(kept.size());
    parallelFor(kept.size(), options.jobs, [&](size_t level_index) {
        size_t k = kept[level_index];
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
            stray_warnings[level_index] = doc.path + ": " + where + ": " + std::to_string(stray) + " faces across primitives dropped";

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
        out.report.level = uint32_t(level_index + 1);
        out.report.target = targets[k];
        out.report.error = diagonal > 0 ? level.error / diagonal : 0.0f;
        out.report.ratio_capped = level.ratio_capped;
        // The ratio the cliff rule limits: to the previous level's error (0 after a level with none).
        if (level_index > 0 && chain[kept[level_index - 1]].error > 0)
            out.report.error_ratio = level.error / chain[kept[level_index - 1]].error;
        out.report.build_ms = msSince(build_start);
        built[level_index] = std::move(out);
    });
    for (size_t i = 0; i < built.size(); ++i) {
        if (!stray_warnings[i].empty()) r.warnings.push_back(stray_warnings[i]);
        r.levels.push_back(std::move(built[i]));
    }
    return r;
}

}  // namespace gltflod
