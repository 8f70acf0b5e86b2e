// The trust boundary of the glTF tool, in the manner of cgltf_validate: every reference the tool
// follows later is checked here once, so that the steps after readDocument may index the JSON
// tree without checks of their own. Each defect is an Input error (exit 2) that names the file
// and the glTF object.
#include "document.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <set>
#include <cstring>
#include <functional>
#include <map>
#include <string>

namespace gltflod {
namespace {

// Float components beyond 2^62 are refused: the squared bounding-box extent (3 (2^63)^2 < FLT_MAX)
// must stay finite in single precision, in the simplifier and in the codecs' quantization.
constexpr double kMaxPosition = 4611686018427387904.0;

class Validator {
public:
    Validator(const Document& doc, bool references_only) : doc_(doc), json_(doc.json), references_only_(references_only) {}

    void run() {
        for (const char* list : {"extensionsUsed", "extensionsRequired"})
            if (const Json* names = member(json_, list))
                for (const Json& name : array(*names, list))
                    if (!name.is_string()) bad(list, "holds a non-string");
        if (const Json* used = member(json_, "extensionsUsed"))
            quantization_ = std::find(used->begin(), used->end(), Json("KHR_mesh_quantization")) != used->end();
        accessor_count_ = objects("accessors");
        view_count_ = objects("bufferViews");
        mesh_count_ = objects("meshes");
        node_count_ = objects("nodes");
        skin_count_ = objects("skins");
        material_count_ = objects("materials");
        size_t animation_count = objects("animations"), image_count = objects("images");
        for (size_t i = 0; i < accessor_count_; ++i) accessor(i);
        for (size_t m = 0; m < mesh_count_; ++m) mesh(m);
        parent_.assign(node_count_, -1);
        for (size_t n = 0; n < node_count_; ++n) node(n);
        hierarchy();
        scenes();
        for (size_t s = 0; s < skin_count_; ++s) skin(s);
        for (size_t a = 0; a < animation_count; ++a) animation(a);
        skinHierarchy();
        for (size_t i = 0; i < image_count; ++i) {
            const Json& image = json_["images"][i];
            std::string where = item("images", int64_t(i));
            index(image, "bufferView", view_count_, where, "bufferViews");
            if (const Json* uri = member(image, "uri"))
                if (!uri->is_string()) bad(where, "uri is not a string");
        }
        if (references_only_) passThrough();
    }

private:
    [[noreturn]] void bad(const std::string& where, const std::string& what) const { fail(ErrorKind::Input, doc_.path, where, what); }

    const Json& array(const Json& value, const std::string& where) const {
        if (!value.is_array()) bad(where, "is not an array");
        return value;
    }

    // A top-level array of objects; returns its size (0 when absent).
    size_t objects(const char* key) const {
        const Json* list = member(json_, key);
        if (!list) return 0;
        array(*list, key);
        for (size_t i = 0; i < list->size(); ++i)
            if (!(*list)[i].is_object()) bad(item(key, int64_t(i)), "is not an object");
        return list->size();
    }

    // obj[key], when present, an integer in [0, count) naming an object of `array_name`;
    // returns it, or -1 when absent (an error when required).
    int64_t index(const Json& obj, const char* key, size_t count, const std::string& where, const char* array_name,
                  bool required = false) const {
        const Json* v = member(obj, key);
        if (!v) {
            if (required) bad(where, std::string(key) + " is missing");
            return -1;
        }
        return indexValue(*v, count, where + "." + key, array_name);
    }

    int64_t indexValue(const Json& v, size_t count, const std::string& where, const char* array_name) const {
        if (!v.is_number_integer()) bad(where, "is not an integer");
        int64_t i = v.get<int64_t>();
        if (i < 0 || uint64_t(i) >= count) bad(where, std::string(array_name) + "[" + std::to_string(i) + "] out of range");
        return i;
    }

    // obj[key], when present, an integer >= 0; `fallback` when absent.
    int64_t count(const Json& obj, const char* key, int64_t fallback, const std::string& where) const {
        const Json* v = member(obj, key);
        if (!v) return fallback;
        if (!v->is_number_integer() || v->get<int64_t>() < 0) bad(where, std::string(key) + " is not a non-negative integer");
        return v->get<int64_t>();
    }

    const Json& object(const Json& obj, const char* key, const std::string& where) const {
        const Json* v = member(obj, key);
        if (!v) bad(where, std::string(key) + " is missing");
        if (!v->is_object()) bad(where + "." + key, "is not an object");
        return *v;
    }

    // The n elements of elem bytes at obj.byteOffset in obj.bufferView lie inside the view.
    const uint8_t* elements(const Json& obj, int64_t view, size_t n, size_t elem, const std::string& where) const {
        const uint8_t* data = nullptr;
        size_t stride = 0;
        std::string why = elementsInView(doc_, view, count(obj, "byteOffset", 0, where), n, elem, &data, &stride);
        if (!why.empty()) bad(where, why);
        return data;
    }

    void accessor(size_t i) {
        const Json& acc = json_["accessors"][i];
        std::string where = accessorName(int64_t(i));
        const Json* ct = member(acc, "componentType");
        const Json* type = member(acc, "type");
        if (!ct || !ct->is_number_integer() || !componentSize(int(ct->get<int64_t>())))
            bad(where, "componentType missing or invalid");
        if (!type || !type->is_string() || !componentCount(type->get<std::string>())) bad(where, "type missing or invalid");
        int64_t n = count(acc, "count", 0, where);
        if (n < 1 || n > int64_t(UINT32_MAX)) bad(where, "count missing or out of range");
        if (const Json* norm = member(acc, "normalized"))
            if (!norm->is_boolean()) bad(where, "normalized is not a boolean");
        if (acc.value("normalized", false) && ct->get<int64_t>() != kGltfByte && ct->get<int64_t>() != kGltfUnsignedByte &&
            ct->get<int64_t>() != kGltfShort && ct->get<int64_t>() != kGltfUnsignedShort)
            bad(where, "is normalized, but not of (unsigned) bytes or shorts");
        for (const char* key : {"min", "max"})
            if (const Json* bound = member(acc, key)) numbers(*bound, 0, where + "." + key);
        size_t elem = elementSize(int(ct->get<int64_t>()), type->get<std::string>());
        int64_t view = index(acc, "bufferView", view_count_, where, "bufferViews");
        if (view >= 0) {
            elements(acc, view, size_t(n), elem, where);
            // Readers may map the data as typed arrays (ACCESSOR_OFFSET_ALIGNMENT, ACCESSOR_TOTAL_OFFSET_ALIGNMENT).
            size_t cs = componentSize(int(ct->get<int64_t>()));
            int64_t offset = count(acc, "byteOffset", 0, where);
            int64_t total = offset + count(json_["bufferViews"][size_t(view)], "byteOffset", 0, item("bufferViews", view));
            if (offset % int64_t(cs) || total % int64_t(cs))
                bad(where, "byteOffset " + std::to_string(offset) + " (" + std::to_string(total) + " in its buffer) is not a multiple of its component size " +
                               std::to_string(cs));
        }
        if (const Json* sparse = member(acc, "sparse")) {
            std::string at = where + ".sparse";
            if (!sparse->is_object()) bad(at, "is not an object");
            int64_t k = count(*sparse, "count", 0, at);
            if (k < 1 || k > n) bad(at, "count missing or out of range");
            const Json& ind = object(*sparse, "indices", at);
            const Json& val = object(*sparse, "values", at);
            const Json* ict = member(ind, "componentType");
            int index_type = ict && ict->is_number_integer() ? int(ict->get<int64_t>()) : 0;
            if (index_type != kGltfUnsignedByte && index_type != kGltfUnsignedShort && index_type != kGltfUnsignedInt)
                bad(at + ".indices", "componentType invalid");
            size_t ics = componentSize(index_type);
            int64_t index_view = index(ind, "bufferView", view_count_, at + ".indices", "bufferViews", true);
            int64_t value_view = index(val, "bufferView", view_count_, at + ".values", "bufferViews", true);
            // Sparse data is tightly packed: readAccessor reads it so, and glTF forbids a byteStride there.
            for (auto [part_view, part] : {std::pair<int64_t, const char*>{index_view, ".indices"}, {value_view, ".values"}})
                if (member(json_["bufferViews"][size_t(part_view)], "byteStride"))
                    bad(at + part, item("bufferViews", part_view) + " has a byteStride, which sparse data may not have");
            const uint8_t* indices = elements(ind, index_view, size_t(k), ics, at + ".indices");
            elements(val, value_view, size_t(k), elem, at + ".values");
            for (int64_t s = 0; s < k; ++s) {
                uint32_t e = 0;
                memcpy(&e, indices + size_t(s) * ics, ics);  // little endian, as glTF
                if (e >= uint64_t(n)) bad(at + ".indices", "index " + std::to_string(e) + " >= count " + std::to_string(n));
            }
        }
    }

    const Json& accessorJson(int64_t a) const { return json_["accessors"][size_t(a)]; }

    // "accessors[a]", or for a Draco decode's copy the input accessor it copies.
    std::string accessorName(int64_t a) const {
        auto it = doc_.decoded_copies.find(a);
        return item("accessors", it == doc_.decoded_copies.end() ? a : it->second);
    }

    // An array of numbers (of n of them, when n > 0).
    void numbers(const Json& v, size_t n, const std::string& where) const {
        bool ok = v.is_array() && (n == 0 || v.size() == n);
        for (size_t i = 0; ok && i < v.size(); ++i) ok = v[i].is_number();
        if (!ok) bad(where, n ? "is not an array of " + std::to_string(n) + " numbers" : std::string("is not an array of numbers"));
    }

    // The float values the codecs and the simplifier compute with (attributes and morph deltas,
    // inverse bind matrices, animation outputs) are finite and within kMaxPosition (glTF forbids
    // NaN and infinity; an infinite NORMAL made Draco's encoder run for a minute, huge positions
    // crashed it); decoded once per accessor.
    void floatValues(int64_t a, const std::string& where) {
        if (references_only_ || accessorJson(a)["componentType"] != kGltfFloat || !floats_checked_.insert(a).second) return;
        AccessorData d = readAccessor(doc_, a);
        for (size_t i = 0; i < d.count; ++i)
            for (uint32_t j = 0; j < d.components; ++j) {
                double v = rawComponent(d, i, j);
                if (!std::isfinite(v)) bad(where, "element " + std::to_string(i) + " is not finite");
                if (std::fabs(v) > kMaxPosition)
                    bad(where, "element " + std::to_string(i) + " is outside +-4.6e18 (2^62: beyond it, squared extents overflow "
                                                                "single precision)");
            }
    }

    // Whether accessor a's data (its view, or its sparse values) came out of a Draco or meshopt
    // decode: data the Khronos validator cannot check in the input.
    bool decoded(int64_t a) const {
        const Json& acc = accessorJson(a);
        auto onDecodedBuffer = [&](const Json* view) {
            if (!view || !view->is_number_integer()) return false;
            const Json& v = json_["bufferViews"][size_t(view->get<int64_t>())];
            const Json* buffer = member(v, "buffer");
            return buffer && buffer->is_number_integer() && uint64_t(buffer->get<int64_t>()) >= doc_.decoded_buffers_from;
        };
        const Json* sparse = member(acc, "sparse");
        const Json* values = sparse ? member(*sparse, "values") : nullptr;
        return onDecodedBuffer(member(acc, "bufferView")) || (values && onDecodedBuffer(member(*values, "bufferView")));
    }

    // Decoded NORMAL (VEC3) and TANGENT (VEC4: xyz, then w the handedness) hold unit vectors within
    // the Khronos validator's tolerance (ACCESSOR_VECTOR3_NON_UNIT), TANGENT's w 1 or -1
    // (ACCESSOR_INVALID_SIGN): corrupt Draco or meshopt data (another attribute's values in NORMAL)
    // would otherwise give an output with an error the input did not show. Plain data is left as
    // it is, as every other defect the validator reports in the input itself: the output has no
    // error the input does not (a zero normal in a scan). Normalized integers
    // (KHR_mesh_quantization) are mapped as the spec says; other formats are the JSON's, which
    // the validator sees.
    void unitVectors(int64_t a, bool tangent, const std::string& where) {
        const Json& acc = accessorJson(a);
        int ct = int(acc["componentType"].get<int64_t>());
        bool normalized = acc.value("normalized", false);
        if (acc["type"] != (tangent ? "VEC4" : "VEC3") || !(ct == kGltfFloat || (normalized && (ct == kGltfByte || ct == kGltfShort))))
            return;
        if ((!decoded(a) && !doc_.undeclared_quantization) || !units_checked_.insert(a).second) return;
        AccessorData d = readAccessor(doc_, a);
        auto value = [&](size_t i, uint32_t j) { return componentValue(d, i, j); };
        const std::string how = decoded(a) ? " (decoded)" : " (KHR_mesh_quantization undeclared in the input)";
        for (size_t i = 0; i < d.count; ++i) {
            double x = value(i, 0), y = value(i, 1), z = value(i, 2);
            double length = std::sqrt(x * x + y * y + z * z);
            // A zero vector is let through as plain data is: gltf-lod's own --meshopt output of
            // an input with a zero normal (dragon_100k) carries it, and must read back.
            if (length != 0.0 && !(std::fabs(length - 1.0) <= 0.00674))  // the validator's threshold; NaN fails too
                bad(where, "element " + std::to_string(i) + how + " is not a unit vector (length " + std::to_string(length) + ")");
            if (tangent) {
                double w = value(i, 3);
                if (w != 1.0 && w != -1.0) bad(where, "element " + std::to_string(i) + how + " has w " + std::to_string(w) + ", not 1 or -1");
            }
        }
    }

