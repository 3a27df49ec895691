// Sonar geometry and the accuracy tests of thesis 4.4, tighter.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "auvsil/math/rotation.hpp"
#include "auvsil/runtime/errors.hpp"
#include "auvsil/sensors/fls_image.hpp"
#include "auvsil/sensors/sonar.hpp"
#include "auvsil/sensors/sonar_config.hpp"
#include "auvsil/sensors/sonar_wire.hpp"
#include "auvsil/sonar_image_t.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/sonar_truth_t.hpp"

using namespace auvsil::sensors;
using auvsil::world::AscGrid;
using auvsil::world::Interpolation;
using auvsil::world::World;
using auvsil::world::WorldOptions;
using Eigen::Vector3d;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

AscGrid sample(int n, double cell, const std::function<double(double, double)>& elev, double n0,
               double e0) {
  AscGrid g;
  g.ncols = g.nrows = n;
  g.cell_m = cell;
  g.xll_east_m = e0 - 0.5 * cell;
  g.yll_north_m = n0 - 0.5 * cell;
  g.data.resize(static_cast<size_t>(n) * n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      g.data[static_cast<size_t>(r) * n + c] = elev(n0 + (n - 1 - r) * cell, e0 + c * cell);
  return g;
}

Vector3d mount_ned(const Pose& p, const Vector3d& body) {
  return Vector3d(p.north_m, p.east_m, p.depth_m) +
         auvsil::math::rotation_body_to_ned(p.roll_rad, p.pitch_rad, p.yaw_rad) * body;
}

double profile_depth(double n, double e) {
  return 60.0 + 0.04 * n + 0.02 * e - 5e-5 * n * e;
}
}  // namespace

