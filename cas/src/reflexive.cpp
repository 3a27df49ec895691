#include "auvsil/cas/reflexive.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

#include "auvsil/cas/line_fit.hpp"
#include "auvsil/math/rotation.hpp"

namespace auvsil::cas {

namespace {
constexpr double kPi = std::numbers::pi;

// FLS point in the pitch frame: x along the current pitch, y up perpendicular to it.
struct PitchPoint {
  double x, y;
};
PitchPoint to_pitch_frame(const FlsPoint& pt, double pitch_rad) {
  const double s = pt.forward_m, h = -pt.ned_rel_m.z();
  const double c = std::cos(pitch_rad), sn = std::sin(pitch_rad);
  return {s * c + h * sn, -s * sn + h * c};
}

// The bottom face above FLS echo i (at L in the pitch frame), for case 1's gradient: the
// line through L and its partner, the nearest echo above at least gradient_min_baseline_m
// away (the thesis's pair; noise of adjacent beams would make the gradient meaningless),
// or with gradient_fit_length_m set, the total-least-squares line through the contiguous
// echoes above L up to that far (no gap wider than face_gap_m), which averages the range
// noise. Echoes only, no ice, beams rising.
struct FaceLine {
  PitchPoint anchor;    // L, or its projection on the fitted line
  double gradient_rad;  // relative gradient, from the pitch line, towards the top
  PitchPoint top;       // the upper partner, or the last point of the fit
  int top_beam;
};
std::optional<FaceLine> face_above(const SonarMeasurements& m,
                                   const std::array<bool, kFlsBeams>& ice, int i,
                                   const PitchPoint& L, double pitch_rad, const CasParams& p) {
  const bool fit = p.gradient_fit_length_m > p.gradient_min_baseline_m;
  std::array<double, kFlsBeams> xs{}, ys{};
  int n = 0;
  xs[n] = L.x, ys[n++] = L.y;
  PitchPoint prev = L, top = L;
  int top_beam = -1;
  for (int j = i + 1; j < kFlsBeams; ++j) {
    const FlsPoint& up = m.fls[j];
    if (!up.echo || ice[j] || up.elevation_rad <= m.fls[i].elevation_rad) break;
    const PitchPoint P = to_pitch_frame(up, pitch_rad);
    const double dist = std::hypot(P.x - L.x, P.y - L.y);
    if (!fit) {
      if (dist < p.gradient_min_baseline_m) continue;
      top = P, top_beam = j;
      break;
    }
    if (std::hypot(P.x - prev.x, P.y - prev.y) > p.face_gap_m) break;
    if (dist > p.gradient_fit_length_m && top_beam >= 0) break;
    xs[n] = P.x, ys[n++] = P.y, prev = P;
    if (dist >= p.gradient_min_baseline_m) top = P, top_beam = j;
    if (dist > p.gradient_fit_length_m) break;  // the partner alone lies beyond the fit
  }
  if (top_beam < 0) return std::nullopt;
  FaceLine face{L, std::atan2(top.y - L.y, top.x - L.x), top, top_beam};
  if (fit && n > 2) {
    const LineFit f = fit_line_tls(xs.data(), ys.data(), n);
    double dx = std::cos(f.angle_rad), dy = std::sin(f.angle_rad);
    if (dx * (top.x - L.x) + dy * (top.y - L.y) < 0.0) dx = -dx, dy = -dy;  // towards the top
    const double t = (L.x - f.cx) * dx + (L.y - f.cy) * dy;
    face.anchor = {f.cx + t * dx, f.cy + t * dy};
    face.gradient_rad = std::atan2(dy, dx);
  }
  return face;
}

double speed_of(const VehicleState& s, const CasParams& p) {
  return std::isfinite(s.u_mps) && s.u_mps >= p.min_speed_mps ? s.u_mps : p.nominal_speed_mps;
}

// Signed turn from `from` to `to` (mod 2 pi) going in direction sign (+1 increasing yaw).
double turn_in_direction(double from_rad, double to_rad, double sign) {
  double d = math::wrap_pi(to_rad - from_rad);
  if (sign > 0 && d < 0) d += 2 * kPi;
  if (sign < 0 && d > 0) d -= 2 * kPi;
  return d;
}
}  // namespace

CirclePoint pitch_circle_point(double r, double th) {
  return {r * std::sin(th), r - r * std::cos(th)};  // eq. 10.2.1
}

double closest_distance_eq_10_2_2(double fls_dist_m, double r, double th) {
  const CirclePoint c = pitch_circle_point(r, th);
  const double dx = fls_dist_m - c.x_m;
  // eq. 10.2.2 with the angle of the line from the circle point to the FLS hit measured from
  // the pitch line: |PQ| sin(theta + atan(y / (FLS_dist - x))) (see header).
  return std::hypot(dx, c.y_m) * std::sin(th + std::atan2(c.y_m, dx));
}

double closest_distance(double xb, double yb, double r, double th) {
  const CirclePoint c = pitch_circle_point(r, th);
  // Signed distance of the circle point from the bottom line through (xb, yb) at angle th;
  // reduces to eq. 10.2.2 for yb = 0.
  return -(c.x_m - xb) * std::sin(th) + (c.y_m - yb) * std::cos(th);
}

namespace {
double point_segment_distance(double px, double py, double ax, double ay, double bx, double by) {
  const double vx = bx - ax, vy = by - ay;
  const double l2 = vx * vx + vy * vy;
  double t = l2 > 0 ? ((px - ax) * vx + (py - ay) * vy) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (ax + t * vx), py - (ay + t * vy));
}

double segment_distance(double ax, double ay, double bx, double by, double cx, double cy, double dx,
                        double dy) {
  // Proper intersection: the segments cross.
  const auto cross = [](double ux, double uy, double vx, double vy) { return ux * vy - uy * vx; };
  const double d1 = cross(bx - ax, by - ay, cx - ax, cy - ay);
  const double d2 = cross(bx - ax, by - ay, dx - ax, dy - ay);
  const double d3 = cross(dx - cx, dy - cy, ax - cx, ay - cy);
  const double d4 = cross(dx - cx, dy - cy, bx - cx, by - cy);
  if (((d1 > 0) != (d2 > 0)) && ((d3 > 0) != (d4 > 0))) return 0.0;
  return std::min({point_segment_distance(ax, ay, cx, cy, dx, dy),
                   point_segment_distance(bx, by, cx, cy, dx, dy),
                   point_segment_distance(cx, cy, ax, ay, bx, by),
                   point_segment_distance(dx, dy, ax, ay, bx, by)});
}
}  // namespace

