// Reflexive avoidance (thesis 10.2): triggers and the manoeuvre of table 10.4.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "auvsil/cas/ice_detection.hpp"
#include "auvsil/cas/reflexive.hpp"
#include "auvsil/math/rotation.hpp"
#include "synthetic.hpp"

namespace auvsil::cas {
namespace {

using test::kDeg;
const std::array<bool, kFlsBeams> kNoIce{};

TEST(PitchRateTrigger, Eq10_2_1And10_2_2) {
  const CirclePoint c = pitch_circle_point(30, 30 * kDeg);
  EXPECT_NEAR(c.x_m, 15.0, 1e-12);
  EXPECT_NEAR(c.y_m, 30 - 30 * std::cos(30 * kDeg), 1e-12);
  for (double F : {20.0, 35.0, 50.0}) {
    for (double th : {10.0, 30.0, 60.0, 89.0}) {
      const double t = th * kDeg;
      const CirclePoint p = pitch_circle_point(30, t);
      // Brute force: perpendicular distance of p from the line through (F, 0) at angle t.
      const Eigen::Vector2d e(std::cos(t), std::sin(t)), q(F, 0), pp(p.x_m, p.y_m);
      const Eigen::Vector2d v = pp - q;
      const double brute = e.x() * v.y() - e.y() * v.x();
      EXPECT_NEAR(closest_distance_eq_10_2_2(F, 30, t), brute, 1e-9) << F << " " << th;
      EXPECT_NEAR(closest_distance(F, 0, 30, t), brute, 1e-9);
    }
  }
  // Vertical wall F ahead: the circle gets within F - r of it.
  EXPECT_NEAR(closest_distance(38, 0, 30, 90 * kDeg), 8.0, 1e-9);
}

TEST(PitchRateTrigger, RadiusFromPitchRateSpeedAndLag) {
  CasParams p;
  EXPECT_NEAR(p.pitch_radius_m(2.05), 30.0, 0.1);  // the thesis's 30 m, derived
  // u / q_max + u * lag with cas.yaml's 5.5 deg/s (0.096 rad/s) and 4.2 s.
  EXPECT_NEAR(p.pitch_radius_m(2.05), 2.05 / (5.5 * kDeg) + 2.05 * 4.2, 1e-12);
  p.max_pitch_rate_radps = 0.05;
  EXPECT_GT(p.pitch_radius_m(2.05), 45.0);  // a sluggish vehicle needs more room
}

// A wall rising from 200 m to 20 m depth at wall_n metres north of the vehicle.
test::Solid wall(double wall_n) {
  return [wall_n](double n, double, double z) { return z >= 200.0 || (n >= wall_n && z >= 20.0); };
}

SonarMeasurements measure(const test::Solid& solid, const VehicleState& s) {
  test::SyntheticSonar sonar;
  sonar.quantum_m = 0.1;
  CasParams p;
  return preprocess_sonar(sonar.frame(solid, s, 0, false), s, 50'000, p);
}

TEST(PitchRateTrigger, Eq10_2_2WhenThePitchAuthoritySuffices) {
  CasParams p;
  p.trigger_margin_m = 0.0;  // the thesis criterion: fire at the critical distance
  // A 45 deg slope ahead (within the 60 deg pitch authority): eqs. 10.2.1-10.2.2 decide.
  const auto slope_at = [](double n0) {
    return [n0](double n, double, double z) {
      return z >= 200.0 || z >= 75.0 - std::max(0.0, n - n0);
    };
  };
  const VehicleState s = test::level_state(60);
  const SonarMeasurements near = measure(slope_at(8), s);
  const TriggerResult t = pitch_rate_trigger(near, s, kNoIce, p);
  ASSERT_EQ(t.trigger, Trigger::kPitchRate);
  // Against the closed form for the lowest echo on the slope (the pitch frame = body here).
  const FlsPoint& L = near.fls[t.beam];
  const double d =
      closest_distance(L.forward_m, -L.ned_rel_m.z(), p.pitch_radius_m(2.05), 45 * kDeg);
  EXPECT_NEAR(t.distance_m, d, 0.5);
  EXPECT_LT(t.distance_m, p.critical_distance_m);
  EXPECT_EQ(breach_trigger(near, p).trigger, Trigger::kNone);  // not a breach
  EXPECT_EQ(pitch_rate_trigger(measure(slope_at(40), s), s, kNoIce, p).trigger, Trigger::kNone);
  // Already pitching up 30 deg: relative gradient 15 deg: the bottom follower copes.
  VehicleState up = s;
  up.pitch_rad = 30 * kDeg;
  EXPECT_EQ(pitch_rate_trigger(measure(slope_at(8), up), up, kNoIce, p).trigger, Trigger::kNone);
  // A gentle 20 deg slope starting 30 m ahead, 25 m below: nothing.
  const test::Solid gentle = [](double n, double, double z) {
    return z >= 85.0 - std::tan(20 * kDeg) * std::max(0.0, n - 30);
  };
  EXPECT_EQ(pitch_rate_trigger(measure(gentle, s), s, kNoIce, p).trigger, Trigger::kNone);
  // Marked as ice: case 1 does not apply (ice is not climbed over).
  std::array<bool, kFlsBeams> all_ice;
  all_ice.fill(true);
  EXPECT_EQ(pitch_rate_trigger(near, s, all_ice, p).trigger, Trigger::kNone);
}

TEST(PitchRateTrigger, WallSteeperThanThePitchLimitAllows) {
  CasParams p;
  p.trigger_margin_m = 0.0;  // the thesis criterion: fire at the critical distance
  const VehicleState s = test::level_state(60);
  // A 180 m wall 45 m ahead: the thesis circle (becoming parallel at 90 deg) would pass
  // 15 m from it, but the pitch limit (60 deg) makes the path cross it: trigger.
  EXPECT_NEAR(closest_distance(45, 0, 30, 90 * kDeg), 15.0, 1e-9);
  const TriggerResult far = pitch_rate_trigger(measure(wall(45), s), s, kNoIce, p);
  EXPECT_EQ(far.trigger, Trigger::kPitchRate);
  EXPECT_LT(far.distance_m, 1.0);
  // Already at 50 deg pitch with the wall 30 m ahead: still trigger (10 deg authority left).
  VehicleState up = s;
  up.pitch_rad = 50 * kDeg;
  EXPECT_EQ(pitch_rate_trigger(measure(wall(30), up), up, kNoIce, p).trigger, Trigger::kPitchRate);
  // A low vertical step (8 m) whose top is in view, 20 m below: the path passes over it.
  const test::Solid step = [](double n, double, double z) {
    return z >= 80.0 || (n >= 35.0 && z >= 72.0);
  };
  EXPECT_EQ(pitch_rate_trigger(measure(step, s), s, kNoIce, p).trigger, Trigger::kNone);
  // Direct check of the path distance: a vertical face 40 m ahead reaching 10 m up is passed
  // above; one reaching 60 m up is crossed.
  EXPECT_GT(pitch_limited_path_distance(40, -20, 90 * kDeg, 30, 30, 60 * kDeg), 10.0);
  EXPECT_LT(pitch_limited_path_distance(40, -20, 90 * kDeg, 80, 30, 60 * kDeg), 1e-6 + 0.25);
}

TEST(PitchLimitTrigger, FiresOnlyAtMaximumPitch) {
  CasParams p;
  p.trigger_margin_m = 0.0;  // the thesis criterion: fire at the critical distance
  SonarFrame f = test::open_water_frame(0);
  f.fls[2] = {20.0, 1};  // beam -20.5 deg: passes ~7 m below the straight path, 20 m away
  VehicleState s = test::level_state(60);
  s.pitch_rad = 59 * kDeg;
  const SonarMeasurements m = preprocess_sonar(f, s, 50'000, p);
  const TriggerResult t = pitch_limit_trigger(m, s, p);
  EXPECT_EQ(t.trigger, Trigger::kPitchLimit);
  EXPECT_NEAR(t.distance_m, 20 * std::sin(20.5 * kDeg) + 0.1, 0.3);
  EXPECT_EQ(breach_trigger(m, p).trigger, Trigger::kNone);
  EXPECT_EQ(evaluate_triggers(m, s, kNoIce, p).trigger, Trigger::kPitchLimit);
  s.pitch_rad = 30 * kDeg;  // not at the limit: the altitude controller can still pitch up
  EXPECT_EQ(pitch_limit_trigger(preprocess_sonar(f, s, 50'000, p), s, p).trigger, Trigger::kNone);
  s.pitch_rad = 59 * kDeg;
  f.fls[2] = {40.0, 1};  // 14 m below the path: clear
  EXPECT_EQ(pitch_limit_trigger(preprocess_sonar(f, s, 50'000, p), s, p).trigger, Trigger::kNone);
  p.trigger_margin_m = 5.0;  // with the default margin it fires (14 m < 10 + 5 m)
  EXPECT_EQ(pitch_limit_trigger(preprocess_sonar(f, s, 50'000, p), s, p).trigger,
            Trigger::kPitchLimit);
}

TEST(BreachTrigger, AnyValidEchoInsideTheCriticalDistance) {
  CasParams p;
  const VehicleState s = test::level_state(60);
  SonarFrame f = test::open_water_frame(0);
  EXPECT_EQ(breach_trigger(preprocess_sonar(f, s, 50'000, p), p).trigger, Trigger::kNone);
  f.vertical_altimeter = {8.0, 1};
  EXPECT_EQ(breach_trigger(preprocess_sonar(f, s, 50'000, p), p).trigger, Trigger::kCriticalBreach);
  f = test::open_water_frame(0);
  f.sss_starboard = {9.5, 1};
  const TriggerResult t = breach_trigger(preprocess_sonar(f, s, 50'000, p), p);
  EXPECT_EQ(t.trigger, Trigger::kCriticalBreach);
  EXPECT_DOUBLE_EQ(t.distance_m, 9.5);
  // Invalid data never triggers: STATUS_INVALID, NaN, negative ranges.
  f = test::open_water_frame(0);
  f.vertical_altimeter = {3.0, -1};
  f.sss_port = {std::nan(""), 1};
  f.fls[10] = {-2.0, 1};
  EXPECT_EQ(breach_trigger(preprocess_sonar(f, s, 50'000, p), p).trigger, Trigger::kNone);
  // Stale data neither.
  f = test::open_water_frame(0);
  f.vertical_altimeter = {3.0, 1};
  EXPECT_EQ(breach_trigger(preprocess_sonar(f, s, 2'000'000, p), p).trigger, Trigger::kNone);
}

TEST(SideChoice, LargerSideScanStarboardWhenEqual) {
  CasParams p;
  const VehicleState s = test::level_state(60);
  SonarFrame f = test::open_water_frame(0);
  f.sss_port = {30, 1};
  f.sss_starboard = {20, 1};
  EXPECT_EQ(choose_side(preprocess_sonar(f, s, 50'000, p), 0.5), Side::kPort);
  f.sss_starboard = {30.2, 1};
  EXPECT_EQ(choose_side(preprocess_sonar(f, s, 50'000, p), 0.5), Side::kStarboard);  // equal
  f.sss_starboard = {40, 1};
  EXPECT_EQ(choose_side(preprocess_sonar(f, s, 50'000, p), 0.5), Side::kStarboard);
  f.sss_port = {50, 0};
  f.sss_starboard = {50, 0};
  EXPECT_EQ(choose_side(preprocess_sonar(f, s, 50'000, p), 0.5), Side::kStarboard);
}

using test::Kinematic;

GuidanceInput north_leg(const VehicleState& s) {
  GuidanceInput g;
  g.waypoint_index = 1;
  g.leg_start_north_m = -500;
  g.leg_end_north_m = 1000;
  g.along_track_m = s.north_m + 500;
  g.cross_track_m = s.east_m;
  g.yaw_ref_rad = -std::atan2(s.east_m, 15.0);  // LOS with 15 m lookahead
  return g;
}

struct ManRun {
  std::vector<ReflexivePhase> phases;
  std::vector<double> yaw_at_phase2;
  double max_back_m = 0.0, depth_at_turnback = 0.0, min_yaw_rate = 0.0, max_yaw_rate = 0.0;
  double t_done = -1.0;
  int loops = 0;
};

ManRun run_manoeuvre(Side side, const CasParams& p, double start_depth, double min_depth) {
  Kinematic k;
  k.s = test::level_state(start_depth);
  ReflexiveManoeuvre man;
  man.start(k.s, 0.0, north_leg(k.s), side, Trigger::kCriticalBreach, min_depth, 0.0, p);
  ManRun run;
  run.phases.push_back(man.phase());
  double prev_yaw = 0.0;
  for (int i = 1; i < 6000 && !man.done(); ++i) {
    const double t = 0.1 * i;
    const ReflexiveCommand c = man.step(k.s, k.yaw_unwrapped, north_leg(k.s), min_depth, t, p);
    if (man.phase() != run.phases.back() && man.phase() != ReflexivePhase::kNone) {
      run.phases.push_back(man.phase());
      if (man.phase() == ReflexivePhase::kTurnBack) run.depth_at_turnback = k.s.depth_m;
    }
    ReflexiveCommand cmd = c;
    if (c.use_guidance_yaw)
      cmd.yaw_ref_rad = math::unwrap_near(north_leg(k.s).yaw_ref_rad, k.yaw_unwrapped);
    k.step(cmd, 0.1);
    if (man.phase() == ReflexivePhase::kTurnAway) {
      const double rate = (k.yaw_unwrapped - prev_yaw) / 0.1;
      run.min_yaw_rate = std::min(run.min_yaw_rate, rate);
      run.max_yaw_rate = std::max(run.max_yaw_rate, rate);
    }
    prev_yaw = k.yaw_unwrapped;
    run.max_back_m = std::max(run.max_back_m, -k.s.north_m);
    if (man.done()) run.t_done = t;
  }
  run.loops = man.extra_loops();
  return run;
}

TEST(ReflexiveManoeuvre, PhasesOfTable10_4) {
  CasParams p;
  const ManRun run = run_manoeuvre(Side::kStarboard, p, 80.0, 15.0);
  const std::vector<ReflexivePhase> want = {ReflexivePhase::kTurnAway, ReflexivePhase::kBacktrack,
                                            ReflexivePhase::kTurnBack, ReflexivePhase::kRejoin};
  EXPECT_EQ(run.phases, want);
  EXPECT_GT(run.t_done, 0.0);                     // control returned to the navigation
  EXPECT_GE(run.max_back_m, 30.0 - 1.0);          // went back x metres
  EXPECT_NEAR(run.depth_at_turnback, 50.0, 2.5);  // climbed y metres
  EXPECT_GT(run.max_yaw_rate, 0.08);              // starboard: yaw increasing
  EXPECT_GE(run.min_yaw_rate, -1e-9);
  EXPECT_EQ(run.loops, 0);
  const ManRun port = run_manoeuvre(Side::kPort, p, 80.0, 15.0);
  EXPECT_LT(port.min_yaw_rate, -0.08);  // port: yaw decreasing
  EXPECT_LE(port.max_yaw_rate, 1e-9);
}

TEST(ReflexiveManoeuvre, ClimbBoundedByTheDepthLimit) {
  CasParams p;
  // 40 m deep under a 30 m depth limit (ice at 15 m): climb only 10 m.
  const ManRun run = run_manoeuvre(Side::kStarboard, p, 40.0, 30.0);
  EXPECT_NEAR(run.depth_at_turnback, 30.0, 2.5);
  EXPECT_DOUBLE_EQ(reflexive_target_depth(40, 30, 30), 30.0);
  // Above the depth limit already (ice found late): the "climb" goes down to the limit.
  EXPECT_DOUBLE_EQ(reflexive_target_depth(20, 30, 45), 45.0);
}

TEST(ReflexiveManoeuvre, ExtraLoopWhenThePitchLimitGivesTooLittleClimb) {
  CasParams p;
  p.reflexive_pitch_rad = 10 * kDeg;
  p.reflexive_climb_m = 60.0;
  const ManRun run = run_manoeuvre(Side::kStarboard, p, 120.0, 15.0);
  EXPECT_GE(run.loops, 1);
  EXPECT_LE(run.loops, p.max_extra_loops);
  EXPECT_LT(run.depth_at_turnback,
            120.0 - 60.0 + p.climb_tolerance_m + 0.5 + (run.loops == p.max_extra_loops ? 30 : 0));
  EXPECT_GT(run.t_done, 0.0);
}

TEST(ReflexiveManoeuvre, RetriggerOnlyWhenHeadingBack) {
  CasParams p;
  Kinematic k;
  k.s = test::level_state(80);
  ReflexiveManoeuvre man;
  man.start(k.s, 0.0, north_leg(k.s), Side::kStarboard, Trigger::kPitchRate, 15, 0.0, p);
  bool retrig_in_12 = false, retrig_in_34 = false;
  for (int i = 1; i < 6000 && !man.done(); ++i) {
    const double t = 0.1 * i;
    ReflexiveCommand c = man.step(k.s, k.yaw_unwrapped, north_leg(k.s), 15, t, p);
    if (c.use_guidance_yaw)
      c.yaw_ref_rad = math::unwrap_near(north_leg(k.s).yaw_ref_rad, k.yaw_unwrapped);
    k.step(c, 0.1);
    const bool early =
        man.phase() == ReflexivePhase::kTurnAway || man.phase() == ReflexivePhase::kBacktrack;
    if (man.may_retrigger(t, p)) (early ? retrig_in_12 : retrig_in_34) = true;
  }
  EXPECT_FALSE(retrig_in_12);
  EXPECT_TRUE(retrig_in_34);
}

}  // namespace
}  // namespace auvsil::cas
