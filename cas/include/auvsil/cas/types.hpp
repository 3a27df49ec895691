// Plain input/output structs of the CAS library (no LCM): the node converts messages.
#pragma once

#include <array>
#include <cstdint>
#include <string>

namespace auvsil::cas {

inline constexpr int kFlsBeams = 45;

// Echo status as in sonar_ranges_t STATUS_* (no label of what was hit: the CAS classifies
// by geometry, thesis 10.4).
enum class Status : int8_t { kInvalid = -1, kNoEcho = 0, kValid = 1 };
enum class FlsConfiguration : int8_t { kVertical = 0, kHorizontal = 1 };

struct RawRange {
  double range_m = 0.0;
  int8_t status = -1;  // Status as sent; anything but kNoEcho or kValid is treated as invalid
};

// One sonar_ranges_t as received (unvalidated).
struct SonarFrame {
  int64_t utime_us = 0;
  double max_range_m = 50.0;
  RawRange vertical_altimeter, forward_altimeter, sss_port, sss_starboard;
  int8_t fls_configuration = 0;
  std::array<RawRange, kFlsBeams> fls{};
  std::array<double, kFlsBeams> fls_beam_angle_rad{};
};

// Navigation estimate (STATE_EST), the part the CAS uses.
struct VehicleState {
  int64_t utime_us = 0;
  double north_m = 0, east_m = 0, depth_m = 0;
  double roll_rad = 0, pitch_rad = 0, yaw_rad = 0;
  double u_mps = 0, q_radps = 0, r_radps = 0;
};

// gnc's proposal (GUIDANCE): LOS heading and bottom-follower pitch.
struct GuidanceInput {
  int64_t utime_us = 0;
  int32_t waypoint_index = -1;
  int32_t n_waypoints = 0;
  double leg_start_north_m = 0, leg_start_east_m = 0, leg_end_north_m = 0, leg_end_east_m = 0;
  double along_track_m = 0, cross_track_m = 0, distance_to_waypoint_m = 0;
  double yaw_ref_rad = 0, pitch_ref_rad = 0, altitude_ref_m = 20, altitude_m = -1;
  double speed_ref_mps = 2.0;
  bool mission_complete = false;
};

enum class Mode : int8_t {
  kDisabled = 0,
  kTransit = 1,
  kReflexive = 2,
  kDepthLimit = 3,
  kEdgeFollow = 4,
  kSafeHold = 5
};
enum class Trigger : int8_t { kNone = 0, kPitchRate = 1, kPitchLimit = 2, kCriticalBreach = 3 };
enum class Side : int8_t { kNone = 0, kPort = 1, kStarboard = 2 };
enum class Vertical : int8_t { kAltitude = 0, kPitch = 1, kDepth = 2 };
enum class Priority : int8_t { kRoll = 0, kPitchYaw = 1 };

const char* mode_name(Mode m);
const char* trigger_name(Trigger t);
inline double side_sign(Side s) {
  return s == Side::kPort ? -1.0 : 1.0;
}  // +1 starboard

// AUTOPILOT_REF content.
struct AutopilotRef {
  double roll_ref_rad = 0.0;
  double pitch_ref_rad = 0.0;
  double yaw_ref_rad = 0.0;
  Vertical vertical = Vertical::kAltitude;
  double depth_ref_m = 0.0;
  double min_depth_m = 0.0;
  double speed_ref_mps = 0.0;
  Priority priority = Priority::kRoll;
  // Index of a waypoint gnc should skip, -1 none (sent as autopilot_ref_t.skip_waypoint_number =
  // index + 1).
  int32_t skip_waypoint_index = -1;
  // Fail-safe: the CAS ends the mission (navigation lost too long; autopilot_ref_t.abort_mission).
  bool abort_mission = false;
};

// CAS_STATUS content.
struct CasStatus {
  Mode mode = Mode::kTransit;
  std::string reason;
  int8_t reflexive_phase = 0;
  Trigger trigger = Trigger::kNone;
  Side side = Side::kNone;
  bool ice_detected = false;
  double ice_depth_m = 0.0;
  double min_depth_m = 0.0;
  double critical_distance_m = 0.0;
  double closest_range_m = 0.0;
  int32_t reflexive_count = 0;
  int32_t edge_follow_count = 0;
  int32_t skipped_waypoint = -1;
  bool sonar_valid = false;
  std::string input_faults;  // what the watchdogs see wrong (health.hpp), "" = none
  std::string reaction;      // the fail-safe reaction in force, "" = none
  int32_t rejected_inputs = 0;
  // Progress monitor (progress.hpp): stage in force (0-3), escalations so far, why the last
  // one, seconds since the last progress, heading turns in this edge follow since then.
  int8_t progress_stage = 0;
  int32_t progress_escalations = 0;
  std::string progress_reason;
  double progress_stall_s = 0.0;
  double progress_winding_turns = 0.0;
};

// Every field the CAS uses is finite (cas.cpp).
bool is_finite(const VehicleState& s);
bool is_finite(const GuidanceInput& g);

}  // namespace auvsil::cas
