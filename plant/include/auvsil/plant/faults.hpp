// Actuator faults (targets fin_top, fin_bottom, fin_port, fin_starboard, propeller;
// docs/faults.md) applied to the actuator command before the servos:
//   DROPOUT:    a fin stops where it is; the propeller is lost (0 rev/s)
//   STUCK:      the actuator goes to `value` and stays [rad or rev/s]
//   BIAS:       command + value;   SCALE: command * value (a reduced propeller: value < 1)
//   NOISE:      command + value * N(0, 1), seeded by the fault, per step and actuator
//   RATE_LIMIT: a fin's command slews at most `value` [rad/s] (a slow servo)
// Several faults on one actuator apply in the order they were injected.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "auvsil/faults/faults.hpp"
#include "auvsil/plant/plant.hpp"

namespace auvsil::plant {

class ActuatorFaults {
 public:
  // Index 0..3 = fins, 4 = propeller; -1 for a target the plant does not own.
  static int target_index(const std::string& target);
  // The command as the faulty actuators execute it at t_us over a step of dt_s.
  ActuatorCommand filter(const faults::Schedule& schedule, int64_t t_us, const ActuatorCommand& cmd,
                         const PlantState& actual, double dt_s);
  // Actuators with a fault active at the last filter() call (bit i = target_index i).
  unsigned active_mask() const { return active_mask_; }

 private:
  std::array<double, 4> slewed_rad_{};  // rate-limited fin commands
  std::array<bool, 4> slewing_{};
  unsigned active_mask_ = 0;
};

}  // namespace auvsil::plant
