// Internal: the glTF layer's document model and vocabulary. The document as read (JSON tree kept
// as is, buffer bytes loaded) plus the streams a run adds in memory; reading, validating and
// decoding accessors; the writer; the one place that creates accessors and views (Appender); and
// the glTF numbers and small helpers every part of the tool shares. Properties this tool does not
// know are never dropped: the JSON tree carries them.
#pragma once

#include "gltflod.h"
#include "parallel.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <map>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

namespace gltflod {

// Insertion-ordered, so the output keeps the input's key order.
using Json = nlohmann::ordered_json;

// ---------------------------------------------------------------------------------------------
// glTF 2.0 vocabulary: the numbers of the spec, and the rules every part of the tool shares
// ---------------------------------------------------------------------------------------------

// accessor.componentType
constexpr int kGltfByte = 5120, kGltfUnsignedByte = 5121, kGltfShort = 5122, kGltfUnsignedShort = 5123,
              kGltfUnsignedInt = 5125, kGltfFloat = 5126;
// bufferView.target
constexpr int kGltfArrayBuffer = 34962, kGltfElementArrayBuffer = 34963;
// mesh.primitive.mode (POINTS 0, LINES 1, LINE_LOOP 2, LINE_STRIP 3)
constexpr int64_t kGltfTriangles = 4, kGltfTriangleStrip = 5, kGltfTriangleFan = 6;

// Bytes per component of a component type; 0 when invalid.
uint32_t componentSize(int component_type);
// Components of an accessor type ("VEC3" -> 3); 0 when invalid.
uint32_t componentCount(const std::string& type);
// Bytes per element of an accessor, with the matrix column padding of the spec ("Data
// Alignment": MAT2/MAT3 columns of bytes or shorts start on 4-byte boundaries); 0 when invalid.
uint32_t elementSize(int component_type, const std::string& type);

// The component type of an index accessor: the narrowest of unsigned byte, short and int, and at
// least `narrowest` (unsigned int when that is neither byte nor short), whose largest value (the
// primitive restart value) is above max_index. Written indices get at least unsigned short;
// decoded Draco input keeps the type its accessor declared when the values fit.
int indexComponentType(uint32_t max_index, int narrowest = kGltfUnsignedShort);
// Index values stored as `component_type` (unsigned byte, short or int), little endian.
std::vector<uint8_t> packIndices(const std::vector<uint32_t>& indices, int component_type);

// primitive.mode, TRIANGLES when absent.
int64_t primitiveMode(const Json& primitive);
// The accessor object has min or max.
bool hasBounds(const Json& accessor);

// The elements of one accessor, decoded densely (sparse substitution applied), bytes as stored.
struct AccessorData {
    int component_type = 0;   // kGltfByte..kGltfFloat
    uint32_t components = 0;  // per element: 1 for SCALAR ... 16 for MAT4
    uint32_t elem_size = 0;   // bytes per element, with the matrix column padding of the spec
    size_t count = 0;
    bool normalized = false;
    std::string type;            // "SCALAR", "VEC3", ...
    std::vector<uint8_t> bytes;  // count * elem_size
};

// An accessor gltf-lod makes (LOD streams, quantized, reordered or Draco-decoded data): held in
// memory, with what its accessor and bufferView will say, until the output is emitted.
struct NewAccessor {
    AccessorData data;
    int target = 0;       // bufferView target when appended (kGltfArrayBuffer, kGltfElementArrayBuffer,
                          // 0), or kNoView: an accessor without data (Draco output without fallback)
    bool bounds = false;  // min/max of the stored values
    bool unit_vectors = false;  // 8-bit NORMAL or TANGENT from --quantize: meshopt's OCTAHEDRAL filter fits
};
constexpr int kNoView = -1;

// The document of one run. The JSON tree carries everything that is not mesh data, so unknown
// properties round-trip. Mesh data gltf-lod adds is not written into it while the run decides:
// an accessor id below input_accessors is an accessor of the input (doc.json["accessors"], bytes
// in `buffers`), id input_accessors + i is new_accessors[i]; likewise bufferView ids from
// input_views on are new_views (Draco payloads). Primitives, skins and animations hold such ids
// until the output is emitted, once (emitAppended, or repack for compressed output), which
// writes every stream once and gives it its final index.
struct Document {
    std::string path;  // as given, used in messages
    std::string dir;   // folder of the input, for relative URIs ("" = current folder)
    Json json;
    std::vector<std::vector<uint8_t>> buffers;  // buffers[i] holds exactly buffers[i].byteLength bytes (empty for a meshopt fallback buffer)
    std::vector<std::string> input_files;  // the file and every external buffer file read
    std::vector<std::string> warnings;

