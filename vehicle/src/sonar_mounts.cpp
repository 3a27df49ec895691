#include "auvsil/vehicle/sonar_mounts.hpp"

#include "auvsil/config/yaml.hpp"
#include "auvsil/math/angles.hpp"

namespace auvsil::vehicle {

SonarMounts load_sonar_mounts(const std::string& sonar_yaml, const YAML::Node& scenario_sonar) {
  config::Node file = config::Node::load_file(sonar_yaml);
  if (scenario_sonar.IsDefined() && !scenario_sonar.IsNull()) {
    if (!scenario_sonar.IsMap())
      throw config::ConfigError(sonar_yaml + ": the scenario's sonar block must be a map");
    file = config::Node(config::merge_yaml(file.yaml(), scenario_sonar),
                        sonar_yaml + " (+ scenario sonar:)");
  }
  const auto position = [&](const char* sensor) {
    const auto v = file.child(sensor).numbers("position_body_m", 3, -10.0, 10.0);
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  SonarMounts m;
  m.vertical_altimeter_body_m = position("vertical_altimeter");
  m.forward_altimeter_body_m = position("forward_altimeter");
  m.fls_body_m = position("fls");
  m.forward_altimeter_depression_rad =
      math::deg_to_rad(file.child("forward_altimeter").number("depression_deg", 5.0, 85.0));
  m.fls_beam_across_rad = math::deg_to_rad(file.child("fls").number("beam_across_deg", 1.0, 90.0));
  return m;
}

}  // namespace auvsil::vehicle
