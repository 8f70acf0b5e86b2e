// Reading a glTF document without losing anything: the JSON tree is kept as parsed, buffers are
// loaded as bytes (GLB BIN chunk, external files, data: URIs), and accessors are decoded here
// (byteStride, sparse, normalized and quantized integers) rather than through tinygltf, whose
// model would drop what it does not know.
#include "document.h"

#include "decode.h"
#include "meshopt_io.h"

#include <algorithm>
#include <cassert>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <fstream>
#include <initializer_list>
#include <iterator>
#include <map>
#include <fcntl.h>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

namespace gltflod {
namespace {

// "FILE: 0.07 GB, over LIMIT of 0.06 GB".
std::string overLimit(const std::string& file, uint64_t bytes, uint64_t max_bytes, const char* limit) {
    return file + ": " + gigabytes(bytes) + ", over " + limit + " of " + gigabytes(max_bytes);
}

// Reads a regular file: folders, FIFOs and devices are refused before they are opened (a FIFO
// would block, a folder reads as 2^63 bytes), and only the first `want` bytes are read (the whole
// file when want is UINT64_MAX), at most max_bytes (`limit` names that bound in the message). ""
// on success, else why not.
std::string readFile(const std::string& file, uint64_t want, uint64_t max_bytes, std::vector<uint8_t>* data,
                     const char* limit = "the --max-memory budget") {
    struct stat st;
    if (stat(file.c_str(), &st) != 0) return "cannot read " + file + " (" + strerror(errno) + ")";
    if (!S_ISREG(st.st_mode)) return file + ": not a regular file";
    int fd = open(file.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
    if (fd < 0) return "cannot read " + file + " (" + strerror(errno) + ")";
    // The file may have been replaced since stat: check what was opened.
    if (fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
        close(fd);
        return file + ": not a regular file";
    }
    uint64_t size = uint64_t(st.st_size);
    if (want != UINT64_MAX && size < want) {
        close(fd);
        return "byteLength " + std::to_string(want) + " but " + file + " has only " + std::to_string(size) + " bytes";
    }
    if (want == UINT64_MAX) want = size;
    if (want > max_bytes) {
        close(fd);
        return overLimit(file, want, max_bytes, limit);
    }
    data->resize(size_t(want));
    size_t got = 0;
    while (got < data->size()) {
        ssize_t n = read(fd, data->data() + got, data->size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) {
            close(fd);
            return "cannot read " + file + (n < 0 ? std::string(" (") + strerror(errno) + ")" : std::string(" (shorter than it was)"));
        }
        got += size_t(n);
    }
    close(fd);
    return "";
}

// An external file of the input (a buffer's or an image's, `file` as resolveUri gives it), read as
// readFile reads it: from the filesystem, or for an in-memory input from its resolver, under the
// same limits (the whole answer within max_bytes, at least `want` bytes, of which `want` are
// kept). Every byte given counts in doc.memory_bytes. "" on success, else why not, naming the uri;
// *missing (optional) is set when the resolver has no such file.
std::string readExternal(Document& doc, const std::string& uri, const std::string& file, uint64_t want, uint64_t max_bytes,
                         std::vector<uint8_t>* data, bool* missing = nullptr) {
    if (!doc.memory) return readFile(file, want, max_bytes, data);
    std::string error;
    data->clear();
    if (!doc.memory->resolver || !doc.memory->resolver(file, data, &error)) {
        if (missing) *missing = true;
        data->clear();
        return "uri " + uri + ": " + (doc.memory->resolver ? "the resolver has no file " + file : std::string("no resolver for external files")) +
               (error.empty() ? "" : " (" + error + ")");
    }
    doc.memory_bytes += data->size();
    if (data->size() > max_bytes) {
        std::string why = overLimit("uri " + uri + ": the resolver gave " + std::to_string(data->size()) + " bytes", data->size(),
                                    max_bytes, "the --max-memory budget");
        *data = {};
        return why;
    }
    if (want != UINT64_MAX && data->size() < want)
        return "byteLength " + std::to_string(want) + " but uri " + uri + " has only " + std::to_string(data->size()) + " bytes";
    if (want != UINT64_MAX) data->resize(size_t(want));
    return "";
}

uint32_t le32(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }

// RFC 4648 base64 (padding optional, whitespace refused); false on a bad character.
bool decodeBase64(const char* s, size_t n, std::vector<uint8_t>* out) {
    int8_t table[256];
    memset(table, -1, sizeof(table));
    const char* alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    for (int i = 0; i < 64; ++i) table[uint8_t(alphabet[i])] = int8_t(i);
    while (n > 0 && s[n - 1] == '=') --n;
    out->clear();
    out->reserve(n * 3 / 4);
    uint32_t acc = 0;
    int bits = 0;
    for (size_t i = 0; i < n; ++i) {
        int8_t v = table[uint8_t(s[i])];
        if (v < 0) return false;
        acc = (acc << 6) | uint32_t(v);
        bits += 6;
        if (bits >= 8) {
            bits -= 8;
            out->push_back(uint8_t(acc >> bits));
        }
    }
    return true;
}

// The bytes of a data: URI: base64 when ";base64" comes before the comma, else (where `percent`
// allows it: images, which the validator reads so too) the percent-decoded text. "" or what is
// wrong with it.
std::string decodeDataUri(const std::string& uri, bool percent, std::vector<uint8_t>* out) {
    size_t comma = uri.find(',');
    if (comma == std::string::npos) return "data: URI has no comma";
    if (uri.rfind(";base64", comma) != std::string::npos)
        return decodeBase64(uri.data() + comma + 1, uri.size() - comma - 1, out) ? "" : "data: URI has invalid base64";
    if (!percent) return "data: URI is not base64";
    std::string text = uriToPath(uri.substr(comma + 1));
    out->assign(text.begin(), text.end());
    return "";
}

// Loads the bytes a URI (data: or a file inside the input's folder) points to, exactly `length`
// of them; false with *why set on failure.
bool loadUri(Document& doc, const std::string& uri, uint64_t length, const ReadLimits& limits, std::vector<uint8_t>* data,
             std::string* why, std::string* file) {
    if (uri.compare(0, 5, "data:") == 0) {
        *why = decodeDataUri(uri, false, data);
        if (!why->empty()) return false;
        if (data->size() < length) {
            *why = "byteLength " + std::to_string(length) + " but the data: URI holds only " + std::to_string(data->size()) + " bytes";
            return false;
        }
        data->resize(size_t(length));
        return true;
    }
    *why = resolveUri(doc, uri, limits.allow_external_uris, file);
    if (!why->empty()) return false;
    *why = readExternal(doc, uri, *file, length, limits.max_memory, data);
    return why->empty();
}

}  // namespace

namespace {

void checkExtensions(const Document& doc) {
    if (const Json* req = member(doc.json, "extensionsRequired")) {
        if (!req->is_array()) fail(ErrorKind::Input, doc.path, "extensionsRequired", "is not an array");
        for (const Json& e : *req) {
            if (!e.is_string()) fail(ErrorKind::Input, doc.path, "extensionsRequired", "holds a non-string");
            std::string name = e.get<std::string>();
            if (name != "KHR_draco_mesh_compression" && name != "EXT_meshopt_compression" &&
                name != "KHR_meshopt_compression" && !passThroughExtension(name))
                fail(ErrorKind::Unsupported, doc.path, "", "requires unknown extension " + name);
        }
    }
}

// Deeper JSON is refused before it is parsed: the tree is copied and written recursively, and
// 100,000 levels in an extras value overflow the stack. glTF itself needs about 8.
constexpr int kMaxJsonDepth = 256;
// ordered_json inserts a member by a linear search of its object's earlier keys, so an object of
// k members costs k^2 / 2 key comparisons to build: their sum over the document is bounded (2^28,
// about a quarter of a second; an object of 23,000 members alone reaches it).
constexpr uint64_t kMaxKeyComparisons = uint64_t(1) << 28;

// nlohmann's text: "[json.exception.parse_error.101] parse error at line 1, column 9: ...; last
// read: '<the token>'": without the prefix, and short (a token can be megabytes).
std::string shortJsonError(std::string what) {
    size_t bracket = what.find("] ");
    if (what.compare(0, 1, "[") == 0 && bracket != std::string::npos) what = what.substr(bracket + 2);
    if (what.size() > 200) what = what.substr(0, 200) + "...";
    return what;
}

// A first pass over the text with nlohmann's SAX interface, which builds nothing and takes linear
// time: it measures the nesting depth and the cost of the members, and keeps the syntax error, if
// any. (The DOM parser's callback, which the depth check used before, rescans the parent object at
// every end_object: over 75 s for a million small objects in 3 MB.)
struct JsonPrecheck {
    using number_integer_t = Json::number_integer_t;
    using number_unsigned_t = Json::number_unsigned_t;
    using number_float_t = Json::number_float_t;
    using string_t = Json::string_t;
    using binary_t = Json::binary_t;

