// KHR_draco_mesh_compression for --draco: every triangle primitive encoded (in parallel), one
// quantization grid per mesh group and semantic, results applied in document order.
#include "compress.h"

#include "draco_io.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>

namespace gltflod {
namespace {

AccessorData fromDraco(const DracoAttribute& d, uint32_t count, const std::string& type) {
    AccessorData a;
    a.component_type = d.component_type;
    a.components = d.component_count;
    a.elem_size = uint32_t(componentSize(d.component_type)) * d.component_count;
    a.count = count;
    a.normalized = d.normalized;
    a.type = type;
    a.bytes = d.data;
    return a;
}

struct DracoJob {
    int64_t mesh = 0;
    size_t prim = 0;
    std::string object;  // "meshes[m].primitives[p]", for messages
    uint32_t vertex_count = 0;
    std::vector<DracoAttribute> attributes;  // in the order of the primitive's attributes
    std::vector<std::string> types;          // accessor type per attribute ("VEC3", ...)
    std::vector<uint8_t> had_bounds;         // the source accessor carried min/max
    std::vector<uint32_t> indices;
    std::vector<uint32_t> order;  // compaction: new vertex -> old vertex; empty = every vertex used
    bool has_targets = false;
    DracoOptions options;
    DracoEncoded result;
    std::string error;
};

// Float skin weights on the fixed grid k / (2^bits - 1) of [0, 1], rounded by roundWeights over
// all WEIGHTS_n sets together: the decoded weights then sum to one within float rounding, as the
// spec and the validator want, where independent rounding leaves sums like 1.00012. Decided for
// the whole mesh group, as the other grids are: when any primitive of any level has a weight
// that is not weightOnGrid, every primitive's weights stay lossless, so that one mesh never mixes
// a 12-bit grid with unquantized weights.
void snapGroupWeights(std::vector<DracoJob*>& group, int bits) {
    auto isWeights = [](const DracoAttribute& a) { return startsWith(a.semantic, "WEIGHTS_") && a.component_type == kGltfFloat; };
    bool on_grid = true;
    for (DracoJob* job : group)
        for (const DracoAttribute& a : job->attributes)
            if (isWeights(a))
                for (size_t i = 0; i < a.data.size() / 4 && on_grid; ++i) {
                    float w;
                    memcpy(&w, &a.data[i * 4], 4);
                    on_grid = weightOnGrid(w);
                }
    const double steps = double((1u << bits) - 1);
    std::vector<float> w;
    std::vector<long> q;
    for (DracoJob* job : group) {
        std::vector<DracoAttribute*> sets;
        for (DracoAttribute& a : job->attributes)
            if (isWeights(a)) sets.push_back(&a);
        if (sets.empty()) continue;
        if (!on_grid) {
            for (DracoAttribute* a : sets) a->quantization_bits = 0;
            continue;
        }
        size_t n = sets[0]->data.size() / (4 * sets[0]->component_count);
        for (size_t v = 0; v < n; ++v) {
            w.clear();
            for (DracoAttribute* a : sets)
                for (uint32_t c = 0; c < a->component_count; ++c) w.push_back(reinterpret_cast<float*>(a->data.data())[v * a->component_count + c]);
            roundWeights(w, steps, q);
            size_t k = 0;
            for (DracoAttribute* a : sets)
                for (uint32_t c = 0; c < a->component_count; ++c)
                    reinterpret_cast<float*>(a->data.data())[v * a->component_count + c] = float(double(q[k++]) / steps);
        }
        for (DracoAttribute* a : sets) {
            a->quantization_bits = bits;
            a->quantization_origin.assign(a->component_count, 0.0f);
            a->quantization_range = 1.0f;
        }
    }
}

// Float attributes other than NORMAL (octahedral, a per-value transform) and WEIGHTS (a fixed
// grid, see snapGroupWeights) are quantized on an explicit grid shared by the whole mesh group.
bool usesGrid(const DracoAttribute& a) {
    return a.component_type == kGltfFloat && a.semantic != "NORMAL" && !startsWith(a.semantic, "WEIGHTS_");
}

// Reads one triangle primitive into a job; returns false (with *skip set when worth a warning)
// when it cannot go into Draco.
// Draco stores integer attributes losslessly, and its entropy coder sizes its tables by the
// largest symbol: about 8 bytes for each value of twice the attribute's range (prediction
// residuals, signed). A JOINTS_0 of bytes needs 4 KB, unsigned shorts over their whole range 1 MB;
// UNSIGNED_INT ids spread over 2^32 would need 68 GB (issue 22 measured 3.9-6.8 GB in use under
// --max-memory 1G), but the input check now refuses those (glTF keeps UNSIGNED_INT for indices).
// Budgeted here, before any encoding, against --max-memory.
void checkIntegerRange(const Document& doc, const std::string& object, const std::string& semantic, const AccessorData& a,
                       const LodOptions& options) {
    if (a.component_type == kGltfFloat || a.count == 0) return;
    const size_t size = componentSize(a.component_type), n = a.bytes.size() / size;
    int64_t lo = INT64_MAX, hi = INT64_MIN;
    for (size_t i = 0; i < n; ++i) {
        const uint8_t* p = &a.bytes[i * size];
        int64_t v = 0;
        switch (a.component_type) {
            case kGltfByte: v = int8_t(p[0]); break;
            case kGltfUnsignedByte: v = p[0]; break;
            case kGltfShort: { int16_t x; memcpy(&x, p, 2); v = x; break; }
            case kGltfUnsignedShort: { uint16_t x; memcpy(&x, p, 2); v = x; break; }
            default: { uint32_t x; memcpy(&x, p, 4); v = x; break; }
        }
        lo = std::min(lo, v);
        hi = std::max(hi, v);
    }
    const uint64_t need = 8 * (2 * uint64_t(hi - lo) + 2);
    const uint64_t budget = options.max_memory ? options.max_memory : defaultMaxMemory();
    if (need > budget)
        fail(ErrorKind::Input, doc.path, object + ".attributes." + semantic,
             "integer values from " + std::to_string(lo) + " to " + std::to_string(hi) + " need about " + gigabytes(need) +
                 " for Draco's entropy coder, over the --max-memory budget of " + gigabytes(budget) + " (leave out --draco)");
}

bool prepareDracoJob(Document& doc, int64_t m, size_t p, const LodOptions& options, DracoJob& job, std::string* skip) {
    const Json& prim = doc.json["meshes"][size_t(m)]["primitives"][p];
    job.mesh = m;
    job.prim = p;
    job.object = item("meshes", m) + "." + item("primitives", int64_t(p));
    int64_t mode = primitiveMode(prim);
    if (mode < kGltfTriangles) return false;  // points and lines: not triangle primitives
    if (mode != kGltfTriangles) {
        *skip = located(doc.path, job.object, "triangle strip/fan left uncompressed (Draco takes triangle lists)");
        return false;
    }
    const Json* attrs = member(prim, "attributes");
    if (!attrs || !attrs->is_object() || !member(*attrs, "POSITION")) return false;
    if (const Json* ext = member(prim, "extensions"))
        if (member(*ext, "KHR_draco_mesh_compression")) return false;

    for (auto it = attrs->begin(); it != attrs->end(); ++it) {
        int64_t source = accessorIndex(it.value());
        const AccessorData& a = elements(doc, source);
        if (a.components < 1 || a.components > 4 || a.type.compare(0, 3, "MAT") == 0) {
            *skip = located(doc.path, job.object, "attribute " + it.key() + " of type " + a.type + " cannot go into Draco; primitive left uncompressed");
            return false;
        }
        job.vertex_count = uint32_t(a.count);  // one count for all (validateDocument)
        DracoAttribute d;
        d.semantic = it.key();
        d.component_type = a.component_type;
        d.component_count = a.components;
        d.normalized = a.normalized;
        d.data = a.bytes;
        checkIntegerRange(doc, job.object, it.key(), a, options);
        job.options.sequential |= isSparse(doc, source);
        job.had_bounds.push_back(hasBounds(doc, source));
        job.types.push_back(a.type);
        job.attributes.push_back(std::move(d));
        // The primitive's input accessors are replaced by the Draco ones (or decoded again
        // should the encode fail): the decoded copy would only add to the pass's peak. `a` is
        // not used past here.
        releaseElements(doc, source);
    }
    // POSITION first: decoders and viewers commonly expect it as the first attribute.
    for (size_t i = 1; i < job.attributes.size(); ++i)
        if (job.attributes[i].semantic == "POSITION") {
            std::swap(job.attributes[0], job.attributes[i]);
            std::swap(job.types[0], job.types[i]);
            std::swap(job.had_bounds[0], job.had_bounds[i]);
        }
    if (const Json* ind = member(prim, "indices")) {
        job.indices = indicesAsUint32(elements(doc, accessorIndex(*ind)), located(doc.path, job.object, "indices"));
        releaseElements(doc, accessorIndex(*ind));
    } else {
        job.indices.resize(job.vertex_count);
        for (uint32_t i = 0; i < job.vertex_count; ++i) job.indices[i] = i;
    }
    job.indices.resize(job.indices.size() / 3 * 3);  // every index < vertex_count (validateDocument)
    if (job.indices.empty()) return false;
    if (const Json* tg = member(prim, "targets")) job.has_targets = tg->is_array() && !tg->empty();
    // Morph targets address vertices by their place in the list: only sequential coding keeps it.
    job.options.sequential |= job.has_targets;

    // Vertices no face uses would be dropped or kept depending on the coder; compact them away
    // first so the point count is the same either way (targets are gathered alike).
    std::vector<uint32_t> remap(job.vertex_count, UINT32_MAX);
    for (uint32_t v : job.indices)
        if (remap[v] == UINT32_MAX) remap[v] = 0;
    uint32_t used = 0;
    for (uint32_t v = 0; v < job.vertex_count; ++v)
        if (remap[v] == 0) {
            remap[v] = used++;
            job.order.push_back(v);
        }
    if (used == job.vertex_count) {
        job.order.clear();
    } else {
        for (uint32_t& v : job.indices) v = remap[v];
        for (DracoAttribute& d : job.attributes) {
            size_t elem = d.data.size() / job.vertex_count;
            std::vector<uint8_t> data(size_t(used) * elem);
            for (uint32_t i = 0; i < used; ++i) memcpy(&data[i * elem], &d.data[size_t(job.order[i]) * elem], elem);
            d.data = std::move(data);
        }
        job.vertex_count = used;
    }

    job.options.position_bits = options.draco_position_bits;
    job.options.normal_bits = options.draco_normal_bits;
    job.options.texcoord_bits = options.draco_texcoord_bits;
    job.options.color_bits = options.draco_color_bits;
    job.options.generic_bits = options.draco_generic_bits;
    job.options.speed = options.draco_speed;
    return true;
}

// One grid per (semantic, component count) over every job of a group: origin = the minimum per
// component, range = the largest extent (Draco's grid is a cube of that side).
void setGroupGrids(std::vector<DracoJob*>& group) {
    struct Box {
        std::vector<float> lo, hi;
    };
    std::map<std::pair<std::string, uint32_t>, Box> boxes;
    for (DracoJob* job : group)
        for (const DracoAttribute& a : job->attributes) {
            if (!usesGrid(a)) continue;
            Box& b = boxes[{a.semantic, a.component_count}];
            if (b.lo.empty()) {
                b.lo.assign(a.component_count, std::numeric_limits<float>::max());
                b.hi.assign(a.component_count, -std::numeric_limits<float>::max());
            }
            const float* v = reinterpret_cast<const float*>(a.data.data());
            size_t n = a.data.size() / 4 / a.component_count;
            for (size_t i = 0; i < n; ++i)
                for (uint32_t c = 0; c < a.component_count; ++c) {
                    float x = v[i * a.component_count + c];
                    if (!std::isfinite(x)) continue;
                    b.lo[c] = std::min(b.lo[c], x);
                    b.hi[c] = std::max(b.hi[c], x);
                }
        }
    for (DracoJob* job : group)
        for (DracoAttribute& a : job->attributes) {
            if (!usesGrid(a)) continue;
            const Box& b = boxes[{a.semantic, a.component_count}];
            float range = 0.0f;
            for (uint32_t c = 0; c < a.component_count; ++c) range = std::max(range, b.hi[c] - b.lo[c]);
            if (!(range > 0.0f) || !std::isfinite(range)) continue;  // constant or empty: Draco's own grid
            a.quantization_origin = b.lo;
            a.quantization_range = range;
        }
}

// The accessors of one encoded primitive, and its JSON.
void applyDracoJob(Document& doc, DracoJob& job, bool fallback) {
    Json& json = doc.json;
    Json& prim = json["meshes"][size_t(job.mesh)]["primitives"][job.prim];
    const DracoEncoded& enc = job.result;
    Json ext_attributes = Json::object();
    for (size_t i = 0; i < job.attributes.size(); ++i) {
        const DracoAttribute& d = enc.decoded.attributes[i];
        AccessorData a = fromDraco(d, enc.point_count, job.types[i]);
        prim["attributes"][d.semantic] =
            addAccessor(doc, std::move(a), fallback ? kGltfArrayBuffer : kNoView, d.semantic == "POSITION" || job.had_bounds[i]);
        ext_attributes[d.semantic] = enc.unique_ids[i];
    }
    // Keep the primitive's attribute order (POSITION was moved first for the encoder only).
    Json ordered = Json::object();
    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) ordered[it.key()] = ext_attributes[it.key()];
    prim["indices"] = addIndices(doc, enc.decoded.indices, enc.point_count, fallback ? kGltfElementArrayBuffer : kNoView);
    // Compacted vertices: the targets are gathered the same way (bytes copied).
    if (!job.order.empty() && prim.contains("targets")) {
        for (Json& target : prim["targets"])
            for (auto it = target.begin(); it != target.end(); ++it) {
                int64_t source = accessorIndex(it.value());
                it.value() = addAttribute(doc, gatherElements(elements(doc, source), job.order), it.key() == "POSITION" || hasBounds(doc, source));
            }
    }
    Json ext = Json::object();
    ext["bufferView"] = addView(doc, std::move(job.result.bytes));
    ext["attributes"] = std::move(ordered);
    prim["extensions"]["KHR_draco_mesh_compression"] = std::move(ext);
}

}  // namespace

