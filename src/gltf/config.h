// Internal: the settings of a run and of each mesh, in layers (config.cpp). Lowest to highest:
// built-in defaults < the config's "defaults" < the command line (LodOptions::set_keys) < the
// config's "meshes" rules that match the mesh (in order, field by field) < the asset's
// extras["gltf-lod"] hints on the mesh, then on the first node showing it. Every key records which
// layer set it, for the report.
#pragma once

#include "document.h"

#include <map>
#include <string>
#include <vector>

namespace gltflod {

struct Settings {
    LodOptions options;
    std::map<std::string, std::string> sources;  // key -> "default", "config defaults", ...
    bool skip = false;
};

struct ResolvedConfig {
    Settings base;                 // defaults < config defaults < command line
    std::string path;              // the config file, "" when none
    Json rules = Json::array();    // its "meshes" array, checked
};

// Loads options.config (when set) and layers the settings of the whole run. Throws Error(Usage)
// naming the config file and the key for an unknown key, a wrong type or a missing version, and
// Error(Input) when the file cannot be read or is not JSON.
ResolvedConfig resolveConfig(const LodOptions& options);

// The settings of meshes[m]: the run's, then the matching rules, then the hints (unless
// options.ignore_extras). `node` is the first node showing the mesh (its name is matched when
// the mesh has none; its hints apply after the mesh's), -1 when none. Throws Error(Input) naming
// the file and the object for a hint of the wrong type or an unknown hint key.
Settings meshSettings(const ResolvedConfig& config, const Document& doc, size_t m, int64_t node);

// One warning for each "meshes" rule that matches none of the meshes nodes show (first_node[m]:
// the first node showing meshes[m], -1 when none), naming the config file, the rule and the input.
std::vector<std::string> unmatchedRuleWarnings(const ResolvedConfig& config, const Document& doc,
                                               const std::vector<int64_t>& first_node);

// The settings a mesh report shows: key, value (JSON text) and source, in a fixed key order;
// only the level-target keys in effect (triangles, or ratios, or levels and ratio).
std::vector<SettingSource> reportedSettings(const Settings& settings);

// Whole-name, case-sensitive glob: '*' any run of characters, '?' one character.
bool globMatch(const std::string& pattern, const std::string& name);

}  // namespace gltflod
