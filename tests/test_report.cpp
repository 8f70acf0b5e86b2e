// The --report JSON against docs/report.schema.json: a small validator of the JSON Schema subset
// the schema uses (type, enum, minimum, required, properties, additionalProperties, items, allOf,
// oneOf, $ref into $defs), then the fields a CI reads: schema_version, generator, input_bytes,
// per-level short flags, one error unit, the warning for config rules that match nothing, batch.
#include "e2e.h"

#include "gltflod.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace e2e;

namespace {

bool hasType(const Json& v, const std::string& type) {
    if (type == "object") return v.is_object();
    if (type == "array") return v.is_array();
    if (type == "string") return v.is_string();
    if (type == "boolean") return v.is_boolean();
    if (type == "integer") return v.is_number_integer();
    if (type == "number") return v.is_number();
    if (type == "null") return v.is_null();
    return false;
}

// Appends "where: why" for every violation of `schema` by `v` (root: the whole schema, for $ref).
void check(const Json& root, const Json& schema, const Json& v, const std::string& where, std::vector<std::string>& errors) {
    if (schema.is_boolean()) {
        if (!schema.get<bool>()) errors.push_back(where + ": not allowed");
        return;
    }
    for (auto it = schema.begin(); it != schema.end(); ++it) {
        const std::string& key = it.key();
        const Json& s = it.value();
        if (key == "$ref") {
            const std::string prefix = "#/$defs/";
            REQUIRE(s.get<std::string>().compare(0, prefix.size(), prefix) == 0);
            check(root, root["$defs"][s.get<std::string>().substr(prefix.size())], v, where, errors);
        } else if (key == "type") {
            bool ok = false;
            for (const Json& t : s.is_array() ? s : Json::array({s})) ok |= hasType(v, t.get<std::string>());
            if (!ok) errors.push_back(where + ": not of type " + s.dump());
        } else if (key == "enum") {
            if (std::find(s.begin(), s.end(), v) == s.end()) errors.push_back(where + ": " + v.dump() + " not in " + s.dump());
        } else if (key == "minimum") {
            if (v.is_number() && v.get<double>() < s.get<double>()) errors.push_back(where + ": below " + s.dump());
        } else if (key == "required") {
            if (v.is_object())
                for (const Json& r : s)
                    if (!v.contains(r.get<std::string>())) errors.push_back(where + ": no " + r.get<std::string>());
        } else if (key == "properties") {
            if (v.is_object())
                for (auto p = s.begin(); p != s.end(); ++p)
                    if (v.contains(p.key())) check(root, p.value(), v[p.key()], where + "." + p.key(), errors);
        } else if (key == "additionalProperties") {
            if (v.is_object())
                for (auto p = v.begin(); p != v.end(); ++p)
                    if (!schema.contains("properties") || !schema["properties"].contains(p.key()))
                        check(root, s, p.value(), where + "." + p.key(), errors);
        } else if (key == "items") {
            if (v.is_array())
                for (size_t i = 0; i < v.size(); ++i) check(root, s, v[i], where + "[" + std::to_string(i) + "]", errors);
        } else if (key == "allOf") {
            for (const Json& sub : s) check(root, sub, v, where, errors);
        } else if (key == "oneOf") {
            size_t matches = 0;
            std::string why;
            for (const Json& sub : s) {
                std::vector<std::string> e;
                check(root, sub, v, where, e);
                if (e.empty()) ++matches;
                else why += (why.empty() ? "" : "; ") + e.front();
            }
            if (matches != 1) errors.push_back(where + ": matches " + std::to_string(matches) + " of oneOf (" + why + ")");
        } else {
            // Annotations only; anything else would be a keyword this validator does not know.
            bool annotation = key == "$schema" || key == "$id" || key == "$defs" || key == "title" || key == "description";
            if (!annotation) errors.push_back(where + ": the test's validator does not know the keyword " + key);
        }
    }
}

const Json& schema() {
    static const Json s = Json::parse(readBytes(std::string(GLTFLOD_TESTS_DIR) + "/../docs/report.schema.json"));
    return s;
}

std::vector<std::string> violations(const Json& report) {
    std::vector<std::string> errors;
    check(schema(), schema(), report, "report", errors);
    return errors;
}

std::string joined(const std::vector<std::string>& v) {
    std::string s;
    for (const std::string& x : v) s += x + "\n";
    return s;
}

}  // namespace

