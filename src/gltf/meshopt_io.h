// Internal: the EXT_meshopt_compression / KHR_meshopt_compression bufferView codec, on
// top of meshoptimizer 0.18 (Debian libmeshoptimizer-dev). Decoding turns a compressed bufferView
// into the bytes its byteLength describes; encoding produces the compressed bytes plus the
// extension JSON for one bufferView. Nothing here touches the document: the pipeline looks the
// extension up, hands over the source buffer and stores the result.
//
// Fallback-buffer convention for `--meshopt` output (extension spec, "Fallback buffers"):
//   - The compressed bytes go into a real buffer (in a .glb: buffer 0, the BIN chunk), referenced
//     only by the extension objects: `bufferView.extensions.EXT_meshopt_compression.buffer`.
//   - The parent bufferView keeps the ordinary glTF layout of the DECODED data: its `buffer` is a
//     fallback buffer, its byteOffset/byteLength (= count * byteStride) and byteStride (vertex data
//     only) describe where the uncompressed bytes would be. Accessors refer to the parent bufferView
//     as usual and describe the decoded data (for filtered data: the filter's decoded form).
//   - The fallback buffer is `{"byteLength": N, "extensions": {"EXT_meshopt_compression":
//     {"fallback": true}}}` with NO uri; N covers every parent bufferView placed in it (4-byte
//     aligned, non-overlapping). In a .glb it must have index 1 or above (index 0 is the BIN chunk).
//     It is referenced only by bufferViews that carry the extension, never from extension JSON.
//   - A fallback buffer without data means the file cannot be read without the extension, so
//     EXT_meshopt_compression goes into extensionsRequired as well as extensionsUsed.
//   - Codec versions: EXT_meshopt_compression specifies the vertex codec version 0 (header 0xa0,
//     0.18's default) and the index codecs version 1 (0xe1, 0xd1). meshoptimizer 0.18 defaults to
//     index version 0, so the first call of encodeMeshoptIndices sets meshopt_encodeIndexVersion(1)
//     once (std::call_once; a process-wide setting nothing else in gltf-lod changes).
//   - The TRIANGLES codec keeps the triangle order and winding but may rotate the three indices of
//     a triangle: decoded index buffers equal the input up to that rotation.
#pragma once

#include "document.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace gltflod {

enum class MeshoptMode : uint8_t { Attributes, Triangles, Indices };
enum class MeshoptFilter : uint8_t { None, Octahedral, Quaternion, Exponential };

const char* meshoptModeName(MeshoptMode mode);        // "ATTRIBUTES", "TRIANGLES", "INDICES"
const char* meshoptFilterName(MeshoptFilter filter);  // "NONE", "OCTAHEDRAL", ...

// ---------------------------------------------------------------------------------------------
// Decoding
// ---------------------------------------------------------------------------------------------

// The extension object of a bufferView: KHR_meshopt_compression if present, else
// EXT_meshopt_compression, else null. *extension_name (optional) receives the name found.
const Json* findMeshoptExtension(const Json& buffer_view, const char** extension_name = nullptr);

// True when buffers[i] is tagged `extensions.{EXT,KHR}_meshopt_compression.fallback: true`; such a
// buffer may have no uri and need not be loaded when every view on it is decoded from its extension.
bool isMeshoptFallbackBuffer(const Json& buffer);

// A parsed and validated extension object.
struct MeshoptView {
    uint32_t buffer = 0;        // source buffer of the compressed bytes
    uint64_t byte_offset = 0;   // of the compressed bytes in that buffer
    uint64_t byte_length = 0;   // of the compressed bytes
    uint32_t byte_stride = 0;   // of one decoded element
    uint64_t count = 0;         // decoded elements; count * byte_stride = bufferView.byteLength
    MeshoptMode mode = MeshoptMode::Attributes;
    MeshoptFilter filter = MeshoptFilter::None;
    const char* extension_name = "EXT_meshopt_compression";
};

// Parses the meshopt extension of `buffer_view` (a bufferView JSON object) and checks every rule
// of the extension spec that needs no buffer data: required properties and their types, mode and
// filter names, byteStride per mode and filter, count % 3 for TRIANGLES, count * byteStride ==
// bufferView.byteLength, bufferView.byteStride == extension byteStride when present.
// `where` names the view for messages, e.g. "scene.glb: bufferView[3]".
// Returns "" on success (view filled), else the message, starting with `where`.
std::string parseMeshoptView(const Json& buffer_view, const std::string& where, MeshoptView& view);

