// Aided inertial navigation (docs/navigation.md): a strapdown INS on the IMU's
// samples, corrected by an error-state (indirect) Kalman filter with the DVL's bottom-track
// velocity, the pressure depth and the attitude sensor's roll, pitch and heading.
// Flat-Earth NED frame without Earth rate (the plant's frame); gravity kNavGravityMps2.
//
// Nominal state: position p and velocity v in NED, attitude R (body -> NED), gyro and
// accelerometer biases b_g, b_a (body), DVL scale error s, heading sensor bias b_psi,
// depth sensor bias b_d, gyro and accelerometer scale errors s_g, s_a (per body axis).
// Error state (24), with R_true = (I + [dtheta x]) R_est (the attitude error a small
// rotation about the NED axes):
//   dx = [dp(3) dv(3) dtheta(3) db_g(3) db_a(3) ds db_psi db_d ds_g(3) ds_a(3)].
// The IMU measures omega_m = (1 + s_g) omega + b_g + noise (per axis), likewise f_m.
// Error dynamics (Sola, "Quaternion kinematics for the error-state Kalman filter", 2017,
// the variant with the angular error in the global frame; no Earth or transport rate):
//   dp' = dv,  dv' = -[R f x] dtheta - R (db_a + diag(f) ds_a) + w_a,
//   dtheta' = -R (db_g + diag(omega) ds_g) + w_g,
//   db_g' = w_bg, db_a' = w_ba, and constant ds, db_psi, db_d, ds_g, ds_a.
// The scale errors matter at a navigation-grade IMU's accuracy: without them the filter
// was over-confident in pitch after manoeuvres (100 ppm of gravity's share along x is
// 50 ug at 30 deg pitch, twice the accelerometer's bias stability).
// The DVL scale, the heading bias and the depth bias are not observable without position
// fixes; carried as states they make the covariance grow as the true errors do (with the
// distance travelled), which keeps the filter consistent instead of over-confident.
// Pure: no LCM, clock or files.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "auvsil/gnc/types.hpp"

namespace auvsil::gnc {

inline constexpr int kAinsStates = 24;
using AinsVector = Eigen::Matrix<double, kAinsStates, 1>;
using AinsMatrix = Eigen::Matrix<double, kAinsStates, kAinsStates>;
// Offsets of the error-state blocks.
inline constexpr int kPos = 0, kVel = 3, kAtt = 6, kGyroBias = 9, kAccelBias = 12, kDvlScale = 15,
                     kHeadingBias = 16, kDepthBias = 17, kGyroScale = 18, kAccelScale = 21;

// Sensor error figures the filter is tuned with (the datasheets'), SI.
struct AinsSensorModel {
  double gyro_arw_rad_per_sqrt_s = 0.0;
  double gyro_bias_sigma_radps = 0.0;
  double gyro_bias_rw_radps_per_sqrt_s = 0.0;
  double accel_vrw_mps_per_sqrt_s = 0.0;
  double accel_bias_sigma_mps2 = 0.0;
  double accel_bias_rw_mps2_per_sqrt_s = 0.0;
  double gyro_scale_sigma = 0.0;   // [-] per axis, constant over the run
  double accel_scale_sigma = 0.0;  // [-]
  double dvl_noise_sigma_mps = 0.005;
  double dvl_scale_sigma = 0.0;
  Eigen::Vector3d dvl_position_body_m = Eigen::Vector3d::Zero();
  double depth_noise_sigma_m = 0.01;
  double depth_bias_sigma_m = 0.0;
  double roll_pitch_noise_sigma_rad = 1e-4;
  double heading_noise_sigma_rad = 1e-3;
  double heading_bias_sigma_rad = 0.0;
};

struct AinsConfig {
  AinsSensorModel sensors;
  double gravity_mps2 = 9.80665;
  double initial_position_sigma_m = 0.5;  // the launch point (a surface fix)
  double initial_velocity_sigma_mps = 0.1;
  // Attitude uncertainty of a start from the launch pose (a surface alignment), per axis.
  double initial_attitude_sigma_rad = 0.0087;
  // Innovation gate: a measurement whose normalised innovation squared exceeds
  // gate_chi2_per_dof x its dimension is refused (counted).
  double gate_chi2_per_dof = 25.0;
  // Gate lockout: an aiding source whose every update has been refused by the gate for this
  // long while it keeps arriving is taken to show the filter's own error (a sensor fault the
  // model does not cover, e.g. a gyro bias step far beyond the datasheet's): the states it
  // observes get the variance its innovation implies, the update is taken, and the reset is
  // counted (gate_resets). Without it the filter trusts its drifting estimate for ever.
  double gate_lockout_s = 5.0;
  double max_imu_gap_s = 1.0;  // a longer gap in the IMU samples is refused, not bridged
};

// The aiding sources (gate lockout bookkeeping and counts).
enum class AidingSource : int { kDvl = 0, kDepth = 1, kAttitude = 2 };
inline constexpr int kAidingSources = 3;

struct AinsState {
  double t_s = 0.0;
  Eigen::Vector3d position_ned_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ned_mps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation_body_to_ned = Eigen::Matrix3d::Identity();
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();
  double dvl_scale = 0.0;
  double heading_bias_rad = 0.0;
  double depth_bias_m = 0.0;
  Eigen::Vector3d gyro_scale = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_scale = Eigen::Vector3d::Zero();
};

// Outcome of one aiding update.
enum class AidingResult { kAccepted, kGated, kBadInput };

class Ains {
 public:
  // Throws std::invalid_argument for a config with negative or non-finite figures.
  explicit Ains(const AinsConfig& cfg);

