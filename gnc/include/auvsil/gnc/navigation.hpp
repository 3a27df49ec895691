// Ideal navigation (the thesis assumes perfect navigation, 2.3): the estimate
// is the truth, optionally with a constant bias and seeded white Gaussian
// noise per quantity. Angles stay wrapped; fins, propeller and current pass
// through untouched.
#pragma once

#include <cstdint>
#include <random>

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

}  // namespace auvsil::gnc
