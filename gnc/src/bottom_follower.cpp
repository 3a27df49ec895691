#include "auvsil/gnc/bottom_follower.hpp"

#include "auvsil/math/rotation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "auvsil/math/riccati.hpp"

namespace auvsil::gnc {

bool fls_beam_sees_bottom(const std::array<FanEcho, kFlsBeams>& fan, int beam,
                          double min_depression_rad, double tol_m, bool bottom_below) {
  const FanEcho& c = fan[static_cast<size_t>(beam)];
  if (!c.echo) return false;
  const double tan_min = std::tan(min_depression_rad);
  auto below = [&](const FanEcho& e) { return -e.up_m >= tan_min * std::fabs(e.forward_m); };
  if (below(c)) return true;
  bool anchored = bottom_below;
  double farthest = -1e300;
  for (int i = 0; i <= beam; ++i) {
    const FanEcho& e = fan[static_cast<size_t>(i)];
    if (!e.echo) continue;
    if (e.forward_m < farthest - tol_m) return false;  // an overhang below the beam
    farthest = std::max(farthest, e.forward_m);
    anchored = anchored || below(e);
  }
  return anchored;
}

bool line_points_down(double el, double roll, double pitch, double min_depression_rad) {
  // NED down component of the body direction (cos el, 0, -sin el): row 3 of R_b^n (eq. 2.2.x).
  const double down =
      -std::sin(pitch) * std::cos(el) - std::cos(roll) * std::cos(pitch) * std::sin(el);
  return down >= std::sin(min_depression_rad);
}

void bottom_follower_model(const PitchLoop& pl, double u0_mps, Eigen::Matrix3d& A,
                           Eigen::Vector3d& b) {
  // eq. 7.1.7: states [h theta_rel q], input theta_ref
  const double I = pl.inertia_kgm2;
  A << 0, u0_mps, 0,  //
      0, 0, 1,        //
      0, -pl.kp_nm_per_rad / I, -(pl.damping_nms + pl.kd_nms_per_rad) / I;
  b << 0, 0, pl.kp_nm_per_rad / I;
}

OuterLoopGains design_outer_loop(const PitchLoop& pl, double u0_mps, const OuterLoopDesign& d) {
  if (!(u0_mps > 0.0) || !(pl.inertia_kgm2 > 0.0) || !(pl.kp_nm_per_rad > 0.0))
    throw std::invalid_argument("outer loop design: needs u0 > 0 and a pitch loop with Kp > 0");
  if (!(d.slowdown >= 1.0) || !(d.zeta > 0.0 && d.zeta <= 1.0) || !(d.third_pole_factor > 0.0))
    throw std::invalid_argument(
        "outer loop design: slowdown >= 1, 0 < zeta <= 1, third_pole_factor > 0");
  if (!(pl.slowest_pole_real < 0.0))
    throw std::invalid_argument("outer loop design: the inner pitch loop is not stable");
  Eigen::Matrix3d A;
  Eigen::Vector3d b;
  bottom_follower_model(pl, u0_mps, A, b);
  const double sigma_in = -pl.slowest_pole_real;
  const double sigma_out = sigma_in / d.slowdown;
  std::vector<std::complex<double>> poles;
  if (d.keep_pitch_poles) {
    const Eigen::Vector2cd inner = A.bottomRightCorner<2, 2>().eigenvalues();
    poles = {{-sigma_out, 0.0}, inner(0), inner(1)};
    if (std::abs(inner(0).imag()) > 0.0) poles[2] = std::conj(inner(0));  // exact pair
  } else {
    poles = math::second_order_poles(sigma_out / d.zeta, d.zeta);
    poles.emplace_back(-d.third_pole_factor * sigma_in, 0.0);
  }
  const Eigen::RowVector3d k = math::place_poles(A, b, poles);
  OuterLoopGains g;
  // theta_ref = -k x + k_h h_ref: the feedback of eq. 7.1.8
  g.l_h = k(0);
  g.l_theta = k(1);
  g.l_q = k(2);
  g.poles = (A - b * k).eigenvalues();
  return g;
}

double relative_bottom_angle(double vertical_m, double range_m, double depression_rad) {
  // Points in the body x-z plane (z down): below (0, h_v), ahead (r cos a, r sin a).
  // The bottom rises ahead (positive angle) when the point ahead lies higher.
  return std::atan2(vertical_m - range_m * std::sin(depression_rad),
                    range_m * std::cos(depression_rad));
}

double relative_bottom_angle(double vertical_m, double vx_m, double vz_m, double range_m,
                             double depression_rad, double fx_m, double fz_m) {
  const double xb = vx_m, zb = vz_m + vertical_m;  // point below the vertical altimeter
  const double xa = fx_m + range_m * std::cos(depression_rad);
  const double za = fz_m + range_m * std::sin(depression_rad);
  return std::atan2(zb - za, xa - xb);
}

VerticalOutput vertical_pitch_ref(const VerticalRequest& req, const NavState& s,
                                  const BottomFollower& bf, const DepthController& dc, double t_s,
                                  double pitch_limit_rad) {
  VerticalOutput o;
  const double min_depth = std::isfinite(req.min_depth_m) ? req.min_depth_m : 0.0;
  switch (req.mode) {
    case VerticalMode::kPitch:
      o.pitch_ref_rad = std::isfinite(req.pitch_ref_rad) ? req.pitch_ref_rad : 0.0;
      break;
    case VerticalMode::kDepth:
      o.pitch_ref_rad = dc.pitch_ref(s, std::max(req.depth_ref_m, min_depth));
      break;
    case VerticalMode::kAltitude: {
      const double th_bf = bf.pitch_ref(s, req.altitude_ref_m, t_s);
      const double th_dc = dc.pitch_ref(s, min_depth);
      o.depth_limited = th_dc < th_bf;
      o.pitch_ref_rad = std::min(th_bf, th_dc);
      break;
    }
  }
  o.pitch_ref_rad = std::clamp(o.pitch_ref_rad, -pitch_limit_rad, pitch_limit_rad);
  return o;
}

AlphaBeta altitude_tracker_gains(double noise_sigma_m, double accel_sigma_mps2, double dt_s) {
  if (!(noise_sigma_m > 0.0) || !(dt_s > 0.0)) return {};
  const double lambda = accel_sigma_mps2 * dt_s * dt_s / noise_sigma_m;
  const double r = (4.0 + lambda - std::sqrt(8.0 * lambda + lambda * lambda)) / 4.0;
  const double alpha = 1.0 - r * r;
  return {alpha, 2.0 * (2.0 - alpha) - 4.0 * std::sqrt(1.0 - alpha)};
}

BottomFollower::BottomFollower(const BottomFollowerConfig& cfg, const OuterLoopGains& gains)
    : cfg_(cfg), g_(gains) {
  if (!(cfg_.derivative_filter_s >= 0.0) || !(cfg_.pitch_limit_rad > 0.0) ||
      !(cfg_.blind_timeout_s > 0.0) || !(cfg_.min_speed_mps > 0.0) ||
      !(cfg_.altitude_noise_sigma_m >= 0.0) || !(cfg_.altitude_noise_fraction >= 0.0) ||
      !(cfg_.altitude_accel_sigma_mps2 > 0.0) || !(cfg_.tracker_gate_sigmas > 0.0))
    throw std::invalid_argument("bottom follower: bad configuration");
}

void BottomFollower::measure(const AltimeterReading& r, const NavState& s) {
  if (!std::isfinite(r.t_s) || !std::isfinite(s.pitch_rad)) return;
  double hv = 0.0;
  bool have = false;
  // A sample without a measurement (a dropout) keeps what the last one said, "no return"
  // included: dropping the no-return dive limit for one ping would step the pitch
  // reference by 40 deg.
  if (r.vertical_valid && std::isfinite(r.vertical_m) && r.vertical_m >= 0.0) {
    hv = r.vertical_m;
    have = true;
    no_return_ = false;
  } else if (r.vertical_no_return && std::isfinite(r.max_range_m) && r.max_range_m > 0.0) {
    hv = r.max_range_m;  // at least this far
    have = true;
    no_return_ = true;
  }
  if (have) {
    // eq. 7.1.1, from the body origin (the altimeter sits vertical_mount_z_m below it)
    const double h = (hv + cfg_.vertical_mount_z_m) * std::cos(s.pitch_rad);
    const double dt = r.t_s - t_last_h_;
    if (cfg_.altitude_noise_sigma_m > 0.0) {
      // The tracker restarts after a gap, on a switch to or from "no return", and at a step.
      const bool restart = !have_h_ || dt > cfg_.blind_timeout_s || no_return_ != last_no_return_;
      const double h_pred = h_ + hdot_ * dt;
      const double residual = h - h_pred;
      const double sigma = cfg_.altitude_noise_sigma_m + cfg_.altitude_noise_fraction * h_pred;
      if (restart || (dt > 1e-6 && std::abs(residual) > cfg_.tracker_gate_sigmas * sigma)) {
        hdot_ = 0.0;  // start again from this measurement
        h_ = h;
      } else if (dt > 1e-6) {
        const AlphaBeta k = altitude_tracker_gains(sigma, cfg_.altitude_accel_sigma_mps2, dt);
        h_ = h_pred + k.alpha * residual;
        hdot_ += k.beta / dt * residual;
      } else {
        h_ = h;  // a repeated sample
      }
    } else {
      if (have_h_) {
        if (dt > 1e-6) {
          const double raw = (h - h_) / dt;
          const double a = dt / (cfg_.derivative_filter_s + dt);
          hdot_ += a * (raw - hdot_);
        }
      } else {
        hdot_ = 0.0;
      }
      h_ = h;
    }
    last_no_return_ = no_return_;
    t_last_h_ = r.t_s;
    t_valid_ = r.t_s;
    have_h_ = true;
  }
  // Feedforward theta_rel (figure 7.2): the steepest of forward altimeter and FLS centre beam.
  ff_valid_ = false;
  ff_ = 0.0;
  theta_rel_meas_ = 0.0;
  if (r.vertical_valid && std::isfinite(r.vertical_m)) {
    double best = -1e9;
    if (cfg_.use_forward_altimeter && r.forward_valid && std::isfinite(r.forward_m) &&
        r.forward_m > 0.0) {
      best = std::max(best, relative_bottom_angle(r.vertical_m, cfg_.vertical_mount_x_m,
                                                  cfg_.vertical_mount_z_m, r.forward_m,
                                                  cfg_.forward_altimeter_depression_rad,
                                                  cfg_.forward_mount_x_m, cfg_.forward_mount_z_m));
      ff_valid_ = true;
    }
    if (cfg_.use_fls && r.fls_valid && std::isfinite(r.fls_m) && r.fls_m > 0.0 &&
        std::isfinite(r.fls_elevation_rad)) {
      best = std::max(best,
                      relative_bottom_angle(r.vertical_m, cfg_.vertical_mount_x_m,
                                            cfg_.vertical_mount_z_m, r.fls_m, -r.fls_elevation_rad,
                                            cfg_.fls_mount_x_m, cfg_.fls_mount_z_m));
      ff_valid_ = true;
    }
    if (ff_valid_) {
      theta_rel_meas_ = best;
      ff_ = std::max(0.0, best + s.pitch_rad);  // never feed forward a negative angle
    }
  }
}

bool BottomFollower::blind(double t_s) const {
  return !have_h_ || (t_s - t_valid_) > cfg_.blind_timeout_s;
}

double BottomFollower::pitch_ref(const NavState& s, double altitude_ref_m, double t_s) const {
  if (blind(t_s) || !std::isfinite(altitude_ref_m)) return 0.0;  // level flight when blind
  const double u = std::max(std::abs(s.u_mps), cfg_.min_speed_mps);
  const double theta_rel_fb = std::clamp(hdot_ / u, -1.0, 1.0);  // eq. 7.1.6
  const double fb =
      -g_.l_h * (h_ - altitude_ref_m) - g_.l_theta * theta_rel_fb - g_.l_q * s.q_radps;  // 7.1.8
  const double out = fb + ff_;  // eq. 7.1.9
  const double lo =
      no_return_ ? -std::min(cfg_.no_return_dive_rad, cfg_.pitch_limit_rad) : -cfg_.pitch_limit_rad;
  return std::clamp(out, lo, cfg_.pitch_limit_rad);
}

DepthController::DepthController(const OuterLoopGains& gains, double pitch_limit_rad)
    : g_(gains), limit_(pitch_limit_rad) {
  if (!(limit_ > 0.0)) throw std::invalid_argument("depth controller: pitch limit must be > 0");
}

double DepthController::pitch_ref(const NavState& s, double depth_ref_m) const {
  if (!std::isfinite(depth_ref_m) || !std::isfinite(s.depth_m)) return 0.0;
  const double th =
      g_.l_h * (s.depth_m - depth_ref_m) - g_.l_theta * s.pitch_rad - g_.l_q * s.q_radps;
  return std::clamp(th, -limit_, limit_);
}

namespace {
// Bottom echoes by geometry (the sonar carries no label): the vertical altimeter looks
// straight down, the forward one 45 deg down (table 4.1); an altimeter echo counts while
// its line of sight points at least kMinDepression below the horizon. The FLS centre beam
// counts when it looks down, or when the fan below it traces a bottom profile
// (fls_beam_sees_bottom): a rising slope ahead counts, ice above does not.
constexpr double kMinDepressionRad = 5.0 * std::numbers::pi / 180.0;
constexpr int kFlsCentreBeam = kFlsBeams / 2;  // the middle beam of the odd-sized fan
// FLS fan profile: the beams are 15 deg wide across the fan, so on rugged ground a higher
// beam may echo off a slope to the side a little nearer than a lower one; only a clear
// overhang is taken as ice.
constexpr double kOverhangToleranceM = 5.0;
}  // namespace

AltimeterReading altimeter_reading(const SonarSample& m, const NavState& est,
                                   double forward_depression_rad) {
  AltimeterReading r;
  const auto down = [&](double el) {
    return line_points_down(el, est.roll_rad, est.pitch_rad, kMinDepressionRad);
  };
  r.t_s = m.t_s;
  r.max_range_m = std::isfinite(m.max_range_m) && m.max_range_m > 0 ? m.max_range_m : 50.0;
  r.vertical_valid = m.vertical.echo && std::isfinite(m.vertical.range_m) &&
                     m.vertical.range_m >= 0.0 && down(-0.5 * std::numbers::pi);
  r.vertical_no_return = m.vertical.no_echo;
  r.vertical_m = m.vertical.range_m;
  r.forward_valid = m.forward.echo && std::isfinite(m.forward.range_m) && m.forward.range_m > 0.0 &&
                    (down(-forward_depression_rad) || r.vertical_valid);
  r.forward_m = m.forward.range_m;
  if (m.fls_vertical) {
    // The fan in the vertical plane along the heading (thesis eq. 4.3.3 for each beam).
    const Eigen::Matrix3d rbn =
        math::rotation_body_to_ned(est.roll_rad, est.pitch_rad, est.yaw_rad);
    const Eigen::Vector3d heading(std::cos(est.yaw_rad), std::sin(est.yaw_rad), 0.0);
    std::array<FanEcho, kFlsBeams> fan{};
    for (int i = 0; i < kFlsBeams; ++i) {
      const double el = m.fls_elevation_rad[i], range = m.fls[i].range_m;
      if (!m.fls[i].echo || !std::isfinite(range) || range <= 0.0 || !std::isfinite(el) ||
          std::fabs(el) >= 1.6)
        continue;
      const Eigen::Vector3d p = rbn * Eigen::Vector3d(std::cos(el), 0.0, -std::sin(el)) * range;
      fan[static_cast<size_t>(i)] = {true, p.dot(heading), -p.z()};
    }
    const int c = kFlsCentreBeam;
    r.fls_valid =
        fls_beam_sees_bottom(fan, c, kMinDepressionRad, kOverhangToleranceM, r.vertical_valid);
    r.fls_m = m.fls[c].range_m;
    r.fls_elevation_rad = m.fls_elevation_rad[c];
  }
  return r;
}

}  // namespace auvsil::gnc