TEST_CASE("report: the schema's own validator catches what it should") {
    Json ok = {{"schema_version", 1}, {"generator", "gltf-lod 0.1.0"}, {"input", "a.glb"}, {"output", "b.glb"}, {"error", "x"}, {"exit_code", 2}};
    CHECK(violations(Json::array({ok})).empty());
    Json wrong = ok;
    wrong["exit_code"] = "2";
    CHECK(!violations(Json::array({wrong})).empty());
    Json missing = ok;
    missing.erase("schema_version");
    CHECK(!violations(Json::array({missing})).empty());
    CHECK(!violations(Json::object()).empty());
}

namespace {
Json reportOf(const std::string& args, Run* run = nullptr) {
    TempDir dir;
    Run r = runCli(args + " --report " + quote(dir / "r.json"));
    if (run) *run = r;
    REQUIRE_MESSAGE(r.code == 0, r.out);
    return Json::parse(readBytes(dir / "r.json"));
}

// two_materials.gltf in `dir` (with its .bin), `edit` applied to its JSON.
template <typename F>
std::string editedSample(const TempDir& dir, F edit) {
    Json j = Json::parse(readBytes(sample("two_materials.gltf")));
    edit(j);
    writeBytes(dir / "scene.gltf", j.dump());
    fs::copy_file(sample("two_materials.bin"), dir / "two_materials.bin");
    return dir / "scene.gltf";
}
}  // namespace

TEST_CASE("report: every sample's report follows docs/report.schema.json, with schema_version and generator") {
    if (!samplesPresent()) return;
    TempDir dir;
    for (const std::string& s : sampleFiles()) {
        Json j = reportOf(quote(sample(s.c_str())) + " -q -o " + quote(dir / "o.glb"));
        CHECK_MESSAGE(violations(j).empty(), s << ":\n" << joined(violations(j)));
        CHECK(j["schema_version"] == gltflod::kReportSchemaVersion);
        CHECK(j["generator"] == std::string("gltf-lod ") + gltflod::kVersion);
        for (const Json& m : j["meshes"])
            for (const Json& l : m["levels"]) {
                // The unit of --max-error: no kept level above the cap (default 0.05).
                CHECK_MESSAGE(l["error"].get<double>() <= 0.05 + 1e-6, s << " " << m["name"] << " lod" << l["level"]);
                CHECK(l["short"] == (l["triangles"].get<double>() > 1.1 * l["target"].get<double>()));
            }
    }
}

TEST_CASE("report: input_bytes counts the .gltf, its .bin and its images") {
    if (!samplesPresent()) return;
    TempDir dir;
    std::string input = editedSample(dir, [](Json& j) { j["images"] = Json::array({{{"uri", "tex.png"}}}); });
    writeBytes(dir / "tex.png", std::string(1000, 'x'));  // never decoded
    Json j = reportOf(quote(input) + " -q -o " + quote(dir / "o.glb"));
    uint64_t expected = fs::file_size(input) + fs::file_size(dir / "two_materials.bin") + 1000;
    CHECK(j["input_bytes"].get<uint64_t>() == expected);
}

TEST_CASE("report: error is relative to the scene's diagonal, error_mesh_units beside it") {
    if (!samplesPresent()) return;
    TempDir dir;
    // The mesh twice, the second copy 30 units away along x: the scene's diagonal is
    // |(32, 0.196, 2)| = 32.06 in mesh units (x from -1 to 31; min/max of the two POSITION
    // accessors), the mesh's 2.83.
    std::string input = editedSample(dir, [](Json& j) {
        j["nodes"] = Json::array({{{"mesh", 0}}, {{"mesh", 0}, {"translation", {30.0, 0.0, 0.0}}}});
        j["scenes"] = Json::array({{{"nodes", {0, 1}}}});
    });
    Json j = reportOf(quote(input) + " -q --max-error 0 -o " + quote(dir / "o.glb"));
    REQUIRE(j["meshes"].size() == 1);
    double scene_diagonal = std::sqrt(32.0 * 32.0 + 0.1960919 * 0.1960919 + 2.0 * 2.0);
    REQUIRE(!j["meshes"][0]["levels"].empty());
    for (const Json& l : j["meshes"][0]["levels"]) {
        double mesh_units = l["error_mesh_units"].get<double>();
        CHECK(mesh_units > 0);
        CHECK(l["error"].get<double>() == doctest::Approx(mesh_units / scene_diagonal).epsilon(1e-3));
    }
}

TEST_CASE("report: a level that misses its target by more than 10 % is flagged short, with the reason") {
    if (!samplesPresent()) return;
    TempDir dir;
    // The unwelded bevelled cube's per-corner tangents are seams: the greedy run stops at 72
    // triangles, far above 1 % of its 1196.
    Json j = reportOf(quote(sample("bevel_cube_unwelded.glb")) + " -q --max-error 0 --max-error-ratio 0 --min-triangles 1 --ratios 0.5,0.01 -o " +
                      quote(dir / "o.glb"));
    CHECK(violations(j).empty());
    bool any_short = false;
    for (const Json& m : j["meshes"])
        for (const Json& l : m["levels"]) {
            bool over = l["triangles"].get<double>() > 1.1 * l["target"].get<double>();
            CHECK(l["short"] == over);
            CHECK(l.contains("short_reason") == over);
            if (over) {
                any_short = true;
                CHECK(l["short_reason"] == "seams");
            }
        }
    CHECK(any_short);
}

