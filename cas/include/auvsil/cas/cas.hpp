// The collision avoidance system (thesis ch. 10): mode logic of table 10.5 over the
// reflexive avoidance, depth limit, edge follower and ice detection modules.
//
// Modes and what goes to the autopilot:
//   transit      LOS yaw, VERTICAL_ALTITUDE (gnc's bottom follower), min_depth from 10.3
//                (gnc's depth controller takes the pitch at the depth limit), roll priority.
//   depth_limit  the depth controller holds the vehicle at min depth (table 10.5 line 3):
//                LOS yaw, VERTICAL_DEPTH at min depth, roll priority.
//   reflexive    manoeuvre of table 10.4: ramped yaw, VERTICAL_PITCH climb (VERTICAL_DEPTH
//                while rejoining), pitch/yaw priority.
//   edge_follow  law 10.3.1 yaw, VERTICAL_DEPTH at min depth throughout, roll priority
//                (pitch/yaw priority while something is inside the critical distance).
//   disabled     cas.enabled false: guidance passed through, min depth 0, roll priority.
//   safe_hold    sonar missing, stale or invalid (see below).
//
// In transit a bottom follower asking to dive steeper than transit_max_dive (full-pitch dives
// towards the altitude when the altimeter has no return) is passed as VERTICAL_PITCH clamped
// to that dive (hysteresis 2 deg); climbing requests always go as VERTICAL_ALTITUDE, so gnc's
// min-depth guard stays in force.
//
// Transitions (table 10.5, in priority order; the table itself is mode_logic.hpp's), each
// with hysteresis or a dwell time so that the logic never chatters (thesis ch. 12):
//   1. a trigger (10.2.1-10.2.3) in transit, depth_limit, or a reflexive manoeuvre's phases
//      3-4 after the hold-off: reflexive when there is room to climb (depth > min depth +
//      min_climb_room), otherwise edge_follow ("altitude control impossible by lack of
//      depth"); in edge_follow a breach with room to climb starts a reflexive manoeuvre.
//   2. depth_limit and an obstacle ahead (lower-FLS bottom echo shallower than depth +
//      leg altitude) for edge_trigger_dwell_s: edge_follow.
//   3. depth <= min depth + enter band and the bottom follower asks to climb: depth_limit;
//      leaves when the bottom follower asks to dive or depth > min depth + exit band, held
//      for depth_limit_dwell_s.
//   4. otherwise transit.
//   Edge following ends back on the waypoint line past the obstacle (and after
//   edge_min_duration_s); the ice depth is then reset (10.4).
//
// Sonar input: each frame first passes the ping-to-ping echo confirmation (echo_filter.hpp:
// a ghost in one frame is dropped, a dropout after an echo is filled); the predictive
// triggers (cases 1-2) must then hold over trigger_confirm_frames frames. Both off with the
// thesis's parameters.
//
// Safe reaction to missing/stale/invalid sonar: after sonar_loss_grace_s without a usable
// frame the CAS enters safe_hold: it holds the heading it had (no turn into unseen terrain),
// selects pitch/yaw priority, and
//   - under ice (ice detected at any time in this run) holds its current depth, never
//     shallower than the depth limit: climbing blind under ice is not safe;
//   - in open water (no ice ever detected) climbs to the depth limit (surface + minimum
//     distance), away from the bottom, which is the likely obstacle (configurable:
//     safe_hold_climb_without_ice).
// A reflexive manoeuvre in phases 1-2 runs on (it needs no sonar; its climb is bounded by the
// depth limit). It leaves safe_hold after sonar_recover_dwell_s of usable frames.
// Invalid state or guidance (non-finite fields): the last good one is used; with none yet
// the CAS is in safe_hold holding depth.
//
// Progress monitor (progress.hpp, issue 14; progress_monitor in cas.yaml): after the
// transitions, a stall (no progress towards the active waypoint, an orbit in edge following,
// too long in one avoidance mode) escalates: 1 the edge follower to the other side, 2 the
// waypoint declared unreachable (the skip of ch. 13), 3 safe_hold (reaction no_progress_hold:
// level, the depth held below the depth limit, the heading held, safe speed), the mission
// aborted after progress_hold_abort_s. CAS_STATUS.progress_stage reports the stage.
#pragma once

#include <optional>
#include <string>

