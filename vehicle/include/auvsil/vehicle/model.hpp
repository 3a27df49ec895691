// The 6-DOF nonlinear vehicle model of thesis section 3.2 (eqs. 3.2.1 to 3.2.22):
//   eta_dot = J(eta) nu                                  (3.2.13, nu over ground)
//   M nu_dot + C_RB(nu) nu + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau + M_A nu_c_dot
// with nu_r = nu - nu_c the velocity relative to the water (Fossen 2011 ch. 10: the
// current enters the hydrodynamic terms, not only the kinematics). The attitude is a
// unit quaternion (body -> NED), so pitch may pass 90 degrees.
// Pure functions: no clock, no I/O.
#pragma once

#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "auvsil/vehicle/params.hpp"

namespace auvsil::vehicle {

using Vector13d = Eigen::Matrix<double, 13, 1>;

// Fossen's skew-symmetric Coriolis construction from a symmetric 6x6 mass matrix
// (Fossen 2002 thm. 3.2; thesis eqs. 3.2.6 and 3.2.7): C(nu) = -C(nu)^T.
Matrix6d coriolis_matrix(const Matrix6d& M, const Vector6d& nu);
// C(nu) nu for the same construction, without forming the matrix.
Vector6d coriolis_force(const Matrix6d& M, const Vector6d& nu);

// Generalised hydrodynamic inputs: all return vectors in BODY, [X Y Z K M N].
Vector6d damping_force(const VehicleParams& p, const Vector6d& nu_r);  // D(nu_r) nu_r (LHS sign)
Vector6d restoring_force(const VehicleParams& p,
                         const Eigen::Matrix3d& R_nb);  // g(eta), eq. 3.2.10
Vector6d propeller_force(const VehicleParams& p, double n_rps, double u_r_mps);  // eqs. 3.2.15-17
Vector6d fin_force(const VehicleParams& p, const std::array<double, 4>& fin_rad,
                   double u_r_mps);  // eqs. 3.2.19-3.2.21

// Kinematic transformation J(eta) of eq. 3.2.11 (Euler form, for reference and tests).
Matrix6d kinematics_euler(double roll_rad, double pitch_rad, double yaw_rad);

// Inputs held constant over one integration step.
struct StepInputs {
  std::array<double, 4> fin_rad{0, 0, 0, 0};  // actual fin angles (after the servos)
  double propeller_rps = 0.0;                 // actual propeller rate
  Eigen::Vector3d current_ned_mps = Eigen::Vector3d::Zero();  // ocean current (NED)
};

// Which terms take part (property tests switch them off).
struct ModelTerms {
  bool damping = true;
  bool restoring = true;
  bool inputs = true;
};

// The rigid-body state integrated by RK4: x = [p_ned(3), q_wxyz(4), nu(6)], nu over ground.
class VehicleModel {
 public:
  explicit VehicleModel(const VehicleParams& p, ModelTerms terms = {});

  const VehicleParams& params() const { return p_; }
  const Matrix6d& M() const { return M_; }
  const Matrix6d& M_rb() const { return M_rb_; }
  const Matrix6d& M_a() const { return M_a_; }

  // Body acceleration nu_dot (eq. 3.2.14 solved for nu_dot).
  Vector6d acceleration(const Eigen::Quaterniond& q_nb, const Vector6d& nu,
                        const StepInputs& in) const;
  // Generalised force tau (eq. 3.2.22) at relative surge u_r.
  Vector6d tau(const StepInputs& in, double u_r_mps) const;
  // dx/dt of the full state.
  Vector13d derivative(const Vector13d& x, const StepInputs& in) const;
  // One classical RK4 step of length h; renormalises the quaternion.
  void rk4_step(Vector13d& x, const StepInputs& in, double h) const;

  // Kinetic energy 0.5 nu' M nu (relative to the water when a current is given).
  double kinetic_energy(const Vector6d& nu) const { return 0.5 * nu.dot(M_ * nu); }

 private:
  VehicleParams p_;
  ModelTerms terms_;
  Matrix6d M_, M_rb_, M_a_;
  Matrix6d M_inv_;
  Matrix64d B_l_;
};

}  // namespace auvsil::vehicle
