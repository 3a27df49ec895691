// Which references the autopilot flies (plain structs; the node converts AUTOPILOT_REF).
// In order: the scenario's reference steps (the thesis's autopilot test, 5.2.1: guidance and
// CAS bypassed), else a usable CAS command (thesis 10.1: the CAS overrides gnc's guidance),
// else gnc's own guidance (LOS heading, ch. 6; bottom following at the leg's altitude,
// ch. 7), never above the last depth limit the CAS gave.
#pragma once

#include <optional>
#include <vector>

#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/guidance.hpp"

namespace auvsil::gnc {

// One reference step: from t_s on, these attitude references (radians, yaw unwrapped).
struct ReferenceStep {
  double t_s = 0.0;
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
  double roll_rad = 0.0;
};

// The CAS's command (AUTOPILOT_REF), already checked usable by the node.
struct CasCommand {
  double roll_rad = 0.0;
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;
  double speed_mps = 0.0;
  Priority priority = Priority::kRoll;
  VerticalMode vertical_mode = VerticalMode::kAltitude;
  double depth_ref_m = 0.0;
  double min_depth_m = 0.0;  // NaN or negative: no limit
};

struct ReferenceInputs {
  LosOutput guidance;                                 // gnc's LOS guidance at this tick
  std::optional<CasCommand> cas;                      // a usable CAS command, if any
  const std::vector<ReferenceStep>* steps = nullptr;  // non-empty: the autopilot test
  double start_heading_rad = 0.0;                     // the steps' yaw before the first step
  double t_s = 0.0;
  double speed_ref_mps = 2.05;          // gnc's own speed reference
  Priority priority = Priority::kRoll;  // gnc's own allocation priority
  double fallback_altitude_m = 20.0;    // altitude reference before the first leg
  double last_cas_min_depth_m = 0.0;    // the last depth limit the CAS gave
};

struct References {
  AttitudeRef attitude;      // roll, yaw, speed and priority for the autopilot
  VerticalRequest vertical;  // what sets the pitch reference (vertical_pitch_ref)
  VerticalRequest own;       // gnc's own vertical request (GUIDANCE's bottom-follower pitch)
  bool from_steps = false;
  bool from_cas = false;
};

References choose_references(const ReferenceInputs& in);

// The reference of a step schedule at t: the last step at or before t, else level at the
// start heading.
ReferenceStep step_reference(const std::vector<ReferenceStep>& steps, double start_heading_rad,
                             double t_s);

}  // namespace auvsil::gnc
