// Inputs whose data or data layout the Khronos validator rejects, which gltf-lod used to pass
// through to an exit-0 output (issue 22, point 4: the output is valid whenever the exit code is
// 0). Per class, the input is refused (exit 2, the file and the glTF object named, nothing
// written) where a repair would have to change attribute bytes the tool carries over byte for
// byte, or repaired without writing a byte (src/gltf/validate.cpp says why, per class):
//   - attribute formats the spec does not allow for the semantic: refused;
//   - one accessor or bufferView under two uses, or against its target: repaired (a copy per use);
//   - a byteStride on animation or inverse-bind-matrix data: tight strides repaired, others refused;
//   - a joint named twice with non-zero weights, a negative weight: refused;
//   - animation key times, output formats and counts glTF does not allow: refused;
//   - skin joints without a common root, or not in the skinned node's scenes, and inverse bind
//     matrices whose last row is not (0, 0, 0, 1): refused;
//   - an image type (mimeType, a data: URI's media type) that contradicts the bytes, in a
//     bufferView, a data: URI or an external file: repaired, and a data: URI of bytes of no
//     image type moved into a bufferView; an image header cut short or malformed: refused;
//   - rotation keys that are not unit quaternions: refused.
// Every input is checked to show its validator error code, every exit-0 output to validate.
#include "e2e.h"
#include "gltf_model.h"
#include "gltf_oracle.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <vector>

using namespace e2e;

namespace {

// An n x n quad grid in z = 0 (a little relief), one node: POSITION is accessor 0 (view 0),
// NORMAL 1 (view 1), indices 2 (view 2).
Model gridModel(int n = 6) {
    Model m;
    std::vector<float> p, nr;
    std::vector<uint32_t> ind;
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) {
            p.insert(p.end(), {float(x), float(y), 0.1f * float((x * 7 + y * 3) % 5)});
            nr.insert(nr.end(), {0, 0, 1});
        }
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            uint32_t a = uint32_t(y * (n + 1) + x), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
            ind.insert(ind.end(), {a, b, d, a, d, c});
        }
    int pos = m.floats(p, "VEC3"), nrm = m.floats(nr, "VEC3");
    m.json["accessors"][size_t(nrm)].erase("min");
    m.json["accessors"][size_t(nrm)].erase("max");
    int i = m.indices(ind);
    Json prim = {{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}, {"indices", i}};
    m.json["meshes"] = Json::array({Json{{"primitives", Json::array({prim})}}});
    m.json["nodes"] = Json::array({Json{{"mesh", 0}, {"name", "grid"}}});
    m.json["scenes"] = Json::array({Json{{"nodes", {0}}}});
    m.json["scene"] = 0;
    return m;
}

// The grid skinned to two joints (nodes 1 and 2) with `sets` JOINTS_n/WEIGHTS_n pairs of these
// per-vertex values (unsigned byte joints, float weights); returns the model.
Model skinnedGrid(const std::vector<std::vector<uint8_t>>& joints, const std::vector<std::vector<float>>& weights) {
    Model m = gridModel();
    for (size_t k = 0; k < joints.size(); ++k) {
        int j = m.accessor(m.view(bytesOf(joints[k]), 34962), 5121, "VEC4", joints[k].size() / 4);
        int w = m.accessor(m.view(bytesOf(weights[k]), 34962), 5126, "VEC4", weights[k].size() / 4);
        m.json["meshes"][0]["primitives"][0]["attributes"]["JOINTS_" + std::to_string(k)] = j;
        m.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_" + std::to_string(k)] = w;
    }
    m.json["nodes"][0]["skin"] = 0;
    m.json["nodes"].push_back({{"name", "bone0"}, {"children", {2}}});
    m.json["nodes"].push_back({{"name", "bone1"}, {"translation", {1, 0, 0}}});
    m.json["scenes"][0]["nodes"] = {0, 1};
    m.json["skins"] = Json::array({Json{{"joints", {1, 2}}}});
    return m;
}

// Per vertex: joint 0 at weight 1 (the other three slots joint 0, weight 0).
void rigidInfluences(size_t n, std::vector<uint8_t>* joints, std::vector<float>* weights) {
    joints->assign(n * 4, 0);
    weights->assign(n * 4, 0.0f);
    for (size_t i = 0; i < n; ++i) (*weights)[i * 4] = 1.0f;
}

// A folder holding one generated input (model.gltf + model.bin); runs gltf-lod on it.
struct Case {
    TempDir tmp;
    std::string input;

    void gltf(Model& m) {
        writeBytes(tmp / "model.gltf", m.text());
        writeBytes(tmp / "model.bin", m.bin);
        input = tmp / "model.gltf";
    }
    Run run(const std::string& args) {
        std::string before_gltf = readBytes(input), before_bin = readBytes(tmp / "model.bin");
        Run r = runCli(quote(input) + " " + args);
        CHECK_MESSAGE(readBytes(input) == before_gltf, "gltf-lod changed its input");
        CHECK(readBytes(tmp / "model.bin") == before_bin);
        return r;
    }
    // Exit 2 naming "model.gltf: " + fragment, nothing written. An exit-0 run's output is
    // validated, so that a failure says what the output carried.
    void refused(const std::string& fragment, const std::string& args = "") {
        std::set<std::string> before = listDir(tmp.path);
        std::string out = tmp / "out.glb";
        Run r = run(args + " -o " + quote(out));
        INFO("gltf-lod " << input << " " << args << "\n" << r.out.substr(0, 3000));
        if (r.code == 0) {
            std::vector<Validation> v = validate(std::vector<std::string>{out});
            if (!v.empty()) MESSAGE("exit 0; the output: " << v[0].text);
            fs::remove(out);
        }
        CHECK(r.code == 2);
        CHECK(r.out.find("model.gltf: " + fragment) != std::string::npos);
        CHECK(r.out.size() < 2000);
        CHECK(listDir(tmp.path) == before);
    }
    // Exit 0, the output validates; returns the run's output text (its warnings).
    std::string succeeds(const std::string& args = "") {
        std::string out = tmp / "out.glb";
        Run r = run(args + " -o " + quote(out));
        INFO("gltf-lod " << input << " " << args << "\n" << r.out.substr(0, 3000));
        REQUIRE(r.code == 0);
        checkValid({out});
        fs::remove(out);
        return r.out;
    }
};

struct DataCase {
    const char* code;      // the validator's error code in the input
    const char* fragment;  // refused: the message after "model.gltf: "; repaired: the warning's
    std::function<void(Model&)> edit;
};

// Runs each case on the grid: refused (repair false) or repaired with its warning, exit 0 and a
// valid output for every option set in `args` (repair true).
void runCases(const std::vector<DataCase>& cases, bool repair, const std::function<Model()>& base = [] { return gridModel(); },
              const std::vector<std::string>& args = {""}) {
    std::vector<std::unique_ptr<Case>> runs;
    for (const DataCase& k : cases) {
        INFO(k.code << ": " << k.fragment);
        runs.push_back(std::make_unique<Case>());
        Model m = base();
        k.edit(m);
        runs.back()->gltf(m);
        if (!repair) {
            runs.back()->refused(k.fragment);
            continue;
        }
        for (const std::string& a : args) {
            std::string out = runs.back()->succeeds(a);
            if (*k.fragment) CHECK_MESSAGE(out.find(std::string("model.gltf: ") + k.fragment) != std::string::npos, out);
        }
    }
    checkInputCodes(runs, cases);
}