#include "auvsil/cas/echo_filter.hpp"
#include "auvsil/cas/edge_follower.hpp"
#include "auvsil/cas/health.hpp"
#include "auvsil/cas/ice_detection.hpp"
#include "auvsil/cas/mode_logic.hpp"
#include "auvsil/cas/params.hpp"
#include "auvsil/cas/progress.hpp"
#include "auvsil/cas/reflexive.hpp"
#include "auvsil/cas/sonar.hpp"
#include "auvsil/cas/types.hpp"
#include "auvsil/cas/waypoint_check.hpp"

namespace auvsil::cas {

struct CasOutput {
  AutopilotRef ref;
  CasStatus status;
};

class CollisionAvoidance {
 public:
  explicit CollisionAvoidance(CasParams params);
  // One CAS step at time now_us with the latest inputs (sonar nullopt when none arrived yet).
  // sonar_pose: the navigation state at the sonar frame's time (the sonar's geometry is that
  // of the vehicle when it measured); nullptr or non-finite: `state` is used.
  CasOutput step(int64_t now_us, const VehicleState& state, const GuidanceInput& guidance,
                 const std::optional<SonarFrame>& sonar, const VehicleState* sonar_pose = nullptr);

  Mode mode() const { return mode_; }
  const CasParams& params() const { return p_; }
  const IceDetector& ice() const { return ice_; }
  const ReflexiveManoeuvre& reflexive() const { return reflexive_; }
  const EdgeFollower& edge() const { return edge_; }
  const ProgressMonitor& progress() const { return progress_; }
  double yaw_unwrapped_rad() const { return yaw_unwrapped_; }

 private:
  // Fail-safe reaction in force while mode_ is kSafeHold (docs/faults.md); the
  // lower the value, the more serious (kNone aside).
  // kNoProgress: the progress monitor's stage 3 (any input fault overrides it).
  enum class Reaction { kNone, kNavLost, kGuidanceLost, kSonarLost, kNoProgress };
  // What the sonar gives this step (sense).
  struct Sensed {
    SonarMeasurements m;                // echo-confirmed and validated (sonar.hpp)
    std::array<bool, kFlsBeams> ice{};  // FLS beams classified as ice (10.4)
    double min_depth = 0.0;             // the depth limit (10.3)
    double climb_limit = 0.0;           // the reflexive climb's limit (ice before the reset)
    bool sonar_lost = false;            // no usable frame for sonar_loss_grace_s
  };

  // ---- the phases of step, in order ----
  void accept_inputs(double t_s, const VehicleState& state_in, const GuidanceInput& guidance_in);
  CasOutput no_valid_input(CasOutput out) const;
  CasOutput pass_through(CasOutput out, const GuidanceInput& g);
  Sensed sense(int64_t now_us, double t_s, const VehicleState& s,
               const std::optional<SonarFrame>& frame, const VehicleState* sonar_pose);
  // Input watchdogs and fail-safe reactions (health.hpp, docs/faults.md); returns the faults.
  unsigned react_to_input_faults(double t_s, const VehicleState& state_in,
                                 const GuidanceInput& guidance_in, const VehicleState& s,
                                 const GuidanceInput& g, const std::optional<SonarFrame>& frame,
                                 const Sensed& z, AutopilotRef& ref);
  // Table 10.5 (mode_logic.hpp): conditions, dwell timers, decision, carried out.
  void transition(double t_s, const VehicleState& s, const GuidanceInput& g,
                  const std::optional<SonarFrame>& frame, const Sensed& z);
  void output(double t_s, const VehicleState& s, const GuidanceInput& g, const Sensed& z,
              AutopilotRef& ref);
  void fill_status(CasOutput& out, const Sensed& z, unsigned faults) const;

