// The bottom follower's reading of a sonar sample (altimeter_reading): echoes count as the
// bottom by geometry only.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "auvsil/gnc/bottom_follower.hpp"

using namespace auvsil::gnc;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

// A vertical fan from -45 deg (beam 0) to +45 deg (beam 44), every beam echoing off a flat
// bottom `altitude_m` below a level sonar (or off a flat ceiling when negative).
SonarSample fan_over_flat(double altitude_m) {
  SonarSample s;
  s.t_s = 12.3;
  s.vertical = {true, false, std::abs(altitude_m)};
  s.forward = {true, false, std::abs(altitude_m) / std::sin(45 * kDeg)};
  s.fls_vertical = true;
  for (int i = 0; i < kFlsBeams; ++i) {
    const double el = (-45.0 + 90.0 * i / (kFlsBeams - 1)) * kDeg;
    s.fls_elevation_rad[i] = el;
    const bool hits = altitude_m > 0 ? el < -1 * kDeg : el > 1 * kDeg;
    s.fls[i] = hits ? SonarRange{true, false, std::abs(altitude_m) / std::abs(std::sin(el))}
                    : SonarRange{false, true, 0.0};
  }
  return s;
}
}  // namespace

TEST(AltimeterReading, LevelOverAFlatBottomEveryAltimeterCountsButTheLevelCentreBeam) {
  NavState est;
  const AltimeterReading r = altimeter_reading(fan_over_flat(20.0), est, 45 * kDeg);
  EXPECT_DOUBLE_EQ(r.t_s, 12.3);
  EXPECT_TRUE(r.vertical_valid);
  EXPECT_DOUBLE_EQ(r.vertical_m, 20.0);
  EXPECT_TRUE(r.forward_valid);
  EXPECT_FALSE(r.fls_valid);  // the centre beam (0 deg) has no echo on a flat bottom
  EXPECT_DOUBLE_EQ(r.fls_elevation_rad, 0.0);
}

TEST(AltimeterReading, PitchedNoseDownTheCentreBeamSeesTheBottom) {
  NavState est;
  est.pitch_rad = -20 * kDeg;  // nose down: the centre beam points 20 deg below the horizon
  SonarSample s = fan_over_flat(20.0);
  s.fls[kFlsBeams / 2] = {true, false, 20.0 / std::sin(20 * kDeg)};
  const AltimeterReading r = altimeter_reading(s, est, 45 * kDeg);
  EXPECT_TRUE(r.fls_valid);
  EXPECT_NEAR(r.fls_m, 58.48, 0.01);
}

TEST(AltimeterReading, EchoesFromAboveNeverSteerTheBottomFollower) {
  NavState est;
  est.pitch_rad = 50 * kDeg;  // climbing under ice, the bottom out of the altimeters' range
  SonarSample s = fan_over_flat(-15.0);
  s.vertical = {false, true, 0.0};
  s.forward = {true, false, 30.0};  // looking 5 deg above the horizon: off the ice
  s.fls[kFlsBeams / 2] = {true, false, 30.0};
  const AltimeterReading r = altimeter_reading(s, est, 45 * kDeg);
  EXPECT_FALSE(r.vertical_valid);
  EXPECT_FALSE(r.forward_valid);
  EXPECT_FALSE(r.fls_valid);  // the centre beam looks 50 deg up: ice, not bottom
}

TEST(AltimeterReading, NoEchoAndBadRangesAreNotReadings) {
  NavState est;
  SonarSample s = fan_over_flat(20.0);
  s.vertical = {false, true, 0.0};
  s.forward = {true, false, std::nan("")};
  s.max_range_m = -1.0;
  const AltimeterReading r = altimeter_reading(s, est, 45 * kDeg);
  EXPECT_FALSE(r.vertical_valid);
  EXPECT_TRUE(r.vertical_no_return);
  EXPECT_FALSE(r.forward_valid);
  EXPECT_DOUBLE_EQ(r.max_range_m, 50.0);  // an absurd max range falls back to the default
}
