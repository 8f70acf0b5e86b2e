// The glTF layer's vocabulary and trust boundary (src/gltf/document.cpp, validate.cpp) with exact
// expectations: component and element sizes, the index-type rule, the error format, the messages
// of readDocument's validation, and every corpus model read, validated and decoded.
#include "document.h"

#include "e2e.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

using gltflod::Json;

namespace {

// Writes `json` as a .gltf (buffers in data: URIs) and reads it.
gltflod::Document readJson(const Json& json) {
    std::string path = (std::filesystem::temp_directory_path() / "gltflod_test_document.gltf").string();
    {
        std::ofstream out(path);
        out << json.dump();
    }
    struct Remove {
        std::string path;
        ~Remove() { std::remove(path.c_str()); }
    } remove{path};
    return gltflod::readDocument(path);
}

// A valid document: one triangle (POSITION floats 0..8, u8 indices 0 1 2 at byte 36) on a node.
Json triangle() {
    // The buffer: 9 little-endian floats 0..8, then the bytes 0 1 2 and one of padding.
    return Json::parse(R"({
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": 40, "uri": "data:application/octet-stream;base64,AAAAAAAAgD8AAABAAABAQAAAgEAAAKBAAADAQAAA4EAAAABBAAECAA=="}],
        "bufferViews": [{"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 3}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"},
                      {"bufferView": 1, "componentType": 5121, "count": 3, "type": "SCALAR"}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}]
    })");
}

std::string errorOf(const Json& json) {
    try {
        readJson(json);
    } catch (const gltflod::Error& e) {
        CHECK(e.kind == gltflod::ErrorKind::Input);
        std::string text = e.what();
        size_t colon = text.find(".gltf: ");  // drop the temporary file's path
        return colon == std::string::npos ? text : text.substr(colon + 7);
    }
    return "";
}

}  // namespace

TEST_CASE("document: rawComponent reads column-padded matrices and packed elements") {
    gltflod::AccessorData mat2;  // unsigned byte MAT2: columns (1, 2) and (3, 4), each padded to 4 bytes
    mat2.component_type = gltflod::kGltfUnsignedByte;
    mat2.components = 4;
    mat2.elem_size = 8;
    mat2.count = 2;
    mat2.type = "MAT2";
    mat2.bytes = {1, 2, 99, 99, 3, 4, 99, 99, 5, 6, 99, 99, 7, 8, 99, 99};
    CHECK(gltflod::rawComponent(mat2, 0, 0) == 1);
    CHECK(gltflod::rawComponent(mat2, 0, 1) == 2);
    CHECK(gltflod::rawComponent(mat2, 0, 2) == 3);
    CHECK(gltflod::rawComponent(mat2, 0, 3) == 4);
    CHECK(gltflod::rawComponent(mat2, 1, 3) == 8);
    gltflod::AccessorData vec3;  // unsigned short VEC3, packed: 6 bytes per element
    vec3.component_type = gltflod::kGltfUnsignedShort;
    vec3.components = 3;
    vec3.elem_size = 6;
    vec3.count = 2;
    vec3.type = "VEC3";
    vec3.bytes = {1, 0, 2, 0, 3, 0, 4, 1, 5, 1, 6, 1};
    CHECK(gltflod::rawComponent(vec3, 0, 2) == 3);
    CHECK(gltflod::rawComponent(vec3, 1, 0) == 260);
    CHECK(gltflod::rawComponent(vec3, 1, 2) == 262);
    gltflod::AccessorData mat4;  // float MAT4: never padded
    mat4.component_type = gltflod::kGltfFloat;
    mat4.components = 16;
    mat4.elem_size = 64;
    mat4.count = 1;
    mat4.type = "MAT4";
    mat4.bytes.resize(64);
    for (int k = 0; k < 16; ++k) {
        float v = float(k) + 0.5f;
        std::memcpy(&mat4.bytes[size_t(k) * 4], &v, 4);
    }
    CHECK(gltflod::rawComponent(mat4, 0, 13) == 13.5);
}

