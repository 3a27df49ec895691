#include "auvsil/gnc/gnc_config.hpp"

#include "auvsil/vehicle/sonar_mounts.hpp"

#include <cmath>
#include <numbers>

namespace auvsil::gnc {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

NavErrorSpec nav_errors(const config::Node& n, bool nonneg) {
  n.only_keys({"position_m", "depth_m", "attitude_deg", "velocity_mps", "rate_degps"});
  const double lo = nonneg ? 0.0 : -1e3;
  NavErrorSpec s;
  s.position_m = n.number_or("position_m", 0.0, lo, 1e3);
  s.depth_m = n.number_or("depth_m", 0.0, lo, 1e3);
  s.attitude_rad = n.number_or("attitude_deg", 0.0, nonneg ? 0.0 : -30.0, 30.0) * kDeg;
  s.velocity_mps = n.number_or("velocity_mps", 0.0, nonneg ? 0.0 : -10.0, 10.0);
  s.rate_radps = n.number_or("rate_degps", 0.0, nonneg ? 0.0 : -100.0, 100.0) * kDeg;
  return s;
}

OuterLoopDesign outer(const config::Node& n) {
  n.only_keys({"slowdown", "keep_pitch_poles", "zeta", "third_pole_factor"});
  OuterLoopDesign d;
  d.keep_pitch_poles = n.boolean_or("keep_pitch_poles", true);
  d.slowdown = n.number_or("slowdown", 8.0, 1.0, 100.0);
  d.zeta = n.number_or("zeta", 1.0, 0.1, 1.0);
  d.third_pole_factor = n.number_or("third_pole_factor", 1.0, 0.05, 20.0);
  return d;
}

}  // namespace

