// Benchmark: SESIMP (gltflod::simplifyChain) against meshoptimizer's meshopt_simplify (unbounded
// error) on the same meshes and triangle counts, with quality from gltflod::compareSurfaces, and
// the project's speed, quality and memory targets checked in the same run. Run with --help.
#include "bench_common.h"
#include "gltflod.h"
#include "procedural.h"

#include <meshoptimizer.h>
#include <unistd.h>

#include <algorithm>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <functional>
#include <iostream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Small helpers
// ---------------------------------------------------------------------------------------------

std::string fmtRatio(double a, double b) { return (a >= 0 && b > 0) ? strf("%.2f", a / b) : "n/a"; }
std::string fmtPct(double v) { return strf("%.4f", v); }
std::string fmtRad(double v) { return strf("%.4f", v); }
std::string passFail(bool ok) { return ok ? "**PASS**" : "**FAIL**"; }

uint32_t percentOf(uint32_t n, double pct) { return uint32_t(std::llround(double(n) * pct / 100.0)); }

// ---------------------------------------------------------------------------------------------
// Options
// ---------------------------------------------------------------------------------------------

// SimplifyOptions of every SESIMP run: the defaults, or the cluster settings given by
// --cluster-min, --cluster-faces and --threads (to measure the cluster path on the scans).
gltflod::SimplifyOptions g_options;

struct Args {
    int runs = 5;
    bool quick = false;
    bool single = true;  // also time one simplifyChain call per target
    std::string out;     // empty: stdout
    std::string models = GLTFLOD_SHARED_MODELS;
    std::string only;  // run only meshes whose name contains this
    double samples_per_face = gltflod::MetricOptions{}.samples_per_face;
    std::string command;
    std::string cwd;
};

void usage() {
    fprintf(stderr,
            "usage: gltflod_bench [options]\n"
            "  --runs N              timed runs per measurement, median reported (default 5)\n"
            "  --quick               1 run, skip the ~2M-triangle mesh (smoke test)\n"
            "  --no-single           skip the single-target SESIMP timings (chain timing only)\n"
            "  --out FILE            write the Markdown report to FILE (default: stdout)\n"
            "  --models DIR          model corpus (default: %s)\n"
            "  --only STR            only meshes whose name contains STR (e.g. bunny, sphere)\n"
            "  --samples-per-face X  compareSurfaces sampling density (default %g)\n"
            "  --cluster-min N       SimplifyOptions::cluster_min_triangles (default 300000; 0: never)\n"
            "  --cluster-faces N     SimplifyOptions::cluster_triangles (default 65536)\n"
            "  --threads N           SimplifyOptions::threads (default 1; 0: hardware threads)\n",
            GLTFLOD_SHARED_MODELS, gltflod::MetricOptions{}.samples_per_face);
}

// Returns -1 to go on, else the exit code (0 after --help).
int parseArgs(int argc, char** argv, Args& a) {
    for (int i = 0; i < argc; ++i) a.command += (i ? " " : "") + std::string(argv[i]);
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
        if (s == "--quick") a.quick = true;
        else if (s == "--no-single") a.single = false;
        else if (s == "--runs" && (v = value())) a.runs = std::max(1, atoi(v));
        else if (s == "--out" && (v = value())) a.out = v;
        else if (s == "--models" && (v = value())) a.models = v;
        else if (s == "--only" && (v = value())) a.only = v;
        else if (s == "--samples-per-face" && (v = value())) a.samples_per_face = atof(v);
        else if (s == "--cluster-min" && (v = value())) g_options.cluster_min_triangles = uint32_t(atol(v));
        else if (s == "--cluster-faces" && (v = value())) g_options.cluster_triangles = uint32_t(atol(v));
        else if (s == "--threads" && (v = value())) g_options.threads = unsigned(atoi(v));
        else {
            bool help = s == "--help" || s == "-h";
            if (!help) fprintf(stderr, "unknown or incomplete option: %s\n", s.c_str());
            usage();
            return help ? 0 : 2;
        }
    }
    if (a.quick) a.runs = 1;
    return -1;
}

bool selected(const Args& a, const std::string& name) { return a.only.empty() || name.find(a.only) != std::string::npos; }

// ---------------------------------------------------------------------------------------------
// Measurements
// ---------------------------------------------------------------------------------------------

