// The pure transition function of table 10.5 (mode_logic.hpp): every row, the priority
// between rows, the modes without rows, and an exhaustive check against the branch logic
// CollisionAvoidance::step had before the table (kept here as the reference).
#include <gtest/gtest.h>

#include <array>
#include <set>
#include <string>
#include <tuple>

#include "auvsil/cas/mode_logic.hpp"

namespace auvsil::cas {
namespace {

using A = ModeAction;
using R = TransitionReason;

constexpr std::array kModes = {Mode::kDisabled,   Mode::kTransit,    Mode::kReflexive,
                               Mode::kDepthLimit, Mode::kEdgeFollow, Mode::kSafeHold};
constexpr std::array kTriggers = {Trigger::kNone, Trigger::kPitchRate, Trigger::kPitchLimit,
                                  Trigger::kCriticalBreach};

std::string show(const ModeDecision& d) {
  return std::string(mode_action_name(d.action)) + "/" + std::to_string(static_cast<int>(d.reason));
}

#define EXPECT_DECISION(from, c, act, why)                                  \
  EXPECT_EQ(show(decide_transition(from, c)), show(ModeDecision{act, why})) \
      << "from " << mode_name(from)

// The mode switch of CollisionAvoidance::step before it was split (commit 5ca3677).
ModeDecision reference(Mode mode, const ModeConditions& c) {
  const bool trig = c.trigger != Trigger::kNone;
  const bool breach = c.trigger == Trigger::kCriticalBreach;
  switch (mode) {
    case Mode::kTransit:
    case Mode::kDepthLimit:
      if (trig && (c.room_to_climb || c.heading_along_leg || breach)) {
        return c.room_to_climb ? ModeDecision{A::kStartReflexive, R::kReflexive}
                               : ModeDecision{A::kStartEdge, R::kEdgeNoRoom};
      }
      if (mode == Mode::kTransit) {
        return c.at_limit_climbing ? ModeDecision{A::kEnterDepthLimit, R::kAtDepthLimit}
                                   : ModeDecision{};
      }
      if (c.obstacle_dwell_elapsed && c.heading_along_leg)
        return {A::kStartEdge, R::kEdgeObstacleAtLimit};
      if (c.depth_exit_dwell_elapsed) return {A::kEnterTransit, R::kLeftDepthLimit};
      return {};
    case Mode::kReflexive: {
      const bool along_leg = c.reflexive_rejoin && c.heading_along_leg;
      if (trig && c.may_retrigger) {
        if (c.room_to_climb) return {A::kStartReflexive, R::kReflexiveRetriggered};
        if (along_leg || breach) return {A::kStartEdge, R::kEdgeNoRoom};
        return {};
      }
      if (c.obstacle_dwell_elapsed) return {A::kStartEdge, R::kEdgeAfterReflexive};
      return {};
    }
    case Mode::kEdgeFollow:
      if (breach && c.room_to_climb) return {A::kStartReflexive, R::kReflexiveFromEdge};
      return {};
    case Mode::kSafeHold:
    case Mode::kDisabled:
      return {};
  }
  return {};
}

// Every combination of the conditions (4 triggers x 2^7 booleans).
template <class F>
void for_all_conditions(F&& f) {
  for (Trigger trig : kTriggers) {
    for (unsigned bits = 0; bits < (1u << 7); ++bits) {
      ModeConditions c;
      c.trigger = trig;
      c.room_to_climb = bits & 1u;
      c.heading_along_leg = bits & 2u;
      c.at_limit_climbing = bits & 4u;
      c.obstacle_dwell_elapsed = bits & 8u;
      c.depth_exit_dwell_elapsed = bits & 16u;
      c.reflexive_rejoin = bits & 32u;
      c.may_retrigger = bits & 64u;
      f(c);
    }
  }
}

ModeConditions with_trigger(Trigger t, bool room) {
  ModeConditions c;
  c.trigger = t;
  c.room_to_climb = room;
  return c;
}

TEST(ModeLogic, MatchesThePreviousBranchLogicExhaustively) {
  for (Mode m : kModes) {
    for_all_conditions([&](const ModeConditions& c) {
      ASSERT_EQ(show(decide_transition(m, c)), show(reference(m, c)))
          << mode_name(m) << " trigger " << static_cast<int>(c.trigger) << " room "
          << c.room_to_climb << " along " << c.heading_along_leg << " at_limit "
          << c.at_limit_climbing << " obstacle " << c.obstacle_dwell_elapsed << " exit "
          << c.depth_exit_dwell_elapsed << " rejoin " << c.reflexive_rejoin << " retrigger "
          << c.may_retrigger;
    });
  }
}

TEST(ModeLogic, EveryRowIsReached) {
  std::set<std::tuple<Mode, A, R>> seen;
  for (Mode m : kModes) {
    for_all_conditions([&](const ModeConditions& c) {
      const ModeDecision d = decide_transition(m, c);
      if (d.action != A::kNone) seen.insert({m, d.action, d.reason});
    });
  }
  const std::set<std::tuple<Mode, A, R>> rows = {
      {Mode::kTransit, A::kStartReflexive, R::kReflexive},
      {Mode::kTransit, A::kStartEdge, R::kEdgeNoRoom},
      {Mode::kTransit, A::kEnterDepthLimit, R::kAtDepthLimit},
      {Mode::kDepthLimit, A::kStartReflexive, R::kReflexive},
      {Mode::kDepthLimit, A::kStartEdge, R::kEdgeNoRoom},
      {Mode::kDepthLimit, A::kStartEdge, R::kEdgeObstacleAtLimit},
      {Mode::kDepthLimit, A::kEnterTransit, R::kLeftDepthLimit},
      {Mode::kReflexive, A::kStartReflexive, R::kReflexiveRetriggered},
      {Mode::kReflexive, A::kStartEdge, R::kEdgeNoRoom},
      {Mode::kReflexive, A::kStartEdge, R::kEdgeAfterReflexive},
      {Mode::kEdgeFollow, A::kStartReflexive, R::kReflexiveFromEdge},
  };
  EXPECT_EQ(seen, rows);
}

TEST(ModeLogic, NothingFiresWhenNoConditionHolds) {
  for (Mode m : kModes) EXPECT_DECISION(m, ModeConditions{}, A::kNone, R::kNone);
}

TEST(ModeLogic, SafeHoldAndDisabledNeverTransitionHere) {
  for (Mode m : {Mode::kSafeHold, Mode::kDisabled}) {
    for_all_conditions([&](const ModeConditions& c) {
      ASSERT_EQ(decide_transition(m, c).action, A::kNone) << mode_name(m);
    });
  }
}

// ---- transit and depth_limit ---------------------------------------------------------------

TEST(ModeLogic, TriggerWithRoomStartsReflexiveFromTransitAndDepthLimit) {
  for (Mode m : {Mode::kTransit, Mode::kDepthLimit}) {
    for (Trigger t : {Trigger::kPitchRate, Trigger::kPitchLimit, Trigger::kCriticalBreach}) {
      ModeConditions c = with_trigger(t, true);
      EXPECT_DECISION(m, c, A::kStartReflexive, R::kReflexive);
      c.heading_along_leg = true;  // heading does not matter with room
      EXPECT_DECISION(m, c, A::kStartReflexive, R::kReflexive);
    }
  }
}

TEST(ModeLogic, TriggerWithoutRoomStartsEdgeOnlyAlongTheLegOrOnABreach) {
  for (Mode m : {Mode::kTransit, Mode::kDepthLimit}) {
    ModeConditions c = with_trigger(Trigger::kPitchLimit, false);
    EXPECT_DECISION(m, c, A::kNone, R::kNone);  // across the leg: not yet
    c.heading_along_leg = true;
    EXPECT_DECISION(m, c, A::kStartEdge, R::kEdgeNoRoom);
    // A critical breach without room starts edge following even across the leg.
    c = with_trigger(Trigger::kCriticalBreach, false);
    EXPECT_DECISION(m, c, A::kStartEdge, R::kEdgeNoRoom);
  }
}

TEST(ModeLogic, TransitEntersDepthLimitAtTheLimitClimbing) {
  ModeConditions c;
  c.at_limit_climbing = true;
  EXPECT_DECISION(Mode::kTransit, c, A::kEnterDepthLimit, R::kAtDepthLimit);
  // Already there: not a transition of depth_limit.
  EXPECT_DECISION(Mode::kDepthLimit, c, A::kNone, R::kNone);
  // A trigger that can act comes first; one that cannot (no room, across) falls through.
  c.trigger = Trigger::kPitchRate;
  c.room_to_climb = true;
  EXPECT_DECISION(Mode::kTransit, c, A::kStartReflexive, R::kReflexive);
  c.room_to_climb = false;
  EXPECT_DECISION(Mode::kTransit, c, A::kEnterDepthLimit, R::kAtDepthLimit);
}

TEST(ModeLogic, DepthLimitObstacleDwellStartsEdgeAlongTheLeg) {
  ModeConditions c;
  c.obstacle_dwell_elapsed = true;
  EXPECT_DECISION(Mode::kDepthLimit, c, A::kNone, R::kNone);  // across the leg
  c.heading_along_leg = true;
  EXPECT_DECISION(Mode::kDepthLimit, c, A::kStartEdge, R::kEdgeObstacleAtLimit);
  // Before leaving the depth limit.
  c.depth_exit_dwell_elapsed = true;
  EXPECT_DECISION(Mode::kDepthLimit, c, A::kStartEdge, R::kEdgeObstacleAtLimit);
  // Transit does not look at the dwell timers.
  EXPECT_DECISION(Mode::kTransit, c, A::kNone, R::kNone);
  // A trigger with room comes first.
  c.trigger = Trigger::kPitchRate;
  c.room_to_climb = true;
  EXPECT_DECISION(Mode::kDepthLimit, c, A::kStartReflexive, R::kReflexive);
}

TEST(ModeLogic, DepthLimitLeftAfterTheExitDwell) {
  ModeConditions c;
  c.depth_exit_dwell_elapsed = true;
  EXPECT_DECISION(Mode::kDepthLimit, c, A::kEnterTransit, R::kLeftDepthLimit);
  c.obstacle_dwell_elapsed = true;  // across the leg: the obstacle row does not hold
  EXPECT_DECISION(Mode::kDepthLimit, c, A::kEnterTransit, R::kLeftDepthLimit);
  c.trigger = Trigger::kCriticalBreach;  // a breach without room first
  EXPECT_DECISION(Mode::kDepthLimit, c, A::kStartEdge, R::kEdgeNoRoom);
}

// ---- reflexive -------------------------------------------------------------------------------

TEST(ModeLogic, ReflexiveRetriggersOnlyAfterTheHoldOff) {
  ModeConditions c = with_trigger(Trigger::kPitchRate, true);
  EXPECT_DECISION(Mode::kReflexive, c, A::kNone, R::kNone);  // phases 1-2 or in the hold-off
  c.may_retrigger = true;
  EXPECT_DECISION(Mode::kReflexive, c, A::kStartReflexive, R::kReflexiveRetriggered);
}

TEST(ModeLogic, ReflexiveWithoutRoomGoesRoundInTheRejoinAlongTheLegOrOnABreach) {
  ModeConditions c = with_trigger(Trigger::kPitchLimit, false);
  c.may_retrigger = true;
  EXPECT_DECISION(Mode::kReflexive, c, A::kNone, R::kNone);
  c.heading_along_leg = true;  // along the leg, but still turning back (phase 3)
  EXPECT_DECISION(Mode::kReflexive, c, A::kNone, R::kNone);
  c.reflexive_rejoin = true;
  EXPECT_DECISION(Mode::kReflexive, c, A::kStartEdge, R::kEdgeNoRoom);
  c = with_trigger(Trigger::kCriticalBreach, false);
  c.may_retrigger = true;
  EXPECT_DECISION(Mode::kReflexive, c, A::kStartEdge, R::kEdgeNoRoom);
  c.may_retrigger = false;
  EXPECT_DECISION(Mode::kReflexive, c, A::kNone, R::kNone);
}

TEST(ModeLogic, ReflexiveObstacleDwellStartsEdge) {
  ModeConditions c;
  c.obstacle_dwell_elapsed = true;
  EXPECT_DECISION(Mode::kReflexive, c, A::kStartEdge, R::kEdgeAfterReflexive);
  // A trigger the manoeuvre may not take does not hide the dwell.
  c.trigger = Trigger::kPitchRate;
  EXPECT_DECISION(Mode::kReflexive, c, A::kStartEdge, R::kEdgeAfterReflexive);
  // One it may take but cannot act on (no room, turning, no breach) keeps the manoeuvre
  // going: the dwell row is not looked at.
  c.may_retrigger = true;
  EXPECT_DECISION(Mode::kReflexive, c, A::kNone, R::kNone);
  c.room_to_climb = true;
  EXPECT_DECISION(Mode::kReflexive, c, A::kStartReflexive, R::kReflexiveRetriggered);
}

TEST(ModeLogic, ReflexiveIgnoresTheTransitAndDepthLimitRows) {
  ModeConditions c;
  c.at_limit_climbing = true;
  c.depth_exit_dwell_elapsed = true;
  c.heading_along_leg = true;
  EXPECT_DECISION(Mode::kReflexive, c, A::kNone, R::kNone);
}

// ---- edge_follow ------------------------------------------------------------------------------

TEST(ModeLogic, EdgeFollowGoesReflexiveOnlyOnABreachWithRoom) {
  EXPECT_DECISION(Mode::kEdgeFollow, with_trigger(Trigger::kCriticalBreach, true),
                  A::kStartReflexive, R::kReflexiveFromEdge);
  EXPECT_DECISION(Mode::kEdgeFollow, with_trigger(Trigger::kCriticalBreach, false), A::kNone,
                  R::kNone);
  for (Trigger t : {Trigger::kPitchRate, Trigger::kPitchLimit}) {
    ModeConditions c = with_trigger(t, true);
    c.heading_along_leg = c.may_retrigger = c.at_limit_climbing = true;
    c.obstacle_dwell_elapsed = c.depth_exit_dwell_elapsed = true;
    EXPECT_DECISION(Mode::kEdgeFollow, c, A::kNone, R::kNone);
  }
}

// ---- reason texts (CAS_STATUS.reason: logs, metrics, the golden log) --------------------------

TEST(ModeLogic, ReasonTexts) {
  const Trigger b = Trigger::kCriticalBreach;
  EXPECT_EQ(transition_reason_text(R::kReflexive, b, 7.25, 15.0),
            "reflexive: critical distance breached (10.2.3), 7.25 m");
  EXPECT_EQ(transition_reason_text(R::kReflexiveRetriggered, Trigger::kPitchRate, 12.3456, 15.0),
            "reflexive re-triggered: pitch rate constraint (10.2.1), 12.3 m");
  EXPECT_EQ(transition_reason_text(R::kReflexiveFromEdge, b, 9.0, 15.0),
            "reflexive from edge follow: critical distance breached (10.2.3), 9 m");
  EXPECT_EQ(transition_reason_text(R::kEdgeNoRoom, Trigger::kPitchLimit, 14.96, 15.0),
            "edge follow (no room to climb): pitch constraint (10.2.2), 15 m");
  EXPECT_EQ(transition_reason_text(R::kEdgeObstacleAtLimit, Trigger::kNone, 0.0, 45.25),
            "edge follow: obstacle ahead at the depth limit 45.2 m");
  EXPECT_EQ(transition_reason_text(R::kEdgeAfterReflexive, Trigger::kNone, 0.0, 15.0),
            "edge follow: obstacle ahead at the depth limit after reflexive");
  EXPECT_EQ(transition_reason_text(R::kAtDepthLimit, Trigger::kNone, 0.0, 15.0),
            "at the depth limit 15 m");
  EXPECT_EQ(transition_reason_text(R::kLeftDepthLimit, Trigger::kNone, 0.0, 15.0),
            "left the depth limit");
  EXPECT_EQ(transition_reason_text(R::kNone, b, 1.0, 1.0), "");
}

}  // namespace
}  // namespace auvsil::cas
