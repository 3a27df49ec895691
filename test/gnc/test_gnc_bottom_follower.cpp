// Bottom follower over very rugged terrain at 20 m altitude (thesis 7.2, figures 7.6, 7.7):
// altimeters only against FLS-aided, in process (plant + sonar emulator + world + gnc).
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#include "auvsil/gnc/closed_loop_bf.hpp"
#include "auvsil/vehicle/params_yaml.hpp"

using namespace auvsil;
using namespace auvsil::gnc;

namespace {
struct Fx {
  vehicle::VehicleParams vp =
      vehicle::load_vehicle(std::string(AUVSIL_CONFIG_DIR) + "/vehicle/hugin1000.yaml");
  GncConfig cfg = load_gnc_design(AUVSIL_CONFIG_DIR).cfg;
  world::World w{rugged_profile_grid()};
};
Fx& fx() {
  static Fx f;
  return f;
}
void print_profile(const char* name, const std::vector<BottomFollowSample>& run) {
  std::printf("%s least altitude per 100 m of track:", name);
  for (int seg = 0; seg < 15; ++seg) {
    double m = 1e9;
    for (const auto& s : run)
      if (s.north_m >= seg * 100 && s.north_m < seg * 100 + 100) m = std::min(m, s.altitude_m);
    if (m < 1e8) std::printf(" %.1f", m);
  }
  std::printf("\n");
}
double least_altitude(const std::vector<BottomFollowSample>& run) {
  double m = 1e9;
  for (const auto& s : run) m = std::min(m, s.altitude_m);
  return m;
}
}  // namespace

TEST(BottomFollowerClosedLoop, FlatBottomHoldsTheAltitude) {
  const world::World flat = world::World::flat(150.0, std::nullopt, 2000.0, 10.0);
  BottomFollowRunSpec spec;
  spec.start_depth_m = 120.0;  // starts 30 m up: must settle to 20 m
  spec.end_n = 900;
  const auto run = run_bottom_follow(fx().vp, fx().cfg, flat, spec);
  ASSERT_GT(run.size(), 1000u);
  double max_err = 0;
  for (const auto& s : run)
    if (s.t_s > 200) max_err = std::max(max_err, std::abs(s.altitude_m - 20.0));
  std::printf("flat bottom: |altitude error| after 200 s <= %.3f m\n", max_err);
  EXPECT_LT(max_err, 0.5);
}

TEST(BottomFollowerClosedLoop, FlsAidedKeepsAHigherLeastAltitude) {
  BottomFollowRunSpec spec;
  spec.use_fls = false;
  const auto alt_only = run_bottom_follow(fx().vp, fx().cfg, fx().w, spec);
  spec.use_fls = true;
  const auto fls = run_bottom_follow(fx().vp, fx().cfg, fx().w, spec);
  print_profile("altimeters only", alt_only);
  print_profile("FLS-aided      ", fls);
  const double a = least_altitude(alt_only), f = least_altitude(fls);
  std::printf(
      "least altitude: altimeters only %.2f m (reached n=%.0f m), FLS-aided %.2f m (n=%.0f m)\n", a,
      alt_only.back().north_m, f, fls.back().north_m);
  EXPECT_GT(fls.back().north_m, 1300.0);  // went through
  EXPECT_GT(alt_only.back().north_m, 1300.0);
  // The FLS centre beam warns of the cliff early: at least 5 m more at the closest point.
  EXPECT_GT(f, 10.0);
  EXPECT_GT(f, a + 5.0);
}