struct Row {
    uint32_t target = 0;
    uint32_t sesimp_tris = 0, meshopt_tris = 0;
    double sesimp_single_ms = -1;  // negative: not measured
    double meshopt_ms = 0;
    bool single_matches_chain = true;
    gltflod::SurfaceDeviation sesimp, meshopt;
};

struct MeshResult {
    std::string name;
    size_t vertices = 0;
    uint32_t triangles = 0;
    std::vector<Row> rows;
    double chain_ms = 0;  // one simplifyChain call producing every level
    gltflod::SimplifyStats stats;
};

// Runs fn `runs` times and returns the median wall time in ms.
double timeMedian(int runs, const std::function<void()>& fn) {
    std::vector<double> ms;
    for (int r = 0; r < runs; ++r) {
        Clock::time_point t0 = Clock::now();
        fn();
        ms.push_back(msSince(t0));
    }
    return median(ms);
}

std::vector<gltflod::LodLevel> runChain(const gltflod::TriangleMesh& m, const std::vector<uint32_t>& targets,
                                        gltflod::SimplifyStats* stats) {
    return gltflod::simplifyChain(m.indices.data(), m.indices.size(), m.positions.data(), m.vertexCount(), 12,
                                  targets.data(), targets.size(), g_options, stats);
}

// meshopt_simplify with no error bound, so only the triangle count stops it.
size_t runMeshopt(const gltflod::TriangleMesh& m, uint32_t target, std::vector<uint32_t>& dst) {
    dst.resize(m.indices.size());
    size_t n = meshopt_simplify(dst.data(), m.indices.data(), m.indices.size(), m.positions.data(), m.vertexCount(), 12,
                                size_t(target) * 3, FLT_MAX, 0, nullptr);
    dst.resize(n);
    return n;
}

gltflod::SurfaceDeviation measure(const gltflod::TriangleMesh& m, const std::vector<uint32_t>& simplified,
                                  const Args& a) {
    gltflod::MetricOptions mo;
    mo.samples_per_face = a.samples_per_face;
    gltflod::MeshView s{m.positions.data(), m.vertexCount(), 12, simplified.data(), simplified.size()};
    return gltflod::compareSurfaces(m.view(), s, mo);
}

MeshResult benchMesh(const std::string& name, const gltflod::TriangleMesh& m, const std::vector<uint32_t>& targets,
                     const Args& a) {
    MeshResult r;
    r.name = name;
    r.vertices = m.vertexCount();
    r.triangles = uint32_t(m.indices.size() / 3);

    std::vector<gltflod::LodLevel> chain;
    r.chain_ms = timeMedian(a.runs, [&] {
        r.stats = {};
        chain = runChain(m, targets, &r.stats);
    });
    progress("%s: SESIMP chain of %zu levels: %s ms (median of %d)", name.c_str(), targets.size(),
             fmtMs(r.chain_ms).c_str(), a.runs);

    for (size_t k = 0; k < targets.size(); ++k) {
        Row row;
        row.target = targets[k];
        row.sesimp_tris = k < chain.size() ? chain[k].triangle_count : 0;
        if (a.single) {
            std::vector<gltflod::LodLevel> one;
            row.sesimp_single_ms = timeMedian(a.runs, [&] { one = runChain(m, {targets[k]}, nullptr); });
            row.single_matches_chain = !one.empty() && k < chain.size() && one[0].indices == chain[k].indices;
        }
        std::vector<uint32_t> mo;
        row.meshopt_ms = timeMedian(a.runs, [&] { runMeshopt(m, targets[k], mo); });
        row.meshopt_tris = uint32_t(mo.size() / 3);
        progress("%s: target %u: SESIMP %u tris (single %s ms), meshopt %u tris in %s ms", name.c_str(), row.target,
                 row.sesimp_tris, fmtMs(row.sesimp_single_ms).c_str(), row.meshopt_tris, fmtMs(row.meshopt_ms).c_str());

        // Metrics once per output, outside any timing.
        Clock::time_point t0 = Clock::now();
        if (k < chain.size()) row.sesimp = measure(m, chain[k].indices, a);
        row.meshopt = measure(m, mo, a);
        progress("%s: target %u: metrics in %s ms: RMS %% SESIMP %s meshopt %s", name.c_str(), row.target,
                 fmtMs(msSince(t0)).c_str(), fmtPct(row.sesimp.rms_pct).c_str(), fmtPct(row.meshopt.rms_pct).c_str());
        r.rows.push_back(row);
    }
    return r;
}

