// Current estimate from the DVL's water track (current_estimator.hpp) and the LOS current
// feedforward (guidance.hpp): the estimate against the emulated sensor's pings, its refusals,
// the crab angle's geometry, and the steady cross-track error it removes.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "auvsil/gnc/current_estimator.hpp"
#include "auvsil/gnc/guidance.hpp"
#include "auvsil/math/rotation.hpp"
#include "auvsil/sensors/nav_sensors.hpp"

using namespace auvsil::gnc;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

auvsil::sensors::NavSensorSpec repo_spec() {
  return auvsil::sensors::load_nav_sensor_spec(std::string(AUVSIL_CONFIG_DIR) +
                                               "/sensors/navigation.yaml");
}

// The vehicle turning steadily at 2 m/s through the water in a current: its truth at t_s.
struct Turning {
  double u_mps = 2.0, r_radps = 2.0 * kDeg;
  Vector3d current_ned_mps{0.2, -0.3, 0.0};
  auvsil::sensors::NavTruth at(double t_s) const {
    auvsil::sensors::NavTruth t;
    t.utime_us = static_cast<int64_t>(std::llround(1e6 * t_s));
    const double yaw = r_radps * t_s;
    t.euler_rad = {0.0, 0.0, yaw};
    t.position_ned_m = {0.0, 0.0, 100.0};  // 100 m over a 200 m floor: water track only
    // Over ground: through the water plus the current, in the body frame.
    const Eigen::Matrix3d r_nb = auvsil::math::rotation_body_to_ned(0.0, 0.0, yaw);
    t.velocity_body_mps = Vector3d(u_mps, 0.0, 0.0) + r_nb.transpose() * current_ned_mps;
    t.rate_body_radps = {0.0, 0.0, r_radps};
    t.current_ned_mps = current_ned_mps;
    return t;
  }
};

NavState nav_of(const auvsil::sensors::NavTruth& t) {
  NavState n;
  n.t_s = 1e-6 * static_cast<double>(t.utime_us);
  n.roll_rad = t.euler_rad.x(), n.pitch_rad = t.euler_rad.y(), n.yaw_rad = t.euler_rad.z();
  n.u_mps = t.velocity_body_mps.x(), n.v_mps = t.velocity_body_mps.y();
  n.w_mps = t.velocity_body_mps.z();
  n.p_radps = t.rate_body_radps.x(), n.q_radps = t.rate_body_radps.y();
  n.r_radps = t.rate_body_radps.z();
  return n;
}
}  // namespace

TEST(CurrentEstimator, ConvergesOnTheEmulatedWaterTrackInATurn) {
  auvsil::sensors::NavSensorSpec spec = repo_spec();
  spec.dvl.scale_error_sigma = 0.0;  // a scale error biases the current by s * U (below)
  auvsil::sensors::NavSensors dvl(spec, 11);
  const auvsil::world::World flat = auvsil::world::World::flat(200.0);
  CurrentEstimator est({});
  const Turning v;
  double worst_after_60_s = 0.0;
  int pings = 0;
  for (double t = 0.0; t < 300.0; t += 0.2) {
    const auto truth = v.at(t);
    const auto r = dvl.dvl(truth, flat);
    EXPECT_NE(r.status, auvsil::sensors::DvlStatus::kBottomLock);  // 100 m up: no bottom lock
    if (!r.water_track_valid) continue;
    ++pings;
    ASSERT_TRUE(est.update(t, nav_of(truth), r.water_velocity_body_mps, spec.dvl.position_body_m));
    const CurrentEstimate c = est.at(t);
    ASSERT_TRUE(c.valid);
    if (t > 60.0)
      worst_after_60_s =
          std::max(worst_after_60_s, std::hypot(c.north_mps - 0.2, c.east_mps + 0.3));
  }
  EXPECT_GT(pings, 1400);  // 1 % of pings lost
  // 0.02 m/s per ping through a 30 s low-pass at 5 Hz: 1.2 mm/s (1 sigma) per axis.
  EXPECT_LT(worst_after_60_s, 0.006);
  EXPECT_EQ(est.refused(), 0);
}

TEST(CurrentEstimator, StillWaterGivesNoCurrent) {
  const auvsil::sensors::NavSensorSpec spec = repo_spec();
  auvsil::sensors::NavSensors dvl(spec, 5);
  const auvsil::world::World flat = auvsil::world::World::flat(200.0);
  CurrentEstimator est({});
  Turning v;
  v.current_ned_mps.setZero();
  for (double t = 0.0; t < 120.0; t += 0.2) {
    const auto truth = v.at(t);
    const auto r = dvl.dvl(truth, flat);
    if (r.water_track_valid)
      est.update(t, nav_of(truth), r.water_velocity_body_mps, spec.dvl.position_body_m);
  }
  const CurrentEstimate c = est.at(120.0);
  ASSERT_TRUE(c.valid);
  // The DVL's scale error (0.1 %, drawn) shows as s * U = 2 mm/s along the heading at most.
  EXPECT_LT(std::hypot(c.north_mps, c.east_mps), 0.01);
}