void dracoPass(Document& doc, const std::vector<MeshGroup>& groups, const LodOptions& options, std::vector<std::string>& warnings,
               CompressStats& stats) {
    Json& json = doc.json;
    if (!json.contains("meshes") || !json["meshes"].is_array()) return;
    std::vector<MeshGroup> all = allGroups(json, groups);

    std::vector<DracoJob> jobs;
    std::vector<size_t> job_group;
    for (size_t g = 0; g < all.size(); ++g)
        for (int64_t m : all[g]) {
            const Json& prims = json["meshes"][size_t(m)]["primitives"];
            for (size_t p = 0; p < prims.size(); ++p) {
                checkCancel(options.cancel, doc.path);
                DracoJob job;
                std::string skip;
                if (prepareDracoJob(doc, m, p, options, job, &skip)) {
                    jobs.push_back(std::move(job));
                    job_group.push_back(g);
                } else if (!skip.empty()) {
                    warnings.push_back(skip);
                    ++stats.uncompressed_primitives;
                }
            }
        }
    for (size_t g = 0; g < all.size(); ++g) {
        std::vector<DracoJob*> members;
        for (size_t j = 0; j < jobs.size(); ++j)
            if (job_group[j] == g) members.push_back(&jobs[j]);
        setGroupGrids(members);
        snapGroupWeights(members, options.draco_generic_bits);
    }

    // Big primitives first, so that the last thread does not start the biggest one alone.
    std::vector<size_t> by_size(jobs.size());
    for (size_t j = 0; j < jobs.size(); ++j) by_size[j] = j;
    std::stable_sort(by_size.begin(), by_size.end(), [&](size_t a, size_t b) { return jobs[a].indices.size() > jobs[b].indices.size(); });
    // Draco's encoder takes several times a primitive's own size while it runs (corner table,
    // attribute mappings, the decoded copy). Encodes overlap only while their sizes together
    // stay within half of all the primitives' (or the biggest one alone): a scene of many
    // meshes still uses every thread, while LOD0 of one big mesh runs on its own and its
    // levels together after it. With two threads this took the 5M-triangle grid's peak from
    // 1160 to ~930 MB (bench/RESULTS.md, Scale).
    std::vector<uint64_t> cost(jobs.size());
    uint64_t total = 0;
    for (size_t k = 0; k < jobs.size(); ++k) {
        const DracoJob& job = jobs[by_size[k]];
        cost[k] = job.indices.size() * 4;
        for (const DracoAttribute& a : job.attributes) cost[k] += a.data.size();
        total += cost[k];
    }
    parallelForWithin(jobs.size(), options.jobs, cost, std::max<uint64_t>(total / 2, cost.empty() ? 0 : cost[0]), [&](size_t k) {
        DracoJob& job = jobs[by_size[k]];
        // Cancelled: the primitives not started are skipped. One that has started runs to its
        // end, as Draco's encoder cannot be interrupted; the run then stops below.
        if (cancelled(options.cancel)) return;
        try {
            job.result = encodeDracoMesh(job.vertex_count, job.attributes, job.indices, job.options);
        } catch (const std::exception& e) {
            job.error = e.what();
        }
        // The encoder's input copy is not needed past here; freeing it bounds the pass's peak
        // at the jobs in flight plus the results, not every primitive's data twice.
        for (DracoAttribute& a : job.attributes) std::vector<uint8_t>().swap(a.data);
        std::vector<uint32_t>().swap(job.indices);
    });
    checkCancel(options.cancel, doc.path);

    // Results in document order, so the file does not depend on the thread count.
    for (DracoJob& job : jobs) {
        if (!job.error.empty()) {
            warnings.push_back(located(doc.path, job.object, job.error + "; primitive left uncompressed"));
            ++stats.uncompressed_primitives;
            continue;
        }
        if (job.has_targets && !job.result.order_preserved) {
            warnings.push_back(located(doc.path, job.object, "Draco did not keep the vertex order its morph targets need; primitive left uncompressed"));
            ++stats.uncompressed_primitives;
            continue;
        }
        applyDracoJob(doc, job, options.draco_fallback);
        job.result = DracoEncoded();
        ++stats.draco_primitives;
    }
    if (stats.draco_primitives) {
        addExtensionName(json, "extensionsUsed", "KHR_draco_mesh_compression");
        if (!options.draco_fallback) addExtensionName(json, "extensionsRequired", "KHR_draco_mesh_compression");
    }
}

}  // namespace gltflod
