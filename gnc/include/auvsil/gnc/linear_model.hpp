// The linearised, reduced roll/pitch/yaw model of thesis section 5.1
// (eq. 5.1.11) and its fin-input extension (eq. 5.2.1), built from a plain
// parameter struct so the design does not depend on how the vehicle file is
// organised. States x = [p q r phi theta psi]; torque inputs [K M N].
#pragma once

#include <Eigen/Core>

#include "auvsil/math/angles.hpp"

namespace auvsil::gnc {

// What the autopilot design needs from the vehicle model. Damping terms are
// positive numbers: the linear moment opposing the rate at the nominal speed
// u0, i.e. the thesis's K_up|u0|, M_uq|u0|, N_ur|u0| with the sign taken so
// that p' = -(roll_damping / I_x) p (eq. 5.1.7).
struct VehicleAutopilotParams {
  double u0_mps = 2.0474;           // linearisation speed (thesis 5.1)
  double roll_inertia_kgm2 = 0.0;   // I_x - K_pdot
  double pitch_inertia_kgm2 = 0.0;  // I_y - M_qdot (eq. 5.1.2)
  double yaw_inertia_kgm2 = 0.0;    // I_z - N_rdot
  double roll_damping_nms = 0.0;    // K_up |u0| (+ linearised quadratic terms)
  double pitch_damping_nms = 0.0;   // M_uq |u0|
  double yaw_damping_nms = 0.0;     // N_ur |u0|
  double zg_w_nm = 0.0;             // z_g W (restoring moment per rad of pitch/roll), BG * W
  double mass_kg = 0.0;             // m (feedback linearisation: m z_g coupling)
  double zg_m = 0.0;                // z_g [m], CG below the body origin
  // Fin moments [K; M; N] per rad of fin deflection per (m/s)^2 of surge speed
  // (the moment rows of B_l in eq. 3.2.19/3.2.20); columns top, bottom, port, starboard.
  Eigen::Matrix<double, 3, 4> fin_moment_per_rad_u2 = Eigen::Matrix<double, 3, 4>::Zero();
  // Propeller torque Q = Q_nn n|n| - Q_nu |n| u (eq. 3.2.16), for cancellation (eq. 5.5.11).
  double prop_q_nn = 0.0;
  double prop_q_nu = 0.0;
  double fin_max_rad = math::deg_to_rad(12.5);  // saturation
  double fin_rate_max_radps = 0.0;              // rate limit (0 = none)

  // Throws std::invalid_argument naming the field when a value is unusable.
  void validate() const;
};

struct LinearModel {
  Eigen::Matrix<double, 6, 6> A;         // eq. 5.1.11
  Eigen::Matrix<double, 6, 3> B_torque;  // torque input
  Eigen::Matrix<double, 6, 4> B_fin;  // fin input at u0 (eq. 5.2.1): B_torque * B_l,moments * u0^2
};

// eq. 5.1.11 and eq. 5.2.1.
LinearModel build_linear_model(const VehicleAutopilotParams& p);

// eq. 5.4.1: the model with an integrated roll-error state appended (x7 = int phi dt).
void build_integral_roll_model(const LinearModel& m, Eigen::Matrix<double, 7, 7>& A,
                               Eigen::Matrix<double, 7, 3>& B);

}  // namespace auvsil::gnc