TEST_CASE("report: a config rule that matches no mesh is a warning naming the config, the rule and the input") {
    if (!samplesPresent()) return;
    TempDir dir;
    writeBytes(dir / "lod.json", R"({"version":1,"meshes":[{"match":"*","levels":2},{"match":"SM_NoSuchMesh_*","levels":1}]})");
    Run run;
    Json j = reportOf(quote(sample("uv_sphere.glb")) + " --config " + quote(dir / "lod.json") + " -o " + quote(dir / "o.glb"), &run);
    std::string warning = dir / "lod.json" + ": meshes[1]: \"match\": \"SM_NoSuchMesh_*\" matches no mesh of " + sample("uv_sphere.glb");
    CHECK(run.out.find("Warning: " + warning) != std::string::npos);
    CHECK(std::find(j["warnings"].begin(), j["warnings"].end(), Json(warning)) != j["warnings"].end());
    CHECK(run.out.find("meshes[0]: \"match\"") == std::string::npos);
}

TEST_CASE("report: a batch's array follows the schema, failed entries included") {
    if (!samplesPresent()) return;
    TempDir dir;
    writeBytes(dir / "corrupt.glb", std::string("glTF\x02\0\0\0", 8) + "truncated");
    fs::create_directories(dir.path / "out");
    Run r = runCli("-q " + quote(sample("uv_sphere.glb")) + " " + quote(dir / "corrupt.glb") + " " + quote(sample("two_materials.gltf")) +
                   " --out-dir " + quote(dir / "out") + " --report " + quote(dir / "r.json"));
    CHECK(r.code == 2);
    Json j = Json::parse(readBytes(dir / "r.json"));
    REQUIRE(j.size() == 3);
    CHECK_MESSAGE(violations(j).empty(), joined(violations(j)));
    for (const Json& f : j) {
        CHECK(f["schema_version"] == gltflod::kReportSchemaVersion);
        CHECK(f["generator"] == std::string("gltf-lod ") + gltflod::kVersion);
    }
    CHECK(j[2]["input_bytes"].get<uint64_t>() == fs::file_size(sample("two_materials.gltf")) + fs::file_size(sample("two_materials.bin")));
}

TEST_CASE("report: a run from stdin to stdout follows the schema, naming both -, with the input's bytes") {
    if (!samplesPresent()) return;
    TempDir dir;
    const std::string input = sample("uv_sphere.glb");
    Run r = runShell("( " + quote(GLTFLOD_CLI_PATH) + " - -o - -q --report " + quote(dir / "r.json") + " < " + quote(input) + " > " +
                     quote(dir / "o.glb") + " )");
    REQUIRE_MESSAGE(r.code == 0, r.out);
    Json j = Json::parse(readBytes(dir / "r.json"));
    CHECK_MESSAGE(violations(j).empty(), joined(violations(j)));
    CHECK(j["input"] == "-");
    CHECK(j["output"] == "-");
    CHECK(j["input_bytes"] == readBytes(input).size());
    CHECK(j["output_bytes"] == readBytes(dir / "o.glb").size());
}

TEST_CASE("report: --existing-lods merge lists the merged levels within the schema") {
    if (!samplesPresent()) return;
    TempDir dir;
    // Plane_LOD0 and a sibling Plane_LOD1 showing the same mesh (its error is 0).
    std::string input = editedSample(dir, [](Json& j) {
        j["nodes"][0]["name"] = "Plane_LOD0";
        Json level = j["nodes"][0];
        level["name"] = "Plane_LOD1";
        j["nodes"].push_back(level);
        j["scenes"][0]["nodes"].push_back(1);
    });
    Json j = reportOf(quote(input) + " -q --existing-lods merge -o " + quote(dir / "o.glb"));
    CHECK_MESSAGE(violations(j).empty(), joined(violations(j)));
    REQUIRE(j["meshes"].size() == 1);
    const Json& m = j["meshes"][0];
    CHECK(m["merged"] == true);
    REQUIRE(m["levels"].size() == 1);
    CHECK(m["levels"][0]["node"] == "Plane_LOD1");
    CHECK(m["levels"][0]["triangles"] == m["triangles"]);
    CHECK(m["levels"][0]["error_mesh_units"].get<double>() <= 1e-6);
}
