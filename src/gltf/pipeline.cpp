// The pipeline: read the document, simplify every mesh a node uses (in parallel), add the LOD
// meshes and MSFT_lod nodes, compress when asked, write. Meshes are processed in parallel;
// everything that decides bytes of the output happens afterwards, in mesh index order, so the
// file is the same for any number of threads.
#include "compress.h"
#include "config.h"
#include "document.h"
#include "lod.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>

namespace gltflod {
namespace {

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
        uint32_t elem = elementSize(int(accessors[i].value("componentType", 0)), type && type->is_string() ? type->get<std::string>() : "");
        bool tight = stride && stride->is_number_integer() && stride->get<int64_t>() == int64_t(elem);
        ok[v] = int8_t(ok[v] != 0 && no_stride[i] && tight);
    }
    for (size_t v = 0; v < views.size(); ++v)
        if (ok[v] == 1) views[v].erase("byteStride");
}

// More levels than this are never useful (2^-32 of a mesh), and --levels 4294967295 would run for
// ever.
constexpr uint32_t kMaxLevels = 32;

// Working memory per vertex simplified, for the --max-memory check, with a margin (bench/RESULTS.md,
// "Scale": peak RSS 215 B per input vertex plain and 477 B with --draco on the 5M-triangle grid).
constexpr uint64_t kBytesPerVertex = 320, kBytesPerVertexDraco = 700;

// The settings of one mesh's chain (the run's, or a mesh's after its rules and hints).
void checkLevelOptions(const LodOptions& o) {
    auto usage = [](const std::string& what) { throw Error(ErrorKind::Usage, what); };
    if (!o.ratios.empty() && !o.triangles.empty()) usage("--ratios and --triangles cannot be combined");
    if (o.ratios.empty() && o.triangles.empty() && (o.levels < 1 || o.levels > kMaxLevels))
        usage("--levels must be between 1 and " + std::to_string(kMaxLevels));
    if (o.ratios.empty() && o.triangles.empty() && !(o.ratio > 0 && o.ratio < 1))
        usage("--ratio must be between 0 and 1 (exclusive)");
    if (o.ratios.size() > kMaxLevels || o.triangles.size() > kMaxLevels)
        usage("at most " + std::to_string(kMaxLevels) + " --ratios or --triangles values");
    for (float r : o.ratios)
        if (!(r > 0 && r < 1)) usage("every --ratios value must be between 0 and 1 (exclusive)");
    for (uint32_t t : o.triangles)
        if (t == 0) usage("every --triangles value must be at least 1");
    if (!(o.max_error >= 0)) usage("--max-error must not be negative");
    if (!(o.max_error_ratio == 0 || o.max_error_ratio >= 1)) usage("--max-error-ratio must be 0 (off) or at least 1");
    if (!(o.simplify.lambda >= 0)) usage("--lambda must not be negative");
    if (!(o.simplify.foldover_angle_deg > 0 && o.simplify.foldover_angle_deg <= 180))
        usage("--foldover-angle must be in (0, 180] degrees");
}

