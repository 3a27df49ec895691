// Navigation sensor emulator: error statistics against the datasheet figures,
// DVL bottom lock and dropouts, faults, config validation.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>

#include "auvsil/math/rotation.hpp"
#include "auvsil/runtime/errors.hpp"
#include "auvsil/sensors/nav_sensors.hpp"
#include "auvsil/vehicle/nav_sensors_config.hpp"

using namespace auvsil::sensors;
using auvsil::world::AscGrid;
using auvsil::world::World;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

NavSensorSpec repo_spec() {
  return load_nav_sensor_spec(std::string(AUVSIL_SOURCE_DIR) + "/config/sensors/navigation.yaml");
}

NavTruth level(int64_t t_us, double depth_m, double u_mps = 2.0) {
  NavTruth t;
  t.utime_us = t_us;
  t.position_ned_m = {0.2 * 1e-6 * static_cast<double>(t_us), 0.0, depth_m};
  t.velocity_body_mps = {u_mps, 0.0, 0.0};
  return t;
}

// A plane bottom rising to the north at slope_deg, 100 m deep at north 0.
World sloped(double slope_deg) {
  AscGrid g;
  g.ncols = g.nrows = 201;
  g.cell_m = 5.0;
  g.xll_east_m = -500.0 - 2.5;
  g.yll_north_m = -500.0 - 2.5;
  g.data.resize(201 * 201);
  for (int r = 0; r < 201; ++r) {
    const double north = g.yll_north_m + 2.5 + (200 - r) * 5.0;
    for (int c = 0; c < 201; ++c)
      g.data[static_cast<size_t>(r) * 201 + c] = -100.0 + std::tan(slope_deg * kDeg) * north;
  }
  return World(g);
}

}  // namespace

TEST(NavSensorsConfig, RepoFileLoadsWithDatasheetFigures) {
  const NavSensorSpec s = repo_spec();
  // HG9900 class: ARW 0.002 deg/sqrt(h), bias 0.003 deg/h; converted to SI once, at load.
  EXPECT_NEAR(s.imu.gyro_arw_rad_per_sqrt_s, 0.002 * kDeg / 60.0, 1e-12);
  EXPECT_NEAR(s.imu.gyro_bias_sigma_radps, 0.003 * kDeg / 3600.0, 1e-15);
  EXPECT_NEAR(s.imu.accel_bias_sigma_mps2, 25e-6 * kNavGravityMps2, 1e-12);
  EXPECT_NEAR(s.dvl.beam_angle_rad, 30.0 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(s.dvl.max_altitude_m, 90.0);
  EXPECT_NEAR(s.attitude.heading_noise_sigma_rad, 0.05 * kDeg, 1e-12);
}

TEST(NavSensorsConfig, BadValuesAreRefusedNamingFileAndKey) {
  const std::string path = ::testing::TempDir() + "/nav_bad.yaml";
  auto refused = [&](const YAML::Node& over, const std::string& key) {
    try {
      load_nav_sensor_spec(std::string(AUVSIL_SOURCE_DIR) + "/config/sensors/navigation.yaml",
                           over);
      ADD_FAILURE() << "accepted: " << key;
    } catch (const auvsil::runtime::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("navigation.yaml"), std::string::npos) << e.what();
    }
  };
  refused(YAML::Load("{dvl: {noise_sigma_mps: -0.1}}"), "noise_sigma_mps");
  refused(YAML::Load("{dvl: {min_altitude_m: 95}}"), "max_altitude_m");
  refused(YAML::Load("{imu: {gyro: {angle_random_walk_deg_per_sqrt_h: .nan}}}"),
          "angle_random_walk");
  refused(YAML::Load("{depth: {bias_sigma: 0.1}}"), "bias_sigma");  // unknown key
}