// Decodes `view` from the bytes of its source buffer (source_size bytes, the whole buffer
// view.buffer). Checks the compressed range against the buffer and the plausibility of the
// decoded size, decodes with meshoptimizer and applies the filter in place. On success returns ""
// and `out` holds exactly count * byte_stride bytes; otherwise returns the message (starting with
// `where`) and `out` is empty. Never reads outside `source`. Decoded indices are NOT checked
// against any vertex count (the accessor reader does that).
std::string decodeMeshopt(const MeshoptView& view, const uint8_t* source, size_t source_size, const std::string& where,
                          std::vector<uint8_t>& out);

// Both steps for one bufferView; `buffers` are the loaded buffers of the document (Document::buffers),
// the extension's `buffer` must index one of them.
std::string decodeMeshoptBufferView(const Json& buffer_view, const std::vector<std::vector<uint8_t>>& buffers,
                                    const std::string& where, std::vector<uint8_t>& out);

// ---------------------------------------------------------------------------------------------
// Encoding (for --meshopt). The arguments must be valid (a stride and filter the extension allows,
// see meshoptStrideRule, at least one element, indices that fit index_size): invalid ones are
// caller bugs, checked with assert.
// ---------------------------------------------------------------------------------------------

struct MeshoptEncoded {
    std::vector<uint8_t> bytes;  // the compressed data
    // The extension object, keys in spec order: buffer and byteOffset are 0 placeholders that the
    // caller overwrites (assignment keeps the key order), byteLength = bytes.size(), byteStride,
    // mode, count, and filter unless NONE. Goes under bufferView.extensions.EXT_meshopt_compression.
    Json extension;
};

// The extension spec's byteStride rules for a mode and filter (ATTRIBUTES: a multiple of 4 up to
// 256; TRIANGLES/INDICES: 2 or 4, no filter; OCTAHEDRAL 4 or 8; QUATERNION 8): "" when the
// combination is legal, else what is wrong. The decoder reports it; the encoder asserts it.
std::string meshoptStrideRule(MeshoptMode mode, MeshoptFilter filter, uint64_t stride);

// Mode ATTRIBUTES: count elements of stride bytes (stride a multiple of 4, <= 256), stored
// verbatim (padding included, so zero it). With a filter, `bytes` must already be in that filter's
// encoded form (see filterMeshoptAttributes) and stride must fit the filter (OCTAHEDRAL 4 or 8,
// QUATERNION 8, EXPONENTIAL a multiple of 4); the filter is only recorded in the JSON.
MeshoptEncoded encodeMeshoptAttributes(const void* bytes, size_t count, size_t stride,
                                       MeshoptFilter filter = MeshoptFilter::None);

// Mode TRIANGLES (count % 3 == 0, a triangle list; optimize for vertex cache and fetch first) or
// INDICES (any index sequence). index_size is the decoded size, 2 or 4; with 2 every index must
// be < 65536. The decoded bufferView holds count indices of index_size bytes.
MeshoptEncoded encodeMeshoptIndices(const uint32_t* indices, size_t count, size_t index_size, MeshoptMode mode);

// The lossy filter step before encodeMeshoptAttributes, as meshopt_encodeFilter*:
//   OCTAHEDRAL: data = count x 4 floats (unit xyz + w kept as is, e.g. tangent sign); stride 4
//               (int8 x4, bits <= 8) or 8 (int16 x4, bits <= 16).
//   QUATERNION: data = count x 4 floats (unit xyzw); stride 8; 4 <= bits <= 16.
//   EXPONENTIAL: data = count x stride/4 floats, one shared exponent per element; 1 <= bits <= 24.
// `encoded` (count * stride bytes) is what goes to encodeMeshoptAttributes; `decoded` is what a
// decoder produces from it: the content the accessors describe (normalized int8/int16 for
// OCTAHEDRAL/QUATERNION, float for EXPONENTIAL) and the bytes of a fallback buffer with data.
struct MeshoptFiltered {
    std::vector<uint8_t> encoded;
    std::vector<uint8_t> decoded;
};
MeshoptFiltered filterMeshoptAttributes(const float* data, size_t count, size_t stride, MeshoptFilter filter, int bits);

}  // namespace gltflod