    std::string why;                 // "" while the text is acceptable
    std::vector<uint64_t> members;  // per open container: its members so far (objects only)
    uint64_t comparisons = 0;

    bool null() { return true; }
    bool boolean(bool) { return true; }
    bool number_integer(number_integer_t) { return true; }
    bool number_unsigned(number_unsigned_t) { return true; }
    bool number_float(number_float_t, const string_t&) { return true; }
    bool string(string_t&) { return true; }
    bool binary(binary_t&) { return true; }
    bool open() {
        members.push_back(0);
        if (members.size() <= size_t(kMaxJsonDepth)) return true;
        why = "nested deeper than " + std::to_string(kMaxJsonDepth) + " levels";
        return false;
    }
    bool start_object(size_t) { return open(); }
    bool start_array(size_t) { return open(); }
    bool end_object() { return members.pop_back(), true; }
    bool end_array() { return members.pop_back(), true; }
    bool key(string_t&) {
        comparisons += members.back()++;
        if (comparisons <= kMaxKeyComparisons) return true;
        why = "objects with too many members (one has " + std::to_string(members.back()) + ")";
        return false;
    }
    bool parse_error(size_t, const std::string&, const nlohmann::detail::exception& e) {
        why = shortJsonError(e.what());
        return false;
    }
};

void parseJson(Document* doc, const char* begin, const char* end) {
    doc->json = parseJsonText(doc->path, begin, end);
    if (!doc->json.is_object()) fail(ErrorKind::Input, doc->path, "", "the JSON is not an object");
}

// The buffers a bufferView refers to (its buffer, or the data buffer of its meshopt extension):
// the others are never read.
std::vector<uint8_t> usedBuffers(const Json& json, size_t buffer_count) {
    std::vector<uint8_t> used(buffer_count, 0);
    auto mark = [&](const Json& owner) {
        const Json* b = member(owner, "buffer");
        if (b && b->is_number_integer() && b->get<int64_t>() >= 0 && uint64_t(b->get<int64_t>()) < buffer_count)
            used[size_t(b->get<int64_t>())] = 1;
    };
    if (const Json* views = member(json, "bufferViews"))
        if (views->is_array())
            for (const Json& v : *views) {
                mark(v);
                if (const Json* ext = member(v, "extensions"))
                    for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
                        if (const Json* e = member(*ext, name)) mark(*e);
            }
    return used;
}

uint64_t nonNegative(const Json& obj, const char* key) {
    const Json* v = member(obj, key);
    return v && v->is_number_integer() && v->get<int64_t>() > 0 ? uint64_t(v->get<int64_t>()) : 0;
}

// What the declared sizes of the document need, checked against the budget before anything is
// allocated for them: the used buffers, accessors without a bufferView (materialized as zeros),
// decoded meshopt views, and the simplifier's working memory per vertex of every triangle
// primitive. Malformed values count as 0 here; validateDocument names them.
void checkDeclaredSizes(const Document& doc, const std::vector<uint8_t>& used, const ReadLimits& limits) {
    const Json& json = doc.json;
    uint64_t total = 0;
    auto add = [&](uint64_t bytes) { total = total + bytes < total ? UINT64_MAX : total + bytes; };
    if (const Json* buffers = member(json, "buffers"))
        for (size_t i = 0; i < buffers->size() && i < used.size(); ++i)
            if (used[i]) add(nonNegative((*buffers)[i], "byteLength"));
    if (const Json* accessors = member(json, "accessors"); accessors && accessors->is_array())
        for (size_t i = 0; i < accessors->size(); ++i) {
            const Json& a = (*accessors)[i];
            const Json* type = member(a, "type");
            std::string type_name = type && type->is_string() ? type->get<std::string>() : "";
            uint32_t elem = elementSize(int(nonNegative(a, "componentType")), type_name);
            if (member(a, "bufferView") || !elem) continue;
            // Materialized as 4-byte floats or integers, whatever the declared component size.
            elem = std::max(elem, 4 * componentCount(type_name));
            uint64_t bytes = std::min<uint64_t>(nonNegative(a, "count"), UINT32_MAX) * elem;
            if (bytes > limits.max_memory)
                fail(ErrorKind::Input, doc.path, item("accessors", int64_t(i)),
                     gigabytes(bytes) + " of data without a bufferView; over the --max-memory budget of " + gigabytes(limits.max_memory));
            add(bytes);
        }
    if (const Json* views = member(json, "bufferViews"); views && views->is_array())
        for (const Json& v : *views)
            if (const Json* ext = member(v, "extensions"))
                for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
                    if (const Json* e = member(*ext, name)) add(std::min<uint64_t>(nonNegative(*e, "count"), UINT32_MAX) * std::min<uint64_t>(nonNegative(*e, "byteStride"), 256));
    const Json* accessors = member(json, "accessors");
    if (const Json* meshes = member(json, "meshes"); meshes && meshes->is_array() && accessors && accessors->is_array())
        for (const Json& mesh : *meshes)
            if (const Json* prims = member(mesh, "primitives"); prims && prims->is_array())
                for (const Json& prim : *prims) {
                    const Json* mode = member(prim, "mode");
                    if (mode && mode->is_number_integer() && mode->get<int64_t>() < kGltfTriangles) continue;
                    auto countOf = [&](const Json* ref) -> uint64_t {
                        if (!ref || !ref->is_number_integer() || ref->get<int64_t>() < 0 || uint64_t(ref->get<int64_t>()) >= accessors->size()) return 0;
                        return std::min<uint64_t>(nonNegative((*accessors)[size_t(ref->get<int64_t>())], "count"), UINT32_MAX);
                    };
                    const Json* attrs = member(prim, "attributes");
                    uint64_t vertices = countOf(attrs ? member(*attrs, "POSITION") : nullptr);
                    if (!vertices) continue;
                    // The triangles as the simplifier sees them: strips and fans expanded to lists
                    // (n - 2 triangles of 3 new indices each), indices of implicit zeros included.
                    // bytes_per_vertex was measured on grids, 2 triangles per vertex: a primitive
                    // with more triangles than that is charged per triangle.
                    const Json* ind = member(prim, "indices");
                    uint64_t corners = ind ? countOf(ind) : vertices;
                    bool list = !mode || !mode->is_number_integer() || mode->get<int64_t>() == kGltfTriangles;
                    uint64_t triangles = list ? corners / 3 : (corners > 2 ? corners - 2 : 0);
                    add(std::max(vertices, (triangles + 1) / 2) * limits.bytes_per_vertex);
                    if (!list) add(triangles * 12);  // the expanded list itself
                }
    if (total > limits.max_memory)
        fail(ErrorKind::Input, doc.path, "",
             "the declared sizes need about " + gigabytes(total) + ", over the --max-memory budget of " + gigabytes(limits.max_memory));
}

}  // namespace

Json parseJsonText(const std::string& path, const char* begin, const char* end) {
    JsonPrecheck check;
    if (!Json::sax_parse(begin, end, &check) || !check.why.empty())
        fail(ErrorKind::Input, path, "", "invalid JSON: " + (check.why.empty() ? std::string("rejected") : check.why));
    try {
        return Json::parse(begin, end);
    } catch (const std::exception& e) {  // not expected once the first pass accepted the text
        fail(ErrorKind::Input, path, "", "invalid JSON: " + shortJsonError(e.what()));
    }
}

std::string readRegularFile(const std::string& file, uint64_t max_bytes, const char* limit, std::vector<uint8_t>* data) {
    return readFile(file, UINT64_MAX, max_bytes, data, limit);
}

namespace {

// Each use of an accessor is rewritten on its own terms by the steps: one accessor serving as
// indices and as an attribute, or under two attribute semantics, got the layout or quantization
// of one use in both (a byteStride on indices, MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE; a
// COLOR_0 sharing NORMAL's accessor got its signed-byte normals). Indices keep the accessor, and
// so does the first semantic using it as an attribute; each other semantic gets one copy of the
// accessor's JSON (same data), appended as an input accessor, on a copy of its bufferView when
// that has none of its own byteStride: two attribute accessors on one view need one
// (MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE), and the copy reads the same bytes. The same
// semantic in several primitives still shares one accessor.
void unshareAccessors(Json& json) {
    if (!json.contains("meshes") || !json.contains("accessors")) return;
    std::map<int64_t, std::string> role;  // accessor -> "" (indices) or the first semantic
    std::map<std::pair<int64_t, std::string>, int64_t> copy_of;
    for (const Json& mesh : json["meshes"])
        for (const Json& prim : mesh["primitives"])
            if (const Json* ind = member(prim, "indices")) role.emplace(ind->get<int64_t>(), "");
    for (Json& mesh : json["meshes"])
        for (Json& prim : mesh["primitives"])
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                int64_t id = it.value().get<int64_t>();
                auto [r, fresh] = role.emplace(id, it.key());
                if (fresh || r->second == it.key()) continue;
                auto [c, first] = copy_of.emplace(std::make_pair(id, it.key()), -1);
                if (first) {
                    Json copy = json["accessors"][size_t(id)];
                    if (const Json* v = member(copy, "bufferView"); v && json.contains("bufferViews")) {
                        const Json& view = json["bufferViews"][v->get<size_t>()];
                        if (!view.contains("byteStride") && !view.contains("extensions")) {
                            json["bufferViews"].push_back(view);
                            copy["bufferView"] = json["bufferViews"].size() - 1;
                        }
                    }
                    json["accessors"].push_back(std::move(copy));
                    c->second = int64_t(json["accessors"].size()) - 1;
                }
                it.value() = c->second;
            }
}

}  // namespace

std::string gigabytes(uint64_t bytes) {
    char text[32];
    snprintf(text, sizeof(text), "%.2f GB", double(bytes) / 1e9);
    return text;
}

uint64_t defaultMaxMemory() {
    long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
    return pages > 0 && page > 0 ? uint64_t(pages) * uint64_t(page) / 2 : (uint64_t(4) << 30);
}

namespace {

// Inside the folder `dir` once ".." and symbolic links are resolved.
bool insideFolder(const std::string& dir, const std::string& file) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path base = fs::weakly_canonical(fs::absolute(dir.empty() ? std::string(".") : dir, ec), ec);
    fs::path target = ec ? fs::path() : fs::weakly_canonical(fs::absolute(file, ec), ec);
    if (ec) return false;
    auto b = base.begin(), t = target.begin();
    for (; b != base.end() && t != target.end() && *b == *t; ++b, ++t) {
    }
    while (b != base.end() && b->empty()) ++b;  // a trailing separator
    return b == base.end() && t != target.end();
}

}  // namespace

