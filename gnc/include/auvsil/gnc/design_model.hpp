// The autopilot's vehicle parameters from gnc's design model (config/gnc/design_model.yaml),
// through its linearisation (thesis 5.1). The plant's vehicle file is never read here.
#pragma once

#include <string>

#include "auvsil/gnc/linear_model.hpp"
#include "auvsil/vehicle/params.hpp"

namespace auvsil::gnc {

struct VehicleDesignData {
  VehicleAutopilotParams params;
  double propeller_rps_per_mps = 0.0;  // steady straight-ahead map at u0
};

VehicleDesignData design_data_from_vehicle(const vehicle::VehicleParams& p, double u0_mps);

}  // namespace auvsil::gnc

namespace auvsil::gnc {
struct NavState;
// Roll row of the design model's full 6-DOF equations (eq. 5.5.5) less the fin moment and
// less the roll inertia term: M_{K,v} v' + (C(nu) nu + D(nu) nu + g(eta))_K - Q_propeller
// (eq. 5.5.11), for the feedback-linearising autopilot. Exact only when the design model
// equals the plant (the thesis's perfect-model case).
double design_roll_rest(const vehicle::VehicleParams& p, const NavState& s, double vdot_mps2);
}  // namespace auvsil::gnc