    // glTF's nodes form a forest: no node is its own ancestor (every node has at most one parent,
    // checked by node()). Iterative: a chain of 100,000 nodes must not overflow the stack.
    void hierarchy() const {
        std::vector<uint32_t> stamp(node_count_, 0);  // the walk that reached the node, 0 = none
        for (size_t n = 0; n < node_count_; ++n) {
            if (stamp[n]) continue;
            uint32_t walk = uint32_t(n + 1);
            int64_t at = int64_t(n);
            while (at >= 0 && !stamp[size_t(at)]) {
                stamp[size_t(at)] = walk;
                at = parent_[size_t(at)];
            }
            if (at >= 0 && stamp[size_t(at)] == walk) bad(item("nodes", at), "is its own ancestor (its children form a cycle)");
        }
    }

    // `scene` names a scene and scenes[].nodes name nodes. A dangling index would
    // otherwise name an object the run appends (a new LOD node: SCENE_NON_ROOT_NODE).
    void scenes() const {
        size_t scene_count = objects("scenes");
        if (const Json* scene = member(json_, "scene")) indexValue(*scene, scene_count, "scene", "scenes");
        for (size_t s = 0; s < scene_count; ++s) {
            std::string where = item("scenes", int64_t(s));
            const Json* nodes = member(json_["scenes"][s], "nodes");
            if (!nodes) continue;
            array(*nodes, where + ".nodes");
            for (size_t k = 0; k < nodes->size(); ++k) {
                std::string at = where + ".nodes[" + std::to_string(k) + "]";
                // repairDocument dropped or detached the non-root nodes it could: what is left
                // is one whose root another scene lists, where which scene shows it is a guess.
                int64_t n = indexValue((*nodes)[k], node_count_, at, "nodes");
                if (parent_[size_t(n)] >= 0)
                    bad(at, item("nodes", n) + " is not a root (a child of " + item("nodes", parent_[size_t(n)]) + ")");
            }
        }
    }

    // An attribute dictionary ({"POSITION": 3, ...}): accessors in range, all of one count.
    void attributes(const Json& dict, const std::string& where, int64_t* vertex_count, bool target = false) {
        if (!dict.is_object()) bad(where, "is not an object");
        for (auto it = dict.begin(); it != dict.end(); ++it) {
            int64_t a = indexValue(it.value(), accessor_count_, where + "." + it.key(), "accessors");
            int64_t n = accessorJson(a)["count"].get<int64_t>();
            std::string at = where + "." + it.key() + ": " + accessorName(a);
            floatValues(a, at);
            // A Draco primitive's accessors have no bufferView until decoded.
            if (!references_only_ && !target && (it.key() == "NORMAL" || it.key() == "TANGENT")) {
                if (!member(accessorJson(a), "bufferView"))
                    bad(at, "has no bufferView: its " + it.key() + " values would be zero vectors, which glTF forbids");
                unitVectors(a, it.key() == "TANGENT", at);
            }
            // Implicit-zero weights sum to 0, which glTF forbids (ACCESSOR_WEIGHTS_NON_NORMALIZED);
            // the validator does not read an accessor without data, but the levels' copies of it
            // have data (found by fuzzing). A sparse one is zero wherever it substitutes nothing.
            if (!references_only_ && !target && it.key().rfind("WEIGHTS_", 0) == 0 && !member(accessorJson(a), "bufferView")) {
                const Json* sparse = member(accessorJson(a), "sparse");
                if (!sparse || !sparse->is_object() || !(*sparse).contains("count") || !(*sparse)["count"].is_number_integer() ||
                    (*sparse)["count"].get<int64_t>() < n)
                    bad(at, "has no bufferView: its " + it.key() + " values would be zero, so its vertices would follow no joint (weights must sum to 1)");
            }
            if (*vertex_count < 0) *vertex_count = n;
            if (n != *vertex_count)
                bad(where + "." + it.key(), accessorName(a) + " has " + std::to_string(n) + " elements, " +
                                                "the other attributes " + std::to_string(*vertex_count));
        }
    }

    // The formats glTF allows per attribute semantic (MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT,
    // the Khronos validator's tables), widened by KHR_mesh_quantization; morph targets have their
    // own; custom attributes (_NAME), and JOINTS_n/WEIGHTS_n of a morph target, may have any, but
    // a primitive's attributes not UNSIGNED_INT, which glTF allows for indices only
    // (MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_UNSIGNED_INT; the validator does not look at targets).
    static bool formatAllowed(const std::string& semantic, const std::string& type, int ct, bool norm, bool morph, bool quantization) {
        if (ct == kGltfUnsignedInt && !morph) return false;
        const bool f = ct == kGltfFloat && !norm, b = ct == kGltfByte, ub = ct == kGltfUnsignedByte, s = ct == kGltfShort,
                   us = ct == kGltfUnsignedShort, small = b || ub || s || us;
        const std::string name = semantic.substr(0, semantic.find('_'));
        if (name == "POSITION") return type == "VEC3" && (f || (quantization && (morph ? b || s : small)));
        if (name == "NORMAL") return type == "VEC3" && (f || (quantization && norm && (b || s)));
        if (name == "TANGENT") return type == (morph ? "VEC3" : "VEC4") && (f || (quantization && norm && (b || s)));
        if (name == "TEXCOORD")
            return type == "VEC2" && (f || (norm && (morph ? small : ub || us)) || (quantization && (morph ? b || s : small)));
        if (name == "COLOR") return (type == "VEC3" || type == "VEC4") && (f || (norm && (morph ? small : ub || us)));
        if (name == "JOINTS") return morph || (type == "VEC4" && (ub || us) && !norm);
        if (name == "WEIGHTS") return morph || (type == "VEC4" && (f || (norm && (ub || us))));
        return true;
    }

    // An attribute in a format glTF does not allow for its semantic is refused: the tool carries
    // attribute bytes over as they are, and any other format would be a guess at what the values
    // mean (unsigned bytes as WEIGHTS_0: 255 or 1.0?). Checked on the input as read (the first
    // pass, passThrough), where the Khronos validator reports it.
    // After morphCounts, so that a WEIGHTS_n without its JOINTS_n is named so.
    void attributeFormats(size_t m) const {
        const Json& prims = json_["meshes"][m]["primitives"];
        for (size_t p = 0; p < prims.size(); ++p) {
            std::string at = item("meshes", int64_t(m)) + ".primitives[" + std::to_string(p) + "]";
            auto check = [&](const Json& dict, const std::string& where, bool morph) {
                for (auto it = dict.begin(); it != dict.end(); ++it)
                    attributeFormat(it.key(), it.value().get<int64_t>(), where + "." + it.key() + ": " + accessorName(it.value().get<int64_t>()), morph);
            };
            check(prims[p]["attributes"], at + ".attributes", false);
            if (const Json* targets = member(prims[p], "targets"))
                for (size_t k = 0; k < targets->size(); ++k) check((*targets)[k], at + ".targets[" + std::to_string(k) + "]", true);
        }
    }
    void attributeFormat(const std::string& semantic, int64_t a, const std::string& where, bool morph) const {
        const Json& acc = accessorJson(a);
        int ct = int(acc["componentType"].get<int64_t>());
        const std::string& type = acc["type"].get_ref<const std::string&>();
        bool norm = acc.value("normalized", false);
        if (formatAllowed(semantic, type, ct, norm, morph, quantization_)) return;
        if (ct == kGltfUnsignedInt && !morph) return bad(where, formatName(acc) + " is not a format glTF allows for a vertex attribute: UNSIGNED_INT is for indices only");
        bool with_quantization = !quantization_ && formatAllowed(semantic, type, ct, norm, morph, true);
        bad(where, formatName(acc) + " is not a format glTF allows for " +
                       (morph ? "a morph target's " : "") + semantic.substr(0, semantic.find('_')) +
                       (with_quantization ? " without KHR_mesh_quantization, which the file does not use" : ""));
    }

    // An accessor's format as messages name it: "VEC3 FLOAT", "VEC4 UNSIGNED_BYTE normalized".
    static std::string formatName(const Json& acc) {
        static const std::map<int, const char*> kNames = {{kGltfByte, "BYTE"}, {kGltfUnsignedByte, "UNSIGNED_BYTE"}, {kGltfShort, "SHORT"},
                                                          {kGltfUnsignedShort, "UNSIGNED_SHORT"}, {kGltfUnsignedInt, "UNSIGNED_INT"}, {kGltfFloat, "FLOAT"}};
        return acc["type"].get<std::string>() + " " + kNames.at(int(acc["componentType"].get<int64_t>())) +
               (acc.value("normalized", false) ? " normalized" : "");
    }

    void mesh(size_t m) {
        const Json& mesh = json_["meshes"][m];
        std::string where = item("meshes", int64_t(m));
        const Json* prims = member(mesh, "primitives");
        if (!prims || !prims->is_array() || prims->empty()) bad(where, "no primitives");
        for (size_t p = 0; p < prims->size(); ++p) {
            const Json& prim = (*prims)[p];
            std::string at = where + ".primitives[" + std::to_string(p) + "]";
            if (!prim.is_object()) bad(at, "is not an object");
            const Json* mode = member(prim, "mode");
            if (mode && (!mode->is_number_integer() || mode->get<int64_t>() < 0 || mode->get<int64_t>() > 6))
                bad(at, "mode " + mode->dump() + " invalid");
            const Json* attrs = member(prim, "attributes");
            if (!attrs || !attrs->is_object()) bad(at, "no attributes");
            int64_t vertex_count = -1;
            attributes(*attrs, at + ".attributes", &vertex_count);
            if (const Json* pos = member(*attrs, "POSITION"))
                if (accessorJson(pos->get<int64_t>())["type"] != "VEC3") bad(at + ".attributes.POSITION", "is not VEC3");
            if (const Json* targets = member(prim, "targets")) {
                array(*targets, at + ".targets");
                for (size_t k = 0; k < targets->size(); ++k)
                    attributes((*targets)[k], at + ".targets[" + std::to_string(k) + "]", &vertex_count, true);
            }
            if (const Json* ext = member(prim, "extensions"))
                if (!ext->is_object()) bad(at + ".extensions", "is not an object");
            index(prim, "material", material_count_, at, "materials");  // the seam analysis reads it
            int64_t a = index(prim, "indices", accessor_count_, at, "accessors");
            if (a >= 0) indices(a, vertex_count, at + ".indices");
        }
    }

    // An index accessor: unsigned SCALAR, every value below the primitive's vertex count.
    void indices(int64_t a, int64_t vertex_count, const std::string& where) const {
        const Json& acc = accessorJson(a);
        int type = int(acc["componentType"].get<int64_t>());
        std::string at = where + ": " + accessorName(a);
        if (acc["type"] != "SCALAR" || (type != kGltfUnsignedByte && type != kGltfUnsignedShort && type != kGltfUnsignedInt))
            bad(at, "is not an unsigned byte, short or int SCALAR");
        if (const Json* view = member(acc, "bufferView"))  // in range (accessor())
            if (member(json_["bufferViews"][size_t(view->get<int64_t>())], "byteStride"))
                bad(at, "its bufferView has a byteStride, which index data may not have");
        if (references_only_) return;
        AccessorData d = readAccessor(doc_, a);
        for (size_t i = 0; i < d.count; ++i) {
            uint32_t v = uint32_t(rawComponent(d, i, 0));
            if (int64_t(v) >= vertex_count)
                bad(at, "index " + std::to_string(v) + " >= vertex count " + std::to_string(std::max<int64_t>(vertex_count, 0)));
        }
    }

