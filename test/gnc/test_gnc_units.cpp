// Unit tests of the gnc algorithms without a plant: allocation (table 5.1),
// LOS geometry (eqs. 6.1.1-6.1.3), bottom follower feedforward (figure 7.2,
// eq. 7.1.9), outer-loop pole placement, autopilot gains, navigation noise.
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

#include "auvsil/gnc/allocation.hpp"
#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/guidance.hpp"
#include "auvsil/gnc/linear_model.hpp"
#include "auvsil/gnc/navigation.hpp"

using namespace auvsil::gnc;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

namespace {
// Moment rows of B_l (eq. 3.2.20 with the yaw row N = x F_y): Y = Z = 1, lx = 2, ly = lz = 0.5.
Eigen::Matrix<double, 3, 4> fin_matrix() {
  Eigen::Matrix<double, 3, 4> b;
  b << 0.5, -0.5, -0.5, 0.5,  //
      0, 0, 2, 2,             //
      -2, -2, 0, 0;
  return b;
}
double max_abs(const std::array<double, 4>& f) {
  double m = 0;
  for (double v : f) m = std::max(m, std::abs(v));
  return m;
}

VehicleAutopilotParams vehicle() {
  VehicleAutopilotParams p;
  p.u0_mps = 2.0474;
  p.roll_inertia_kgm2 = 120;
  p.pitch_inertia_kgm2 = 3890;
  p.yaw_inertia_kgm2 = 3890;
  p.roll_damping_nms = 164;
  p.pitch_damping_nms = 3894;
  p.yaw_damping_nms = 3894;
  p.zg_w_nm = 150;
  p.mass_kg = 1332.5;
  p.zg_m = 0.0115;
  p.fin_moment_per_rad_u2 << 24.8, -24.8, -24.8, 24.8, 0, 0, 110, 110, -110, -110, 0, 0;
  p.prop_q_nn = 0.3736;
  p.fin_max_rad = 12.5 * kDeg;
  p.fin_rate_max_radps = 20 * kDeg;
  return p;
}
AutopilotConfig ap_config(AutopilotKind k) {
  AutopilotConfig c;
  c.kind = k;
  c.torque_q = {0, 0, 0, 2500, 400, 400};
  c.torque_r = {1.0, 1.0, 1.0};
  c.rudder_q = {0, 0, 0, 470, 37, 37};
  c.rudder_r = 1.0;
  c.integral_roll_q = 1000;
  c.fl_roll_q = {0, 1400};
  c.fl_roll_r = 1;
  return c;
}
}  // namespace

// ---------------------------------------------------------------- allocation (table 5.1)
TEST(Allocation, ModesSeparateAxisAndRoll) {
  FinAllocator a(fin_matrix(), 0.2);
  const auto& y = a.yaw_pair();
  // Common mode of top/bottom: same deflection on both, yaw moment only.
  EXPECT_NEAR(std::abs(y.common(0)), 1.0, 1e-12);
  EXPECT_NEAR(y.common(0), y.common(1), 1e-12);
  EXPECT_NEAR(y.differential(0), -y.differential(1), 1e-12);
  EXPECT_NEAR(y.axis_gain, 4.0, 1e-12);  // 2 fins x 2
  EXPECT_NEAR(y.roll_gain, 1.0, 1e-12);  // 2 fins x 0.5
}

TEST(Allocation, UnsaturatedDemandIsMetExactly) {
  FinAllocator a(fin_matrix(), 0.2);
  const Eigen::Vector3d tau(0.1, -0.3, 0.25);
  for (auto prio : {Priority::kRoll, Priority::kPitchYaw}) {
    const auto r = a.allocate(tau, prio);
    EXPECT_LT((r.torque_nm - tau).norm(), 1e-12);
    EXPECT_FALSE(r.roll_limited);
    EXPECT_FALSE(r.axis_reduced);
    EXPECT_LE(max_abs(r.fin_rad), 0.2 + 1e-12);
  }
}

TEST(Allocation, RollOnlyUsesBothPairsEqually) {
  FinAllocator a(fin_matrix(), 0.2);
  const auto r = a.allocate(Eigen::Vector3d(0.2, 0, 0), Priority::kRoll);
  for (double f : r.fin_rad) EXPECT_NEAR(std::abs(f), 0.1, 1e-12);  // 0.2 / (1 + 1)
  EXPECT_NEAR(r.torque_nm(0), 0.2, 1e-12);
  EXPECT_NEAR(r.torque_nm(1), 0.0, 1e-12);
  EXPECT_NEAR(r.torque_nm(2), 0.0, 1e-12);
}

TEST(Allocation, SaturatedYawPairLeavesRollToThePitchPair) {
  // Step 5: yaw pair saturated, pitch pair free -> roll from port/starboard only, no axis change.
  FinAllocator a(fin_matrix(), 0.2);
  const auto r = a.allocate(Eigen::Vector3d(0.15, 0.0, 5.0), Priority::kPitchYaw);
  EXPECT_NEAR(r.torque_nm(2), 0.8, 1e-12);  // yaw at saturation: 4 x 0.2
  EXPECT_NEAR(r.torque_nm(0), 0.15, 1e-12);
  EXPECT_NEAR(r.torque_nm(1), 0.0, 1e-12);
  EXPECT_NEAR(r.fin_rad[0], r.fin_rad[1], 1e-12);  // top/bottom untouched by roll
  EXPECT_FALSE(r.roll_limited);
}

