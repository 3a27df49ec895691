// Sonar geometry and ranging (thesis 4.1, 4.3; table 4.1).
#include "auvsil/sensors/sonar.hpp"

#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "auvsil/math/rotation.hpp"
#include "auvsil/runtime/errors.hpp"

namespace auvsil::sensors {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
using runtime::ConfigError;

Eigen::Vector3d single_dir(const SingleBeamMount& m) {
  // Sonar-frame x axis rotated by the mount (thesis eq. 4.3.1-4.3.2).
  return {std::cos(m.depression_rad) * std::cos(m.azimuth_rad),
          std::cos(m.depression_rad) * std::sin(m.azimuth_rad), std::sin(m.depression_rad)};
}

uint64_t splitmix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
}  // namespace

SonarConfig SonarConfig::thesis_default() {
  SonarConfig c;
  c.max_range_m = 50.0;
  c.vertical_altimeter = {Eigen::Vector3d(0.5, 0.0, 0.375), 90.0 * kDeg, 0.0};
  c.forward_altimeter = {Eigen::Vector3d(1.5, 0.0, 0.30), 45.0 * kDeg, 0.0};
  c.sss_port = {Eigen::Vector3d(0.0, -0.375, 0.0), 10.0 * kDeg, 80.0 * kDeg, 10};
  c.sss_starboard = {Eigen::Vector3d(0.0, 0.375, 0.0), 10.0 * kDeg, 80.0 * kDeg, 10};
  c.fls = {Eigen::Vector3d(2.2, 0.0, 0.1),
           FlsConfiguration::kVertical,
           45.0 * kDeg,
           15.0 * kDeg,
           3,
           0.0,
           0.0};
  return c;
}

void SonarConfig::validate() const {
  auto need = [](bool ok, const std::string& what) {
    if (!ok) throw ConfigError("sonar config: " + what);
  };
  need(std::isfinite(max_range_m) && max_range_m > 0.0 && max_range_m <= 1000.0,
       "max_range_m must be in (0, 1000]");
  for (const Eigen::Vector3d* p :
       {&vertical_altimeter.position_body_m, &forward_altimeter.position_body_m,
        &sss_port.position_body_m, &sss_starboard.position_body_m, &fls.position_body_m})
    need(p->allFinite() && p->cwiseAbs().maxCoeff() <= 10.0,
         "mount positions must be finite, within 10 m of the origin");
  for (const SideScanMount* s : {&sss_port, &sss_starboard}) {
    need(s->lines >= 2 && s->lines <= 1000, "side-scan lines must be in [2, 1000]");
    need(s->min_from_nadir_rad >= 0.0 && s->min_from_nadir_rad < s->max_from_nadir_rad &&
             s->max_from_nadir_rad <= std::numbers::pi,
         "side-scan sector must satisfy 0 <= min < max <= 180 deg from nadir");
  }
  need(fls.lines_per_beam >= 1 && fls.lines_per_beam <= 1000,
       "fls lines_per_beam must be in [1, 1000]");
  need(fls.fov_rad > 0.0 && fls.fov_rad <= std::numbers::pi, "fls fov must be in (0, 180] deg");
  need(fls.beam_across_rad >= 0.0 && fls.beam_across_rad <= std::numbers::pi,
       "fls beam width must be in [0, 180] deg");
  need(std::isfinite(fls.tilt_rad) && std::fabs(fls.tilt_rad) <= 0.5 * std::numbers::pi,
       "fls tilt must be in [-90, 90] deg");
  need(std::isfinite(fls.azimuth_rad), "fls azimuth must be finite");
  need(std::isfinite(vertical_altimeter.depression_rad) &&
           std::isfinite(forward_altimeter.depression_rad) &&
           std::isfinite(vertical_altimeter.azimuth_rad) &&
           std::isfinite(forward_altimeter.azimuth_rad),
       "altimeter angles must be finite");
  need(noise.range_sigma_m >= 0.0 && noise.range_sigma_m <= 100.0,
       "noise range_sigma_m must be in [0, 100]");
  need(noise.range_sigma_fraction >= 0.0 && noise.range_sigma_fraction <= 1.0,
       "noise range_sigma_fraction must be in [0, 1]");
  need(noise.dropout_probability >= 0.0 && noise.dropout_probability <= 1.0,
       "noise dropout_probability must be in [0, 1]");
  need(noise.grazing_dropout_rad >= 0.0 && noise.grazing_dropout_rad <= 0.5 * std::numbers::pi,
       "noise grazing_dropout_deg must be in [0, 90] (0 = off)");
  need(noise.spurious_probability >= 0.0 && noise.spurious_probability <= 1.0,
       "noise spurious_probability must be in [0, 1]");
  need(noise.spurious_min_range_m >= 0.0 && noise.spurious_min_range_m < max_range_m,
       "noise spurious_min_range_m must be in [0, max_range_m)");
}

