// Mode logic of table 10.5 through CollisionAvoidance::step, without a bus.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "auvsil/cas/cas.hpp"
#include "synthetic.hpp"

namespace auvsil::cas {
namespace {

using test::kDeg;

GuidanceInput leg() {
  return test::north_leg();
}
using test::live;
using test::us;

// Steps the CAS at 10 Hz for duration_s with a frame maker; returns the last output.
template <class F>
CasOutput run(CollisionAvoidance& cas, double t0, double duration_s, const VehicleState& s,
              const GuidanceInput& g, F&& frame_at, int* transitions = nullptr) {
  CasOutput out;
  Mode prev = cas.mode();
  for (double t = t0; t < t0 + duration_s - 1e-9; t += 0.1) {
    out = cas.step(us(t), live(s, t), live(g, t), frame_at(t));
    if (transitions && out.status.mode != prev) ++*transitions;
    prev = out.status.mode;
    EXPECT_TRUE(std::isfinite(out.ref.yaw_ref_rad) && std::isfinite(out.ref.pitch_ref_rad) &&
                std::isfinite(out.ref.depth_ref_m) && std::isfinite(out.ref.min_depth_m));
  }
  return out;
}

auto open_water = [](double t) -> std::optional<SonarFrame> {
  return test::open_water_frame(us(t) - 50'000);
};

TEST(CasModes, DisabledPassesGuidanceThrough) {
  CasParams p;
  p.enabled = false;
  CollisionAvoidance cas(p);
  GuidanceInput g = leg();
  g.pitch_ref_rad = 0.1;
  SonarFrame f = test::open_water_frame(0);
  f.vertical_altimeter = {3.0, 1};  // would be a breach
  const CasOutput o = cas.step(us(0.1), live(test::level_state(40), 0.1), live(g, 0.1), f);
  EXPECT_EQ(o.status.mode, Mode::kDisabled);
  EXPECT_EQ(o.ref.vertical, Vertical::kAltitude);
  EXPECT_DOUBLE_EQ(o.ref.yaw_ref_rad, 0.02);
  EXPECT_DOUBLE_EQ(o.ref.min_depth_m, 0.0);
  EXPECT_EQ(o.ref.priority, Priority::kRoll);
}

TEST(CasModes, TransitInOpenWater) {
  CollisionAvoidance cas(CasParams{});
  const CasOutput o = run(cas, 0.0, 5.0, test::level_state(40), leg(), open_water);
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  EXPECT_EQ(o.ref.vertical, Vertical::kAltitude);
  EXPECT_NEAR(o.ref.yaw_ref_rad, 0.02, 1e-12);
  EXPECT_DOUBLE_EQ(o.ref.min_depth_m, 15.0);  // surface + 15 m
  EXPECT_EQ(o.ref.priority, Priority::kRoll);
  EXPECT_TRUE(o.status.sonar_valid);
  EXPECT_DOUBLE_EQ(o.status.closest_range_m, 50.0);
}

TEST(CasModes, BreachStartsReflexiveWithPitchYawPriority) {
  CollisionAvoidance cas(CasParams{});
  run(cas, 0.0, 1.0, test::level_state(60), leg(), open_water);
  SonarFrame f = test::open_water_frame(us(1.0) - 50'000);
  f.sss_starboard = {8.0, 1};
  f.sss_port = {40.0, 1};
  const CasOutput o = cas.step(us(1.0), live(test::level_state(60), 1.0), live(leg(), 1.0), f);
  EXPECT_EQ(o.status.mode, Mode::kReflexive);
  EXPECT_EQ(o.status.trigger, Trigger::kCriticalBreach);
  EXPECT_EQ(o.status.side, Side::kPort);  // the larger side-scan range
  EXPECT_EQ(o.status.reflexive_phase, 1);
  EXPECT_EQ(o.status.reflexive_count, 1);
  EXPECT_EQ(o.ref.priority, Priority::kPitchYaw);
  EXPECT_EQ(o.ref.vertical, Vertical::kPitch);
  EXPECT_GT(o.ref.pitch_ref_rad, 0.3);  // climbing
  EXPECT_NE(o.status.reason.find("critical"), std::string::npos);
  // Re-triggering is not possible while turning away (phases 1-2).
  const CasOutput o2 = cas.step(us(1.1), live(test::level_state(60), 1.1), live(leg(), 1.1), f);
  EXPECT_EQ(o2.status.reflexive_count, 1);
}

TEST(CasModes, DepthLimitThenEdgeFollowerWithDwell) {
  CollisionAvoidance cas(CasParams{});
  VehicleState s = test::level_state(16.0);  // within 2 m of the 15 m limit
  GuidanceInput g = leg();
  g.pitch_ref_rad = 0.1;  // the bottom follower asks to climb
  CasOutput o = run(cas, 0.0, 1.0, s, g, open_water);
  EXPECT_EQ(o.status.mode, Mode::kDepthLimit);
  EXPECT_EQ(o.ref.vertical, Vertical::kDepth);
  EXPECT_DOUBLE_EQ(o.ref.depth_ref_m, 15.0);
  EXPECT_NEAR(o.ref.yaw_ref_rad, 0.02, 1e-12);  // LOS heading kept
  // An islet ahead (a lower FLS beam sees bottom shallower than depth + 20 m at 40 m).
  auto islet = [](double t) -> std::optional<SonarFrame> {
    SonarFrame f = test::open_water_frame(us(t) - 50'000);
    f.fls[8] = {40.0, 1};
    f.sss_port = {45.0, 1};
    f.sss_starboard = {48.0, 1};
    return f;
  };
  o = run(cas, 1.0, 0.5, s, g, islet);
  EXPECT_EQ(o.status.mode, Mode::kDepthLimit);  // dwell not yet over
  o = run(cas, 1.5, 1.0, s, g, islet);
  EXPECT_EQ(o.status.mode, Mode::kEdgeFollow);
  EXPECT_EQ(o.status.side, Side::kStarboard);
  EXPECT_EQ(o.status.edge_follow_count, 1);
  EXPECT_EQ(o.ref.vertical, Vertical::kDepth);
  EXPECT_DOUBLE_EQ(o.ref.depth_ref_m, 15.0);
  EXPECT_GT(o.ref.yaw_ref_rad, 0.1);  // turning to starboard, away from the islet ahead
}

TEST(CasModes, TriggerWithoutRoomToClimbGoesToEdgeFollower) {
  CollisionAvoidance cas(CasParams{});
  const VehicleState s = test::level_state(16.0);
  run(cas, 0.0, 1.0, s, leg(), open_water);
  SonarFrame f = test::open_water_frame(us(1.0) - 50'000);
  f.fls[22] = {8.0, 1};  // breach ahead, 1 m of room above
  const CasOutput o = cas.step(us(1.0), live(s, 1.0), live(leg(), 1.0), f);
  EXPECT_EQ(o.status.mode, Mode::kEdgeFollow);
  EXPECT_EQ(o.status.reflexive_count, 0);
}

TEST(CasModes, DepthLimitNeverChatters) {
  CollisionAvoidance cas(CasParams{});
  const VehicleState s = test::level_state(16.0);
  GuidanceInput g = leg();
  int transitions = 0;
  CasOutput o;
  for (int i = 0; i < 600; ++i) {  // 60 s of a bottom follower flipping climb/dive every step
    g.pitch_ref_rad = (i % 2 == 0) ? 0.08 : -0.08;
    const double t = 0.1 * i;
    const Mode before = cas.mode();
    o = cas.step(us(t), live(s, t), live(g, t), open_water(t));
    if (o.status.mode != before) ++transitions;
  }
  EXPECT_LE(transitions, 1);  // entered the depth limit once, never left
  // Sustained dive request: leaves after the dwell time, not before.
  g.pitch_ref_rad = -0.08;
  o = run(cas, 60.0, 2.5, s, g, open_water);
  EXPECT_EQ(o.status.mode, Mode::kDepthLimit);
  o = run(cas, 62.5, 1.0, s, g, open_water);
  EXPECT_EQ(o.status.mode, Mode::kTransit);
}

TEST(CasModes, TransitClampsSteepBottomFollowerDives) {
  CollisionAvoidance cas(CasParams{});
  const VehicleState s = test::level_state(60);
  GuidanceInput g = leg();
  g.pitch_ref_rad = -0.8;  // full dive towards the altitude (no altimeter return)
  CasOutput o = run(cas, 0.0, 0.5, s, g, open_water);
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  EXPECT_EQ(o.ref.vertical, Vertical::kPitch);
  EXPECT_NEAR(o.ref.pitch_ref_rad, -20 * kDeg, 1e-9);
  g.pitch_ref_rad = -19.5 * kDeg;  // inside the hysteresis: still clamped (passes through)
  o = run(cas, 0.5, 0.2, s, g, open_water);
  EXPECT_EQ(o.ref.vertical, Vertical::kPitch);
  EXPECT_NEAR(o.ref.pitch_ref_rad, -19.5 * kDeg, 1e-9);
  g.pitch_ref_rad = 0.2;  // climbing: back to the bottom follower with its min-depth guard
  o = run(cas, 0.7, 0.2, s, g, open_water);
  EXPECT_EQ(o.ref.vertical, Vertical::kAltitude);
  EXPECT_DOUBLE_EQ(o.ref.min_depth_m, 15.0);
}

TEST(CasModes, EdgeFollowerStartsOnlyHeadingAlongTheLeg) {
  auto islet = [](double t) -> std::optional<SonarFrame> {
    SonarFrame f = test::open_water_frame(us(t) - 50'000);
    f.fls[8] = {40.0, 1};
    return f;
  };
  GuidanceInput g = leg();
  g.pitch_ref_rad = 0.1;
  // Heading 120 deg off the (northward) leg at the depth limit with an obstacle ahead.
  CollisionAvoidance cas(CasParams{});
  const VehicleState off = test::level_state(16.0, 120 * kDeg);
  CasOutput o = run(cas, 0.0, 4.0, off, g, islet);
  EXPECT_EQ(o.status.mode, Mode::kDepthLimit);
  EXPECT_EQ(o.status.edge_follow_count, 0);
  // A breach starts it regardless.
  SonarFrame f = test::open_water_frame(us(4.0) - 50'000);
  f.fls[22] = {8.0, 1};
  o = cas.step(us(4.0), live(off, 4.0), live(g, 4.0), f);
  EXPECT_EQ(o.status.mode, Mode::kEdgeFollow);
}

TEST(CasModes, IceSetsTheDepthLimit) {
  CollisionAvoidance cas(CasParams{});
  const VehicleState s = test::level_state(44);
  test::SyntheticSonar sonar;
  const test::Solid ice = [](double, double, double z) { return z <= 30.0 || z >= 200.0; };
  const SonarFrame base = sonar.frame(ice, s, 0);
  auto frames = [&](double t) -> std::optional<SonarFrame> {
    SonarFrame f = base;
    f.utime_us = us(t) - 50'000;
    return f;
  };
  const CasOutput o = run(cas, 0.0, 1.0, s, leg(), frames);
  EXPECT_TRUE(o.status.ice_detected);
  EXPECT_NEAR(o.status.ice_depth_m, 30.0, 0.05);
  EXPECT_NEAR(o.ref.min_depth_m, 45.0, 0.05);
  EXPECT_NEAR(o.status.min_depth_m, 45.0, 0.05);
}

TEST(CasModes, IceAheadIsNotAnObstacleToGoRound) {
  CollisionAvoidance cas(CasParams{});
  const VehicleState s = test::level_state(46.0);
  GuidanceInput g = leg();
  g.pitch_ref_rad = 0.1;  // the bottom follower asks to climb into the 45 m limit
  test::SyntheticSonar sonar;
  SonarFrame base =
      sonar.frame([](double, double, double z) { return z <= 30.0 || z >= 200.0; }, s, 0);
  base.fls[42] = {0.0, -1};  // a dropout inside the ice echoes breaks the top-down chain
  auto frames = [&](double t) -> std::optional<SonarFrame> {
    SonarFrame f = base;
    f.utime_us = us(t) - 50'000;
    return f;
  };
  CasOutput o = run(cas, 0.0, 4.0, s, g, frames);
  ASSERT_TRUE(o.status.ice_detected);
  EXPECT_EQ(o.status.mode, Mode::kDepthLimit);  // the unmarked ice echoes below the dropout
  EXPECT_EQ(o.status.edge_follow_count, 0);     // are not taken for an obstacle
  // A real obstacle ahead (a bottom echo below the ice) does start the edge follower.
  base.fls[10] = {35.0, 1};
  o = run(cas, 4.0, 2.0, s, g, frames);
  EXPECT_EQ(o.status.mode, Mode::kEdgeFollow);
}

TEST(CasModes, SafeHoldOnStaleOrInvalidSonarClimbsOnlyInOpenWater) {
  CasParams p;
  CollisionAvoidance cas(p);
  const VehicleState s = test::level_state(60, 0.5);
  GuidanceInput g = leg();
  run(cas, 0.0, 2.0, s, g, open_water);
  // The sonar stops: the last frame ages.
  const SonarFrame last = test::open_water_frame(us(1.85));
  auto stale = [&](double) -> std::optional<SonarFrame> { return last; };
  CasOutput o = run(cas, 2.0, 0.4, s, g, stale);
  EXPECT_EQ(o.status.mode, Mode::kTransit);  // inside the grace time
  o = run(cas, 2.4, 1.0, s, g, stale);
  EXPECT_EQ(o.status.mode, Mode::kSafeHold);
  EXPECT_FALSE(o.status.sonar_valid);
  EXPECT_EQ(o.ref.vertical, Vertical::kDepth);
  EXPECT_DOUBLE_EQ(o.ref.depth_ref_m, 15.0);    // open water: up to the depth limit
  EXPECT_NEAR(o.ref.yaw_ref_rad, 0.02, 1e-12);  // the heading it had
  EXPECT_NE(o.status.reason.find("stale"), std::string::npos);
  // Good frames again: back to transit after the recovery dwell.
  o = run(cas, 3.4, 0.5, s, g, open_water);
  EXPECT_EQ(o.status.mode, Mode::kSafeHold);
  o = run(cas, 3.9, 1.0, s, g, open_water);
  EXPECT_EQ(o.status.mode, Mode::kTransit);

  // Under ice: NaN FLS ranges (a faulty sonar) -> hold the depth, never climb.
  CollisionAvoidance under(p);
  test::SyntheticSonar sonar;
  const VehicleState si = test::level_state(48);
  const SonarFrame ice =
      sonar.frame([](double, double, double z) { return z <= 32.0 || z >= 200.0; }, si, 0);
  run(under, 0.0, 1.0, si, g, [&](double t) -> std::optional<SonarFrame> {
    SonarFrame f = ice;
    f.utime_us = us(t) - 50'000;
    return f;
  });
  ASSERT_TRUE(under.ice().detected());
  auto broken = [&](double t) -> std::optional<SonarFrame> {
    SonarFrame f = ice;
    f.utime_us = us(t) - 50'000;
    for (auto& b : f.fls) b.range_m = std::numeric_limits<double>::quiet_NaN();
    return f;
  };
  o = run(under, 1.0, 1.0, si, g, broken);
  EXPECT_EQ(o.status.mode, Mode::kSafeHold);
  EXPECT_NE(o.status.reason.find("invalid"), std::string::npos);
  EXPECT_DOUBLE_EQ(o.ref.depth_ref_m, 48.0);  // holds its depth (deeper than the 47 m limit)
}

TEST(CasModes, InvalidStateOrGuidanceNeverReachesTheOutputs) {
  CollisionAvoidance cas(CasParams{});
  VehicleState bad = test::level_state(40);
  bad.depth_m = std::numeric_limits<double>::quiet_NaN();
  GuidanceInput gbad = leg();
  gbad.yaw_ref_rad = std::numeric_limits<double>::infinity();
  CasOutput o = cas.step(us(0.0), live(bad, 0.0), live(gbad, 0.0), open_water(0.0));
  EXPECT_EQ(o.status.mode, Mode::kSafeHold);
  EXPECT_TRUE(std::isfinite(o.ref.yaw_ref_rad) && std::isfinite(o.ref.pitch_ref_rad));
  // Then good, then bad again: the last good input is used.
  o = cas.step(us(0.1), live(test::level_state(40), 0.1), live(leg(), 0.1), open_water(0.1));
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  o = cas.step(us(0.2), live(bad, 0.2), live(gbad, 0.2), open_water(0.2));
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  EXPECT_NEAR(o.ref.yaw_ref_rad, 0.02, 1e-12);
}

}  // namespace
}  // namespace auvsil::cas

namespace auvsil::cas {
namespace {

// The input watchdogs and their fail-safe reactions (health.hpp, docs/faults.md).
TEST(CasFailSafe, StaleNavigationHoldsLevelSlowThenAbortsAndRecovers) {
  CasParams p;
  p.nav_lost_abort_s = 5.0;
  CollisionAvoidance cas(p);
  CasOutput o = run(cas, 0.0, 3.0, test::level_state(40), leg(), open_water);
  ASSERT_EQ(o.status.mode, Mode::kTransit);
  // STATE_EST stops at 3 s (the last stamp 2.98 s): lost once older than 0.5 s.
  const VehicleState last = live(test::level_state(40), 3.0);
  for (double t = 3.0; t < 3.45; t += 0.1) o = cas.step(us(t), last, live(leg(), t), open_water(t));
  EXPECT_EQ(o.status.mode, Mode::kTransit);  // 0.47 s old: still good
  for (double t = 3.5; t < 8.45; t += 0.1) {
    o = cas.step(us(t), last, live(leg(), t), open_water(t));
    EXPECT_EQ(o.status.mode, Mode::kSafeHold) << t;
    EXPECT_EQ(o.ref.vertical, Vertical::kPitch);
    EXPECT_DOUBLE_EQ(o.ref.pitch_ref_rad, 0.0);
    EXPECT_DOUBLE_EQ(o.ref.speed_ref_mps, 1.0);
    EXPECT_EQ(o.status.input_faults, "state_lost");
    EXPECT_FALSE(o.ref.abort_mission) << t;  // 5 s from 3.5 s
  }
  EXPECT_EQ(o.status.reaction, "nav_lost_hold");
  o = cas.step(us(8.5), last, live(leg(), 8.5), open_water(8.5));
  EXPECT_TRUE(o.ref.abort_mission);
  EXPECT_EQ(o.status.reaction, "mission_abort");
  // Navigation back: transit again after the recovery dwell (1 s).
  o = run(cas, 8.6, 0.5, test::level_state(40), leg(), open_water);
  EXPECT_EQ(o.status.mode, Mode::kSafeHold);
  o = run(cas, 9.1, 1.0, test::level_state(40), leg(), open_water);
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  EXPECT_EQ(o.status.reaction, "");
  EXPECT_FALSE(o.ref.abort_mission);
}

TEST(CasFailSafe, FrozenEstimateIsNavigationLost) {
  CollisionAvoidance cas(CasParams{});
  CasOutput o = run(cas, 0.0, 2.0, test::level_state(40), leg(), open_water);
  ASSERT_EQ(o.status.mode, Mode::kTransit);
  // New stamps, same position, while the estimate says 2.05 m/s.
  VehicleState frozen = test::level_state(40);
  for (double t = 2.0; t < 3.95; t += 0.1) {
    frozen.utime_us = us(t) - 20'000;
    o = cas.step(us(t), frozen, live(leg(), t), open_water(t));
    EXPECT_EQ(o.status.mode, Mode::kTransit) << t;  // under nav_frozen_s (2 s)
  }
  for (double t = 4.0; t < 4.25; t += 0.1) {
    frozen.utime_us = us(t) - 20'000;
    o = cas.step(us(t), frozen, live(leg(), t), open_water(t));
  }
  EXPECT_EQ(o.status.mode, Mode::kSafeHold);
  EXPECT_EQ(o.status.input_faults, "nav_frozen");
  EXPECT_NE(o.status.reason.find("navigation frozen"), std::string::npos);
  // A vehicle at rest that does not move is not frozen.
  CollisionAvoidance still(CasParams{});
  VehicleState rest = test::level_state(40);
  rest.u_mps = 0.0;
  for (double t = 0.0; t < 6.0; t += 0.1) {
    rest.utime_us = us(t) - 20'000;
    o = still.step(us(t), rest, live(leg(), t), open_water(t));
  }
  EXPECT_EQ(o.status.input_faults, "");
}

TEST(CasFailSafe, StaleGuidanceHoldsHeadingAndDepth) {
  CollisionAvoidance cas(CasParams{});
  CasOutput o = run(cas, 0.0, 2.0, test::level_state(40), leg(), open_water);
  const GuidanceInput last = live(leg(), 2.0);
  for (double t = 2.0; t < 3.05; t += 0.1)
    o = cas.step(us(t), live(test::level_state(40), t), last, open_water(t));
  EXPECT_EQ(o.status.mode, Mode::kSafeHold);
  EXPECT_EQ(o.status.reaction, "guidance_lost_hold");
  EXPECT_EQ(o.ref.vertical, Vertical::kDepth);
  EXPECT_DOUBLE_EQ(o.ref.depth_ref_m, 40.0);
  EXPECT_NEAR(o.ref.yaw_ref_rad, 0.02, 1e-9);
  EXPECT_DOUBLE_EQ(o.ref.speed_ref_mps, 1.0);
}

TEST(CasFailSafe, LostAltimetersHoldDepthWithTheFlsStillWatching) {
  CollisionAvoidance cas(CasParams{});
  auto no_altimeters = [](double t) -> std::optional<SonarFrame> {
    SonarFrame f = test::open_water_frame(us(t) - 50'000);
    f.vertical_altimeter = {50.0, static_cast<int8_t>(Status::kInvalid)};
    f.forward_altimeter = {50.0, static_cast<int8_t>(Status::kInvalid)};
    return f;
  };
  CasOutput o = run(cas, 0.0, 1.9, test::level_state(40), leg(), no_altimeters);
  EXPECT_EQ(o.ref.vertical, Vertical::kAltitude);  // under altimeter_loss_s
  o = run(cas, 1.9, 0.5, test::level_state(40), leg(), no_altimeters);
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  EXPECT_EQ(o.status.input_faults, "altimeters_lost");
  EXPECT_EQ(o.status.reaction, "altimeters_lost_depth_hold");
  EXPECT_EQ(o.ref.vertical, Vertical::kDepth);
  EXPECT_DOUBLE_EQ(o.ref.depth_ref_m, 40.0);
  // The FLS triggers still act: a breach ahead starts the reflexive manoeuvre.
  auto wall = [&](double t) {
    auto f = no_altimeters(t);
    for (int i = 18; i < 27; ++i) f->fls[i] = {8.0, static_cast<int8_t>(Status::kValid)};
    return f;
  };
  o = run(cas, 2.4, 0.3, test::level_state(40), leg(), wall);
  EXPECT_EQ(o.status.mode, Mode::kReflexive);
  // Altimeters back: the bottom follower again.
  CollisionAvoidance back(CasParams{});
  o = run(back, 0.0, 2.5, test::level_state(40), leg(), no_altimeters);
  o = run(back, 2.5, 0.2, test::level_state(40), leg(), open_water);
  EXPECT_EQ(o.ref.vertical, Vertical::kAltitude);
  EXPECT_EQ(o.status.reaction, "");
}

TEST(CasFailSafe, LostSonarSlowsDownAndBadMessagesAreCounted) {
  CollisionAvoidance cas(CasParams{});
  CasOutput o = run(cas, 0.0, 1.0, test::level_state(40), leg(), open_water);
  auto none = [](double) -> std::optional<SonarFrame> { return std::nullopt; };
  o = run(cas, 1.0, 1.0, test::level_state(40), leg(), none);
  EXPECT_EQ(o.status.reaction, "sonar_lost_hold");
  EXPECT_EQ(o.status.input_faults, "sonar_lost");
  EXPECT_DOUBLE_EQ(o.ref.speed_ref_mps, 1.0);
  VehicleState bad = test::level_state(40);
  bad.depth_m = std::numeric_limits<double>::quiet_NaN();
  for (double t = 2.0; t < 2.45; t += 0.1)
    o = cas.step(us(t), live(bad, t), live(leg(), t), none(t));
  EXPECT_EQ(o.status.rejected_inputs, 5);
}

}  // namespace
}  // namespace auvsil::cas