TEST(NavSensors, NoiseFreeImuMeasuresRateAndSpecificForceExactly) {
  NavSensorSpec spec;  // all errors zero
  NavSensors s(spec, 1);
  NavTruth a = level(0, 50.0), b = level(20000, 50.0);
  a.euler_rad = {0.1, -0.05, 0.3};
  b.euler_rad = a.euler_rad;
  b.euler_rad.z() += 0.02 * 0.1;  // 0.1 rad/s of yaw over 20 ms
  b.velocity_body_mps = {2.02, 0.0, 0.0};
  const auto out = s.imu(a, b);
  ASSERT_EQ(out[0].end_utime_us, 10000);
  ASSERT_EQ(out[1].end_utime_us, 20000);
  EXPECT_DOUBLE_EQ(out[0].period_s, 0.01);
  // The body rate of a pure yaw change: R^T e_z * 0.1 (a rotation about NED z).
  const Eigen::Matrix3d r = auvsil::math::rotation_body_to_ned(0.1, -0.05, 0.3);
  const Vector3d w_expect = r.transpose() * Vector3d(0, 0, 0.1);
  EXPECT_LT((out[0].angular_rate_radps - w_expect).norm(), 1e-5);
  // At rest in the NED frame apart from the velocity change, f = R^T (a - g).
  const Eigen::Matrix3d r1 = auvsil::math::rotation_body_to_ned(0.1, -0.05, 0.3 + 0.002);
  const Vector3d a_ned = (r1 * b.velocity_body_mps - r * a.velocity_body_mps) / 0.02;
  const Vector3d f_ned = a_ned - Vector3d(0, 0, kNavGravityMps2);
  EXPECT_LT((r * out[0].specific_force_mps2 - f_ned).norm(), 2e-3);
  EXPECT_NEAR(out[0].specific_force_mps2.norm(), f_ned.norm(), 1e-9);
}

TEST(NavSensors, ImuWhiteNoiseAndBiasFollowTheSpec) {
  NavSensorSpec spec;
  spec.imu.gyro_arw_rad_per_sqrt_s = 1e-4;
  spec.imu.gyro_bias_sigma_radps = 1e-3;
  spec.imu.accel_vrw_mps_per_sqrt_s = 1e-3;
  NavSensors s(spec, 7);
  const Vector3d bias = s.errors().gyro_bias_radps;
  EXPECT_GT(bias.norm(), 0.0);
  double sum = 0.0, sum2 = 0.0, fsum2 = 0.0;
  const int n = 20000;
  for (int k = 0; k < n / 2; ++k) {
    const auto out = s.imu(level(20000 * k, 50.0), level(20000 * (k + 1), 50.0));
    for (const auto& o : out) {
      const double x = o.angular_rate_radps.x() - bias.x();
      sum += x;
      sum2 += x * x;
      const double fz = o.specific_force_mps2.z() + kNavGravityMps2;
      fsum2 += fz * fz;
    }
  }
  // Rate noise sigma = ARW / sqrt(0.01 s) = 1e-3 rad/s; accel 1e-3 / sqrt(0.01) = 0.01 m/s^2.
  EXPECT_NEAR(std::sqrt(sum2 / n), 1e-3, 3e-5);
  EXPECT_NEAR(sum / n, 0.0, 3e-5);
  EXPECT_NEAR(std::sqrt(fsum2 / n), 1e-2, 3e-4);
  // Same seed, same errors; another seed, other errors.
  EXPECT_EQ(NavSensors(spec, 7).errors().gyro_bias_radps, bias);
  EXPECT_NE(NavSensors(spec, 8).errors().gyro_bias_radps, bias);
}

TEST(NavSensors, DvlLocksOnlyWithinItsAltitudeRange) {
  NavSensorSpec spec = repo_spec();
  spec.dvl.ping_loss_probability = 0.0;
  spec.dvl.scale_error_sigma = 0.0;
  NavSensors s(spec, 3);
  const World flat = World::flat(200.0);
  // Altitude 50 m (DVL 0.3 m below the origin): lock, the mount point's velocity.
  NavTruth t = level(0, 150.0);
  t.rate_body_radps = {0.0, 0.0, 0.1};
  DvlReading r = s.dvl(t, flat);
  ASSERT_EQ(r.status, DvlStatus::kBottomLock);
  EXPECT_EQ(r.beams_locked, 4);
  EXPECT_NEAR(r.altitude_m, 200.0 - 150.3, 0.05);
  const Vector3d v = t.velocity_body_mps + t.rate_body_radps.cross(spec.dvl.position_body_m);
  EXPECT_LT((r.velocity_body_mps - v).norm(), 5 * spec.dvl.noise_sigma_mps);
  EXPECT_NEAR(v.y(), -0.1, 1e-12);  // the lever arm 1 m aft: sway at the DVL
  // Above the 90 m range, and closer than 0.7 m: no lock.
  EXPECT_EQ(s.dvl(level(0, 100.0), flat).status, DvlStatus::kNoLock);
  EXPECT_EQ(s.dvl(level(0, 199.5), flat).status, DvlStatus::kNoLock);
  EXPECT_EQ(s.dvl(level(0, 100.0), flat).altitude_m, -1.0);
}

