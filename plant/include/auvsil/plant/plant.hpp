// The plant: the vehicle model plus its actuators (four rate-limited, saturating fin
// servos and a rate-limited propeller, thesis 3.2.2) and the ocean current (constant
// or first-order Gauss-Markov, seeded), advanced by fixed RK4 steps of
// VehicleParams::step_s. Time is passed in; no clock, no I/O.
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "auvsil/vehicle/model.hpp"
#include "auvsil/vehicle/params.hpp"

namespace auvsil::plant {

// The plant integrates the vehicle model of auvsil/vehicle (thesis ch. 3) as the truth.
using vehicle::LinearisedRotation;
using vehicle::Matrix64d;
using vehicle::Matrix6d;
using vehicle::ModelTerms;
using vehicle::StepInputs;
using vehicle::Vector13d;
using vehicle::Vector6d;
using vehicle::VehicleModel;
using vehicle::VehicleParams;

struct ActuatorCommand {
  std::array<double, 4> fin_rad{0, 0, 0, 0};  // top, bottom, port, starboard
  double propeller_rps = 0.0;
};

// The full truth state, in the terms of vehicle_state_t.
struct PlantState {
  double t_s = 0.0;
  Eigen::Vector3d pos_ned_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_nb = Eigen::Quaterniond::Identity();  // body -> NED
  Vector6d nu = Vector6d::Zero();                            // body velocity over ground
  std::array<double, 4> fin_rad{0, 0, 0, 0};                 // actual fin angles
  double propeller_rps = 0.0;                                // actual propeller rate
  Eigen::Vector3d current_ned_mps = Eigen::Vector3d::Zero();

  Eigen::Vector3d euler() const;  // [roll pitch yaw], yaw in (-pi, pi]
  Eigen::Matrix3d R_nb() const { return q_nb.toRotationMatrix(); }
};

// Initial state from ZYX Euler angles (the usual way to give a start pose).
PlantState make_state(const Eigen::Vector3d& pos_ned_m, double roll_rad, double pitch_rad,
                      double yaw_rad, const Vector6d& nu);

// Where the launch put the vehicle relative to the planned start (scenario
// start.launch_error_sigma_m): north and east, each N(0, sigma^2), drawn from the scenario
// seed on a stream of its own; exactly 0 for sigma 0.
Eigen::Vector2d launch_error_m(double sigma_m, uint64_t seed);

// Servo and propeller limits (thesis 3.2.2): saturation, then rate limit over dt.
std::array<double, 4> servo_step(const VehicleParams& p, const std::array<double, 4>& actual,
                                 const std::array<double, 4>& cmd, double dt_s);
double propeller_step(const VehicleParams& p, double actual, double cmd, double dt_s);

// A demand the plant accepts: every value finite, |fin| <= fin limit (plus 1e-6 rad),
// propeller 0 .. max. On false, `why` says which field and why.
bool command_valid(const VehicleParams& p, const ActuatorCommand& cmd, std::string* why = nullptr);

class Plant {
 public:
  Plant(const VehicleParams& p, uint64_t seed = 1, ModelTerms terms = {});

  void reset(const PlantState& s);
  // Mean current (NED, horizontal). With current_time_constant_s > 0 the actual current
  // wanders about it as a first-order Gauss-Markov process (seeded).
  void set_mean_current(double north_mps, double east_mps);

  // Integrates over duration_s (a whole number of steps; the remainder is carried) with
  // the command held. Returns the number of RK4 steps taken.
  int advance(const ActuatorCommand& cmd, double duration_s);
  // Exactly one RK4 step.
  void step(const ActuatorCommand& cmd);

  const PlantState& state() const { return s_; }
  const VehicleModel& model() const { return model_; }
  const VehicleParams& params() const { return model_.params(); }

 private:
  VehicleModel model_;
  PlantState s_;
  Vector13d x_;
  Eigen::Vector2d mean_current_ = Eigen::Vector2d::Zero();
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double carry_s_ = 0.0;
};

}  // namespace auvsil::plant
