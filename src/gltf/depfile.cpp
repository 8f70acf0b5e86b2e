// Dependency output for build systems: the files a run reads, Make-syntax depfiles as clang writes
// them (Ninja and GNU make read the same text), the sorted list for build systems without
// depfiles, and the atomic file write the depfile and the report go through.
#include "document.h"

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <dirent.h>
#include <fstream>
#include <iterator>
#include <set>
#include <stdlib.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <unistd.h>

namespace gltflod {
namespace {

uint32_t le32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }

}  // namespace

// The JSON of a .gltf, or of a GLB's first chunk; only what finding the URIs needs (readDocument
// checks the rest when the file is processed).
Json readJsonOnly(const std::string& path) {
    std::vector<uint8_t> data;
    std::string why = readRegularFile(path, defaultMaxMemory(), "the --max-memory default", &data);
    if (!why.empty()) throw Error(ErrorKind::Input, why);
    std::string bytes(data.begin(), data.end());
    const char* begin = bytes.data();
    const char* end = bytes.data() + bytes.size();
    if (bytes.size() >= 4 && memcmp(begin, "glTF", 4) == 0) {
        const uint8_t* p = reinterpret_cast<const uint8_t*>(begin);
        if (bytes.size() < 20 || le32(p + 16) != 0x4E4F534A) fail(ErrorKind::Input, path, "", "the first GLB chunk is not JSON");
        size_t length = le32(p + 12);
        if (length > bytes.size() - 20) fail(ErrorKind::Input, path, "", "GLB chunk runs past the end of the file");
        begin += 20;
        end = begin + length;
    }
    Json json = parseJsonText(path, begin, end);
    if (!json.is_object()) fail(ErrorKind::Input, path, "", "the JSON is not an object");
    return json;
}

// A path as a message shows it: control characters as escapes.
std::string visible(const std::string& path) {
    std::string out;
    for (char c : path) {
        if (c == '\n') out += "\\n";
        else if (c == '\r') out += "\\r";
        else if (c == 0) out += "\\0";
        else out += c;
    }
    return out;
}


std::vector<std::string> documentDependencies(const std::string& path, const Json& json) {
    const std::string dir = folderOf(path);
    std::vector<std::string> deps = {path};
    for (const char* key : {"buffers", "images"}) {
        const Json* list = member(json, key);
        if (!list || !list->is_array()) continue;
        for (const Json& entry : *list) {
            const Json* uri = member(entry, "uri");
            if (!uri || !uri->is_string()) continue;
            const std::string u = uri->get<std::string>();
            std::string file;
            // Resolved as the reader resolves it (uriFile), so the depfile names the file it reads.
            if (u.compare(0, 5, "data:") == 0 || !uriFile(dir, u, &file).empty()) continue;
            deps.push_back(file);
        }
    }
    // Duplicates out, first occurrence kept.
    std::vector<std::string> unique;
    std::set<std::string> seen;
    for (std::string& d : deps)
        if (seen.insert(d).second) unique.push_back(std::move(d));
    return unique;
}

std::vector<std::string> listDependencies(const std::string& input, const std::string& config) {
    std::vector<std::string> deps = documentDependencies(input, readJsonOnly(input));
    if (!config.empty() && std::find(deps.begin(), deps.end(), config) == deps.end()) deps.push_back(config);
    return deps;
}

std::string makeEscape(const std::string& path) {
    std::string out;
    out.reserve(path.size() + 8);
    for (size_t i = 0; i < path.size(); ++i) {
        char c = path[i];
        if (c == '\n' || c == '\r' || c == 0)
            fail(ErrorKind::Input, visible(path), "", "a file name with a line break or NUL cannot be written to a depfile");
        if (c == ' ' || c == '\t') {
            // The backslashes directly before it are doubled, then one escapes the blank.
            for (size_t j = i; j > 0 && path[j - 1] == '\\'; --j) out += '\\';
            out += '\\';
        } else if (c == '#') {
            out += '\\';
        } else if (c == '$') {
            out += '$';
        }
        out += c;
    }
    return out;
}

std::string depfileText(const std::string& target, const std::vector<std::string>& deps, bool phony) {
    std::string text = makeEscape(target) + ":";
    for (const std::string& d : deps) text += " \\\n  " + makeEscape(d);
    text += "\n";
    if (phony)
        for (size_t i = 1; i < deps.size(); ++i) text += makeEscape(deps[i]) + ":\n";
    return text;
}

std::string dependencyListText(std::vector<std::string> deps) {
    std::sort(deps.begin(), deps.end());
    deps.erase(std::unique(deps.begin(), deps.end()), deps.end());
    std::string text;
    for (const std::string& d : deps) {
        if (d.find_first_of(std::string("\n\r\0", 3)) != std::string::npos)
            fail(ErrorKind::Input, visible(d), "", "a file name with a line break or NUL cannot be listed one per line");
        text += d + "\n";
    }
    return text;
}

