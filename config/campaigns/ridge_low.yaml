# Held-out campaign family `ridge_low` (issue 14; auvsil.terrain.HELDOUT, ranges and why
# every case is passable: docs/terrain_families.md).
# A ridge across the route whose crest stays at least 35 m deep (depth limit 15 m + critical
# distance 10 m + 10 m): it can be passed over.
#   .venv/bin/python -m auvsil.campaign --families ridge_low --runs 10 --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: ridge_low
scenario:
  name: ridge_low
  terrain:
    generator: {family: ridge_low}
  start: {north_m: 0.0, east_m: 0.0, depth_m: 87.0, heading_deg: 0.0, speed_mps: 2.0}
  waypoints:
    - {north_m: 350.0, east_m: 0.0, altitude_m: 20.0}
    - {north_m: 750.0, east_m: 0.0, altitude_m: 20.0}
  sensor_profile: realistic
  current: {north_mps: 0.0, east_mps: 0.0}
  max_time_s: 1800
  seed: 1
vary:
  seed: run_seed                                   # sensor noise
  terrain.generator.seed: run_seed                 # the terrain's own random features
  terrain.generator.base_depth_m: {uniform: [110, 160]}
  terrain.generator.crest_depth_m: {uniform: [35, 60]}
  terrain.generator.saddle_m: {uniform: [0, 20]}
  terrain.generator.ridge_north_m: {uniform: [300, 450]}
  terrain.generator.angle_deg: {uniform: [-35, 35]}
  terrain.generator.top_width_m: {uniform: [10, 60]}
  terrain.generator.flank_slope_deg: {uniform: [30, 70]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
