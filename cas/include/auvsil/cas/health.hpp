// Input watchdogs of the CAS (docs/faults.md, "Fail-safe reactions"). Flight code sees no
// injected fault: what is wrong is told from the inputs alone:
//   state_lost      the last finite STATE_EST older than state_max_age_s (one bad message
//                   is rejected and counted; the last good one serves meanwhile)
//   nav_frozen      STATE_EST keeps the same position while its own surge speed says the
//                   vehicle moves, for nav_frozen_s (a stuck navigation solution)
//   guidance_lost   the last finite GUIDANCE older than guidance_max_age_s
//   altimeters_lost both altimeters give no valid measurement (STATUS_INVALID) for
//                   altimeter_loss_s while the frame itself is fresh
// (sonar loss, stale or invalid frames, is decided in cas.cpp from SonarMeasurements.)
#pragma once

#include <cstdint>
#include <string>

#include "auvsil/cas/params.hpp"
#include "auvsil/cas/sonar.hpp"
#include "auvsil/cas/types.hpp"

namespace auvsil::cas {

enum InputFault : unsigned {
  kStateLost = 1u << 0,
  kNavFrozen = 1u << 1,
  kGuidanceLost = 1u << 2,
  kSonarLost = 1u << 3,
  kAltimetersLost = 1u << 4,
};

// "nav_frozen,altimeters_lost" ("" when none).
std::string input_fault_names(unsigned faults);

class InputHealth {
 public:
  // Once per CAS step with the inputs as received (latest message of each channel).
  void update(double t_s, const VehicleState& state, const GuidanceInput& guidance,
              const SonarMeasurements& sonar, const CasParams& p);
  unsigned faults() const { return faults_; }
  // Seconds since the last step with any of `mask` (0 while one is present; large at start).
  double clear_for_s(double t_s) const { return t_s - last_fault_s_; }
  // Messages taken in with non-finite fields (counted once per message stamp).
  int32_t rejected() const { return rejected_; }

 private:
  unsigned faults_ = 0;
  double last_fault_s_ = -1e9;
  int32_t rejected_ = 0;
  int64_t last_state_stamp_ = -1, last_guidance_stamp_ = -1;
  double last_good_state_s_ = -1e9, last_good_guidance_s_ = -1e9;  // stamps of the last finite
  double frozen_n_ = 0.0, frozen_e_ = 0.0, frozen_d_ = 0.0;
  double frozen_since_s_ = -1.0;
  double altimeters_bad_since_s_ = -1.0;
};

}  // namespace auvsil::cas
