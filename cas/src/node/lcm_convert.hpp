// Message <-> library struct conversions of the CAS node (header-only, the node's own: the
// library under include/ knows no message type).
#pragma once

#include "auvsil/cas/types.hpp"
#include "auvsil/guidance_t.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/vehicle_state_t.hpp"

namespace auvsil::cas {

inline VehicleState to_state(const vehicle_state_t& m) {
  VehicleState s;
  s.utime_us = m.utime;
  s.north_m = m.north_m;
  s.east_m = m.east_m;
  s.depth_m = m.depth_m;
  s.roll_rad = m.roll_rad;
  s.pitch_rad = m.pitch_rad;
  s.yaw_rad = m.yaw_rad;
  s.u_mps = m.u_mps;
  s.q_radps = m.q_radps;
  s.r_radps = m.r_radps;
  return s;
}

inline GuidanceInput to_guidance(const guidance_t& m) {
  GuidanceInput g;
  g.utime_us = m.utime;
  g.waypoint_index = m.waypoint_index;
  g.n_waypoints = m.n_waypoints;
  g.leg_start_north_m = m.leg_start_north_m;
  g.leg_start_east_m = m.leg_start_east_m;
  g.leg_end_north_m = m.leg_end_north_m;
  g.leg_end_east_m = m.leg_end_east_m;
  g.along_track_m = m.along_track_m;
  g.cross_track_m = m.cross_track_m;
  g.distance_to_waypoint_m = m.distance_to_waypoint_m;
  g.yaw_ref_rad = m.yaw_ref_rad;
  g.pitch_ref_rad = m.pitch_ref_rad;
  g.altitude_ref_m = m.altitude_ref_m;
  g.altitude_m = m.altitude_m;
  g.speed_ref_mps = m.speed_ref_mps;
  g.mission_complete = m.mission_complete != 0;
  return g;
}

inline SonarFrame to_frame(const sonar_ranges_t& m) {
  SonarFrame f;
  f.utime_us = m.utime;
  f.max_range_m = m.max_range_m;
  f.vertical_altimeter = {m.vertical_altimeter_m, m.vertical_altimeter_status};
  f.forward_altimeter = {m.forward_altimeter_m, m.forward_altimeter_status};
  f.sss_port = {m.sss_port_m, m.sss_port_status};
  f.sss_starboard = {m.sss_starboard_m, m.sss_starboard_status};
  f.fls_configuration = m.fls_configuration;
  for (int i = 0; i < kFlsBeams; ++i) {
    f.fls[i] = {m.fls_m[i], m.fls_status[i]};
    f.fls_beam_angle_rad[i] = m.fls_beam_angle_rad[i];
  }
  return f;
}

}  // namespace auvsil::cas
