// Parameters of the collision avoidance system (thesis ch. 10, defaults table 11.1).
// SI units and radians; the YAML loader (params_yaml.hpp) converts *_deg keys once.
#pragma once

#include <array>
#include <stdexcept>
#include <string>

#include "auvsil/math/angles.hpp"

namespace auvsil::cas {

// A bad parameter: the message names the key and the allowed range.
struct ParamError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The values the CAS runs with are config/cas/cas.yaml's (load_params); these defaults are what
// CasParams{} gives the unit tests. test/cas/test_params_defaults.cpp fails when a default and
// cas.yaml disagree for any key cas.yaml sets, except the keys it lists where the default is
// the thesis's behaviour and cas.yaml holds the tuned value: that test is the "one home"
// guarantee. Change a value in cas.yaml, and here with it.
struct CasParams {
  bool enabled = true;

  // ---- table 11.1 ----------------------------------------------------------
  double critical_distance_m = 10.0;  // least allowed distance to any object (table 10.1, goal 1)
  double min_surface_distance_m = 15.0;  // depth limit below detected ice or the surface (10.3)
  double reflexive_backtrack_m = 30.0;   // x in table 10.4
  double reflexive_climb_m = 30.0;       // y in table 10.4
  double edge_distance_m = 20.0;         // d_ref in eq. 10.3.1

  // ---- vehicle limits (thesis 3.3.2, 3.3.3) --------------------------------
  double pitch_limit_rad = math::deg_to_rad(60.0);      // |theta| <= 60 deg (3.3.3)
  double max_pitch_rate_radps = math::deg_to_rad(5.5);  // 0.096 rad/s at full fins (3.3.3)
  double max_yaw_rate_radps = math::deg_to_rad(5.44);   // 0.095 rad/s at full rudder (3.3.2)
  // Time from the worst case (full nose-down pitch rate) until full nose-up pitch rate is
  // reached: fin rate limit plus pitch-rate build-up. Enlarges the pitch radius (10.2.1).
  double pitch_rate_lag_s = 4.2;
  double nominal_speed_mps = 2.05;  // used when the measured surge is below min_speed_mps
  double min_speed_mps = 0.5;

  // ---- reflexive avoidance (10.2) ------------------------------------------
  // The predictive triggers (cases 1, 2) fire at critical_distance + this: the manoeuvre's
  // 180 deg turn still runs on towards the obstacle for about a turn radius.
  double trigger_margin_m = 5.0;
  // Case 3 fires this far outside the critical distance (0 = at it, the thesis): the
  // distance closed during the echo confirmation and the start of the turn.
  double breach_margin_m = 0.0;
  double max_pitch_tolerance_rad = 0.0523598775598299;  // "at maximum pitch" within 3 deg (10.2.2)
  double reflexive_pitch_rad = math::deg_to_rad(45.0);  // climb pitch of the manoeuvre (45 deg)
  double climb_pitch_gain_radpm = 0.08;                 // pitch per metre of depth error
  double climb_tolerance_m = 2.0;                       // climb counted done within this
  double turn_tolerance_rad = 0.17453292519943295;      // 180 deg turn done within 10 deg
  double turn_rate_radps = math::deg_to_rad(5.2);       // yaw reference ramp rate in turns
  double max_turn_lead_rad = math::deg_to_rad(45.0);    // ramp never leads the vehicle by more
  // Step 3 turns the other way round from step 1 when the side-scans find that side roomier
  // by more than this at its start (the thesis turns the same way: 1e9 = off).
  double turn_back_side_margin_m = 1e9;
  // Side-scan ranges are averaged over about this long (first-order, per 10 Hz frame) before
  // a manoeuvre's side is chosen on them (0 = the latest frame, the thesis).
  double side_scan_average_s = 0.0;
  // The backtrack (step 2) ends early at an obstacle ahead closer than this: critical
  // distance + trigger margin + a turn radius leaves room for the turn back (the thesis
  // backtracks blind: 0 = off).
  double backtrack_stop_m = 0.0;
  int max_extra_loops = 2;                                   // extra 360 deg loops for climb (11.1)
  double rejoin_cross_track_m = 5.0;                         // rejoin done within this |xte|
  double rejoin_heading_tolerance_rad = 0.3490658503988659;  // and this heading error (20 deg)
  double rejoin_max_dive_rad =
      math::deg_to_rad(60.0);        // hand back when BF dives less (60 deg: off)
  double rejoin_timeout_s = 120.0;   // rejoin gives up and hands back
  double retrigger_holdoff_s = 5.0;  // no re-trigger within this of a phase start
  double min_climb_room_m = 3.0;     // less room above the vehicle than this: edge follower instead
  double gradient_min_baseline_m = 2.0;  // FLS point pairs closer than this give no gradient
  // Case 1's bottom gradient: a total-least-squares line through the contiguous echoes up to
  // this far from the lower one (0 = the thesis's pair at the baseline). Range noise of
  // sigma over a pair at baseline b tilts the gradient by about sqrt(2) sigma / b.
  double gradient_fit_length_m = 0.0;
  // Cases 1 and 2 fire only when they hold in this many consecutive sonar frames (1 = at
  // once, the thesis); each extra frame costs 0.1 s of reaction at 10 Hz.
  int trigger_confirm_frames = 1;
  // A face steeper than the remaining pitch authority whose top is out of view is assumed to
  // go on this far above the highest echo (10.2.1: "bottom gradient constant").
  double gradient_extrapolation_m = 30.0;
  double face_gap_m = 5.0;  // adjacent FLS echoes farther apart belong to different objects

