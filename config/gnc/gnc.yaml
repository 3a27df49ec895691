# gnc: navigation, LOS guidance, autopilots, bottom follower, depth control.
# Angles in degrees only where the key says _deg. A scenario's `gnc:` block overrides keys here.
rate_hz: 50               # fixed by the contracts; checked, not changeable
# The controllers are designed on gnc's own vehicle model, config/gnc/design_model.yaml
# (with its linearisation speed u0, thesis 5.1), not on the plant's.

navigation:               # docs/navigation.md
  mode: ideal             # ideal: truth + optional seeded noise and bias (thesis 2.3) | ains:
                          # aided inertial navigation (IMU, DVL, depth, attitude; a scenario's
                          # `navigation:` key wins)
  ains:                   # the error-state Kalman filter's own settings; its sensor model is
                          # config/sensors/navigation.yaml (the datasheets)
    initial_position_sigma_m: 0.5    # launch point known to a surface fix
    initial_velocity_sigma_mps: 0.1
    initial_attitude_sigma_deg: 0.5  # the launch pose's attitude (a surface alignment)
    gate_chi2_per_dof: 25.0          # aiding refused beyond NIS > 25 x its dimension (5 sigma)
    gate_lockout_s: 5.0              # a source refused this long re-opens the states it observes
    max_imu_gap_s: 1.0               # IMU gaps longer than this are not bridged
  current_estimator:      # ains: current = velocity over ground - DVL water track (docs/navigation.md)
    time_constant_s: 30.0            # low-pass; 0.02 m/s ping noise at 5 Hz leaves about 1 mm/s
    max_current_mps: 3.0             # a ping implying more is an outlier, refused
    max_age_s: 30.0                  # no water track this long: no estimate (STATE_EST says 0)
  noise_std:                # ideal navigation only
    position_m: 0.0
    depth_m: 0.0
    attitude_deg: 0.0
    velocity_mps: 0.0
    rate_degps: 0.0
  bias:
    position_m: 0.0
    depth_m: 0.0
    attitude_deg: 0.0
    velocity_mps: 0.0
    rate_degps: 0.0

watchdog:                 # input watchdogs and fail-safe reactions (docs/faults.md)
  autopilot_ref_max_age_s: 1.0  # older AUTOPILOT_REF: own guidance, never above the CAS's last depth limit
  nav_frozen_s: 2.0       # estimate at one place this long while it says it moves: frozen
  safe_speed_mps: 1.0     # frozen estimate: neutral fins (the hull's own stability) at this speed

guidance:                 # LOS, thesis ch. 6
  lookahead_m: 15.0       # aiming point ahead (6.2)
  acceptance_radius_m: 10.0
  integral: false         # integral LOS (Borhaug et al. 2008)
  integral_gain: 0.3
  integral_limit_m: 30.0
  integral_active_m: 10.0 # integrate only while |cross-track| < this
  switch_past_leg_end: true
  current_feedforward: false  # crab into the estimated current (STATE_EST's); off: the thesis's LOS
  max_crab_deg: 45.0
  speed_mps: 2.05         # surge speed reference when no CAS sets one
  fallback_altitude_m: 20.0  # altitude reference with no leg (no waypoints, or before the first)

autopilot:                # thesis ch. 5
  type: lq_torque_alloc   # lq_rudder | lq_torque_alloc | lq_integral_roll | feedback_linearization
  priority: roll          # roll | pitch_yaw (table 5.1), CAS may switch it while running
  # LQ weights, states [p q r phi theta psi] (rates in rad/s, angles in rad).
  # Torque designs (5.3-5.5), Bryson-style: R_i = torque_r_diag_i / tau_max_i^2 with tau_max
  # the fins' roll, pitch and yaw authority at u0 (from the vehicle file), so the weights
  # survive a change of fin coefficients.
  # The roll-rate weight (200) damps the roll loop enough that fin rate limits and
  # saturation in pitch/yaw-priority mode do not start a roll limit cycle.
  torque_q_diag: [200.0, 0.0, 0.0, 10000.0, 400.0, 400.0]
  torque_r_diag: [1.0, 1.0, 1.0]
  # Fin design (5.2): R = rudder_r * I as in the thesis (eq. 5.2.6), roll weighted highest.
  rudder_q_diag: [0.0, 0.0, 0.0, 470.0, 37.0, 37.0]
  rudder_r: 1.0
  integral_roll_q: 1000.0          # weight on int(phi) [1/(rad s)^2] (5.4)
  integral_roll_limit_rads: 0.5
  fl_roll_q: [0.0, 1400.0]         # [phi_dot, phi] of the roll acceleration design (5.5)
  fl_roll_r: 1.0
  fl_accel_filter_s: 0.1
  euler_rate_derivative: true      # D part on Euler rates (thesis 5.3)
  schedule_fins_with_speed: true   # allocation uses B_l u^2 at the measured speed
  min_schedule_speed_mps: 0.5
  pitch_limit_deg: 60.0
  propeller_max_rps: 5.0           # the propeller rate comes from the vehicle file's steady map

bottom_follower:          # thesis ch. 7
  use_forward_altimeter: true
  use_fls: true
  # The sonars' mount points and the forward altimeter's depression come from
  # config/sensors/sonar.yaml (and a scenario's sonar: block), the emulator's own figures.
  derivative_filter_s: 0.5  # h' by approximate differentiation when the tracker is off
  # Altitude tracker: a steady-state alpha-beta filter on h and h' for an altimeter of range
  # noise sigma_m + fraction x h (the FLS-class level, the worst the campaigns use) and an
  # altitude rate changing by this much per s^2 (0 noise = off, the thesis); a residual
  # beyond tracker_gate_sigmas x the noise is a real step (a cliff edge).
  altitude_noise_sigma_m: 0.1
  altitude_noise_fraction: 0.005
  altitude_accel_sigma_mps2: 0.5
  tracker_gate_sigmas: 6.0
  blind_timeout_s: 2.0
  no_return_dive_deg: 20.0  # steepest dive while the vertical altimeter sees nothing in range
  # Pole placement on eq. 7.1.7: one outer pole 8x slower than the pitch loop (7.1), the
  # pitch loop's poles kept (keep_pitch_poles); false: an outer pair (zeta) and a third
  # pole at third_pole_factor x the pitch loop's slowest real part.
  slowdown: 8.0
  keep_pitch_poles: true
  zeta: 1.0
  third_pole_factor: 1.0

depth_controller:         # thesis 10.3 (PD by pole placement, same model as 7.1.7)
  slowdown: 8.0
  keep_pitch_poles: true
  zeta: 1.0
  third_pole_factor: 1.0
