# Held-out campaign family `seamount_field` (issue 14; auvsil.terrain.HELDOUT, ranges and why
# every case is passable: docs/terrain_families.md).
# Seamounts on a plain, 1-3 of them islets breaking the depth limit (edge following round
# them), the others at least 35 m deep (passed over).
#   .venv/bin/python -m auvsil.campaign --families seamount_field --runs 10 --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: seamount_field
scenario:
  name: seamount_field
  terrain:
    generator: {family: seamount_field}
  start: {north_m: 0.0, east_m: 0.0, depth_m: 75.0, heading_deg: 0.0, speed_mps: 2.0}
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
  terrain.generator.base_depth_m: {uniform: [100, 150]}
  terrain.generator.seamounts: {randint: [4, 9]}
  terrain.generator.islets: {randint: [1, 3]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
