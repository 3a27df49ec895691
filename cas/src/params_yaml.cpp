#include "auvsil/cas/params_yaml.hpp"

#include <cmath>
#include <functional>
#include <numbers>
#include <sstream>
#include <vector>

namespace auvsil::cas {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

struct Key {
  const char* name;
  std::function<void(const YAML::Node&, CasParams&)> set;
};

double num(const YAML::Node& n, const std::string& key) {
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    throw ParamError("key '" + key + "' must be a number");
  }
}

#define CAS_D(name)                                                          \
  {                                                                          \
#name, [](const YAML::Node& n, CasParams& p) { p.name = num(n, #name); } \
  }
#define CAS_DEG(key, field)                                                        \
  {                                                                                \
#key, [](const YAML::Node& n, CasParams& p) { p.field = num(n, #key) * kDeg; } \
  }
#define CAS_I(name, lo, hi)                                                             \
  {                                                                                     \
#name, [](const YAML::Node& n, CasParams& p) {                                        \
     const double v = num(n, #name);                                                     \
     if (v != std::floor(v) || v < (lo) || v > (hi))                                     \
       throw ParamError("key '" #name "' must be an integer in [" #lo ", " #hi "]");    \
     p.name = static_cast<int>(v);                                                       \
   } \
  }
#define CAS_B(name)                                                     \
  {                                                                     \
#name, [](const YAML::Node& n, CasParams& p) {                        \
     try {                                                               \
       p.name = n.as<bool>();                                            \
     } catch (const YAML::Exception&) {                                  \
       throw ParamError("key '" #name "' must be true or false");       \
     }                                                                   \
   } \
  }

const std::vector<Key>& keys() {
  static const std::vector<Key> k = {
      CAS_B(enabled),
      CAS_D(critical_distance_m),
      CAS_D(min_surface_distance_m),
      CAS_D(reflexive_backtrack_m),
      CAS_D(reflexive_climb_m),
      CAS_D(edge_distance_m),
      CAS_DEG(pitch_limit_deg, pitch_limit_rad),
      CAS_DEG(max_pitch_rate_degps, max_pitch_rate_radps),
      CAS_DEG(max_yaw_rate_degps, max_yaw_rate_radps),
      CAS_D(pitch_rate_lag_s),
      CAS_D(nominal_speed_mps),
      CAS_D(min_speed_mps),
      CAS_DEG(max_pitch_tolerance_deg, max_pitch_tolerance_rad),
      CAS_DEG(reflexive_pitch_deg, reflexive_pitch_rad),
      CAS_D(climb_pitch_gain_radpm),
      CAS_D(climb_tolerance_m),
      CAS_DEG(turn_tolerance_deg, turn_tolerance_rad),
      CAS_DEG(turn_rate_degps, turn_rate_radps),
      CAS_DEG(max_turn_lead_deg, max_turn_lead_rad),
      {"max_extra_loops",
       [](const YAML::Node& n, CasParams& p) {
         const double v = num(n, "max_extra_loops");
         if (v != std::floor(v) || v < 0 || v > 20)
           throw ParamError("key 'max_extra_loops' = " + n.as<std::string>() +
                            " must be an integer in [0, 20]");
         p.max_extra_loops = static_cast<int>(v);
       }},
      CAS_D(turn_back_side_margin_m),
      CAS_D(backtrack_stop_m),
      CAS_D(side_scan_average_s),
      CAS_D(rejoin_cross_track_m),
      CAS_DEG(rejoin_heading_tolerance_deg, rejoin_heading_tolerance_rad),
      CAS_DEG(rejoin_max_dive_deg, rejoin_max_dive_rad),
      CAS_D(rejoin_timeout_s),
      CAS_D(retrigger_holdoff_s),
      CAS_D(min_climb_room_m),
      CAS_D(gradient_min_baseline_m),
      CAS_D(gradient_fit_length_m),
      CAS_I(trigger_confirm_frames, 1, 10),
      CAS_D(gradient_extrapolation_m),
      CAS_D(trigger_margin_m),
      CAS_D(breach_margin_m),
      CAS_DEG(transit_max_dive_deg, transit_max_dive_rad),
      CAS_D(face_gap_m),
      CAS_D(depth_limit_enter_band_m),
      CAS_D(depth_limit_exit_band_m),
      CAS_DEG(depth_limit_exit_pitch_deg, depth_limit_exit_pitch_rad),
      CAS_D(depth_limit_dwell_s),
      CAS_D(edge_trigger_dwell_s),
      CAS_D(edge_side_equal_tolerance_m),
      CAS_DEG(edge_max_heading_offset_deg, edge_max_heading_offset_rad),
      CAS_DEG(edge_max_toward_offset_deg, edge_max_toward_offset_rad),
      CAS_D(edge_min_duration_s),
      CAS_D(edge_max_turns),
      CAS_DEG(edge_start_heading_deg, edge_start_heading_rad),
      CAS_D(edge_leave_cross_track_m),
      CAS_D(edge_end_cross_track_m),
      CAS_D(edge_derivative_filter_s),
      CAS_D(edge_ahead_margin_m),
      CAS_D(edge_turn_lag_s),
      CAS_B(edge_approach_guard),
      CAS_B(ice_reset_after_edge_follow),
      CAS_D(heading_kp_nm_per_rad),
      CAS_D(heading_kd_nms_per_rad),
      CAS_D(edge_time_constant_ratio),
      CAS_DEG(ice_max_overhang_deg, ice_max_overhang_rad),
      CAS_DEG(ice_max_roll_deg, ice_max_roll_rad),
      CAS_I(ice_run_beams, 2, 10),
      CAS_I(ice_confirm_scans, 1, 10),
      CAS_D(ice_confirm_tolerance_m),
      CAS_DEG(ice_provisional_max_roll_deg, ice_provisional_max_roll_rad),
      CAS_I(echo_confirm_window, 1, 10),
      CAS_I(echo_confirm_hits, 1, 10),
      CAS_D(echo_confirm_tolerance_m),
      CAS_D(echo_confirm_tolerance_fraction),
      CAS_I(echo_hold_frames, 0, 10),
      CAS_D(sonar_max_age_s),
      CAS_D(sonar_min_valid_fls_fraction),
      CAS_D(sonar_loss_grace_s),
      CAS_D(sonar_recover_dwell_s),
      CAS_B(safe_hold_climb_without_ice),
      CAS_D(state_max_age_s),
      CAS_D(guidance_max_age_s),
      CAS_D(nav_frozen_s),
      CAS_D(altimeter_loss_s),
      CAS_D(safe_speed_mps),
      CAS_D(nav_lost_abort_s),
      CAS_D(max_valid_range_m),
      CAS_D(unreachable_winding_turns),
      CAS_B(progress_monitor),
      CAS_D(progress_gain_m),
      CAS_D(progress_window_s),
      CAS_D(progress_max_winding_turns),
      CAS_D(progress_max_mode_time_s),
      CAS_D(progress_recover_m),
      CAS_D(progress_hold_abort_s),
  };
  return k;
}
#undef CAS_D
#undef CAS_DEG
#undef CAS_B
}  // namespace

