// Vehicle files (config/vehicle/hugin1000.yaml, config/gnc/design_model.yaml) read into
// VehicleParams, validated and converted to SI.
#pragma once

#include <string>

#include "auvsil/config/yaml.hpp"
#include "auvsil/vehicle/params.hpp"

namespace auvsil::vehicle {

// Reads and validates a vehicle file; throws runtime::ConfigError naming file, key and range.
// `overrides` (same layout as the file: a scenario's `plant:` block, or gnc's design-model
// overrides) replaces keys first.
VehicleParams load_vehicle(const std::string& path, const YAML::Node& overrides = YAML::Node());
// Same from a parsed document.
VehicleParams parse_vehicle(const config::Node& root);

// gnc's design model (thesis 5.1): the vehicle the controllers are designed on and the
// surge speed u0 they are linearised at. Read from config/gnc/design_model.yaml (a vehicle
// file plus `design_point`); `overrides` is a scenario's `design_model:` block.
struct DesignModel {
  VehicleParams params;
  double u0_mps = 0.0;
};
DesignModel load_design_model(const std::string& path, const YAML::Node& overrides = YAML::Node());
// <config_dir>/gnc/design_model.yaml: the one file gnc and cas design on.
std::string design_model_path(const std::string& config_dir);

}  // namespace auvsil::vehicle
