#include "auvsil/cas/health.hpp"

#include <cmath>

namespace auvsil::cas {

std::string input_fault_names(unsigned f) {
  std::string s;
  const std::pair<unsigned, const char*> names[] = {{kStateLost, "state_lost"},
                                                    {kNavFrozen, "nav_frozen"},
                                                    {kGuidanceLost, "guidance_lost"},
                                                    {kSonarLost, "sonar_lost"},
                                                    {kAltimetersLost, "altimeters_lost"}};
  for (const auto& [bit, name] : names)
    if (f & bit) s += (s.empty() ? "" : ",") + std::string(name);
  return s;
}

void InputHealth::update(double t, const VehicleState& state, const GuidanceInput& g,
                         const SonarMeasurements& sonar, const CasParams& p) {
  unsigned f = 0;
  const bool state_ok = is_finite(state);
  if (state.utime_us != last_state_stamp_) {
    if (!state_ok && last_state_stamp_ != -1) ++rejected_;
    last_state_stamp_ = state.utime_us;
    // A new estimate at the same place though it says it moves: count the frozen time.
    const bool same = state_ok && state.north_m == frozen_n_ && state.east_m == frozen_e_ &&
                      state.depth_m == frozen_d_;
    if (same && std::fabs(state.u_mps) >= p.min_speed_mps) {
      if (frozen_since_s_ < 0.0) frozen_since_s_ = t;
    } else {
      frozen_since_s_ = -1.0;
    }
    frozen_n_ = state.north_m, frozen_e_ = state.east_m, frozen_d_ = state.depth_m;
  }
  if (state_ok) last_good_state_s_ = 1e-6 * static_cast<double>(state.utime_us);
  if (t - last_good_state_s_ > p.state_max_age_s) f |= kStateLost;
  if (frozen_since_s_ >= 0.0 && t - frozen_since_s_ >= p.nav_frozen_s) f |= kNavFrozen;
  const bool guidance_ok = is_finite(g);
  if (g.utime_us != last_guidance_stamp_) {
    if (!guidance_ok && last_guidance_stamp_ != -1) ++rejected_;
    last_guidance_stamp_ = g.utime_us;
  }
  if (guidance_ok) last_good_guidance_s_ = 1e-6 * static_cast<double>(g.utime_us);
  if (t - last_good_guidance_s_ > p.guidance_max_age_s) f |= kGuidanceLost;
  const bool altimeters_bad =
      sonar.fresh && !sonar.vertical_altimeter.valid && !sonar.forward_altimeter.valid;
  altimeters_bad_since_s_ =
      altimeters_bad ? (altimeters_bad_since_s_ < 0.0 ? t : altimeters_bad_since_s_) : -1.0;
  if (altimeters_bad_since_s_ >= 0.0 && t - altimeters_bad_since_s_ >= p.altimeter_loss_s)
    f |= kAltimetersLost;
  faults_ = f;
  if (f != 0) last_fault_s_ = t;
}

}  // namespace auvsil::cas
