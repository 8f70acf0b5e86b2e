// The malformed-input corpus (issue 10): one generated file per defect class, each run through the
// CLI by its own test case, which checks the exact exit code, a fragment of the message (the file
// and the glTF object), that the input is unchanged and that no output (nor a temporary file) is
// left. The corpus is generated here rather than committed under tests/data/bad/, so a file can
// never drift from the test that checks it; every case is small (a few KB) and fast.
// Inputs that are valid glTF however odd (non-indexed lists of any count, 18 vertex streams)
// must give exit 0 and an output without validator errors.
#include "e2e.h"
#include "draco_io.h"
#include "gltf_model.h"
#include "gltf_oracle.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <memory>
#include <set>
#include <string>
#include <csignal>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <vector>

using namespace e2e;

namespace {

struct Grid {
    std::vector<float> positions, normals;
    std::vector<uint32_t> indices;
};

// An n x n quad grid in the z = 0 plane: 2 n^2 triangles, (n+1)^2 vertices.
Grid grid(int n) {
    Grid g;
    for (int y = 0; y <= n; ++y)
        for (int x = 0; x <= n; ++x) {
            g.positions.insert(g.positions.end(), {float(x), float(y), 0.1f * float((x * 7 + y * 3) % 5)});
            g.normals.insert(g.normals.end(), {0, 0, 1});
        }
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            uint32_t a = uint32_t(y * (n + 1) + x), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
            g.indices.insert(g.indices.end(), {a, b, d, a, d, c});
        }
    return g;
}

// One node showing one mesh of the grid: POSITION is accessor 0, NORMAL 1, indices 2.
Model gridModel(int n = 8) {
    Model m;
    Grid g = grid(n);
    int pos = m.floats(g.positions, "VEC3");
    int nrm = m.floats(g.normals, "VEC3");
    int ind = m.indices(g.indices);
    Json prim = {{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}, {"indices", ind}};
    m.json["meshes"] = Json::array({Json{{"primitives", Json::array({prim})}}});
    m.json["nodes"] = Json::array({Json{{"mesh", 0}, {"name", "grid"}}});
    m.json["scenes"] = Json::array({Json{{"nodes", {0}}}});
    m.json["scene"] = 0;
    return m;
}

// The same triangles without indices: every corner its own vertex (6 n^2 vertices).
Model unindexedGridModel(int n, size_t drop_last = 0) {
    Model m;
    Grid g = grid(n);
    std::vector<float> p, nr;
    for (uint32_t i : g.indices) {
        p.insert(p.end(), {g.positions[i * 3], g.positions[i * 3 + 1], g.positions[i * 3 + 2]});
        nr.insert(nr.end(), {0, 0, 1});
    }
    p.resize(p.size() - 3 * drop_last);
    nr.resize(nr.size() - 3 * drop_last);
    int pos = m.floats(p, "VEC3"), nrm = m.floats(nr, "VEC3");
    Json prim = {{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}};
    m.json["meshes"] = Json::array({Json{{"primitives", Json::array({prim})}}});
    m.json["nodes"] = Json::array({Json{{"mesh", 0}, {"name", "grid"}}});
    m.json["scenes"] = Json::array({Json{{"nodes", {0}}}});
    return m;
}

// A folder holding one generated input; runs gltf-lod on it and checks the outcome.
struct BadCase {
    TempDir tmp;
    std::string input;  // path of the main file

    void write(const std::string& name, const std::string& bytes) { writeBytes(tmp / name, bytes); }
    // model.gltf + model.bin
    void gltf(Model& m, const std::string& uri = "model.bin") {
        write("model.gltf", m.text(uri));
        write("model.bin", m.bin);
        input = tmp / "model.gltf";
    }
    void glb(Model& m) {
        write("model.glb", m.glb());
        input = tmp / "model.glb";
    }
    void raw(const std::string& name, const std::string& bytes) {
        write(name, bytes);
        input = tmp / name;
    }

    // Runs gltf-lod; every regular file of the folder (the input's) must be unchanged. Not
    // e2e::runOn: it would read a FIFO the case makes, and block.
    Run run(const std::string& args) {
        std::vector<std::pair<fs::path, std::string>> before;
        for (const auto& e : fs::directory_iterator(tmp.path))
            if (e.is_regular_file() && !e.is_symlink()) before.emplace_back(e.path(), readBytes(e.path()));
        Run r = runCli(quote(input) + " " + args);
        for (const auto& file : before)  // not a structured binding: clang 14 cannot capture those
            CHECK_MESSAGE(readBytes(file.first) == file.second, "gltf-lod changed its input " << file.first);
        return r;
    }

    // The run must exit `code` with `fragment` in its output, leave the input as it was and
    // write nothing (no output, no temporary file).
    Run fails(int code, const std::string& fragment, const std::string& args = "") {
        std::set<std::string> before = listDir(tmp.path);
        std::string out = tmp / "out.glb";
        Run r = run(args + " -o " + quote(out));
        INFO("gltf-lod " << input << " " << args << "\n" << r.out.substr(0, 4000));
        CHECK(r.code == code);
        CHECK(r.out.find(fragment) != std::string::npos);
        CHECK(r.out.find("json.exception") == std::string::npos);
        CHECK(r.out.size() < 2000);  // one clear line, no echo of the input
        CHECK(listDir(tmp.path) == before);
        return r;
    }
    // The run must exit 0 and its output validate.
    void succeeds(const std::string& args = "") {
        std::string out = tmp / "out.glb";
        Run r = run(args + " -q -o " + quote(out));
        INFO("gltf-lod " << input << " " << args << "\n" << r.out.substr(0, 4000));
        REQUIRE(r.code == 0);
        REQUIRE(fs::exists(out));
        checkValid({out});
        fs::remove(out);
    }
};

// The grid packed by gltf-lod --meshopt into c's folder as packed.gltf, now c's input; returns its
// JSON for the case to edit (and write back as packed.gltf).
Json meshoptPackedGrid(BadCase& c) {
    Model m = gridModel();
    c.gltf(m);
    std::string packed = c.tmp / "packed.gltf";
    Run r = c.run("-q --meshopt --levels 1 -o " + quote(packed));
    REQUIRE(r.code == 0);
    c.input = packed;
    return Json::parse(readBytes(packed));
}

}  // namespace

// ---- Crashes: aborts, segfaults, reads out of bounds ----

TEST_CASE("bad input: a non-indexed list whose vertex count is not a multiple of 3 (meshopt assertion)") {
    BadCase c;
    Model m = unindexedGridModel(6, 2);
    c.gltf(m);
    for (const char* args : {"", "--meshopt --quantize", "--draco"}) c.succeeds(args);
}

TEST_CASE("bad input: an unindexed primitive with more streams than meshoptimizer takes (16) merges or stays") {
    // reorderForMeshopt merges corners equal in every byte with meshopt_generateVertexRemapMulti,
    // which asserts on more than 16 streams. 9 morph targets of POSITION and NORMAL give 20
    // streams of 240 bytes a vertex (packed into one stream), 30 give 62 of 744 (no merge: the
    // primitive stays unindexed). Both must succeed; the first must come out indexed.
    for (int targets : {9, 30}) {
        INFO(targets << " targets");
        BadCase c;
        Model m = unindexedGridModel(4);
        size_t n = m.vertices();
        Json list = Json::array();
        for (int t = 0; t < targets; ++t) {
            std::vector<float> d(n * 3, 0.0f);
            for (size_t i = 0; i < n; ++i) d[i * 3 + 2] = 0.01f * float(t + 1);
            list.push_back({{"POSITION", m.floats(d, "VEC3")}, {"NORMAL", m.floats(std::vector<float>(n * 3, 0.0f), "VEC3")}});
        }
        m.json["meshes"][0]["primitives"][0]["targets"] = list;
        c.gltf(m);
        for (const char* args : {"--meshopt", "--meshopt --quantize"}) c.succeeds(args);
        std::string out = c.tmp / "merged.gltf";
        Run r = c.run("-q --meshopt --levels 0 -o " + quote(out));
        REQUIRE(r.code == 0);
        CHECK(Json::parse(readBytes(out))["meshes"][0]["primitives"][0].contains("indices") == (targets == 9));
    }
}

TEST_CASE("bad input: non-indexed strips and fans of any vertex count") {
    for (int mode : {5, 6}) {
        BadCase c;
        Model m = unindexedGridModel(6, 1);
        m.json["meshes"][0]["primitives"][0]["mode"] = mode;
        c.gltf(m);
        c.succeeds();
    }
}

TEST_CASE("bad input: a non-indexed primitive with 8 morph targets of POSITION and NORMAL (18 streams)") {
    BadCase c;
    Model m = unindexedGridModel(6);
    size_t n = m.json["accessors"][0]["count"];
    Json targets = Json::array();
    for (int k = 0; k < 8; ++k) {
        std::vector<float> d(n * 3, 0.0f), dn(n * 3, 0.0f);
        for (size_t i = 0; i < n; ++i) d[i * 3 + 2] = 0.01f * float(k + 1) * float(i % 7);
        targets.push_back({{"POSITION", m.floats(d, "VEC3")}, {"NORMAL", m.floats(dn, "VEC3")}});
    }
    m.json["meshes"][0]["primitives"][0]["targets"] = targets;
    m.json["meshes"][0]["weights"] = std::vector<float>(8, 0.0f);
    c.gltf(m);
    c.succeeds();
}

TEST_CASE("bad input: JSON nested 100000 deep in extras (stack overflow when written)") {
    BadCase c;
    Model m = gridModel();
    std::string text = m.text();
    std::string deep = std::string(100000, '[') + std::string(100000, ']');
    text.insert(text.size() - 1, ",\"extras\":" + deep);
    c.write("model.bin", m.bin);
    c.raw("model.gltf", text);
    c.fails(2, "model.gltf: invalid JSON: nested deeper than");
}

TEST_CASE("bad input: a mesh whose faces overlap everywhere gets no level and a reason, instead of minutes of measuring") {
    // Found by fuzzing: a vertex flung 2e8 away made one face of the skinned cylinder a sliver
    // across everything, and with a third of a scan's vertices flung so, the fold rule and the
    // level-error bound read most faces per distance: minutes for a 1.5 MB file. A sound grid of
    // the same size still gets its levels.
    for (bool flung : {false, true}) {
        INFO((flung ? "flung" : "sound"));
        BadCase c;
        Model m;
        Grid g = grid(128);  // 32,768 triangles: a limit of 8,192 distances a query
        if (flung)
            for (size_t v = 0; v < g.positions.size() / 3; v += 3) g.positions[3 * v + 2] = v % 2 ? 1e8f : -1e8f;
        int pos = m.floats(g.positions, "VEC3");
        int ind = m.indices(g.indices);
        m.json["meshes"] = Json::array({Json{{"primitives", Json::array({Json{{"attributes", {{"POSITION", pos}}}, {"indices", ind}}})}}});
        m.json["nodes"] = Json::array({Json{{"mesh", 0}, {"name", "grid"}}});
        m.json["scenes"] = Json::array({Json{{"nodes", {0}}}});
        m.json["scene"] = 0;
        c.gltf(m);
        std::string out = c.tmp / "out.glb", report = c.tmp / "report.json";
        Run r = c.run("--levels 2 -o " + quote(out) + " --report " + quote(report));
        INFO(r.out);
        REQUIRE(r.code == 0);
        checkValid({out});
        Json j = Json::parse(readBytes(report));
        const Json& mesh = j["meshes"][0];
        if (flung) {
            CHECK(mesh["short_reason"] == "overlap");
            CHECK(mesh["levels"].empty());
            CHECK(r.out.find("model.gltf: meshes[0] \"mesh0\": 0 of 2 levels: no level; not simplified: its faces overlap so much") != std::string::npos);
        } else {
            CHECK(mesh["levels"].size() == 2);
        }
    }
}

