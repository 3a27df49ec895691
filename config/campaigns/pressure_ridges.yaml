# Held-out campaign family `pressure_ridges` (issue 14; auvsil.terrain.HELDOUT, ranges and why
# every case is passable: docs/terrain_families.md).
# Level ice with 2-6 keels of varying draft (deepest 12-25 m) over a bottom 15-20 m below the
# depth limit under the deepest keel: at the leg altitude the vehicle would come within 8-17 m
# of that keel, so it must go down under it.
#   .venv/bin/python -m auvsil.campaign --families pressure_ridges --runs 10 --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: pressure_ridges
scenario:
  name: pressure_ridges
  terrain:
    generator: {family: pressure_ridges}
  start: {north_m: 0.0, east_m: 0.0, depth_m: 50.0, heading_deg: 0.0, speed_mps: 2.0}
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
  terrain.generator.level_draft_m: {uniform: [1, 4]}
  terrain.generator.keels: {randint: [2, 6]}
  terrain.generator.keel_max_draft_m: {uniform: [12, 25]}
  terrain.generator.under_keel_m: {uniform: [15, 20]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