  // ---- sense ----
  void update_side_scan_means(const SonarMeasurements& m, const std::optional<SonarFrame>& frame);
  void note_usable(const SonarMeasurements& m, double t_s);
  // ---- react_to_input_faults ----
  Reaction wanted_reaction(unsigned faults, bool sonar_lost) const;
  void start_safe_hold(Reaction want, unsigned faults, double t_s, const VehicleState& s,
                       const std::optional<SonarFrame>& frame, const Sensed& z);
  std::string safe_hold_reason(Reaction want, unsigned faults, bool climb,
                               const std::optional<SonarFrame>& frame,
                               const SonarMeasurements& m) const;
  // In safe_hold: back to transit once the inputs recovered, else the hold's output.
  void recover_or_hold(double t_s, unsigned faults, const GuidanceInput& g, const Sensed& z,
                       AutopilotRef& ref);
  // The references of the hold in force (reaction_).
  void hold_output(double t_s, const GuidanceInput& g, const Sensed& z, AutopilotRef& ref);
  void track_altimeter_loss(unsigned faults, const VehicleState& s);
  // ---- transition ----
  // Triggers 10.2.1-10.2.3; cases 1-2 only once held over trigger_confirm_frames frames.
  TriggerResult confirmed_trigger(const VehicleState& s, const std::optional<SonarFrame>& frame,
                                  const Sensed& z);
  ModeConditions mode_conditions(double t_s, const VehicleState& s, const GuidanceInput& g,
                                 Trigger trigger, const Sensed& z);
  void update_dwell_timers(double t_s, const VehicleState& s, const GuidanceInput& g,
                           const Sensed& z, const ModeConditions& c);
  // ---- progress monitor (progress.hpp): escalation stages 1-3 ----
  void monitor_progress(double t_s, const VehicleState& s, const GuidanceInput& g, const Sensed& z,
                        AutopilotRef& ref);
  // ---- output: one per mode (cas.hpp's header comment) ----
  void output_transit(const GuidanceInput& g, const Sensed& z, AutopilotRef& ref);
  void output_depth_limit(const GuidanceInput& g, const Sensed& z, AutopilotRef& ref);
  void output_reflexive(double t_s, const VehicleState& s, const GuidanceInput& g, const Sensed& z,
                        AutopilotRef& ref);
  void output_edge(double t_s, const VehicleState& s, const GuidanceInput& g, const Sensed& z,
                   AutopilotRef& ref);
  // The LOS yaw, continuous with what was commanded before; set_yaw: the yaw sent (los: it
  // is the LOS yaw).
  double los_yaw(const GuidanceInput& g);
  void set_yaw(AutopilotRef& ref, double yaw, bool los);

  void enter(Mode m, double t_s, std::string reason);
  double speed(const VehicleState& s) const;
  // m with the side-scan ranges replaced by their averages (side_scan_average_s): the side
  // of a manoeuvre is chosen on these, so range noise does not toss a near tie.
  SonarMeasurements averaged_sides(const SonarMeasurements& m) const;
  void start_reflexive(const VehicleState& s, const GuidanceInput& g, const SonarMeasurements& m,
                       Trigger trig, double t_s, const std::string& why);
  void start_edge(const VehicleState& s, const GuidanceInput& g, const SonarMeasurements& m,
                  double t_s, const std::string& why);

  CasParams p_;
  Mode mode_ = Mode::kTransit;
  std::string reason_ = "start";
  double mode_start_s_ = 0.0;
  EchoFilter echo_filter_;
  IceDetector ice_;
  ReflexiveManoeuvre reflexive_;
  EdgeFollower edge_;
  UnreachableWaypointCheck unreachable_;
  ProgressMonitor progress_;

  InputHealth health_;
  Reaction reaction_ = Reaction::kNone;
  double hold_depth_alt_m_ = -1.0;  // depth held while both altimeters are lost (-1: none)
  double hold_since_s_ = 0.0;       // start of the reaction in force
  std::optional<VehicleState> last_state_;
  std::optional<GuidanceInput> last_guidance_;
  bool have_yaw_ = false;
  double yaw_unwrapped_ = 0.0;
  double last_usable_s_ = -1e9;   // last time a usable frame was seen
  double usable_since_s_ = -1.0;  // start of the current usable streak (-1: not usable)
  // Dwell timers of table 10.5, updated before the decision (-1: condition not holding).
  double obstacle_since_s_ = -1.0;    // obstacle ahead (depth_limit; reflexive rejoin)
  double depth_exit_since_s_ = -1.0;  // depth_limit's exit condition
  double hold_yaw_ = 0.0, hold_depth_ = 0.0;
  Trigger last_trigger_ = Trigger::kNone;
  double sss_mean_m_[2] = {-1.0, -1.0};  // port, starboard averages (-1: none yet)
  int64_t sss_frame_us_ = -1;
  int trigger_streak_ = 0;         // consecutive frames in which case 1 or 2 held
  int64_t trigger_frame_us_ = -1;  // the frame last counted in it
  int32_t reflexive_count_ = 0, edge_count_ = 0;
  int32_t skipped_waypoint_ = -1;
  double last_min_depth_ = 0.0;
  bool first_step_ = true;
  bool dive_limited_ = false;  // transit: the bottom follower's dive is being clamped
  bool los_active_ = false;    // the previous output passed the LOS yaw through
  double los_offset_ = 0.0;    // multiple of 2 pi added to the LOS yaw (continuity)
  double last_yaw_out_ = 0.0;
};

}  // namespace auvsil::cas