TEST(Allocation, BothSaturatedPitchYawPriorityGivesNoRoll) {
  FinAllocator a(fin_matrix(), 0.2);
  const auto r = a.allocate(Eigen::Vector3d(0.3, 5.0, 5.0), Priority::kPitchYaw);
  EXPECT_NEAR(r.torque_nm(0), 0.0, 1e-12);
  EXPECT_NEAR(r.torque_nm(1), 0.8, 1e-12);
  EXPECT_NEAR(r.torque_nm(2), 0.8, 1e-12);
  EXPECT_TRUE(r.roll_limited);
  EXPECT_FALSE(r.axis_reduced);
}

TEST(Allocation, BothSaturatedRollPriorityRelaxesPitchAndYawEqually) {
  // Step 6: roll 0.3 needs 0.15 rad differential in each pair; pitch and yaw give up 0.15 each.
  FinAllocator a(fin_matrix(), 0.2);
  const auto r = a.allocate(Eigen::Vector3d(0.3, 5.0, -5.0), Priority::kRoll);
  EXPECT_NEAR(r.torque_nm(0), 0.3, 1e-12);
  EXPECT_NEAR(r.torque_nm(1), 4.0 * 0.05, 1e-12);
  EXPECT_NEAR(r.torque_nm(2), -4.0 * 0.05, 1e-12);
  EXPECT_TRUE(r.axis_reduced);
  EXPECT_FALSE(r.roll_limited);
  EXPECT_LE(max_abs(r.fin_rad), 0.2 + 1e-12);
  // "relaxing one rudder for each state": one fin of each pair stays at the limit.
  EXPECT_NEAR(std::max(std::abs(r.fin_rad[0]), std::abs(r.fin_rad[1])), 0.2, 1e-12);
  EXPECT_NEAR(std::max(std::abs(r.fin_rad[2]), std::abs(r.fin_rad[3])), 0.2, 1e-12);
}

TEST(Allocation, RollBeyondCapacityIsCappedAtPureRoll) {
  FinAllocator a(fin_matrix(), 0.2);
  const auto r = a.allocate(Eigen::Vector3d(-9.0, 1.0, 1.0), Priority::kRoll);
  EXPECT_NEAR(r.torque_nm(0), -0.4, 1e-12);  // all four fins at 0.2 x 0.5
  EXPECT_NEAR(r.torque_nm(1), 0.0, 1e-12);
  EXPECT_NEAR(r.torque_nm(2), 0.0, 1e-12);
  EXPECT_TRUE(r.roll_limited);
}

TEST(Allocation, NonFiniteDemandGivesZeroFins) {
  FinAllocator a(fin_matrix(), 0.2);
  const auto r = a.allocate(Eigen::Vector3d(NAN, INFINITY, 0.0), Priority::kRoll);
  EXPECT_EQ(max_abs(r.fin_rad), 0.0);
}

TEST(Allocation, SingularFinMatrixIsRefused) {
  Eigen::Matrix<double, 3, 4> b = fin_matrix();
  b.row(0).setZero();  // no roll authority
  EXPECT_THROW(FinAllocator(b, 0.2), std::invalid_argument);
}

// ---------------------------------------------------------------- linear model + autopilot gains
TEST(LinearModel, MatchesEq5_1_11) {
  const auto p = vehicle();
  const auto m = build_linear_model(p);
  EXPECT_NEAR(m.A(1, 1), -p.pitch_damping_nms / p.pitch_inertia_kgm2, 1e-12);
  EXPECT_NEAR(m.A(1, 4), -p.zg_w_nm / p.pitch_inertia_kgm2, 1e-12);
  EXPECT_NEAR(m.A(2, 2), -p.yaw_damping_nms / p.yaw_inertia_kgm2, 1e-12);
  EXPECT_EQ(m.A(5, 2), 1.0);
  EXPECT_NEAR(m.B_torque(0, 0), 1.0 / 120.0, 1e-15);
  // eq. 5.2.1: a port fin at u0 pitches the nose by Z lx u0^2 / I_y
  EXPECT_NEAR(m.B_fin(1, 2), 110 * p.u0_mps * p.u0_mps / 3890, 1e-12);
  VehicleAutopilotParams bad = p;
  bad.pitch_inertia_kgm2 = -1;
  EXPECT_THROW(build_linear_model(bad), std::invalid_argument);
}

TEST(Autopilot, GainsStabiliseTheLinearModel) {
  Autopilot ap(ap_config(AutopilotKind::kLqTorqueAlloc), vehicle());
  const auto& m = ap.model();
  const Eigen::Matrix<double, 6, 6> cl = m.A - m.B_torque * ap.torque_gain();
  const Eigen::VectorXcd ev = cl.eigenvalues();
  for (int i = 0; i < 6; ++i) EXPECT_LT(ev(i).real(), 0.0);
  const Eigen::Matrix<double, 6, 6> clr = m.A - m.B_fin * ap.rudder_gain();
  const Eigen::VectorXcd evr = clr.eigenvalues();
  for (int i = 0; i < 6; ++i) EXPECT_LT(evr(i).real(), 0.0);
  // Decoupled design: Bryson-type gain on the pitch angle sqrt(q / r) (zero rate weight).
  EXPECT_GT(ap.torque_gain()(1, 4), 3000.0);
  EXPECT_NEAR(ap.torque_gain()(0, 4), 0.0, 1e-6);
  const PitchLoop pl = ap.pitch_loop();
  EXPECT_LT(pl.slowest_pole_real, 0.0);
}