GncConfig parse_gnc_config(const config::Node& root) {
  root.only_keys({"rate_hz", "navigation", "guidance", "autopilot", "bottom_follower",
                  "depth_controller", "watchdog"});
  GncConfig c;
  root.number_or("rate_hz", 50.0, 50.0, 50.0);

  if (auto nav = root.maybe_child("navigation")) {
    nav->only_keys({"mode", "noise_std", "bias", "ains", "current_estimator"});
    c.navigation_mode = nav->choice_or("mode", "ideal", {"ideal", "ains"}) == "ains"
                            ? NavigationMode::kAins
                            : NavigationMode::kIdeal;
    if (auto a = nav->maybe_child("ains")) {
      a->only_keys({"initial_position_sigma_m", "initial_velocity_sigma_mps",
                    "initial_attitude_sigma_deg", "gate_chi2_per_dof", "gate_lockout_s",
                    "max_imu_gap_s"});
      c.ains.initial_attitude_sigma_rad =
          a->number_or("initial_attitude_sigma_deg", 0.5, 0.0, 90.0) * kDeg;
      c.ains.initial_position_sigma_m = a->number_or("initial_position_sigma_m", 0.5, 0.0, 1e4);
      c.ains.initial_velocity_sigma_mps =
          a->number_or("initial_velocity_sigma_mps", 0.1, 0.0, 10.0);
      c.ains.gate_chi2_per_dof = a->number_or("gate_chi2_per_dof", 25.0, 1.0, 1e6);
      c.ains.gate_lockout_s = a->number_or("gate_lockout_s", 5.0, 0.1, 3600.0);
      c.ains.max_imu_gap_s = a->number_or("max_imu_gap_s", 1.0, 0.02, 60.0);
    }
    if (auto e = nav->maybe_child("current_estimator")) {
      e->only_keys({"time_constant_s", "max_current_mps", "max_age_s"});
      c.current.time_constant_s = e->number_or("time_constant_s", 30.0, 0.5, 3600.0);
      c.current.max_current_mps = e->number_or("max_current_mps", 3.0, 0.1, 10.0);
      c.current.max_age_s = e->number_or("max_age_s", 30.0, 0.5, 3600.0);
    }
    if (auto s = nav->maybe_child("noise_std")) c.navigation.noise_std = nav_errors(*s, true);
    if (auto b = nav->maybe_child("bias")) c.navigation.bias = nav_errors(*b, false);
  }
  if (auto w = root.maybe_child("watchdog")) {
    w->only_keys({"autopilot_ref_max_age_s", "nav_frozen_s", "safe_speed_mps"});
    c.autopilot_ref_max_age_s = w->number_or("autopilot_ref_max_age_s", 1.0, 0.15, 60.0);
    c.nav_frozen_s = w->number_or("nav_frozen_s", 2.0, 0.1, 600.0);
    c.safe_speed_mps = w->number_or("safe_speed_mps", 1.0, 0.3, 3.0);
  }
  if (auto g = root.maybe_child("guidance")) {
    g->only_keys({"lookahead_m", "acceptance_radius_m", "integral", "integral_gain",
                  "integral_limit_m", "integral_active_m", "switch_past_leg_end", "speed_mps",
                  "fallback_altitude_m", "current_feedforward", "max_crab_deg"});
    c.los.lookahead_m = g->number_or("lookahead_m", 15.0, 1.0, 500.0);
    c.los.acceptance_radius_m = g->number_or("acceptance_radius_m", 10.0, 0.5, 500.0);
    c.los.integral = g->boolean_or("integral", false);
    c.los.integral_gain = g->number_or("integral_gain", 0.3, 0.0, 10.0);
    c.los.integral_limit_m = g->number_or("integral_limit_m", 30.0, 0.0, 1000.0);
    c.los.integral_active_m = g->number_or("integral_active_m", 10.0, 0.0, 1000.0);
    c.los.switch_past_leg_end = g->boolean_or("switch_past_leg_end", true);
    c.los.current_feedforward = g->boolean_or("current_feedforward", false);
    c.los.max_crab_rad = g->number_or("max_crab_deg", 45.0, 0.0, 80.0) * kDeg;
    c.speed_ref_mps = g->number_or("speed_mps", 2.05, 0.0, 3.0);
    c.fallback_altitude_m = g->number_or("fallback_altitude_m", 20.0, 1.0, 500.0);
  }
  auto& a = c.autopilot;
  if (auto n = root.maybe_child("autopilot")) {
    n->only_keys({"type", "priority", "torque_q_diag", "torque_r_diag", "rudder_q_diag", "rudder_r",
                  "integral_roll_q", "integral_roll_limit_rads", "fl_roll_q", "fl_roll_r",
                  "fl_accel_filter_s", "euler_rate_derivative", "schedule_fins_with_speed",
                  "min_schedule_speed_mps", "pitch_limit_deg", "propeller_max_rps"});
    a.kind = autopilot_kind_from_string(n->choice_or(
        "type", "lq_torque_alloc",
        {"lq_rudder", "lq_torque_alloc", "lq_integral_roll", "feedback_linearization"}));
    c.priority = n->choice_or("priority", "roll", {"roll", "pitch_yaw"}) == "roll"
                     ? Priority::kRoll
                     : Priority::kPitchYaw;
    const auto tq = n->numbers("torque_q_diag", 6, 0.0, 1e9);
    const auto tr = n->numbers("torque_r_diag", 3, 1e-9, 1e9);
    const auto rq = n->numbers("rudder_q_diag", 6, 0.0, 1e9);
    const auto fq = n->numbers("fl_roll_q", 2, 0.0, 1e9);
    for (int i = 0; i < 6; ++i) a.torque_q[i] = tq[i], a.rudder_q[i] = rq[i];
    for (int i = 0; i < 3; ++i) a.torque_r[i] = tr[i];
    a.fl_roll_q = {fq[0], fq[1]};
    a.rudder_r = n->number_or("rudder_r", 1.0, 1e-9, 1e9);
    a.integral_roll_q = n->number_or("integral_roll_q", 1000.0, 0.0, 1e9);
    a.integral_roll_limit_rads = n->number_or("integral_roll_limit_rads", 0.5, 0.0, 100.0);
    a.fl_roll_r = n->number_or("fl_roll_r", 1.0, 1e-9, 1e9);
    a.fl_accel_filter_s = n->number_or("fl_accel_filter_s", 0.1, 0.0, 5.0);
    a.euler_rate_derivative = n->boolean_or("euler_rate_derivative", true);
    a.schedule_fins_with_speed = n->boolean_or("schedule_fins_with_speed", true);
    a.min_schedule_speed_mps = n->number_or("min_schedule_speed_mps", 0.5, 0.05, 5.0);
    a.pitch_limit_rad = n->number_or("pitch_limit_deg", 60.0, 1.0, 80.0) * kDeg;
    a.propeller_max_rps = n->number_or("propeller_max_rps", 5.0, 0.0, 100.0);
  } else {
    throw config::ConfigError(root.where("autopilot") + ": missing (the LQ weights live there)");
  }
  auto& b = c.bottom_follower;
  b.pitch_limit_rad = a.pitch_limit_rad;
  if (auto n = root.maybe_child("bottom_follower")) {
    n->only_keys({"use_forward_altimeter", "use_fls", "derivative_filter_s", "blind_timeout_s",
                  "no_return_dive_deg", "slowdown", "keep_pitch_poles", "zeta", "third_pole_factor",
                  "altitude_noise_sigma_m", "altitude_noise_fraction", "altitude_accel_sigma_mps2",
                  "tracker_gate_sigmas"});
    b.use_forward_altimeter = n->boolean_or("use_forward_altimeter", true);
    b.use_fls = n->boolean_or("use_fls", true);
    b.derivative_filter_s = n->number_or("derivative_filter_s", 0.5, 0.0, 10.0);
    b.blind_timeout_s = n->number_or("blind_timeout_s", 2.0, 0.1, 60.0);
    b.altitude_noise_sigma_m = n->number_or("altitude_noise_sigma_m", 0.0, 0.0, 10.0);
    b.altitude_noise_fraction = n->number_or("altitude_noise_fraction", 0.0, 0.0, 0.5);
    b.altitude_accel_sigma_mps2 = n->number_or("altitude_accel_sigma_mps2", 0.5, 1e-3, 100.0);
    b.tracker_gate_sigmas = n->number_or("tracker_gate_sigmas", 6.0, 1.0, 100.0);
    b.no_return_dive_rad = n->number_or("no_return_dive_deg", 20.0, 0.0, 80.0) * kDeg;
    c.bottom_follower_design.slowdown = n->number_or("slowdown", 8.0, 1.0, 100.0);
    c.bottom_follower_design.keep_pitch_poles = n->boolean_or("keep_pitch_poles", true);
    c.bottom_follower_design.zeta = n->number_or("zeta", 1.0, 0.1, 1.0);
    c.bottom_follower_design.third_pole_factor = n->number_or("third_pole_factor", 1.0, 0.05, 20.0);
  }
  if (auto n = root.maybe_child("depth_controller")) c.depth_design = outer(*n);
  return c;
}

