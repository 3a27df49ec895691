// The four attitude autopilots of thesis chapter 5. Inputs: the navigation
// estimate and roll/pitch/yaw references (yaw unwrapped); output: four fin
// angles and a propeller rate. Gains are computed at construction from the
// vehicle parameters through the linear model (eq. 5.1.11) and the CARE.
//
//  kLqRudder              5.2  fins = -K x~ (K from lqr on eq. 5.2.1), each fin clipped
//  kLqTorqueAlloc         5.3  torques = -K x~ (lqr on eq. 5.1.11), table 5.1 allocation (default)
//  kLqIntegralRoll        5.4  as 5.3 with an integrated roll-error state (eq. 5.4.1)
//  kFeedbackLinearization 5.5  as 5.3 but roll torque by feedback linearisation (eqs. 5.5.5-5.5.10)
//                              with propeller-torque cancellation (eq. 5.5.11)
//
// x~ = [phi' theta' psi' (or p q r), phi - phi_d, theta - theta_d, psi - psi_d]. The D part uses
// the Euler-angle rates by default (thesis 5.3: "derivatives of the NED states").
#pragma once

#include <array>
#include <functional>
#include <numbers>
#include <string>

#include <Eigen/Core>

#include "auvsil/gnc/allocation.hpp"
#include "auvsil/gnc/linear_model.hpp"
#include "auvsil/gnc/types.hpp"

#include "auvsil/math/angles.hpp"

namespace auvsil::gnc {

enum class AutopilotKind { kLqRudder, kLqTorqueAlloc, kLqIntegralRoll, kFeedbackLinearization };

// "lq_rudder" | "lq_torque_alloc" | "lq_integral_roll" | "feedback_linearization";
// throws std::invalid_argument on another word.
AutopilotKind autopilot_kind_from_string(const std::string& s);
std::string to_string(AutopilotKind k);

struct AutopilotConfig {
  AutopilotKind kind = AutopilotKind::kLqTorqueAlloc;
  // Diagonal LQ weights. States [p q r phi theta psi].
  std::array<double, 6> torque_q{};  // 5.3 / 5.4 / 5.5
  std::array<double, 3>
      torque_r{};  // relative: R_i = torque_r_i / tau_max_i^2 (fin authority at u0)
  std::array<double, 6> rudder_q{};       // 5.2
  double rudder_r = 1.0;                  // R = rudder_r * I (thesis: I)
  double integral_roll_q = 0.0;           // weight on int(phi) (5.4)
  double integral_roll_limit_rads = 0.5;  // anti-windup clamp of int(phi) [rad s]
  std::array<double, 2> fl_roll_q{};  // [phi', phi] weights of the roll acceleration design (5.5)
  double fl_roll_r = 1.0;             // weight on commanded roll acceleration [1/(rad/s^2)^2]
  double fl_accel_filter_s = 0.1;     // time constant of the finite-difference accelerations
  bool euler_rate_derivative = true;  // D part from Euler rates (true) or body rates
  bool schedule_fins_with_speed = true;  // allocation uses B_l u^2 at the measured u
  double min_schedule_speed_mps = 0.5;
  // [m/s] upper end of the scheduling speed (HUGIN 1000 class: 3 m/s top speed)
  double max_schedule_speed_mps = 6.0;
  double pitch_limit_rad = math::deg_to_rad(60.0);
  double yaw_error_limit_rad = std::numbers::pi;  // |psi - psi_d| used by the LQ
  double propeller_rps_per_mps = 2.65 / 2.05;     // surge speed -> propeller rate (thesis 3.3)
  double propeller_max_rps = 5.0;
};

struct AttitudeRef {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;  // unwrapped
  double speed_mps = 2.05;
  Priority priority = Priority::kRoll;
};

// Pitch loop of the autopilot as seen by the bottom follower (eq. 7.1.4):
// tau_q = -Kd q - Kp (theta - theta_ref).
struct PitchLoop {
  double kp_nm_per_rad = 0.0;
  double kd_nms_per_rad = 0.0;
  double inertia_kgm2 = 0.0;  // I_y - M_qdot
  double damping_nms = 0.0;   // M_uq |u0|
  double zg_w_nm = 0.0;
  double slowest_pole_real = 0.0;  // real part of the inner loop's slowest pole [1/s] (< 0)
};

// Everything in the roll equation except the fin moment, for feedback
// linearisation: K_rest(nu, eta) such that I_x p' = tau_fin_roll - K_rest.
// The default is built from VehicleAutopilotParams; the node may plug in the plant's model.
using RollModel = std::function<double(const NavState& s, double vdot_mps2)>;

class Autopilot {
 public:
  Autopilot(const AutopilotConfig& cfg, const VehicleAutopilotParams& vehicle);

