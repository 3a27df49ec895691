#include "auvsil/gnc/ains.hpp"

#include <cmath>
#include <stdexcept>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "auvsil/math/rotation.hpp"

namespace auvsil::gnc {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& a) {
  Eigen::Matrix3d s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

// Euler angle rates -> angular velocity about the NED axes, for R = Rz(psi) Ry(theta) Rx(phi):
// omega_ned = E [phi' theta' psi']', E = [Rz Ry e_x, Rz e_y, e_z]. A small global rotation
// dtheta changes the Euler angles by E^-1 dtheta.
Eigen::Matrix3d euler_rate_to_ned(double pitch_rad, double yaw_rad) {
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  Eigen::Matrix3d e;
  e << cy * cp, -sy, 0.0, sy * cp, cy, 0.0, -sp, 0.0, 1.0;
  return e;
}

void check_config(const AinsConfig& c) {
  const auto& s = c.sensors;
  const double v[] = {
      s.gyro_arw_rad_per_sqrt_s,  s.gyro_bias_sigma_radps,     s.gyro_bias_rw_radps_per_sqrt_s,
      s.accel_vrw_mps_per_sqrt_s, s.accel_bias_sigma_mps2,     s.accel_bias_rw_mps2_per_sqrt_s,
      s.dvl_scale_sigma,          s.depth_bias_sigma_m,        s.heading_bias_sigma_rad,
      c.initial_position_sigma_m, c.initial_velocity_sigma_mps};
  for (double x : v)
    if (!std::isfinite(x) || x < 0.0)
      throw std::invalid_argument("ains: every noise figure must be finite and >= 0");
  const double pos[] = {
      s.dvl_noise_sigma_mps,     s.depth_noise_sigma_m, s.roll_pitch_noise_sigma_rad,
      s.heading_noise_sigma_rad, c.gravity_mps2,        c.gate_chi2_per_dof,
      c.gate_lockout_s,          c.max_imu_gap_s};
  for (double x : pos)
    if (!std::isfinite(x) || x <= 0.0)
      throw std::invalid_argument(
          "ains: measurement noise, gravity, gate and IMU gap must be finite and > 0");
  if (!s.dvl_position_body_m.allFinite())
    throw std::invalid_argument("ains: DVL position must be finite");
}

}  // namespace

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi) {
  const double a = phi.norm();
  if (a < 1e-12) return Eigen::Matrix3d::Identity() + skew(phi);
  return Eigen::AngleAxisd(a, phi / a).toRotationMatrix();
}

Eigen::Vector3d attitude_error_ned(const Eigen::Matrix3d& r_true, const Eigen::Matrix3d& r_est) {
  const Eigen::AngleAxisd d(r_true * r_est.transpose());
  return d.angle() * d.axis();
}

Ains::Ains(const AinsConfig& cfg) : cfg_(cfg) {
  check_config(cfg_);
}

