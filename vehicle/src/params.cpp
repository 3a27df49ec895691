#include "auvsil/vehicle/params.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/LU>

namespace auvsil::vehicle {

Matrix6d VehicleParams::rigid_body_mass() const {
  // eq. 3.2.4, first matrix: [m I, -m S(r_g); m S(r_g), I_O].
  const double m = mass_kg;
  const double xg = r_g_m.x(), yg = r_g_m.y(), zg = r_g_m.z();
  Matrix6d M = Matrix6d::Zero();
  M.topLeftCorner<3, 3>() = m * Eigen::Matrix3d::Identity();
  Eigen::Matrix3d S;
  S << 0, -zg, yg, zg, 0, -xg, -yg, xg, 0;
  M.topRightCorner<3, 3>() = -m * S;
  M.bottomLeftCorner<3, 3>() = m * S;
  M.bottomRightCorner<3, 3>() = inertia_kgm2;
  return M;
}

Matrix6d VehicleParams::added_mass() const {
  // eq. 3.2.4, second matrix, for a body with port/starboard and top/bottom symmetry.
  Matrix6d A = Matrix6d::Zero();
  A.diagonal() << -X_udot, -Y_vdot, -Z_wdot, -K_pdot, -M_qdot, -N_rdot;
  A(1, 5) = A(5, 1) = -Y_rdot;
  A(2, 4) = A(4, 2) = -Z_qdot;
  return A;
}

Matrix64d VehicleParams::fin_lift_matrix() const {
  // eq. 3.2.20; fins at x = -lx (aft). Yaw row: N = x F_y = -Y lx for both vertical fins
  // (the source's yaw row gives them opposite signs, which contradicts its sway row).
  const double Y = Y_du2, Z = Z_du2, lx = fin_lx_m, ly = fin_ly_m, lz = fin_lz_m;
  Matrix64d B = Matrix64d::Zero();
  B.row(1) << Y, Y, 0, 0;
  B.row(2) << 0, 0, Z, Z;
  B.row(3) << Y * lz, -Y * lz, -Z * ly, Z * ly;
  B.row(4) << 0, 0, Z * lx, Z * lx;
  B.row(5) << -Y * lx, -Y * lx, 0, 0;
  return B;
}

double speed_for_propeller_rps(const VehicleParams& p, double n) {
  // T_nn n|n| - T_nu |n| u + X_u|u| u|u| = 0 for u >= 0 (n >= 0).
  const double a = -p.X_uabsu, b = p.T_nu * std::abs(n), c = -p.T_nn * n * std::abs(n);
  if (n <= 0.0 || a <= 0.0) return 0.0;
  return (-b + std::sqrt(b * b - 4.0 * a * c)) / (2.0 * a);
}

double propeller_rps_for_speed(const VehicleParams& p, double u) {
  if (u <= 0.0) return 0.0;
  // T_nn n^2 - T_nu u n - a u^2 = 0, n > 0.
  const double a = -p.X_uabsu;
  const double b = p.T_nu * u;
  return (b + std::sqrt(b * b + 4.0 * p.T_nn * a * u * u)) / (2.0 * p.T_nn);
}

LinearisedRotation linearise_rotation(const VehicleParams& p, double u0) {
  LinearisedRotation L;
  L.u0_mps = u0;
  const Matrix6d M = p.mass_matrix();
  L.mass = M.bottomRightCorner<3, 3>().diagonal().asDiagonal();
  const double au = std::abs(u0);
  L.damping.diagonal() << -p.K_up * au, -p.M_uq * au, -p.N_ur * au;
  L.zg_w_nm = p.r_g_m.z() * p.weight_n - p.r_b_m.z() * p.buoyancy_n;
  L.fin_torque_per_rad = p.fin_lift_matrix().bottomRows<3>() * u0 * au;
  L.propeller_rps = propeller_rps_for_speed(p, u0);
  const double n = L.propeller_rps;
  L.propeller_torque_nm = p.Q_nn * n * std::abs(n) - p.Q_nu * std::abs(n) * u0;
  const Eigen::Matrix3d Minv = L.mass.inverse();
  L.A.topLeftCorner<3, 3>() = -Minv * L.damping;
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  G(0, 0) = L.zg_w_nm;  // roll stiffness
  G(1, 1) = L.zg_w_nm;  // pitch stiffness (eq. 5.1.8)
  L.A.topRightCorner<3, 3>() = -Minv * G;
  L.A.bottomLeftCorner<3, 3>() = Eigen::Matrix3d::Identity();  // eq. 5.1.10
  L.B.topRows<3>() = Minv * L.fin_torque_per_rad;
  return L;
}

VehicleParams with_model_error(const VehicleParams& nominal, double fraction, uint64_t seed) {
  VehicleParams p = nominal;
  if (fraction <= 0.0) return p;
  std::mt19937_64 rng(seed);
  // Uniform in [1 - fraction, 1 + fraction] from the top 53 bits (the same on every platform).
  const auto factor = [&] {
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    return 1.0 + fraction * (2.0 * u - 1.0);
  };
  const double m = factor();
  p.mass_kg *= m;
  p.inertia_kgm2 *= m;
  p.weight_n *= m;
  p.buoyancy_n *= m;
  for (double* c : {&p.X_udot,  &p.Y_vdot,  &p.Z_wdot,  &p.K_pdot,  &p.M_qdot,  &p.N_rdot,
                    &p.Y_rdot,  &p.Z_qdot,  &p.X_uabsu, &p.Y_uv,    &p.Y_ur,    &p.Z_uw,
                    &p.Z_uq,    &p.K_up,    &p.M_uw,    &p.M_uq,    &p.N_uv,    &p.N_ur,
                    &p.Y_vabsv, &p.Y_rabsr, &p.Z_wabsw, &p.Z_qabsq, &p.K_pabsp, &p.M_wabsw,
                    &p.M_qabsq, &p.N_vabsv, &p.N_rabsr, &p.Y_du2,   &p.Z_du2})
    *c *= factor();
  return p;
}

}  // namespace auvsil::vehicle
