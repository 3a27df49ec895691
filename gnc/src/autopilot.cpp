#include "auvsil/gnc/autopilot.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "auvsil/math/riccati.hpp"
#include "auvsil/math/rotation.hpp"

namespace auvsil::gnc {
namespace {

bool finite_state(const NavState& s) {
  const double v[] = {s.roll_rad, s.pitch_rad, s.yaw_rad, s.u_mps,   s.v_mps,
                      s.w_mps,    s.p_radps,   s.q_radps, s.r_radps, s.propeller_rps};
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

template <int N>
Eigen::Matrix<double, N, N> diag(const std::array<double, N>& d, const char* what) {
  Eigen::Matrix<double, N, N> m = Eigen::Matrix<double, N, N>::Zero();
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(d[i]) || d[i] < 0.0)
      throw std::invalid_argument(std::string("autopilot: ") + what + " weights must be >= 0");
    m(i, i) = d[i];
  }
  return m;
}

// Euler-angle rates [phi' theta' psi'] from body rates (eq. 3.2.11, lower block).
Eigen::Vector3d euler_rates(const NavState& s) {
  const double th = std::clamp(s.pitch_rad, -1.48, 1.48);
  const double sp = std::sin(s.roll_rad), cp = std::cos(s.roll_rad);
  const double t = std::tan(th), c = std::cos(th);
  return {s.p_radps + (sp * s.q_radps + cp * s.r_radps) * t, cp * s.q_radps - sp * s.r_radps,
          (sp * s.q_radps + cp * s.r_radps) / c};
}

}  // namespace

AutopilotKind autopilot_kind_from_string(const std::string& s) {
  if (s == "lq_rudder") return AutopilotKind::kLqRudder;
  if (s == "lq_torque_alloc") return AutopilotKind::kLqTorqueAlloc;
  if (s == "lq_integral_roll") return AutopilotKind::kLqIntegralRoll;
  if (s == "feedback_linearization") return AutopilotKind::kFeedbackLinearization;
  throw std::invalid_argument("unknown autopilot '" + s +
                              "' (lq_rudder | lq_torque_alloc | lq_integral_roll | "
                              "feedback_linearization)");
}

std::string to_string(AutopilotKind k) {
  switch (k) {
    case AutopilotKind::kLqRudder:
      return "lq_rudder";
    case AutopilotKind::kLqTorqueAlloc:
      return "lq_torque_alloc";
    case AutopilotKind::kLqIntegralRoll:
      return "lq_integral_roll";
    case AutopilotKind::kFeedbackLinearization:
      return "feedback_linearization";
  }
  return "?";
}

