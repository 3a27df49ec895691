// Rotations and angles in Fossen's conventions (NED world, body x forward,
// y starboard, z down; ZYX Euler angles Theta = [phi theta psi]).
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace auvsil::math {

// R_b^n(Theta) = Rz(psi) Ry(theta) Rx(phi): body vector -> NED vector (Fossen eq. 2.18;
// thesis J_1 in eq. 3.2.11).
inline Eigen::Matrix3d rotation_body_to_ned(double roll_rad, double pitch_rad, double yaw_rad) {
  const double cphi = std::cos(roll_rad), sphi = std::sin(roll_rad);
  const double cth = std::cos(pitch_rad), sth = std::sin(pitch_rad);
  const double cpsi = std::cos(yaw_rad), spsi = std::sin(yaw_rad);
  Eigen::Matrix3d r;
  r << cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,  //
      spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,   //
      -sth, cth * sphi, cth * cphi;
  return r;
}

// Unit quaternion of the same rotation (body -> NED).
inline Eigen::Quaterniond quaternion_from_euler(double roll_rad, double pitch_rad, double yaw_rad) {
  return Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
         Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
         Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX());
}

// ZYX Euler angles [phi theta psi] of a body -> NED rotation; psi in (-pi, pi].
inline Eigen::Vector3d euler_from_rotation(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  const double roll = std::atan2(r(2, 1), r(2, 2));
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return {roll, pitch, yaw};
}

// Angle wrapped to (-pi, pi].
inline double wrap_pi(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

// The angle equal to target_rad modulo 2 pi that lies closest to reference_rad:
// the shortest turn from reference to target, for unwrapped heading references.
inline double unwrap_near(double target_rad, double reference_rad) {
  return reference_rad + wrap_pi(target_rad - reference_rad);
}

}  // namespace auvsil::math
