// Ice detection module (thesis 10.4, table 10.6, figure 10.3).
//
// Adjacent FLS beams of the vertical fan give pairs of hit points in NED (forward distance s
// along the heading, depth z). A pair is an overhang when the extension of the line through
// the two points passes above the vehicle (figure 10.3); an overhang whose gradient is under
// 70 deg from horizontal is ice, anything else is bottom. The search runs from the top beam
// down and stops at the first bottom pair or at a beam without an echo (max range, invalid);
// the deepest point of an ice pair found so far is the scan's ice depth. The module keeps the
// deepest ice seen (continuous update) until reset() (after an edge-following manoeuvre).
#pragma once

#include <optional>

#include "auvsil/cas/params.hpp"
#include "auvsil/cas/sonar.hpp"

namespace auvsil::cas {

enum class PairClass { kNoPair, kIce, kBottom };

// Classifies the pair (upper, lower) of FLS points (figure 10.3). vehicle at s = 0, z = 0 in
// the points' relative coordinates.
PairClass classify_pair(const FlsPoint& upper, const FlsPoint& lower, double max_overhang_rad);

// One top-down search of table 10.6 over a scan; nullopt when no ice pair is found.
// Horizontal FLS fans cannot see overhangs: always nullopt.
std::optional<double> scan_ice_depth(const SonarMeasurements& sonar, double max_overhang_rad);

// Marks the beams that belong to ice pairs of the top-down search (for the other modules:
// ice points are not bottom obstacles to climb over).
std::array<bool, kFlsBeams> ice_beams(const SonarMeasurements& sonar, double max_overhang_rad);

class IceDetector {
 public:
  explicit IceDetector(double max_overhang_rad = 1.2217304763960306,
                       double max_roll_rad = 0.08726646259971647)
      : max_overhang_rad_(max_overhang_rad), max_roll_rad_(max_roll_rad) {}
  // Runs the search on a usable scan and keeps the deepest ice. Returns the scan's ice depth.
  // Scans taken with |roll| > max_roll are not used: rolled, the 15 deg across-beam width
  // makes an echo's elevation ambiguous by up to 7.5 deg sin(roll), and the deepest-ice rule
  // would keep the resulting too-deep estimates (seen at 40 deg roll in reflexive turns).
  std::optional<double> update(const SonarMeasurements& sonar);
  void reset() {
    if (ice_depth_m_) last_reset_depth_m_ = *ice_depth_m_;
    ice_depth_m_.reset();
  }
  // Deepest ice held before the last reset (the reflexive climb stays below it, see cas.hpp).
  double last_reset_depth_m() const { return last_reset_depth_m_; }
  bool detected() const { return ice_depth_m_.has_value(); }
  double ice_depth_m() const { return ice_depth_m_.value_or(0.0); }
  bool ever_detected() const { return ever_; }

 private:
  double max_overhang_rad_;
  double max_roll_rad_;
  std::optional<double> ice_depth_m_;
  double last_reset_depth_m_ = 0.0;
  bool ever_ = false;
};

// Depth limit (10.3): shallowest allowed depth = detected ice depth (or the surface, 0) plus
// the minimum distance to ice or surface.
inline double min_depth_m(bool ice_detected, double ice_depth_m, double min_surface_distance_m) {
  return (ice_detected ? ice_depth_m : 0.0) + min_surface_distance_m;
}

}  // namespace auvsil::cas
