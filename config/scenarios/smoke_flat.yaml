# A short smoke run for the launcher tests: one 200 m leg over a flat floor 150 m deep,
# 20 m altitude, the CAS on (nothing to avoid). About 100 s of simulated time.
name: smoke_flat
terrain:
  bottom: terrain/flat_150m.asc
start: {north_m: -20.0, east_m: 0.0, depth_m: 125, heading_deg: 0.0, speed_mps: 2.05}
waypoints:
  - {north_m: 180.0, east_m: 0.0, altitude_m: 20.0}
cas:
  enabled: true
  critical_distance_m: 10.0
max_time_s: 300
seed: 1