TEST(Autopilot, SignsTurnTowardsTheReference) {
  for (auto kind : {AutopilotKind::kLqRudder, AutopilotKind::kLqTorqueAlloc,
                    AutopilotKind::kLqIntegralRoll, AutopilotKind::kFeedbackLinearization}) {
    Autopilot ap(ap_config(kind), vehicle());
    NavState s;
    s.u_mps = 2.05;
    AttitudeRef ref;
    ref.yaw_rad = 0.05;     // small: starboard turn wanted
    ref.pitch_rad = -0.05;  // nose down wanted
    const auto d = ap.step(s, ref, 0.02);
    Eigen::Vector4d f(d.fin_rad[0], d.fin_rad[1], d.fin_rad[2], d.fin_rad[3]);
    const Eigen::Vector3d tau = vehicle().fin_moment_per_rad_u2 * f;
    EXPECT_GT(tau(2), 0.0) << to_string(kind);  // positive yaw moment
    EXPECT_LT(tau(1), 0.0) << to_string(kind);  // nose-down moment
    EXPECT_LE(max_abs(d.fin_rad), 20 * kDeg * 0.02 + 1e-12) << "rate limit from rest";
  }
}

TEST(Autopilot, PitchReferenceIsLimitedTo60Degrees) {
  Autopilot a(ap_config(AutopilotKind::kLqTorqueAlloc), vehicle());
  Autopilot b(ap_config(AutopilotKind::kLqTorqueAlloc), vehicle());
  NavState s;
  s.u_mps = 2;
  s.pitch_rad = 59 * kDeg;
  AttitudeRef r1, r2;
  r1.pitch_rad = 80 * kDeg;
  r2.pitch_rad = 60 * kDeg;
  a.step(s, r1, 0.02);
  b.step(s, r2, 0.02);
  EXPECT_NEAR(a.last_torque_nm()(1), b.last_torque_nm()(1), 1e-9);
}

TEST(Autopilot, UnwrapsHeadingAcrossPlusMinusPi) {
  Autopilot ap(ap_config(AutopilotKind::kLqTorqueAlloc), vehicle());
  NavState s;
  s.u_mps = 2;
  AttitudeRef ref;
  s.yaw_rad = 3.1;
  ref.yaw_rad = 3.1;
  ap.step(s, ref, 0.02);
  s.yaw_rad = -3.1;  // crossed +pi: unwrapped 2 pi - 3.1 = 3.183
  ref.yaw_rad = 3.2;
  ap.step(s, ref, 0.02);
  EXPECT_NEAR(ap.unwrapped_yaw_rad(), 2 * kPi - 3.1, 1e-12);
  EXPECT_GT(ap.last_torque_nm()(2), 0.0);  // 3.2 > 3.183: keep turning starboard
}

TEST(Autopilot, NanStateHoldsTheLastDemand) {
  Autopilot ap(ap_config(AutopilotKind::kLqTorqueAlloc), vehicle());
  NavState s;
  s.u_mps = 2;
  AttitudeRef ref;
  ref.yaw_rad = 0.3;
  const auto d1 = ap.step(s, ref, 0.02);
  s.r_radps = NAN;
  const auto d2 = ap.step(s, ref, 0.02);
  for (int i = 0; i < 4; ++i) EXPECT_EQ(d1.fin_rad[i], d2.fin_rad[i]);
}

TEST(Autopilot, FeedbackLinearisationCancelsPropellerTorque) {
  // Level, at rest in roll: the only roll moment is the propeller's; FL asks the fins for -Q.
  Autopilot ap(ap_config(AutopilotKind::kFeedbackLinearization), vehicle());
  NavState s;
  s.u_mps = 2.05;
  s.propeller_rps = 2.65;
  AttitudeRef ref;
  ap.step(s, ref, 0.02);
  const double q = 0.3736 * 2.65 * 2.65;
  EXPECT_NEAR(ap.last_torque_nm()(0), -q, 1e-9);
  EXPECT_THROW(autopilot_kind_from_string("pid"), std::invalid_argument);
}

// ---------------------------------------------------------------- LOS (chapter 6)
TEST(Los, AlongAndCrossTrackByHomogeneousTransform) {
  double da, dx, hd;
  along_cross_track(0, 0, 100, 0, 10, 3, da, dx, hd);  // north leg, vehicle east of it
  EXPECT_NEAR(da, 10, 1e-12);
  EXPECT_NEAR(dx, 3, 1e-12);  // starboard positive
  EXPECT_NEAR(hd, 0, 1e-12);
  along_cross_track(5, 5, 5, 105, 7, 15, da, dx, hd);  // east leg, vehicle north (port) of it
  EXPECT_NEAR(hd, kPi / 2, 1e-12);
  EXPECT_NEAR(da, 10, 1e-12);
  EXPECT_NEAR(dx, -2, 1e-12);
}

TEST(Los, AimingPointFifteenMetresAhead) {
  LosConfig c;
  LosGuidance g(c, 0, 0, {{200, 0, 20}});
  auto o = g.update(50, 0, 0, 0.02);
  EXPECT_NEAR(o.yaw_ref_rad, 0.0, 1e-12);
  o = g.update(50, 15, 0, 0.02);  // 15 m to starboard: aim 45 deg to port
  EXPECT_NEAR(o.yaw_ref_rad, -kPi / 4, 1e-12);
  EXPECT_NEAR(o.cross_track_m, 15, 1e-12);
  EXPECT_NEAR(o.altitude_ref_m, 20, 0);
  EXPECT_NEAR(o.distance_to_waypoint_m, std::hypot(150, 15), 1e-9);
}