TEST_CASE("bad input: a million small objects in extras parse (the depth check was quadratic)") {
    // Before the depth check moved to a SAX pass this took over 100 s (a million) or 7 s (100,000);
    // now about a second. No clock here: the case only has to succeed, and hangs show in ctest's timeout.
    BadCase c;
    Model m = gridModel();
    std::string text = m.text();
    std::string many = "[";
    for (int i = 0; i < 1000000; ++i) many += i ? ",{\"a\":1}" : "{\"a\":1}";
    many += "]";
    text.insert(text.size() - 1, ",\"extras\":" + many);
    c.write("model.bin", m.bin);
    c.raw("model.gltf", text);
    c.succeeds("--levels 1");
}

TEST_CASE("bad input: an object of a million members is refused (ordered_json would build it in quadratic time)") {
    BadCase c;
    Model m = gridModel();
    std::string text = m.text();
    std::string many = "{";
    for (int i = 0; i < 1000000; ++i) many += (i ? ",\"k" : "\"k") + std::to_string(i) + "\":1";
    many += "}";
    text.insert(text.size() - 1, ",\"extras\":" + many);
    c.write("model.bin", m.bin);
    c.raw("model.gltf", text);
    c.fails(2, "model.gltf: invalid JSON: objects with too many members (one has 2317");
}

TEST_CASE("bad input: JSON nested 257 deep is refused, 256 deep is not") {
    for (int depth : {256, 257}) {
        BadCase c;
        Model m = gridModel();
        std::string text = m.text();
        // extras at depth 2 (the document object is 1): its arrays open levels 2 to depth
        text.insert(text.size() - 1, ",\"extras\":" + std::string(size_t(depth - 1), '[') + std::string(size_t(depth - 1), ']'));
        c.write("model.bin", m.bin);
        c.raw("model.gltf", text);
        if (depth > 256) c.fails(2, "model.gltf: invalid JSON: nested deeper than 256 levels");
        else c.succeeds("--levels 1");
    }
}

TEST_CASE("bad input: POSITION near FLT_MAX (Draco crash, null node scale with --quantize)") {
    BadCase c;
    Model m = gridModel();
    Grid g = grid(8);
    for (float& v : g.positions) v = v * 1.7e37f - 4e37f;
    m.json["accessors"][0].erase("min");
    m.bin.replace(0, g.positions.size() * 4, bytesOf(g.positions));
    c.gltf(m);
    for (const char* args : {"", "--draco", "--quantize", "--meshopt"})
        c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.POSITION: accessors[0]: element 0 is outside", args);
}

TEST_CASE("bad input: a non-finite POSITION is an input error naming the accessor") {
    BadCase c;
    Model m = gridModel();
    float nan = NAN;
    memcpy(&m.bin[12 * 5 + 4], &nan, 4);
    c.gltf(m);
    c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.POSITION: accessors[0]: element 5 is not finite");
}

TEST_CASE("bad input: an infinite NORMAL (Draco's encoder ran for a minute; fuzz finding)") {
    BadCase c;
    Model m = gridModel();
    float inf = INFINITY;
    memcpy(&m.bin[81 * 12 + 12 * 3 + 8], &inf, 4);
    c.gltf(m);
    c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.NORMAL: accessors[1]: element 3 is not finite", "--draco");
}

TEST_CASE("bad input: a non-finite morph target POSITION delta") {
    BadCase c;
    Model m = gridModel();
    std::vector<float> d(81 * 3, 0.0f);
    d[7] = INFINITY;
    int t = m.floats(d, "VEC3");
    m.json["accessors"][size_t(t)].erase("min");
    m.json["accessors"][size_t(t)].erase("max");
    m.json["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", t}}};
    c.gltf(m);
    c.fails(2, "model.gltf: meshes[0].primitives[0].targets[0].POSITION: accessors[3]: element 2 is not finite", "--quantize");
}

TEST_CASE("bad input: a Draco bufferView past the end of its buffer") {
    BadCase c;
    Model m = gridModel();
    int v = m.view(std::string(16, 'x'));
    m.json["bufferViews"][size_t(v)]["byteLength"] = 1 << 20;
    m.json["meshes"][0]["primitives"][0]["extensions"] = {
        {"KHR_draco_mesh_compression", {{"bufferView", v}, {"attributes", {{"POSITION", 0}}}}}};
    m.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    c.gltf(m);
    c.fails(2, "model.gltf: bufferViews[3]: byteOffset/byteLength outside buffer 0");
}

namespace {
// The grid's positions as one Draco payload (lossless floats when `lossless`).
gltflod::DracoEncoded dracoGrid(const Grid& g, bool lossless = false) {
    gltflod::DracoAttribute pos;
    pos.semantic = "POSITION";
    if (lossless) pos.quantization_bits = 0;
    pos.data.assign(reinterpret_cast<const uint8_t*>(g.positions.data()),
                    reinterpret_cast<const uint8_t*>(g.positions.data() + g.positions.size()));
    return gltflod::encodeDracoMesh(uint32_t(g.positions.size() / 3), {pos}, g.indices, {});
}
}  // namespace

TEST_CASE("bad input: a Draco bufferView naming a view that an earlier primitive's decode appended (fuzz finding)") {
    // The first primitive decodes into views appended after the input's; the second names the
    // first of those, whose buffer does not exist yet. That read past doc->buffers under ASan.
    BadCase c;
    Model m = gridModel(4);
    gltflod::DracoEncoded e = dracoGrid(grid(4));
    REQUIRE(!e.bytes.empty());
    int payload = m.view(std::string(e.bytes.begin(), e.bytes.end()));
    int appended = int(m.json["bufferViews"].size());  // the first view the decode appends
    Json prim = m.json["meshes"][0]["primitives"][0];
    prim["attributes"].erase("NORMAL");
    Json first = prim, second = prim;
    first["extensions"] = {{"KHR_draco_mesh_compression", {{"bufferView", payload}, {"attributes", {{"POSITION", e.unique_ids[0]}}}}}};
    second["extensions"] = {{"KHR_draco_mesh_compression", {{"bufferView", appended}, {"attributes", {{"POSITION", e.unique_ids[0]}}}}}};
    m.json["meshes"][0]["primitives"] = Json::array({first, second});
    m.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    m.json["accessors"][0]["count"] = e.point_count;
    m.json["accessors"][2]["count"] = 3 * e.face_count;
    c.gltf(m);
    c.fails(2, "model.gltf: meshes[0].primitives[1].extensions.KHR_draco_mesh_compression: bufferView " +
                   std::to_string(appended) + " out of range");
    // The same file with the second primitive on the real payload decodes.
    m.json["meshes"][0]["primitives"][1]["extensions"]["KHR_draco_mesh_compression"]["bufferView"] = payload;
    BadCase ok;
    ok.gltf(m);
    ok.succeeds("");
}

TEST_CASE("bad input: a reference past the input's objects never reaches what the Draco decode appended") {
    // Decoding appends bufferViews (and, for a second primitive sharing an accessor, a copy of
    // it); an input reference one past its own last object would have been read as that.
    Grid g = grid(4);
    gltflod::DracoEncoded e = dracoGrid(g);
    REQUIRE(!e.bytes.empty());
    auto dracoModel = [&](int primitives) {
        Model m = gridModel(4);
        int payload = m.view(std::string(e.bytes.begin(), e.bytes.end()));
        Json prim = m.json["meshes"][0]["primitives"][0];
        prim["attributes"].erase("NORMAL");
        prim["extensions"] = {{"KHR_draco_mesh_compression", {{"bufferView", payload}, {"attributes", {{"POSITION", e.unique_ids[0]}}}}}};
        m.json["meshes"][0]["primitives"] = Json::array();
        for (int p = 0; p < primitives; ++p) m.json["meshes"][0]["primitives"].push_back(prim);
        m.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
        m.json["accessors"][0]["count"] = e.point_count;
        m.json["accessors"][2]["count"] = 3 * e.face_count;
        return m;
    };
    {
        BadCase c;
        Model m = dracoModel(1);
        int views = int(m.json["bufferViews"].size());
        m.accessor(views, 5126, "VEC2", 1);  // the first view the decode appends
        c.gltf(m);
        c.fails(2, "model.gltf: accessors[3].bufferView: bufferViews[" + std::to_string(views) + "] out of range");
    }
    {
        BadCase c;
        Model m = dracoModel(2);  // the second primitive's POSITION becomes accessors[3], a copy
        Json plain = {{"attributes", {{"POSITION", 3}}}};
        m.json["meshes"].push_back({{"primitives", {plain}}});
        c.gltf(m);
        c.fails(2, "model.gltf: meshes[1].primitives[0].attributes.POSITION: accessors[3] out of range");
    }
    {
        // A value refused in the second primitive's decoded POSITION names the input's accessor 0,
        // not the copy (accessors[3]) that the input does not have.
        BadCase c;
        Model m = dracoModel(2);
        Grid huge = g;
        huge.positions[4] = 1e19f;
        gltflod::DracoEncoded h = dracoGrid(huge, true);
        REQUIRE(!h.bytes.empty());
        int payload = m.view(std::string(h.bytes.begin(), h.bytes.end()));
        m.json["meshes"][0]["primitives"][1]["extensions"]["KHR_draco_mesh_compression"] = {
            {"bufferView", payload}, {"attributes", {{"POSITION", h.unique_ids[0]}}}};
        c.gltf(m);
        c.fails(2, "model.gltf: meshes[0].primitives[1].attributes.POSITION: accessors[0]: element ");
    }
}

TEST_CASE("bad input: attribute accessors missing, negative or shorter than POSITION") {
    for (const char* args : {"", "--meshopt", "--quantize", "--meshopt --quantize"}) {
        {
            BadCase c;
            Model m = gridModel();
            m.json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 99;
            c.gltf(m);
            c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.TEXCOORD_0: accessors[99] out of range", args);
        }
        {
            BadCase c;
            Model m = gridModel();
            m.json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = -1;
            c.gltf(m);
            c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.NORMAL: accessors[-1] out of range", args);
        }
        {
            BadCase c;
            Model m = gridModel();
            m.json["accessors"][1]["count"] = 10;
            c.gltf(m);
            c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.POSITION: accessors[0] has 81 elements, the other attributes 10", args);
        }
    }
}

TEST_CASE("bad input: scene and scenes[].nodes out of range (SCENE_NON_ROOT_NODE in the output)") {
    BadCase c;
    Model m = gridModel();
    m.json["scene"] = 1;
    c.gltf(m);
    c.fails(2, "model.gltf: scene: scenes[1] out of range");
    m = gridModel();
    m.json["scenes"][0]["nodes"] = {1};  // the index the first LOD node would take
    c.gltf(m);
    c.fails(2, "model.gltf: scenes[0].nodes[0]: nodes[1] out of range");
    m = gridModel();
    m.json["scenes"][0]["nodes"] = "0";
    c.gltf(m);
    c.fails(2, "model.gltf: scenes[0].nodes: is not an array");
}

TEST_CASE("bad input: extensionsRequired without extensionsUsed gives an output whose required names are all used") {
    BadCase c;
    Model m = gridModel();
    m.json["extensionsRequired"] = {"KHR_texture_transform"};
    c.gltf(m);
    for (const char* args : {"", "--draco", "--meshopt --quantize"}) c.succeeds(args);
    std::string out = c.tmp / "out.gltf";
    Run r = c.run("-q -o " + quote(out));
    REQUIRE(r.code == 0);
    Json j = Json::parse(readBytes(out));
    std::set<std::string> used(j["extensionsUsed"].begin(), j["extensionsUsed"].end());
    CHECK(used == std::set<std::string>{"KHR_texture_transform", "MSFT_lod"});
}