    size_t input_accessors = 0, input_views = 0;  // as read (decoded input included)
    // Accessors decodeDracoPrimitives added for a primitive that shares an input accessor with
    // another Draco primitive, and the copies repairDocument made for an accessor's second use
    // (indices and a vertex attribute, say) -> that input accessor; messages name the input's.
    std::map<int64_t, int64_t> decoded_copies;
    // Buffers from this index on hold decoded Draco and meshopt data (set by readDocument).
    size_t decoded_buffers_from = SIZE_MAX;
    // repairDocument declared KHR_mesh_quantization, which the input used without extensionsUsed:
    // the validator then rejects the quantized formats and never reads their values, so the
    // plain NORMAL/TANGENT values are checked as decoded ones are (validateDocument).
    bool undeclared_quantization = false;
    std::deque<NewAccessor> new_accessors;  // a deque: references stay valid while steps add more
    std::vector<std::vector<uint8_t>> new_views;
    std::vector<std::unique_ptr<AccessorData>> decoded;  // input accessors decoded for the steps, by id
    // The buffer writeDocument puts first in the merged buffer, -1 = none: emitAppended's LOD
    // levels (coarsest first), so that they precede LOD0's input data.
    int64_t first_buffer = -1;
    // processMemory: the input's bytes and resolver (null: the filesystem). Its image files are
    // resolved once, when the document is read, into memory_images (by uri as written; an image
    // the resolver does not give is absent, as a missing file); memory_bytes counts every byte
    // the input and the resolver gave (the report's input_bytes).
    const MemoryInput* memory = nullptr;
    std::map<std::string, std::vector<uint8_t>> memory_images;
    uint64_t memory_bytes = 0;
};

// What reading may use and follow.
struct ReadLimits {
    // The declared sizes (used buffers, accessors without a bufferView, decoded meshopt views,
    // bytes_per_vertex per vertex of every triangle primitive) must fit in max_memory bytes;
    // checked before anything is allocated for them.
    uint64_t max_memory = UINT64_MAX;
    uint64_t bytes_per_vertex = 0;
    // Buffer and image uris outside the input's folder (absolute, "..", symbolic links out of
    // it) are an Input error unless this is set; schemes other than data: always are.
    bool allow_external_uris = false;
    // Decoded skin weights that do not sum to 1 are renormalized (repairDecodedWeights, with a
    // warning); off, they stay as decoded (the tests' lossless-decode checks read them so).
    bool repair_decoded_weights = true;
};

// Reads a .gltf (external or data: URIs) or .glb file, decodes compressed input (decode.h) and
// validates the result (validateDocument). Throws Error naming the file and object: Input for a
// malformed file, Unsupported for a required extension the tool does not know. Only regular
// files are opened, and only buffers some bufferView uses are read. With `memory`, the file is
// memory->data and its external files come from memory->resolver (path then only names it).
Document readDocument(const std::string& path, const ReadLimits& limits = ReadLimits(), const MemoryInput* memory = nullptr);

// The file a buffer or image uri (not data:) names: "" with *file set, else why it is refused
// (see ReadLimits::allow_external_uris). For an in-memory input (doc.memory) the test is on the
// path alone (no ".." out of the input's folder, not absolute), and *file is normalized: what
// the resolver gets.
std::string resolveUri(const Document& doc, const std::string& uri, bool allow_external, std::string* file);

// Reads the whole of a regular file of at most max_bytes into *data: "" on success, else why not
// ("FILE: not a regular file" for a folder, FIFO or device, which is never opened for reading;
// "FILE: 0.07 GB, over LIMIT of 0.06 GB"). Every file a run reads goes through it or readDocument.
std::string readRegularFile(const std::string& file, uint64_t max_bytes, const char* limit, std::vector<uint8_t>* data);
// The largest list file (@list) and config file read: 64 MiB, about 700,000 paths.
constexpr uint64_t kMaxSmallFileBytes = uint64_t(64) << 20;

// "4.80 GB", for messages.
std::string gigabytes(uint64_t bytes);
// Half the machine's RAM: the default --max-memory.
uint64_t defaultMaxMemory();

// Checks every reference the tool follows after reading, in the manner of cgltf_validate:
// accessors (types, counts, data inside their bufferViews, sparse indices), meshes (primitive
// modes, attributes and targets in range and of one count, POSITION VEC3, index accessors and
// their values), nodes (mesh, skin, children, MSFT_lod ids, EXT_mesh_gpu_instancing accessors),
// skins (joints, inverseBindMatrices float MAT4 per joint), animations (samplers, channels,
// targets), images (bufferView) and the extension lists. readDocument runs it last; after it,
// the tool indexes the JSON tree without checks. Throws Error(Input) naming the file and object.
// references_only: check the structure and every reference, not the values (for the document as
// read, before decodeDracoPrimitives appends accessors and views that an input reference past the
// input's own must not reach).
void validateDocument(const Document& doc, bool references_only = false);
// The lossless, obvious repairs of an input the validator would reject, made before
// validateDocument, each with a warning: extensionsUsed/extensionsRequired listed once each,
// every extension the document uses declared, scenes[].nodes listed once and roots only (see
// rootSceneNodes); empty arrays the schema gives at least one item (scenes[].nodes,
// nodes[].children, weights, top-level lists) are dropped silently. What cannot be fixed without
// guessing validateDocument refuses.
void repairDocument(Document& doc);

// The MIME type the Khronos validator reads in an image's first bytes (PNG, JPEG, WebP, KTX2:
// the full signatures, in at least 14 bytes), "" when none of them.
std::string imageMagicType(const uint8_t* bytes, size_t n);
// What the validator finds wrong in the header of a PNG, JPEG or WebP (the part it reads: a
// PNG's chunks up to the first IDAT, a JPEG's segments up to the frame header, a WebP's first 30
// bytes), as a phrase ("it ends before its first IDAT chunk"); "" when nothing or another type.
// *truncated: the bytes end within that part (IMAGE_UNEXPECTED_EOS), else it is malformed
// (IMAGE_DATA_INVALID).
std::string imageHeaderProblem(const uint8_t* bytes, size_t n, bool* truncated);
// The bytes images[image].uri gives (a data: URI decoded, else the first max_bytes of its file),
// *name what messages call them ("file /path/tex.png", "in its data: URI"); false when there are
// none to check (a missing or unreadable file, which the writer reports).
using ImageUriReader = std::function<bool(size_t image, uint64_t max_bytes, std::vector<uint8_t>* bytes, std::string* name)>;
// Every image's bytes (in a bufferView, a data: URI or a file) as the validator reads them: a
// header it finds cut short or malformed is Error(Input) naming images[i] and the bytes; a data:
// URI's media type other than its bytes' type (INVALID_URI) is set to it, a data: URI of bytes
// of no type the validator knows moves into a new bufferView (where its media type names an image
// type, else Error(Input)), and a mimeType that contradicts the bytes (IMAGE_MIME_TYPE_INVALID)
// gets their type where that is PNG, JPEG or WebP, each repair with a warning. Run once the
// buffers are read and every view is checked to lie inside its buffer.
void repairImageTypes(Document& doc, const ImageUriReader& read_uri);

// The n elements of `elem` bytes at byte offset `offset` of bufferViews[view]: "" with *data
// and *stride (the view's byteStride, elem when it has none) set when they lie inside the view,
// else why not. The view itself must be valid (readDocument checks every view first).
std::string elementsInView(const Document& doc, int64_t view, int64_t offset, size_t n, size_t elem, const uint8_t** data,
                           size_t* stride);

// Decodes accessors[index] of a validated document.
AccessorData readAccessor(const Document& doc, int64_t index);
// The same; mesh_levels.cpp names the referring object, which a validated document no longer
// needs.
inline AccessorData readAccessor(const Document& doc, int64_t index, const std::string& /*where*/) { return readAccessor(doc, index); }

// The elements order[0..n) of a, bytes copied (compaction and reordering of vertex streams).
AccessorData gatherElements(const AccessorData& a, const std::vector<uint32_t>& order);

// Component j of element i as a number: the stored value, not normalized.
double rawComponent(const AccessorData& a, size_t i, uint32_t j);
// Component j of element i as glTF maps it: the stored value, or for a normalized accessor of
// integers v / (2^bits - 1) unsigned and max(v / (2^(bits-1) - 1), -1) signed.
double componentValue(const AccessorData& a, size_t i, uint32_t j);
// Sets accessor.min / accessor.max to the stored values of a (integers as integers, as the spec
// wants also for normalized accessors).
void setBounds(Json& accessor, const AccessorData& a);

// Positions as float x3 (normalized integers mapped per the glTF spec). Requires a VEC3 accessor.
std::vector<float> positionsAsFloat(const AccessorData& a, const std::string& where);

// Index values as uint32 (unsigned byte/short/int SCALAR).
std::vector<uint32_t> indicesAsUint32(const AccessorData& a, const std::string& where);

// Writes the document: every buffer (doc.buffers, one per JSON buffer) is merged into one
// buffer, bufferViews are remapped, and the result goes to out_path as .glb (one BIN chunk) or
// .gltf (+ <stem>.bin beside it). External images (WriteOptions::images) are embedded in the
// merged buffer, each in a bufferView of its own after all other data (embed), copied beside an
// output in another folder, keeping their relative paths (copy), or left where they are with
// their URIs rewritten relative to the output (keep). Every file goes through a temporary file renamed
// at the end. Throws Error(ErrorKind::Output) when it cannot write; adds warnings to `warnings`.
// Returns the size of the main output file in bytes.
// `extra` files (the report) are written in the same step, their contents made from the main
// file's size once everything else is written: when any file cannot be written, none is.
// WriteOptions::warnings_as_errors: any warning (those already in `warnings` included) throws
// Error(ErrorKind::Warnings) listing them, before anything is renamed into place.
// WriteOptions::images: LodOptions::images ("" = embed for .glb, copy for .gltf).
// WriteOptions::memory (processMemory): every file goes into it, {path as the file would have,
// bytes}, once all are complete, and the filesystem is not touched; a document read from memory
// has its images in doc.memory_images, and "keep" leaves their uris as they are.
// WriteOptions::shared_bin (--emit files, .gltf): the path of the level files' shared buffer
// file, which writeLevelFiles writes once (writeBufferFile); buffers[shared_buffer] (empty, if
// >= 0) stands for it: a buffer of its own, not merged, its uri that file's name beside the
// output. With shared_bin set the .bin is written even when no data is left for it, since
// --print-outputs names it from the input alone.
// WriteOptions::copy_images false (--emit files' level files): the image files are not copied (the
// uris are what copy_images would give): the output, written last, copies the same ones in its
// all-or-nothing step, so that a failed run leaves none, and never removes one that another input
// of a batch copied too.
// WriteOptions::placed: each file's path is appended once it is in place (renamed; not in memory),
// also when a later rename fails: what writeLevelFiles removes when a later file fails.
struct WriteOptions {
    bool warnings_as_errors = false;
    std::string images;
    std::vector<MemoryFile>* memory = nullptr;
    std::string shared_bin;
    int64_t shared_buffer = -1;
    bool copy_images = true;
    std::vector<std::string>* placed = nullptr;
};
// The image mode in effect for an output path ("embed", "copy" or "keep").
std::string imagesMode(const std::string& requested, const std::string& out_path);
// The image files writeDocument would copy in the image mode `mode` (imagesMode): {source,
// destination}, for the images of `json` (the input `input_path`) written beside `out_path`.
// copy: every external image file; embed: those it cannot embed (KTX2/WebP as a core source, an
// unknown type); keep: none.
std::vector<std::pair<std::string, std::string>> plannedImageCopies(const std::string& input_path, const Json& json,
                                                                    const std::string& out_path, const std::string& mode);
struct ExtraOutput {
    std::string path;
    std::function<std::string(uint64_t main_size)> contents;
};
uint64_t writeDocument(const Document& doc, const Json& json, const std::vector<std::vector<uint8_t>>& buffers,
                       const std::string& out_path, std::vector<std::string>* warnings, const std::vector<ExtraOutput>& extra = {},
                       const WriteOptions& write_options = {});
// One buffer file (the shared .bin of --emit files) through a temporary file renamed when it is
// complete, or into WriteOptions::memory; refused when it would overwrite a file `doc` was read from.
void writeBufferFile(const Document& doc, const std::string& path, const std::vector<uint8_t>& data, const WriteOptions& write_options);

// schema_version and generator: the first fields of every report object (pipeline.cpp), a batch's
// failed entries included.
Json reportHeader();

// The one format of error and warning text (STYLE.md 7): "file: object: message", or
// "file: message" when object is empty; the object is its JSON path, e.g. meshes[3].primitives[0].
std::string located(const std::string& file, const std::string& object, const std::string& message);
// Throws Error(kind, located(file, object, message)).
[[noreturn]] void fail(ErrorKind kind, const std::string& file, const std::string& object, const std::string& message);

// LodOptions::cancel is set; and the one error of a cancelled run, "file: cancelled".
inline bool cancelled(const std::atomic<bool>* cancel) { return cancel && cancel->load(); }
inline void checkCancel(const std::atomic<bool>* cancel, const std::string& file) {
    if (cancelled(cancel)) fail(ErrorKind::Cancelled, file, "", "cancelled");
}

// Helpers for messages and lookups on a const JSON tree (never inserts).
inline const Json* member(const Json& j, const char* key) {
    if (!j.is_object()) return nullptr;
    auto it = j.find(key);
    return it == j.end() ? nullptr : &*it;
}
// An integer member, or `fallback` when absent; throws Error(Input) naming `where` ("file:
// object") when present but not an integer.
int64_t intMember(const Json& j, const char* key, int64_t fallback, const std::string& where);

// "meshes[3]": an object of a top-level array, for messages.
std::string item(const char* array, int64_t i);

// The n of a semantic "<prefix>n" ("TEXCOORD_", "COLOR_", ...), or -1.
int64_t setNumber(const std::string& name, const char* prefix);
// The texture coordinate set a textureInfo reads: its texCoord, or KHR_texture_transform's
// override (0 when neither is an integer).
int64_t textureInfoSet(const Json& info);
// Calls fn(info, key) for every textureInfo of a material: every object under a key ending in
// "Texture", in the core properties and in any extension (so unknown extensions that follow the
// naming are seen too). The walk stops at depth 8, which materials never come near. J is Json or
// const Json.
template <class J, class F>
void forEachTextureInfo(J& material, F&& fn, int depth = 0) {
    if (!material.is_object() || depth > 8) return;
    for (auto it = material.begin(); it != material.end(); ++it) {
        if (!it.value().is_object()) continue;
        const std::string& key = it.key();
        if (key.size() >= 7 && key.compare(key.size() - 7, 7, "Texture") == 0) fn(it.value(), key);
        forEachTextureInfo(it.value(), fn, depth + 1);
    }
}

// The accessor index a reference holds, -1 when it is not an integer.
int64_t accessorIndex(const Json& j);
// json[key] as an array (created, or replaced when it is something else).
Json& arrayMember(Json& json, const char* key);
// Adds `name` to json[list] ("extensionsUsed" / "extensionsRequired") unless it is there.
void addExtensionName(Json& json, const char* list, const char* name);

bool startsWith(const std::string& s, const char* prefix);
bool endsWith(const std::string& s, const char* suffix);
// The folder of a path, with its trailing '/' ("" for a bare file name): what relative URIs
// resolve against.
std::string folderOf(const std::string& path);

using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point start);

