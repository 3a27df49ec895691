// Aided inertial navigation: the strapdown integration against the IMU emulator,
// filter consistency (NEES, Monte Carlo), covariance growth without DVL and its bound with
// it, and the reactions to bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <Eigen/Geometry>

#include "auvsil/gnc/ains.hpp"
#include "auvsil/gnc/ains_from_spec.hpp"
#include "auvsil/math/rotation.hpp"
#include "auvsil/sensors/nav_sensors.hpp"
#include "auvsil/vehicle/nav_sensors_config.hpp"

using namespace auvsil;
using Eigen::Matrix3d;
using Eigen::Vector3d;
using sensors::NavTruth;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int64_t kTickUs = 20000;

// A lawn-mower-like truth: legs of 100 s joined by 40 s half turns (smooth yaw rate up to
// 7 deg/s), gentle roll, pitch and speed variations; 150 m deep over a 200 m flat bottom.
Vector3d euler_at(double t) {
  double yaw = 0.0;
  for (double start = 100.0; start < t; start += 140.0) {
    const double x = std::min(1.0, (t - start) / 40.0);
    yaw += kPi * 0.5 * (1.0 - std::cos(kPi * x));
  }
  return {0.05 * std::sin(0.2 * t), 0.03 * std::sin(0.13 * t), math::wrap_pi(yaw)};
}
Vector3d body_velocity_at(double t) {
  return {2.0 + 0.1 * std::sin(0.05 * t), 0.05 * std::sin(0.1 * t), 0.02 * std::sin(0.07 * t)};
}
Vector3d ned_velocity_at(double t) {
  const Vector3d e = euler_at(t);
  return math::rotation_body_to_ned(e.x(), e.y(), e.z()) * body_velocity_at(t);
}

// Truth at the 50 Hz ticks for duration_s (position by RK4 on 5 ms steps).
std::vector<NavTruth> trajectory(double duration_s) {
  std::vector<NavTruth> out;
  Vector3d p(0.0, 0.0, 150.0);
  const int n = static_cast<int>(duration_s * 50.0);
  for (int k = 0; k <= n; ++k) {
    const double t = 0.02 * k;
    NavTruth s;
    s.utime_us = kTickUs * k;
    s.position_ned_m = p;
    s.euler_rad = euler_at(t);
    s.velocity_body_mps = body_velocity_at(t);
    out.push_back(s);
    for (int j = 0; j < 4; ++j) {
      const double a = t + 0.005 * j, h = 0.005;
      const Vector3d k1 = ned_velocity_at(a), k2 = ned_velocity_at(a + h / 2),
                     k4 = ned_velocity_at(a + h);
      p += h / 6.0 * (k1 + 4.0 * k2 + k4);
    }
  }
  // Body rates from consecutive attitudes (the DVL's lever arm needs them).
  for (size_t k = 0; k + 1 < out.size(); ++k) {
    const Matrix3d r0 = math::rotation_body_to_ned(out[k].euler_rad.x(), out[k].euler_rad.y(),
                                                   out[k].euler_rad.z());
    const Matrix3d r1 = math::rotation_body_to_ned(
        out[k + 1].euler_rad.x(), out[k + 1].euler_rad.y(), out[k + 1].euler_rad.z());
    const Eigen::AngleAxisd d(r0.transpose() * r1);
    out[k].rate_body_radps = d.angle() * d.axis() / 0.02;
  }
  return out;
}

vehicle::NavSensorSpec repo_spec() {
  return vehicle::load_nav_sensor_spec(std::string(AUVSIL_CONFIG_DIR) + "/sensors/navigation.yaml");
}

// The filter tuned from a sensor spec, as gnc's node does.
gnc::AinsConfig tuned(const vehicle::NavSensorSpec& s) {
  return gnc::ains_config_from_spec(s);
}

Matrix3d rot(const NavTruth& t) {
  return math::rotation_body_to_ned(t.euler_rad.x(), t.euler_rad.y(), t.euler_rad.z());
}