TEST_CASE("document: component and element sizes") {
    CHECK(gltflod::componentSize(gltflod::kGltfByte) == 1);
    CHECK(gltflod::componentSize(gltflod::kGltfUnsignedShort) == 2);
    CHECK(gltflod::componentSize(gltflod::kGltfFloat) == 4);
    CHECK(gltflod::componentSize(5124) == 0);
    CHECK(gltflod::componentCount("MAT4") == 16);
    CHECK(gltflod::componentCount("VEC5") == 0);
    // Matrix columns of bytes and shorts start on 4-byte boundaries.
    CHECK(gltflod::elementSize(gltflod::kGltfUnsignedByte, "MAT2") == 8);
    CHECK(gltflod::elementSize(gltflod::kGltfByte, "MAT3") == 12);
    CHECK(gltflod::elementSize(gltflod::kGltfShort, "MAT3") == 24);
    CHECK(gltflod::elementSize(gltflod::kGltfShort, "MAT2") == 8);
    CHECK(gltflod::elementSize(gltflod::kGltfFloat, "MAT3") == 36);
    CHECK(gltflod::elementSize(gltflod::kGltfUnsignedByte, "VEC3") == 3);
    CHECK(gltflod::elementSize(gltflod::kGltfFloat, "VEC7") == 0);
}

TEST_CASE("document: the index-type rule") {
    using gltflod::indexComponentType;
    const int u8 = gltflod::kGltfUnsignedByte, u16 = gltflod::kGltfUnsignedShort, u32 = gltflod::kGltfUnsignedInt;
    // Indices gltf-lod writes: at least unsigned short, below the restart value 0xFFFF.
    CHECK(indexComponentType(0) == u16);
    CHECK(indexComponentType(65534) == u16);
    CHECK(indexComponentType(65535) == u32);
    // Decoded input keeps its declared type while the values fit, else widens.
    CHECK(indexComponentType(254, u8) == u8);
    CHECK(indexComponentType(255, u8) == u16);
    CHECK(indexComponentType(70000, u8) == u32);
    CHECK(indexComponentType(10, u32) == u32);
    CHECK(indexComponentType(10, gltflod::kGltfFloat) == u32);  // not an index type: unsigned int
    // New index accessors: unsigned short up to 65535 vertices.
    gltflod::Document doc;
    int64_t small = gltflod::addIndices(doc, {0, 1, 65534}, 65535);
    int64_t big = gltflod::addIndices(doc, {0, 1, 65535}, 65536);
    CHECK(gltflod::componentType(doc, small) == u16);
    CHECK(gltflod::componentType(doc, big) == u32);
    CHECK(gltflod::elements(doc, small).bytes == std::vector<uint8_t>{0, 0, 1, 0, 0xFE, 0xFF});
    CHECK(gltflod::packIndices({1, 258}, u16) == std::vector<uint8_t>{1, 0, 2, 1});
    CHECK(gltflod::packIndices({1, 2}, u8) == std::vector<uint8_t>{1, 2});
}

TEST_CASE("document: one error format, file: object: message") {
    CHECK(gltflod::located("a.glb", "", "cannot read the file") == "a.glb: cannot read the file");
    CHECK(gltflod::located("a.glb", "nodes[1].skin", "is not an integer") == "a.glb: nodes[1].skin: is not an integer");
    CHECK_THROWS_WITH_AS(gltflod::fail(gltflod::ErrorKind::Output, "out.glb", "", "write failed"), "out.glb: write failed",
                         gltflod::Error);
}