// parallelFor and parallelForWithin, the one thread pool: src/parallel.h (the core uses it too).

// Percent-decodes a relative URI into a file path.
std::string uriToPath(const std::string& uri);
// The file a buffer or image uri (not data:) names, resolved against `dir` (the input's folder,
// "" or ending in '/'): "" with *file set, else why it names no file (a scheme such as http:,
// an empty path or a NUL). Whether the file may be read is resolveUri's question.
std::string uriFile(const std::string& dir, const std::string& uri, std::string* file);

// The JSON text of `path` parsed in linear time: nesting deeper than 256 levels, objects whose
// members would take more than 2^28 key comparisons to insert (ordered_json searches the earlier
// keys) and syntax errors are Error(Input) "path: invalid JSON: ..." (read.cpp).
Json parseJsonText(const std::string& path, const char* begin, const char* end);

// The JSON of a .gltf, or of a GLB's first chunk, without checking the rest (depfile.cpp).
// Throws Error(Input) naming the file when it cannot be read or parsed.
Json readJsonOnly(const std::string& path);

// The files a run on `path` reads (depfile.cpp): `path` as given, then each buffer and image URI
// of `json` that is not a data: URI and has no scheme, percent-decoded and resolved against the
// folder of `path`, in index order (buffers first), without duplicates.
std::vector<std::string> documentDependencies(const std::string& path, const Json& json);

