// The end-to-end test harness shared by test_pipeline.cpp (LOD checks) and test_compress.cpp
// (compression checks): files, processes, temporary folders, and the Node.js tools (the Khronos
// validator, the independent Draco and meshopt decoders). A missing tool skips its checks with a
// MESSAGE, or fails them under GLTFLOD_REQUIRE_VALIDATOR (CI).
#pragma once

#include <doctest/doctest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

namespace e2e {

namespace fs = std::filesystem;
using Json = nlohmann::json;

extern const std::string kSamples;  // samples/
extern const std::string kModels;   // the shared model corpus (GLTFLOD_SHARED_MODELS)

// ---- Files, processes, temporary folders ----

std::string readBytes(const fs::path& path);
void writeBytes(const fs::path& path, const std::string& bytes);
std::string quote(const std::string& s);

struct Run {
    int code = -1;
    std::string out;  // stdout and stderr together
};

// Runs a shell command, capturing stdout and stderr.
Run runShell(const std::string& cmd);
Run runCli(const std::string& args);

struct TempDir {
    fs::path path;
    TempDir() {
        std::string tmpl = (fs::temp_directory_path() / "gltflod_e2e_XXXXXX").string();
        REQUIRE(mkdtemp(tmpl.data()) != nullptr);
        path = tmpl;
    }
    ~TempDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
    std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::set<std::string> listDir(const fs::path& dir);
// A valid 1x1 RGB PNG, for tests that need an image file.
extern const std::string kPng;
// Every regular file under dir, recursively, as full paths.
std::set<std::string> filesUnder(const fs::path& dir);
// The lines of text, as a set (the output of --print-outputs).
std::set<std::string> lineSet(const std::string& text);
// Runs the CLI on `input` and checks that the input's bytes (all its files) are unchanged.
Run runOn(const std::string& input, const std::string& args);
std::string ext(const std::string& path);

// ---- The shared model corpus ----
//
// Cases that need ../shared/models (GLTFLOD_SHARED_MODELS) or an external tool for their main
// checks are in the doctest suite "corpus", run by the ctest entry gltflod_corpus; gltflod_tests
// runs the rest. Where the corpus is absent they skip with a MESSAGE, but under
// GLTFLOD_REQUIRE_CORPUS (.ci/run sets it) an absent corpus is a failure.

// Whether `path` (a corpus file or folder; default the corpus) exists; when not: a MESSAGE, or a
// failed check under GLTFLOD_REQUIRE_CORPUS.
bool corpusPresent(const std::string& path = kModels);
// Every .glb and .gltf of the corpus, sorted (none when it is absent: see corpusPresent).
std::vector<std::string> corpusModels();
// The triangles a model's primitives declare (the count of their indices or POSITION accessor;
// compressed inputs declare it too), over every mesh. It picks the models on which the checks that
// repeat a whole run (--emit variants, the lazy guard's reference, every codec) go: CI's time is
// mostly the big scans' simplification, and what those checks test (the glTF layer, the guard's
// bounds, the codecs) does not grow with the triangle count. Every model still gets the plain run.
size_t declaredTriangles(const std::string& model);
// The largest declaredTriangles of a model that gets every repeated-run check.
constexpr size_t kRepeatedRunTriangles = 30000;

// ---- The samples (test_pipeline.cpp holds their list) ----

std::string sample(const char* name);
std::vector<std::string> sampleFiles();
bool samplesPresent();

// ---- The Node.js tools ----

// The Node.js test tools (tests/*.mjs) find their npm modules in $GLTF_VALIDATOR_DIR (a folder
// holding node_modules/) or else the build dir.
std::string nodeToolCommand(const char* script);
std::string validatorCommand();
// Whether a tool's --probe succeeds, asked once per tool (*cache: -1 unknown, 0 no, 1 yes). CI sets
// GLTFLOD_REQUIRE_VALIDATOR: there a missing tool is a failure, not a skip.
bool toolAvailable(int* cache, const std::string& command, const char* what, const char* skipped);
bool validatorAvailable();

struct Validation {
    int errors = -1, warnings = -1;
    std::set<std::string> codes;  // distinct error codes
    std::string text;             // the script's lines for this file
};

// Validates files in one node run; returns one entry per file (empty when the validator is absent).
std::vector<Validation> validate(const std::vector<std::string>& files);
// Every output validates without errors.
void checkValid(const std::vector<std::string>& outputs);
// An output's validation against its input's: no error the input does not have already, and
// none at all when the input has none. `what` names the output in the failure.
void checkNoNewErrors(const Validation& in, const Validation& out, const std::string& what);
// The validator on every file of each set (its input first, then outputs), checkNoNewErrors on
// each output; nothing when the validator is absent.
void checkValidLikeInput(const std::vector<std::vector<std::string>>& sets);
// --emit files: level k's file beside `output` (<stem>_LOD<k><ext>; `output` itself for k = 0).
std::string levelFilePath(const std::string& output, size_t k);

// The bad-input suites' check that each case's input shows its validator error code, in one
// validator run: runs[i]->input is the input of cases[i], whose code and fragment name it.
template <typename Runs, typename Cases>
void checkInputCodes(const Runs& runs, const Cases& cases) {
    std::vector<std::string> inputs;
    for (const auto& c : runs) inputs.push_back(c->input);
    std::vector<Validation> v = validate(inputs);
    for (size_t i = 0; i < v.size(); ++i)
        CHECK_MESSAGE(v[i].codes.count(cases[i].code), cases[i].fragment << " (" << cases[i].code << "): " << v[i].text);
}

}  // namespace e2e
