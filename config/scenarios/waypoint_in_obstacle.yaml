# A waypoint inside an obstacle (thesis chapter 13): the route of vertical_obstacle (11.4) with
# its first waypoint at the centre of the 120 m x 120 m block that rises to 10 m depth. gnc's
# switch past the leg's end is off, so only the CAS can move the mission on: edge following
# round the block rejoins the line beyond the waypoint, the CAS declares it unreachable
# (CAS_STATUS reason, AUTOPILOT_REF.skip_waypoint_number) and gnc goes on to the next one.
name: waypoint_in_obstacle
terrain:
  bottom: terrain/vertical_obstacle_bottom.asc
start: {north_m: 0.0, east_m: 0.0, depth_m: 189.2, heading_deg: 0.0, speed_mps: 2.0}
waypoints:
  - {north_m: 350.0, east_m: 0.0, altitude_m: 20.0}   # inside the block
  - {north_m: 700.0, east_m: 0.0, altitude_m: 20.0}
cas:
  enabled: true
  critical_distance_m: 10.0
  min_surface_distance_m: 15.0
  reflexive_backtrack_m: 30.0
  reflexive_climb_m: 30.0
  edge_distance_m: 20.0
gnc:
  guidance: {switch_past_leg_end: false}
current: {north_mps: 0.0, east_mps: 0.0}
max_time_s: 1600
seed: 1