Autopilot::Autopilot(const AutopilotConfig& cfg, const VehicleAutopilotParams& vehicle)
    : cfg_(cfg), veh_(vehicle), model_(build_linear_model(vehicle)) {
  if (!(cfg_.pitch_limit_rad > 0.0 && cfg_.pitch_limit_rad <= 1.4))
    throw std::invalid_argument("autopilot: pitch limit must be in (0, 80 deg]");
  if (!(cfg_.min_schedule_speed_mps > 0.0))
    throw std::invalid_argument("autopilot: min_schedule_speed_mps must be > 0");
  if (!(cfg_.max_schedule_speed_mps > cfg_.min_schedule_speed_mps) ||
      !std::isfinite(cfg_.max_schedule_speed_mps))
    throw std::invalid_argument(
        "autopilot: max_schedule_speed_mps must be > min_schedule_speed_mps");
  if (!(cfg_.rudder_r > 0.0) || !(cfg_.fl_roll_r > 0.0))
    throw std::invalid_argument("autopilot: R weights must be > 0");
  // 5.3: torque LQ on eq. 5.1.11.
  const Eigen::Matrix<double, 6, 6> Qt = diag<6>(cfg_.torque_q, "torque_q");
  Eigen::Matrix3d Rt = diag<3>(cfg_.torque_r, "torque_r");
  if (Rt.diagonal().minCoeff() <= 0.0)
    throw std::invalid_argument("autopilot: torque_r must be > 0");
  {
    // R relative to the fins' authority at u0 (Bryson's rule): R_i = r_i / tau_max_i^2.
    const FinAllocator fa(veh_.fin_moment_per_rad_u2 * (veh_.u0_mps * veh_.u0_mps),
                          veh_.fin_max_rad);
    tau_max_ << (fa.yaw_pair().roll_gain + fa.pitch_pair().roll_gain) * veh_.fin_max_rad,
        fa.pitch_pair().axis_gain * veh_.fin_max_rad, fa.yaw_pair().axis_gain * veh_.fin_max_rad;
    for (int i = 0; i < 3; ++i) Rt(i, i) /= tau_max_(i) * tau_max_(i);
  }
  k_torque_ = math::lqr(model_.A, model_.B_torque, Qt, Rt).K;
  // 5.2: fin LQ on eq. 5.2.1, R = rudder_r I (eq. 5.2.6).
  const Eigen::Matrix<double, 6, 6> Qr = diag<6>(cfg_.rudder_q, "rudder_q");
  k_rudder_ = math::lqr(model_.A, model_.B_fin, Qr, cfg_.rudder_r * Eigen::Matrix4d::Identity()).K;
  // 5.4: integrated roll (eq. 5.4.1).
  Eigen::Matrix<double, 7, 7> Ai;
  Eigen::Matrix<double, 7, 3> Bi;
  build_integral_roll_model(model_, Ai, Bi);
  Eigen::Matrix<double, 7, 7> Qi = Eigen::Matrix<double, 7, 7>::Zero();
  Qi.topLeftCorner<6, 6>() = Qt;
  if (!(cfg_.integral_roll_q >= 0.0))
    throw std::invalid_argument("autopilot: integral_roll_q >= 0");
  Qi(6, 6) = cfg_.integral_roll_q;
  k_integral_ = math::lqr(Ai, Bi, Qi, Rt).K;
  // 5.5: roll acceleration design on phi'' = a (eq. 5.5.3, 5.5.10).
  Eigen::Matrix2d Af;
  Af << 0, 0, 1, 0;  // states [phi' phi]
  const Eigen::Vector2d Bf(1.0, 0.0);
  const Eigen::Matrix2d Qf = diag<2>(cfg_.fl_roll_q, "fl_roll_q");
  const auto fl = math::lqr(Af, Bf, Qf, Eigen::Matrix<double, 1, 1>::Constant(cfg_.fl_roll_r));
  k_fl_ = fl.K.transpose();
  roll_model_ = [this](const NavState& s, double vdot) { return default_roll_rest(s, vdot); };
  last_alloc_.torque_nm.setZero();
}

void Autopilot::set_kind(AutopilotKind k) {
  if (k != cfg_.kind) {
    cfg_.kind = k;
    roll_integral_ = 0.0;
  }
}

void Autopilot::reset() {
  have_prev_ = false;
  roll_integral_ = 0.0;
  vdot_f_ = wdot_f_ = 0.0;
  last_fins_ = {};
  last_prop_ = 0.0;
}

double Autopilot::propeller_torque_nm(double n_rps, double u_mps) const {
  // eq. 3.2.16
  return veh_.prop_q_nn * n_rps * std::abs(n_rps) - veh_.prop_q_nu * std::abs(n_rps) * u_mps;
}

double Autopilot::default_roll_rest(const NavState& s, double vdot_mps2) const {
  const double coriolis = (veh_.yaw_inertia_kgm2 - veh_.pitch_inertia_kgm2) * s.q_radps * s.r_radps;
  const double coupling =
      -veh_.mass_kg * veh_.zg_m * (vdot_mps2 + s.u_mps * s.r_radps - s.w_mps * s.p_radps);
  const double damping =
      veh_.roll_damping_nms * (std::abs(s.u_mps) / veh_.u0_mps) * s.p_radps;  // K_up |u| p
  const double restoring = veh_.zg_w_nm * std::cos(s.pitch_rad) * std::sin(s.roll_rad);
  return coriolis + coupling + damping + restoring - propeller_torque_nm(s.propeller_rps, s.u_mps);
}