    void node(size_t n) {
        const Json& node = json_["nodes"][n];
        std::string where = item("nodes", int64_t(n));
        int64_t mesh = index(node, "mesh", mesh_count_, where, "meshes");
        int64_t skin = index(node, "skin", skin_count_, where, "skins");
        if (mesh >= 0 && skin >= 0) {
            jointValues(mesh, skin, where);
            influences(mesh);
        }
        for (auto [key, n_values] : {std::pair<const char*, size_t>{"translation", 3}, {"rotation", 4}, {"scale", 3}, {"matrix", 16}})
            if (const Json* v = member(node, key)) numbers(*v, n_values, where + "." + key);
        if (const Json* weights = member(node, "weights")) numbers(*weights, 0, where + ".weights");
        if (const Json* children = member(node, "children"))
            for (size_t c = 0; c < array(*children, where + ".children").size(); ++c) {
                std::string at = where + ".children[" + std::to_string(c) + "]";
                int64_t child = indexValue((*children)[c], node_count_, at, "nodes");
                if (parent_[size_t(child)] >= 0)
                    bad(at, "nodes[" + std::to_string(child) + "] is already a child of nodes[" + std::to_string(parent_[size_t(child)]) + "]");
                parent_[size_t(child)] = int64_t(n);
            }
        const Json* ext = member(node, "extensions");
        if (!ext) return;
        if (!ext->is_object()) bad(where + ".extensions", "is not an object");
        if (const Json* lod = member(*ext, "MSFT_lod")) {
            std::string at = where + ".extensions.MSFT_lod";
            if (!lod->is_object()) bad(at, "is not an object");
            const Json* ids = member(*lod, "ids");
            if (!ids) bad(at, "ids is missing");
            for (size_t k = 0; k < array(*ids, at + ".ids").size(); ++k)
                indexValue((*ids)[k], node_count_, at + ".ids[" + std::to_string(k) + "]", "nodes");
        }
        if (const Json* inst = member(*ext, "EXT_mesh_gpu_instancing")) {
            std::string at = where + ".extensions.EXT_mesh_gpu_instancing";
            if (!inst->is_object()) bad(at, "is not an object");
            if (const Json* attrs = member(*inst, "attributes")) {
                if (!attrs->is_object()) bad(at + ".attributes", "is not an object");
                for (auto it = attrs->begin(); it != attrs->end(); ++it)
                    indexValue(it.value(), accessor_count_, at + ".attributes." + it.key(), "accessors");
            }
        }
    }

    // The JOINTS_n values of a skinned node's mesh name joints of its skin (ACCESSOR_JOINTS_INDEX_OOB;
    // decoded Draco or meshopt data is checked here too, the validator cannot see inside those).
    void jointValues(int64_t m, int64_t s, const std::string& where) {
        const Json* joints = member(json_["skins"][size_t(s)], "joints");
        const Json* prims = member(json_["meshes"][size_t(m)], "primitives");
        if (references_only_ || !joints || !joints->is_array() || !prims) return;
        for (const Json& prim : *prims)
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                if (it.key().compare(0, 7, "JOINTS_") != 0) continue;
                int64_t a = it.value().get<int64_t>();
                if (!joints_checked_.emplace(a, joints->size()).second) continue;
                AccessorData d = readAccessor(doc_, a);
                for (size_t i = 0; i < d.count; ++i)
                    for (uint32_t j = 0; j < d.components; ++j)
                        if (rawComponent(d, i, j) >= double(joints->size()))
                            bad(item("meshes", m) + " " + it.key() + ": " + accessorName(a),
                                "element " + std::to_string(i) + " names joint " + std::to_string(int64_t(rawComponent(d, i, j))) + " of " +
                                    item("skins", s) + ", which has " + std::to_string(joints->size()) + " (used by " + where + ")");
            }
    }

    // Per vertex of a skinned node's mesh, over all its JOINTS_n/WEIGHTS_n sets, a joint with a
    // non-zero weight is named once and no weight is negative (ACCESSOR_JOINTS_INDEX_DUPLICATE,
    // ACCESSOR_WEIGHTS_NEGATIVE, as the Khronos validator tests them: a zero weight may repeat a
    // joint, and exporters pad with joint 0 so). Refused, not repaired: joints and weights are
    // carried over byte for byte, and merging or zeroing an influence would change the skinning.
    // No model of the shared corpus has either (CesiumMan and RobotExpressive have unnormalized
    // weights only). Decoded Draco and meshopt data are checked too.
    void influences(int64_t m) {
        if (references_only_ || !influences_checked_.insert(m).second) return;
        const Json& prims = json_["meshes"][size_t(m)]["primitives"];
        for (size_t p = 0; p < prims.size(); ++p) {
            const Json& attrs = prims[p]["attributes"];
            std::string at = item("meshes", m) + ".primitives[" + std::to_string(p) + "].attributes.";
            std::vector<std::pair<int64_t, int64_t>> sets;  // JOINTS_k, WEIGHTS_k
            for (size_t k = 0;; ++k) {
                const Json* j = member(attrs, ("JOINTS_" + std::to_string(k)).c_str());
                const Json* w = member(attrs, ("WEIGHTS_" + std::to_string(k)).c_str());
                if (!j || !w) break;
                sets.emplace_back(j->get<int64_t>(), w->get<int64_t>());
            }
            if (sets.empty()) continue;
            std::vector<AccessorData> joints, weights;
            bool vec4 = true;  // else refused in the first pass (attributeFormat)
            for (const auto& set : sets) {
                joints.push_back(readAccessor(doc_, set.first));
                weights.push_back(readAccessor(doc_, set.second));
                vec4 = vec4 && joints.back().components == 4 && weights.back().components == 4;
            }
            if (!vec4) continue;
            std::vector<std::pair<double, size_t>> seen;  // joint, set*4+component, this vertex
            for (size_t i = 0; i < joints[0].count; ++i) {
                seen.clear();
                for (size_t k = 0; k < sets.size(); ++k)
                    for (uint32_t c = 0; c < 4; ++c) {
                        double w = rawComponent(weights[k], i, c), joint = rawComponent(joints[k], i, c);
                        if (w == 0) continue;
                        for (const auto& s : seen)
                            if (s.first == joint)
                                bad(at + "JOINTS_" + std::to_string(k) + ": " + accessorName(sets[k].first),
                                    "element " + std::to_string(i) + " names joint " + std::to_string(int64_t(joint)) + " twice with non-zero weights (JOINTS_" +
                                        std::to_string(s.second / 4) + " component " + std::to_string(s.second % 4) + " and JOINTS_" + std::to_string(k) +
                                        " component " + std::to_string(c) + ")");
                        if (w < 0)
                            bad(at + "WEIGHTS_" + std::to_string(k) + ": " + accessorName(sets[k].second),
                                "element " + std::to_string(i) + " component " + std::to_string(c) + " is the negative weight " + fmt(w));
                        seen.emplace_back(joint, k * 4 + c);
                    }
            }
        }
    }

    void skin(size_t s) {
        const Json& skin = json_["skins"][s];
        std::string where = item("skins", int64_t(s));
        const Json* joints = member(skin, "joints");
        if (!joints) bad(where, "joints is missing");
        for (size_t j = 0; j < array(*joints, where + ".joints").size(); ++j)
            indexValue((*joints)[j], node_count_, where + ".joints[" + std::to_string(j) + "]", "nodes");
        index(skin, "skeleton", node_count_, where, "nodes");
        int64_t a = index(skin, "inverseBindMatrices", accessor_count_, where, "accessors");
        if (a < 0) return;
        const Json& acc = accessorJson(a);
        // Implicit zeros end in the row (0, 0, 0, 0) (ACCESSOR_INVALID_IBM once --quantize writes
        // them; found by fuzzing). A Draco file's skins are not compressed, so this is the input's.
        if (!references_only_ && !member(acc, "bufferView") && !member(acc, "sparse"))
            bad(where + ".inverseBindMatrices", accessorName(a) + " has no bufferView: its matrices would be zero, which glTF forbids");
        if (acc["componentType"] != kGltfFloat || acc["type"] != "MAT4" || acc["count"].get<int64_t>() < int64_t(joints->size()))
            bad(where + ".inverseBindMatrices", accessorName(a) + " is not float MAT4 per joint");
        tightlyPacked(a, where + ".inverseBindMatrices", "inverse bind matrices");
        floatValues(a, where + ".inverseBindMatrices: " + accessorName(a));
        bindMatrices(a, where + ".inverseBindMatrices: " + accessorName(a));
    }

    // Every inverse bind matrix ends in the row (0, 0, 0, 1) (ACCESSOR_INVALID_IBM, compared exactly,
    // as the Khronos validator does; not on implicit zeros, which it does not read and the output
    // keeps so). The output carries the matrices as read. Refused, not repaired: which matrix was
    // meant is a guess. Data: the full pass.
    void bindMatrices(int64_t a, const std::string& where) {
        const Json& acc = accessorJson(a);
        if (references_only_ || (!member(acc, "bufferView") && !member(acc, "sparse")) || !matrices_checked_.insert(a).second) return;
        AccessorData d = readAccessor(doc_, a);
        for (size_t i = 0; i < d.count; ++i)
            for (uint32_t c : {3u, 7u, 11u, 15u})
                if (double v = rawComponent(d, i, c); v != (c == 15 ? 1.0 : 0.0))
                    bad(where, "element " + std::to_string(i) + " component " + std::to_string(c) + " is " + exact(v) + ", not the " +
                                   (c == 15 ? "1" : "0") + " of a matrix's last row (0, 0, 0, 1)");
    }

    // The joints of a skin have a common root, its `skeleton` (when given) is one, and every scene
    // that shows a skinned node shows the root of its skin's joints too (SKIN_NO_COMMON_ROOT,
    // SKIN_SKELETON_INVALID, NODE_SKIN_NO_SCENE, as the Khronos validator tests them: the common
    // roots are the nodes that are, or are an ancestor of, every joint). The output keeps the node
    // hierarchy and the scenes as repairDocument left them (a chained mesh's LOD0 node is a child
    // of its node, in its scenes), so each would be an error in an exit-0 output. Refused, not
    // repaired: a repair would move nodes, and so their transforms, or show nodes a scene does not.
    // Run on the forest hierarchy() checked (no cycle), with the joints in range (skin()).
    void skinHierarchy() const {
        // enter/exit stamps of an iterative depth-first walk: a is n or an ancestor of n when
        // enter[a] <= enter[n] and exit[n] <= exit[a]; root[n] is the root of n's tree.
        std::vector<uint64_t> enter(node_count_, 0), exit(node_count_, 0);
        std::vector<int64_t> root(node_count_, -1), first_child(node_count_, -1), next_sibling(node_count_, -1);
        for (size_t n = node_count_; n-- > 0;)
            if (int64_t p = parent_[n]; p >= 0) next_sibling[n] = first_child[size_t(p)], first_child[size_t(p)] = int64_t(n);
        uint64_t clock = 0;
        std::vector<int64_t> stack;
        for (size_t r = 0; r < node_count_; ++r) {
            if (parent_[r] >= 0) continue;
            enter[r] = ++clock, root[r] = int64_t(r);
            stack.assign(1, int64_t(r));
            std::vector<int64_t> next(1, first_child[r]);
            while (!stack.empty()) {
                int64_t c = next.back();
                if (c < 0) {
                    exit[size_t(stack.back())] = ++clock;
                    stack.pop_back(), next.pop_back();
                    continue;
                }
                next.back() = next_sibling[size_t(c)];
                enter[size_t(c)] = ++clock, root[size_t(c)] = int64_t(r);
                stack.push_back(c), next.push_back(first_child[size_t(c)]);
            }
        }
        std::vector<int64_t> skin_root(skin_count_, -1);
        for (size_t s = 0; s < skin_count_; ++s) {
            const Json& skin = json_["skins"][s];
            const Json& joints = skin["joints"];
            if (joints.empty()) continue;
            std::string where = item("skins", int64_t(s));
            size_t j0 = joints[0].get<size_t>();
            uint64_t lo = enter[j0], hi = exit[j0];
            for (size_t k = 1; k < joints.size(); ++k) {
                size_t j = joints[k].get<size_t>();
                if (root[j] != root[j0])
                    bad(where + ".joints[" + std::to_string(k) + "]", item("nodes", int64_t(j)) + " is in the tree of " + item("nodes", root[j]) +
                                                                       ", joints[0] in that of " + item("nodes", root[j0]) + ": the joints have no common root");
                lo = std::min(lo, enter[j]), hi = std::max(hi, exit[j]);
            }
            skin_root[s] = root[j0];
            if (const Json* skeleton = member(skin, "skeleton")) {
                size_t k = skeleton->get<size_t>();  // in range (skin())
                if (enter[k] > lo || exit[k] < hi)
                    bad(where + ".skeleton", item("nodes", int64_t(k)) + " is not a common root of the skin's joints (one of them or an ancestor of them all)");
            }
        }
        // The scenes that list each root (scenes() checked that they list roots only).
        std::vector<std::vector<size_t>> shown_in(node_count_);
        size_t scene_count = objects("scenes");
        for (size_t sc = 0; sc < scene_count; ++sc)
            if (const Json* nodes = member(json_["scenes"][sc], "nodes"))
                for (const Json& n : *nodes) shown_in[n.get<size_t>()].push_back(sc);
        for (std::vector<size_t>& scenes : shown_in) {
            std::sort(scenes.begin(), scenes.end());
            scenes.erase(std::unique(scenes.begin(), scenes.end()), scenes.end());
        }
        for (size_t n = 0; n < node_count_; ++n) {
            const Json* skin = member(json_["nodes"][n], "skin");
            if (!skin) continue;
            int64_t s = skin->get<int64_t>(), r = root[n], joints_root = skin_root[size_t(s)];  // in range (node())
            if (joints_root < 0 || joints_root == r) continue;
            const std::vector<size_t>& mine = shown_in[size_t(r)];
            const std::vector<size_t>& theirs = shown_in[size_t(joints_root)];
            for (size_t sc : mine)
                if (!std::binary_search(theirs.begin(), theirs.end(), sc))
                    bad(item("nodes", int64_t(n)) + ".skin", item("scenes", int64_t(sc)) + " shows this node but not the joints of " + item("skins", s) +
                                                              " (under " + item("nodes", joints_root) + ")");
        }
    }