double pitch_limited_path_distance(double xb, double yb, double rel_gradient_rad, double length_m,
                                   double radius_m, double turn_rad) {
  // Path: arc of radius r from the current pitch up by turn_rad (2 deg chords), then straight
  // on at the pitch limit; least distance to the bottom segment from (xb, yb).
  const double ex = xb + length_m * std::cos(rel_gradient_rad);
  const double ey = yb + length_m * std::sin(rel_gradient_rad);
  const int n_arc = std::max(1, static_cast<int>(std::ceil(turn_rad / (2.0 * kPi / 180.0))));
  double best = 1e300;
  CirclePoint prev = pitch_circle_point(radius_m, 0.0);
  for (int k = 1; k <= n_arc; ++k) {
    const CirclePoint c = pitch_circle_point(radius_m, turn_rad * k / n_arc);
    best = std::min(best, segment_distance(prev.x_m, prev.y_m, c.x_m, c.y_m, xb, yb, ex, ey));
    prev = c;
  }
  best = std::min(best, segment_distance(prev.x_m, prev.y_m, prev.x_m + 300.0 * std::cos(turn_rad),
                                         prev.y_m + 300.0 * std::sin(turn_rad), xb, yb, ex, ey));
  return best;
}

TriggerResult pitch_rate_trigger(const SonarMeasurements& m, const VehicleState& s,
                                 const std::array<bool, kFlsBeams>& ice, const CasParams& p) {
  TriggerResult best;
  if (!m.usable || m.fls_configuration != FlsConfiguration::kVertical) return best;
  const double r = p.pitch_radius_m(speed_of(s, p));
  // Pitch change still available before the pitch limit.
  const double authority = std::max(0.0, p.pitch_limit_rad - s.pitch_rad);
  double dmin = 1e300;
  for (int i = 0; i + 1 < kFlsBeams; ++i) {
    const FlsPoint& lo = m.fls[i];
    if (!lo.echo || ice[i]) continue;
    const PitchPoint L = to_pitch_frame(lo, s.pitch_rad);
    if (L.x <= 0.0) continue;
    const std::optional<FaceLine> face = face_above(m, ice, i, L, s.pitch_rad, p);
    if (!face) continue;
    const int j = face->top_beam;
    const PitchPoint U = face->top;
    double th = face->gradient_rad;  // relative bottom gradient
    if (th > 0.0) {
      th = std::min(th, kPi / 2);
      double d;
      if (th <= authority) {
        d = closest_distance(face->anchor.x, face->anchor.y, r, th);  // eqs. 10.2.1-10.2.2
      } else {
        // Steeper than the pitch limit allows: the circle never gets parallel. The path
        // (arc to the pitch limit, then straight) against the face seen so far: up to the
        // top of the contiguous echoes above, and beyond it by gradient_extrapolation_m
        // when the face runs out of the top of the fan (its top is not in view).
        int k = j;
        PitchPoint top = U;
        while (k + 1 < kFlsBeams && m.fls[k + 1].echo && !ice[k + 1]) {
          const PitchPoint nx = to_pitch_frame(m.fls[k + 1], s.pitch_rad);
          if (std::hypot(nx.x - top.x, nx.y - top.y) > p.face_gap_m) break;
          top = nx;
          ++k;
        }
        const bool open_top = k == kFlsBeams - 1;
        const double y_end = std::max(top.y, U.y) + (open_top ? p.gradient_extrapolation_m : 0.0);
        const double len = std::min(200.0, std::max(0.0, (y_end - face->anchor.y) / std::sin(th)));
        d = pitch_limited_path_distance(face->anchor.x, face->anchor.y, th, len, r, authority);
      }
      if (d < dmin) {
        dmin = d;
        best.beam = i;
      }
    }
  }
  if (dmin < p.critical_distance_m + p.trigger_margin_m) {
    best.trigger = Trigger::kPitchRate;
    best.distance_m = dmin;
  } else {
    best.beam = -1;
  }
  return best;
}

