// gltf-lod command-line front end: parses arguments into LodOptions, calls gltflod::process()
// and prints. No logic lives here.
#include "gltflod.h"

#include <algorithm>
#include <chrono>
#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <unistd.h>
#include <vector>

namespace {

void printHelp() {
    printf(
        "gltf-lod %s - glTF level-of-detail generator (SESIMP half-edge collapse)\n"
        "\n"
        "Usage: gltf-lod [options] INPUT...\n"
        "\n"
        "Reads glTF 2.0 scenes (.gltf or .glb) and writes each with a chain of simplified\n"
        "levels for every triangle mesh, attached as MSFT_lod nodes. An argument @LIST.txt\n"
        "stands for the paths LIST.txt holds, one a line ('#' lines and blank lines skipped).\n"
        "\n"
        "Output:\n"
        "  -o FILE              output .glb or .gltf (+ .bin beside it; one input);\n"
        "                       default INPUT with .lod before the extension; -o - writes\n"
        "                       a .glb to stdout (the summary then goes to stderr). INPUT -\n"
        "                       reads a self-contained .glb from stdin (needs -o)\n"
        "  --out-dir DIR        write DIR/<input name>.glb for every input (DIR is created)\n"
        "  --format glb|gltf    the output format (default .glb with --out-dir, else the input's)\n"
        "  --images MODE        external images: embed (default for .glb: in the output's\n"
        "                       buffer), copy (default for .gltf: beside an output in another\n"
        "                       folder; two different files onto one path are refused before\n"
        "                       anything is written), keep (URIs rewritten to the originals)\n"
        "  --emit MODE          how the levels are written: msft_lod (default: MSFT_lod chains),\n"
        "                       nodes (children <name>_LOD0..n of each mesh's node, LOD1..n\n"
        "                       hidden with KHR_node_visibility), files (one complete file per\n"
        "                       level: OUTPUT is LOD0, OUTPUT_LOD1.glb ... beside it)\n"
        "  --existing-lods MODE nodes that already have MSFT_lod: keep (default: the chain as\n"
        "                       it is, never simplified again), rebuild (the old levels\n"
        "                       dropped, new ones built from LOD0), merge (as keep, and sibling\n"
        "                       nodes <name>_LOD0, <name>_LOD1 ... become one MSFT_lod chain\n"
        "                       (with --emit nodes: that layout, LOD1..n hidden; with --emit\n"
        "                       files: one file per level) with measured errors, their\n"
        "                       meshes not simplified)\n"
        "  --report FILE.json   write per-mesh, per-level statistics as JSON (one array for\n"
        "                       several inputs; with one input, written with the output:\n"
        "                       when either cannot be written, neither is)\n"
        "Settings per mesh (precedence, lowest first: defaults < config \"defaults\" <\n"
        "command line < config \"meshes\" rules < extras[\"gltf-lod\"] hints in the file):\n"
        "  --config FILE.json   {\"version\":1,\"defaults\":{...},\"meshes\":[{\"match\":\"Tree_*\",...}]};\n"
        "                       keys are the options below without \"--\", '-' as '_', plus\n"
        "                       \"skip\"; \"match\" is a case-sensitive glob on the mesh name\n"
        "                       (else its node's); unknown keys are usage errors\n"
        "  --ignore-extras      do not read extras[\"gltf-lod\"] on meshes and nodes\n"
        "Dependencies (Make syntax, escaped as clang does; Ninja and make read them):\n"
        "  --depfile FILE, -MF FILE  write the files the run read (input, buffers, images,\n"
        "                       config) as a depfile, last and only on success (one input)\n"
        "  -MD                  write OUTPUT.d beside every output\n"
        "  --depfile-target T, -MT T  the rule's target (default: the output path as given)\n"
        "  --depfile-phony, -MP an empty rule for every dependency but the input\n"
        "  --print-deps[=make|list], -M  print the dependencies without processing: a depfile\n"
        "                       rule (make, to -MF/-MD files when given), or one path a line,\n"
        "                       sorted (list)\n"
        "  --print-outputs      print the files the run would write (outputs, .bin, copied\n"
        "                       images, --emit files level files, depfiles, report), one a\n"
        "                       line, sorted, without processing\n"
        "Levels (triangle counts per mesh):\n"
        "  --levels N           number of levels, 1 to 32 (default 3) ...; 0: no levels, the\n"
        "                       scene only rewritten and compressed (--draco, --meshopt)\n"
        "  --ratio R            ... each R times the previous (default 0.5)\n"
        "  --ratios A,B,...     or fractions of the mesh's triangle count\n"
        "  --triangles A,B,...  or absolute counts (levels not below a mesh's count are skipped)\n"
        "  --max-error E        end a chain before a level whose measured error exceeds E times\n"
        "                       the scene's bounding-box diagonal (default 0.05; 0 = no limit);\n"
        "                       the summary's and the report's error are in this unit\n"
        "  --max-error-ratio F  no level's error above F times the previous level's: a level that\n"
        "                       would go past it ends above its target (default 3; 0 = off)\n"
        "  --min-triangles T    drop levels below T triangles (default 8)\n"
        "  --share-vertices     every level reuses the original vertex accessors (smaller file)\n"
        "  --pixel-error P      MSFT_screencoverage: switch to a level once its error spans at\n"
        "                       most P pixels (default 1) ...\n"
        "  --viewport-height H  ... of a viewport H pixels high (default 1080)\n"
        "Compression (every mesh, LOD0 included):\n"
        "  --draco              KHR_draco_mesh_compression (extensionsRequired)\n"
        "  --draco-fallback     with --draco: keep uncompressed data too (extensionsUsed only)\n"
        "  --draco-position-bits N  quantization bits (default 14); likewise\n"
        "  --draco-normal-bits N    (10), --draco-texcoord-bits N (12), --draco-color-bits N (8),\n"
        "  --draco-generic-bits N   (12: tangents, weights, custom attributes)\n"
        "  --draco-speed S      0 = smallest ... 10 = fastest to encode and decode (default 5)\n"
        "  --meshopt            EXT_meshopt_compression on vertex, index and animation data\n"
        "  --quantize           KHR_mesh_quantization: positions 14 bits, normals 8, UVs 12\n"
        "Simplifier:\n"
        "  --lambda L           border and seam preservation weight (default 1)\n"
        "  --lock-border        never move border vertices\n"
        "  --foldover-angle D   refuse collapses turning a face by more than D degrees (default 90)\n"
        "  --keep-seams         every attribute difference is a seam that only collapses along\n"
        "                       itself (by default, normals, tangents and colours may change\n"
        "                       across a crease at a cost, and unused attributes are ignored)\n"
        "Run:\n"
        "  --max-memory SIZE    refuse inputs whose declared sizes need more memory than\n"
        "                       SIZE bytes (suffix K, M or G; default half the RAM)\n"
        "  --allow-external-uris  read buffer and image uris outside the input's folder\n"
        "                       (absolute, \"..\", symbolic links out of it); refused by default\n"
        "  --jobs N             meshes simplified in parallel (default: hardware threads);\n"
        "                       the output is the same for any N; with several inputs, up to\n"
        "                       N files at once share them\n"
        "  --progress[=WHEN]    a progress bar on stderr: auto (default: only when stderr is a\n"
        "                       terminal, as Ninja buffers its jobs' output), always (also\n"
        "                       --progress alone), never\n"
        "  --warnings-as-errors any warning fails the file (exit 5) and nothing is written\n"
        "  -q, --quiet          print nothing but errors\n"
        "  -v, --verbose        print more detail\n"
        "  --help               show this help and exit\n"
        "  --version            print the version and exit\n"
        "\n"
        "The summary has one line per mesh and level; a level's time includes, for lod1, the one\n"
        "simplifier run that makes the whole chain.\n"
        "Exit codes: 0 ok, 1 usage, 2 bad input, 3 unsupported input, 4 cannot write output,\n"
        "5 warnings with --warnings-as-errors;\n"
        "with several inputs, the largest code of any file (each failure names its file).\n",
        gltflod::kVersion);
}

struct Usage {
    std::string message;
};

bool parseDouble(const char* s, double* out) {
    char* end = nullptr;
    *out = strtod(s, &end);
    return end != s && *end == 0 && std::isfinite(*out);
}

bool parseUint(const char* s, uint32_t* out) {
    char* end = nullptr;
    if (*s < '0' || *s > '9') return false;
    unsigned long long v = strtoull(s, &end, 10);
    if (*end != 0 || v > 0xffffffffull) return false;
    *out = uint32_t(v);
    return true;
}

// A byte count with an optional K, M or G (powers of 1024) suffix.
bool parseSize(const char* s, uint64_t* out) {
    char* end = nullptr;
    if (*s < '0' || *s > '9') return false;
    unsigned long long v = strtoull(s, &end, 10);
    int shift = 0;
    if (*end == 'K' || *end == 'k') shift = 10;
    else if (*end == 'M' || *end == 'm') shift = 20;
    else if (*end == 'G' || *end == 'g') shift = 30;
    if (shift) ++end;
    if (*end != 0 || v == 0 || v > (~0ull >> shift)) return false;
    *out = uint64_t(v) << shift;
    return true;
}

template <typename T, typename F>
std::vector<T> parseList(const std::string& flag, const char* s, F parse) {
    std::vector<T> out;
    std::string text = s;
    size_t pos = 0;
    while (true) {
        size_t comma = text.find(',', pos);
        std::string item = text.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos);
        T v;
        if (!parse(item.c_str(), &v)) throw Usage{flag + " expects a comma-separated list of numbers, got \"" + s + "\"."};
        out.push_back(v);
        if (comma == std::string::npos) break;
        pos = comma + 1;
    }
    return out;
}

