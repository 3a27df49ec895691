#include "auvsil/gnc/linear_model.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace auvsil::gnc {
namespace {
void positive(double v, const char* name) {
  if (!std::isfinite(v) || v <= 0.0)
    throw std::invalid_argument(std::string("vehicle autopilot parameter ") + name +
                                " must be finite and > 0");
}
void finite(double v, const char* name) {
  if (!std::isfinite(v))
    throw std::invalid_argument(std::string("vehicle autopilot parameter ") + name +
                                " must be finite");
}
}  // namespace

void VehicleAutopilotParams::validate() const {
  positive(u0_mps, "u0_mps");
  positive(roll_inertia_kgm2, "roll_inertia_kgm2");
  positive(pitch_inertia_kgm2, "pitch_inertia_kgm2");
  positive(yaw_inertia_kgm2, "yaw_inertia_kgm2");
  finite(roll_damping_nms, "roll_damping_nms");
  finite(pitch_damping_nms, "pitch_damping_nms");
  finite(yaw_damping_nms, "yaw_damping_nms");
  finite(zg_w_nm, "zg_w_nm");
  finite(mass_kg, "mass_kg");
  finite(zg_m, "zg_m");
  finite(prop_q_nn, "prop_q_nn");
  finite(prop_q_nu, "prop_q_nu");
  positive(fin_max_rad, "fin_max_rad");
  if (!std::isfinite(fin_rate_max_radps) || fin_rate_max_radps < 0.0)
    throw std::invalid_argument("vehicle autopilot parameter fin_rate_max_radps must be >= 0");
  if (!fin_moment_per_rad_u2.allFinite())
    throw std::invalid_argument("vehicle autopilot parameter fin_moment_per_rad_u2 not finite");
  // Each fin pair must control its axis and roll (table 5.1 needs both).
  const auto& b = fin_moment_per_rad_u2;
  const double det_yaw = b(0, 0) * b(2, 1) - b(0, 1) * b(2, 0);
  const double det_pitch = b(0, 2) * b(1, 3) - b(0, 3) * b(1, 2);
  if (std::abs(det_yaw) <= 1e-12 || std::abs(det_pitch) <= 1e-12)
    throw std::invalid_argument(
        "vehicle autopilot parameter fin_moment_per_rad_u2: the top/bottom pair must give yaw and "
        "roll moments and the port/starboard pair pitch and roll moments independently");
}

LinearModel build_linear_model(const VehicleAutopilotParams& p) {
  p.validate();
  LinearModel m;
  m.A.setZero();
  m.B_torque.setZero();
  // eq. 5.1.7-5.1.9
  m.A(0, 0) = -p.roll_damping_nms / p.roll_inertia_kgm2;
  // Roll restoring z_g W phi: physically present (CG below CB) though eq. 5.1.7 omits it.
  m.A(0, 3) = -p.zg_w_nm / p.roll_inertia_kgm2;
  m.A(1, 1) = -p.pitch_damping_nms / p.pitch_inertia_kgm2;
  m.A(1, 4) = -p.zg_w_nm / p.pitch_inertia_kgm2;
  m.A(2, 2) = -p.yaw_damping_nms / p.yaw_inertia_kgm2;
  // eq. 5.1.10
  m.A(3, 0) = 1.0;
  m.A(4, 1) = 1.0;
  m.A(5, 2) = 1.0;
  m.B_torque(0, 0) = 1.0 / p.roll_inertia_kgm2;
  m.B_torque(1, 1) = 1.0 / p.pitch_inertia_kgm2;
  m.B_torque(2, 2) = 1.0 / p.yaw_inertia_kgm2;
  // eq. 5.2.1: fin deflections through the moment rows of B_l at u0^2.
  m.B_fin = m.B_torque * p.fin_moment_per_rad_u2 * (p.u0_mps * p.u0_mps);
  return m;
}

void build_integral_roll_model(const LinearModel& m, Eigen::Matrix<double, 7, 7>& A,
                               Eigen::Matrix<double, 7, 3>& B) {
  A.setZero();
  B.setZero();
  A.topLeftCorner<6, 6>() = m.A;
  A(6, 3) = 1.0;  // d/dt int(phi) = phi  (eq. 5.4.1)
  B.topRows<6>() = m.B_torque;
}

}  // namespace auvsil::gnc
