// Closed-loop tests without the bus: plant library + gnc algorithms.
// Thesis autopilot test (ch. 5): nominal speed, at t = 10 s yaw 90 deg and pitch 45 deg.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "auvsil/gnc/closed_loop.hpp"
#include "auvsil/vehicle/params_yaml.hpp"

using namespace auvsil;
using namespace auvsil::gnc;

namespace {
struct Fixture {
  vehicle::VehicleParams vp =
      vehicle::load_vehicle(std::string(AUVSIL_CONFIG_DIR) + "/vehicle/hugin1000.yaml");
  GncConfig cfg = load_gnc_design(AUVSIL_CONFIG_DIR).cfg;
};
Fixture& fx() {
  static Fixture f;
  return f;
}
StepMetrics run(AutopilotKind k, Priority p) {
  StepTestSpec spec;
  spec.priority = p;
  return step_metrics(run_step_test(fx().vp, fx().cfg, k, spec), spec);
}
}  // namespace

TEST(AutopilotStep, RollPriorityAllocationCutsPeakRollTenfold) {
  const StepMetrics rudder = run(AutopilotKind::kLqRudder, Priority::kRoll);
  const StepMetrics alloc = run(AutopilotKind::kLqTorqueAlloc, Priority::kRoll);
  std::printf("peak roll: lq_rudder %.4f rad, lq_torque_alloc(roll) %.5f rad\n",
              rudder.peak_roll_rad, alloc.peak_roll_rad);
  EXPECT_GE(rudder.peak_roll_rad, 10.0 * alloc.peak_roll_rad);
  EXPECT_LE(alloc.steady_pitch_error_rad, 0.035);
  EXPECT_LE(rudder.steady_pitch_error_rad, 0.035);
  EXPECT_GT(alloc.pitch_settling_s, 0.0);
  EXPECT_GT(alloc.yaw_settling_s, 0.0);
}

TEST(AutopilotStep, PitchYawPriorityIsFasterButRollsMore) {
  const StepMetrics roll = run(AutopilotKind::kLqTorqueAlloc, Priority::kRoll);
  const StepMetrics py = run(AutopilotKind::kLqTorqueAlloc, Priority::kPitchYaw);
  EXPECT_GT(py.peak_roll_rad, roll.peak_roll_rad);
  // Uninterrupted by the roll controller, yaw reaches 90 % of the step sooner (thesis 5.3.1).
  EXPECT_GT(py.yaw_rise_s, 0.0);
  EXPECT_LT(py.yaw_rise_s, roll.yaw_rise_s);
  EXPECT_LE(py.steady_pitch_error_rad, 0.035);
}

TEST(AutopilotStep, FeedbackLinearisationLeavesNoSteadyRoll) {
  const StepMetrics fl = run(AutopilotKind::kFeedbackLinearization, Priority::kRoll);
  std::printf("feedback linearisation: steady roll %.6f rad, peak %.5f rad\n", fl.steady_roll_rad,
              fl.peak_roll_rad);
  EXPECT_LT(fl.steady_roll_rad, 0.001);
  EXPECT_LE(fl.steady_pitch_error_rad, 0.035);
}

TEST(AutopilotStep, IntegralRollRemovesThePropellerOffset) {
  const StepMetrics pd = run(AutopilotKind::kLqTorqueAlloc, Priority::kRoll);
  const StepMetrics pid = run(AutopilotKind::kLqIntegralRoll, Priority::kRoll);
  EXPECT_LT(pid.steady_roll_rad, 0.5 * pd.steady_roll_rad + 1e-5);
  EXPECT_LE(pid.steady_pitch_error_rad, 0.035);
}

// ---------------------------------------------------------------- LOS on a lawn-mower route (ch.
// 6)
namespace {
LosRunSpec lawnmower(double current_e, bool integral) {
  LosRunSpec s;
  s.start_n = -20;
  s.waypoints = {{300, 0, 20}, {300, 60, 20}, {0, 60, 20}, {0, 120, 20}, {300, 120, 20}};
  s.current_e_mps = current_e;
  s.integral = integral;
  s.max_time_s = 1200;
  return s;
}
struct LegStats {
  double max_abs = 0, mean_abs = 0;
  int n = 0;
  int legs_seen = 0;
};
// Cross-track error on the long legs (0, 2, 4) once settled: 150 m into the leg up to 30 m
// before its end.
LegStats long_leg_stats(const std::vector<SimSample>& run) {
  LegStats st;
  int last_leg = -1;
  for (const auto& s : run) {
    if (s.waypoint_index % 2 != 0 || s.along_track_m < 150 || s.along_track_m > 270) continue;
    if (s.waypoint_index != last_leg) ++st.legs_seen, last_leg = s.waypoint_index;
    st.max_abs = std::max(st.max_abs, std::abs(s.cross_track_m));
    st.mean_abs += std::abs(s.cross_track_m);
    ++st.n;
  }
  if (st.n) st.mean_abs /= st.n;
  return st;
}
}  // namespace

TEST(LosClosedLoop, LawnmowerCrossTrackUnderOneMetre) {
  const auto run = run_los(fx().vp, fx().cfg, lawnmower(0.0, false));
  ASSERT_FALSE(run.empty());
  EXPECT_EQ(run.back().waypoint_index, 4);  // reached the last leg
  const LegStats st = long_leg_stats(run);
  std::printf("no current: long legs max |xte| %.3f m (n=%d)\n", st.max_abs, st.n);
  EXPECT_EQ(st.legs_seen, 3);
  EXPECT_LT(st.max_abs, 1.0);
}

TEST(LosClosedLoop, IntegralLosRemovesTheCrossCurrentOffset) {
  const auto plain = run_los(fx().vp, fx().cfg, lawnmower(0.3, false));
  const auto ilos = run_los(fx().vp, fx().cfg, lawnmower(0.3, true));
  const LegStats p = long_leg_stats(plain), i = long_leg_stats(ilos);
  std::printf("0.3 m/s cross current: plain LOS mean |xte| %.3f m, integral LOS %.3f m\n",
              p.mean_abs, i.mean_abs);
  EXPECT_EQ(p.legs_seen, 3);
  EXPECT_EQ(i.legs_seen, 3);
  EXPECT_GT(p.mean_abs, 1.0);  // plain LOS: a steady offset
  EXPECT_LT(i.mean_abs, 0.25 * p.mean_abs);
  EXPECT_LT(i.max_abs, 1.0);
}
