// A command-line run: the inputs (a list, @list files), one output per input, process() on each in
// order with every failure kept to its file, the report (one object, or one array for a batch),
// and the depfiles, written last and only for the files that succeeded.
#include "config.h"
#include "document.h"
#include "lod.h"

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <algorithm>
#include <mutex>
#include <new>

namespace gltflod {
namespace {

std::string stemOf(const std::string& path) {
    size_t slash = path.find_last_of('/');
    std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    size_t dot = name.find_last_of('.');
    return dot == std::string::npos || dot == 0 ? name : name.substr(0, dot);
}

// The depfile of one output, "" when none is asked for.
std::string depfileFor(const RunOptions& o, const std::string& output) {
    if (!o.depfile.empty()) return o.depfile;
    if (o.depfile_per_output) return output + ".d";
    return "";
}

void checkRunOptions(const RunOptions& o) {
    auto usage = [](const std::string& what) { throw Error(ErrorKind::Usage, what); };
    if (o.inputs.empty()) usage("no input file");
    if (o.inputs.size() > 1) {
        if (!o.output.empty()) usage("-o takes one input; with several inputs use --out-dir");
        if (!o.depfile.empty()) usage("--depfile takes one input; with several inputs use -MD (one depfile per output)");
        if (!o.depfile_target.empty()) usage("--depfile-target takes one input");
    }
    if (!o.output.empty() && !o.out_dir.empty()) usage("-o and --out-dir cannot be combined");
    // "-": standard input or output, a .glb without files beside it.
    if (std::find(o.inputs.begin(), o.inputs.end(), "-") != o.inputs.end()) {
        if (o.inputs.size() > 1) usage("- (standard input) takes one input");
        if (o.output.empty()) usage("reading standard input (-) needs -o FILE or -o - (standard output)");
        if (!o.depfile.empty() || o.depfile_per_output) usage("a depfile cannot list standard input (-)");
    }
    if (o.output == "-") {
        if (!o.format.empty() && o.format != "glb") usage("standard output (-o -) takes --format glb only");
        if (!o.lod.images.empty() && o.lod.images != "embed") usage("standard output (-o -) takes --images embed only");
        if (o.lod.emit == "files") usage("--emit files writes several files: not to standard output (-o -)");
        if (!o.depfile.empty() || o.depfile_per_output) usage("a depfile cannot name standard output (-o -) as its target");
    }
    if (!o.format.empty() && o.format != "glb" && o.format != "gltf") usage("--format must be glb or gltf, not " + o.format);
    if (!o.output.empty() && o.output != "-" && !o.format.empty() && !endsWith(o.output, ("." + o.format).c_str()))
        usage("--format " + o.format + " does not match the output " + o.output);
    if (!o.depfile.empty() && o.depfile_per_output) usage("--depfile and -MD cannot be combined");
    if ((o.depfile_phony || !o.depfile_target.empty()) && o.depfile.empty() && !o.depfile_per_output)
        usage("--depfile-target and --depfile-phony need --depfile or -MD");
    // Two inputs must not write one output (DIR/a.glb from a/x.glb and b/x.glb).
    std::map<std::string, std::string> seen;
    for (const std::string& in : o.inputs) {
        std::string out = outputPathFor(o, in);
        auto [it, fresh] = seen.emplace(out, in);
        if (!fresh) usage("the inputs " + it->second + " and " + in + " would both write " + out);
    }
}

std::string canonicalPath(const std::string& p) {
    std::error_code ec;
    std::filesystem::path c = std::filesystem::weakly_canonical(std::filesystem::absolute(p, ec), ec);
    return ec ? p : c.string();
}

// The files a run on `input` reads, canonical: the input, its buffers and images, the config.
// Only the input itself when its JSON cannot be read (processing it reports why).
std::set<std::string> inputsOf(const RunOptions& o, const std::string& input) {
    std::set<std::string> out = {canonicalPath(input)};
    if (!o.lod.config.empty()) out.insert(canonicalPath(o.lod.config));
    try {
        for (const std::string& d : listDependencies(input, o.lod.config)) out.insert(canonicalPath(d));
    } catch (const Error&) {
    }
    return out;
}

// The files one input's run writes, found from its JSON alone: {path, what} for the output, its
// .bin, the depfile, the report, the copied images and, with --emit files, each level's file
// (levelFileCount, as the run counts them) and its .bin, and a .gltf's shared .bin.
std::vector<std::pair<std::string, std::string>> filesWritten(const RunOptions& o, const std::string& input, const Json& json,
                                                              const std::string& output, const std::string& depfile,
                                                              const std::string& report) {
    std::vector<std::pair<std::string, std::string>> written = {{output, "the output"}};  // path, what
    // A .gltf's .bin: the writer's name for it, unless an image has that name (it then picks another).
    auto addBin = [&](const std::string& gltf, const std::string& what) {
        if (!endsWith(gltf, ".gltf")) return;
        std::string bin = gltf.substr(0, gltf.size() - 5) + ".bin", bin_name = bin.substr(folderOf(bin).size());
        bool taken = false;
        if (const Json* images = member(json, "images"); images && images->is_array())
            for (const Json& im : *images)
                if (const Json* uri = member(im, "uri")) taken |= uri->is_string() && uriToPath(uri->get<std::string>()) == bin_name;
        if (!taken) written.emplace_back(bin, what);
    };
    addBin(output, "the output's .bin");
    if (!depfile.empty()) written.emplace_back(depfile, "the depfile");
    if (!report.empty()) written.emplace_back(report, "the report");
    if (json.is_object()) {
        for (const auto& copy : plannedImageCopies(input, json, output, imagesMode(o.lod.images, output)))
            written.emplace_back(copy.second, "a copied image");
        // The level files share the copied images (one folder), and each has its own .bin; a .gltf
        // output's files also share one buffer file (writeLevelFiles writes it, empty or not).
        const size_t levels = levelFileCount(resolveConfig(o.lod), input, json);
        if (levels > 0 && endsWith(output, ".gltf")) written.emplace_back(sharedBufferPath(output, json), "the level files' shared .bin");
        for (size_t k = 1; k <= levels; ++k) {
            const std::string level = levelFilePath(output, k);
            written.emplace_back(level, "a level file (--emit files)");
            addBin(level, "a level file's .bin");
        }
    }
    return written;
}

Json readJsonOrNull(const std::string& input) {
    try {
        return readJsonOnly(input);
    } catch (const Error&) {
        return Json();  // reported when the file is processed; the paths given are still compared
    }
}

// Before anything is written: the files one input's run writes (filesWritten) are distinct paths,
// and none is a file any input of the run reads. Otherwise a usage error (exit 1): `--depfile
// IN.glb` would replace the input, `--report o.bin` be lost.
void checkOutputPaths(const RunOptions& o, const std::string& input, const std::string& output, const std::string& depfile,
                      const std::string& report, const std::set<std::string>& inputs) {
    const auto written = filesWritten(o, input, readJsonOrNull(input), output, depfile, report);
    std::map<std::string, std::string> seen;  // canonical path -> what
    for (const auto& [path, what] : written) {
        std::string c = canonicalPath(path);
        if (inputs.count(c)) fail(ErrorKind::Usage, path, "", what + " would overwrite a file the run reads (of " + input + ")");
        auto [it, fresh] = seen.emplace(c, what);
        if (!fresh && !(what == "a copied image" && it->second == what))  // one image file used twice
            fail(ErrorKind::Usage, path, "", "is both " + it->second + " and " + what);
    }
}

// Two inputs of a batch must not write one file: besides the outputs (checkRunOptions), one's
// .bin, depfile, level file or shared .bin may be another's (o_shared.gltf's .bin is o.gltf's
// shared .bin with --emit files; o_LOD1.glb is o.glb's level file), and the second to write it
// would replace the first's. Checked from the JSON alone (filesWritten), before any work; copied
// images are checkImageCopies' (one image file copied for several inputs is fine).
void checkBatchOutputs(const RunOptions& o) {
    if (o.inputs.size() < 2) return;
    std::map<std::string, std::pair<std::string, std::string>> writer;  // canonical path -> {input, what}
    for (const std::string& in : o.inputs) {
        const std::string out = outputPathFor(o, in);
        for (const auto& [path, what] : filesWritten(o, in, readJsonOrNull(in), out, depfileFor(o, out), "")) {
            if (what == "a copied image") continue;
            auto [it, fresh] = writer.emplace(canonicalPath(path), std::make_pair(in, what));
            if (!fresh && it->second.first != in)
                throw Error(ErrorKind::Usage, "the inputs " + it->second.first + " and " + in + " would both write " + path + " (" +
                                                  it->second.second + " of " + it->second.first + ", " + what + " of " + in + ")");
        }
    }
}

// A failed file leaves no previous output behind, as a compiler removes its -o file: a build
// system would otherwise take the old output for up to date. Never a file the run reads, and a
// depfile only when it is one: a file that starts with its own target's rule.
void removeStaleOutputs(const std::set<std::string>& inputs, const std::vector<std::string>& paths) {
    for (const std::string& p : paths) {
        std::error_code ec;
        if (p.empty() || inputs.count(canonicalPath(p)) || !std::filesystem::is_regular_file(p, ec)) continue;
        std::remove(p.c_str());
    }
}

// The stale outputs of the files that failed (not after a usage error: among them, an output path
// that is one of the input's files): every file the run would have written for them
// (filesWritten: the output, its .bin, copied images, level files, `report`), but never a file any
// input of the run reads, nor one that a file which succeeded wrote (two inputs may share a
// copied image). When a failed file's JSON cannot be read, only its output and the report: its
// .bin and images are not known. The depfiles are removeStaleDepfile's.
void removeFailedFilesOutputs(const RunOptions& o, const std::vector<FileRun>& files, const std::string& report) {
    auto failed = [](const FileRun& f) { return f.exit_code != 0 && f.exit_code != int(ErrorKind::Usage); };
    if (std::none_of(files.begin(), files.end(), failed)) return;
    std::set<std::string> reads, kept;  // canonical
    std::vector<std::string> stale;
    for (const FileRun& f : files) {
        const std::set<std::string> in = inputsOf(o, f.input);
        reads.insert(in.begin(), in.end());
        if (f.exit_code != 0 && !failed(f)) continue;
        const Json json = readJsonOrNull(f.input);
        std::vector<std::pair<std::string, std::string>> written = {{f.output, "the output"}, {report, "the report"}};
        try {
            if (json.is_object()) written = filesWritten(o, f.input, json, f.output, "", report);
        } catch (const Error&) {
            // The config gone since the run began: the output and the report, as when the JSON is unreadable.
        }
        for (const auto& w : written) {
            if (f.exit_code == 0) kept.insert(canonicalPath(w.first));
            else stale.push_back(w.first);
        }
    }
    std::vector<std::string> remove;
    for (const std::string& p : stale)
        if (!kept.count(canonicalPath(p))) remove.push_back(p);
    removeStaleOutputs(reads, remove);
}

void removeStaleDepfile(const std::set<std::string>& inputs, const std::string& depfile) {
    std::error_code ec;
    if (depfile.empty() || inputs.count(canonicalPath(depfile)) || !std::filesystem::is_regular_file(depfile, ec)) return;
    std::vector<uint8_t> text;
    if (!readRegularFile(depfile, kMaxSmallFileBytes, "the depfile limit", &text).empty()) return;
    // A Make rule: "target: dependencies" on its first line (a previous -MT may have named
    // another target). Anything else is not a depfile gltf-lod wrote.
    auto eol = std::find(text.begin(), text.end(), uint8_t('\n'));
    if (std::find(text.begin(), eol, uint8_t(':')) != eol) std::remove(depfile.c_str());
}

// The report of one file as JSON, with its exit code (and message when it failed).
Json fileReportJson(const FileRun& f) {
    Json j;
    if (f.exit_code == 0) {
        // reportJson is the one serialization of a LodReport; parsed back to be an array element.
        j = Json::parse(reportJson(f.report));
    } else {
        j = reportHeader();
        j["input"] = f.input;
        j["output"] = f.output;
        j["error"] = f.error;
    }
    j["exit_code"] = f.exit_code;
    return j;
}

// Before any work: --out-dir is created, and the folder of every output, depfile and the report
// must exist, so that a typo fails at once rather than after the simplification.
void prepareOutputFolders(const RunOptions& o) {
    if (!o.out_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(o.out_dir, ec);
        if (ec || !std::filesystem::is_directory(o.out_dir, ec))
            fail(ErrorKind::Output, o.out_dir, "", "cannot create the --out-dir folder" + (ec ? ": " + ec.message() : std::string()));
    }
    auto check = [](const std::string& file) {
        std::string dir = folderOf(file);
        std::error_code ec;
        if (!file.empty() && !dir.empty() && !std::filesystem::is_directory(dir, ec))
            fail(ErrorKind::Output, file, "", "the folder " + dir + " does not exist");
    };
    for (const std::string& in : o.inputs) {
        std::string out = outputPathFor(o, in);
        check(out);
        check(depfileFor(o, out));
    }
    check(o.report);
}

// Copied images (--images copy, the default for .gltf outputs, and what embed cannot embed): two
// different files must not be copied onto one path (two inputs' Texture.png into one --out-dir: one
// asset would show the other's texture), checked before anything is written. One file shared by
// several inputs is fine.
void checkImageCopies(const RunOptions& o) {
    std::map<std::string, std::pair<std::string, std::string>> source_of;  // destination -> {source, input}
    for (const std::string& in : o.inputs) {
        std::string out = outputPathFor(o, in);
        Json json;
        try {
            json = readJsonOnly(in);
        } catch (const Error&) {
            continue;  // reported when the file is processed
        }
        for (const auto& [from, to] : plannedImageCopies(in, json, out, imagesMode(o.lod.images, out))) {
            std::error_code ec;
            std::string dest = std::filesystem::weakly_canonical(to, ec).string();
            std::string src = std::filesystem::weakly_canonical(from, ec).string();
            auto [it, fresh] = source_of.emplace(dest, std::make_pair(src, in));
            if (!fresh && it->second.first != src)
                throw Error(ErrorKind::Usage, "the inputs " + it->second.second + " and " + in + " would both copy an image to " + to +
                                                  " (" + it->second.first + " and " + src +
                                                  "); use --images embed or keep, or separate output folders");
        }
    }
}

}  // namespace

std::vector<std::string> expandInputs(const std::vector<std::string>& args) {
    std::vector<std::string> out;
    for (const std::string& a : args) {
        if (a.size() < 2 || a[0] != '@') {
            out.push_back(a);
            continue;
        }
        // A regular file of bounded size, or it is refused before it is read: @/dev/zero would
        // grow without end and @FIFO would block.
        std::string list = a.substr(1);
        std::vector<uint8_t> bytes;
        std::string why = readRegularFile(list, kMaxSmallFileBytes, "the list file limit", &bytes);
        if (!why.empty()) throw Error(ErrorKind::Input, why + " (the list file " + a + ")");
        std::string text(bytes.begin(), bytes.end());
        for (size_t pos = 0; pos < text.size();) {
            size_t eol = text.find('\n', pos);
            if (eol == std::string::npos) eol = text.size();
            std::string line = text.substr(pos, eol - pos);
            pos = eol + 1;
            while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
            size_t start = line.find_first_not_of(" \t");
            if (start == std::string::npos || line[start] == '#') continue;
            out.push_back(line.substr(start));
        }
    }
    return out;
}

std::string outputPathFor(const RunOptions& o, const std::string& input) {
    if (!o.output.empty()) return o.output;
    if (!o.out_dir.empty()) {
        std::string dir = o.out_dir;
        if (dir.back() != '/') dir += '/';
        return dir + stemOf(input) + "." + (o.format.empty() ? std::string("glb") : o.format);
    }
    std::string out = defaultOutputPath(input);
    if (!o.format.empty()) out = out.substr(0, out.find_last_of('.') + 1) + o.format;
    return out;
}

// A file's entry of a run: its input and the paths the run writes for it.
static FileRun fileRunFor(const RunOptions& o, const std::string& input) {
    FileRun f;
    f.input = input;
    f.output = outputPathFor(o, input);
    f.depfile = depfileFor(o, f.output);
    return f;
}

static RunResult runFiles(const RunOptions& options, const std::function<void(const FileRun&)>& on_file) {
    resolveConfig(options.lod);  // a bad config is one usage error, before any file
    try {
        prepareOutputFolders(options);
        checkImageCopies(options);
        checkBatchOutputs(options);
    } catch (const Error&) {
        // Nothing is processed, and a failed run leaves no depfile: the stale ones go too.
        for (const std::string& in : options.inputs) {
            std::string out = outputPathFor(options, in);
            removeStaleDepfile(inputsOf(options, in), depfileFor(options, out));
        }
        throw;
    }
    RunResult result;
    bool want_depfile = !options.depfile.empty() || options.depfile_per_output;
    // --jobs is shared: up to `jobs` files at once, each simplifying its meshes on its share of the
    // threads (the output does not depend on either). Results are reported in input order.
    const size_t n = options.inputs.size();
    unsigned jobs = threadCount(options.lod.jobs);
    unsigned file_workers = unsigned(std::min<size_t>(jobs, n));
    unsigned mesh_jobs = std::max(1u, jobs / std::max(1u, file_workers));
    std::vector<FileRun> files(n);
    std::vector<uint8_t> done(n, 0);
    size_t next_reported = 0;
    std::mutex mutex;
    parallelFor(n, file_workers, [&](size_t i) {
        const std::string& input = options.inputs[i];
        FileRun& f = files[i];
        f = fileRunFor(options, input);
        LodOptions lod = options.lod;
        lod.input = input;
        lod.output = f.output;
        lod.jobs = mesh_jobs;
        lod.check_dependency_paths = want_depfile;
        // One input: its report is written with its output, all or nothing (process); a batch's
        // array is written below, once every file is done.
        lod.report = n == 1 ? options.report : std::string();
        if (file_workers > 1) lod.progress = nullptr;  // one bar per file would interleave
        const std::set<std::string> inputs = inputsOf(options, input);
        try {
            checkOutputPaths(options, input, f.output, f.depfile, options.report, inputs);
            f.report = process(lod);
        } catch (const Error& e) {
            f.exit_code = int(e.kind);
            f.error = e.what();
        } catch (const std::bad_alloc&) {
            f.exit_code = int(ErrorKind::Input);
            f.error = input + ": out of memory";
        } catch (const std::exception& e) {
            // Not expected: every check should raise Error. Still never abort on input.
            f.exit_code = int(ErrorKind::Input);
            f.error = input + ": unexpected problem while processing the file: " + e.what();
        }
        if (f.exit_code != 0) removeStaleDepfile(inputs, f.depfile);
        std::lock_guard<std::mutex> lock(mutex);
        done[i] = 1;
        for (; next_reported < n && done[next_reported]; ++next_reported)
            if (on_file) on_file(files[next_reported]);
    });
    for (FileRun& f : files) result.exit_code = std::max(result.exit_code, f.exit_code);
    removeFailedFilesOutputs(options, files, n == 1 ? options.report : std::string());
    result.files = std::move(files);

    auto failRun = [&](const Error& e) {
        result.error = e.what();
        result.exit_code = std::max(result.exit_code, int(e.kind));
        for (const FileRun& f : result.files) removeStaleDepfile(inputsOf(options, f.input), f.depfile);
    };
    // One input's report went out with its output (process); a batch's is one array, failures
    // included.
    if (!options.report.empty() && n > 1) {
        Json j = Json::array();
        for (const FileRun& f : result.files) j.push_back(fileReportJson(f));
        try {
            writeFileAtomically(options.report, j.dump(2) + "\n");
        } catch (const Error& e) {
            failRun(e);
            return result;
        }
    }
    // Last: the depfiles, of the files that succeeded.
    for (const FileRun& f : result.files) {
        if (f.exit_code != 0 || f.depfile.empty()) continue;
        try {
            std::string target = options.depfile_target.empty() ? f.output : options.depfile_target;
            writeFileAtomically(f.depfile, depfileText(target, f.report.dependencies, options.depfile_phony));
        } catch (const Error& e) {
            failRun(e);
            return result;
        }
    }
    return result;
}

namespace {

void replaceAll(std::string& text, const std::string& from, const std::string& to) {
    for (size_t at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) text.replace(at, from.size(), to);
}

// "-" in a file's messages and report instead of the spooled file's path.
void nameStreams(FileRun& f, const std::vector<std::pair<std::string, std::string>>& names) {
    for (const auto& [path, name] : names) {
        replaceAll(f.error, path, name);
        if (f.input == path) f.input = name;
        if (f.output == path) f.output = name;
        LodReport& r = f.report;
        if (r.input == path) r.input = name;
        if (r.output == path) r.output = name;
        for (std::string& w : r.warnings) replaceAll(w, path, name);
        for (std::string& d : r.dependencies) replaceAll(d, path, name);
    }
}

// A private folder for the spooled standard input and output, removed with everything in it; a
// fatal signal removes it too (installTemporaryFileCleanup), with the files registered by add().
struct StreamFolder {
    std::string path;
    std::vector<int> slots;
    StreamFolder() {
        const char* tmp = getenv("TMPDIR");
        std::string name = std::string(tmp && *tmp ? tmp : "/tmp") + "/gltf-lod-XXXXXX";
        if (!mkdtemp(name.data())) fail(ErrorKind::Output, name, "", std::string("cannot create a temporary folder (") + strerror(errno) + ")");
        path = name;
        slots.push_back(registerTempFile(path.c_str()));
    }
    std::string add(const std::string& name) {
        std::string file = path + "/" + name;
        slots.push_back(registerTempFile(file.c_str()));
        return file;
    }
    ~StreamFolder() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
        for (int slot : slots) unregisterTempFile(slot);
    }
};

// Standard input into `path`, which must then be a binary glTF.
void spoolStdin(const std::string& path) {
    FILE* out = fopen(path.c_str(), "wb");
    if (!out) fail(ErrorKind::Output, path, "", std::string("cannot create (") + strerror(errno) + ")");
    char buffer[1 << 16];
    size_t n, total = 0;
    char magic[4] = {};
    while ((n = fread(buffer, 1, sizeof(buffer), stdin)) > 0) {
        if (total < 4) memcpy(magic + total, buffer, std::min<size_t>(4 - total, n));
        total += n;
        if (fwrite(buffer, 1, n, out) != n) {
            fclose(out);
            fail(ErrorKind::Output, path, "", "write failed (disk full?) while reading standard input");
        }
    }
    bool read_error = ferror(stdin) != 0;
    if (fclose(out) != 0) fail(ErrorKind::Output, path, "", "write failed (disk full?) while reading standard input");
    if (read_error) throw Error(ErrorKind::Input, "-: cannot read standard input");
    if (total < 4 || memcmp(magic, "glTF", 4) != 0)
        throw Error(ErrorKind::Input, "-: standard input is not a binary glTF (.glb): reading - takes .glb only");
}

// The finished output file onto standard output.
void copyToStdout(const std::string& path) {
    FILE* in = fopen(path.c_str(), "rb");
    if (!in) fail(ErrorKind::Output, path, "", std::string("cannot open (") + strerror(errno) + ")");
    char buffer[1 << 16];
    size_t n;
    bool ok = true;
    while (ok && (n = fread(buffer, 1, sizeof(buffer), in)) > 0) ok = fwrite(buffer, 1, n, stdout) == n;
    ok = ok && !ferror(in) && fflush(stdout) == 0;
    fclose(in);
    if (!ok) throw Error(ErrorKind::Output, std::string("-: cannot write standard output (") + strerror(errno) + ")");
}

}  // namespace

