// Bottom follower (thesis chapter 7) and depth controller (thesis 10.3).
//
// Bottom follower: h = h_v cos(theta) (eq. 7.1.1); outer PD loop on the closed
// pitch-loop model of eq. 7.1.7 with gains by pole placement, its poles 8x
// slower than the inner pitch loop:
//   theta_fb = -L_h (h - h_ref) - L_theta theta_rel_fb - L_q q      (eq. 7.1.8; the
//   q term is the third gain that full-state place() on eq. 7.1.7 yields)
// where theta_rel_fb = h'/u (eq. 7.1.6, h' by approximate differentiation).
// Feedforward (eq. 7.1.9): theta_rel measured from the vertical altimeter and
// the forward altimeter and the FLS centre beam, taking the steepest; the
// feedforward term theta_rel + theta (the bottom slope ahead) is never
// negative; with no forward measurement the follower is pure feedback.
//   theta_desired = theta_fb + max(0, theta_rel + theta)
//
// Depth controller: the same design on the same model with h = -z:
//   theta_d = L_h (z - z_ref) - L_theta theta - L_q q.
#pragma once

#include <array>

#include <Eigen/Core>

#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/types.hpp"

#include "auvsil/math/angles.hpp"

namespace auvsil::gnc {

// Gains of the outer (altitude or depth) loop.
struct OuterLoopGains {
  double l_h = 0.0;        // [rad/m]
  double l_theta = 0.0;    // [rad/rad]
  double l_q = 0.0;        // [rad/(rad/s)]
  Eigen::Vector3cd poles;  // closed-loop poles of eq. 7.1.7 with these gains
};

// Poles of eq. 7.1.7 under the outer feedback. Default (keep_pitch_poles): one real
// outer pole at -|inner slowest real part| / slowdown (time constant 8x the pitch
// loop's, thesis 7.1) and the pitch loop's own two poles unchanged: all three gains
// come out positive (negative feedback on h, theta_rel and q). Otherwise an outer
// pair (zeta) plus a third pole at -third_pole_factor * |inner slowest real part|.
struct OuterLoopDesign {
  double slowdown = 8.0;
  bool keep_pitch_poles = true;
  double zeta = 1.0;               // 0 < zeta <= 1 (pair design only)
  double third_pole_factor = 1.0;  // (pair design only)
};

// Model 7.1.7 for an inner pitch loop at speed u0.
void bottom_follower_model(const PitchLoop& pl, double u0_mps, Eigen::Matrix3d& A,
                           Eigen::Vector3d& b);
// Pole placement on eq. 7.1.7. Throws std::invalid_argument / math::DesignError.
OuterLoopGains design_outer_loop(const PitchLoop& pl, double u0_mps, const OuterLoopDesign& d);

// Geometry in place of a truth label (SONAR_RANGES says only "echo"): an echo counts as
// the bottom when its line of sight, at elevation elevation_body_rad in the body x-z plane
// (positive up), points at least min_depression_rad below the NED horizontal at this
// roll and pitch. An echo off ice, a keel or a wall above the vehicle's horizon never
// steers the bottom follower.
bool line_points_down(double elevation_body_rad, double roll_rad, double pitch_rad,
                      double min_depression_rad);

// Beams of the forward-looking sonar's fan (thesis 4.3: 45 beams).
inline constexpr int kFlsBeams = 45;

// One FLS beam's echo in the vertical plane along the heading, relative to the sonar.
struct FanEcho {
  bool echo = false;
  double forward_m = 0.0;  // horizontal, along the heading
  double up_m = 0.0;       // positive above the sonar
};

// Whether the FLS beam `beam` of a vertical fan (index 0 lowest) sees the bottom: its echo
// lies at least min_depression_rad below the horizon, or the fan's echoes from the lowest
// beam up to it trace a bottom profile: anchored by an echo below the horizon (or by
// bottom_below, the altimeter's echo) and never overhanging (each higher echo at least as
// far forward as any below it, less overhang_tolerance_m). Ice, a keel or a roof above with
// nothing below shows as unanchored or as an overhang (10.4).
bool fls_beam_sees_bottom(const std::array<FanEcho, kFlsBeams>& fan, int beam,
                          double min_depression_rad, double overhang_tolerance_m,
                          bool bottom_below);

// What the bottom follower needs from SONAR_RANGES.
struct AltimeterReading {
  double t_s = 0.0;
  // Each: valid = an echo with a finite range whose line of sight points down
  // (line_points_down).
  bool vertical_valid = false;
  bool vertical_no_return = false;  // STATUS_NO_ECHO: nothing within max range
  double vertical_m = 0.0;
  bool forward_valid = false;
  double forward_m = 0.0;
  bool fls_valid = false;  // FLS centre beam (vertical fan only)
  double fls_m = 0.0;
  double fls_elevation_rad = 0.0;  // beam elevation in body, positive up
  double max_range_m = 50.0;
};

// One sonar sample as the bottom follower reads it (SONAR_RANGES, plain): per range an echo,
// "nothing within max range", or neither (dropout, fault).
struct SonarRange {
  bool echo = false;
  bool no_echo = false;
  double range_m = 0.0;
};
struct SonarSample {
  double t_s = 0.0;
  double max_range_m = 50.0;
  SonarRange vertical, forward;
  bool fls_vertical = false;                // the fan in the vertical plane along the heading
  std::array<SonarRange, kFlsBeams> fls{};  // index 0 lowest beam
  std::array<double, kFlsBeams> fls_elevation_rad{};  // beam elevation in body, up positive
};

// Bottom echoes by geometry (the sample carries no label of what was hit): the vertical and
// forward altimeters and the FLS centre beam of a vertical fan, each valid only when it
// points at the bottom (line_points_down, fls_beam_sees_bottom). forward_depression_rad: the
// forward altimeter's mounting (table 4.1).
AltimeterReading altimeter_reading(const SonarSample& sample, const NavState& est,
                                   double forward_depression_rad);

struct BottomFollowerConfig {
  bool use_forward_altimeter = true;
  bool use_fls = true;
  double forward_altimeter_depression_rad = math::deg_to_rad(45.0);  // table 4.1
  double derivative_filter_s = 0.5;  // approximate differentiation time constant of h
  // Altitude tracker (not in the thesis, whose altimeter is noise-free): a steady-state
  // alpha-beta filter on h and h' (altitude_tracker_gains) for an altimeter of this range
  // noise (sigma_m + sigma_fraction x h) and an altitude rate that changes by this much per
  // second squared [m/s^2]; 0 noise = off (h raw, h' by derivative_filter_s). A residual
  // beyond tracker_gate_sigmas x the noise is a real step (a cliff edge): it restarts there.
  double altitude_noise_sigma_m = 0.0;
  double altitude_noise_fraction = 0.0;
  double altitude_accel_sigma_mps2 = 0.5;
  double tracker_gate_sigmas = 6.0;
  double pitch_limit_rad = math::deg_to_rad(60.0);
  double blind_timeout_s = 2.0;  // no valid altitude this long: command level flight
  // Steepest dive while the vertical altimeter sees nothing within range (the
  // altitude is then only known to exceed the range).
  double no_return_dive_rad = math::deg_to_rad(20.0);
  double min_speed_mps = 0.5;  // u floor in theta_rel = h'/u
  // Sonar mount points in the body x-z plane [m] (x forward, z down); must match the
  // sonar emulator's config. Zero = all at the body origin.
  double vertical_mount_x_m = 0.0, vertical_mount_z_m = 0.0;
  double forward_mount_x_m = 0.0, forward_mount_z_m = 0.0;
  double fls_mount_x_m = 0.0, fls_mount_z_m = 0.0;
};

// theta_rel of the bottom ahead relative to the body x axis, from the point
// below (range h_v straight down in body) and a point seen at `depression`
// below the body x axis at `range` (figure 7.2).
double relative_bottom_angle(double vertical_m, double range_m, double depression_rad);
// Same with the two sonars at different mount points (x forward, z down, body frame).
double relative_bottom_angle(double vertical_m, double vx_m, double vz_m, double range_m,
                             double depression_rad, double fx_m, double fz_m);

// Steady-state alpha-beta gains for a constant-rate model sampled every dt_s (Kalata's
// tracking index lambda = accel_sigma dt^2 / noise_sigma).
struct AlphaBeta {
  double alpha = 1.0, beta = 0.0;
};
AlphaBeta altitude_tracker_gains(double noise_sigma_m, double accel_sigma_mps2, double dt_s);

class BottomFollower {
 public:
  BottomFollower(const BottomFollowerConfig& cfg, const OuterLoopGains& gains);

