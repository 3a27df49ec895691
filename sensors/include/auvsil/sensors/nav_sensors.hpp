// Navigation sensor emulator (docs/navigation.md): IMU, bottom-tracking DVL,
// pressure depth and attitude/heading sensor, computed from the truth state (and the world,
// for the DVL's beams), seeded. Pure: no LCM, clock or files (config in nav_sensors_config).
//
// Timing: the lockstep gives the emulator the truth at the base ticks (50 Hz). The IMU's
// 100 Hz samples are the two halves of each tick interval: the rotation over the interval
// comes from the two truth attitudes (a constant body rate), the NED acceleration from the
// two truth velocities (constant over the interval), so a noise-free IMU integrated by the
// navigation's strapdown equations reproduces the truth at the ticks.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <random>

#include <Eigen/Core>

#include "auvsil/faults/faults.hpp"
#include "auvsil/vehicle/nav_sensors_config.hpp"
#include "auvsil/world/world.hpp"

namespace auvsil::sensors {

// The datasheet figures are the vehicle description's (auvsil/vehicle/nav_sensors_config.hpp).
using vehicle::DvlSpec;
using vehicle::ImuSpec;
using vehicle::kNavGravityMps2;
using vehicle::load_nav_sensor_spec;
using vehicle::NavSensorSpec;

// The truth the emulator needs at one tick.
struct NavTruth {
  int64_t utime_us = 0;
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d euler_rad = Eigen::Vector3d::Zero();  // roll, pitch, yaw
  Eigen::Vector3d velocity_body_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_body_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d current_ned_mps = Eigen::Vector3d::Zero();  // the water's velocity over ground
};
bool finite(const NavTruth& t);

struct ImuSample {
  int64_t end_utime_us = 0;
  double period_s = 0.0;
  Eigen::Vector3d angular_rate_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d specific_force_mps2 = Eigen::Vector3d::Zero();
};
enum class DvlStatus : int8_t { kDropout = -1, kNoLock = 0, kBottomLock = 1 };
struct DvlReading {
  int64_t valid_utime_us = 0;
  Eigen::Vector3d velocity_body_mps = Eigen::Vector3d::Zero();
  double altitude_m = -1.0;
  int beams_locked = 0;
  DvlStatus status = DvlStatus::kNoLock;
  // Water track: velocity of the mount point through the water (over ground minus the
  // current), body frame; valid unless the ping was lost.
  Eigen::Vector3d water_velocity_body_mps = Eigen::Vector3d::Zero();
  bool water_track_valid = false;
};
struct DepthReading {
  int64_t valid_utime_us = 0;
  double depth_m = 0.0;
  bool valid = false;
};
struct AttitudeReading {
  int64_t valid_utime_us = 0;
  double roll_rad = 0.0, pitch_rad = 0.0, heading_rad = 0.0;
  bool valid = false;
};

// The errors drawn for one run (constant parts and the biases' current values).
struct NavSensorErrors {
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_scale = Eigen::Vector3d::Zero();   // [-] per axis
  Eigen::Vector3d accel_scale = Eigen::Vector3d::Zero();  // [-] per axis
  double dvl_scale = 0.0;
  double depth_bias_m = 0.0;
  double heading_bias_rad = 0.0;
};

class NavSensors {
 public:
  // Throws std::invalid_argument for a spec with negative or non-finite figures.
  NavSensors(const NavSensorSpec& spec, uint64_t seed);
  const NavSensorErrors& errors() const { return err_; }
  const NavSensorSpec& spec() const { return spec_; }

  // IMU: the two 100 Hz samples of the interval from `before` to `after` (consecutive ticks).
  std::array<ImuSample, 2> imu(const NavTruth& before, const NavTruth& after);
  // DVL ping at the truth's time: beams cast against the world from the DVL's mount point.
  DvlReading dvl(const NavTruth& truth, const world::World& world);
  DepthReading depth(const NavTruth& truth);
  AttitudeReading attitude(const NavTruth& truth);

 private:
  double n() { return unit_(rng_); }
  NavSensorSpec spec_;
  NavSensorErrors err_;
  std::mt19937_64 rng_;
  // The water track draws from its own stream, so adding it left the other sensors' draws
  // (and every earlier run's bottom-track noise) as they were.
  std::mt19937_64 water_rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  std::uniform_real_distribution<double> uniform_{0.0, 1.0};
};

// Faults on the navigation sensors (docs/faults.md), applied by the emulator's node:
// imu_gyro / imu_accel bias [rad/s or m/s^2 on every axis], noise (sigma), scale;
// dvl dropout (no velocity, bottom or water track), bias [m/s on every axis], noise, scale
// (on both tracks);
// depth_sensor dropout, bias [m], noise, stuck [m]; heading_sensor dropout, bias [rad], noise.
void apply_faults(const faults::Schedule& schedule, int64_t t_us, std::array<ImuSample, 2>& imu);
void apply_faults(const faults::Schedule& schedule, int64_t t_us, DvlReading& dvl);
void apply_faults(const faults::Schedule& schedule, int64_t t_us, DepthReading& depth);
void apply_faults(const faults::Schedule& schedule, int64_t t_us, AttitudeReading& attitude);

}  // namespace auvsil::sensors
