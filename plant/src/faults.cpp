#include "auvsil/plant/faults.hpp"

#include <algorithm>
#include <cmath>

namespace auvsil::plant {

namespace {
constexpr const char* kTargets[5] = {"fin_top", "fin_bottom", "fin_port", "fin_starboard",
                                     "propeller"};
}

int ActuatorFaults::target_index(const std::string& t) {
  for (int i = 0; i < 5; ++i)
    if (t == kTargets[i]) return i;
  return -1;
}

ActuatorCommand ActuatorFaults::filter(const faults::Schedule& schedule, int64_t t_us,
                                       const ActuatorCommand& cmd, const PlantState& actual,
                                       double dt_s) {
  using faults::Kind;
  ActuatorCommand out = cmd;
  active_mask_ = 0;
  for (size_t i = 0; i < 5; ++i) {
    double& c = i < 4 ? out.fin_rad[i] : out.propeller_rps;
    bool slew = false;
    for (const faults::Fault* f : schedule.active(kTargets[i], t_us)) {
      active_mask_ |= 1u << i;
      switch (f->kind) {
        case Kind::kDropout:
          c = i < 4 ? actual.fin_rad[i] : 0.0;
          break;
        case Kind::kStuck:
          c = f->value;
          break;
        case Kind::kBias:
          c += f->value;
          break;
        case Kind::kScale:
          c *= f->value;
          break;
        case Kind::kNoise:
          c += f->value * faults::standard_normal(f->seed, static_cast<uint64_t>(t_us), i);
          break;
        case Kind::kRateLimit:
          if (i < 4) {
            if (!slewing_[i]) slewed_rad_[i] = actual.fin_rad[i];  // start from where it is
            const double step = f->value * dt_s;
            slewed_rad_[i] += std::clamp(c - slewed_rad_[i], -step, step);
            c = slewed_rad_[i];
            slew = true;
          }
          break;
        default:
          break;
      }
    }
    if (i < 4) slewing_[i] = slew;
  }
  return out;
}

}  // namespace auvsil::plant
