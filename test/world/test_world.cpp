// World model: surfaces, exact ray casting (thesis 4.4, tighter), least distance.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <functional>
#include <random>
#include <sstream>

#include "auvsil/runtime/errors.hpp"
#include "auvsil/world/world.hpp"

using auvsil::world::AscGrid;
using auvsil::world::HitKind;
using auvsil::world::Interpolation;
using auvsil::world::Outside;
using auvsil::world::World;
using auvsil::world::WorldOptions;
using Eigen::Vector3d;

namespace {

// A grid sampling elevation(north, east) at cell centres; cell centre (0, 0) at the south-west.
AscGrid sample(int n, double cell, const std::function<double(double, double)>& elev,
               double n0 = 0.0, double e0 = 0.0) {
  AscGrid g;
  g.ncols = g.nrows = n;
  g.cell_m = cell;
  g.xll_east_m = e0 - 0.5 * cell;
  g.yll_north_m = n0 - 0.5 * cell;
  g.data.resize(static_cast<size_t>(n) * n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double north = n0 + (n - 1 - r) * cell, east = e0 + c * cell;
      g.data[static_cast<size_t>(r) * n + c] = elev(north, east);
    }
  return g;
}

// A bilinear function of (north, east) is reproduced exactly by bilinear interpolation.
double bilinear_depth(double n, double e) {
  return 80.0 + 0.05 * n - 0.03 * e + 1e-4 * n * e;
}

double bumpy_elev(double n, double e) {
  return -100.0 + 25.0 * std::sin(0.045 * n) * std::cos(0.06 * e) +
         12.0 * std::sin(0.13 * n + 0.07 * e);
}

// The bumpy bottom under undulating ice (35-45 m draft) with an open-water lead
// (NODATA) across it, in the given interpolation.
World bumpy_under_ice(Interpolation interp) {
  AscGrid ice = sample(
      40, 10.0, [](double n, double e) { return -(35.0 + 10.0 * std::sin(0.05 * n + 0.03 * e)); });
  for (int r = 0; r < ice.nrows; ++r)
    for (int c = 14; c < 18; ++c) ice.data[static_cast<size_t>(r) * ice.ncols + c] = std::nan("");
  WorldOptions o;
  o.interpolation = interp;
  return World(sample(40, 10.0, bumpy_elev), ice, o);
}

// Whether p is in the water: above the bottom and below any ice.
bool in_water(const World& w, const Vector3d& p) {
  const auto ice = w.ice_depth_m(p.x(), p.y());
  return p.z() < w.bottom_depth_m(p.x(), p.y()) && !(ice && p.z() <= *ice);
}

}  // namespace

TEST(World, BilinearSurfaceMatchesSamplesAndInterpolates) {
  const World w(sample(50, 10.0, [](double n, double e) { return -bilinear_depth(n, e); }));
  EXPECT_NEAR(w.bottom_depth_m(0.0, 0.0), bilinear_depth(0, 0), 1e-12);
  EXPECT_NEAR(w.bottom_depth_m(123.4, 321.9), bilinear_depth(123.4, 321.9), 1e-9);
  EXPECT_NEAR(w.bottom_depth_m(490.0, 490.0), bilinear_depth(490, 490), 1e-9);
  EXPECT_DOUBLE_EQ(w.north_min_m(), 0.0);
  EXPECT_DOUBLE_EQ(w.north_max_m(), 490.0);
  EXPECT_FALSE(w.has_ice());
  EXPECT_FALSE(w.ice_depth_m(10, 10).has_value());
}