    // glTF forbids a byteStride on the views of animation samplers and inverse bind matrices
    // (ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE, SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE), yet
    // exporters write one. One equal to the element size says what none says: pipeline.cpp drops
    // it (dropRedundantStrides: the Fox sample), and repairDocument gave these accessors a view of
    // their own where the view held vertex data too (splitSharedUses). A larger one interleaves
    // other bytes with the elements: refused, rather than the data written again tightly packed,
    // which would take a copy of the data at emission (repairDocument changes the JSON only); no
    // model seen has one (the corpus's Fox has tight strides only).
    void tightlyPacked(int64_t a, const std::string& where, const char* what) const {
        const Json& acc = accessorJson(a);
        const Json* view = member(acc, "bufferView");
        if (!view) return;
        const Json* stride = member(json_["bufferViews"][size_t(view->get<int64_t>())], "byteStride");  // an integer (accessor())
        uint32_t elem = elementSize(int(acc["componentType"].get<int64_t>()), acc["type"].get<std::string>());
        if (stride && stride->get<int64_t>() != int64_t(elem))
            bad(where + ": " + accessorName(a), item("bufferViews", view->get<int64_t>()) + " has byteStride " + stride->dump() + " for elements of " +
                                                    std::to_string(elem) + " bytes; " + what + " must be tightly packed");
    }

    void animation(size_t a) {
        const Json& anim = json_["animations"][a];
        std::string where = item("animations", int64_t(a));
        const Json* samplers = member(anim, "samplers");
        const Json* channels = member(anim, "channels");
        if (!samplers || !channels) bad(where, "samplers or channels missing");
        array(*samplers, where + ".samplers");
        for (size_t s = 0; s < samplers->size(); ++s) {
            const Json& sampler = (*samplers)[s];
            std::string at = where + ".samplers[" + std::to_string(s) + "]";
            if (!sampler.is_object()) bad(at, "is not an object");
            int64_t input = index(sampler, "input", accessor_count_, at, "accessors", true);
            int64_t output = index(sampler, "output", accessor_count_, at, "accessors", true);
            tightlyPacked(input, at + ".input", "animation sampler data");
            tightlyPacked(output, at + ".output", "animation sampler data");
            floatValues(input, at + ".input: " + accessorName(input));
            floatValues(output, at + ".output: " + accessorName(output));
            if (const Json* interpolation = member(sampler, "interpolation"))
                if (!interpolation->is_string()) bad(at, "interpolation is not a string");
        }
        array(*channels, where + ".channels");
        std::map<std::pair<int64_t, std::string>, size_t> targets;  // (node, path) -> channel
        for (size_t c = 0; c < channels->size(); ++c) {
            const Json& channel = (*channels)[c];
            std::string at = where + ".channels[" + std::to_string(c) + "]";
            if (!channel.is_object()) bad(at, "is not an object");
            index(channel, "sampler", samplers->size(), at, "samplers", true);
            const Json& target = object(channel, "target", at);
            int64_t node = index(target, "node", node_count_, at + ".target", "nodes");  // absent with KHR_animation_pointer
            const Json* path = member(target, "path");
            if (!path || !path->is_string()) bad(at + ".target", "path missing or not a string");
            if (node < 0) continue;
            // Errors the output would carry (ANIMATION_DUPLICATE_TARGETS, ANIMATION_CHANNEL_TARGET_NODE_MATRIX,
            // ANIMATION_CHANNEL_TARGET_NODE_WEIGHTS_NO_MORPHS).
            const std::string& p = path->get_ref<const std::string&>();
            auto [it, fresh] = targets.emplace(std::make_pair(node, p), c);
            if (!fresh) bad(at + ".target", "animates " + item("nodes", node) + " " + p + " as channels[" + std::to_string(it->second) + "] does");
            const Json& n = json_["nodes"][size_t(node)];
            if ((p == "translation" || p == "rotation" || p == "scale") && member(n, "matrix"))
                bad(at + ".target", "animates the " + p + " of " + item("nodes", node) + ", which has a matrix");
            if (p == "weights") {
                const Json* mesh = member(n, "mesh");
                const Json* morphs = mesh ? member(json_["meshes"][size_t(mesh->get<int64_t>())]["primitives"][0], "targets") : nullptr;
                if (!morphs) bad(at + ".target", "animates the weights of " + item("nodes", node) + ", whose mesh has no morph targets");
            }
        }
        samplerData(*samplers, *channels, where);
    }

    // Animation samplers as the Khronos validator checks them: key times SCALAR FLOAT, not negative
    // and increasing, at least two for CUBICSPLINE (ANIMATION_SAMPLER_INPUT_ACCESSOR_INVALID_FORMAT,
    // ..._TOO_FEW_ELEMENTS, ACCESSOR_ANIMATION_INPUT_NEGATIVE, ..._NON_INCREASING); per channel, an
    // output format glTF allows for the path and one output per key (three with CUBICSPLINE, times
    // the morph target count for weights: ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_FORMAT,
    // ..._INVALID_COUNT), and unit rotation keys (rotationKeys). The output carries animations as
    // read, so each would be an error in an exit-0 output. Refused, not repaired: keys and values
    // that do not fit say that the data is not what the file declares, and which were meant is a
    // guess. After the other animation checks, so that their messages come first.
    void samplerData(const Json& samplers, const Json& channels, const std::string& where) {
        auto interpolation = [](const Json& sampler) {
            const Json* v = member(sampler, "interpolation");  // a string (animation())
            return v ? v->get<std::string>() : std::string("LINEAR");
        };
        for (size_t s = 0; s < samplers.size(); ++s) {
            const Json& sampler = samplers[s];
            int64_t input = sampler["input"].get<int64_t>();
            const Json& acc = accessorJson(input);
            std::string at = where + ".samplers[" + std::to_string(s) + "].input: " + accessorName(input);
            if (acc["type"] != "SCALAR" || acc["componentType"] != kGltfFloat || acc.value("normalized", false))
                bad(at, formatName(acc) + " is not SCALAR FLOAT, the format of animation key times");
            int64_t keys = acc["count"].get<int64_t>();
            if (interpolation(sampler) == "CUBICSPLINE" && keys < 2) bad(at, "has " + std::to_string(keys) + " key; CUBICSPLINE needs at least 2");
            keyTimes(input, at);
        }
        for (size_t c = 0; c < channels.size(); ++c) {
            const Json& channel = channels[c];
            const Json& target = channel["target"];
            const Json* node = member(target, "node");
            if (!node) continue;  // KHR_animation_pointer
            const std::string& path = target["path"].get_ref<const std::string&>();
            int64_t s = channel["sampler"].get<int64_t>();
            const Json& sampler = samplers[size_t(s)];
            int64_t input = sampler["input"].get<int64_t>(), output = sampler["output"].get<int64_t>();
            const Json& out = accessorJson(output);
            std::string at = where + ".samplers[" + std::to_string(s) + "].output: " + accessorName(output);
            std::string used = " (" + where + ".channels[" + std::to_string(c) + "], " + path + " of " + item("nodes", node->get<int64_t>()) + ")";
            if (!outputFormatAllowed(path, out)) bad(at, formatName(out) + " is not a format glTF allows for " + path + " keys" + used);
            int64_t keys = accessorJson(input)["count"].get<int64_t>(), per_key = 1;
            std::string why = "one value";
            if (interpolation(sampler) == "CUBICSPLINE") per_key = 3, why = "an in-tangent, a value and an out-tangent";
            if (path == "weights") {
                const Json& n = json_["nodes"][size_t(node->get<int64_t>())];
                int64_t morphs = int64_t(json_["meshes"][size_t(n["mesh"].get<int64_t>())]["primitives"][0]["targets"].size());  // (animation())
                per_key *= morphs;
                why += " per morph target (" + std::to_string(morphs) + ")";
            }
            why += " per key";
            int64_t expected = keys * per_key, count = out["count"].get<int64_t>();
            if (expected != 0 && count != expected)
                bad(at, "has " + std::to_string(count) + " elements where " + std::to_string(expected) + " are needed" + used + ": " + why + " of " +
                            accessorName(input) + " (" + std::to_string(keys) + " keys)");
            if (path == "rotation") rotationKeys(output, interpolation(sampler) == "CUBICSPLINE", at, used);
        }
    }

    // Rotation keys are unit quaternions as the Khronos validator measures them
    // (ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION): |length - 1| at most 0.00769,
    // normalized integers mapped as the spec says (signed: max(v / (2^(bits-1) - 1), -1),
    // unsigned: v / (2^bits - 1)), with CUBICSPLINE the values only, not the tangents. The output
    // carries the keys as read; which length was meant is a guess, so refused. Not checked on
    // implicit zeros, which the validator does not read.
    void rotationKeys(int64_t a, bool cubic, const std::string& where, const std::string& used) {
        const Json& acc = accessorJson(a);
        if (references_only_ || acc["type"] != "VEC4" || (!member(acc, "bufferView") && !member(acc, "sparse")) ||
            !rotations_checked_.emplace(a, cubic).second)
            return;
        AccessorData d = readAccessor(doc_, a);
        for (size_t i = cubic ? 1 : 0; i < d.count; i += cubic ? 3 : 1) {
            double sum = 0;
            for (uint32_t j = 0; j < 4; ++j) {
                double v = componentValue(d, i, j);
                sum += v * v;
            }
            double length = std::sqrt(sum);
            if (!(std::fabs(length - 1.0) <= 0.00769))  // the validator's tolerance; NaN fails too
                bad(where, "element " + std::to_string(i) + (cubic ? " (the value of key " + std::to_string(i / 3) + ")" : std::string()) +
                               " is not a unit quaternion (length " + exact(length) + ")" + used);
        }
    }

    // The formats glTF allows for animation output per target path (the Khronos validator's table).
    static bool outputFormatAllowed(const std::string& path, const Json& acc) {
        int ct = int(acc["componentType"].get<int64_t>());
        bool norm = acc.value("normalized", false), f = ct == kGltfFloat && !norm, small = norm && ct != kGltfFloat && ct != kGltfUnsignedInt;
        const std::string& type = acc["type"].get_ref<const std::string&>();
        if (path == "translation" || path == "scale") return type == "VEC3" && f;
        if (path == "rotation") return type == "VEC4" && (f || small);
        if (path == "weights") return type == "SCALAR" && (f || small);
        return true;
    }

    // Key times are not negative and each is after the one before (data: the full pass). Not
    // checked on implicit zeros (no bufferView, no sparse), which the validator does not read and
    // the output keeps so.
    void keyTimes(int64_t a, const std::string& where) {
        const Json& acc = accessorJson(a);
        if (references_only_ || (!member(acc, "bufferView") && !member(acc, "sparse")) || !times_checked_.insert(a).second) return;
        AccessorData d = readAccessor(doc_, a);
        double last = 0;
        for (size_t i = 0; i < d.count; ++i) {
            double t = rawComponent(d, i, 0);
            if (t < 0) bad(where, "element " + std::to_string(i) + " is the negative key time " + exact(t));
            if (i > 0 && t <= last)
                bad(where, "element " + std::to_string(i) + " (" + exact(t) + ") is not after element " + std::to_string(i - 1) + " (" + exact(last) +
                               "): key times must increase");
            last = t;
        }
    }