Eigen::Vector3d fls_direction_body(const FlsMount& m, double in_fan, double across) {
  // Table 4.3: SONAR LINE -> SONAR BEAM -> SONAR -> BODY.
  double el, az;
  if (m.configuration == FlsConfiguration::kVertical) {
    el = in_fan - m.tilt_rad;  // fan in the body x-z plane, across = azimuth
    az = across + m.azimuth_rad;
  } else {
    el = across - m.tilt_rad;  // fan in the body x-y plane, across = elevation
    az = in_fan + m.azimuth_rad;
  }
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), -std::sin(el)};
}

SonarModel::SonarModel(const SonarConfig& config) : config_(config) {
  config_.validate();
  valt_ = {config_.vertical_altimeter.position_body_m, single_dir(config_.vertical_altimeter)};
  falt_ = {config_.forward_altimeter.position_body_m, single_dir(config_.forward_altimeter)};
  auto sss = [](const SideScanMount& m, double side) {
    std::vector<Line> lines;
    for (int k = 0; k < m.lines; ++k) {
      // Lines evenly from min to max from nadir, ends included (thesis 4.3.3: 10 lines).
      const double th =
          m.min_from_nadir_rad + (m.max_from_nadir_rad - m.min_from_nadir_rad) * k / (m.lines - 1);
      lines.push_back({m.position_body_m, Eigen::Vector3d(0.0, side * std::sin(th), std::cos(th))});
    }
    return lines;
  };
  sss_port_ = sss(config_.sss_port, -1.0);
  sss_stbd_ = sss(config_.sss_starboard, 1.0);
  const FlsMount& f = config_.fls;
  const double step = f.fov_rad / kFlsBeams;
  for (int b = 0; b < kFlsBeams; ++b) {
    // Beam centres -22 .. 22 deg (table 4.1), index 0 lowest / port-most.
    const double centre = (b - 0.5 * (kFlsBeams - 1)) * step;
    fls_angle_[b] = f.configuration == FlsConfiguration::kVertical ? centre - f.tilt_rad
                                                                   : centre + f.azimuth_rad;
    fls_[b].clear();
    for (int l = 0; l < f.lines_per_beam; ++l) {
      // Thesis fig. 4.4: lines across the beam's 15 deg, both edges included.
      const double across =
          f.lines_per_beam == 1
              ? 0.0
              : -0.5 * f.beam_across_rad + f.beam_across_rad * l / (f.lines_per_beam - 1);
      fls_[b].push_back({f.position_body_m, fls_direction_body(f, centre, across)});
    }
  }
}

int SonarModel::line_count() const {
  return 2 + static_cast<int>(sss_port_.size() + sss_stbd_.size()) +
         kFlsBeams * config_.fls.lines_per_beam;
}

Return shortest_range(const world::World& world, const Eigen::Matrix3d& r, const Eigen::Vector3d& p,
                      const std::vector<Line>& lines, double max_range_m) {
  Return best{max_range_m, ReturnKind::kNone};
  for (const Line& l : lines) {
    // Each later line only needs to look as far as the best so far.
    const world::RayHit h = world.cast_ray(p + r * l.origin_body_m, r * l.dir_body, best.range_m);
    if (h.kind != world::HitKind::kNone &&
        (best.kind == ReturnKind::kNone || h.range_m < best.range_m)) {
      best.range_m = h.range_m;
      best.kind = static_cast<ReturnKind>(h.kind);
      best.incidence_rad = std::acos(std::min(1.0, std::fabs(h.normal_ned.dot(r * l.dir_body))));
    }
  }
  return best;
}

