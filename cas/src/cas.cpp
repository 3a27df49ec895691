#include "auvsil/cas/cas.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "auvsil/math/rotation.hpp"
#include "text.hpp"

namespace auvsil::cas {

namespace {
using detail::fmt;

bool fin(double v) {
  return std::isfinite(v);
}
bool nav_bad(unsigned faults) {
  return (faults & (kStateLost | kNavFrozen)) != 0;
}
bool guidance_bad(unsigned faults) {
  return (faults & kGuidanceLost) != 0;
}
// cond held since the returned time (kept from since_s while it holds), -1 while not.
double held_since(bool cond, double since_s, double t_s) {
  return cond ? (since_s < 0 ? t_s : since_s) : -1.0;
}
// Heading roughly along the leg (within edge_start_heading; any heading on a leg under 1 m):
// edge following started across or against the leg would follow the edge the wrong way round.
bool heading_along_leg(const VehicleState& s, const GuidanceInput& g, double tolerance_rad) {
  const double leg_dn = g.leg_end_north_m - g.leg_start_north_m;
  const double leg_de = g.leg_end_east_m - g.leg_start_east_m;
  return std::hypot(leg_dn, leg_de) < 1.0 ||
         std::abs(math::wrap_pi(s.yaw_rad - std::atan2(leg_de, leg_dn))) < tolerance_rad;
}
}  // namespace

bool is_finite(const VehicleState& s) {
  return fin(s.north_m) && fin(s.east_m) && fin(s.depth_m) && fin(s.roll_rad) && fin(s.pitch_rad) &&
         fin(s.yaw_rad) && fin(s.u_mps) && fin(s.q_radps) && fin(s.r_radps);
}

bool is_finite(const GuidanceInput& g) {
  return fin(g.leg_start_north_m) && fin(g.leg_start_east_m) && fin(g.leg_end_north_m) &&
         fin(g.leg_end_east_m) && fin(g.along_track_m) && fin(g.cross_track_m) &&
         fin(g.distance_to_waypoint_m) && fin(g.yaw_ref_rad) && fin(g.pitch_ref_rad) &&
         fin(g.altitude_ref_m) && fin(g.altitude_m) && fin(g.speed_ref_mps);
}

CollisionAvoidance::CollisionAvoidance(CasParams params)
    : p_(std::move(params)),
      echo_filter_({p_.echo_confirm_window, p_.echo_confirm_hits, p_.echo_confirm_tolerance_m,
                    p_.echo_confirm_tolerance_fraction, p_.echo_hold_frames}),
      ice_(p_.ice_max_overhang_rad, p_.ice_max_roll_rad,
           {p_.ice_run_beams, p_.ice_confirm_scans, p_.ice_confirm_tolerance_m,
            p_.ice_provisional_max_roll_rad}) {
  p_.validate();
  (void)edge_gains(p_, p_.nominal_speed_mps);  // throws when the yaw model cannot be placed
  mode_ = p_.enabled ? Mode::kTransit : Mode::kDisabled;
}

void CollisionAvoidance::enter(Mode m, double t_s, std::string reason) {
  mode_ = m;
  mode_start_s_ = t_s;
  reason_ = std::move(reason);
  obstacle_since_s_ = -1.0;
  depth_exit_since_s_ = -1.0;
}

SonarMeasurements CollisionAvoidance::averaged_sides(const SonarMeasurements& m) const {
  SonarMeasurements out = m;
  if (out.sss_port.valid && sss_mean_m_[0] >= 0.0) out.sss_port.range_m = sss_mean_m_[0];
  if (out.sss_starboard.valid && sss_mean_m_[1] >= 0.0) out.sss_starboard.range_m = sss_mean_m_[1];
  return out;
}

double CollisionAvoidance::speed(const VehicleState& s) const {
  return s.u_mps >= p_.min_speed_mps ? s.u_mps : p_.nominal_speed_mps;
}

void CollisionAvoidance::start_reflexive(const VehicleState& s, const GuidanceInput& g,
                                         const SonarMeasurements& m, Trigger trig, double t_s,
                                         const std::string& why) {
  const Side side = choose_side(averaged_sides(m), p_.edge_side_equal_tolerance_m);
  if (edge_.active()) edge_.stop();
  reflexive_.start(s, yaw_unwrapped_, g, side, trig, last_min_depth_, t_s, p_);
  ++reflexive_count_;
  last_trigger_ = trig;
  enter(Mode::kReflexive, t_s, why);
}

void CollisionAvoidance::start_edge(const VehicleState& s, const GuidanceInput& g,
                                    const SonarMeasurements& m, double t_s,
                                    const std::string& why) {
  const Side side = choose_side(averaged_sides(m), p_.edge_side_equal_tolerance_m);
  reflexive_.cancel();
  edge_.start(side, g, t_s, p_, speed(s));
  unreachable_.start(g);
  ++edge_count_;
  enter(Mode::kEdgeFollow, t_s, why);
}

CasOutput CollisionAvoidance::step(int64_t now_us, const VehicleState& state_in,
                                   const GuidanceInput& guidance_in,
                                   const std::optional<SonarFrame>& frame,
                                   const VehicleState* sonar_pose) {
  const double t = 1e-6 * static_cast<double>(now_us);
  CasOutput out;
  out.status.critical_distance_m = p_.critical_distance_m;
  out.status.skipped_waypoint = skipped_waypoint_;
  out.status.reflexive_count = reflexive_count_;
  out.status.edge_follow_count = edge_count_;

  accept_inputs(t, state_in, guidance_in);
  if (!last_state_ || !last_guidance_) return no_valid_input(out);
  const VehicleState& s = *last_state_;
  const GuidanceInput& g = *last_guidance_;
  yaw_unwrapped_ = have_yaw_ ? math::unwrap_near(s.yaw_rad, yaw_unwrapped_) : s.yaw_rad;
  have_yaw_ = true;
  out.ref.speed_ref_mps = g.speed_ref_mps;
  out.ref.roll_ref_rad = 0.0;
  if (!p_.enabled) return pass_through(out, g);

  // Sonar, ice and depth limit (10.3, 10.4); watchdogs and safe_hold (docs/faults.md); the
  // transitions of table 10.5 (mode_logic.hpp); the mode's references to the autopilot.
  const Sensed z = sense(now_us, t, s, frame, sonar_pose);
  out.ref.min_depth_m = z.min_depth;
  const unsigned faults = react_to_input_faults(t, state_in, guidance_in, s, g, frame, z, out.ref);
  transition(t, s, g, frame, z);
  monitor_progress(t, s, g, z, out.ref);
  output(t, s, g, z, out.ref);
  if (skipped_waypoint_ >= 0 && skipped_waypoint_ == g.waypoint_index)
    out.ref.skip_waypoint_index = skipped_waypoint_;
  fill_status(out, z, faults);
  return out;
}

// ---- inputs ---------------------------------------------------------------------------------

void CollisionAvoidance::accept_inputs(double t, const VehicleState& state_in,
                                       const GuidanceInput& guidance_in) {
  if (is_finite(state_in)) last_state_ = state_in;
  if (is_finite(guidance_in)) last_guidance_ = guidance_in;
  if (first_step_) {
    last_usable_s_ = t;  // the loss grace runs from the start
    first_step_ = false;
  }
}

CasOutput CollisionAvoidance::no_valid_input(CasOutput out) const {
  // Nothing valid to work with: level pitch, no turn, pitch/yaw priority.
  AutopilotRef& ref = out.ref;
  ref.vertical = Vertical::kPitch;
  ref.pitch_ref_rad = 0.0;
  ref.yaw_ref_rad =
      last_guidance_ ? last_guidance_->yaw_ref_rad : (last_state_ ? last_state_->yaw_rad : 0.0);
  ref.speed_ref_mps = last_guidance_ ? last_guidance_->speed_ref_mps : p_.nominal_speed_mps;
  ref.min_depth_m = p_.enabled ? p_.min_surface_distance_m : 0.0;
  ref.priority = Priority::kPitchYaw;
  out.status.mode = p_.enabled ? Mode::kSafeHold : Mode::kDisabled;
  out.status.reason = "no valid state estimate or guidance yet";
  return out;
}

CasOutput CollisionAvoidance::pass_through(CasOutput out, const GuidanceInput& g) {
  mode_ = Mode::kDisabled;
  out.ref.yaw_ref_rad = g.yaw_ref_rad;
  out.ref.pitch_ref_rad = g.pitch_ref_rad;
  out.ref.vertical = Vertical::kAltitude;
  out.ref.min_depth_m = 0.0;
  out.ref.priority = Priority::kRoll;
  out.status.mode = Mode::kDisabled;
  out.status.reason = "cas.enabled is false: guidance passed through";
  return out;
}

// ---- sonar, ice, depth limit ------------------------------------------------------------------

CollisionAvoidance::Sensed CollisionAvoidance::sense(int64_t now_us, double t,
                                                     const VehicleState& s,
                                                     const std::optional<SonarFrame>& frame,
                                                     const VehicleState* sonar_pose) {
  const VehicleState& geo = sonar_pose && is_finite(*sonar_pose) ? *sonar_pose : s;
  const std::optional<SonarFrame> confirmed =
      frame ? std::optional<SonarFrame>(echo_filter_.filter(*frame)) : std::nullopt;
  Sensed z;
  z.m = preprocess_sonar(confirmed, geo, now_us, p_);
  update_side_scan_means(z.m, frame);
  note_usable(z.m, t);
  z.ice = ice_beams(z.m, p_.ice_max_overhang_rad, p_.ice_run_beams);
  z.min_depth =
      min_depth_m(ice_.detected(), std::max(0.0, ice_.ice_depth_m()), p_.min_surface_distance_m);
  // The reflexive climb (and the room for it) also stays below ice held before the last
  // reset (10.4 resets the ice depth after edge following; climbing 30 m blind into the ice
  // that was just there is not safe).
  z.climb_limit = std::max(
      z.min_depth, ice_.ever_detected()
                       ? std::max(0.0, ice_.last_reset_depth_m()) + p_.min_surface_distance_m
                       : 0.0);
  last_min_depth_ = z.climb_limit;
  z.sonar_lost = t - last_usable_s_ > p_.sonar_loss_grace_s;
  return z;
}

void CollisionAvoidance::update_side_scan_means(const SonarMeasurements& m,
                                                const std::optional<SonarFrame>& frame) {
  if (!m.fresh || frame->utime_us == sss_frame_us_) return;  // once per frame
  sss_frame_us_ = frame->utime_us;
  const double a = std::min(1.0, 0.1 / std::max(p_.side_scan_average_s, 1e-9));
  for (auto [r, mean] :
       {std::pair{&m.sss_port, &sss_mean_m_[0]}, std::pair{&m.sss_starboard, &sss_mean_m_[1]}}) {
    if (r->valid) *mean = *mean < 0.0 ? r->range_m : *mean + a * (r->range_m - *mean);
  }
}

void CollisionAvoidance::note_usable(const SonarMeasurements& m, double t) {
  if (m.usable) {
    ice_.update(m);
    last_usable_s_ = t;
    if (usable_since_s_ < 0.0) usable_since_s_ = t;
  } else {
    usable_since_s_ = -1.0;
  }
}

// ---- input watchdogs and fail-safe reactions (health.hpp, docs/faults.md) ---------------------

unsigned CollisionAvoidance::react_to_input_faults(double t, const VehicleState& state_in,
                                                   const GuidanceInput& guidance_in,
                                                   const VehicleState& s, const GuidanceInput& g,
                                                   const std::optional<SonarFrame>& frame,
                                                   const Sensed& z, AutopilotRef& ref) {
  health_.update(t, state_in, guidance_in, z.m, p_);
  const unsigned hf = health_.faults() | (z.sonar_lost ? kSonarLost : 0u);
  // The most serious reaction wanted now; a more serious one overrides the one in force.
  const Reaction want = wanted_reaction(hf, z.sonar_lost);
  if (want != Reaction::kNone &&
      (mode_ != Mode::kSafeHold || static_cast<int>(want) < static_cast<int>(reaction_))) {
    start_safe_hold(want, hf, t, s, frame, z);
  }
  if (mode_ == Mode::kSafeHold) recover_or_hold(t, hf, g, z, ref);
  track_altimeter_loss(hf, s);
  return hf;
}

CollisionAvoidance::Reaction CollisionAvoidance::wanted_reaction(unsigned hf,
                                                                 bool sonar_lost) const {
  // A reflexive manoeuvre in phases 1-2 needs no sonar: it runs on.
  const bool blind_ok =
      mode_ == Mode::kReflexive && (reflexive_.phase() == ReflexivePhase::kTurnAway ||
                                    reflexive_.phase() == ReflexivePhase::kBacktrack);
  return nav_bad(hf)               ? Reaction::kNavLost
         : guidance_bad(hf)        ? Reaction::kGuidanceLost
         : sonar_lost && !blind_ok ? Reaction::kSonarLost
                                   : Reaction::kNone;
}

void CollisionAvoidance::start_safe_hold(Reaction want, unsigned hf, double t,
                                         const VehicleState& s,
                                         const std::optional<SonarFrame>& frame, const Sensed& z) {
  const bool in_hold = mode_ == Mode::kSafeHold;
  hold_yaw_ = last_yaw_out_;
  // Open water: climb to the depth limit, away from the bottom; under ice: hold the depth.
  const bool climb =
      want == Reaction::kSonarLost && p_.safe_hold_climb_without_ice && !ice_.ever_detected();
  hold_depth_ = climb ? z.min_depth : std::max(s.depth_m, z.min_depth);
  edge_.stop();
  reflexive_.cancel();
  std::string why = safe_hold_reason(want, hf, climb, frame, z.m);
  if (!in_hold || reaction_ != want) hold_since_s_ = t;
  reaction_ = want;
  enter(Mode::kSafeHold, t, std::move(why));
}

std::string CollisionAvoidance::safe_hold_reason(Reaction want, unsigned hf, bool climb,
                                                 const std::optional<SonarFrame>& frame,
                                                 const SonarMeasurements& m) const {
  if (want == Reaction::kNavLost) {
    return std::string(hf & kNavFrozen ? "navigation frozen" : "navigation lost") +
           ": holding level pitch and heading at " + fmt(p_.safe_speed_mps) +
           " m/s; the mission ends after " + fmt(p_.nav_lost_abort_s) + " s";
  }
  if (want == Reaction::kGuidanceLost) {
    return "guidance lost: holding heading and depth at " + fmt(p_.safe_speed_mps) + " m/s";
  }
  std::string why =
      !frame ? "no sonar data"
             : (!m.fresh ? "sonar data stale (" + fmt(m.age_s) + " s)" : "sonar data invalid");
  why += climb ? ": holding heading, climbing to the depth limit (open water)"
               : ": holding heading and depth (under ice: no climb)";
  return why;
}

void CollisionAvoidance::recover_or_hold(double t, unsigned hf, const GuidanceInput& g,
                                         const Sensed& z, AutopilotRef& ref) {
  // Back to transit once every input is good and the sonar has been usable for the dwell;
  // after a navigation or guidance loss the watchdogs must also have been clear as long.
  // The progress monitor's hold is never left (it ends the mission); an input fault that
  // overrode it goes back to it.
  const bool sonar_only = reaction_ == Reaction::kSonarLost;
  const bool inputs_good = !nav_bad(hf) && !guidance_bad(hf) && !z.sonar_lost &&
                           usable_since_s_ >= 0.0 &&
                           t - usable_since_s_ >= p_.sonar_recover_dwell_s;
  if (reaction_ != Reaction::kNoProgress && inputs_good &&
      (sonar_only || health_.clear_for_s(t) >= p_.sonar_recover_dwell_s)) {
    if (progress_.stage() == ProgressStage::kSafeHold) {
      reaction_ = Reaction::kNoProgress;
      hold_since_s_ = t;
      enter(Mode::kSafeHold, t, progress_.reason());
    } else {
      enter(Mode::kTransit, t, sonar_only ? "sonar recovered" : "inputs recovered");
      reaction_ = Reaction::kNone;
      return;
    }
  }
  hold_output(t, g, z, ref);
}

void CollisionAvoidance::hold_output(double t, const GuidanceInput& g, const Sensed& z,
                                     AutopilotRef& ref) {
  ref.speed_ref_mps = std::min(g.speed_ref_mps, p_.safe_speed_mps);
  ref.priority = Priority::kPitchYaw;
  if (reaction_ == Reaction::kNavLost) {
    // The position and depth cannot be trusted: level pitch (never a climb to the surface
    // under ice), the last heading, slow; end the mission if it does not recover.
    ref.vertical = Vertical::kPitch;
    ref.pitch_ref_rad = 0.0;
    ref.abort_mission = t - hold_since_s_ >= p_.nav_lost_abort_s;
  } else {
    hold_depth_ = std::max(hold_depth_, z.min_depth);
    ref.vertical = Vertical::kDepth;
    ref.depth_ref_m = hold_depth_;
    ref.pitch_ref_rad = 0.0;
    if (reaction_ == Reaction::kNoProgress)
      ref.abort_mission = t - hold_since_s_ >= p_.progress_hold_abort_s;
  }
  set_yaw(ref, hold_yaw_, false);
}

void CollisionAvoidance::track_altimeter_loss(unsigned hf, const VehicleState& s) {
  // Both altimeters lost (the FLS still usable): the bottom follower has no altitude, so
  // the depth at the loss is held; the FLS triggers stay active (output_transit).
  if (hf & kAltimetersLost) {
    if (hold_depth_alt_m_ < 0.0) hold_depth_alt_m_ = s.depth_m;
  } else {
    hold_depth_alt_m_ = -1.0;
  }
}

// ---- mode logic (table 10.5, mode_logic.hpp) ---------------------------------------------------

void CollisionAvoidance::transition(double t, const VehicleState& s, const GuidanceInput& g,
                                    const std::optional<SonarFrame>& frame, const Sensed& z) {
  const TriggerResult trig = confirmed_trigger(s, frame, z);
  const ModeConditions c = mode_conditions(t, s, g, trig.trigger, z);
  const ModeDecision d = decide_transition(mode_, c);
  if (d.action == ModeAction::kNone) return;
  std::string why = transition_reason_text(d.reason, trig.trigger, trig.distance_m, z.min_depth);
  switch (d.action) {
    case ModeAction::kStartReflexive:
      start_reflexive(s, g, z.m, trig.trigger, t, why);
      break;
    case ModeAction::kStartEdge:
      start_edge(s, g, z.m, t, why);
      break;
    case ModeAction::kEnterTransit:
      enter(Mode::kTransit, t, std::move(why));
      break;
    case ModeAction::kEnterDepthLimit:
      enter(Mode::kDepthLimit, t, std::move(why));
      break;
    case ModeAction::kNone:
      break;
  }
}

TriggerResult CollisionAvoidance::confirmed_trigger(const VehicleState& s,
                                                    const std::optional<SonarFrame>& frame,
                                                    const Sensed& z) {
  TriggerResult trig;
  if (z.m.fresh && mode_ != Mode::kSafeHold) trig = evaluate_triggers(z.m, s, z.ice, p_);
  const bool predictive =
      trig.trigger == Trigger::kPitchRate || trig.trigger == Trigger::kPitchLimit;
  if (!predictive) {
    trigger_streak_ = 0;
  } else if (frame->utime_us != trigger_frame_us_) {
    ++trigger_streak_;
  }
  trigger_frame_us_ = predictive ? frame->utime_us : -1;
  if (predictive && trigger_streak_ < p_.trigger_confirm_frames) trig = TriggerResult{};
  return trig;
}

ModeConditions CollisionAvoidance::mode_conditions(double t, const VehicleState& s,
                                                   const GuidanceInput& g, Trigger trigger,
                                                   const Sensed& z) {
  ModeConditions c;
  c.trigger = trigger;
  c.room_to_climb = s.depth_m - z.climb_limit >= p_.min_climb_room_m;
  c.heading_along_leg = heading_along_leg(s, g, p_.edge_start_heading_rad);
  c.at_limit_climbing =
      s.depth_m <= z.min_depth + p_.depth_limit_enter_band_m && g.pitch_ref_rad > 0.0;
  c.reflexive_rejoin = reflexive_.phase() == ReflexivePhase::kRejoin;
  c.may_retrigger = reflexive_.may_retrigger(t, p_);
  update_dwell_timers(t, s, g, z, c);
  c.obstacle_dwell_elapsed =
      obstacle_since_s_ >= 0 && t - obstacle_since_s_ >= p_.edge_trigger_dwell_s;
  c.depth_exit_dwell_elapsed =
      depth_exit_since_s_ >= 0 && t - depth_exit_since_s_ >= p_.depth_limit_dwell_s;
  return c;
}

void CollisionAvoidance::update_dwell_timers(double t, const VehicleState& s,
                                             const GuidanceInput& g, const Sensed& z,
                                             const ModeConditions& c) {
  // Obstacle ahead: a lower-FLS bottom echo shallower than depth + leg altitude, not ice.
  const bool obstacle_ahead =
      nearest_obstacle_ahead_m(z.m, s, z.ice, g.altitude_ref_m, p_.edge_ahead_margin_m, false,
                               ice_.detected() ? ice_.ice_depth_m() + 0.5 : -1e300) > 0.0;
  if (mode_ == Mode::kDepthLimit) {
    obstacle_since_s_ = held_since(obstacle_ahead, obstacle_since_s_, t);
    const bool exit_now = g.pitch_ref_rad < p_.depth_limit_exit_pitch_rad ||
                          s.depth_m > z.min_depth + p_.depth_limit_exit_band_m;
    depth_exit_since_s_ = held_since(exit_now, depth_exit_since_s_, t);
  } else if (mode_ == Mode::kReflexive) {
    // Only heading back along the leg (rejoin) without room, once it may re-trigger.
    obstacle_since_s_ = held_since(obstacle_ahead && !c.room_to_climb && c.reflexive_rejoin &&
                                       c.heading_along_leg && c.may_retrigger,
                                   obstacle_since_s_, t);
  }
}

// ---- progress monitor (progress.hpp) -----------------------------------------------------------

void CollisionAvoidance::monitor_progress(double t, const VehicleState& s, const GuidanceInput& g,
                                          const Sensed& z, AutopilotRef& ref) {
  ProgressInput in;
  in.t_s = t;
  in.north_m = s.north_m;
  in.east_m = s.east_m;
  in.yaw_unwrapped_rad = yaw_unwrapped_;
  in.waypoint_index = g.waypoint_index;
  in.waypoint_north_m = g.leg_end_north_m;
  in.waypoint_east_m = g.leg_end_east_m;
  in.mission_complete = g.mission_complete;
  in.mode = mode_;
  switch (progress_.update(in, p_)) {
    case ProgressStage::kNone:
      break;
    case ProgressStage::kOtherSide:
      // Round the obstacle the other way: the follower restarts with the side swapped.
      edge_.start(edge_.side() == Side::kPort ? Side::kStarboard : Side::kPort, g, t, p_, speed(s));
      unreachable_.start(g);
      reason_ = progress_.reason();
      break;
    case ProgressStage::kSkipWaypoint:
      // Ch. 13's path: gnc skips the waypoint while it is the active one (step()).
      skipped_waypoint_ = g.waypoint_index;
      reason_ = progress_.reason();
      break;
    case ProgressStage::kSafeHold:
      edge_.stop();
      reflexive_.cancel();
      reaction_ = Reaction::kNoProgress;
      hold_since_s_ = t;
      hold_yaw_ = last_yaw_out_;
      hold_depth_ = std::max(s.depth_m, z.min_depth);
      enter(Mode::kSafeHold, t, progress_.reason());
      hold_output(t, g, z, ref);
      break;
  }
}

// ---- outputs ----------------------------------------------------------------------------------

void CollisionAvoidance::output(double t, const VehicleState& s, const GuidanceInput& g,
                                const Sensed& z, AutopilotRef& ref) {
  switch (mode_) {
    case Mode::kTransit:
      output_transit(g, z, ref);
      break;
    case Mode::kDepthLimit:
      output_depth_limit(g, z, ref);
      break;
    case Mode::kReflexive:
      output_reflexive(t, s, g, z, ref);
      break;
    case Mode::kEdgeFollow:
      output_edge(t, s, g, z, ref);
      break;
    case Mode::kSafeHold:  // recover_or_hold
    case Mode::kDisabled:
      break;
  }
}

void CollisionAvoidance::output_transit(const GuidanceInput& g, const Sensed& z,
                                        AutopilotRef& ref) {
  const double lim = p_.transit_max_dive_rad;
  if (lim < p_.pitch_limit_rad) {
    if (g.pitch_ref_rad < -lim) dive_limited_ = true;
    if (g.pitch_ref_rad > -lim + 0.0349) dive_limited_ = false;  // 2 deg hysteresis
  } else {
    dive_limited_ = false;
  }
  // gnc's bottom follower, never above min_depth_m; a steep dive clamped as a pitch.
  ref.vertical = dive_limited_ ? Vertical::kPitch : Vertical::kAltitude;
  ref.pitch_ref_rad = dive_limited_ ? std::max(g.pitch_ref_rad, -lim) : g.pitch_ref_rad;
  ref.priority = Priority::kRoll;
  if (hold_depth_alt_m_ >= 0.0) {  // altimeters lost: hold depth instead
    ref.vertical = Vertical::kDepth;
    ref.depth_ref_m = std::max(hold_depth_alt_m_, z.min_depth);
  }
  set_yaw(ref, los_yaw(g), true);
}

void CollisionAvoidance::output_depth_limit(const GuidanceInput& g, const Sensed& z,
                                            AutopilotRef& ref) {
  ref.vertical = Vertical::kDepth;  // table 10.5 line 3: LOS heading, depth controller
  ref.depth_ref_m = z.min_depth;
  ref.priority = Priority::kRoll;
  set_yaw(ref, los_yaw(g), true);
}

void CollisionAvoidance::output_reflexive(double t, const VehicleState& s, const GuidanceInput& g,
                                          const Sensed& z, AutopilotRef& ref) {
  const double ice_top = ice_.detected() ? ice_.ice_depth_m() + 0.5 : -1e300;
  ReflexiveSensing seen;
  seen.terrain_ahead = nearest_obstacle_ahead_m(z.m, s, z.ice, 1e9, 0.0, false, ice_top) > 0.0;
  seen.obstacle_ahead_m =
      nearest_obstacle_ahead_m(z.m, s, z.ice, g.altitude_ref_m, 0.0, false, ice_top);
  seen.roomier = roomier_side(averaged_sides(z.m), p_.turn_back_side_margin_m);
  const ReflexiveCommand c = reflexive_.step(s, yaw_unwrapped_, g, z.climb_limit, t, p_, seen);
  ref.vertical = c.vertical;
  ref.pitch_ref_rad = c.pitch_ref_rad;
  ref.depth_ref_m = c.depth_ref_m;
  ref.priority = Priority::kPitchYaw;
  if (c.use_guidance_yaw) {
    set_yaw(ref, los_yaw(g), true);
  } else {
    set_yaw(ref, c.yaw_ref_rad, false);
  }
  if (reflexive_.done()) enter(Mode::kTransit, t, "reflexive manoeuvre complete");
}

void CollisionAvoidance::output_edge(double t, const VehicleState& s, const GuidanceInput& g,
                                     const Sensed& z, AutopilotRef& ref) {
  const double yaw = edge_.step(z.m, s, yaw_unwrapped_, g, z.ice, t, p_);
  ref.vertical = Vertical::kDepth;  // the depth controller keeps the pitch throughout (10.3)
  ref.depth_ref_m = z.min_depth;
  ref.priority = Priority::kRoll;
  set_yaw(ref, yaw, false);
  // A waypoint inside the obstacle (ch. 13): declared unreachable, gnc skips it.
  if (g.waypoint_index != unreachable_.waypoint_index()) unreachable_.start(g);  // new leg
  if (unreachable_.update(g, s, edge_.finished(), p_.unreachable_winding_turns) &&
      skipped_waypoint_ != g.waypoint_index) {
    skipped_waypoint_ = g.waypoint_index;
    reason_ = unreachable_.reason();
  }
  if (!edge_.finished()) return;
  edge_.stop();
  if (p_.ice_reset_after_edge_follow) ice_.reset();  // 10.4
  enter(Mode::kTransit, t,
        skipped_waypoint_ == g.waypoint_index && skipped_waypoint_ >= 0
            ? unreachable_.reason()
            : (edge_.orbiting() ? "edge follow ended: a full turn (orbiting), handed back"
                                : "edge follow complete: back on the waypoint line"));
}

double CollisionAvoidance::los_yaw(const GuidanceInput& g) {
  if (!los_active_) {  // keep the LOS yaw continuous with what was commanded before
    const double base = yaw_unwrapped_;
    los_offset_ = 2.0 * std::numbers::pi *
                  std::round((math::unwrap_near(g.yaw_ref_rad, base) - g.yaw_ref_rad) /
                             (2.0 * std::numbers::pi));
  }
  los_active_ = true;
  return g.yaw_ref_rad + los_offset_;
}

void CollisionAvoidance::set_yaw(AutopilotRef& ref, double yaw, bool los) {
  if (!los) los_active_ = false;
  last_yaw_out_ = yaw;
  ref.yaw_ref_rad = yaw;
}

// ---- status -----------------------------------------------------------------------------------

void CollisionAvoidance::fill_status(CasOutput& out, const Sensed& z, unsigned hf) const {
  CasStatus& st = out.status;
  st.mode = mode_;
  st.reason = reason_;
  st.reflexive_phase =
      static_cast<int8_t>(mode_ == Mode::kReflexive ? reflexive_.phase() : ReflexivePhase::kNone);
  st.trigger = mode_ == Mode::kReflexive ? reflexive_.trigger() : Trigger::kNone;
  st.side = mode_ == Mode::kReflexive ? reflexive_.side()
                                      : (mode_ == Mode::kEdgeFollow ? edge_.side() : Side::kNone);
  st.ice_detected = ice_.detected();
  st.ice_depth_m = ice_.detected() ? ice_.ice_depth_m() : 0.0;
  st.min_depth_m = z.min_depth;
  st.closest_range_m = z.m.closest_echo_m;
  st.reflexive_count = reflexive_count_;
  st.edge_follow_count = edge_count_;
  st.skipped_waypoint = skipped_waypoint_;
  st.sonar_valid = z.m.usable;
  st.input_faults = input_fault_names(hf);
  st.rejected_inputs = health_.rejected();
  st.progress_stage = static_cast<int8_t>(progress_.stage());
  st.progress_escalations = progress_.escalations();
  st.progress_reason = progress_.reason();
  st.progress_stall_s = progress_.stall_s();
  st.progress_winding_turns = progress_.winding_turns();
  if (mode_ == Mode::kSafeHold) {
    st.reaction = reaction_ == Reaction::kNavLost        ? "nav_lost_hold"
                  : reaction_ == Reaction::kGuidanceLost ? "guidance_lost_hold"
                  : reaction_ == Reaction::kNoProgress   ? "no_progress_hold"
                                                         : "sonar_lost_hold";
    if (out.ref.abort_mission) st.reaction = "mission_abort";
  } else if (hold_depth_alt_m_ >= 0.0 && mode_ == Mode::kTransit) {
    st.reaction = "altimeters_lost_depth_hold";
  }
}

}  // namespace auvsil::cas