void Ains::initialise(double t_s, const Eigen::Vector3d& position_ned_m,
                      const Eigen::Vector3d& velocity_ned_mps, const Eigen::Vector3d& euler_rad,
                      bool from_sensors) {
  const auto& s = cfg_.sensors;
  x_ = AinsState{};
  x_.t_s = t_s;
  x_.position_ned_m = position_ned_m;
  x_.velocity_ned_mps = velocity_ned_mps;
  x_.rotation_body_to_ned = math::rotation_body_to_ned(euler_rad.x(), euler_rad.y(), euler_rad.z());
  p_.setZero();
  for (int i = 0; i < kAidingSources; ++i) {
    gated_since_s_[i] = -1.0;
    accepted_s_[i] = t_s;
  }
  const auto i3 = Eigen::Matrix3d::Identity();
  const double sp = cfg_.initial_position_sigma_m, sv = cfg_.initial_velocity_sigma_mps;
  p_.block<3, 3>(kPos, kPos) = sp * sp * i3;
  p_.block<3, 3>(kVel, kVel) = sv * sv * i3;
  p_.block<3, 3>(kGyroBias, kGyroBias) = s.gyro_bias_sigma_radps * s.gyro_bias_sigma_radps * i3;
  p_.block<3, 3>(kAccelBias, kAccelBias) = s.accel_bias_sigma_mps2 * s.accel_bias_sigma_mps2 * i3;
  p_(kDvlScale, kDvlScale) = s.dvl_scale_sigma * s.dvl_scale_sigma;
  p_(kHeadingBias, kHeadingBias) = s.heading_bias_sigma_rad * s.heading_bias_sigma_rad;
  p_(kDepthBias, kDepthBias) = s.depth_bias_sigma_m * s.depth_bias_sigma_m;
  p_.block<3, 3>(kGyroScale, kGyroScale) = s.gyro_scale_sigma * s.gyro_scale_sigma * i3;
  p_.block<3, 3>(kAccelScale, kAccelScale) = s.accel_scale_sigma * s.accel_scale_sigma * i3;
  omega_.setZero();
  force_ = x_.rotation_body_to_ned.transpose() * Eigen::Vector3d(0.0, 0.0, -cfg_.gravity_mps2);
  initialised_ = true;
  if (!from_sensors) {  // the launch pose
    const double sa = cfg_.initial_attitude_sigma_rad;
    p_.block<3, 3>(kAtt, kAtt) = sa * sa * i3;
    return;
  }
  // The depth comes from the depth sensor: its bias is in the initial depth, with opposite sign.
  const double bd2 = s.depth_bias_sigma_m * s.depth_bias_sigma_m;
  p_(kPos + 2, kPos + 2) += bd2;
  p_(kPos + 2, kDepthBias) = p_(kDepthBias, kPos + 2) = -bd2;
  // Attitude from one reading of the attitude sensor: Euler errors mapped to NED rotations.
  const Eigen::Matrix3d e = euler_rate_to_ned(euler_rad.y(), euler_rad.z());
  Eigen::Matrix3d euler_cov = Eigen::Matrix3d::Zero();
  euler_cov(0, 0) = euler_cov(1, 1) = s.roll_pitch_noise_sigma_rad * s.roll_pitch_noise_sigma_rad;
  euler_cov(2, 2) = s.heading_noise_sigma_rad * s.heading_noise_sigma_rad +
                    s.heading_bias_sigma_rad * s.heading_bias_sigma_rad;
  p_.block<3, 3>(kAtt, kAtt) = e * euler_cov * e.transpose();
  // heading error = -(heading bias + noise): correlated with the bias state.
  const Eigen::Vector3d c = e.col(2) * (-s.heading_bias_sigma_rad * s.heading_bias_sigma_rad);
  p_.block<3, 1>(kAtt, kHeadingBias) = c;
  p_.block<1, 3>(kHeadingBias, kAtt) = c.transpose();
}

