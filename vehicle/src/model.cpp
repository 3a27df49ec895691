#include "auvsil/vehicle/model.hpp"

#include <cmath>

#include <Eigen/LU>

namespace auvsil::vehicle {

namespace {
Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d S;
  S << 0, -a.z(), a.y(), a.z(), 0, -a.x(), -a.y(), a.x(), 0;
  return S;
}
}  // namespace

Matrix6d coriolis_matrix(const Matrix6d& M, const Vector6d& nu) {
  // C = [0, -S(M11 nu1 + M12 nu2); -S(M11 nu1 + M12 nu2), -S(M21 nu1 + M22 nu2)]
  const Eigen::Vector3d n1 = nu.head<3>(), n2 = nu.tail<3>();
  const Eigen::Vector3d a = M.topLeftCorner<3, 3>() * n1 + M.topRightCorner<3, 3>() * n2;
  const Eigen::Vector3d b = M.bottomLeftCorner<3, 3>() * n1 + M.bottomRightCorner<3, 3>() * n2;
  Matrix6d C = Matrix6d::Zero();
  C.topRightCorner<3, 3>() = -skew(a);
  C.bottomLeftCorner<3, 3>() = -skew(a);
  C.bottomRightCorner<3, 3>() = -skew(b);
  return C;
}

Vector6d coriolis_force(const Matrix6d& M, const Vector6d& nu) {
  const Eigen::Vector3d n1 = nu.head<3>(), n2 = nu.tail<3>();
  const Eigen::Vector3d a = M.topLeftCorner<3, 3>() * n1 + M.topRightCorner<3, 3>() * n2;
  const Eigen::Vector3d b = M.bottomLeftCorner<3, 3>() * n1 + M.bottomRightCorner<3, 3>() * n2;
  Vector6d f;
  f.head<3>() = n2.cross(a);
  f.tail<3>() = n1.cross(a) + n2.cross(b);
  return f;
}

Vector6d damping_force(const VehicleParams& p, const Vector6d& nu_r) {
  // Thesis D(nu) (eq. 3.2.9): every term proportional to surge speed; plus quadratic
  // cross-flow drag. Returned with the sign of the left-hand side of eq. 3.2.14.
  const double u = nu_r(0), v = nu_r(1), w = nu_r(2), pr = nu_r(3), q = nu_r(4), r = nu_r(5);
  const double au = std::abs(u);
  Vector6d h;
  h(0) = p.X_uabsu * u * au;
  h(1) =
      p.Y_uv * au * v + p.Y_ur * u * r + p.Y_vabsv * v * std::abs(v) + p.Y_rabsr * r * std::abs(r);
  h(2) =
      p.Z_uw * au * w + p.Z_uq * u * q + p.Z_wabsw * w * std::abs(w) + p.Z_qabsq * q * std::abs(q);
  h(3) = p.K_up * au * pr + p.K_pabsp * pr * std::abs(pr);
  h(4) =
      p.M_uw * u * w + p.M_uq * au * q + p.M_wabsw * w * std::abs(w) + p.M_qabsq * q * std::abs(q);
  h(5) =
      p.N_uv * u * v + p.N_ur * au * r + p.N_vabsv * v * std::abs(v) + p.N_rabsr * r * std::abs(r);
  return -h;
}

Vector6d restoring_force(const VehicleParams& p, const Eigen::Matrix3d& R_nb) {
  // eq. 3.2.10 written with the rotation matrix (valid at any attitude):
  // g = -[f_g + f_b; r_g x f_g + r_b x f_b], f_g = R' [0 0 W], f_b = -R' [0 0 B].
  const Eigen::Vector3d down_b = R_nb.row(2).transpose();  // NED z axis in BODY
  const Eigen::Vector3d fg = p.weight_n * down_b;
  const Eigen::Vector3d fb = -p.buoyancy_n * down_b;
  Vector6d g;
  g.head<3>() = -(fg + fb);
  g.tail<3>() = -(p.r_g_m.cross(fg) + p.r_b_m.cross(fb));
  return g;
}

Vector6d propeller_force(const VehicleParams& p, double n, double u_r) {
  const double an = std::abs(n);
  Vector6d t = Vector6d::Zero();
  t(0) = p.T_nn * n * an - p.T_nu * an * u_r;  // eq. 3.2.15
  t(3) = p.Q_nn * n * an - p.Q_nu * an * u_r;  // eq. 3.2.16
  return t;                                    // eq. 3.2.17
}

Vector6d fin_force(const VehicleParams& p, const std::array<double, 4>& d, double u_r) {
  const Eigen::Vector4d delta(d[0], d[1], d[2], d[3]);
  const double uu = u_r * std::abs(u_r);          // u^2 carrying the sign of the flow
  Vector6d t = p.fin_lift_matrix() * delta * uu;  // eq. 3.2.19
  t(0) += p.X_d2u2 * delta.squaredNorm() * uu;    // eq. 3.2.21
  return t;
}

