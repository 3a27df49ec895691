#include "auvsil/vehicle/nav_sensors_config.hpp"

#include <cmath>
#include <numbers>

namespace auvsil::vehicle {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kSqrtHour = 60.0;  // sqrt(3600 s)
constexpr double kMicroG = 1e-6 * kNavGravityMps2;

Eigen::Vector3d vec3(const config::Node& n, const char* key, double lim) {
  const auto v = n.numbers(key, 3, -lim, lim);
  return {v[0], v[1], v[2]};
}

}  // namespace

NavSensorSpec parse_nav_sensor_spec(const config::Node& root) {
  root.only_keys({"imu", "dvl", "depth", "attitude"});
  NavSensorSpec s;
  {
    const config::Node imu = root.child("imu");
    imu.only_keys({"gyro", "accel"});
    const config::Node g = imu.child("gyro");
    g.only_keys({"angle_random_walk_deg_per_sqrt_h", "bias_sigma_deg_per_h",
                 "bias_random_walk_deg_per_h_per_sqrt_h", "scale_error_sigma_ppm"});
    s.imu.gyro_arw_rad_per_sqrt_s =
        g.number("angle_random_walk_deg_per_sqrt_h", 0.0, 10.0) * kDeg / kSqrtHour;
    s.imu.gyro_bias_sigma_radps = g.number("bias_sigma_deg_per_h", 0.0, 1000.0) * kDeg / 3600.0;
    s.imu.gyro_bias_rw_radps_per_sqrt_s =
        g.number("bias_random_walk_deg_per_h_per_sqrt_h", 0.0, 1000.0) * kDeg / 3600.0 / kSqrtHour;
    s.imu.gyro_scale_sigma = g.number("scale_error_sigma_ppm", 0.0, 1e5) * 1e-6;
    const config::Node a = imu.child("accel");
    a.only_keys({"velocity_random_walk_mps_per_sqrt_h", "bias_sigma_ug",
                 "bias_random_walk_ug_per_sqrt_h", "scale_error_sigma_ppm"});
    s.imu.accel_vrw_mps_per_sqrt_s =
        a.number("velocity_random_walk_mps_per_sqrt_h", 0.0, 10.0) / kSqrtHour;
    s.imu.accel_bias_sigma_mps2 = a.number("bias_sigma_ug", 0.0, 1e5) * kMicroG;
    s.imu.accel_bias_rw_mps2_per_sqrt_s =
        a.number("bias_random_walk_ug_per_sqrt_h", 0.0, 1e5) * kMicroG / kSqrtHour;
    s.imu.accel_scale_sigma = a.number("scale_error_sigma_ppm", 0.0, 1e5) * 1e-6;
  }
  {
    const config::Node d = root.child("dvl");
    d.only_keys({"position_body_m", "beam_angle_deg", "min_altitude_m", "max_altitude_m",
                 "noise_sigma_mps", "scale_error_sigma", "max_incidence_deg", "max_rate_degps",
                 "ping_loss_probability", "water_track_noise_sigma_mps"});
    s.dvl.position_body_m = vec3(d, "position_body_m", 10.0);
    s.dvl.beam_angle_rad = d.number("beam_angle_deg", 10.0, 45.0) * kDeg;
    s.dvl.min_altitude_m = d.number("min_altitude_m", 0.0, 100.0);
    s.dvl.max_altitude_m = d.number("max_altitude_m", 1.0, 1000.0);
    if (s.dvl.max_altitude_m <= s.dvl.min_altitude_m)
      throw config::ConfigError(d.where("max_altitude_m") + ": must exceed min_altitude_m");
    s.dvl.noise_sigma_mps = d.number("noise_sigma_mps", 0.0, 1.0);
    s.dvl.scale_error_sigma = d.number("scale_error_sigma", 0.0, 0.1);
    s.dvl.max_incidence_rad = d.number("max_incidence_deg", 10.0, 90.0) * kDeg;
    s.dvl.max_rate_radps = d.number("max_rate_degps", 1.0, 360.0) * kDeg;
    s.dvl.ping_loss_probability = d.number("ping_loss_probability", 0.0, 1.0);
    s.dvl.water_track_noise_sigma_mps = d.number("water_track_noise_sigma_mps", 0.0, 1.0);
  }
  {
    const config::Node d = root.child("depth");
    d.only_keys({"noise_sigma_m", "bias_sigma_m"});
    s.depth.noise_sigma_m = d.number("noise_sigma_m", 0.0, 10.0);
    s.depth.bias_sigma_m = d.number("bias_sigma_m", 0.0, 10.0);
  }
  {
    const config::Node a = root.child("attitude");
    a.only_keys(
        {"roll_pitch_noise_sigma_deg", "heading_noise_sigma_deg", "heading_bias_sigma_deg"});
    s.attitude.roll_pitch_noise_sigma_rad =
        a.number("roll_pitch_noise_sigma_deg", 0.0, 10.0) * kDeg;
    s.attitude.heading_noise_sigma_rad = a.number("heading_noise_sigma_deg", 0.0, 30.0) * kDeg;
    s.attitude.heading_bias_sigma_rad = a.number("heading_bias_sigma_deg", 0.0, 30.0) * kDeg;
  }
  return s;
}

NavSensorSpec load_nav_sensor_spec(const std::string& path, const YAML::Node& overrides) {
  config::Node file = config::Node::load_file(path);
  if (!overrides || overrides.IsNull()) return parse_nav_sensor_spec(file);
  return parse_nav_sensor_spec(config::Node(config::merge_yaml(file.yaml(), overrides),
                                            path + " (+ scenario nav_sensors:)"));
}

}  // namespace auvsil::vehicle