    // ---- The objects gltf-lod passes through (issue 22, point 4) ----
    // The output carries cameras, materials, textures, samplers, images, names and the like as
    // read, so a schema error in them would be an error in an exit-0 output. repairDocument
    // has made the lossless fixes; what is left is refused here, naming the object. Only what
    // the Khronos validator reports as an error is checked (an unknown enum value is a warning).
    void passThrough() const {
        static const char* kArrays[] = {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials",
                                        "meshes", "nodes", "samplers", "scenes", "skins", "textures"};
        for (const char* list : kArrays) {
            size_t n = objects(list);
            for (size_t i = 0; i < n; ++i) optionalString(json_[list][i], "name", item(list, int64_t(i)));
        }
        asset();
        extensionObjects(json_, "", 0);
        size_t camera_count = objects("cameras"), texture_count = objects("textures");
        for (size_t c = 0; c < camera_count; ++c) camera(json_["cameras"][c], item("cameras", int64_t(c)));
        for (size_t m = 0; m < material_count_; ++m) material(m, texture_count);
        size_t sampler_count = objects("samplers"), image_count = objects("images");
        for (size_t t = 0; t < texture_count; ++t) {
            const Json& texture = json_["textures"][t];
            std::string where = item("textures", int64_t(t));
            index(texture, "sampler", sampler_count, where, "samplers");
            index(texture, "source", image_count, where, "images");
        }
        for (size_t s = 0; s < sampler_count; ++s)
            for (const char* key : {"magFilter", "minFilter", "wrapS", "wrapT"})
                if (const Json* v = member(json_["samplers"][s], key))
                    if (!v->is_number_integer()) bad(item("samplers", int64_t(s)) + "." + key, "is not an integer");
        for (size_t i = 0; i < image_count; ++i) {
            const Json& image = json_["images"][i];
            std::string where = item("images", int64_t(i));
            optionalString(image, "mimeType", where);
            bool has_uri = member(image, "uri"), has_view = member(image, "bufferView");
            if (has_uri == has_view) bad(where, has_uri ? "has both uri and bufferView" : "has neither uri nor bufferView");
            if (has_view && !member(image, "mimeType")) bad(where, "has a bufferView but no mimeType");
        }
        for (size_t v = 0; v < view_count_; ++v) {
            const Json& view = json_["bufferViews"][v];
            std::string where = item("bufferViews", int64_t(v));
            if (const Json* target = member(view, "target"))
                if (!target->is_number_integer()) bad(where + ".target", "is not an integer");
            if (const Json* stride = member(view, "byteStride"))
                if (!stride->is_number_integer() || stride->get<int64_t>() < 4 || stride->get<int64_t>() > 252 || stride->get<int64_t>() % 4)
                    bad(where + ".byteStride", stride->dump() + " is not a multiple of 4 in [4, 252]");
        }
        for (size_t a = 0; a < accessor_count_; ++a)
            if (member(json_["accessors"][a], "byteOffset") && !member(json_["accessors"][a], "bufferView"))
                bad(item("accessors", int64_t(a)), "has a byteOffset but no bufferView");
        sharedVertexViews();
        for (size_t m = 0; m < mesh_count_; ++m) morphCounts(m);
        for (size_t m = 0; m < mesh_count_; ++m) attributeFormats(m);
        for (size_t n = 0; n < node_count_; ++n) nodeSchema(n, camera_count);
    }

    // Two vertex-attribute accessors in one bufferView need its byteStride: without one, a reader
    // cannot tell the layout (MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE).
    void sharedVertexViews() const {
        std::map<int64_t, std::set<int64_t>> users;  // view -> vertex accessors in it
        std::map<int64_t, std::string> first;        // view -> an attribute naming it, for the message
        auto note = [&](const Json& dict, const std::string& where) {
            for (auto it = dict.begin(); it != dict.end(); ++it) {
                const Json* view = member(accessorJson(it.value().get<int64_t>()), "bufferView");
                if (!view) continue;
                users[view->get<int64_t>()].insert(it.value().get<int64_t>());
                first.emplace(view->get<int64_t>(), where + "." + it.key());
            }
        };
        for (size_t m = 0; m < mesh_count_; ++m) {
            const Json& prims = json_["meshes"][m]["primitives"];
            for (size_t p = 0; p < prims.size(); ++p) {
                std::string at = item("meshes", int64_t(m)) + ".primitives[" + std::to_string(p) + "]";
                note(prims[p]["attributes"], at + ".attributes");
                if (const Json* targets = member(prims[p], "targets"))
                    for (size_t k = 0; k < targets->size(); ++k) note((*targets)[k], at + ".targets[" + std::to_string(k) + "]");
            }
        }
        for (const auto& [view, accessors] : users)
            if (accessors.size() > 1 && !member(json_["bufferViews"][size_t(view)], "byteStride"))
                bad(first[view], item("bufferViews", view) + " holds " + std::to_string(accessors.size()) +
                                     " vertex accessors but has no byteStride");
    }

    const Json* optionalString(const Json& obj, const char* key, const std::string& where) const {
        const Json* v = member(obj, key);
        if (v && !v->is_string()) bad(where + "." + key, "is not a string");
        return v;
    }

    // obj[key], when present, a number in [lo, hi] (lo excluded when `above`); `fallback` when absent.
    double number(const Json& obj, const char* key, const std::string& where, double lo, double hi, bool above = false,
                  bool required = false, double fallback = 0.0) const {
        const Json* v = member(obj, key);
        if (!v) {
            if (required) bad(where, std::string(key) + " is missing");
            return fallback;
        }
        if (!v->is_number()) bad(where + "." + key, "is not a number");
        double x = v->get<double>();
        if (x < lo || x > hi || (above && x == lo))
            bad(where + "." + key, v->dump() + " is outside " + (above ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + "]");
        return x;
    }
    // A float value in full (9 significant digits), where fmt's six decimals could hide the point.
    static std::string exact(double x) {
        char text[32];
        std::snprintf(text, sizeof text, "%.9g", x);
        return text;
    }
    static std::string fmt(double x) {
        if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
        std::string s = std::to_string(x);
        while (s.back() == '0') s.pop_back();
        if (s.back() == '.') s.pop_back();
        return s;
    }

    // obj[key], when present, an array of n numbers in [lo, hi].
    void factors(const Json& obj, const char* key, size_t n, const std::string& where) const {
        const Json* v = member(obj, key);
        if (!v) return;
        numbers(*v, n, where + "." + key);
        for (size_t i = 0; i < n; ++i)
            if ((*v)[i].get<double>() < 0.0 || (*v)[i].get<double>() > 1.0)
                bad(where + "." + key, "element " + std::to_string(i) + " (" + (*v)[i].dump() + ") is outside [0, 1]");
    }

    // asset: strings, version and minVersion MAJOR.MINOR, minVersion not above version.
    void asset() const {
        const Json& a = json_["asset"];
        if (!a.is_object()) bad("asset", "is not an object");
        for (const char* key : {"copyright", "generator"}) optionalString(a, key, "asset");
        auto version = [&](const char* key) {
            const Json* v = optionalString(a, key, "asset");
            if (!v) return std::pair<long, long>(-1, -1);
            const std::string& s = v->get_ref<const std::string&>();
            size_t dot = s.find('.');
            bool ok = dot != std::string::npos && dot > 0 && dot + 1 < s.size() && s.size() < 20 &&
                      s.find_first_not_of("0123456789.") == std::string::npos && s.find('.', dot + 1) == std::string::npos;
            if (!ok) bad(std::string("asset.") + key, "\"" + s + "\" is not MAJOR.MINOR");
            return std::pair<long, long>(std::stol(s.substr(0, dot)), std::stol(s.substr(dot + 1)));
        };
        auto v = version("version"), min_v = version("minVersion");
        if (min_v > v) bad("asset.minVersion", "is above asset.version");
    }

    // Every `extensions` member of a glTF object (extras are the application's, and not looked
    // into) is an object of objects; repairDocument declared every name in extensionsUsed.
    void extensionObjects(const Json& v, const std::string& where, int depth) const {
        if (depth > 300) return;  // the parser refused deeper JSON
        if (v.is_array()) {
            for (size_t i = 0; i < v.size(); ++i) extensionObjects(v[i], where + "[" + std::to_string(i) + "]", depth + 1);
            return;
        }
        if (!v.is_object()) return;
        for (auto it = v.begin(); it != v.end(); ++it) {
            if (it.key() == "extras") continue;
            std::string at = where.empty() ? it.key() : where + "." + it.key();
            if (it.key() == "extensions") {
                if (!it.value().is_object()) bad(at, "is not an object");
                for (auto e = it.value().begin(); e != it.value().end(); ++e)
                    if (!e.value().is_object()) bad(at + "." + e.key(), "is not an object");
            }
            extensionObjects(it.value(), at, depth + 1);
        }
    }

    void camera(const Json& cam, const std::string& where) const {
        const Json* type = optionalString(cam, "type", where);
        if (!type) bad(where, "type is missing");
        const Json* persp = member(cam, "perspective");
        const Json* ortho = member(cam, "orthographic");
        if (persp && ortho) bad(where, "has both perspective and orthographic");
        if (*type == "perspective" && !persp) bad(where, "perspective is missing");
        if (*type == "orthographic" && !ortho) bad(where, "orthographic is missing");
        const double inf = INFINITY;
        if (persp) {
            std::string at = where + ".perspective";
            if (!persp->is_object()) bad(at, "is not an object");
            number(*persp, "aspectRatio", at, 0.0, inf, true);
            number(*persp, "yfov", at, 0.0, inf, true, true);
            double znear = number(*persp, "znear", at, 0.0, inf, true, true);
            if (member(*persp, "zfar") && number(*persp, "zfar", at, 0.0, inf, true) <= znear) bad(at, "zfar is not above znear");
        }
        if (ortho) {
            std::string at = where + ".orthographic";
            if (!ortho->is_object()) bad(at, "is not an object");
            for (const char* key : {"xmag", "ymag"})
                if (number(*ortho, key, at, -inf, inf, false, true) == 0.0) bad(at + "." + key, "is zero");
            double znear = number(*ortho, "znear", at, 0.0, inf, false, true);
            if (number(*ortho, "zfar", at, 0.0, inf, true, true) <= znear) bad(at, "zfar is not above znear");
        }
    }

    // A textureInfo: index a texture, texCoord >= 0 (KHR_texture_transform may override it);
    // returns the set it reads, -1 when absent.
    int64_t textureInfo(const Json& obj, const char* key, size_t texture_count, const std::string& where) const {
        const Json* info = member(obj, key);
        if (!info) return -1;
        std::string at = where + "." + key;
        if (!info->is_object()) bad(at, "is not an object");
        index(*info, "index", texture_count, at, "textures", true);
        int64_t set = count(*info, "texCoord", 0, at);
        const Json* ext = member(*info, "extensions");
        if (const Json* tt = ext ? member(*ext, "KHR_texture_transform") : nullptr)
            set = count(*tt, "texCoord", set, at + ".extensions.KHR_texture_transform");
        return set;
    }

    void material(size_t m, size_t texture_count) const {
        const Json& mat = json_["materials"][m];
        std::string where = item("materials", int64_t(m));
        int64_t sets = -1;  // the highest TEXCOORD_n its textures read
        if (const Json* pbr = member(mat, "pbrMetallicRoughness")) {
            std::string at = where + ".pbrMetallicRoughness";
            if (!pbr->is_object()) bad(at, "is not an object");
            factors(*pbr, "baseColorFactor", 4, at);
            number(*pbr, "metallicFactor", at, 0.0, 1.0);
            number(*pbr, "roughnessFactor", at, 0.0, 1.0);
            for (const char* key : {"baseColorTexture", "metallicRoughnessTexture"})
                sets = std::max(sets, textureInfo(*pbr, key, texture_count, at));
        }
        for (const char* key : {"normalTexture", "occlusionTexture", "emissiveTexture"})
            sets = std::max(sets, textureInfo(mat, key, texture_count, where));
        if (const Json* normal = member(mat, "normalTexture")) number(*normal, "scale", where + ".normalTexture", -INFINITY, INFINITY);
        if (const Json* occlusion = member(mat, "occlusionTexture")) number(*occlusion, "strength", where + ".occlusionTexture", 0.0, 1.0);
        factors(mat, "emissiveFactor", 3, where);
        optionalString(mat, "alphaMode", where);
        number(mat, "alphaCutoff", where, 0.0, INFINITY);
        if (const Json* ds = member(mat, "doubleSided"))
            if (!ds->is_boolean()) bad(where + ".doubleSided", "is not a boolean");
        // The KHR_materials_* textures (clearcoatTexture, sheenColorTexture, ...) name textures too.
        if (const Json* ext = member(mat, "extensions"))
            for (auto e = ext->begin(); e != ext->end(); ++e)
                if (e.key().compare(0, 14, "KHR_materials_") == 0)
                    for (auto t = e.value().begin(); t != e.value().end(); ++t)
                        if (endsWith(t.key(), "Texture")) textureInfo(e.value(), t.key().c_str(), texture_count, where + ".extensions." + e.key());
        material_sets_[m] = sets;
    }

    // Attribute names, morph target counts and weights (MESH_PRIMITIVE_INVALID_ATTRIBUTE,
    // MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT, MESH_INVALID_WEIGHTS_COUNT), the TEXCOORD_n sets its
    // material reads (MESH_PRIMITIVE_TOO_FEW_TEXCOORDS).
    void morphCounts(size_t m) const {
        const Json& mesh = json_["meshes"][m];
        std::string where = item("meshes", int64_t(m));
        const Json& prims = mesh["primitives"];
        size_t targets = 0;
        for (size_t p = 0; p < prims.size(); ++p) {
            const Json& prim = prims[p];
            std::string at = where + ".primitives[" + std::to_string(p) + "]";
            std::map<std::string, int> sets;  // per indexed semantic, its highest set + 1
            for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it) {
                const std::string& name = it.key();
                if (!validAttribute(name, &sets)) bad(at + ".attributes." + name, "is not a glTF attribute name (custom ones start with _)");
            }
            for (const auto& semantic : sets)
                for (int k = 0; k < semantic.second; ++k)
                    if (!member(prim["attributes"], (semantic.first + "_" + std::to_string(k)).c_str()))
                        bad(at + ".attributes", semantic.first + "_" + std::to_string(semantic.second - 1) + " without " +
                                                    semantic.first + "_" + std::to_string(k));
            if (sets["JOINTS"] != sets["WEIGHTS"]) bad(at + ".attributes", "JOINTS_n and WEIGHTS_n sets differ in number");
            if (const Json* mat = member(prim, "material")) {
                int64_t need = material_sets_[size_t(mat->get<int64_t>())];
                if (need >= sets["TEXCOORD"])
                    bad(at, item("materials", mat->get<int64_t>()) + " reads TEXCOORD_" + std::to_string(need) + ", which the primitive lacks");
            }
            const Json* t = member(prim, "targets");
            size_t n = t ? t->size() : 0;
            if (t)
                for (size_t k = 0; k < n; ++k) {
                    std::string tk = at + ".targets[" + std::to_string(k) + "]";
                    if ((*t)[k].empty()) bad(tk, "is empty");
                    for (auto it = (*t)[k].begin(); it != (*t)[k].end(); ++it)
                        if (!member(prim["attributes"], it.key().c_str())) bad(tk + "." + it.key(), "has no base attribute");
                }
            if (p > 0 && n != targets) bad(at, std::to_string(n) + " morph targets, primitives[0] " + std::to_string(targets));
            targets = n;
        }
        if (const Json* w = member(mesh, "weights")) {
            numbers(*w, 0, where + ".weights");
            if (w->size() != targets) bad(where + ".weights", std::to_string(w->size()) + " weights for " + std::to_string(targets) + " morph targets");
        }
    }