// Speed target (1): a 4-level chain against one meshopt call to 10 %, runs interleaved so both
// see the same machine state.
struct ChainSpeed {
    bool ran = false;
    std::string name;
    size_t vertices = 0;
    uint32_t triangles = 0;
    std::vector<uint32_t> targets, reached;
    double chain_ms = 0, meshopt_ms = 0;
    uint32_t meshopt_target = 0, meshopt_reached = 0;
    gltflod::SimplifyStats stats;
};

ChainSpeed benchChainSpeed(const std::string& name, const gltflod::TriangleMesh& m, const Args& a) {
    ChainSpeed c;
    c.ran = true;
    c.name = name;
    c.vertices = m.vertexCount();
    c.triangles = uint32_t(m.indices.size() / 3);
    c.targets = {percentOf(c.triangles, 50), percentOf(c.triangles, 25), percentOf(c.triangles, 12.5),
                 percentOf(c.triangles, 6.25)};
    c.meshopt_target = percentOf(c.triangles, 10);
    std::vector<double> chain_ms, meshopt_ms;
    std::vector<gltflod::LodLevel> chain;
    std::vector<uint32_t> mo;
    for (int r = 0; r < a.runs; ++r) {
        Clock::time_point t0 = Clock::now();
        c.stats = {};
        chain = runChain(m, c.targets, &c.stats);
        chain_ms.push_back(msSince(t0));
        t0 = Clock::now();
        runMeshopt(m, c.meshopt_target, mo);
        meshopt_ms.push_back(msSince(t0));
        progress("%s: run %d/%d: SESIMP 4-level chain %s ms, meshopt to 10%% %s ms", name.c_str(), r + 1, a.runs,
                 fmtMs(chain_ms.back()).c_str(), fmtMs(meshopt_ms.back()).c_str());
    }
    c.chain_ms = median(chain_ms);
    c.meshopt_ms = median(meshopt_ms);
    for (const auto& l : chain) c.reached.push_back(l.triangle_count);
    c.meshopt_reached = uint32_t(mo.size() / 3);
    return c;
}

// Speed target (2): the bunny down to whatever SESIMP can reach.
struct MinSpeed {
    bool ran = false;
    double ms = 0;
    uint32_t triangles = 0, reached = 0;
    gltflod::SimplifyStats stats;
};

MinSpeed benchMinimum(const gltflod::TriangleMesh& m, const Args& a) {
    MinSpeed s;
    s.ran = true;
    s.triangles = uint32_t(m.indices.size() / 3);
    std::vector<gltflod::LodLevel> out;
    s.ms = timeMedian(a.runs, [&] {
        s.stats = {};
        out = runChain(m, {0}, &s.stats);
    });
    s.reached = out.empty() ? 0 : out[0].triangle_count;
    progress("bunny minimum: %u tris in %s ms", s.reached, fmtMs(s.ms).c_str());
    return s;
}

// ---------------------------------------------------------------------------------------------
// Report
// ---------------------------------------------------------------------------------------------

// Table 2 of the SESIMP paper: RMS (% of the bounding-box diagonal) on the Stanford bunny.
const uint32_t kPaperCounts[] = {4000, 3000, 2000, 1000, 500};
const double kPaperRms[] = {0.054, 0.070, 0.098, 0.175, 0.303};
const char* kBunnyPaperName = "bunny_69k (paper counts)";
constexpr double kChainSpeedLimit = 1.5;     // SESIMP 4-level chain time / meshopt-to-10 % time
constexpr double kMinimumLimitMs = 60.0;    // bunny to its minimum (issue 12; issue 1 asked < 150)
constexpr double kBytesPerVertexLimit = 120.0;

struct Report {
    std::vector<MeshResult> meshes;
    ChainSpeed chain_speed;
    MinSpeed minimum;
    std::vector<std::string> notes;    // skipped inputs, generated-mesh checks
    std::vector<std::string> warnings;  // placeholder code detected
};