TEST(NavSensors, DvlDropsOutOnSteepSlopesAndUnderManoeuvres) {
  NavSensorSpec spec = repo_spec();
  spec.dvl.ping_loss_probability = 0.0;
  NavSensors s(spec, 3);
  // A 20 deg slope: every beam within 60 deg of the normal: lock.
  EXPECT_EQ(s.dvl(level(0, 60.0), sloped(20.0)).status, DvlStatus::kBottomLock);
  // 75 deg: the beams looking up-slope meet it at grazing incidence: dropout.
  const DvlReading steep = s.dvl(level(0, 60.0), sloped(75.0));
  EXPECT_EQ(steep.status, DvlStatus::kDropout);
  EXPECT_LT(steep.beams_locked, 3);
  // A 30 deg/s turn: dropout.
  NavTruth turn = level(0, 150.0);
  turn.rate_body_radps = {0.0, 0.0, 30.0 * kDeg};
  EXPECT_EQ(s.dvl(turn, World::flat(200.0)).status, DvlStatus::kDropout);
  // Random ping loss at its rate.
  spec.dvl.ping_loss_probability = 0.2;
  NavSensors lossy(spec, 5);
  const World flat = World::flat(200.0);
  int lost = 0;
  for (int k = 0; k < 2000; ++k)
    lost += lossy.dvl(level(0, 150.0), flat).status == DvlStatus::kDropout;
  EXPECT_NEAR(lost / 2000.0, 0.2, 0.03);
}

TEST(NavSensors, DvlWaterTrackIsTheVelocityThroughTheWater) {
  NavSensorSpec spec = repo_spec();
  spec.dvl.ping_loss_probability = 0.0;
  spec.dvl.scale_error_sigma = 0.0;
  NavSensors s(spec, 7);
  const World flat = World::flat(200.0);
  // Heading east at 2 m/s over ground with a 0.5 m/s current from the south-west (north
  // 0.3, east 0.4), yawing at 0.05 rad/s: through the water the DVL moves at
  // v_ground + omega x r - R^T c.
  NavTruth t = level(0, 100.0);  // 100 m above the floor: no bottom lock, water track still
  t.euler_rad = {0.0, 0.0, 90.0 * kDeg};
  t.rate_body_radps = {0.0, 0.0, 0.05};
  t.current_ned_mps = {0.3, 0.4, 0.0};
  const Vector3d want =
      t.velocity_body_mps + t.rate_body_radps.cross(spec.dvl.position_body_m) -
      auvsil::math::rotation_body_to_ned(0.0, 0.0, 90.0 * kDeg).transpose() * t.current_ned_mps;
  EXPECT_NEAR(want.x(), 2.0 - 0.4, 1e-12);   // the current's east part is along the bow
  EXPECT_NEAR(want.y(), 0.3 - 0.05, 1e-12);  // its north part is on the port beam: + sway
  Vector3d sum = Vector3d::Zero(), sq = Vector3d::Zero();
  const int n = 2000;
  for (int i = 0; i < n; ++i) {
    const DvlReading r = s.dvl(t, flat);
    ASSERT_EQ(r.status, DvlStatus::kNoLock);
    ASSERT_TRUE(r.water_track_valid);
    sum += r.water_velocity_body_mps - want;
    sq += (r.water_velocity_body_mps - want).cwiseAbs2();
  }
  const double sigma = spec.dvl.water_track_noise_sigma_mps;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(sum[k] / n, 0.0, 4.0 * sigma / std::sqrt(n));
    EXPECT_NEAR(std::sqrt(sq[k] / n), sigma, 0.1 * sigma);
  }
  // The water track draws from its own stream: the bottom track's noise is the same with
  // or without it.
  NavSensorSpec quiet = spec;
  quiet.dvl.water_track_noise_sigma_mps = 0.0;
  NavSensors a(spec, 9), b(quiet, 9);
  for (int i = 0; i < 20; ++i) {
    const NavTruth low = level(0, 150.0);
    EXPECT_EQ(a.dvl(low, flat).velocity_body_mps, b.dvl(low, flat).velocity_body_mps);
  }
}

