// The settings precedence (issue 23, point 5): defaults < config "defaults" < command line <
// config "meshes" rules < the mesh's extras["gltf-lod"] < its node's. Every layer gets a case in
// which it alone decides: each layer sets the same key to its own value, the layers are stacked
// one at a time, and the value in effect (and its reported source) must be the top layer's.
#include "config.h"
#include "document.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

using gltflod::Json;

namespace {

struct Layers {
    bool config_defaults = false, command_line = false, rule = false, mesh_hint = false, node_hint = false;
    bool ignore_extras = false;
};

// lambda per layer: built-in 1, config defaults 2, command line 3, rule 4, mesh hint 5, node hint 6.
// A second key, min_triangles, is set by the rule and the node only (30, 60), so a lower layer
// that overwrote a higher one would show in one of the two.
struct Outcome {
    float lambda;
    uint32_t min_triangles;
    std::string lambda_source;
};

Outcome resolve(const Layers& l, const char* mesh_name = "Rock_01") {
    std::string cfg_path = (std::filesystem::temp_directory_path() /
                            ("gltflod_precedence_" + std::to_string(::getpid()) + ".json")).string();
    Json cfg = {{"version", 1}};
    if (l.config_defaults) cfg["defaults"] = {{"lambda", 2.0}};
    if (l.rule) cfg["meshes"] = Json::array({Json{{"match", "Rock_*"}, {"lambda", 4.0}, {"min_triangles", 30}}});
    {
        std::ofstream out(cfg_path);
        out << cfg.dump();
    }
    gltflod::LodOptions o;
    o.config = cfg_path;
    if (l.command_line) {
        o.simplify.lambda = 3.0f;
        o.set_keys = {"lambda"};
    } else {
        o.set_keys = {"levels"};  // the command line set something else only
    }
    o.ignore_extras = l.ignore_extras;
    gltflod::ResolvedConfig rc = gltflod::resolveConfig(o);
    std::remove(cfg_path.c_str());

    gltflod::Document doc;
    doc.path = "scene.gltf";
    Json mesh = {{"name", mesh_name}, {"primitives", Json::array()}};
    if (l.mesh_hint) mesh["extras"]["gltf-lod"] = {{"lambda", 5.0}};
    Json node = {{"name", "n"}, {"mesh", 0}};
    if (l.node_hint) node["extras"]["gltf-lod"] = {{"lambda", 6.0}, {"min_triangles", 60}};
    doc.json = {{"asset", {{"version", "2.0"}}}, {"meshes", Json::array({mesh})}, {"nodes", Json::array({node})}};
    gltflod::Settings s = gltflod::meshSettings(rc, doc, 0, 0);
    return {s.options.simplify.lambda, s.options.min_triangles, s.sources["lambda"]};
}

}  // namespace

TEST_CASE("precedence: each layer alone decides over every layer below it") {
    Layers l;
    Outcome o = resolve(l);
    CHECK(o.lambda == 1.0f);
    CHECK(o.lambda_source == "default");
    CHECK(o.min_triangles == gltflod::LodOptions().min_triangles);

    l.config_defaults = true;
    o = resolve(l);
    CHECK(o.lambda == 2.0f);
    CHECK(o.lambda_source == "config defaults");

    l.command_line = true;
    o = resolve(l);
    CHECK(o.lambda == 3.0f);
    CHECK(o.lambda_source == "command line");

    l.rule = true;
    o = resolve(l);
    CHECK(o.lambda == 4.0f);
    CHECK(o.lambda_source == "config meshes[0]");
    CHECK(o.min_triangles == 30);
    // The rule matches by name only: another mesh keeps the command line's value.
    Outcome other = resolve(l, "Tree_01");
    CHECK(other.lambda == 3.0f);
    CHECK(other.min_triangles == gltflod::LodOptions().min_triangles);

    l.mesh_hint = true;
    o = resolve(l);
    CHECK(o.lambda == 5.0f);
    CHECK(o.lambda_source == "extras meshes[0]");
    CHECK(o.min_triangles == 30);  // the mesh hint does not set it: the rule's stays

    l.node_hint = true;
    o = resolve(l);
    CHECK(o.lambda == 6.0f);  // the node's hint over its mesh's
    CHECK(o.lambda_source == "extras nodes[0]");
    CHECK(o.min_triangles == 60);

    // --ignore-extras: both hints are gone, the rule decides again.
    l.ignore_extras = true;
    o = resolve(l);
    CHECK(o.lambda == 4.0f);
    CHECK(o.lambda_source == "config meshes[0]");
}

TEST_CASE("precedence: a lower layer never decides over a higher one it comes after") {
    // Each higher layer alone over the built-in default (the lower ones absent), so that a
    // layer applied in the wrong order cannot hide behind the one that would correct it.
    Layers only_node;
    only_node.node_hint = true;
    CHECK(resolve(only_node).lambda == 6.0f);
    Layers mesh_and_node;
    mesh_and_node.mesh_hint = mesh_and_node.node_hint = true;
    CHECK(resolve(mesh_and_node).lambda == 6.0f);
    Layers cl_and_defaults;
    cl_and_defaults.command_line = cl_and_defaults.config_defaults = true;
    CHECK(resolve(cl_and_defaults).lambda == 3.0f);
    Layers rule_and_cl;
    rule_and_cl.rule = rule_and_cl.command_line = true;
    CHECK(resolve(rule_and_cl).lambda == 4.0f);
    Layers hint_and_rule;
    hint_and_rule.mesh_hint = hint_and_rule.rule = true;
    CHECK(resolve(hint_and_rule).lambda == 5.0f);
}
