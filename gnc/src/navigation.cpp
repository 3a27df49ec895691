#include "auvsil/gnc/navigation.hpp"

#include <cmath>
#include <stdexcept>

#include "auvsil/math/rotation.hpp"

namespace auvsil::gnc {
namespace {
void check(const NavErrorSpec& s, bool nonneg) {
  const double v[] = {s.position_m, s.depth_m, s.attitude_rad, s.velocity_mps, s.rate_radps};
  for (double x : v)
    if (!std::isfinite(x) || (nonneg && x < 0.0))
      throw std::invalid_argument("navigation: noise must be finite and >= 0, bias finite");
}
bool zero(const NavErrorSpec& s) {
  return s.position_m == 0.0 && s.depth_m == 0.0 && s.attitude_rad == 0.0 &&
         s.velocity_mps == 0.0 && s.rate_radps == 0.0;
}
}  // namespace

IdealNavigation::IdealNavigation(const NavigationConfig& cfg, uint64_t seed)
    : cfg_(cfg), rng_(seed), noiseless_(zero(cfg.noise_std) && zero(cfg.bias)) {
  check(cfg_.noise_std, true);
  check(cfg_.bias, false);
}

double IdealNavigation::n(double std) {
  return std > 0.0 ? std * unit_(rng_) : 0.0;
}

NavState IdealNavigation::estimate(const NavState& truth) {
  if (noiseless_) return truth;
  NavState e = truth;
  const auto& sd = cfg_.noise_std;
  const auto& b = cfg_.bias;
  // A fixed draw order keeps runs with the same seed identical.
  e.north_m += b.position_m + n(sd.position_m);
  e.east_m += b.position_m + n(sd.position_m);
  e.depth_m += b.depth_m + n(sd.depth_m);
  e.roll_rad = math::wrap_pi(e.roll_rad + b.attitude_rad + n(sd.attitude_rad));
  e.pitch_rad += b.attitude_rad + n(sd.attitude_rad);
  e.yaw_rad = math::wrap_pi(e.yaw_rad + b.attitude_rad + n(sd.attitude_rad));
  e.u_mps += b.velocity_mps + n(sd.velocity_mps);
  e.v_mps += b.velocity_mps + n(sd.velocity_mps);
  e.w_mps += b.velocity_mps + n(sd.velocity_mps);
  e.p_radps += b.rate_radps + n(sd.rate_radps);
  e.q_radps += b.rate_radps + n(sd.rate_radps);
  e.r_radps += b.rate_radps + n(sd.rate_radps);
  return e;
}

NavState NavigationFaults::apply(const faults::Schedule& schedule, int64_t t_us,
                                 const NavState& estimate) {
  NavState e = estimate;
  for (const char* target : {"nav_position", "nav_heading", "nav_depth"}) {
    for (const faults::Fault* f : schedule.active(target, t_us)) {
      const double since_s = 1e-6 * static_cast<double>(t_us - f->start_us);
      const double k = f->kind == faults::Kind::kDrift ? since_s : 1.0;  // bias: a step
      if (f->target == "nav_position") {
        e.north_m += k * f->value;
        e.east_m += k * f->value2;
      } else if (f->target == "nav_heading") {
        e.yaw_rad = math::wrap_pi(e.yaw_rad + k * f->value);
      } else {
        e.depth_m += k * f->value;
      }
    }
  }
  frozen_ = !schedule.active("nav", t_us).empty();  // kind freeze is the only one on "nav"
  if (frozen_ && have_held_) {
    NavState h = held_;
    h.t_s = estimate.t_s;
    return h;
  }
  held_ = e;
  have_held_ = true;
  return e;
}

bool FrozenEstimateDetector::update(double t, const NavState& e) {
  const bool same = e.north_m == n_ && e.east_m == e_ && e.depth_m == d_;
  since_s_ = same && std::fabs(e.u_mps) >= min_speed_ ? (since_s_ < 0.0 ? t : since_s_) : -1.0;
  n_ = e.north_m, e_ = e.east_m, d_ = e.depth_m;
  return since_s_ >= 0.0 && t - since_s_ >= after_s_;
}

}  // namespace auvsil::gnc
