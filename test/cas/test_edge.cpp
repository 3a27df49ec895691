// Edge follower (thesis 10.3): pole placement, law 10.3.1, closed loop along a wall, end.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "auvsil/cas/edge_follower.hpp"
#include "auvsil/cas/waypoint_check.hpp"
#include "auvsil/math/rotation.hpp"
#include "synthetic.hpp"

namespace auvsil::cas {
namespace {

using test::kDeg;
const std::array<bool, kFlsBeams> kNoIce{};

TEST(EdgeGains, PolePlacementOnTheYawModel) {
  CasParams p;
  const EdgeGains g = edge_gains(p, 2.05);
  const auto a = edge_closed_loop(p, g, 2.05);
  Eigen::Matrix3d A;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) A(i, j) = a[i][j];
  Eigen::Vector3cd ev = A.eigenvalues();
  std::vector<double> re;
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(ev(i).imag(), 0.0, 1e-3);
    re.push_back(ev(i).real());
  }
  std::sort(re.begin(), re.end());
  const double k = p.heading_kp_nm_per_rad / p.yaw_inertia_kgm2;
  const double wo = std::sqrt(k) / p.edge_time_constant_ratio;
  const double aa = (p.yaw_damping_nms + p.heading_kd_nms_per_rad) / p.yaw_inertia_kgm2;
  EXPECT_NEAR(re[0], -(aa - 2 * wo), 1e-6);
  EXPECT_NEAR(re[1], -wo, 1e-3);  // double pole: numerically split
  EXPECT_NEAR(re[2], -wo, 1e-3);
  EXPECT_GT(g.lp_rad_per_m, 0.0);
  EXPECT_GT(1.0 + g.ld, 0.0);
  // A heading loop with no damping at all cannot host an 8x slower outer loop: error.
  CasParams bad = p;
  bad.yaw_damping_nms = 0;
  bad.heading_kd_nms_per_rad = 0;
  EXPECT_THROW(edge_gains(bad, 2.05), ParamError);
}

TEST(EdgeLaw, SignsOfLaw10_3_1) {
  CasParams p;
  const EdgeGains g = edge_gains(p, 2.05);
  const double nan = std::nan("");
  // At the reference distance, parallel: keep the heading.
  EXPECT_NEAR(edge_law(1.0, Side::kStarboard, 20, 0, nan, 2.05, g, p), 1.0, 1e-12);
  // Starboard manoeuvre (obstacle to port) too far from the edge: turn to port, towards it.
  EXPECT_LT(edge_law(1.0, Side::kStarboard, 35, 0, nan, 2.05, g, p), 1.0);
  EXPECT_GT(edge_law(1.0, Side::kPort, 35, 0, nan, 2.05, g, p), 1.0);
  // Too close: away.
  EXPECT_GT(edge_law(1.0, Side::kStarboard, 12, 0, nan, 2.05, g, p), 1.0);
  // Feedforward of the edge angle: turn away by it (figure 10.2).
  EXPECT_NEAR(edge_law(1.0, Side::kStarboard, 20, 0, 30 * kDeg, 2.05, g, p), 1.0 + 30 * kDeg,
              1e-12);
  // Saturated at the configured heading offset.
  EXPECT_NEAR(edge_law(1.0, Side::kStarboard, 20, 0, 150 * kDeg, 2.05, g, p), 1.0 + 90 * kDeg,
              1e-12);
  // Towards the obstacle no more than edge_max_toward_offset_deg (the blind sector between
  // the FLS ahead and the side-scans abeam): far out and the edge receding (2 m/s opening),
  // the thesis law turns in by 35 deg; limited, 5 deg, on both sides. Away is not limited.
  EXPECT_LT(edge_law(1.0, Side::kStarboard, 60, 1.5, nan, 2.05, g, p), 1.0 - 30 * kDeg);
  p.edge_max_toward_offset_rad = 5 * kDeg;
  EXPECT_NEAR(edge_law(1.0, Side::kStarboard, 60, 1.5, nan, 2.05, g, p), 1.0 - 5 * kDeg, 1e-12);
  EXPECT_NEAR(edge_law(1.0, Side::kPort, 60, 1.5, nan, 2.05, g, p), 1.0 + 5 * kDeg, 1e-12);
  EXPECT_NEAR(edge_law(1.0, Side::kStarboard, 20, 0, 150 * kDeg, 2.05, g, p), 1.0 + 90 * kDeg,
              1e-12);
  EXPECT_NEAR(edge_law(1.0, Side::kStarboard, 21, 0, nan, 2.05, g, p), 1.0 + -g.lp_rad_per_m * 1.0,
              1e-12);  // inside the limit: law 10.3.1 as it is
}