// Appends `bin` (padded to 4 bytes) as a new buffer of the document: doc.buffers and the JSON.
// Nothing when bin is empty.
void appendBuffer(Document& doc, std::vector<uint8_t> bin);

// The temporary files of writes in progress, for installTemporaryFileCleanup's signal handler:
// registerTempFile returns a slot (-1 when all 64 are taken or the path is too long: that file is
// then not cleaned up on a signal), unregisterTempFile frees it once the file is renamed or removed.
// A registered empty folder is removed too, after the files.
int registerTempFile(const char* path);
void unregisterTempFile(int slot);
// Creates (mkstemp, 0600) the temporary file of a write to final_path, in its folder, named
// "<final_path>.tmp-<pid>-XXXXXX" so that a later run can tell a file a killed run left: first
// removes those of final_path whose process no longer exists. Returns the open descriptor, the
// name in *temp_path; throws Error(Output) naming final_path when it cannot be created.
int createTempFile(const std::string& final_path, std::string* temp_path);

// True for the extensions gltf-lod passes through untouched: known, and known to refer to no
// accessor, bufferView or buffer by index (EXT_mesh_gpu_instancing's accessors are followed).
bool passThroughExtension(const std::string& name);

// ---------------------------------------------------------------------------------------------
// Accessors by id while a run decides (see Document); the steps between reading and emission
// use these rather than the JSON or the buffers
// ---------------------------------------------------------------------------------------------