TriggerResult pitch_limit_trigger(const SonarMeasurements& m, const VehicleState& s,
                                  const CasParams& p) {
  TriggerResult res;
  if (!m.usable || std::abs(s.pitch_rad) < p.pitch_limit_rad - p.max_pitch_tolerance_rad)
    return res;
  double dmin = 1e300;
  for (int i = 0; i < kFlsBeams; ++i) {
    const FlsPoint& pt = m.fls[i];
    if (!pt.echo) continue;
    const PitchPoint P = to_pitch_frame(pt, s.pitch_rad);
    // The straight path along the (maxed) pitch passes |y| from the echo.
    if (P.x > 0.0 && std::abs(P.y) < dmin) {
      dmin = std::abs(P.y);
      res.beam = i;
    }
  }
  if (dmin < p.critical_distance_m + p.trigger_margin_m) {
    res.trigger = Trigger::kPitchLimit;
    res.distance_m = dmin;
  } else {
    res.beam = -1;
  }
  return res;
}

TriggerResult breach_trigger(const SonarMeasurements& m, const CasParams& p) {
  TriggerResult res;
  if (!m.fresh) return res;
  double dmin = 1e300;
  for (const Range* r :
       {&m.vertical_altimeter, &m.forward_altimeter, &m.sss_port, &m.sss_starboard})
    if (r->echo) dmin = std::min(dmin, r->range_m);
  for (int i = 0; i < kFlsBeams; ++i) {
    if (m.fls[i].echo && m.fls[i].range_m < dmin) {
      dmin = m.fls[i].range_m;
      res.beam = i;
    }
  }
  if (dmin < p.critical_distance_m + p.breach_margin_m) {
    res.trigger = Trigger::kCriticalBreach;
    res.distance_m = dmin;
  } else {
    res.beam = -1;
  }
  return res;
}

