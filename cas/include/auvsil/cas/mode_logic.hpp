// The mode transitions of thesis table 10.5 as a pure function (no state, no side effects):
// the CAS (cas.cpp) evaluates the conditions, keeps the dwell timers, and carries out the
// decision. The manoeuvres themselves: reflexive 10.2 (table 10.4), edge following 10.3.
// Transitions made elsewhere: safe_hold in and out (cas.hpp, docs/faults.md), the end of a
// reflexive manoeuvre or of edge following (cas.cpp, after the manoeuvre's step).
#pragma once

#include <cstdint>
#include <string>

#include "auvsil/cas/types.hpp"

namespace auvsil::cas {

// What the CAS found this step, already evaluated.
struct ModeConditions {
  Trigger trigger = Trigger::kNone;       // confirmed trigger, cases 1-3 (10.2.1-10.2.3)
  bool room_to_climb = false;             // depth - climb limit >= min_climb_room (10.3)
  bool heading_along_leg = false;         // within edge_start_heading of the leg's bearing
  bool at_limit_climbing = false;         // depth <= limit + enter band, bottom follower climbs
  bool obstacle_dwell_elapsed = false;    // obstacle ahead held for edge_trigger_dwell_s
  bool depth_exit_dwell_elapsed = false;  // depth-limit exit held for depth_limit_dwell_s
  bool reflexive_rejoin = false;          // reflexive manoeuvre in phase 4 (table 10.4)
  bool may_retrigger = false;             // reflexive phases 3-4, past the hold-off
};

enum class ModeAction : int8_t {
  kNone = 0,
  kStartReflexive,  // (re)start the manoeuvre of table 10.4
  kStartEdge,       // start edge following (10.3)
  kEnterTransit,
  kEnterDepthLimit,
};

// Why; the text is transition_reason_text's (it reaches CAS_STATUS, logs and metrics).
enum class TransitionReason : int8_t {
  kNone = 0,
  kReflexive,             // "reflexive: <trigger>, <d> m"
  kReflexiveRetriggered,  // "reflexive re-triggered: <trigger>, <d> m"
  kReflexiveFromEdge,     // "reflexive from edge follow: <trigger>, <d> m"
  kEdgeNoRoom,            // "edge follow (no room to climb): <trigger>, <d> m"
  kEdgeObstacleAtLimit,   // "edge follow: obstacle ahead at the depth limit <z> m"
  kEdgeAfterReflexive,    // "... at the depth limit after reflexive"
  kAtDepthLimit,          // "at the depth limit <z> m"
  kLeftDepthLimit,        // "left the depth limit"
};

struct ModeDecision {
  ModeAction action = ModeAction::kNone;
  TransitionReason reason = TransitionReason::kNone;
  bool operator==(const ModeDecision&) const = default;
};

// Table 10.5: the first row for `from` whose condition holds (mode_logic.cpp); none in
// safe_hold and disabled.
ModeDecision decide_transition(Mode from, const ModeConditions& c);

// The reason's text: trigger and distance for the trigger rows, the depth limit for the
// depth-limit rows.
std::string transition_reason_text(TransitionReason r, Trigger trigger, double trigger_distance_m,
                                   double min_depth_m);

const char* mode_action_name(ModeAction a);

}  // namespace auvsil::cas
