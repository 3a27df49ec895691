// Truth clearance against analytic cases: flat bottom, a steep wall, an ice
// sheet; contact detection. Tolerance 5 cm.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "auvsil/math/rotation.hpp"
#include "auvsil/plant/clearance.hpp"

using namespace auvsil::plant;
using auvsil::math::rotation_body_to_ned;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
const HullGeometry kHull{4.5, 0.75};
constexpr double kR = 0.375, kHalf = 2.25 - 0.375;
}  // namespace

TEST(PlantClearance, FlatBottomLevelAndPitched) {
  const auto c = ClearanceModel::flat(60.0, std::nullopt, kHull, 200.0);
  auto k = c.query({10, -5, 50}, rotation_body_to_ned(0, 0, 0.3));
  EXPECT_NEAR(k.bottom_m, 10.0 - kR, 0.05);
  EXPECT_NEAR(k.altitude_m, 10.0, 1e-9);
  EXPECT_NEAR(k.surface_m, 50.0 - kR, 1e-9);
  EXPECT_DOUBLE_EQ(k.ice_m, 200.0);
  EXPECT_EQ(k.contact, Contact::kNone);
  // Nose down 30 deg: the nose end is lowest.
  k = c.query({10, -5, 50}, rotation_body_to_ned(0.2, -30 * kDeg, 1.0));
  EXPECT_NEAR(k.bottom_m, 60.0 - (50.0 + kHalf * 0.5) - kR, 0.05);
  EXPECT_NEAR(k.surface_m, 50.0 - kHalf * 0.5 - kR, 1e-9);
  EXPECT_NEAR(k.min_m, k.bottom_m, 1e-12);
}

TEST(PlantClearance, SteepWall) {
  // Sea floor depth 100 - k e (a plane rising to the east at 80 deg): bilinear cells
  // reproduce a plane exactly, so the distance is the point-plane distance.
  const double slope = std::tan(80.0 * kDeg);
  auvsil::world::AscGrid g;
  g.ncols = g.nrows = 101;
  g.cell_m = 1.0;
  g.xll_east_m = g.yll_north_m = -50.5;
  g.data.resize(101 * 101);
  for (int r = 0; r < 101; ++r) {
    for (int col = 0; col < 101; ++col) {
      const double e = -50.0 + col;
      g.data[r * 101 + col] = -(100.0 - slope * e);  // elevation, positive up
    }
  }
  const ClearanceModel c(g, std::nullopt, {}, kHull, 200.0);
  const double n = std::hypot(slope, 1.0);
  auto plane = [&](const Eigen::Vector3d& p) {
    return std::abs(slope * p.y() + p.z() - 100.0) / n;
  };
  for (double yaw : {0.0, 90.0, 45.0}) {
    const Eigen::Matrix3d R = rotation_body_to_ned(0, 0, yaw * kDeg);
    const Eigen::Vector3d pos(0.0, -10.0, 50.0);
    const Eigen::Vector3d axis = R.col(0) * kHalf;
    const double expect = std::min(plane(pos + axis), plane(pos - axis)) - kR;
    const auto k = c.query(pos, R);
    EXPECT_NEAR(k.bottom_m, expect, 0.05) << "yaw " << yaw;
    EXPECT_LT(k.bottom_m, k.altitude_m);  // the wall is nearer than the floor below
  }
}

TEST(PlantClearance, IceSheet) {
  const auto c = ClearanceModel::flat(300.0, 20.0, kHull, 200.0);
  auto k = c.query({0, 0, 30}, rotation_body_to_ned(0, 0, 0));
  EXPECT_NEAR(k.ice_m, 10.0 - kR, 0.05);
  EXPECT_NEAR(k.bottom_m, 270.0 - kR > 200.0 ? 200.0 : 270.0 - kR, 0.05);
  k = c.query({0, 0, 30}, rotation_body_to_ned(0, 20 * kDeg, 0));  // nose up
  EXPECT_NEAR(k.ice_m, 10.0 - kHalf * std::sin(20 * kDeg) - kR, 0.05);
  EXPECT_NEAR(k.min_m, k.ice_m, 1e-12);
}

TEST(PlantClearance, Contacts) {
  const auto c = ClearanceModel::flat(60.0, 20.0, kHull, 200.0);
  EXPECT_EQ(c.query({0, 0, 59.8}, Eigen::Matrix3d::Identity()).contact, Contact::kBottom);
  EXPECT_LT(c.query({0, 0, 59.8}, Eigen::Matrix3d::Identity()).bottom_m, 0.0);
  EXPECT_EQ(c.query({0, 0, 20.2}, Eigen::Matrix3d::Identity()).contact, Contact::kIce);
  EXPECT_EQ(c.query({0, 0, 40}, Eigen::Matrix3d::Identity()).contact, Contact::kNone);
  // Outside the ice sheet (open water beyond 1 km): surface breach.
  const auto open = ClearanceModel::flat(60.0, std::nullopt, kHull, 200.0);
  const auto k = open.query({0, 0, 0.2}, Eigen::Matrix3d::Identity());
  EXPECT_EQ(k.contact, Contact::kSurface);
  EXPECT_NEAR(k.surface_m, 0.2 - kR, 1e-12);
}