SonarReadings SonarModel::measure(const world::World& world, const Pose& pose,
                                  uint64_t noise_key) const {
  SonarReadings out;
  const double rmax = config_.max_range_m;
  out.max_range_m = rmax;
  out.fls_configuration = config_.fls.configuration;
  // Thesis eq. 4.3.3: A_s^n = A_b^n A_s^b.
  const Eigen::Matrix3d r = math::rotation_body_to_ned(pose.roll_rad, pose.pitch_rad, pose.yaw_rad);
  const Eigen::Vector3d p(pose.north_m, pose.east_m, pose.depth_m);
  const auto single = [&](const Line& l) {
    const Eigen::Vector3d dir = r * l.dir_body;
    const world::RayHit h = world.cast_ray(p + r * l.origin_body_m, dir, rmax);
    const double inc = h.kind == world::HitKind::kNone
                           ? 0.0
                           : std::acos(std::min(1.0, std::fabs(h.normal_ned.dot(dir))));
    return Return{h.range_m, static_cast<ReturnKind>(h.kind), inc};
  };
  out.vertical_altimeter = single(valt_);
  out.forward_altimeter = single(falt_);
  out.sss_port = shortest_range(world, r, p, sss_port_, rmax);
  out.sss_starboard = shortest_range(world, r, p, sss_stbd_, rmax);
  for (int b = 0; b < kFlsBeams; ++b) {
    out.fls[b] = shortest_range(world, r, p, fls_[b], rmax);  // table 4.4
    out.fls_beam_angle_rad[b] = fls_angle_[b];
  }
  out.truth = {out.vertical_altimeter, out.forward_altimeter, out.sss_port, out.sss_starboard,
               out.fls};
  const NoiseConfig& n = config_.noise;
  if (n.enabled) {
    std::mt19937_64 rng(splitmix(n.seed ^ splitmix(noise_key)));
    std::normal_distribution<double> gauss(0.0, 1.0);
    std::uniform_real_distribution<double> uni(0.0, 1.0);
    const bool ghosts = n.spurious_probability > 0.0;
    auto perturb = [&](Return& ret) {
      // Draw the same numbers whatever the outcome, so one return's fate does not shift the
      // others (the ghost draws only when ghosts are on: runs without them stay as they were).
      const double u = uni(rng), g = gauss(rng);
      const double ug = ghosts ? uni(rng) : 1.0, ur = ghosts ? uni(rng) : 0.0;
      const bool echo = ret.kind == ReturnKind::kBottom || ret.kind == ReturnKind::kIce;
      if (u < n.dropout_probability ||
          (echo && n.grazing_dropout_rad > 0.0 && ret.incidence_rad > n.grazing_dropout_rad)) {
        ret = {rmax, ReturnKind::kInvalid};
        ++out.noise_dropouts;
        return;
      }
      if (echo) {
        const double sigma = n.range_sigma_m + n.range_sigma_fraction * ret.range_m;
        ret.range_m = std::clamp(ret.range_m + sigma * g, 0.0, rmax);
      }
      if (ug < n.spurious_probability) {
        const double ghost = n.spurious_min_range_m + ur * (rmax - n.spurious_min_range_m);
        if (!echo || ghost < ret.range_m) {
          ret = {ghost, ReturnKind::kEcho};
          ++out.spurious_echoes;
        }
      }
    };
    perturb(out.vertical_altimeter);
    perturb(out.forward_altimeter);
    perturb(out.sss_port);
    perturb(out.sss_starboard);
    for (auto& f : out.fls) perturb(f);
  }
  return out;
}

namespace {
// One fault on one measured return (r) of a sonar with range rmax.
void fault_return(const faults::Fault& f, int64_t t_us, uint64_t index, double rmax, Return& r) {
  using faults::Kind;
  const bool echo = is_echo(r.kind);
  auto set_range = [&](double range_m) {  // an echo at range_m, or none beyond max range
    if (!(range_m < rmax)) {
      r = {rmax, ReturnKind::kNone};
      return;
    }
    const ReturnKind k = echo ? r.kind : ReturnKind::kEcho;
    r = {std::max(range_m, 0.0), k};
  };
  switch (f.kind) {
    case Kind::kDropout:
      r = {rmax, ReturnKind::kInvalid};
      break;
    case Kind::kMaxRange:
      if (r.kind != ReturnKind::kInvalid) r = {rmax, ReturnKind::kNone};
      break;
    case Kind::kStuck:
      r = {std::clamp(f.value, 0.0, rmax), ReturnKind::kEcho};
      if (f.value >= rmax) r.kind = ReturnKind::kNone;
      break;
    case Kind::kBias:
      if (echo) set_range(r.range_m + f.value);
      break;
    case Kind::kScale:
      if (echo) set_range(r.range_m * f.value);
      break;
    case Kind::kNoise:
      if (echo)
        set_range(r.range_m +
                  f.value * faults::standard_normal(f.seed, static_cast<uint64_t>(t_us), index));
      break;
    case Kind::kSpurious:  // a ghost in front of whatever is (or is not) there
      if (r.kind != ReturnKind::kInvalid && f.value < rmax && (!echo || f.value < r.range_m))
        r = {f.value, ReturnKind::kEcho};
      break;
    default:
      break;
  }
}
}  // namespace

void apply_faults(const faults::Schedule& schedule, int64_t t_us, SonarReadings& s) {
  if (schedule.empty()) return;
  const double rmax = s.max_range_m;
  const std::pair<const char*, Return*> singles[] = {{"vertical_altimeter", &s.vertical_altimeter},
                                                     {"forward_altimeter", &s.forward_altimeter},
                                                     {"sss_port", &s.sss_port},
                                                     {"sss_starboard", &s.sss_starboard}};
  uint64_t index = 0;
  for (const auto& [target, ret] : singles) {
    for (const faults::Fault* f : schedule.active(target, t_us)) {
      fault_return(*f, t_us, index, rmax, *ret);
      ++s.faulted_returns;
    }
    ++index;
  }
  for (const faults::Fault* f : schedule.active("fls", t_us)) {
    for (int b = 0; b < kFlsBeams; ++b) {
      if (!f->covers_beam(b)) continue;
      fault_return(*f, t_us, index + static_cast<uint64_t>(b), rmax, s.fls[static_cast<size_t>(b)]);
      ++s.faulted_returns;
    }
  }
}

}  // namespace auvsil::sensors