TEST(CurrentEstimator, RefusesBadPingsAndLapsesWithoutWaterTrack) {
  CurrentEstimatorConfig cfg;
  cfg.max_age_s = 10.0;
  CurrentEstimator est(cfg);
  NavState n;
  n.u_mps = 2.0;
  EXPECT_FALSE(est.at(0.0).valid);  // nothing yet
  const Vector3d lever = Vector3d::Zero();
  ASSERT_TRUE(est.update(1.0, n, Vector3d(1.7, 0.0, 0.0), lever));
  EXPECT_NEAR(est.at(1.0).north_mps, 0.3, 1e-12);
  EXPECT_FALSE(est.update(2.0, n, Vector3d(std::nan(""), 0.0, 0.0), lever));
  EXPECT_FALSE(est.update(0.5, n, Vector3d(1.7, 0.0, 0.0), lever));   // time went back
  EXPECT_FALSE(est.update(3.0, n, Vector3d(-2.0, 0.0, 0.0), lever));  // 4 m/s: an outlier
  NavState bad = n;
  bad.yaw_rad = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(est.update(3.0, bad, Vector3d(1.7, 0.0, 0.0), lever));
  EXPECT_EQ(est.refused(), 4);
  EXPECT_EQ(est.accepted(), 1);
  EXPECT_NEAR(est.at(4.0).north_mps, 0.3, 1e-12);  // the refused pings left it as it was
  EXPECT_TRUE(est.at(11.0).valid);
  EXPECT_FALSE(est.at(11.1).valid);  // 10 s without an accepted ping
  EXPECT_THROW(CurrentEstimator({0.0, 3.0, 30.0}), std::invalid_argument);
}

TEST(CurrentFeedforward, CrabAngleGeometry) {
  CurrentInput c;
  c.valid = true;
  c.speed_through_water_mps = 2.0;
  c.east_mps = 0.5;  // from the west, on the beam of a northward course
  EXPECT_NEAR(crab_angle_rad(0.0, c, 1.0), -std::asin(0.25), 1e-12);  // head into it (west)
  EXPECT_NEAR(crab_angle_rad(std::numbers::pi, c, 1.0), std::asin(0.25), 1e-12);
  EXPECT_NEAR(crab_angle_rad(std::numbers::pi / 2, c, 1.0), 0.0, 1e-12);  // along the course
  EXPECT_NEAR(crab_angle_rad(0.0, c, 0.1), -0.1, 1e-12);                  // limited
  c.valid = false;
  EXPECT_EQ(crab_angle_rad(0.0, c, 1.0), 0.0);
  c.valid = true;
  c.speed_through_water_mps = 0.3;  // too slow to crab
  EXPECT_EQ(crab_angle_rad(0.0, c, 1.0), 0.0);
  c.speed_through_water_mps = 2.0;
  c.north_mps = std::nan("");
  EXPECT_EQ(crab_angle_rad(0.0, c, 1.0), 0.0);
}

namespace {
// A point vehicle at 2 m/s through the water whose heading follows the LOS reference with a
// 3 s lag, on a 1 km northward leg across a 0.5 m/s current from the west: the cross-track
// error over the last 500 m.
double steady_cross_track_m(bool feedforward, bool integral) {
  LosConfig cfg;
  cfg.current_feedforward = feedforward;
  cfg.integral = integral;
  LosGuidance los(cfg, 0.0, 0.0, {{1000.0, 0.0, 20.0}});
  double n = 0.0, e = 0.0, yaw = 0.0, worst = 0.0;
  const double u = 2.0, c_e = 0.5, dt = 0.1;
  for (int k = 0; k < 6000 && !los.complete(); ++k) {
    CurrentInput c{0.0, c_e, u, true};
    const LosOutput o = los.update(n, e, yaw, dt, c);
    yaw += dt / 3.0 * (o.yaw_ref_rad - yaw);
    n += dt * u * std::cos(yaw);
    e += dt * (u * std::sin(yaw) + c_e);
    if (n > 500.0 && n < 950.0) worst = std::max(worst, std::abs(e));
  }
  return worst;
}
}  // namespace

TEST(CurrentFeedforward, RemovesTheSteadyCrossTrackErrorOfPlainLos) {
  // Plain LOS must crab asin(0.25) = 14.5 deg through its aiming point: e = m tan(14.5 deg).
  const double plain = steady_cross_track_m(false, false);
  EXPECT_NEAR(plain, 15.0 * std::tan(std::asin(0.25)), 0.3);
  EXPECT_LT(steady_cross_track_m(true, false), 0.05);
  // Integral LOS removes it too, more slowly; with the feedforward it has nothing left.
  EXPECT_LT(steady_cross_track_m(false, true), 0.5);
  EXPECT_LT(steady_cross_track_m(true, true), 0.05);
}
