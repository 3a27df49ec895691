# Held-out campaign family `ridge_high` (issue 14; auvsil.terrain.HELDOUT, ranges and why
# every case is passable: docs/terrain_families.md).
# A ridge across the route too shallow to pass over (crest 8 m deep to 5 m above the
# surface), both ends inside the grid: the vehicle must go round one end.
#   .venv/bin/python -m auvsil.campaign --families ridge_high --runs 10 --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: ridge_high
scenario:
  name: ridge_high
  terrain:
    generator: {family: ridge_high}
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
  terrain.generator.crest_m: {uniform: [-8, 5]}
  terrain.generator.ridge_north_m: {uniform: [330, 450]}
  terrain.generator.angle_deg: {uniform: [-30, 30]}
  terrain.generator.west_end_m: {uniform: [120, 280]}
  terrain.generator.east_end_m: {uniform: [120, 280]}
  terrain.generator.top_width_m: {uniform: [10, 40]}
  terrain.generator.flank_slope_deg: {uniform: [40, 75]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