TEST(Los, CircleOfAcceptanceSwitchesAndCompletes) {
  LosConfig c;
  LosGuidance g(c, 0, 0, {{100, 0, 20}, {100, 100, 30}});
  auto o = g.update(89, 0, 0, 0.02);
  EXPECT_EQ(o.waypoint_index, 0);
  o = g.update(91, 0, 0, 0.02);  // inside 10 m
  EXPECT_EQ(o.waypoint_index, 1);
  EXPECT_TRUE(o.switched);
  EXPECT_NEAR(o.altitude_ref_m, 30, 0);
  EXPECT_NEAR(o.leg_start_north_m, 100, 0);
  EXPECT_GT(o.yaw_ref_rad, 0.5);  // turning east
  o = g.update(100, 95, kPi / 2, 0.02);
  EXPECT_TRUE(o.mission_complete);
  EXPECT_TRUE(g.complete());
}

TEST(Los, SkipMovesPastOnlyTheActiveWaypoint) {
  // Thesis ch. 13: the CAS declares the active waypoint unreachable; the next leg
  // starts from the skipped waypoint and the mission goes on.
  LosConfig c;
  LosGuidance g(c, 0, 0, {{100, 0, 20}, {100, 100, 30}, {0, 100, 40}});
  auto o = g.update(50, 0, 0, 0.1);
  EXPECT_EQ(o.waypoint_index, 0);
  EXPECT_FALSE(g.skip(1));  // not the active one: ignored
  EXPECT_FALSE(g.skip(-1));
  EXPECT_TRUE(g.skip(0));
  EXPECT_FALSE(g.skip(0));  // a repeated request for the same waypoint is harmless
  o = g.update(50, 0, 0, 0.1);
  EXPECT_EQ(o.waypoint_index, 1);
  EXPECT_TRUE(o.switched);
  EXPECT_NEAR(o.leg_start_north_m, 100, 0);
  EXPECT_NEAR(o.leg_start_east_m, 0, 0);
  EXPECT_NEAR(o.altitude_ref_m, 30, 0);
  o = g.update(50, 1, 0, 0.1);
  EXPECT_FALSE(o.switched);
  EXPECT_TRUE(g.skip(1));
  EXPECT_TRUE(g.skip(2));
  o = g.update(50, 1, 0, 0.1);
  EXPECT_TRUE(o.mission_complete);
  EXPECT_FALSE(g.skip(3));
}

TEST(Los, HeadingIsUnwrappedAndTakesTheShortestTurn) {
  LosConfig c;
  // Leg to the south-west-ish: desired about +-pi. Vehicle heading 179 deg.
  LosGuidance g(c, 0, 0, {{-1000, -1, 20}});
  auto o = g.update(0, 0, 179 * kDeg, 0.02);
  EXPECT_NEAR(o.yaw_ref_rad, std::atan2(-1.0, -1000.0) + 2 * kPi, 1e-3);  // ~ +180.06 deg, not -180
  // The vehicle crosses +pi into (-pi, ...): the reference stays continuous.
  const double before = o.yaw_ref_rad;
  o = g.update(-1, 0, -179 * kDeg, 0.02);
  EXPECT_NEAR(o.yaw_ref_rad, before, 0.01);
  // Shortest turn: vehicle heading north, target 350 deg -> -10 deg, not +350.
  LosGuidance g2(c, 0, 0, {{1000, -176.3, 20}});
  o = g2.update(0, 0, 0.0, 0.02);
  EXPECT_LT(o.yaw_ref_rad, 0.0);
  EXPECT_GT(o.yaw_ref_rad, -0.5);
}

TEST(Los, IntegralStateGrowsAgainstAPersistentOffset) {
  LosConfig c;
  c.integral = true;
  LosGuidance g(c, 0, 0, {{10000, 0, 20}});
  double first = 0.0;
  for (int k = 0; k < 500; ++k) {
    const auto o = g.update(100, 2.0, 0, 0.1);
    if (k == 0) first = o.yaw_ref_rad;
  }
  EXPECT_GT(g.integral_state_m(), 0.0);
  EXPECT_LT(g.last().yaw_ref_rad, first);  // steers harder to port than plain LOS
}

TEST(Los, RejectsBadWaypoints) {
  EXPECT_THROW(LosGuidance(LosConfig{}, 0, 0, {{NAN, 0, 20}}), std::invalid_argument);
  LosConfig c;
  c.lookahead_m = 0;
  EXPECT_THROW(LosGuidance(c, 0, 0, {{1, 0, 20}}), std::invalid_argument);
}

// ---------------------------------------------------------------- bottom follower (chapter 7)
namespace {
OuterLoopGains test_gains() {
  Autopilot ap(ap_config(AutopilotKind::kLqTorqueAlloc), vehicle());
  return design_outer_loop(ap.pitch_loop(), 2.0474, OuterLoopDesign{});
}
AltimeterReading reading(double hv, double fwd, double fls = -1, double elev = 0) {
  AltimeterReading r;
  r.vertical_valid = true;
  r.vertical_m = hv;
  r.forward_valid = fwd > 0;
  r.forward_m = fwd;
  r.fls_valid = fls > 0;
  r.fls_m = fls;
  r.fls_elevation_rad = elev;
  return r;
}
}  // namespace

TEST(BottomFollower, RelativeAngleGeometry) {
  EXPECT_NEAR(relative_bottom_angle(20, 20 * std::sqrt(2.0), 45 * kDeg), 0.0, 1e-12);  // flat
  // Bottom rising 20 deg ahead of a level vehicle: the 45 deg beam hits at x = 20 / (1 + tan 20).
  const double x = 20.0 / (1.0 + std::tan(20 * kDeg));
  EXPECT_NEAR(relative_bottom_angle(20, x * std::sqrt(2.0), 45 * kDeg), 20 * kDeg, 1e-12);
  EXPECT_NEAR(relative_bottom_angle(20, 30, 0.0), std::atan2(20, 30), 1e-12);  // FLS centre beam
}

