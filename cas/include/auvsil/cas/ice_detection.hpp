// Ice detection module (thesis 10.4, table 10.6, figure 10.3).
//
// Adjacent FLS beams of the vertical fan give pairs of hit points in NED (forward distance s
// along the heading, depth z). A pair is an overhang when the extension of the line through
// the two points passes above the vehicle (figure 10.3); an overhang whose gradient is under
// 70 deg from horizontal is ice, anything else is bottom. The search runs from the top beam
// down and stops at the first bottom pair or at a beam without an echo (max range, invalid);
// the deepest point of an ice pair found so far is the scan's ice depth. The module keeps the
// deepest ice seen (continuous update) until reset() (after an edge-following manoeuvre).
// Under range noise (not in the thesis) runs of several beams replace the pairs and a depth
// must repeat over consecutive scans (IceConfirm); each costs reaction time: a run of 5
// needs 5 beams on the ice, a confirmation of 2 scans delays the depth limit by 0.1 s.
#pragma once

#include <deque>
#include <optional>

#include "auvsil/cas/params.hpp"
#include "auvsil/cas/sonar.hpp"

namespace auvsil::cas {

enum class PairClass { kNoPair, kIce, kBottom };

// Classifies the pair (upper, lower) of FLS points (figure 10.3). vehicle at s = 0, z = 0 in
// the points' relative coordinates.
PairClass classify_pair(const FlsPoint& upper, const FlsPoint& lower, double max_overhang_rad);

// One top-down search of table 10.6 over a scan; nullopt when no ice is found. run_beams
// consecutive echoes are classified together by the line fitted through them (2: the
// thesis's pairs of adjacent beams; more: robust to range noise, the pair's 1 deg baseline
// being under a metre at 50 m). Horizontal FLS fans cannot see overhangs: always nullopt.
std::optional<double> scan_ice_depth(const SonarMeasurements& sonar, double max_overhang_rad,
                                     int run_beams = 2);

// Marks the beams that belong to ice runs of the top-down search (for the other modules:
// ice points are not bottom obstacles to climb over).
std::array<bool, kFlsBeams> ice_beams(const SonarMeasurements& sonar, double max_overhang_rad,
                                      int run_beams = 2);

// Robustness of the detector to range noise (cas.yaml ice_*; defaults = the thesis).
struct IceConfirm {
  int run_beams = 2;         // echoes classified together (scan_ice_depth)
  int scans = 1;             // consecutive usable scans that must all see ice ...
  double tolerance_m = 2.0;  // ... at depths this close, before the ice depth moves
  // With no ice held, scans rolled up to this much may set a provisional ice depth (0: off,
  // the thesis); the next level estimate replaces it.
  double provisional_max_roll_rad = 0.0;
};

class IceDetector {
 public:
  explicit IceDetector(double max_overhang_rad = 1.2217304763960306,
                       double max_roll_rad = 0.08726646259971647, IceConfirm confirm = {})
      : max_overhang_rad_(max_overhang_rad), max_roll_rad_(max_roll_rad), confirm_(confirm) {}
  // Runs the search on a usable scan and keeps the deepest ice. Returns the scan's ice depth.
  // Scans taken with |roll| > max_roll are not used: rolled, the 15 deg across-beam width
  // makes an echo's elevation ambiguous by up to 7.5 deg sin(roll), and the deepest-ice rule
  // would keep the resulting too-deep estimates (seen at 40 deg roll in reflexive turns).
  std::optional<double> update(const SonarMeasurements& sonar);
  void reset() {
    if (ice_depth_m_) last_reset_depth_m_ = *ice_depth_m_;
    ice_depth_m_.reset();
    provisional_ = false;
  }
  // Deepest ice held before the last reset (the reflexive climb stays below it, see cas.hpp).
  double last_reset_depth_m() const { return last_reset_depth_m_; }
  bool detected() const { return ice_depth_m_.has_value(); }
  bool provisional() const { return provisional_; }
  double ice_depth_m() const { return ice_depth_m_.value_or(0.0); }
  bool ever_detected() const { return ever_; }

 private:
  double max_overhang_rad_;
  double max_roll_rad_;
  std::optional<double> confirmed(std::deque<std::optional<double>>& recent,
                                  const std::optional<double>& d) const;
  IceConfirm confirm_;
  std::deque<std::optional<double>> recent_, recent_rolled_;  // the last scans' ice depths
  bool provisional_ = false;  // the ice depth held comes from rolled scans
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
