// gltf-lod command-line front end: parses arguments into LodOptions, calls gltflod::process()
// and prints. No logic lives here.
#include "gltflod.h"

#include <chrono>
#include <clocale>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>
#include <unistd.h>

namespace {

void printHelp() {
    printf(
        "gltf-lod %s - glTF level-of-detail generator (SESIMP half-edge collapse)\n"
        "\n"
        "Usage: gltf-lod [options] INPUT\n"
        "\n"
        "Reads a glTF 2.0 scene (.gltf or .glb) and writes the same scene with a chain of\n"
        "simplified levels for every triangle mesh, attached as MSFT_lod nodes.\n"
        "\n"
        "Output:\n"
        "  -o FILE              output .glb or .gltf (+ .bin and images beside it);\n"
        "                       default INPUT with .lod before the extension\n"
        "  --report FILE.json   write per-mesh, per-level statistics as JSON (with the output:\n"
        "                       when either cannot be written, neither is)\n"
        "Levels (triangle counts per mesh):\n"
        "  --levels N           number of levels, 1 to 32 (default 3) ...\n"
        "  --ratio R            ... each R times the previous (default 0.5)\n"
        "  --ratios A,B,...     or fractions of the mesh's triangle count\n"
        "  --triangles A,B,...  or absolute counts (levels not below a mesh's count are skipped)\n"
        "  --max-error E        end a chain before a level whose measured error exceeds E times\n"
        "                       the mesh's bounding-box diagonal (default 0.05; 0 = no limit)\n"
        "  --min-triangles T    drop levels below T triangles (default 8)\n"
        "  --share-vertices     every level reuses the original vertex accessors (smaller file)\n"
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
        "                       the output is the same for any N\n"
        "  -q, --quiet          print nothing but errors\n"
        "  -v, --verbose        print more detail\n"
        "  --help               show this help and exit\n"
        "  --version            print the version and exit\n"
        "\n"
        "The summary has one line per mesh and level; a level's time includes, for lod1, the one\n"
        "simplifier run that makes the whole chain.\n"
        "Exit codes: 0 ok, 1 usage, 2 bad input, 3 unsupported input, 4 cannot write output.\n",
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
    gltflod::LodOptions options;
    bool quiet = false, verbose = false;
};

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
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        gltflod::LodOptions& o = cli.options;
        if (a == "-o" || a == "--output") {
            o.output = value(i);
        } else if (a == "--report") {
            o.report = value(i);
        } else if (a == "--levels") {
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
        } else if (a == "--min-triangles") {
            o.min_triangles = count(i);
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
        } else if (a == "-q" || a == "--quiet") {
            cli.quiet = true;
        } else if (a == "-v" || a == "--verbose") {
            cli.verbose = true;
        } else if (a.size() > 1 && a[0] == '-') {
            throw Usage{"unknown option " + a + "."};
        } else {
            if (!o.input.empty()) throw Usage{"only one input file is accepted (got " + o.input + " and " + a + ")."};
            o.input = a;
        }
    }
    const gltflod::LodOptions& o = cli.options;
    if (o.input.empty()) throw Usage{"no input file."};
    if (!o.ratios.empty() && !o.triangles.empty()) throw Usage{"--ratios and --triangles cannot be combined."};
    if ((levels_set || ratio_set) && (!o.ratios.empty() || !o.triangles.empty()))
        throw Usage{"--levels/--ratio cannot be combined with --ratios or --triangles."};
    if (cli.quiet && cli.verbose) throw Usage{"-q and -v cannot be combined."};
    return cli;
}

// A progress bar on a terminal, shown only once the work has taken more than a second.
struct Progress {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    bool shown = false;
    void update(size_t done, size_t total) {
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (s < 1.0 && !shown) return;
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
    Cli cli;
    try {
        cli = parseArgs(argc, argv);
    } catch (const Usage& u) {
        fprintf(stderr, "Error: %s See gltf-lod --help.\n", u.message.c_str());
        return 1;
    }

    Progress progress;
    if (!cli.quiet && isatty(fileno(stderr))) cli.options.progress = [&](size_t done, size_t total) { progress.update(done, total); };
    gltflod::LodReport report;
    try {
        report = gltflod::process(cli.options);
    } catch (const gltflod::Error& e) {
        progress.finish();
        fprintf(stderr, "Error: %s\n", e.what());
        return int(e.kind);
    } catch (const std::bad_alloc&) {
        progress.finish();
        fprintf(stderr, "Error: %s: out of memory\n", cli.options.input.c_str());
        return 2;
    } catch (const std::exception& e) {
        // Not expected: every check should raise gltflod::Error. Still never abort on input.
        progress.finish();
        fprintf(stderr, "Error: %s: unexpected problem while processing the file: %s\n", cli.options.input.c_str(), e.what());
        return 2;
    }
    progress.finish();

    if (!cli.quiet) {
        for (const std::string& w : report.warnings) fprintf(stderr, "Warning: %s\n", w.c_str());
        for (const gltflod::MeshLodReport& m : report.meshes) {
            if (cli.verbose)
                printf("mesh[%u] \"%s\": %u tris, %u verts, %u node(s), chain in %.1f ms\n", m.mesh, m.name.c_str(), m.triangles,
                       m.vertices, m.nodes, m.simplify_ms);
            for (const gltflod::LodLevelReport& l : m.levels) {
                double ms = l.build_ms + (l.level == 1 ? m.simplify_ms : 0.0);
                printf("mesh[%u] \"%s\" lod%u: %u => %u tris (%.2f%% error) in %.1f ms", m.mesh, m.name.c_str(), l.level, m.triangles,
                       l.triangles, 100.0 * l.error, ms);
                if (cli.verbose) printf(", %u verts, target %u", l.vertices, l.target);
                printf("\n");
            }
        }
        const gltflod::LodOptions& o = cli.options;
        if (o.draco || o.meshopt || o.quantize) {
            printf("compressed in %.1f ms:", report.compress_ms);
            if (o.draco) printf(" %u Draco primitives", report.draco_primitives);
            if (o.meshopt) printf(" %u meshopt bufferViews", report.meshopt_views);
            if (o.quantize) printf("%s %u quantized meshes", o.draco || o.meshopt ? "," : "", report.quantized_meshes);
            printf("\n");
        }
        printf("wrote %s (%llu bytes; input %llu bytes) in %.1f ms\n", report.output.c_str(), (unsigned long long)report.output_bytes,
               (unsigned long long)report.input_bytes, report.total_ms);
    }
    return 0;
}
