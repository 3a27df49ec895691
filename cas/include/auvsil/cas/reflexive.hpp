// Reflexive avoidance (thesis 10.2): the three triggers for the altitude controller's fail
// cases 1-3 of table 10.3, and the manoeuvre of table 10.4 as a state machine.
#pragma once

#include <array>

#include "auvsil/cas/params.hpp"
#include "auvsil/cas/sonar.hpp"
#include "auvsil/cas/types.hpp"

namespace auvsil::cas {

// ---- case 1: pitch-rate constraint (10.2.1) --------------------------------------------
// Closest point of the full-pitch-rate circle of radius r to a bottom of relative gradient
// theta (eq. 10.2.1): x = r sin(theta), y = r - r cos(theta).
struct CirclePoint {
  double x_m, y_m;
};
CirclePoint pitch_circle_point(double radius_m, double rel_gradient_rad);

// Eq. 10.2.2: closest distance d_c between that circle and a bottom line of relative
// gradient theta crossing the current pitch line fls_dist ahead. The seed's text has the
// arctangent's argument inverted; geometrically the angle between the line from the circle
// point to the FLS hit and the pitch line is atan(y / (FLS_dist - x)), which this uses.
// Equivalent to (FLS_dist - x) sin(theta) + y cos(theta).
double closest_distance_eq_10_2_2(double fls_dist_m, double radius_m, double rel_gradient_rad);

// General form: the bottom line passes through (x_b, y_b) in the pitch frame (x along the
// current pitch, y up, perpendicular to it). Signed: negative when the circle crosses it.
double closest_distance(double x_b_m, double y_b_m, double radius_m, double rel_gradient_rad);

// Least distance between the pitch-limited path (arc of radius r turning up by turn_rad, then
// straight) and the bottom segment from (x_b, y_b) of length length_m at the relative
// gradient: case 1 for gradients steeper than the remaining pitch authority.
double pitch_limited_path_distance(double x_b_m, double y_b_m, double rel_gradient_rad,
                                   double length_m, double radius_m, double turn_rad);

struct TriggerResult {
  Trigger trigger = Trigger::kNone;
  double distance_m = 0.0;  // the distance that fired (d_c, path offset or range)
  int beam = -1;            // FLS beam involved, -1 for other sonars
};

// Evaluates the three triggers on validated sonar (usable frames only). Order of priority:
// breach (case 3), pitch limit (case 2), pitch rate (case 1). ice marks FLS beams classified
// as ice: case 1 ignores them (ice is not passed over), cases 2 and 3 do not.
TriggerResult evaluate_triggers(const SonarMeasurements& sonar, const VehicleState& state,
                                const std::array<bool, kFlsBeams>& ice, const CasParams& p);

// Case 1 alone (exposed for tests).
TriggerResult pitch_rate_trigger(const SonarMeasurements& sonar, const VehicleState& state,
                                 const std::array<bool, kFlsBeams>& ice, const CasParams& p);
// Case 2: at maximum pitch, the straight path along the current pitch passes within the
// critical distance of an FLS echo ahead (10.2.2).
TriggerResult pitch_limit_trigger(const SonarMeasurements& sonar, const VehicleState& state,
                                  const CasParams& p);
// Case 3: any valid echo already inside the critical distance (10.2.3), or within
// breach_margin_m of it.
TriggerResult breach_trigger(const SonarMeasurements& sonar, const CasParams& p);

// The side whose side-scan range is larger by more than margin_m, kNone when neither is or
// either is invalid.
Side roomier_side(const SonarMeasurements& sonar, double margin_m);

// Side by the larger side-scan range, starboard when equal (within tolerance) or unknown.
Side choose_side(const SonarMeasurements& sonar, double equal_tolerance_m);

// ---- the manoeuvre of table 10.4 ----------------------------------------------------------
enum class ReflexivePhase : int8_t {
  kNone = 0,
  kTurnAway = 1,   // 1. turn 180 deg
  kBacktrack = 2,  // 2. go back x m and climb y m (extra 360 deg loops when the climb lags)
  kTurnBack = 3,   // 3. turn 180 deg again
  kRejoin = 4,     // 4. back to the planned path, then control returns to the navigation
};

// What the sonar tells the manoeuvre (cas.cpp fills it each step).
struct ReflexiveSensing {
  // The FLS sees terrain ahead (not ice): the rejoin hands back to the bottom follower only
  // when it would not dive towards it.
  bool terrain_ahead = false;
  // Horizontal distance of the nearest obstacle ahead at the vehicle's depth band
  // (nearest_obstacle_ahead_m with the leg's altitude), negative when none: the backtrack
  // (step 2) ends early, and the turn back starts, once it is within backtrack_stop_m.
  double obstacle_ahead_m = -1.0;
  // The side the side-scans find roomier (roomier_side), kNone if neither: the turn back
  // (step 3) goes that way, else the same way as step 1.
  Side roomier = Side::kNone;
};

struct ReflexiveCommand {
  double yaw_ref_rad = 0.0;  // unwrapped
  Vertical vertical = Vertical::kPitch;
  double pitch_ref_rad = 0.0;
  double depth_ref_m = 0.0;
  bool use_guidance_yaw = false;  // rejoin: LOS heading
};

class ReflexiveManoeuvre {
 public:
  // Starts (or restarts, re-triggering) the manoeuvre. yaw_unwrapped is the vehicle's
  // unwrapped heading; min_depth the depth limit (the climb never goes shallower).
  void start(const VehicleState& state, double yaw_unwrapped_rad, const GuidanceInput& guidance,
             Side side, Trigger trigger, double min_depth_m, double t_s, const CasParams& p);
  // One step; returns the command. done() turns true when control goes back to navigation.
  ReflexiveCommand step(const VehicleState& state, double yaw_unwrapped_rad,
                        const GuidanceInput& guidance, double min_depth_m, double t_s,
                        const CasParams& p, const ReflexiveSensing& seen = {});
  bool active() const { return phase_ != ReflexivePhase::kNone; }
  bool done() const { return done_; }
  ReflexivePhase phase() const { return phase_; }
  Side side() const { return side_; }
  Trigger trigger() const { return trigger_; }
  int extra_loops() const { return loops_; }
  double target_depth_m() const { return target_depth_m_; }
  // Re-triggering is allowed once heading back towards the obstacle (phases 3, 4) and past
  // the hold-off; in phases 1 and 2 the vehicle is already moving away and climbing.
  bool may_retrigger(double t_s, const CasParams& p) const;
  void cancel() { phase_ = ReflexivePhase::kNone; }