RunResult run(const RunOptions& options, const std::function<void(const FileRun&)>& on_file) {
    checkRunOptions(options);
    const bool from_stdin = options.inputs.size() == 1 && options.inputs[0] == "-", to_stdout = options.output == "-";
    if (!from_stdin && !to_stdout) return runFiles(options, on_file);

    // The library reads and writes files: the streams are spooled through a private folder, and
    // the output reaches stdout only once the run has succeeded (never a partial .glb there).
    prepareOutputFolders(options);  // the report's folder, before stdin is read
    // The report is written here (below), so it is checked here as runFiles checks its own.
    const std::set<std::string> reads = inputsOf(options, options.inputs[0]);
    if (!options.report.empty() && reads.count(canonicalPath(options.report)))
        fail(ErrorKind::Usage, options.report, "", "the report would overwrite a file the run reads (of " + options.inputs[0] + ")");
    StreamFolder folder;
    RunOptions o = options;
    std::vector<std::pair<std::string, std::string>> names;
    if (from_stdin) {
        o.inputs[0] = folder.add("stdin.glb");
        spoolStdin(o.inputs[0]);
        names.emplace_back(o.inputs[0], "-");
        // Errors and warnings name the input's folder too (its missing URIs).
        names.emplace_back(folder.path + "/", "");
    }
    if (to_stdout) {
        o.output = folder.add("stdout.glb");
        o.lod.images = "embed";
        names.emplace(names.begin(), o.output, "-");
    }
    // The report is written here, after the names are put back; process() writes none.
    const std::string report = o.report;
    o.report.clear();
    RunResult result = runFiles(o, {});
    FileRun& f = result.files[0];
    if (f.exit_code == 0 && !report.empty()) {
        try {
            FileRun named = f;
            nameStreams(named, names);
            writeFileAtomically(report, reportJson(named.report));
        } catch (const Error& e) {
            f.exit_code = int(e.kind);
            f.error = e.what();
            if (!to_stdout) std::remove(o.output.c_str());
        }
    }
    if (f.exit_code == 0 && to_stdout) {
        try {
            copyToStdout(o.output);
        } catch (const Error& e) {
            f.exit_code = int(e.kind);
            f.error = e.what();
        }
    }
    // A failed run leaves no previous report behind (runFiles did the same for a file output).
    if (f.exit_code != 0 && f.exit_code != int(ErrorKind::Usage)) removeStaleOutputs(reads, {report});
    result.exit_code = std::max(result.exit_code, f.exit_code);
    nameStreams(f, names);
    if (on_file) on_file(f);
    return result;
}