// `levels`: the run's level settings are used (not every mesh skipped by levels 0).
void checkOptions(const LodOptions& o, bool levels, uint64_t max_memory, std::vector<std::string>* warnings) {
    auto usage = [](const std::string& what) { throw Error(ErrorKind::Usage, what); };
    if (o.input.empty()) usage("no input file");
    if (levels) checkLevelOptions(o);
    if (!(o.pixel_error > 0)) usage("--pixel-error must be above 0");
    if (o.viewport_height < 1) usage("--viewport-height must be at least 1");
    if (o.draco && o.meshopt) usage("--draco and --meshopt cannot be combined");
    if (o.draco && o.quantize) usage("--quantize does not go with --draco (Draco quantizes on its own; see --draco-position-bits)");
    if (o.draco_fallback && !o.draco) usage("--draco-fallback needs --draco");
    if (!o.images.empty() && o.images != "embed" && o.images != "copy" && o.images != "keep")
        usage("--images must be embed, copy or keep, not " + o.images);
    for (auto [bits, name] : {std::pair<int, const char*>{o.draco_position_bits, "--draco-position-bits"},
                              {o.draco_normal_bits, "--draco-normal-bits"}, {o.draco_texcoord_bits, "--draco-texcoord-bits"},
                              {o.draco_color_bits, "--draco-color-bits"}, {o.draco_generic_bits, "--draco-generic-bits"}})
        if (bits < 1 || bits > 30) usage(std::string(name) + " must be between 1 and 30");
    if (o.draco_speed < 0 || o.draco_speed > 10) usage("--draco-speed must be between 0 and 10");
    if (o.draco) {
        // Draco's entropy coder holds tables of 2^bits entries of 8 bytes (measured on an 81-vertex
        // grid: peak RSS 6 MB at 14 position bits, 37 MB at 22, 135 MB at 24; issue 10: 2.1 GB at 28).
        for (auto [bits, name] : {std::pair<int, const char*>{o.draco_position_bits, "--draco-position-bits"},
                                  {o.draco_normal_bits, "--draco-normal-bits"}, {o.draco_texcoord_bits, "--draco-texcoord-bits"},
                                  {o.draco_color_bits, "--draco-color-bits"}, {o.draco_generic_bits, "--draco-generic-bits"}}) {
            uint64_t need = uint64_t(8) << bits;
            if (need > max_memory)
                usage(std::string(name) + " " + std::to_string(bits) + " needs about " + gigabytes(need) +
                      " for Draco's entropy coder, over the --max-memory budget of " + gigabytes(max_memory));
            if (bits > 20 && warnings)
                warnings->push_back(std::string(name) + " " + std::to_string(bits) + " is above 20: Draco's coder tables take " +
                                    gigabytes(need) + ", for precision few decoders keep");
        }
    }
    if (!o.emit.empty() && o.emit != "msft_lod" && o.emit != "nodes" && o.emit != "files")
        usage("--emit must be msft_lod, nodes or files, not " + o.emit);
    if (!o.existing_lods.empty() && o.existing_lods != "keep" && o.existing_lods != "rebuild" && o.existing_lods != "merge")
        usage("--existing-lods must be keep, rebuild or merge, not " + o.existing_lods);
    if (!o.output.empty() && !endsWith(o.output, ".glb") && !endsWith(o.output, ".gltf"))
        usage("the output file must end in .glb or .gltf: " + o.output);
}

// ---- The report's fields for CI (docs/report.schema.json); each a function of its own ----

// Bytes of every file of the input that exists: the .gltf or .glb, its buffers and images.
uint64_t inputBytes(const std::vector<std::string>& files) {
    uint64_t total = 0;
    for (const std::string& f : files) {
        std::error_code ec;
        uint64_t size = std::filesystem::file_size(f, ec);
        if (!ec) total += size;
    }
    return total;
}

// The levels' errors in the unit of --max-error (the scene's diagonal), with the mesh-unit value
// beside. cap_scale turns scene-relative into mesh-relative (capScales), as the cap itself does.
void reportErrorsInSceneUnits(MeshResult& r, float cap_scale) {
    for (BuiltLevel& b : r.levels) {
        b.report.error_mesh_units = b.error;
        b.report.error = b.report.error / cap_scale;
    }
}

const char* stopName(SimplifyStop stop) {
    switch (stop) {
        case SimplifyStop::kSeams: return "seams";
        case SimplifyStop::kTopology: return "topology";
        case SimplifyStop::kErrorCap: return "error_cap";
        case SimplifyStop::kCancelled: return "cancelled";  // not reported: the run throws
        case SimplifyStop::kOverlap: return "overlap";
        case SimplifyStop::kReached: break;
    }
    return "not_reached";
}

// A level more than 10 % above its target is flagged with why the greedy run stopped there (or
// the cliff rule held it: "error_ratio").
void flagShortLevels(MeshResult& r) {
    for (BuiltLevel& b : r.levels)
        if (uint64_t(b.report.triangles) * 10 > uint64_t(b.report.target) * 11) {
            b.report.short_level = true;
            b.report.short_reason = b.report.ratio_capped ? "error_ratio" : stopName(r.stop);
        }
}

// schema_version and generator, first in every report object (a batch's failed entries too).
void addReportHeader(Json& j) {
    j["schema_version"] = kReportSchemaVersion;
    j["generator"] = std::string("gltf-lod ") + kVersion;
}

// The per-level fields the schema adds beside the original ones.
void addLevelFields(Json& jl, const LodLevelReport& l) {
    jl["error_mesh_units"] = l.error_mesh_units;
    jl["short"] = l.short_level;
    if (l.short_level) jl["short_reason"] = l.short_reason;
}

