// The filter's sensor model from the navigation sensors' datasheet figures
// (config/sensors/navigation.yaml, docs/navigation.md): gnc's node and the filter's tests tune
// the error-state Kalman filter with it. Noise floors keep the measurement covariances
// positive for a sensor configured noise-free.
#pragma once

#include <algorithm>

#include "auvsil/gnc/ains.hpp"
#include "auvsil/vehicle/nav_sensors_config.hpp"

namespace auvsil::gnc {

inline AinsConfig ains_config_from_spec(const vehicle::NavSensorSpec& s) {
  AinsConfig a;
  a.gravity_mps2 = vehicle::kNavGravityMps2;
  a.sensors.gyro_arw_rad_per_sqrt_s = s.imu.gyro_arw_rad_per_sqrt_s;
  a.sensors.gyro_bias_sigma_radps = s.imu.gyro_bias_sigma_radps;
  a.sensors.gyro_bias_rw_radps_per_sqrt_s = s.imu.gyro_bias_rw_radps_per_sqrt_s;
  a.sensors.accel_vrw_mps_per_sqrt_s = s.imu.accel_vrw_mps_per_sqrt_s;
  a.sensors.accel_bias_sigma_mps2 = s.imu.accel_bias_sigma_mps2;
  a.sensors.gyro_scale_sigma = s.imu.gyro_scale_sigma;
  a.sensors.accel_scale_sigma = s.imu.accel_scale_sigma;
  a.sensors.accel_bias_rw_mps2_per_sqrt_s = s.imu.accel_bias_rw_mps2_per_sqrt_s;
  a.sensors.dvl_noise_sigma_mps = std::max(s.dvl.noise_sigma_mps, 1e-4);
  a.sensors.dvl_scale_sigma = s.dvl.scale_error_sigma;
  a.sensors.dvl_position_body_m = s.dvl.position_body_m;
  a.sensors.depth_noise_sigma_m = std::max(s.depth.noise_sigma_m, 1e-4);
  a.sensors.depth_bias_sigma_m = s.depth.bias_sigma_m;
  a.sensors.roll_pitch_noise_sigma_rad = std::max(s.attitude.roll_pitch_noise_sigma_rad, 1e-6);
  a.sensors.heading_noise_sigma_rad = std::max(s.attitude.heading_noise_sigma_rad, 1e-6);
  a.sensors.heading_bias_sigma_rad = s.attitude.heading_bias_sigma_rad;
  return a;
}

}  // namespace auvsil::gnc
