// The four model tests of thesis section 3.3 with the public vehicle file, asserting the
// target-versus-model table of thesis 3.3.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "auvsil/plant/open_loop.hpp"
#include "auvsil/vehicle/params_yaml.hpp"

using namespace auvsil::plant;
using namespace auvsil::vehicle;

namespace {
const std::string kVehicle = std::string(AUVSIL_SOURCE_DIR) + "/config/vehicle/hugin1000.yaml";
constexpr double kDeg = std::numbers::pi / 180.0;

std::vector<Sample> run_test(const std::array<double, 4>& fins_deg, bool from_rest, double dur) {
  static const VehicleParams p = load_vehicle(kVehicle);
  OpenLoopInputs in;
  Vector6d nu = Vector6d::Zero();
  if (!from_rest) nu(0) = 2.05;
  in.initial = make_state({0, 0, 100}, 0, 0, 0, nu);
  if (!from_rest) in.initial.propeller_rps = 2.65;
  InputStep s;
  for (int i = 0; i < 4; ++i) s.cmd.fin_rad[i] = fins_deg[i] * kDeg;
  s.cmd.propeller_rps = 2.65;
  in.steps.push_back(s);
  return run_open_loop(p, in, dur, 0.1);
}
double deg(double r) {
  return r / kDeg;
}
}  // namespace

// Test 1 (thesis 3.3.1): fins 0, 2.65 rev/s, from rest.
TEST(PlantThesis, Test1ZeroFinsFromRest) {
  const auto s = run_test({0, 0, 0, 0}, true, 200.0);
  const double u_end = s.back().state.nu(0);
  EXPECT_NEAR(u_end, 2.05, 0.05);
  double t95 = -1;
  for (const auto& x : s) {
    if (x.state.nu(0) >= 0.95 * u_end) {
      t95 = x.t_s;
      break;
    }
  }
  EXPECT_GE(t95, 35.0);
  EXPECT_LE(t95, 65.0);
  const double roll = std::abs(deg(s.back().state.euler()(0)));
  EXPECT_GE(roll, 0.5);
  EXPECT_LE(roll, 1.5);
  // All states converge: straight, level, no sway/heave at the end.
  EXPECT_LT(std::abs(s.back().state.nu(1)) + std::abs(s.back().state.nu(2)), 1e-3);
  EXPECT_LT(s.back().state.nu.tail<3>().norm(), 1e-4);
}

// Test 2 (thesis 3.3.2): top and bottom fins at 12.5 deg from nominal speed.
TEST(PlantThesis, Test2MaximumYawRate) {
  const auto s = run_test({12.5, 12.5, 0, 0}, false, 100.0);
  const auto& e = s.back().state;
  EXPECT_NEAR(std::abs(e.nu(5)), 0.095, 0.010);
  EXPECT_GE(std::abs(e.nu(1)), 0.18);
  EXPECT_LE(std::abs(e.nu(1)), 0.32);
  EXPECT_GE(e.nu(0), 1.75);
  EXPECT_LE(e.nu(0), 1.95);
  double worst = 0;
  for (const auto& x : s) {
    const auto a = x.state.euler();
    worst = std::max({worst, std::abs(deg(a(0))), std::abs(deg(a(1)))});
  }
  EXPECT_LT(worst, 3.0);
  // Drift outward: sway opposite to the turn.
  EXPECT_LT(e.nu(1) * e.nu(5), 0.0);
}

// Test 3 (thesis 3.3.3): port and starboard fins at 12.5 deg.
TEST(PlantThesis, Test3MaximumPitchRate) {
  const auto s = run_test({0, 0, 12.5, 12.5}, false, 20.0);
  size_t ipk = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i].state.nu(4) > s[ipk].state.nu(4)) ipk = i;
  }
  const double q_pk = s[ipk].state.nu(4);
  EXPECT_NEAR(q_pk, 0.096, 0.010);
  EXPECT_LT(s[ipk].t_s, 10.0);  // reached quickly
  // Falling as pitch grows (gravity): lower at higher pitch.
  const auto& late = s[150].state;  // 15 s
  EXPECT_GT(late.euler()(1), s[ipk].state.euler()(1) + 0.3);
  EXPECT_LT(late.nu(4), q_pk - 0.01);
  double wmax = 0;
  for (size_t i = 0; i <= ipk + 50 && i < s.size(); ++i)
    wmax = std::max(wmax, std::abs(s[i].state.nu(2)));
  EXPECT_GE(wmax, 0.2);
  EXPECT_LE(wmax, 0.4);
  // Low coupling into roll and yaw within the +-60 deg operating range.
  for (const auto& x : s) {
    if (x.state.euler()(1) > 60 * kDeg) break;
    EXPECT_LT(std::abs(deg(x.state.euler()(0))), 3.0);
  }
}

// Test 4 (thesis 3.3.4): all four fins at 12.5 deg.
TEST(PlantThesis, Test4AllFins) {
  const auto s = run_test({12.5, 12.5, 12.5, 12.5}, false, 150.0);
  double roll_max = 0, pitch_max = 0, roll_settled = 0;
  int n = 0;
  for (const auto& x : s) {
    const auto a = x.state.euler();
    roll_max = std::max(roll_max, std::abs(deg(a(0))));
    pitch_max = std::max(pitch_max, deg(a(1)));
    if (x.t_s >= 120) {
      roll_settled += std::abs(deg(a(0)));
      ++n;
    }
  }
  roll_settled /= n;
  EXPECT_GE(roll_settled, 30.0);
  EXPECT_LE(roll_settled, 55.0);
  EXPECT_LE(roll_max, 55.0);
  EXPECT_LT(pitch_max, 80.0);
  // Climbing helix: depth decreases steadily, heading keeps turning.
  EXPECT_LT(s.back().state.pos_ned_m.z(), s[600].state.pos_ned_m.z() - 10.0);
  EXPECT_GT(std::abs(s.back().state.nu(5)), 0.03);
  const auto& mid = s[1200].state;
  EXPECT_GT(deg(mid.euler()(1)), 5.0);
}