bool Ains::propagate(const Eigen::Vector3d& rate_m, const Eigen::Vector3d& force_m, double dt) {
  if (!initialised_ || !rate_m.allFinite() || !force_m.allFinite() || !std::isfinite(dt) ||
      dt <= 0.0 || dt > cfg_.max_imu_gap_s)
    return false;
  const auto& s = cfg_.sensors;
  const Eigen::Vector3d w =
      (rate_m - x_.gyro_bias_radps).cwiseQuotient(Eigen::Vector3d::Ones() + x_.gyro_scale);
  const Eigen::Vector3d f =
      (force_m - x_.accel_bias_mps2).cwiseQuotient(Eigen::Vector3d::Ones() + x_.accel_scale);
  const Eigen::Matrix3d r0 = x_.rotation_body_to_ned;
  // Strapdown: attitude at the sample's middle for the specific force (constant rate and
  // acceleration over the sample).
  const Eigen::Matrix3d r_mid = r0 * so3_exp(0.5 * dt * w);
  const Eigen::Vector3d a = r_mid * f + Eigen::Vector3d(0.0, 0.0, cfg_.gravity_mps2);
  x_.position_ned_m += x_.velocity_ned_mps * dt + 0.5 * a * dt * dt;
  x_.velocity_ned_mps += a * dt;
  x_.rotation_body_to_ned = r0 * so3_exp(dt * w);
  if (++steps_ % 100 == 0) {  // keep R orthonormal against rounding
    const Eigen::Quaterniond q(x_.rotation_body_to_ned);
    x_.rotation_body_to_ned = q.normalized().toRotationMatrix();
  }
  x_.t_s += dt;
  omega_ = w;
  force_ = f;
  // Error-state transition Phi = I + F dt + (F dt)^2 / 2.
  AinsMatrix fm = AinsMatrix::Zero();
  fm.block<3, 3>(kPos, kVel).setIdentity();
  fm.block<3, 3>(kVel, kAtt) = -skew(r_mid * f);
  fm.block<3, 3>(kVel, kAccelBias) = -r_mid;
  fm.block<3, 3>(kAtt, kGyroBias) = -r_mid;
  fm.block<3, 3>(kVel, kAccelScale) = -r_mid * f.asDiagonal();
  fm.block<3, 3>(kAtt, kGyroScale) = -r_mid * w.asDiagonal();
  const AinsMatrix fdt = fm * dt;
  const AinsMatrix phi = AinsMatrix::Identity() + fdt + 0.5 * fdt * fdt;
  // White noise densities (isotropic, so the same in NED and body axes).
  AinsMatrix q = AinsMatrix::Zero();
  const auto i3 = Eigen::Matrix3d::Identity();
  q.block<3, 3>(kVel, kVel) = s.accel_vrw_mps_per_sqrt_s * s.accel_vrw_mps_per_sqrt_s * dt * i3;
  q.block<3, 3>(kAtt, kAtt) = s.gyro_arw_rad_per_sqrt_s * s.gyro_arw_rad_per_sqrt_s * dt * i3;
  q.block<3, 3>(kGyroBias, kGyroBias) =
      s.gyro_bias_rw_radps_per_sqrt_s * s.gyro_bias_rw_radps_per_sqrt_s * dt * i3;
  q.block<3, 3>(kAccelBias, kAccelBias) =
      s.accel_bias_rw_mps2_per_sqrt_s * s.accel_bias_rw_mps2_per_sqrt_s * dt * i3;
  // The velocity noise integrates into position within the step.
  q.block<3, 3>(kPos, kPos) = q.block<3, 3>(kVel, kVel) * dt * dt / 3.0;
  q.block<3, 3>(kPos, kVel) = q.block<3, 3>(kVel, kVel) * dt / 2.0;
  q.block<3, 3>(kVel, kPos) = q.block<3, 3>(kPos, kVel);
  p_ = phi * p_ * phi.transpose() + q;
  p_ = 0.5 * (p_ + p_.transpose());
  return true;
}

template <int M>
AidingResult Ains::update(AidingSource src, const Eigen::Matrix<double, M, 1>& y,
                          const Eigen::Matrix<double, M, kAinsStates>& h,
                          const Eigen::Matrix<double, M, M>& r) {
  const int i = static_cast<int>(src);
  Eigen::Matrix<double, M, M> s_inv = (h * p_ * h.transpose() + r).inverse();
  last_nis_ = y.dot(s_inv * y);
  if (!std::isfinite(last_nis_)) return AidingResult::kBadInput;
  if (last_nis_ > cfg_.gate_chi2_per_dof * M) {
    if (gated_since_s_[i] < 0.0) gated_since_s_[i] = x_.t_s;
    if (x_.t_s - gated_since_s_[i] < cfg_.gate_lockout_s) return AidingResult::kGated;
    reopen<M>(src, y, h);  // locked out: the filter, not the sensor, is likely wrong
    s_inv = (h * p_ * h.transpose() + r).inverse();
    if (y.dot(s_inv * y) > cfg_.gate_chi2_per_dof * M) return AidingResult::kGated;
  }
  gated_since_s_[i] = -1.0;
  accepted_s_[i] = x_.t_s;
  const Eigen::Matrix<double, kAinsStates, M> k = p_ * h.transpose() * s_inv;
  // Joseph form: stays symmetric positive definite with the wide range of variances here.
  const AinsMatrix ikh = AinsMatrix::Identity() - k * h;
  p_ = ikh * p_ * ikh.transpose() + k * r * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose());
  inject(k * y);
  return AidingResult::kAccepted;
}