namespace {

// Fixed storage, so that the signal handler only reads memory (no allocation, no locks).
constexpr size_t kTempSlots = 64, kTempPathMax = 4096;
std::atomic<int> temp_state[kTempSlots];  // 0 free, 1 being filled, 2 registered
char temp_path[kTempSlots][kTempPathMax];

extern "C" void removeTempFilesAndDie(int sig) {
    for (size_t i = 0; i < kTempSlots; ++i)
        if (temp_state[i].load() == 2) unlink(temp_path[i]);
    // Then the registered folders (the stdin/stdout spool), now empty: rmdir fails on the files
    // already gone, and the order of the slots does not matter.
    for (size_t i = 0; i < kTempSlots; ++i)
        if (temp_state[i].load() == 2) rmdir(temp_path[i]);
    signal(sig, SIG_DFL);
    raise(sig);
}

}  // namespace

int registerTempFile(const char* path) {
    size_t n = strlen(path);
    if (n >= kTempPathMax) return -1;
    for (size_t i = 0; i < kTempSlots; ++i) {
        int expected = 0;
        if (!temp_state[i].compare_exchange_strong(expected, 1)) continue;
        memcpy(temp_path[i], path, n + 1);
        temp_state[i].store(2);
        return int(i);
    }
    return -1;
}

void unregisterTempFile(int slot) {
    if (slot >= 0) temp_state[size_t(slot)].store(0);
}

void installTemporaryFileCleanup() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) {
        struct sigaction sa;
        memset(&sa, 0, sizeof(sa));
        sa.sa_handler = removeTempFilesAndDie;
        sigemptyset(&sa.sa_mask);
        sigaction(sig, &sa, nullptr);
    }
}

namespace {

// The PID in a temporary file's name for `prefix` ("<final>.tmp-"): "<prefix><pid>-XXXXXX", 0 when
// the name is not one of those (another file, or an older gltf-lod's "<prefix>XXXXXX").
pid_t tempFilePid(const std::string& name, const std::string& prefix) {
    if (name.compare(0, prefix.size(), prefix) != 0) return 0;
    size_t at = prefix.size(), end = at;
    while (end < name.size() && end - at < 10 && isdigit(static_cast<unsigned char>(name[end]))) ++end;
    if (end == at || end >= name.size() || name[end] != '-' || name.size() - end - 1 != 6) return 0;
    long pid = strtol(name.c_str() + at, nullptr, 10);
    return pid > 0 && pid <= 0x7fffffff ? pid_t(pid) : 0;
}

// A SIGKILL (or a crash) leaves its temporary files: those of `final_path` whose process is gone
// (kill(pid, 0) fails with ESRCH) are removed before a new one is made. A live PID's file is kept,
// as it may be a write in progress of another run (EPERM: alive, another user's).
void removeStaleTempFiles(const std::string& final_path) {
    const std::string dir = folderOf(final_path), prefix = final_path.substr(dir.size()) + ".tmp-";
    DIR* d = opendir(dir.empty() ? "." : dir.c_str());
    if (!d) return;
    std::vector<std::string> stale;
    while (const dirent* e = readdir(d)) {
        pid_t pid = tempFilePid(e->d_name, prefix);
        if (pid == 0 || pid == getpid()) continue;
        if (kill(pid, 0) != 0 && errno == ESRCH) stale.push_back(dir + e->d_name);
    }
    closedir(d);
    for (const std::string& f : stale) {
        struct stat st;
        if (lstat(f.c_str(), &st) == 0 && S_ISREG(st.st_mode)) unlink(f.c_str());
    }
}

}  // namespace

int createTempFile(const std::string& final_path, std::string* made) {
    removeStaleTempFiles(final_path);
    std::string pattern = final_path + ".tmp-" + std::to_string(long(getpid())) + "-XXXXXX";
    std::vector<char> name(pattern.begin(), pattern.end());
    name.push_back(0);
    int fd = mkstemp(name.data());
    if (fd < 0) fail(ErrorKind::Output, final_path, "", std::string("cannot create a file in its folder (") + strerror(errno) + ")");
    *made = name.data();
    return fd;
}

void writeFileAtomically(const std::string& path, const std::string& text) {
    std::string temp;
    int fd = createTempFile(path, &temp);
    std::vector<char> name(temp.begin(), temp.end());
    name.push_back(0);
    const int slot = registerTempFile(name.data());
    size_t done = 0;
    while (done < text.size()) {
        ssize_t n = ::write(fd, text.data() + done, text.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        done += size_t(n);
    }
    bool ok = done == text.size() && close(fd) == 0;
    if (!ok) {
        remove(name.data());
        unregisterTempFile(slot);
        fail(ErrorKind::Output, path, "", "write failed (disk full?)");
    }
    mode_t mask = umask(0);
    umask(mask);
    chmod(name.data(), 0666 & ~mask);
    if (rename(name.data(), path.c_str()) != 0) {
        int err = errno;
        remove(name.data());
        unregisterTempFile(slot);
        fail(ErrorKind::Output, path, "", std::string("cannot rename the temporary file (") + strerror(err) + ")");
    }
    unregisterTempFile(slot);
}

}  // namespace gltflod
