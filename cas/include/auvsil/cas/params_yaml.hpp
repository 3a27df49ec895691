// Loading CasParams from YAML: config/cas/cas.yaml, then the scenario's `cas` block on top
// (any key of cas.yaml may appear there; table 11.1's keys normally do). Keys ending in _deg
// or _degps are degrees and converted to radians once here. Unknown keys, wrong types and
// out-of-range values throw ParamError naming the source, the key and the allowed range.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include "auvsil/cas/params.hpp"

namespace auvsil::cas {

// Applies the keys of `node` (a map) to `params`. source names the file for messages.
void apply_yaml(const YAML::Node& node, const std::string& source, CasParams& params);

// cas.yaml (required) and, when scenario_path is not empty, the scenario's `cas` block.
CasParams load_params(const std::string& cas_yaml_path, const std::string& scenario_path);

// Every key the loader accepts (for --help and docs).
std::string params_keys();

}  // namespace auvsil::cas