TEST(PlantClearance, IceEdgeWithOpenWater) {
  // Ice underside at 20 m east of e = 0 (cell centres ..., -0.5 | 0.5, ...), open water west.
  auvsil::world::AscGrid bottom, ice;
  bottom.ncols = bottom.nrows = 200;
  bottom.cell_m = 1.0;
  bottom.xll_east_m = bottom.yll_north_m = -100.0;
  bottom.data.assign(200 * 200, -300.0);
  ice = bottom;
  ice.nodata = -9999.0;
  for (int r = 0; r < 200; ++r)
    for (int col = 0; col < 200; ++col)
      ice.data[r * 200 + col] = col >= 100 ? -20.0 : std::numeric_limits<double>::quiet_NaN();
  const ClearanceModel c(bottom, ice, {}, kHull, 200.0);
  // Under the ice, far from the edge.
  auto k = c.query({0, 40, 35}, Eigen::Matrix3d::Identity());
  EXPECT_NEAR(k.ice_m, 15.0 - kR, 0.05);
  // In open water 30 m west of the edge, 20 m below the ice level: the nearest ice is the
  // edge of the underside at the first ice cell centre (e = 0.5).
  k = c.query({0, -30, 40}, Eigen::Matrix3d::Identity());  // hull along north
  EXPECT_NEAR(k.ice_m, std::hypot(30.5, 20.0) - kR, 0.05);
  EXPECT_NEAR(k.bottom_m, 200.0, 1e-9);  // beyond the search radius
  EXPECT_EQ(k.contact, Contact::kNone);
}

// The hull-axis search against a dense sampling of the axis on the steepest thesis terrain:
// within its 1 cm tolerance, never above the dense answer by more, never below it by more than
// the dense sampling's own error.
TEST(PlantClearance, AxisSearchWithinOneCentimetreOfDenseSampling) {
  const auvsil::world::AscGrid g = auvsil::world::load_asc(
      std::string(AUVSIL_SOURCE_DIR) + "/config/scenarios/terrain/extreme_terrain_bottom.asc");
  const ClearanceModel c(g, std::nullopt, {}, kHull, 200.0);
  const auvsil::world::World w(g);
  uint64_t seed = 7;
  auto uniform = [&](double lo, double hi) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    return lo + (hi - lo) * static_cast<double>(seed >> 11) / 9007199254740992.0;
  };
  int near_cases = 0;
  for (int k = 0; k < 300; ++k) {
    const double n = uniform(g.yll_north_m + 60, g.yll_north_m + g.nrows * g.cell_m - 60);
    const double e = uniform(g.xll_east_m + 60, g.xll_east_m + g.ncols * g.cell_m - 60);
    const double depth = w.bottom_depth_m(n, e) - uniform(1.0, 40.0);
    const Eigen::Matrix3d R =
        rotation_body_to_ned(uniform(-0.5, 0.5), uniform(-1.0, 1.0), uniform(-3.1, 3.1));
    const Eigen::Vector3d pos(n, e, depth), axis = R.col(0) * kHalf;
    double dense = std::numeric_limits<double>::infinity();
    for (int i = 0; i <= 400; ++i) {
      const Eigen::Vector3d p = pos + axis - (2.0 * i / 400.0) * axis;
      dense = std::min(dense, w.least_distance(p).distance_m);
    }
    dense -= kR;
    const double got = c.query(pos, R).bottom_m;
    EXPECT_LE(got, dense + 0.01 + 1e-9) << k;
    EXPECT_GE(got, dense - 1e-3) << k;
    near_cases += dense < 10.0;
  }
  EXPECT_GT(near_cases, 50);  // the cases that need the search, not just its ends and middle
}

TEST(ClearanceWindow, CarriesEachComponentsLeastValueTheLatestAltitudeAndTheFirstContact) {
  ClearanceWindow w;
  EXPECT_TRUE(w.empty());
  const auto c = [](double bottom, double ice, double surface, double alt, Contact k) {
    Clearance x;
    x.bottom_m = bottom, x.ice_m = ice, x.surface_m = surface, x.altitude_m = alt;
    x.min_m = std::min({bottom, ice, surface});
    x.max_distance_m = 200.0, x.contact = k;
    return x;
  };
  // The least bottom distance falls between two 10 Hz samples (the 3rd of 5 ticks).
  w.add(c(12.0, 50.0, 30.0, 12.5, Contact::kNone));
  w.add(c(10.0, 48.0, 31.0, 10.4, Contact::kNone));
  w.add(c(9.2, 47.0, 32.0, 9.6, Contact::kNone));
  w.add(c(9.8, 46.0, 33.0, 10.1, Contact::kNone));
  w.add(c(11.0, 45.0, 34.0, 11.5, Contact::kNone));
  const Clearance s = w.take();
  EXPECT_DOUBLE_EQ(s.bottom_m, 9.2);
  EXPECT_DOUBLE_EQ(s.ice_m, 45.0);
  EXPECT_DOUBLE_EQ(s.surface_m, 30.0);
  EXPECT_DOUBLE_EQ(s.min_m, 9.2);
  EXPECT_DOUBLE_EQ(s.altitude_m, 11.5);  // the latest, not a minimum
  EXPECT_EQ(s.contact, Contact::kNone);
  EXPECT_TRUE(w.empty());
  // A new window starts from scratch; a contact inside it is kept.
  w.add(c(20.0, 50.0, 30.0, 20.0, Contact::kNone));
  w.add(c(0.0, 50.0, 30.0, 0.3, Contact::kBottom));
  w.add(c(1.0, 50.0, 30.0, 1.0, Contact::kNone));
  const Clearance t = w.take();
  EXPECT_DOUBLE_EQ(t.bottom_m, 0.0);
  EXPECT_EQ(t.contact, Contact::kBottom);
}
