// Progress monitor (issue 14; not in the thesis, which assumes every manoeuvre ends): the CAS
// must never orbit or wander. From what the vehicle knows only (the state estimate, GUIDANCE's
// active waypoint, the CAS's own mode) it watches
//   - progress toward the active waypoint: the least horizontal distance to it so far on this
//     leg; a new least distance progress_gain_m below the one counted last is progress;
//   - the winding within a mode: the net heading change (unwrapped yaw) in edge_follow since
//     the mode began or the last progress;
//   - the time in a mode: an avoidance mode (edge_follow, reflexive, depth_limit) held longer
//     than progress_max_mode_time_s since the mode began or the last escalation;
// and escalates, one stage per stall, when
//   (a) no progress for progress_window_s, or
//   (b) |winding| >= progress_max_winding_turns full turns (an orbit), or
//   (c) the time in an avoidance mode exceeds progress_max_mode_time_s.
// Stages (CAS_STATUS.progress_stage), each a fresh stall after the one before:
//   1 follow the other side: the edge follower's side is swapped (round the obstacle the other
//     way); skipped when the vehicle is not edge following;
//   2 the active waypoint is declared unreachable and skipped (ch. 13's skip path: GUIDANCE
//     moves on, CAS_STATUS.skipped_waypoint);
//   3 safe hold: level, the depth held (never shallower than the depth limit: never a climb to
//     the surface under ice), the heading held, safe_speed_mps; the mission is aborted after
//     progress_hold_abort_s (a declared end instead of drifting until max_time_s).
// The stage is kept across the skip of stage 2 (the next leg must show progress, or it goes
// on to stage 3); it falls back to 0 once the vehicle got progress_recover_m closer to its
// waypoint than at the last escalation, or a waypoint is reached (not skipped by the monitor).
// Paused (its clocks stopped) in safe_hold for an input fault and when disabled.
#pragma once

#include <cstdint>
#include <string>

#include "auvsil/cas/params.hpp"
#include "auvsil/cas/types.hpp"

namespace auvsil::cas {

enum class ProgressStage : int8_t { kNone = 0, kOtherSide = 1, kSkipWaypoint = 2, kSafeHold = 3 };

const char* progress_stage_name(ProgressStage s);

// What the monitor reads each step: the state estimate, GUIDANCE's leg, the CAS mode.
struct ProgressInput {
  double t_s = 0.0;
  double north_m = 0.0, east_m = 0.0;
  double yaw_unwrapped_rad = 0.0;                        // continuous heading of the estimate
  int32_t waypoint_index = -1;                           // GUIDANCE's active waypoint (-1: none)
  double waypoint_north_m = 0.0, waypoint_east_m = 0.0;  // GUIDANCE leg_end
  bool mission_complete = false;
  Mode mode = Mode::kTransit;
};

class ProgressMonitor {
 public:
  // One step; returns the stage escalated to in this step (kNone: no escalation). The stage
  // in force is stage().
  ProgressStage update(const ProgressInput& in, const CasParams& p);

  ProgressStage stage() const { return stage_; }
  int32_t escalations() const { return escalations_; }
  // Why the last escalation (or recovery); "" before any.
  const std::string& reason() const { return reason_; }
  // The waypoint stage 2 declared unreachable (-1: none).
  int32_t skipped_index() const { return skipped_index_; }
  // Seconds since the last progress, heading turns in this mode since then, seconds in the
  // mode (since its start or the last escalation), least distance to the waypoint on this leg.
  double stall_s() const { return active_ ? t_ - progress_t_ : 0.0; }
  double winding_turns() const;
  double mode_time_s() const { return active_ ? t_ - mode_t_ : 0.0; }
  double best_distance_m() const { return best_m_; }

 private:
  void new_leg(const ProgressInput& in, double d);
  void progress(double t, double d);
  ProgressStage escalate(const ProgressInput& in, double d, std::string why);

  bool active_ = false;  // a leg is being watched
  bool have_t_ = false;
  double t_ = 0.0;
  int32_t index_ = -1;
  double wp_north_m_ = 0.0, wp_east_m_ = 0.0;  // the watched waypoint
  Mode mode_ = Mode::kTransit;
  double progress_t_ = 0.0;   // time of the last progress (or leg start, escalation)
  double mode_t_ = 0.0;       // start of the mode (or the last escalation)
  double counted_m_ = 0.0;    // distance at the last progress counted
  double best_m_ = 0.0;       // least distance to the waypoint on this leg
  double escalated_m_ = 0.0;  // distance when the stage last rose (recovery reference)
  double winding_rad_ = 0.0;  // net heading change in edge_follow since mode start / progress
  bool have_yaw_ = false;
  double last_yaw_ = 0.0;
  ProgressStage stage_ = ProgressStage::kNone;
  int32_t escalations_ = 0;
  int32_t skipped_index_ = -1;
  std::string reason_;
};

}  // namespace auvsil::cas
