#include "auvsil/plant/faults.hpp"

#include <cmath>

namespace auvsil::plant {

int ActuatorFaults::target_index(const std::string& t) {
  if (t == "fin_top") return 0;
  if (t == "fin_bottom") return 1;
  if (t == "fin_port") return 2;
  if (t == "fin_starboard") return 3;
  if (t == "propeller") return 4;
  return -1;
}

bool ActuatorFaults::apply(const std::string& target, int kind, double value, double start_s,
                           double duration_s) {
  const int i = target_index(target);
  if (i < 0 || kind < 0 || kind > 5 || !std::isfinite(value) || !std::isfinite(duration_s)) {
    return false;
  }
  ActuatorFault f;
  f.kind = static_cast<FaultKind>(kind);
  f.value = value;
  f.until_s = duration_s > 0.0 ? start_s + duration_s : 0.0;
  f_[static_cast<size_t>(i)] = f;
  return true;
}

ActuatorCommand ActuatorFaults::filter(const ActuatorCommand& cmd, const PlantState& actual,
                                       double t_s) {
  ActuatorCommand out = cmd;
  for (size_t i = 0; i < 5; ++i) {
    ActuatorFault& f = f_[i];
    if (f.kind != FaultKind::kNone && f.until_s > 0.0 && t_s >= f.until_s) f = ActuatorFault{};
    if (f.kind == FaultKind::kNone || f.kind == FaultKind::kNoise) continue;
    double& c = i < 4 ? out.fin_rad[i] : out.propeller_rps;
    const double held = i < 4 ? actual.fin_rad[i] : 0.0;
    switch (f.kind) {
      case FaultKind::kDropout:
        c = held;
        break;
      case FaultKind::kStuck:
        c = f.value;
        break;
      case FaultKind::kBias:
        c += f.value;
        break;
      case FaultKind::kScale:
        c *= f.value;
        break;
      default:
        break;
    }
  }
  return out;
}

bool ActuatorFaults::any_active() const {
  for (const auto& f : f_) {
    if (f.kind != FaultKind::kNone) return true;
  }
  return false;
}

}  // namespace auvsil::plant
