#include "auvsil/cas/sonar.hpp"

#include <algorithm>
#include <cmath>

#include "auvsil/math/rotation.hpp"

namespace auvsil::cas {

Range validate_range(const RawRange& raw, double max_range_m, double max_valid_range_m) {
  Range r;
  const bool max_ok =
      std::isfinite(max_range_m) && max_range_m > 0.0 && max_range_m <= max_valid_range_m;
  if (!max_ok) return r;
  if (raw.status != static_cast<int8_t>(Status::kNoEcho) &&
      raw.status != static_cast<int8_t>(Status::kValid)) {
    return r;  // STATUS_INVALID or garbage
  }
  if (!std::isfinite(raw.range_m) || raw.range_m < 0.0 || raw.range_m > 1.01 * max_range_m) {
    return r;
  }
  r.valid = true;
  r.echo = raw.status != static_cast<int8_t>(Status::kNoEcho) && raw.range_m < max_range_m;
  r.range_m = r.echo ? raw.range_m : max_range_m;
  return r;
}

SonarMeasurements preprocess_sonar(const std::optional<SonarFrame>& frame,
                                   const VehicleState& state, int64_t now_us, const CasParams& p) {
  SonarMeasurements m;
  if (!frame) return m;
  const SonarFrame& f = *frame;
  m.age_s = 1e-6 * static_cast<double>(now_us - f.utime_us);
  m.fresh = m.age_s >= 0.0 && m.age_s <= p.sonar_max_age_s;
  const bool max_ok =
      std::isfinite(f.max_range_m) && f.max_range_m > 0.0 && f.max_range_m <= p.max_valid_range_m;
  m.max_range_m = max_ok ? f.max_range_m : 50.0;
  m.roll_rad = state.roll_rad;
  m.closest_echo_m = m.max_range_m;
  if (!m.fresh || !max_ok) {
    m.fresh = m.fresh && max_ok;
    return m;  // nothing of a stale or broken frame reaches the logic
  }
  m.fls_configuration = f.fls_configuration == static_cast<int8_t>(FlsConfiguration::kHorizontal)
                            ? FlsConfiguration::kHorizontal
                            : FlsConfiguration::kVertical;
  const bool config_ok = f.fls_configuration == 0 || f.fls_configuration == 1;
  auto val = [&](const RawRange& r) {
    return validate_range(r, f.max_range_m, p.max_valid_range_m);
  };
  m.vertical_altimeter = val(f.vertical_altimeter);
  m.forward_altimeter = val(f.forward_altimeter);
  m.sss_port = val(f.sss_port);
  m.sss_starboard = val(f.sss_starboard);

  const Eigen::Matrix3d rbn =
      math::rotation_body_to_ned(state.roll_rad, state.pitch_rad, state.yaw_rad);
  const Eigen::Vector3d mount(p.fls_mount_body_m[0], p.fls_mount_body_m[1], p.fls_mount_body_m[2]);
  const Eigen::Vector3d heading(std::cos(state.yaw_rad), std::sin(state.yaw_rad), 0.0);
  for (int i = 0; i < kFlsBeams; ++i) {
    FlsPoint& pt = m.fls[i];
    const double ang = f.fls_beam_angle_rad[i];
    if (!config_ok || !std::isfinite(ang) || std::abs(ang) > 1.6) continue;
    pt.elevation_rad = ang;
    const Range r = val(f.fls[i]);
    if (!r.valid) continue;
    pt.valid = true;
    pt.echo = r.echo;
    pt.range_m = r.range_m;
    pt.elevation_rad = ang;
    // Beam direction in the body frame: vertical fan in x-z (elevation positive up, so z
    // negative), horizontal fan in x-y (bearing positive starboard).
    const Eigen::Vector3d dir_b = m.fls_configuration == FlsConfiguration::kVertical
                                      ? Eigen::Vector3d(std::cos(ang), 0.0, -std::sin(ang))
                                      : Eigen::Vector3d(std::cos(ang), std::sin(ang), 0.0);
    pt.ned_rel_m = rbn * (mount + r.range_m * dir_b);  // eq. 4.3.3 for a point on the beam
    pt.forward_m = pt.ned_rel_m.dot(heading);
    pt.depth_m = state.depth_m + pt.ned_rel_m.z();
    pt.ice_depth_m = pt.depth_m;
    if (m.fls_configuration == FlsConfiguration::kVertical && p.fls_beam_across_rad > 0.0) {
      // Upward NED component of the body direction (cos el cos az, cos el sin az, -sin el):
      // A cos az + B sin az + const, largest at az = atan2(B, A) or at an edge of the beam.
      const double h = 0.5 * p.fls_beam_across_rad;
      const double a = -rbn(2, 0) * std::cos(ang), b = -rbn(2, 1) * std::cos(ang);
      const double star = std::atan2(b, a);
      double best_az = 0.0, best_up = -1e300;
      for (double az : {-h, h, std::abs(star) <= h ? star : 0.0}) {
        const double up = a * std::cos(az) + b * std::sin(az);
        if (up > best_up) best_up = up, best_az = az;
      }
      const Eigen::Vector3d up_b(std::cos(ang) * std::cos(best_az),
                                 std::cos(ang) * std::sin(best_az), -std::sin(ang));
      pt.ice_depth_m = state.depth_m + (rbn * (mount + r.range_m * up_b)).z();
    }
    ++m.valid_fls_beams;
  }
  m.usable = static_cast<double>(m.valid_fls_beams) >=
             p.sonar_min_valid_fls_fraction * static_cast<double>(kFlsBeams);
  double closest = m.max_range_m;
  for (const Range* r :
       {&m.vertical_altimeter, &m.forward_altimeter, &m.sss_port, &m.sss_starboard})
    if (r->echo) closest = std::min(closest, r->range_m);
  for (const FlsPoint& pt : m.fls)
    if (pt.echo) closest = std::min(closest, pt.range_m);
  m.closest_echo_m = closest;
  return m;
}

}  // namespace auvsil::cas
