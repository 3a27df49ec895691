// The sonar emulator's geometry and ranging (thesis 4.1 and 4.3, table 4.1):
// vertical and forward altimeters, port and starboard side-scan sonars and the
// 45-beam forward-looking sonar, each range the shortest over its lines, cast
// exactly against the world model (no fixed-step marching), plus an optional
// seeded noise model (off by default: the thesis is noise-free).
//
// Frames: body x forward, y starboard, z down; NED world. A sonar's range is
// measured from its mount point along its line of sight.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "auvsil/faults/faults.hpp"
#include "auvsil/world/world.hpp"

namespace auvsil::sensors {

inline constexpr int kFlsBeams = 45;  // thesis 4.1: 45 beams of 1 x 15 deg over 45 deg

enum class FlsConfiguration : int8_t {
  kVertical = 0,
  kHorizontal = 1
};  // = sonar_ranges_t FLS_* (sonar_wire.cpp)

// What a return is. kBottom and kIce are truth (what the line hit); kEcho is an echo with no
// object behind it (an injected stuck value or ghost). On the wire (sonar_ranges_t, mapped in
// the node layer's sonar_wire.cpp) every echo is STATUS_VALID, kNone STATUS_NO_ECHO,
// kInvalid STATUS_INVALID; the labels go to SONAR_TRUTH only.
enum class ReturnKind : int8_t { kInvalid = -1, kNone = 0, kBottom = 1, kIce = 2, kEcho = 3 };
inline bool is_echo(ReturnKind k) {
  return k == ReturnKind::kBottom || k == ReturnKind::kIce || k == ReturnKind::kEcho;
}

struct SingleBeamMount {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  double depression_rad = 0.0;  // below the body x-y plane, positive down
  double azimuth_rad = 0.0;     // from body x towards starboard
};

struct SideScanMount {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  double min_from_nadir_rad = 0.0;  // sector start, from body +z (thesis: 10 deg)
  double max_from_nadir_rad = 0.0;  // sector end (thesis: 80 deg)
  int lines = 10;                   // evenly spaced, both ends included (>= 2)
};

struct FlsMount {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  FlsConfiguration configuration = FlsConfiguration::kVertical;
  double fov_rad = 0.0;          // fan opening (45 deg), split into kFlsBeams beams
  double beam_across_rad = 0.0;  // beam width across the fan (15 deg)
  int lines_per_beam = 3;        // lines spread evenly across each beam, ends included (>= 1)
  double tilt_rad = 0.0;         // depression of the fan centre (horizontal: of the fan plane)
  double azimuth_rad = 0.0;      // fan centre bearing from body x, positive starboard
};

struct NoiseConfig {
  bool enabled = false;
  double range_sigma_m = 0.05;          // [m] constant part of the range noise standard deviation
  double range_sigma_fraction = 0.002;  // [-] part proportional to range
  double dropout_probability = 0.0;     // [-] per return, gives ReturnKind::kInvalid
  // Echoes met at more than this from the surface normal are lost (too little backscatter
  // comes back at grazing incidence); 0 = off.
  double grazing_dropout_rad = 0.0;
  double spurious_probability = 0.0;  // [-] per return: a spurious echo (ghost) instead
  double spurious_min_range_m = 1.0;  // [m] ghosts lie uniformly in [this, max range]
  uint64_t seed = 1;
};

struct SonarConfig {
  double max_range_m = 50.0;  // table 4.1
  SingleBeamMount vertical_altimeter;
  SingleBeamMount forward_altimeter;
  SideScanMount sss_port;
  SideScanMount sss_starboard;
  FlsMount fls;
  NoiseConfig noise;
  // Thesis table 4.1 geometry with mount points on a 4.5 m x 0.75 m hull.
  static SonarConfig thesis_default();
  // Throws auvsil::runtime::ConfigError on an impossible geometry.
  void validate() const;
};

struct Pose {
  double north_m = 0.0, east_m = 0.0, depth_m = 0.0;
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;
};

struct Return {
  double range_m = 0.0;  // max_range_m when kind is kNone or kInvalid
  ReturnKind kind = ReturnKind::kNone;
  double incidence_rad = 0.0;  // line of sight to the surface normal at the echo [rad]
};

struct SonarReturns {
  Return vertical_altimeter, forward_altimeter, sss_port, sss_starboard;
  std::array<Return, kFlsBeams> fls{};
};

struct SonarReadings {
  double max_range_m = 50.0;
  // Measured: with the sensor noise model and any injected faults.
  Return vertical_altimeter, forward_altimeter, sss_port, sss_starboard;
  FlsConfiguration fls_configuration = FlsConfiguration::kVertical;
  std::array<Return, kFlsBeams> fls{};
  // vertical: beam elevation (positive up), index 0 lowest; horizontal: bearing
  // (positive starboard), index 0 port-most; in the body frame [rad].
  std::array<double, kFlsBeams> fls_beam_angle_rad{};
  SonarReturns truth;       // noise-free geometry with what each sonar hit (SONAR_TRUTH)
  int noise_dropouts = 0;   // returns lost to the noise model this frame (random, grazing)
  int spurious_echoes = 0;  // returns the noise model replaced by a ghost this frame
  int faulted_returns = 0;  // returns changed by injected faults this frame
};

// One line of sight in the body frame.
struct Line {
  Eigen::Vector3d origin_body_m;
  Eigen::Vector3d dir_body;  // unit
};

class SonarModel {
 public:
  explicit SonarModel(const SonarConfig& config);  // validates
  const SonarConfig& config() const { return config_; }

  // Every sonar's range at the pose. noise_key selects the noise draw (pass the
  // measurement time in us): the same key and seed give the same noise.
  SonarReadings measure(const world::World& world, const Pose& pose, uint64_t noise_key = 0) const;

  // Lines per sonar (body frame), for tests, images and plots.
  const Line& vertical_altimeter_line() const { return valt_; }
  const Line& forward_altimeter_line() const { return falt_; }
  const std::vector<Line>& sss_port_lines() const { return sss_port_; }
  const std::vector<Line>& sss_starboard_lines() const { return sss_stbd_; }
  const std::vector<Line>& fls_lines(int beam) const { return fls_[beam]; }
  double fls_beam_angle_rad(int beam) const { return fls_angle_[beam]; }
  int line_count() const;  // rays cast per noise-free update

 private:
  SonarConfig config_;
  Line valt_, falt_;
  std::vector<Line> sss_port_, sss_stbd_;
  std::array<std::vector<Line>, kFlsBeams> fls_;
  std::array<double, kFlsBeams> fls_angle_{};
};

// Body-frame direction of the FLS line at fan angle `in_fan_rad` (elevation in
// the vertical configuration, bearing in the horizontal one, before the mount's
// tilt and azimuth) and `across_rad` across the fan.
Eigen::Vector3d fls_direction_body(const FlsMount& m, double in_fan_rad, double across_rad);

// Shortest range over lines at the pose (a sonar "returns the shortest range
// within the entire coverage sector", thesis 4.1).
Return shortest_range(const world::World& world, const Eigen::Matrix3d& r_body_to_ned,
                      const Eigen::Vector3d& position_ned, const std::vector<Line>& lines,
                      double max_range_m);

// Applies the faults on the sonars (targets vertical_altimeter, forward_altimeter, sss_port,
// sss_starboard, fls with a beam range) active at t_us to the measured returns, counting
// faulted_returns (docs/faults.md). Noise faults draw from (fault seed, t_us, return index).
void apply_faults(const faults::Schedule& schedule, int64_t t_us, SonarReadings& readings);

}  // namespace auvsil::sensors