Matrix6d kinematics_euler(double phi, double theta, double psi) {
  // eq. 3.2.11
  const double cphi = std::cos(phi), sphi = std::sin(phi), cth = std::cos(theta),
               sth = std::sin(theta), cpsi = std::cos(psi), spsi = std::sin(psi);
  Matrix6d J = Matrix6d::Zero();
  J(0, 0) = cpsi * cth;
  J(0, 1) = -spsi * cphi + cpsi * sth * sphi;
  J(0, 2) = spsi * sphi + cpsi * cphi * sth;
  J(1, 0) = spsi * cth;
  J(1, 1) = cpsi * cphi + sphi * sth * spsi;
  J(1, 2) = -cpsi * sphi + sth * spsi * cphi;
  J(2, 0) = -sth;
  J(2, 1) = cth * sphi;
  J(2, 2) = cth * cphi;
  J(3, 3) = 1.0;
  J(3, 4) = sphi * sth / cth;
  J(3, 5) = cphi * sth / cth;
  J(4, 4) = cphi;
  J(4, 5) = -sphi;
  J(5, 4) = sphi / cth;
  J(5, 5) = cphi / cth;
  return J;
}

VehicleModel::VehicleModel(const VehicleParams& p, ModelTerms terms)
    : p_(p), terms_(terms), M_rb_(p.rigid_body_mass()), M_a_(p.added_mass()) {
  M_ = M_rb_ + M_a_;
  M_inv_ = M_.inverse();
  B_l_ = p.fin_lift_matrix();
}

Vector6d VehicleModel::tau(const StepInputs& in, double u_r) const {
  const double an = std::abs(in.propeller_rps);
  const double uu = u_r * std::abs(u_r);
  Vector6d t = Vector6d::Zero();
  t(0) = p_.T_nn * in.propeller_rps * an - p_.T_nu * an * u_r;  // eq. 3.2.15
  t(3) = p_.Q_nn * in.propeller_rps * an - p_.Q_nu * an * u_r;  // eq. 3.2.16
  const Eigen::Vector4d delta(in.fin_rad[0], in.fin_rad[1], in.fin_rad[2], in.fin_rad[3]);
  t.noalias() += B_l_ * (delta * uu);            // eq. 3.2.19
  t(0) += p_.X_d2u2 * delta.squaredNorm() * uu;  // eq. 3.2.21
  return t;                                      // eq. 3.2.22
}

Vector6d VehicleModel::acceleration(const Eigen::Quaterniond& q_nb, const Vector6d& nu,
                                    const StepInputs& in) const {
  const Eigen::Matrix3d R = q_nb.toRotationMatrix();
  Vector6d nu_c = Vector6d::Zero();
  nu_c.head<3>() = R.transpose() * in.current_ned_mps;
  const Vector6d nu_r = nu - nu_c;
  // d/dt (R' V_c) = -omega x (R' V_c) for a current constant in NED.
  Vector6d nu_c_dot = Vector6d::Zero();
  nu_c_dot.head<3>() = -nu.tail<3>().cross(nu_c.head<3>());

  Vector6d rhs = -coriolis_force(M_rb_, nu) - coriolis_force(M_a_, nu_r) + M_a_ * nu_c_dot;
  if (terms_.damping) rhs -= damping_force(p_, nu_r);
  if (terms_.restoring) rhs -= restoring_force(p_, R);
  if (terms_.inputs) rhs += tau(in, nu_r(0));
  return M_inv_ * rhs;
}

Vector13d VehicleModel::derivative(const Vector13d& x, const StepInputs& in) const {
  const Eigen::Quaterniond q(x(3), x(4), x(5), x(6));
  const Vector6d nu = x.tail<6>();
  Vector13d dx;
  dx.head<3>() = q * nu.head<3>();  // eq. 3.2.13: J_1 v (velocity over ground)
  // q_dot = 0.5 q (x) [0, omega] (unit quaternion form of J_2, eq. 3.2.11)
  const Eigen::Vector3d w = nu.tail<3>();
  dx(3) = -0.5 * (x(4) * w.x() + x(5) * w.y() + x(6) * w.z());
  dx(4) = 0.5 * (x(3) * w.x() + x(5) * w.z() - x(6) * w.y());
  dx(5) = 0.5 * (x(3) * w.y() + x(6) * w.x() - x(4) * w.z());
  dx(6) = 0.5 * (x(3) * w.z() + x(4) * w.y() - x(5) * w.x());
  dx.tail<6>() = acceleration(q, nu, in);
  return dx;
}

void VehicleModel::rk4_step(Vector13d& x, const StepInputs& in, double h) const {
  const Vector13d k1 = derivative(x, in);
  const Vector13d k2 = derivative(x + 0.5 * h * k1, in);
  const Vector13d k3 = derivative(x + 0.5 * h * k2, in);
  const Vector13d k4 = derivative(x + h * k3, in);
  x += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  x.segment<4>(3).normalize();
}

}  // namespace auvsil::vehicle
