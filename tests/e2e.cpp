// The end-to-end test harness (declarations in e2e.h).
#include "e2e.h"

#include "gltf_oracle.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace e2e {

const std::string kSamples = GLTFLOD_SAMPLES_DIR;
const std::string kModels = GLTFLOD_SHARED_MODELS;

std::string readBytes(const fs::path& path) {
    std::ifstream f(path, std::ios::binary);
    REQUIRE_MESSAGE(f.good(), "cannot read " << path);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
}

void writeBytes(const fs::path& path, const std::string& bytes) {
    std::ofstream f(path, std::ios::binary);
    f.write(bytes.data(), std::streamsize(bytes.size()));
    REQUIRE_MESSAGE(f.good(), "cannot write " << path);
}

std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

// Runs a shell command, capturing stdout and stderr.
Run runShell(const std::string& cmd) {
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    REQUIRE(p != nullptr);
    Run r;
    char buf[4096];
    size_t n;
    while ((n = fread(buf, 1, sizeof(buf), p)) > 0) r.out.append(buf, n);
    int status = pclose(p);
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

Run runCli(const std::string& args) { return runShell(quote(GLTFLOD_CLI_PATH) + " " + args); }

const std::string kPng("\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x01\x00\x00\x00\x01\x08\x02"
                       "\x00\x00\x00\x90\x77\x53\xde\x00\x00\x00\x0c\x49\x44\x41\x54\x78\x9c\x63\xf8\xcf\xc0\x00\x00\x03\x01"
                       "\x01\x00\xc9\xfe\x92\xef\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82",
                       69);

std::set<std::string> listDir(const fs::path& dir) {
    std::set<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
    return names;
}

std::set<std::string> filesUnder(const fs::path& dir) {
    std::set<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) out.insert(e.path().string());
    return out;
}

std::set<std::string> lineSet(const std::string& text) {
    std::set<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) out.insert(line);
    return out;
}

// Runs the CLI on `input` and checks that the input's bytes (all its files) are unchanged.
Run runOn(const std::string& input, const std::string& args) {
    std::vector<std::pair<fs::path, std::string>> before;
    for (const fs::path& f : gltfFiles(input))
        if (fs::exists(f)) before.emplace_back(f, readBytes(f));
    Run r = runCli(quote(input) + " " + args);
    for (const auto& file : before)  // not a structured binding: clang 14 cannot capture those
        CHECK_MESSAGE(readBytes(file.first) == file.second, "gltf-lod changed its input " << file.first);
    return r;
}

std::string ext(const std::string& path) { return fs::path(path).extension().string(); }

// The Node.js test tools (tests/*.mjs) find their npm modules in $GLTF_VALIDATOR_DIR (a folder
// holding node_modules/) or else the build dir.
std::string nodeToolCommand(const char* script) {
    const char* dir = getenv("GLTF_VALIDATOR_DIR");
    return "node " + quote(script) + " --modules " + quote(dir && *dir ? dir : GLTFLOD_VALIDATOR_MODULES);
}

std::string validatorCommand() { return nodeToolCommand(GLTFLOD_VALIDATOR); }

// Whether a tool's --probe succeeds, asked once per tool (*cache: -1 unknown, 0 no, 1 yes). CI sets
// GLTFLOD_REQUIRE_VALIDATOR: there a missing tool is a failure, not a skip.
bool toolAvailable(int* cache, const std::string& command, const char* what, const char* skipped) {
    if (*cache < 0) {
        Run r = runShell(command + " --probe");
        *cache = r.code == 0;
        const std::string tool = what, checks = skipped;  // doctest prints a const char* as a pointer
        if (!*cache && getenv("GLTFLOD_REQUIRE_VALIDATOR")) FAIL_CHECK(tool << " is required but unavailable: " << r.out);
        if (!*cache) MESSAGE("skipping " << checks << ": " << tool << " is missing (" << r.out << ")");
    }
    return *cache == 1;
}

bool validatorAvailable() {
    static int available = -1;
    return toolAvailable(&available, validatorCommand(), "the Khronos validator (node, npm gltf-validator)", "the validator checks");
}

