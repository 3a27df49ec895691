#include "auvsil/cas/waypoint_check.hpp"

#include <cmath>
#include <iomanip>
#include <numbers>
#include <sstream>

#include "auvsil/math/rotation.hpp"

namespace auvsil::cas {

void UnreachableWaypointCheck::start(const GuidanceInput& g) {
  index_ = g.waypoint_index;
  winding_rad_ = 0.0;
  have_bearing_ = false;
  reason_.clear();
}

bool UnreachableWaypointCheck::update(const GuidanceInput& g, const VehicleState& s, bool on_line,
                                      double winding_turns) {
  if (g.waypoint_index != index_) start(g);
  if (index_ < 0 || g.mission_complete) return false;
  const double dn = g.leg_end_north_m - s.north_m, de = g.leg_end_east_m - s.east_m;
  if (std::hypot(dn, de) > 1.0) {
    const double b = std::atan2(de, dn);
    if (have_bearing_) winding_rad_ += math::wrap_pi(b - last_bearing_rad_);
    last_bearing_rad_ = b;
    have_bearing_ = true;
  }
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  if (std::abs(winding_rad_) >= winding_turns * 2.0 * std::numbers::pi) {
    os << "waypoint " << index_ << " unreachable: inside an obstacle (edge follower went "
       << std::abs(winding_rad_) / (2.0 * std::numbers::pi) << " turns round it)";
    reason_ = os.str();
    return true;
  }
  const double leg =
      std::hypot(g.leg_end_north_m - g.leg_start_north_m, g.leg_end_east_m - g.leg_start_east_m);
  if (on_line && g.along_track_m >= leg) {
    os << "waypoint " << index_ << " unreachable: inside an obstacle (edge follower rejoined the "
       << "line " << g.along_track_m - leg << " m beyond it)";
    reason_ = os.str();
    return true;
  }
  return false;
}

}  // namespace auvsil::cas
