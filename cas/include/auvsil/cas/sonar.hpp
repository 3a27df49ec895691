// Sonar preprocessing: a raw SONAR_RANGES frame plus the vehicle attitude become
// validated measurements. Nothing unvalidated reaches the CAS logic as a number.
//
// Per range:  valid  = status is STATUS_NO_ECHO or STATUS_VALID, range finite, 0 <= range
//                      and range <= max_range (+1 %), max_range itself finite and positive;
//             echo   = valid and status is STATUS_VALID (something within max range).
//             STATUS_NO_ECHO is a valid "nothing within max_range" (range = max_range).
// The message carries no label of what was hit: like the thesis (10.4), the CAS
// classifies ice by geometry only.
// Per frame:  fresh  = 0 <= now - utime <= sonar_max_age_s (a frame stamped in the future is
//                      not fresh either);
//             usable = fresh and at least sonar_min_valid_fls_fraction of the FLS beams valid.
// The CAS reaction to unusable sonar (safe hold) is in cas.hpp.
#pragma once

#include <array>
#include <optional>

#include <Eigen/Core>

#include "auvsil/cas/params.hpp"
#include "auvsil/cas/types.hpp"

namespace auvsil::cas {

struct Range {
  bool valid = false;    // usable measurement
  bool echo = false;     // valid and something was hit within max range
  double range_m = 0.0;  // only meaningful when valid
};

// One FLS beam as a point.
struct FlsPoint {
  bool valid = false;
  bool echo = false;
  double range_m = 0.0;
  double elevation_rad = 0.0;  // body-frame beam angle (vertical fan: elevation, + up)
  Eigen::Vector3d ned_rel_m = Eigen::Vector3d::Zero();  // hit point minus vehicle position, NED
  double forward_m = 0.0;  // horizontal distance along the heading (fan plane, NED)
  double depth_m = 0.0;    // absolute NED depth of the hit point
  // Depth of the echo taken along the beam's most upward direction across its width (vertical
  // fan): the shortest range over a beam comes from its direction nearest the surface normal,
  // which for ice (a face looking down) is the most upward one. Exact for level ice at any
  // attitude; the beam centre is not when the vehicle pitches or rolls (10.4, ice depth).
  double ice_depth_m = 0.0;
};

struct SonarMeasurements {
  bool fresh = false;
  bool usable = false;
  double age_s = 0.0;
  double max_range_m = 50.0;
  double roll_rad = 0.0;  // vehicle roll of the frame's geometry
  FlsConfiguration fls_configuration = FlsConfiguration::kVertical;
  Range vertical_altimeter, forward_altimeter, sss_port, sss_starboard;
  std::array<FlsPoint, kFlsBeams> fls{};  // index 0 lowest (vertical fan)
  int valid_fls_beams = 0;
  // Least valid echo range over every sonar (max range when nothing echoed or nothing valid).
  double closest_echo_m = 50.0;
};

// Validates one frame. state gives position and attitude for the NED points; now_us is the
// time of the CAS step. A missing frame (nullopt) gives fresh = usable = false.
SonarMeasurements preprocess_sonar(const std::optional<SonarFrame>& frame,
                                   const VehicleState& state, int64_t now_us,
                                   const CasParams& params);

// Validates a single range (exposed for tests).
Range validate_range(const RawRange& raw, double max_range_m, double max_valid_range_m);

}  // namespace auvsil::cas