// The meshes of the input's MSFT_lod chains: the mesh of every node with MSFT_lod and of every
// node its ids name. They are kept as they are (never simplified again, also where another node
// shows them), with one warning naming the chains; a run over gltf-lod's own output so writes the
// same chains.
// merged: the chains --existing-lods merge just made (said by its own line, not here); their meshes
// are authored also where no MSFT_lod names them (--emit nodes' layout).
std::vector<uint8_t> authoredChainMeshes(const Document& doc, size_t mesh_count, const MergedChains& merged,
                                         std::vector<std::string>* warnings) {
    std::vector<uint8_t> authored(mesh_count, 0);
    for (const std::vector<int64_t>& chain : merged.meshes)
        for (int64_t m : chain)
            if (m >= 0 && size_t(m) < mesh_count) authored[size_t(m)] = 1;
    const Json* nodes = member(doc.json, "nodes");
    if (!nodes) return authored;
    std::vector<std::string> names;
    auto mark = [&](const Json& node) {
        const Json* mesh = member(node, "mesh");
        if (mesh && mesh->is_number_integer() && mesh->get<int64_t>() >= 0 && size_t(mesh->get<int64_t>()) < mesh_count)
            authored[mesh->get<size_t>()] = 1;
    };
    for (size_t i = 0; i < nodes->size(); ++i) {
        const Json* ext = member((*nodes)[i], "extensions");
        const Json* lod = ext ? member(*ext, "MSFT_lod") : nullptr;
        if (!lod) continue;
        mark((*nodes)[i]);
        if (const Json* ids = member(*lod, "ids"))  // in range (validateDocument)
            for (const Json& id : *ids) mark((*nodes)[id.get<size_t>()]);
        if (std::find(merged.lod0_nodes.begin(), merged.lod0_nodes.end(), i) == merged.lod0_nodes.end())
            names.push_back(item("nodes", int64_t(i)));
    }
    if (!names.empty()) {
        std::string list;
        for (size_t k = 0; k < names.size() && k < 8; ++k) list += (k ? ", " : "") + names[k];
        if (names.size() > 8) list += ", ...";
        warnings->push_back(doc.path + ": " + std::to_string(names.size()) + " node" + (names.size() == 1 ? "" : "s") +
                            " already ha" + (names.size() == 1 ? "s" : "ve") + " an MSFT_lod chain (" + list +
                            "): kept as authored, " + (names.size() == 1 ? "its" : "their") + " level meshes not simplified again");
    }
    return authored;
}

// The input's MSFT_lod chains as compression groups: the mesh of every node with MSFT_lod and the
// meshes of the nodes its ids name share one quantization grid, as a chain made in this run does
// (a second run over gltf-lod's own output, recompressing it, so switches levels without a jump).
// Chains that share a mesh are one group; groups are disjoint, ordered by their first mesh.
// `extra`: chains no MSFT_lod names (--existing-lods merge in --emit nodes' layout), grouped alike.
std::vector<MeshGroup> authoredChainGroups(const Json& json, size_t mesh_count, const std::vector<std::vector<int64_t>>& extra) {
    std::vector<MeshGroup> groups;
    const Json* nodes = member(json, "nodes");
    if (!nodes) return groups;
    std::vector<size_t> parent(mesh_count);
    for (size_t m = 0; m < mesh_count; ++m) parent[m] = m;
    auto find = [&](size_t m) {
        while (parent[m] != m) m = parent[m] = parent[parent[m]];
        return m;
    };
    std::vector<uint8_t> chained(mesh_count, 0);
    auto meshOf = [&](const Json& node) {
        const Json* mesh = member(node, "mesh");
        return mesh && mesh->is_number_integer() && mesh->get<int64_t>() >= 0 && size_t(mesh->get<int64_t>()) < mesh_count
                   ? mesh->get<int64_t>()
                   : int64_t(-1);
    };
    auto join = [&](const std::vector<int64_t>& chain) {
        int64_t first = -1;
        for (int64_t m : chain) {
            if (m < 0 || size_t(m) >= mesh_count) continue;
            chained[size_t(m)] = 1;
            if (first < 0) first = m;
            else parent[find(size_t(m))] = find(size_t(first));
        }
    };
    for (const Json& node : *nodes) {
        const Json* ext = member(node, "extensions");
        const Json* lod = ext ? member(*ext, "MSFT_lod") : nullptr;
        if (!lod) continue;
        std::vector<int64_t> chain = {meshOf(node)};
        if (const Json* ids = member(*lod, "ids"))  // in range (validateDocument)
            for (const Json& id : *ids) chain.push_back(meshOf((*nodes)[id.get<size_t>()]));
        join(chain);
    }
    for (const std::vector<int64_t>& chain : extra) join(chain);
    std::map<size_t, size_t> slot;  // a component's root: its group
    for (size_t m = 0; m < mesh_count; ++m) {
        if (!chained[m]) continue;
        size_t r = find(m);
        auto [it, fresh] = slot.emplace(r, groups.size());
        if (fresh) groups.emplace_back();
        groups[it->second].push_back(int64_t(m));
    }
    return groups;
}