// Error of the filter's position, velocity, attitude (true minus estimated; the attitude
// error about the NED axes) and its 9 x 9 NEES.
Eigen::Matrix<double, 9, 1> pva_error(const gnc::Ains& f, const NavTruth& t) {
  Eigen::Matrix<double, 9, 1> e;
  e.segment<3>(0) = t.position_ned_m - f.state().position_ned_m;
  e.segment<3>(3) = rot(t) * t.velocity_body_mps - f.state().velocity_ned_mps;
  e.segment<3>(6) = gnc::attitude_error_ned(rot(t), f.state().rotation_body_to_ned);
  return e;
}
double nees(const gnc::Ains& f, const NavTruth& t) {
  const auto e = pva_error(f, t);
  const Eigen::Matrix<double, 9, 9> p = f.covariance().topLeftCorner<9, 9>();
  return e.dot(p.ldlt().solve(e));
}

// Chi-square quantile (Wilson-Hilferty; within 1 % for the degrees of freedom used here).
double chi2_quantile(double dof, double z) {
  const double a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3);
}

// One run of the emulator and the filter over the truth. dvl_off: [from, to) s without DVL.
// Calls at(k, filter) after each tick's aiding.
struct NoImuFault {
  void operator()(double, Vector3d&, Vector3d&) const {}
};

template <class At, class ImuFault = NoImuFault>
void fly(const std::vector<NavTruth>& truth, const vehicle::NavSensorSpec& spec, uint64_t seed,
         double dvl_off_from_s, double dvl_off_to_s, At at, ImuFault imu_fault = {}) {
  sensors::NavSensors sens(spec, seed);
  gnc::Ains f(tuned(spec));
  const world::World bottom = world::World::flat(200.0, std::nullopt, 5000.0, 50.0);
  // Start at tick 0: position to the launch sigma, velocity to its sigma, attitude and
  // depth from the sensors (as gnc's node does).
  std::mt19937_64 rng(seed * 31 + 7);
  std::normal_distribution<double> n01;
  const gnc::AinsConfig cfg = tuned(spec);
  const NavTruth& t0 = truth.front();
  const auto att = sens.attitude(t0);
  const auto dep = sens.depth(t0);
  Vector3d p0 = t0.position_ned_m + cfg.initial_position_sigma_m * Vector3d(n01(rng), n01(rng), 0);
  p0.z() = dep.depth_m;
  const Vector3d v0 = rot(t0) * t0.velocity_body_mps +
                      cfg.initial_velocity_sigma_mps * Vector3d(n01(rng), n01(rng), n01(rng));
  f.initialise(0.0, p0, v0, Vector3d(att.roll_rad, att.pitch_rad, att.heading_rad));
  for (size_t k = 1; k < truth.size(); ++k) {
    const double t = 1e-6 * static_cast<double>(truth[k].utime_us);
    for (auto s : sens.imu(truth[k - 1], truth[k])) {
      imu_fault(t, s.angular_rate_radps, s.specific_force_mps2);
      ASSERT_TRUE(f.propagate(s.angular_rate_radps, s.specific_force_mps2, s.period_s));
    }
    if (k % 10 == 0) {
      const auto d = sens.dvl(truth[k], bottom);
      if (d.status == sensors::DvlStatus::kBottomLock &&
          !(t >= dvl_off_from_s && t < dvl_off_to_s)) {
        EXPECT_NE(f.update_dvl(d.velocity_body_mps), gnc::AidingResult::kBadInput);
      }
    }
    if (k % 5 == 0) {
      f.update_depth(sens.depth(truth[k]).depth_m);
      const auto a = sens.attitude(truth[k]);
      f.update_attitude(a.roll_rad, a.pitch_rad, a.heading_rad);
    }
    at(k, f);
  }
}

}  // namespace

