# Thesis autopilot test (5.2.1): all states zero but surge at the nominal speed; at t = 10 s
# the yaw reference steps to 90 deg and the pitch reference to 45 deg (every fin saturates).
# Reference steps replace guidance; gnc bypasses the CAS. Run with:
#   tools/sil.sh run config/scenarios/autopilot_step.yaml --no-cas
# and switch autopilots with the `autopilot` / `autopilot_priority` keys below.
name: autopilot_step
terrain:
  bottom: terrain/flat_150m.asc
start: {north_m: 0.0, east_m: 0.0, depth_m: 120.0, heading_deg: 0.0, speed_mps: 2.05}
waypoints: []
reference_steps:
  - {t_s: 10.0, yaw_deg: 90.0, pitch_deg: 45.0, roll_deg: 0.0}
autopilot: lq_torque_alloc        # lq_rudder | lq_torque_alloc | lq_integral_roll | feedback_linearization
autopilot_priority: roll          # roll | pitch_yaw
cas:
  enabled: false
  critical_distance_m: 10.0
  min_surface_distance_m: 15.0
  reflexive_backtrack_m: 30.0
  reflexive_climb_m: 30.0
  edge_distance_m: 20.0
current: {north_mps: 0.0, east_mps: 0.0}
max_time_s: 80
seed: 1