  // Transit dive limiter: a bottom follower asking to dive steeper than this (e.g. with no
  // altimeter return it regulates towards the altitude at full pitch) is passed as a
  // VERTICAL_PITCH reference clamped here; released 2 deg above. >= pitch limit: off.
  double transit_max_dive_rad = 0.3490658503988659;  // 20 deg

  // ---- depth limit (10.3) ---------------------------------------------------
  double depth_limit_enter_band_m = 2.0;  // within this of min depth and climbing: depth limited
  double depth_limit_exit_band_m = 6.0;   // deeper than min depth + this: not depth limited
  double depth_limit_exit_pitch_rad =
      -0.03490658503988659;          // bottom follower asks to dive (-2 deg)
  double depth_limit_dwell_s = 3.0;  // exit condition must hold this long

  // ---- edge follower (10.3) -------------------------------------------------
  double edge_trigger_dwell_s = 1.0;         // obstacle ahead this long at the depth limit
  double edge_side_equal_tolerance_m = 0.5;  // side-scan ranges this close count as equal
  double edge_max_heading_offset_rad = math::deg_to_rad(90.0);  // |psi_des - psi| <= 90 deg
  // Towards the obstacle side no more than this (thesis: the same 90 deg). Between the FLS
  // ahead and the side-scan abeam the vehicle is blind; a hard turn towards the obstacle
  // heads into that sector faster than the FLS sweep reveals it.
  double edge_max_toward_offset_rad = math::deg_to_rad(90.0);
  double edge_min_duration_s = 20.0;
  double edge_max_turns = 100.0;  // orbit guard: net turns after which EF hands back (100: off)
  double edge_start_heading_rad =
      math::deg_to_rad(60.0);  // EF from a reflexive rejoin only within 60 deg of the leg
  double edge_leave_cross_track_m = 5.0;  // must have left the line by this before it can end
  double edge_end_cross_track_m = 2.0;    // back within this of the line (or across it): end
  double edge_derivative_filter_s = 2.0;  // time constant of the d(d)/dt filter
  // Approach guard: heading in towards the edge no steeper than a full-rate turn (radius
  // u / max_yaw_rate, after this lag) levels off from before critical + trigger margin.
  double edge_turn_lag_s = 2.0;
  bool edge_approach_guard = true;
  double edge_ahead_margin_m = 0.0;  // FLS bottom hit shallower than depth + altitude_ref - this
  bool ice_reset_after_edge_follow = true;  // thesis 10.4

  // Yaw model for the pole placement of the edge follower (same structure as the bottom
  // follower, eqs. 7.1.2-7.1.7 with yaw in place of pitch): closed heading loop of gnc's
  // autopilot. The node sets J and the damping from gnc's design model (not a cas.yaml key);
  // these defaults are that model's nominal values (1727 + 2163; 1320 x 2.0474), for the
  // unit tests.
  double yaw_inertia_kgm2 = 3890.0;        // I_z - N_rdot
  double yaw_damping_nms = 2702.6;         // -N_ur |u0| (linear yaw damping at u0)
  double heading_kp_nm_per_rad = 4000.0;   // autopilot proportional gain K_p
  double heading_kd_nms_per_rad = 2911.0;  // autopilot derivative gain K_d
  double edge_time_constant_ratio = 8.0;   // outer loop this much slower than the inner (7.1)

  // ---- ice detection (10.4) -------------------------------------------------
  double ice_max_overhang_rad = 1.2217304763960306;  // overhangs under 70 deg are ice
  double ice_max_roll_rad = math::deg_to_rad(1.0);   // scans rolled more are not used (1 deg)
  int ice_run_beams = 2;                      // consecutive echoes classified together (2: pairs)
  int ice_confirm_scans = 1;                  // consecutive scans that must agree (1 = the first)
  double ice_confirm_tolerance_m = 2.0;       // ... to within this
  double ice_provisional_max_roll_rad = 0.0;  // rolled scans may set a provisional depth (0 = off)

