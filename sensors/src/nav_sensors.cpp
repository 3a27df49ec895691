#include "auvsil/sensors/nav_sensors.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>

#include "auvsil/math/rotation.hpp"

namespace auvsil::sensors {
namespace {

Eigen::Matrix3d rot(const Eigen::Vector3d& euler) {
  return math::rotation_body_to_ned(euler.x(), euler.y(), euler.z());
}

// exp of a rotation vector [rad] as a matrix.
Eigen::Matrix3d expmap(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

void check_spec(const NavSensorSpec& s) {
  const double v[] = {s.imu.gyro_arw_rad_per_sqrt_s,
                      s.imu.gyro_bias_sigma_radps,
                      s.imu.gyro_bias_rw_radps_per_sqrt_s,
                      s.imu.gyro_scale_sigma,
                      s.imu.accel_vrw_mps_per_sqrt_s,
                      s.imu.accel_bias_sigma_mps2,
                      s.imu.accel_bias_rw_mps2_per_sqrt_s,
                      s.imu.accel_scale_sigma,
                      s.dvl.noise_sigma_mps,
                      s.dvl.scale_error_sigma,
                      s.dvl.ping_loss_probability,
                      s.dvl.water_track_noise_sigma_mps,
                      s.depth.noise_sigma_m,
                      s.depth.bias_sigma_m,
                      s.attitude.roll_pitch_noise_sigma_rad,
                      s.attitude.heading_noise_sigma_rad,
                      s.attitude.heading_bias_sigma_rad};
  for (double x : v)
    if (!std::isfinite(x) || x < 0.0)
      throw std::invalid_argument("navigation sensors: every error figure must be finite and >= 0");
  if (!(s.dvl.min_altitude_m >= 0.0 && s.dvl.max_altitude_m > s.dvl.min_altitude_m &&
        s.dvl.beam_angle_rad > 0.0 && s.dvl.beam_angle_rad < 1.2 && s.dvl.max_rate_radps > 0.0 &&
        s.dvl.ping_loss_probability <= 1.0 && s.dvl.position_body_m.allFinite()))
    throw std::invalid_argument("navigation sensors: DVL geometry out of range");
}

}  // namespace

bool finite(const NavTruth& t) {
  return t.position_ned_m.allFinite() && t.euler_rad.allFinite() &&
         t.velocity_body_mps.allFinite() && t.rate_body_radps.allFinite() &&
         t.current_ned_mps.allFinite() && t.position_ned_m.cwiseAbs().maxCoeff() < 1e7;
}

NavSensors::NavSensors(const NavSensorSpec& spec, uint64_t seed)
    : spec_(spec), rng_(seed), water_rng_(seed ^ 0x5741544552ull /* "WATER" */) {
  check_spec(spec_);
  // Draw order fixed: same seed, same errors.
  for (int i = 0; i < 3; ++i) err_.gyro_bias_radps[i] = spec_.imu.gyro_bias_sigma_radps * n();
  for (int i = 0; i < 3; ++i) err_.accel_bias_mps2[i] = spec_.imu.accel_bias_sigma_mps2 * n();
  for (int i = 0; i < 3; ++i) err_.gyro_scale[i] = spec_.imu.gyro_scale_sigma * n();
  for (int i = 0; i < 3; ++i) err_.accel_scale[i] = spec_.imu.accel_scale_sigma * n();
  err_.dvl_scale = spec_.dvl.scale_error_sigma * n();
  err_.depth_bias_m = spec_.depth.bias_sigma_m * n();
  err_.heading_bias_rad = spec_.attitude.heading_bias_sigma_rad * n();
}

std::array<ImuSample, 2> NavSensors::imu(const NavTruth& before, const NavTruth& after) {
  const double dt = 1e-6 * static_cast<double>(after.utime_us - before.utime_us);
  if (!(dt > 0.0)) throw std::invalid_argument("imu: the truth states must be in time order");
  const Eigen::Matrix3d r0 = rot(before.euler_rad), r1 = rot(after.euler_rad);
  // Constant body rate over the interval: the rotation from r0 to r1.
  const Eigen::AngleAxisd d(r0.transpose() * r1);
  const Eigen::Vector3d omega = d.angle() * d.axis() / dt;
  // Constant NED acceleration over the interval, minus gravity: the specific force.
  const Eigen::Vector3d a_ned =
      (r1 * after.velocity_body_mps - r0 * before.velocity_body_mps) / dt -
      Eigen::Vector3d(0.0, 0.0, kNavGravityMps2);
  const double h = 0.5 * dt;
  const auto& s = spec_.imu;
  std::array<ImuSample, 2> out;
  for (int i = 0; i < 2; ++i) {
    // Attitude at the sample's middle, as the strapdown integration takes it.
    const Eigen::Matrix3d r_mid = r0 * expmap(omega * (i + 0.5) * h);
    const Eigen::Vector3d f = r_mid.transpose() * a_ned;
    for (int k = 0; k < 3; ++k) {
      err_.gyro_bias_radps[k] += s.gyro_bias_rw_radps_per_sqrt_s * std::sqrt(h) * n();
      err_.accel_bias_mps2[k] += s.accel_bias_rw_mps2_per_sqrt_s * std::sqrt(h) * n();
    }
    ImuSample& o = out[static_cast<size_t>(i)];
    o.period_s = h;
    o.end_utime_us = before.utime_us + (after.utime_us - before.utime_us) * (i + 1) / 2;
    for (int k = 0; k < 3; ++k) {
      // White noise of a random walk of density N over a sample of length h: N / sqrt(h).
      o.angular_rate_radps[k] = (1.0 + err_.gyro_scale[k]) * omega[k] + err_.gyro_bias_radps[k] +
                                s.gyro_arw_rad_per_sqrt_s / std::sqrt(h) * n();
      o.specific_force_mps2[k] = (1.0 + err_.accel_scale[k]) * f[k] + err_.accel_bias_mps2[k] +
                                 s.accel_vrw_mps_per_sqrt_s / std::sqrt(h) * n();
    }
  }
  return out;
}

DvlReading NavSensors::dvl(const NavTruth& t, const world::World& world) {
  const auto& s = spec_.dvl;
  DvlReading r;
  r.valid_utime_us = t.utime_us;
  const Eigen::Matrix3d rbn = rot(t.euler_rad);
  const Eigen::Vector3d origin = t.position_ned_m + rbn * s.position_body_m;
  // The altitude range decides lock: the bottom straight below the DVL within
  // [min_altitude, max_altitude]. Within it, each beam must echo (within the slant range,
  // not at grazing incidence); fewer than three echoes is a dropout (a steep slope).
  const double altitude_below_m = world.bottom_depth_m(origin.x(), origin.y()) - origin.z();
  const double max_slant_m = s.max_altitude_m / std::cos(s.beam_angle_rad);
  int ok = 0;
  double altitude_sum = 0.0;
  for (int j = 0; j < 4; ++j) {
    // Janus beams at 45 + 90 j deg azimuth from the bow, beam_angle from the body z axis.
    const double az = (45.0 + 90.0 * j) * std::numbers::pi / 180.0;
    const Eigen::Vector3d dir_b(std::sin(s.beam_angle_rad) * std::cos(az),
                                std::sin(s.beam_angle_rad) * std::sin(az),
                                std::cos(s.beam_angle_rad));
    const Eigen::Vector3d dir = rbn * dir_b;
    const world::RayHit hit = world.cast_ray(origin, dir, max_slant_m);
    if (hit.kind != world::HitKind::kBottom) continue;
    const double alt = hit.range_m * std::cos(s.beam_angle_rad);
    if (alt < s.min_altitude_m) continue;
    const double incidence = std::acos(std::clamp(-dir.dot(hit.normal_ned), -1.0, 1.0));
    if (incidence > s.max_incidence_rad) continue;  // grazing on a steep slope: no echo
    ++ok;
    altitude_sum += alt;
  }
  // Draws every ping whatever happens, so the random stream does not depend on the terrain.
  const Eigen::Vector3d noise(n(), n(), n());
  const bool lost = uniform_(rng_) < s.ping_loss_probability;
  // Water track: the mount point's velocity relative to the water (the plant's current is
  // uniform, so the layer moves with it); lost with the ping, independent of bottom lock.
  const Eigen::Vector3d water_noise(unit_(water_rng_), unit_(water_rng_), unit_(water_rng_));
  const Eigen::Vector3d v_mount = t.velocity_body_mps + t.rate_body_radps.cross(s.position_body_m);
  r.water_track_valid = !lost;
  r.water_velocity_body_mps =
      (1.0 + err_.dvl_scale) * (v_mount - rbn.transpose() * t.current_ned_mps) +
      s.water_track_noise_sigma_mps * water_noise;
  r.beams_locked = ok;
  if (!(altitude_below_m >= s.min_altitude_m && altitude_below_m <= s.max_altitude_m)) {
    r.status = DvlStatus::kNoLock;
    r.beams_locked = 0;
    return r;
  }
  if (ok < 3 || lost || t.rate_body_radps.norm() > s.max_rate_radps) {
    r.status = DvlStatus::kDropout;
    return r;
  }
  r.status = DvlStatus::kBottomLock;
  r.altitude_m = altitude_sum / ok;
  // Velocity over ground of the mount point (lever arm), with scale error and ping noise.
  r.velocity_body_mps = (1.0 + err_.dvl_scale) * v_mount + s.noise_sigma_mps * noise;
  return r;
}

DepthReading NavSensors::depth(const NavTruth& t) {
  DepthReading r;
  r.valid_utime_us = t.utime_us;
  r.depth_m = t.position_ned_m.z() + err_.depth_bias_m + spec_.depth.noise_sigma_m * n();
  r.valid = true;
  return r;
}

AttitudeReading NavSensors::attitude(const NavTruth& t) {
  const auto& s = spec_.attitude;
  AttitudeReading r;
  r.valid_utime_us = t.utime_us;
  r.roll_rad = math::wrap_pi(t.euler_rad.x() + s.roll_pitch_noise_sigma_rad * n());
  r.pitch_rad = t.euler_rad.y() + s.roll_pitch_noise_sigma_rad * n();
  r.heading_rad =
      math::wrap_pi(t.euler_rad.z() + err_.heading_bias_rad + s.heading_noise_sigma_rad * n());
  r.valid = true;
  return r;
}

// ---- faults

namespace {
double draw(const faults::Fault& f, int64_t t_us, uint64_t k) {
  return faults::standard_normal(f.seed, static_cast<uint64_t>(t_us), k);
}
void vector_faults(const faults::Schedule& schedule, const char* target, int64_t t_us,
                   Eigen::Vector3d& v, uint64_t salt) {
  for (const faults::Fault* f : schedule.active(target, t_us)) {
    for (int k = 0; k < 3; ++k) {
      if (f->kind == faults::Kind::kBias) v[k] += f->value;
      if (f->kind == faults::Kind::kScale) v[k] *= f->value;
      if (f->kind == faults::Kind::kNoise) v[k] += f->value * draw(*f, t_us, salt + k);
    }
  }
}
}  // namespace

void apply_faults(const faults::Schedule& schedule, int64_t t_us, std::array<ImuSample, 2>& imu) {
  for (size_t i = 0; i < imu.size(); ++i) {
    vector_faults(schedule, "imu_gyro", t_us, imu[i].angular_rate_radps, 10 * i);
    vector_faults(schedule, "imu_accel", t_us, imu[i].specific_force_mps2, 10 * i + 5);
  }
}

void apply_faults(const faults::Schedule& schedule, int64_t t_us, DvlReading& dvl) {
  for (const faults::Fault* f : schedule.active("dvl", t_us)) {
    if (f->kind != faults::Kind::kDropout) continue;
    if (dvl.status == DvlStatus::kBottomLock) dvl.status = DvlStatus::kDropout;
    dvl.water_track_valid = false;
  }
  if (dvl.status == DvlStatus::kBottomLock)
    vector_faults(schedule, "dvl", t_us, dvl.velocity_body_mps, 0);
  if (dvl.water_track_valid) vector_faults(schedule, "dvl", t_us, dvl.water_velocity_body_mps, 3);
}

void apply_faults(const faults::Schedule& schedule, int64_t t_us, DepthReading& depth) {
  for (const faults::Fault* f : schedule.active("depth_sensor", t_us)) {
    switch (f->kind) {
      case faults::Kind::kDropout:
        depth.valid = false;
        break;
      case faults::Kind::kBias:
        depth.depth_m += f->value;
        break;
      case faults::Kind::kNoise:
        depth.depth_m += f->value * draw(*f, t_us, 0);
        break;
      case faults::Kind::kStuck:
        depth.depth_m = f->value;
        break;
      default:
        break;
    }
  }
}

void apply_faults(const faults::Schedule& schedule, int64_t t_us, AttitudeReading& att) {
  for (const faults::Fault* f : schedule.active("heading_sensor", t_us)) {
    switch (f->kind) {
      case faults::Kind::kDropout:
        att.valid = false;
        break;
      case faults::Kind::kBias:
        att.heading_rad = math::wrap_pi(att.heading_rad + f->value);
        break;
      case faults::Kind::kNoise:
        att.heading_rad = math::wrap_pi(att.heading_rad + f->value * draw(*f, t_us, 0));
        break;
      default:
        break;
    }
  }
}

}  // namespace auvsil::sensors