// Gate lockout of one source: the error that explains its innovation, with twice its size as
// the new 1-sigma of the states the source observes, and of the bias that would have built
// that error up since the source's last accepted update (innovation / elapsed time).
template <int M>
void Ains::reopen(AidingSource src, const Eigen::Matrix<double, M, 1>& y,
                  const Eigen::Matrix<double, M, kAinsStates>& h) {
  const double since_s = std::max(x_.t_s - accepted_s_[static_cast<int>(src)], cfg_.gate_lockout_s);
  const auto add = [&](int at, int n, double sigma) {
    for (int j = 0; j < n; ++j) p_(at + j, at + j) += sigma * sigma;
  };
  if constexpr (M == 3) {
    if (src == AidingSource::kAttitude) {  // dtheta = H_att^-1 y (Euler -> NED rotation)
      const double e = 2.0 * (h.template block<3, 3>(0, kAtt).inverse() * y).norm();
      add(kAtt, 3, e);
      add(kGyroBias, 3, e / since_s);
    } else {  // DVL: a body velocity error, from velocity or accelerometer bias
      const double e = 2.0 * y.norm();
      add(kVel, 3, e);
      add(kAccelBias, 3, e / since_s);
    }
  } else {  // depth: the DVL's vertical velocity holds the depth, so the sensor's bias
    add(kDepthBias, 1, 2.0 * y.norm());
  }
  ++gate_resets_[static_cast<int>(src)];
}

void Ains::inject(const AinsVector& dx) {
  x_.position_ned_m += dx.segment<3>(kPos);
  x_.velocity_ned_mps += dx.segment<3>(kVel);
  x_.rotation_body_to_ned = so3_exp(dx.segment<3>(kAtt)) * x_.rotation_body_to_ned;
  x_.gyro_bias_radps += dx.segment<3>(kGyroBias);
  x_.accel_bias_mps2 += dx.segment<3>(kAccelBias);
  x_.dvl_scale += dx(kDvlScale);
  x_.heading_bias_rad += dx(kHeadingBias);
  x_.depth_bias_m += dx(kDepthBias);
  x_.gyro_scale += dx.segment<3>(kGyroScale);
  x_.accel_scale += dx.segment<3>(kAccelScale);
  // The reset Jacobian of a global angular error is the identity to first order.
}

AidingResult Ains::update_dvl(const Eigen::Vector3d& z) {
  if (!initialised_ || !z.allFinite() || z.cwiseAbs().maxCoeff() > 20.0)
    return AidingResult::kBadInput;
  const auto& s = cfg_.sensors;
  const Eigen::Matrix3d rt = x_.rotation_body_to_ned.transpose();
  const Eigen::Vector3d& l = s.dvl_position_body_m;
  const Eigen::Vector3d v_dvl = rt * x_.velocity_ned_mps + omega_.cross(l);
  const double k = 1.0 + x_.dvl_scale;
  Eigen::Matrix<double, 3, kAinsStates> h = Eigen::Matrix<double, 3, kAinsStates>::Zero();
  h.block<3, 3>(0, kVel) = k * rt;
  h.block<3, 3>(0, kAtt) = k * rt * skew(x_.velocity_ned_mps);
  h.block<3, 3>(0, kGyroBias) = k * skew(l);
  h.block<3, 3>(0, kGyroScale) = k * skew(l) * omega_.asDiagonal();
  h.block<3, 1>(0, kDvlScale) = v_dvl;
  const Eigen::Matrix3d r =
      s.dvl_noise_sigma_mps * s.dvl_noise_sigma_mps * Eigen::Matrix3d::Identity();
  return update<3>(AidingSource::kDvl, z - k * v_dvl, h, r);
}

