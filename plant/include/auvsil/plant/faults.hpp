// Actuator faults (fault_t on FAULTS, targets fin_top, fin_bottom, fin_port,
// fin_starboard, propeller) applied to the actuator command before the servos:
//   DROPOUT: the actuator stops where it is (fin holds its angle; propeller command 0)
//   STUCK:   the actuator goes to `value` and stays [rad or rev/s]
//   BIAS:    command + value;   SCALE: command * value;   NOISE: ignored for actuators
//   CLEAR:   back to normal.    duration_s > 0 ends the fault after that time.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "auvsil/plant/plant.hpp"

namespace auvsil::plant {

enum class FaultKind { kNone = 0, kDropout = 1, kStuck = 2, kBias = 3, kNoise = 4, kScale = 5 };

struct ActuatorFault {
  FaultKind kind = FaultKind::kNone;
  double value = 0.0;
  double until_s = 0.0;  // 0 = until cleared
};

class ActuatorFaults {
 public:
  // Index 0..3 = fins, 4 = propeller; returns -1 for a target the plant does not own.
  static int target_index(const std::string& target);
  // kind as in fault_t (KIND_CLEAR = 0 clears). Returns false for an unknown kind.
  bool apply(const std::string& target, int kind, double value, double start_s, double duration_s);
  // The command as the faulty actuators execute it at time t_s.
  ActuatorCommand filter(const ActuatorCommand& cmd, const PlantState& actual, double t_s);
  bool any_active() const;
  const std::array<ActuatorFault, 5>& faults() const { return f_; }

 private:
  std::array<ActuatorFault, 5> f_{};
};

}  // namespace auvsil::plant