TEST(BottomFollower, FeedforwardTakesTheSteepestAndNeverNegative) {
  BottomFollower bf(BottomFollowerConfig{}, test_gains());
  NavState s;
  s.u_mps = 2;
  const double x = 20.0 / (1.0 + std::tan(20 * kDeg));
  bf.measure(reading(20, x * std::sqrt(2.0), 30, 0.0), s);
  EXPECT_TRUE(bf.feedforward_valid());
  EXPECT_NEAR(bf.feedforward_rad(), std::atan2(20, 30), 1e-12);  // FLS steeper than 20 deg
  // Altimeters only: the forward altimeter's 20 deg.
  BottomFollowerConfig no_fls;
  no_fls.use_fls = false;
  BottomFollower bf2(no_fls, test_gains());
  bf2.measure(reading(20, x * std::sqrt(2.0), 30, 0.0), s);
  EXPECT_NEAR(bf2.feedforward_rad(), 20 * kDeg, 1e-12);
  // Falling bottom (-15 deg): nothing is fed forward.
  const double xf = 20.0 / (1.0 - std::tan(15 * kDeg));
  bf2.measure(reading(20, xf * std::sqrt(2.0)), s);
  EXPECT_NEAR(bf2.measured_theta_rel_rad(), -15 * kDeg, 1e-12);
  EXPECT_EQ(bf2.feedforward_rad(), 0.0);
  // Feedforward is theta_rel + theta: pitched up 10 deg over a 20 deg slope -> 20 deg.
  NavState up = s;
  up.pitch_rad = 10 * kDeg;
  BottomFollower bf3(no_fls, test_gains());
  AltimeterReading r;
  r.vertical_valid = true;
  r.vertical_m = 20;
  r.forward_valid = true;
  // slope 20 deg absolute = 10 deg relative; beam at 45 deg body depression
  const double xr = 20.0 / (1.0 + std::tan(10 * kDeg));
  r.forward_m = xr * std::sqrt(2.0);
  bf3.measure(r, up);
  EXPECT_NEAR(bf3.feedforward_rad(), 20 * kDeg, 1e-12);
}

TEST(BottomFollower, PureFeedbackWithoutForwardReturnsAndSigns) {
  BottomFollower bf(BottomFollowerConfig{}, test_gains());
  NavState s;
  s.u_mps = 2;
  AltimeterReading r = reading(15, -1);
  r.t_s = 0;
  bf.measure(r, s);
  EXPECT_FALSE(bf.feedforward_valid());
  EXPECT_NEAR(bf.altitude_m(), 15, 1e-12);
  const double th = bf.pitch_ref(s, 20, 0.0);
  EXPECT_GT(th, 0.0);  // too low: climb
  EXPECT_NEAR(th, -bf.gains().l_h * (15 - 20), 1e-12);
  s.pitch_rad = 0.2;
  r.t_s = 0.1;
  bf.measure(r, s);
  EXPECT_NEAR(bf.altitude_m(), 15 * std::cos(0.2), 1e-12);  // eq. 7.1.1
  EXPECT_LT(bf.pitch_ref(s, 10, 0.1), 0.0);                 // too high: descend
  EXPECT_EQ(bf.pitch_ref(s, 10, 5.0), 0.0);                 // blind after the timeout: level
}

TEST(BottomFollower, OuterPolesEightTimesSlowerThanThePitchLoop) {
  Autopilot ap(ap_config(AutopilotKind::kLqTorqueAlloc), vehicle());
  const PitchLoop pl = ap.pitch_loop();
  const OuterLoopGains g = design_outer_loop(pl, 2.0474, OuterLoopDesign{});
  double slowest = -1e9;
  for (int i = 0; i < 3; ++i) slowest = std::max(slowest, g.poles(i).real());
  EXPECT_NEAR(slowest, pl.slowest_pole_real / 8.0, 1e-6 * std::abs(pl.slowest_pole_real));
  // Negative feedback on all three states (a cliff under the vehicle, h' < 0, means climb).
  EXPECT_GT(g.l_h, 0.0);
  EXPECT_GT(g.l_theta, 0.0);
  EXPECT_GT(g.l_q, 0.0);
  // First-order outer loop: h -> h_ref with time constant 1 / sigma_out, so L_h = sigma_out / u0.
  EXPECT_NEAR(g.l_h, -slowest / 2.0474, 1e-9);
  // The pair design (keep_pitch_poles = false) places a double outer pole instead.
  OuterLoopDesign pair;
  pair.keep_pitch_poles = false;
  const OuterLoopGains gp = design_outer_loop(pl, 2.0474, pair);
  int near = 0;
  for (int i = 0; i < 3; ++i) near += std::abs(gp.poles(i) - pl.slowest_pole_real / 8.0) < 1e-4;
  EXPECT_EQ(near, 2);
}

TEST(DepthController, ClimbsWhenTooDeepAndRespectsTheLimit) {
  DepthController dc(test_gains(), 60 * kDeg);
  NavState s;
  s.depth_m = 40;
  EXPECT_GT(dc.pitch_ref(s, 30), 0.0);
  EXPECT_LT(dc.pitch_ref(s, 50), 0.0);
  EXPECT_NEAR(dc.pitch_ref(s, 1e6), -60 * kDeg, 1e-12);
  EXPECT_NEAR(dc.pitch_ref(s, -1e6), 60 * kDeg, 1e-12);
}

