#include "auvsil/gnc/allocation.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

namespace auvsil::gnc {
namespace {

// Pair (i, j) with axis row a: G = [[K_i K_j]; [A_i A_j]].
FinAllocator::PairModes pair_modes(const Eigen::Matrix<double, 3, 4>& b, int i, int j, int axis) {
  Eigen::Matrix2d g;
  g << b(0, i), b(0, j), b(axis, i), b(axis, j);
  if (!g.allFinite() || std::abs(g.determinant()) <= 1e-12 * std::max(1.0, g.squaredNorm()))
    throw std::invalid_argument(
        "fin allocation: a fin pair cannot give its axis moment and roll "
        "independently (singular fin moment matrix)");
  const Eigen::Matrix2d gi = g.inverse();
  FinAllocator::PairModes m;
  const Eigen::Vector2d ec = gi.col(1);  // unit axis moment, no roll
  const Eigen::Vector2d ed = gi.col(0);  // unit roll moment, no axis moment
  const double sc = ec.cwiseAbs().maxCoeff(), sd = ed.cwiseAbs().maxCoeff();
  m.common = ec / sc;
  m.differential = ed / sd;
  m.axis_gain = 1.0 / sc;
  m.roll_gain = 1.0 / sd;
  return m;
}

}  // namespace

FinAllocator::FinAllocator(const Eigen::Matrix<double, 3, 4>& fin_moment_nm_per_rad,
                           double fin_max_rad)
    : b_(fin_moment_nm_per_rad), max_(fin_max_rad) {
  if (!(std::isfinite(fin_max_rad) && fin_max_rad > 0.0))
    throw std::invalid_argument("fin allocation: fin limit must be > 0");
  yaw_ = pair_modes(b_, 0, 1, 2);
  pitch_ = pair_modes(b_, 2, 3, 1);
}

AllocationResult FinAllocator::allocate(const Eigen::Vector3d& torque_nm, Priority priority) const {
  AllocationResult out;
  Eigen::Vector3d tau = torque_nm;
  for (int k = 0; k < 3; ++k)
    if (!std::isfinite(tau(k))) tau(k) = 0.0;  // a broken demand never moves the fins

  // Steps 2-3: axis torques with the common modes, within saturation.
  const double cy = std::clamp(tau(2) / yaw_.axis_gain, -max_, max_);
  const double cp = std::clamp(tau(1) / pitch_.axis_gain, -max_, max_);
  double mag_cy = std::abs(cy), mag_cp = std::abs(cp);
  // Step 4: available deflection of each pair.
  double ay = max_ - mag_cy, ap = max_ - mag_cp;
  // Step 5: roll torque by differential deflection, equal in both pairs where possible.
  const double need = std::abs(tau(0));
  const double sgn = tau(0) >= 0.0 ? 1.0 : -1.0;
  const double gy = yaw_.roll_gain, gp = pitch_.roll_gain;
  auto split = [&](double total, double cap_y, double cap_p, double& dy, double& dp) {
    const double eq = total / (gy + gp);
    if (eq <= cap_y && eq <= cap_p) {
      dy = dp = eq;
    } else if (cap_y < cap_p) {
      dy = cap_y;
      dp = std::min(cap_p, (total - gy * dy) / gp);
    } else {
      dp = cap_p;
      dy = std::min(cap_y, (total - gp * dp) / gy);
    }
  };
  double dy = 0.0, dp = 0.0;
  split(need, ay, ap, dy, dp);
  double remaining = need - gy * dy - gp * dp;
  // Step 6 (roll priority only): relax pitch and yaw by equal deflections to make room.
  if (priority == Priority::kRoll && remaining > 1e-12 * std::max(1.0, need)) {
    double xy = 0.0, xp = 0.0;
    split(remaining, mag_cy, mag_cp, xy, xp);
    mag_cy -= xy;
    mag_cp -= xp;
    dy += xy;
    dp += xp;
    out.axis_reduced = (xy > 0.0 || xp > 0.0);
    remaining = need - gy * dy - gp * dp;
  }
  out.roll_limited = remaining > 1e-9 * std::max(1.0, need);
  const double cy_f = std::copysign(mag_cy, cy), cp_f = std::copysign(mag_cp, cp);
  const Eigen::Vector2d yaw_fins = cy_f * yaw_.common + sgn * dy * yaw_.differential;
  const Eigen::Vector2d pitch_fins = cp_f * pitch_.common + sgn * dp * pitch_.differential;
  out.fin_rad = {std::clamp(yaw_fins(0), -max_, max_), std::clamp(yaw_fins(1), -max_, max_),
                 std::clamp(pitch_fins(0), -max_, max_), std::clamp(pitch_fins(1), -max_, max_)};
  Eigen::Vector4d f(out.fin_rad[0], out.fin_rad[1], out.fin_rad[2], out.fin_rad[3]);
  out.torque_nm = b_ * f;
  return out;
}

}  // namespace auvsil::gnc