TEST_CASE("bad input: one accessor as indices and as an attribute gets no byteStride on its indices use") {
    BadCase c;
    Model m = unindexedGridModel(4);
    size_t n = m.json["accessors"][0]["count"];
    std::vector<uint16_t> ids(n);
    for (size_t i = 0; i < n; ++i) ids[i] = uint16_t(i);
    int a = m.accessor(m.view(bytesOf(ids)), 5123, "SCALAR", n);  // a view without target: both uses
    m.json["meshes"][0]["primitives"][0]["indices"] = a;
    m.json["meshes"][0]["primitives"][0]["attributes"]["_ID"] = a;
    c.gltf(m);
    // Without compression each use now gets its own accessor and view too (repairDocument's
    // splitSharedUses, tests/test_bad_input_data.cpp), but the 16-bit attribute use stays
    // unaligned there (MESH_PRIMITIVE_ACCESSOR_UNALIGNED, in the input as in the output); the
    // compressed outputs write it padded, so only they are checked for no error at all here.
    for (const char* args : {"--draco", "--meshopt", "--quantize", "--meshopt --quantize"}) c.succeeds(args);
}

TEST_CASE("bad input: --quantize on a COLOR_0 that shares NORMAL's accessor (a valid input)") {
    BadCase c;
    Model m = gridModel();
    m.json["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = 1;
    c.gltf(m);
    // Plain too: COLOR_0's copy of the accessor must not leave two attribute accessors on one view
    // without a byteStride (MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE, found by fuzzing).
    for (const char* args : {"", "--quantize", "--meshopt --quantize", "--draco"}) c.succeeds(args);
}

TEST_CASE("bad input: JOINTS_0 values past the skin's joint count") {
    for (uint8_t joint : {2, 1}) {  // the skin has 2 joints
        BadCase c;
        Model m = gridModel();
        size_t n = m.json["accessors"][0]["count"];
        std::vector<uint8_t> joints(n * 4, 0);
        std::vector<float> weights(n * 4, 0.0f);
        for (size_t i = 0; i < n; ++i) weights[i * 4] = 1.0f;
        joints[7 * 4] = joint;
        int j = m.accessor(m.view(bytesOf(joints), 34962), 5121, "VEC4", n);
        int w = m.floats(weights, "VEC4");
        m.json["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = j;
        m.json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = w;
        m.json["nodes"][0]["skin"] = 0;
        m.json["nodes"].push_back({{"name", "bone0"}, {"children", {2}}});
        m.json["nodes"].push_back({{"name", "bone1"}});
        m.json["scenes"][0]["nodes"] = {0, 1};
        m.json["skins"] = Json::array({Json{{"joints", {1, 2}}}});
        c.gltf(m);
        if (joint >= 2)
            c.fails(2, "model.gltf: meshes[0] JOINTS_0: accessors[3]: element 7 names joint 2 of skins[0], which has 2 (used by nodes[0])");
        else
            c.succeeds();
    }
}

namespace {
// gridModel(n) as one Draco primitive: the payload holds `attrs` (POSITION first), the
// extension maps `mapping` (semantic -> index into attrs) and the accessors lose their data.
Model dracoGridModel(int n, const std::vector<gltflod::DracoAttribute>& attrs, const std::vector<std::pair<std::string, size_t>>& mapping) {
    Model m = gridModel(n);
    Grid g = grid(n);
    gltflod::DracoEncoded e = gltflod::encodeDracoMesh(uint32_t(g.positions.size() / 3), attrs, g.indices, {});
    REQUIRE(!e.bytes.empty());
    int payload = m.view(std::string(e.bytes.begin(), e.bytes.end()));
    Json ids = Json::object();
    Json& prim = m.json["meshes"][0]["primitives"][0];
    for (const auto& [semantic, k] : mapping) {
        ids[semantic] = e.unique_ids[k];
        if (!prim["attributes"].contains(semantic)) {
            bool vec4 = attrs[k].component_count == 4;
            prim["attributes"][semantic] = m.accessor(-1, 5126, vec4 ? "VEC4" : "VEC3", 1);
        }
    }
    Json kept = Json::object();
    for (auto it = prim["attributes"].begin(); it != prim["attributes"].end(); ++it)
        if (ids.contains(it.key())) kept[it.key()] = it.value();
    prim["attributes"] = kept;
    prim["extensions"] = {{"KHR_draco_mesh_compression", {{"bufferView", payload}, {"attributes", ids}}}};
    m.json["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    m.json["extensionsRequired"] = {"KHR_draco_mesh_compression"};
    for (auto it = kept.begin(); it != kept.end(); ++it) {
        Json& a = m.json["accessors"][it.value().get<size_t>()];
        a.erase("bufferView");
        a["count"] = e.point_count;
    }
    m.json["accessors"][2].erase("bufferView");
    m.json["accessors"][2]["count"] = 3 * e.face_count;
    return m;
}

template <typename T>
gltflod::DracoAttribute dracoAttribute(const char* semantic, const std::vector<T>& v, uint32_t components, int bits = -1) {
    gltflod::DracoAttribute a;
    a.semantic = semantic;
    a.component_count = components;
    a.quantization_bits = bits;
    a.data.assign(reinterpret_cast<const uint8_t*>(v.data()), reinterpret_cast<const uint8_t*>(v.data() + v.size()));
    return a;
}
}  // namespace

namespace {
// gridModel() skinned to two joints: JOINTS_0 (0, 1, 0, 0) as unsigned bytes and WEIGHTS_0 per
// vertex the four values of `w` (float, or normalized unsigned bytes when `bytes`).
Model skinnedGridModel(const std::vector<float>& w, bool bytes) {
    Model m = gridModel();
    size_t n = m.json["accessors"][0]["count"];
    std::vector<uint8_t> joints(n * 4, 0);
    std::vector<float> weights;
    std::vector<uint8_t> weight_bytes;
    for (size_t i = 0; i < n; ++i) {
        joints[i * 4 + 1] = 1;
        for (float x : w) weights.push_back(x), weight_bytes.push_back(uint8_t(std::lround(x * 255)));
    }
    Json& attrs = m.json["meshes"][0]["primitives"][0]["attributes"];
    attrs["JOINTS_0"] = m.accessor(m.view(bytesOf(joints), 34962), 5121, "VEC4", n);
    attrs["WEIGHTS_0"] = bytes ? m.accessor(m.view(bytesOf(weight_bytes), 34962), 5121, "VEC4", n, true) : m.floats(weights, "VEC4");
    m.json["nodes"][0]["skin"] = 0;
    m.json["nodes"].push_back({{"name", "bone0"}, {"children", {2}}});
    m.json["nodes"].push_back({{"name", "bone1"}});
    m.json["scenes"][0]["nodes"] = {0, 1};
    m.json["skins"] = Json::array({Json{{"joints", {1, 2}}}});
    return m;
}
}  // namespace

namespace {
// A Draco grid skinned to `joints` joints: JOINTS_0 (0, 1, 0, 0) as unsigned bytes, WEIGHTS_0 per
// vertex the four values of `w` (float, stored losslessly).
Model dracoSkinnedGrid(const std::vector<float>& w, int joints) {
    Grid g = grid(4);
    size_t n = g.positions.size() / 3;
    std::vector<float> weights;
    std::vector<uint8_t> ids;
    for (size_t i = 0; i < n; ++i) weights.insert(weights.end(), w.begin(), w.end()), ids.insert(ids.end(), {0, uint8_t(joints - 1), 0, 0});
    gltflod::DracoAttribute j = dracoAttribute("JOINTS_0", ids, 4);
    j.component_type = 5121;
    Model m = dracoGridModel(4, {dracoAttribute("POSITION", g.positions, 3), j, dracoAttribute("WEIGHTS_0", weights, 4, 0)},
                             {{"POSITION", 0}, {"JOINTS_0", 1}, {"WEIGHTS_0", 2}});
    m.json["accessors"][m.json["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"].get<size_t>()]["componentType"] = 5121;
    m.json["nodes"][0]["skin"] = 0;
    Json list = Json::array();
    for (int k = 0; k < joints; ++k) {
        list.push_back(m.json["nodes"].size());
        m.json["nodes"].push_back({{"name", "bone" + std::to_string(k)}});
    }
    m.json["scenes"][0]["nodes"] = {0, list[0]};
    if (joints > 1) m.json["nodes"][list[0].get<size_t>()]["children"] = Json::array({list[1]});
    m.json["skins"] = Json::array({Json{{"joints", list}}});
    return m;
}
}  // namespace

TEST_CASE("bad input: decoded skin weights that do not sum to 1 are renormalized; all zero is refused") {
    // The validator cannot see decoded weights in a compressed input (ACCESSOR_WEIGHTS_NON_NORMALIZED
    // would show only in the plain output); plain weights are left as they are, as the validator
    // reports them in the input. gltf-lod's own --meshopt of unnormalized plain weights must read back.
    for (bool bytes : {false, true}) {
        INFO((bytes ? "normalized unsigned bytes" : "float"));
        BadCase c;
        Model m = skinnedGridModel({0.6f, 0.2f, 0.0f, 0.0f}, bytes);
        c.gltf(m);
        std::string plain = c.tmp / "plain.glb";
        Run p = c.run("-q --levels 1 -o " + quote(plain));
        REQUIRE(p.code == 0);
        std::vector<Validation> v0 = validate({c.input, plain});
        if (v0.size() == 2) {
            CHECK(v0[0].codes.count("ACCESSOR_WEIGHTS_NON_NORMALIZED"));  // the input's own, carried
            checkNoNewErrors(v0[0], v0[1], plain);
        }
        std::string packed = c.tmp / "packed.glb";
        REQUIRE(c.run("-q --levels 1 --meshopt -o " + quote(packed)).code == 0);
        c.input = packed;
        std::string out = c.tmp / "out.glb";
        Run r = c.run("--levels 1 -o " + quote(out));
        INFO(r.out);
        REQUIRE(r.code == 0);
        CHECK(r.out.find("packed.glb: meshes[0].primitives[0].attributes.WEIGHTS_0: accessors[") != std::string::npos);
        CHECK(r.out.find("decoded elements whose weights do not sum to 1 renormalized") != std::string::npos);
        std::vector<Validation> v = validate({packed, out});
        if (v.size() == 2) {
            CHECK(!v[0].codes.count("ACCESSOR_WEIGHTS_NON_NORMALIZED"));  // hidden by the compression
            CHECK(!v[1].codes.count("ACCESSOR_WEIGHTS_NON_NORMALIZED"));
            checkNoNewErrors(v[0], v[1], out);
        }
        // The weights keep their ratio (3 : 1) and their zeros.
        e2e::Gltf g(out);
        e2e::AccessorData a = g.accessor(g.doc["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"]);
        REQUIRE(a.count > 0);
        std::vector<double> first;
        for (size_t k = 0; k < 4; ++k) first.push_back(bytes ? uint8_t(a.bytes[k]) / 255.0 : a.floatAt(0, k));
        CHECK(first[0] == doctest::Approx(0.75).epsilon(bytes ? 0.01 : 1e-6));
        CHECK(first[1] == doctest::Approx(0.25).epsilon(bytes ? 0.02 : 1e-6));
        CHECK(first[2] == 0);
        CHECK(first[3] == 0);
    }
    SUBCASE("Draco: weights that decode to zero everywhere") {
        BadCase c;
        Model m = dracoSkinnedGrid({0, 0, 0, 0}, 1);
        c.gltf(m);
        Run r = c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.WEIGHTS_0: accessors[");
        CHECK(r.out.find("(decoded) has no non-zero weight") != std::string::npos);
    }
    SUBCASE("Draco: float weights 0.6 and 0.2") {
        BadCase c;
        Model m = dracoSkinnedGrid({0.6f, 0.2f, 0, 0}, 2);
        c.gltf(m);
        for (const char* args : {"", "--draco", "--meshopt --quantize"}) c.succeeds(args);
        Run r = c.run("--levels 1 -o " + quote(c.tmp / "out.glb"));
        CHECK(r.out.find("decoded elements whose weights do not sum to 1 renormalized") != std::string::npos);
    }
}

TEST_CASE("bad input: data the validator cannot read in the input but would in the output is refused (found by fuzzing)") {
    SUBCASE("WEIGHTS_0 of implicit zeros: the levels' copies sum to 0") {
        BadCase c;
        Model m = skinnedGridModel({1, 0, 0, 0}, false);
        Json& attrs = m.json["meshes"][0]["primitives"][0]["attributes"];
        m.json["accessors"][attrs["WEIGHTS_0"].get<size_t>()].erase("bufferView");
        c.gltf(m);
        c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.WEIGHTS_0: accessors[");
        Run r = c.fails(2, "has no bufferView: its WEIGHTS_0 values would be zero");
    }
    SUBCASE("inverse bind matrices of implicit zeros (ACCESSOR_INVALID_IBM once --quantize writes them)") {
        BadCase c;
        Model m = skinnedGridModel({1, 0, 0, 0}, false);
        std::vector<float> ibm(32, 0.0f);
        for (int k = 0; k < 2; ++k) ibm[k * 16] = ibm[k * 16 + 5] = ibm[k * 16 + 10] = ibm[k * 16 + 15] = 1;
        int a = m.floats(ibm, "MAT4", 0);
        m.json["accessors"][size_t(a)].erase("bufferView");
        m.json["skins"][0]["inverseBindMatrices"] = a;
        c.gltf(m);
        c.fails(2, "model.gltf: skins[0].inverseBindMatrices: accessors[" + std::to_string(a) + "] has no bufferView: its matrices would be zero");
    }
    SUBCASE("normalized-byte NORMAL with KHR_mesh_quantization required but not in extensionsUsed") {
        // The validator then calls the format invalid and never reads the values; gltf-lod
        // declares the extension (a repair), after which the output's values are read.
        BadCase c;
        Model m = gridModel();
        size_t n = m.json["accessors"][0]["count"];
        std::vector<int8_t> normals;
        for (size_t i = 0; i < n; ++i) normals.insert(normals.end(), {0, 0, int8_t(i == 5 ? 64 : 127), 0});
        int view = m.view(bytesOf(normals), 34962, 4);
        int acc = m.accessor(view, 5120, "VEC3", n, true);
        m.json["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = acc;
        m.json["extensionsRequired"] = {"KHR_mesh_quantization"};
        m.json["extensionsUsed"] = {"KHR_texture_transform"};  // as the fuzzed files had: a list without it
        c.gltf(m);
        Run r = c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.NORMAL: accessors[" + std::to_string(acc) + "]: element 5");
        CHECK(r.out.find("(KHR_mesh_quantization undeclared in the input) is not a unit vector") != std::string::npos);
        // Declared, the validator reads the values in the input: left as they are.
        m.json["extensionsUsed"] = {"KHR_mesh_quantization"};
        c.gltf(m);
        CHECK(c.run("-q -o " + quote(c.tmp / "ok.glb")).code == 0);
    }
}

TEST_CASE("bad input: decoded NORMAL and TANGENT that are not unit vectors (ACCESSOR_VECTOR3_NON_UNIT, ACCESSOR_INVALID_SIGN)") {
    // The validator cannot decode Draco or meshopt data, so these inputs look valid to it; the
    // output would carry the decoded values as plain data (or compressed again).
    Grid g = grid(4);
    SUBCASE("Draco: NORMAL mapped to the payload's POSITION attribute") {
        BadCase c;
        Model m = dracoGridModel(4, {dracoAttribute("POSITION", g.positions, 3)}, {{"POSITION", 0}, {"NORMAL", 0}});
        c.gltf(m);
        Run r = c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.NORMAL: accessors[1]: element ");
        CHECK(r.out.find("(decoded) is not a unit vector") != std::string::npos);
    }
    SUBCASE("Draco: real normals (octahedral, 10 bits) decode within the validator's tolerance") {
        BadCase c;
        Model m = dracoGridModel(4, {dracoAttribute("POSITION", g.positions, 3), dracoAttribute("NORMAL", g.normals, 3)},
                                 {{"POSITION", 0}, {"NORMAL", 1}});
        c.gltf(m);
        c.succeeds();
    }
    SUBCASE("Draco: a TANGENT whose w decodes to 0.5") {
        std::vector<float> t;
        for (size_t i = 0; i < g.positions.size() / 3; ++i) t.insert(t.end(), {1, 0, 0, i == 3 ? 0.5f : -1.0f});
        BadCase c;
        Model m = dracoGridModel(4, {dracoAttribute("POSITION", g.positions, 3), dracoAttribute("TANGENT", t, 4, 0)},
                                 {{"POSITION", 0}, {"TANGENT", 1}});
        c.gltf(m);
        Run r = c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.TANGENT: accessors[3]: element ");
        CHECK(r.out.find("(decoded) has w 0.5") != std::string::npos);
    }
    SUBCASE("meshopt: NORMAL's accessor on POSITION's decoded stream") {
        BadCase c;
        Json j = meshoptPackedGrid(c);
        Json& attrs = j["meshes"][0]["primitives"][0]["attributes"];
        REQUIRE(attrs.contains("NORMAL"));
        size_t normal = attrs["NORMAL"].get<size_t>(), position = attrs["POSITION"].get<size_t>();
        REQUIRE(j["bufferViews"][j["accessors"][position]["bufferView"].get<size_t>()]["extensions"].contains("EXT_meshopt_compression"));
        j["accessors"][normal] = j["accessors"][position];
        c.write("packed.gltf", j.dump());
        for (const char* args : {"", "--meshopt"}) {
            Run f = c.fails(2, "packed.gltf: meshes[0].primitives[0].attributes.NORMAL: accessors[" + std::to_string(normal) + "]: element ", args);
            CHECK(f.out.find("(decoded) is not a unit vector") != std::string::npos);
        }
    }
    SUBCASE("plain data is left as the input has it: the validator reports it in the input") {
        // As every other defect the validator sees in the input (the corpus' dragon_100k has a
        // zero normal): the output adds no error of its own.
        BadCase c;
        Model m = gridModel();
        float half = 0.5f;
        memcpy(&m.bin[81 * 12 + 5 * 12 + 8], &half, 4);
        c.gltf(m);
        std::string out = c.tmp / "out.glb";
        Run r = c.run("-q -o " + quote(out));
        CHECK(r.code == 0);
        std::vector<Validation> v = validate({c.input, out});
        if (v.size() == 2) {
            CHECK(v[0].codes.count("ACCESSOR_VECTOR3_NON_UNIT"));
            checkNoNewErrors(v[0], v[1], out);
        }
    }
}

TEST_CASE("bad input: meshopt input whose declared min/max disagree with its data gets bounds from the data") {
    BadCase c;
    Json j = meshoptPackedGrid(c);
    REQUIRE(j.dump().find("EXT_meshopt_compression") != std::string::npos);
    // The validator cannot decode meshopt data, so it cannot see these bounds are wrong.
    for (Json& a : j["accessors"])
        if (a.contains("min") && a["type"] == "VEC3") a["max"] = {100.0, 100.0, 100.0};
    c.write("packed.gltf", j.dump());
    c.succeeds();
    c.succeeds("--meshopt");
}

TEST_CASE("bad input: MSFT_lod ids out of range or negative") {
    for (int id : {7, -1}) {
        BadCase c;
        Model m = gridModel();
        m.json["nodes"][0]["extensions"] = {{"MSFT_lod", {{"ids", {id}}}}};
        c.gltf(m);
        c.fails(2, "model.gltf: nodes[0].extensions.MSFT_lod.ids[0]: nodes[" + std::to_string(id) + "] out of range", "--quantize");
    }
}

TEST_CASE("bad input: a skin's inverseBindMatrices out of range") {
    BadCase c;
    Model m = gridModel();
    m.json["skins"] = Json::array({{{"joints", {0}}, {"inverseBindMatrices", 42}}});
    m.json["nodes"][0]["skin"] = 0;
    c.gltf(m);
    c.fails(2, "model.gltf: skins[0].inverseBindMatrices: accessors[42] out of range", "--quantize");
}

TEST_CASE("bad input: node children that form a cycle, or a node with two parents") {
    {
        BadCase c;
        Model m = gridModel();
        m.json["nodes"].push_back({{"children", {0}}});
        m.json["nodes"][0]["children"] = {1};
        c.gltf(m);
        c.fails(2, "model.gltf: nodes[0]: is its own ancestor (its children form a cycle)");
    }
    {
        BadCase c;
        Model m = gridModel();
        m.json["nodes"][0]["children"] = {0};
        c.gltf(m);
        c.fails(2, "model.gltf: nodes[0]: is its own ancestor (its children form a cycle)");
    }
    {
        BadCase c;
        Model m = gridModel();
        m.json["nodes"].push_back({{"children", {0}}});
        m.json["nodes"].push_back({{"children", {0}}});
        m.json["scenes"][0]["nodes"] = {1, 2};
        c.gltf(m);
        c.fails(2, "model.gltf: nodes[2].children[0]: nodes[0] is already a child of nodes[1]");
    }
}

// ---- Memory and time blow-ups ----

TEST_CASE("bad input: a huge declared accessor count is refused before any allocation") {
    {
        BadCase c;  // with a bufferView: the data would run past it
        Model m = gridModel();
        m.json["accessors"][1]["count"] = 400000000;
        c.gltf(m);
        c.fails(2, "model.gltf: accessors[1]: data runs past the end of bufferViews[1]");
    }
    {
        BadCase c;  // without one: 4.8 GB of zeros, more than the --max-memory budget
        Model m = gridModel();
        m.json["accessors"].push_back({{"componentType", 5126}, {"type", "VEC3"}, {"count", 400000000}});
        Json points = {{"attributes", {{"POSITION", 3}}}, {"mode", 0}};
        m.json["meshes"].push_back(Json{{"primitives", Json::array({points})}});
        c.gltf(m);
        c.fails(2, "model.gltf: accessors[3]: 4.80 GB of data without a bufferView; over the --max-memory budget", "--max-memory 1G");
    }
    {
        BadCase c;  // simplifying 400M vertices would need far more than the default budget
        Model m = gridModel();
        m.json["accessors"][0].erase("bufferView");
        m.json["accessors"][0]["count"] = 400000000;
        m.json["accessors"][1].erase("bufferView");
        m.json["accessors"][1]["count"] = 400000000;
        c.gltf(m);
        c.fails(2, "over the --max-memory budget");
    }
}

TEST_CASE("bad input: implicit-zero indices, strips and fans are budgeted at their expanded cost") {
    for (int mode : {4, 5, 6}) {
        // 300M indices of zeros (1.2 GB as uint32) in a 1 KB file: 100M triangles of a list, or
        // ~300M of a strip or fan, each about half a vertex's working memory.
        BadCase c;
        Model m = gridModel();
        m.json["accessors"][2].erase("bufferView");
        m.json["accessors"][2]["count"] = 300000000;
        m.json["meshes"][0]["primitives"][0]["mode"] = mode;
        c.gltf(m);
        CHECK(fs::file_size(c.input) < 1024);
        c.fails(2, "model.gltf: the declared sizes need about", "--max-memory 1500M");
    }
    {
        BadCase c;  // unsigned-byte zeros are materialized as 4-byte integers: 1.6 GB, not 0.4
        Model m = gridModel();
        m.json["accessors"].push_back({{"componentType", 5121}, {"type", "SCALAR"}, {"count", 400000000}});
        Json points = {{"attributes", {{"POSITION", 0}}}, {"indices", 3}, {"mode", 0}};
        m.json["meshes"].push_back(Json{{"primitives", Json::array({points})}});
        c.gltf(m);
        c.fails(2, "model.gltf: accessors[3]: 1.60 GB of data without a bufferView; over the --max-memory budget", "--max-memory 1G");
    }
}

TEST_CASE("bad input: an UNSIGNED_INT attribute is refused; an integer attribute's range is budgeted for Draco") {
    BadCase c;
    Model m = gridModel();
    size_t n = m.json["accessors"][0]["count"];
    // glTF allows UNSIGNED_INT for indices only (MESH_PRIMITIVE_ATTRIBUTES_ACCESSOR_UNSIGNED_INT):
    // the output would carry the attribute as read, so the input is refused, --draco or not.
    std::vector<uint32_t> ids(n);
    for (size_t i = 0; i < n; ++i) ids[i] = uint32_t(i * 53000000u);  // 0 .. 4.24e9
    m.json["meshes"][0]["primitives"][0]["attributes"]["_ID"] = m.accessor(m.view(bytesOf(ids), 34962), 5125, "SCALAR", n);
    c.gltf(m);
    CHECK(fs::file_size(c.input) < 2048);
    const std::string u32 = "model.gltf: meshes[0].primitives[0].attributes._ID: accessors[3]: SCALAR UNSIGNED_INT is not a format glTF "
                            "allows for a vertex attribute: UNSIGNED_INT is for indices only";
    c.fails(2, u32);
    c.fails(2, u32, "--draco --max-memory 1G");
    // Draco's entropy coder sizes its tables by the range: unsigned shorts over 0 .. 65535 need
    // about 8 x 2 x 65536 bytes, over a budget of 512 KiB; a narrow range fits.
    std::vector<uint16_t> wide(n), narrow(n);
    for (size_t i = 0; i < n; ++i) wide[i] = uint16_t(i == 0 ? 0 : i == 1 ? 65535 : i), narrow[i] = uint16_t(60000 + i);
    m.json["meshes"][0]["primitives"][0]["attributes"]["_ID"] = m.accessor(m.view(bytesOf(wide), 34962), 5123, "SCALAR", n);
    c.gltf(m);
    c.fails(2, "model.gltf: meshes[0].primitives[0].attributes._ID: integer values from 0 to 65535 need about", "--draco --max-memory 512K");
    m.json["meshes"][0]["primitives"][0]["attributes"]["_ID"] = m.accessor(m.view(bytesOf(narrow), 34962), 5123, "SCALAR", n);
    c.gltf(m);
    c.succeeds("--draco --max-memory 512K");
}

TEST_CASE("bad input: a buffer whose byteLength is larger than its file") {
    BadCase c;
    Model m = gridModel();
    c.gltf(m);
    Json j = Json::parse(readBytes(c.input));
    j["buffers"][0]["byteLength"] = 5000000000ull;
    c.write("model.gltf", j.dump());
    c.fails(2, "model.gltf: buffers[0]: byteLength 5000000000 but " + (c.tmp / "model.bin") + " has only 3480 bytes");
}

TEST_CASE("bad input: a folder as input or as a buffer uri") {
    BadCase c;
    fs::create_directory(c.tmp / "folder.glb");
    c.input = c.tmp / "folder.glb";
    c.fails(2, "folder.glb: not a regular file");
    Model m = gridModel();
    fs::create_directory(c.tmp / "sub");
    c.gltf(m, "sub");
    c.fails(2, "model.gltf: buffers[0]: ");
    c.fails(2, "sub: not a regular file");
}

TEST_CASE("bad input: a FIFO as input or as a buffer uri is refused, not read (it would block)") {
    BadCase c;
    REQUIRE(mkfifo((c.tmp / "fifo.glb").c_str(), 0600) == 0);
    c.input = c.tmp / "fifo.glb";
    c.fails(2, "fifo.glb: not a regular file");
    REQUIRE(mkfifo((c.tmp / "fifo.bin").c_str(), 0600) == 0);
    Model m = gridModel();
    c.gltf(m, "fifo.bin");
    c.fails(2, "model.gltf: buffers[0]: ");
    c.fails(2, "fifo.bin: not a regular file");
}

TEST_CASE("bad input: @/dev/zero, @FIFO and an oversized list file are refused, not read (unbounded, blocking)") {
    BadCase c;
    c.input = "@/dev/zero";
    c.fails(2, "/dev/zero: not a regular file (the list file @/dev/zero)");
    REQUIRE(mkfifo((c.tmp / "list.fifo").c_str(), 0600) == 0);
    c.input = "@" + (c.tmp / "list.fifo");
    c.fails(2, "list.fifo: not a regular file (the list file @");
    TempDir big;  // sparse: nothing is written, and BadCase does not read it back
    FILE* f = fopen((big / "list.txt").c_str(), "wb");
    REQUIRE(f != nullptr);
    REQUIRE(ftruncate(fileno(f), off_t(65) << 20) == 0);
    fclose(f);
    c.input = "@" + (big / "list.txt");
    c.fails(2, "list.txt: 0.07 GB, over the list file limit of ");
    c.input = c.tmp / "model.glb";  // and --config likewise
    Model m = gridModel();
    c.glb(m);
    c.fails(2, "/dev/zero: not a regular file (the config file)", "--config /dev/zero");
    c.fails(2, "list.fifo: not a regular file (the config file)", "--config " + quote(c.tmp / "list.fifo"));
}

TEST_CASE("bad input: a FIFO named model.gltf as input is refused, not read (the image-copy check read it)") {
    BadCase c;
    REQUIRE(mkfifo((c.tmp / "model.gltf").c_str(), 0600) == 0);
    c.input = c.tmp / "model.gltf";
    Run r = c.run("-o " + quote(c.tmp / "out.gltf"));
    CHECK(r.code == 2);
    CHECK(r.out.find("model.gltf: not a regular file") != std::string::npos);
}

TEST_CASE("bad input: option values outside what the formats allow") {
    BadCase c;
    Model m = gridModel();
    c.gltf(m);
    c.fails(1, "--levels must be between 1 and 32", "--levels 4294967295");
    c.fails(1, "--levels must be between 1 and 32", "--levels 33");
    c.fails(1, "--draco-position-bits must be between 1 and 30", "--draco --draco-position-bits 31");
    c.fails(1, "--draco-normal-bits must be between 1 and 30", "--draco --draco-normal-bits 0");
    c.fails(1, "--max-memory", "--max-memory lots");
    // Draco's entropy coder takes memory in proportion to 2^bits: 28 bits need 2 GB or more.
    c.fails(1, "--draco-position-bits 28 needs about", "--draco --draco-position-bits 28 --max-memory 1G");
    Run r = c.run("--draco --draco-position-bits 21 -o " + quote(c.tmp / "out.glb"));
    CHECK(r.code == 0);
    CHECK(r.out.find("Warning: --draco-position-bits 21 is above 20") != std::string::npos);
}

// ---- Exit 0 with an invalid output ----

TEST_CASE("bad input: --quantize on an accessor shared by POSITION and a morph target of a mesh without levels") {
    BadCase c;
    Model m = gridModel(1);  // 2 triangles: no level to make
    m.json["meshes"][0]["primitives"][0]["attributes"].erase("NORMAL");  // nothing else quantized
    m.json["meshes"][0]["primitives"][0]["targets"] = {{{"POSITION", 0}}};
    m.json["meshes"][0]["weights"] = {0.0};
    c.gltf(m);
    c.succeeds("--quantize");
    c.succeeds("--quantize --meshopt");
}

TEST_CASE("bad input: NORMAL without a bufferView (zero normals) is refused") {
    BadCase c;
    Model m = gridModel();
    m.json["accessors"][1].erase("bufferView");
    c.gltf(m);
    c.fails(2, "model.gltf: meshes[0].primitives[0].attributes.NORMAL: accessors[1]: has no bufferView");
}

TEST_CASE("bad input: JSON of the wrong type gives a message naming the object, never a json.exception") {
    {
        BadCase c;
        Model m = gridModel();
        m.json["nodes"][0]["scale"] = "big";
        c.gltf(m);
        c.fails(2, "model.gltf: nodes[0].scale: is not an array of 3 numbers", "--quantize");
    }
    {
        BadCase c;
        Model m = gridModel();
        m.json["accessors"][0]["min"] = "low";
        c.gltf(m);
        c.fails(2, "model.gltf: accessors[0].min: is not an array of numbers", "--quantize");
    }
    {
        BadCase c;
        Model m = gridModel();
        m.json["meshes"][0]["primitives"][0]["material"] = "red";
        c.gltf(m);
        c.fails(2, "model.gltf: meshes[0].primitives[0].material: is not an integer");
    }
}

TEST_CASE("bad input: a huge bad JSON token is not echoed") {
    BadCase c;
    c.raw("token.gltf", "{\"asset\":{\"version\":\"2.0\"},\"x\":" + std::string(600000, '7') + "q}");
    c.fails(2, "token.gltf: invalid JSON");
}

// ---- Path safety ----

TEST_CASE("bad input: a buffer uri outside the input's folder is refused, used or not") {
    TempDir outer;
    writeBytes(outer / "secret.txt", std::string(64, 'S'));
    for (const char* uri : {"../secret.txt", "%2E%2E/secret.txt", "sub/../../secret.txt"})
        for (bool used : {true, false}) {
            INFO(uri << (used ? " used" : " unused"));
            BadCase c;
            fs::rename(c.tmp.path, outer.path / "in");
            c.tmp.path = outer.path / "in";
            Model m = gridModel();
            c.gltf(m);
            Json j = Json::parse(readBytes(c.input));
            j["buffers"].push_back({{"uri", uri}, {"byteLength", 64}});
            if (used) j["bufferViews"][0]["buffer"] = 1, j["bufferViews"][0]["byteOffset"] = 0, j["bufferViews"][0]["byteLength"] = 64;
            c.write("model.gltf", j.dump());
            c.fails(2, std::string("model.gltf: buffers[1]: uri ") + uri + " is outside the input's folder");
            if (!used) c.succeeds("--allow-external-uris");
        }
}

TEST_CASE("bad input: absolute and scheme buffer uris are refused") {
    for (std::string uri : {std::string("/etc/hostname"), std::string("file:///etc/hostname"), std::string("http://127.0.0.1/x.bin")}) {
        BadCase c;
        Model m = gridModel();
        c.gltf(m);
        Json j = Json::parse(readBytes(c.input));
        j["buffers"].push_back({{"uri", uri}, {"byteLength", 4}});
        c.write("model.gltf", j.dump());
        c.fails(2, "model.gltf: buffers[1]: uri " + uri);
    }
}

TEST_CASE("bad input: a symlink out of the input's folder is refused") {
    TempDir outer;
    writeBytes(outer / "secret.bin", std::string(4096, 'S'));
    BadCase c;
    Model m = gridModel();
    c.gltf(m);
    fs::remove(c.tmp / "model.bin");
    fs::create_symlink(outer / "secret.bin", c.tmp / "model.bin");
    c.fails(2, "model.gltf: buffers[0]: uri model.bin is outside the input's folder");
}

TEST_CASE("bad input: an image uri outside the input's folder is refused") {
    BadCase c;
    Model m = gridModel();
    m.json["images"] = Json::array({{{"uri", "../picture.png"}}});
    c.gltf(m);
    c.fails(2, "model.gltf: images[0]: uri ../picture.png is outside the input's folder");
}

TEST_CASE("bad input: an unused buffer is not read") {
    BadCase c;
    Model m = gridModel();
    c.gltf(m);
    Json j = Json::parse(readBytes(c.input));
    j["buffers"].push_back({{"uri", "missing.bin"}, {"byteLength", 1000}});
    c.write("model.gltf", j.dump());
    REQUIRE(mkfifo((c.tmp / "missing.bin").c_str(), 0600) == 0);  // would block if opened
    c.succeeds();
}

TEST_CASE("bad input: --report to an unwritable path leaves no output") {
    BadCase c;
    Model m = gridModel();
    c.gltf(m);
    c.fails(4, "no_such_dir/report.json", "--report " + quote(c.tmp / "no_such_dir/report.json"));
}

// ---- The usual ones ----

TEST_CASE("bad input: a truncated GLB") {
    BadCase c;
    Model m = gridModel();
    std::string glb = m.glb();
    c.raw("model.glb", glb.substr(0, glb.size() - 100));
    c.fails(2, "model.glb: GLB length " + std::to_string(glb.size()) + " but the file has " + std::to_string(glb.size() - 100) + " bytes");
    c.raw("model.glb", glb.substr(0, 16));
    c.fails(2, "model.glb: GLB header truncated");
}

TEST_CASE("bad input: GLB chunk lengths that disagree with the file") {
    BadCase c;
    Model m = gridModel();
    std::string glb = m.glb();
    std::string huge = glb;
    huge.replace(12, 4, le32s(0xfffffff0u));  // the JSON chunk
    c.raw("model.glb", huge);
    c.fails(2, "model.glb: GLB chunk runs past the end of the file");
    std::string length = glb;
    length.replace(8, 4, le32s(uint32_t(glb.size() + 1000)));  // header length past the file
    c.raw("model.glb", length);
    c.fails(2, "model.glb: GLB length");
}

TEST_CASE("bad input: invalid JSON") {
    BadCase c;
    c.raw("model.gltf", "{\"asset\": {\"version\": \"2.0\"}, \"nodes\": [");
    c.fails(2, "model.gltf: invalid JSON");
}

TEST_CASE("bad input: a missing .bin") {
    BadCase c;
    Model m = gridModel();
    c.gltf(m);
    fs::remove(c.tmp / "model.bin");
    c.fails(2, "model.gltf: buffers[0]: cannot read");
}

TEST_CASE("bad input: bad data: uris") {
    for (std::string uri : {std::string("data:application/octet-stream,AAAA"), std::string("data:application/octet-stream;base64,AA*A"),
                            std::string("data:application/octet-stream;base64,AAAA")}) {
        BadCase c;
        Model m = gridModel();
        c.gltf(m, uri);
        c.fails(2, "model.gltf: buffers[0]: ");
    }
}

TEST_CASE("bad input: an all-degenerate mesh") {
    BadCase c;
    Model m = gridModel();
    std::vector<float> same(81 * 3, 1.0f);
    m.bin.replace(0, same.size() * 4, bytesOf(same));
    m.json["accessors"][0]["min"] = {1.0, 1.0, 1.0};
    m.json["accessors"][0]["max"] = {1.0, 1.0, 1.0};
    c.gltf(m);
    std::string out = c.tmp / "out.glb";
    Run r = c.run("-o " + quote(out));
    INFO(r.out);
    CHECK(r.code == 0);
    CHECK(r.out.find("0 of 3 levels") != std::string::npos);
    checkValid({out});
}

// ---- Files left behind ----

TEST_CASE("bad input: a fatal signal during a write removes the temporary files") {
    for (int sig : {SIGTERM, SIGINT}) {
        TempDir dir;
        std::string temp = dir / "out.glb.tmp-AbC123", other = dir / "report.json.tmp-XyZ789";
        pid_t pid = fork();
        REQUIRE(pid >= 0);
        if (pid == 0) {  // the child: two writes in progress, then the signal
            gltflod::installTemporaryFileCleanup();
            for (const std::string& t : {temp, other}) {
                FILE* f = fopen(t.c_str(), "wb");
                if (!f) _exit(3);
                fputs("partial", f);
                fclose(f);
                if (gltflod::registerTempFile(t.c_str()) < 0) _exit(4);
            }
            raise(sig);
            _exit(5);  // not reached: the handler dies of the signal
        }
        int status = 0;
        REQUIRE(waitpid(pid, &status, 0) == pid);
        CHECK(WIFSIGNALED(status));
        CHECK(WTERMSIG(status) == sig);
        CHECK(!fs::exists(temp));
        CHECK(!fs::exists(other));
    }
}

// ---- Files the run reads are never written or removed ----

TEST_CASE("bad input: the depfile, report and .bin must not be the input, its files or another output") {
    BadCase c;
    Model m = gridModel();
    c.gltf(m);
    const std::string in = c.input, bin = c.tmp / "model.bin";
    c.fails(1, "the depfile would overwrite a file the run reads", "--depfile " + quote(in));
    c.fails(1, "the depfile would overwrite a file the run reads", "--depfile " + quote(bin));
    c.fails(1, "the report would overwrite a file the run reads", "--report " + quote(bin));
    c.fails(1, "is both the output and the depfile", "--depfile " + quote(c.tmp / "out.glb"));
    c.fails(1, "is both the output and the report", "--report " + quote(c.tmp / "out.glb"));
    c.fails(1, "is both the depfile and the report", "--depfile " + quote(c.tmp / "d") + " --report " + quote(c.tmp / "d"));
    // A .gltf output's .bin
    std::set<std::string> before = listDir(c.tmp.path);
    Run r = c.run("-o " + quote(c.tmp / "out.gltf") + " --report " + quote(c.tmp / "out.bin"));
    CHECK(r.code == 1);
    CHECK(r.out.find("is both the output's .bin and the report") != std::string::npos);
    CHECK(listDir(c.tmp.path) == before);
}

TEST_CASE("bad input: a failed run removes no file it did not create") {
    BadCase c;
    c.raw("model.gltf", "{ not json");
    c.write("notes.txt", "not a depfile\n");
    // An input error: the stale depfile of this output goes (in another folder: BadCase checks
    // that every file of its own stays), a file that is not one stays.
    TempDir other;
    writeBytes(other / "stale.d", gltflod::makeEscape(c.tmp / "out.glb") + ": old.gltf\n");
    Run r = c.run("-o " + quote(c.tmp / "out.glb") + " --depfile " + quote(other / "stale.d"));
    CHECK(r.code == 2);
    CHECK(!fs::exists(other / "stale.d"));
    r = c.run("-o " + quote(c.tmp / "out.glb") + " --depfile " + quote(c.tmp / "notes.txt"));
    CHECK(r.code == 2);
    CHECK(readBytes(c.tmp / "notes.txt") == "not a depfile\n");
    // --depfile naming the input: refused before anything, and the input stays.
    r = c.run("-o " + quote(c.tmp / "out.glb") + " --depfile " + quote(c.input));
    CHECK(r.code == 1);
    CHECK(readBytes(c.input) == "{ not json");
}

TEST_CASE("bad input: an image whose uri is the output's name is never overwritten") {
    BadCase c;
    Model m = gridModel();
    m.json["images"] = Json::array({Json{{"uri", "out.gltf"}, {"mimeType", "image/png"}}});
    c.gltf(m);
    c.write("out.gltf", "an input image, whatever its name");
    for (const char* images : {"", "--images keep", "--images copy"}) {
        Run r = c.run(std::string(images) + " -o " + quote(c.tmp / "out.gltf"));
        INFO(images << "\n" << r.out);
        CHECK(r.code == 1);
        CHECK(r.out.find("would overwrite a file the run reads") != std::string::npos);
        CHECK(readBytes(c.tmp / "out.gltf") == "an input image, whatever its name");
    }
}


// ---- Objects passed through untouched: schema errors an exit-0 output would carry (issue 22, point 4) ----
//
// Each case is a defect the Khronos validator reports as an error (its code, checked in the input)
// in an object gltf-lod copies to the output as read. Refused: a clear error naming the object,
// exit 2, nothing written. Repaired (lossless fixes, src/gltf/validate.cpp repairDocument): exit 0
// and an output without validator errors.

namespace {

// The grid with TEXCOORD_0 (accessor 3, bufferView 3), a textured material, its texture, sampler
// and image (a data: PNG) and a camera on node 1.
Model passThroughModel() {
    Model m = gridModel(4);
    std::vector<float> uv;
    for (int y = 0; y <= 4; ++y)
        for (int x = 0; x <= 4; ++x) uv.insert(uv.end(), {float(x) / 4, float(y) / 4});
    m.json["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = m.floats(uv, "VEC2");
    m.json["meshes"][0]["primitives"][0]["material"] = 0;
    m.json["images"] = Json::array({Json{{"uri", "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg=="}}});
    m.json["samplers"] = Json::array({Json{{"magFilter", 9729}, {"minFilter", 9987}}});
    m.json["textures"] = Json::array({Json{{"sampler", 0}, {"source", 0}}});
    m.json["materials"] = Json::array({Json{{"name", "m"},
                                            {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.5}}}}});
    m.json["cameras"] = Json::array({Json{{"type", "perspective"}, {"perspective", {{"yfov", 0.8}, {"znear", 0.1}, {"zfar", 100}}}}});
    m.json["nodes"].push_back({{"camera", 0}, {"translation", {0, 0, 10}}});
    m.json["scenes"][0]["nodes"] = {0, 1};
    return m;
}

// One animation of these channels (node, path), its sampler's accessors implicit zeros.
void animate(Json& j, const std::vector<std::pair<int, const char*>>& channels) {
    size_t input = j["accessors"].size();
    j["accessors"].push_back({{"componentType", 5126}, {"type", "SCALAR"}, {"count", 2}, {"min", {0}}, {"max", {0}}});
    j["accessors"].push_back({{"componentType", 5126}, {"type", "VEC4"}, {"count", 2}});
    Json list = Json::array();
    for (const auto& channel : channels) list.push_back({{"sampler", 0}, {"target", {{"node", channel.first}, {"path", channel.second}}}});
    j["animations"] = Json::array({Json{{"samplers", Json::array({Json{{"input", input}, {"output", input + 1}}})}, {"channels", list}}});
}

struct SchemaCase {
    const char* code;      // the validator's error code in the input
    const char* fragment;  // refused: the message after "model.gltf: "; repaired: the warning's
    std::function<void(Json&)> edit;
};

}  // namespace

TEST_CASE("bad input: bounds of data with an infinity are not rewritten (no null in min/max)") {
    // An accessor no mesh uses, its max wrong and one element infinite: the bounds taken from its
    // data would hold an infinity, written as null (ARRAY_TYPE_MISMATCH, found by fuzzing). The
    // output keeps the input's bounds and errors (ACCESSOR_INVALID_FLOAT, ACCESSOR_MAX_MISMATCH).
    BadCase c;
    Model m = gridModel();
    int a = m.floats({0, 0, 0, 1, 2, INFINITY}, "VEC3");
    m.json["accessors"][a]["max"] = {0.5, 0.5, 0.5};
    c.gltf(m);
    std::string out = c.tmp / "out.glb";
    Run r = c.run("-q -o " + quote(out));
    REQUIRE(r.code == 0);
    std::vector<Validation> v = validate({c.input, out});
    REQUIRE(v.size() == 2);
    CHECK(v[0].codes.count("ACCESSOR_INVALID_FLOAT"));
    checkNoNewErrors(v[0], v[1], out);
}

TEST_CASE("bad input: --quantize leaves rotation keys of implicit zeros as they are") {
    // A rotation sampler whose output accessor has no bufferView holds zero quaternions, which the
    // validator does not read there; quantized into a view they are read, and are not unit length
    // (ACCESSOR_ANIMATION_SAMPLER_OUTPUT_NON_NORMALIZED_QUATERNION, found by fuzzing).
    BadCase c;
    Model m = gridModel();
    animate(m.json, {{0, "rotation"}});
    c.gltf(m);
    for (const char* args : {"", "--quantize", "--meshopt --quantize"}) c.succeeds(args);
}

TEST_CASE("bad input: schema errors in passed-through objects are refused, naming the object") {
    auto set = [](const char* pointer, Json value) {
        return [p = Json::json_pointer(pointer), value](Json& j) { j[p] = value; };
    };
    const Json one_pixel = "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8BQDwAEhQGAhKmMIQAAAABJRU5ErkJggg==";
    std::vector<SchemaCase> cases = {
        // cameras
        {"VALUE_NOT_IN_RANGE", "cameras[0].perspective.yfov: 0 is outside (0, inf]", set("/cameras/0/perspective/yfov", 0)},
        {"VALUE_NOT_IN_RANGE", "cameras[0].perspective.znear: -1 is outside (0, inf]", set("/cameras/0/perspective/znear", -1)},
        {"VALUE_NOT_IN_RANGE", "cameras[0].perspective.aspectRatio: 0 is outside (0, inf]", set("/cameras/0/perspective/aspectRatio", 0)},
        {"CAMERA_ZFAR_LEQUAL_ZNEAR", "cameras[0].perspective: zfar is not above znear", set("/cameras/0/perspective/zfar", 0.05)},
        {"TYPE_MISMATCH", "cameras[0].perspective.yfov: is not a number", set("/cameras/0/perspective/yfov", "wide")},
        {"UNDEFINED_PROPERTY", "cameras[0]: type is missing", [](Json& j) { j["cameras"][0].erase("type"); }},
        {"UNDEFINED_PROPERTY", "cameras[0]: perspective is missing", [](Json& j) { j["cameras"][0].erase("perspective"); }},
        {"ONE_OF_MISMATCH", "cameras[0]: has both perspective and orthographic",
         set("/cameras/0/orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0}, {"zfar", 10}})},
        {"CAMERA_XMAG_YMAG_ZERO", "cameras[0].orthographic.xmag: is zero",
         set("/cameras/0", {{"type", "orthographic"}, {"orthographic", {{"xmag", 0}, {"ymag", 1}, {"znear", 0}, {"zfar", 10}}}})},
        {"UNDEFINED_PROPERTY", "cameras[0].orthographic: znear is missing",
         set("/cameras/0", {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"zfar", 10}}}})},
        {"VALUE_NOT_IN_RANGE", "cameras[0].orthographic.zfar: 0 is outside (0, inf]",
         set("/cameras/0", {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0}, {"zfar", 0}}}})},
        {"UNRESOLVED_REFERENCE", "nodes[1].camera: cameras[3] out of range", set("/nodes/1/camera", 3)},
        {"TYPE_MISMATCH", "cameras[0]: is not an object", set("/cameras/0", "eye")},
        // materials
        {"VALUE_NOT_IN_RANGE", "materials[0].pbrMetallicRoughness.metallicFactor: 2 is outside [0, 1]",
         set("/materials/0/pbrMetallicRoughness/metallicFactor", 2)},
        {"VALUE_NOT_IN_RANGE", "materials[0].pbrMetallicRoughness.roughnessFactor: -0.5 is outside [0, 1]",
         set("/materials/0/pbrMetallicRoughness/roughnessFactor", -0.5)},
        {"VALUE_NOT_IN_RANGE", "materials[0].pbrMetallicRoughness.baseColorFactor: element 0 (2) is outside [0, 1]",
         set("/materials/0/pbrMetallicRoughness/baseColorFactor", {2, 1, 1, 1})},
        {"ARRAY_LENGTH_NOT_IN_LIST", "materials[0].pbrMetallicRoughness.baseColorFactor: is not an array of 4 numbers",
         set("/materials/0/pbrMetallicRoughness/baseColorFactor", {1, 1, 1})},
        {"VALUE_NOT_IN_RANGE", "materials[0].emissiveFactor: element 1 (3) is outside [0, 1]", set("/materials/0/emissiveFactor", {0, 3, 0})},
        {"VALUE_NOT_IN_RANGE", "materials[0].alphaCutoff: -1 is outside [0, inf]", set("/materials/0/alphaCutoff", -1)},
        {"VALUE_NOT_IN_RANGE", "materials[0].occlusionTexture.strength: 2 is outside [0, 1]",
         set("/materials/0/occlusionTexture", {{"index", 0}, {"strength", 2}})},
        {"TYPE_MISMATCH", "materials[0].doubleSided: is not a boolean", set("/materials/0/doubleSided", 1)},
        {"TYPE_MISMATCH", "materials[0].alphaMode: is not a string", set("/materials/0/alphaMode", 5)},
        {"TYPE_MISMATCH", "materials[0].pbrMetallicRoughness: is not an object", set("/materials/0/pbrMetallicRoughness", 5)},
        {"UNDEFINED_PROPERTY", "materials[0].emissiveTexture: index is missing", set("/materials/0/emissiveTexture", Json::object())},
        {"UNRESOLVED_REFERENCE", "materials[0].pbrMetallicRoughness.baseColorTexture.index: textures[5] out of range",
         set("/materials/0/pbrMetallicRoughness/baseColorTexture/index", 5)},
        {"VALUE_NOT_IN_RANGE", "materials[0].pbrMetallicRoughness.baseColorTexture: texCoord is not a non-negative integer",
         set("/materials/0/pbrMetallicRoughness/baseColorTexture/texCoord", -1)},
        {"MESH_PRIMITIVE_TOO_FEW_TEXCOORDS", "meshes[0].primitives[0]: materials[0] reads TEXCOORD_1, which the primitive lacks",
         set("/materials/0/pbrMetallicRoughness/baseColorTexture/texCoord", 1)},
        // textures, samplers, images
        {"UNRESOLVED_REFERENCE", "textures[0].source: images[7] out of range", set("/textures/0/source", 7)},
        {"UNRESOLVED_REFERENCE", "textures[0].sampler: samplers[7] out of range", set("/textures/0/sampler", 7)},
        {"INVALID_INDEX", "textures[0].source: images[-1] out of range", set("/textures/0/source", -1)},
        {"TYPE_MISMATCH", "samplers[0].magFilter: is not an integer", set("/samplers/0/magFilter", "LINEAR")},
        {"ONE_OF_MISMATCH", "images[0]: has both uri and bufferView", set("/images/0", {{"uri", one_pixel}, {"bufferView", 0}, {"mimeType", "image/png"}})},
        {"ONE_OF_MISMATCH", "images[0]: has neither uri nor bufferView", set("/images/0", Json::object())},
        {"UNSATISFIED_DEPENDENCY", "images[0]: has a bufferView but no mimeType", set("/images/0", {{"bufferView", 0}})},
        {"TYPE_MISMATCH", "images[0].mimeType: is not a string", set("/images/0/mimeType", 5)},
        // names and asset
        {"TYPE_MISMATCH", "nodes[0].name: is not a string", set("/nodes/0/name", 5)},
        {"TYPE_MISMATCH", "meshes[0].name: is not a string", set("/meshes/0/name", 5)},
        {"TYPE_MISMATCH", "materials[0].name: is not a string", set("/materials/0/name", {1})},
        {"TYPE_MISMATCH", "scenes[0].name: is not a string", set("/scenes/0/name", true)},
        {"TYPE_MISMATCH", "accessors[0].name: is not a string", set("/accessors/0/name", 1)},
        {"TYPE_MISMATCH", "bufferViews[0].name: is not a string", set("/bufferViews/0/name", 1)},
        {"TYPE_MISMATCH", "asset.generator: is not a string", set("/asset/generator", 5)},
        {"TYPE_MISMATCH", "asset.copyright: is not a string", set("/asset/copyright", 5)},
        {"ASSET_MIN_VERSION_GREATER_THAN_VERSION", "asset.minVersion: is above asset.version", set("/asset/minVersion", "2.1")},
        // extensions objects
        {"TYPE_MISMATCH", "materials[0].extensions: is not an object", set("/materials/0/extensions", 5)},
        {"TYPE_MISMATCH", "extensions: is not an object", set("/extensions", 5)},
        {"TYPE_MISMATCH", "nodes[0].extensions.EXT_foo: is not an object",
         [](Json& j) { j["extensionsUsed"] = {"EXT_foo"}; j["nodes"][0]["extensions"] = {{"EXT_foo", 5}}; }},
        // meshes, nodes, accessors
        {"MESH_INVALID_WEIGHTS_COUNT", "meshes[0].weights: 1 weights for 0 morph targets", set("/meshes/0/weights", {1})},
        {"NODE_WEIGHTS_INVALID", "nodes[0].weights: 1 weights for 0 morph targets", set("/nodes/0/weights", {1})},
        {"EMPTY_ENTITY", "meshes[0].primitives[0].targets[0]: is empty", set("/meshes/0/primitives/0/targets", Json::array({Json::object()}))},
        {"MESH_PRIMITIVE_MORPH_TARGET_NO_BASE_ACCESSOR", "meshes[0].primitives[0].targets[0].COLOR_0: has no base attribute",
         set("/meshes/0/primitives/0/targets", {{{"COLOR_0", 1}}})},
        {"MESH_PRIMITIVES_UNEQUAL_TARGETS_COUNT", "meshes[0].primitives[1]: 1 morph targets, primitives[0] 0",
         [](Json& j) {
             Json prim = j["meshes"][0]["primitives"][0];
             prim["targets"] = {{{"NORMAL", 1}}};
             j["meshes"][0]["primitives"].push_back(prim);
         }},
        {"MESH_PRIMITIVE_INVALID_ATTRIBUTE", "meshes[0].primitives[0].attributes.texcoord_0: is not a glTF attribute name",
         set("/meshes/0/primitives/0/attributes/texcoord_0", 3)},
        {"MESH_PRIMITIVE_INDEXED_SEMANTIC_CONTINUITY", "meshes[0].primitives[0].attributes: COLOR_1 without COLOR_0",
         set("/meshes/0/primitives/0/attributes/COLOR_1", 1)},
        {"MESH_PRIMITIVE_JOINTS_WEIGHTS_MISMATCH", "meshes[0].primitives[0].attributes: JOINTS_n and WEIGHTS_n sets differ in number",
         set("/meshes/0/primitives/0/attributes/WEIGHTS_0", 1)},
        {"NODE_MATRIX_TRS", "nodes[0]: has both matrix and translation, rotation or scale",
         [](Json& j) { j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}; j["nodes"][0]["scale"] = {1, 1, 1}; }},
        {"NODE_MATRIX_NON_TRS", "nodes[0].matrix: is not a translation, rotation and scale", set("/nodes/0/matrix", std::vector<double>(16, 0.0))},
        {"NODE_MATRIX_NON_TRS", "nodes[0].matrix: is not a translation, rotation and scale",  // a shear
         set("/nodes/0/matrix", {1, 0, 0, 0, 0.5, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1})},
        {"NODE_MATRIX_NON_TRS", "nodes[0].matrix: is not a translation, rotation and scale",  // a projection row
         set("/nodes/0/matrix", {1, 0, 0, 0.1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1})},
        {"UNSATISFIED_DEPENDENCY", "nodes[1]: has a skin but no mesh",
         [](Json& j) { j["skins"] = {{{"joints", {0}}}}; j["nodes"][1]["skin"] = 0; }},
        {"UNRESOLVED_REFERENCE", "materials[0].extensions.KHR_materials_clearcoat.clearcoatTexture.index: textures[9] out of range",
         [](Json& j) {
             j["extensionsUsed"] = {"KHR_materials_clearcoat"};
             j["materials"][0]["extensions"] = {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1}, {"clearcoatTexture", {{"index", 9}}}}}};
         }},
        {"VALUE_NOT_IN_RANGE", "nodes[0].rotation: element 3 is outside [-1, 1]", set("/nodes/0/rotation", {0, 0, 0, 2})},
        {"ROTATION_NON_UNIT", "nodes[0].rotation: is not a unit quaternion", set("/nodes/0/rotation", {0, 0, 0.5, 0.5})},
        {"ACCESSOR_NORMALIZED_INVALID", "accessors[1]: is normalized, but not of (unsigned) bytes or shorts", set("/accessors/1/normalized", true)},
        {"MESH_PRIMITIVE_INDICES_ACCESSOR_WITH_BYTESTRIDE",
         "meshes[0].primitives[0].indices: accessors[2]: its bufferView has a byteStride, which index data may not have",
         set("/bufferViews/2/byteStride", 4)},
        // bufferViews and accessor layout
        {"TYPE_MISMATCH", "bufferViews[0].target: is not an integer", set("/bufferViews/0/target", "ARRAY_BUFFER")},
        {"VALUE_MULTIPLE_OF", "bufferViews[4].byteStride: 14 is not a multiple of 4 in [4, 252]",
         [](Json& j) { j["bufferViews"].push_back({{"buffer", 0}, {"byteLength", 28}, {"byteStride", 14}}); }},
        {"UNSATISFIED_DEPENDENCY", "accessors[0]: has a byteOffset but no bufferView",
         [](Json& j) { j["accessors"][0].erase("bufferView"); j["accessors"][0]["byteOffset"] = 0; }},
        {"ACCESSOR_OFFSET_ALIGNMENT", "accessors[1]: byteOffset 2 (302 in its buffer) is not a multiple of its component size 4",
         [](Json& j) { j["accessors"][1]["byteOffset"] = 2; j["accessors"][1]["count"] = 24; }},
        {"ACCESSOR_TOTAL_OFFSET_ALIGNMENT", "accessors[1]: byteOffset 0 (302 in its buffer) is not a multiple of its component size 4",
         [](Json& j) { j["bufferViews"][1]["byteOffset"] = 302; j["bufferViews"][1]["byteLength"] = 298; j["accessors"][1]["count"] = 24; }},
        {"MESH_PRIMITIVE_ACCESSOR_WITHOUT_BYTESTRIDE", "meshes[0].primitives[0].attributes.NORMAL: bufferViews[0] holds 2 vertex accessors but has no byteStride",
         set("/accessors/1/bufferView", 0)},
        // animation channels (the sampler's accessors hold implicit zeros)
        {"ANIMATION_DUPLICATE_TARGETS", "animations[0].channels[1].target: animates nodes[0] translation as channels[0] does",
         [](Json& j) { animate(j, {{0, "translation"}, {0, "translation"}}); }},
        {"ANIMATION_CHANNEL_TARGET_NODE_MATRIX", "animations[0].channels[0].target: animates the rotation of nodes[0], which has a matrix",
         [](Json& j) {
             j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
             animate(j, {{0, "rotation"}});
         }},
        {"ANIMATION_CHANNEL_TARGET_NODE_WEIGHTS_NO_MORPHS",
         "animations[0].channels[0].target: animates the weights of nodes[0], whose mesh has no morph targets",
         [](Json& j) { animate(j, {{0, "weights"}}); }},
        // a non-root scene node whose root another scene lists: which scene shows it is a guess
        {"SCENE_NON_ROOT_NODE", "scenes[0].nodes[0]: nodes[0] is not a root (a child of nodes[2])",
         [](Json& j) {
             j["nodes"].push_back({{"name", "parent"}, {"children", {0}}});
             j["scenes"].push_back({{"nodes", {2}}});
         }},
    };
    std::vector<std::unique_ptr<BadCase>> runs;
    for (const SchemaCase& k : cases) {
        const std::string label = std::string(k.code) + ": " + k.fragment;
        INFO(label);
        runs.push_back(std::make_unique<BadCase>());
        Model m = passThroughModel();
        k.edit(m.json);
        runs.back()->gltf(m);
        runs.back()->fails(2, std::string("model.gltf: ") + k.fragment);
    }
    checkInputCodes(runs, cases);
}

