// Sonar validation and ice detection (thesis 10.4) on synthetic beam sets.
#include <gtest/gtest.h>

#include <random>

#include <cmath>
#include <limits>

#include "auvsil/cas/ice_detection.hpp"
#include "auvsil/cas/sonar.hpp"
#include "synthetic.hpp"

namespace auvsil::cas {
namespace {

using test::kDeg;

const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

TEST(SonarValidation, RejectsEveryKindOfBadRange) {
  EXPECT_FALSE(validate_range({kNaN, 1}, 50, 1000).valid);
  EXPECT_FALSE(validate_range({kInf, 1}, 50, 1000).valid);
  EXPECT_FALSE(validate_range({-0.5, 1}, 50, 1000).valid);
  EXPECT_FALSE(validate_range({12.0, -1}, 50, 1000).valid);   // STATUS_INVALID
  EXPECT_FALSE(validate_range({12.0, 7}, 50, 1000).valid);    // unknown status code
  EXPECT_FALSE(validate_range({12.0, 2}, 50, 1000).valid);    // the old HIT_ICE label: unknown
  EXPECT_FALSE(validate_range({80.0, 1}, 50, 1000).valid);    // beyond max range
  EXPECT_FALSE(validate_range({12.0, 1}, kNaN, 1000).valid);  // broken max range
  EXPECT_FALSE(validate_range({12.0, 1}, -5, 1000).valid);
  const Range ok = validate_range({12.0, 1}, 50, 1000);
  EXPECT_TRUE(ok.valid && ok.echo);
  EXPECT_DOUBLE_EQ(ok.range_m, 12.0);
  const Range none = validate_range({50.0, 0}, 50, 1000);
  EXPECT_TRUE(none.valid);
  EXPECT_FALSE(none.echo);
  EXPECT_DOUBLE_EQ(none.range_m, 50.0);
}

TEST(SonarValidation, StaleFutureMissingAndBrokenFramesAreNotUsable) {
  CasParams p;
  const VehicleState s = test::level_state(40);
  EXPECT_FALSE(preprocess_sonar(std::nullopt, s, 1'000'000, p).usable);
  const SonarFrame f = test::open_water_frame(1'000'000);
  EXPECT_TRUE(preprocess_sonar(f, s, 1'100'000, p).usable);
  const SonarMeasurements stale = preprocess_sonar(f, s, 1'500'000, p);  // 0.5 s > 0.35 s
  EXPECT_FALSE(stale.fresh);
  EXPECT_FALSE(stale.usable);
  EXPECT_EQ(stale.valid_fls_beams, 0);  // nothing of a stale frame reaches the logic
  EXPECT_FALSE(preprocess_sonar(f, s, 900'000, p).fresh);  // stamped in the future
  SonarFrame bad = f;
  bad.max_range_m = kNaN;
  EXPECT_FALSE(preprocess_sonar(bad, s, 1'100'000, p).usable);
  SonarFrame half = f;
  for (int i = 0; i < 23; ++i) half.fls[i] = {kNaN, 1};
  const SonarMeasurements h = preprocess_sonar(half, s, 1'100'000, p);
  EXPECT_EQ(h.valid_fls_beams, 22);
  EXPECT_FALSE(h.usable);  // fewer than half the beams
  for (int i = 0; i < 23; ++i) EXPECT_FALSE(h.fls[i].valid);
}

TEST(SonarValidation, FlsPointGeometryInNed) {
  CasParams p;                                        // mount [2.2, 0, 0.1]
  VehicleState s = test::level_state(40, 90 * kDeg);  // heading east
  s.north_m = 100;
  s.east_m = 200;
  SonarFrame f = test::open_water_frame(0);
  f.fls[22] = {10.0, 1};  // centre beam, elevation 0
  f.fls[44] = {20.0, 1};  // top beam, +22.5 deg
  const SonarMeasurements m = preprocess_sonar(f, s, 50'000, p);
  ASSERT_TRUE(m.fls[22].echo);
  EXPECT_NEAR(m.fls[22].ned_rel_m.y(), 12.2, 1e-9);  // east
  EXPECT_NEAR(m.fls[22].ned_rel_m.x(), 0.0, 1e-9);
  EXPECT_NEAR(m.fls[22].forward_m, 12.2, 1e-9);
  EXPECT_NEAR(m.fls[22].depth_m, 40.1, 1e-9);
  EXPECT_NEAR(m.fls[44].depth_m, 40.1 - 20 * std::sin(22.5 * kDeg), 1e-9);
  // Nose up 10 deg: the centre beam point rises by r sin(10 deg) (+ the mount lever).
  s.pitch_rad = 10 * kDeg;
  const SonarMeasurements mp = preprocess_sonar(f, s, 50'000, p);
  EXPECT_NEAR(mp.fls[22].depth_m, 40 - 12.2 * std::sin(10 * kDeg) + 0.1 * std::cos(10 * kDeg),
              1e-9);
  EXPECT_NEAR(m.closest_echo_m, 10.0, 1e-12);
}

// ---- ice -------------------------------------------------------------------------------

FlsPoint pt(double s, double z) {
  FlsPoint p;
  p.valid = p.echo = true;
  p.forward_m = s;
  p.ned_rel_m = Eigen::Vector3d(s, 0, z);
  p.depth_m = 50 + z;
  return p;
}

TEST(IceClassification, PairsByFigure10_3) {
  const double lim = 70 * kDeg;
  EXPECT_EQ(classify_pair(pt(30, -15), pt(40, -15), lim), PairClass::kIce);   // level ice above
  EXPECT_EQ(classify_pair(pt(40, 10), pt(30, 20), lim), PairClass::kBottom);  // slope rising ahead
  EXPECT_EQ(classify_pair(pt(40, 20), pt(30, 20), lim), PairClass::kBottom);  // flat bottom below
  // Overhang at 60 deg from horizontal: ice; at 80 deg: not (handled as a wall, 10.4).
  EXPECT_EQ(classify_pair(pt(30, -10), pt(30 + 5 / std::tan(60 * kDeg), -5), lim), PairClass::kIce);
  EXPECT_EQ(classify_pair(pt(30, -10), pt(30 + 5 / std::tan(80 * kDeg), -5), lim),
            PairClass::kBottom);
  EXPECT_EQ(classify_pair(pt(30, -10), pt(30, -5), lim), PairClass::kBottom);  // vertical wall
  FlsPoint none = pt(50, -20);
  none.echo = false;
  EXPECT_EQ(classify_pair(none, pt(40, -15), lim), PairClass::kNoPair);
}

struct IceCase {
  test::Solid solid;
  VehicleState state;
};

SonarMeasurements scan(const test::Solid& solid, const VehicleState& s, double quantum = 0.0) {
  test::SyntheticSonar sonar;
  sonar.quantum_m = quantum;
  CasParams p;
  p.fls_beam_across_rad = 0.0;  // a pencil beam, as this synthetic sonar casts
  return preprocess_sonar(sonar.frame(solid, s, 0, false), s, 50'000, p);
}

TEST(IceDetection, LevelIceWithin5cm) {
  // Level ice underside at 30 m, flat bottom at 120 m.
  const test::Solid solid = [](double, double, double z) { return z <= 30.0 || z >= 120.0; };
  for (double depth : {40.0, 43.0}) {
    for (double pitch : {0.0, 8.0, -4.0}) {
      for (double roll : {0.0, 4.0}) {
        VehicleState s = test::level_state(depth, 30 * kDeg);
        s.pitch_rad = pitch * kDeg;
        s.roll_rad = roll * kDeg;
        for (double q : {0.0, 0.1}) {  // exact and 0.1 m range iteration
          const auto d = scan_ice_depth(scan(solid, s, q), 70 * kDeg);
          ASSERT_TRUE(d.has_value()) << depth << " " << pitch << " " << roll;
          EXPECT_NEAR(*d, 30.0, 0.05) << depth << " " << pitch << " " << roll << " q " << q;
        }
      }
    }
  }
}

TEST(IceDetection, LevelIceWithin5cmWithLinesAcrossTheBeam) {
  // As the emulator: the shortest of 3 lines across each 15 deg beam. Nose down (or rolled),
  // an edge line looks more upward than the centre and returns first; taking the echo along
  // the beam centre put the ice 0.1 m too deep in closed loop. The estimate takes the beam's
  // most upward direction.
  const test::Solid solid = [](double, double, double z) { return z <= 30.0 || z >= 120.0; };
  test::SyntheticSonar sonar;
  sonar.fls_lines_across = 3;
  sonar.step_m = 0.002;
  CasParams p;
  double worst_centre_m = 0.0;
  for (double depth : {40.0, 43.0}) {
    for (double pitch : {-5.0, -2.0, 0.0, 6.0}) {
      for (double roll : {-1.0, 0.0, 0.8}) {
        VehicleState s = test::level_state(depth, 30 * kDeg);
        s.pitch_rad = pitch * kDeg;
        s.roll_rad = roll * kDeg;
        const SonarMeasurements m = preprocess_sonar(sonar.frame(solid, s, 0, false), s, 50'000, p);
        const auto d = scan_ice_depth(m, 70 * kDeg);
        ASSERT_TRUE(d.has_value()) << depth << " " << pitch << " " << roll;
        EXPECT_NEAR(*d, 30.0, 0.05) << depth << " " << pitch << " " << roll;
        for (const FlsPoint& pt : m.fls)
          if (pt.echo && pt.depth_m < 35.0)
            worst_centre_m = std::max(worst_centre_m, pt.depth_m - 30.0);
      }
    }
  }
  EXPECT_GT(worst_centre_m, 0.1);  // the beam-centre estimate would miss the target
}

TEST(IceDetection, KeelGivesTheLowestIcePoint) {
  // Level ice at 30 m with a keel ahead: flanks at 45 deg down to a flat bottom at 37 m
  // for 26..34 m ahead of the vehicle (north).
  const test::Solid solid = [](double n, double, double z) {
    double ice = 30.0;
    if (n > 19 && n < 41) ice = std::min(37.0, 30.0 + std::min(n - 19.0, 41.0 - n));
    return z <= ice || z >= 150.0;
  };
  const VehicleState s = test::level_state(46);
  const auto d = scan_ice_depth(scan(solid, s, 0.1), 70 * kDeg);
  ASSERT_TRUE(d.has_value());
  EXPECT_NEAR(*d, 37.0, 0.05);
}

TEST(IceDetection, BottomOverhangIsNotIce) {
  // A rock ledge (40..50 m deep) protruding towards the vehicle from a cliff: its underside
  // is an overhang, but the top beams see the ledge's vertical front face first: bottom, stop.
  const test::Solid ledge = [](double n, double, double z) {
    return (n >= 35 && z >= 40 && z <= 50) || (n >= 50 && z >= 40) || z >= 90;
  };
  const VehicleState s = test::level_state(55);
  const SonarMeasurements m = scan(ledge, s);
  EXPECT_FALSE(scan_ice_depth(m, 70 * kDeg).has_value());
  // A thin slab with open water above: the top beams run to max range: search stops.
  const test::Solid slab = [](double n, double, double z) {
    return (n >= 20 && z >= 48 && z <= 50) || z >= 90;
  };
  const SonarMeasurements m2 = scan(slab, s);
  int slab_echoes = 0;
  for (const auto& p : m2.fls) slab_echoes += p.echo && p.depth_m < 50.5;
  ASSERT_GT(slab_echoes, 3);                                // the underside is seen...
  EXPECT_FALSE(scan_ice_depth(m2, 70 * kDeg).has_value());  // ...but not taken for ice
  // The same underside with ice geometry reached from the top would be ice: the stop rule
  // is what protects (sanity check of the test itself).
  const test::Solid ice_like = [](double n, double, double z) {
    return (n >= 5 && z <= 50) || z >= 90;
  };
  EXPECT_TRUE(scan_ice_depth(scan(ice_like, s), 70 * kDeg).has_value());
}

TEST(IceDetection, ContinuousUpdateKeepsDeepestAndResets) {
  const auto level = [](double depth) {
    return [depth](double, double, double z) { return z <= depth || z >= 150.0; };
  };
  IceDetector det(70 * kDeg);
  EXPECT_FALSE(det.detected());
  det.update(scan(level(30), test::level_state(45)));
  EXPECT_NEAR(det.ice_depth_m(), 30, 0.05);
  det.update(scan(level(33), test::level_state(45)));
  EXPECT_NEAR(det.ice_depth_m(), 33, 0.05);
  det.update(scan(level(30), test::level_state(45)));  // shallower ice: keep the deepest
  EXPECT_NEAR(det.ice_depth_m(), 33, 0.05);
  det.update(scan([](double, double, double z) { return z >= 150.0; }, test::level_state(45)));
  EXPECT_NEAR(det.ice_depth_m(), 33, 0.05);  // open water scan: no change
  det.reset();
  EXPECT_FALSE(det.detected());
  EXPECT_TRUE(det.ever_detected());
  EXPECT_NEAR(det.last_reset_depth_m(), 33, 0.05);  // kept for the reflexive climb limit
  EXPECT_DOUBLE_EQ(min_depth_m(false, 0, 15), 15.0);
  EXPECT_DOUBLE_EQ(min_depth_m(true, 30, 15), 45.0);
}

TEST(IceDetection, RolledScansAreNotUsed) {
  const auto level = [](double, double, double z) { return z <= 30.0 || z >= 150.0; };
  IceDetector det(70 * kDeg, 5 * kDeg);
  VehicleState rolled = test::level_state(45);
  rolled.roll_rad = 20 * kDeg;
  EXPECT_FALSE(det.update(scan(level, rolled)).has_value());
  EXPECT_FALSE(det.detected());
  EXPECT_TRUE(det.update(scan(level, test::level_state(45))).has_value());
  EXPECT_NEAR(det.ice_depth_m(), 30, 0.05);
}

TEST(IceDetection, NoIceFromOpenWaterOrBottomOnlyOrHorizontalFan) {
  const VehicleState s = test::level_state(45);
  EXPECT_FALSE(
      scan_ice_depth(scan([](double, double, double z) { return z >= 60.0; }, s), 70 * kDeg));
  // A hill face rising ahead above the vehicle's depth: bottom.
  const test::Solid hill = [](double n, double, double z) {
    return z >= 80 - 1.2 * std::max(0.0, n - 10);
  };
  EXPECT_FALSE(scan_ice_depth(scan(hill, s), 70 * kDeg));
  SonarMeasurements m = scan([](double, double, double z) { return z <= 30.0; }, s);
  m.fls_configuration = FlsConfiguration::kHorizontal;
  EXPECT_FALSE(scan_ice_depth(m, 70 * kDeg));
}

}  // namespace
// ---- range noise (not in the thesis): runs of beams and confirmation over scans -------------

SonarMeasurements noisy_scan(const test::Solid& solid, const VehicleState& s, double sigma_m,
                             std::mt19937& rng) {
  test::SyntheticSonar sonar;
  CasParams p;
  p.fls_beam_across_rad = 0.0;
  SonarFrame f = sonar.frame(solid, s, 0, false);
  std::normal_distribution<double> n(0.0, sigma_m);
  for (auto& r : f.fls)
    if (r.status == static_cast<int8_t>(Status::kValid)) r.range_m += n(rng);
  return preprocess_sonar(f, s, 50'000, p);
}

TEST(IceDetection, NoisyWallPassesAsIceInPairsButNotInRunsOfFive) {
  // A wall 30 m ahead rising to 5 m below the surface, vehicle at 40 m: every beam on it.
  const test::Solid wall = [](double n, double, double z) { return n >= 30.0 && z >= 5.0; };
  const VehicleState s = test::level_state(40);
  std::mt19937 rng(4);
  int pairs = 0, runs = 0;
  IceDetector det(70 * kDeg, 1 * kDeg, {5, 2, 2.0, 0.0});
  for (int k = 0; k < 300; ++k) {
    const SonarMeasurements m = noisy_scan(wall, s, 0.3, rng);
    pairs += scan_ice_depth(m, 70 * kDeg, 2).has_value();
    runs += scan_ice_depth(m, 70 * kDeg, 5).has_value();
    det.update(m);
  }
  EXPECT_GT(pairs, 30);  // the thesis's pairs, 0.5 m apart, see phantom ice in noise
  EXPECT_LT(runs * 5, pairs) << runs << " of 300 scans";  // runs of five, far fewer...
  EXPECT_FALSE(det.detected());  // ...and never two scans running: no ice held
  // Noise-free, both say bottom.
  EXPECT_FALSE(scan_ice_depth(scan(wall, s), 70 * kDeg, 2).has_value());
}

TEST(IceDetection, NoisyLevelIceIsStillFoundInRunsOfFive) {
  const test::Solid ice = [](double, double, double z) { return z <= 30.0 || z >= 120.0; };
  const VehicleState s = test::level_state(43);  // the top beams only reach the ice
  std::mt19937 rng(5);
  IceDetector det(70 * kDeg, 1 * kDeg, {5, 2, 2.0, 0.0});
  int found = 0;
  for (int k = 0; k < 100; ++k) {
    const SonarMeasurements m = noisy_scan(ice, s, 0.15, rng);
    found += scan_ice_depth(m, 70 * kDeg, 5).has_value();
    det.update(m);
  }
  EXPECT_GT(found, 90);
  ASSERT_TRUE(det.detected());
  EXPECT_NEAR(det.ice_depth_m(), 30.0, 0.6);  // the deepest of means of two noisy scans
}

TEST(IceDetection, ConfirmationNeedsConsecutiveAgreeingScans) {
  const auto level = [](double depth) {
    return [depth](double, double, double z) { return z <= depth || z >= 150.0; };
  };
  const test::Solid open = [](double, double, double z) { return z >= 150.0; };
  const VehicleState s = test::level_state(45);
  IceDetector det(70 * kDeg, 1 * kDeg, {2, 2, 2.0, 0.0});
  det.update(scan(level(30), s));
  EXPECT_FALSE(det.detected());  // one scan is not enough
  det.update(scan(open, s));
  det.update(scan(level(30), s));
  EXPECT_FALSE(det.detected());  // not consecutive
  det.update(scan(level(33), s));
  EXPECT_FALSE(det.detected());  // consecutive, 3 m apart: more than the tolerance
  det.update(scan(level(34), s));
  ASSERT_TRUE(det.detected());
  EXPECT_NEAR(det.ice_depth_m(), 33.5, 0.05);  // their mean
}

TEST(IceDetection, RolledScansGiveProvisionalIceUntilALevelOne) {
  const auto level = [](double depth) {
    return [depth](double, double, double z) { return z <= depth || z >= 150.0; };
  };
  VehicleState rolled = test::level_state(45);
  rolled.roll_rad = 20 * kDeg;
  IceDetector thesis(70 * kDeg, 1 * kDeg);
  thesis.update(scan(level(30), rolled));
  EXPECT_FALSE(thesis.detected());  // the thesis's detector ignores rolled scans
  IceDetector det(70 * kDeg, 1 * kDeg, {2, 1, 2.0, 45 * kDeg});
  det.update(scan(level(30), rolled));
  ASSERT_TRUE(det.detected());
  EXPECT_TRUE(det.provisional());
  det.update(scan(level(28), test::level_state(45)));  // a level scan replaces it, shallower too
  EXPECT_FALSE(det.provisional());
  EXPECT_NEAR(det.ice_depth_m(), 28.0, 0.05);
  det.update(scan(level(35), rolled));  // ice held: rolled scans change nothing
  EXPECT_NEAR(det.ice_depth_m(), 28.0, 0.05);
}

}  // namespace auvsil::cas
