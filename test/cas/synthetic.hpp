// Synthetic sonar for the CAS tests: ray-marches the sonars of table 4.1 through a solid
// given as a predicate solid(north, east, depth), with the vehicle pose as the plant has it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>

#include <Eigen/Core>

#include "auvsil/cas/reflexive.hpp"
#include "auvsil/cas/types.hpp"
#include "auvsil/math/rotation.hpp"

namespace auvsil::cas::test {

inline constexpr double kDeg = std::numbers::pi / 180.0;

using Solid = std::function<bool(double n, double e, double z)>;

struct SyntheticSonar {
  double max_range_m = 50.0;
  double step_m = 0.01;
  double quantum_m = 0.0;  // > 0: ranges rounded up to this (the emulator's 0.1 m iteration)
  // FLS lines across each beam, evenly over beam_across_deg with both edges (the emulator's
  // lines_per_beam); 1 = the beam centre only.
  int fls_lines_across = 1;
  double fls_beam_across_deg = 15.0;
  Eigen::Vector3d fls_mount{2.2, 0.0, 0.1};
  Eigen::Vector3d sss_port_mount{0.0, -0.375, 0.0}, sss_stbd_mount{0.0, 0.375, 0.0};
  Eigen::Vector3d valt_mount{0.5, 0.0, 0.375};

  RawRange march(const Solid& solid, const VehicleState& s, const Eigen::Vector3d& mount_b,
                 const Eigen::Vector3d& dir_b) const {
    const Eigen::Matrix3d R = math::rotation_body_to_ned(s.roll_rad, s.pitch_rad, s.yaw_rad);
    const Eigen::Vector3d p0 = Eigen::Vector3d(s.north_m, s.east_m, s.depth_m) + R * mount_b;
    const Eigen::Vector3d d = R * dir_b.normalized();
    for (double m = 0.0; m <= max_range_m; m += step_m) {
      const Eigen::Vector3d p = p0 + m * d;
      if (solid(p.x(), p.y(), p.z())) {
        double r = m;
        if (quantum_m > 0) r = std::ceil(m / quantum_m - 1e-9) * quantum_m;
        return {std::min(r, max_range_m), static_cast<int8_t>(Status::kValid)};
      }
    }
    return {max_range_m, static_cast<int8_t>(Status::kNoEcho)};
  }

  // Side-scan: shortest of 10 lines over 10..80 deg from nadir in the body y-z plane.
  RawRange sss(const Solid& solid, const VehicleState& s, bool starboard) const {
    RawRange best{max_range_m, static_cast<int8_t>(Status::kNoEcho)};
    for (int i = 0; i < 10; ++i) {
      const double a = (10.0 + 70.0 * i / 9.0) * kDeg;  // from nadir
      const Eigen::Vector3d dir(0.0, (starboard ? 1.0 : -1.0) * std::sin(a), std::cos(a));
      const RawRange r = march(solid, s, starboard ? sss_stbd_mount : sss_port_mount, dir);
      if (r.status != static_cast<int8_t>(Status::kNoEcho) && r.range_m < best.range_m) best = r;
    }
    return best;
  }

