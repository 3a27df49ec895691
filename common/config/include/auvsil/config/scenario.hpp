// The scenario file (docs/design.md "Scenario YAML"): terrain, start, mission, CAS
// parameters, current, time limit and seed, plus optional per-process blocks.
// Loaded once, validated, degrees converted to radians; terrain paths resolved
// relative to the scenario file.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvsil/config/yaml.hpp"

namespace auvsil::config {

struct TerrainSpec {
  std::string bottom_path;  // absolute path of the bottom .asc grid ("" with a generator)
  std::optional<std::string> ice_path;  // absolute path of the ice-underside .asc grid
  std::optional<YAML::Node> generator;  // a `generator` block (Python tools expand it to files)
};

struct StartPose {
  double north_m = 0.0;
  double east_m = 0.0;
  double depth_m = 0.0;
  double heading_rad = 0.0;
  double speed_mps = 0.0;
  // The launch never puts the vehicle exactly on the plan: the plant starts at the planned
  // position plus a seeded draw of this sigma per horizontal axis (0: exactly on it, the
  // thesis). The navigation starts from the plan, so this is the launch fix's error.
  double launch_error_sigma_m = 0.0;
};

struct Waypoint {
  double north_m = 0.0;
  double east_m = 0.0;
  double altitude_m = 0.0;  // altitude reference of the leg that ends here
};

// The scenario's `cas` block as the loader keeps it: whether the CAS runs. The block's
// table 11.1 keys are checked against config/cas_limits.hpp here and applied by the CAS over
// config/cas/cas.yaml (cas/params_yaml.hpp), which holds their defaults.
struct CasBlock {
  bool enabled = true;
};

// A constant current (NED, horizontal). A Gauss-Markov current is the vehicle file's
// `current` block (time_constant_s, sigma_mps), or the scenario's `plant: {current: ...}`.
struct Current {
  double north_mps = 0.0;
  double east_mps = 0.0;
};

// Replaces guidance by reference steps (thesis autopilot test, chapter 5).
struct ReferenceStep {
  double t_s = 0.0;
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};

// The scenario's `origin`: the WGS 84 position of north_m = east_m = 0 of its frame (transverse
// Mercator centred on it, docs/charts.md). Absent: the scenario's metres have no place on Earth.
struct GeoOrigin {
  double lat_deg = 0.0;  // [-85, 85]
  double lon_deg = 0.0;  // [-180, 360]
};

struct Scenario {
  std::string file;  // absolute path of the scenario file
  std::string dir;   // its folder
  std::string name;
  TerrainSpec terrain;
  StartPose start;
  std::vector<Waypoint> waypoints;
  CasBlock cas;
  Current current;
  double max_time_s = 600.0;
  uint64_t seed = 1;
  std::string autopilot =
      "lq_torque_alloc";  // lq_rudder | lq_torque_alloc | lq_integral_roll | feedback_linearization
  std::string autopilot_priority = "roll";  // roll | pitch_yaw
  // Sonar noise preset (sensors/sonar_config.hpp): config (sensors/sonar.yaml as it is) |
  // ideal (the thesis's noise-free sonar) | mild | fls (FLS-class); the `sonar` block wins.
  std::string sensor_profile = "config";
  // Navigation (docs/navigation.md): ideal (truth, the thesis's) | ains (aided inertial
  // navigation on the navigation sensors); absent = gnc.yaml's navigation.mode.
  std::optional<std::string> navigation;
  // Model error of the plant against gnc's design model (docs/design.md "Design model"): the
  // plant's mass and inertia, added mass, damping and fin lift each scaled by a seeded factor
  // in [1 - fraction, 1 + fraction]; absent: the plant's file as it is.
  struct ModelError {
    double fraction = 0.0;
    uint64_t seed = 1;
  };
  std::optional<ModelError> model_error;
  std::vector<ReferenceStep> reference_steps;
  std::optional<GeoOrigin> origin;
  // Optional per-process override blocks ("plant", "sonar", "gnc", "nav_sensors"); absent = empty.
  std::optional<Node> block(const std::string& process) const;

  YAML::Node raw;  // the whole document
};

// Loads and validates a scenario file; throws ConfigError naming file and key.
Scenario load_scenario(const std::string& path);

// The scenario as loaded, as one JSON object (paths absolute, angles in radians, NaN-free):
// what `auvsil_sonar --print-scenario` prints and the C++/Python parity test compares.
std::string scenario_json(const Scenario& s);

// The repo's config folder: $AUVSIL_CONFIG_DIR, else <repo>/config found
// from the executable's location (<repo>/build/<preset>/bin/...), else ./config.
std::string default_config_dir();

}  // namespace auvsil::config