// ---------------------------------------------------------------- navigation
TEST(Navigation, IdealIsTruthAndNoiseIsSeeded) {
  NavState t;
  t.north_m = 10;
  t.yaw_rad = 3.0;
  IdealNavigation ideal(NavigationConfig{}, 1);
  const NavState e = ideal.estimate(t);
  EXPECT_EQ(e.north_m, 10);
  EXPECT_EQ(e.yaw_rad, 3.0);
  NavigationConfig nc;
  nc.noise_std.position_m = 1.0;
  nc.bias.depth_m = 0.5;
  IdealNavigation a(nc, 42), b(nc, 42), c(nc, 43);
  const NavState ea = a.estimate(t), eb = b.estimate(t), ec = c.estimate(t);
  EXPECT_EQ(ea.north_m, eb.north_m);
  EXPECT_NE(ea.north_m, ec.north_m);
  EXPECT_NEAR(ea.depth_m, 0.5, 1e-12);
  double sum2 = 0;
  for (int i = 0; i < 2000; ++i) sum2 += std::pow(a.estimate(t).north_m - 10, 2);
  EXPECT_NEAR(std::sqrt(sum2 / 2000), 1.0, 0.06);
}

// ---------------------------------------------------------------- vertical modes (autopilot_ref_t)
TEST(VerticalModes, MinDepthControllerTakesOverFromTheBottomFollower) {
  BottomFollower bf(BottomFollowerConfig{}, test_gains());
  DepthController dc(test_gains(), 60 * kDeg);
  NavState s;
  s.u_mps = 2;
  s.depth_m = 31.0;
  AltimeterReading r = reading(5, -1);  // 5 m over a rising bottom: the follower wants to climb
  bf.measure(r, s);
  VerticalRequest req;
  req.mode = VerticalMode::kAltitude;
  req.altitude_ref_m = 20;
  req.min_depth_m = 30;  // just above the vehicle
  const double th_bf = bf.pitch_ref(s, 20, 0.0);
  ASSERT_GT(th_bf, 0.0);
  VerticalOutput o = vertical_pitch_ref(req, s, bf, dc, 0.0, 60 * kDeg);
  EXPECT_TRUE(o.depth_limited);
  EXPECT_NEAR(o.pitch_ref_rad, dc.pitch_ref(s, 30), 1e-12);
  EXPECT_LT(o.pitch_ref_rad, th_bf);
  req.min_depth_m = 0;  // far below the limit: the bottom follower has the pitch
  o = vertical_pitch_ref(req, s, bf, dc, 0.0, 60 * kDeg);
  EXPECT_FALSE(o.depth_limited);
  EXPECT_NEAR(o.pitch_ref_rad, th_bf, 1e-12);
  req.mode = VerticalMode::kPitch;
  req.pitch_ref_rad = 1.5;  // limited to 60 deg
  EXPECT_NEAR(vertical_pitch_ref(req, s, bf, dc, 0.0, 60 * kDeg).pitch_ref_rad, 60 * kDeg, 1e-12);
  req.mode = VerticalMode::kDepth;
  req.depth_ref_m = 10;
  req.min_depth_m = 20;  // the depth reference never goes above the minimum depth
  EXPECT_NEAR(vertical_pitch_ref(req, s, bf, dc, 0.0, 60 * kDeg).pitch_ref_rad, dc.pitch_ref(s, 20),
              1e-12);
}

namespace {
// A vertical fan of 45 beams (-22..22 deg, 1 deg apart) from a sonar at `pitch_rad`, each
// beam echoing off flat ground `below_m` beneath, and/or a level ceiling `above_m` over it.
std::array<FanEcho, 45> fan_over(double pitch_rad, double below_m, double above_m,
                                 double max_range_m = 50.0) {
  std::array<FanEcho, 45> fan{};
  for (int i = 0; i < 45; ++i) {
    const double el = (i - 22) * std::numbers::pi / 180.0 + pitch_rad;  // NED elevation
    double r = 1e9;
    if (el < 0 && below_m > 0) r = std::min(r, below_m / std::sin(-el));
    if (el > 0 && above_m > 0) r = std::min(r, above_m / std::sin(el));
    if (r <= max_range_m) fan[i] = {true, r * std::cos(el), r * std::sin(el)};
  }
  return fan;
}
constexpr double kFive = 5.0 * std::numbers::pi / 180.0;
}  // namespace

TEST(BottomEchoes, LinesOfSightBelowTheHorizonOnly) {
  EXPECT_TRUE(line_points_down(-0.5 * std::numbers::pi, 0.0, 0.0, kFive));  // vertical altimeter
  EXPECT_TRUE(line_points_down(-std::numbers::pi / 4, 0.0, 0.6, kFive));    // fwd, 34 deg up
  EXPECT_FALSE(line_points_down(-std::numbers::pi / 4, 0.0, 0.75, kFive));  // fwd, 43 deg up
  EXPECT_FALSE(line_points_down(0.0, 0.0, 0.0, kFive));                     // FLS centre, level
  EXPECT_TRUE(line_points_down(0.0, 0.0, -0.2, kFive));                     // nose 11 deg down
}