// Validates files in one node run; returns one entry per file (empty when the validator is absent).
std::vector<Validation> validate(const std::vector<std::string>& files) {
    std::vector<Validation> result;
    if (!validatorAvailable() || files.empty()) return result;
    std::string cmd = validatorCommand() + " --max-messages 20";
    for (const std::string& f : files) cmd += " " + quote(f);
    Run r = runShell(cmd);
    std::istringstream lines(r.out);
    std::string line;
    size_t at = 0;
    result.resize(files.size());
    while (std::getline(lines, line)) {
        if (at < files.size() && line.compare(0, files[at].size() + 1, files[at] + ":") == 0) {
            ++at;
            int e = -1, w = -1;
            sscanf(line.c_str() + files[at - 1].size() + 1, " errors %d, warnings %d", &e, &w);
            result[at - 1].errors = e;
            result[at - 1].warnings = w;
        } else if (at > 0 && line.compare(0, 15, "  error codes: ") == 0) {
            std::istringstream codes(line.substr(15));
            std::string c;
            while (codes >> c) result[at - 1].codes.insert(c);
        }
        if (at > 0) result[at - 1].text += line + "\n";
    }
    REQUIRE_MESSAGE(at == files.size(), "validator output not understood:\n" << r.out);
    return result;
}

bool corpusPresent(const std::string& path) {
    if (fs::exists(path)) return true;
    if (getenv("GLTFLOD_REQUIRE_CORPUS")) FAIL_CHECK(path << " is absent, and GLTFLOD_REQUIRE_CORPUS requires the corpus");
    else MESSAGE("skipping: " << path << " is absent");
    return false;
}

std::vector<std::string> corpusModels() {
    std::vector<std::string> models;
    if (!corpusPresent()) return models;
    for (const auto& e : fs::recursive_directory_iterator(kModels)) {
        std::string p = e.path().string();
        if (e.is_regular_file() && (ext(p) == ".glb" || ext(p) == ".gltf")) models.push_back(p);
    }
    std::sort(models.begin(), models.end());
    return models;
}

size_t declaredTriangles(const std::string& model) {
    Gltf g(model);
    size_t n = 0;
    for (const Json& mesh : g.arr("meshes"))
        for (const Json& p : mesh.value("primitives", Json::array())) {
            int mode = p.value("mode", 4);
            const Json& attrs = p.value("attributes", Json::object());
            size_t count = 0;
            if (p.contains("indices")) count = g.doc["accessors"].at(p["indices"].get<size_t>()).value("count", size_t(0));
            else if (attrs.contains("POSITION")) count = g.doc["accessors"].at(attrs["POSITION"].get<size_t>()).value("count", size_t(0));
            if (mode == 4) n += count / 3;
            else if ((mode == 5 || mode == 6) && count >= 3) n += count - 2;
        }
    return n;
}

void checkValid(const std::vector<std::string>& outputs) {
    std::vector<Validation> v = validate(outputs);
    for (size_t i = 0; i < v.size(); ++i) CHECK_MESSAGE(v[i].errors == 0, v[i].text);
}

void checkNoNewErrors(const Validation& in, const Validation& out, const std::string& what) {
    INFO(what << "\ninput: " << in.text << "output: " << out.text);
    for (const std::string& code : out.codes) CHECK_MESSAGE(in.codes.count(code), "new validator error " << code);
    if (in.errors == 0) CHECK(out.errors == 0);
}

void checkValidLikeInput(const std::vector<std::vector<std::string>>& sets) {
    std::vector<std::string> all;
    for (const auto& s : sets) all.insert(all.end(), s.begin(), s.end());
    std::vector<Validation> v = validate(all);
    if (v.empty()) return;
    size_t at = 0;
    for (const auto& s : sets) {
        for (size_t k = 1; k < s.size(); ++k) checkNoNewErrors(v[at], v[at + k], s[k]);
        at += s.size();
    }
}

std::string levelFilePath(const std::string& output, size_t k) {
    if (k == 0) return output;
    size_t dot = output.rfind('.');
    return output.substr(0, dot) + "_LOD" + std::to_string(k) + output.substr(dot);
}

std::string sample(const char* name) { return kSamples + "/" + name; }

}  // namespace e2e
