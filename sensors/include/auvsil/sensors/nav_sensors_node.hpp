// The navigation sensor process (auvsil_navsensors, participant "navsensors"): subscribes
// STATE_TRUTH (50 Hz, required) and FAULTS; publishes IMU (50 Hz, two 100 Hz samples each),
// DVL (5 Hz), DEPTH (10 Hz) and ATTITUDE (10 Hz). Config: <config-dir>/sensors/navigation.yaml,
// overridden by the scenario's `nav_sensors` block; seeded from the scenario's seed; the
// world (for the DVL's beams) from the scenario's terrain. tools/sil.sh and auvsil_host
// start it when the scenario's navigation is ains (docs/navigation.md).
//
// Safe reactions: before two truth states, or with a non-finite truth, every output is
// published with its invalid status (IMU STATUS_INVALID, DVL STATUS_NO_LOCK, DEPTH and
// ATTITUDE STATUS_INVALID), so no receiver waits and none uses a made-up value.
#pragma once

#include <memory>

#include "auvsil/runtime/node.hpp"

namespace auvsil::sensors {
std::unique_ptr<runtime::NodeBase> make_nav_sensors_node();
}  // namespace auvsil::sensors
