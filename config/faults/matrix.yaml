# The fault matrix (docs/faults.md): each case injects faults into a scenario through
#   tools/sil.sh run SCENARIO --faults LOG
# and asserts its outcome. `python -m auvsil.fault_matrix config/faults/matrix.yaml
# --table docs/fault_matrix.md` runs every case and writes the table; the test suite
# runs them all (test/python/test_fault_matrix.py) and checks the table is current.
#
# expect:
#   completed: true | false          the mission reached its last waypoint (omitted: either)
#   contact: false                    no contact with bottom, ice or surface (default false)
#   breach: false                     never inside the critical distance (default false)
#   reactions: [..]                   fail-safe reactions that must be seen in CAS_STATUS
#   no_reactions: true                no fail-safe reaction at all
#   stop_reason: "text"               the run's stop reason contains this
#   log: {process: "text"}            that process's log (logs/<process>.log) contains this
#   min_reflexive: N                  at least N reflexive manoeuvres
#   faulted_returns: N                at least N sonar returns changed by the faults
#   nav_error_max_m: X                horizontal navigation error at most X m (navigation: ains)
#   nav_vertical_error_max_m: X       vertical navigation error at most X m
#   min_gate_resets: N                at least N gate-lockout resets of the filter (docs/navigation.md)
# known_defect: "text"                the case misses its expectations that way today (an open
#                                     defect): reported as such, "FIXED?" once it passes
# runner: host (memq, one process) or processes (udpm, as on the bus); default processes.
cases:
  # ---- sonars ----------------------------------------------------------------------------
  - name: vertical_altimeter_dropout
    scenario: smoke_flat
    why: "the bottom follower goes on with the forward altimeter and the FLS"
    faults: [{t_s: 20, target: vertical_altimeter, kind: dropout, duration_s: 30}]
    expect: {completed: true, no_reactions: true, faulted_returns: 300}
  - name: both_altimeters_dropout
    scenario: smoke_flat
    why: "no altitude at all; the CAS holds the depth and the FLS triggers stay active"
    faults:
      - {t_s: 20, target: vertical_altimeter, kind: dropout, duration_s: 30}
      - {t_s: 20, target: forward_altimeter, kind: dropout, duration_s: 30}
    expect: {completed: true, reactions: [altimeters_lost_depth_hold]}
  - name: fls_dropout
    scenario: smoke_flat
    why: "the FLS lost; hold heading, climb to the depth limit in open water, slow down"
    faults: [{t_s: 20, target: fls, kind: dropout, duration_s: 10}]
    expect: {completed: true, reactions: [sonar_lost_hold], faulted_returns: 4500}
  - name: fls_lower_beams_dropout
    scenario: smoke_flat
    why: "two thirds of the fan gone is too few valid beams to trust"
    faults: [{t_s: 20, target: fls, kind: dropout, beams: 0-29, duration_s: 10}]
    expect: {completed: true, reactions: [sonar_lost_hold]}
  - name: fls_noise
    scenario: vertical_obstacle
    runner: host
    why: "0.5 m extra range noise on every beam near the wall"
    faults: [{t_s: 0.5, target: fls, kind: noise, value: 0.5}]
    expect: {completed: true, min_reflexive: 1}
  - name: fls_noise_under_ice
    scenario: level_ice
    runner: host
    why: "0.3 m extra range noise on every beam under level ice: the ice is still found, no phantom"
    faults: [{t_s: 0.5, target: fls, kind: noise, value: 0.3}]
    expect: {completed: true}
  - name: fls_ghost_inside_critical_distance
    scenario: rugged_terrain
    runner: host
    why: "a spurious echo 8 m ahead cannot be told from a real one; the CAS avoids it"
    faults: [{t_s: 100, target: fls, kind: spurious, value: 8, beams: 18-26, duration_s: 2}]
    expect: {completed: true, min_reflexive: 1}
  - name: vertical_altimeter_stuck_under_ice
    scenario: level_ice
    runner: host
    why: "an altimeter stuck at 5 m reads a breach below; the depth limit keeps the ice away"
    faults: [{t_s: 300, target: vertical_altimeter, kind: stuck, value: 5, duration_s: 10}]
    expect: {completed: true}
  - name: sonar_node_silent
    scenario: smoke_flat
    why: "the sonar process stops publishing; its null messages keep the lockstep going"
    faults: [{t_s: 20, target: "node:sonar", kind: silent, duration_s: 10}]
    expect: {completed: true, reactions: [sonar_lost_hold]}
  - name: sonar_ranges_corrupt_at_cas
    scenario: smoke_flat
    why: "every SONAR_RANGES field NaN at the CAS for 5 s; rejected, safe hold"
    faults: [{t_s: 20, target: "channel:SONAR_RANGES@cas", kind: corrupt, value: 1.0, duration_s: 5}]
    expect: {completed: true, reactions: [sonar_lost_hold]}
  - name: sonar_ranges_delayed
    scenario: rugged_terrain
    runner: host
    why: "the sonar data 0.1 s late for 300 s over the ridges"
    faults: [{t_s: 50, target: "channel:SONAR_RANGES", kind: delay, value: 5, duration_s: 300}]
    expect: {completed: true, min_reflexive: 1}
  # ---- actuators -------------------------------------------------------------------------
  - name: fin_top_stuck
    scenario: smoke_flat
    why: "a rudder stuck at 0.1 rad; the autopilot trims with the other fins"
    faults: [{t_s: 20, target: fin_top, kind: stuck, value: 0.1, duration_s: 20}]
    expect: {completed: true, no_reactions: true}
  - name: fins_slow
    scenario: smoke_flat
    why: "every servo slewing at 0.05 rad/s instead of its design rate"
    faults:
      - {t_s: 10, target: fin_top, kind: rate_limit, value: 0.05}
      - {t_s: 10, target: fin_bottom, kind: rate_limit, value: 0.05}
      - {t_s: 10, target: fin_port, kind: rate_limit, value: 0.05}
      - {t_s: 10, target: fin_starboard, kind: rate_limit, value: 0.05}
    expect: {completed: true}
  - name: fin_noise
    scenario: rugged_terrain
    runner: host
    why: "0.05 rad noise on the port fin through the ridges"
    faults: [{t_s: 10, target: fin_port, kind: noise, value: 0.05}]
    expect: {completed: true, min_reflexive: 1}
  - name: propeller_half
    scenario: smoke_flat
    why: "half the propeller rate: slower, still there"
    faults: [{t_s: 10, target: propeller, kind: scale, value: 0.5}]
    expect: {completed: true}
  - name: propeller_lost_for_20_s
    scenario: smoke_flat
    why: "the propeller stops for 20 s and comes back"
    faults: [{t_s: 20, target: propeller, kind: dropout, duration_s: 20}]
    expect: {completed: true}
  # ---- navigation ------------------------------------------------------------------------
  - name: nav_frozen_10_s
    scenario: smoke_flat
    why: "the estimate stops for 10 s; gnc flies neutral fins, the CAS holds level, both recover"
    faults: [{t_s: 20, target: nav, kind: freeze, duration_s: 10}]
    expect: {completed: true, reactions: [nav_lost_hold], log: {gnc: "navigation estimate frozen"}}
  - name: nav_frozen_for_good
    scenario: smoke_flat
    why: "the estimate never recovers; the CAS ends the mission after 20 s, without surfacing"
    faults: [{t_s: 20, target: nav, kind: freeze}]
    expect: {completed: false, reactions: [nav_lost_hold, mission_abort],
             stop_reason: "mission aborted by the CAS"}
  - name: nav_position_drift
    scenario: rugged_terrain
    runner: host
    why: "the position estimate drifts 0.11 m/s; the sonar-based avoidance does not care"
    faults: [{t_s: 50, target: nav_position, kind: drift, value: 0.1, value2: 0.05}]
    expect: {completed: true, min_reflexive: 1}
  - name: nav_heading_bias
    scenario: smoke_flat
    why: "a 5 deg heading error (0.087 rad): the vehicle flies off the true line, safely"
    faults: [{t_s: 10, target: nav_heading, kind: bias, value: 0.087}]
    expect: {completed: true}
  # ---- navigation sensors (navigation: ains; docs/navigation.md) -------------------------
  - name: dvl_lost_5_min
    scenario: lawnmower_ains
    runner: host
    why: "no bottom track for 5 minutes: the filter dead-reckons on the IMU; the error grows, stays bounded"
    faults: [{t_s: 60, target: dvl, kind: dropout, duration_s: 300}]
    expect: {completed: true, no_reactions: true, nav_error_max_m: 5}
  - name: gyro_bias_step_10_deg_per_h
    scenario: lawnmower_ains
    runner: host
    why: "a gyro bias step 3,000 x the datasheet's: the attitude aiding is refused until the gate lockout re-opens the filter"
    faults: [{t_s: 60, target: imu_gyro, kind: bias, value: 4.8e-5}]
    expect: {completed: true, no_reactions: true, nav_error_max_m: 5, min_gate_resets: 1}
  - name: gyro_bias_step_100_deg_per_h
    scenario: lawnmower_ains
    runner: host
    why: "ten times that: the same recovery"
    faults: [{t_s: 60, target: imu_gyro, kind: bias, value: 4.8e-4}]
    expect: {completed: true, no_reactions: true, nav_error_max_m: 5, min_gate_resets: 1}
  - name: depth_sensor_bias_2_m
    scenario: lawnmower_ains
    runner: host
    why: "the pressure depth jumps 2 m: inconsistent with the DVL's vertical velocity; after the gate lockout the filter puts it in the sensor's bias"
    faults: [{t_s: 60, target: depth_sensor, kind: bias, value: 2.0}]
    expect: {completed: true, no_reactions: true, nav_error_max_m: 1, nav_vertical_error_max_m: 0.3, min_gate_resets: 1}
  - name: depth_bias_3_m_under_ice
    scenario: level_ice
    runner: host
    why: "the depth estimate jumps 3 m deep at the ice limit; 15 m margin absorbs it"
    faults: [{t_s: 200, target: nav_depth, kind: bias, value: 3}]
    expect: {completed: true}
  - name: depth_bias_5_m_under_ice
    scenario: level_ice
    runner: host
    why: >-
      a 5 m jump uses the ice margin (15 m) down to 10 m, the critical distance: the
      CAS cannot see its own depth error and comes inside it until it re-measures the ice
    faults: [{t_s: 200, target: nav_depth, kind: bias, value: 5}]
    expect: {completed: true, breach: true}
  # ---- channels and nodes ----------------------------------------------------------------
  - name: state_est_frozen_at_cas
    scenario: smoke_flat
    why: "the CAS's STATE_EST repeats its last message for 10 s (a stuck driver)"
    faults: [{t_s: 20, target: "channel:STATE_EST@cas", kind: freeze, duration_s: 10}]
    expect: {completed: true, reactions: [nav_lost_hold]}
  - name: state_est_drops
    scenario: smoke_flat
    why: "30 % of STATE_EST lost for a minute"
    faults: [{t_s: 10, target: "channel:STATE_EST", kind: drop, value: 0.3, duration_s: 60}]
    expect: {completed: true, no_reactions: true}
  - name: guidance_late_at_cas
    scenario: smoke_flat
    why: "GUIDANCE 1 s late at the CAS for 10 s: older than guidance_max_age_s"
    faults: [{t_s: 20, target: "channel:GUIDANCE@cas", kind: delay, value: 50, duration_s: 10}]
    expect: {completed: true, reactions: [guidance_lost_hold]}
  - name: cas_node_silent
    scenario: smoke_flat
    why: "the CAS stops publishing for 10 s; gnc flies its own guidance meanwhile"
    faults: [{t_s: 20, target: "node:cas", kind: silent, duration_s: 10}]
    expect: {completed: true, log: {gnc: "using gnc's own guidance"}}