  AutopilotKind kind() const { return cfg_.kind; }
  // Switch autopilot at run time (integrator and filters reset).
  void set_kind(AutopilotKind k);
  void set_roll_model(RollModel m) { roll_model_ = std::move(m); }
  void reset();

  // One control period. dt_s > 0; NaN in the state leaves the last demand.
  ActuatorDemand step(const NavState& s, const AttitudeRef& ref, double dt_s);

  // Diagnostics of the last step.
  const Eigen::Vector3d& last_torque_nm() const { return last_torque_; }
  const AllocationResult& last_allocation() const { return last_alloc_; }
  double unwrapped_yaw_rad() const { return yaw_unwrapped_; }

  // Gains.
  const Eigen::Matrix<double, 3, 6>& torque_gain() const { return k_torque_; }
  const Eigen::Matrix<double, 4, 6>& rudder_gain() const { return k_rudder_; }
  const Eigen::Matrix<double, 3, 7>& integral_gain() const { return k_integral_; }
  const Eigen::Vector2d& fl_roll_gain() const { return k_fl_; }
  const LinearModel& model() const { return model_; }
  // Largest roll, pitch, yaw torque the fins give at u0 (one axis at a time) [N m].
  const Eigen::Vector3d& torque_authority_nm() const { return tau_max_; }
  PitchLoop pitch_loop() const;
  const VehicleAutopilotParams& vehicle() const { return veh_; }
  const AutopilotConfig& config() const { return cfg_; }

  // Default roll model (eq. 5.5.5 roll row, reduced): Coriolis (I_z - I_y) q r, the
  // m z_g coupling -m z_g (v' + u r - w p), damping, restoring z_g W cos(theta) sin(phi)
  // and minus the propeller torque Q (eq. 3.2.16).
  double default_roll_rest(const NavState& s, double vdot_mps2) const;
  double propeller_torque_nm(double n_rps, double u_mps) const;

 private:
  std::array<double, 4> rate_limit(const std::array<double, 4>& fins, double dt_s);

  AutopilotConfig cfg_;
  VehicleAutopilotParams veh_;
  LinearModel model_;
  Eigen::Matrix<double, 3, 6> k_torque_;
  Eigen::Matrix<double, 4, 6> k_rudder_;
  Eigen::Matrix<double, 3, 7> k_integral_;
  Eigen::Vector3d tau_max_ = Eigen::Vector3d::Zero();
  Eigen::Vector2d k_fl_;  // roll acceleration a = -k(0) phi' - k(1) (phi - phi_d)
  RollModel roll_model_;

  bool have_prev_ = false;
  double yaw_unwrapped_ = 0.0;
  double roll_integral_ = 0.0;
  double prev_v_ = 0.0, vdot_f_ = 0.0;
  double prev_wterm_ = 0.0, wdot_f_ = 0.0;
  std::array<double, 4> last_fins_{};
  double last_prop_ = 0.0;
  Eigen::Vector3d last_torque_ = Eigen::Vector3d::Zero();
  AllocationResult last_alloc_;
};

}  // namespace auvsil::gnc
