// Ocean current estimate from the DVL's water track (docs/navigation.md, "Current"). The
// water track measures the DVL mount point's velocity through the water, the navigation
// solution gives its velocity over ground; their difference in NED is the current:
//   c_ned = R_nb (v_body + omega x r_dvl) - R_nb v_water_body      (horizontal part kept)
// with R_nb from the estimated attitude. Single pings are noisy (about 0.02 m/s per axis),
// so the estimate is their running mean for the first time_constant_s and then a first-order
// low-pass with that time constant (residual noise sigma * sqrt(dt / (2 tau))). The thesis's
// guidance has no current input; this is what a real vehicle gives integral LOS as a
// counterpart (guidance.hpp, current feedforward). Pure: no LCM, clock or files.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "auvsil/gnc/types.hpp"

namespace auvsil::gnc {

struct CurrentEstimatorConfig {
  double time_constant_s = 30.0;  // low-pass time constant (and the running mean's length)
  double max_current_mps = 3.0;   // a single measurement beyond this is refused (an outlier)
  double max_age_s = 30.0;        // no accepted water track this long: the estimate is not valid
};

struct CurrentEstimate {
  double north_mps = 0.0, east_mps = 0.0;
  bool valid = false;  // at least one accepted sample within max_age_s
};

class CurrentEstimator {
 public:
  // Throws std::invalid_argument on a non-positive or non-finite figure.
  explicit CurrentEstimator(const CurrentEstimatorConfig& cfg);

  // One water-track ping valid at t_s, with the navigation estimate of the same time and the
  // DVL's lever arm. Returns false (counted in refused()) for a non-finite input, a time going
  // back, or a current beyond max_current_mps.
  bool update(double t_s, const NavState& nav, const Eigen::Vector3d& water_velocity_body_mps,
              const Eigen::Vector3d& dvl_position_body_m);

  // The estimate at time t_s (valid only within max_age_s of the last accepted sample).
  CurrentEstimate at(double t_s) const;
  int32_t accepted() const { return accepted_; }
  int32_t refused() const { return refused_; }

 private:
  CurrentEstimatorConfig cfg_;
  double north_mps_ = 0.0, east_mps_ = 0.0;
  double first_t_s_ = -1.0, last_t_s_ = -1.0;
  int32_t accepted_ = 0, refused_ = 0;
};

}  // namespace auvsil::gnc
