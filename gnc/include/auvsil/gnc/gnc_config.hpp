// config/gnc/gnc.yaml loaded into plain structs (validated; degrees converted).
#pragma once

#include <string>

#include "auvsil/config/yaml.hpp"
#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/guidance.hpp"
#include "auvsil/gnc/navigation.hpp"

namespace auvsil::gnc {

struct GncConfig {
  double u0_mps = 2.0474;
  double speed_ref_mps = 2.05;
  // Input watchdogs and fail-safe reactions (docs/faults.md).
  double autopilot_ref_max_age_s = 1.0;  // older AUTOPILOT_REF: gnc's own guidance
  double nav_frozen_s = 2.0;             // estimate frozen this long: neutral fins, safe speed
  double safe_speed_mps = 1.0;
  NavigationConfig navigation;
  LosConfig los;
  AutopilotConfig autopilot;
  Priority priority = Priority::kRoll;
  BottomFollowerConfig bottom_follower;
  OuterLoopDesign bottom_follower_design;
  OuterLoopDesign depth_design;
};

// Parses the document (after scenario overrides were merged in). Throws
// runtime::ConfigError naming file, key and allowed range.
GncConfig parse_gnc_config(const config::Node& root);
// Loads a file and merges `overrides` (a scenario's gnc: block) over it.
GncConfig load_gnc_config(const std::string& path, const YAML::Node& overrides = YAML::Node());

}  // namespace auvsil::gnc