// --emit files: per node, the meshes its levels 1..n show (levelFile; empty: the node is the same in
// every file): a made chain's LOD meshes on the node that showed the mesh, and a merged chain's
// authored levels on its _LOD0 node.
std::vector<std::vector<int64_t>> nodeLevels(const std::vector<int64_t>& node_mesh, const std::vector<std::vector<int64_t>>& lod_meshes,
                                             const MergedChains& merged) {
    std::vector<std::vector<int64_t>> out(node_mesh.size());
    for (size_t i = 0; i < node_mesh.size(); ++i)
        if (node_mesh[i] >= 0) out[i] = lod_meshes[size_t(node_mesh[i])];
    for (size_t c = 0; c < merged.lod0_nodes.size(); ++c)
        out[merged.lod0_nodes[c]].assign(merged.meshes[c].begin() + 1, merged.meshes[c].end());
    return out;
}

// --emit files: <out>_LOD1 .. <out>_LODn first, then the output itself (LOD0) with `extra` and the
// copied images (the level files copy none: the same images, WriteOptions::copy_images); when one
// fails or the run is cancelled (`cancel`, read before each file), every file already in place is
// removed (the level files, their .bin, the shared .bin: WriteOptions::placed), and only those.
// `planned` (levelFileCount) files at least. Returns the output's size.
// A .gltf output's files refer to one shared buffer file (sharedBufferPath) for the bytes that
// two or more of them use: found by a first pass over the files (only the ranges each would pack
// are kept, not their bytes), written before them, removed with them.
uint64_t writeLevelFiles(const Document& doc, const std::vector<std::vector<int64_t>>& node_levels, const std::vector<uint8_t>& unshown,
                         LodReport& report, const std::vector<ExtraOutput>& extra, const WriteOptions& write_options,
                         const std::atomic<bool>* cancel, size_t planned) {
    size_t levels = planned;  // levelFileCount: what --print-outputs names, also where chains end sooner
    for (const std::vector<int64_t>& l : node_levels) levels = std::max(levels, l.size());
    const bool share = levels > 0 && endsWith(report.output, ".gltf");
    SharedBuffer shared;
    WriteOptions file_options = write_options;
    if (share) {
        std::vector<std::vector<SourceRange>> ranges(levels + 1);
        for (size_t k = 0; k <= levels; ++k) ranges[k] = levelFile(doc.json, doc.buffers, node_levels, k, unshown).packed;
        shared = sharedBuffer(ranges, doc.buffers);
        file_options.shared_bin = sharedBufferPath(report.output, doc.json);
    }
    const SharedBuffer* use_shared = share ? &shared : nullptr;
    std::vector<std::string> placed;  // in memory a failed run hands over nothing: none
    file_options.placed = &placed;
    auto write = [&](size_t k, const std::string& path, std::vector<std::string>* warnings, const std::vector<ExtraOutput>& x) {
        LevelFile f = levelFile(doc.json, doc.buffers, node_levels, k, unshown, use_shared);
        WriteOptions o = file_options;
        o.shared_buffer = f.shared_buffer;
        o.copy_images = k == 0;
        return writeDocument(doc, f.json, f.buffers, path, warnings, x, o);
    };
    try {
        if (share) {
            // Written even when nothing is shared: --print-outputs names it from the input alone.
            checkCancel(cancel, doc.path);
            writeBufferFile(doc, file_options.shared_bin, shared.data, file_options);
        }
        for (size_t k = 1; k <= levels; ++k) {
            checkCancel(cancel, doc.path);
            std::string path = levelFilePath(report.output, k);
            std::vector<std::string> warnings;  // the same image warnings as LOD0's: said once, below
            write(k, path, &warnings, {});
        }
        checkCancel(cancel, doc.path);
        return write(0, report.output, &report.warnings, extra);
    } catch (...) {
        for (const std::string& path : placed) {
            std::error_code ec;
            std::filesystem::remove(path, ec);
        }
        throw;
    }
}

}  // namespace