TEST(World, NearestIsConstantPerCellAndOutsideIsDefined) {
  AscGrid g = sample(4, 10.0, [](double n, double e) { return -(100.0 + n + 0.1 * e); });
  WorldOptions o;
  o.interpolation = Interpolation::kNearest;
  const World w(g, std::nullopt, o);
  EXPECT_DOUBLE_EQ(w.bottom_depth_m(10.0, 20.0), 112.0);
  EXPECT_DOUBLE_EQ(w.bottom_depth_m(14.9, 15.1), 112.0);
  EXPECT_DOUBLE_EQ(w.bottom_depth_m(15.1, 15.1), 122.0);
  // Outside: edge value extended (default).
  EXPECT_DOUBLE_EQ(w.bottom_depth_m(500.0, 20.0), 132.0);
  const World b(g);
  EXPECT_DOUBLE_EQ(b.bottom_depth_m(-500.0, 10.0), 101.0);
  EXPECT_DOUBLE_EQ(b.bottom_depth_m(5.0, -300.0), 105.0);
  // Outside: a constant.
  WorldOptions c;
  c.bottom_outside = {Outside::Mode::kConstant, -1000.0};
  const World k(g, std::nullopt, c);
  EXPECT_DOUBLE_EQ(k.bottom_depth_m(-500.0, 10.0), 1000.0);
  EXPECT_DOUBLE_EQ(k.bottom_depth_m(15.0, 15.0), 116.5);
  // Least distance sees the step at the border as a wall: beside the grid (centres 0..30 m,
  // the bilinear surface ends at 0 m) at 150 m depth, 4 m west of it.
  const World flat_k(sample(4, 10.0, [](double, double) { return -100.0; }), std::nullopt, c);
  const auto side = flat_k.least_distance(Vector3d(15.0, -4.0, 150.0));
  EXPECT_NEAR(side.distance_m, 4.0, 1e-9);
  // A ray leaving the grid meets the constant floor (exact plane).
  const auto hit = k.cast_ray(Vector3d(-50.0, -50.0, 990.0), Vector3d(0, 0, 1), 50.0);
  EXPECT_EQ(hit.kind, HitKind::kBottom);
  EXPECT_NEAR(hit.range_m, 10.0, 1e-12);
}

TEST(World, RefusesIncompleteBottomAndBadOptions) {
  AscGrid g = sample(3, 10.0, [](double, double) { return -50.0; });
  g.data[4] = std::nan("");
  EXPECT_THROW(World{g}, auvsil::runtime::ConfigError);
  AscGrid ok = sample(3, 10.0, [](double, double) { return -50.0; });
  WorldOptions o;
  o.bottom_outside = {Outside::Mode::kConstant};  // NaN elevation
  EXPECT_THROW(World(ok, std::nullopt, o), auvsil::runtime::ConfigError);
}

// Thesis 4.4 "single sonar beam" test, tighter: a vertical beam from the surface
// along a known profile reads the depth within 1 mm (the thesis got 0.1 m).
TEST(World, AltimeterAlongKnownProfileWithin1mm) {
  const World w(sample(60, 10.0, [](double n, double e) { return -bilinear_depth(n, e); }));
  for (int k = 0; k <= 400; ++k) {
    const double n = 2.0 + 1.37 * k, e = 5.0 + 0.93 * k;
    const auto h = w.cast_ray(Vector3d(n, e, 0.0), Vector3d(0, 0, 1), 200.0);
    ASSERT_EQ(h.kind, HitKind::kBottom);
    EXPECT_NEAR(h.range_m, bilinear_depth(n, e), 1e-3) << n << " " << e;
    EXPECT_NEAR(h.range_m, bilinear_depth(n, e), 1e-8);
  }
  // Beyond range: no hit, range = max range.
  const auto miss = w.cast_ray(Vector3d(100, 100, 0.0), Vector3d(0, 0, 1), 50.0);
  EXPECT_EQ(miss.kind, HitKind::kNone);
  EXPECT_DOUBLE_EQ(miss.range_m, 50.0);
}

TEST(World, SlantedRayHitsPlaneExactlyWithNormal) {
  // Plane elevation = -(100 + 0.5 n): normal into water ~ (0.5, 0, -1)/|.| in NED.
  const World w(sample(80, 10.0, [](double n, double) { return -(100.0 + 0.5 * n); }));
  const Vector3d o(200.0, 300.0, 20.0);
  const Vector3d d = Vector3d(1.0, 0.3, 2.0).normalized();
  const auto h = w.cast_ray(o, d, 500.0);
  ASSERT_EQ(h.kind, HitKind::kBottom);
  // Analytic: z(t) = 100 + 0.5 n(t).
  const double t = (100.0 + 0.5 * o.x() - o.z()) / (d.z() - 0.5 * d.x());
  EXPECT_NEAR(h.range_m, t, 1e-9);
  EXPECT_NEAR(h.point_ned.z(), 100.0 + 0.5 * h.point_ned.x(), 1e-9);
  const Vector3d n_expect = Vector3d(0.5, 0.0, -1.0).normalized();
  EXPECT_NEAR((h.normal_ned - n_expect).norm(), 0.0, 1e-9);
}