void detectPlaceholders(Report& rep) {
    bool unreduced = false, zero_metrics = true, any_rows = false;
    for (const MeshResult& m : rep.meshes)
        for (const Row& r : m.rows) {
            any_rows = true;
            if (r.target < m.triangles && r.sesimp_tris >= m.triangles) unreduced = true;
            if (r.sesimp.bbox_diagonal > 0 || r.meshopt.bbox_diagonal > 0) zero_metrics = false;
        }
    if (unreduced)
        rep.warnings.push_back("SESIMP returned unreduced meshes for some targets: the simplifier may still be the "
                               "placeholder, so its times and quality here mean nothing.");
    if (any_rows && zero_metrics)
        rep.warnings.push_back("compareSurfaces returned zeros (bounding-box diagonal 0): the metrics may still be the "
                               "placeholder, so every quality column and quality target here means nothing.");
}

std::string renderReport(const Report& rep, const Args& a) {
    std::ostringstream o;
    o << "# SESIMP vs meshoptimizer benchmark\n\n";
    o << "- Date: " << utcNow() << "\n";
    o << machineLines("the benchmark is single-threaded");
    o << "- Compiler: " << compilerVersion()
#ifdef NDEBUG
      << " (NDEBUG, optimized build)"
#else
      << " (assertions on: not an optimized build, times are not representative)"
#endif
      << "\n";
    o << "- meshoptimizer: " << meshoptVersion() << "\n";
    o << "- gltf-lod: " << gltflod::kVersion << "\n";
    o << "- Command: `" << a.command << "`" << (a.cwd.empty() ? "" : " (in `" + a.cwd + "`)") << "\n";
    o << strf("- Times: median of %d run%s, wall clock (std::chrono::steady_clock), one thread. "
              "Metrics: gltflod::compareSurfaces, once per output, not timed, %g samples per face.\n",
              a.runs, a.runs == 1 ? "" : "s", a.samples_per_face);
    o << "\n";
    for (const std::string& w : rep.warnings) o << "> **Warning:** " << w << "\n>\n";
    if (!rep.warnings.empty()) o << "\n";

    o << "## SESIMP and meshopt_simplify at the same triangle counts\n\n";
    o << "SESIMP: `gltflod::simplifyChain` with default options. Its output for each row is the level of the chain run "
         "(below); *SESIMP ms* is the median time of a separate simplifyChain call with that one target. "
         "meshopt: `meshopt_simplify(..., target_index_count = 3 * target, target_error = FLT_MAX, options = 0)`, "
         "one call per row, *meshopt ms* is that call. Errors are symmetric (the larger of the two directions) in % of "
         "the original's bounding-box diagonal; normal deviation is the mean of the two directions, in radians. "
         "Ratios are SESIMP / meshopt (below 1: SESIMP faster or more accurate).\n\n";
    if (rep.meshes.empty()) o << "(no mesh was run)\n\n";
    else o << "| mesh | input tris | target | SESIMP tris | meshopt tris | SESIMP ms (single target) | meshopt ms | time ratio "
         "| SESIMP RMS %BBD | meshopt RMS %BBD | RMS ratio | SESIMP Hausdorff %BBD | meshopt Hausdorff %BBD "
         "| Hausdorff ratio | SESIMP normal dev (rad) | meshopt normal dev (rad) | normal dev ratio |\n";
    if (!rep.meshes.empty()) o << "|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const MeshResult& m : rep.meshes)
        for (const Row& r : m.rows) {
            o << "| " << m.name << " | " << m.triangles << " | " << r.target << " | " << r.sesimp_tris << " | "
              << r.meshopt_tris << " | " << fmtMs(r.sesimp_single_ms) << " | " << fmtMs(r.meshopt_ms) << " | "
              << fmtRatio(r.sesimp_single_ms, r.meshopt_ms) << " | " << fmtPct(r.sesimp.rms_pct) << " | "
              << fmtPct(r.meshopt.rms_pct) << " | " << fmtRatio(r.sesimp.rms_pct, r.meshopt.rms_pct) << " | "
              << fmtPct(r.sesimp.hausdorff_pct) << " | " << fmtPct(r.meshopt.hausdorff_pct) << " | "
              << fmtRatio(r.sesimp.hausdorff_pct, r.meshopt.hausdorff_pct) << " | "
              << fmtRad(r.sesimp.mean_normal_deviation) << " | " << fmtRad(r.meshopt.mean_normal_deviation) << " | "
              << fmtRatio(r.sesimp.mean_normal_deviation, r.meshopt.mean_normal_deviation) << " |\n";
        }
    o << "\n";

    o << "## Whole chains\n\n";
    o << "*SESIMP chain ms*: one simplifyChain call producing every level of the row's targets, as the product uses "
         "it. meshopt has no chain, so its column is the sum of its per-level calls above. Working memory is "
         "SimplifyStats::working_bytes of the chain call, per input vertex.\n\n";
    if (rep.meshes.empty()) o << "(no mesh was run)\n";
    else o << "| mesh | vertices | input tris | targets | SESIMP chain ms (one call) | meshopt ms (sum of calls) "
         "| chain / meshopt sum | SESIMP ms (sum of single-target calls) | working bytes | bytes / vertex "
         "| collapses | fold-over rejections | stale pops |\n";
    if (!rep.meshes.empty()) o << "|---|--:|--:|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
    for (const MeshResult& m : rep.meshes) {
        double mo_sum = 0, single_sum = 0;
        std::string targets;
        for (const Row& r : m.rows) {
            mo_sum += r.meshopt_ms;
            single_sum = (single_sum < 0 || r.sesimp_single_ms < 0) ? -1 : single_sum + r.sesimp_single_ms;
            targets += (targets.empty() ? "" : ", ") + std::to_string(r.target);
        }
        o << "| " << m.name << " | " << m.vertices << " | " << m.triangles << " | " << targets << " | "
          << fmtMs(m.chain_ms) << " | " << fmtMs(mo_sum) << " | " << fmtRatio(m.chain_ms, mo_sum) << " | "
          << fmtMs(single_sum) << " | " << m.stats.working_bytes << " | "
          << strf("%.1f", double(m.stats.working_bytes) / double(std::max<size_t>(m.vertices, 1))) << " | "
          << m.stats.collapses << " | " << m.stats.foldover_rejections << " | " << m.stats.stale_pops << " |\n";
    }
    o << "\n";
    for (const MeshResult& m : rep.meshes) {
        const gltflod::SimplifyStats& s = m.stats;
        if (s.degenerate_input || s.duplicate_input || s.nonmanifold_edges)
            o << "- " << m.name << ": input had " << s.degenerate_input << " degenerate and " << s.duplicate_input
              << " duplicate triangles (dropped by SESIMP, kept in meshopt's input), " << s.nonmanifold_edges
              << " non-manifold edges, " << s.locked_vertices << " locked vertices.\n";
        size_t mismatches = 0;
        for (const Row& r : m.rows) mismatches += !r.single_matches_chain;
        if (mismatches)
            o << "- " << m.name << ": for " << mismatches << " target(s) the single-target output differs from the "
              << "chain's level (the chain is documented as one greedy run, so they should be equal).\n";
    }
    o << "\n";

    // ---- targets
    o << "## Targets\n\n";
    o << "| # | target | measured | limit | result |\n|---|---|---|---|---|\n";
    const ChainSpeed& c = rep.chain_speed;
    if (c.ran) {
        std::string reached;
        for (size_t k = 0; k < c.targets.size(); ++k)
            reached += (k ? ", " : "") + std::to_string(k < c.reached.size() ? c.reached[k] : 0) + "/" +
                       std::to_string(c.targets[k]);
        double ratio = c.meshopt_ms > 0 ? c.chain_ms / c.meshopt_ms : 1e30;
        o << "| 1 | " << c.name << " (" << c.triangles << " tris): SESIMP 4-level chain (50/25/12.5/6.25 %, reached "
          << reached << ") vs meshopt_simplify to 10 % (" << c.meshopt_reached << "/" << c.meshopt_target
          << "), runs interleaved | chain " << fmtMs(c.chain_ms) << " ms, meshopt " << fmtMs(c.meshopt_ms)
          << " ms, ratio " << fmtRatio(c.chain_ms, c.meshopt_ms) << " | ratio ≤ " << kChainSpeedLimit << " | "
          << passFail(ratio <= kChainSpeedLimit) << " |\n";
    } else {
        o << "| 1 | chain speed on the ~1M-triangle mesh | not run | ratio ≤ " << kChainSpeedLimit << " | SKIPPED |\n";
    }
    const MinSpeed& mn = rep.minimum;
    if (mn.ran)
        o << "| 2 | bunny_69k (" << mn.triangles << " tris) to its minimum (target 0), SESIMP | " << fmtMs(mn.ms)
          << " ms, reached " << mn.reached << " tris | < " << kMinimumLimitMs << " ms | "
          << passFail(mn.ms < kMinimumLimitMs) << " |\n";
    else
        o << "| 2 | bunny to its minimum | not run (bunny absent or filtered out) | < " << kMinimumLimitMs
          << " ms | SKIPPED |\n";

    const MeshResult* bunny = nullptr;
    for (const MeshResult& m : rep.meshes)
        if (m.name == kBunnyPaperName) bunny = &m;
    if (bunny) {
        bool vs_paper = true, vs_meshopt = true, ndev = true;
        int rms_wins = 0, ndev_wins = 0;
        std::string paper_s, mo_s, nd_s;
        for (size_t k = 0; k < bunny->rows.size(); ++k) {
            const Row& r = bunny->rows[k];
            double paper = kPaperRms[k];
            vs_paper &= r.sesimp.rms_pct <= paper;
            bool w1 = r.sesimp.rms_pct < r.meshopt.rms_pct, w2 = r.sesimp.mean_normal_deviation < r.meshopt.mean_normal_deviation;
            vs_meshopt &= w1;
            ndev &= w2;
            rms_wins += w1;
            ndev_wins += w2;
            std::string sep = k ? "; " : "";
            paper_s += sep + strf("%u: %.3f vs %.3f", r.target, r.sesimp.rms_pct, paper);
            mo_s += sep + strf("%u: %.3f vs %.3f", r.target, r.sesimp.rms_pct, r.meshopt.rms_pct);
            nd_s += sep + strf("%u: %.4f vs %.4f", r.target, r.sesimp.mean_normal_deviation, r.meshopt.mean_normal_deviation);
        }
        int n = int(bunny->rows.size());
        o << "| 3a | bunny RMS %BBD, SESIMP vs the paper's Table 2, every count | " << paper_s
          << " | ≤ paper at every count | " << passFail(vs_paper) << " |\n";
        o << "| 3b | bunny RMS %BBD, SESIMP vs meshopt, every count | " << mo_s << " (SESIMP lower at " << rms_wins << "/"
          << n << ") | lower at every count | " << passFail(vs_meshopt) << " |\n";
        o << "| 3c | bunny mean normal deviation (rad), SESIMP vs meshopt, every count | " << nd_s << " (SESIMP lower at "
          << ndev_wins << "/" << n << ") | lower at every count | " << passFail(ndev) << " |\n";
    } else {
        o << "| 3 | bunny quality (paper Table 2, vs meshopt) | not run (bunny absent or filtered out) | | SKIPPED |\n";
    }

    // Memory: the worst mesh decides, since the limit is meant to hold for any input.
    struct Mem {
        std::string name;
        size_t bytes, vertices;
    };
    std::vector<Mem> mem;
    for (const MeshResult& m : rep.meshes) mem.push_back({m.name, m.stats.working_bytes, m.vertices});
    if (c.ran) mem.push_back({c.name + " (4-level chain)", c.stats.working_bytes, c.vertices});
    if (!mem.empty()) {
        const Mem* worst = &mem[0];
        bool unreported = false;
        for (const Mem& m : mem) {
            if (m.bytes == 0) unreported = true;
            if (double(m.bytes) / double(std::max<size_t>(m.vertices, 1)) >
                double(worst->bytes) / double(std::max<size_t>(worst->vertices, 1)))
                worst = &m;
        }
        double bpv = double(worst->bytes) / double(std::max<size_t>(worst->vertices, 1));
        o << "| 4 | SESIMP working memory (SimplifyStats::working_bytes / input vertices), worst mesh | "
          << strf("%.1f bytes/vertex (%s: %zu bytes, %zu vertices)", bpv, worst->name.c_str(), worst->bytes,
                  worst->vertices);
        if (unreported) o << "; some runs reported 0 bytes, i.e. not measured";
        o << " | ≤ " << kBytesPerVertexLimit << " | " << (unreported ? "**FAIL** (not reported)" : passFail(bpv <= kBytesPerVertexLimit))
          << " |\n";
    } else {
        o << "| 4 | SESIMP working memory | not run | ≤ " << kBytesPerVertexLimit << " bytes/vertex | SKIPPED |\n";
    }
    o << "\n";
    o << strf("Peak RSS of the whole benchmark process (getrusage ru_maxrss; every loaded and generated mesh, all "
              "outputs and the metrics included, so not SESIMP's own footprint): %.1f MiB.\n\n",
              peakRssMiB());

    if (bunny) {
        o << "### Bunny at the paper's counts\n\n";
        o << "| faces | paper RMS %BBD (Table 2) | SESIMP RMS %BBD | meshopt RMS %BBD | SESIMP normal dev (rad) "
             "| meshopt normal dev (rad) |\n|--:|--:|--:|--:|--:|--:|\n";
        for (size_t k = 0; k < bunny->rows.size(); ++k) {
            const Row& r = bunny->rows[k];
            o << "| " << r.target << " | " << strf("%.3f", kPaperRms[k]) << " | " << fmtPct(r.sesimp.rms_pct) << " | "
              << fmtPct(r.meshopt.rms_pct) << " | " << fmtRad(r.sesimp.mean_normal_deviation) << " | "
              << fmtRad(r.meshopt.mean_normal_deviation) << " |\n";
        }
        o << "\n";
    }

    if (!rep.notes.empty()) {
        o << "## Inputs and skipped inputs\n\n";
        for (const std::string& n : rep.notes) o << "- " << n << "\n";
        o << "\n";
    }
    return o.str();
}