struct Cli {
    gltflod::RunOptions run;
    std::vector<std::string> args;  // inputs and @lists, as given
    enum { Process, PrintMake, PrintList, PrintOutputs } mode = Process;
    enum { Auto, Always, Never } progress = Auto;
    bool quiet = false, verbose = false;
};

// Every option, for "did you mean" (keep in step with parseArgs and printHelp).
const char* const kOptions[] = {
    "-o", "--output", "--out-dir", "--format", "--report", "--config", "--ignore-extras", "--depfile", "-MF", "-MD",
    "--depfile-target", "-MT", "--depfile-phony", "-MP", "-M", "--print-deps", "--print-deps=make", "--print-deps=list",
    "--print-outputs", "--progress", "--progress=auto", "--progress=always", "--progress=never", "--levels", "--ratio", "--ratios",
    "--triangles", "--max-error", "--min-triangles", "--pixel-error", "--viewport-height", "--share-vertices", "--draco",
    "--draco-fallback", "--draco-position-bits", "--draco-normal-bits", "--draco-texcoord-bits", "--draco-color-bits",
    "--draco-generic-bits", "--draco-speed", "--meshopt", "--quantize", "--lambda", "--lock-border", "--keep-seams",
    "--foldover-angle", "--max-memory", "--allow-external-uris", "--jobs", "-j", "--warnings-as-errors", "-q", "--quiet",
    "-v", "--verbose", "--help", "-h", "--version", "--images", "--emit", "--existing-lods"};