TEST(BottomEchoes, FlsCentreSeesARisingSlopeButNotIceAbove) {
  // Level over flat ground 10 m below: the centre beam sees nothing (horizontal).
  EXPECT_FALSE(fls_beam_sees_bottom(fan_over(0.0, 10.0, 0.0), 22, kFive, 5.0, true));
  // Nose down 15 deg over the same ground: the centre beam looks down at the bottom.
  EXPECT_TRUE(fls_beam_sees_bottom(fan_over(-0.26, 10.0, 0.0), 22, kFive, 5.0, false));
  // A slope rising ahead: the centre beam (10 deg up) echoes above the horizon, farther
  // than the lower beams: a bottom profile.
  std::array<FanEcho, 45> slope{};
  for (int i = 0; i < 45; ++i) {
    const double el = (i - 22) * std::numbers::pi / 180.0 + 0.17;
    // ground z = -10 + 0.5 x (rising 27 deg): the ray z = x tan(el) meets it at x = 10/(0.5 - tan)
    const double x = 10.0 / (0.5 - std::tan(el));
    if (x > 0 && x < 45) slope[i] = {true, x, x * std::tan(el)};
  }
  ASSERT_TRUE(slope[22].echo);
  ASSERT_GT(slope[22].up_m, 0.0);
  EXPECT_TRUE(fls_beam_sees_bottom(slope, 22, kFive, 5.0, true));
  // Pitched 25 deg up under a level ceiling 8 m above, deep water below: the echo above is
  // not anchored by any bottom echo: ice, not bottom.
  const auto ice = fan_over(0.44, 0.0, 8.0);
  ASSERT_TRUE(ice[22].echo);
  EXPECT_FALSE(fls_beam_sees_bottom(ice, 22, kFive, 5.0, false));
  // Ground 6 m below and a keel 3 m above, nose 10 deg up: the lowest beams see the ground
  // 28 m ahead, the centre beam the keel at 17 m: an overhang, not bottom, even with the
  // altimeter's bottom echo.
  const auto both = fan_over(0.17, 6.0, 3.0);
  ASSERT_TRUE(both[0].echo && both[22].echo);
  EXPECT_FALSE(fls_beam_sees_bottom(both, 22, kFive, 5.0, true));
  EXPECT_FALSE(fls_beam_sees_bottom(std::array<FanEcho, 45>{}, 22, kFive, 5.0, true));  // no echo
}

TEST(Navigation, FaultsJumpDriftBiasAndFreezeOverTheirWindows) {
  using auvsil::faults::Fault;
  using auvsil::faults::Kind;
  auvsil::faults::Schedule sched;
  auto add = [&](const char* target, Kind kind, double v, double v2, double start, double dur) {
    Fault f;
    f.target = target;
    f.kind = kind;
    f.value = v;
    f.value2 = v2;
    f.start_us = static_cast<int64_t>(start * 1e6);
    f.duration_s = dur;
    ASSERT_EQ(auvsil::faults::check(f), "");
    sched.add(f);
  };
  add("nav_position", Kind::kBias, 10.0, -5.0, 1.0, 1.0);  // a jump for 1 s
  add("nav_position", Kind::kDrift, 0.5, 0.0, 3.0, 0.0);   // 0.5 m/s north from 3 s
  add("nav_heading", Kind::kBias, 0.1, 0.0, 1.0, 1.0);
  add("nav_depth", Kind::kDrift, -0.2, 0.0, 1.0, 1.0);
  add("nav", Kind::kFreeze, 0.0, 0.0, 6.0, 1.0);
  NavigationFaults nf;
  NavState truth;
  truth.north_m = 100.0;
  truth.depth_m = 50.0;
  truth.yaw_rad = 3.1;
  auto at = [&](double t) {
    NavState s = truth;
    s.north_m += 2.0 * t;  // moving north at 2 m/s
    s.t_s = t;
    return nf.apply(sched, static_cast<int64_t>(std::llround(t * 1e6)), s);
  };
  EXPECT_DOUBLE_EQ(at(0.5).north_m, 101.0);
  NavState e = at(1.5);
  EXPECT_DOUBLE_EQ(e.north_m, 113.0);
  EXPECT_DOUBLE_EQ(e.east_m, -5.0);
  EXPECT_NEAR(e.yaw_rad, 3.2 - 2 * std::numbers::pi, 1e-12);  // wrapped
  EXPECT_NEAR(e.depth_m, 50.0 - 0.1, 1e-12);
  e = at(2.5);
  EXPECT_DOUBLE_EQ(e.north_m, 105.0);  // all of them over
  EXPECT_DOUBLE_EQ(e.yaw_rad, 3.1);
  EXPECT_DOUBLE_EQ(at(5.0).north_m, 110.0 + 1.0);  // 2 s of drift
  const NavState before = at(5.98);
  for (double t : {6.0, 6.5, 6.98}) {
    e = at(t);
    EXPECT_TRUE(nf.frozen());
    EXPECT_DOUBLE_EQ(e.north_m, before.north_m) << t;  // held
    EXPECT_DOUBLE_EQ(e.t_s, t);
  }
  EXPECT_FALSE(nf.frozen() && at(7.0).north_m == before.north_m);
  // The frozen estimate is told from the estimates alone.
  FrozenEstimateDetector det(2.0, 0.3);
  NavState held = before;
  held.u_mps = 2.0;
  bool frozen = false;
  for (double t = 6.0; t < 7.9; t += 0.02) frozen = det.update(t, held);
  EXPECT_FALSE(frozen);
  for (double t = 8.0; t < 8.1; t += 0.02) frozen = det.update(t, held);
  EXPECT_TRUE(frozen);
  held.north_m += 0.01;
  EXPECT_FALSE(det.update(8.2, held));
}