// ---------------------------------------------------------------------------------------------
// Inputs
// ---------------------------------------------------------------------------------------------


std::string stem(const std::string& file) {
    for (const char* ext : {".glb.gz", ".glb", ".gltf"})
        if (endsWith(file, ext)) return file.substr(0, file.size() - strlen(ext));
    return file;
}

// Generates a bumpy sphere and checks it is a closed manifold before anything is timed on it.
bool makeProcedural(const std::string& name, uint64_t triangles, Report& rep, gltflod::TriangleMesh& out) {
    Clock::time_point t0 = Clock::now();
    uint32_t k = bumpySphereFrequency(triangles);
    out = makeBumpySphere(k);
    double gen_ms = msSince(t0);
    ManifoldCheck mc = checkClosedManifold(out);
    std::string desc = strf("%s: generated bumpy sphere (bench/procedural.cpp), frequency %u, %zu vertices, %zu "
                            "triangles, %zu edges, Euler characteristic %lld, generated in %.0f ms; ",
                            name.c_str(), k, mc.vertices, mc.faces, mc.edges, mc.euler, gen_ms);
    if (!mc.closed_manifold || !mc.outward) {
        rep.notes.push_back(desc + "NOT a closed outward manifold (" + mc.problem + "), skipped.");
        progress("%s: generator check failed: %s", name.c_str(), mc.problem.c_str());
        return false;
    }
    rep.notes.push_back(desc + "checked: closed, edge- and vertex-manifold, no duplicated positions, outward winding.");
    progress("%s: %zu triangles, closed manifold, generated in %.0f ms", name.c_str(), mc.faces, gen_ms);
    return true;
}

