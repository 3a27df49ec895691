#include "auvsil/cas/cas.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "auvsil/math/rotation.hpp"

namespace auvsil::cas {

namespace {
bool fin(double v) {
  return std::isfinite(v);
}
std::string fmt(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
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
  CasStatus& st = out.status;
  AutopilotRef& ref = out.ref;
  st.critical_distance_m = p_.critical_distance_m;
  st.skipped_waypoint = skipped_waypoint_;
  st.reflexive_count = reflexive_count_;
  st.edge_follow_count = edge_count_;

  if (is_finite(state_in)) last_state_ = state_in;
  if (is_finite(guidance_in)) last_guidance_ = guidance_in;
  if (first_step_) {
    last_usable_s_ = t;  // the loss grace runs from the start
    first_step_ = false;
  }
  if (!last_state_ || !last_guidance_) {
    // Nothing valid to work with: level pitch, no turn, pitch/yaw priority.
    ref.vertical = Vertical::kPitch;
    ref.pitch_ref_rad = 0.0;
    ref.yaw_ref_rad =
        last_guidance_ ? last_guidance_->yaw_ref_rad : (last_state_ ? last_state_->yaw_rad : 0.0);
    ref.speed_ref_mps = last_guidance_ ? last_guidance_->speed_ref_mps : p_.nominal_speed_mps;
    ref.min_depth_m = p_.enabled ? p_.min_surface_distance_m : 0.0;
    ref.priority = Priority::kPitchYaw;
    st.mode = p_.enabled ? Mode::kSafeHold : Mode::kDisabled;
    st.reason = "no valid state estimate or guidance yet";
    return out;
  }
  const VehicleState& s = *last_state_;
  const GuidanceInput& g = *last_guidance_;
  yaw_unwrapped_ = have_yaw_ ? math::unwrap_near(s.yaw_rad, yaw_unwrapped_) : s.yaw_rad;
  have_yaw_ = true;
  ref.speed_ref_mps = g.speed_ref_mps;
  ref.roll_ref_rad = 0.0;

  auto los_yaw = [&]() {
    if (!los_active_) {  // keep the LOS yaw continuous with what was commanded before
      const double base = yaw_unwrapped_;
      los_offset_ = 2.0 * std::numbers::pi *
                    std::round((math::unwrap_near(g.yaw_ref_rad, base) - g.yaw_ref_rad) /
                               (2.0 * std::numbers::pi));
    }
    los_active_ = true;
    return g.yaw_ref_rad + los_offset_;
  };
  auto finish = [&](double yaw_out, bool los) {
    if (!los) los_active_ = false;
    last_yaw_out_ = yaw_out;
    ref.yaw_ref_rad = yaw_out;
  };

  if (!p_.enabled) {
    mode_ = Mode::kDisabled;
    ref.yaw_ref_rad = g.yaw_ref_rad;
    ref.pitch_ref_rad = g.pitch_ref_rad;
    ref.vertical = Vertical::kAltitude;
    ref.min_depth_m = 0.0;
    ref.priority = Priority::kRoll;
    st.mode = Mode::kDisabled;
    st.reason = "cas.enabled is false: guidance passed through";
    return out;
  }

  // ---- sonar, ice, depth limit --------------------------------------------------------
  const VehicleState& geo = sonar_pose && is_finite(*sonar_pose) ? *sonar_pose : s;
  const std::optional<SonarFrame> confirmed =
      frame ? std::optional<SonarFrame>(echo_filter_.filter(*frame)) : std::nullopt;
  const SonarMeasurements m = preprocess_sonar(confirmed, geo, now_us, p_);
  if (m.fresh && frame->utime_us != sss_frame_us_) {  // side-scan averages, once per frame
    sss_frame_us_ = frame->utime_us;
    const double a = std::min(1.0, 0.1 / std::max(p_.side_scan_average_s, 1e-9));
    for (auto [r, mean] :
         {std::pair{&m.sss_port, &sss_mean_m_[0]}, std::pair{&m.sss_starboard, &sss_mean_m_[1]}}) {
      if (r->valid) *mean = *mean < 0.0 ? r->range_m : *mean + a * (r->range_m - *mean);
    }
  }
  if (m.usable) {
    ice_.update(m);
    last_usable_s_ = t;
    if (usable_since_s_ < 0.0) usable_since_s_ = t;
  } else {
    usable_since_s_ = -1.0;
  }
  const std::array<bool, kFlsBeams> ice = ice_beams(m, p_.ice_max_overhang_rad, p_.ice_run_beams);
  const double min_depth =
      min_depth_m(ice_.detected(), std::max(0.0, ice_.ice_depth_m()), p_.min_surface_distance_m);
  // The reflexive climb (and the room for it) also stays below ice held before the last
  // reset (10.4 resets the ice depth after edge following; climbing 30 m blind into the ice
  // that was just there is not safe).
  const double climb_limit =
      std::max(min_depth, ice_.ever_detected()
                              ? std::max(0.0, ice_.last_reset_depth_m()) + p_.min_surface_distance_m
                              : 0.0);
  last_min_depth_ = climb_limit;
  ref.min_depth_m = min_depth;
  const bool sonar_lost = t - last_usable_s_ > p_.sonar_loss_grace_s;

  // ---- input watchdogs and fail-safe reactions (health.hpp, docs/faults.md) ----------------
  health_.update(t, state_in, guidance_in, m, p_);
  const unsigned hf = health_.faults() | (sonar_lost ? kSonarLost : 0u);
  const bool nav_bad = (hf & (kStateLost | kNavFrozen)) != 0;
  const bool guidance_bad = (hf & kGuidanceLost) != 0;
  const bool blind_ok =
      mode_ == Mode::kReflexive && (reflexive_.phase() == ReflexivePhase::kTurnAway ||
                                    reflexive_.phase() == ReflexivePhase::kBacktrack);
  // The most serious reaction wanted now; a more serious one overrides the one in force.
  const Reaction want = nav_bad                   ? Reaction::kNavLost
                        : guidance_bad            ? Reaction::kGuidanceLost
                        : sonar_lost && !blind_ok ? Reaction::kSonarLost
                                                  : Reaction::kNone;
  const bool in_hold = mode_ == Mode::kSafeHold;
  if (want != Reaction::kNone &&
      (!in_hold || static_cast<int>(want) < static_cast<int>(reaction_))) {
    hold_yaw_ = last_yaw_out_;
    const bool climb =
        want == Reaction::kSonarLost && p_.safe_hold_climb_without_ice && !ice_.ever_detected();
    hold_depth_ = climb ? min_depth : std::max(s.depth_m, min_depth);
    edge_.stop();
    reflexive_.cancel();
    std::string why;
    if (want == Reaction::kNavLost) {
      why = std::string(hf & kNavFrozen ? "navigation frozen" : "navigation lost") +
            ": holding level pitch and heading at " + fmt(p_.safe_speed_mps) +
            " m/s; the mission ends after " + fmt(p_.nav_lost_abort_s) + " s";
    } else if (want == Reaction::kGuidanceLost) {
      why = "guidance lost: holding heading and depth at " + fmt(p_.safe_speed_mps) + " m/s";
    } else {
      why = !frame
                ? "no sonar data"
                : (!m.fresh ? "sonar data stale (" + fmt(m.age_s) + " s)" : "sonar data invalid");
      why += climb ? ": holding heading, climbing to the depth limit (open water)"
                   : ": holding heading and depth (under ice: no climb)";
    }
    if (!in_hold || reaction_ != want) hold_since_s_ = t;
    reaction_ = want;
    enter(Mode::kSafeHold, t, why);
  }
  if (mode_ == Mode::kSafeHold) {
    // Back to transit once every input is good and the sonar has been usable for the dwell;
    // after a navigation or guidance loss the watchdogs must also have been clear as long.
    const bool sonar_only = reaction_ == Reaction::kSonarLost;
    const bool inputs_good = !nav_bad && !guidance_bad && !sonar_lost && usable_since_s_ >= 0.0 &&
                             t - usable_since_s_ >= p_.sonar_recover_dwell_s;
    if (inputs_good && (sonar_only || health_.clear_for_s(t) >= p_.sonar_recover_dwell_s)) {
      enter(Mode::kTransit, t, sonar_only ? "sonar recovered" : "inputs recovered");
      reaction_ = Reaction::kNone;
    } else {
      ref.speed_ref_mps = std::min(g.speed_ref_mps, p_.safe_speed_mps);
      ref.priority = Priority::kPitchYaw;
      if (reaction_ == Reaction::kNavLost) {
        // The position and depth cannot be trusted: level pitch (never a climb to the
        // surface under ice), the last heading, slow; end the mission if it does not recover.
        ref.vertical = Vertical::kPitch;
        ref.pitch_ref_rad = 0.0;
        ref.abort_mission = t - hold_since_s_ >= p_.nav_lost_abort_s;
      } else {
        hold_depth_ = std::max(hold_depth_, min_depth);
        ref.vertical = Vertical::kDepth;
        ref.depth_ref_m = hold_depth_;
        ref.pitch_ref_rad = 0.0;
      }
      finish(hold_yaw_, false);
    }
  }
  // Both altimeters lost (the FLS still usable): the bottom follower has no altitude, so
  // the depth at the loss is held; the FLS triggers stay active (applied in transit below).
  if (hf & kAltimetersLost) {
    if (hold_depth_alt_m_ < 0.0) hold_depth_alt_m_ = s.depth_m;
  } else {
    hold_depth_alt_m_ = -1.0;
  }

  // ---- mode logic (table 10.5) --------------------------------------------------------
  TriggerResult trig;
  if (m.fresh && mode_ != Mode::kSafeHold) trig = evaluate_triggers(m, s, ice, p_);
  // Cases 1-2 fire once they have held over trigger_confirm_frames consecutive frames.
  const bool predictive =
      trig.trigger == Trigger::kPitchRate || trig.trigger == Trigger::kPitchLimit;
  if (!predictive) {
    trigger_streak_ = 0;
  } else if (frame->utime_us != trigger_frame_us_) {
    ++trigger_streak_;
  }
  trigger_frame_us_ = predictive ? frame->utime_us : -1;
  if (predictive && trigger_streak_ < p_.trigger_confirm_frames) trig = TriggerResult{};
  const bool room = s.depth_m - climb_limit >= p_.min_climb_room_m;
  const bool obstacle_ahead =
      nearest_obstacle_ahead_m(m, s, ice, g.altitude_ref_m, p_.edge_ahead_margin_m, false,
                               ice_.detected() ? ice_.ice_depth_m() + 0.5 : -1e300) > 0.0;
  const bool at_limit_climbing =
      s.depth_m <= min_depth + p_.depth_limit_enter_band_m && g.pitch_ref_rad > 0.0;
  // Edge following starts only heading roughly along the leg (within edge_start_heading):
  // started across or against it, it would follow the edge the wrong way round. A breach
  // starts it regardless.
  const double leg_dn = g.leg_end_north_m - g.leg_start_north_m;
  const double leg_de = g.leg_end_east_m - g.leg_start_east_m;
  const bool heading_along_leg =
      std::hypot(leg_dn, leg_de) < 1.0 ||
      std::abs(math::wrap_pi(s.yaw_rad - std::atan2(leg_de, leg_dn))) < p_.edge_start_heading_rad;
  auto trig_reason = [&](const char* prefix) {
    return std::string(prefix) + trigger_name(trig.trigger) + ", " + fmt(trig.distance_m) + " m";
  };

  switch (mode_) {
    case Mode::kTransit:
    case Mode::kDepthLimit:
      if (trig.trigger != Trigger::kNone &&
          (room || heading_along_leg || trig.trigger == Trigger::kCriticalBreach)) {
        if (room) {
          start_reflexive(s, g, m, trig.trigger, t, trig_reason("reflexive: "));
        } else {
          start_edge(s, g, m, t, trig_reason("edge follow (no room to climb): "));
        }
      } else if (mode_ == Mode::kTransit) {
        if (at_limit_climbing)
          enter(Mode::kDepthLimit, t, "at the depth limit " + fmt(min_depth) + " m");
      } else {
        obstacle_since_s_ = obstacle_ahead ? (obstacle_since_s_ < 0 ? t : obstacle_since_s_) : -1.0;
        const bool exit_now = g.pitch_ref_rad < p_.depth_limit_exit_pitch_rad ||
                              s.depth_m > min_depth + p_.depth_limit_exit_band_m;
        depth_exit_since_s_ = exit_now ? (depth_exit_since_s_ < 0 ? t : depth_exit_since_s_) : -1.0;
        if (obstacle_since_s_ >= 0 && t - obstacle_since_s_ >= p_.edge_trigger_dwell_s &&
            heading_along_leg) {
          start_edge(s, g, m, t,
                     "edge follow: obstacle ahead at the depth limit " + fmt(min_depth) + " m");
        } else if (depth_exit_since_s_ >= 0 && t - depth_exit_since_s_ >= p_.depth_limit_dwell_s) {
          enter(Mode::kTransit, t, "left the depth limit");
        }
      }
      break;
    case Mode::kReflexive: {
      // The edge follower may take over only once the vehicle heads along the leg again
      // (rejoin): started mid-turn it would follow the edge backwards.
      const bool along_leg = reflexive_.phase() == ReflexivePhase::kRejoin && heading_along_leg;
      obstacle_since_s_ = obstacle_ahead && !room && along_leg && reflexive_.may_retrigger(t, p_)
                              ? (obstacle_since_s_ < 0 ? t : obstacle_since_s_)
                              : -1.0;
      if (trig.trigger != Trigger::kNone && reflexive_.may_retrigger(t, p_)) {
        if (room) {
          start_reflexive(s, g, m, trig.trigger, t, trig_reason("reflexive re-triggered: "));
        } else if (along_leg || trig.trigger == Trigger::kCriticalBreach) {
          // No room to climb: round the obstacle. Heading along the leg, or at once when
          // something is already inside the critical distance (turning back at the depth
          // limit towards terrain the backtrack ran up to).
          start_edge(s, g, m, t, trig_reason("edge follow (no room to climb): "));
        }
      } else if (obstacle_since_s_ >= 0 && t - obstacle_since_s_ >= p_.edge_trigger_dwell_s) {
        // Heading back at the depth limit with the obstacle still ahead: go round it now
        // rather than wait for a trigger (thesis 11.4).
        start_edge(s, g, m, t, "edge follow: obstacle ahead at the depth limit after reflexive");
      }
      break;
    }
    case Mode::kEdgeFollow:
      if (trig.trigger == Trigger::kCriticalBreach && room) {
        start_reflexive(s, g, m, trig.trigger, t, trig_reason("reflexive from edge follow: "));
      }
      break;
    case Mode::kSafeHold:
    case Mode::kDisabled:
      break;
  }

  // ---- outputs -------------------------------------------------------------------------------
  switch (mode_) {
    case Mode::kTransit: {
      const double lim = p_.transit_max_dive_rad;
      if (lim < p_.pitch_limit_rad) {
        if (g.pitch_ref_rad < -lim) dive_limited_ = true;
        if (g.pitch_ref_rad > -lim + 0.0349) dive_limited_ = false;  // 2 deg hysteresis
      } else {
        dive_limited_ = false;
      }
      ref.vertical = dive_limited_ ? Vertical::kPitch : Vertical::kAltitude;  // gnc's bottom
      ref.pitch_ref_rad = dive_limited_ ? std::max(g.pitch_ref_rad, -lim) : g.pitch_ref_rad;
      ref.priority = Priority::kRoll;  // follower, never above min_depth_m
      if (hold_depth_alt_m_ >= 0.0) {  // altimeters lost: hold depth instead
        ref.vertical = Vertical::kDepth;
        ref.depth_ref_m = std::max(hold_depth_alt_m_, min_depth);
      }
      finish(los_yaw(), true);
      break;
    }
    case Mode::kDepthLimit:
      ref.vertical = Vertical::kDepth;  // table 10.5 line 3: LOS heading, depth controller
      ref.depth_ref_m = min_depth;
      ref.priority = Priority::kRoll;
      finish(los_yaw(), true);
      break;
    case Mode::kReflexive: {
      const double ice_top = ice_.detected() ? ice_.ice_depth_m() + 0.5 : -1e300;
      ReflexiveSensing seen;
      seen.terrain_ahead = nearest_obstacle_ahead_m(m, s, ice, 1e9, 0.0, false, ice_top) > 0.0;
      seen.obstacle_ahead_m =
          nearest_obstacle_ahead_m(m, s, ice, g.altitude_ref_m, 0.0, false, ice_top);
      seen.roomier = roomier_side(averaged_sides(m), p_.turn_back_side_margin_m);
      const ReflexiveCommand c = reflexive_.step(s, yaw_unwrapped_, g, climb_limit, t, p_, seen);
      ref.vertical = c.vertical;
      ref.pitch_ref_rad = c.pitch_ref_rad;
      ref.depth_ref_m = c.depth_ref_m;
      ref.priority = Priority::kPitchYaw;
      if (c.use_guidance_yaw) {
        finish(los_yaw(), true);
      } else {
        finish(c.yaw_ref_rad, false);
      }
      if (reflexive_.done()) {
        enter(Mode::kTransit, t, "reflexive manoeuvre complete");
      }
      break;
    }
    case Mode::kEdgeFollow: {
      const double yaw = edge_.step(m, s, yaw_unwrapped_, g, ice, t, p_);
      ref.vertical = Vertical::kDepth;  // the depth controller keeps the pitch throughout (10.3)
      ref.depth_ref_m = min_depth;
      ref.priority = Priority::kRoll;
      finish(yaw, false);
      if (g.waypoint_index != unreachable_.waypoint_index()) unreachable_.start(g);  // new leg
      if (unreachable_.update(g, s, edge_.finished(), p_.unreachable_winding_turns) &&
          skipped_waypoint_ != g.waypoint_index) {
        skipped_waypoint_ = g.waypoint_index;
        reason_ = unreachable_.reason();
      }
      if (edge_.finished()) {
        edge_.stop();
        if (p_.ice_reset_after_edge_follow) ice_.reset();  // 10.4
        enter(Mode::kTransit, t,
              skipped_waypoint_ == g.waypoint_index && skipped_waypoint_ >= 0
                  ? unreachable_.reason()
                  : (edge_.orbiting() ? "edge follow ended: a full turn (orbiting), handed back"
                                      : "edge follow complete: back on the waypoint line"));
      }
      break;
    }
    case Mode::kSafeHold:
    case Mode::kDisabled:
      break;
  }
  if (skipped_waypoint_ >= 0 && skipped_waypoint_ == g.waypoint_index)
    ref.skip_waypoint_index = skipped_waypoint_;

  st.mode = mode_;
  st.reason = reason_;
  st.reflexive_phase =
      static_cast<int8_t>(mode_ == Mode::kReflexive ? reflexive_.phase() : ReflexivePhase::kNone);
  st.trigger = mode_ == Mode::kReflexive ? reflexive_.trigger() : Trigger::kNone;
  st.side = mode_ == Mode::kReflexive ? reflexive_.side()
                                      : (mode_ == Mode::kEdgeFollow ? edge_.side() : Side::kNone);
  st.ice_detected = ice_.detected();
  st.ice_depth_m = ice_.detected() ? ice_.ice_depth_m() : 0.0;
  st.min_depth_m = min_depth;
  st.closest_range_m = m.closest_echo_m;
  st.reflexive_count = reflexive_count_;
  st.edge_follow_count = edge_count_;
  st.skipped_waypoint = skipped_waypoint_;
  st.sonar_valid = m.usable;
  st.input_faults = input_fault_names(hf);
  st.rejected_inputs = health_.rejected();
  if (mode_ == Mode::kSafeHold) {
    st.reaction = reaction_ == Reaction::kNavLost        ? "nav_lost_hold"
                  : reaction_ == Reaction::kGuidanceLost ? "guidance_lost_hold"
                                                         : "sonar_lost_hold";
    if (ref.abort_mission) st.reaction = "mission_abort";
  } else if (hold_depth_alt_m_ >= 0.0 && mode_ == Mode::kTransit) {
    st.reaction = "altimeters_lost_depth_hold";
  }
  return out;
}

}  // namespace auvsil::cas
