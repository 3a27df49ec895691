// Where the sonars sit on the vehicle: read from the sonar emulator's config
// (config/sensors/sonar.yaml, with a scenario's `sonar:` block over it), the one home of these
// figures. gnc's bottom follower and the CAS take their geometry from here, so the emulator
// and the flight code always agree.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

namespace auvsil::vehicle {

struct SonarMounts {
  Eigen::Vector3d vertical_altimeter_body_m{0.5, 0.0, 0.375};  // [x fwd, y stbd, z down]
  Eigen::Vector3d forward_altimeter_body_m{1.5, 0.0, 0.30};
  Eigen::Vector3d fls_body_m{2.2, 0.0, 0.1};
  double forward_altimeter_depression_rad = 0.0;  // below the body x-y plane (table 4.1)
  double fls_beam_across_rad = 0.0;               // each FLS beam's width across the fan
};

// Throws config::ConfigError naming the file and key when a value is missing, malformed or
// out of range. Other keys of the file are the emulator's (checked by its own loader).
SonarMounts load_sonar_mounts(const std::string& sonar_yaml,
                              const YAML::Node& scenario_sonar_block = YAML::Node());

}  // namespace auvsil::vehicle
