# The lawn-mower route of lawnmower.yaml flown on the aided inertial navigation
# (docs/navigation.md): gnc and the CAS see only what the IMU, the DVL (bottom lock at
# 20 m altitude over the flat floor 150 m deep), the depth and the attitude sensor give.
# About 1.1 km in 560 s: the CI variant of lawnmower_5km_ains.yaml.
name: lawnmower_ains
navigation: ains
terrain:
  bottom: terrain/flat_150m.asc
start: {north_m: -20.0, east_m: 0.0, depth_m: 130.0, heading_deg: 0.0, speed_mps: 2.05,
        launch_error_sigma_m: 0.5}   # the launch fix's error (gnc.yaml initial_position_sigma_m)
waypoints:
  - {north_m: 300.0, east_m: 0.0, altitude_m: 20.0}
  - {north_m: 300.0, east_m: 60.0, altitude_m: 20.0}
  - {north_m: 0.0, east_m: 60.0, altitude_m: 20.0}
  - {north_m: 0.0, east_m: 120.0, altitude_m: 20.0}
  - {north_m: 300.0, east_m: 120.0, altitude_m: 20.0}
cas:
  enabled: true
  critical_distance_m: 10.0
  min_surface_distance_m: 15.0
  reflexive_backtrack_m: 30.0
  reflexive_climb_m: 30.0
  edge_distance_m: 20.0
current: {north_mps: 0.0, east_mps: 0.0}
max_time_s: 1500
seed: 1