std::array<double, 4> Autopilot::rate_limit(const std::array<double, 4>& fins, double dt_s) {
  std::array<double, 4> out = fins;
  for (int i = 0; i < 4; ++i) {
    double f = std::clamp(fins[i], -veh_.fin_max_rad, veh_.fin_max_rad);
    if (veh_.fin_rate_max_radps > 0.0) {
      const double step = veh_.fin_rate_max_radps * dt_s;
      f = std::clamp(f, last_fins_[i] - step, last_fins_[i] + step);
    }
    out[i] = f;
  }
  return out;
}

PitchLoop Autopilot::pitch_loop() const {
  // Effective pitch-torque gains of the active design (eq. 7.1.4).
  Eigen::Matrix<double, 3, 6> k = k_torque_;
  if (cfg_.kind == AutopilotKind::kLqRudder)
    k = veh_.fin_moment_per_rad_u2 * (veh_.u0_mps * veh_.u0_mps) * k_rudder_;
  else if (cfg_.kind == AutopilotKind::kLqIntegralRoll)
    k = k_integral_.leftCols<6>();
  PitchLoop pl;
  pl.kp_nm_per_rad = k(1, 4);
  pl.kd_nms_per_rad = k(1, 1);
  pl.inertia_kgm2 = veh_.pitch_inertia_kgm2;
  pl.damping_nms = veh_.pitch_damping_nms;
  pl.zg_w_nm = veh_.zg_w_nm;
  // s^2 + (d + Kd)/I s + (zgW + Kp)/I
  const double a = (pl.damping_nms + pl.kd_nms_per_rad) / pl.inertia_kgm2;
  const double b = (pl.zg_w_nm + pl.kp_nm_per_rad) / pl.inertia_kgm2;
  const double disc = a * a - 4.0 * b;
  pl.slowest_pole_real = disc >= 0.0 ? (-a + std::sqrt(disc)) / 2.0 : -a / 2.0;
  return pl;
}