size_t levelFileCount(const ResolvedConfig& config, const std::string& path, const Json& json) {
    const LodOptions& o = config.base.options;
    const Json* meshes = member(json, "meshes");
    const Json* nodes = member(json, "nodes");
    if (o.emit != "files" || !meshes || !meshes->is_array() || !nodes || !nodes->is_array()) return 0;
    for (const Json* list : {meshes, nodes})
        for (const Json& object : *list)
            if (!object.is_object()) return 0;  // the run fails on it (validateDocument)
    const size_t mesh_count = meshes->size(), node_count = nodes->size();
    auto inRange = [](const Json* v, size_t count) {
        return v && v->is_number_integer() && v->get<int64_t>() >= 0 && uint64_t(v->get<int64_t>()) < count;
    };
    auto meshOf = [&](size_t n) { const Json* m = member((*nodes)[n], "mesh"); return inRange(m, mesh_count) ? m->get<int64_t>() : -1; };
    // Authored MSFT_lod chains: keep leaves their meshes alone; rebuild drops the level nodes and
    // simplifies LOD0 again (authoredChainMeshes, dropAuthoredChains).
    const bool keep = o.existing_lods != "rebuild";
    std::vector<uint8_t> authored(mesh_count, 0), level_node(node_count, 0);
    for (size_t n = 0; n < node_count; ++n) {
        const Json* ext = member((*nodes)[n], "extensions");
        const Json* lod = ext ? member(*ext, "MSFT_lod") : nullptr;
        if (!lod) continue;
        if (keep && meshOf(n) >= 0) authored[size_t(meshOf(n))] = 1;
        if (const Json* ids = member(*lod, "ids"); ids && ids->is_array())
            for (const Json& id : *ids)
                if (inRange(&id, node_count)) {
                    level_node[id.get<size_t>()] = 1;
                    if (keep && meshOf(id.get<size_t>()) >= 0) authored[size_t(meshOf(id.get<size_t>()))] = 1;
                }
    }
    Document doc;  // what meshSettings reads: the JSON and the path
    doc.path = path;
    doc.json = json;
    size_t most = 0;
    // --existing-lods merge: the groups the run merges, decided from the JSON alone (namedLodGroups)
    // on the document as the run sees it (repaired: scene roots, empty children), are chains of
    // their own: their levels counted, their meshes authored.
    if (o.existing_lods == "merge") {
        try {
            repairDocument(doc);
            for (const NamedLodGroup& g : namedLodGroups(doc.json, o.emit).groups) {
                if (!g.refused.empty()) continue;
                most = std::max(most, g.nodes.size() - 1);
                for (size_t n : g.nodes)
                    if (meshOf(n) >= 0) authored[size_t(meshOf(n))] = 1;
            }
        } catch (const std::exception&) {
            // JSON the run refuses (validateDocument): the count does not matter.
        }
    }
    std::vector<uint8_t> seen(mesh_count, 0);
    for (size_t n = 0; n < node_count; ++n) {
        int64_t m = meshOf(n);
        if (m < 0 || level_node[n] || authored[size_t(m)] || seen[size_t(m)]) continue;
        seen[size_t(m)] = 1;  // its first node: the one whose name and hints apply
        Settings s = config.base;
        try {
            s = meshSettings(config, doc, size_t(m), int64_t(n));
        } catch (const std::exception&) {
            // A bad hint fails the run (or, in JSON not yet validated, the reading); the count only
            // has to be the same for the run and --print-outputs.
        }
        if (s.skip) continue;
        const LodOptions& mo = s.options;
        most = std::max<size_t>(most, !mo.triangles.empty() ? mo.triangles.size() : !mo.ratios.empty() ? mo.ratios.size() : mo.levels);
    }
    return std::min<size_t>(most, kMaxLevels);
}

Json reportHeader() {
    Json j = Json::object();
    addReportHeader(j);
    return j;
}

std::string defaultOutputPath(const std::string& input) {
    if (endsWith(input, ".glb")) return input.substr(0, input.size() - 4) + ".lod.glb";
    if (endsWith(input, ".gltf")) return input.substr(0, input.size() - 5) + ".lod.gltf";
    return input + ".lod.glb";
}

