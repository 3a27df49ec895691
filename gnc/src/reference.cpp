#include "auvsil/gnc/reference.hpp"

#include <algorithm>
#include <cmath>

namespace auvsil::gnc {

ReferenceStep step_reference(const std::vector<ReferenceStep>& steps, double start_heading_rad,
                             double t_s) {
  ReferenceStep r;
  r.yaw_rad = start_heading_rad;
  for (const auto& s : steps)
    if (t_s >= s.t_s) r = s;
  return r;
}

References choose_references(const ReferenceInputs& in) {
  References out;
  const LosOutput& g = in.guidance;
  VerticalRequest& own = out.own;
  own.mode = VerticalMode::kAltitude;
  own.altitude_ref_m = g.waypoint_index >= 0 ? g.altitude_ref_m : in.fallback_altitude_m;
  own.min_depth_m = in.last_cas_min_depth_m;

  AttitudeRef& a = out.attitude;
  a.speed_mps = in.speed_ref_mps;
  a.priority = in.priority;
  a.yaw_rad = g.yaw_ref_rad;
  out.vertical = own;
  if (in.steps && !in.steps->empty()) {
    const ReferenceStep s = step_reference(*in.steps, in.start_heading_rad, in.t_s);
    a.yaw_rad = s.yaw_rad;
    a.pitch_rad = s.pitch_rad;
    a.roll_rad = s.roll_rad;
    out.vertical.mode = VerticalMode::kPitch;
    out.vertical.pitch_ref_rad = s.pitch_rad;
    out.from_steps = true;
  } else if (in.cas) {
    const CasCommand& c = *in.cas;
    a.roll_rad = c.roll_rad;
    a.yaw_rad = c.yaw_rad;
    a.speed_mps = c.speed_mps;
    a.priority = c.priority;
    out.vertical.mode = c.vertical_mode;
    out.vertical.pitch_ref_rad = c.pitch_rad;
    out.vertical.depth_ref_m = c.depth_ref_m;
    out.vertical.min_depth_m = std::isfinite(c.min_depth_m) ? std::max(0.0, c.min_depth_m) : 0.0;
    out.from_cas = true;
  }
  return out;
}

}  // namespace auvsil::gnc