// The elements of accessor `id`: a new accessor's data, or the input accessor decoded (once).
const AccessorData& elements(Document& doc, int64_t id);
// Frees an input accessor's decoded copy (elements() decodes it again if asked); no-op for a
// new accessor. For a step that has taken its own copy of data nothing else will read.
void releaseElements(Document& doc, int64_t id);
size_t elementCount(const Document& doc, int64_t id);
int componentType(const Document& doc, int64_t id);
// Whether the accessor has (input) or will get (new) min/max.
bool hasBounds(const Document& doc, int64_t id);
// Input accessors only can be sparse.
bool isSparse(const Document& doc, int64_t id);
// The new accessor with this id (id >= doc.input_accessors).
NewAccessor& newAccessor(Document& doc, int64_t id);

// Adds a new accessor; returns its id. target: see NewAccessor.
int64_t addAccessor(Document& doc, AccessorData data, int target, bool bounds);
// A vertex stream (kGltfArrayBuffer).
inline int64_t addAttribute(Document& doc, AccessorData data, bool bounds) { return addAccessor(doc, std::move(data), kGltfArrayBuffer, bounds); }
// Index values, stored in the type indexComponentType gives for vertex_count vertices.
int64_t addIndices(Document& doc, const std::vector<uint32_t>& indices, uint32_t vertex_count, int target = kGltfElementArrayBuffer);
// A bufferView of raw bytes (a Draco payload); returns its id.
int64_t addView(Document& doc, std::vector<uint8_t> bytes);

