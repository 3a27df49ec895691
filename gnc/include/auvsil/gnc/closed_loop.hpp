// In-process closed loop of the plant library and the gnc algorithms, without
// the bus: the thesis's autopilot test (ch. 5), LOS runs (ch. 6). Used by the
// closed-loop tests and the figure tool (auvsil_gnc_sim). Needs auvsil_plant_lib.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/gnc_config.hpp"
#include "auvsil/gnc/guidance.hpp"
#include "auvsil/gnc/types.hpp"
#include "auvsil/plant/plant.hpp"

namespace auvsil::gnc {

NavState nav_from_plant(const plant::PlantState& s);

struct SimSample {
  double t_s;
  NavState nav;
  AttitudeRef ref;
  ActuatorDemand cmd;
  double cross_track_m = 0.0;
  int waypoint_index = -1;
  double along_track_m = 0.0;
  Eigen::Vector3d torque_demand_nm = Eigen::Vector3d::Zero();     // autopilot's [K M N] demand
  Eigen::Vector3d torque_allocated_nm = Eigen::Vector3d::Zero();  // what the allocated fins give
};

// Thesis autopilot test: all states 0 but surge at nominal speed; at t_step
// yaw -> yaw_step, pitch -> pitch_step. 50 Hz control.
struct StepTestSpec {
  double duration_s = 80.0;
  double t_step_s = 10.0;
  double yaw_step_rad = 1.5707963267948966;
  double pitch_step_rad = 0.7853981633974483;
  double roll_ref_rad = 0.0;
  double speed_mps = 2.05;
  Priority priority = Priority::kRoll;
};
std::vector<SimSample> run_step_test(const vehicle::VehicleParams& vp, const GncConfig& cfg,
                                     AutopilotKind kind, const StepTestSpec& spec);

// Metrics of a step test (the autopilot table).
struct StepMetrics {
  double peak_roll_rad = 0.0;           // max |phi| after the step
  double steady_roll_rad = 0.0;         // mean |phi| over the last 10 s
  double steady_pitch_error_rad = 0.0;  // mean |theta - theta_d| over the last 10 s
  double steady_yaw_error_rad = 0.0;
  double pitch_settling_s = -1.0;  // time after the step to stay within 5 % of the step
  double yaw_settling_s = -1.0;
  double pitch_rise_s = -1.0;  // time after the step to first reach 90 % of the step
  double yaw_rise_s = -1.0;
};
StepMetrics step_metrics(const std::vector<SimSample>& run, const StepTestSpec& spec);

// Horizontal LOS run at constant depth (pitch 0 reference), optional current.
struct LosRunSpec {
  double start_n = 0, start_e = 0, heading_rad = 0, depth_m = 50;
  std::vector<LosWaypoint> waypoints;
  double current_n_mps = 0, current_e_mps = 0;
  double max_time_s = 1500;
  bool integral = false;
};
std::vector<SimSample> run_los(const vehicle::VehicleParams& vp, const GncConfig& cfg,
                               const LosRunSpec& spec);

}  // namespace auvsil::gnc
