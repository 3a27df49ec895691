# Held-out campaign family `canyon` (issue 14; auvsil.terrain.HELDOUT, ranges and why
# every case is passable: docs/terrain_families.md).
# A straight canyon through a plateau that spans the grid: 40-80 m wide at the vehicle's
# depth, the only passage (the first waypoint lies inside it).
#   .venv/bin/python -m auvsil.campaign --families canyon --runs 10 --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: canyon
scenario:
  name: canyon
  terrain:
    generator: {family: canyon}
  start: {north_m: 0.0, east_m: 0.0, depth_m: 68.0, heading_deg: 0.0, speed_mps: 2.0}
  waypoints:
    - {north_m: 350.0, east_m: 0.0, altitude_m: 20.0}
    - {north_m: 750.0, east_m: 0.0, altitude_m: 20.0}
  sensor_profile: realistic
  current: {north_mps: 0.0, east_mps: 0.0}
  max_time_s: 2400
  seed: 1
vary:
  seed: run_seed                                   # sensor noise
  terrain.generator.seed: run_seed                 # the terrain's own random features
  terrain.generator.floor_depth_m: {uniform: [90, 140]}
  terrain.generator.width_m: {uniform: [40, 80]}
  terrain.generator.wall_top_m: {uniform: [-8, 5]}
  terrain.generator.wall_slope_deg: {uniform: [60, 80]}
  terrain.generator.canyon_south_m: {uniform: [150, 250]}
  terrain.generator.length_m: {uniform: [250, 400]}
  terrain.generator.offset_m: {uniform: [-5, 5]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