TEST(World, OriginInsideSolidHitsAtZero) {
  const World w = World::flat(100.0);
  const auto h = w.cast_ray(Vector3d(0, 0, 101.0), Vector3d(1, 0, 0), 50.0);
  EXPECT_EQ(h.kind, HitKind::kBottom);
  EXPECT_DOUBLE_EQ(h.range_m, 0.0);
}

TEST(World, NonFiniteInputGivesNoHit) {
  const World w = World::flat(100.0);
  const auto h = w.cast_ray(Vector3d(std::nan(""), 0, 10), Vector3d(0, 0, 1), 50.0);
  EXPECT_EQ(h.kind, HitKind::kNone);
}

TEST(World, VerticalWallInNearestMode) {
  // Cells north of 40 m rise to 5 m depth: a vertical wall at north = 40 m.
  AscGrid g = sample(
      20, 10.0, [](double n, double) { return n > 40.0 ? -5.0 : -200.0; }, -95.0, -95.0);
  WorldOptions o;
  o.interpolation = Interpolation::kNearest;
  const World w(g, std::nullopt, o);
  for (double b_deg : {-20.0, -5.0, 0.0, 10.0, 22.0}) {
    const double b = b_deg * M_PI / 180.0;
    const auto h =
        w.cast_ray(Vector3d(0.0, 0.0, 50.0), Vector3d(std::cos(b), std::sin(b), 0.0), 60.0);
    ASSERT_EQ(h.kind, HitKind::kBottom);
    EXPECT_NEAR(h.range_m, 40.0 / std::cos(b), 1e-9);
    EXPECT_NEAR((h.normal_ned - Vector3d(-1, 0, 0)).norm(), 0.0, 1e-12);
  }
}