  // ---- sonar validation -----------------------------------------------------
  // Ping-to-ping echo confirmation (echo_filter.hpp); window 1 = off (the thesis).
  int echo_confirm_window = 1;                    // frames compared
  int echo_confirm_hits = 2;                      // frames of the window that must hold the echo
  double echo_confirm_tolerance_m = 1.0;          // match tolerance, constant part
  double echo_confirm_tolerance_fraction = 0.03;  // ... and the part proportional to range
  int echo_hold_frames = 1;                       // dropouts filled after a confirmed echo
  double sonar_max_age_s = 0.35;                  // older sonar data is stale
  double sonar_min_valid_fls_fraction = 0.5;      // fewer valid FLS beams: sonar unusable
  double sonar_loss_grace_s = 0.5;                // unusable this long: safe hold
  double sonar_recover_dwell_s = 1.0;             // usable again this long: leave safe hold
  bool safe_hold_climb_without_ice = true;        // open water: climb to min depth when blind
  // ---- input watchdogs and fail-safe reactions (health.hpp, docs/faults.md) --
  double state_max_age_s = 0.5;       // older STATE_EST: navigation lost
  double guidance_max_age_s = 0.5;    // older GUIDANCE: guidance lost
  double nav_frozen_s = 2.0;          // same position this long while moving: navigation frozen
  double altimeter_loss_s = 2.0;      // both altimeters invalid this long: hold depth
  double safe_speed_mps = 1.0;        // surge speed in every fail-safe reaction
  double nav_lost_abort_s = 20.0;     // navigation lost this long: the CAS ends the mission
  double max_valid_range_m = 1000.0;  // ranges above this are rejected as garbage
  // Sonar mount points in the body frame [m] (must match config/sensors/sonar.yaml).
  std::array<double, 3> fls_mount_body_m{2.2, 0.0, 0.1};
  // FLS beam width across the fan (sensors/sonar.yaml fls.beam_across_deg, table 4.1: 15 deg).
  double fls_beam_across_rad = math::deg_to_rad(15.0);

  // ---- waypoint inside an obstacle (ch. 13) ---------------------------------
  double unreachable_winding_turns = 1.0;  // edge following round the waypoint this many turns

  // ---- progress monitor (issue 14, progress.hpp; not in the thesis) --------------------
  // The thesis has no monitor (false, the unit tests' default); cas.yaml switches it on.
  bool progress_monitor = false;
  // A new least distance to the active waypoint this much below the one counted last is
  // progress: about two turning radii (u / max_yaw_rate = 21.6 m at 2.05 m/s), the span of
  // distances an orbit in place sweeps, so circling never counts and drifting in a current
  // (<= 0.35 m/s) takes 2 min per count.
  double progress_gain_m = 40.0;
  // No progress this long: escalate. Longer than the detours the CAS is built to fly away
  // from the waypoint and back: out of a 150-250 m deep bay and round its walls, along a
  // 280 m ridge to its end and round, reflexive climbs up a wall before going round it. The
  // longest legitimate stretches seen: 1,003 s (waypoint_in_obstacle, thesis 11.4 + ch. 13
  // under realistic noise: five climbs, then round the block), 656 s (dead_end, tuning
  // seeds); orbits are the winding's.
  double progress_window_s = 1200.0;
  // Net heading turns in one edge follow without progress: an orbit. Above ch. 13's 1 turn of
  // the bearing (a waypoint inside the obstacle is declared by that check first); going round
  // a convex obstacle to its far side turns about half a turn, with progress all along.
  double progress_max_winding_turns = 1.25;
  // One avoidance mode (edge_follow, reflexive, depth_limit) held this long: escalate, even
  // with progress (an edge of more than ~3 km at 2.05 m/s; longer than the window).
  double progress_max_mode_time_s = 1500.0;
  // This much closer to the waypoint than at the last escalation: back to stage 0 (two sonar
  // ranges, 2 x 50 m).
  double progress_recover_m = 100.0;
  // Stage 3 holds level at depth, slow, this long, then aborts the mission (as
  // nav_lost_abort_s: 20 m at safe_speed_mps, inside the 50 m the FLS saw ahead).
  double progress_hold_abort_s = 20.0;

  // Pitch radius of eq. 10.2.1: the turn radius at full pitch rate, u/q_max, plus the
  // distance run while the pitch rate builds up from the worst case, u * lag (10.2.1).
  double pitch_radius_m(double speed_mps) const;
  // Throws ParamError naming the first bad key and its allowed range.
  void validate() const;
};

}  // namespace auvsil::cas
