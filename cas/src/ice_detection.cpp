#include "auvsil/cas/ice_detection.hpp"

#include <algorithm>
#include <cmath>

namespace auvsil::cas {

PairClass classify_pair(const FlsPoint& upper, const FlsPoint& lower, double max_overhang_rad) {
  if (!upper.valid || !lower.valid || !upper.echo || !lower.echo) return PairClass::kNoPair;
  // Figure 10.3, in the fan's vertical plane: s forward (horizontal), z down, vehicle at 0.
  const double su = upper.forward_m, zu = upper.ned_rel_m.z();
  const double sl = lower.forward_m, zl = lower.ned_rel_m.z();
  const double ds = su - sl, dz = zu - zl;
  const double gradient = std::atan2(std::abs(dz), std::abs(ds));  // from horizontal
  if (std::abs(ds) < 1e-9) return PairClass::kBottom;  // vertical: never passes the vehicle
  // Extension of the line through the two points, at the vehicle's horizontal position.
  const double z_at_vehicle = zl - dz * sl / ds;
  const bool overhang = z_at_vehicle < 0.0;  // passes above the vehicle: surface faces down
  return overhang && gradient < max_overhang_rad ? PairClass::kIce : PairClass::kBottom;
}

namespace {
// Table 10.6: search pairs from the top; returns the number of leading ice pairs and the
// deepest point among them.
int search(const SonarMeasurements& s, double max_overhang_rad, double* depth,
           std::array<bool, kFlsBeams>* marks) {
  if (!s.usable || s.fls_configuration != FlsConfiguration::kVertical) return 0;
  // From the top beam down: sonar_ranges_t orders a vertical fan from the lowest beam (index
  // 0) up, so an invalid beam keeps its place and ends the search.
  int pairs = 0;
  double deepest = -1e300;
  for (int k = kFlsBeams - 1; k > 0; --k) {
    const FlsPoint& up = s.fls[k];
    const FlsPoint& lo = s.fls[k - 1];
    // A beam at max range (no echo) or invalid ends the search.
    if (classify_pair(up, lo, max_overhang_rad) != PairClass::kIce) break;  // bottom: stop
    deepest = std::max({deepest, up.ice_depth_m, lo.ice_depth_m});          // lowest of the two
    if (marks) (*marks)[k] = (*marks)[k - 1] = true;
    ++pairs;
  }
  if (pairs > 0 && depth) *depth = deepest;
  return pairs;
}
}  // namespace

std::optional<double> scan_ice_depth(const SonarMeasurements& sonar, double max_overhang_rad) {
  double d = 0.0;
  if (search(sonar, max_overhang_rad, &d, nullptr) == 0) return std::nullopt;
  return d;
}

std::array<bool, kFlsBeams> ice_beams(const SonarMeasurements& sonar, double max_overhang_rad) {
  std::array<bool, kFlsBeams> marks{};
  search(sonar, max_overhang_rad, nullptr, &marks);
  return marks;
}

std::optional<double> IceDetector::update(const SonarMeasurements& sonar) {
  if (std::abs(sonar.roll_rad) > max_roll_rad_) return std::nullopt;
  const auto d = scan_ice_depth(sonar, max_overhang_rad_);
  if (d) {
    // Continuous update: keep the deepest ice seen (10.4).
    if (!ice_depth_m_ || *d > *ice_depth_m_) ice_depth_m_ = *d;
    ever_ = true;
  }
  return d;
}

}  // namespace auvsil::cas
