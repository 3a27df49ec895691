# Collision avoidance system (thesis ch. 10). SI units; degrees only where the key says _deg.
# A scenario's `cas:` block overrides keys here (the scenario loader accepts table 11.1's keys).
# Every key, its meaning and range: docs/cas.md.

enabled: true

# ---- table 11.1 -------------------------------------------------------------------------
critical_distance_m: 10.0      # least distance to any object (table 10.1 goal 1)
min_surface_distance_m: 15.0   # depth limit below detected ice or the surface (10.3)
reflexive_backtrack_m: 30.0    # go back x m (table 10.4)
reflexive_climb_m: 30.0        # while climbing y m (table 10.4)
edge_distance_m: 20.0          # d_ref of law 10.3.1

# ---- vehicle limits (thesis 3.3) --------------------------------------------------------
pitch_limit_deg: 60.0          # operating pitch limit (3.3.3)
max_pitch_rate_degps: 5.5      # steady pitch rate at full fins, 0.096 rad/s (3.3.3)
max_yaw_rate_degps: 5.44       # steady yaw rate at full rudder, 0.095 rad/s (3.3.2)
# Time from full nose-down pitch rate (worst case) to full nose-up pitch rate: fin rate limit
# plus pitch-rate build-up. Pitch radius of eq. 10.2.1: r = u/q_max + u*lag = 30 m at 2.05 m/s.
pitch_rate_lag_s: 4.2
nominal_speed_mps: 2.05        # used when the measured surge is below min_speed_mps
min_speed_mps: 0.5

# ---- reflexive avoidance (10.2) ---------------------------------------------------------
trigger_margin_m: 5.0          # cases 1-2 fire at critical + this (the turn runs on ~ a turn radius)
breach_margin_m: 1.0           # case 3 fires at critical + this (echo confirmation and turn start; 0 = thesis)
transit_max_dive_deg: 20.0     # transit: clamp steeper bottom-follower dives (VERTICAL_PITCH); 60 = off
max_pitch_tolerance_deg: 3.0   # "at maximum pitch" (case 2) within this of the limit
reflexive_pitch_deg: 45.0      # climb pitch of the manoeuvre
climb_pitch_gain_radpm: 0.08   # pitch reference per metre of remaining climb
climb_tolerance_m: 2.0
turn_tolerance_deg: 10.0       # a 180 deg turn is done within this
turn_rate_degps: 5.2           # ramp of the yaw reference in the turns
max_turn_lead_deg: 45.0        # the ramp never leads the vehicle's heading by more
turn_back_side_margin_m: 5.0   # step 3 turns the other way when the side-scans find it this much roomier
side_scan_average_s: 1.0       # side-scan ranges averaged this long before a side is chosen (0 = latest)
backtrack_stop_m: 40.0         # step 2 ends at an obstacle ahead this close (10 + 5 + a 21 m turn radius; 0 = off)
max_extra_loops: 2             # extra 360 deg loops when the climb lags the backtrack (11.1)
rejoin_cross_track_m: 5.0
rejoin_heading_tolerance_deg: 20.0
rejoin_max_dive_deg: 60.0     # rejoin hands back only when the BF dives less than this (or nothing ahead); 60 = off
rejoin_timeout_s: 120.0
retrigger_holdoff_s: 5.0       # re-trigger in phases 3-4 only this long after they start
min_climb_room_m: 3.0          # less room to the depth limit: edge follower, not reflexive
gradient_min_baseline_m: 2.0   # FLS point pairs for the bottom gradient at least this apart
gradient_fit_length_m: 6.0     # ... a line fitted through the echoes up to this far (0 = the pair)
trigger_confirm_frames: 2      # cases 1-2 must hold in this many consecutive frames (1 = thesis)
gradient_extrapolation_m: 30.0  # a face steeper than the pitch authority, top out of view, goes on this far
face_gap_m: 5.0                # adjacent FLS echoes farther apart are different objects

# ---- depth limit (10.3) -----------------------------------------------------------------
depth_limit_enter_band_m: 2.0
depth_limit_exit_band_m: 6.0
depth_limit_exit_pitch_deg: -2.0
depth_limit_dwell_s: 3.0