// ---------------------------------------------------------------- bottom follower on noisy ranges
TEST(AltitudeTracker, KalataGainsAndLimits) {
  // lambda = 0.5 * 0.01 / 0.2 = 0.025: alpha ~ 0.20, beta ~ 0.022.
  const AlphaBeta k = altitude_tracker_gains(0.2, 0.5, 0.1);
  EXPECT_NEAR(k.alpha, 0.200, 0.002);
  EXPECT_NEAR(k.beta, 0.0223, 0.0005);
  EXPECT_NEAR(k.beta, 2 * (2 - k.alpha) - 4 * std::sqrt(1 - k.alpha), 1e-12);  // Kalata
  // Less noise: the tracker trusts the measurement more; no noise: h raw.
  EXPECT_GT(altitude_tracker_gains(0.02, 0.5, 0.1).alpha, k.alpha);
  EXPECT_EQ(altitude_tracker_gains(0.0, 0.5, 0.1).alpha, 1.0);
}

namespace {
// Altitude rate estimates over a descent at 0.5 m/s with seeded range noise of sigma 0.2 m.
std::vector<double> rate_estimates(const BottomFollowerConfig& cfg, double step_at_s = -1.0) {
  BottomFollower bf(cfg, test_gains());
  NavState s;
  s.u_mps = 2;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.2);
  std::vector<double> rates;
  for (int k = 0; k < 600; ++k) {
    const double t = 0.1 * k;
    double h = 40.0 - 0.5 * t + gauss(rng);
    if (step_at_s >= 0 && t >= step_at_s) h -= 15.0;  // over a cliff edge: 15 m less
    AltimeterReading r = reading(h, -1);
    r.t_s = t;
    bf.measure(r, s);
    rates.push_back(bf.altitude_rate_mps());
  }
  return rates;
}
double rms_error(const std::vector<double>& v, size_t from, double truth) {
  double s = 0.0;
  for (size_t i = from; i < v.size(); ++i) s += (v[i] - truth) * (v[i] - truth);
  return std::sqrt(s / static_cast<double>(v.size() - from));
}
}  // namespace

TEST(AltitudeTracker, RateNoiseFallsFivefoldAndACliffRestartsIt) {
  BottomFollowerConfig thesis, tracked;
  tracked.altitude_noise_sigma_m = 0.2;
  const double raw = rms_error(rate_estimates(thesis), 100, -0.5);
  const double filt = rms_error(rate_estimates(tracked), 100, -0.5);
  // Seen: 0.34 m/s by differentiation (derivative_filter_s 0.5), 0.07 m/s tracked.
  EXPECT_GT(raw, 0.25);
  EXPECT_LT(filt, 0.1);
  EXPECT_LT(filt, 0.3 * raw);
  // A 15 m step is not smoothed into a fast fall: the tracker restarts on it.
  const std::vector<double> cliff = rate_estimates(tracked, 30.0);
  for (size_t i = 300; i < 320; ++i) EXPECT_GT(cliff[i], -2.0) << i;
  double late = 0.0;
  for (size_t i = 400; i < cliff.size(); ++i)
    late += cliff[i] / static_cast<double>(cliff.size() - 400);
  EXPECT_NEAR(late, -0.5, 0.1);  // and tracks the descent again
}

TEST(BottomFollower, ADropoutKeepsTheNoReturnDiveLimit) {
  BottomFollower bf(BottomFollowerConfig{}, test_gains());
  NavState s;
  s.u_mps = 2;
  AltimeterReading none;
  none.vertical_no_return = true;
  none.max_range_m = 50.0;
  none.t_s = 0.0;
  bf.measure(none, s);
  ASSERT_TRUE(bf.no_return());
  const double limited = bf.pitch_ref(s, 20.0, 0.0);
  EXPECT_NEAR(limited, -20 * kDeg, 1e-9);  // no_return_dive_deg
  AltimeterReading dropout;                // neither an echo nor "no echo": invalid
  dropout.t_s = 0.1;
  bf.measure(dropout, s);
  EXPECT_TRUE(bf.no_return());
  EXPECT_NEAR(bf.pitch_ref(s, 20.0, 0.1), limited, 1e-9);
  // An echo ends it.
  AltimeterReading echo = reading(45.0, -1);
  echo.t_s = 0.2;
  bf.measure(echo, s);
  EXPECT_FALSE(bf.no_return());
}

// Found by fuzzing (test/fuzz/crashes/messages): an absurd but finite vehicle state on
// STATE_TRUTH went through the navigation sensors into the aided navigation, and the fin
// gains scheduled on u = -2e169 m/s made the fin moment matrix infinite: the allocation threw
// and gnc's step failed. The scheduling speed now stays in [min, max]_schedule_speed_mps.
TEST(Autopilot, AnAbsurdSpeedEstimateNeverBreaksTheAllocation) {
  for (auto kind : {AutopilotKind::kLqRudder, AutopilotKind::kLqTorqueAlloc,
                    AutopilotKind::kLqIntegralRoll, AutopilotKind::kFeedbackLinearization}) {
    for (double u : {-2.1451218465358022e+169, 1e300, std::nan(""), 0.0}) {
      Autopilot ap(ap_config(kind), vehicle());
      NavState s;
      s.u_mps = u;
      s.v_mps = 1955225370.0;
      s.w_mps = 6.4e288;
      s.roll_rad = 2.2e256;
      s.yaw_rad = 1.4e161;
      s.r_radps = 4.3e-4;
      AttitudeRef ref;
      ActuatorDemand d;
      ASSERT_NO_THROW(d = ap.step(s, ref, 0.02)) << to_string(kind) << " u=" << u;
      for (double f : d.fin_rad) {
        EXPECT_TRUE(std::isfinite(f)) << to_string(kind);
        EXPECT_LE(std::abs(f), vehicle().fin_max_rad + 1e-12) << to_string(kind);
      }
    }
  }
}