TriggerResult evaluate_triggers(const SonarMeasurements& m, const VehicleState& s,
                                const std::array<bool, kFlsBeams>& ice, const CasParams& p) {
  if (auto t = breach_trigger(m, p); t.trigger != Trigger::kNone) return t;
  if (auto t = pitch_limit_trigger(m, s, p); t.trigger != Trigger::kNone) return t;
  return pitch_rate_trigger(m, s, ice, p);
}

Side roomier_side(const SonarMeasurements& m, double margin_m) {
  if (!m.sss_port.valid || !m.sss_starboard.valid) return Side::kNone;
  const double d = m.sss_port.range_m - m.sss_starboard.range_m;
  return d > margin_m ? Side::kPort : (d < -margin_m ? Side::kStarboard : Side::kNone);
}

Side choose_side(const SonarMeasurements& m, double tol) {
  const bool pv = m.sss_port.valid, sv = m.sss_starboard.valid;
  if (pv && sv) {
    if (std::abs(m.sss_port.range_m - m.sss_starboard.range_m) <= tol) return Side::kStarboard;
    return m.sss_port.range_m > m.sss_starboard.range_m ? Side::kPort : Side::kStarboard;
  }
  if (pv && !sv) return Side::kPort;  // the only side known
  return Side::kStarboard;
}

// ---- manoeuvre ------------------------------------------------------------------------------

void ReflexiveManoeuvre::start(const VehicleState& s, double yaw_unwrapped, const GuidanceInput& g,
                               Side side, Trigger trigger, double min_depth, double t_s,
                               const CasParams& p) {
  side_ = side == Side::kPort ? Side::kPort : Side::kStarboard;
  sign_ = side_sign(side_);
  trigger_ = trigger;
  done_ = false;
  loops_ = 0;
  looping_ = false;
  const double dn = g.leg_end_north_m - g.leg_start_north_m,
               de = g.leg_end_east_m - g.leg_start_east_m;
  leg_bearing_rad_ = std::hypot(dn, de) > 1.0 ? std::atan2(de, dn) : s.yaw_rad;
  turn_target_rad_ =
      yaw_unwrapped + turn_in_direction(yaw_unwrapped, leg_bearing_rad_ + kPi, sign_);
  yaw_cmd_rad_ = yaw_unwrapped;
  start_north_m_ = s.north_m;
  start_east_m_ = s.east_m;
  target_depth_m_ = reflexive_target_depth(s.depth_m, p.reflexive_climb_m, min_depth);
  trigger_along_m_ = g.along_track_m;
  leg_index_ = g.waypoint_index;
  last_t_s_ = t_s;
  enter(ReflexivePhase::kTurnAway, t_s);
}

double ReflexiveManoeuvre::climb_pitch(const VehicleState& s, const CasParams& p) const {
  // Full climb pitch until the climb is nearly done, then level off (thesis 11.1).
  const double err = s.depth_m - target_depth_m_;  // > 0: still too deep
  return std::clamp(p.climb_pitch_gain_radpm * err, -p.reflexive_pitch_rad, p.reflexive_pitch_rad);
}

double ReflexiveManoeuvre::ramp_yaw(double yaw, double dt, const CasParams& p) {
  yaw_cmd_rad_ += sign_ * p.turn_rate_radps * dt;
  if (sign_ * (yaw_cmd_rad_ - turn_target_rad_) > 0) yaw_cmd_rad_ = turn_target_rad_;
  // Never lead the vehicle by more than max_turn_lead: the autopilot sees one turn direction.
  if (sign_ * (yaw_cmd_rad_ - yaw) > p.max_turn_lead_rad)
    yaw_cmd_rad_ = yaw + sign_ * p.max_turn_lead_rad;
  return yaw_cmd_rad_;
}

bool ReflexiveManoeuvre::may_retrigger(double t_s, const CasParams& p) const {
  return (phase_ == ReflexivePhase::kTurnBack || phase_ == ReflexivePhase::kRejoin) &&
         t_s - phase_start_s_ >= p.retrigger_holdoff_s;
}