  SonarFrame frame(const Solid& solid, const VehicleState& s, int64_t utime_us,
                   bool with_sss = true) const {
    SonarFrame f;
    f.utime_us = utime_us;
    f.max_range_m = max_range_m;
    f.fls_configuration = 0;
    for (int i = 0; i < kFlsBeams; ++i) {
      const double el = (-22.5 + 45.0 * i / 44.0) * kDeg;
      f.fls_beam_angle_rad[i] = el;
      f.fls[i] = {max_range_m, static_cast<int8_t>(Status::kNoEcho)};
      for (int l = 0; l < fls_lines_across; ++l) {
        const double az = fls_lines_across == 1
                              ? 0.0
                              : (-0.5 + static_cast<double>(l) / (fls_lines_across - 1)) *
                                    fls_beam_across_deg * kDeg;
        const RawRange r = march(solid, s, fls_mount,
                                 Eigen::Vector3d(std::cos(el) * std::cos(az),
                                                 std::cos(el) * std::sin(az), -std::sin(el)));
        if (r.status != static_cast<int8_t>(Status::kNoEcho) && r.range_m < f.fls[i].range_m)
          f.fls[i] = r;
      }
    }
    f.vertical_altimeter = march(solid, s, valt_mount, Eigen::Vector3d(0, 0, 1));
    f.forward_altimeter = march(solid, s, Eigen::Vector3d(1.5, 0, 0.3), Eigen::Vector3d(1, 0, 1));
    if (with_sss) {
      f.sss_port = sss(solid, s, false);
      f.sss_starboard = sss(solid, s, true);
    } else {
      f.sss_port = f.sss_starboard = {max_range_m, static_cast<int8_t>(Status::kNoEcho)};
    }
    return f;
  }
};

// An all-clear frame (every sonar at max range, nothing hit).
inline SonarFrame open_water_frame(int64_t utime_us, double max_range_m = 50.0) {
  SonarFrame f;
  f.utime_us = utime_us;
  f.max_range_m = max_range_m;
  const RawRange none{max_range_m, static_cast<int8_t>(Status::kNoEcho)};
  f.vertical_altimeter = f.forward_altimeter = f.sss_port = f.sss_starboard = none;
  for (int i = 0; i < kFlsBeams; ++i) {
    f.fls[i] = none;
    f.fls_beam_angle_rad[i] = (-22.5 + 45.0 * i / 44.0) * kDeg;
  }
  return f;
}

inline VehicleState level_state(double depth_m, double yaw_rad = 0.0) {
  VehicleState s;
  s.depth_m = depth_m;
  s.yaw_rad = yaw_rad;
  s.u_mps = 2.05;
  return s;
}

// A long leg due north (the vehicle on it, LOS a hair to starboard), waypoint 1 of 3.
inline GuidanceInput north_leg() {
  GuidanceInput g;
  g.waypoint_index = 1;
  g.n_waypoints = 3;
  g.leg_start_north_m = -1000;
  g.leg_end_north_m = 1000;
  g.along_track_m = 1000;
  g.yaw_ref_rad = 0.02;
  g.pitch_ref_rad = 0.0;
  g.altitude_ref_m = 20;
  g.altitude_m = 20;
  g.speed_ref_mps = 2.05;
  return g;
}

inline int64_t us(double t) {
  return static_cast<int64_t>(std::llround(t * 1e6));
}

// Inputs as the node hands them over, live: stamped just before the step (STATE_EST at
// 50 Hz, GUIDANCE at 10 Hz) and the state moving by a micrometre a second, so the input
// watchdogs (health.hpp) see them healthy while the test's geometry stays put.
inline VehicleState live(VehicleState s, double t) {
  s.utime_us = us(t) - 20'000;
  s.north_m += 1e-6 * t;
  return s;
}
inline GuidanceInput live(GuidanceInput g, double t) {
  g.utime_us = us(t) - 100'000;
  return g;
}

// Kinematic vehicle: yaw rate limited to 0.095 rad/s towards the reference, pitch first
// order (2 s) towards the reference, surge 2.05 m/s; depth from pitch.
struct Kinematic {
  VehicleState s;
  double yaw_unwrapped = 0.0;
  void step(const ReflexiveCommand& c, double dt) {
    const double err = c.yaw_ref_rad - yaw_unwrapped;
    const double r = std::clamp(0.5 * err, -0.095, 0.095);
    yaw_unwrapped += r * dt;
    s.yaw_rad = math::wrap_pi(yaw_unwrapped);
    double pref = c.pitch_ref_rad;
    if (c.vertical == Vertical::kDepth)
      pref = std::clamp(0.05 * (s.depth_m - c.depth_ref_m), -0.5, 0.5);
    s.pitch_rad += (pref - s.pitch_rad) * dt / 2.0;
    s.north_m += s.u_mps * std::cos(s.pitch_rad) * std::cos(s.yaw_rad) * dt;
    s.east_m += s.u_mps * std::cos(s.pitch_rad) * std::sin(s.yaw_rad) * dt;
    s.depth_m -= s.u_mps * std::sin(s.pitch_rad) * dt;
  }
};

}  // namespace auvsil::cas::test