 private:
  double climb_pitch(const VehicleState& s, const CasParams& p) const;
  double ramp_yaw(double yaw_unwrapped_rad, double dt_s, const CasParams& p);
  void enter(ReflexivePhase ph, double t_s) {
    phase_ = ph;
    phase_start_s_ = t_s;
  }

  ReflexivePhase phase_ = ReflexivePhase::kNone;
  Side side_ = Side::kStarboard;
  Trigger trigger_ = Trigger::kNone;
  bool done_ = false;
  double sign_ = 1.0;             // +1 starboard turns (yaw increasing)
  double leg_bearing_rad_ = 0.0;  // planned heading (leg direction, or the heading at start)
  double turn_target_rad_ = 0.0;  // unwrapped yaw the current turn ends at
  double yaw_cmd_rad_ = 0.0;      // ramped yaw reference
  double start_north_m_ = 0.0, start_east_m_ = 0.0;
  double target_depth_m_ = 0.0;
  double trigger_along_m_ = 0.0;
  int32_t leg_index_ = -1;
  int loops_ = 0;
  bool looping_ = false;  // inside an extra 360 deg loop of phase 2
  double phase_start_s_ = 0.0;
  double last_t_s_ = 0.0;
};

// Depth target of the climb: y metres up but never shallower than the depth limit.
inline double reflexive_target_depth(double depth_m, double climb_m, double min_depth_m) {
  const double t = depth_m - climb_m;
  return t < min_depth_m ? min_depth_m : t;
}

}  // namespace auvsil::cas
