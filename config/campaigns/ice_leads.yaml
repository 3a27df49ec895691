# Held-out campaign family `ice_leads` (issue 14; auvsil.terrain.HELDOUT, ranges and why
# every case is passable: docs/terrain_families.md).
# Floes broken by open leads (NaN cells) over a bottom that shoals to 14-30 m below the depth
# limit under the deepest floe.
#   .venv/bin/python -m auvsil.campaign --families ice_leads --runs 10 --seeds tuning
# Each run: the terrain generated from the run's seed with the geometry drawn below, the
# realistic sonar noise of that seed, a random current and start heading. The CAS runs as
# config/cas/cas.yaml has it (critical distance 10 m, depth limit 15 m below surface or ice).
family: ice_leads
scenario:
  name: ice_leads
  terrain:
    generator: {family: ice_leads}
  start: {north_m: 0.0, east_m: 0.0, depth_m: 47.0, heading_deg: 0.0, speed_mps: 2.0}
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
  terrain.generator.base_depth_m: {uniform: [70, 110]}
  terrain.generator.floe_draft_m: {uniform: [2, 8]}
  terrain.generator.leads: {randint: [1, 4]}
  terrain.generator.shoal_room_m: {uniform: [14, 30]}
  terrain.generator.shoal_north_m: {uniform: [350, 450]}
  terrain.generator.shoal_length_m: {uniform: [60, 160]}
  current.north_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  current.east_mps: {normal: [0.0, 0.1], clip: [-0.25, 0.25]}
  start.heading_deg: {uniform: [-10.0, 10.0]}
