// A waypoint inside an obstacle (thesis ch. 13): while edge following, the CAS declares the
// active waypoint unreachable when
//   (a) the vehicle has gone round it: the bearing from the vehicle to the waypoint has
//       turned through unreachable_winding_turns * 360 deg (an obstacle that the edge
//       follower circles with the waypoint inside), or
//   (b) the edge follower is back on the waypoint line but beyond the waypoint (along-track
//       past the leg's length) without having reached it: the waypoint lay behind the edge.
#pragma once

#include <cstdint>
#include <string>

#include "auvsil/cas/types.hpp"

namespace auvsil::cas {

class UnreachableWaypointCheck {
 public:
  // Call when edge following starts.
  void start(const GuidanceInput& g);
  // Call every edge-follow step; returns true once the waypoint is declared unreachable.
  // on_line: the edge follower is back on the waypoint line (its end condition).
  bool update(const GuidanceInput& g, const VehicleState& s, bool on_line, double winding_turns);
  double winding_rad() const { return winding_rad_; }
  int32_t waypoint_index() const { return index_; }
  const std::string& reason() const { return reason_; }

 private:
  int32_t index_ = -1;
  bool have_bearing_ = false;
  double last_bearing_rad_ = 0.0;
  double winding_rad_ = 0.0;
  std::string reason_;
};

}  // namespace auvsil::cas
