# Held-out campaign family `dead_end` (issue 14; auvsil.terrain.HELDOUT, ranges and why
# every case is passable: docs/terrain_families.md).
# A bay open to the south that the route runs into; the waypoint lies behind its back wall:
# the vehicle must turn, leave the bay and go round it.
#   .venv/bin/python -m auvsil.campaign --families dead_end --runs 10 --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: dead_end
scenario:
  name: dead_end
  terrain:
    generator: {family: dead_end}
  start: {north_m: 0.0, east_m: 0.0, depth_m: 77.0, heading_deg: 0.0, speed_mps: 2.0}
  waypoints:
    - {north_m: 800.0, east_m: 0.0, altitude_m: 20.0}
  sensor_profile: realistic
  current: {north_mps: 0.0, east_mps: 0.0}
  max_time_s: 2400
  seed: 1
vary:
  seed: run_seed                                   # sensor noise
  terrain.generator.seed: run_seed                 # the terrain's own random features
  terrain.generator.base_depth_m: {uniform: [100, 150]}
  terrain.generator.wall_top_m: {uniform: [-8, 5]}
  terrain.generator.thickness_m: {uniform: [20, 50]}
  terrain.generator.wall_slope_deg: {uniform: [65, 85]}
  terrain.generator.bay_width_m: {uniform: [120, 200]}
  terrain.generator.bay_depth_m: {uniform: [150, 250]}
  terrain.generator.mouth_north_m: {uniform: [100, 200]}
  terrain.generator.offset_m: {uniform: [-20, 20]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