  bool initialised() const { return initialised_; }
  // Starts the filter at t_s with position and velocity NED and ZYX Euler angles.
  // from_sensors: the attitude is one reading of the attitude sensor and the depth one of
  // the depth sensor (their errors, bias included, are the initial errors: the covariance
  // correlates them with the bias states); otherwise the launch pose (position to
  // initial_position_sigma_m, attitude to initial_attitude_sigma_rad).
  void initialise(double t_s, const Eigen::Vector3d& position_ned_m,
                  const Eigen::Vector3d& velocity_ned_mps, const Eigen::Vector3d& euler_rad,
                  bool from_sensors = true);

  // Strapdown integration of one IMU sample over dt_s, and covariance propagation.
  // false (nothing done) for a non-finite sample or dt outside (0, max_imu_gap_s].
  bool propagate(const Eigen::Vector3d& angular_rate_radps,
                 const Eigen::Vector3d& specific_force_mps2, double dt_s);

  AidingResult update_dvl(const Eigen::Vector3d& velocity_body_mps);
  AidingResult update_depth(double depth_m);
  AidingResult update_attitude(double roll_rad, double pitch_rad, double heading_rad);

  const AinsState& state() const { return x_; }
  const AinsMatrix& covariance() const { return p_; }
  // The last IMU sample with the biases removed (body rate and specific force).
  const Eigen::Vector3d& rate_body_radps() const { return omega_; }
  // The estimate extrapolated ahead_s past state().t_s with the last corrected IMU sample
  // (the estimate is published for the tick after the last IMU sample, like the ideal one).
  NavState nav_state(double ahead_s) const;
  // Normalised innovation squared of the last update (accepted or not).
  double last_nis() const { return last_nis_; }
  // Gate lockouts resolved so far (covariance re-opened), per source and in all.
  int gate_resets(AidingSource src) const { return gate_resets_[static_cast<int>(src)]; }
  int gate_resets() const { return gate_resets_[0] + gate_resets_[1] + gate_resets_[2]; }

 private:
  template <int M>
  AidingResult update(AidingSource src, const Eigen::Matrix<double, M, 1>& innovation,
                      const Eigen::Matrix<double, M, kAinsStates>& h,
                      const Eigen::Matrix<double, M, M>& r);
  template <int M>
  void reopen(AidingSource src, const Eigen::Matrix<double, M, 1>& innovation,
              const Eigen::Matrix<double, M, kAinsStates>& h);
  void inject(const AinsVector& dx);

  AinsConfig cfg_;
  bool initialised_ = false;
  AinsState x_;
  AinsMatrix p_ = AinsMatrix::Zero();
  Eigen::Vector3d omega_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_ = Eigen::Vector3d::Zero();
  double last_nis_ = 0.0;
  int64_t steps_ = 0;
  // Per source: start of the current run of gated updates (-1: none), the last accepted
  // update's time, and the lockouts resolved.
  double gated_since_s_[kAidingSources] = {-1.0, -1.0, -1.0};
  double accepted_s_[kAidingSources] = {0.0, 0.0, 0.0};
  int gate_resets_[kAidingSources] = {0, 0, 0};
};

// Small-rotation exponential (rotation vector [rad] -> rotation matrix).
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& phi_rad);
// Attitude error about the NED axes of an estimate relative to the truth:
// R_true = exp([dtheta x]) R_est.
Eigen::Vector3d attitude_error_ned(const Eigen::Matrix3d& r_true, const Eigen::Matrix3d& r_est);

}  // namespace auvsil::gnc
