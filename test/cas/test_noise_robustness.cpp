// The CAS on ranges a real sonar delivers: ping-to-ping echo confirmation, case 1's fitted
// gradient, trigger persistence, the averaged side choice, and the manoeuvre's reaction to
// terrain on its way back.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "auvsil/cas/cas.hpp"
#include "auvsil/cas/echo_filter.hpp"
#include "auvsil/cas/reflexive.hpp"
#include "auvsil/math/rotation.hpp"
#include "synthetic.hpp"

namespace auvsil::cas {
namespace {

using test::kDeg;
const std::array<bool, kFlsBeams> kNoIce{};
constexpr int8_t kValid = 1, kNoEcho = 0, kInvalid = -1;

SonarFrame empty_frame(int64_t utime_us) {
  SonarFrame f;
  f.utime_us = utime_us;
  f.max_range_m = 50.0;
  for (RawRange* r : {&f.vertical_altimeter, &f.forward_altimeter, &f.sss_port, &f.sss_starboard})
    *r = {50.0, kNoEcho};
  for (int i = 0; i < kFlsBeams; ++i) {
    f.fls[i] = {50.0, kNoEcho};
    f.fls_beam_angle_rad[i] = (-22.5 + 45.0 * i / 44.0) * kDeg;
  }
  return f;
}

EchoFilter confirming_filter() {
  return EchoFilter(
      {.window = 3, .hits = 2, .tolerance_m = 1.0, .tolerance_fraction = 0.03, .hold_frames = 1});
}

TEST(EchoFilter, AGhostInOneFrameNeverPassesARealEchoPassesOneFrameLater) {
  EchoFilter f = confirming_filter();
  SonarFrame a = empty_frame(100'000);
  a.fls[20] = {6.0, kValid};              // a ghost 6 m ahead, this frame only
  a.vertical_altimeter = {20.0, kValid};  // the bottom, seen from now on
  SonarFrame out = f.filter(a);
  EXPECT_EQ(out.fls[20].status, kInvalid);             // unconfirmed: not a measurement
  EXPECT_EQ(out.vertical_altimeter.status, kInvalid);  // nothing to confirm it yet
  EXPECT_EQ(out.fls[10].status, kNoEcho);              // "nothing there" passes untouched
  SonarFrame b = empty_frame(200'000);
  b.vertical_altimeter = {20.3, kValid};  // the same bottom, 0.3 m on
  b.fls[33] = {12.0, kValid};             // another ghost, elsewhere
  out = f.filter(b);
  EXPECT_EQ(out.vertical_altimeter.status, kValid);
  EXPECT_DOUBLE_EQ(out.vertical_altimeter.range_m, 20.3);  // the range itself is not changed
  EXPECT_EQ(out.fls[33].status, kInvalid);
  EXPECT_EQ(out.fls[20].status, kNoEcho);
  EXPECT_EQ(f.counts().unconfirmed, 3);
  // A repeated frame (same stamp) gives the same answer and counts nothing again.
  const SonarFrame again = f.filter(b);
  EXPECT_EQ(again.vertical_altimeter.status, kValid);
  EXPECT_EQ(f.counts().unconfirmed, 3);
}

TEST(EchoFilter, ConfirmsOnAnAdjacentBeamWithinTheRangeTolerance) {
  EchoFilter f = confirming_filter();
  SonarFrame a = empty_frame(100'000);
  a.fls[10] = {30.0, kValid};
  (void)f.filter(a);
  SonarFrame b = empty_frame(200'000);
  b.fls[11] = {31.5, kValid};  // next beam, within 1 + 0.03 * 31.5 = 1.95 m
  b.fls[12] = {27.0, kValid};  // two beams away: no support
  b.fls[9] = {33.0, kValid};   // adjacent but 3 m off: no support
  const SonarFrame out = f.filter(b);
  EXPECT_EQ(out.fls[11].status, kValid);
  EXPECT_EQ(out.fls[12].status, kInvalid);
  EXPECT_EQ(out.fls[9].status, kInvalid);
}

TEST(EchoFilter, SupportFromTwoFramesBackAndNotFromThree) {
  EchoFilter f = confirming_filter();
  SonarFrame a = empty_frame(100'000);
  a.sss_port = {15.0, kValid};
  (void)f.filter(a);
  (void)f.filter(empty_frame(200'000));  // the side-scan saw nothing in between
  SonarFrame c = empty_frame(300'000);
  c.sss_port = {15.2, kValid};
  EXPECT_EQ(f.filter(c).sss_port.status, kValid);  // frame a is in the window of 3
  (void)f.filter(empty_frame(400'000));
  (void)f.filter(empty_frame(500'000));
  SonarFrame e = empty_frame(600'000);
  e.sss_port = {15.2, kValid};
  EXPECT_EQ(f.filter(e).sss_port.status, kInvalid);  // c is three frames back
  // The altimeters and side-scans do not confirm each other.
  SonarFrame g = empty_frame(700'000);
  g.sss_starboard = {15.2, kValid};
  EXPECT_EQ(f.filter(g).sss_starboard.status, kInvalid);
}

TEST(EchoFilter, FillsOneDropoutAfterAConfirmedEchoNotTwo) {
  EchoFilter f = confirming_filter();
  for (int k = 0; k < 2; ++k) {
    SonarFrame s = empty_frame(100'000 * (k + 1));
    s.fls[5] = {25.0 + 0.2 * k, kValid};
    (void)f.filter(s);
  }
  SonarFrame d1 = empty_frame(300'000);
  d1.fls[5] = {50.0, kInvalid};
  SonarFrame out = f.filter(d1);
  EXPECT_EQ(out.fls[5].status, kValid);
  EXPECT_DOUBLE_EQ(out.fls[5].range_m, 25.2);  // the last confirmed range
  SonarFrame d2 = empty_frame(400'000);
  d2.fls[5] = {50.0, kInvalid};
  EXPECT_EQ(f.filter(d2).fls[5].status, kInvalid);
  EXPECT_EQ(f.counts().held, 1);
  // A real "no echo" is never filled.
  EchoFilter g = confirming_filter();
  for (int k = 0; k < 2; ++k) {
    SonarFrame s = empty_frame(100'000 * (k + 1));
    s.fls[5] = {25.0, kValid};
    (void)g.filter(s);
  }
  EXPECT_EQ(g.filter(empty_frame(300'000)).fls[5].status, kNoEcho);
}

TEST(EchoFilter, WindowOneIsTheThesisPassThrough) {
  EchoFilter f;  // default: off
  SonarFrame a = empty_frame(100'000);
  a.fls[20] = {6.0, kValid};
  a.sss_port = {50.0, kInvalid};
  const SonarFrame out = f.filter(a);
  EXPECT_EQ(out.fls[20].status, kValid);
  EXPECT_DOUBLE_EQ(out.fls[20].range_m, 6.0);
  EXPECT_EQ(out.sss_port.status, kInvalid);
}

// ---- case 1 on noisy ranges ----------------------------------------------------------------

// A 35 deg slope rising from 80 m depth, starting n0 north of the vehicle at 60 m depth.
test::Solid slope(double n0) {
  return [n0](double n, double, double z) {
    return z >= 200.0 || z >= 80.0 - std::tan(35 * kDeg) * std::max(0.0, n - n0);
  };
}

// Case 1's distance over many noisy frames (sigma = 0.1 m + 0.5 % of range, the FLS-class
// level), for the pair of the thesis or the fitted line.
std::vector<double> noisy_distances(double fit_length_m, int frames) {
  test::SyntheticSonar sonar;
  sonar.step_m = 0.02;
  const VehicleState s = test::level_state(60);
  const SonarFrame clean = sonar.frame(slope(5), s, 0, false);
  CasParams p;
  p.trigger_margin_m = 100.0;  // always "fire": report the distance
  p.gradient_fit_length_m = fit_length_m;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<double> d;
  for (int k = 0; k < frames; ++k) {
    SonarFrame f = clean;
    for (RawRange& r : f.fls)
      if (r.status == kValid) r.range_m += (0.1 + 0.005 * r.range_m) * gauss(rng);
    const SonarMeasurements m = preprocess_sonar(f, s, 50'000, p);
    const TriggerResult t = pitch_rate_trigger(m, s, kNoIce, p);
    if (t.trigger == Trigger::kPitchRate) d.push_back(t.distance_m);
  }
  return d;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}
double stdev(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

TEST(PitchRateTrigger, FittedGradientHoldsTheDistanceOnNoisyRanges) {
  // Noise-free, the pair and the fit agree on a plane slope.
  test::SyntheticSonar sonar;
  sonar.step_m = 0.02;
  const VehicleState s = test::level_state(60);
  CasParams pair, fit;
  pair.trigger_margin_m = fit.trigger_margin_m = 100.0;
  fit.gradient_fit_length_m = 6.0;
  const SonarMeasurements clean =
      preprocess_sonar(sonar.frame(slope(5), s, 0, false), s, 50'000, pair);
  const double d_pair = pitch_rate_trigger(clean, s, kNoIce, pair).distance_m;
  const double d_fit = pitch_rate_trigger(clean, s, kNoIce, fit).distance_m;
  EXPECT_NEAR(d_fit, d_pair, 1.0);
  // On noisy ranges the least distance over the pairs scatters and runs low (it is a minimum
  // over noisy gradients); the fitted line keeps it near the noise-free value.
  const std::vector<double> dp = noisy_distances(0.0, 200), df = noisy_distances(6.0, 200);
  std::vector<double> sp = dp, sf = df;
  std::sort(sp.begin(), sp.end());
  std::sort(sf.begin(), sf.end());
  const double p5_pair = sp[sp.size() / 20], p5_fit = sf[sf.size() / 20];
  // Seen: noise-free 13.8 m; pairs mean 10.8 (sd 0.9, 5th percentile 9.3), fit mean 12.3
  // (sd 0.7, 5th percentile 10.9): the fit halves the bias that fires early triggers.
  EXPECT_LT(mean(df) - d_fit, 0.0);  // still a minimum over noisy lines: biased low ...
  EXPECT_LT(std::abs(mean(df) - d_fit), 0.6 * std::abs(mean(dp) - d_pair));  // ... but less
  EXPECT_LT(stdev(df), stdev(dp));
  EXPECT_GT(p5_fit, p5_pair + 1.0);
  EXPECT_LT(std::abs(mean(df) - d_fit), 2.0);
}

// ---- trigger persistence and the averaged side choice (CollisionAvoidance) -----------------

using test::live;
using test::north_leg;
using test::us;

TEST(CasNoise, PredictiveTriggersMustHoldOverConsecutiveFrames) {
  test::SyntheticSonar sonar;
  const VehicleState s = test::level_state(60);
  CasParams p;
  p.trigger_confirm_frames = 2;
  CollisionAvoidance cas(p);
  auto frame_at = [&](double t, bool wall) {
    // A wall 40 m ahead rising to 20 m depth: case 1 (steeper than the pitch limit allows).
    const test::Solid solid = [wall](double n, double, double z) {
      return z >= 200.0 || (wall && n >= 40.0 && z >= 20.0);
    };
    return sonar.frame(solid, s, us(t) - 50'000);
  };
  double t = 0.0;
  for (; t < 1.0; t += 0.1) cas.step(us(t), live(s, t), live(north_leg(), t), frame_at(t, false));
  // One frame of the slope, then open water: no manoeuvre.
  CasOutput o = cas.step(us(t), live(s, t), live(north_leg(), t), frame_at(t, true));
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  t += 0.1;
  o = cas.step(us(t), live(s, t), live(north_leg(), t), frame_at(t, false));
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  // Two consecutive frames: reflexive, one frame (0.1 s) after the thesis would have fired.
  t += 0.1;
  o = cas.step(us(t), live(s, t), live(north_leg(), t), frame_at(t, true));
  EXPECT_EQ(o.status.mode, Mode::kTransit);
  t += 0.1;
  o = cas.step(us(t), live(s, t), live(north_leg(), t), frame_at(t, true));
  EXPECT_EQ(o.status.mode, Mode::kReflexive);
  EXPECT_EQ(o.status.trigger, Trigger::kPitchRate);
  // With the thesis's parameter the first frame fires.
  CollisionAvoidance thesis{CasParams{}};
  for (t = 0.0; t < 1.0; t += 0.1)
    thesis.step(us(t), live(s, t), live(north_leg(), t), frame_at(t, false));
  EXPECT_EQ(thesis.step(us(t), live(s, t), live(north_leg(), t), frame_at(t, true)).status.mode,
            Mode::kReflexive);
}

TEST(CasNoise, TheManoeuvreSideIsChosenOnAveragedSideScans) {
  // Port is 1 m roomier on average; this frame's noise says starboard.
  auto frame = [](double t, double port, double stbd) {
    SonarFrame f = test::open_water_frame(us(t) - 50'000);
    f.sss_port = {port, kValid};
    f.sss_starboard = {stbd, kValid};
    return f;
  };
  for (bool averaged : {true, false}) {
    CasParams p;
    p.side_scan_average_s = averaged ? 1.0 : 0.0;
    CollisionAvoidance cas(p);
    const VehicleState s = test::level_state(60);
    double t = 0.0;
    for (int k = 0; t < 3.0; t += 0.1, ++k)
      cas.step(us(t), live(s, t), live(north_leg(), t),
               frame(t, k % 2 ? 31.5 : 30.5, k % 2 ? 29.5 : 30.5));  // port 31, stbd 30 on average
    SonarFrame f = frame(t, 29.0, 30.5);
    f.fls[0] = {8.0, kValid};  // a breach starts the manoeuvre
    const CasOutput o = cas.step(us(t), live(s, t), live(north_leg(), t), f);
    ASSERT_EQ(o.status.mode, Mode::kReflexive);
    EXPECT_EQ(o.status.side, averaged ? Side::kPort : Side::kStarboard);
  }
}

TEST(CasNoise, BreachMarginFiresBeforeTheCriticalDistance) {
  CasParams p;
  p.breach_margin_m = 1.0;
  SonarMeasurements m;
  m.fresh = m.usable = true;
  m.sss_port = {true, true, 10.8};
  EXPECT_EQ(breach_trigger(m, p).trigger, Trigger::kCriticalBreach);
  m.sss_port.range_m = 11.2;
  EXPECT_EQ(breach_trigger(m, p).trigger, Trigger::kNone);
  p.breach_margin_m = 0.0;  // the thesis: only inside the critical distance
  m.sss_port.range_m = 10.8;
  EXPECT_EQ(breach_trigger(m, p).trigger, Trigger::kNone);
}

// ---- the manoeuvre against terrain on its way back ---------------------------------------

using test::Kinematic;

struct BackRun {
  double back_at_turnback_m = -1.0;
  double yaw_rate_in_turnback = 0.0;
};

// A reflexive manoeuvre (starboard) with `obstacle_south_n` the north coordinate of terrain
// that the FLS sees once the vehicle heads south, and side-scans saying `roomier`.
BackRun backtrack(const CasParams& p, double obstacle_south_n, Side roomier) {
  Kinematic k;
  k.s = test::level_state(60);
  GuidanceInput g = north_leg();
  ReflexiveManoeuvre man;
  man.start(k.s, 0.0, g, Side::kStarboard, Trigger::kPitchRate, 15.0, 0.0, p);
  BackRun run;
  double prev = 0.0;
  for (int i = 1; i < 6000 && !man.done(); ++i) {
    const double t = 0.1 * i;
    ReflexiveSensing seen;
    const bool heading_south = std::cos(k.s.yaw_rad) < -0.9;
    if (heading_south) seen.obstacle_ahead_m = k.s.north_m - obstacle_south_n;
    seen.roomier = roomier;
    const ReflexiveCommand c = man.step(k.s, k.yaw_unwrapped, g, 15.0, t, p, seen);
    if (man.phase() == ReflexivePhase::kTurnBack && run.back_at_turnback_m < 0.0)
      run.back_at_turnback_m = -k.s.north_m;
    k.step(c, 0.1);
    if (man.phase() == ReflexivePhase::kTurnBack)
      run.yaw_rate_in_turnback += k.yaw_unwrapped - prev;
    prev = k.yaw_unwrapped;
  }
  return run;
}

TEST(ReflexiveManoeuvre, BacktrackEndsAtTerrainAheadAndTurnsBackTheRoomierWay) {
  CasParams thesis;
  const BackRun blind = backtrack(thesis, -45.0, Side::kNone);
  EXPECT_GE(blind.back_at_turnback_m, 30.0 - 1.0);  // the thesis goes back its 30 m regardless
  EXPECT_GT(blind.yaw_rate_in_turnback, 0.0);       // and turns back starboard again (a loop)
  CasParams p;
  p.backtrack_stop_m = 40.0;
  p.turn_back_side_margin_m = 5.0;
  // Terrain 45 m south of the trigger point: seen at once when heading south (the turn away
  // runs on ~2 turn radii), so the backtrack ends as soon as it starts.
  const BackRun stopped = backtrack(p, -45.0, Side::kNone);
  EXPECT_LT(stopped.back_at_turnback_m, 10.0);
  EXPECT_GT(stopped.yaw_rate_in_turnback, 0.0);
  // Far terrain does not shorten it.
  EXPECT_GE(backtrack(p, -200.0, Side::kNone).back_at_turnback_m, 30.0 - 1.0);
  // The side-scans find port roomier at the turn back: it turns port (an S).
  EXPECT_LT(backtrack(p, -200.0, Side::kPort).yaw_rate_in_turnback, 0.0);
}

TEST(RoomierSide, NeedsBothSideScansAndTheMargin) {
  SonarMeasurements m;
  m.sss_port = {true, true, 40.0};
  m.sss_starboard = {true, true, 30.0};
  EXPECT_EQ(roomier_side(m, 5.0), Side::kPort);
  EXPECT_EQ(roomier_side(m, 15.0), Side::kNone);
  m.sss_port.range_m = 20.0;
  EXPECT_EQ(roomier_side(m, 5.0), Side::kStarboard);
  m.sss_port.valid = false;
  EXPECT_EQ(roomier_side(m, 5.0), Side::kNone);
}

}  // namespace
}  // namespace auvsil::cas
