// The settings of a run and of each mesh in layers (config.h): one table of keys, each with its
// LodOptions field, the layers that may set it (a whole-file key only in "defaults" and on the
// command line), and how to read it from JSON.
#include "config.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>

namespace gltflod {
namespace {

// Why a value does not fit, or "" when it does.
using Parse = std::string (*)(LodOptions&, const Json&);
using Get = Json (*)(const LodOptions&);
using Copy = void (*)(LodOptions&, const LodOptions&);

struct Key {
    const char* name;
    bool per_mesh;  // may appear in a "meshes" rule and in a hint
    Parse parse;
    Get get;
    Copy copy;
};

bool asUint(const Json& v, uint32_t* out) {
    if (!v.is_number_integer() || v.get<int64_t>() < 0 || v.get<int64_t>() > int64_t(UINT32_MAX)) return false;
    *out = uint32_t(v.get<int64_t>());
    return true;
}
bool asInt(const Json& v, int* out) {
    uint32_t u;
    if (!asUint(v, &u) || u > 1000000) return false;
    *out = int(u);
    return true;
}
bool asFloat(const Json& v, float* out) {
    if (!v.is_number() || !std::isfinite(v.get<double>())) return false;
    *out = float(v.get<double>());
    return true;
}
bool asString(const Json& v, std::string* out) {
    if (!v.is_string()) return false;
    *out = v.get<std::string>();
    return true;
}
bool asBool(const Json& v, bool* out) {
    if (!v.is_boolean()) return false;
    *out = v.get<bool>();
    return true;
}
template <typename T, typename F>
bool asList(const Json& v, std::vector<T>* out, F one) {
    if (!v.is_array() || v.empty()) return false;
    out->clear();
    for (const Json& e : v) {
        T x;
        if (!one(e, &x)) return false;
        out->push_back(x);
    }
    return true;
}
bool asFloats(const Json& v, std::vector<float>* out) { return asList(v, out, asFloat); }
bool asUints(const Json& v, std::vector<uint32_t>* out) { return asList(v, out, asUint); }

// Values as the report shows them: floats at float precision (0.4, not 0.4000000059604645).
double shortest(float f) {
    char text[32];
    snprintf(text, sizeof(text), "%.7g", double(f));
    return strtod(text, nullptr);
}
template <typename T>
Json toJson(const T& v) {
    return Json(v);
}
Json toJson(const float& v) { return Json(shortest(v)); }
Json toJson(const std::vector<float>& v) {
    Json out = Json::array();
    for (float f : v) out.push_back(shortest(f));
    return out;
}

#define GLTFLOD_KEY(key, per_mesh, member, conv, what)                                                   \
    Key {                                                                                                \
        key, per_mesh, [](LodOptions& o, const Json& v) -> std::string { return conv(v, &o.member) ? "" : what; }, \
            [](const LodOptions& o) { return toJson(o.member); },                                          \
            [](LodOptions& d, const LodOptions& s) { d.member = s.member; }                              \
    }

const std::vector<Key>& keys() {
    static const std::vector<Key> table = {
        GLTFLOD_KEY("levels", true, levels, asUint, "a whole number"),
        GLTFLOD_KEY("ratio", true, ratio, asFloat, "a number"),
        GLTFLOD_KEY("ratios", true, ratios, asFloats, "a non-empty array of numbers"),
        GLTFLOD_KEY("triangles", true, triangles, asUints, "a non-empty array of whole numbers"),
        GLTFLOD_KEY("max_error", true, max_error, asFloat, "a number"),
        GLTFLOD_KEY("max_error_ratio", true, max_error_ratio, asFloat, "a number"),
        GLTFLOD_KEY("min_triangles", true, min_triangles, asUint, "a whole number"),
        GLTFLOD_KEY("lambda", true, simplify.lambda, asFloat, "a number"),
        GLTFLOD_KEY("lock_border", true, simplify.lock_border, asBool, "true or false"),
        GLTFLOD_KEY("foldover_angle", true, simplify.foldover_angle_deg, asFloat, "a number"),
        GLTFLOD_KEY("keep_seams", true, keep_seams, asBool, "true or false"),
        GLTFLOD_KEY("pixel_error", false, pixel_error, asFloat, "a number"),
        GLTFLOD_KEY("viewport_height", false, viewport_height, asUint, "a whole number"),
        GLTFLOD_KEY("share_vertices", false, share_vertices, asBool, "true or false"),
        GLTFLOD_KEY("emit", false, emit, asString, "\"msft_lod\", \"nodes\" or \"files\""),
        GLTFLOD_KEY("existing_lods", false, existing_lods, asString, "\"keep\", \"rebuild\" or \"merge\""),
        GLTFLOD_KEY("draco", false, draco, asBool, "true or false"),
        GLTFLOD_KEY("draco_fallback", false, draco_fallback, asBool, "true or false"),
        GLTFLOD_KEY("draco_position_bits", false, draco_position_bits, asInt, "a whole number"),
        GLTFLOD_KEY("draco_normal_bits", false, draco_normal_bits, asInt, "a whole number"),
        GLTFLOD_KEY("draco_texcoord_bits", false, draco_texcoord_bits, asInt, "a whole number"),
        GLTFLOD_KEY("draco_color_bits", false, draco_color_bits, asInt, "a whole number"),
        GLTFLOD_KEY("draco_generic_bits", false, draco_generic_bits, asInt, "a whole number"),
        GLTFLOD_KEY("draco_speed", false, draco_speed, asInt, "a whole number"),
        GLTFLOD_KEY("meshopt", false, meshopt, asBool, "true or false"),
        GLTFLOD_KEY("quantize", false, quantize, asBool, "true or false"),
    };
    return table;
}
#undef GLTFLOD_KEY

const Key* findKey(const std::string& name) {
    for (const Key& k : keys())
        if (name == k.name) return &k;
    return nullptr;
}

// The level-target keys replace each other: a layer that sets levels or ratio drops the lower
// layers' ratios and triangles, and so on, so that the highest layer's way of asking wins.
void dropReplaced(Settings& s, const std::string& key, const std::string& source) {
    auto reset = [&](const char* name) {
        findKey(name)->copy(s.options, LodOptions{});
        s.sources[name] = source;
    };
    if (key == "levels" || key == "ratio") {
        s.options.ratios.clear();
        s.options.triangles.clear();
        s.sources["ratios"] = s.sources["triangles"] = source;
    } else if (key == "ratios") {
        reset("levels");
        reset("ratio");
        s.options.triangles.clear();
        s.sources["triangles"] = source;
    } else if (key == "triangles") {
        reset("levels");
        reset("ratio");
        s.options.ratios.clear();
        s.sources["ratios"] = source;
    }
}

// One layer of keys from a JSON object. `bad(key, why)` throws. Keys outside the table are
// reported by the caller; "match" and "skip" are the caller's too.
template <typename Bad>
void applyObject(Settings& s, const Json& obj, bool per_mesh_only, const std::string& source, Bad bad) {
    bool level_keys = obj.contains("levels") || obj.contains("ratio");
    if (level_keys + obj.contains("ratios") + obj.contains("triangles") > 1)
        bad("", "levels/ratio, ratios and triangles are three ways to ask for levels; give one");
    for (auto it = obj.begin(); it != obj.end(); ++it) {
        const Key* k = findKey(it.key());
        if (!k) continue;
        if (per_mesh_only && !k->per_mesh) bad(it.key(), "applies to the whole file; set it in \"defaults\" or on the command line");
        std::string why = k->parse(s.options, it.value());
        if (!why.empty()) bad(it.key(), "must be " + why);
        dropReplaced(s, it.key(), source);
        s.sources[it.key()] = source;
    }
}

[[noreturn]] void usageAt(const std::string& file, const std::string& object, const std::string& message) {
    fail(ErrorKind::Usage, file, object, message);
}

Json readConfig(const std::string& path) {
    std::vector<uint8_t> data;
    std::string why = readRegularFile(path, kMaxSmallFileBytes, "the config file limit", &data);
    if (!why.empty()) throw Error(ErrorKind::Input, why + " (the config file)");
    const char* text = reinterpret_cast<const char*>(data.data());
    return parseJsonText(path, text, text + data.size());
}

std::string keyPath(const std::string& object, const std::string& key) {
    return key.empty() ? object : object + "." + key;
}

}  // namespace

bool globMatch(const std::string& pattern, const std::string& name) {
    // Iterative with one backtrack point: the last '*'.
    size_t p = 0, n = 0, star = std::string::npos, mark = 0;
    while (n < name.size()) {
        if (p < pattern.size() && (pattern[p] == '?' || (pattern[p] != '*' && pattern[p] == name[n]))) {
            ++p;
            ++n;
        } else if (p < pattern.size() && pattern[p] == '*') {
            star = p++;
            mark = n;
        } else if (star != std::string::npos) {
            p = star + 1;
            n = ++mark;
        } else {
            return false;
        }
    }
    while (p < pattern.size() && pattern[p] == '*') ++p;
    return p == pattern.size();
}

ResolvedConfig resolveConfig(const LodOptions& options) {
    ResolvedConfig r;
    Settings& s = r.base;
    s.options = options;
    // The caller's values of keys it did not set are the built-in defaults.
    LodOptions builtin;
    for (const Key& k : keys()) {
        k.copy(s.options, builtin);
        s.sources[k.name] = "default";
    }
    r.path = options.config;
    if (!r.path.empty()) {
        Json cfg = readConfig(r.path);
        if (!cfg.is_object()) usageAt(r.path, "", "is not a JSON object");
        for (auto it = cfg.begin(); it != cfg.end(); ++it)
            if (it.key() != "version" && it.key() != "defaults" && it.key() != "meshes")
                usageAt(r.path, it.key(), "unknown key (known: version, defaults, meshes)");
        const Json* version = member(cfg, "version");
        if (!version) usageAt(r.path, "", "no \"version\" (this gltf-lod reads version 1)");
        if (!version->is_number_integer() || version->get<int64_t>() != 1) usageAt(r.path, "version", "must be 1");
        if (const Json* defaults = member(cfg, "defaults")) {
            if (!defaults->is_object()) usageAt(r.path, "defaults", "is not an object");
            for (auto it = defaults->begin(); it != defaults->end(); ++it)
                if (!findKey(it.key())) usageAt(r.path, keyPath("defaults", it.key()), "unknown key");
            applyObject(s, *defaults, false, "config defaults",
                        [&](const std::string& key, const std::string& why) { usageAt(r.path, keyPath("defaults", key), why); });
        }
        if (const Json* meshes = member(cfg, "meshes")) {
            if (!meshes->is_array()) usageAt(r.path, "meshes", "is not an array");
            for (size_t i = 0; i < meshes->size(); ++i) {
                const Json& rule = (*meshes)[i];
                std::string where = "meshes[" + std::to_string(i) + "]";
                if (!rule.is_object()) usageAt(r.path, where, "is not an object");
                for (auto it = rule.begin(); it != rule.end(); ++it)
                    if (it.key() != "match" && it.key() != "skip" && !findKey(it.key())) usageAt(r.path, keyPath(where, it.key()), "unknown key");
                const Json* match = member(rule, "match");
                if (!match || !match->is_string()) usageAt(r.path, keyPath(where, "match"), "must be a string (a glob on the mesh name)");
                if (const Json* skip = member(rule, "skip"))
                    if (!skip->is_boolean()) usageAt(r.path, keyPath(where, "skip"), "must be true or false");
                Settings probe;  // checks the values now, so that a bad rule fails before any file is read
                applyObject(probe, rule, true, where,
                            [&](const std::string& key, const std::string& why) { usageAt(r.path, keyPath(where, key), why); });
            }
            r.rules = *meshes;
        }
    }
    std::vector<std::string> set_keys = options.set_keys;
    if (set_keys.empty())  // a caller that names none set every field that is not the built-in default
        for (const Key& k : keys())
            if (k.get(options) != k.get(builtin)) set_keys.push_back(k.name);
    for (const std::string& key : set_keys) {
        const Key* k = findKey(key);
        if (!k) fail(ErrorKind::Usage, "", "", "no setting " + key);
        k->copy(s.options, options);
        dropReplaced(s, key, "command line");
        s.sources[key] = "command line";
    }
    if (s.options.levels == 0 && s.options.ratios.empty() && s.options.triangles.empty()) s.skip = true;
    return r;
}

namespace {
// The name rules match: the mesh's, or its first node's when it has none.
std::string ruleLabel(const Document& doc, size_t m, int64_t node) {
    const Json* nodes = member(doc.json, "nodes");
    const Json* node_json = node >= 0 && nodes ? &(*nodes)[size_t(node)] : nullptr;
    const Json* name = member(doc.json["meshes"][m], "name");
    if (!name || !name->is_string()) name = node_json ? member(*node_json, "name") : nullptr;
    return name && name->is_string() ? name->get<std::string>() : "";
}
}  // namespace

std::vector<std::string> unmatchedRuleWarnings(const ResolvedConfig& config, const Document& doc,
                                               const std::vector<int64_t>& first_node) {
    std::vector<std::string> out;
    for (size_t i = 0; i < config.rules.size(); ++i) {
        const std::string pattern = config.rules[i]["match"].get<std::string>();
        bool matched = false;
        for (size_t m = 0; m < first_node.size() && !matched; ++m)
            matched = first_node[m] >= 0 && globMatch(pattern, ruleLabel(doc, m, first_node[m]));
        if (!matched)
            out.push_back(located(config.path, "meshes[" + std::to_string(i) + "]",
                                  "\"match\": \"" + pattern + "\" matches no mesh of " + doc.path));
    }
    return out;
}

Settings meshSettings(const ResolvedConfig& config, const Document& doc, size_t m, int64_t node) {
    Settings s = config.base;
    // The run's skip comes only from levels 0 (--levels 0, config defaults): re-derived at the
    // end from the levels in effect, so that a rule or hint that sets levels still gets them.
    s.skip = false;
    const Json& mesh = doc.json["meshes"][m];
    const Json* nodes = member(doc.json, "nodes");
    const Json* node_json = node >= 0 && nodes ? &(*nodes)[size_t(node)] : nullptr;
    std::string label = ruleLabel(doc, m, node);
    auto applySkip = [&](const Json& obj, const std::string& source) {
        if (const Json* skip = member(obj, "skip")) {
            s.skip = skip->get<bool>();
            s.sources["skip"] = source;
        }
        if (const Json* levels = member(obj, "levels"))
            if (levels->is_number_integer() && levels->get<int64_t>() == 0) {
                s.skip = true;
                s.sources["skip"] = source;
            }
    };
    for (size_t i = 0; i < config.rules.size(); ++i) {
            const Json& rule = config.rules[i];
            if (!globMatch(rule["match"].get<std::string>(), label)) continue;
            std::string source = "config meshes[" + std::to_string(i) + "]";
            applyObject(s, rule, true, source, [&](const std::string& key, const std::string& why) -> void {
                usageAt(config.path, keyPath("meshes[" + std::to_string(i) + "]", key), why);
            });
            applySkip(rule, source);
        }
    if (!s.options.ignore_extras) {
        auto hint = [&](const Json* owner, const std::string& object) {
            const Json* extras = owner ? member(*owner, "extras") : nullptr;
            const Json* h = extras ? member(*extras, "gltf-lod") : nullptr;
            if (!h) return;
            std::string where = object + ".extras[\"gltf-lod\"]";
            if (!h->is_object()) fail(ErrorKind::Input, doc.path, where, "is not an object");
            for (auto it = h->begin(); it != h->end(); ++it)
                if (it.key() != "skip" && !findKey(it.key())) fail(ErrorKind::Input, doc.path, keyPath(where, it.key()), "unknown key");
            if (const Json* skip = member(*h, "skip"))
                if (!skip->is_boolean()) fail(ErrorKind::Input, doc.path, keyPath(where, "skip"), "must be true or false");
            std::string source = "extras " + object;
            applyObject(s, *h, true, source,
                        [&](const std::string& key, const std::string& why) -> void { fail(ErrorKind::Input, doc.path, keyPath(where, key), why); });
            applySkip(*h, source);
        };
        hint(&mesh, item("meshes", int64_t(m)));
        if (node_json) hint(node_json, item("nodes", node));
    }
    if (s.options.levels == 0 && s.options.ratios.empty() && s.options.triangles.empty()) s.skip = true;
    return s;
}

std::vector<SettingSource> reportedSettings(const Settings& s) {
    std::vector<SettingSource> out;
    auto add = [&](const std::string& key, const Json& value) {
        auto it = s.sources.find(key);
        out.push_back({key, value.dump(), it == s.sources.end() ? "default" : it->second});
    };
    if (s.skip) {
        add("skip", true);
        return out;
    }
    for (const Key& k : keys()) {
        if (!k.per_mesh) continue;
        std::string name = k.name;
        if ((name == "levels" || name == "ratio") && (!s.options.ratios.empty() || !s.options.triangles.empty())) continue;
        if (name == "ratios" && s.options.ratios.empty()) continue;
        if (name == "triangles" && s.options.triangles.empty()) continue;
        add(name, k.get(s.options));
    }
    return out;
}

}  // namespace gltflod
