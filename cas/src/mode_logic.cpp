#include "auvsil/cas/mode_logic.hpp"

#include "text.hpp"

namespace auvsil::cas {

namespace {

using C = const ModeConditions&;

bool triggered(C c) {
  return c.trigger != Trigger::kNone;
}
bool breach(C c) {
  return c.trigger == Trigger::kCriticalBreach;
}

// ---- conditions of the rows -------------------------------------------------------------
// A trigger with room to climb: the reflexive manoeuvre (10.2, table 10.4).
bool trigger_room(C c) {
  return triggered(c) && c.room_to_climb;
}
// A trigger without room ("altitude control impossible by lack of depth", 10.3): edge
// following, heading along the leg (started across it, it would follow the edge the wrong
// way round) or at once on a breach (case 3, 10.2.3).
bool trigger_no_room_go_round(C c) {
  return triggered(c) && !c.room_to_climb && (c.heading_along_leg || breach(c));
}
bool at_limit_climbing(C c) {
  return c.at_limit_climbing;
}
bool obstacle_dwell_along_leg(C c) {
  return c.obstacle_dwell_elapsed && c.heading_along_leg;
}
bool depth_exit_dwell(C c) {
  return c.depth_exit_dwell_elapsed;
}
// Reflexive: a trigger counts only in phases 3-4 past the hold-off (may_retrigger).
bool retrigger_room(C c) {
  return triggered(c) && c.may_retrigger && c.room_to_climb;
}
// No room: round the obstacle once back on the leg (rejoin; started mid-turn the follower
// would go backwards), or at once on a breach (back at the depth limit facing the terrain
// the backtrack ran up to).
bool retrigger_no_room_go_round(C c) {
  return triggered(c) && c.may_retrigger && !c.room_to_climb &&
         ((c.reflexive_rejoin && c.heading_along_leg) || breach(c));
}
// Any other trigger the manoeuvre may take: it goes on (the rows below are not looked at).
bool retrigger_other(C c) {
  return triggered(c) && c.may_retrigger;
}
// Obstacle still ahead back at the depth limit (thesis 11.4); the timer runs only without
// room, heading along the leg in the rejoin, past the hold-off (cas.cpp).
bool obstacle_dwell(C c) {
  return c.obstacle_dwell_elapsed;
}
bool breach_room(C c) {
  return breach(c) && c.room_to_climb;
}

struct Row {
  Mode from;
  bool (*when)(C);
  ModeAction action;
  TransitionReason reason;
};

using A = ModeAction;
using R = TransitionReason;

// Thesis table 10.5 (triggers 10.2.1-10.2.3, edge following 10.3, depth limit 10.3): for
// each mode the first row whose condition holds, top to bottom. No row: stay (transit stays
// transit, "otherwise transit"). safe_hold and disabled have no row.
// clang-format off
constexpr Row kTable[] = {
  // from             when                        action               reason
  {Mode::kTransit,    trigger_room,               A::kStartReflexive,  R::kReflexive},
  {Mode::kTransit,    trigger_no_room_go_round,   A::kStartEdge,       R::kEdgeNoRoom},
  {Mode::kTransit,    at_limit_climbing,          A::kEnterDepthLimit, R::kAtDepthLimit},

  {Mode::kDepthLimit, trigger_room,               A::kStartReflexive,  R::kReflexive},
  {Mode::kDepthLimit, trigger_no_room_go_round,   A::kStartEdge,       R::kEdgeNoRoom},
  {Mode::kDepthLimit, obstacle_dwell_along_leg,   A::kStartEdge,       R::kEdgeObstacleAtLimit},
  {Mode::kDepthLimit, depth_exit_dwell,           A::kEnterTransit,    R::kLeftDepthLimit},

  {Mode::kReflexive,  retrigger_room,             A::kStartReflexive,  R::kReflexiveRetriggered},
  {Mode::kReflexive,  retrigger_no_room_go_round, A::kStartEdge,       R::kEdgeNoRoom},
  {Mode::kReflexive,  retrigger_other,            A::kNone,            R::kNone},
  {Mode::kReflexive,  obstacle_dwell,             A::kStartEdge,       R::kEdgeAfterReflexive},

  {Mode::kEdgeFollow, breach_room,                A::kStartReflexive,  R::kReflexiveFromEdge},
};
// clang-format on

}  // namespace

ModeDecision decide_transition(Mode from, const ModeConditions& c) {
  for (const Row& row : kTable) {
    if (row.from == from && row.when(c)) return {row.action, row.reason};
  }
  return {};
}

std::string transition_reason_text(TransitionReason r, Trigger trigger, double trigger_distance_m,
                                   double min_depth_m) {
  using detail::fmt;
  const auto with_trigger = [&](const char* prefix) {
    return std::string(prefix) + trigger_name(trigger) + ", " + fmt(trigger_distance_m) + " m";
  };
  switch (r) {
    case R::kNone:
      return "";
    case R::kReflexive:
      return with_trigger("reflexive: ");
    case R::kReflexiveRetriggered:
      return with_trigger("reflexive re-triggered: ");
    case R::kReflexiveFromEdge:
      return with_trigger("reflexive from edge follow: ");
    case R::kEdgeNoRoom:
      return with_trigger("edge follow (no room to climb): ");
    case R::kEdgeObstacleAtLimit:
      return "edge follow: obstacle ahead at the depth limit " + fmt(min_depth_m) + " m";
    case R::kEdgeAfterReflexive:
      return "edge follow: obstacle ahead at the depth limit after reflexive";
    case R::kAtDepthLimit:
      return "at the depth limit " + fmt(min_depth_m) + " m";
    case R::kLeftDepthLimit:
      return "left the depth limit";
  }
  return "";
}

const char* mode_action_name(ModeAction a) {
  switch (a) {
    case A::kNone:
      return "none";
    case A::kStartReflexive:
      return "start_reflexive";
    case A::kStartEdge:
      return "start_edge";
    case A::kEnterTransit:
      return "enter_transit";
    case A::kEnterDepthLimit:
      return "enter_depth_limit";
  }
  return "?";
}

}  // namespace auvsil::cas
