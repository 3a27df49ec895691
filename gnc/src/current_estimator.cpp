#include "auvsil/gnc/current_estimator.hpp"

#include <cmath>
#include <stdexcept>

#include "auvsil/math/rotation.hpp"

namespace auvsil::gnc {

CurrentEstimator::CurrentEstimator(const CurrentEstimatorConfig& cfg) : cfg_(cfg) {
  if (!(cfg_.time_constant_s > 0.0 && std::isfinite(cfg_.time_constant_s)) ||
      !(cfg_.max_current_mps > 0.0 && std::isfinite(cfg_.max_current_mps)) ||
      !(cfg_.max_age_s > 0.0 && std::isfinite(cfg_.max_age_s)))
    throw std::invalid_argument("current estimator: every figure must be finite and > 0");
}

bool CurrentEstimator::update(double t_s, const NavState& nav,
                              const Eigen::Vector3d& water_velocity_body_mps,
                              const Eigen::Vector3d& dvl_position_body_m) {
  const Eigen::Vector3d v_body(nav.u_mps, nav.v_mps, nav.w_mps);
  const Eigen::Vector3d w_body(nav.p_radps, nav.q_radps, nav.r_radps);
  const bool finite = std::isfinite(t_s) && v_body.allFinite() && w_body.allFinite() &&
                      std::isfinite(nav.roll_rad) && std::isfinite(nav.pitch_rad) &&
                      std::isfinite(nav.yaw_rad) && water_velocity_body_mps.allFinite() &&
                      dvl_position_body_m.allFinite();
  if (!finite || (last_t_s_ >= 0.0 && t_s < last_t_s_)) {
    ++refused_;
    return false;
  }
  const Eigen::Matrix3d r_nb = math::rotation_body_to_ned(nav.roll_rad, nav.pitch_rad, nav.yaw_rad);
  const Eigen::Vector3d c_ned =
      r_nb * (v_body + w_body.cross(dvl_position_body_m) - water_velocity_body_mps);
  if (std::hypot(c_ned.x(), c_ned.y()) > cfg_.max_current_mps) {
    ++refused_;
    return false;
  }
  if (accepted_ == 0) first_t_s_ = t_s;
  const double dt = last_t_s_ < 0.0 ? 0.0 : t_s - last_t_s_;
  // Running mean while the samples span less than one time constant, then the low-pass
  // (an exact first-order step for the sample's interval).
  const double gain = (t_s - first_t_s_ < cfg_.time_constant_s)
                          ? 1.0 / static_cast<double>(accepted_ + 1)
                          : 1.0 - std::exp(-dt / cfg_.time_constant_s);
  north_mps_ += gain * (c_ned.x() - north_mps_);
  east_mps_ += gain * (c_ned.y() - east_mps_);
  last_t_s_ = t_s;
  ++accepted_;
  return true;
}

CurrentEstimate CurrentEstimator::at(double t_s) const {
  CurrentEstimate e;
  if (accepted_ == 0 || !(t_s - last_t_s_ <= cfg_.max_age_s)) return e;
  e.north_mps = north_mps_;
  e.east_mps = east_mps_;
  e.valid = true;
  return e;
}

}  // namespace auvsil::gnc
