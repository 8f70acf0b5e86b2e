// Writing the document: all buffers merged into one (bufferViews remapped), .glb or .gltf + .bin,
// external images embedded in that buffer, copied beside an output in another folder, or kept
// (URIs rewritten), every file through a temporary file that is renamed only once it is complete.
#include "document.h"

#include "meshopt_io.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <set>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

namespace gltflod {
namespace {

namespace fs = std::filesystem;

// Every output error names the file it concerns: "file: message".
[[noreturn]] void failOutput(const std::string& file, const std::string& message) { fail(ErrorKind::Output, file, "", message); }

std::string canonical(const std::string& p) {
    std::error_code ec;
    fs::path c = fs::weakly_canonical(fs::absolute(p.empty() ? std::string(".") : p, ec), ec);
    return ec ? p : c.string();
}

// A file written under a temporary name in its final folder, renamed by commit(), removed
// otherwise.
class TempFile {
public:
    explicit TempFile(const std::string& final_path) : final_(final_path) {
        close(createTempFile(final_path, &temp_));
        slot_ = registerTempFile(temp_.c_str());
    }
    ~TempFile() {
        if (!temp_.empty()) remove(temp_.c_str());
        unregisterTempFile(slot_);
    }
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;

    void write(const void* data, size_t size, const void* data2 = nullptr, size_t size2 = 0) {
        std::ofstream out(temp_, std::ios::binary | std::ios::trunc);
        if (size) out.write(static_cast<const char*>(data), std::streamsize(size));
        if (size2) out.write(static_cast<const char*>(data2), std::streamsize(size2));
        out.close();
        if (!out) failOutput(final_, "write failed (disk full?)");
    }
    void commit() {
        // mkstemp creates 0600; give the output the usual permissions.
        mode_t mask = umask(0);
        umask(mask);
        chmod(temp_.c_str(), 0666 & ~mask);
        if (rename(temp_.c_str(), final_.c_str()) != 0) failOutput(final_, std::string("cannot rename the temporary file (") + strerror(errno) + ")");
        temp_.clear();
        unregisterTempFile(slot_);
        slot_ = -1;
    }

