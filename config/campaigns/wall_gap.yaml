# Held-out campaign family `wall_gap` (issue 14; auvsil.terrain.HELDOUT, ranges and why
# every case is passable: docs/terrain_families.md).
# A wall across the whole grid with one gap, 60-120 m wide, on the route or up to 150 m off it.
#   .venv/bin/python -m auvsil.campaign --families wall_gap --runs 10 --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: wall_gap
scenario:
  name: wall_gap
  terrain:
    generator: {family: wall_gap}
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
  terrain.generator.thickness_m: {uniform: [20, 60]}
  terrain.generator.wall_slope_deg: {uniform: [60, 85]}
  terrain.generator.wall_north_m: {uniform: [330, 450]}
  terrain.generator.angle_deg: {uniform: [-20, 20]}
  terrain.generator.gap_width_m: {uniform: [60, 120]}
  terrain.generator.gap_east_m: {uniform: [-150, 150]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