  // A new sonar sample (10 Hz). Updates h, its derivative and the feedforward.
  void measure(const AltimeterReading& r, const NavState& s);
  // eq. 7.1.9, limited to +-pitch limit.
  double pitch_ref(const NavState& s, double altitude_ref_m, double t_s) const;

  bool has_altitude() const { return have_h_; }
  bool no_return() const { return no_return_; }
  double altitude_m() const { return h_; }  // eq. 7.1.1
  double altitude_rate_mps() const { return hdot_; }
  double feedforward_rad() const { return ff_; }  // max(0, theta_rel + theta), or 0
  double measured_theta_rel_rad() const { return theta_rel_meas_; }
  bool feedforward_valid() const { return ff_valid_; }
  bool blind(double t_s) const;
  const OuterLoopGains& gains() const { return g_; }
  void set_use_fls(bool on) { cfg_.use_fls = on; }

 private:
  BottomFollowerConfig cfg_;
  OuterLoopGains g_;
  bool have_h_ = false;
  double h_ = 0.0, hdot_ = 0.0, t_last_h_ = 0.0, t_valid_ = -1e9;
  bool last_no_return_ = false;
  double ff_ = 0.0, theta_rel_meas_ = 0.0;
  bool ff_valid_ = false;
  bool no_return_ = false;
};

class DepthController {
 public:
  DepthController(const OuterLoopGains& gains, double pitch_limit_rad);
  double pitch_ref(const NavState& s, double depth_ref_m) const;
  const OuterLoopGains& gains() const { return g_; }

 private:
  OuterLoopGains g_;
  double limit_;
};

// The pitch reference for autopilot_ref_t.vertical_mode:
//  kAltitude: the bottom follower, but the depth controller (regulating to min_depth_m)
//             takes the pitch whenever it commands less climb (thesis 10.3);
//  kPitch:    pitch_ref_rad, limited;
//  kDepth:    the depth controller on max(depth_ref_m, min_depth_m).
struct VerticalRequest {
  VerticalMode mode = VerticalMode::kAltitude;
  double altitude_ref_m = 20.0;
  double depth_ref_m = 0.0;
  double min_depth_m = 0.0;
  double pitch_ref_rad = 0.0;
};
struct VerticalOutput {
  double pitch_ref_rad = 0.0;
  bool depth_limited = false;  // kAltitude: the min-depth controller has the pitch
};
VerticalOutput vertical_pitch_ref(const VerticalRequest& req, const NavState& s,
                                  const BottomFollower& bf, const DepthController& dc, double t_s,
                                  double pitch_limit_rad);

}  // namespace auvsil::gnc
