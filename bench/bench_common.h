// Helpers shared by the benchmarks (bench_simplify.cpp, bench_lods.cpp): formatting, progress on
// stderr, timing, and the machine / compiler / meshoptimizer description for report headers.
#pragma once

#include "gltflod.h"

#include <meshoptimizer.h>
#include <sys/resource.h>
#include <sys/utsname.h>

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

using Clock = std::chrono::steady_clock;

__attribute__((format(printf, 1, 2))) inline std::string strf(const char* fmt, ...) {
    char buf[1024];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof(buf), fmt, ap);
    va_end(ap);
    return buf;
}

inline const Clock::time_point g_start = Clock::now();

// Progress goes to stderr so stdout can carry the Markdown report.
__attribute__((format(printf, 1, 2))) inline void progress(const char* fmt, ...) {
    double s = std::chrono::duration<double>(Clock::now() - g_start).count();
    fprintf(stderr, "[bench %7.1fs] ", s);
    va_list ap;
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
}

inline double msSince(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

inline double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

inline std::string fmtMs(double ms) {
    if (ms < 0) return "–";
    return ms < 10 ? strf("%.2f", ms) : ms < 1000 ? strf("%.1f", ms) : strf("%.0f", ms);
}

inline bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// First "key: value" line of a /proc-style or dpkg-status file, after an optional section marker.
inline std::string fileField(const char* path, const std::string& key, const std::string& section = "") {
    std::ifstream f(path);
    std::string line;
    bool in = section.empty();
    while (std::getline(f, line)) {
        if (!in) {
            in = line == section;
            continue;
        }
        if (!section.empty() && line.empty()) break;
        if (line.compare(0, key.size(), key) == 0) {
            size_t c = line.find(':');
            if (c == std::string::npos) continue;
            size_t b = line.find_first_not_of(" \t", c + 1);
            return b == std::string::npos ? "" : line.substr(b);
        }
    }
    return "";
}

inline std::string compilerVersion() {
#if defined(__clang__)
    return "clang " __clang_version__;
#elif defined(__GNUC__)
    return "GCC " __VERSION__;
#else
    return "unknown compiler";
#endif
}

inline std::string meshoptVersion() {
    std::string s = strf("%d.%d (MESHOPTIMIZER_VERSION %d)", MESHOPTIMIZER_VERSION / 1000,
                         (MESHOPTIMIZER_VERSION % 1000) / 10, MESHOPTIMIZER_VERSION);
    std::string deb = fileField("/var/lib/dpkg/status", "Version", "Package: libmeshoptimizer-dev");
    if (!deb.empty()) s += ", Debian package libmeshoptimizer-dev " + deb;
    return s;
}

// "- CPU: ...", "- Memory: ...", "- OS: ..." lines; threads_note goes in parentheses after the
// hardware thread count.
inline std::string machineLines(const std::string& threads_note) {
    std::string cpu = fileField("/proc/cpuinfo", "model name");
    std::string mem = fileField("/proc/meminfo", "MemTotal");
    double gib = mem.empty() ? 0 : atof(mem.c_str()) / (1024.0 * 1024.0);
    utsname u{};
    uname(&u);
    std::string s;
    s += "- CPU: " + (cpu.empty() ? std::string("unknown") : cpu) +
         strf(", %u hardware threads (%s)\n", std::thread::hardware_concurrency(), threads_note.c_str());
    s += strf("- Memory: %.1f GiB\n", gib);
    s += std::string("- OS: ") + u.sysname + " " + u.release + " " + u.machine + "\n";
    return s;
}

inline std::string utcNow() {
    std::time_t t = std::time(nullptr);
    char buf[64];
    std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M:%S UTC", std::gmtime(&t));
    return buf;
}

inline double peakRssMiB() {
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    return double(ru.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}