    static bool validAttribute(const std::string& name, std::map<std::string, int>* sets) {
        if (name == "POSITION" || name == "NORMAL" || name == "TANGENT" || (!name.empty() && name[0] == '_')) return true;
        for (const char* semantic : {"TEXCOORD", "COLOR", "JOINTS", "WEIGHTS"}) {
            size_t n = strlen(semantic);
            if (name.compare(0, n + 1, std::string(semantic) + "_") != 0) continue;
            std::string digits = name.substr(n + 1);
            if (digits.empty() || digits.size() > 4 || digits.find_first_not_of("0123456789") != std::string::npos) return false;
            int& top = (*sets)[semantic];
            top = std::max(top, std::stoi(digits) + 1);
            return true;
        }
        return false;
    }

    // The Khronos validator's test (NODE_MATRIX_NON_TRS, its isTrsDecomposable): the last row
    // 0 0 0 1, a non-zero determinant, and the matrix rebuilt from its decomposition with the
    // same infinity norm, in single precision. Refused only at twice its threshold: a real
    // exporter's matrix the validator accepts must not be refused for a rounding difference.
    static bool trsDecomposable(const Json& matrix) {
        float a[16];
        for (size_t i = 0; i < 16; ++i) a[i] = float(matrix[i].get<double>());  // 16 numbers (node())
        if (a[3] != 0.0f || a[7] != 0.0f || a[11] != 0.0f || a[15] != 1.0f) return false;
        double n01 = double(a[0]) * a[5] - double(a[1]) * a[4], n02 = double(a[0]) * a[6] - double(a[2]) * a[4],
               n03 = double(a[0]) * a[7] - double(a[3]) * a[4], n12 = double(a[1]) * a[6] - double(a[2]) * a[5],
               n13 = double(a[1]) * a[7] - double(a[3]) * a[5], n23 = double(a[2]) * a[7] - double(a[3]) * a[6];
        double det = -(a[9] * n23 - a[10] * n13 + a[11] * n12) * a[12] + (a[8] * n23 - a[10] * n03 + a[11] * n02) * a[13] -
                     (a[8] * n13 - a[9] * n03 + a[11] * n01) * a[14] + (a[8] * n12 - a[9] * n02 + a[10] * n01) * a[15];
        if (det == 0.0) return false;
        double s[3];
        for (int c = 0; c < 3; ++c) s[c] = std::sqrt(double(a[4 * c]) * a[4 * c] + double(a[4 * c + 1]) * a[4 * c + 1] + double(a[4 * c + 2]) * a[4 * c + 2]);
        if (det < 0) s[0] = -s[0];
        double f[9];  // the rotation, column-major
        for (int c = 0; c < 3; ++c)
            for (int r = 0; r < 3; ++r) f[3 * c + r] = a[4 * c + r] / s[c];
        double q[4];  // x y z w
        double trace = f[0] + f[4] + f[8];
        if (trace > 0) {
            double c = std::sqrt(trace + 1);
            q[3] = c * 0.5;
            c = 0.5 / c;
            q[0] = (f[5] - f[7]) * c, q[1] = (f[6] - f[2]) * c, q[2] = (f[1] - f[3]) * c;
        } else {
            int b = f[0] < f[4] ? (f[4] < f[8] ? 2 : 1) : (f[0] < f[8] ? 2 : 0), i = (b + 1) % 3, j = (b + 2) % 3;
            double c = std::sqrt(f[b * 3 + b] - f[i * 3 + i] - f[j * 3 + j] + 1);
            q[b] = c * 0.5;
            c = 0.5 / c;
            q[3] = (f[i * 3 + j] - f[j * 3 + i]) * c, q[i] = (f[b * 3 + i] + f[i * 3 + b]) * c, q[j] = (f[b * 3 + j] + f[j * 3 + b]) * c;
        }
        double x = q[0], y = q[1], z = q[2], w = q[3];
        double r[16] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y), 0,
                        2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x), 0,
                        2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y), 0,
                        a[12], a[13], a[14], 1};
        for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 4; ++k) r[4 * c + k] *= s[c];
        auto norm = [](const auto* m) {  // the largest column sum of absolute values
            double best = 0;
            for (int c = 0; c < 4; ++c)
                best = std::max(best, double(std::fabs(m[4 * c]) + std::fabs(m[4 * c + 1]) + std::fabs(m[4 * c + 2]) + std::fabs(m[4 * c + 3])));
            return best;
        };
        return std::fabs(norm(r) - norm(a)) < 0.0001;  // NaN (no rotation inside) fails
    }

    // camera in range; matrix or TRS, not both; rotation a unit quaternion; weights one per morph target.
    void nodeSchema(size_t n, size_t camera_count) const {
        const Json& node = json_["nodes"][n];
        std::string where = item("nodes", int64_t(n));
        index(node, "camera", camera_count, where, "cameras");
        if (member(node, "matrix") && (member(node, "translation") || member(node, "rotation") || member(node, "scale")))
            bad(where, "has both matrix and translation, rotation or scale");
        if (const Json* r = member(node, "rotation")) {
            double sum = 0.0;
            for (size_t i = 0; i < 4; ++i) {
                double q = (*r)[i].get<double>();
                if (q < -1.0 || q > 1.0) bad(where + ".rotation", "element " + std::to_string(i) + " is outside [-1, 1]");
                sum += q * q;
            }
            if (!(std::fabs(std::sqrt(sum) - 1.0) <= 0.00769)) bad(where + ".rotation", "is not a unit quaternion");  // the validator's tolerance
        }
        if (const Json* m = member(node, "matrix"))
            if (!trsDecomposable(*m)) bad(where + ".matrix", "is not a translation, rotation and scale");
        if (member(node, "skin") && !member(node, "mesh")) bad(where, "has a skin but no mesh");
        if (const Json* w = member(node, "weights")) {
            const Json* mesh = member(node, "mesh");
            size_t targets = 0;
            if (mesh) {
                const Json* t = member(json_["meshes"][size_t(mesh->get<int64_t>())]["primitives"][0], "targets");
                targets = t ? t->size() : 0;
            }
            if (!mesh || w->size() != targets)
                bad(where + ".weights", std::to_string(w->size()) + " weights for " + std::to_string(targets) + " morph targets");
        }
    }

    const Document& doc_;
    const Json& json_;
    const bool references_only_;
    size_t accessor_count_ = 0, view_count_ = 0, mesh_count_ = 0, node_count_ = 0, skin_count_ = 0, material_count_ = 0;
    std::vector<int64_t> parent_;         // per node, -1 = a root
    std::set<int64_t> floats_checked_, units_checked_;
    std::set<int64_t> influences_checked_;  // meshes
    std::set<int64_t> times_checked_;       // animation input accessors
    std::set<std::pair<int64_t, bool>> rotations_checked_;  // rotation output accessors, CUBICSPLINE or not
    std::set<int64_t> matrices_checked_;    // inverse bind matrix accessors
    bool quantization_ = false;             // KHR_mesh_quantization is used: more attribute formats
    std::set<std::pair<int64_t, size_t>> joints_checked_;  // accessor, joint count
    mutable std::map<size_t, int64_t> material_sets_;      // per material, the highest TEXCOORD_n it reads
};


// Every extension name an `extensions` object of a glTF object uses (extras not looked into).
void usedExtensions(const Json& v, int depth, std::vector<std::string>* names) {
    if (depth > 300) return;  // the parser refused deeper JSON
    if (v.is_array())
        for (const Json& e : v) usedExtensions(e, depth + 1, names);
    if (!v.is_object()) return;
    for (auto it = v.begin(); it != v.end(); ++it) {
        if (it.key() == "extras") continue;
        if (it.key() == "extensions" && it.value().is_object())
            for (auto e = it.value().begin(); e != it.value().end(); ++e) names->push_back(e.key());
        usedExtensions(it.value(), depth + 1, names);
    }
}


// A scene lists roots only (SCENE_NON_ROOT_NODE). A listed child whose root is listed too is
// drawn through it: the entry goes. One whose root no scene lists (Kenney's craft_speederD lists
// its one mesh node, not the "tmpParent" above it) is shown by viewers as a root, the parent's
// transform not applied: it is detached from its parent. Anything else validateDocument refuses.
void rootSceneNodes(Document& doc, const std::function<void(const std::string&, const std::string&)>& repaired) {
    Json& json = doc.json;
    if (!json.contains("scenes") || !json["scenes"].is_array() || !json.contains("nodes") || !json["nodes"].is_array()) return;
    Json& nodes = json["nodes"];
    auto nodeIndex = [&](const Json& v) { return v.is_number_integer() && v.get<int64_t>() >= 0 && uint64_t(v.get<int64_t>()) < nodes.size() ? v.get<int64_t>() : -1; };
    std::vector<int64_t> parent(nodes.size(), -1);
    for (size_t n = 0; n < nodes.size(); ++n)
        if (nodes[n].is_object() && nodes[n].contains("children") && nodes[n]["children"].is_array())
            for (const Json& c : nodes[n]["children"])
                if (int64_t child = nodeIndex(c); child >= 0 && parent[size_t(child)] < 0) parent[size_t(child)] = int64_t(n);
    auto root = [&](int64_t n) {  // -1 in a cycle (refused by validateDocument): nothing is repaired there
        for (size_t steps = 0; parent[size_t(n)] >= 0; ++steps) {
            if (steps > nodes.size()) return int64_t(-1);
            n = parent[size_t(n)];
        }
        return n;
    };
    std::set<int64_t> listed;
    for (const Json& scene : json["scenes"])
        if (scene.is_object() && scene.contains("nodes") && scene["nodes"].is_array())
            for (const Json& v : scene["nodes"]) listed.insert(nodeIndex(v));
    for (size_t s = 0; s < json["scenes"].size(); ++s) {
        Json& scene = json["scenes"][s];
        if (!scene.is_object() || !scene.contains("nodes") || !scene["nodes"].is_array()) continue;
        Json kept = Json::array();
        for (const Json& v : scene["nodes"]) {
            int64_t n = nodeIndex(v);
            int64_t p = n >= 0 && root(n) >= 0 ? parent[size_t(n)] : -1;
            std::string where = item("scenes", int64_t(s)) + ".nodes";
            if (p >= 0 && std::find(scene["nodes"].begin(), scene["nodes"].end(), Json(root(n))) != scene["nodes"].end()) {
                repaired(where, item("nodes", n) + " is not a root, and its root " + item("nodes", root(n)) + " is listed; entry dropped");
                continue;
            }
            if (p >= 0 && !listed.count(root(n))) {
                Json& children = nodes[size_t(p)]["children"];
                children.erase(std::remove(children.begin(), children.end(), Json(n)), children.end());
                if (children.empty()) nodes[size_t(p)].erase("children");
                parent[size_t(n)] = -1;
                repaired(where, item("nodes", n) + " is not a root, and no scene lists its root; detached from its parent " + item("nodes", p) +
                                    " (as viewers show it)");
            }
            kept.push_back(v);
        }
        scene["nodes"] = std::move(kept);
        if (scene["nodes"].empty()) scene.erase("nodes");
    }
}