// Levenshtein distance (insertions, deletions, substitutions; a swap of two letters counts 2).
size_t editDistance(const std::string& a, const std::string& b) {
    std::vector<size_t> row(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
        size_t diagonal = row[0];
        row[0] = i;
        for (size_t j = 1; j <= b.size(); ++j) {
            size_t up = row[j];
            row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
            diagonal = up;
        }
    }
    return row[b.size()];
}

// " (did you mean --levels?)" for the known option nearest to `a`, "" when none is near: within
// a third of the option's length (at least 1, so -x does not suggest -o).
std::string nearestOption(const std::string& a) {
    const char* best = nullptr;
    size_t best_distance = SIZE_MAX;
    for (const char* option : kOptions) {
        size_t d = editDistance(a, option);
        if (d < best_distance) best = option, best_distance = d;
    }
    size_t limit = std::max<size_t>(1, strlen(best) / 3);
    return best && best_distance <= limit && strlen(best) > 2 ? std::string(" (did you mean ") + best + "?)" : std::string();
}

Cli parseArgs(int argc, char** argv) {
    Cli cli;
    bool levels_set = false, ratio_set = false;
    auto value = [&](int& i) -> const char* {
        if (i + 1 >= argc) throw Usage{std::string(argv[i]) + " needs a value."};
        return argv[++i];
    };
    auto number = [&](int& i) {
        const char* flag = argv[i];
        double v;
        if (!parseDouble(value(i), &v)) throw Usage{std::string(flag) + " expects a number, got \"" + argv[i] + "\"."};
        return v;
    };
    auto count = [&](int& i) {
        const char* flag = argv[i];
        uint32_t v;
        if (!parseUint(value(i), &v)) throw Usage{std::string(flag) + " expects a whole number, got \"" + argv[i] + "\"."};
        return v;
    };
    // The options that have a config key (the flag without "--", '-' as '_'): the command line's
    // layer of the settings (gltflod::LodOptions::set_keys).
    static const char* const kSettings[] = {"--levels", "--ratio", "--ratios", "--triangles", "--max-error", "--min-triangles",
                                            "--max-error-ratio", "--pixel-error", "--viewport-height",
                                            "--share-vertices", "--draco", "--draco-fallback", "--draco-position-bits",
                                            "--draco-normal-bits", "--draco-texcoord-bits", "--draco-color-bits",
                                            "--draco-generic-bits", "--draco-speed", "--meshopt", "--quantize", "--lambda",
                                            "--lock-border", "--foldover-angle", "--keep-seams", "--emit", "--existing-lods"};
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        for (const char* flag : kSettings)
            if (a == flag) {
                std::string key = a.substr(2);
                for (char& c : key) c = c == '-' ? '_' : c;
                cli.run.lod.set_keys.push_back(key);
            }
        gltflod::LodOptions& o = cli.run.lod;
        gltflod::RunOptions& r = cli.run;
        if (a == "-o" || a == "--output") {
            r.output = value(i);
        } else if (a == "--out-dir") {
            r.out_dir = value(i);
        } else if (a == "--format") {
            r.format = value(i);
        } else if (a == "--report") {
            r.report = value(i);
        } else if (a == "--config") {
            o.config = value(i);
        } else if (a == "--ignore-extras") {
            o.ignore_extras = true;
        } else if (a == "--depfile" || a == "-MF") {
            r.depfile = value(i);
        } else if (a == "-MD") {
            r.depfile_per_output = true;
        } else if (a == "--depfile-target" || a == "-MT") {
            r.depfile_target = value(i);
        } else if (a == "--depfile-phony" || a == "-MP") {
            r.depfile_phony = true;
        } else if (a == "-M" || a == "--print-deps" || a == "--print-deps=make") {
            cli.mode = Cli::PrintMake;
        } else if (a == "--print-deps=list") {
            cli.mode = Cli::PrintList;
        } else if (a == "--print-outputs") {
            cli.mode = Cli::PrintOutputs;
        } else if (a == "--progress") {
            cli.progress = Cli::Always;  // bare: asked for, so drawn (as --progress=always)
        } else if (a.compare(0, 11, "--progress=") == 0) {
            std::string when = a.substr(11);
            if (when == "auto") cli.progress = Cli::Auto;
            else if (when == "always") cli.progress = Cli::Always;
            else if (when == "never") cli.progress = Cli::Never;
            else throw Usage{"--progress must be auto, always or never, not \"" + when + "\"."};
        } else if (a == "--levels") {
            // 0: no mesh gets levels; the scene is rewritten (and compressed when asked) as it is.
            o.levels = count(i);
            levels_set = true;
        } else if (a == "--ratio") {
            o.ratio = float(number(i));
            ratio_set = true;
        } else if (a == "--ratios") {
            const char* flag = argv[i];
            o.ratios = parseList<float>(flag, value(i), [](const char* s, float* v) {
                double d;
                bool ok = parseDouble(s, &d);
                *v = float(d);
                return ok;
            });
        } else if (a == "--triangles") {
            const char* flag = argv[i];
            o.triangles = parseList<uint32_t>(flag, value(i), parseUint);
        } else if (a == "--max-error") {
            o.max_error = float(number(i));
        } else if (a == "--max-error-ratio") {
            o.max_error_ratio = float(number(i));
        } else if (a == "--min-triangles") {
            o.min_triangles = count(i);
        } else if (a == "--pixel-error") {
            o.pixel_error = float(number(i));
        } else if (a == "--viewport-height") {
            o.viewport_height = count(i);
        } else if (a == "--share-vertices") {
            o.share_vertices = true;
        } else if (a == "--draco") {
            o.draco = true;
        } else if (a == "--draco-fallback") {
            o.draco_fallback = true;
        } else if (a == "--draco-position-bits") {
            o.draco_position_bits = int(count(i));
        } else if (a == "--draco-normal-bits") {
            o.draco_normal_bits = int(count(i));
        } else if (a == "--draco-texcoord-bits") {
            o.draco_texcoord_bits = int(count(i));
        } else if (a == "--draco-color-bits") {
            o.draco_color_bits = int(count(i));
        } else if (a == "--draco-generic-bits") {
            o.draco_generic_bits = int(count(i));
        } else if (a == "--draco-speed") {
            o.draco_speed = int(count(i));
        } else if (a == "--meshopt") {
            o.meshopt = true;
        } else if (a == "--quantize") {
            o.quantize = true;
        } else if (a == "--lambda") {
            o.simplify.lambda = float(number(i));
        } else if (a == "--lock-border") {
            o.simplify.lock_border = true;
        } else if (a == "--keep-seams") {
            o.keep_seams = true;
        } else if (a == "--foldover-angle") {
            o.simplify.foldover_angle_deg = float(number(i));
        } else if (a == "--max-memory") {
            const char* flag = argv[i];
            if (!parseSize(value(i), &o.max_memory))
                throw Usage{std::string(flag) + " expects a size in bytes such as 512M or 4G, got \"" + argv[i] + "\"."};
        } else if (a == "--allow-external-uris") {
            o.allow_external_uris = true;
        } else if (a == "--jobs" || a == "-j") {
            o.jobs = count(i);
            if (o.jobs == 0) throw Usage{"--jobs must be at least 1."};
        } else if (a == "--images") {
            cli.run.lod.images = value(i);
        } else if (a == "--emit") {
            o.emit = value(i);
        } else if (a == "--existing-lods") {
            o.existing_lods = value(i);
        } else if (a == "--warnings-as-errors") {
            cli.run.lod.warnings_as_errors = true;
        } else if (a == "-q" || a == "--quiet") {
            cli.quiet = true;
        } else if (a == "-v" || a == "--verbose") {
            cli.verbose = true;
        } else if (a.size() > 1 && a[0] == '-') {
            throw Usage{"unknown option " + a + nearestOption(a) + "."};
        } else {
            cli.args.push_back(a);
        }
    }
    const gltflod::LodOptions& o = cli.run.lod;
    if (cli.args.empty()) throw Usage{"no input file."};
    if (!o.ratios.empty() && !o.triangles.empty()) throw Usage{"--ratios and --triangles cannot be combined."};
    if ((levels_set || ratio_set) && (!o.ratios.empty() || !o.triangles.empty()))
        throw Usage{"--levels/--ratio cannot be combined with --ratios or --triangles."};
    if (cli.quiet && cli.verbose) throw Usage{"-q and -v cannot be combined."};
    return cli;
}

