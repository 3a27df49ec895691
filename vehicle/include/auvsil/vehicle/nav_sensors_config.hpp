// config/sensors/navigation.yaml loaded into NavSensorSpec (validated, converted to SI).
// Shared by the emulator (auvsil_navsensors) and gnc's aided inertial navigation, which is
// tuned from the same datasheet figures.
#pragma once

#include <string>

#include <yaml-cpp/yaml.h>

#include <Eigen/Core>

#include "auvsil/config/yaml.hpp"

#include "auvsil/math/angles.hpp"

namespace auvsil::vehicle {

// Gravity of the flat-Earth NED frame used by the emulator and the navigation [m/s^2]
// (standard gravity; the plant's kinematics need no gravity model of their own here).
inline constexpr double kNavGravityMps2 = 9.80665;

// Datasheet figures, SI (rad, s, m). Loaded from config/sensors/navigation.yaml.
// The IMU and the depth sensor sit at the body origin (no lever arm).
struct ImuSpec {
  double gyro_arw_rad_per_sqrt_s = 0.0;        // angle random walk
  double gyro_bias_sigma_radps = 0.0;          // turn-on bias, drawn per run
  double gyro_bias_rw_radps_per_sqrt_s = 0.0;  // bias random walk
  double gyro_scale_sigma = 0.0;               // [-] scale factor error
  double accel_vrw_mps_per_sqrt_s = 0.0;       // velocity random walk
  double accel_bias_sigma_mps2 = 0.0;
  double accel_bias_rw_mps2_per_sqrt_s = 0.0;
  double accel_scale_sigma = 0.0;
};
struct DvlSpec {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  double beam_angle_rad = math::deg_to_rad(30.0);
  double min_altitude_m = 0.7, max_altitude_m = 90.0;
  double noise_sigma_mps = 0.0;
  double scale_error_sigma = 0.0;
  double max_incidence_rad = math::deg_to_rad(60.0);
  double max_rate_radps = 0.349;
  double ping_loss_probability = 0.0;
  double water_track_noise_sigma_mps = 0.0;  // water track's ping noise per body axis
};
struct DepthSpec {
  double noise_sigma_m = 0.0;
  double bias_sigma_m = 0.0;
};
struct AttitudeSpec {
  double roll_pitch_noise_sigma_rad = 0.0;
  double heading_noise_sigma_rad = 0.0;
  double heading_bias_sigma_rad = 0.0;
};
struct NavSensorSpec {
  ImuSpec imu;
  DvlSpec dvl;
  DepthSpec depth;
  AttitudeSpec attitude;
};

NavSensorSpec parse_nav_sensor_spec(const config::Node& root);
// Loads the file and merges `overrides` (a scenario's nav_sensors: block) over it.
NavSensorSpec load_nav_sensor_spec(const std::string& path,
                                   const YAML::Node& overrides = YAML::Node());

}  // namespace auvsil::vehicle