// One use per accessor and per bufferView (ACCESSOR_USAGE_OVERRIDE, BUFFER_VIEW_TARGET_OVERRIDE):
// glTF gives each accessor one role (a vertex attribute, indices, an animation input or output,
// inverse bind matrices) and each view one (vertex data, index data, animation or sparse data,
// inverse bind matrices, an image), and a view's `target` must say its role. The uses are known
// from the references, and the repair writes no byte: an accessor used in a second role gets a
// JSON copy for it (same view, same data; messages name the input's accessor), a view used in a
// second role gets a second view object over the same bytes for it (the target of that role, the
// byteStride kept: a stride an index or animation use may not have is refused by validateDocument,
// as on the input), and a target that contradicts the view's one use is set to it or dropped.
// Views of a compression extension (EXT_meshopt_compression) are left as they are. Without this,
// an output without compression kept the input's one view for both uses (the compressed outputs
// write a view per accessor anyway).
void splitSharedUses(Document& doc, const std::function<void(const std::string&, const std::string&)>& repaired) {
    Json& json = doc.json;
    if (!json.contains("accessors") || !json["accessors"].is_array()) return;
    Json& accessors = json["accessors"];
    const size_t input_count = accessors.size();
    enum Use { kNone = 0, kVertex, kIndex, kAnimationInput, kAnimationOutput, kInverseBind, kOther, kImage };
    static const char* kUseName[] = {"", "a vertex attribute", "indices", "an animation input", "an animation output",
                                     "inverse bind matrices", "sparse or animation data", "an image"};
    auto accessorAt = [&](const Json& v) {
        return v.is_number_integer() && v.get<int64_t>() >= 0 && uint64_t(v.get<int64_t>()) < input_count && accessors[size_t(v.get<int64_t>())].is_object()
                   ? v.get<int64_t>() : int64_t(-1);
    };
    // Every accessor reference with its role: meshes, then animations, then skins.
    std::vector<std::pair<Json*, Use>> refs;
    auto note = [&](Json& owner, const char* key, Use use) {
        if (owner.is_object() && owner.contains(key) && accessorAt(owner[key]) >= 0) refs.emplace_back(&owner[key], use);
    };
    if (json.contains("meshes") && json["meshes"].is_array())
        for (Json& mesh : json["meshes"]) {
            if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
            for (Json& prim : mesh["primitives"]) {
                if (!prim.is_object()) continue;
                if (prim.contains("attributes") && prim["attributes"].is_object())
                    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it)
                        if (accessorAt(it.value()) >= 0) refs.emplace_back(&it.value(), kVertex);
                note(prim, "indices", kIndex);
                if (prim.contains("targets") && prim["targets"].is_array())
                    for (Json& target : prim["targets"])
                        if (target.is_object())
                            for (auto it = target.begin(); it != target.end(); ++it)
                                if (accessorAt(it.value()) >= 0) refs.emplace_back(&it.value(), kVertex);
            }
        }
    if (json.contains("animations") && json["animations"].is_array())
        for (Json& anim : json["animations"])
            if (anim.is_object() && anim.contains("samplers") && anim["samplers"].is_array())
                for (Json& sampler : anim["samplers"]) {
                    note(sampler, "input", kAnimationInput);
                    note(sampler, "output", kAnimationOutput);
                }
    if (json.contains("skins") && json["skins"].is_array())
        for (Json& skin : json["skins"]) note(skin, "inverseBindMatrices", kInverseBind);
    // Accessors: the first role keeps the accessor, each other role gets one copy.
    std::vector<Use> role(input_count, kNone);
    std::map<std::pair<int64_t, Use>, int64_t> copies;
    std::vector<Use> copy_role;  // per copy, in order
    for (auto& [ref, use] : refs) {
        int64_t a = ref->get<int64_t>();
        Use& first = role[size_t(a)];
        if (first == kNone) first = use;
        if (first == use) continue;
        auto [c, fresh] = copies.emplace(std::make_pair(a, use), int64_t(accessors.size()));
        if (fresh) {
            accessors.push_back(accessors[size_t(a)]);
            copy_role.push_back(use);
            doc.decoded_copies[c->second] = a;
            repaired(item("accessors", a), std::string("is used as ") + kUseName[first] + " and as " + kUseName[use] +
                                               "; the second use gets a copy of it (accessors[" + std::to_string(c->second) + "])");
        }
        *ref = c->second;
    }
    if (!json.contains("bufferViews") || !json["bufferViews"].is_array()) return;
    Json& views = json["bufferViews"];
    const size_t view_count = views.size();
    auto viewAt = [&](const Json& owner) -> int64_t {
        if (!owner.is_object() || !owner.contains("bufferView")) return -1;
        const Json& v = owner["bufferView"];
        bool ok = v.is_number_integer() && v.get<int64_t>() >= 0 && uint64_t(v.get<int64_t>()) < view_count &&
                  views[size_t(v.get<int64_t>())].is_object() && !views[size_t(v.get<int64_t>())].contains("extensions");
        return ok ? v.get<int64_t>() : -1;
    };
    // Every view reference with its role: the accessors' roles, sparse data, images.
    std::vector<std::vector<std::pair<Json*, Use>>> users(view_count);
    auto noteView = [&](Json& owner, Use use) {
        if (int64_t v = viewAt(owner); v >= 0) users[size_t(v)].emplace_back(&owner["bufferView"], use);
    };
    for (size_t a = 0; a < accessors.size(); ++a) {
        Json& acc = accessors[a];
        if (!acc.is_object()) continue;
        Use use = a < input_count ? role[a] : copy_role[a - input_count];
        if (use != kNone) noteView(acc, use == kAnimationInput || use == kAnimationOutput ? kOther : use);
        if (acc.contains("sparse") && acc["sparse"].is_object())
            for (const char* part : {"indices", "values"})
                if (acc["sparse"].contains(part)) noteView(acc["sparse"][part], kOther);
    }
    if (json.contains("images") && json["images"].is_array())
        for (Json& image : json["images"]) noteView(image, kImage);
    for (size_t v = 0; v < view_count; ++v) {
        if (users[v].empty()) continue;
        // Only the two targets glTF has are read; another value is left as it is (a string is
        // refused by validateDocument, another number is a validator warning).
        const Json* target = member(views[v], "target");
        if (target && *target != kGltfArrayBuffer && *target != kGltfElementArrayBuffer) target = nullptr;
        Use declared = !target ? kNone : *target == kGltfArrayBuffer ? kVertex : kIndex;
        std::vector<Use> uses;  // distinct, the declared one first when it is used
        for (const auto& user : users[v])
            if (std::find(uses.begin(), uses.end(), user.second) == uses.end()) uses.push_back(user.second);
        if (std::find(uses.begin(), uses.end(), declared) != uses.end()) {
            uses.erase(std::find(uses.begin(), uses.end(), declared));
            uses.insert(uses.begin(), declared);
        }
        std::string where = item("bufferViews", int64_t(v));
        auto setTarget = [](Json& view, Use use) {
            if (use == kVertex) view["target"] = kGltfArrayBuffer;
            else if (use == kIndex) view["target"] = kGltfElementArrayBuffer;
            else view.erase("target");
        };
        if (target && uses[0] != declared) {
            repaired(where, "target " + target->dump() + " contradicts its use as " + kUseName[uses[0]] + "; " +
                                (uses[0] == kVertex || uses[0] == kIndex ? "corrected" : "dropped"));
            setTarget(views[v], uses[0]);
        }
        for (size_t k = 1; k < uses.size(); ++k) {
            Json alias = views[v];
            setTarget(alias, uses[k]);
            int64_t id = int64_t(views.size());
            views.push_back(std::move(alias));
            for (auto& [ref, use] : users[v])
                if (use == uses[k]) *ref = id;
            repaired(where, std::string("is used as ") + kUseName[uses[0]] + " and as " + kUseName[uses[k]] + "; the second use gets bufferViews[" +
                                std::to_string(id) + "], a second view of the same bytes");
        }
    }
}

}  // namespace

std::string imageMagicType(const uint8_t* b, size_t n) {
    // The validator reads no type in fewer than 14 bytes (WebP's signature needs them).
    auto starts = [&](const char* magic, size_t k, size_t at = 0) { return n >= 14 && memcmp(b + at, magic, k) == 0; };
    if (starts("\x89PNG\r\n\x1a\n", 8)) return "image/png";
    if (starts("\xFF\xD8\xFF", 3)) return "image/jpeg";
    if (starts("RIFF", 4) && starts("WEBPVP", 6, 8)) return "image/webp";
    if (starts("\xABKTX 20\xBB\r\n\x1a\n", 12)) return "image/ktx2";
    return "";
}

namespace {

uint32_t be32(const uint8_t* p) { return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]); }

// The PNG's chunks up to its first IDAT, as the validator's PngInfoDecoder reads them: the
// chunks it reads have their lengths (IHDR 13 bytes, cHRM 32, sRGB 1, pHYs 9, gAMA 4), an IHDR
// comes before the IDAT. Past the first IDAT it reads nothing.
std::string pngHeaderProblem(const uint8_t* b, size_t n, bool* truncated) {
    static const struct {
        const char* name;
        uint32_t length;
    } kFixed[] = {{"IHDR", 13}, {"cHRM", 32}, {"sRGB", 1}, {"pHYs", 9}, {"gAMA", 4}};
    bool header = false;
    for (uint64_t at = 8;; at += 8 + uint64_t(be32(b + at)) + 4) {  // length, type, data, CRC
        if (at + 8 > n) {
            *truncated = true;
            return "it ends before its first IDAT chunk";
        }
        uint32_t length = be32(b + at), type = be32(b + at + 4);
        if (type == be32(reinterpret_cast<const uint8_t*>("IDAT"))) return header ? "" : "its first IDAT chunk comes before any IHDR chunk";
        for (const auto& f : kFixed)
            if (type == be32(reinterpret_cast<const uint8_t*>(f.name)) && length != f.length)
                return std::string("its ") + f.name + " chunk is " + std::to_string(length) + " bytes long, not " + std::to_string(f.length);
        if (type == be32(reinterpret_cast<const uint8_t*>("IHDR"))) header = true;
    }
}

// The JPEG's marker segments up to its first frame header (SOF), as the validator's
// JpegInfoDecoder reads them: the segment lengths chain to a frame header of 1 or 3 components.
std::string jpegHeaderProblem(const uint8_t* b, size_t n, bool* truncated) {
    auto isFrame = [](int m) { return ((m & 0xF0) == 0xC0 && m != 0xC4 && m != 0xC8 && m != 0xCC) || m == 0xDE; };
    // Markers without a length: TEM, RSTn, SOI, EOI, and 0xFF (fill).
    auto hasSegment = [](int m) { return !(m == 0x01 || (m & 0xF8) == 0xD0 || m == 0xD8 || m == 0xD9 || m == 0xFF); };
    enum { kStart, kMarker, kLengthHigh, kLengthLow, kSegment } state = kStart;
    int marker = 0;
    size_t length = 0;
    for (size_t i = 0; i < n;) {
        const uint8_t byte = b[i];
        switch (state) {
        case kStart:
            if (byte != 0xFF) return "it does not start with a marker";
            state = kMarker;
            break;
        case kMarker:
            if (hasSegment(byte)) marker = byte, state = kLengthHigh;
            break;
        case kLengthHigh:
            length = size_t(byte) << 8;
            state = kLengthLow;
            break;
        case kLengthLow:
            length += byte;
            if (length < 2) return "a marker segment has a length below 2";
            state = kSegment;
            break;
        case kSegment: {
            const size_t data = length - 2;
            if (n - i < data) {
                *truncated = true;
                return isFrame(marker) ? "it ends within its frame header (SOF segment)" : "it ends before its frame header (SOF segment)";
            }
            if (isFrame(marker)) {
                if (data < 6) return "its frame header (SOF segment) is " + std::to_string(data) + " bytes long, fewer than 6";
                return b[i + 5] == 1 || b[i + 5] == 3 ? "" : "its frame has " + std::to_string(b[i + 5]) + " color components, not 1 or 3";
            }
            i += data;
            state = kMarker;
            continue;
        }
        }
        ++i;
    }
    *truncated = true;
    return "it ends before its frame header (SOF segment)";
}

// The WebP's header as the validator's WebPInfoDecoder reads it: 30 bytes (25 for VP8L), the
// first chunk VP8, VP8L or VP8X.
std::string webpHeaderProblem(const uint8_t* b, size_t n, bool* truncated) {
    if (n < 25 || (n < 30 && b[15] != 'L')) {
        *truncated = true;
        return "it ends within its header (30 bytes, 25 for VP8L)";
    }
    std::string chunk(reinterpret_cast<const char*>(b) + 12, 4);
    return chunk == "VP8 " || chunk == "VP8L" || chunk == "VP8X" ? "" : "its first chunk is \"" + chunk + "\", not VP8, VP8L or VP8X";
}

}  // namespace

