# A 5 km lawn-mower survey on the aided inertial navigation (docs/navigation.md):
# five 1 km legs north-south, 100 m apart, 20 m above the flat floor 150 m deep (the grid's
# edge extended), bottom lock all the way. The acceptance: horizontal drift at most 0.2 %
# of the distance travelled (test/python/test_navigation.py, marked long; the CI runs
# lawnmower_ains.yaml). About 5.4 km, 2700 s of simulated time.
name: lawnmower_5km_ains
navigation: ains
terrain:
  bottom: terrain/flat_150m.asc
  outside: extend         # the flat floor beyond the grid's edge
start: {north_m: -20.0, east_m: 0.0, depth_m: 130.0, heading_deg: 0.0, speed_mps: 2.05,
        launch_error_sigma_m: 0.5}   # the launch fix's error (gnc.yaml initial_position_sigma_m)
waypoints:
  - {north_m: 1000.0, east_m: 0.0, altitude_m: 20.0}
  - {north_m: 1000.0, east_m: 100.0, altitude_m: 20.0}
  - {north_m: 0.0, east_m: 100.0, altitude_m: 20.0}
  - {north_m: 0.0, east_m: 200.0, altitude_m: 20.0}
  - {north_m: 1000.0, east_m: 200.0, altitude_m: 20.0}
  - {north_m: 1000.0, east_m: 300.0, altitude_m: 20.0}
  - {north_m: 0.0, east_m: 300.0, altitude_m: 20.0}
  - {north_m: 0.0, east_m: 400.0, altitude_m: 20.0}
  - {north_m: 1000.0, east_m: 400.0, altitude_m: 20.0}
cas:
  enabled: true
  critical_distance_m: 10.0
  min_surface_distance_m: 15.0
  reflexive_backtrack_m: 30.0
  reflexive_climb_m: 30.0
  edge_distance_m: 20.0
current: {north_mps: 0.0, east_mps: 0.0}
max_time_s: 3600
seed: 1