TEST(NavSensors, DepthAndHeadingCarryTheirRunBias) {
  NavSensorSpec spec = repo_spec();
  NavSensors s(spec, 11);
  double dsum = 0.0, hsum = 0.0, d2 = 0.0;
  const int n = 5000;
  for (int k = 0; k < n; ++k) {
    NavTruth t = level(100000 * k, 80.0);
    t.euler_rad.z() = 3.1;  // near the wrap
    const DepthReading d = s.depth(t);
    const AttitudeReading a = s.attitude(t);
    ASSERT_TRUE(d.valid && a.valid);
    dsum += d.depth_m - 80.0;
    d2 += std::pow(d.depth_m - 80.0 - s.errors().depth_bias_m, 2);
    hsum += auvsil::math::wrap_pi(a.heading_rad - 3.1);
  }
  EXPECT_NE(s.errors().depth_bias_m, 0.0);
  EXPECT_NEAR(dsum / n, s.errors().depth_bias_m, 1e-3);
  EXPECT_NEAR(std::sqrt(d2 / n), spec.depth.noise_sigma_m, 1e-3);
  EXPECT_NEAR(hsum / n, s.errors().heading_bias_rad, 1e-4);
}

TEST(NavSensors, FaultsReachTheSensors) {
  using auvsil::faults::Fault;
  using auvsil::faults::Kind;
  auvsil::faults::Schedule sch;
  auto add = [&](const char* target, Kind k, double v) {
    Fault f;
    f.target = target;
    f.kind = k;
    f.value = v;
    f.start_us = 1000000;
    f.duration_s = 1.0;
    ASSERT_EQ(auvsil::faults::check(f), "");
    sch.add(f);
  };
  add("dvl", Kind::kDropout, 0.0);
  add("imu_gyro", Kind::kBias, 0.01);
  add("depth_sensor", Kind::kStuck, 12.0);
  add("heading_sensor", Kind::kDropout, 0.0);
  NavSensorSpec spec;
  NavSensors s(spec, 1);
  DvlReading d = s.dvl(level(1500000, 150.0), World::flat(200.0));
  ASSERT_EQ(d.status, DvlStatus::kBottomLock);
  apply_faults(sch, 500000, d);
  EXPECT_EQ(d.status, DvlStatus::kBottomLock);  // before the window
  ASSERT_TRUE(d.water_track_valid);
  apply_faults(sch, 1500000, d);
  EXPECT_EQ(d.status, DvlStatus::kDropout);
  EXPECT_FALSE(d.water_track_valid);  // a lost ping has no water track either
  auto imu = s.imu(level(0, 50.0), level(20000, 50.0));
  apply_faults(sch, 1500000, imu);
  EXPECT_NEAR(imu[1].angular_rate_radps.z(), 0.01, 1e-12);
  DepthReading dep = s.depth(level(0, 50.0));
  apply_faults(sch, 1999999, dep);
  EXPECT_DOUBLE_EQ(dep.depth_m, 12.0);
  AttitudeReading att = s.attitude(level(0, 50.0));
  apply_faults(sch, 2000000, att);  // the window is over
  EXPECT_TRUE(att.valid);
  apply_faults(sch, 1000000, att);
  EXPECT_FALSE(att.valid);
  // Out-of-range values are refused by the checker.
  Fault f;
  f.target = "imu_gyro";
  f.kind = Kind::kBias;
  f.value = 1.0;
  EXPECT_NE(auvsil::faults::check(f).find("rad/s"), std::string::npos);
  f.target = "dvl";
  f.kind = Kind::kStuck;
  EXPECT_NE(auvsil::faults::check(f).find("does not apply"), std::string::npos);
}