TEST(Ains, NoiseFreeImuReproducesTheTruth) {
  // Strapdown integration of the emulator's samples: the truth at every tick (no aiding).
  const auto truth = trajectory(200.0);
  vehicle::NavSensorSpec zero;
  sensors::NavSensors sens(zero, 1);
  gnc::AinsConfig cfg = tuned(zero);
  gnc::Ains f(cfg);
  const NavTruth& t0 = truth.front();
  f.initialise(0.0, t0.position_ned_m, rot(t0) * t0.velocity_body_mps, t0.euler_rad);
  double worst_p = 0.0, worst_v = 0.0, worst_a = 0.0;
  for (size_t k = 1; k < truth.size(); ++k) {
    for (const auto& s : sens.imu(truth[k - 1], truth[k]))
      ASSERT_TRUE(f.propagate(s.angular_rate_radps, s.specific_force_mps2, s.period_s));
    const auto e = pva_error(f, truth[k]);
    worst_p = std::max(worst_p, e.segment<3>(0).norm());
    worst_v = std::max(worst_v, e.segment<3>(3).norm());
    worst_a = std::max(worst_a, e.segment<3>(6).norm());
  }
  // 200 s free inertial, 440 m travelled through a half turn: centimetres at most.
  EXPECT_LT(worst_p, 0.05);
  EXPECT_LT(worst_v, 1e-3);
  EXPECT_LT(worst_a, 1e-6);
  EXPECT_NEAR(f.state().t_s, 200.0, 1e-9);
}

TEST(Ains, NeesWithinItsNinetyFivePercentBounds) {
  // Monte Carlo over 10 seeds on 280 s with two half turns, datasheet errors (the
  // repo's config): the average NEES of position, velocity and attitude (9 dof) at each
  // 10 Hz aiding time lies within the 95 % interval of chi2(9 M) / M at >= 90 % of times.
  const auto truth = trajectory(280.0);
  const vehicle::NavSensorSpec spec = repo_spec();
  const int runs = 10;
  std::vector<double> sum(truth.size(), 0.0);
  for (int m = 0; m < runs; ++m)
    fly(truth, spec, 100 + m, -1.0, -1.0, [&](size_t k, const gnc::Ains& f) {
      if (k % 5 == 0) sum[k] += nees(f, truth[k]);
    });
  const double lo = chi2_quantile(9.0 * runs, -1.96) / runs;
  const double hi = chi2_quantile(9.0 * runs, 1.96) / runs;
  int inside = 0, count = 0;
  double mean = 0.0;
  for (size_t k = 50; k < truth.size(); k += 5) {  // from 1 s on
    const double a = sum[k] / runs;
    inside += a >= lo && a <= hi;
    mean += a;
    ++count;
  }
  mean /= count;
  const double fraction = static_cast<double>(inside) / count;
  std::printf("NEES (9 dof, %d runs): mean %.2f, %.1f %% of times in [%.2f, %.2f]\n", runs, mean,
              100.0 * fraction, lo, hi);
  EXPECT_GE(fraction, 0.90);
  EXPECT_GT(mean, 7.0);
  EXPECT_LT(mean, 11.0);
}

TEST(Ains, CovarianceGrowsWithoutDvlAndStaysBoundedWithIt) {
  // 600 s; in one run the DVL is lost for 5 minutes (100-400 s).
  const auto truth = trajectory(600.0);
  const vehicle::NavSensorSpec spec = repo_spec();
  auto sigma_h = [](const gnc::Ains& f) {
    return std::sqrt(f.covariance()(0, 0) + f.covariance()(1, 1));
  };
  auto sigma_v = [](const gnc::Ains& f) {
    return std::sqrt(f.covariance().block<3, 3>(3, 3).trace());
  };
  std::vector<double> with_h(truth.size()), with_v(truth.size()), lost_h(truth.size()),
      lost_v(truth.size()), lost_err(truth.size());
  fly(truth, spec, 5, -1.0, -1.0, [&](size_t k, const gnc::Ains& f) {
    with_h[k] = sigma_h(f);
    with_v[k] = sigma_v(f);
  });
  fly(truth, spec, 5, 100.0, 400.0, [&](size_t k, const gnc::Ains& f) {
    lost_h[k] = sigma_h(f);
    lost_v[k] = sigma_v(f);
    lost_err[k] = pva_error(f, truth[k]).head<2>().norm();
  });
  const size_t k100 = 5000, k400 = 20000, k600 = truth.size() - 1;
  double distance = 0.0;
  for (size_t k = 1; k < truth.size(); ++k)
    distance += (truth[k].position_ned_m - truth[k - 1].position_ned_m).head<2>().norm();
  // With bottom lock: velocity sigma stays at the DVL's level, position sigma within
  // 0.2 % of the distance travelled.
  for (size_t k = 500; k < truth.size(); ++k) ASSERT_LT(with_v[k], 0.01) << k;
  EXPECT_LT(with_h[k600], 0.002 * distance);
  // Without it: the velocity sigma grows and the position sigma with it, far beyond the
  // locked run's, and the true error stays within 3 sigma (bounded, and told).
  EXPECT_GT(lost_v[k400 - 1], 3.0 * with_v[k400 - 1]);
  EXPECT_GT(lost_h[k400 - 1] - lost_h[k100], 5.0 * (with_h[k400 - 1] - with_h[k100]));
  for (size_t k = k100; k < k400; ++k) ASSERT_LT(lost_err[k], 3.0 * lost_h[k] + 0.05) << k;
  // Bottom lock again: the velocity sigma is back at the DVL's level within 10 s, the
  // position sigma stops growing.
  EXPECT_LT(lost_v[k400 + 500], 0.01);
  EXPECT_LT(lost_h[k600] - lost_h[k400 + 500], 0.05 * lost_h[k400 + 500] + 0.5);
  std::printf(
      "distance %.0f m; sigma_h with DVL %.2f m; without DVL 100-400 s: %.2f m at 400 s"
      ", true error %.2f m\n",
      distance, with_h[k600], lost_h[k400 - 1], lost_err[k400 - 1]);
}