ReflexiveCommand ReflexiveManoeuvre::step(const VehicleState& s, double yaw, const GuidanceInput& g,
                                          double min_depth, double t_s, const CasParams& p,
                                          const ReflexiveSensing& seen) {
  ReflexiveCommand c;
  const double dt = std::clamp(t_s - last_t_s_, 0.0, 1.0);
  last_t_s_ = t_s;
  target_depth_m_ = std::max(target_depth_m_, min_depth);  // the depth limit may have deepened
  const bool climbed = s.depth_m - target_depth_m_ <= p.climb_tolerance_m;
  switch (phase_) {
    case ReflexivePhase::kNone:
      c.yaw_ref_rad = yaw;
      c.use_guidance_yaw = true;
      c.vertical = Vertical::kDepth;
      c.depth_ref_m = std::max(s.depth_m, min_depth);
      return c;
    case ReflexivePhase::kTurnAway:
      ramp_yaw(yaw, dt, p);
      if (std::abs(yaw - turn_target_rad_) < p.turn_tolerance_rad) {
        yaw_cmd_rad_ = turn_target_rad_;
        enter(ReflexivePhase::kBacktrack, t_s);
      }
      break;
    case ReflexivePhase::kBacktrack: {
      if (looping_) {
        ramp_yaw(yaw, dt, p);
        if (std::abs(yaw - turn_target_rad_) < p.turn_tolerance_rad) looping_ = false;
        break;
      }
      yaw_cmd_rad_ = turn_target_rad_;  // reversed leg heading
      const double back = -((s.north_m - start_north_m_) * std::cos(leg_bearing_rad_) +
                            (s.east_m - start_east_m_) * std::sin(leg_bearing_rad_));
      // Something ahead on the way back (terrain behind the vehicle when it triggered): the
      // backtrack ends here, with room left for the turn back.
      const bool blocked =
          seen.obstacle_ahead_m >= 0.0 && seen.obstacle_ahead_m < p.backtrack_stop_m;
      if (back >= p.reflexive_backtrack_m || blocked) {
        if (!climbed && loops_ < p.max_extra_loops && !blocked) {
          // The pitch limit did not give the climb over the backtrack: one more loop (11.1).
          ++loops_;
          looping_ = true;
          turn_target_rad_ += sign_ * 2 * kPi;
        } else {
          // Table 10.4 step 3, the same way round (a loop back towards the path) unless the
          // side-scans find the other side roomier now, as step 1 chose its side.
          if (seen.roomier != Side::kNone) sign_ = side_sign(seen.roomier);
          turn_target_rad_ =
              yaw_cmd_rad_ + turn_in_direction(yaw_cmd_rad_, leg_bearing_rad_, sign_);
          enter(ReflexivePhase::kTurnBack, t_s);
        }
      }
      break;
    }
    case ReflexivePhase::kTurnBack:
      ramp_yaw(yaw, dt, p);
      if (std::abs(yaw - turn_target_rad_) < p.turn_tolerance_rad)
        enter(ReflexivePhase::kRejoin, t_s);
      break;
    case ReflexivePhase::kRejoin: {
      c.use_guidance_yaw = true;
      c.yaw_ref_rad = math::unwrap_near(g.yaw_ref_rad, yaw);
      c.vertical = Vertical::kDepth;
      c.depth_ref_m = target_depth_m_;
      const bool on_line =
          std::abs(g.cross_track_m) <= p.rejoin_cross_track_m &&
          std::abs(math::wrap_pi(yaw - g.yaw_ref_rad)) <= p.rejoin_heading_tolerance_rad;
      const bool past = g.waypoint_index != leg_index_ || g.along_track_m >= trigger_along_m_;
      // Hand back only to a bottom follower that does not dive at the obstacle just avoided:
      // it asks for no more than rejoin_max_dive, or the FLS sees nothing ahead.
      const bool benign = g.pitch_ref_rad >= -p.rejoin_max_dive_rad || !seen.terrain_ahead;
      if ((on_line && past && benign) || t_s - phase_start_s_ > p.rejoin_timeout_s ||
          g.mission_complete) {
        done_ = true;
        phase_ = ReflexivePhase::kNone;
      }
      return c;
    }
  }
  c.yaw_ref_rad = yaw_cmd_rad_;
  c.vertical = Vertical::kPitch;
  c.pitch_ref_rad = climb_pitch(s, p);
  c.depth_ref_m = target_depth_m_;
  return c;
}

}  // namespace auvsil::cas