namespace {

// process() and processMemory(): with `memory`, the input comes from it and every file written
// goes into *written instead of the filesystem.
LodReport runPipeline(const LodOptions& requested, const MemoryInput* memory, std::vector<MemoryFile>* written) {
    Clock::time_point start = Clock::now();
    const ResolvedConfig config = resolveConfig(requested);
    const LodOptions& options = config.base.options;  // defaults < config defaults < requested
    LodReport report;
    uint64_t max_memory = options.max_memory ? options.max_memory : defaultMaxMemory();
    checkOptions(options, !config.base.skip, max_memory, &report.warnings);
    report.input = options.input;
    report.output = options.output.empty() ? defaultOutputPath(options.input) : options.output;
    checkCancel(options.cancel, report.input);
    if (memory && !options.report.empty())
        throw Error(ErrorKind::Usage, "processMemory writes no file: options.report must be empty (reportJson gives the report)");
    std::error_code ec;
    if (!memory && std::filesystem::equivalent(report.input, report.output, ec))
        fail(ErrorKind::Usage, report.output, "", "the output path is the input file");

    if (!options.report.empty()) {
        if (std::filesystem::equivalent(report.input, options.report, ec))
            fail(ErrorKind::Usage, options.report, "", "the report path is the input file");
    }

    ReadLimits limits;
    limits.max_memory = max_memory;
    limits.bytes_per_vertex = options.draco ? kBytesPerVertexDraco : kBytesPerVertex;
    limits.allow_external_uris = options.allow_external_uris;
    Document doc = readDocument(options.input, limits, memory);
    report.dependencies = documentDependencies(doc.path, doc.json);
    if (!config.path.empty() && std::find(report.dependencies.begin(), report.dependencies.end(), config.path) == report.dependencies.end())
        report.dependencies.push_back(config.path);
    if (options.check_dependency_paths)
        for (const std::string& d : report.dependencies) makeEscape(d);
    report.input_bytes = memory ? doc.memory_bytes : inputBytes(documentDependencies(doc.path, doc.json));
    Json& json = doc.json;
    // The input's meshes no node shows: a level file keeps them as the default output does.
    std::vector<uint8_t> unshown(json.contains("meshes") ? json["meshes"].size() : 0, 1);
    if (json.contains("nodes"))
        for (const Json& node : json["nodes"])
            if (node.value("mesh", int64_t(-1)) >= 0) unshown[node["mesh"].get<size_t>()] = 0;
    // --emit files: how many level files, from the JSON as read, as --print-outputs counts them.
    const size_t level_files = levelFileCount(config, doc.path, json);
    // --existing-lods rebuild: the old chains go before anything looks at the nodes.
    size_t rebuilt = options.existing_lods == "rebuild" ? dropAuthoredChains(json) : 0;
    if (rebuilt)
        report.warnings.push_back(doc.path + ": " + std::to_string(rebuilt) + " MSFT_lod chain" + (rebuilt == 1 ? "" : "s") +
                                  " dropped, the levels built again from LOD0 (--existing-lods rebuild)");
    // --existing-lods merge: <name>_LODn siblings become chains, which the rest keeps as authored.
    MergedChains merged;
    if (options.existing_lods == "merge") merged = mergeNamedLods(doc, options, report.warnings);
    const Json* meshes = member(json, "meshes");
    const Json* nodes = member(json, "nodes");
    size_t mesh_count = meshes ? meshes->size() : 0;
    if (!merged.reports.empty()) {
        // The merged levels' errors in the scene's unit, as the made levels' (reportErrorsInSceneUnits),
        // from the scene as it is now shown (the level nodes out of it; with --emit nodes in it,
        // hidden, at LOD0's transform).
        std::vector<float> scales = capScales(doc, mesh_count);
        for (MeshLodReport& r : merged.reports)
            for (LodLevelReport& l : r.levels) l.error /= scales[r.mesh];
    }
    size_t node_count = nodes ? nodes->size() : 0;

    // Which meshes nodes use; each is simplified once however many nodes share it.
    std::vector<int64_t> node_mesh(node_count, -1);
    std::vector<uint8_t> used(mesh_count, 0);
    std::vector<int64_t> first_node(mesh_count, -1);
    // Authored chains (--existing-lods keep): their nodes and meshes are left as they are.
    std::vector<uint8_t> authored = authoredChainMeshes(doc, mesh_count, merged, &report.warnings);
    std::vector<MeshGroup> authored_groups = authoredChainGroups(json, mesh_count, merged.meshes);  // before this run's chains
    for (size_t i = 0; i < node_count; ++i) {
        const Json& node = (*nodes)[i];
        int64_t m = node.value("mesh", int64_t(-1));  // in range (validateDocument)
        if (m < 0 || authored[size_t(m)]) continue;
        node_mesh[i] = m;
        used[size_t(m)] = 1;
        if (first_node[size_t(m)] < 0) first_node[size_t(m)] = int64_t(i);
    }
    // Each mesh's settings: the run's, its config rules, its hints. Skipped meshes keep no chain.
    std::vector<Settings> settings(mesh_count);
    std::vector<MeshLodReport> skipped;
    std::vector<size_t> work;
    for (size_t m = 0; m < mesh_count; ++m) {
        if (!used[m]) continue;
        settings[m] = meshSettings(config, doc, m, first_node[m]);
        if (settings[m].skip) {
            MeshLodReport r;
            r.mesh = uint32_t(m);
            const Json* name = member((*meshes)[m], "name");
            r.name = name && name->is_string() ? name->get<std::string>() : "mesh" + std::to_string(m);
            r.skipped = true;
            r.settings = reportedSettings(settings[m]);
            skipped.push_back(std::move(r));
            continue;
        }
        try {
            checkLevelOptions(settings[m].options);
        } catch (const Error& e) {
            fail(ErrorKind::Usage, doc.path, item("meshes", int64_t(m)), std::string(e.what()) + " (after the config rules and hints)");
        }
        work.push_back(m);
    }
    for (std::string& w : unmatchedRuleWarnings(config, doc, first_node)) report.warnings.push_back(std::move(w));

    // Meshes in parallel; results land in per-mesh slots and errors are rethrown in mesh order.
    // Each mesh's scale to the scene's diagonal: its error cap, and the report's error unit.
    std::vector<float> cap_scales = work.empty() ? std::vector<float>(mesh_count, 1.0f) : capScales(doc, mesh_count);
    std::vector<MeshResult> results(mesh_count);
    std::vector<std::exception_ptr> errors(mesh_count);
    std::mutex progress_mutex;
    size_t done = 0;
    // The threads are shared out: up to `jobs` meshes at once, and each mesh's simplifier gets
    // the threads left over (a scene of one big mesh gives it all of them; see
    // SimplifyOptions::threads). The output does not depend on either.
    unsigned jobs = threadCount(options.jobs);
    unsigned mesh_workers = unsigned(std::max<size_t>(1, std::min<size_t>(jobs, work.size())));
    unsigned mesh_threads = std::max(1u, jobs / mesh_workers);
    parallelFor(work.size(), mesh_workers, [&](size_t w) {
        if (cancelled(options.cancel)) return;  // the meshes left are not started
        size_t m = work[w];
        try {
            LodOptions mesh_options = settings[m].options;
            mesh_options.jobs = mesh_threads;
            results[m] = processMesh(doc, m, mesh_options, cap_scales[m]);
        } catch (...) {
            errors[m] = std::current_exception();
        }
        std::lock_guard<std::mutex> lock(progress_mutex);
        ++done;
        if (options.progress) options.progress(done, work.size());
    });
    checkCancel(options.cancel, doc.path);  // before the meshes' errors: a cancelled mesh stops with one
    for (size_t m : work)
        if (errors[m]) std::rethrow_exception(errors[m]);
    for (size_t m : work) {
        reportErrorsInSceneUnits(results[m], cap_scales[m]);
        flagShortLevels(results[m]);
    }

    // Append LOD meshes in mesh order; their streams stay in memory (doc.new_accessors) until
    // the output is emitted.
    for (const char* key : {"accessors", "bufferViews", "meshes", "nodes"})
        if (!json.contains(key)) json[key] = Json::array();
    std::vector<std::vector<int64_t>> lod_meshes = appendLodMeshes(doc, results, work, options.share_vertices, report.warnings);
    // --emit files: no chain in the document; each level's file is cut from it after emission.
    const bool files = options.emit == "files";
    attachLodNodes(json, files ? std::vector<int64_t>(node_count, -1) : node_mesh, lod_meshes, results,
                   double(options.pixel_error) / double(options.viewport_height), options.emit == "nodes");
    json["asset"]["generator"] = std::string("gltf-lod ") + kVersion;
    for (const char* key : {"accessors", "bufferViews", "meshes", "nodes"}) {
        bool pending = std::string(key) == "accessors" || std::string(key) == "bufferViews" ? !doc.new_accessors.empty() : false;
        if (json[key].empty() && !pending) json.erase(key);
    }

    dropRedundantStrides(json);
    report.warnings.insert(report.warnings.begin(), doc.warnings.begin(), doc.warnings.end());
    if (!options.draco && !options.meshopt && !options.quantize) {
        emitAppended(doc);
    } else {
        // A mesh and its levels share one quantization grid: no jumps when the level switches.
        std::vector<MeshGroup> groups;
        for (size_t m : work) {
            if (lod_meshes[m].empty()) continue;
            groups.push_back({int64_t(m)});
            groups.back().insert(groups.back().end(), lod_meshes[m].begin(), lod_meshes[m].end());
        }
        // The authored chains' meshes are in no work mesh's group (authoredChainMeshes).
        for (MeshGroup& g : authored_groups)
            if (g.size() > 1) groups.push_back(std::move(g));
        CompressStats cs = compressDocument(doc, groups, options, report.warnings);
        report.compress_ms = cs.ms;
        report.draco_primitives = cs.draco_primitives;
        report.meshopt_views = cs.meshopt_views;
        report.quantized_meshes = cs.quantized_meshes;
    }
    for (size_t m : work)
        if (results[m].has_triangles) {
            results[m].report.settings = reportedSettings(settings[m]);
            report.meshes.push_back(std::move(results[m].report));
        }
    for (MeshLodReport& r : skipped) report.meshes.push_back(std::move(r));
    for (MeshLodReport& r : merged.reports) report.meshes.push_back(std::move(r));
    std::stable_sort(report.meshes.begin(), report.meshes.end(), [](const MeshLodReport& a, const MeshLodReport& b) { return a.mesh < b.mesh; });
    checkCancel(options.cancel, doc.path);  // the last point before anything is written
    WriteOptions write_options;
    write_options.warnings_as_errors = options.warnings_as_errors;
    write_options.images = options.images;
    write_options.memory = written;
    std::vector<ExtraOutput> extra;
    if (!options.report.empty())
        extra.push_back({options.report, [&](uint64_t main_size) {
                             report.output_bytes = main_size;
                             report.total_ms = msSince(start);
                             return reportJson(report);
                         }});
    if (files) {
        report.output_bytes = writeLevelFiles(doc, nodeLevels(node_mesh, lod_meshes, merged), unshown, report, extra, write_options,
                                              options.cancel, level_files);
    } else if (rebuilt) {
        // The old levels' meshes, which no node shows any more, are dropped with their data.
        LevelFile f = levelFile(json, doc.buffers, {}, 0, unshown);
        report.output_bytes = writeDocument(doc, f.json, f.buffers, report.output, &report.warnings, extra, write_options);
    } else {
        report.output_bytes = writeDocument(doc, json, doc.buffers, report.output, &report.warnings, extra, write_options);
    }
    report.total_ms = msSince(start);
    return report;
}

}  // namespace

