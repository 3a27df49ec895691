#include "auvsil/plant/plant.hpp"

#include <algorithm>
#include <cmath>

#include "auvsil/math/rotation.hpp"

namespace auvsil::plant {

Eigen::Vector3d PlantState::euler() const {
  return math::euler_from_rotation(R_nb());
}

PlantState make_state(const Eigen::Vector3d& pos, double roll, double pitch, double yaw,
                      const Vector6d& nu) {
  PlantState s;
  s.pos_ned_m = pos;
  s.q_nb = math::quaternion_from_euler(roll, pitch, yaw).normalized();
  s.nu = nu;
  return s;
}

Eigen::Vector2d launch_error_m(double sigma_m, uint64_t seed) {
  if (!(sigma_m > 0.0)) return Eigen::Vector2d::Zero();
  std::mt19937_64 rng(seed ^ 0x4c41554e4348ull);  // "LAUNCH"
  std::normal_distribution<double> n(0.0, sigma_m);
  const double north = n(rng);
  return {north, n(rng)};
}

std::array<double, 4> servo_step(const VehicleParams& p, const std::array<double, 4>& actual,
                                 const std::array<double, 4>& cmd, double dt) {
  std::array<double, 4> out{};
  const double max_move = p.fin_rate_limit_radps * dt;
  for (int i = 0; i < 4; ++i) {
    const double target = std::clamp(cmd[i], -p.fin_max_rad, p.fin_max_rad);   // saturation
    out[i] = actual[i] + std::clamp(target - actual[i], -max_move, max_move);  // rate limit
  }
  return out;
}

double propeller_step(const VehicleParams& p, double actual, double cmd, double dt) {
  const double target = std::clamp(cmd, -p.propeller_max_rps, p.propeller_max_rps);
  const double max_move = p.propeller_rate_limit_rps2 * dt;
  return actual + std::clamp(target - actual, -max_move, max_move);
}

bool command_valid(const VehicleParams& p, const ActuatorCommand& cmd, std::string* why) {
  static const char* kNames[4] = {"top", "bottom", "port", "starboard"};
  for (int i = 0; i < 4; ++i) {
    const double d = cmd.fin_rad[i];
    if (!std::isfinite(d) || std::abs(d) > p.fin_max_rad + 1e-6) {
      if (why) {
        *why = std::string("fin_cmd_rad[") + std::to_string(i) + "] (" + kNames[i] +
               ") = " + std::to_string(d) + " outside [-" + std::to_string(p.fin_max_rad) + ", " +
               std::to_string(p.fin_max_rad) + "]";
      }
      return false;
    }
  }
  const double n = cmd.propeller_rps;
  if (!std::isfinite(n) || n < 0.0 || n > p.propeller_max_rps) {
    if (why) {
      *why = "propeller_cmd_rps = " + std::to_string(n) + " outside [0, " +
             std::to_string(p.propeller_max_rps) + "]";
    }
    return false;
  }
  return true;
}

Plant::Plant(const VehicleParams& p, uint64_t seed, ModelTerms terms)
    : model_(p, terms), rng_(seed) {
  reset(PlantState{});
}

void Plant::reset(const PlantState& s) {
  s_ = s;
  s_.q_nb.normalize();
  x_.head<3>() = s_.pos_ned_m;
  x_(3) = s_.q_nb.w();
  x_(4) = s_.q_nb.x();
  x_(5) = s_.q_nb.y();
  x_(6) = s_.q_nb.z();
  x_.tail<6>() = s_.nu;
  mean_current_ = s_.current_ned_mps.head<2>();
  carry_s_ = 0.0;
}

void Plant::set_mean_current(double north_mps, double east_mps) {
  mean_current_ = {north_mps, east_mps};
  if (params().current_time_constant_s <= 0.0) s_.current_ned_mps = {north_mps, east_mps, 0.0};
}

void Plant::step(const ActuatorCommand& cmd) {
  const VehicleParams& p = params();
  const double h = p.step_s;
  // Actuators move first and are held over the step.
  s_.fin_rad = servo_step(p, s_.fin_rad, cmd.fin_rad, h);
  s_.propeller_rps = propeller_step(p, s_.propeller_rps, cmd.propeller_rps, h);
  // Current: exact discretisation of dV = -(V - mean)/T dt + noise, stationary std sigma.
  if (p.current_time_constant_s > 0.0) {
    const double a = std::exp(-h / p.current_time_constant_s);
    const double b = p.current_sigma_mps * std::sqrt(1.0 - a * a);
    for (int i = 0; i < 2; ++i) {
      s_.current_ned_mps(i) =
          mean_current_(i) + a * (s_.current_ned_mps(i) - mean_current_(i)) + b * normal_(rng_);
    }
    s_.current_ned_mps(2) = 0.0;
  } else {
    s_.current_ned_mps = {mean_current_(0), mean_current_(1), 0.0};
  }
  StepInputs in;
  in.fin_rad = s_.fin_rad;
  in.propeller_rps = s_.propeller_rps;
  in.current_ned_mps = s_.current_ned_mps;
  model_.rk4_step(x_, in, h);
  s_.pos_ned_m = x_.head<3>();
  s_.q_nb = Eigen::Quaterniond(x_(3), x_(4), x_(5), x_(6));
  s_.nu = x_.tail<6>();
  s_.t_s += h;
}

int Plant::advance(const ActuatorCommand& cmd, double duration_s) {
  const double h = params().step_s;
  carry_s_ += duration_s;
  const int n = static_cast<int>(std::floor(carry_s_ / h + 1e-9));
  for (int i = 0; i < n; ++i) step(cmd);
  carry_s_ -= n * h;
  if (std::abs(carry_s_) < 1e-12) carry_s_ = 0.0;
  return n;
}

}  // namespace auvsil::plant