RunResult printDependencies(const RunOptions& options, bool list) {
    checkRunOptions(options);
    if (options.inputs == std::vector<std::string>{"-"}) throw Error(ErrorKind::Usage, "--print-deps cannot read standard input (-)");
    resolveConfig(options.lod);
    RunResult result;
    std::vector<std::string> all;
    std::vector<std::pair<std::string, std::string>> depfiles;  // path, text
    for (const std::string& input : options.inputs) {
        FileRun f = fileRunFor(options, input);
        try {
            std::vector<std::string> deps = listDependencies(input, options.lod.config);
            if (list) {
                all.insert(all.end(), deps.begin(), deps.end());
            } else {
                std::string target = options.depfile_target.empty() ? f.output : options.depfile_target;
                std::string text = depfileText(target, deps, options.depfile_phony);
                if (f.depfile.empty()) result.text += text;
                else if (inputsOf(options, input).count(canonicalPath(f.depfile)))
                    fail(ErrorKind::Usage, f.depfile, "", "the depfile would overwrite a file the run reads (of " + input + ")");
                else depfiles.emplace_back(f.depfile, text);
            }
            f.report.dependencies = std::move(deps);
        } catch (const Error& e) {
            f.exit_code = int(e.kind);
            f.error = e.what();
            removeStaleDepfile(inputsOf(options, input), f.depfile);
        }
        result.exit_code = std::max(result.exit_code, f.exit_code);
        result.files.push_back(std::move(f));
    }
    try {
        if (list) result.text = dependencyListText(all);
        for (const auto& [path, text] : depfiles) writeFileAtomically(path, text);
    } catch (const Error& e) {
        result.error = e.what();
        result.exit_code = std::max(result.exit_code, int(e.kind));
    }
    return result;
}

RunResult printOutputs(const RunOptions& options) {
    checkRunOptions(options);
    if (options.inputs == std::vector<std::string>{"-"}) throw Error(ErrorKind::Usage, "--print-outputs cannot read standard input (-)");
    resolveConfig(options.lod);
    checkBatchOutputs(options);  // a plan two inputs clash in is the run's usage error
    RunResult result;
    std::vector<std::string> all;
    for (const std::string& input : options.inputs) {
        FileRun f = fileRunFor(options, input);
        try {
            // The input's JSON must be readable here: a file that cannot be planned is an error,
            // as it is for --print-deps.
            const Json json = readJsonOnly(input);
            for (const auto& w : filesWritten(options, input, json, f.output, f.depfile, options.inputs.size() == 1 ? options.report : ""))
                all.push_back(w.first);
        } catch (const Error& e) {
            f.exit_code = int(e.kind);
            f.error = e.what();
        }
        result.exit_code = std::max(result.exit_code, f.exit_code);
        result.files.push_back(std::move(f));
    }
    if (options.inputs.size() > 1 && !options.report.empty()) all.push_back(options.report);
    result.text = dependencyListText(all);
    return result;
}

}  // namespace gltflod
