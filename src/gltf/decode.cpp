// Decoding compressed input: every EXT/KHR_meshopt_compression bufferView and every
// KHR_draco_mesh_compression primitive becomes ordinary data in a new buffer, so the rest of the
// tool sees an uncompressed document (contract in decode.h).
#include "decode.h"

#include "draco_io.h"
#include "meshopt_io.h"

#include <algorithm>
#include <cstring>
#include <initializer_list>

namespace gltflod {
namespace {

// Removes the names of a decoded compression extension from extensionsRequired/extensionsUsed
// (and the lists themselves when they end up empty): the document now reads as uncompressed.
void dropExtensionNames(Json& json, std::initializer_list<const char*> names) {
    for (const char* key : {"extensionsRequired", "extensionsUsed"}) {
        auto list = json.find(key);
        if (list == json.end() || !list->is_array()) continue;
        Json kept = Json::array();
        for (const Json& e : *list)
            if (std::none_of(names.begin(), names.end(), [&](const char* n) { return e == n; })) kept.push_back(e);
        if (kept.empty()) json.erase(key);
        else *list = std::move(kept);
    }
}

}  // namespace

// Decodes every bufferView with EXT_meshopt_compression / KHR_meshopt_compression: the decoded
// bytes go into a new buffer (appended to doc->buffers and the JSON) and the bufferView is pointed
// at them (buffer, byteOffset, byteLength; byteStride kept). The extension is removed from the
// bufferViews and from extensionsUsed/extensionsRequired, so the document reads as uncompressed.
// Fallback buffers were not loaded (doc->buffers[i] is empty): they contribute nothing to the
// merged output buffer; a bufferView still on one fails the range check in readDocument.
void decodeMeshoptViews(Document* doc) {
    Json& json = doc->json;
    auto views = json.find("bufferViews");
    std::vector<uint8_t> bin;
    const int64_t buffer_index = int64_t(doc->buffers.size());
    if (views != json.end() && views->is_array()) {
        for (size_t i = 0; i < views->size(); ++i) {
            Json& v = (*views)[i];
            if (!findMeshoptExtension(v)) continue;
            std::string where = located(doc->path, "", item("bufferViews", int64_t(i)));
            std::vector<uint8_t> out;
            std::string why = decodeMeshoptBufferView(v, doc->buffers, where, out);
            if (!why.empty()) throw Error(ErrorKind::Input, why);
            if (out.empty()) fail(ErrorKind::Input, doc->path, item("bufferViews", int64_t(i)), "meshopt bufferView decodes to no data");
            while (bin.size() % 4) bin.push_back(0);
            size_t offset = bin.size();
            bin.insert(bin.end(), out.begin(), out.end());
            v["buffer"] = buffer_index;
            v["byteOffset"] = offset;
            v["byteLength"] = out.size();
            v["extensions"].erase("EXT_meshopt_compression");
            v["extensions"].erase("KHR_meshopt_compression");
            if (v["extensions"].empty()) v.erase("extensions");
        }
    }
    dropExtensionNames(json, {"EXT_meshopt_compression", "KHR_meshopt_compression"});
    appendBuffer(*doc, std::move(bin));
}

// Decodes every primitive with KHR_draco_mesh_compression into ordinary accessors: the decoded
// data goes into a new buffer (appended to doc->buffers and the JSON), one bufferView per
// stream, and the primitive's own accessors are pointed at it (a copy is made when an accessor
// was already filled by another Draco primitive). The extension is then removed from the
// primitives and from extensionsUsed/extensionsRequired: the document reads as uncompressed.
void decodeDracoPrimitives(Document* doc) {
    Json& json = doc->json;
    auto meshes = json.find("meshes");
    if (meshes == json.end() || !meshes->is_array()) return;
    std::vector<uint8_t> bin;
    const int64_t buffer_index = int64_t(doc->buffers.size());
    const size_t input_views = json.contains("bufferViews") && json["bufferViews"].is_array() ? json["bufferViews"].size() : 0;
    std::vector<bool> filled(json.contains("accessors") && json["accessors"].is_array() ? json["accessors"].size() : 0, false);
    bool any = false;
    // One bufferView per decoded stream, the reader's layout: byteStride only where vertex
    // elements are padded.
    Appender app(json, bin, buffer_index);
    auto addView = [&](const uint8_t* data, size_t count, size_t elem, bool vertex) {
        return app.view(data, elem, count, vertex ? kGltfArrayBuffer : kGltfElementArrayBuffer, Appender::Stride::WhenPadded);
    };
    // Points `slot` (an accessor index on the primitive) at new data, copying the accessor when
    // another Draco primitive already filled it.
    // min/max (when the accessor had them, or for POSITION) are recomputed from the decoded
    // values: the encoder's quantization moves them off the declared original bounds.
    auto setAccessor = [&](Json& slot, int64_t view, size_t count, const Json* model, const uint8_t* data,
                           bool bounds) {
        Json acc = model ? *model : Json::object();
        acc.erase("sparse");
        acc.erase("byteOffset");
        acc["bufferView"] = view;
        acc["count"] = count;
        if (bounds || hasBounds(acc)) {
            AccessorData a;
            a.component_type = int(acc["componentType"].get<int64_t>());
            a.type = acc["type"].get<std::string>();
            a.components = componentCount(a.type);
            a.elem_size = elementSize(a.component_type, a.type);
            a.count = count;
            a.bytes.assign(data, data + count * a.elem_size);
            setBounds(acc, a);
        }
        int64_t index = slot.is_number_integer() ? slot.get<int64_t>() : -1;
        if (index >= 0 && size_t(index) < filled.size() && !filled[size_t(index)]) {
            json["accessors"][size_t(index)] = std::move(acc);
        } else {
            int64_t source = index;
            index = app.add(std::move(acc));
            slot = index;
            if (source >= 0) doc->decoded_copies[index] = source;
        }
        if (size_t(index) >= filled.size()) filled.resize(size_t(index) + 1, false);
        filled[size_t(index)] = true;
    };
    for (size_t m = 0; m < meshes->size(); ++m) {
        Json& mesh = (*meshes)[m];
        if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
        for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
            Json& prim = mesh["primitives"][p];
            if (!prim.is_object() || !prim.contains("extensions") || !prim["extensions"].is_object()) continue;
            auto ext_it = prim["extensions"].find("KHR_draco_mesh_compression");
            if (ext_it == prim["extensions"].end()) continue;
            any = true;
            const std::string object = item("meshes", int64_t(m)) + "." + item("primitives", int64_t(p)) +
                                       ".extensions.KHR_draco_mesh_compression";
            const std::string where = located(doc->path, "", object);  // for intMember
            auto bad = [&](const std::string& why) { fail(ErrorKind::Input, doc->path, object, why); };
            const Json& ext = *ext_it;
            if (!ext.is_object()) bad("not an object");
            if (intMember(prim, "mode", kGltfTriangles, where) != kGltfTriangles) bad("the primitive mode is not TRIANGLES");
            const Json* views = member(json, "bufferViews");
            int64_t bv = intMember(ext, "bufferView", -1, where);
            // Views appended by an earlier primitive's decode point at a buffer that exists only
            // once this function ends, and are not the input's: a payload must be an input view.
            if (!views || !views->is_array() || bv < 0 || size_t(bv) >= input_views)
                bad("bufferView " + std::to_string(bv) + " out of range");
            const Json& view = (*views)[size_t(bv)];
            // readDocument checked that the view lies inside its buffer.
            const uint8_t* data = doc->buffers[size_t(intMember(view, "buffer", 0, where))].data() + intMember(view, "byteOffset", 0, where);
            size_t size = size_t(intMember(view, "byteLength", 0, where));
            const Json* attrs = member(ext, "attributes");
            if (!attrs || !attrs->is_object() || attrs->empty()) bad("attributes missing or empty");
            const Json* prim_attrs = member(prim, "attributes");
            const Json* accessors = member(json, "accessors");
            std::vector<DracoRequest> requests;
            for (auto it = attrs->begin(); it != attrs->end(); ++it) {
                if (!it->is_number_integer()) bad("attributes." + it.key() + " is not an integer");
                const Json* slot = prim_attrs ? member(*prim_attrs, it.key().c_str()) : nullptr;
                if (!slot || !slot->is_number_integer()) bad("attribute " + it.key() + " is not an attribute of the primitive");
                int64_t a = slot->get<int64_t>();
                if (!accessors || !accessors->is_array() || a < 0 || size_t(a) >= accessors->size())
                    bad("attribute " + it.key() + ": accessors[" + std::to_string(a) + "] out of range");
                const Json& acc = (*accessors)[size_t(a)];
                DracoRequest r;
                r.semantic = it.key();
                r.unique_id = int(it->get<int64_t>());
                r.component_type = int(intMember(acc, "componentType", 0, where));
                const Json* type = member(acc, "type");
                r.component_count = type && type->is_string() ? componentCount(type->get<std::string>()) : 0;
                if (!componentSize(r.component_type) || r.component_count < 1 || r.component_count > 4)
                    bad("attribute " + it.key() + ": accessors[" + std::to_string(a) + "] has an invalid componentType or type");
                const Json* norm = member(acc, "normalized");
                r.normalized = norm && norm->is_boolean() && norm->get<bool>();
                requests.push_back(r);
            }
            DracoDecoded decoded;
            try {
                decoded = decodeDracoMesh(data, size, requests);
            } catch (const std::exception& e) {
                bad(e.what());
            }
            if (decoded.point_count == 0 || decoded.indices.empty()) bad("the mesh is empty");
            for (uint32_t i : decoded.indices)
                if (i >= decoded.point_count) bad("index " + std::to_string(i) + " >= point count " + std::to_string(decoded.point_count));
            for (size_t k = 0; k < requests.size(); ++k) {
                const DracoAttribute& a = decoded.attributes[k];
                size_t elem = a.component_count * componentSize(a.component_type);
                if (elem == 0 || a.data.size() != size_t(decoded.point_count) * elem) bad("attribute " + a.semantic + ": decoded size mismatch");
                Json& slot = prim["attributes"][requests[k].semantic];
                const Json model = json["accessors"][size_t(slot.get<int64_t>())];
                if (intMember(model, "count", -1, where) != int64_t(decoded.point_count))
                    bad("attribute " + a.semantic + ": accessor count " + std::to_string(intMember(model, "count", -1, where)) +
                        " but the Draco mesh has " + std::to_string(decoded.point_count) + " points");
                setAccessor(slot, addView(a.data.data(), decoded.point_count, elem, true), decoded.point_count, &model,
                            a.data.data(), a.semantic == "POSITION");
            }
            // Indices, in the accessor's component type when every value fits.
            uint32_t max_index = *std::max_element(decoded.indices.begin(), decoded.indices.end());
            Json model = {{"componentType", kGltfUnsignedInt}, {"type", "SCALAR"}};
            if (prim.contains("indices")) {
                int64_t a = intMember(prim, "indices", -1, where);
                if (!json.contains("accessors") || a < 0 || size_t(a) >= json["accessors"].size())
                    bad("indices: accessors[" + std::to_string(a) + "] out of range");
                model = json["accessors"][size_t(a)];
                int64_t count = intMember(model, "count", -1, where);
                if (count != int64_t(decoded.indices.size()))
                    bad("indices: accessor count " + std::to_string(count) + " but the Draco mesh has " +
                        std::to_string(decoded.indices.size()) + " indices");
            } else {
                prim["indices"] = -1;
            }
            int ct = indexComponentType(max_index, int(intMember(model, "componentType", kGltfUnsignedInt, where)));
            model["componentType"] = ct;
            model["type"] = "SCALAR";
            model.erase("normalized");
            size_t cs = componentSize(ct);
            std::vector<uint8_t> ib = packIndices(decoded.indices, ct);
            setAccessor(prim["indices"], addView(ib.data(), decoded.indices.size(), cs, false), decoded.indices.size(), &model, ib.data(), false);
            prim["extensions"].erase("KHR_draco_mesh_compression");
            if (prim["extensions"].empty()) prim.erase("extensions");
        }
    }
    if (!any && !json.contains("extensionsRequired")) return;
    dropExtensionNames(json, {"KHR_draco_mesh_compression"});
    appendBuffer(*doc, std::move(bin));
}

}  // namespace gltflod
