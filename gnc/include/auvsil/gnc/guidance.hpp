// Line-of-sight waypoint guidance, thesis chapter 6: along/cross-track errors
// by the homogeneous transform (eq. 6.1.1), an aiming point m metres ahead on
// the leg (eq. 6.1.2), the desired heading (eq. 6.1.3) unwrapped over 360 deg
// crossings and chosen as the shortest turn, a circle of acceptance, the leg's
// altitude reference and mission completion. Optional integral LOS (Borhaug,
// Pavlov and Pettersen 2008) removes the steady cross-track error a constant
// current leaves: psi_d = psi_leg - atan((e + sigma y_int) / m),
// y_int' = m e / ((e + sigma y_int)^2 + m^2).
// Optional current feedforward: with a current estimate (current_estimator.hpp) the LOS
// direction is taken as the course over ground to fly, and the heading reference crabs
// into the current: psi_d = chi_d - asin(c_perp / U_w), c_perp the current's component to
// starboard of chi_d, U_w the speed through the water (so U_w sin(psi_d - chi_d) + c_perp = 0).
// Integral LOS then integrates only what the estimate leaves.
#pragma once

#include <vector>

namespace auvsil::gnc {

struct LosWaypoint {
  double north_m = 0.0;
  double east_m = 0.0;
  double altitude_m = 20.0;  // altitude reference of the leg ending here
};

struct LosConfig {
  double lookahead_m = 15.0;          // m, distance to the aiming point (thesis 6.2)
  double acceptance_radius_m = 10.0;  // circle of acceptance (thesis 6.2)
  bool integral = false;              // integral LOS
  double integral_gain = 0.3;         // sigma [-]
  double integral_limit_m = 30.0;     // |sigma y_int| clamp [m]
  double integral_active_m = 10.0;    // integrate only while |cross-track| < this (turns and
                                      // leg changes do not wind the integral up)
  // Switch also when the along-track distance passes the leg's end (the vehicle
  // missed the circle); keeps a mission going in strong currents.
  bool switch_past_leg_end = true;
  bool current_feedforward = false;  // crab into the estimated current (above)
  double max_crab_rad = 0.7854;      // |psi_d - chi_d| limit [rad] (45 deg)
};

// The current as the guidance sees it (the navigation's estimate), NED, SI.
struct CurrentInput {
  double north_mps = 0.0, east_mps = 0.0;
  double speed_through_water_mps = 0.0;  // horizontal
  bool valid = false;
};

struct LosOutput {
  int waypoint_index = -1;  // active waypoint (end of current leg), -1 with no mission
  double leg_start_north_m = 0.0, leg_start_east_m = 0.0;
  double leg_end_north_m = 0.0, leg_end_east_m = 0.0;
  double along_track_m = 0.0;  // d_a (eq. 6.1.1)
  double cross_track_m = 0.0;  // d_x, positive to starboard of the leg
  double distance_to_waypoint_m = 0.0;
  double yaw_ref_rad = 0.0;      // unwrapped, nearest to the vehicle's unwrapped heading
  double leg_heading_rad = 0.0;  // theta_wp
  double crab_rad = 0.0;         // psi_d - chi_d from the current feedforward (0 without)
  double altitude_ref_m = 0.0;
  bool mission_complete = false;
  bool switched = false;  // a new leg began at this update
};

// The crab angle psi_d - chi_d that makes good the course chi_rad through the current
// (0 for an invalid current or below 0.5 m/s through the water), limited to max_crab_rad.
double crab_angle_rad(double chi_rad, const CurrentInput& current, double max_crab_rad);

// Along/cross-track of a point relative to a leg (eq. 6.1.1).
void along_cross_track(double start_n, double start_e, double end_n, double end_e, double n,
                       double e, double& along_m, double& cross_m, double& leg_heading_rad);

class LosGuidance {
 public:
  // The first leg runs from (start_n, start_e) to waypoints[0]. Throws
  // std::invalid_argument on a non-finite waypoint or bad config.
  LosGuidance(const LosConfig& cfg, double start_n, double start_e,
              std::vector<LosWaypoint> waypoints);

  // vehicle_yaw_rad may be wrapped; the guidance tracks its own unwrapped copy.
  // `current` is used only with current_feedforward and current.valid.
  LosOutput update(double north_m, double east_m, double vehicle_yaw_rad, double dt_s,
                   const CurrentInput& current = {});

  // Moves on past waypoint `index` when it is the active one (the CAS declared it
  // unreachable, thesis ch. 13); the next leg starts from the skipped waypoint.
  // Returns true when it skipped.
  bool skip(int index);

  const LosOutput& last() const { return out_; }
  bool complete() const { return index_ >= static_cast<int>(wps_.size()); }
  double integral_state_m() const { return y_int_; }
  const LosConfig& config() const { return cfg_; }

 private:
  LosConfig cfg_;
  double start_n_, start_e_;
  std::vector<LosWaypoint> wps_;
  int index_ = 0;
  double y_int_ = 0.0;
  bool have_yaw_ = false;
  bool have_ref_ = false;
  bool skip_pending_ = false;
  double yaw_unwrapped_ = 0.0;
  LosOutput out_;
};

}  // namespace auvsil::gnc