TEST_CASE("bad input: an animation input accessor without min/max gets them from the data") {
    BadCase c;
    Model m = passThroughModel();
    int times = m.floats({0.0f, 1.0f}, "SCALAR", 0);
    int moves = m.floats({0, 0, 0, 1, 0, 0}, "VEC3", 0);
    Json sampler = {{"input", times}, {"output", moves}};
    Json channel = {{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}};
    m.json["animations"] = Json::array({Json{{"samplers", Json::array({sampler})}, {"channels", Json::array({channel})}}});
    c.gltf(m);
    std::vector<Validation> v = validate(std::vector<std::string>{c.input});
    if (!v.empty()) CHECK_MESSAGE(v[0].codes.count("ANIMATION_SAMPLER_INPUT_ACCESSOR_WITHOUT_BOUNDS"), v[0].text);
    c.succeeds();
}

TEST_CASE("bad input: TRS matrices as exporters write them are accepted (NODE_MATRIX_NON_TRS is not over-eager)") {
    // Rotations about a tilted axis, scales (one mirrored), translations, in single precision.
    for (int k = 0; k < 6; ++k) {
        BadCase c;
        Model m = passThroughModel();
        double angle = 0.3 + 1.1 * k, ax = 0.48, ay = 0.6, az = 0.64;  // a unit axis
        double x = ax * std::sin(angle / 2), y = ay * std::sin(angle / 2), z = az * std::sin(angle / 2), w = std::cos(angle / 2);
        double sc[3] = {k == 3 ? -2.0 : 2.0, 0.001 + k, 0.5};
        double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y), 2 * (x * y - w * z), 1 - 2 * (x * x + z * z),
                       2 * (y * z + w * x),     2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)};
        Json matrix = Json::array();
        for (int col = 0; col < 3; ++col) {
            for (int row = 0; row < 3; ++row) matrix.push_back(float(r[3 * col + row] * sc[col]));
            matrix.push_back(0);
        }
        for (double t : {3.0 * k, -7.25, 1e3 * k}) matrix.push_back(float(t));
        matrix.push_back(1);
        m.json["nodes"][0]["matrix"] = matrix;
        c.gltf(m);
        std::vector<Validation> v = validate(std::vector<std::string>{c.input});
        if (!v.empty()) CHECK_MESSAGE(v[0].errors == 0, v[0].text);
        c.succeeds();
    }
}

