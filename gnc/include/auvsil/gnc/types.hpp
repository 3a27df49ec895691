// Plain data shared by the gnc algorithms (no LCM types inside the library).
#pragma once

#include <array>

namespace auvsil::gnc {

// Navigation estimate (the content of STATE_EST), SI units, NED / body frames.
struct NavState {
  double t_s = 0.0;
  double north_m = 0.0, east_m = 0.0, depth_m = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;  // yaw wrapped to (-pi, pi]
  double u_mps = 0.0, v_mps = 0.0, w_mps = 0.0;
  double p_radps = 0.0, q_radps = 0.0, r_radps = 0.0;
  std::array<double, 4> fin_rad{};  // top, bottom, port, starboard
  double propeller_rps = 0.0;
  double current_north_mps = 0.0, current_east_mps = 0.0;
};

// Which loop sets the pitch reference (autopilot_ref_t.vertical_mode).
enum class VerticalMode { kAltitude = 0, kPitch = 1, kDepth = 2 };

struct ActuatorDemand {
  std::array<double, 4> fin_rad{};  // top, bottom, port, starboard
  double propeller_rps = 0.0;
};

}  // namespace auvsil::gnc
