// CasParams{}'s defaults against config/cas/cas.yaml, the one home of the values the CAS runs
// with: the node starts from cas.yaml (load_params), never from the struct. The struct's
// defaults are what the unit tests get from CasParams{}; this test holds them to cas.yaml for
// every key cas.yaml sets, except the listed keys where the struct keeps the thesis's value
// and cas.yaml the tuned one.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "auvsil/cas/params_yaml.hpp"

namespace auvsil::cas {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// A key of cas.yaml and its field, read in the key's units (degrees for *_deg, *_degps).
struct Field {
  const char* key;
  std::function<double(const CasParams&)> get;
};

#define CAS_F(field)                                                        \
  Field {                                                                   \
#field, [](const CasParams& p) { return static_cast<double>(p.field); } \
  }
#define CAS_DEG(key, field)                                 \
  Field {                                                   \
#key, [](const CasParams& p) { return p.field / kDeg; } \
  }

// Every key of the loader (cas/src/params_yaml.cpp); EveryLoaderKeyHasAField keeps it whole.
const std::vector<Field>& fields() {
  static const std::vector<Field> f = {
      CAS_F(enabled),
      CAS_F(critical_distance_m),
      CAS_F(min_surface_distance_m),
      CAS_F(reflexive_backtrack_m),
      CAS_F(reflexive_climb_m),
      CAS_F(edge_distance_m),
      CAS_DEG(pitch_limit_deg, pitch_limit_rad),
      CAS_DEG(max_pitch_rate_degps, max_pitch_rate_radps),
      CAS_DEG(max_yaw_rate_degps, max_yaw_rate_radps),
      CAS_F(pitch_rate_lag_s),
      CAS_F(nominal_speed_mps),
      CAS_F(min_speed_mps),
      CAS_DEG(max_pitch_tolerance_deg, max_pitch_tolerance_rad),
      CAS_DEG(reflexive_pitch_deg, reflexive_pitch_rad),
      CAS_F(climb_pitch_gain_radpm),
      CAS_F(climb_tolerance_m),
      CAS_DEG(turn_tolerance_deg, turn_tolerance_rad),
      CAS_DEG(turn_rate_degps, turn_rate_radps),
      CAS_DEG(max_turn_lead_deg, max_turn_lead_rad),
      CAS_F(turn_back_side_margin_m),
      CAS_F(backtrack_stop_m),
      CAS_F(side_scan_average_s),
      CAS_F(rejoin_cross_track_m),
      CAS_DEG(rejoin_heading_tolerance_deg, rejoin_heading_tolerance_rad),
      CAS_DEG(rejoin_max_dive_deg, rejoin_max_dive_rad),
      CAS_F(rejoin_timeout_s),
      CAS_F(retrigger_holdoff_s),
      CAS_F(min_climb_room_m),
      CAS_F(gradient_min_baseline_m),
      CAS_F(gradient_fit_length_m),
      CAS_F(trigger_confirm_frames),
      CAS_F(gradient_extrapolation_m),
      CAS_F(trigger_margin_m),
      CAS_F(breach_margin_m),
      CAS_DEG(transit_max_dive_deg, transit_max_dive_rad),
      CAS_F(face_gap_m),
      CAS_F(depth_limit_enter_band_m),
      CAS_F(depth_limit_exit_band_m),
      CAS_DEG(depth_limit_exit_pitch_deg, depth_limit_exit_pitch_rad),
      CAS_F(depth_limit_dwell_s),
      CAS_F(edge_trigger_dwell_s),
      CAS_F(edge_side_equal_tolerance_m),
      CAS_DEG(edge_max_heading_offset_deg, edge_max_heading_offset_rad),
      CAS_DEG(edge_max_toward_offset_deg, edge_max_toward_offset_rad),
      CAS_F(edge_min_duration_s),
      CAS_F(edge_max_turns),
      CAS_DEG(edge_start_heading_deg, edge_start_heading_rad),
      CAS_F(edge_leave_cross_track_m),
      CAS_F(edge_end_cross_track_m),
      CAS_F(edge_derivative_filter_s),
      CAS_F(edge_ahead_margin_m),
      CAS_F(edge_turn_lag_s),
      CAS_F(edge_approach_guard),
      CAS_F(ice_reset_after_edge_follow),
      CAS_F(heading_kp_nm_per_rad),
      CAS_F(heading_kd_nms_per_rad),
      CAS_F(edge_time_constant_ratio),
      CAS_DEG(ice_max_overhang_deg, ice_max_overhang_rad),
      CAS_DEG(ice_max_roll_deg, ice_max_roll_rad),
      CAS_F(ice_run_beams),
      CAS_F(ice_confirm_scans),
      CAS_F(ice_confirm_tolerance_m),
      CAS_DEG(ice_provisional_max_roll_deg, ice_provisional_max_roll_rad),
      CAS_F(echo_confirm_window),
      CAS_F(echo_confirm_hits),
      CAS_F(echo_confirm_tolerance_m),
      CAS_F(echo_confirm_tolerance_fraction),
      CAS_F(echo_hold_frames),
      CAS_F(sonar_max_age_s),
      CAS_F(sonar_min_valid_fls_fraction),
      CAS_F(sonar_loss_grace_s),
      CAS_F(sonar_recover_dwell_s),
      CAS_F(safe_hold_climb_without_ice),
      CAS_F(state_max_age_s),
      CAS_F(guidance_max_age_s),
      CAS_F(nav_frozen_s),
      CAS_F(altimeter_loss_s),
      CAS_F(safe_speed_mps),
      CAS_F(nav_lost_abort_s),
      CAS_F(max_valid_range_m),
      CAS_F(unreachable_winding_turns),
      CAS_F(progress_monitor),
      CAS_F(progress_gain_m),
      CAS_F(progress_window_s),
      CAS_F(progress_max_winding_turns),
      CAS_F(progress_max_mode_time_s),
      CAS_F(progress_recover_m),
      CAS_F(progress_hold_abort_s),
      CAS_F(max_extra_loops),
  };
  return f;
}
#undef CAS_F
#undef CAS_DEG

// Keys whose struct default is the thesis's behaviour (documented at the field in params.hpp)
// while cas.yaml holds the value tuned on the closed loop. The CAS unit tests are written
// against the thesis's behaviour; the runs use cas.yaml.
const std::set<std::string> kThesisDefaults = {
    "breach_margin_m",               // 0: case 3 fires at the critical distance
    "turn_back_side_margin_m",       // 1e9: step 3 turns the same way as step 1
    "side_scan_average_s",           // 0: the latest side-scan frame
    "backtrack_stop_m",              // 0: the backtrack runs blind
    "gradient_fit_length_m",         // 0: the pair of points at the baseline
    "trigger_confirm_frames",        // 1: cases 1-2 fire at once
    "edge_max_toward_offset_deg",    // 90: the same limit both ways
    "ice_run_beams",                 // 2: pairs of echoes
    "ice_confirm_scans",             // 1: the first scan sets the ice depth
    "ice_provisional_max_roll_deg",  // 0: no provisional ice depth
    "echo_confirm_window",           // 1: no ping-to-ping confirmation
    "progress_monitor",              // false: no progress monitor (issue 14)
};

const Field* field(const std::string& key) {
  for (const Field& f : fields())
    if (key == f.key) return &f;
  return nullptr;
}

TEST(CasParamsDefaults, EveryLoaderKeyHasAField) {
  std::istringstream keys(params_keys());
  std::string key;
  size_t n = 0;
  while (std::getline(keys, key, ',')) {
    key.erase(0, key.find_first_not_of(' '));
    EXPECT_NE(field(key), nullptr) << key << ": add it to fields()";
    ++n;
  }
  EXPECT_EQ(n, fields().size()) << "fields() names a key the loader does not know";
}

TEST(CasParamsDefaults, StructDefaultsAreCasYamls) {
  const YAML::Node root = YAML::LoadFile(AUVSIL_CAS_YAML);
  const YAML::Node doc = root["cas"] ? root["cas"] : root;
  ASSERT_TRUE(doc.IsMap());
  const CasParams defaults{};
  const CasParams yaml = load_params(AUVSIL_CAS_YAML, "");  // the loader's own conversions
  size_t compared = 0;
  std::set<std::string> seen;
  for (const auto& kv : doc) {
    const std::string key = kv.first.as<std::string>();
    const Field* f = field(key);
    ASSERT_NE(f, nullptr) << key;
    seen.insert(key);
    const double have = f->get(defaults), want = f->get(yaml);
    const bool same = std::fabs(have - want) <= 1e-9 * std::max(1.0, std::fabs(want));
    if (kThesisDefaults.count(key)) {
      EXPECT_FALSE(same) << key << " agrees now: take it off kThesisDefaults";
    } else {
      EXPECT_TRUE(same) << key << ": CasParams{} has " << have << ", cas.yaml " << want;
      ++compared;
    }
  }
  for (const std::string& k : kThesisDefaults)
    EXPECT_TRUE(seen.count(k)) << k << ": not in cas.yaml, take it off kThesisDefaults";
  EXPECT_GT(compared, 50u);
}

}  // namespace
}  // namespace auvsil::cas