// A progress bar on stderr. On a terminal (--progress=auto) it is shown only once the work has
// taken more than a second; --progress=always draws it from the first mesh, terminal or not.
struct Progress {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    bool shown = false;
    bool immediate = false;
    void update(size_t done, size_t total) {
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (s < 1.0 && !shown && !immediate) return;
        shown = true;
        const int width = 30;
        int filled = total ? int(width * done / total) : width;
        fprintf(stderr, "\r[%.*s%*s] %zu/%zu meshes", filled, "##############################", width - filled, "", done, total);
        fflush(stderr);
    }
    void finish() {
        if (shown) fprintf(stderr, "\r\033[K");
    }
};

// The per-file summary: warnings, one line per mesh and level, compression, the output.
// To stderr when the output itself goes to stdout (-o -).
void printSummary(const Cli& cli, const gltflod::LodReport& report, FILE* out) {
    for (const std::string& w : report.warnings) fprintf(stderr, "Warning: %s\n", w.c_str());
    for (const gltflod::MeshLodReport& m : report.meshes) {
        if (m.skipped) {
            fprintf(out, "mesh[%u] \"%s\": skipped (%s)\n", m.mesh, m.name.c_str(), m.settings.empty() ? "" : m.settings[0].source.c_str());
            continue;
        }
        if (cli.verbose)
            fprintf(out, "mesh[%u] \"%s\": %u tris, %u verts, %u node(s), chain in %.1f ms\n", m.mesh, m.name.c_str(), m.triangles,
                   m.vertices, m.nodes, m.simplify_ms);
        for (const gltflod::LodLevelReport& l : m.levels) {
            double ms = l.build_ms + (l.level == 1 ? m.simplify_ms : 0.0);
            fprintf(out, "mesh[%u] \"%s\" lod%u: %u => %u tris (%.2f%% error) in %.1f ms", m.mesh, m.name.c_str(), l.level, m.triangles,
                   l.triangles, 100.0 * l.error, ms);
            if (cli.verbose) fprintf(out, ", %u verts, target %u", l.vertices, l.target);
            if (!l.node.empty()) fprintf(out, ", authored: node \"%s\" (--existing-lods merge)", l.node.c_str());
            fprintf(out, "\n");
        }
    }
    const gltflod::LodOptions& o = cli.run.lod;
    if (o.draco || o.meshopt || o.quantize) {
        fprintf(out, "compressed in %.1f ms:", report.compress_ms);
        if (o.draco) fprintf(out, " %u Draco primitives", report.draco_primitives);
        if (o.meshopt) fprintf(out, " %u meshopt bufferViews", report.meshopt_views);
        if (o.quantize) fprintf(out, "%s %u quantized meshes", o.draco || o.meshopt ? "," : "", report.quantized_meshes);
        fprintf(out, "\n");
    }
    fprintf(out, "wrote %s (%llu bytes; input %llu bytes) in %.1f ms\n", report.output.c_str(), (unsigned long long)report.output_bytes,
           (unsigned long long)report.input_bytes, report.total_ms);
}

}  // namespace