TEST_CASE("bad input: lossless schema repairs give an output without validator errors") {
    auto set = [](const char* pointer, Json value) {
        return [p = Json::json_pointer(pointer), value](Json& j) { j[p] = value; };
    };
    std::vector<SchemaCase> cases = {
        {"DUPLICATE_ELEMENTS", "extensionsUsed: lists a name twice; listed once", set("/extensionsUsed", {"KHR_texture_transform", "KHR_texture_transform"})},
        {"DUPLICATE_ELEMENTS", "extensionsUsed: lists a name twice; listed once", set("/extensionsUsed", {"MSFT_lod", "MSFT_lod"})},
        {"DUPLICATE_ELEMENTS", "extensionsRequired: lists a name twice; listed once",
         [](Json& j) { j["extensionsUsed"] = {"KHR_texture_transform"}; j["extensionsRequired"] = {"KHR_texture_transform", "KHR_texture_transform"}; }},
        {"UNDECLARED_EXTENSION", "extensionsUsed: lacks EXT_foo, which the document uses; added", set("/nodes/0/extensions", {{"EXT_foo", Json::object()}})},
        {"UNDECLARED_EXTENSION", "extensionsUsed: lacks KHR_materials_unlit, which the document uses; added",
         set("/materials/0/extensions", {{"KHR_materials_unlit", Json::object()}})},
        {"UNDECLARED_EXTENSION", "extensionsUsed: lacks KHR_lights_punctual, which the document uses; added",
         set("/extensions", {{"KHR_lights_punctual", {{"lights", {{{"type", "point"}}}}}}})},
        {"UNDECLARED_EXTENSION", "extensionsUsed: lacks KHR_texture_transform, which the document uses; added",
         set("/materials/0/pbrMetallicRoughness/baseColorTexture/extensions", {{"KHR_texture_transform", {{"scale", {2, 2}}}}})},
        {"DUPLICATE_ELEMENTS", "scenes[0].nodes: lists a node twice; listed once", set("/scenes/0/nodes", {0, 1, 0})},
        {"EMPTY_ENTITY", "", set("/scenes/0/nodes", Json::array())},
        {"EMPTY_ENTITY", "", [](Json& j) { j["scenes"] = Json::array(); j.erase("scene"); }},
        {"EMPTY_ENTITY", "", set("/extensionsUsed", Json::array())},
        {"EMPTY_ENTITY", "", set("/nodes/0/children", Json::array())},
        {"EMPTY_ENTITY", "", set("/meshes/0/weights", Json::array())},
        {"EMPTY_ENTITY", "", set("/nodes/0/weights", Json::array())},
        {"EMPTY_ENTITY", "", [](Json& j) { j["cameras"] = Json::array(); j["nodes"][1].erase("camera"); }},
        {"EMPTY_ENTITY", "", [](Json& j) { j["samplers"] = Json::array(); j["textures"][0].erase("sampler"); }},
        {"EMPTY_ENTITY", "", [](Json& j) { j["materials"] = Json::array(); j["meshes"][0]["primitives"][0].erase("material"); }},
        {"EMPTY_ENTITY", "", set("/skins", Json::array())},
        // Kenney's craft_speederD: the scene lists the mesh node, not the "tmpParent" above it
        {"SCENE_NON_ROOT_NODE", "scenes[0].nodes: nodes[0] is not a root, and no scene lists its root; detached from its parent nodes[2]",
         [](Json& j) { j["nodes"].push_back({{"name", "tmpParent"}, {"children", {0}}}); }},
        {"SCENE_NON_ROOT_NODE", "scenes[0].nodes: nodes[0] is not a root, and its root nodes[2] is listed; entry dropped",
         [](Json& j) {
             j["nodes"].push_back({{"name", "parent"}, {"children", {0}}});
             j["scenes"][0]["nodes"] = {0, 1, 2};
         }},
        {"VALUE_NOT_IN_RANGE", "bufferViews[0]: byteStride 0 dropped (tightly packed)", set("/bufferViews/0/byteStride", 0)},
        // accessor bounds are derived from the data
        {"MESH_PRIMITIVE_POSITION_ACCESSOR_WITHOUT_BOUNDS", "accessors[0]: min/max missing; taken from the data",
         [](Json& j) { j["accessors"][0].erase("min"); j["accessors"][0].erase("max"); }},
        {"ARRAY_LENGTH_NOT_IN_LIST", "accessors[0]: min/max disagree with the data; taken from the data", set("/accessors/0/min", {0, 0})},
        {"ACCESSOR_ELEMENT_OUT_OF_MAX_BOUND", "accessors[0]: min/max disagree with the data; taken from the data", set("/accessors/0/max", {1, 1, 0})},
        {"ACCESSOR_MIN_MISMATCH", "accessors[1]: min/max disagree with the data; taken from the data",
         [](Json& j) { j["accessors"][1]["min"] = {-1, -1, -1}; j["accessors"][1]["max"] = {1, 1, 1}; }},
    };
    std::vector<std::unique_ptr<BadCase>> runs;
    for (const SchemaCase& k : cases) {
        const std::string label = std::string(k.code) + ": " + k.fragment;
        INFO(label);
        runs.push_back(std::make_unique<BadCase>());
        BadCase& c = *runs.back();
        Model m = passThroughModel();
        k.edit(m.json);
        c.gltf(m);
        c.succeeds();
        // The repair says what it did (a warning; empty arrays are dropped silently).
        Run r = c.run("--levels 1 -o " + quote(c.tmp / "out.glb"));
        CHECK(r.code == 0);
        if (*k.fragment) CHECK_MESSAGE(r.out.find(std::string("model.gltf: ") + k.fragment) != std::string::npos, r.out);
        fs::remove(c.tmp / "out.glb");
    }
    checkInputCodes(runs, cases);
}