TEST(World, LevelIceAndOpenWater) {
  AscGrid bottom = sample(40, 10.0, [](double, double) { return -200.0; });
  AscGrid ice = bottom;
  for (int r = 0; r < ice.nrows; ++r)
    for (int c = 0; c < ice.ncols; ++c)
      ice.data[static_cast<size_t>(r) * ice.ncols + c] = c < 20 ? -30.0 : std::nan("");
  const World w(bottom, ice);
  EXPECT_TRUE(w.has_ice());
  EXPECT_NEAR(*w.ice_depth_m(100.0, 50.0), 30.0, 1e-12);
  EXPECT_FALSE(w.ice_depth_m(100.0, 300.0).has_value());   // open water
  EXPECT_FALSE(w.ice_depth_m(100.0, 5000.0).has_value());  // outside: open water
  const auto up = w.cast_ray(Vector3d(100.0, 50.0, 60.0), Vector3d(0, 0, -1), 50.0);
  EXPECT_EQ(up.kind, HitKind::kIce);
  EXPECT_NEAR(up.range_m, 30.0, 1e-12);
  EXPECT_NEAR((up.normal_ned - Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
  const auto open = w.cast_ray(Vector3d(100.0, 300.0, 60.0), Vector3d(0, 0, -1), 100.0);
  EXPECT_EQ(open.kind, HitKind::kNone);
  // Origin above the ice underside (inside the ice) hits at 0.
  EXPECT_DOUBLE_EQ(w.cast_ray(Vector3d(100.0, 50.0, 20.0), Vector3d(1, 0, 0), 10.0).range_m, 0.0);
  // Least distance picks the nearer surface.
  const auto d = w.least_distance(Vector3d(100.0, 50.0, 40.0));
  EXPECT_EQ(d.kind, HitKind::kIce);
  EXPECT_NEAR(d.distance_m, 10.0, 1e-9);
  // In open water beside the ice edge (the last ice patch ends at east = 190 m): the
  // edge is a wall from the underside up to the surface.
  const auto edge = w.least_distance(Vector3d(100.0, 200.0, 25.0));
  EXPECT_EQ(edge.kind, HitKind::kIce);
  EXPECT_NEAR(edge.distance_m, 10.0, 1e-9);
  EXPECT_NEAR(edge.closest_ned.y(), 190.0, 1e-9);
  const auto below = w.least_distance(Vector3d(100.0, 196.0, 38.0));  // below and beside the edge
  EXPECT_NEAR(below.distance_m, std::hypot(6.0, 8.0), 1e-9);
  // A horizontal ray towards the edge hits the wall.
  const auto wall = w.cast_ray(Vector3d(100.0, 250.0, 25.0), Vector3d(0, -1, 0), 100.0);
  EXPECT_EQ(wall.kind, HitKind::kIce);
  EXPECT_NEAR(wall.range_m, 60.0, 1e-9);
  EXPECT_NEAR((wall.normal_ned - Vector3d(0, 1, 0)).norm(), 0.0, 1e-12);
}

// Thesis 4.4's check with the reference method the thesis used (fixed-step
// marching), far finer: the exact caster never misses a hit the march finds, and
// every hit it reports lies on the surface.
TEST(World, RandomRaysNeverMissWhatAFineMarchFinds) {
  const World w(sample(40, 10.0, bumpy_elev));
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> pos(20.0, 370.0), dep(40.0, 110.0), ang(-1.0, 1.0);
  int hits = 0;
  for (int k = 0; k < 400; ++k) {
    const Vector3d o(pos(rng), pos(rng), dep(rng));
    if (o.z() >= w.bottom_depth_m(o.x(), o.y())) continue;
    const Vector3d d = Vector3d(ang(rng), ang(rng), 0.6 * ang(rng)).normalized();
    const auto ex = w.cast_ray(o, d, 50.0);
    const auto ref = auvsil::world::march_ray(w, o, d, 50.0, 0.01);
    if (ref.kind != HitKind::kNone) {
      ASSERT_NE(ex.kind, HitKind::kNone) << "exact missed a hit at " << ref.range_m;
      EXPECT_LE(ex.range_m, ref.range_m + 1e-9);
      ++hits;
    }
    if (ex.kind != HitKind::kNone) {
      const Vector3d p = o + ex.range_m * d;
      EXPECT_NEAR(p.z(), w.bottom_depth_m(p.x(), p.y()), 1e-7);
      if (ref.kind != HitKind::kNone) {
        EXPECT_GT(ex.range_m, ref.range_m - 0.01 - 1e-9);
      }
    }
  }
  EXPECT_GT(hits, 50);
}

// The same check in nearest mode (vertical walls between cells) and with undulating ice
// that has open-water leads (NODATA), where hits come from both surfaces.
TEST(World, RandomRaysNearestModeAndIceAgainstFineMarch) {
  for (const Interpolation interp : {Interpolation::kNearest, Interpolation::kBilinear}) {
    const World w = bumpy_under_ice(interp);
    std::mt19937_64 rng(99);
    std::uniform_real_distribution<double> pos(20.0, 370.0), dep(30.0, 90.0), ang(-1.0, 1.0);
    int hits_bottom = 0, hits_ice = 0;
    for (int k = 0; k < 300; ++k) {
      const Vector3d o3(pos(rng), pos(rng), dep(rng));
      if (!in_water(w, o3)) continue;
      const Vector3d d = Vector3d(ang(rng), ang(rng), 0.8 * ang(rng)).normalized();
      const auto ex = w.cast_ray(o3, d, 50.0);
      const auto ref = auvsil::world::march_ray(w, o3, d, 50.0, 0.01);
      if (ref.kind != HitKind::kNone) {
        ASSERT_NE(ex.kind, HitKind::kNone) << "missed a hit at " << ref.range_m;
        EXPECT_LE(ex.range_m, ref.range_m + 1e-9);
        EXPECT_GT(ex.range_m, ref.range_m - 0.01 - 1e-9);
        if (ex.range_m > ref.range_m - 0.005) {
          EXPECT_EQ(ex.kind, ref.kind);
        }
        (ex.kind == HitKind::kIce ? hits_ice : hits_bottom)++;
      }
    }
    EXPECT_GT(hits_bottom, 20);
    EXPECT_GT(hits_ice, 20);
  }
}

// A short ray (6 cells or less) walks level 0 from the origin's patch; a long one
// descends the max pyramid. Both must find the same first hit: same range, same
// normal, same surface, in both interpolations and under ice, also from origins
// on patch faces and corners (where the start patch depends on the direction).
TEST(World, ShortAndLongRaysFindTheSameFirstHit) {
  for (const Interpolation interp : {Interpolation::kBilinear, Interpolation::kNearest}) {
    const World w = bumpy_under_ice(interp);
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> pos(60.0, 330.0), dep(30.0, 95.0), ang(-1.0, 1.0);
    std::uniform_int_distribution<int> face(6, 33);
    int compared = 0, hits = 0;
    for (int k = 0; k < 3000; ++k) {
      Vector3d o(pos(rng), pos(rng), dep(rng));
      if (k % 3 == 1) o.x() = 10.0 * face(rng);  // on a north/south patch face
      if (k % 3 == 2) o.y() = 10.0 * face(rng);  // on an east/west face (or a corner)
      if (!in_water(w, o)) continue;
      Vector3d d(ang(rng), ang(rng), ang(rng));
      if (k % 5 == 0) d.x() = 0.0;  // along an axis
      if (k % 7 == 0) d.y() = 0.0;
      if (d.norm() < 1e-3) continue;
      d.normalize();
      const double horizontal = std::hypot(d.x(), d.y());
      const double t_short = horizontal > 0.0 ? std::min(50.0, 55.0 / horizontal) : 50.0;
      const auto s = w.cast_ray(o, d, t_short);  // level 0 (at most 5.5 cells across)
      const auto l = w.cast_ray(o, d, 400.0);    // the pyramid
      ++compared;
      if (s.kind == HitKind::kNone) {
        if (l.kind != HitKind::kNone) {
          EXPECT_GT(l.range_m, t_short - 1e-9) << "k " << k;
        }
        continue;
      }
      ++hits;
      ASSERT_EQ(l.kind, s.kind) << "k " << k;
      EXPECT_NEAR(l.range_m, s.range_m, 1e-9) << "k " << k;
      EXPECT_LT((l.normal_ned - s.normal_ned).norm(), 1e-9) << "k " << k;
    }
    EXPECT_GT(compared, 1500);
    EXPECT_GT(hits, 300);
  }
}

TEST(World, GrazingRaysAreCaught) {
  // Rays that pass 1 mm below a surface point along a nearly horizontal line:
  // they just clip the terrain; a 0.1 m march misses many, the exact caster none.
  const World w(sample(40, 10.0, bumpy_elev));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> pos(60.0, 330.0), az(-M_PI, M_PI);
  int coarse_missed = 0;
  for (int k = 0; k < 300; ++k) {
    const double qn = pos(rng), qe = pos(rng);
    const Vector3d q(qn, qe, w.bottom_depth_m(qn, qe) - 1e-3);
    // Tangent-ish direction: along the local slope so the ray skims the surface.
    const double a = az(rng);
    const double eps = 1e-3;
    const double s = (w.bottom_depth_m(qn + eps * std::cos(a), qe + eps * std::sin(a)) -
                      w.bottom_depth_m(qn - eps * std::cos(a), qe - eps * std::sin(a))) /
                     (2 * eps);
    const Vector3d d = Vector3d(std::cos(a), std::sin(a), s).normalized();
    const Vector3d o = q - 20.0 * d;
    if (o.z() >= w.bottom_depth_m(o.x(), o.y())) continue;  // the origin must be in the water
    // The ray through the point 1 mm below the surface: q' = surface + 1 mm down.
    const Vector3d qd(qn, qe, w.bottom_depth_m(qn, qe) + 1e-3);
    const Vector3d dd = (qd - o).normalized();
    const double t_q = (qd - o).norm();
    const auto ex = w.cast_ray(o, dd, 50.0);
    ASSERT_NE(ex.kind, HitKind::kNone);
    EXPECT_LE(ex.range_m, t_q + 1e-9);
    const auto coarse = auvsil::world::march_ray(w, o, dd, 50.0, 0.1);
    if (coarse.kind == HitKind::kNone || coarse.range_m > t_q + 0.1) ++coarse_missed;
  }
  RecordProperty("coarse_missed", coarse_missed);
}

TEST(World, HierarchySkipsLongRaysCorrectlyOnLargeGrid) {
  // A 1 m grid of 600 x 600 with a single spike: long horizontal rays must find it.
  AscGrid g = sample(600, 1.0, [](double n, double e) {
    return (std::fabs(n - 400.0) < 0.6 && std::fabs(e - 350.0) < 0.6) ? -10.0 : -300.0;
  });
  const World w(g);
  const Vector3d o(100.0, 350.0, 20.0);
  const auto h = w.cast_ray(o, Vector3d(1, 0, 0), 1000.0);
  ASSERT_EQ(h.kind, HitKind::kBottom);
  const auto ref = auvsil::world::march_ray(w, o, Vector3d(1, 0, 0), 1000.0, 0.01, true);
  ASSERT_EQ(ref.kind, HitKind::kBottom);
  EXPECT_NEAR(h.range_m, ref.range_m, 1e-6);
  // Slightly off to the side: still the same spike (it spans +-1 m around its centre node).
  const auto miss = w.cast_ray(Vector3d(100.0, 352.0, 20.0), Vector3d(1, 0, 0), 1000.0);
  EXPECT_EQ(miss.kind, HitKind::kNone);
}

TEST(World, LeastDistanceToPlaneIsAnalytic) {
  const World w(sample(80, 10.0, [](double n, double) { return -(100.0 + 0.5 * n); }));
  for (const Vector3d& p :
       {Vector3d(300, 300, 50), Vector3d(400, 200, 110), Vector3d(250, 250, 200)}) {
    const double dist =
        (100.0 + 0.5 * p.x() - p.z()) / std::sqrt(1.25);  // plane 0.5 n - z + 100 = 0
    const auto d = w.least_distance(p);
    EXPECT_EQ(d.kind, HitKind::kBottom);
    EXPECT_NEAR(d.distance_m, dist, 1e-6);
    EXPECT_NEAR((d.closest_ned - p).norm(), dist, 1e-6);
  }
  // Inside the solid: minus the vertical penetration.
  const auto in = w.least_distance(Vector3d(300, 300, 260.0));
  EXPECT_NEAR(in.distance_m, -10.0, 1e-9);
}

TEST(World, LeastDistanceOnBumpyTerrainMatchesDenseSearch) {
  const World w(sample(40, 10.0, bumpy_elev));
  for (const Vector3d& p :
       {Vector3d(150, 160, 70), Vector3d(201, 233, 90), Vector3d(90, 300, 60)}) {
    const auto d = w.least_distance(p);
    // Dense sampling of the surface around the point is never closer.
    double best = 1e9;
    for (double n = p.x() - 60; n <= p.x() + 60; n += 0.25)
      for (double e = p.y() - 60; e <= p.y() + 60; e += 0.25)
        best = std::min(best, (Vector3d(n, e, w.bottom_depth_m(n, e)) - p).norm());
    EXPECT_LE(d.distance_m, best + 1e-9);
    EXPECT_GT(d.distance_m, best - 0.05);
    EXPECT_NEAR(d.closest_ned.z(), w.bottom_depth_m(d.closest_ned.x(), d.closest_ned.y()), 1e-9);
  }
}

TEST(World, SegmentDistanceFindsTheClosestPointOfTheHullAxis) {
  const World w = World::flat(100.0);
  // Axis from 80 m depth (aft) to 78 m (bow), 4.5 m long: the closest is the aft end.
  const Vector3d a(0, 0, 80.0), b = a + 4.5 * Vector3d(std::cos(0.46), 0, -std::sin(0.46));
  const auto d = w.least_distance_segment(a, b);
  EXPECT_NEAR(d.distance_m, 20.0, 1e-9);
  // Over a ridge: the middle of a horizontal segment is closest.
  const World r(sample(40, 10.0, [](double n, double) {
    return -(100.0 - 40.0 * std::exp(-std::pow((n - 200) / 20, 2)));
  }));
  const auto s = r.least_distance_segment(Vector3d(190, 200, 50), Vector3d(210, 200, 50), 1e-4);
  double best = 1e9;
  for (double t = 0; t <= 1.0; t += 1e-4)
    best = std::min(best, r.least_distance(Vector3d(190 + 20 * t, 200, 50)).distance_m);
  EXPECT_NEAR(s.distance_m, best, 2e-4);
}

// The least-distance search prunes patches with min/max-pyramid and prism bounds and
// tests them best first; it must still find what a dense sampling of the surface finds.
// Rugged terrain (strongly twisted patches), points near (small search square) and far
// above it (the pyramid's best-first path).
TEST(World, LeastDistancePrunedSearchMatchesDenseSampling) {
  const auto rugged = [](double n, double e) {
    return bumpy_elev(n, e) + 8.0 * std::sin(0.9 * n) * std::cos(0.7 * e);
  };
  for (const double cell : {10.0, 2.0}) {
    const World w(sample(static_cast<int>(400.0 / cell), cell, rugged));
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> pos(120.0, 280.0), alt(0.5, 60.0);
    for (int k = 0; k < 12; ++k) {
      const double n = pos(rng), e = pos(rng);
      const Vector3d p(n, e, w.bottom_depth_m(n, e) - alt(rng));
      const auto d = w.least_distance(p);
      ASSERT_EQ(d.kind, HitKind::kBottom);
      double best = 1e9;
      const double r = d.distance_m + 1.0;
      for (double sn = n - r; sn <= n + r; sn += 0.25)
        for (double se = e - r; se <= e + r; se += 0.25)
          best = std::min(best, (Vector3d(sn, se, w.bottom_depth_m(sn, se)) - p).norm());
      // Never farther than a surface sample; and not nearer than the surface: the
      // closest point lies on it at that distance.
      EXPECT_LE(d.distance_m, best + 1e-9) << "cell " << cell << " point " << p.transpose();
      EXPECT_NEAR((d.closest_ned - p).norm(), d.distance_m, 1e-9);
      EXPECT_NEAR(d.closest_ned.z(), w.bottom_depth_m(d.closest_ned.x(), d.closest_ned.y()), 1e-9);
    }
  }
}

// A hint (the closest point of an earlier query) only changes the order of the search.
TEST(World, LeastDistanceHintDoesNotChangeTheResult) {
  for (const Interpolation interp : {Interpolation::kBilinear, Interpolation::kNearest}) {
    const World w = bumpy_under_ice(interp);
    std::mt19937_64 rng(17);
    std::uniform_real_distribution<double> pos(-20.0, 410.0), dep(30.0, 110.0), off(-8.0, 8.0);
    Vector3d near = Vector3d::Constant(std::nan(""));
    for (int k = 0; k < 300; ++k) {
      const Vector3d p(pos(rng), pos(rng), dep(rng));
      const auto plain = w.least_distance(p);
      // The previous query's closest point (unrelated), and one close to this answer.
      const Vector3d close = plain.closest_ned + Vector3d(off(rng), off(rng), 0.0);
      for (const Vector3d& h : {near, close}) {
        const auto hinted = w.least_distance(p, h);
        EXPECT_EQ(hinted.kind, plain.kind);
        EXPECT_NEAR(hinted.distance_m, plain.distance_m,
                    1e-12 * (1.0 + std::fabs(plain.distance_m)))
            << k;
      }
      near = plain.closest_ned;
    }
  }
}

// Found by fuzzing (test/fuzz/crashes/asc): a point far above the bottom of a grid of fine
// cells. The nearest surface is straight below, thousands of metres down, and the search square
// of that half-size outside the grid held billions of patches (tens of seconds per query, at
// every plant tick). The search now stops at its limit (500 m): answers within the limit are
// as they were, and beyond it straight below stays the answer.
TEST(WorldDistance, AFarBottomUnderAFineGridIsFoundWithoutSweepingTheOutside) {
  std::istringstream text(
      "ncols 3\nnrows 2\nxllcenter 0\nyllcenter 0\ncellsize 0.5\nNODATA_value -9999\n"
      "-11000 -11000 -11000\n-11000 -11000 -11000\n");
  const World w(auvsil::world::parse_asc(text, "deep.asc"));
  const auto t0 = std::chrono::steady_clock::now();
  const auto d = w.least_distance(Vector3d(0.5, 0.5, 10.0));
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 0.5);
  EXPECT_NEAR(d.distance_m, 10990.0, 1e-6);
  EXPECT_EQ(d.kind, HitKind::kBottom);
  // Within the limit nothing changed: 400 m above the bottom, the nearest point straight below.
  const auto near = w.least_distance(Vector3d(0.5, 0.5, 10600.0));
  EXPECT_NEAR(near.distance_m, 400.0, 1e-6);
}
