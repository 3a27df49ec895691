// Ideal navigation (the thesis assumes perfect navigation, 2.3): the estimate
// is the truth, optionally with a constant bias and seeded white Gaussian
// noise per quantity. Angles stay wrapped; fins, propeller and current pass
// through untouched.
#pragma once

#include <cstdint>
#include <random>

#include "auvsil/faults/faults.hpp"
#include "auvsil/gnc/types.hpp"

namespace auvsil::gnc {

struct NavErrorSpec {
  double position_m = 0.0;  // north, east
  double depth_m = 0.0;
  double attitude_rad = 0.0;  // roll, pitch, yaw
  double velocity_mps = 0.0;  // u, v, w
  double rate_radps = 0.0;    // p, q, r
};

struct NavigationConfig {
  NavErrorSpec noise_std;  // standard deviations of white noise
  NavErrorSpec bias;       // constant biases (same for every axis of a group)
};

class IdealNavigation {
 public:
  IdealNavigation(const NavigationConfig& cfg, uint64_t seed);
  // Returns the estimate; a truth with non-finite fields is passed through so
  // downstream checks see it (the autopilot holds its last demand then).
  NavState estimate(const NavState& truth);
  bool noiseless() const { return noiseless_; }

 private:
  double n(double std);
  NavigationConfig cfg_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> unit_{0.0, 1.0};
  bool noiseless_;
};

// Navigation faults (docs/faults.md) on an estimate at t_us: nav_position bias (a jump of
// value north, value2 east [m]) or drift (value, value2 [m/s] from the fault's start),
// nav_heading bias [rad] or drift [rad/s], nav_depth bias [m] or drift [m/s], and nav
// freeze (the estimate of the step before the freeze, held). `held` carries the last
// unfrozen estimate between calls.
class NavigationFaults {
 public:
  NavState apply(const faults::Schedule& schedule, int64_t t_us, const NavState& estimate);
  bool frozen() const { return frozen_; }

 private:
  NavState held_;
  bool have_held_ = false, frozen_ = false;
};

// Tells a frozen navigation solution from the estimates alone: the same position at
// successive steps while its own surge speed says the vehicle moves (>= min_speed_mps).
class FrozenEstimateDetector {
 public:
  FrozenEstimateDetector(double frozen_after_s, double min_speed_mps)
      : after_s_(frozen_after_s), min_speed_(min_speed_mps) {}
  // True once the estimate has not moved for frozen_after_s.
  bool update(double t_s, const NavState& estimate);

 private:
  double after_s_, min_speed_;
  double n_ = 0.0, e_ = 0.0, d_ = 0.0, since_s_ = -1.0;
};

}  // namespace auvsil::gnc