std::string resolveUri(const Document& doc, const std::string& uri, bool allow_external, std::string* file) {
    std::string why = uriFile(doc.dir, uri, file);
    if (!why.empty()) return why;
    // In memory there is no folder and there are no links: the normalized path says where it
    // leads, and is the name the resolver gets.
    if (doc.memory) *file = std::filesystem::path(*file).lexically_normal().string();
    if (allow_external) return "";
    const bool absolute = uriToPath(uri)[0] == '/';  // outside, whatever it names, unless allowed
    const bool inside = doc.memory ? !file->empty() && *std::filesystem::path(*file).begin() != ".." : insideFolder(doc.dir, *file);
    if (!absolute && inside) return "";
    return "uri " + uri + " is outside the input's folder (see --allow-external-uris)";
}

namespace {

// See the call in readDocument. Declared bounds are kept when they agree in single precision
// (the declared text may differ in its digits); a repair of plain data is warned about.
void repairBounds(Document& doc, const std::vector<uint8_t>& meshopt_view) {
    if (!doc.json.contains("accessors")) return;
    Json& accessors = doc.json["accessors"];
    std::vector<uint8_t> required(accessors.size(), 0);
    auto require = [&](const Json* a) {
        if (a && a->is_number_integer() && uint64_t(a->get<int64_t>()) < required.size()) required[size_t(a->get<int64_t>())] = 1;
    };
    if (const Json* meshes = member(doc.json, "meshes"))
        for (const Json& mesh : *meshes)
            for (const Json& prim : mesh["primitives"]) {
                require(member(prim["attributes"], "POSITION"));
                if (const Json* targets = member(prim, "targets"))
                    for (const Json& t : *targets) require(member(t, "POSITION"));
            }
    if (const Json* animations = member(doc.json, "animations"))
        for (const Json& anim : *animations)
            for (const Json& sampler : anim["samplers"]) require(member(sampler, "input"));
    for (size_t i = 0; i < accessors.size(); ++i) {
        Json& a = accessors[i];
        if (!hasBounds(a) && !required[i]) continue;
        Json fresh = a;
        setBounds(fresh, readAccessor(doc, int64_t(i)));
        // Data with an infinity or NaN has no bounds JSON can write (they would come out null,
        // ARRAY_TYPE_MISMATCH): the declared ones stay, with the input's own errors. (POSITION and
        // the values the steps read are refused when not finite, by the validator pass.)
        bool finite = true;
        for (const char* key : {"min", "max"})
            for (const Json& v : fresh[key]) finite = finite && v.is_number() && std::isfinite(v.get<double>());
        if (!finite) continue;
        bool same = hasBounds(a) && a.contains("min") && a.contains("max") && a["min"].size() == fresh["min"].size() &&
                    a["max"].size() == fresh["max"].size();
        for (const char* key : {"min", "max"})
            for (size_t j = 0; same && j < fresh[key].size(); ++j)
                same = a[key][j].is_number() && std::fabs(a[key][j].get<double>()) <= FLT_MAX &&
                       float(a[key][j].get<double>()) == float(fresh[key][j].get<double>());
        if (same) continue;
        const Json* bv = member(a, "bufferView");
        bool meshopt = bv && size_t(bv->get<int64_t>()) < meshopt_view.size() && meshopt_view[size_t(bv->get<int64_t>())];
        if (!meshopt && !doc.decoded_copies.count(int64_t(i)))
            doc.warnings.push_back(located(doc.path, item("accessors", int64_t(i)),
                                           hasBounds(a) ? "min/max disagree with the data; taken from the data" : "min/max missing; taken from the data"));
        a = std::move(fresh);
    }
}

// Skin weights decoded from Draco or meshopt data that do not sum to one, as the Khronos validator
// sums them (ACCESSOR_WEIGHTS_NON_NORMALIZED: per vertex over every WEIGHTS_n set, component by
// component, the non-zero values added in single precision, within 2e-7 per non-zero value), are
// renormalized in the decoded buffer, with a warning. The validator cannot see them in the
// compressed input, so a plain output would carry an error its input does not show; plain weights
// stay as they are (the validator reports them in the input too). This is the one decoded value
// repaired rather than refused: a compressed output of plain unnormalized weights (gltf-lod's
// own --meshopt of CesiumMan) must read back. A vertex whose decoded weights are all zero has
// nothing to scale and is refused. Renormalizing keeps every zero at zero (float: each weight over
// the sum, the rounding put into the largest; normalized integers: the largest remainders).
void repairDecodedWeights(Document& doc) {
    const Json* meshes = member(doc.json, "meshes");
    if (!meshes || doc.decoded_buffers_from >= doc.buffers.size()) return;
    for (size_t m = 0; m < meshes->size(); ++m) {
        const Json& prims = (*meshes)[m]["primitives"];
        for (size_t p = 0; p < prims.size(); ++p) {
            const Json& attrs = prims[p]["attributes"];
            std::string at = item("meshes", int64_t(m)) + ".primitives[" + std::to_string(p) + "].attributes.WEIGHTS_";
            struct Set {
                uint8_t* data;
                size_t stride;
                int type;
                int64_t accessor;
            };
            std::vector<Set> sets;
            bool decoded = true;
            size_t count = 0;
            for (size_t k = 0; decoded; ++k) {
                const Json* w = member(attrs, ("WEIGHTS_" + std::to_string(k)).c_str());
                if (!w) break;
                int64_t a = w->get<int64_t>();  // in range, VEC4 float or normalized (validateDocument)
                const Json& acc = doc.json["accessors"][size_t(a)];
                const Json* view = member(acc, "bufferView");
                int type = int(acc["componentType"].get<int64_t>());
                if (!view || member(acc, "sparse") || acc["type"] != "VEC4" || (type != kGltfFloat && !acc.value("normalized", false))) {
                    decoded = false;
                    break;
                }
                const Json& v = doc.json["bufferViews"][size_t(view->get<int64_t>())];
                size_t buffer = v["buffer"].get<size_t>();
                decoded = buffer >= doc.decoded_buffers_from;
                size_t elem = 4 * componentSize(type);
                sets.push_back({doc.buffers[buffer].data() + v.value("byteOffset", uint64_t(0)) + acc.value("byteOffset", uint64_t(0)),
                                v.contains("byteStride") ? v["byteStride"].get<size_t>() : elem, type, a});
                count = acc["count"].get<size_t>();
            }
            if (!decoded || sets.empty()) continue;
            std::vector<size_t> repaired(sets.size(), 0);
            std::vector<double> w(sets.size() * 4);
            auto get = [&](size_t k, size_t i, uint32_t c) -> double {
                const uint8_t* e = sets[k].data + i * sets[k].stride;
                if (sets[k].type == kGltfFloat) {
                    float f;
                    memcpy(&f, e + 4 * c, 4);
                    return f;
                }
                if (sets[k].type == kGltfUnsignedShort) {
                    uint16_t u;
                    memcpy(&u, e + 2 * c, 2);
                    return u / 65535.0;
                }
                return e[c] / 255.0;
            };
            // The validator's sum of w (laid out component-major, as it walks the sets), in single
            // precision, and the rounding it allows: 2e-7 per non-zero weight.
            auto validatorSum = [&](double* allowed) {
                float x = 0;
                *allowed = 0;
                for (double h : w)
                    if (h != 0) x = float(double(x) + h), *allowed += 2e-7;
                return x;
            };
            auto normalized = [&]() {
                double allowed;
                return std::fabs(double(validatorSum(&allowed)) - 1.0) <= allowed;
            };
            for (size_t i = 0; i < count; ++i) {
                for (uint32_t c = 0; c < 4; ++c)
                    for (size_t k = 0; k < sets.size(); ++k) w[c * sets.size() + k] = get(k, i, c);
                if (normalized()) continue;
                double sum = 0;
                size_t largest = 0;
                for (size_t j = 0; j < w.size(); ++j) {
                    sum += w[j];
                    if (w[j] > w[largest]) largest = j;
                }
                if (!(sum > 0))
                    fail(ErrorKind::Input, doc.path, at + "0: " + item("accessors", sets[0].accessor),
                         "element " + std::to_string(i) + " (decoded) has no non-zero weight");
                for (size_t j = 0; j < w.size(); ++j) w[j] /= sum;
                // Stored values: floats rounded, integers by largest remainders to the full scale.
                std::vector<double> stored(w.size());
                bool integers = sets[0].type != kGltfFloat;
                for (const Set& s : sets) integers = integers && s.type == sets[0].type;
                if (integers) {
                    double scale = sets[0].type == kGltfUnsignedShort ? 65535.0 : 255.0;
                    double total = 0;
                    std::vector<std::pair<double, size_t>> rest;
                    for (size_t j = 0; j < w.size(); ++j) {
                        stored[j] = std::floor(w[j] * scale);
                        total += stored[j];
                        if (w[j] > 0) rest.emplace_back(w[j] * scale - stored[j], j);
                    }
                    std::sort(rest.begin(), rest.end(), [](const auto& a, const auto& b) { return a.first > b.first || (a.first == b.first && a.second < b.second); });
                    for (size_t r = 0; r < rest.size() && total < scale; ++r, total += 1) stored[rest[r].second] += 1;
                    for (size_t j = 0; j < w.size(); ++j) w[j] = stored[j] / scale;
                } else {
                    for (int attempt = 0; attempt < 4 && (attempt == 0 || !normalized()); ++attempt) {
                        if (attempt == 0) {
                            for (double& v : w) v = float(v);
                            continue;
                        }
                        double allowed;  // the rounding of the validator's sum goes into the largest weight
                        w[largest] = float(w[largest] + (1.0 - double(validatorSum(&allowed))));
                    }
                }
                if (!normalized())
                    fail(ErrorKind::Input, doc.path, at + "0: " + item("accessors", sets[0].accessor),
                         "element " + std::to_string(i) + " (decoded): its weights cannot be renormalized");
                for (size_t k = 0; k < sets.size(); ++k) {
                    uint8_t* e = sets[k].data + i * sets[k].stride;
                    bool changed = false;
                    for (uint32_t c = 0; c < 4; ++c) {
                        double v = w[c * sets.size() + k];
                        changed |= v != get(k, i, c);
                        if (sets[k].type == kGltfFloat) {
                            float f = float(v);
                            memcpy(e + 4 * c, &f, 4);
                        } else if (sets[k].type == kGltfUnsignedShort) {
                            uint16_t u = uint16_t(std::lround(v * 65535.0));
                            memcpy(e + 2 * c, &u, 2);
                        } else {
                            e[c] = uint8_t(std::lround(v * 255.0));
                        }
                    }
                    repaired[k] += changed ? 1 : 0;
                }
            }
            for (size_t k = 0; k < sets.size(); ++k)
                if (repaired[k])
                    doc.warnings.push_back(located(doc.path, at + std::to_string(k) + ": " + item("accessors", sets[k].accessor),
                                                   std::to_string(repaired[k]) + " decoded elements whose weights do not sum to 1 renormalized"));
        }
    }
}

}  // namespace

