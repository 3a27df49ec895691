#include "auvsil/cas/params.hpp"

#include <cmath>
#include <numbers>
#include <sstream>

#include "auvsil/cas/types.hpp"
#include "auvsil/config/cas_limits.hpp"

namespace auvsil::cas {

double CasParams::pitch_radius_m(double speed_mps) const {
  // eq. 10.2.1 radius: r = u / q_max (full pitch rate) + u * lag (rate build-up, 10.2.1)
  return speed_mps / max_pitch_rate_radps + speed_mps * pitch_rate_lag_s;
}

namespace {
void check(const char* key, double v, double lo, double hi) {
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream os;
    os << "cas parameter '" << key << "' = " << v << " out of range [" << lo << ", " << hi << "]";
    throw ParamError(os.str());
  }
}
// Same for a value held in radians under a *_deg key: the message is in degrees.
void check_deg(const char* key, double v_rad, double lo_rad, double hi_rad) {
  const double k = 180.0 / std::numbers::pi;
  check(key, v_rad * k, lo_rad * k, hi_rad * k);
}
// Table 11.1's keys: the ranges the scenario loader checks a scenario's cas block against.
#define CAS_TABLE_11_1(name)                          \
  do {                                                \
    constexpr auto& r = config::cas_key_range(#name); \
    check(#name, name, r.lo, r.hi);                   \
  } while (0)
}  // namespace

void CasParams::validate() const {
  constexpr double pi = std::numbers::pi;
  CAS_TABLE_11_1(critical_distance_m);
  CAS_TABLE_11_1(min_surface_distance_m);
  CAS_TABLE_11_1(reflexive_backtrack_m);
  CAS_TABLE_11_1(reflexive_climb_m);
  CAS_TABLE_11_1(edge_distance_m);
  check_deg("pitch_limit_deg", pitch_limit_rad, 1e-3, pi / 2);
  check_deg("max_pitch_rate_degps", max_pitch_rate_radps, 1e-4, 2.0);
  check_deg("max_yaw_rate_degps", max_yaw_rate_radps, 1e-4, 2.0);
  check("pitch_rate_lag_s", pitch_rate_lag_s, 0.0, 60.0);
  check("nominal_speed_mps", nominal_speed_mps, 0.1, 20.0);
  check("min_speed_mps", min_speed_mps, 0.0, 20.0);
  check_deg("max_pitch_tolerance_deg", max_pitch_tolerance_rad, 0.0, pitch_limit_rad);
  check_deg("reflexive_pitch_deg", reflexive_pitch_rad, 1e-3, pitch_limit_rad);
  check("climb_pitch_gain_radpm", climb_pitch_gain_radpm, 1e-4, 10.0);
  check("climb_tolerance_m", climb_tolerance_m, 0.01, 100.0);
  check_deg("turn_tolerance_deg", turn_tolerance_rad, 1e-3, pi / 2);
  check_deg("turn_rate_degps", turn_rate_radps, 1e-3, 2.0);
  check_deg("max_turn_lead_deg", max_turn_lead_rad, 0.01, pi * 0.9);
  check("max_extra_loops", max_extra_loops, 0, 20);
  check("turn_back_side_margin_m", turn_back_side_margin_m, 0.0, 1e9);
  check("backtrack_stop_m", backtrack_stop_m, 0.0, 1000.0);
  check("side_scan_average_s", side_scan_average_s, 0.0, 60.0);
  check("rejoin_cross_track_m", rejoin_cross_track_m, 0.1, 1000.0);
  check_deg("rejoin_heading_tolerance_deg", rejoin_heading_tolerance_rad, 1e-3, pi);
  check_deg("rejoin_max_dive_deg", rejoin_max_dive_rad, 0.0, pitch_limit_rad);
  check("rejoin_timeout_s", rejoin_timeout_s, 1.0, 1e5);
  check("retrigger_holdoff_s", retrigger_holdoff_s, 0.0, 1e4);
  check("min_climb_room_m", min_climb_room_m, 0.0, 1000.0);
  check_deg("transit_max_dive_deg", transit_max_dive_rad, 0.0174, pi / 2);
  check("trigger_margin_m", trigger_margin_m, 0.0, 100.0);
  check("breach_margin_m", breach_margin_m, 0.0, 100.0);
  check("gradient_extrapolation_m", gradient_extrapolation_m, 0.0, 500.0);
  check("face_gap_m", face_gap_m, 0.1, 100.0);
  check("gradient_min_baseline_m", gradient_min_baseline_m, 0.01, 50.0);
  check("gradient_fit_length_m", gradient_fit_length_m, 0.0, 50.0);
  check("trigger_confirm_frames", trigger_confirm_frames, 1, 10);
  check("depth_limit_enter_band_m", depth_limit_enter_band_m, 0.0, 100.0);
  check("depth_limit_exit_band_m", depth_limit_exit_band_m, depth_limit_enter_band_m, 200.0);
  check_deg("depth_limit_exit_pitch_deg", depth_limit_exit_pitch_rad, -pi / 2, 0.0);
  check("depth_limit_dwell_s", depth_limit_dwell_s, 0.0, 1e4);
  check("edge_trigger_dwell_s", edge_trigger_dwell_s, 0.0, 1e4);
  check("edge_side_equal_tolerance_m", edge_side_equal_tolerance_m, 0.0, 100.0);
  check_deg("edge_max_heading_offset_deg", edge_max_heading_offset_rad, 0.01, pi);
  check_deg("edge_max_toward_offset_deg", edge_max_toward_offset_rad, 0.01, pi);
  check_deg("edge_start_heading_deg", edge_start_heading_rad, 0.01, 3.1416);
  check("edge_max_turns", edge_max_turns, 0.5, 100.0);
  check("edge_min_duration_s", edge_min_duration_s, 0.0, 1e5);
  check("edge_leave_cross_track_m", edge_leave_cross_track_m, 0.0, 1000.0);
  check("edge_end_cross_track_m", edge_end_cross_track_m, 0.0, 1000.0);
  check("edge_derivative_filter_s", edge_derivative_filter_s, 0.0, 100.0);
  check("edge_ahead_margin_m", edge_ahead_margin_m, -100.0, 100.0);
  check("yaw_inertia_kgm2", yaw_inertia_kgm2, 1e-3, 1e9);
  check("yaw_damping_nms", yaw_damping_nms, 0.0, 1e9);
  check("heading_kp_nm_per_rad", heading_kp_nm_per_rad, 1e-6, 1e9);
  check("heading_kd_nms_per_rad", heading_kd_nms_per_rad, 0.0, 1e9);
  check("edge_time_constant_ratio", edge_time_constant_ratio, 1.0, 100.0);
  check("edge_turn_lag_s", edge_turn_lag_s, 0.0, 60.0);
  check_deg("ice_max_roll_deg", ice_max_roll_rad, 0.0, pi / 2);
  check_deg("ice_max_overhang_deg", ice_max_overhang_rad, 0.0, pi / 2);
  check("ice_run_beams", ice_run_beams, 2, 10);
  check("ice_confirm_scans", ice_confirm_scans, 1, 10);
  check("ice_confirm_tolerance_m", ice_confirm_tolerance_m, 0.0, 50.0);
  check_deg("ice_provisional_max_roll_deg", ice_provisional_max_roll_rad, 0.0, pi / 2);
  check("echo_confirm_window", echo_confirm_window, 1, 10);
  check("echo_confirm_hits", echo_confirm_hits, 1,
        echo_confirm_window > 1 ? echo_confirm_window : 10);
  check("echo_confirm_tolerance_m", echo_confirm_tolerance_m, 0.0, 50.0);
  check("echo_confirm_tolerance_fraction", echo_confirm_tolerance_fraction, 0.0, 1.0);
  check("echo_hold_frames", echo_hold_frames, 0, 10);
  check("sonar_max_age_s", sonar_max_age_s, 0.01, 60.0);
  check("sonar_min_valid_fls_fraction", sonar_min_valid_fls_fraction, 0.0, 1.0);
  check("sonar_loss_grace_s", sonar_loss_grace_s, 0.0, 60.0);
  check("sonar_recover_dwell_s", sonar_recover_dwell_s, 0.0, 60.0);
  check("state_max_age_s", state_max_age_s, 0.05, 60.0);
  check("guidance_max_age_s", guidance_max_age_s, 0.15, 60.0);
  check("nav_frozen_s", nav_frozen_s, 0.1, 600.0);
  check("altimeter_loss_s", altimeter_loss_s, 0.0, 600.0);
  check("safe_speed_mps", safe_speed_mps, 0.3, 5.0);
  check("nav_lost_abort_s", nav_lost_abort_s, 0.0, 3600.0);
  check("max_valid_range_m", max_valid_range_m, 1.0, 1e5);
  for (double v : fls_mount_body_m) check("fls_mount_body_m", v, -20.0, 20.0);
  check_deg("fls_beam_across_deg", fls_beam_across_rad, 0.0, pi / 2);
  check("unreachable_winding_turns", unreachable_winding_turns, 0.25, 100.0);
  check("progress_gain_m", progress_gain_m, 1.0, 1000.0);
  check("progress_window_s", progress_window_s, 10.0, 1e5);
  check("progress_max_winding_turns", progress_max_winding_turns, 0.5, 100.0);
  check("progress_max_mode_time_s", progress_max_mode_time_s, 10.0, 1e5);
  check("progress_recover_m", progress_recover_m, 1.0, 1e4);
  check("progress_hold_abort_s", progress_hold_abort_s, 0.0, 3600.0);
}
#undef CAS_TABLE_11_1

const char* mode_name(Mode m) {
  switch (m) {
    case Mode::kDisabled:
      return "disabled";
    case Mode::kTransit:
      return "transit";
    case Mode::kReflexive:
      return "reflexive";
    case Mode::kDepthLimit:
      return "depth_limit";
    case Mode::kEdgeFollow:
      return "edge_follow";
    case Mode::kSafeHold:
      return "safe_hold";
  }
  return "unknown";
}

const char* trigger_name(Trigger t) {
  switch (t) {
    case Trigger::kNone:
      return "none";
    case Trigger::kPitchRate:
      return "pitch rate constraint (10.2.1)";
    case Trigger::kPitchLimit:
      return "pitch constraint (10.2.2)";
    case Trigger::kCriticalBreach:
      return "critical distance breached (10.2.3)";
  }
  return "unknown";
}

}  // namespace auvsil::cas