// Writes every new accessor (in id order, with a view each) and new view into one new buffer
// after the input's, which stays as it is: the output without compression (and with
// compression when an unknown extension forbids renumbering). Ids become indices unchanged.
void emitAppended(Document& doc);

// ---------------------------------------------------------------------------------------------
// Writing JSON objects
// ---------------------------------------------------------------------------------------------

struct MeshoptEncoded;

// The one place that creates bufferViews and accessors in the JSON. Bytes go into one buffer
// (index `buffer`, bytes in `bin`), every view starts on a 4-byte boundary, vertex elements
// (kGltfArrayBuffer) are padded to a multiple of 4 bytes (glTF 2.0, "Data Alignment").
class Appender {
public:
    // Vertex views written for gltf-lod's own streams always get a byteStride; decoded input
    // keeps the reader's layout, a byteStride only where padding needs one.
    enum class Stride { Always, WhenPadded };

    Appender(Json& json, std::vector<uint8_t>& bin, int64_t buffer) : json_(json), bin_(bin), buffer_(buffer) {}
    // A view of count elements of elem bytes; target kGltfArrayBuffer, kGltfElementArrayBuffer or
    // 0 (none).
    int64_t view(const uint8_t* data, size_t elem, size_t count, int target, Stride stride = Stride::Always);
    // A view whose data is EXT_meshopt_compression-encoded (`encoded` from count elements of
    // `stride` bytes, the padded layout view() writes): the compressed bytes go into this
    // buffer; the view keeps the decoded layout in buffer `fallback_buffer`, at *fallback_offset
    // (4-aligned, then advanced past it), as the extension's fallback rules want (meshopt_io.h).
    int64_t meshoptView(MeshoptEncoded encoded, size_t stride, size_t count, int target, int64_t fallback_buffer,
                        uint64_t* fallback_offset);
    // An accessor of a's elements: on a new view of `target` (kNoView: none), min/max of
    // *bounds (the stored values, as the spec wants; usually a itself) when given and not empty.
    int64_t accessor(const AccessorData& a, int target, const AccessorData* bounds);
    // Appends an accessor object (one made elsewhere, e.g. decoded input keeping its accessor's
    // other properties); returns its index.
    int64_t add(Json accessor);
    // The JSON of an accessor of a's elements on bufferView `view` (kNoView: none); see accessor().
    static Json accessorJson(const AccessorData& a, int64_t view, const AccessorData* bounds);

private:
    Json& json_;
    std::vector<uint8_t>& bin_;
    int64_t buffer_;
};

// Count elements of elem bytes as a view of `target` lays them out: vertex elements padded to a
// multiple of 4 with zeros; *stride receives the element stride.
std::vector<uint8_t> viewLayout(const uint8_t* data, size_t elem, size_t count, int target, size_t* stride);

}  // namespace gltflod
