// Bottom-follower closed loop without the bus: plant + sonar emulator + world +
// gnc (thesis 7.2: very rugged terrain at 20 m altitude, altimeters only
// against FLS-aided). Needs auvsil_sonar_lib and auvsil_world.
#pragma once

#include <vector>

#include "auvsil/gnc/closed_loop.hpp"
#include "auvsil/sensors/sonar.hpp"
#include "auvsil/world/world.hpp"

namespace auvsil::gnc {

// The AltimeterReading the bottom follower uses, from the emulator's readings
// (vertical FLS: the centre beam; a horizontal fan gives no FLS angle).
AltimeterReading altimeter_reading(const sensors::SonarReadings& r, double t_s);

// A rugged north-running profile (ESRI grid, elevation positive up): flat sea floor at
// base_depth_m, then ridges and a steep cliff (up to about 60 deg slopes).
world::AscGrid rugged_profile_grid(double base_depth_m = 150.0);

struct BottomFollowRunSpec {
  double start_n = 0, start_e = 0, start_depth_m = 130, altitude_ref_m = 20;
  double end_n = 1400;  // the single waypoint, straight north
  double max_time_s = 900;
  bool use_fls = true;
  double min_depth_m = 0.0;
};
struct BottomFollowSample {
  double t_s, north_m, depth_m, pitch_rad, pitch_ref_rad, bottom_depth_m, clearance_m, altitude_m;
  double feedforward_rad;
};
std::vector<BottomFollowSample> run_bottom_follow(const vehicle::VehicleParams& vp,
                                                  const GncConfig& cfg, const world::World& w,
                                                  const BottomFollowRunSpec& spec);

}  // namespace auvsil::gnc