std::string imageHeaderProblem(const uint8_t* b, size_t n, bool* truncated) {
    *truncated = false;
    std::string type = imageMagicType(b, n);
    if (type == "image/png") return pngHeaderProblem(b, n, truncated);
    if (type == "image/jpeg") return jpegHeaderProblem(b, n, truncated);
    if (type == "image/webp") return webpHeaderProblem(b, n, truncated);
    return "";  // KTX2 and the rest: the validator reads no further
}

void repairImageTypes(Document& doc, const ImageUriReader& read_uri) {
    Json& json = doc.json;
    if (!json.contains("images") || !json["images"].is_array()) return;
    // An external file's first 64 KiB hold its header, but for rare large chunks before it.
    constexpr uint64_t kHeadBytes = 64 << 10;
    std::vector<std::string> sniffed(json["images"].size());  // each image's type by its bytes
    for (size_t i = 0; i < json["images"].size(); ++i) {
        Json& image = json["images"][i];
        const Json* views = member(json, "bufferViews");  // looked up anew: a repair below can add the member
        const std::string where = item("images", int64_t(i));
        const Json* uri = member(image, "uri");
        const Json* view = member(image, "bufferView");
        std::vector<uint8_t> owned;
        const uint8_t* bytes = nullptr;
        uint64_t n = 0;
        std::string source;  // the bytes, as messages name them
        bool data_uri = false;
        if (uri && uri->is_string()) {
            data_uri = uri->get_ref<const std::string&>().compare(0, 5, "data:") == 0;
            if (!read_uri(i, kHeadBytes, &owned, &source)) continue;
            // A file's head that ends within the header: the whole file says whether it does.
            if (!data_uri && owned.size() == kHeadBytes) {
                bool truncated = false;
                imageHeaderProblem(owned.data(), owned.size(), &truncated);
                if (truncated && !read_uri(i, UINT64_MAX, &owned, &source)) continue;
            }
            bytes = owned.data();
            n = owned.size();
        } else if (view && view->is_number_unsigned() && views && views->is_array() && view->get<uint64_t>() < views->size()) {
            // The views lie inside their buffers (readDocument checked them before).
            const Json& v = (*views)[size_t(view->get<uint64_t>())];
            const Json *buffer = member(v, "buffer"), *offset = member(v, "byteOffset"), *length = member(v, "byteLength");
            if (!buffer || !buffer->is_number_unsigned() || buffer->get<uint64_t>() >= doc.buffers.size() || !length ||
                !length->is_number_unsigned() || (offset && !offset->is_number_unsigned()))
                continue;
            const std::vector<uint8_t>& data = doc.buffers[size_t(buffer->get<uint64_t>())];
            uint64_t at = offset ? offset->get<uint64_t>() : 0;
            n = length->get<uint64_t>();
            if (at > data.size() || n > data.size() - at) continue;
            bytes = data.data() + at;
            source = "in " + item("bufferViews", int64_t(view->get<uint64_t>()));
        } else {
            continue;
        }
        const std::string type = imageMagicType(bytes, size_t(n));
        sniffed[i] = type;
        // What the validator finds in the header (IMAGE_UNEXPECTED_EOS, IMAGE_DATA_INVALID) would
        // be an error in the output, which carries the image as read; the bytes that are missing
        // or wrong cannot be made up, so refused.
        bool truncated = false;
        std::string problem = imageHeaderProblem(bytes, size_t(n), &truncated);
        if (!problem.empty()) {
            const std::string format = type == "image/png" ? "PNG" : type == "image/jpeg" ? "JPEG" : "WebP";
            fail(ErrorKind::Input, doc.path, where,
                 "the " + format + " " + source + " (" + std::to_string(n) + " bytes) " + (truncated ? "is cut short: " : "is not a valid " + format + ": ") +
                     problem);
        }
        // A data: URI's media type is the type of its bytes, and there must be one (INVALID_URI):
        // the media type is set to the bytes' type. Bytes of no type the validator knows are an
        // invalid data: URI whatever it says, but in a bufferView only an unrecognized image (a
        // warning): moved into one, declared as the media type says, where that names an image type.
        if (data_uri) {
            const std::string& u = uri->get_ref<const std::string&>();
            size_t end = u.find_first_of(";,", 5);
            std::string media = u.substr(5, end == std::string::npos ? std::string::npos : end - 5), lower = media;
            for (char& c : lower) c = char(tolower(c));
            if (type.empty()) {
                std::string what = "the data: URI's " + std::to_string(n) + " bytes are no image the validator knows (PNG, JPEG, WebP or KTX2)";
                if (n == 0 || (lower != "image/png" && lower != "image/jpeg" && lower != "image/webp" && lower != "image/ktx2"))
                    fail(ErrorKind::Input, doc.path, where + ".uri", what + ", nor does its media type \"" + media + "\" name one");
                appendBuffer(doc, std::move(owned));
                Json& all_views = arrayMember(json, "bufferViews");
                all_views.push_back({{"buffer", doc.buffers.size() - 1}, {"byteLength", n}});
                Json& moved = json["images"][i];  // anew: the members may have moved
                moved.erase("uri");
                moved["bufferView"] = all_views.size() - 1;
                if (!moved.contains("mimeType")) moved["mimeType"] = lower;
                doc.warnings.push_back(located(doc.path, where + ".uri", what + ", as a data: URI's must be; moved into " +
                                                                              item("bufferViews", int64_t(all_views.size() - 1))));
                continue;
            }
            if (lower != type) {
                doc.warnings.push_back(located(doc.path, where + ".uri",
                                               "is a data: URI of \"" + media + "\" but its bytes are " + type + "; set to " + type));
                image["uri"] = "data:" + type + (end == std::string::npos ? std::string() : u.substr(end));
            }
        }
        // A declared mimeType that contradicts the bytes (IMAGE_MIME_TYPE_INVALID): PNG, JPEG and
        // WebP, the types the validator reads. A WebP under a texture's core source is an error
        // whatever is declared (IMAGE_NON_ENABLED_MIME_TYPE), under EXT_texture_webp the repair
        // makes it valid. Not KTX2, which the validator does not read (so no mismatch), while a
        // core source declared KTX2 would be TEXTURE_INVALID_IMAGE_MIME_TYPE.
        const Json* mime = member(image, "mimeType");
        if (!mime || !mime->is_string() || (type != "image/png" && type != "image/jpeg" && type != "image/webp") || *mime == type) continue;
        doc.warnings.push_back(located(doc.path, where + ".mimeType",
                                       "is \"" + mime->get<std::string>() + "\" but the image's bytes are " + type + "; set to " + type));
        image["mimeType"] = type;
    }
    // An image's type as the validator takes it: the declared one, else its bytes' where it reads
    // them (PNG, JPEG, WebP; KTX2 bytes are an unrecognized format to it, a warning).
    auto typeOf = [&](size_t i) {
        const Json* mime = member(json["images"][i], "mimeType");
        if (mime && mime->is_string()) return mime->get<std::string>();
        return sniffed[i] == "image/ktx2" ? std::string() : sniffed[i];
    };
    // A WebP image needs EXT_texture_webp (IMAGE_NON_ENABLED_MIME_TYPE), and a texture's core
    // source must be PNG or JPEG (TEXTURE_INVALID_IMAGE_MIME_TYPE): the output would carry both
    // as read, and which extension was meant is a guess, so refused. Declared or used: a use
    // the declarations lack is added later (repairDocument).
    std::vector<std::string> used;
    usedExtensions(json, 0, &used);
    for (const Json& name : json.value("extensionsUsed", Json::array()))
        if (name.is_string()) used.push_back(name.get<std::string>());
    bool webp = std::find(used.begin(), used.end(), "EXT_texture_webp") != used.end();
    for (size_t i = 0; i < json["images"].size(); ++i)
        if (typeOf(i) == "image/webp" && !webp)
            fail(ErrorKind::Input, doc.path, item("images", int64_t(i)),
                 "is a WebP image, which glTF allows only with EXT_texture_webp, and the file does not use that extension");
    const Json* textures = member(json, "textures");
    if (!textures || !textures->is_array()) return;
    for (size_t t = 0; t < textures->size(); ++t) {
        const Json* source = (*textures)[t].is_object() ? member((*textures)[t], "source") : nullptr;
        if (!source || !source->is_number_unsigned() || source->get<uint64_t>() >= json["images"].size()) continue;
        std::string type = typeOf(size_t(source->get<uint64_t>()));
        if (!type.empty() && type != "image/png" && type != "image/jpeg")
            fail(ErrorKind::Input, doc.path, item("textures", int64_t(t)) + ".source",
                 item("images", source->get<int64_t>()) + " is " + type +
                     ", but a texture's core source must be PNG or JPEG (an extension's source holds other types)");
    }
}

void repairDocument(Document& doc) {
    Json& json = doc.json;
    auto repaired = [&](const std::string& where, const std::string& what) { doc.warnings.push_back(located(doc.path, where, what)); };
    // Names listed twice (DUPLICATE_ELEMENTS), required but not used, used but not declared
    // (UNDECLARED_EXTENSION): the lists say what the document uses, which is known.
    std::vector<std::string> used;
    usedExtensions(json, 0, &used);
    for (const char* list : {"extensionsRequired", "extensionsUsed"}) {
        Json* names = json.contains(list) ? &json[list] : nullptr;
        if (!names || !names->is_array()) continue;
        if (std::string(list) == "extensionsUsed")
            for (const Json& name : json.value("extensionsRequired", Json::array()))
                if (name.is_string()) used.push_back(name.get<std::string>());
        Json unique = Json::array();
        std::set<std::string> seen;
        bool duplicates = false;
        for (const Json& name : *names) {
            if (name.is_string() && !seen.insert(name.get<std::string>()).second) duplicates = true;
            else unique.push_back(name);
        }
        if (duplicates) repaired(list, "lists a name twice; listed once");
        *names = std::move(unique);
    }
    std::set<std::string> declared;
    if (json.contains("extensionsUsed") && json["extensionsUsed"].is_array())
        for (const Json& name : json["extensionsUsed"])
            if (name.is_string()) declared.insert(name.get<std::string>());
    if (!json.contains("extensionsUsed") || json["extensionsUsed"].is_array())
        for (const std::string& name : used)
            if (declared.insert(name).second) {
                arrayMember(json, "extensionsUsed").push_back(name);
                if (name == "KHR_mesh_quantization") doc.undeclared_quantization = true;
                repaired("extensionsUsed", "lacks " + name + ", which the document uses; added");
            }
    // A scene's nodes: each listed once (DUPLICATE_ELEMENTS), no empty list (EMPTY_ENTITY).
    if (json.contains("scenes") && json["scenes"].is_array())
        for (size_t s = 0; s < json["scenes"].size(); ++s) {
            Json& scene = json["scenes"][s];
            if (!scene.is_object() || !scene.contains("nodes") || !scene["nodes"].is_array()) continue;
            Json unique = Json::array();
            for (const Json& n : scene["nodes"])
                if (std::find(unique.begin(), unique.end(), n) == unique.end()) unique.push_back(n);
            if (unique.size() != scene["nodes"].size()) repaired(item("scenes", int64_t(s)) + ".nodes", "lists a node twice; listed once");
            scene["nodes"] = std::move(unique);
            if (scene["nodes"].empty()) scene.erase("nodes");
        }
    rootSceneNodes(doc, repaired);
    // byteStride 0 (glTF 1.0's "tightly packed") says what no byteStride says.
    if (json.contains("bufferViews") && json["bufferViews"].is_array())
        for (size_t v = 0; v < json["bufferViews"].size(); ++v) {
            Json& view = json["bufferViews"][v];
            if (view.is_object() && view.contains("byteStride") && view["byteStride"] == 0) {
                view.erase("byteStride");
                repaired(item("bufferViews", int64_t(v)), "byteStride 0 dropped (tightly packed)");
            }
        }
    splitSharedUses(doc, repaired);
    // Empty arrays the schema gives at least one item (EMPTY_ENTITY) say nothing: dropped.
    for (const char* key : {"children", "weights"})
        if (json.contains("nodes") && json["nodes"].is_array())
            for (Json& node : json["nodes"])
                if (node.is_object() && node.contains(key) && node[key].is_array() && node[key].empty()) node.erase(key);
    if (json.contains("meshes") && json["meshes"].is_array())
        for (Json& mesh : json["meshes"])
            if (mesh.is_object() && mesh.contains("weights") && mesh["weights"].is_array() && mesh["weights"].empty()) mesh.erase("weights");
    for (const char* list : {"accessors", "animations", "buffers", "bufferViews", "cameras", "images", "materials", "meshes", "nodes",
                             "samplers", "scenes", "skins", "textures", "extensionsUsed", "extensionsRequired"})
        if (json.contains(list) && json[list].is_array() && json[list].empty()) json.erase(list);
}

void validateDocument(const Document& doc, bool references_only) { Validator(doc, references_only).run(); }

}  // namespace gltflod
