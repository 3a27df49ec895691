// Loading the sonar emulator's configuration (config/sensors/sonar.yaml and a
// scenario's optional `sonar` block, which overrides the same keys).
#pragma once

#include <string>

#include "auvsil/config/yaml.hpp"
#include "auvsil/sensors/fls_image.hpp"
#include "auvsil/sensors/sonar.hpp"
#include "auvsil/world/world.hpp"

namespace auvsil::sensors {

// Everything the sonar process reads from YAML.
struct SonarFileConfig {
  SonarConfig sonar = SonarConfig::thesis_default();
  FlsImageConfig image;
  bool image_enabled = true;  // publish FLS_IMAGE
};

// Applies the keys present in `node` on top of `cfg` (angles in *_deg keys are
// converted to radians once here). Unknown keys and out-of-range values throw
// ConfigError naming the file and key.
void apply_sonar_yaml(const config::Node& node, SonarFileConfig& cfg);

// Reads `path` on top of the thesis defaults.
SonarFileConfig load_sonar_config(const std::string& path);

// A scenario's `sensor_profile` on top of the loaded noise model; a preset sets the whole
// error model (seed kept):
//   config  sensors/sonar.yaml as it is (realistic figures: the default)
//   ideal   no noise (the thesis's sonar)
//   mild    range sigma 0.05 m + 0.2 % of range, 1 % dropouts
//   fls     range sigma 0.1 m + 0.5 % of range, 5 % dropouts (FLS-class; the noise campaign)
//   realistic  mild, plus echoes lost beyond 80 deg incidence and 0.2 % ghost echoes
//           (typical of sonars of this class: config/sensors/sonar.yaml)
// Throws ConfigError on another name.
void apply_sensor_profile(const std::string& profile, NoiseConfig& noise);

}  // namespace auvsil::sensors