void apply_yaml(const YAML::Node& node, const std::string& source, CasParams& p) {
  if (!node) return;
  if (!node.IsMap()) throw ParamError(source + ": the cas parameters must be a map");
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    const Key* found = nullptr;
    for (const Key& k : keys())
      if (key == k.name) found = &k;
    if (!found)
      throw ParamError(source + ": unknown cas key '" + key + "' (known: " + params_keys() + ")");
    try {
      found->set(kv.second, p);
    } catch (const ParamError& e) {
      throw ParamError(source + ": " + e.what());
    }
  }
  try {
    p.validate();
  } catch (const ParamError& e) {
    throw ParamError(source + ": " + e.what());
  }
}

CasParams load_params(const std::string& cas_yaml_path, const std::string& scenario_path) {
  CasParams p;
  YAML::Node root;
  try {
    root = YAML::LoadFile(cas_yaml_path);
  } catch (const YAML::Exception& e) {
    throw ParamError(cas_yaml_path + ": cannot read: " + e.what());
  }
  // cas.yaml holds the parameters at top level or under a `cas:` key. A document that is not
  // a map (a scalar, a list) is refused here: yaml-cpp's operator[] would throw on it without
  // naming the file.
  if (!root.IsMap() && !root.IsNull())
    throw ParamError(cas_yaml_path + ": not a map of CAS parameters");
  apply_yaml(root.IsMap() && root["cas"] ? root["cas"] : root, cas_yaml_path, p);
  if (!scenario_path.empty()) {
    YAML::Node sc;
    try {
      sc = YAML::LoadFile(scenario_path);
    } catch (const YAML::Exception& e) {
      throw ParamError(scenario_path + ": cannot read: " + e.what());
    }
    if (!sc.IsMap()) throw ParamError(scenario_path + ": a scenario must be a map");
    if (sc["cas"]) apply_yaml(sc["cas"], scenario_path + " (cas block)", p);
  }
  return p;
}

std::string params_keys() {
  std::ostringstream os;
  bool first = true;
  for (const Key& k : keys()) {
    os << (first ? "" : ", ") << k.name;
    first = false;
  }
  return os.str();
}

}  // namespace auvsil::cas