// An animation of node 0's translation over n keys (times 0, 1, ...; output implicit zeros),
// its input accessor `input` when given.
void animateTranslation(Model& m, size_t n, int input = -1) {
    if (input < 0) {
        std::vector<float> times(n);
        for (size_t i = 0; i < n; ++i) times[i] = float(i);
        input = m.floats(times, "SCALAR", 0, true);
    }
    int output = m.accessor(-1, 5126, "VEC3", n);
    Json sampler = {{"input", input}, {"output", output}};
    Json channel = {{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}};
    m.json["animations"] = Json::array({Json{{"samplers", Json::array({sampler})}, {"channels", Json::array({channel})}}});
}

// Inverse bind matrices for the skinned grid's two joints, identity (and the inverse of bone1's
// translation), on a view of `target` and `stride` (64: tight; then `stride` - 64 bytes of padding).
int inverseBindMatrices(Model& m, int target, int stride) {
    std::vector<float> bytes;
    for (int j = 0; j < 2; ++j) {
        std::vector<float> mat = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, j ? -1.0f : 0.0f, 0, 0, 1};
        bytes.insert(bytes.end(), mat.begin(), mat.end());
        bytes.resize(bytes.size() + size_t(stride - 64) / 4, 0.0f);
    }
    int a = m.accessor(m.view(bytesOf(bytes), target, stride == 64 ? 0 : stride), 5126, "MAT4", 2);
    m.json["skins"][0]["inverseBindMatrices"] = a;
    return a;
}

// A valid input (the validator reports no error in it): exit 0 and a valid output under each of `args`.
void accepted(Model& m, const std::vector<std::string>& args = {""}) {
    Case c;
    c.gltf(m);
    std::vector<Validation> v = validate(std::vector<std::string>{c.input});
    if (!v.empty()) CHECK_MESSAGE(v[0].errors == 0, v[0].text);
    for (const std::string& a : args) c.succeeds(a);
}

Model skinnedRigid() {
    std::vector<uint8_t> j;
    std::vector<float> w;
    rigidInfluences(gridModel().vertices(), &j, &w);
    return skinnedGrid({j}, {w});
}

}  // namespace

// ---- 1. MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT: refused ----
// The tool carries attribute bytes over as they are; another format would be a guess at what the
// values mean, so a format the spec does not allow for the semantic is refused (validate.cpp,
// attributeFormat).