TEST(SonarGeometry, ThesisTable41) {
  const SonarModel m(SonarConfig::thesis_default());
  EXPECT_EQ(m.line_count(), 157);  // 1 + 1 + 10 + 10 + 45 x 3
  EXPECT_NEAR((m.vertical_altimeter_line().dir_body - Vector3d(0, 0, 1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m.forward_altimeter_line().dir_body - Vector3d(1, 0, 1).normalized()).norm(), 0.0,
              1e-12);
  const auto& stbd = m.sss_starboard_lines();
  ASSERT_EQ(stbd.size(), 10u);
  EXPECT_NEAR(std::acos(stbd.front().dir_body.z()), 10.0 * kDeg, 1e-12);  // from nadir
  EXPECT_NEAR(std::acos(stbd.back().dir_body.z()), 80.0 * kDeg, 1e-12);
  for (const auto& l : stbd) EXPECT_GT(l.dir_body.y(), 0.0);
  for (const auto& l : m.sss_port_lines()) EXPECT_LT(l.dir_body.y(), 0.0);
  EXPECT_NEAR(m.fls_beam_angle_rad(0), -22.0 * kDeg, 1e-12);
  EXPECT_NEAR(m.fls_beam_angle_rad(44), 22.0 * kDeg, 1e-12);
  // Beam 0 (lowest) points down; its 3 lines span 15 deg across (horizontally).
  const auto& b0 = m.fls_lines(0);
  ASSERT_EQ(b0.size(), 3u);
  EXPECT_NEAR(b0[1].dir_body.z(), std::sin(22.0 * kDeg), 1e-12);
  EXPECT_NEAR(std::atan2(b0[0].dir_body.y(), b0[0].dir_body.x()), -7.5 * kDeg, 1e-12);
  EXPECT_NEAR(std::atan2(b0[2].dir_body.y(), b0[2].dir_body.x()), 7.5 * kDeg, 1e-12);
}

TEST(SonarGeometry, RefusesImpossibleConfig) {
  SonarConfig c = SonarConfig::thesis_default();
  c.sss_port.lines = 1;
  EXPECT_THROW(SonarModel{c}, auvsil::runtime::ConfigError);
  c = SonarConfig::thesis_default();
  c.max_range_m = -1.0;
  EXPECT_THROW(SonarModel{c}, auvsil::runtime::ConfigError);
  c = SonarConfig::thesis_default();
  c.noise.dropout_probability = 1.5;
  EXPECT_THROW(SonarModel{c}, auvsil::runtime::ConfigError);
}

// Thesis 4.4, tighter: the vertical altimeter along a known profile within 1 mm.
TEST(SonarAccuracy, AltimeterAlongProfileWithin1mm) {
  const World w(sample(
      70, 10.0, [](double n, double e) { return -profile_depth(n, e); }, 0.0, 0.0));
  const SonarModel m(SonarConfig::thesis_default());
  for (int k = 0; k < 300; ++k) {
    Pose p;
    p.north_m = 20.0 + 2.1 * k;
    p.east_m = 30.0 + 1.3 * k;
    p.depth_m = profile_depth(p.north_m, p.east_m) - 25.0;
    p.yaw_rad = 0.7;
    const SonarReadings s = m.measure(w, p);
    const Vector3d mp = mount_ned(p, m.config().vertical_altimeter.position_body_m);
    ASSERT_EQ(s.vertical_altimeter.kind, ReturnKind::kBottom);
    EXPECT_NEAR(s.vertical_altimeter.range_m, profile_depth(mp.x(), mp.y()) - mp.z(), 1e-3);
  }
}

// Thesis fig. 4.6, tighter: horizontal FLS facing a vertical wall 40 m ahead.
TEST(SonarAccuracy, HorizontalFlsAgainstWallEveryBeamWithin1mm) {
  SonarConfig c = SonarConfig::thesis_default();
  c.fls.configuration = FlsConfiguration::kHorizontal;
  const SonarModel m(c);
  const double wall_n = 42.2;  // 40 m ahead of the FLS at body x = 2.2 m
  WorldOptions o;
  o.interpolation = Interpolation::kNearest;
  // Cell centres every 10 m from -197.8: the cell boundary at 42.2 m is the wall face.
  const World w(sample(
                    40, 10.0, [&](double n, double) { return n > wall_n ? 0.0 : -300.0; },
                    wall_n - 5.0 - 240.0, -195.0),
                std::nullopt, o);
  for (double yaw_deg : {0.0, 4.0}) {
    Pose p;
    p.depth_m = 100.0;
    p.yaw_rad = yaw_deg * kDeg;
    const SonarReadings s = m.measure(w, p);
    EXPECT_EQ(s.fls_configuration, FlsConfiguration::kHorizontal);
    const Vector3d mp = mount_ned(p, c.fls.position_body_m);
    for (int b = 0; b < kFlsBeams; ++b) {
      const double bearing =
          s.fls_beam_angle_rad[b] + p.yaw_rad;  // world bearing of the beam centre line
      const double expect = (wall_n - mp.x()) / std::cos(bearing);
      ASSERT_EQ(s.fls[b].kind, ReturnKind::kBottom) << b;
      EXPECT_NEAR(s.fls[b].range_m, expect, 1e-3) << "beam " << b;
      if (yaw_deg == 0.0) {
        EXPECT_NEAR(s.fls[b].range_m, 40.0 / std::cos((b - 22) * kDeg), 1e-3);
      }
    }
    EXPECT_LT(s.fls[0].range_m, 50.0);
  }
}

// Side-scan over a flat bottom at a known altitude and roll: the analytic shortest range.
TEST(SonarAccuracy, SideScanFlatBottomAltitudeAndRoll) {
  const double bottom = 150.0;
  const World w = World::flat(bottom);
  const SonarModel m(SonarConfig::thesis_default());
  for (double roll_deg : {0.0, 5.0, 12.0, -20.0, 30.0, 60.0}) {
    Pose p;
    p.depth_m = 130.0;
    p.roll_rad = roll_deg * kDeg;
    p.yaw_rad = 1.1;
    const SonarReadings s = m.measure(w, p);
    // Roll phi turns a starboard line at theta from nadir to theta - phi from the vertical,
    // a port line to theta + phi.
    auto shortest = [&](const SideScanMount& mt, double side) {
      const Vector3d mp = mount_ned(p, mt.position_body_m);
      double best = m.config().max_range_m;
      for (int k = 0; k < mt.lines; ++k) {
        const double th = mt.min_from_nadir_rad +
                          (mt.max_from_nadir_rad - mt.min_from_nadir_rad) * k / (mt.lines - 1);
        const double from_vertical = th - side * p.roll_rad;
        if (std::cos(from_vertical) <= 0.0) continue;
        best = std::min(best, (bottom - mp.z()) / std::cos(from_vertical));
      }
      return best;
    };
    const double stbd = shortest(m.config().sss_starboard, 1.0),
                 port = shortest(m.config().sss_port, -1.0);
    EXPECT_NEAR(s.sss_starboard.range_m, stbd, 1e-9) << roll_deg;
    EXPECT_NEAR(s.sss_port.range_m, port, 1e-9) << roll_deg;
    EXPECT_EQ(s.sss_port.kind, port < 50.0 ? ReturnKind::kBottom : ReturnKind::kNone) << roll_deg;
    EXPECT_EQ(s.sss_starboard.kind, stbd < 50.0 ? ReturnKind::kBottom : ReturnKind::kNone)
        << roll_deg;
  }
  // Level at 20 m altitude the shortest is the 10 deg line: 20 / cos 10 deg from the mount.
  Pose level;
  level.depth_m = 130.0;
  const SonarReadings s = m.measure(w, level);
  EXPECT_NEAR(s.sss_starboard.range_m, (bottom - 130.0) / std::cos(10.0 * kDeg), 1e-9);
}

// Under level ice at 30 m, the topmost vertical-FLS beams see the ice at the analytic range.
TEST(SonarAccuracy, TopBeamsUnderLevelIce) {
  const World w = World::flat(250.0, 30.0);
  const SonarModel m(SonarConfig::thesis_default());
  Pose p;
  p.depth_m = 45.0;
  p.yaw_rad = -0.4;
  const SonarReadings s = m.measure(w, p);
  const Vector3d mp = mount_ned(p, m.config().fls.position_body_m);
  int ice_beams = 0;
  for (int b = 0; b < kFlsBeams; ++b) {
    const double el = s.fls_beam_angle_rad[b];
    const double up = el + 7.5 * kDeg * 0.0;  // across-beam lines are horizontal: same elevation
    const double r = el > 0.0 ? (mp.z() - 30.0) / std::sin(up) : 1e9;
    if (r <= 50.0) {
      ASSERT_EQ(s.fls[b].kind, ReturnKind::kIce) << b;
      EXPECT_NEAR(s.fls[b].range_m, r, 1e-9) << b;
      ++ice_beams;
    } else {
      EXPECT_EQ(s.fls[b].kind, ReturnKind::kNone) << b;
      EXPECT_DOUBLE_EQ(s.fls[b].range_m, 50.0);
    }
  }
  EXPECT_GE(ice_beams, 4);  // beams 40..44 (18..22 deg)
  EXPECT_EQ(s.vertical_altimeter.kind, ReturnKind::kNone);
}

TEST(SonarNoise, OffByDefaultSeededWhenOn) {
  const World w = World::flat(100.0);
  SonarConfig c = SonarConfig::thesis_default();
  Pose p;
  p.depth_m = 80.0;
  const SonarReadings clean = SonarModel(c).measure(w, p, 5);
  EXPECT_NEAR(clean.vertical_altimeter.range_m, 20.0 - 0.375, 1e-12);
  c.noise.enabled = true;
  c.noise.range_sigma_m = 0.1;
  c.noise.seed = 9;
  const SonarModel noisy(c);
  const SonarReadings a = noisy.measure(w, p, 1000), b = noisy.measure(w, p, 1000),
                      d = noisy.measure(w, p, 2000);
  EXPECT_DOUBLE_EQ(a.vertical_altimeter.range_m, b.vertical_altimeter.range_m);
  EXPECT_NE(a.vertical_altimeter.range_m, d.vertical_altimeter.range_m);
  // Statistics over many keys: mean ~ truth, sigma ~ 0.1 + 0.002 r.
  double sum = 0, sum2 = 0;
  const int n = 4000;
  for (int k = 0; k < n; ++k) {
    const double e =
        noisy.measure(w, p, k).vertical_altimeter.range_m - clean.vertical_altimeter.range_m;
    sum += e;
    sum2 += e * e;
  }
  const double sigma = 0.1 + 0.002 * clean.vertical_altimeter.range_m;
  EXPECT_NEAR(sum / n, 0.0, 4 * sigma / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(sum2 / n), sigma, 0.1 * sigma);
  c.noise.dropout_probability = 1.0;
  const SonarReadings dead = SonarModel(c).measure(w, p, 1);
  EXPECT_EQ(dead.vertical_altimeter.kind, ReturnKind::kInvalid);
  EXPECT_EQ(dead.fls[10].kind, ReturnKind::kInvalid);
  EXPECT_DOUBLE_EQ(dead.sss_port.range_m, 50.0);
}

TEST(SonarMessage, RangesCarryStatusOnlyTruthCarriesLabels) {
  const World w = World::flat(60.0, 10.0);
  const SonarModel m(SonarConfig::thesis_default());
  Pose p;
  p.depth_m = 40.0;
  p.pitch_rad = 0.4;  // the upper FLS beams reach the ice
  const SonarReadings s = m.measure(w, p);
  auvsil::sonar_ranges_t msg{};
  to_message(s, msg);
  EXPECT_DOUBLE_EQ(msg.max_range_m, 50.0);
  EXPECT_EQ(msg.vertical_altimeter_status, auvsil::sonar_ranges_t::STATUS_VALID);
  EXPECT_DOUBLE_EQ(msg.vertical_altimeter_m, s.vertical_altimeter.range_m);
  EXPECT_EQ(msg.fls_configuration, auvsil::sonar_ranges_t::FLS_VERTICAL);
  EXPECT_DOUBLE_EQ(msg.fls_beam_angle_rad[0], -22.0 * kDeg);
  auvsil::sonar_truth_t truth{};
  to_truth_message(s, truth);
  int ice = 0, bottom = 0;
  for (int b = 0; b < kFlsBeams; ++b) {
    // Bottom and ice echoes look the same on the wire; only the truth tells them apart.
    if (truth.fls_hit[b] == auvsil::sonar_truth_t::HIT_ICE) ++ice;
    if (truth.fls_hit[b] == auvsil::sonar_truth_t::HIT_BOTTOM) ++bottom;
    EXPECT_EQ(msg.fls_status[b], truth.fls_hit[b] == auvsil::sonar_truth_t::HIT_NONE
                                     ? auvsil::sonar_ranges_t::STATUS_NO_ECHO
                                     : auvsil::sonar_ranges_t::STATUS_VALID)
        << b;
  }
  EXPECT_GT(ice, 0);
  EXPECT_EQ(truth.vertical_altimeter_hit, auvsil::sonar_truth_t::HIT_BOTTOM);
  std::vector<uint8_t> buf(msg.getEncodedSize());
  EXPECT_GT(msg.encode(buf.data(), 0, static_cast<int>(buf.size())), 0);
}

namespace {
auvsil::faults::Fault sonar_fault(const char* target, auvsil::faults::Kind kind, double value,
                                  int first = -1, int last = -1) {
  auvsil::faults::Fault f;
  f.target = target;
  f.kind = kind;
  f.value = value;
  f.start_us = 1'000'000;
  f.duration_s = 2.0;
  f.beam_first = first;
  f.beam_last = last;
  f.seed = 3;
  EXPECT_EQ(auvsil::faults::check(f), "");
  return f;
}
}  // namespace

TEST(SonarFaults, EachKindOnItsTargetOverItsWindowOnly) {
  using auvsil::faults::Kind;
  const World w = World::flat(100.0);
  const SonarModel m(SonarConfig::thesis_default());
  Pose p;
  p.depth_m = 80.0;
  const SonarReadings clean = m.measure(w, p);
  const double valt = clean.vertical_altimeter.range_m;  // 19.625 m
  auto faulted = [&](const auvsil::faults::Fault& f, int64_t t_us) {
    auvsil::faults::Schedule sched;
    sched.add(f);
    SonarReadings r = clean;
    apply_faults(sched, t_us, r);
    return r;
  };
  const int64_t in = 2'000'000, before = 999'999, after = 3'000'000;
  auto v = [&](Kind k, double value, int64_t t) {
    return faulted(sonar_fault("vertical_altimeter", k, value), t).vertical_altimeter;
  };
  EXPECT_EQ(v(Kind::kDropout, 0, in).kind, ReturnKind::kInvalid);
  EXPECT_EQ(v(Kind::kDropout, 0, before).kind, ReturnKind::kBottom);
  EXPECT_EQ(v(Kind::kDropout, 0, after).kind, ReturnKind::kBottom);
  EXPECT_DOUBLE_EQ(v(Kind::kStuck, 5.0, in).range_m, 5.0);
  EXPECT_DOUBLE_EQ(v(Kind::kBias, -2.0, in).range_m, valt - 2.0);
  EXPECT_DOUBLE_EQ(v(Kind::kScale, 2.0, in).range_m, 2.0 * valt);
  EXPECT_EQ(v(Kind::kScale, 3.0, in).kind, ReturnKind::kNone);  // beyond max range: no echo
  EXPECT_EQ(v(Kind::kMaxRange, 0, in).kind, ReturnKind::kNone);
  EXPECT_DOUBLE_EQ(v(Kind::kMaxRange, 0, in).range_m, 50.0);
  EXPECT_DOUBLE_EQ(v(Kind::kSpurious, 4.0, in).range_m, 4.0);    // ghost in front
  EXPECT_DOUBLE_EQ(v(Kind::kSpurious, 30.0, in).range_m, valt);  // behind the bottom: unseen
  EXPECT_NE(v(Kind::kNoise, 0.5, in).range_m, valt);
  // Other sonars are untouched.
  const SonarReadings r = faulted(sonar_fault("vertical_altimeter", Kind::kDropout, 0), in);
  EXPECT_DOUBLE_EQ(r.forward_altimeter.range_m, clean.forward_altimeter.range_m);
  EXPECT_EQ(r.fls[22].kind, clean.fls[22].kind);
  EXPECT_EQ(r.faulted_returns, 1);
  EXPECT_EQ(r.truth.vertical_altimeter.kind, ReturnKind::kBottom);  // truth stays truth
}

TEST(SonarFaults, FlsBeamRangeAndGhostLayerOverOpenWater) {
  using auvsil::faults::Kind;
  const World w = World::flat(100.0);
  const SonarModel m(SonarConfig::thesis_default());
  Pose p;
  p.depth_m = 60.0;  // the upper FLS beams see nothing within 50 m
  const SonarReadings clean = m.measure(w, p);
  ASSERT_EQ(clean.fls[44].kind, ReturnKind::kNone);
  auvsil::faults::Schedule sched;
  sched.add(sonar_fault("fls", Kind::kSpurious, 12.0, 40, 44));
  SonarReadings r = clean;
  apply_faults(sched, 2'000'000, r);
  for (int b = 0; b < kFlsBeams; ++b) {
    if (b >= 40) {
      EXPECT_EQ(r.fls[b].kind, ReturnKind::kEcho) << b;  // a ghost ice layer ahead and above
      EXPECT_DOUBLE_EQ(r.fls[b].range_m, 12.0) << b;
    } else {
      EXPECT_EQ(r.fls[b].kind, clean.fls[b].kind) << b;
      EXPECT_DOUBLE_EQ(r.fls[b].range_m, clean.fls[b].range_m) << b;
    }
  }
  EXPECT_EQ(r.faulted_returns, 5);
  auvsil::sonar_ranges_t msg{};
  to_message(r, msg);
  EXPECT_EQ(msg.fls_status[44], auvsil::sonar_ranges_t::STATUS_VALID);
  auvsil::sonar_truth_t truth{};
  to_truth_message(r, truth);
  EXPECT_EQ(truth.fls_hit[44], auvsil::sonar_truth_t::HIT_NONE);  // nothing really there
  EXPECT_EQ(truth.faulted_returns, 5);
}

TEST(SonarFaults, NoiseFaultIsSeededAndHasItsSigma) {
  const World w = World::flat(100.0);
  const SonarModel m(SonarConfig::thesis_default());
  Pose p;
  p.depth_m = 90.0;
  const SonarReadings clean = m.measure(w, p);
  for (int i = 0; i < 10; ++i) ASSERT_EQ(clean.fls[i].kind, ReturnKind::kBottom) << i;
  auvsil::faults::Fault f = sonar_fault("fls", auvsil::faults::Kind::kNoise, 0.4);
  f.duration_s = 0.0;
  auvsil::faults::Schedule sched;
  sched.add(f);
  double sum = 0, sum2 = 0;
  int n = 0;
  for (int k = 0; k < 400; ++k) {
    SonarReadings a = clean, b = clean;
    const int64_t t = 1'000'000 + k * 100'000;
    apply_faults(sched, t, a);
    apply_faults(sched, t, b);
    for (int i = 0; i < 10; ++i) {  // beams that see the bottom (below -11.5 deg)
      ASSERT_DOUBLE_EQ(a.fls[i].range_m, b.fls[i].range_m);
      const double e = a.fls[i].range_m - clean.fls[i].range_m;
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  EXPECT_NEAR(sum / n, 0.0, 0.02);
  EXPECT_NEAR(std::sqrt(sum2 / n), 0.4, 0.02);
}

TEST(SonarConfigFile, RepoFileMatchesThesisAndRefusesBadValues) {
  const SonarFileConfig f = load_sonar_config(AUVSIL_SOURCE_DIR "/config/sensors/sonar.yaml");
  const SonarConfig d = SonarConfig::thesis_default();
  EXPECT_DOUBLE_EQ(f.sonar.max_range_m, 50.0);
  EXPECT_NEAR(f.sonar.forward_altimeter.depression_rad, 45.0 * kDeg, 1e-12);
  EXPECT_NEAR(f.sonar.sss_starboard.max_from_nadir_rad, 80.0 * kDeg, 1e-12);
  EXPECT_EQ(f.sonar.fls.lines_per_beam, 3);
  EXPECT_EQ(f.sonar.fls.configuration, FlsConfiguration::kVertical);
  // Realistic sensing is the default: the repo file is the `realistic` preset.
  EXPECT_TRUE(f.sonar.noise.enabled);
  NoiseConfig realistic = f.sonar.noise;
  apply_sensor_profile("realistic", realistic);
  EXPECT_DOUBLE_EQ(f.sonar.noise.range_sigma_m, realistic.range_sigma_m);
  EXPECT_DOUBLE_EQ(f.sonar.noise.range_sigma_fraction, realistic.range_sigma_fraction);
  EXPECT_DOUBLE_EQ(f.sonar.noise.dropout_probability, realistic.dropout_probability);
  EXPECT_NEAR(f.sonar.noise.grazing_dropout_rad, realistic.grazing_dropout_rad, 1e-12);
  EXPECT_DOUBLE_EQ(f.sonar.noise.spurious_probability, realistic.spurious_probability);
  EXPECT_EQ(SonarModel(f.sonar).line_count(), SonarModel(d).line_count());
  const std::string bad = ::testing::TempDir() + "/bad_sonar.yaml";
  auto refuses = [&](const std::string& text, const std::string& key) {
    std::ofstream(bad) << text;
    try {
      load_sonar_config(bad);
      ADD_FAILURE() << "accepted " << text;
    } catch (const auvsil::runtime::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  refuses("max_range_m: -5\n", "max_range_m");
  refuses("fls: {lines_per_beam: 2}\n", "lines_per_beam");
  refuses("side_scan: {lines: 4}\n", "lines");
  refuses("fls: {configuration: diagonal}\n", "configuration");
  refuses("max_rnge_m: 50\n", "max_rnge_m");
  // How the grids are read is the scenario's terrain block (one world for every process).
  refuses("world: {interpolation: nearest}\n", "world");
  refuses("noise: {dropout_probability: .nan}\n", "dropout_probability");
  refuses("noise: {grazing_dropout_deg: 95}\n", "grazing_dropout_deg");
  refuses("noise: {spurious_probability: -0.1}\n", "spurious_probability");
  refuses("image: {png_compression: 4}\n", "png_compression");
  refuses("image: {message: jpeg}\n", "message");
}

TEST(FlsImage, WallEchoAtItsRangeDeterministicPng) {
  SonarConfig c = SonarConfig::thesis_default();
  c.fls.configuration = FlsConfiguration::kHorizontal;
  WorldOptions o;
  o.interpolation = Interpolation::kNearest;
  const World w(sample(
                    40, 10.0, [](double n, double) { return n > 32.2 ? 0.0 : -300.0; },
                    32.2 - 5.0 - 240.0, -195.0),
                std::nullopt, o);
  FlsImageConfig ic;
  const FlsImager imager(c, ic);
  Pose p;
  p.depth_m = 100.0;
  FlsImage a, b, other;
  imager.render(w, p, 7, a, true, true);
  imager.render(w, p, 7, b);
  imager.render(w, p, 8, other);
  ASSERT_EQ(a.bgr.cols, ic.width_px);
  ASSERT_EQ(a.bgr.rows, ic.height_px);
  // The palette: index 0 (outside the fan) black; the apex corner is outside.
  EXPECT_EQ(a.indexed.at<uchar>(0, 0), 0);
  EXPECT_EQ(a.bgr.at<cv::Vec3b>(0, 0), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(a.png, b.png);
  EXPECT_NE(a.png, other.png);
  const cv::Mat decoded = cv::imdecode(a.png, cv::IMREAD_COLOR);
  ASSERT_FALSE(decoded.empty());
  EXPECT_EQ(cv::norm(decoded, a.bgr, cv::NORM_INF), 0.0);
  // The centre beam's strongest bin is at the wall (30 m), within the pulse spread.
  const double bin_m = (50.0 - ic.min_range_m) / ic.range_bins;
  cv::Point maxloc;
  cv::minMaxLoc(a.polar.col(22), nullptr, nullptr, nullptr, &maxloc);
  EXPECT_NEAR(ic.min_range_m + (maxloc.y + 0.5) * bin_m, 30.0 / std::cos(0.0), 1.0);
  // Nothing beyond the wall (shadow): far bins sit at the noise floor, well below the echo.
  EXPECT_LT(a.polar.at<uchar>(ic.range_bins - 3, 22) + 40, a.polar.at<uchar>(maxloc.y, 22));
  // A "picture" message carries the fan itself.
  FlsImageConfig pc = ic;
  pc.message = "picture";
  auvsil::sonar_image_t msg{};
  to_message(FlsImager(c, pc), a, msg);
  EXPECT_EQ(msg.n_beams, 45);
  EXPECT_EQ(msg.encoding, "png");
  EXPECT_EQ(msg.n_bytes, static_cast<int32_t>(a.png.size()));
  EXPECT_EQ(msg.width_px, ic.width_px);
  EXPECT_GT(msg.metres_per_px, 0.0);
}

TEST(FlsImage, PolarMessageHoldsTheExactEchoLevels) {
  const World w(sample(
      120, 5.0, [](double n, double e) { return -120.0 + 10.0 * std::sin(0.05 * n + 0.03 * e); },
      -300.0, -300.0));
  const FlsImageConfig ic;  // the default message: polar
  ASSERT_EQ(ic.message, "polar");
  const FlsImager imager(SonarConfig::thesis_default(), ic);
  Pose p;
  p.depth_m = 100.0;
  p.pitch_rad = 0.1;
  FlsImage pic, pol;
  imager.render(w, p, 3, pic, true);
  imager.levels(w, p, 3, pol);
  EXPECT_TRUE(pol.indexed.empty());  // no picture drawn
  EXPECT_EQ(cv::norm(pol.polar, pic.polar, cv::NORM_INF), 0.0);
  imager.encode_polar(pol);
  // Decoded through the palette: the levels, top row the farthest bin.
  cv::Mat lut(256, 1, CV_8UC3), want, flipped;
  for (int i = 0; i < 256; ++i) lut.at<cv::Vec3b>(i) = imager.palette()[i];
  cv::flip(pic.polar, flipped, 0);
  cv::applyColorMap(flipped, want, lut);
  const cv::Mat got = cv::imdecode(pol.polar_png, cv::IMREAD_COLOR);
  ASSERT_EQ(got.cols, kFlsBeams);
  ASSERT_EQ(got.rows, ic.range_bins);
  EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0);
  // The fan's axis travels as a tEXt chunk; the message has the picture's geometry.
  const std::string bytes(pol.polar_png.begin(), pol.polar_png.end());
  EXPECT_NE(bytes.find(std::string("tEXtfan_axis_deg\0", 17)), std::string::npos);
  auvsil::sonar_image_t msg{};
  to_message(imager, pol, msg);
  EXPECT_EQ(msg.encoding, "png-polar");
  EXPECT_EQ(msg.data, pol.polar_png);
  EXPECT_EQ(msg.width_px, ic.width_px);
  EXPECT_EQ(msg.height_px, ic.height_px);
  EXPECT_DOUBLE_EQ(msg.metres_per_px, pic.metres_per_px);
  EXPECT_DOUBLE_EQ(msg.apex_x_px, pic.apex_x_px);
  // A fifth of the picture's bytes or less.
  EXPECT_LT(5 * pol.polar_png.size(), pic.png.size());
}

TEST(FlsImage, PalettePngDecodesAtEveryLevel) {
  std::array<cv::Vec3b, 256> pal{};
  cv::Mat lut(256, 1, CV_8UC3);
  for (int i = 0; i < 256; ++i) {
    pal[i] = cv::Vec3b(static_cast<uchar>(i), static_cast<uchar>(255 - i),
                       static_cast<uchar>((7 * i) & 255));
    lut.at<cv::Vec3b>(i) = pal[i];
  }
  // Incompressible noise (the output bound), an odd width, and a mostly empty picture.
  cv::Mat noise(440, 360, CV_8U), odd(37, 101, CV_8U), sparse = cv::Mat::zeros(440, 360, CV_8U);
  cv::randu(noise, 0, 256);
  cv::randu(odd, 0, 256);
  cv::circle(sparse, {180, 220}, 100, 255, 1);
  std::vector<uint8_t> buf;
  for (const cv::Mat& img : {noise, odd, sparse}) {
    cv::Mat want;
    cv::applyColorMap(img, want, lut);
    for (int level = 0; level <= 3; ++level) {
      encode_png_palette(img, pal, level, buf);
      EXPECT_EQ(buf, encode_png_palette(img, pal, level));
      const cv::Mat got = cv::imdecode(buf, cv::IMREAD_COLOR);
      ASSERT_FALSE(got.empty()) << "level " << level;
      EXPECT_EQ(cv::norm(got, want, cv::NORM_INF), 0.0) << "level " << level;
    }
  }
  EXPECT_LT(encode_png_palette(sparse, pal, 1).size(), 4000u);
  EXPECT_THROW(encode_png_palette(noise, pal, 4), std::invalid_argument);
  EXPECT_THROW(encode_png_palette(cv::Mat(8, 8, CV_8UC3), pal, 1), std::invalid_argument);
}

TEST(FlsImage, ReusedFrameMatchesAFreshOne) {
  const World w(sample(
      120, 5.0, [](double n, double e) { return -120.0 + 10.0 * std::sin(0.05 * n + 0.03 * e); },
      -300.0, -300.0));
  const FlsImager imager(SonarConfig::thesis_default(), FlsImageConfig{});
  Pose a, b;
  a.depth_m = 100.0;
  b.depth_m = 95.0;
  b.yaw_rad = 0.7;
  b.pitch_rad = 0.1;
  FlsImage reused, fresh;
  imager.render(w, a, 1, reused, true, true);
  imager.render(w, b, 2, reused, true, true);
  imager.render(w, b, 2, fresh, true, true);
  EXPECT_EQ(cv::norm(reused.polar, fresh.polar, cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(reused.indexed, fresh.indexed, cv::NORM_INF), 0.0);
  EXPECT_EQ(reused.png, fresh.png);
  // Levels stay in 1..254 inside the fan, 0 outside, 255 on the overlay.
  double lo = 0, hi = 0;
  cv::minMaxLoc(fresh.polar, &lo, &hi);
  EXPECT_GE(lo, 1.0);
  EXPECT_LE(hi, 254.0);
  EXPECT_EQ(fresh.indexed.at<uchar>(fresh.indexed.rows - 1, 0), 0);
  EXPECT_GT(cv::countNonZero(fresh.indexed == 255), 500);
  EXPECT_GT(cv::countNonZero((fresh.indexed > 0) & (fresh.indexed < 255)), 50000);
  const cv::Mat decoded = cv::imdecode(fresh.png, cv::IMREAD_COLOR);
  ASSERT_FALSE(decoded.empty());
  EXPECT_EQ(cv::norm(decoded, fresh.bgr, cv::NORM_INF), 0.0);
}

TEST(SonarNoise, GrazingEchoesAreLostAndGhostsAppearWhenAsked) {
  const World w = World::flat(100.0);
  SonarConfig c = SonarConfig::thesis_default();
  Pose p;
  p.depth_m = 90.0;  // 10 m over flat ground: the lower FLS beams meet it at a slant
  const SonarReadings clean = SonarModel(c).measure(w, p, 7);
  ASSERT_EQ(clean.fls[0].kind, ReturnKind::kBottom);
  EXPECT_NEAR(clean.fls[0].incidence_rad, (90.0 - 22.0) * kDeg, 1.5 * kDeg);  // beam -22 deg
  EXPECT_NEAR(clean.vertical_altimeter.incidence_rad, 0.0, 1e-9);
  c.noise.enabled = true;
  c.noise.range_sigma_m = 0.0;
  c.noise.range_sigma_fraction = 0.0;
  c.noise.grazing_dropout_rad = 70.0 * kDeg;
  const SonarReadings g = SonarModel(c).measure(w, p, 7);
  EXPECT_EQ(g.vertical_altimeter.kind, ReturnKind::kBottom);  // normal incidence: kept
  int lost = 0;
  for (int b = 0; b < kFlsBeams; ++b) {
    if (clean.fls[b].kind != ReturnKind::kBottom) continue;
    const bool grazing = clean.fls[b].incidence_rad > 70.0 * kDeg;
    EXPECT_EQ(g.fls[b].kind, grazing ? ReturnKind::kInvalid : ReturnKind::kBottom) << b;
    lost += grazing;
  }
  EXPECT_GT(lost, 3);
  EXPECT_EQ(g.noise_dropouts, lost + (g.forward_altimeter.kind == ReturnKind::kInvalid) +
                                  (g.sss_port.kind == ReturnKind::kInvalid) +
                                  (g.sss_starboard.kind == ReturnKind::kInvalid));
  // Ghosts on every return: each is an echo nearer than the truth (or where there was none).
  c.noise.grazing_dropout_rad = 0.0;
  c.noise.spurious_probability = 1.0;
  c.noise.spurious_min_range_m = 2.0;
  const SonarReadings s = SonarModel(c).measure(w, p, 9);
  int ghosts = 0;
  for (int b = 0; b < kFlsBeams; ++b) {
    if (s.fls[b].kind == ReturnKind::kEcho) {
      ++ghosts;
      EXPECT_GE(s.fls[b].range_m, 2.0);
      EXPECT_LT(s.fls[b].range_m, clean.fls[b].range_m + 1e-9) << b;
    } else {
      EXPECT_EQ(s.fls[b].kind, clean.fls[b].kind) << b;  // the truth was nearer
    }
  }
  EXPECT_GT(ghosts, 20);
  EXPECT_EQ(s.truth.fls[44].kind, clean.fls[44].kind);  // the truth is untouched
  auvsil::sonar_truth_t truth{};
  to_truth_message(s, truth);
  EXPECT_EQ(truth.spurious_echoes, s.spurious_echoes);
  EXPECT_GE(s.spurious_echoes, ghosts);
  // Off, the draws of the other faults are as before: the same noise with and without the keys.
  c.noise.spurious_probability = 0.0;
  c.noise.range_sigma_m = 0.1;
  SonarConfig d = c;
  d.noise.spurious_min_range_m = 5.0;  // unused while ghosts are off
  EXPECT_DOUBLE_EQ(SonarModel(c).measure(w, p, 3).fls[5].range_m,
                   SonarModel(d).measure(w, p, 3).fls[5].range_m);
}

TEST(SonarProfile, PresetsSetTheNoiseModelAndKeepTheSeed) {
  NoiseConfig n;
  n.seed = 77;
  apply_sensor_profile("config", n);
  EXPECT_FALSE(n.enabled);
  apply_sensor_profile("fls", n);
  EXPECT_TRUE(n.enabled);
  EXPECT_DOUBLE_EQ(n.range_sigma_m, 0.1);
  EXPECT_DOUBLE_EQ(n.range_sigma_fraction, 0.005);
  EXPECT_DOUBLE_EQ(n.dropout_probability, 0.05);
  EXPECT_EQ(n.seed, 77u);
  apply_sensor_profile("realistic", n);
  EXPECT_DOUBLE_EQ(n.grazing_dropout_rad, 80.0 * std::numbers::pi / 180.0);
  EXPECT_DOUBLE_EQ(n.spurious_probability, 0.002);
  // A preset is the whole model: mild and fls drop what realistic (or the file) added.
  apply_sensor_profile("mild", n);
  EXPECT_DOUBLE_EQ(n.dropout_probability, 0.01);
  EXPECT_DOUBLE_EQ(n.grazing_dropout_rad, 0.0);
  EXPECT_DOUBLE_EQ(n.spurious_probability, 0.0);
  n.spurious_probability = 0.1;
  apply_sensor_profile("fls", n);
  EXPECT_DOUBLE_EQ(n.spurious_probability, 0.0);
  apply_sensor_profile("ideal", n);
  EXPECT_FALSE(n.enabled);
  EXPECT_THROW(apply_sensor_profile("perfect", n), auvsil::runtime::ConfigError);
}
