#include "auvsil/cas/ice_detection.hpp"

#include <algorithm>
#include <cmath>

#include "auvsil/cas/line_fit.hpp"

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
// The line through a run of fan points (total least squares: a wall is as well posed as a
// level roof), classified as classify_pair does for two points (figure 10.3).
PairClass classify_run(const FlsPoint* const* pts, int n, double max_overhang_rad) {
  std::array<double, kFlsBeams> s{}, z{};
  for (int i = 0; i < n; ++i) s[i] = pts[i]->forward_m, z[i] = pts[i]->ned_rel_m.z();
  const LineFit f = fit_line_tls(s.data(), z.data(), n);
  const double ds = std::cos(f.angle_rad), dz = std::sin(f.angle_rad);
  if (std::abs(ds) < 1e-9) return PairClass::kBottom;  // vertical: never passes the vehicle
  const double gradient = std::atan2(std::abs(dz), std::abs(ds));
  const double z_at_vehicle = f.cy - dz / ds * f.cx;
  return z_at_vehicle < 0.0 && gradient < max_overhang_rad ? PairClass::kIce : PairClass::kBottom;
}

// Table 10.6: from the top beam down, runs of `run` consecutive echoes (run = 2: the
// thesis's pairs) classified by their fitted line; the search stops at the first bottom
// run or at a beam without an echo. Returns the number of leading ice runs and the deepest
// point among them.
int search(const SonarMeasurements& s, double max_overhang_rad, int run, double* depth,
           std::array<bool, kFlsBeams>* marks) {
  if (!s.usable || s.fls_configuration != FlsConfiguration::kVertical) return 0;
  // sonar_ranges_t orders a vertical fan from the lowest beam (index 0) up; a beam at max
  // range or invalid keeps its place and ends the search.
  std::array<const FlsPoint*, kFlsBeams> top{};
  std::array<int, kFlsBeams> index{};
  int n = 0;
  for (int k = kFlsBeams - 1; k >= 0 && s.fls[k].valid && s.fls[k].echo; --k) {
    top[n] = &s.fls[k];
    index[n++] = k;
  }
  const int w = std::min(run, n);
  if (w < 2) return 0;
  int runs = 0;
  double deepest = -1e300;
  for (int first = 0; first + w <= n; ++first) {
    if (classify_run(&top[first], w, max_overhang_rad) != PairClass::kIce) break;  // bottom
    for (int i = first; i < first + w; ++i) {
      deepest = std::max(deepest, top[i]->ice_depth_m);
      if (marks) (*marks)[index[i]] = true;
    }
    ++runs;
  }
  if (runs > 0 && depth) *depth = deepest;
  return runs;
}
}  // namespace

std::optional<double> scan_ice_depth(const SonarMeasurements& sonar, double max_overhang_rad,
                                     int run_beams) {
  double d = 0.0;
  if (search(sonar, max_overhang_rad, run_beams, &d, nullptr) == 0) return std::nullopt;
  return d;
}

std::array<bool, kFlsBeams> ice_beams(const SonarMeasurements& sonar, double max_overhang_rad,
                                      int run_beams) {
  std::array<bool, kFlsBeams> marks{};
  search(sonar, max_overhang_rad, run_beams, nullptr, &marks);
  return marks;
}

std::optional<double> IceDetector::confirmed(std::deque<std::optional<double>>& recent,
                                             const std::optional<double>& d) const {
  recent.push_back(d);
  while (static_cast<int>(recent.size()) > confirm_.scans) recent.pop_front();
  // Confirmed when the last `scans` scans all saw ice at depths within the tolerance; their
  // mean is the confirmed depth (a single noisy scan moves nothing).
  if (static_cast<int>(recent.size()) < confirm_.scans) return std::nullopt;
  double lo = 1e300, hi = -1e300, sum = 0.0;
  for (const auto& r : recent) {
    if (!r) return std::nullopt;
    lo = std::min(lo, *r), hi = std::max(hi, *r), sum += *r;
  }
  if (hi - lo > confirm_.tolerance_m) return std::nullopt;
  return sum / static_cast<double>(recent.size());
}

std::optional<double> IceDetector::update(const SonarMeasurements& sonar) {
  const double roll = std::abs(sonar.roll_rad);
  const bool level = roll <= max_roll_rad_;
  if (!level && !(roll <= confirm_.provisional_max_roll_rad && !ice_depth_m_)) return std::nullopt;
  const auto d = scan_ice_depth(sonar, max_overhang_rad_, confirm_.run_beams);
  if (level) {
    if (const auto c = confirmed(recent_, d)) {
      // Continuous update: keep the deepest ice seen (10.4); a level estimate replaces a
      // provisional one from rolled scans, deeper or not.
      if (!ice_depth_m_ || provisional_ || *c > *ice_depth_m_) ice_depth_m_ = *c;
      provisional_ = false;
      ever_ = true;
    }
  } else if (const auto c = confirmed(recent_rolled_, d)) {
    // No ice held and the vehicle rolled (a climbing turn): take the rolled scans' ice,
    // provisionally, rather than climb blind into it.
    ice_depth_m_ = *c;
    provisional_ = true;
    ever_ = true;
  }
  return d;
}

}  // namespace auvsil::cas
