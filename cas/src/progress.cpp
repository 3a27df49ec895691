#include "auvsil/cas/progress.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "text.hpp"

namespace auvsil::cas {

namespace {
using detail::fmt;
constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool avoidance(Mode m) {
  return m == Mode::kEdgeFollow || m == Mode::kReflexive || m == Mode::kDepthLimit;
}
}  // namespace

const char* progress_stage_name(ProgressStage s) {
  switch (s) {
    case ProgressStage::kNone:
      return "none";
    case ProgressStage::kOtherSide:
      return "other_side";
    case ProgressStage::kSkipWaypoint:
      return "skip_waypoint";
    case ProgressStage::kSafeHold:
      return "safe_hold";
  }
  return "?";
}

double ProgressMonitor::winding_turns() const {
  return winding_rad_ / kTwoPi;
}

void ProgressMonitor::new_leg(const ProgressInput& in, double d) {
  active_ = true;
  index_ = in.waypoint_index;
  wp_north_m_ = in.waypoint_north_m;
  wp_east_m_ = in.waypoint_east_m;
  mode_ = in.mode;
  progress_t_ = mode_t_ = in.t_s;
  counted_m_ = best_m_ = escalated_m_ = d;
  winding_rad_ = 0.0;
  have_yaw_ = false;
}

void ProgressMonitor::progress(double t, double d) {
  progress_t_ = t;
  counted_m_ = d;
  winding_rad_ = 0.0;
}

ProgressStage ProgressMonitor::escalate(const ProgressInput& in, double d, std::string why) {
  auto next = static_cast<ProgressStage>(static_cast<int>(stage_) + 1);
  // Following the other side needs an edge being followed; otherwise straight to the skip.
  if (next == ProgressStage::kOtherSide && in.mode != Mode::kEdgeFollow)
    next = ProgressStage::kSkipWaypoint;
  stage_ = next;
  ++escalations_;
  if (next == ProgressStage::kSkipWaypoint) skipped_index_ = index_;
  const char* what = next == ProgressStage::kOtherSide ? "edge follower to the other side"
                     : next == ProgressStage::kSkipWaypoint
                         ? "waypoint declared unreachable, skipped"
                         : "safe hold, mission aborted after the hold";
  reason_ = "no progress (stage " + std::to_string(static_cast<int>(next)) + ", " + what +
            "): " + std::move(why) + "; waypoint " + std::to_string(index_) + " at " + fmt(d) +
            " m";
  // A fresh episode: the next stage needs a stall of its own.
  progress_t_ = mode_t_ = in.t_s;
  counted_m_ = escalated_m_ = d;
  winding_rad_ = 0.0;
  return next;
}

ProgressStage ProgressMonitor::update(const ProgressInput& in, const CasParams& p) {
  const double dt = have_t_ ? std::clamp(in.t_s - t_, 0.0, 1.0) : 0.0;
  have_t_ = true;
  t_ = in.t_s;
  if (!p.progress_monitor || in.waypoint_index < 0 || in.mission_complete) {
    active_ = false;
    return ProgressStage::kNone;
  }
  const double d = std::hypot(in.waypoint_north_m - in.north_m, in.waypoint_east_m - in.east_m);
  // A new leg: another waypoint, or the same index at another place (the first GUIDANCE of a
  // run is a neutral message with the leg at the origin).
  const bool moved =
      std::hypot(in.waypoint_north_m - wp_north_m_, in.waypoint_east_m - wp_east_m_) > 1.0;
  if (!active_ || in.waypoint_index != index_ || moved) {
    // A waypoint reached (or skipped by ch. 13's check) is progress; after the monitor's own
    // skip the stage is kept: the next leg has to show progress.
    const bool own_skip = active_ && index_ == skipped_index_;
    const bool same_waypoint = active_ && in.waypoint_index == index_;
    if (active_ && !own_skip && !same_waypoint && stage_ != ProgressStage::kNone &&
        stage_ != ProgressStage::kSafeHold) {
      stage_ = ProgressStage::kNone;
      reason_ = "progress: waypoint " + std::to_string(index_) + " passed";
    }
    new_leg(in, d);
    return ProgressStage::kNone;
  }
  if (in.mode == Mode::kSafeHold || in.mode == Mode::kDisabled) {
    // Paused: an input fault's hold (or the monitor's own hold) is not a stall.
    progress_t_ += dt;
    mode_t_ += dt;
    have_yaw_ = false;
    mode_ = in.mode;
    return ProgressStage::kNone;
  }
  if (in.mode != mode_) {
    mode_ = in.mode;
    mode_t_ = in.t_s;
    winding_rad_ = 0.0;
  }
  if (mode_ == Mode::kEdgeFollow && have_yaw_) winding_rad_ += in.yaw_unwrapped_rad - last_yaw_;
  last_yaw_ = in.yaw_unwrapped_rad;
  have_yaw_ = true;
  best_m_ = std::min(best_m_, d);
  if (d <= counted_m_ - p.progress_gain_m) progress(in.t_s, d);
  if (stage_ != ProgressStage::kNone && stage_ != ProgressStage::kSafeHold &&
      d <= escalated_m_ - p.progress_recover_m) {
    stage_ = ProgressStage::kNone;
    reason_ = "progress restored: " + fmt(escalated_m_ - d) + " m closer to waypoint " +
              std::to_string(index_);
  }
  if (stage_ == ProgressStage::kSafeHold) return ProgressStage::kNone;
  const double stalled = in.t_s - progress_t_;
  if (stalled >= p.progress_window_s) {
    return escalate(in, d, "not " + fmt(p.progress_gain_m) + " m closer in " + fmt(stalled) + " s");
  }
  if (mode_ == Mode::kEdgeFollow &&
      std::abs(winding_rad_) >= p.progress_max_winding_turns * kTwoPi) {
    return escalate(in, d,
                    "orbiting, edge follow turned " + fmt(std::abs(winding_turns())) +
                        " turns without getting " + fmt(p.progress_gain_m) + " m closer");
  }
  if (avoidance(mode_) && in.t_s - mode_t_ >= p.progress_max_mode_time_s) {
    return escalate(in, d, std::string(mode_name(mode_)) + " for " + fmt(in.t_s - mode_t_) + " s");
  }
  return ProgressStage::kNone;
}

}  // namespace auvsil::cas