int main(int argc, char** argv) {
    Args a;
    int rc = parseArgs(argc, argv, a);
    if (rc >= 0) return rc;
    char cwd[4096];
    if (getcwd(cwd, sizeof(cwd))) a.cwd = cwd;

    Report rep;
    if (!a.only.empty()) rep.notes.push_back("--only " + a.only + ": meshes whose name does not contain it were skipped.");
    fs::path scans = fs::path(a.models) / "scans";
    std::error_code ec;
    bool have_models = fs::is_directory(scans, ec);
    if (!have_models) {
        rep.notes.push_back("Model corpus " + scans.string() + " not found: every scan row, the bunny targets (2, 3) "
                            "and the bunny's memory figure are skipped; the procedural meshes still run.");
        progress("%s not found: skipping the scans, running the procedural meshes only", scans.string().c_str());
    }

    if (have_models) {
        std::vector<std::string> files;
        for (const auto& e : fs::directory_iterator(scans, ec))
            if (e.is_regular_file()) files.push_back(e.path().filename().string());
        // The bunny first: its rows carry the paper's counts and the quality targets.
        std::sort(files.begin(), files.end(), [](const std::string& x, const std::string& y) {
            bool bx = x.rfind("bunny_69k.", 0) == 0, by = y.rfind("bunny_69k.", 0) == 0;
            return bx != by ? bx : x < y;
        });
        for (const std::string& f : files) {
            bool mesh_file = endsWith(f, ".glb") || endsWith(f, ".gltf") || endsWith(f, ".glb.gz");
            if (!mesh_file) continue;
            if (f.find("_draco") != std::string::npos) {
                rep.notes.push_back(f + ": skipped, Draco-compressed (KHR_draco_mesh_compression); Draco decoding is "
                                        "not available yet.");
                progress("%s: skipped (Draco decoding not available yet)", f.c_str());
                continue;
            }
            std::string name = stem(f);
            bool is_bunny = name == "bunny_69k";
            if (!selected(a, name)) continue;
            gltflod::TriangleMesh m;
            try {
                Clock::time_point t0 = Clock::now();
                m = gltflod::loadTriangleMesh((scans / f).string());
                progress("%s: loaded %zu vertices, %zu triangles in %.0f ms", f.c_str(), m.vertexCount(),
                         m.indices.size() / 3, msSince(t0));
            } catch (const std::exception& e) {
                rep.notes.push_back(f + ": skipped, could not be loaded: " + e.what());
                progress("%s: skipped, could not be loaded: %s", f.c_str(), e.what());
                continue;
            }
            rep.notes.push_back(strf("%s: %zu vertices, %zu triangles (scans/%s).", name.c_str(), m.vertexCount(),
                                     m.indices.size() / 3, f.c_str()));
            uint32_t n = uint32_t(m.indices.size() / 3);
            if (is_bunny) {
                rep.meshes.push_back(benchMesh(kBunnyPaperName, m, std::vector<uint32_t>(std::begin(kPaperCounts),
                                                                                        std::end(kPaperCounts)), a));
                rep.minimum = benchMinimum(m, a);
            }
            rep.meshes.push_back(benchMesh(name, m, {percentOf(n, 50), percentOf(n, 10), percentOf(n, 1)}, a));
        }
    }

    if (a.quick) {
        rep.notes.push_back("bumpy_sphere_2M: skipped by --quick.");
    } else if (selected(a, "bumpy_sphere_2M")) {
        gltflod::TriangleMesh m;
        if (makeProcedural("bumpy_sphere_2M", 2000000, rep, m)) {
            uint32_t n = uint32_t(m.indices.size() / 3);
            rep.meshes.push_back(benchMesh("bumpy_sphere_2M", m, {percentOf(n, 50), percentOf(n, 10), percentOf(n, 1)}, a));
        }
    }
    if (selected(a, "bumpy_sphere_1M")) {
        gltflod::TriangleMesh m;
        if (makeProcedural("bumpy_sphere_1M", 1000000, rep, m)) rep.chain_speed = benchChainSpeed("bumpy_sphere_1M", m, a);
    }

    detectPlaceholders(rep);
    for (const std::string& w : rep.warnings) progress("WARNING: %s", w.c_str());
    std::string md = renderReport(rep, a);
    if (a.out.empty()) {
        std::cout << md;
    } else {
        // bench/bench_pipeline.sh keeps its end-to-end table in the same file between markers;
        // carry that block over so either benchmark can be re-run alone.
        std::string kept;
        {
            std::ifstream old(a.out);
            std::string text((std::istreambuf_iterator<char>(old)), std::istreambuf_iterator<char>());
            size_t b = text.find("<!-- pipeline:begin -->"), e = text.find("<!-- pipeline:end -->");
            if (b != std::string::npos && e != std::string::npos && e > b)
                kept = "\n" + text.substr(b, e - b + strlen("<!-- pipeline:end -->")) + "\n";
        }
        std::ofstream f(a.out);
        f << md << kept;
        if (!f) {
            progress("cannot write %s", a.out.c_str());
            return 1;
        }
        progress("report written to %s", a.out.c_str());
    }
    progress("done");
    return 0;
}
