# Extremely rugged terrain: gradients over 75 deg, pinnacles, and a bank across the route at 380 m whose top (8 m deep) is too shallow to pass over.
# Thesis chapter 11 (11.3), parameters of table 11.1. Grids generated with
#   .venv/bin/python -m auvsil.terrain all --out config/scenarios/terrain
# (family and seed in auvsil.terrain.COMMITTED). Route: north along east = 0.
name: extreme_terrain
terrain:
  bottom: terrain/extreme_terrain_bottom.asc
start: {north_m: 0.0, east_m: 0.0, depth_m: 126.5, heading_deg: 0.0, speed_mps: 2.0}
waypoints:
  - {north_m: 350.0, east_m: 0.0, altitude_m: 20.0}
  - {north_m: 700.0, east_m: 0.0, altitude_m: 20.0}
cas:
  enabled: true
  critical_distance_m: 10.0
  min_surface_distance_m: 15.0
  reflexive_backtrack_m: 30.0
  reflexive_climb_m: 30.0
  edge_distance_m: 20.0
current: {north_mps: 0.0, east_mps: 0.0}
max_time_s: 1600
seed: 1
