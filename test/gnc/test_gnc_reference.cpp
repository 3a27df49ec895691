// Reference arbitration (gnc/reference.hpp): steps, else the CAS, else gnc's own guidance.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "auvsil/gnc/reference.hpp"

using namespace auvsil::gnc;

namespace {
ReferenceInputs own_guidance() {
  ReferenceInputs in;
  in.guidance.waypoint_index = 1;
  in.guidance.yaw_ref_rad = 0.7;
  in.guidance.altitude_ref_m = 25.0;
  in.speed_ref_mps = 2.05;
  in.priority = Priority::kRoll;
  in.fallback_altitude_m = 18.0;
  in.last_cas_min_depth_m = 12.0;
  in.t_s = 30.0;
  return in;
}
CasCommand cas_climb() {
  CasCommand c;
  c.roll_rad = 0.01;
  c.yaw_rad = -1.2;
  c.pitch_rad = 0.6;
  c.speed_mps = 1.5;
  c.priority = Priority::kPitchYaw;
  c.vertical_mode = VerticalMode::kPitch;
  c.depth_ref_m = 40.0;
  c.min_depth_m = 30.0;
  return c;
}
}  // namespace

TEST(References, OwnGuidanceFliesTheLegAltitudeNeverAboveTheLastCasDepthLimit) {
  const References r = choose_references(own_guidance());
  EXPECT_FALSE(r.from_cas || r.from_steps);
  EXPECT_DOUBLE_EQ(r.attitude.yaw_rad, 0.7);
  EXPECT_DOUBLE_EQ(r.attitude.speed_mps, 2.05);
  EXPECT_EQ(r.vertical.mode, VerticalMode::kAltitude);
  EXPECT_DOUBLE_EQ(r.vertical.altitude_ref_m, 25.0);
  EXPECT_DOUBLE_EQ(r.vertical.min_depth_m, 12.0);  // the ice the CAS saw is still there
}

TEST(References, BeforeTheFirstLegTheFallbackAltitude) {
  ReferenceInputs in = own_guidance();
  in.guidance.waypoint_index = -1;
  EXPECT_DOUBLE_EQ(choose_references(in).own.altitude_ref_m, 18.0);
}

TEST(References, AUsableCasCommandOverridesGuidanceButNotGncsOwnRequest) {
  ReferenceInputs in = own_guidance();
  in.cas = cas_climb();
  const References r = choose_references(in);
  EXPECT_TRUE(r.from_cas);
  EXPECT_DOUBLE_EQ(r.attitude.yaw_rad, -1.2);
  EXPECT_DOUBLE_EQ(r.attitude.roll_rad, 0.01);
  EXPECT_DOUBLE_EQ(r.attitude.speed_mps, 1.5);
  EXPECT_EQ(r.attitude.priority, Priority::kPitchYaw);
  EXPECT_EQ(r.vertical.mode, VerticalMode::kPitch);
  EXPECT_DOUBLE_EQ(r.vertical.pitch_ref_rad, 0.6);
  EXPECT_DOUBLE_EQ(r.vertical.depth_ref_m, 40.0);
  EXPECT_DOUBLE_EQ(r.vertical.min_depth_m, 30.0);
  // GUIDANCE still reports gnc's own bottom-following request.
  EXPECT_EQ(r.own.mode, VerticalMode::kAltitude);
  EXPECT_DOUBLE_EQ(r.own.altitude_ref_m, 25.0);
  // A CAS without a depth limit (NaN or negative) gives none.
  in.cas->min_depth_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(choose_references(in).vertical.min_depth_m, 0.0);
  in.cas->min_depth_m = -3.0;
  EXPECT_DOUBLE_EQ(choose_references(in).vertical.min_depth_m, 0.0);
}

TEST(References, StepsWinOverTheCasAndHoldTheLastStepReached) {
  const std::vector<ReferenceStep> steps = {{10.0, 1.5, 0.7, 0.0}, {50.0, -0.5, 0.0, 0.1}};
  ReferenceInputs in = own_guidance();
  in.cas = cas_climb();
  in.steps = &steps;
  in.start_heading_rad = 0.3;
  in.t_s = 9.98;
  References r = choose_references(in);
  EXPECT_TRUE(r.from_steps && !r.from_cas);
  EXPECT_DOUBLE_EQ(r.attitude.yaw_rad, 0.3);  // level at the start heading before the first
  EXPECT_DOUBLE_EQ(r.vertical.pitch_ref_rad, 0.0);
  EXPECT_EQ(r.vertical.mode, VerticalMode::kPitch);
  in.t_s = 10.0;
  r = choose_references(in);
  EXPECT_DOUBLE_EQ(r.attitude.yaw_rad, 1.5);
  EXPECT_DOUBLE_EQ(r.vertical.pitch_ref_rad, 0.7);
  EXPECT_DOUBLE_EQ(r.attitude.speed_mps, 2.05);  // gnc's own speed, not the CAS's
  in.t_s = 80.0;
  r = choose_references(in);
  EXPECT_DOUBLE_EQ(r.attitude.yaw_rad, -0.5);
  EXPECT_DOUBLE_EQ(r.attitude.roll_rad, 0.1);
}