LodReport process(const LodOptions& options) { return runPipeline(options, nullptr, nullptr); }

LodReport processMemory(const MemoryInput& input, const LodOptions& options, MemoryOutput* output) {
    LodOptions o = options;
    o.input = input.name.empty() ? std::string("memory.glb") : input.name;
    std::vector<MemoryFile> written;
    LodReport report = runPipeline(o, &input, &written);
    // The main file, and the others by the path relative to it that their uris name (an image
    // shared by --emit files' level files is one file).
    MemoryOutput out;
    const std::string dir = folderOf(report.output);
    for (MemoryFile& f : written) {
        if (f.name == report.output) {
            out.bytes = std::move(f.bytes);
            continue;
        }
        if (startsWith(f.name, dir.c_str())) f.name = f.name.substr(dir.size());
        auto same = [&](const MemoryFile& g) { return g.name == f.name; };
        if (std::none_of(out.files.begin(), out.files.end(), same)) out.files.push_back(std::move(f));
    }
    *output = std::move(out);
    return report;
}

namespace {

// A level's switching (LodLevelReport::error_abs, coverage, distance_fov60) in its report entry.
void addLevelSwitching(Json& level, const LodLevelReport& l) {
    level["error_abs"] = l.error_abs;
    level["coverage"] = l.coverage;
    level["distance_fov60"] = l.distance_fov60;
}

}  // namespace

std::string reportJson(const LodReport& report) {
    Json j = Json::object();
    addReportHeader(j);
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
                                  {"error_ratio", l.error_ratio},
                                  {"ratio_capped", l.ratio_capped},
                                  {"build_ms", l.build_ms}});
            addLevelFields(levels.back(), l);
            addLevelSwitching(levels.back(), l);
            if (!l.node.empty()) levels.back()["node"] = l.node;
            out_tris += l.triangles;
        }
        jm["levels"] = std::move(levels);
        if (m.skipped) jm["skipped"] = true;
        if (m.merged) jm["merged"] = true;
        if (!m.settings.empty()) {
            Json settings = Json::object();
            for (const SettingSource& st : m.settings) settings[st.key] = Json{{"value", Json::parse(st.value)}, {"source", st.source}};
            jm["settings"] = std::move(settings);
        }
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