AidingResult Ains::update_depth(double z) {
  if (!initialised_ || !std::isfinite(z) || std::fabs(z) > 1e5) return AidingResult::kBadInput;
  Eigen::Matrix<double, 1, kAinsStates> h = Eigen::Matrix<double, 1, kAinsStates>::Zero();
  h(0, kPos + 2) = 1.0;
  h(0, kDepthBias) = 1.0;
  Eigen::Matrix<double, 1, 1> y, r;
  y(0) = z - (x_.position_ned_m.z() + x_.depth_bias_m);
  r(0) = cfg_.sensors.depth_noise_sigma_m * cfg_.sensors.depth_noise_sigma_m;
  return update<1>(AidingSource::kDepth, y, h, r);
}

AidingResult Ains::update_attitude(double roll, double pitch, double heading) {
  if (!initialised_ || !std::isfinite(roll) || !std::isfinite(pitch) || !std::isfinite(heading) ||
      std::fabs(pitch) > 1.5)
    return AidingResult::kBadInput;
  const auto& s = cfg_.sensors;
  const Eigen::Vector3d eu = math::euler_from_rotation(x_.rotation_body_to_ned);
  Eigen::Matrix<double, 3, kAinsStates> h = Eigen::Matrix<double, 3, kAinsStates>::Zero();
  h.block<3, 3>(0, kAtt) = euler_rate_to_ned(eu.y(), eu.z()).inverse();
  h(2, kHeadingBias) = 1.0;
  Eigen::Vector3d y(math::wrap_pi(roll - eu.x()), pitch - eu.y(),
                    math::wrap_pi(heading - (eu.z() + x_.heading_bias_rad)));
  Eigen::Matrix3d r = Eigen::Matrix3d::Zero();
  r(0, 0) = r(1, 1) = s.roll_pitch_noise_sigma_rad * s.roll_pitch_noise_sigma_rad;
  r(2, 2) = s.heading_noise_sigma_rad * s.heading_noise_sigma_rad;
  return update<3>(AidingSource::kAttitude, y, h, r);
}

NavState Ains::nav_state(double ahead_s) const {
  const double dt = std::max(0.0, ahead_s);
  const Eigen::Matrix3d r_mid = x_.rotation_body_to_ned * so3_exp(0.5 * dt * omega_);
  const Eigen::Vector3d a = r_mid * force_ + Eigen::Vector3d(0.0, 0.0, cfg_.gravity_mps2);
  const Eigen::Vector3d p = x_.position_ned_m + x_.velocity_ned_mps * dt + 0.5 * a * dt * dt;
  const Eigen::Vector3d v = x_.velocity_ned_mps + a * dt;
  const Eigen::Matrix3d r = x_.rotation_body_to_ned * so3_exp(dt * omega_);
  const Eigen::Vector3d eu = math::euler_from_rotation(r);
  const Eigen::Vector3d vb = r.transpose() * v;
  NavState n;
  n.t_s = x_.t_s + dt;
  n.north_m = p.x();
  n.east_m = p.y();
  n.depth_m = p.z();
  n.roll_rad = eu.x();
  n.pitch_rad = eu.y();
  n.yaw_rad = eu.z();
  n.u_mps = vb.x();
  n.v_mps = vb.y();
  n.w_mps = vb.z();
  n.p_radps = omega_.x();
  n.q_radps = omega_.y();
  n.r_radps = omega_.z();
  return n;
}

}  // namespace auvsil::gnc
