#include "auvsil/gnc/guidance.hpp"
#include <numbers>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

#include "auvsil/math/rotation.hpp"

#include "auvsil/math/angles.hpp"

namespace auvsil::gnc {

void along_cross_track(double start_n, double start_e, double end_n, double end_e, double n,
                       double e, double& along_m, double& cross_m, double& leg_heading_rad) {
  leg_heading_rad = std::atan2(end_e - start_e, end_n - start_n);
  const double c = std::cos(leg_heading_rad), s = std::sin(leg_heading_rad);
  // eq. 6.1.1: [d_a d_x 1]^T = (A_wp^n)^-1 [x y 1]^T
  Eigen::Matrix3d a;
  a << c, -s, start_n, s, c, start_e, 0, 0, 1;
  const Eigen::Vector3d d = a.inverse() * Eigen::Vector3d(n, e, 1.0);
  along_m = d(0);
  cross_m = d(1);
}

LosGuidance::LosGuidance(const LosConfig& cfg, double start_n, double start_e,
                         std::vector<LosWaypoint> waypoints)
    : cfg_(cfg), start_n_(start_n), start_e_(start_e), wps_(std::move(waypoints)) {
  if (!(cfg_.lookahead_m > 0.0) || !std::isfinite(cfg_.lookahead_m))
    throw std::invalid_argument("LOS: lookahead_m must be > 0");
  if (!(cfg_.acceptance_radius_m > 0.0) || !std::isfinite(cfg_.acceptance_radius_m))
    throw std::invalid_argument("LOS: acceptance_radius_m must be > 0");
  if (!(cfg_.integral_gain >= 0.0) || !(cfg_.integral_limit_m >= 0.0))
    throw std::invalid_argument("LOS: integral gain and limit must be >= 0");
  if (!(cfg_.max_crab_rad >= 0.0 && cfg_.max_crab_rad < 1.5))
    throw std::invalid_argument("LOS: max_crab_rad must be in [0, 1.5)");
  if (!std::isfinite(start_n) || !std::isfinite(start_e))
    throw std::invalid_argument("LOS: start position not finite");
  for (const auto& w : wps_)
    if (!std::isfinite(w.north_m) || !std::isfinite(w.east_m) || !std::isfinite(w.altitude_m))
      throw std::invalid_argument("LOS: waypoint not finite");
  out_.waypoint_index = wps_.empty() ? -1 : 0;
  out_.mission_complete = wps_.empty();
  if (wps_.empty()) index_ = 0;
}

double crab_angle_rad(double chi_rad, const CurrentInput& c, double max_crab_rad) {
  if (!c.valid || !std::isfinite(c.north_mps) || !std::isfinite(c.east_mps) ||
      !std::isfinite(c.speed_through_water_mps))
    return 0.0;
  constexpr double kMinSpeedMps = 0.5;  // slower than this the crab is not flown
  if (c.speed_through_water_mps < kMinSpeedMps) return 0.0;
  const double c_perp = -c.north_mps * std::sin(chi_rad) + c.east_mps * std::cos(chi_rad);
  const double ratio = std::clamp(c_perp / c.speed_through_water_mps, -1.0, 1.0);
  return std::clamp(-std::asin(ratio), -max_crab_rad, max_crab_rad);
}

LosOutput LosGuidance::update(double north_m, double east_m, double vehicle_yaw_rad, double dt_s,
                              const CurrentInput& current) {
  if (!std::isfinite(north_m) || !std::isfinite(east_m) || !std::isfinite(vehicle_yaw_rad))
    return out_;  // hold the last output on a broken estimate
  yaw_unwrapped_ = have_yaw_ ? math::unwrap_near(vehicle_yaw_rad, yaw_unwrapped_) : vehicle_yaw_rad;
  have_yaw_ = true;
  LosOutput o;
  o.switched = skip_pending_;  // a skip() since the last update began a new leg
  skip_pending_ = false;
  const int n = static_cast<int>(wps_.size());
  auto leg_start = [&](int i, double& sn, double& se) {
    if (i == 0) {
      sn = start_n_;
      se = start_e_;
    } else {
      sn = wps_[i - 1].north_m;
      se = wps_[i - 1].east_m;
    }
  };
  // Circle of acceptance; skip every waypoint already inside it.
  while (index_ < n) {
    const auto& w = wps_[index_];
    const double dist = std::hypot(w.north_m - north_m, w.east_m - east_m);
    bool reached = dist <= cfg_.acceptance_radius_m;
    if (!reached && cfg_.switch_past_leg_end) {
      double sn, se, da, dx, hd;
      leg_start(index_, sn, se);
      const double len = std::hypot(w.north_m - sn, w.east_m - se);
      along_cross_track(sn, se, w.north_m, w.east_m, north_m, east_m, da, dx, hd);
      reached = len > 1e-9 && da > len;
    }
    if (!reached) break;
    ++index_;
    y_int_ = 0.0;
    o.switched = true;
  }
  if (index_ >= n) {
    o = out_;
    o.mission_complete = true;
    o.switched = false;
    o.yaw_ref_rad = out_.yaw_ref_rad;
    out_ = o;
    return out_;
  }
  const auto& w = wps_[index_];
  double sn, se;
  leg_start(index_, sn, se);
  o.waypoint_index = index_;
  o.leg_start_north_m = sn;
  o.leg_start_east_m = se;
  o.leg_end_north_m = w.north_m;
  o.leg_end_east_m = w.east_m;
  o.altitude_ref_m = w.altitude_m;
  o.distance_to_waypoint_m = std::hypot(w.north_m - north_m, w.east_m - east_m);
  double psi_d;
  if (std::hypot(w.north_m - sn, w.east_m - se) < 1e-9) {
    // Degenerate leg (start on the waypoint): aim straight at it.
    psi_d = std::atan2(w.east_m - east_m, w.north_m - north_m);
    o.leg_heading_rad = psi_d;
  } else {
    along_cross_track(sn, se, w.north_m, w.east_m, north_m, east_m, o.along_track_m,
                      o.cross_track_m, o.leg_heading_rad);
    const double m = cfg_.lookahead_m;
    if (cfg_.integral) {
      // Borhaug et al. 2008
      const double e = o.cross_track_m + cfg_.integral_gain * y_int_;
      psi_d = o.leg_heading_rad - std::atan2(e, m);
      if (dt_s > 0.0 && std::isfinite(dt_s) && std::abs(o.cross_track_m) < cfg_.integral_active_m) {
        y_int_ += dt_s * m * o.cross_track_m / (e * e + m * m);
        if (cfg_.integral_gain > 0.0) {
          const double lim = cfg_.integral_limit_m / cfg_.integral_gain;
          y_int_ = std::clamp(y_int_, -lim, lim);
        }
      }
    } else {
      // eq. 6.1.2: aiming point m ahead on the leg; eq. 6.1.3
      const double c = std::cos(o.leg_heading_rad), s = std::sin(o.leg_heading_rad);
      const double xa = sn + c * (o.along_track_m + m);
      const double ya = se + s * (o.along_track_m + m);
      psi_d = std::atan2(ya - east_m, xa - north_m);
    }
  }
  if (cfg_.current_feedforward) {
    o.crab_rad = crab_angle_rad(psi_d, current, cfg_.max_crab_rad);
    psi_d += o.crab_rad;
  }
  // Shortest turn from the vehicle's unwrapped heading (360 deg crossings).
  // Keep the previous branch while it is within pi + 20 deg of the heading, so a
  // target straight astern does not flip the turn direction every update.
  const double nearest = math::unwrap_near(psi_d, yaw_unwrapped_);
  const double keep = math::unwrap_near(psi_d, out_.yaw_ref_rad);
  constexpr double kHysteresis = math::deg_to_rad(20.0);
  o.yaw_ref_rad = (have_ref_ && std::abs(keep - yaw_unwrapped_) <= std::numbers::pi + kHysteresis)
                      ? keep
                      : nearest;
  have_ref_ = true;
  o.mission_complete = false;
  out_ = o;
  return out_;
}

bool LosGuidance::skip(int index) {
  if (index < 0 || index != index_ || index_ >= static_cast<int>(wps_.size())) return false;
  ++index_;
  y_int_ = 0.0;
  skip_pending_ = true;
  return true;
}

}  // namespace auvsil::gnc