    const std::string& path() const { return final_; }

private:
    std::string final_, temp_;
    int slot_ = -1;
};

// The files of one write, all or nothing: temporary files renamed by commit(), or for an
// in-memory run (WriteOptions::memory) blobs handed over by commit(); dropped otherwise.
class OutputFiles {
public:
    explicit OutputFiles(std::vector<MemoryFile>* memory) : memory_(memory) {}
    void add(const std::string& path, const void* data, size_t size, const void* data2 = nullptr, size_t size2 = 0) {
        if (memory_) {
            const uint8_t *a = static_cast<const uint8_t*>(data), *b = static_cast<const uint8_t*>(data2);
            pending_.push_back({path, std::vector<uint8_t>(a, a + size)});
            if (size2) pending_.back().bytes.insert(pending_.back().bytes.end(), b, b + size2);
            return;
        }
        files_.push_back(std::make_unique<TempFile>(path));
        files_.back()->write(data, size, data2, size2);
    }
    // `placed` (may be null) gets each file's path once it is renamed into place.
    void commit(std::vector<std::string>* placed) {
        for (auto& f : files_) {
            f->commit();
            if (placed) placed->push_back(f->path());
        }
        if (memory_)
            for (MemoryFile& f : pending_) memory_->push_back(std::move(f));
        pending_.clear();
    }

private:
    std::vector<MemoryFile>* memory_;
    std::vector<std::unique_ptr<TempFile>> files_;
    std::vector<MemoryFile> pending_;
};

void put32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

// A relative path with no ".." part and no scheme can be copied into the output folder.
bool copyableRelative(const std::string& path) {
    if (path.empty() || path[0] == '/' || path.find("://") != std::string::npos) return false;
    for (const fs::path& part : fs::path(path))
        if (part == "..") return false;
    return true;
}

// A path as a relative URI: percent-encode the few characters a URI cannot hold as is.
std::string uriEncode(const std::string& path) {
    std::string out;
    for (char c : path) {
        if (c == ' ' || c == '%' || c == '#' || c == '?') {
            char hex[4];
            snprintf(hex, sizeof(hex), "%%%02X", unsigned(uint8_t(c)));
            out += hex;
        } else {
            out += c;
        }
    }
    return out;
}

// glTF needs the MIME type of an image in a bufferView: from its first bytes (the signatures the
// validator reads, imageMagicType), else its name.
std::string imageMimeType(const std::vector<char>& b, const std::string& name) {
    std::string type = imageMagicType(reinterpret_cast<const uint8_t*>(b.data()), b.size());
    if (!type.empty()) return type;
    std::string ext = name.substr(name.find_last_of('.') == std::string::npos ? name.size() : name.find_last_of('.'));
    for (char& c : ext) c = char(tolower(c));
    if (ext == ".png") return "image/png";
    if (ext == ".jpg" || ext == ".jpeg") return "image/jpeg";
    if (ext == ".webp") return "image/webp";
    if (ext == ".ktx2") return "image/ktx2";
    return "";
}

struct EmbeddedImage {
    size_t image = 0;     // index in images[]
    uint64_t offset = 0;  // in the merged buffer
    std::vector<char> bytes;
    std::string mime_type;
};

// images[i] is named by a texture's core "source" (there glTF allows only PNG and JPEG once the
// type is explicit).
std::vector<uint8_t> coreSources(const Json& json, size_t image_count) {
    std::vector<uint8_t> core_source(image_count, 0);
    if (const Json* textures = member(json, "textures"))
        for (const Json& t : *textures)
            if (const Json* s = member(t, "source"))
                if (s->is_number_integer() && s->get<int64_t>() >= 0 && size_t(s->get<int64_t>()) < image_count)
                    core_source[size_t(s->get<int64_t>())] = 1;
    return core_source;
}

// The MIME type an external image file is embedded with, "" when it is not embedded: of no known
// type, or a KTX2 or WebP image that a texture's core source names. One rule for the writer and
// for the plan of copies (plannedImageCopies), so that what is declared is what is written.
std::string embedMimeType(const Json& image, const std::vector<char>& bytes, const std::string& file, bool core_source) {
    // The bytes say what the image is (a declared type that differs would be IMAGE_MIME_TYPE_INVALID
    // once embedded); else the declared type, else the file's extension.
    const Json* mime = member(image, "mimeType");
    std::string type = imageMagicType(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
    if (type.empty()) type = mime && mime->is_string() ? mime->get<std::string>() : imageMimeType(bytes, file);
    bool core = type == "image/png" || type == "image/jpeg";
    return type.empty() || (!core && core_source) ? std::string() : type;
}

// An image file's bytes; false when it cannot be read.
bool readImageFile(const std::string& file, std::vector<char>* bytes) {
    std::ifstream in(file, std::ios::binary);
    bytes->assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    return in.eof() || !in.fail();
}

// The bytes of the external image `uri` names (`file`, resolved against the input's folder): read
// from the filesystem, or the in-memory input's (resolved when it was read). False when there is
// no such regular file or it cannot be read.
bool inputImage(const Document& doc, const std::string& uri, const std::string& file, std::vector<char>* bytes) {
    if (doc.memory) {
        auto it = doc.memory_images.find(uri);
        if (it == doc.memory_images.end()) return false;
        bytes->assign(it->second.begin(), it->second.end());
        return true;
    }
    std::error_code ec;
    return fs::is_regular_file(file, ec) && readImageFile(file, bytes);
}

// Whether that image exists (a regular file, or an image the resolver gave).
bool inputImageExists(const Document& doc, const std::string& uri, const std::string& file) {
    std::error_code ec;
    return doc.memory ? doc.memory_images.count(uri) > 0 : fs::is_regular_file(file, ec);
}

// The external image files to embed, read now, placed at *total (4-byte aligned), which grows.
// An image that is missing, unreadable or not embeddable (embedMimeType) is not embedded: the
// copy step then handles it as before (copied or kept, with its warning).
std::vector<EmbeddedImage> readImagesToEmbed(const Document& doc, const Json& json, uint64_t* total) {
    std::vector<EmbeddedImage> out;
    const Json* images = member(json, "images");
    if (!images) return out;
    const std::vector<uint8_t> core_source = coreSources(json, images->size());
    for (size_t i = 0; i < images->size(); ++i) {
        const Json* uri = member((*images)[i], "uri");
        if (!uri || !uri->is_string() || uri->get<std::string>().compare(0, 5, "data:") == 0) continue;
        std::string file;
        EmbeddedImage e;
        if (!uriFile(doc.dir, uri->get<std::string>(), &file).empty() || !inputImage(doc, uri->get<std::string>(), file, &e.bytes)) continue;
        e.mime_type = embedMimeType((*images)[i], e.bytes, file, core_source[i]);
        if (e.mime_type.empty()) continue;
        e.image = i;
        e.offset = *total;  // 4-byte aligned, as every step keeps it (GLB chunks end aligned)
        *total = (e.offset + e.bytes.size() + 3) & ~uint64_t(3);
        out.push_back(std::move(e));
    }
    return out;
}

// --warnings-as-errors: one error that carries every warning, one a line, as the build log shows it.
[[noreturn]] void failOnWarnings(const std::string& out_path, const std::vector<std::string>& warnings) {
    std::string text = out_path + ": not written: --warnings-as-errors, and the run had " + std::to_string(warnings.size()) +
                       (warnings.size() == 1 ? " warning:" : " warnings:");
    for (const std::string& w : warnings) text += "\n  Warning: " + w;
    throw Error(ErrorKind::Warnings, text);
}

}  // namespace

std::string imagesMode(const std::string& requested, const std::string& out_path) {
    if (!requested.empty()) return requested;
    return endsWith(out_path, ".glb") ? "embed" : "copy";
}

std::vector<std::pair<std::string, std::string>> plannedImageCopies(const std::string& input_path, const Json& json,
                                                                    const std::string& out_path, const std::string& mode) {
    std::vector<std::pair<std::string, std::string>> out;
    const std::string dir = folderOf(input_path), out_dir = folderOf(out_path);
    const Json* images = member(json, "images");
    if (mode == "keep" || !images || !images->is_array() || canonical(out_dir) == canonical(dir)) return out;
    const std::vector<uint8_t> core_source = coreSources(json, images->size());
    for (size_t i = 0; i < images->size(); ++i) {
        const Json* uri = member((*images)[i], "uri");
        if (!uri || !uri->is_string() || uri->get<std::string>().compare(0, 5, "data:") == 0) continue;
        std::string rel = uriToPath(uri->get<std::string>());
        std::error_code ec;
        if (!copyableRelative(rel) || !fs::is_regular_file(dir + rel, ec)) continue;
        // embed copies only what it cannot embed; an unreadable file is neither (a warning).
        std::vector<char> bytes;
        if (mode == "embed" && (!readImageFile(dir + rel, &bytes) || !embedMimeType((*images)[i], bytes, dir + rel, core_source[i]).empty()))
            continue;
        out.emplace_back(dir + rel, out_dir + rel);
    }
    return out;
}

// The files the run reads, canonical: the input, its buffers and the images `json` refers to by
// file. In memory there are none: an output cannot overwrite a blob.
static std::set<std::string> readFiles(const Document& doc, const Json& json) {
    std::set<std::string> out;
    if (doc.memory) return out;
    for (const std::string& in : doc.input_files) out.insert(canonical(in));
    if (const Json* images = member(json, "images"))
        for (const Json& im : *images) {
            const Json* uri = member(im, "uri");
            std::string file;
            if (uri && uri->is_string() && uri->get<std::string>().compare(0, 5, "data:") != 0 &&
                uriFile(doc.dir, uri->get<std::string>(), &file).empty())
                out.insert(canonical(file));
        }
    return out;
}

uint64_t writeDocument(const Document& doc, const Json& json_in, const std::vector<std::vector<uint8_t>>& buffers,
                       const std::string& out_path, std::vector<std::string>* warnings, const std::vector<ExtraOutput>& extra,
                       const WriteOptions& write_options) {
    const bool warnings_as_errors = write_options.warnings_as_errors;
    const std::string images_mode = imagesMode(write_options.images, out_path);
    Json json = json_in;
    bool glb = endsWith(out_path, ".glb");
    std::string out_dir = folderOf(out_path);
    std::string out_name = out_path.substr(out_dir.size());
    // In memory the output has no folder: images are copied into it or kept as they are.
    const bool memory = write_options.memory != nullptr;
    bool same_folder = !memory && canonical(out_dir) == canonical(doc.dir);
    if (!memory) {
        std::error_code ec;
        if (!fs::is_directory(out_dir.empty() ? std::string(".") : out_dir, ec))
            failOutput(out_path, "the folder " + out_dir + " does not exist");
    }

    // One buffer: every buffer with data at a 4-byte aligned offset (keeps each accessor's
    // alignment). EXT_meshopt_compression fallback buffers hold no data and stay buffers of their
    // own, numbered after it; the extension's references to data move like the views do.
    const Json* buffer_json = member(json, "buffers");
    std::vector<uint8_t> virtual_buffer(buffers.size(), 0);
    std::vector<int64_t> new_index(buffers.size(), 0);
    Json fallback_buffers = Json::array();
    // A fallback buffer of a decoded meshopt input has no view left on it: it is dropped.
    // The shared buffer of --emit files (WriteOptions::shared_bin) is one too, with its uri.
    std::vector<uint8_t> referenced(buffers.size(), 0);
    auto reference = [&](const Json& r) {
        int64_t b = r.value("buffer", int64_t(-1));
        if (b >= 0 && size_t(b) < buffers.size()) referenced[size_t(b)] = 1;
    };
    if (const Json* views = member(json, "bufferViews"))
        for (const Json& v : *views) {
            reference(v);
            if (const Json* e = findMeshoptExtension(v)) reference(*e);  // compressed bytes in the shared buffer
        }
    const int64_t shared = write_options.shared_bin.empty() ? -1 : write_options.shared_buffer;
    for (size_t b = 0; b < buffers.size(); ++b) {
        const bool is_shared = int64_t(b) == shared;
        if (buffers[b].empty() && buffer_json && b < buffer_json->size() && (is_shared || isMeshoptFallbackBuffer((*buffer_json)[b]))) {
            virtual_buffer[b] = 1;
            if (!referenced[b]) continue;
            Json fb = (*buffer_json)[b];
            fb.erase("uri");
            if (is_shared) fb["uri"] = uriEncode(write_options.shared_bin.substr(folderOf(write_options.shared_bin).size()));
            fallback_buffers.push_back(std::move(fb));
        }
    }
    // Merge order: doc.first_buffer (the LOD levels), then the others in index order.
    std::vector<size_t> order;
    if (doc.first_buffer >= 0 && size_t(doc.first_buffer) < buffers.size()) order.push_back(size_t(doc.first_buffer));
    for (size_t b = 0; b < buffers.size(); ++b)
        if (int64_t(b) != doc.first_buffer) order.push_back(b);
    std::vector<uint64_t> base(buffers.size());
    uint64_t total = 0;
    int64_t next_virtual = 0;
    for (size_t b : order) {
        base[b] = total;
        if (virtual_buffer[b]) {
            if (referenced[b]) new_index[b] = ++next_virtual;  // shifted below when there is no buffer 0
            continue;
        }
        total = (total + buffers[b].size() + 3) & ~uint64_t(3);
    }
    // --images embed: each external image file after the buffers' data, a bufferView of its own.
    std::vector<EmbeddedImage> embedded;
    if (images_mode == "embed") embedded = readImagesToEmbed(doc, json, &total);
    if (total > UINT32_MAX) failOutput(out_path, "the merged buffer exceeds 4 GiB");
    int64_t first_virtual = total > 0 ? 0 : -1;  // fallback buffers start at 1, or 0 without data
    auto moveRef = [&](Json& ref_owner) {
        size_t b = size_t(ref_owner["buffer"].get<int64_t>());
        if (virtual_buffer[b]) {
            ref_owner["buffer"] = new_index[b] + first_virtual;
            return;
        }
        uint64_t offset = ref_owner.contains("byteOffset") ? ref_owner["byteOffset"].get<uint64_t>() : 0;
        ref_owner["buffer"] = 0;
        if (offset + base[b] != 0 || ref_owner.contains("byteOffset")) ref_owner["byteOffset"] = offset + base[b];
    };
    if (Json* views = json.contains("bufferViews") ? &json["bufferViews"] : nullptr) {
        for (Json& v : *views) {
            moveRef(v);
            if (v.contains("byteOffset") && v["byteOffset"] == 0) v.erase("byteOffset");
            if (v.contains("extensions"))
                for (const char* name : {"EXT_meshopt_compression", "KHR_meshopt_compression"})
                    if (v["extensions"].contains(name)) moveRef(v["extensions"][name]);
        }
    }
    for (const EmbeddedImage& e : embedded) {
        if (!json.contains("bufferViews")) json["bufferViews"] = Json::array();
        Json view = {{"buffer", 0}, {"byteLength", e.bytes.size()}};
        if (e.offset) view["byteOffset"] = e.offset;
        json["bufferViews"].push_back(std::move(view));
        Json& image = json["images"][e.image];
        image.erase("uri");
        image["bufferView"] = json["bufferViews"].size() - 1;
        image["mimeType"] = e.mime_type;
    }

    // The .bin of a .gltf output must not take the name of an image it refers to.
    std::string stem = out_name.substr(0, out_name.find_last_of('.'));
    std::string bin_name = stem + ".bin";
    auto nameTaken = [&](const std::string& name) {
        if (const Json* images = member(json, "images"))
            for (const Json& im : *images)
                if (const Json* uri = member(im, "uri"))
                    if (uri->is_string() && uriToPath(uri->get<std::string>()) == name) return true;
        return false;
    };
    while (nameTaken(bin_name)) bin_name = stem + ".lod" + std::to_string(bin_name.size()) + ".bin";
    std::string bin_uri = uriEncode(bin_name);

    Json out_buffers = Json::array();
    if (total > 0) {
        Json buffer = Json::object();
        if (!glb) buffer["uri"] = bin_uri;
        buffer["byteLength"] = total;
        out_buffers.push_back(std::move(buffer));
    }
    for (Json& fb : fallback_buffers) out_buffers.push_back(std::move(fb));
    if (out_buffers.empty()) json.erase("buffers");
    else json["buffers"] = std::move(out_buffers);


    // External images not embedded (copy, keep, or what embed left): the references stay; files
    // are copied when the output is elsewhere, or (keep) the URIs lead back to them.
    struct Copy {
        std::string from, to, uri;
    };
    std::vector<Copy> copies;
    if (const Json* images = member(json, "images")) {
        for (size_t i = 0; i < images->size(); ++i) {
            const Json* uri = member((*images)[i], "uri");
            if (!uri || !uri->is_string()) continue;
            std::string u = uri->get<std::string>();
            if (u.compare(0, 5, "data:") == 0) continue;
            std::string rel = uriToPath(u);
            std::string where = item("images", int64_t(i));
            std::error_code ec;
            if (!copyableRelative(rel)) {
                if (!same_folder) warnings->push_back(located(doc.path, where, u + " is not a plain relative path; reference kept, file not copied"));
                continue;
            }
            if (!inputImageExists(doc, u, doc.dir + rel)) {
                warnings->push_back(located(doc.path, where, doc.dir + rel + " not found; reference kept"));
                continue;
            }
            if (same_folder || (memory && images_mode == "keep")) continue;
            if (images_mode == "keep") {
                // The file stays where it is; the URI now leads there from the output's folder.
                fs::path to = fs::relative(canonical(doc.dir + rel), canonical(out_dir), ec);
                if (!ec && !to.empty()) json["images"][i]["uri"] = uriEncode(to.generic_string());
                continue;
            }
            if (write_options.copy_images) copies.push_back({doc.dir + rel, out_dir + rel, u});
        }
    }

    // Never overwrite a file the run reads (the input, its buffers, its images), nor one output
    // with another: all checked before anything is written.
    {
        std::vector<std::string> outputs = {out_path};
        if (!glb && (total > 0 || !write_options.shared_bin.empty())) outputs.push_back(out_dir + bin_name);
        for (const ExtraOutput& e : extra) outputs.push_back(e.path);
        std::set<std::pair<std::string, std::string>> copied;  // two images of one file: one copy
        for (const Copy& c : copies)
            if (copied.emplace(canonical(c.from), canonical(c.to)).second) outputs.push_back(c.to);
        std::set<std::string> input_set = readFiles(doc, json_in), output_set;
        for (const std::string& o : outputs) {
            std::string c = canonical(o);
            if (input_set.count(c)) fail(ErrorKind::Usage, o, "", "the output would overwrite a file the run reads");
            if (!output_set.insert(c).second) fail(ErrorKind::Usage, o, "", "two of the run's outputs would be this one file");
        }
    }

    // Every required extension is also used (UNSATISFIED_DEPENDENCY otherwise), whatever the
    // input said or the steps dropped.
    if (const Json* req = member(json, "extensionsRequired"); req && req->is_array())
        for (const Json& name : Json(*req)) {  // a copy: adding extensionsUsed moves the members
            Json& used = arrayMember(json, "extensionsUsed");
            if (std::find(used.begin(), used.end(), name) == used.end()) used.push_back(name);
        }
    std::string text = json.dump();
    OutputFiles files(write_options.memory);
    for (const Copy& c : copies) {
        std::error_code ec;
        fs::path parent = fs::path(c.to).parent_path();
        if (!parent.empty() && !memory) fs::create_directories(parent, ec);
        std::vector<char> bytes;
        if (!inputImage(doc, c.uri, c.from, &bytes)) {
            warnings->push_back(located(c.from, "", "cannot read; reference kept, file not copied"));
            continue;
        }
        files.add(c.to, bytes.data(), bytes.size());
    }

    std::vector<uint8_t> bin;
    bin.reserve(size_t(total));
    for (size_t b : order) {
        if (virtual_buffer[b]) continue;
        bin.resize(size_t(base[b]), 0);
        bin.insert(bin.end(), buffers[b].begin(), buffers[b].end());
    }
    for (const EmbeddedImage& e : embedded) {
        bin.resize(size_t(e.offset), 0);
        bin.insert(bin.end(), e.bytes.begin(), e.bytes.end());
    }
    bin.resize(size_t(total), 0);

    uint64_t main_size;
    if (glb) {
        while (text.size() % 4) text.push_back(' ');
        std::vector<uint8_t> header;
        uint64_t length = 12 + 8 + text.size() + (total ? 8 + total : 0);
        if (length > UINT32_MAX) failOutput(out_path, "the GLB would exceed 4 GiB");
        put32(header, 0x46546C67);  // "glTF"
        put32(header, 2);
        put32(header, uint32_t(length));
        put32(header, uint32_t(text.size()));
        put32(header, 0x4E4F534A);  // "JSON"
        header.insert(header.end(), text.begin(), text.end());
        if (total) {
            put32(header, uint32_t(total));
            put32(header, 0x004E4942);  // "BIN\0"
        }
        files.add(out_path, header.data(), header.size(), bin.data(), bin.size());
        main_size = length;
    } else {
        if (total || !write_options.shared_bin.empty()) files.add(out_dir + bin_name, bin.data(), bin.size());
        text.push_back('\n');
        files.add(out_path, text.data(), text.size());
        main_size = text.size();
    }
    // Every warning is known now (the image copies add theirs); the temporary files go away unrenamed.
    if (warnings_as_errors && !warnings->empty()) failOnWarnings(out_path, *warnings);
    // The extra files (the report) last: they may describe the main file.
    OutputFiles extra_files(write_options.memory);
    for (const ExtraOutput& e : extra) {
        std::string contents = e.contents(main_size);
        extra_files.add(e.path, contents.data(), contents.size());
    }
    // Everything is written; rename, the main file last so it never refers to a missing .bin.
    extra_files.commit(write_options.placed);
    files.commit(write_options.placed);
    return main_size;
}

void writeBufferFile(const Document& doc, const std::string& path, const std::vector<uint8_t>& data, const WriteOptions& write_options) {
    if (!write_options.memory && readFiles(doc, doc.json).count(canonical(path)))
        fail(ErrorKind::Usage, path, "", "the output would overwrite a file the run reads");
    OutputFiles files(write_options.memory);
    files.add(path, data.data(), data.size());
    files.commit(write_options.placed);
}

}  // namespace gltflod
