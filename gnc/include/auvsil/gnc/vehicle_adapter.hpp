// The autopilot's vehicle parameters from the plant's vehicle file
// (config/vehicle/hugin1000.yaml), through the plant's linearisation (thesis 5.1).
#pragma once

#include <string>

#include "auvsil/gnc/linear_model.hpp"
#include "auvsil/plant/params.hpp"

namespace auvsil::gnc {

struct VehicleDesignData {
  VehicleAutopilotParams params;
  double propeller_rps_per_mps = 0.0;  // steady straight-ahead map at u0
};

VehicleDesignData design_data_from_vehicle(const plant::VehicleParams& p, double u0_mps);

}  // namespace auvsil::gnc

namespace auvsil::gnc {
struct NavState;
// Roll row of the plant's full model (eq. 5.5.5) less the fin moment and less
// the roll inertia term: M_{K,v} v' + (C(nu) nu + D(nu) nu + g(eta))_K - Q_propeller
// (eq. 5.5.11), for the feedback-linearising autopilot (perfect-model case).
double plant_roll_rest(const plant::VehicleParams& p, const NavState& s, double vdot_mps2);
}  // namespace auvsil::gnc