TEST_CASE("bad data: attribute formats glTF does not allow for their semantic are refused") {
    auto attribute = [](const char* semantic, int component_type, const char* type, bool normalized, bool morph = false) {
        return [=](Model& m) {
            size_t n = m.vertices(), size = component_type == 5126 ? 4 : component_type <= 5121 ? 1 : 2;
            size_t stride = (componentCount(type) * size + 3) / 4 * 4;
            int a = m.accessor(m.view(std::string(n * stride, '\0'), 34962, int(stride)), component_type, type, n, normalized);
            if (morph) m.json["meshes"][0]["primitives"][0]["targets"] = Json::array({Json{{semantic, a}}});
            else m.json["meshes"][0]["primitives"][0]["attributes"][semantic] = a;
        };
    };
    const char* kCode = "MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_INVALID_FORMAT";
    std::vector<DataCase> cases = {
        {kCode, "meshes[0].primitives[0].attributes.TEXCOORD_0: accessors[3]: VEC3 FLOAT is not a format glTF allows for TEXCOORD",
         attribute("TEXCOORD_0", 5126, "VEC3", false)},
        {kCode, "meshes[0].primitives[0].attributes.TEXCOORD_0: accessors[3]: VEC2 UNSIGNED_BYTE is not a format glTF allows for TEXCOORD "
                "without KHR_mesh_quantization, which the file does not use",
         attribute("TEXCOORD_0", 5121, "VEC2", false)},
        {kCode, "meshes[0].primitives[0].attributes.COLOR_0: accessors[3]: VEC4 BYTE normalized is not a format glTF allows for COLOR",
         attribute("COLOR_0", 5120, "VEC4", true)},
        {kCode, "meshes[0].primitives[0].attributes.TANGENT: accessors[3]: VEC3 FLOAT is not a format glTF allows for TANGENT",
         attribute("TANGENT", 5126, "VEC3", false)},
        {kCode, "meshes[0].primitives[0].targets[0].NORMAL: accessors[3]: VEC3 BYTE normalized is not a format glTF allows for a morph target's NORMAL "
                "without KHR_mesh_quantization",
         attribute("NORMAL", 5120, "VEC3", true, true)},
        {kCode, "meshes[0].primitives[0].attributes.POSITION: accessors[3]: VEC3 SHORT is not a format glTF allows for POSITION without KHR_mesh_quantization",
         [](Model& m) {
             std::vector<int16_t> p;
             for (size_t i = 0; i < m.vertices(); ++i) p.insert(p.end(), {int16_t(i % 7), int16_t(i / 7), 0, 0});
             int a = m.accessor(m.view(bytesOf(p), 34962, 8), 5122, "VEC3", m.vertices());
             m.json["accessors"][size_t(a)]["min"] = {0, 0, 0};
             m.json["accessors"][size_t(a)]["max"] = {6, int(m.vertices() - 1) / 7, 0};
             m.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = a;
         }},
        // skin attributes: joints are unsigned integers, weights floats or normalized
        {kCode, "meshes[0].primitives[0].attributes.JOINTS_0: accessors[3]: VEC4 FLOAT is not a format glTF allows for JOINTS",
         [](Model& m) {
             size_t n = m.vertices();
             std::vector<float> zeros(n * 4, 0.0f), w(n * 4, 0.0f);
             for (size_t i = 0; i < n; ++i) w[i * 4] = 1.0f;
             m.json["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = m.accessor(m.view(bytesOf(zeros), 34962), 5126, "VEC4", n);
             m.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = m.accessor(m.view(bytesOf(w), 34962), 5126, "VEC4", n);
         }},
        {kCode, "meshes[0].primitives[0].attributes.WEIGHTS_0: accessors[4]: VEC4 UNSIGNED_BYTE is not a format glTF allows for WEIGHTS",
         [](Model& m) {
             size_t n = m.vertices();
             std::vector<uint8_t> j(n * 4, 0), w(n * 4, 0);
             for (size_t i = 0; i < n; ++i) w[i * 4] = 255;
             m.json["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = m.accessor(m.view(bytesOf(j), 34962), 5121, "VEC4", n);
             m.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = m.accessor(m.view(bytesOf(w), 34962), 5121, "VEC4", n);
         }},
    };
    runCases(cases, false);
}

TEST_CASE("bad data: the formats KHR_mesh_quantization adds and custom attributes of any format are accepted") {
    Case c;
    Model m = gridModel();
    size_t n = m.vertices();
    std::vector<int16_t> p;
    std::vector<int8_t> nr;
    for (size_t i = 0; i < n; ++i) {
        p.insert(p.end(), {int16_t(i % 7), int16_t(i / 7), int16_t((i * 3) % 5), 0});
        nr.insert(nr.end(), {0, 0, 127, 0});
    }
    int a = m.accessor(m.view(bytesOf(p), 34962, 8), 5122, "VEC3", n);
    m.json["accessors"][size_t(a)]["min"] = {0, 0, 0};
    m.json["accessors"][size_t(a)]["max"] = {6, int(n - 1) / 7, 4};
    Json& attrs = m.json["meshes"][0]["primitives"][0]["attributes"];
    attrs["POSITION"] = a;
    attrs["NORMAL"] = m.accessor(m.view(bytesOf(nr), 34962, 4), 5120, "VEC3", n, true);
    std::vector<uint8_t> custom(n * 4, 7);
    attrs["_TEMPERATURE"] = m.accessor(m.view(bytesOf(custom), 34962, 4), 5121, "VEC3", n);  // any format
    m.json["extensionsUsed"] = {"KHR_mesh_quantization"};
    m.json["extensionsRequired"] = {"KHR_mesh_quantization"};
    c.gltf(m);
    std::vector<Validation> v = validate(std::vector<std::string>{c.input});
    if (!v.empty()) CHECK_MESSAGE(v[0].errors == 0, v[0].text);
    for (const char* args : {"", "--meshopt"}) c.succeeds(args);
}

// ---- 2. ACCESSOR_USAGE_OVERRIDE, BUFFER_VIEW_TARGET_OVERRIDE: repaired ----
// The uses are known from the references, and the repair writes no byte: a JSON copy of the
// accessor per extra use, a second view object over the same bytes per extra use of a view, the
// target set to the one use or dropped (validate.cpp, splitSharedUses). Refusing would refuse
// files every viewer reads.

TEST_CASE("bad data: one accessor or view under two uses, or against its target, gets one per use") {
    std::vector<DataCase> cases = {
        // the index view declared ARRAY_BUFFER
        {"BUFFER_VIEW_TARGET_OVERRIDE", "bufferViews[2]: target 34962 contradicts its use as indices; corrected",
         [](Model& m) { m.json["bufferViews"][2]["target"] = 34962; }},
        // an animation input that is also a vertex attribute (times 0, 1, ... per vertex)
        {"ACCESSOR_USAGE_OVERRIDE", "accessors[3]: is used as a vertex attribute and as an animation input",
         [](Model& m) {
             std::vector<float> times(m.vertices());
             for (size_t i = 0; i < times.size(); ++i) times[i] = float(i);
             int t = m.floats(times, "SCALAR", 34962, true);
             m.json["meshes"][0]["primitives"][0]["attributes"]["_TIME"] = t;
             animateTranslation(m, times.size(), t);
         }},
        // animation data on a view declared ARRAY_BUFFER
        {"BUFFER_VIEW_TARGET_OVERRIDE", "bufferViews[3]: target 34962 contradicts its use as sparse or animation data; dropped",
         [](Model& m) {
             animateTranslation(m, 4);
             m.json["bufferViews"][3]["target"] = 34962;
         }},
        // an animation output reading the NORMAL view (the same bytes as vertex data)
        {"BUFFER_VIEW_TARGET_OVERRIDE", "bufferViews[1]: is used as a vertex attribute and as sparse or animation data; the second use gets bufferViews[",
         [](Model& m) {
             animateTranslation(m, m.vertices());
             m.json["accessors"].back()["bufferView"] = 1;
         }},
    };
    runCases(cases, true, [] { return gridModel(); }, {"", "--share-vertices", "--emit nodes"});
}

TEST_CASE("bad data: inverse bind matrices on a view declared ARRAY_BUFFER lose the target") {
    std::vector<DataCase> cases = {
        {"BUFFER_VIEW_TARGET_OVERRIDE", "bufferViews[5]: target 34962 contradicts its use as inverse bind matrices; dropped",
         [](Model& m) { inverseBindMatrices(m, 34962, 64); }},
    };
    runCases(cases, true, skinnedRigid, {"", "--quantize"});
}

// One accessor as indices and as a vertex attribute (the case test_bad_input.cpp runs with
// compression): each use gets its own accessor and view now without compression too. Index data
// is tightly packed, so the attribute use of 16-bit values stays unaligned
// (MESH_PRIMITIVE_ACCESSOR_UNALIGNED, in the input as in the output: an unaligned attribute is
// passed through as in any input); that is the only validator error the output may have.
TEST_CASE("bad data: one accessor as indices and as a vertex attribute gets one accessor and one view per use") {
    for (int variant = 0; variant < 2; ++variant) {
        Case c;
        Model m = gridModel();
        size_t n = m.vertices();
        std::vector<uint16_t> ids(n);
        for (size_t i = 0; i < n; ++i) ids[i] = uint16_t(i);
        int a = m.accessor(m.view(bytesOf(ids)), 5123, "SCALAR", n);  // a view without target: both uses
        m.json["meshes"][0]["primitives"][0]["attributes"]["_ID"] = a;
        if (variant == 0) {  // in one primitive (points: every vertex once)
            m.json["meshes"][0]["primitives"][0]["indices"] = a;
            m.json["meshes"][0]["primitives"][0]["mode"] = 0;
        } else {  // in two
            Json points = {{"attributes", {{"POSITION", 0}, {"_ID", a}}}, {"indices", a}, {"mode", 0}};
            m.json["meshes"][0]["primitives"].push_back(points);
        }
        c.gltf(m);
        std::vector<std::string> files = {c.input};
        for (const char* args : {"", "--share-vertices", "--draco", "--meshopt", "--quantize"}) {
            std::string out = c.tmp / (std::string("out") + std::to_string(files.size()) + ".gltf");
            Run r = c.run(std::string(args) + " -o " + quote(out));
            INFO(args << ": " << r.out);
            REQUIRE(r.code == 0);
            if (!*args) CHECK(r.out.find("model.gltf: accessors[3]: is used as a vertex attribute and as indices; the second use gets a copy of it (accessors[4])") != std::string::npos);
            files.push_back(out);
        }
        std::vector<Validation> v = validate(files);
        if (v.empty()) continue;
        CHECK_MESSAGE(v[0].codes.count("ACCESSOR_USAGE_OVERRIDE"), v[0].text);
        CHECK_MESSAGE(v[0].codes.count("BUFFER_VIEW_TARGET_OVERRIDE"), v[0].text);
        for (size_t i = 1; i < v.size(); ++i)
            for (const std::string& code : v[i].codes) CHECK_MESSAGE(code == "MESH_PRIMITIVE_ACCESSOR_UNALIGNED", files[i] << ": " << v[i].text);
    }
}

// ---- 3. ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE, SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE ----
// A byteStride equal to the element size says what none says: dropped (the Fox sample; now also
// where the view holds vertex data, which gets a view of its own). A larger one interleaves other
// bytes: refused (validate.cpp, tightlyPacked).

TEST_CASE("bad data: animation and inverse-bind-matrix data with a byteStride") {
    runCases({{"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE",
               "animations[0].samplers[0].input: accessors[3]: bufferViews[3] has byteStride 8 for elements of 4 bytes; "
               "animation sampler data must be tightly packed",
               [](Model& m) {
                   std::vector<float> keys = {0, 5, 1, 5, 2, 5};  // times interleaved with other values
                   int t = m.accessor(m.view(bytesOf(keys), 0, 8), 5126, "SCALAR", 3);
                   m.json["accessors"][size_t(t)]["min"] = {0};
                   m.json["accessors"][size_t(t)]["max"] = {2};
                   animateTranslation(m, 3, t);
               }},
              {"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE",
               "animations[0].samplers[0].output: accessors[4]: bufferViews[4] has byteStride 16 for elements of 12 bytes; "
               "animation sampler data must be tightly packed",
               [](Model& m) {
                   animateTranslation(m, 3);
                   std::vector<float> moves(12, 0.0f);
                   m.json["accessors"].back()["bufferView"] = m.view(bytesOf(moves), 0, 16);
               }}},
             false);
    runCases({{"SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE",
               "skins[0].inverseBindMatrices: accessors[5]: bufferViews[5] has byteStride 80 for elements of 64 bytes; inverse bind matrices must be tightly packed",
               [](Model& m) { inverseBindMatrices(m, 0, 80); }}},
             false, skinnedRigid);
    // Tight strides: on a view of their own, or on the NORMAL view (stride 12 for VEC3 output).
    runCases({{"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE", "",
               [](Model& m) {
                   animateTranslation(m, 3);
                   std::vector<float> moves(9, 0.0f);
                   m.json["accessors"].back()["bufferView"] = m.view(bytesOf(moves), 0, 12);
               }},
              {"ANIMATION_SAMPLER_ACCESSOR_WITH_BYTESTRIDE", "bufferViews[1]: is used as a vertex attribute and as sparse or animation data",
               [](Model& m) {
                   m.json["bufferViews"][1]["byteStride"] = 12;
                   animateTranslation(m, m.vertices());
                   m.json["accessors"].back()["bufferView"] = 1;
               }}},
             true, [] { return gridModel(); }, {"", "--meshopt"});
    runCases({{"SKIN_IBM_ACCESSOR_WITH_BYTESTRIDE", "", [](Model& m) {
                   int a = inverseBindMatrices(m, 0, 64);
                   m.json["bufferViews"][size_t(m.json["accessors"][size_t(a)]["bufferView"].get<int>())]["byteStride"] = 64;
               }}},
             true, skinnedRigid);
}

// ---- 4. ACCESSOR_JOINTS_INDEX_DUPLICATE, ACCESSOR_WEIGHTS_NEGATIVE: refused ----
// Joints and weights are carried over byte for byte; merging or zeroing an influence would change
// the skinning, so both are refused (validate.cpp, influences), as the Khronos validator tests
// them: joints with a non-zero weight, of a mesh a skinned node shows. No corpus model has either.

TEST_CASE("bad data: a joint named twice with non-zero weights, or a negative weight, is refused") {
    auto skinned = [](size_t sets, const std::function<void(std::vector<std::vector<uint8_t>>&, std::vector<std::vector<float>>&)>& edit) {
        return [=](Model& m) {
            size_t n = m.vertices();
            std::vector<std::vector<uint8_t>> joints(sets);
            std::vector<std::vector<float>> weights(sets);
            for (size_t k = 0; k < sets; ++k) rigidInfluences(n, &joints[k], &weights[k]);
            for (size_t k = 1; k < sets; ++k) std::fill(weights[k].begin(), weights[k].end(), 0.0f);
            edit(joints, weights);
            m = skinnedGrid(joints, weights);
        };
    };
    std::vector<DataCase> cases = {
        {"ACCESSOR_JOINTS_INDEX_DUPLICATE",
         "meshes[0].primitives[0].attributes.JOINTS_0: accessors[3]: element 7 names joint 1 twice with non-zero weights (JOINTS_0 component 0 and JOINTS_0 component 1)",
         skinned(1, [](auto& j, auto& w) {
             j[0][28] = j[0][29] = 1;
             w[0][28] = w[0][29] = 0.5f;
         })},
        {"ACCESSOR_JOINTS_INDEX_DUPLICATE",
         "meshes[0].primitives[0].attributes.JOINTS_1: accessors[5]: element 3 names joint 0 twice with non-zero weights (JOINTS_0 component 0 and JOINTS_1 component 2)",
         skinned(2, [](auto& j, auto& w) {
             j[1][14] = 0;
             w[0][12] = 0.75f;
             w[1][14] = 0.25f;
         })},
        {"ACCESSOR_WEIGHTS_NEGATIVE", "meshes[0].primitives[0].attributes.WEIGHTS_0: accessors[4]: element 9 component 1 is the negative weight -0.25",
         skinned(1, [](auto& j, auto& w) {
             j[0][37] = 1;
             w[0][36] = 1.25f;
             w[0][37] = -0.25f;
         })},
    };
    runCases(cases, false);
}

TEST_CASE("bad data: repeated joints at weight 0, and influences of a mesh no skinned node shows, are accepted") {
    // joint 0 in every slot, weight 1 in the first (exporters pad so): the validator accepts it
    Case c;
    Model m = skinnedRigid();
    c.gltf(m);
    std::vector<Validation> v = validate(std::vector<std::string>{c.input});
    if (!v.empty()) CHECK_MESSAGE(v[0].errors == 0, v[0].text);
    c.succeeds();
    // a duplicate on a mesh without a skinned node: the validator does not test it, nor does gltf-lod
    Case d;
    std::vector<uint8_t> j;
    std::vector<float> w;
    rigidInfluences(gridModel().vertices(), &j, &w);
    j[29] = 0;
    w[28] = w[29] = 0.5f;
    Model u = skinnedGrid({j}, {w});
    u.json["nodes"][0].erase("skin");
    u.json.erase("skins");
    d.gltf(u);
    v = validate(std::vector<std::string>{d.input});
    if (!v.empty()) CHECK_MESSAGE(v[0].errors == 0, v[0].text);
    d.succeeds();
}

// ---- 5. Animation samplers: key times, formats and counts: refused ----
// ANIMATION_SAMPLER_INPUT_ACCESSOR_INVALID_FORMAT, ..._INPUT_ACCESSOR_TOO_FEW_ELEMENTS,
// ACCESSOR_ANIMATION_INPUT_NEGATIVE, ..._NON_INCREASING, ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_FORMAT,
// ..._OUTPUT_ACCESSOR_INVALID_COUNT. The output carries animations as read, so each would be an
// error in an exit-0 output; keys or values that do not fit say the data is not what the file
// declares, and a repair would guess which were meant (validate.cpp, samplerData).

namespace {

// An animation of node 0's `path` with `interpolation` over key times `times` (input accessor 3)
// and `outputs` values of `type` (accessor 4; rotations (0, 0, 0, 1), other values 0).
void animate(Model& m, const std::vector<float>& times, size_t outputs, const char* type = "VEC3", const char* path = "translation",
             const char* interpolation = "LINEAR") {
    int input = m.floats(times, "SCALAR", 0, true);
    size_t n = componentCount(type);
    std::vector<float> values(outputs * n, 0.0f);
    if (n == 4)
        for (size_t i = 0; i < outputs; ++i) values[i * 4 + 3] = 1.0f;
    int output = m.floats(values, type, 0);
    Json sampler = {{"input", input}, {"output", output}, {"interpolation", interpolation}};
    Json channel = {{"sampler", 0}, {"target", {{"node", 0}, {"path", path}}}};
    m.json["animations"] = Json::array({Json{{"samplers", Json::array({sampler})}, {"channels", Json::array({channel})}}});
}

// The grid with two morph targets (POSITION deltas, zero), accessors 3 and 4.
Model morphedGrid() {
    Model m = gridModel();
    std::vector<float> zeros(m.vertices() * 3, 0.0f);
    Json targets = Json::array();
    for (int k = 0; k < 2; ++k) targets.push_back({{"POSITION", m.floats(zeros, "VEC3")}});
    m.json["meshes"][0]["primitives"][0]["targets"] = targets;
    return m;
}

}  // namespace

TEST_CASE("bad data: animation samplers whose key times, formats or counts glTF does not allow are refused") {
    const char* kCount = "ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_COUNT";
    runCases({{kCount,
               "animations[0].samplers[0].output: accessors[4]: has 3 elements where 4 are needed (animations[0].channels[0], translation of "
               "nodes[0]): one value per key of accessors[3] (4 keys)",
               [](Model& m) { animate(m, {0, 1, 2, 3}, 3); }},
              {kCount,
               "animations[0].samplers[0].output: accessors[4]: has 4 elements where 12 are needed (animations[0].channels[0], translation of "
               "nodes[0]): an in-tangent, a value and an out-tangent per key of accessors[3] (4 keys)",
               [](Model& m) { animate(m, {0, 1, 2, 3}, 4, "VEC3", "translation", "CUBICSPLINE"); }},
              {kCount,
               "animations[0].samplers[0].output: accessors[4]: has 6 elements where 3 are needed (animations[0].channels[0], rotation of "
               "nodes[0]): one value per key of accessors[3] (3 keys)",
               [](Model& m) { animate(m, {0, 1, 2}, 6, "VEC4", "rotation", "STEP"); }},
              {"ANIMATION_SAMPLER_INPUT_ACCESSOR_TOO_FEW_ELEMENTS",
               "animations[0].samplers[0].input: accessors[3]: has 1 key; CUBICSPLINE needs at least 2",
               [](Model& m) { animate(m, {0}, 3, "VEC3", "translation", "CUBICSPLINE"); }},
              {"ANIMATION_SAMPLER_INPUT_ACCESSOR_INVALID_FORMAT",
               "animations[0].samplers[0].input: accessors[3]: VEC2 FLOAT is not SCALAR FLOAT, the format of animation key times",
               [](Model& m) {
                   animate(m, {0, 1, 2}, 3);
                   m.json["accessors"][3]["type"] = "VEC2";
                   m.json["accessors"][3]["count"] = 1;
                   m.json["accessors"][3]["min"] = {0, 1};
                   m.json["accessors"][3]["max"] = {0, 1};
                   m.json["accessors"][4]["count"] = 1;
               }},
              {"ANIMATION_SAMPLER_OUTPUT_ACCESSOR_INVALID_FORMAT",
               "animations[0].samplers[0].output: accessors[4]: VEC4 FLOAT is not a format glTF allows for translation keys "
               "(animations[0].channels[0], translation of nodes[0])",
               [](Model& m) { animate(m, {0, 1, 2}, 3, "VEC4"); }},
              {"ACCESSOR_ANIMATION_INPUT_NON_INCREASING",
               "animations[0].samplers[0].input: accessors[3]: element 2 (1) is not after element 1 (2): key times must increase",
               [](Model& m) { animate(m, {0, 2, 1}, 3); }},
              {"ACCESSOR_ANIMATION_INPUT_NEGATIVE", "animations[0].samplers[0].input: accessors[3]: element 0 is the negative key time -1",
               [](Model& m) { animate(m, {-1, 0, 1}, 3); }}},
             false);
    // weights: one value per key and morph target
    runCases({{kCount,
               "animations[0].samplers[0].output: accessors[6]: has 3 elements where 6 are needed (animations[0].channels[0], weights of "
               "nodes[0]): one value per morph target (2) per key of accessors[5] (3 keys)",
               [](Model& m) { animate(m, {0, 1, 2}, 3, "SCALAR", "weights"); }}},
             false, morphedGrid);
}

TEST_CASE("bad data: animation samplers glTF allows are accepted") {
    // CUBICSPLINE rotations (three values per key), STEP weights of two morph targets
    Model rotation = morphedGrid(), weights = morphedGrid();
    animate(rotation, {0, 0.5f, 2}, 9, "VEC4", "rotation", "CUBICSPLINE");
    animate(weights, {0, 1, 2}, 6, "SCALAR", "weights", "STEP");
    for (Model* m : {&rotation, &weights}) accepted(*m, {"", "--quantize", "--emit nodes"});
    // implicit-zero key times: the validator does not read them, nor does gltf-lod (nor does it write them)
    Model zeros = gridModel();
    animateTranslation(zeros, 2);
    zeros.json["accessors"][3].erase("bufferView");
    zeros.json["accessors"][3]["max"] = {0};
    accepted(zeros, {"", "--meshopt"});
}

// ---- 6. SKIN_NO_COMMON_ROOT, SKIN_SKELETON_INVALID, NODE_SKIN_NO_SCENE: refused ----
// The output keeps the node hierarchy and the scenes (a chained mesh's LOD0 node is a child of its
// node), so each would be an error in an exit-0 output; a repair would move nodes, and with them
// their transforms, or show nodes a scene does not (validate.cpp, skinHierarchy). The skinned grid:
// node 0 the mesh, its joints bone0 (node 1) and its child bone1 (node 2), scenes[0] lists 0 and 1.

TEST_CASE("bad data: skins whose joints have no common root, or whose scene lacks them, are refused") {
    runCases({{"SKIN_NO_COMMON_ROOT",
               "skins[0].joints[1]: nodes[2] is in the tree of nodes[2], joints[0] in that of nodes[1]: the joints have no common root",
               [](Model& m) {
                   m.json["nodes"][1].erase("children");
                   m.json["scenes"][0]["nodes"] = {0, 1, 2};
               }},
              {"SKIN_SKELETON_INVALID",
               "skins[0].skeleton: nodes[2] is not a common root of the skin's joints (one of them or an ancestor of them all)",
               [](Model& m) { m.json["skins"][0]["skeleton"] = 2; }},
              {"NODE_SKIN_NO_SCENE", "nodes[0].skin: scenes[0] shows this node but not the joints of skins[0] (under nodes[1])",
               [](Model& m) { m.json["scenes"] = Json::array({Json{{"nodes", {0}}}, Json{{"nodes", {1}}}}); }},
              {"NODE_SKIN_NO_SCENE", "nodes[0].skin: scenes[0] shows this node but not the joints of skins[0] (under nodes[1])",
               [](Model& m) { m.json["scenes"][0]["nodes"] = {0}; }}},
             false, skinnedRigid);
}

TEST_CASE("bad data: skins with a common root in the skinned node's scenes are accepted") {
    std::vector<std::function<void(Model&)>> edits = {
        [](Model& m) { m.json["skins"][0]["skeleton"] = 1; },
        // the skinned node under a joint, in the joints' tree
        [](Model& m) {
            m.json["nodes"][1]["children"] = {2, 0};
            m.json["scenes"][0]["nodes"] = {1};
        },
        // the skinned node in no scene, the joints in one
        [](Model& m) { m.json["scenes"][0]["nodes"] = {1}; },
    };
    for (const auto& edit : edits) {
        Model m = skinnedRigid();
        edit(m);
        accepted(m, {"", "--emit nodes"});
    }
}

// ACCESSOR_INVALID_IBM: an inverse bind matrix whose last row is not (0, 0, 0, 1), compared exactly
// as the validator does; the output carries the matrices as read, so refused (validate.cpp, bindMatrices).
TEST_CASE("bad data: an inverse bind matrix whose last row is not (0, 0, 0, 1) is refused") {
    auto matrixValue = [](size_t element, size_t component, float value) {
        return [=](Model& m) {
            int a = inverseBindMatrices(m, 0, 64);
            size_t offset = m.json["bufferViews"][size_t(m.json["accessors"][size_t(a)]["bufferView"].get<int>())]["byteOffset"].get<size_t>();
            std::memcpy(&m.bin[offset + (element * 16 + component) * 4], &value, 4);
        };
    };
    runCases({{"ACCESSOR_INVALID_IBM",
               "skins[0].inverseBindMatrices: accessors[5]: element 1 component 15 is 2, not the 1 of a matrix's last row (0, 0, 0, 1)",
               matrixValue(1, 15, 2.0f)},
              {"ACCESSOR_INVALID_IBM",
               "skins[0].inverseBindMatrices: accessors[5]: element 0 component 3 is 0.5, not the 0 of a matrix's last row (0, 0, 0, 1)",
               matrixValue(0, 3, 0.5f)}},
             false, skinnedRigid);
}

// ---- IMAGE_MIME_TYPE_INVALID: repaired ----
// An image in a bufferView whose mimeType says another type than its bytes gets the type of its
// bytes (PNG, JPEG or WebP, the types the validator reads), with a warning: the JSON alone
// changes. An external image embedded into a .glb takes the type of its bytes too.

namespace {

// A valid 1 x 1 RGBA PNG (correct chunk CRCs), 68 bytes.
const std::string kPng1x1("\x89\x50\x4e\x47\x0d\x0a\x1a\x0a\x00\x00\x00\x0d\x49\x48\x44\x52\x00\x00\x00\x01\x00\x00\x00\x01\x08\x06\x00"
                          "\x00\x00\x1f\x15\xc4\x89\x00\x00\x00\x0b\x49\x44\x41\x54\x78\x9c\x63\x60\x00\x02\x00\x00\x05\x00\x01\x7a"
                          "\x5e\xab\x3f\x00\x00\x00\x00\x49\x45\x4e\x44\xae\x42\x60\x82",
                          68);

// A texture (a core source; the grid has no texture coordinates, so no material reads it) whose
// image is kPng1x1 in a bufferView, declared `mime`.
std::function<void(Model&)> pngDeclaredAs(const char* mime) {
    return [mime](Model& m) {
        int v = m.view(kPng1x1);
        m.json["images"] = Json::array({Json{{"bufferView", v}, {"mimeType", mime}}});
        m.json["textures"] = Json::array({Json{{"source", 0}}});
    };
}

}  // namespace

TEST_CASE("bad data: an image in a bufferView declared with another type than its bytes gets its bytes' type") {
    runCases({{"IMAGE_MIME_TYPE_INVALID", "images[0].mimeType: is \"image/jpeg\" but the image's bytes are image/png; set to image/png",
               pngDeclaredAs("image/jpeg")}},
             true, [] { return gridModel(); }, {"", "--draco"});
    // Declared right: no warning, and the output is valid as well.
    Model m = gridModel();
    pngDeclaredAs("image/png")(m);
    Case c;
    c.gltf(m);
    std::string out = c.succeeds();
    CHECK(out.find("mimeType") == std::string::npos);
}

// ---- Image bytes under a uri, and image headers (IMAGE_MIME_TYPE_INVALID, INVALID_URI,
// IMAGE_UNEXPECTED_EOS, IMAGE_DATA_INVALID) ----
// An external file or a data: URI whose declared type contradicts its bytes gets the bytes' type,
// with a warning, as a bufferView's image does: the mimeType (PNG or JPEG), a data: URI's media
// type (whatever the bytes are; the validator wants them equal). The file is copied or kept as it
// is, so a .gltf output carries its declared type. An image whose header the validator finds cut
// short or malformed is refused (validate.cpp, repairImageTypes): the output carries the bytes as
// read, and the missing ones cannot be made up. KTX2 the validator does not read, nor a PNG past
// its first IDAT chunk: those are accepted as they are.

namespace {

// A JPEG as far as the validator reads one: SOI, a 1 x 1 one-component frame header (SOF0), EOI.
const std::string kJpeg("\xFF\xD8\xFF\xC0\x00\x0B\x08\x00\x01\x00\x01\x01\x01\x11\x00\xFF\xD9", 17);
// A WebP header (VP8L, 1 x 1), 25 bytes: what the validator reads of one.
const std::string kWebp = "RIFF" + le32s(17) + "WEBPVP8L" + le32s(5) + std::string("\x2F\x00\x00\x00\x10", 5);
// A KTX2 file's signature and 8 zero bytes: the validator reads no further.
const std::string kKtx2 = std::string("\xABKTX 20\xBB\r\n\x1A\n", 12) + std::string(8, '\0');

std::string base64(const std::string& bytes) {
    static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        size_t n = std::min<size_t>(3, bytes.size() - i);
        uint32_t v = 0;
        for (size_t k = 0; k < 3; ++k) v = v << 8 | (k < n ? uint8_t(bytes[i + k]) : 0u);
        for (size_t k = 0; k < 4; ++k) out += k <= n ? digits[(v >> (18 - 6 * k)) & 63] : '=';
    }
    return out;
}

// Every byte as %XX: a data: URI without ";base64" (RFC 2397).
std::string percentEncoded(const std::string& bytes) {
    static const char* hex = "0123456789ABCDEF";
    std::string out;
    for (unsigned char c : bytes) out += std::string("%") + hex[c >> 4] + hex[c & 15];
    return out;
}

// images[0] is `bytes` in a bufferView declared `mime`, or (uri_media set) in a data: URI of that
// media type, its mimeType `mime` unless "". `texture`: a texture's core source names it.
std::function<void(Model&)> image(const std::string& bytes, const char* mime, const char* uri_media = nullptr, bool texture = false) {
    return [=](Model& m) {
        Json im = Json::object();
        if (uri_media) im["uri"] = std::string("data:") + uri_media + ";base64," + base64(bytes);
        else im["bufferView"] = m.view(bytes);
        if (*mime) im["mimeType"] = mime;
        m.json["images"] = Json::array({im});
        if (texture) m.json["textures"] = Json::array({Json{{"source", 0}}});
    };
}

// Each case's edit of the grid runs to exit 0, printing its warning (`fragment`, when not ""); then
// one validator run over every input and output (the validator's start-up is most of a case's
// time): each input shows its code (none at all when the code is ""), each output no error.
void repairedAll(const std::vector<DataCase>& cases) {
    std::vector<std::unique_ptr<Case>> runs;
    std::vector<std::string> files;
    std::vector<const DataCase*> ran;  // the cases that ran to exit 0, an input and an output each in files
    for (const DataCase& k : cases) {
        runs.push_back(std::make_unique<Case>());
        Model m = gridModel();
        k.edit(m);
        runs.back()->gltf(m);
        Run r = runs.back()->run("-o " + quote(runs.back()->tmp / "out.glb"));
        INFO(std::string(k.fragment) << "\n" << r.out.substr(0, 3000));
        CHECK(r.code == 0);
        if (r.code != 0) continue;
        if (*k.fragment) CHECK(r.out.find(std::string("model.gltf: ") + k.fragment) != std::string::npos);
        ran.push_back(&k);
        files.push_back(runs.back()->input);
        files.push_back(runs.back()->tmp / "out.glb");
    }
    std::vector<Validation> v = validate(files);
    for (size_t i = 0; i < v.size(); i += 2) {
        const DataCase& k = *ran[i / 2];
        INFO(std::string(k.fragment) << " (" << std::string(k.code) << ")");
        if (*k.code) CHECK_MESSAGE(v[i].codes.count(k.code), v[i].text);
        else CHECK_MESSAGE(v[i].errors == 0, v[i].text);
        CHECK_MESSAGE(v[i + 1].errors == 0, v[i + 1].text);
    }
}

}  // namespace

TEST_CASE("bad data: an image whose data: URI media type or mimeType differs from its bytes gets its bytes' type") {
    repairedAll({{"INVALID_URI", "images[0].uri: is a data: URI of \"image/png\" but its bytes are image/jpeg; set to image/jpeg",
                  image(kJpeg, "", "image/png", true)},
                 {"INVALID_URI", "images[0].uri: is a data: URI of \"application/octet-stream\" but its bytes are image/png; set to image/png",
                  image(kPng1x1, "image/png", "application/octet-stream", true)},
                 {"IMAGE_MIME_TYPE_INVALID", "images[0].mimeType: is \"image/png\" but the image's bytes are image/jpeg; set to image/jpeg",
                  image(kJpeg, "image/png", "image/jpeg", true)},
                 // percent-encoded, not base64: the same bytes read the same way
                 {"INVALID_URI", "images[0].uri: is a data: URI of \"image/png\" but its bytes are image/jpeg; set to image/jpeg",
                  [](Model& m) {
                      m.json["images"] = Json::array({Json{{"uri", "data:image/png," + percentEncoded(kJpeg)}}});
                      m.json["textures"] = Json::array({Json{{"source", 0}}});
                  }},
                 // a WebP (of an EXT_texture_webp texture): the media type follows the bytes whatever they are
                 {"INVALID_URI", "images[0].uri: is a data: URI of \"image/png\" but its bytes are image/webp; set to image/webp",
                  [](Model& m) {
                      image(kWebp, "", "image/png")(m);
                      m.json["textures"] = Json::array({Json{{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}}});
                      m.json["extensionsUsed"] = {"EXT_texture_webp"};
                  }},
                 // a WebP in a bufferView, declared PNG (of an EXT_texture_webp texture): the mimeType too
                 {"IMAGE_MIME_TYPE_INVALID", "images[0].mimeType: is \"image/png\" but the image's bytes are image/webp; set to image/webp",
                  [](Model& m) {
                      image(kWebp, "image/png")(m);
                      m.json["textures"] = Json::array({Json{{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}}});
                      m.json["extensionsUsed"] = {"EXT_texture_webp"};
                  }},
                 // Bytes of no type the validator knows are an invalid data: URI whatever it says, an
                 // unrecognized image (a warning) in a bufferView: moved into one, where the media
                 // type names an image type, else refused (below).
                 {"INVALID_URI",
                  "images[0].uri: the data: URI's 20 bytes are no image the validator knows (PNG, JPEG, WebP or KTX2), as a data: URI's "
                  "must be; moved into bufferViews[3]",
                  image(std::string(20, 'x'), "", "image/png", true)}});
    runCases({{"INVALID_URI",
               "images[0].uri: the data: URI's 20 bytes are no image the validator knows (PNG, JPEG, WebP or KTX2), nor does its media "
               "type \"application/octet-stream\" name one",
               image(std::string(20, 'x'), "", "application/octet-stream")}},
             false);
}

TEST_CASE("bad data: an image whose header the validator finds cut short or malformed is refused") {
    std::string ihdr12 = kPng1x1, four_components = kJpeg, vp8q = kWebp;
    ihdr12[11] = 12;
    four_components[11] = 4;  // the frame header's component count
    vp8q[15] = 'Q';
    vp8q += std::string(5, '\0');  // the 30 bytes the validator reads of a chunk other than VP8L
    const char* kEos = "IMAGE_UNEXPECTED_EOS";
    runCases({{kEos, "images[0]: the PNG in bufferViews[3] (33 bytes) is cut short: it ends before its first IDAT chunk",
               image(kPng1x1.substr(0, 33), "image/png")},
              {kEos, "images[0]: the PNG in its data: URI (33 bytes) is cut short: it ends before its first IDAT chunk",
               image(kPng1x1.substr(0, 33), "", "image/png", true)},
              {kEos, "images[0]: the JPEG in bufferViews[3] (14 bytes) is cut short: it ends within its frame header (SOF segment)",
               image(kJpeg.substr(0, 14), "image/jpeg")},
              {kEos, "images[0]: the WebP in its data: URI (20 bytes) is cut short: it ends within its header (30 bytes, 25 for VP8L)",
               image(kWebp.substr(0, 20), "", "image/webp")},
              {"IMAGE_DATA_INVALID", "images[0]: the PNG in bufferViews[3] (68 bytes) is not a valid PNG: its IHDR chunk is 12 bytes long, not 13",
               image(ihdr12, "image/png")},
              {"IMAGE_DATA_INVALID", "images[0]: the JPEG in bufferViews[3] (17 bytes) is not a valid JPEG: its frame has 4 color components, not 1 or 3",
               image(four_components, "image/jpeg")},
              {"IMAGE_DATA_INVALID", "images[0]: the WebP in bufferViews[3] (30 bytes) is not a valid WebP: its first chunk is \"VP8Q\", not VP8, VP8L or VP8X",
               image(vp8q, "image/webp")}},
             false);
}

TEST_CASE("bad data: a WebP image without EXT_texture_webp, or a texture's core source neither PNG nor JPEG, is refused") {
    // glTF allows WebP only with EXT_texture_webp, and a texture's core source only PNG or JPEG
    // (other types go in an extension's source); the output would repeat either.
    runCases({{"IMAGE_NON_ENABLED_MIME_TYPE",
               "images[0]: is a WebP image, which glTF allows only with EXT_texture_webp, and the file does not use that extension",
               image(kWebp, "image/webp")},
              {"TEXTURE_INVALID_IMAGE_MIME_TYPE",
               "textures[0].source: images[0] is image/webp, but a texture's core source must be PNG or JPEG",
               [](Model& m) {
                   image(kWebp, "image/webp", nullptr, true)(m);
                   m.json["extensionsUsed"] = {"EXT_texture_webp"};
               }},
              {"TEXTURE_INVALID_IMAGE_MIME_TYPE", "textures[0].source: images[0] is image/ktx2, but a texture's core source must be PNG or JPEG",
               image(kKtx2, "image/ktx2", nullptr, true)}},
             false);
    // Under the extension's source, with the extension used, a WebP is valid, and so is the output.
    repairedAll({{"", "", [](Model& m) {
                      image(kWebp, "image/webp")(m);
                      m.json["textures"] = Json::array({Json{{"extensions", {{"EXT_texture_webp", {{"source", 0}}}}}}});
                      m.json["extensionsUsed"] = {"EXT_texture_webp"};
                  }}});
    // A KTX2 file under a core source with no mimeType is an unrecognized format to the validator
    // (a warning, as in the corpus' AnisotropyBarnLamp), not a KTX2 source: accepted.
    Model m = gridModel();
    m.json["images"] = Json::array({Json{{"uri", "tex.ktx2"}}});
    m.json["textures"] = Json::array({Json{{"source", 0}}});
    Case c;
    c.gltf(m);
    writeBytes(c.tmp / "tex.ktx2", kKtx2);
    c.succeeds();
}

TEST_CASE("bad data: image bytes the validator does not read past are accepted") {
    // A PNG cut within its IDAT chunk, a KTX2 of its signature only (no error in either: the
    // validator reads up to the first IDAT, and no KTX2), a JPEG of its frame header.
    repairedAll({{"", "", image(kPng1x1.substr(0, 45), "image/png", nullptr, true)},
                 {"", "",
                  [](Model& m) {
                      image(kKtx2, "image/ktx2")(m);
                      m.json["textures"] = Json::array({Json{{"extensions", {{"KHR_texture_basisu", {{"source", 0}}}}}}});
                      m.json["extensionsUsed"] = {"KHR_texture_basisu"};
                  }},
                 {"", "", image(kJpeg, "", "image/jpeg", true)}});
}

TEST_CASE("bad data: an external image file whose mimeType contradicts its bytes gets its bytes' type, a cut-short one is refused") {
    Model m = gridModel();
    m.json["images"] = Json::array({Json{{"uri", "tex.png"}, {"mimeType", "image/jpeg"}}, Json{{"uri", "tex.jpg"}, {"mimeType", "image/png"}}});
    m.json["textures"] = Json::array({Json{{"source", 0}}, Json{{"source", 1}}});
    Case c;
    c.gltf(m);
    writeBytes(c.tmp / "tex.png", kPng1x1);
    writeBytes(c.tmp / "tex.jpg", kJpeg);
    std::vector<std::string> files = {c.input};
    fs::create_directories(c.tmp.path / "sub");
    // A .gltf beside the input (the files kept as they are), in another folder (copied: the
    // .gltf default; kept, the uris rewritten), and a .glb (embedded).
    for (const std::string out : {"out.gltf", "sub/out.gltf", "sub/kept.gltf --images keep", "out.glb"}) {
        std::string file = out.substr(0, out.find(' ')), options = out.size() > file.size() ? out.substr(file.size()) : "";
        Run r = c.run("-o " + quote(c.tmp / file) + options);
        INFO(out << ": " << r.out);
        REQUIRE(r.code == 0);
        CHECK(r.out.find("model.gltf: images[0].mimeType: is \"image/jpeg\" but the image's bytes are image/png; set to image/png") != std::string::npos);
        CHECK(r.out.find("model.gltf: images[1].mimeType: is \"image/png\" but the image's bytes are image/jpeg; set to image/jpeg") != std::string::npos);
        files.push_back(c.tmp / file);
    }
    std::vector<Validation> v = validate(files);  // one validator run
    for (size_t i = 0; i < v.size(); ++i) {
        INFO(files[i] << ": " << v[i].text);
        CHECK((i == 0 ? v[i].codes.count("IMAGE_MIME_TYPE_INVALID") == 1 : v[i].errors == 0));
    }
    CHECK(readBytes(c.tmp / "sub/tex.png") == kPng1x1);
    // Cut after its IHDR chunk: refused, the image and its file named, nothing written.
    writeBytes(c.tmp / "tex.png", kPng1x1.substr(0, 33));
    fs::remove_all(c.tmp.path / "sub");
    fs::remove(c.tmp / "out.gltf");
    fs::remove(c.tmp / "out.bin");
    fs::remove(c.tmp / "out.glb");
    for (const char* args : {"", "--images keep", "--images copy"})
        c.refused("images[0]: the PNG file " + c.tmp / "tex.png" + " (33 bytes) is cut short: it ends before its first IDAT chunk", args);
}

// ---- ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION: refused ----
// Rotation keys are unit quaternions within the validator's tolerance (|length - 1| <= 0.00769),
// normalized integers mapped as it maps them, CUBICSPLINE values checked and tangents not. The
// output carries the keys as read; which length was meant is a guess (validate.cpp, rotationKeys).

namespace {

// The rotation sampler of animate() (output accessor 4) with element `i` set to `q`.
std::function<void(Model&)> rotationKey(size_t keys, const char* interpolation, size_t i, std::vector<float> q) {
    return [=](Model& m) {
        std::vector<float> times;
        for (size_t k = 0; k < keys; ++k) times.push_back(float(k));
        size_t outputs = std::string(interpolation) == "CUBICSPLINE" ? 3 * keys : keys;
        animate(m, times, outputs, "VEC4", "rotation", interpolation);
        size_t offset = m.json["bufferViews"][size_t(m.json["accessors"][4]["bufferView"].get<int>())]["byteOffset"].get<size_t>();
        std::memcpy(&m.bin[offset + i * 16], q.data(), 16);
    };
}

// Rotation keys of normalized `component_type` (5120 byte, 5122 short) with these raw values.
template <typename T>
std::function<void(Model&)> normalizedRotations(int component_type, std::vector<T> values) {
    return [=](Model& m) {
        animate(m, {0, 1}, 2, "VEC4", "rotation");
        m.json["accessors"][4] = {{"bufferView", m.view(bytesOf(values))}, {"componentType", component_type}, {"type", "VEC4"},
                                  {"count", values.size() / 4}, {"normalized", true}};
    };
}

}  // namespace

TEST_CASE("bad data: rotation keys that are not unit quaternions are refused") {
    const char* kCode = "ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION";
    runCases({{kCode, "animations[0].samplers[0].output: accessors[4]: element 1 is not a unit quaternion (length 1.20000005)"
                      " (animations[0].channels[0], rotation of nodes[0])",
               rotationKey(3, "LINEAR", 1, {0, 0, 0, 1.2f})},
              // just past the tolerance
              {kCode, "animations[0].samplers[0].output: accessors[4]: element 2 is not a unit quaternion (length 1.00779998)"
                      " (animations[0].channels[0], rotation of nodes[0])",
               rotationKey(3, "STEP", 2, {0, 0, 0, 1.0078f})},
              {kCode, "animations[0].samplers[0].output: accessors[4]: element 4 (the value of key 1) is not a unit quaternion (length 0)"
                      " (animations[0].channels[0], rotation of nodes[0])",
               rotationKey(2, "CUBICSPLINE", 4, {0, 0, 0, 0})},
              {kCode, "animations[0].samplers[0].output: accessors[4]: element 1 is not a unit quaternion (length 0.488296152)"
                      " (animations[0].channels[0], rotation of nodes[0])",
               normalizedRotations<int16_t>(5122, {0, 0, 0, 32767, 0, 0, 0, 16000})}},
             false);
}

TEST_CASE("bad data: rotation keys of unit length within the validator's tolerance are accepted") {
    repairedAll({{"", "", rotationKey(3, "LINEAR", 1, {0, 0, 0, 1.0076f})},                // within 0.00769
                 {"", "", rotationKey(2, "CUBICSPLINE", 3, {5, 5, 5, 5})},                 // a tangent: any length
                 {"", "", normalizedRotations<int8_t>(5120, {0, 0, 0, 127, 0, 0, -128, 0})}});  // -128 maps to -1
}