TEST(Ains, BadInputIsRefusedAndOutliersAreGated) {
  const vehicle::NavSensorSpec spec = repo_spec();
  gnc::Ains f(tuned(spec));
  const Vector3d nan3(NAN, 0.0, 0.0);
  EXPECT_FALSE(f.propagate(Vector3d::Zero(), Vector3d(0, 0, -9.8), 0.01));  // not started
  f.initialise(0.0, Vector3d(0, 0, 100), Vector3d(2, 0, 0), Vector3d::Zero());
  const gnc::AinsState before = f.state();
  EXPECT_FALSE(f.propagate(nan3, Vector3d(0, 0, -9.8), 0.01));
  EXPECT_FALSE(f.propagate(Vector3d::Zero(), Vector3d(0, 0, -9.8), 0.0));
  EXPECT_FALSE(f.propagate(Vector3d::Zero(), Vector3d(0, 0, -9.8), 5.0));  // beyond the gap
  EXPECT_EQ(f.state().position_ned_m, before.position_ned_m);
  EXPECT_EQ(f.update_dvl(nan3), gnc::AidingResult::kBadInput);
  EXPECT_EQ(f.update_depth(NAN), gnc::AidingResult::kBadInput);
  EXPECT_EQ(f.update_attitude(0.0, NAN, 0.0), gnc::AidingResult::kBadInput);
  for (int i = 0; i < 100; ++i)
    ASSERT_TRUE(f.propagate(Vector3d::Zero(), Vector3d(0, 0, -vehicle::kNavGravityMps2), 0.01));
  EXPECT_EQ(f.update_dvl(Vector3d(2.0, 0.0, 0.0)), gnc::AidingResult::kAccepted);
  // A 1 m/s jump in the DVL's velocity is 200 sigma of its noise: refused, state unchanged.
  const Vector3d v = f.state().velocity_ned_mps;
  EXPECT_EQ(f.update_dvl(Vector3d(3.0, 0.0, 0.0)), gnc::AidingResult::kGated);
  EXPECT_EQ(f.state().velocity_ned_mps, v);
  EXPECT_GT(f.last_nis(), 75.0);
  gnc::AinsConfig bad = tuned(spec);
  bad.sensors.dvl_noise_sigma_mps = -1.0;
  EXPECT_THROW(gnc::Ains{bad}, std::invalid_argument);
}

// A bias step far beyond the datasheet's (a sensor fault the filter's model does not cover):
// the filter believes its attitude to microradians, so without the gate-lockout reset the
// innovation outgrows the gate, every aiding update is refused and the estimate runs away
// (kilometres in minutes on the node). With it the source re-opens, the bias is learned and
// the error stays bounded. The class: gyro steps of 10 to 100 deg/h (3,000 to 30,000 x the
// datasheet's 0.003 deg/h), on every axis or one, and a 5 mg accelerometer step. (A heading-only
// step of 10 deg/h stays within the gate: the heading sensor's noise is 10 x roll's.)
struct BiasStep {
  const char* name;
  Vector3d gyro_radps;
  Vector3d accel_mps2;
};