# ---- edge follower (10.3) ---------------------------------------------------------------
edge_trigger_dwell_s: 1.0
edge_side_equal_tolerance_m: 0.5
edge_max_heading_offset_deg: 90.0
# Towards the obstacle side at most this (not in the thesis, where it is the same 90 deg).
# Between the vertical FLS ahead (15 deg wide) and the side-scans abeam the vehicle is
# blind; turning in at full rudder after a receding shore (a bay), it met the islet's next
# spur within 10.8 m (11.2). 5 deg of heading error gives about 3.6 deg/s of yaw rate in the
# closed heading loop (full rudder 5.3): an edge of 12 m radius or more is still followed at
# 20 m, and the FLS sweeps the sector before the vehicle is in it.
edge_max_toward_offset_deg: 5.0
edge_min_duration_s: 20.0
edge_max_turns: 100.0          # net turns in edge following after which it hands back (orbit guard; 100 = off: handing back made things worse)
edge_start_heading_deg: 60.0   # edge following from a reflexive rejoin only heading within this of the leg
edge_leave_cross_track_m: 5.0
edge_end_cross_track_m: 2.0
edge_derivative_filter_s: 2.0
# Approach guard (not in the thesis): law 10.3.1 is linear and slow; heading in at 40-55 deg
# close to an edge it turned away too late (8 m from the wall of 11.4). From the edge line of
# figure 10.2 the vehicle heads in no steeper than a full-rate turn (radius u / max yaw rate,
# after this lag) can level off from before critical_distance_m + trigger_margin_m.
edge_approach_guard: true
edge_turn_lag_s: 2.0
edge_ahead_margin_m: 0.0
ice_reset_after_edge_follow: true
# Yaw model for the pole placement (section 7.1 structure with yaw): J = I_z - N_rdot and the
# damping -N_ur|u0| come from gnc's design model (config/gnc/design_model.yaml, at its design
# point); K_p, K_d the PD equivalent of gnc's LQ heading loop (Q_psi = 400, R_N = 2.5e-5:
# K_p = sqrt(Q/R)).
heading_kp_nm_per_rad: 4000.0
heading_kd_nms_per_rad: 2911.0
edge_time_constant_ratio: 8.0  # outer loop 8x slower than the heading loop (7.1)

# ---- ice detection (10.4) ---------------------------------------------------------------
ice_max_overhang_deg: 70.0
ice_max_roll_deg: 1.0          # FLS scans taken at more roll are not used for the ice depth (15 deg beam width)
ice_run_beams: 5               # echoes classified together by a fitted line (2 = the thesis's pairs)
ice_confirm_scans: 2           # consecutive scans that must see the ice ...
ice_confirm_tolerance_m: 2.0   # ... at depths this close before the depth limit moves
ice_provisional_max_roll_deg: 45.0  # no ice held: scans rolled up to this set a provisional
                                    # ice depth (a climbing turn must not climb blind into ice)

# ---- sonar validation and safe hold ------------------------------------------------------
# Ping-to-ping echo confirmation (cas/include/auvsil/cas/echo_filter.hpp); window 1 = off.
echo_confirm_window: 3         # an echo counts when `hits` of the last `window` frames ...
echo_confirm_hits: 2           # ... hold it (same sonar, FLS +-1 beam) within
echo_confirm_tolerance_m: 1.0  # this + fraction x range
echo_confirm_tolerance_fraction: 0.03
echo_hold_frames: 1            # a dropout after a confirmed echo keeps that range this many frames
sonar_max_age_s: 0.35
sonar_min_valid_fls_fraction: 0.5
sonar_loss_grace_s: 0.5
sonar_recover_dwell_s: 1.0
safe_hold_climb_without_ice: true

# ---- input watchdogs and fail-safe reactions (docs/faults.md) ----------------------------
state_max_age_s: 0.5        # STATE_EST older than this: navigation lost
guidance_max_age_s: 0.5     # GUIDANCE older than this: guidance lost
nav_frozen_s: 2.0           # the same position this long while the estimate says it moves: frozen
altimeter_loss_s: 2.0       # both altimeters invalid this long: hold depth, FLS triggers stay
safe_speed_mps: 1.0         # surge speed while any fail-safe reaction holds
nav_lost_abort_s: 20.0      # navigation lost this long: the CAS ends the mission (never surfaces)
max_valid_range_m: 1000.0
# The FLS mount point and beam width are the sonar's (config/sensors/sonar.yaml).

# ---- waypoint inside an obstacle (ch. 13) ------------------------------------------------
unreachable_winding_turns: 1.0

# ---- progress monitor (issue 14; not in the thesis; cas/include/auvsil/cas/progress.hpp) --
# Escalates when the vehicle makes no progress towards its active waypoint: 1 the edge
# follower to the other side, 2 the waypoint declared unreachable (skipped, as ch. 13),
# 3 safe hold (level, depth held below the depth limit, slow), then the mission aborted.
progress_monitor: true
progress_gain_m: 40.0             # a new least distance to the waypoint this much lower is progress (~2 turning radii)
progress_window_s: 1200.0         # no progress this long: escalate (legitimate stalls: up to 1,003 s, thesis 11.4 + ch. 13 under noise)
progress_max_winding_turns: 1.25  # net heading turns in one edge follow without progress: orbiting (> ch. 13's 1 turn)
progress_max_mode_time_s: 1500.0  # one avoidance mode this long: escalate (an edge of ~3 km)
progress_recover_m: 100.0         # this much closer than at the last escalation: stage back to 0 (2 sonar ranges)
progress_hold_abort_s: 20.0       # stage 3 holds this long, then aborts the mission (20 m at safe speed)