TEST(EdgeMeasure, FeedforwardFromSideScanAndLowerFls) {
  CasParams p;
  const VehicleState s = test::level_state(45);
  SonarFrame f = test::open_water_frame(0);
  f.sss_port = {25, 1};
  f.fls[5] = {31.0,
              1};  // lower beam, ~ -17.4 deg: ~9.4 m below the vehicle, shallower than 45 + 20
  f.fls[40] = {30.0, 1};  // upper beam: not used for the feedforward
  const SonarMeasurements m = preprocess_sonar(f, s, 50'000, p);
  const EdgeMeasurement e = edge_measure(m, s, kNoIce, Side::kStarboard, 20.0, p);
  ASSERT_TRUE(e.side_valid);
  EXPECT_DOUBLE_EQ(e.side_range_m, 25.0);
  ASSERT_TRUE(e.ff_valid);
  const double el = (-22.5 + 45.0 * 5 / 44) * kDeg;
  EXPECT_NEAR(e.ahead_forward_m, 2.2 + 31 * std::cos(el), 1e-6);
  EXPECT_NEAR(e.ff_angle_rad, std::atan2(25.0, 2.2 + 31 * std::cos(el)), 1e-9);
  // The same echo deeper than depth + desired altitude is not an obstacle.
  const EdgeMeasurement deep = edge_measure(m, s, kNoIce, Side::kStarboard, 5.0, p);
  EXPECT_FALSE(deep.ff_valid);
  // Port manoeuvre: the obstacle is to starboard, whose side-scan sees nothing.
  const EdgeMeasurement other = edge_measure(m, s, kNoIce, Side::kPort, 20.0, p);
  EXPECT_DOUBLE_EQ(other.side_range_m, 50.0);
}

// A starboard edge follower on a long leg north (waypoint 1 at 5 km, leg altitude 20 m).
void start_on_long_leg(EdgeFollower& ef, GuidanceInput& g, const CasParams& p) {
  g.waypoint_index = 1;
  g.leg_end_north_m = 5000;
  g.altitude_ref_m = 20;
  ef.start(Side::kStarboard, g, 0.0, p, 2.05);
}

// The heading loop of the design model, J r_dot = Kp (psi_ref - psi) - (D + Kd) r, moving the
// vehicle at 2.05 m/s for 0.1 s; optionally the yaw rate saturates at full rudder and lags.
struct HeadingLoop {
  double yaw = 0.0, r = 0.0, r_lag = 0.0;
  bool saturate = false;
  double lag_s = 0.0;
  template <class OnStep>
  void run(const CasParams& p, double psi_ref, VehicleState& s, OnStep on_step) {
    for (int k = 0; k < 10; ++k) {
      const double dt = 0.01;
      r += (p.heading_kp_nm_per_rad * (psi_ref - yaw) -
            (p.yaw_damping_nms + p.heading_kd_nms_per_rad) * r) /
           p.yaw_inertia_kgm2 * dt;
      if (saturate) r = std::clamp(r, -p.max_yaw_rate_radps, p.max_yaw_rate_radps);
      r_lag += lag_s > 0 ? (r - r_lag) * dt / lag_s : r - r_lag;
      yaw += r_lag * dt;
      s.north_m += 2.05 * std::cos(yaw) * dt;
      s.east_m += 2.05 * std::sin(yaw) * dt;
      on_step();
    }
    s.yaw_rad = math::wrap_pi(yaw);
  }
};

// Closed loop along a straight wall to port with the heading loop of the design model.
TEST(EdgeFollower, ConvergesToTheReferenceDistanceAlongAWall) {
  CasParams p;
  EdgeFollower ef;
  GuidanceInput g;
  start_on_long_leg(ef, g, p);
  VehicleState s = test::level_state(45);
  const double wall_east = -40.0;  // 40 m to port
  double min_d = 1e9;
  HeadingLoop loop;
  for (int i = 1; i <= 4000; ++i) {  // 400 s
    const double t = 0.1 * i;
    SonarFrame f = test::open_water_frame(static_cast<int64_t>(t * 1e6) - 50'000);
    const double d = s.east_m - wall_east;
    f.sss_port = {std::min(50.0, d), static_cast<int8_t>(d < 50 ? 1 : 0)};
    const SonarMeasurements m = preprocess_sonar(f, s, static_cast<int64_t>(t * 1e6), p);
    g.cross_track_m = s.east_m;
    g.along_track_m = s.north_m;
    const double psi_ref = ef.step(m, s, loop.yaw, g, kNoIce, t, p);
    if (t > 150) min_d = std::min(min_d, d);
    loop.run(p, psi_ref, s, [] {});
  }
  EXPECT_NEAR(s.east_m - wall_east, 20.0, 1.0);
  EXPECT_GT(min_d, 17.0);  // no large overshoot towards the wall
  EXPECT_NEAR(math::wrap_pi(loop.yaw), 0.0, 3 * kDeg);
}

TEST(EdgeGuard, SteepestApproachFromTheTurnRadius) {
  CasParams p;
  const double u = 2.05, radius = u / p.max_yaw_rate_radps, lag = u * p.edge_turn_lag_s;
  EXPECT_EQ(edge_max_approach_rad(15.0, u, p), 0.0);  // at critical + margin: no approach
  EXPECT_EQ(edge_max_approach_rad(10.0, u, p), 0.0);
  EXPECT_NEAR(edge_max_approach_rad(1000.0, u, p), 90 * kDeg, 1e-12);
  for (double d : {16.0, 20.0, 25.0, 35.0}) {
    const double a = edge_max_approach_rad(d, u, p);
    EXPECT_NEAR(radius * (1 - std::cos(a)) + lag * std::sin(a), d - 15.0, 1e-6) << d;
  }
  EXPECT_LT(edge_max_approach_rad(20.0, u, p), edge_max_approach_rad(25.0, u, p));
  // The edge line of figure 10.2: side-scan 16 m abeam, echo 12 m ahead.
  EdgeMeasurement e;
  e.side_valid = e.ff_valid = true;
  e.side_range_m = 16.0;
  e.ahead_forward_m = 12.0;
  double d_perp = 0, angle = 0;
  ASSERT_TRUE(edge_approach(e, 0.0, u, d_perp, angle));
  EXPECT_NEAR(d_perp, 16.0 * 12.0 / 20.0, 1e-12);
  EXPECT_NEAR(angle, std::atan2(16.0, 12.0), 1e-12);
  // Without an echo ahead: from the closing rate; opening or parallel: no approach.
  e.ff_valid = false;
  ASSERT_TRUE(edge_approach(e, -1.0, u, d_perp, angle));
  EXPECT_NEAR(angle, std::asin(1.0 / u), 1e-12);
  EXPECT_NEAR(d_perp, 16.0 * std::cos(angle), 1e-12);
  EXPECT_FALSE(edge_approach(e, 0.5, u, d_perp, angle));
}

// Closed loop: edge following starts 50 m short of a wall straight ahead (the vertical
// obstacle of 11.4 after the reflexive climbs), with a heading loop whose yaw rate lags.
// Law 10.3.1 alone turns too late and comes within 10 m; the approach guard keeps the
// critical distance and most of the margin.
double least_distance_to_wall_ahead(bool guard, double wall_north = 50.0, double lag_s = 0.0) {
  CasParams p;
  p.edge_approach_guard = guard;
  EdgeFollower ef;
  GuidanceInput g;
  start_on_long_leg(ef, g, p);
  const test::Solid wall = [&](double n, double, double) { return n >= wall_north; };
  test::SyntheticSonar sonar;
  sonar.step_m = 0.02;
  VehicleState s = test::level_state(45);
  double least = 1e9;
  HeadingLoop loop;
  loop.saturate = true;
  loop.lag_s = lag_s;
  bool guarded = false;
  for (int i = 1; i <= 900; ++i) {  // 90 s
    const double t = 0.1 * i;
    const SonarFrame f = sonar.frame(wall, s, static_cast<int64_t>(t * 1e6) - 50'000);
    const SonarMeasurements m = preprocess_sonar(f, s, static_cast<int64_t>(t * 1e6), p);
    g.cross_track_m = s.east_m;
    g.along_track_m = s.north_m;
    const double psi_ref = ef.step(m, s, loop.yaw, g, kNoIce, t, p);
    guarded = guarded || ef.guard_active();
    loop.run(p, psi_ref, s, [&] { least = std::min(least, wall_north - s.north_m); });
  }
  EXPECT_EQ(guarded, guard);
  EXPECT_NEAR(math::wrap_pi(loop.yaw), 90 * kDeg, 15 * kDeg);  // along the wall, to starboard
  return least;
}

TEST(EdgeFollower, ApproachGuardKeepsTheCriticalDistanceFromAWallAhead) {
  // 50 m short of the wall, 2 s of yaw-rate lag (a sweep over 40-50 m and 0-3 s: without
  // the guard -17..4 m, i.e. into the wall, with it 12..15 m).
  EXPECT_LT(least_distance_to_wall_ahead(false, 50.0, 2.0), 10.0);
  EXPECT_GT(least_distance_to_wall_ahead(true, 50.0, 2.0), 13.0);
}

TEST(EdgeFollower, EndsBackOnTheLinePastTheObstacle) {
  CasParams p;
  EdgeFollower ef;
  GuidanceInput g;
  g.waypoint_index = 2;
  g.leg_end_north_m = 1000;
  g.along_track_m = 100;
  ef.start(Side::kStarboard, g, 0.0, p, 2.05);
  const VehicleState s = test::level_state(45);
  const SonarMeasurements m = preprocess_sonar(test::open_water_frame(0), s, 50'000, p);
  auto at = [&](double t, double xte, double along) {
    g.cross_track_m = xte;
    g.along_track_m = along;
    ef.step(m, s, 0.0, g, kNoIce, t, p);
    return ef.finished();
  };
  EXPECT_FALSE(at(1, 0.5, 101));    // on the line at the start: not yet left it
  EXPECT_FALSE(at(10, 12.0, 110));  // out on the starboard side
  EXPECT_FALSE(at(15, 1.0, 130));   // back, but before the minimum duration
  EXPECT_TRUE(at(25, 1.5, 150));    // back on the line past the obstacle
  EdgeFollower ef2;
  g.along_track_m = 100;
  ef2.start(Side::kStarboard, g, 0.0, p, 2.05);
  g.waypoint_index = 3;  // the leg changed (waypoint reached), nothing alongside: done
  ef2.step(m, s, 0.0, g, kNoIce, 1.0, p);
  EXPECT_TRUE(ef2.finished());
  // The leg changed with nothing alongside but the vehicle 30 m out on the manoeuvre side of
  // the new line (a current set it wide of the edge): the line lies across the obstacle's
  // side, so it goes on (re-anchored) rather than hand the guidance a blind crossing; 30 m
  // out on the other side it hands back.
  for (const double xte_m : {30.0, -30.0}) {
    EdgeFollower wide;
    g.waypoint_index = 2;
    g.along_track_m = 100;
    wide.start(Side::kStarboard, g, 0.0, p, 2.05);
    g.waypoint_index = 3;
    g.cross_track_m = xte_m;
    wide.step(m, s, 0.0, g, kNoIce, 1.0, p);
    EXPECT_EQ(wide.finished(), xte_m < 0) << xte_m;
    EXPECT_EQ(wide.legs_changed(), xte_m > 0 ? 1 : 0) << xte_m;
  }
  g.cross_track_m = 1.5;
  // A new leg with the edge still alongside (a waypoint passed round the obstacle, 11.4): go
  // on round it and end on the new leg's line.
  EdgeFollower ef3;
  g.waypoint_index = 2;
  g.along_track_m = 100;
  ef3.start(Side::kStarboard, g, 0.0, p, 2.05);
  SonarFrame wall = test::open_water_frame(0);
  wall.sss_port = {22.0, 1};
  const SonarMeasurements alongside = preprocess_sonar(wall, s, 50'000, p);
  g.waypoint_index = 3;
  g.cross_track_m = 60;
  g.along_track_m = 0;
  ef3.step(alongside, s, 0.0, g, kNoIce, 30.0, p);
  EXPECT_FALSE(ef3.finished());
  EXPECT_EQ(ef3.legs_changed(), 1);
  g.cross_track_m = 20;
  g.along_track_m = 40;
  ef3.step(alongside, s, 0.0, g, kNoIce, 50.0, p);
  EXPECT_FALSE(ef3.finished());
  g.cross_track_m = 1.0;
  g.along_track_m = 90;
  ef3.step(m, s, 0.0, g, kNoIce, 80.0, p);
  EXPECT_TRUE(ef3.finished());
}

TEST(UnreachableWaypoint, WindingRoundTheWaypointOrRejoiningBeyondIt) {
  GuidanceInput g;
  g.waypoint_index = 4;
  g.leg_start_north_m = -300;
  g.leg_end_north_m = 0;
  g.leg_end_east_m = 0;
  VehicleState s;
  UnreachableWaypointCheck chk;
  chk.start(g);
  bool declared = false;
  int steps = 0;
  for (double a = 0; a < 2.2 * M_PI && !declared; a += 0.02, ++steps) {  // circling at 60 m
    s.north_m = -60 * std::cos(a);
    s.east_m = 60 * std::sin(a);
    declared = chk.update(g, s, false, 1.0);
  }
  EXPECT_TRUE(declared);
  EXPECT_NEAR(std::abs(chk.winding_rad()), 2 * M_PI, 0.05);
  EXPECT_NE(chk.reason().find("waypoint 4 unreachable"), std::string::npos);
  // Passing by on one side never winds a full turn.
  UnreachableWaypointCheck pass;
  pass.start(g);
  bool any = false;
  for (double n = -300; n < 300; n += 1) {
    s.north_m = n;
    s.east_m = 40;
    g.along_track_m = n + 300;
    any |= pass.update(g, s, false, 1.0);
  }
  EXPECT_FALSE(any);
  // Back on the line beyond the waypoint without reaching it.
  UnreachableWaypointCheck beyond;
  beyond.start(g);
  s.north_m = 25;
  s.east_m = 0;
  g.along_track_m = 325;
  EXPECT_TRUE(beyond.update(g, s, true, 1.0));
  g.along_track_m = 250;
  UnreachableWaypointCheck before;
  before.start(g);
  EXPECT_FALSE(before.update(g, s, true, 1.0));
}

}  // namespace
}  // namespace auvsil::cas