ActuatorDemand Autopilot::step(const NavState& s, const AttitudeRef& ref_in, double dt_s) {
  ActuatorDemand out;
  out.fin_rad = last_fins_;
  out.propeller_rps = last_prop_;
  if (!finite_state(s) || !(dt_s > 0.0) || !std::isfinite(dt_s)) return out;
  if (!have_prev_) {
    // Rate limits count from the fins' actual positions.
    for (int i = 0; i < 4; ++i) last_fins_[i] = std::isfinite(s.fin_rad[i]) ? s.fin_rad[i] : 0.0;
  }
  AttitudeRef ref = ref_in;
  if (!std::isfinite(ref.roll_rad)) ref.roll_rad = 0.0;
  if (!std::isfinite(ref.pitch_rad)) ref.pitch_rad = 0.0;
  if (!std::isfinite(ref.yaw_rad)) ref.yaw_rad = yaw_unwrapped_;
  if (!std::isfinite(ref.speed_mps)) ref.speed_mps = 0.0;

  // Unwrapped heading (counts 360 deg crossings).
  yaw_unwrapped_ = have_prev_ ? math::unwrap_near(s.yaw_rad, yaw_unwrapped_) : s.yaw_rad;
  const double theta_d = std::clamp(ref.pitch_rad, -cfg_.pitch_limit_rad, cfg_.pitch_limit_rad);
  const Eigen::Vector3d rates = cfg_.euler_rate_derivative
                                    ? euler_rates(s)
                                    : Eigen::Vector3d(s.p_radps, s.q_radps, s.r_radps);
  Eigen::Matrix<double, 6, 1> x;
  x << rates, s.roll_rad - ref.roll_rad, s.pitch_rad - theta_d,
      std::clamp(yaw_unwrapped_ - ref.yaw_rad, -cfg_.yaw_error_limit_rad, cfg_.yaw_error_limit_rad);

  // Accelerations by filtered finite differences (feedback linearisation).
  const double wterm = rates(0) - s.p_radps;  // phi' - p = (s_phi q + c_phi r) t_theta
  if (have_prev_) {
    const double a = dt_s / (cfg_.fl_accel_filter_s + dt_s);
    vdot_f_ += a * ((s.v_mps - prev_v_) / dt_s - vdot_f_);
    wdot_f_ += a * ((wterm - prev_wterm_) / dt_s - wdot_f_);
  }
  prev_v_ = s.v_mps;
  prev_wterm_ = wterm;

  // The speed the fin gains are scheduled on stays inside the envelope the fins work in: a
  // speed estimate far out of it (a diverged navigation, a damaged message) made the fin moment
  // matrix infinite, and the allocation threw.
  const double u_abs = std::isfinite(s.u_mps) ? std::abs(s.u_mps) : veh_.u0_mps;
  const double u_sched =
      cfg_.schedule_fins_with_speed
          ? std::clamp(u_abs, cfg_.min_schedule_speed_mps, cfg_.max_schedule_speed_mps)
          : veh_.u0_mps;
  std::array<double, 4> fins{};
  if (cfg_.kind == AutopilotKind::kLqRudder) {
    // eq. 5.2.3
    const Eigen::Vector4d d = -k_rudder_ * x;
    for (int i = 0; i < 4; ++i) fins[i] = d(i);
    Eigen::Vector4d dc;
    for (int i = 0; i < 4; ++i) dc(i) = std::clamp(d(i), -veh_.fin_max_rad, veh_.fin_max_rad);
    last_torque_ = veh_.fin_moment_per_rad_u2 * (u_sched * u_sched) * dc;
    last_alloc_ = AllocationResult{};
    last_alloc_.torque_nm = last_torque_;
  } else {
    Eigen::Vector3d tau = -k_torque_ * x;
    if (cfg_.kind == AutopilotKind::kLqIntegralRoll) {
      Eigen::Matrix<double, 7, 1> xi;
      xi << x, roll_integral_;
      tau = -k_integral_ * xi;
    } else if (cfg_.kind == AutopilotKind::kFeedbackLinearization) {
      // eq. 5.5.10 roll: a_phi = -Kd phi' - Kp phi~ ; eq. 5.5.9 (roll row): p' = a_phi - d/dt(phi'
      // - p)
      const double a_phi = -k_fl_(0) * rates(0) - k_fl_(1) * (s.roll_rad - ref.roll_rad);
      const double pdot_cmd = a_phi - wdot_f_;
      // eq. 5.5.5 roll row with eq. 5.5.11: fin roll torque = I p' + rest - Q
      tau(0) = veh_.roll_inertia_kgm2 * pdot_cmd + roll_model_(s, vdot_f_);
    }
    const FinAllocator alloc(veh_.fin_moment_per_rad_u2 * (u_sched * u_sched), veh_.fin_max_rad);
    last_alloc_ = alloc.allocate(tau, ref.priority);
    fins = last_alloc_.fin_rad;
    last_torque_ = tau;
    if (cfg_.kind == AutopilotKind::kLqIntegralRoll) {
      // Conditional integration: hold the integral while roll cannot be applied.
      if (!last_alloc_.roll_limited)
        roll_integral_ = std::clamp(roll_integral_ + (s.roll_rad - ref.roll_rad) * dt_s,
                                    -cfg_.integral_roll_limit_rads, cfg_.integral_roll_limit_rads);
    }
  }
  out.fin_rad = rate_limit(fins, dt_s);
  out.propeller_rps =
      std::clamp(ref.speed_mps * cfg_.propeller_rps_per_mps, 0.0, cfg_.propeller_max_rps);
  last_fins_ = out.fin_rad;
  last_prop_ = out.propeller_rps;
  have_prev_ = true;
  return out;
}

}  // namespace auvsil::gnc
