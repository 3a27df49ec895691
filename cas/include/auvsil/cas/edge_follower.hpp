// Edge follower (thesis 10.3): circumvents an obstacle at the depth limit, keeping d_ref to
// it abeam and below (wide-sector side-scan), heading by law 10.3.1:
//
//   psi_desired = -L_p (d - d_ref) - L_d psi_rel_fb  +  psi_rel  +  psi
//                 \______ feedback ______________/    feedforward
//
// written here in "away" angles (positive = turning away from the obstacle):
//   psi_desired = psi + sigma * (fb_away + ff_away),  sigma = +1 when the manoeuvre goes to
//   starboard (obstacle to port), -1 to port. The manoeuvre side is the side of the larger
//   side-scan range (thesis 10.3, 11.2: "circumvent the islet on the right side").
// d is the side-scan range on the obstacle side: the shortest range over the 10..80 deg
// sector, i.e. already the perpendicular distance to a planar edge abeam or below (what
// eq. 7.1.1's cos does for the altimeter); psi_rel_fb = d_dot / u0 from a filtered
// derivative (as the bottom follower's eq. 7.1.6); psi_rel (figure 10.2) is the angle of the
// edge through the side-scan point abeam and the nearest lower-FLS bottom echo ahead that is
// shallower than depth + altitude_ref (only those are obstacles): atan(d_sss / x_fls).
// With no such echo the feedforward slot takes the angle estimated from d_dot (so the
// autopilot always sees the relative-frame error the design assumes, see below).
//
// Gains by pole placement on the yaw analogue of model 7.1.7:
//   d_dot = u0 psi_rel, psi_rel_dot = r, r_dot = -(K_p/J) psi_rel - ((N_r u0 + K_d)/J) r
//                                                + (K_p/J) psi_ref,
// J = I_z - N_rdot. With psi_ref = -L_p (d - d_ref) - L_d psi_rel the closed loop is
//   s^3 + a s^2 + k (1 + L_d) s + k u0 L_p,  a = (N_r u0 + K_d)/J, k = K_p/J.
// Two gains place two poles: a double pole at -w_o, w_o = sqrt(k) / ratio (the outer loop
// `ratio` times slower than the heading loop, thesis 7.1: 8), the third lands at -(a - 2 w_o).
// L_d comes out negative when the heading loop is already well damped: the loop stays stable
// (Routh: a k (1 + L_d) > k u0 L_p), checked by edge_gains().
#pragma once

#include <array>

#include "auvsil/cas/params.hpp"
#include "auvsil/cas/sonar.hpp"
#include "auvsil/cas/types.hpp"

namespace auvsil::cas {

struct EdgeGains {
  double lp_rad_per_m = 0.0;           // L_p
  double ld = 0.0;                     // L_d [rad/rad]
  std::array<double, 3> poles_real{};  // intended closed-loop poles (real parts) [1/s]
};

// Pole placement; throws ParamError when the yaw model gives no stable placement.
EdgeGains edge_gains(const CasParams& p, double u0_mps);

// Closed-loop state matrix of the model above with the gains (for tests).
std::array<std::array<double, 3>, 3> edge_closed_loop(const CasParams& p, const EdgeGains& g,
                                                      double u0_mps);

struct EdgeMeasurement {
  bool side_valid = false;
  double side_range_m = 0.0;  // side-scan range on the obstacle side (max range when no echo)
  bool ff_valid = false;
  double ff_angle_rad = 0.0;     // psi_rel (away), figure 10.2
  double ahead_forward_m = 0.0;  // horizontal distance of the nearest obstacle echo ahead
  double distance_m = 0.0;       // d
};

// Lower-FLS bottom echoes that are obstacles: depth < vehicle depth + altitude_ref - margin,
// and deeper than ignore_above_depth_m (the detected ice: echoes at or above the ice depth are
// the ice itself, not an obstacle to go round). Returns the nearest one's horizontal forward
// distance, or a negative value when none.
double nearest_obstacle_ahead_m(const SonarMeasurements& sonar, const VehicleState& state,
                                const std::array<bool, kFlsBeams>& ice, double altitude_ref_m,
                                double margin_m, bool lower_only,
                                double ignore_above_depth_m = -1e300);

EdgeMeasurement edge_measure(const SonarMeasurements& sonar, const VehicleState& state,
                             const std::array<bool, kFlsBeams>& ice, Side side,
                             double altitude_ref_m, const CasParams& p);

// Law 10.3.1 without state: returns psi_desired (unwrapped near yaw_unwrapped).
double edge_law(double yaw_unwrapped_rad, Side side, double distance_m, double distance_rate_mps,
                double ff_away_rad, double u0_mps, const EdgeGains& g, const CasParams& p);

// Approach guard (not in the thesis; law 10.3.1 is linear in the angle to the edge and 8x
// slower than the heading loop, so heading in steeply close to an edge it turns away late).
// The steepest angle towards an edge at perpendicular distance d_perp from which a full-rate
// turn (radius u / max_yaw_rate, after edge_turn_lag_s) still levels off before
// critical_distance + trigger_margin: R (1 - cos a) + u lag sin a <= room. 0 when no room.
double edge_max_approach_rad(double d_perp_m, double u_mps, const CasParams& p);

// The edge of figure 10.2 as seen now: perpendicular distance and the angle the heading makes
// towards it, from the side-scan range d and the FLS echo x ahead (d_perp = d x / |(d, x)|,
// angle atan(d / x)), or, without an echo ahead, from the closing rate (angle
// asin(-d_rate / u), d_perp = d cos(angle)). false when neither says the edge is approached.
bool edge_approach(const EdgeMeasurement& e, double d_rate_mps, double u_mps, double& d_perp_m,
                   double& angle_rad);

class EdgeFollower {
 public:
  void start(Side side, const GuidanceInput& g, double t_s, const CasParams& p, double u0_mps);
  // Returns the yaw reference; call finished() after.
  double step(const SonarMeasurements& sonar, const VehicleState& state, double yaw_unwrapped_rad,
              const GuidanceInput& g, const std::array<bool, kFlsBeams>& ice, double t_s,
              const CasParams& p);
  // Back on the waypoint line past the obstacle (a new leg with nothing alongside, mission end).
  bool finished() const { return finished_; }
  // Ended because the heading turned through edge_max_turns full turns (orbiting a peak).
  bool orbiting() const { return orbiting_; }
  bool active() const { return active_; }
  void stop() { active_ = false; }
  Side side() const { return side_; }
  const EdgeGains& gains() const { return gains_; }
  const EdgeMeasurement& last() const { return last_; }
  double start_time_s() const { return start_s_; }
  // The approach guard set the last yaw reference.
  bool guard_active() const { return guard_active_; }
  // New legs met while following this edge (re-anchored, not ended).
  int legs_changed() const { return legs_changed_; }

 private:
  bool active_ = false;
  bool finished_ = false;
  Side side_ = Side::kStarboard;
  EdgeGains gains_;
  double u0_ = 2.05;
  double start_s_ = 0.0, last_t_s_ = 0.0;
  double start_along_m_ = 0.0;
  int32_t leg_index_ = -1;
  bool left_line_ = false;
  bool orbiting_ = false;
  bool have_yaw_ = false;
  double last_yaw_ = 0.0, turned_rad_ = 0.0;
  bool have_prev_ = false;
  double prev_d_ = 0.0, d_rate_ = 0.0;
  bool guard_active_ = false;
  int legs_changed_ = 0;
  EdgeMeasurement last_;
};

}  // namespace auvsil::cas