NavigationMode navigation_mode_for(const config::Scenario& scenario,
                                   const std::string& config_dir) {
  if (scenario.navigation)
    return *scenario.navigation == "ains" ? NavigationMode::kAins : NavigationMode::kIdeal;
  YAML::Node over;
  if (auto b = scenario.block("gnc")) over = b->yaml();
  return load_gnc_config(config_dir + "/gnc/gnc.yaml", over).navigation_mode;
}

const char* to_string(NavigationMode mode) {
  return mode == NavigationMode::kAins ? "ains" : "ideal";
}

GncConfig load_gnc_config(const std::string& path, const YAML::Node& overrides) {
  config::Node file = config::Node::load_file(path);
  if (!overrides || overrides.IsNull()) return parse_gnc_config(file);
  return parse_gnc_config(
      config::Node(config::merge_yaml(file.yaml(), overrides), path + " (+ scenario gnc:)"));
}

GncDesign load_gnc_design(const std::string& config_dir, const YAML::Node& gnc_overrides,
                          const YAML::Node& design_overrides, const YAML::Node& sonar_overrides) {
  GncDesign d;
  d.cfg = load_gnc_config(config_dir + "/gnc/gnc.yaml", gnc_overrides);
  d.model = vehicle::load_design_model(vehicle::design_model_path(config_dir), design_overrides);
  d.cfg.u0_mps = d.model.u0_mps;
  const vehicle::SonarMounts m =
      vehicle::load_sonar_mounts(config_dir + "/sensors/sonar.yaml", sonar_overrides);
  auto& b = d.cfg.bottom_follower;
  b.forward_altimeter_depression_rad = m.forward_altimeter_depression_rad;
  b.vertical_mount_x_m = m.vertical_altimeter_body_m.x();
  b.vertical_mount_z_m = m.vertical_altimeter_body_m.z();
  b.forward_mount_x_m = m.forward_altimeter_body_m.x();
  b.forward_mount_z_m = m.forward_altimeter_body_m.z();
  b.fls_mount_x_m = m.fls_body_m.x();
  b.fls_mount_z_m = m.fls_body_m.z();
  return d;
}

}  // namespace auvsil::gnc
