// Fin allocation of thesis table 5.1: desired roll, pitch and yaw torques to
// four fin angles within saturation, roll-priority or pitch/yaw-priority.
//
// Each fin pair has a common mode (its axis: top/bottom -> yaw, port/starboard
// -> pitch; no roll) and a differential mode (roll; no axis moment), both
// derived from the fin moment matrix, so the allocation does not depend on
// the plant's fin sign convention. With mode amplitudes c and d a fin moves by
// at most |c| + |d| (mode vectors are scaled to a largest entry of 1).
#pragma once

#include <array>

#include <Eigen/Core>

namespace auvsil::gnc {

enum class Priority { kRoll, kPitchYaw };

struct AllocationResult {
  std::array<double, 4> fin_rad{};  // top, bottom, port, starboard
  Eigen::Vector3d torque_nm =
      Eigen::Vector3d::Zero();  // [K M N] the fins give (at the matrix speed)
  bool axis_reduced = false;    // step 6 relaxed pitch/yaw to make room for roll
  bool roll_limited = false;    // desired roll torque not fully applied
};

class FinAllocator {
 public:
  // fin_moment_nm_per_rad: [K; M; N] per rad for each fin at the current speed
  // (B_l u^2 of eq. 3.2.19). Throws std::invalid_argument if a pair cannot
  // produce its axis moment and roll independently.
  FinAllocator(const Eigen::Matrix<double, 3, 4>& fin_moment_nm_per_rad, double fin_max_rad);

  // Table 5.1 steps 1-6.
  AllocationResult allocate(const Eigen::Vector3d& torque_nm, Priority priority) const;

  // Mode data (for tests and documentation).
  struct PairModes {
    Eigen::Vector2d common;        // fin deflections per unit common amplitude (max |entry| = 1)
    Eigen::Vector2d differential;  // per unit differential amplitude
    double axis_gain = 0.0;        // axis moment per unit common amplitude [N m]
    double roll_gain = 0.0;        // roll moment per unit differential amplitude [N m]
  };
  const PairModes& yaw_pair() const { return yaw_; }
  const PairModes& pitch_pair() const { return pitch_; }

 private:
  Eigen::Matrix<double, 3, 4> b_;
  double max_;
  PairModes yaw_, pitch_;
};

}  // namespace auvsil::gnc