TEST_CASE("document: readDocument validates every reference the tool follows") {
    REQUIRE(errorOf(triangle()) == "");
    gltflod::Document doc = readJson(triangle());
    CHECK(doc.input_accessors == 2);
    CHECK(doc.input_views == 2);
    CHECK(gltflod::elements(doc, 1).bytes == std::vector<uint8_t>{0, 1, 2});

    struct Case {
        const char* pointer;  // JSON pointer of what is spoiled
        Json value;
        const char* message;  // what readDocument says after the file name
    };
    const Case cases[] = {
        {"/nodes/0/skin", "zero", "nodes[0].skin: is not an integer"},
        {"/nodes/0/skin", 0, "nodes[0].skin: skins[0] out of range"},
        {"/nodes/0/mesh", 1, "nodes[0].mesh: meshes[1] out of range"},
        {"/nodes/0/children", Json::array({0, 2}), "nodes[0].children[1]: nodes[2] out of range"},
        {"/nodes/0/extensions", Json::parse(R"({"MSFT_lod": {}})"), "nodes[0].extensions.MSFT_lod: ids is missing"},
        {"/nodes/0/extensions", Json::parse(R"({"MSFT_lod": {"ids": [1.5]}})"), "nodes[0].extensions.MSFT_lod.ids[0]: is not an integer"},
        {"/nodes/0/extensions", Json::parse(R"({"EXT_mesh_gpu_instancing": {"attributes": {"TRANSLATION": 9}}})"),
         "nodes[0].extensions.EXT_mesh_gpu_instancing.attributes.TRANSLATION: accessors[9] out of range"},
        {"/skins", Json::parse(R"([{"joints": [0], "inverseBindMatrices": 0}])"),
         "skins[0].inverseBindMatrices: accessors[0] is not float MAT4 per joint"},
        {"/animations", Json::parse(R"([{"samplers": [{"input": 0, "output": 1}], "channels": [{"sampler": 0, "target": {"node": 0}}]}])"),
         "animations[0].channels[0].target: path missing or not a string"},
        {"/meshes/0/primitives/0/mode", 9, "meshes[0].primitives[0]: mode 9 invalid"},
        {"/meshes/0/primitives/0/attributes/NORMAL", "n", "meshes[0].primitives[0].attributes.NORMAL: is not an integer"},
        {"/meshes/0/primitives/0/targets", Json::parse(R"([{"POSITION": 7}])"),
         "meshes[0].primitives[0].targets[0].POSITION: accessors[7] out of range"},
        {"/meshes/0/primitives/0/material", 0, "meshes[0].primitives[0].material: materials[0] out of range"},
        {"/meshes/0/primitives/0/material", "m", "meshes[0].primitives[0].material: is not an integer"},
        {"/materials", Json::parse(R"([7])"), "materials[0]: is not an object"},
        {"/meshes/0/primitives/0/indices", 0, "meshes[0].primitives[0].indices: accessors[0]: is not an unsigned byte, short or int SCALAR"},
        {"/accessors/0/count", 4, "accessors[0]: data runs past the end of bufferViews[0]"},
        {"/accessors/0/normalized", 1, "accessors[0]: normalized is not a boolean"},
        // The byte at offset 7 of view 0 is 0x3F, the high byte of the float 1.
        {"/accessors/0/sparse",
         Json::parse(R"({"count": 1, "indices": {"bufferView": 0, "byteOffset": 7, "componentType": 5121}, "values": {"bufferView": 0}})"),
         "accessors[0].sparse.indices: index 63 >= count 3"},
        {"/accessors/0/sparse", Json::parse(R"({"count": 1, "indices": {"bufferView": 5, "componentType": 5121}, "values": {"bufferView": 0}})"),
         "accessors[0].sparse.indices.bufferView: bufferViews[5] out of range"},
    };
    for (const Case& c : cases) {
        INFO(std::string(c.pointer) << " = " << c.value.dump());
        Json json = triangle();
        json[Json::json_pointer(c.pointer)] = c.value;
        CHECK(errorOf(json) == std::string(c.message));
    }
}

TEST_CASE("document: an index out of range, or attributes of different counts, name the primitive and the accessor") {
    Json json = triangle();
    json["accessors"][0]["count"] = 2;
    CHECK(errorOf(json) == "meshes[0].primitives[0].indices: accessors[1]: index 2 >= vertex count 2");
    json["accessors"].push_back(Json::parse(R"({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"})"));
    json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = 2;
    CHECK(errorOf(json) == "meshes[0].primitives[0].attributes.NORMAL: accessors[2] has 3 elements, the other attributes 2");
}

// Every model of the corpus passes the validation, and compressed ones read as uncompressed.
TEST_CASE("document: every corpus model reads, validates and decodes" * doctest::test_suite("corpus")) {
    std::vector<std::string> models = e2e::corpusModels();
    for (const std::string& model : models) {
        INFO(model);
        gltflod::Document doc = gltflod::readDocument(model);
        for (const char* name : {"KHR_draco_mesh_compression", "EXT_meshopt_compression", "KHR_meshopt_compression"}) {
            for (const char* list : {"extensionsUsed", "extensionsRequired"})
                if (doc.json.contains(list)) CHECK(std::find(doc.json[list].begin(), doc.json[list].end(), name) == doc.json[list].end());
        }
        for (size_t a = 0; a < doc.input_accessors; ++a) CHECK(gltflod::elements(doc, int64_t(a)).count == gltflod::elementCount(doc, int64_t(a)));
    }
}
