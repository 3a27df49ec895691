// config/gnc/gnc.yaml loaded into plain structs (validated; degrees converted).
#pragma once

#include <string>

#include "auvsil/config/scenario.hpp"
#include "auvsil/config/yaml.hpp"
#include "auvsil/gnc/ains.hpp"
#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/current_estimator.hpp"
#include "auvsil/gnc/guidance.hpp"
#include "auvsil/gnc/navigation.hpp"
#include "auvsil/vehicle/params_yaml.hpp"

namespace auvsil::gnc {

// Where STATE_EST comes from (docs/navigation.md).
enum class NavigationMode {
  kIdeal,  // the truth, optionally with white noise and a bias (thesis 2.3)
  kAins,   // aided inertial navigation on the navigation sensors
};

// The filter's own settings (its sensor model comes from config/sensors/navigation.yaml).
struct AinsTuning {
  double initial_position_sigma_m = 0.5;
  double initial_velocity_sigma_mps = 0.1;
  double initial_attitude_sigma_rad = 0.0087;  // 0.5 deg
  double gate_chi2_per_dof = 25.0;
  double gate_lockout_s = 5.0;  // AinsConfig::gate_lockout_s
  double max_imu_gap_s = 1.0;
};

struct GncConfig {
  double u0_mps = 0.0;  // the design model's design point (load_design_model), thesis 5.1
  double speed_ref_mps = 2.05;
  // Input watchdogs and fail-safe reactions (docs/faults.md).
  double autopilot_ref_max_age_s = 1.0;  // older AUTOPILOT_REF: gnc's own guidance
  double nav_frozen_s = 2.0;             // estimate frozen this long: neutral fins, safe speed
  double safe_speed_mps = 1.0;
  double fallback_altitude_m = 20.0;  // altitude reference before the first leg (no waypoint)
  NavigationMode navigation_mode = NavigationMode::kIdeal;
  NavigationConfig navigation;     // ideal navigation's noise and bias
  CurrentEstimatorConfig current;  // ains: the current from the DVL's water track
  AinsTuning ains;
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

// Everything gnc designs its controllers from: <config_dir>/gnc/gnc.yaml with `gnc_overrides`
// (a scenario's gnc: block) and the design model <config_dir>/gnc/design_model.yaml with
// `design_overrides` (a scenario's design_model: block); cfg.u0_mps is the design point's,
// the bottom follower's sonar mounts those of <config_dir>/sensors/sonar.yaml with
// `sonar_overrides` (a scenario's sonar: block).
struct GncDesign {
  GncConfig cfg;
  vehicle::DesignModel model;
};
GncDesign load_gnc_design(const std::string& config_dir, const YAML::Node& gnc_overrides = {},
                          const YAML::Node& design_overrides = {},
                          const YAML::Node& sonar_overrides = {});

// The navigation a scenario runs with: its `navigation` key, else its gnc block's
// navigation.mode, else <config_dir>/gnc/gnc.yaml's. Throws ConfigError on a bad value.
NavigationMode navigation_mode_for(const config::Scenario& scenario, const std::string& config_dir);
const char* to_string(NavigationMode mode);

}  // namespace auvsil::gnc
