# Held-out campaign family `ice_keel_rising_bottom` (issue 14; auvsil.terrain.HELDOUT, ranges
# and why every case is passable: docs/terrain_families.md).
# A pressure-ridge keel over a bottom that rises under it: at the depth limit under the
# keel the vehicle keeps 15 m to the ice and 13-19 m to the bottom (less than the leg altitude).
#   .venv/bin/python -m auvsil.campaign --families ice_keel_rising_bottom --runs 10 \
#       --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: ice_keel_rising_bottom
scenario:
  name: ice_keel_rising_bottom
  terrain:
    generator: {family: ice_keel_rising_bottom}
  start: {north_m: 0.0, east_m: 0.0, depth_m: 77.0, heading_deg: 0.0, speed_mps: 2.0}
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
  terrain.generator.base_depth_m: {uniform: [100, 140]}
  terrain.generator.level_draft_m: {uniform: [1, 5]}
  terrain.generator.keel_draft_m: {uniform: [15, 30]}
  terrain.generator.keel_north_m: {uniform: [380, 450]}
  terrain.generator.keel_width_m: {uniform: [30, 70]}
  terrain.generator.angle_deg: {uniform: [-15, 15]}
  terrain.generator.gap_m: {uniform: [28, 34]}
  terrain.generator.rise_length_m: {uniform: [150, 250]}
  terrain.generator.top_extra_m: {uniform: [20, 60]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
