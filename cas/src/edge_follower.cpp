#include "auvsil/cas/edge_follower.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

namespace auvsil::cas {

EdgeGains edge_gains(const CasParams& p, double u0) {
  const double J = p.yaw_inertia_kgm2;
  const double a = (p.yaw_damping_nms + p.heading_kd_nms_per_rad) / J;  // inner-loop damping
  const double k = p.heading_kp_nm_per_rad / J;                         // inner-loop stiffness
  const double wo = std::sqrt(k) / p.edge_time_constant_ratio;          // outer poles (7.1)
  const double c3 = a - 2.0 * wo;                                       // third pole
  if (!(c3 > 0.0) || !(u0 > 0.0)) {
    std::ostringstream os;
    os << "cas yaw model gives no stable edge-follower placement (a = " << a
       << " 1/s must exceed 2 w_o = " << 2 * wo << " 1/s): raise heading_kd_nms_per_rad or "
       << "edge_time_constant_ratio";
    throw ParamError(os.str());
  }
  EdgeGains g;
  // (s + w_o)^2 (s + c3) = s^3 + a s^2 + k (1 + L_d) s + k u0 L_p
  g.lp_rad_per_m = wo * wo * c3 / (k * u0);
  g.ld = (wo * wo + 2.0 * wo * c3) / k - 1.0;
  g.poles_real = {-wo, -wo, -c3};
  return g;
}

std::array<std::array<double, 3>, 3> edge_closed_loop(const CasParams& p, const EdgeGains& g,
                                                      double u0) {
  const double J = p.yaw_inertia_kgm2;
  const double a = (p.yaw_damping_nms + p.heading_kd_nms_per_rad) / J;
  const double k = p.heading_kp_nm_per_rad / J;
  return {{{0.0, u0, 0.0}, {0.0, 0.0, 1.0}, {-k * g.lp_rad_per_m, -k * (1.0 + g.ld), -a}}};
}

double nearest_obstacle_ahead_m(const SonarMeasurements& m, const VehicleState& s,
                                const std::array<bool, kFlsBeams>& ice, double altitude_ref_m,
                                double margin_m, bool lower_only, double ignore_above_depth_m) {
  double best = -1.0;
  if (!m.usable) return best;
  const bool vertical = m.fls_configuration == FlsConfiguration::kVertical;
  for (int i = 0; i < kFlsBeams; ++i) {
    const FlsPoint& pt = m.fls[i];
    if (!pt.echo || ice[i] || pt.forward_m <= 0.0) continue;
    if (vertical && lower_only && pt.elevation_rad > 0.0) continue;  // lower FLS part only
    // Only bottom echoes above the desired altitude are obstacles (figure 10.2).
    if (vertical && !(pt.depth_m < s.depth_m + altitude_ref_m - margin_m)) continue;
    if (pt.depth_m <= ignore_above_depth_m) continue;
    if (best < 0.0 || pt.forward_m < best) best = pt.forward_m;
  }
  return best;
}

EdgeMeasurement edge_measure(const SonarMeasurements& m, const VehicleState& s,
                             const std::array<bool, kFlsBeams>& ice, Side side,
                             double altitude_ref_m, const CasParams& p) {
  EdgeMeasurement e;
  // side is the manoeuvre direction (the vehicle passes the obstacle on that side), so the
  // obstacle is on the other side.
  const Range& r = side == Side::kPort ? m.sss_starboard : m.sss_port;
  if (!m.fresh || !r.valid) return e;
  e.side_valid = true;
  // The side-scan returns the shortest range over its 10..80 deg sector: the perpendicular
  // distance to a planar edge abeam or below (the role of eq. 7.1.1's cos).
  e.side_range_m = r.range_m;
  e.distance_m = r.range_m;
  const double ahead =
      nearest_obstacle_ahead_m(m, s, ice, altitude_ref_m, p.edge_ahead_margin_m, true);
  if (ahead > 0.0) {
    // Figure 10.2: the edge runs from the side-scan point abeam to the echo ahead.
    e.ff_valid = true;
    e.ahead_forward_m = ahead;
    e.ff_angle_rad = std::atan2(e.side_range_m, ahead);
  }
  return e;
}

double edge_law(double yaw, Side side, double d, double d_rate, double ff_away, double u0,
                const EdgeGains& g, const CasParams& p) {
  const double sigma = side_sign(side);  // manoeuvre direction: +1 starboard
  const double alpha_fb = std::asin(std::clamp(d_rate / u0, -1.0, 1.0));  // eq. 7.1.6 analogue
  const double fb = -g.lp_rad_per_m * (d - p.edge_distance_m) - g.ld * alpha_fb;  // eq. 10.3.1
  // Feedforward: the measured edge angle (figure 10.2) or, without one, the angle from the
  // distance rate, so that the closed loop is the designed one in both cases.
  const double ff = std::isfinite(ff_away) ? ff_away : -alpha_fb;
  const double away =
      std::clamp(fb + ff, -std::min(p.edge_max_toward_offset_rad, p.edge_max_heading_offset_rad),
                 p.edge_max_heading_offset_rad);
  return yaw + sigma * away;  // + psi (eq. 10.3.1); away from the obstacle = towards side
}

double edge_max_approach_rad(double d_perp_m, double u_mps, const CasParams& p) {
  constexpr double kHalfPi = std::numbers::pi / 2.0;
  const double room = d_perp_m - (p.critical_distance_m + p.trigger_margin_m);
  if (!(room > 0.0)) return 0.0;
  const double radius = u_mps / p.max_yaw_rate_radps;
  const double lag_m = u_mps * p.edge_turn_lag_s;
  const auto need = [&](double a) { return radius * (1.0 - std::cos(a)) + lag_m * std::sin(a); };
  if (need(kHalfPi) <= room) return kHalfPi;
  double lo = 0.0, hi = kHalfPi;  // need() grows monotonically on [0, pi/2]
  for (int i = 0; i < 40; ++i) {
    const double mid = 0.5 * (lo + hi);
    (need(mid) <= room ? lo : hi) = mid;
  }
  return lo;
}

bool edge_approach(const EdgeMeasurement& e, double d_rate_mps, double u_mps, double& d_perp_m,
                   double& angle_rad) {
  if (!e.side_valid) return false;
  const double d = e.side_range_m;
  if (e.ff_valid && e.ahead_forward_m > 0.0) {
    angle_rad = std::atan2(d, e.ahead_forward_m);
    d_perp_m = d * e.ahead_forward_m / std::hypot(d, e.ahead_forward_m);
    return true;
  }
  if (d_rate_mps < 0.0 && u_mps > 0.0) {
    angle_rad = std::asin(std::clamp(-d_rate_mps / u_mps, 0.0, 1.0));
    d_perp_m = d * std::cos(angle_rad);
    return true;
  }
  return false;
}

void EdgeFollower::start(Side side, const GuidanceInput& g, double t_s, const CasParams& p,
                         double u0) {
  side_ = side == Side::kPort ? Side::kPort : Side::kStarboard;
  u0_ = u0;
  gains_ = edge_gains(p, u0);
  active_ = true;
  finished_ = false;
  start_s_ = last_t_s_ = t_s;
  start_along_m_ = g.along_track_m;
  leg_index_ = g.waypoint_index;
  left_line_ = false;
  orbiting_ = false;
  have_yaw_ = false;
  turned_rad_ = 0.0;
  have_prev_ = false;
  d_rate_ = 0.0;
  guard_active_ = false;
  legs_changed_ = 0;
  last_ = {};
}

double EdgeFollower::step(const SonarMeasurements& m, const VehicleState& s, double yaw,
                          const GuidanceInput& g, const std::array<bool, kFlsBeams>& ice,
                          double t_s, const CasParams& p) {
  const double dt = std::clamp(t_s - last_t_s_, 0.0, 1.0);
  last_t_s_ = t_s;
  last_ = edge_measure(m, s, ice, side_, g.altitude_ref_m, p);
  const double sigma = side_sign(side_);
  double psi = yaw;
  guard_active_ = false;
  if (last_.side_valid) {
    const double d = last_.distance_m;
    if (have_prev_ && dt > 0.0) {
      double raw = (d - prev_d_) / dt;
      // A jump no vehicle can make is a change of target (corner, lost edge): no rate.
      if (std::abs(raw) > 3.0 * u0_) raw = 0.0;
      const double tf = p.edge_derivative_filter_s;
      d_rate_ += (raw - d_rate_) * dt / (tf + dt);
    }
    prev_d_ = d;
    have_prev_ = true;
    const double ff = last_.ff_valid ? last_.ff_angle_rad : std::nan("");
    psi = edge_law(yaw, side_, d, d_rate_, ff, u0_, gains_, p);
    double d_perp = 0.0, angle = 0.0;
    if (p.edge_approach_guard && edge_approach(last_, d_rate_, u0_, d_perp, angle)) {
      const double min_away = angle - edge_max_approach_rad(d_perp, u0_, p);
      if (sigma * (psi - yaw) < min_away) {
        psi = yaw + sigma * std::min(min_away, p.edge_max_heading_offset_rad);
        guard_active_ = true;
      }
    }
  } else {
    have_prev_ = false;  // no side measurement: keep the heading
  }
  // End: back on the waypoint line past the obstacle (10.3): nothing ahead any more; or a new leg.
  const double xte_side = sigma * g.cross_track_m;  // > 0 on the manoeuvre's side of the line
  if (xte_side > p.edge_leave_cross_track_m) left_line_ = true;
  const bool clear_ahead =
      nearest_obstacle_ahead_m(m, s, ice, g.altitude_ref_m, p.edge_ahead_margin_m, false) < 0.0;
  const bool back = left_line_ && xte_side <= p.edge_end_cross_track_m &&
                    g.along_track_m > start_along_m_ && clear_ahead;
  // Net heading change: a full turn means it orbits a peak (the "edge" below the vehicle)
  // instead of going round the obstacle towards the line: hand back to the navigation.
  if (have_yaw_) turned_rad_ += yaw - last_yaw_;
  last_yaw_ = yaw;
  have_yaw_ = true;
  if (std::abs(turned_rad_) >= p.edge_max_turns * 2.0 * std::numbers::pi) orbiting_ = true;
  if (g.waypoint_index != leg_index_ && !g.mission_complete) {
    // A new leg (the waypoint was reached or passed round the obstacle, or lies inside it,
    // ch. 13): while the edge is still alongside, go on round it towards the new leg's line,
    // ending on that line with nothing ahead; with nothing alongside, hand back now, unless
    // the vehicle is out wide on the manoeuvre side of the new line (a current set it off
    // the edge): the guidance would steer it back across the obstacle's side blind.
    const Range& r = side_ == Side::kPort ? m.sss_starboard : m.sss_port;
    const bool wide = xte_side > p.edge_leave_cross_track_m;
    if ((r.echo && r.range_m < 2.0 * p.edge_distance_m) || wide) {
      leg_index_ = g.waypoint_index;
      start_along_m_ = g.along_track_m;
      left_line_ = true;
      ++legs_changed_;
    } else {
      finished_ = true;
    }
  }
  if ((back && t_s - start_s_ >= p.edge_min_duration_s) || g.mission_complete || orbiting_)
    finished_ = true;
  return psi;
}

}  // namespace auvsil::cas
