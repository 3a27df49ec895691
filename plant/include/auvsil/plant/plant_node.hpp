// The plant node (binary auvsil_plant): ACTUATOR_CMD (required, 50 Hz) and FAULTS in;
// STATE_TRUTH every step (50 Hz) and CLEARANCE_TRUTH every 5th step (10 Hz) out.
// configure() args: config_dir, optional scenario (start, current, terrain, seed, plant
// override block), optional vehicle (a vehicle file instead of CONFIG_DIR/vehicle/...).
#pragma once

#include <cstdint>
#include <memory>

#include "auvsil/runtime/node.hpp"

namespace auvsil::plant {

// Counters the node keeps (for tests and the end-of-run report).
struct PlantNodeCounters {
  uint64_t rejected_commands = 0;  // commands with NaN/inf/out-of-range values
  uint64_t stale_steps = 0;        // steps run with a command older than stale_command_s
  uint64_t faults_accepted = 0;    // actuator faults scheduled
  uint64_t faults_rejected = 0;    // faults refused by faults::check
  uint64_t faulted_steps = 0;      // steps with an actuator fault active
};

std::unique_ptr<runtime::NodeBase> make_plant_node();
// The counters of a node made by make_plant_node().
PlantNodeCounters plant_node_counters(const runtime::NodeBase& node);
int run_plant_node(int argc, char** argv);

}  // namespace auvsil::plant
