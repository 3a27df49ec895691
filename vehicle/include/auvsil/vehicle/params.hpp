// Vehicle parameters of the 6-DOF model (thesis chapter 3). The plant integrates them as the
// truth (config/vehicle/hugin1000.yaml); gnc designs its controllers on its own copy, the
// design model (config/gnc/design_model.yaml), whose values may differ. Hydrodynamic derivatives
// carry SNAME names and SNAME signs (a damping derivative is negative: Y_uv < 0 means a force
// opposing sway). Every value's source is written next to it in the YAML file.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace auvsil::vehicle {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix64d = Eigen::Matrix<double, 6, 4>;

// Fin order everywhere: top, bottom, port, starboard (thesis eq. 3.2.18).
enum Fin : int { kTop = 0, kBottom = 1, kPort = 2, kStarboard = 3 };

struct VehicleParams {
  // ---- rigid body ----
  double mass_kg = 0.0;     // m, including the entrained (free-flooding) water
  double weight_n = 0.0;    // W = m g
  double buoyancy_n = 0.0;  // B = rho g V
  double water_density_kgpm3 = 1025.0;
  double gravity_mps2 = 9.81;
  Eigen::Vector3d r_g_m = Eigen::Vector3d::Zero();  // centre of gravity in BODY (origin = CB)
  Eigen::Vector3d r_b_m = Eigen::Vector3d::Zero();  // centre of buoyancy in BODY
  Eigen::Matrix3d inertia_kgm2 = Eigen::Matrix3d::Zero();  // I_O about the BODY origin

  // ---- added mass (eq. 3.2.4 second matrix), SNAME signs ----
  double X_udot = 0, Y_vdot = 0, Z_wdot = 0, K_pdot = 0, M_qdot = 0, N_rdot = 0;
  double Y_rdot = 0;  // = N_vdot (symmetric M_A)
  double Z_qdot = 0;  // = M_wdot

  // ---- damping proportional to surge speed (the thesis's D(nu), eq. 3.2.9) ----
  double X_uabsu = 0;         // X_u|u| [kg/m]: X = X_u|u| u|u|
  double Y_uv = 0, Y_ur = 0;  // Y = Y_uv |u| v + Y_ur u r
  double Z_uw = 0, Z_uq = 0;  // Z = Z_uw |u| w + Z_uq u q
  double K_up = 0;            // K = K_up |u| p
  double M_uw = 0, M_uq = 0;  // M = M_uw u w + M_uq |u| q
  double N_uv = 0, N_ur = 0;  // N = N_uv u v + N_ur |u| r
  // ---- quadratic cross-flow drag (added so the model is valid from rest) ----
  double Y_vabsv = 0, Y_rabsr = 0, Z_wabsw = 0, Z_qabsq = 0, K_pabsp = 0;
  double M_wabsw = 0, M_qabsq = 0, N_vabsv = 0, N_rabsr = 0;

  // ---- propeller (eqs. 3.2.15, 3.2.16) ----
  double T_nn = 0, T_nu = 0;             // T = T_nn n|n| - T_nu |n| u   [N]
  double Q_nn = 0, Q_nu = 0;             // Q = Q_nn n|n| - Q_nu |n| u   [N m]
  double propeller_max_rps = 0;          // command range 0 .. max
  double propeller_rate_limit_rps2 = 0;  // [rev/s^2]

  // ---- fins (eqs. 3.2.19 to 3.2.21) ----
  double Y_du2 = 0;  // Y_delta u^2, one fin [N/(rad (m/s)^2)]
  double Z_du2 = 0;  // Z_delta u^2, one fin
  double fin_lx_m = 0, fin_ly_m = 0,
         fin_lz_m = 0;              // fin centre of pressure: aft, outboard, up/down
  double X_d2u2 = 0;                // X_delta^2 u^2 [N/(rad^2 (m/s)^2)], negative
  double fin_max_rad = 0;           // saturation (12.5 deg)
  double fin_rate_limit_radps = 0;  // servo rate limit

  // ---- hull geometry for clearance ----
  double hull_length_m = 4.5;
  double hull_diameter_m = 0.75;

  // ---- integration ----
  double step_s = 0.005;  // fixed RK4 step

  // ---- ocean current variation (first-order Gauss-Markov about the scenario's mean) ----
  double current_time_constant_s = 0.0;  // 0 = constant current
  double current_sigma_mps = 0.0;        // stationary std of each horizontal component

  std::string file;  // where it was loaded from

  // Derived matrices.
  Matrix6d rigid_body_mass() const;  // M_RB (eq. 3.2.4, first matrix)
  Matrix6d added_mass() const;       // M_A = -[X_udot ...] (eq. 3.2.4, second matrix), symmetric
  Matrix6d mass_matrix() const { return rigid_body_mass() + added_mass(); }
  // B_l of eq. 3.2.20 with the yaw row as N = x F_y (both vertical fins the same sign).
  Matrix64d fin_lift_matrix() const;
};

// Linearisation data of thesis section 5.1 at surge speed u0 (for the autopilot).
// Damping values here are positive (the thesis's D of eq. 5.1.6).
struct LinearisedRotation {
  double u0_mps = 0.0;
  Eigen::Matrix3d mass =
      Eigen::Matrix3d::Zero();  // diag(I_x - K_pdot, I_y - M_qdot, I_z - N_rdot) (5.1.2)
  Eigen::Matrix3d damping = Eigen::Matrix3d::Zero();  // diag(-K_up, -M_uq, -N_ur) |u0| (5.1.6)
  double zg_w_nm = 0.0;                               // z_g W - z_b B: pitch/roll stiffness (5.1.8)
  Eigen::Matrix<double, 3, 4> fin_torque_per_rad =
      Eigen::Matrix<double, 3, 4>::Zero();  // B_l rows K,M,N * u0^2
  double propeller_torque_nm = 0.0;         // Q at (n0, u0)
  double propeller_rps = 0.0;               // n0 giving u0 straight ahead
  // The 6-state model of eq. 5.1.11 / 5.2.1: x = [p q r phi theta psi], dx = A x + B delta.
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 4> B = Eigen::Matrix<double, 6, 4>::Zero();
};

// Steady straight-ahead propeller rate giving surge speed u (fins 0, no current).
double propeller_rps_for_speed(const VehicleParams& p, double u_mps);
// Steady straight-ahead surge speed for propeller rate n.
double speed_for_propeller_rps(const VehicleParams& p, double n_rps);

LinearisedRotation linearise_rotation(const VehicleParams& p, double u0_mps);

// The vehicle with a model error: mass and inertia (one factor, the buoyancy scaled with
// them so that the trim stays), each added-mass, damping and cross-flow coefficient and each
// fin lift coefficient multiplied by its own factor, uniform in [1 - fraction, 1 + fraction]
// and drawn from `seed` (the same seed, the same vehicle). fraction 0 returns `nominal`.
VehicleParams with_model_error(const VehicleParams& nominal, double fraction, uint64_t seed);

}  // namespace auvsil::vehicle