class AinsBiasStep : public ::testing::TestWithParam<BiasStep> {};

TEST_P(AinsBiasStep, GateLockoutReopensTheFilterAndTheErrorStaysBounded) {
  const BiasStep step = GetParam();
  const auto truth = trajectory(400.0);
  const vehicle::NavSensorSpec spec = repo_spec();
  double err_max = 0.0, gyro_est_err = 0.0;
  int resets = 0;
  fly(
      truth, spec, 3, -1.0, -1.0,
      [&](size_t k, const gnc::Ains& f) {
        err_max = std::max(err_max, pva_error(f, truth[k]).head<2>().norm());
        resets = f.gate_resets();
        if (k + 1 == truth.size())
          gyro_est_err = (f.state().gyro_bias_radps - step.gyro_radps).norm();
      },
      [&](double t, Vector3d& w, Vector3d& a) {
        if (t >= 60.0) {
          w += step.gyro_radps;
          a += step.accel_mps2;
        }
      });
  EXPECT_GE(resets, 1) << step.name;  // the lockout happened and was resolved
  EXPECT_LT(err_max, 5.0) << step.name;
  if (step.gyro_radps.norm() > 0.0) EXPECT_LT(gyro_est_err, 0.2 * step.gyro_radps.norm());
  std::printf("%s: %d gate resets, horizontal error max %.2f m\n", step.name, resets, err_max);
}

INSTANTIATE_TEST_SUITE_P(
    Steps, AinsBiasStep,
    ::testing::Values(BiasStep{"gyro_xyz_10_deg_per_h", {4.8e-5, 4.8e-5, 4.8e-5}, Vector3d::Zero()},
                      BiasStep{
                          "gyro_xyz_40_deg_per_h", {1.1e-4, -1.1e-4, 1.1e-4}, Vector3d::Zero()},
                      BiasStep{"gyro_x_100_deg_per_h", {4.8e-4, 0, 0}, Vector3d::Zero()},
                      BiasStep{"accel_x_5_mg", Vector3d::Zero(), {0.05, 0, 0}}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Ains, NoGateResetOnAFaultFreeRunNorForABriefOutlier) {
  // The lockout must not fire on the filter's normal life, nor on a 1 s burst of outliers.
  const auto truth = trajectory(300.0);
  const vehicle::NavSensorSpec spec = repo_spec();
  int resets = -1;
  fly(truth, spec, 4, -1.0, -1.0, [&](size_t, const gnc::Ains& f) { resets = f.gate_resets(); });
  EXPECT_EQ(resets, 0);
  gnc::Ains f(tuned(spec));
  f.initialise(0.0, Vector3d(0, 0, 100), Vector3d(2, 0, 0), Vector3d::Zero());
  // 10 Hz DVL: 4 s of 1 m/s jumps (all refused, shorter than the 5 s lockout), then good.
  for (int i = 0; i < 100; ++i) {
    for (int j = 0; j < 10; ++j)
      ASSERT_TRUE(f.propagate(Vector3d::Zero(), Vector3d(0, 0, -vehicle::kNavGravityMps2), 0.01));
    const bool outlier = i >= 20 && i < 60;
    EXPECT_EQ(f.update_dvl(Vector3d(outlier ? 3.0 : 2.0, 0.0, 0.0)),
              outlier ? gnc::AidingResult::kGated : gnc::AidingResult::kAccepted)
        << i;
  }
  EXPECT_EQ(f.gate_resets(), 0);
  // The same jumps for 6 s: past the lockout the source re-opens once.
  for (int i = 0; i < 60; ++i) {
    for (int j = 0; j < 10; ++j)
      ASSERT_TRUE(f.propagate(Vector3d::Zero(), Vector3d(0, 0, -vehicle::kNavGravityMps2), 0.01));
    f.update_dvl(Vector3d(3.0, 0.0, 0.0));
  }
  EXPECT_EQ(f.gate_resets(gnc::AidingSource::kDvl), 1);
  EXPECT_EQ(f.gate_resets(gnc::AidingSource::kAttitude), 0);
}