int main(int argc, char** argv) {
    setlocale(LC_ALL, "C");
    for (int i = 1; i < argc; ++i) {
        if (!strcmp(argv[i], "--help") || !strcmp(argv[i], "-h")) {
            printHelp();
            return 0;
        }
        if (!strcmp(argv[i], "--version")) {
            printf("gltf-lod %s\n", gltflod::kVersion);
            return 0;
        }
    }
    // A kill during the write leaves no out.glb.tmp-<pid>-XXXXXX behind (SIGKILL: the next run removes it).
    gltflod::installTemporaryFileCleanup();
    Cli cli;
    try {
        cli = parseArgs(argc, argv);
        cli.run.inputs = gltflod::expandInputs(cli.args);
    } catch (const Usage& u) {
        fprintf(stderr, "Error: %s See gltf-lod --help.\n", u.message.c_str());
        return 1;
    } catch (const gltflod::Error& e) {
        fprintf(stderr, "Error: %s\n", e.what());
        return int(e.kind);
    }

    gltflod::RunResult result;
    Progress progress;
    try {
        if (cli.mode != Cli::Process) {
            result = cli.mode == Cli::PrintOutputs ? gltflod::printOutputs(cli.run)
                                                   : gltflod::printDependencies(cli.run, cli.mode == Cli::PrintList);
            fputs(result.text.c_str(), stdout);
            for (const gltflod::FileRun& f : result.files)
                if (f.exit_code) fprintf(stderr, "Error: %s\n", f.error.c_str());
        } else {
            bool bar = cli.progress == Cli::Always || (cli.progress == Cli::Auto && !cli.quiet && isatty(fileno(stderr)));
            progress.immediate = cli.progress == Cli::Always;
            if (bar) cli.run.lod.progress = [&](size_t done, size_t total) { progress.update(done, total); };
            result = gltflod::run(cli.run, [&](const gltflod::FileRun& f) {
                progress.finish();
                progress = Progress();
                progress.immediate = cli.progress == Cli::Always;
                if (f.exit_code) fprintf(stderr, "Error: %s\n", f.error.c_str());
                else if (!cli.quiet) printSummary(cli, f.report, cli.run.output == "-" ? stderr : stdout);
                if (cli.run.output != "-") fflush(stdout);
            });
        }
    } catch (const gltflod::Error& e) {
        fprintf(stderr, "Error: %s%s\n", e.what(), e.kind == gltflod::ErrorKind::Usage ? ". See gltf-lod --help." : "");
        return int(e.kind);
    }
    if (!result.error.empty()) fprintf(stderr, "Error: %s\n", result.error.c_str());
    return result.exit_code;
}