Document readDocument(const std::string& path, const ReadLimits& limits, const MemoryInput* memory) {
    Document doc;
    doc.path = path;
    doc.memory = memory;
    doc.dir = memory ? "" : folderOf(path);  // in memory, uris stay relative to the input
    doc.input_files.push_back(path);

    // The file's bytes: read (`file`), or the caller's, within the same budget.
    std::vector<uint8_t> file;
    const uint8_t* bytes = file.data();
    size_t size = 0;
    if (memory) {
        if (memory->size > limits.max_memory) fail(ErrorKind::Input, path, "", overLimit(path, memory->size, limits.max_memory, "the --max-memory budget"));
        bytes = memory->data;
        size = memory->data ? memory->size : 0;
        doc.memory_bytes = size;
    } else {
        std::string why = readFile(path, UINT64_MAX, limits.max_memory, &file);
        if (!why.empty()) fail(ErrorKind::Input, path, "", why);
        bytes = file.data();
        size = file.size();
    }
    std::string why;
    std::vector<uint8_t> bin;
    bool has_bin = false;
    if (size >= 2 && bytes[0] == 0x1f && bytes[1] == 0x8b)
        fail(ErrorKind::Unsupported, path, "", "gzip-compressed file; decompress it first");
    if (size >= 4 && memcmp(bytes, "glTF", 4) == 0) {
        // GLB: 12-byte header, a JSON chunk, an optional BIN chunk (unknown chunks are skipped).
        if (size < 20) fail(ErrorKind::Input, path, "", "GLB header truncated");
        if (le32(&bytes[4]) != 2) fail(ErrorKind::Input, path, "", "GLB version " + std::to_string(le32(&bytes[4])) + " is not 2");
        if (le32(&bytes[8]) > size)
            fail(ErrorKind::Input, path, "", "GLB length " + std::to_string(le32(&bytes[8])) + " but the file has " + std::to_string(size) + " bytes");
        size_t length = le32(&bytes[8]);
        size_t pos = 12;
        bool has_json = false;
        while (pos + 8 <= length) {
            size_t chunk = le32(&bytes[pos]);
            uint32_t type = le32(&bytes[pos + 4]);
            pos += 8;
            if (chunk > length - pos) fail(ErrorKind::Input, path, "", "GLB chunk runs past the end of the file");
            if (!has_json) {
                if (type != 0x4E4F534A) fail(ErrorKind::Input, path, "", "the first GLB chunk is not JSON");
                parseJson(&doc, reinterpret_cast<const char*>(&bytes[pos]), reinterpret_cast<const char*>(&bytes[pos + chunk]));
                has_json = true;
            } else if (type == 0x004E4942 && !has_bin) {
                bin.assign(bytes + pos, bytes + pos + chunk);
                has_bin = true;
            }
            pos += (chunk + 3) & ~size_t(3);
        }
        if (!has_json) fail(ErrorKind::Input, path, "", "GLB has no JSON chunk");
    } else {
        parseJson(&doc, reinterpret_cast<const char*>(bytes), reinterpret_cast<const char*>(bytes + size));
    }
    file.clear();
    file.shrink_to_fit();

    const Json* asset = member(doc.json, "asset");
    const Json* version = asset ? member(*asset, "version") : nullptr;
    if (!version || !version->is_string()) fail(ErrorKind::Input, path, "", "asset.version is missing");
    if (version->get<std::string>().compare(0, 2, "2.") != 0)
        fail(ErrorKind::Unsupported, path, "", "glTF version " + version->get<std::string>() + " is not 2.x");
    repairDocument(doc);
    checkExtensions(doc);

    // Every uri resolves inside the input's folder (or is data:), used or not.
    std::map<size_t, std::string> image_files;  // images[i] -> its file (not in memory)
    for (const char* list : {"buffers", "images"})
        if (const Json* objects = member(doc.json, list)) {
            if (!objects->is_array()) fail(ErrorKind::Input, path, list, "is not an array");
            for (size_t i = 0; i < objects->size(); ++i) {
                const Json* uri = member((*objects)[i], "uri");
                if (!uri) continue;
                if (!uri->is_string()) fail(ErrorKind::Input, path, item(list, int64_t(i)), "uri is not a string");
                std::string u = uri->get<std::string>(), resolved;
                if (u.compare(0, 5, "data:") == 0) continue;
                std::string bad = resolveUri(doc, u, limits.allow_external_uris, &resolved);
                if (!bad.empty()) fail(ErrorKind::Input, path, item(list, int64_t(i)), bad);
                // Read or not, a buffer file is an input file the output must never overwrite.
                if (std::string(list) == "buffers") doc.input_files.push_back(resolved);
                else if (!memory) image_files[i] = resolved;
                // In memory an image is resolved now: the writer embeds or copies these bytes.
                if (memory && std::string(list) == "images" && !doc.memory_images.count(u)) {
                    std::vector<uint8_t> image;
                    bool missing = false;
                    std::string bad_image = readExternal(doc, u, resolved, UINT64_MAX, limits.max_memory, &image, &missing);
                    if (!bad_image.empty() && !missing) fail(ErrorKind::Input, path, item(list, int64_t(i)), bad_image);
                    if (!missing) doc.memory_images[u] = std::move(image);
                }
            }
        }

    // Buffers: the first may be the GLB BIN chunk (no uri); the rest come from their URIs. Only
    // the buffers a bufferView uses are read, after the declared sizes fit the budget.
    if (const Json* buffers = member(doc.json, "buffers")) {
        std::vector<uint8_t> used = usedBuffers(doc.json, buffers->size());
        checkDeclaredSizes(doc, used, limits);
        for (size_t i = 0; i < buffers->size(); ++i) {
            const Json& b = (*buffers)[i];
            std::string where = item("buffers", int64_t(i));
            int64_t length = intMember(b, "byteLength", -1, located(path, "", where));
            if (length < 1) fail(ErrorKind::Input, path, where, "byteLength missing or < 1");
            std::vector<uint8_t> data;
            const Json* uri = member(b, "uri");
            if (isMeshoptFallbackBuffer(b) || !used[i]) {
                // Never loaded: a fallback buffer's views are decoded from their extension
                // (decodeMeshoptViews); an unused buffer has no view. The empty data contributes
                // nothing to the merged output buffer.
                doc.buffers.emplace_back();
                continue;
            }
            if (!uri) {
                if (i != 0 || !has_bin) fail(ErrorKind::Input, path, where, "no uri and no GLB BIN chunk");
                data = std::move(bin);
                if (data.size() < size_t(length))
                    fail(ErrorKind::Input, path, where, "byteLength " + std::to_string(length) + " but the GLB BIN chunk has only " + std::to_string(data.size()) + " bytes");
                data.resize(size_t(length));
            } else {
                std::string file_path;
                if (!loadUri(doc, uri->get<std::string>(), uint64_t(length), limits, &data, &why, &file_path)) fail(ErrorKind::Input, path, where, why);
            }
            doc.buffers.push_back(std::move(data));
        }
    } else {
        checkDeclaredSizes(doc, {}, limits);
    }

    // meshopt views first: afterwards they point at decoded data like any other view.
    std::vector<uint8_t> meshopt_view;
    if (const Json* views = member(doc.json, "bufferViews"); views && views->is_array())
        for (const Json& v : *views) {
            const Json* ext = member(v, "extensions");
            meshopt_view.push_back(ext && (member(*ext, "EXT_meshopt_compression") || member(*ext, "KHR_meshopt_compression")));
        }
    // Every buffer the decodes append comes after the input's (validateDocument checks decoded
    // values the Khronos validator cannot see in the compressed input).
    doc.decoded_buffers_from = doc.buffers.size();
    decodeMeshoptViews(&doc);

    // bufferViews must lie inside their buffers; the writer remaps them.
    if (const Json* views = member(doc.json, "bufferViews")) {
        if (!views->is_array()) fail(ErrorKind::Input, path, "bufferViews", "is not an array");
        for (size_t i = 0; i < views->size(); ++i) {
            const Json& v = (*views)[i];
            std::string where = item("bufferViews", int64_t(i));
            const std::string at = located(path, "", where);  // "file: bufferViews[i]", for intMember
            int64_t buffer = intMember(v, "buffer", -1, at);
            int64_t offset = intMember(v, "byteOffset", 0, at);
            int64_t length = intMember(v, "byteLength", -1, at);
            if (buffer < 0 || size_t(buffer) >= doc.buffers.size()) fail(ErrorKind::Input, path, where, "buffer " + std::to_string(buffer) + " out of range");
            if (doc.buffers[size_t(buffer)].empty() && isMeshoptFallbackBuffer(doc.json["buffers"][size_t(buffer)]))
                fail(ErrorKind::Input, path, where, "refers to buffer " + std::to_string(buffer) +
                                                        ", a meshopt fallback buffer without data, but has no meshopt extension");
            if (offset < 0 || length < 1 || uint64_t(offset) + uint64_t(length) > doc.buffers[size_t(buffer)].size())
                fail(ErrorKind::Input, path, where, "byteOffset/byteLength outside buffer " + std::to_string(buffer));
        }
    }
    // The bytes of an image's uri, for repairImageTypes: a data: URI decoded (base64 or
    // percent-encoded), a file's first max_bytes (the in-memory input's from memory_images).
    auto readImageUri = [&](size_t i, uint64_t max_bytes, std::vector<uint8_t>* out, std::string* name) {
        const std::string& u = doc.json["images"][i]["uri"].get_ref<const std::string&>();
        std::string where = item("images", int64_t(i)) + ".uri";
        if (u.compare(0, 5, "data:") == 0) {
            *name = "in its data: URI";
            std::string bad = decodeDataUri(u, true, out);
            if (!bad.empty()) fail(ErrorKind::Input, path, where, bad);
            return true;
        }
        if (memory) {
            auto it = doc.memory_images.find(u);
            if (it == doc.memory_images.end()) return false;
            *name = "image " + u;
            out->assign(it->second.begin(), it->second.begin() + ptrdiff_t(std::min<uint64_t>(max_bytes, it->second.size())));
            return true;
        }
        auto found = image_files.find(i);
        struct stat st;
        if (found == image_files.end() || stat(found->second.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return false;
        *name = "file " + found->second;
        return readFile(found->second, std::min<uint64_t>(max_bytes, uint64_t(st.st_size)), limits.max_memory, out).empty();
    };
    repairImageTypes(doc, readImageUri);
    // References first, against the input's own objects: the decode appends accessors and
    // views that a reference past the input's last one would otherwise reach.
    validateDocument(doc, true);
    decodeDracoPrimitives(&doc);
    validateDocument(doc);
    if (limits.repair_decoded_weights) repairDecodedWeights(doc);
    // Bounds are data derived from the values, so wrong or missing ones are repaired from the data
    // (lossless): decoded meshopt data may disagree with the min/max declared beside it (the
    // validator cannot tell from the compressed file), plain data too (ACCESSOR_MIN_MISMATCH,
    // ACCESSOR_ELEMENT_OUT_OF_MAX_BOUND), and POSITION and animation inputs must have them
    // (MESH_PRIMITIVE_POSITION_ACCESSOR_WITHOUT_BOUNDS, ANIMATION_SAMPLER_INPUT_ACCESSOR_WITHOUT_BOUNDS).
    // (The Draco decode computes its own.)
    repairBounds(doc, meshopt_view);
    unshareAccessors(doc.json);
    doc.input_accessors = doc.json.contains("accessors") ? doc.json["accessors"].size() : 0;
    doc.input_views = doc.json.contains("bufferViews") ? doc.json["bufferViews"].size() : 0;
    return doc;
}

std::string elementsInView(const Document& doc, int64_t view, int64_t offset, size_t n, size_t elem, const uint8_t** data,
                           size_t* stride) {
    const Json& v = doc.json["bufferViews"][size_t(view)];
    const Json* s = member(v, "byteStride");
    if (s && !s->is_number_integer()) return item("bufferViews", view) + ": byteStride is not an integer";
    int64_t byte_stride = s ? s->get<int64_t>() : 0;
    if (byte_stride != 0 && (byte_stride < int64_t(elem) || byte_stride > 252))
        return "byteStride " + std::to_string(byte_stride) + " invalid for elements of " + std::to_string(elem) + " bytes";
    *stride = byte_stride ? size_t(byte_stride) : elem;
    // readDocument checked byteOffset and byteLength of every view, and that it lies inside its buffer.
    uint64_t length = v["byteLength"].get<uint64_t>();
    if (uint64_t(offset) + uint64_t(n - 1) * *stride + elem > length)
        return "data runs past the end of bufferViews[" + std::to_string(view) + "]";
    *data = doc.buffers[v["buffer"].get<size_t>()].data() + v.value("byteOffset", uint64_t(0)) + offset;
    return "";
}

AccessorData readAccessor(const Document& doc, int64_t index) {
    // validateDocument checked everything that is followed here.
    const Json& acc = doc.json["accessors"][size_t(index)];
    AccessorData a;
    a.component_type = int(acc["componentType"].get<int64_t>());
    a.type = acc["type"].get<std::string>();
    a.components = componentCount(a.type);
    a.elem_size = elementSize(a.component_type, a.type);
    a.normalized = acc.value("normalized", false);
    a.count = acc["count"].get<size_t>();
    a.bytes.assign(a.count * a.elem_size, 0);  // no bufferView: zeros (then sparse)
    auto elements = [&](const Json& owner, size_t n, size_t elem, size_t* stride) {
        const uint8_t* data = nullptr;
        std::string why = elementsInView(doc, owner["bufferView"].get<int64_t>(), owner.value("byteOffset", int64_t(0)), n, elem, &data, stride);
        assert(why.empty());
        return data;
    };
    if (acc.contains("bufferView")) {
        size_t stride;
        const uint8_t* src = elements(acc, a.count, a.elem_size, &stride);
        for (size_t i = 0; i < a.count; ++i) memcpy(&a.bytes[i * a.elem_size], src + i * stride, a.elem_size);
    }
    if (const Json* sparse = member(acc, "sparse")) {
        size_t n = (*sparse)["count"].get<size_t>();
        const Json& ind = (*sparse)["indices"];
        uint32_t ics = componentSize(int(ind["componentType"].get<int64_t>()));
        size_t istride, vstride;
        const uint8_t* isrc = elements(ind, n, ics, &istride);
        const uint8_t* vsrc = elements((*sparse)["values"], n, a.elem_size, &vstride);
        for (size_t k = 0; k < n; ++k) {
            uint32_t i = 0;
            memcpy(&i, isrc + k * ics, ics);  // sparse indices are tightly packed, little endian
            memcpy(&a.bytes[size_t(i) * a.elem_size], vsrc + k * a.elem_size, a.elem_size);
        }
    }
    return a;
}

std::vector<float> positionsAsFloat(const AccessorData& a, const std::string& where) {
    if (a.type != "VEC3") fail(ErrorKind::Input, where, "", "POSITION is " + a.type + ", not VEC3");
    std::vector<float> out(a.count * 3);
    for (size_t i = 0; i < a.count; ++i)
        for (uint32_t j = 0; j < 3; ++j) {
            float v = float(componentValue(a, i, j));
            if (!std::isfinite(v)) fail(ErrorKind::Input, where, "", "POSITION " + std::to_string(i) + " is not finite");
            out[i * 3 + j] = v;
        }
    return out;
}

std::vector<uint32_t> indicesAsUint32(const AccessorData& a, const std::string& where) {
    if (a.type != "SCALAR" || (a.component_type != kGltfUnsignedByte && a.component_type != kGltfUnsignedShort && a.component_type != kGltfUnsignedInt))
        fail(ErrorKind::Input, where, "", "indices accessor is not unsigned byte/short/int SCALAR");
    std::vector<uint32_t> out(a.count);
    for (size_t i = 0; i < a.count; ++i) out[i] = uint32_t(rawComponent(a, i, 0));
    return out;
}

}  // namespace gltflod
