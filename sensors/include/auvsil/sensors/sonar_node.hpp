// The sonar process (auvsil_sonar): subscribes STATE_TRUTH (50 Hz, required) and
// FAULTS, publishes SONAR_RANGES and the truth-only SONAR_TRUTH at 10 Hz and FLS_IMAGE
// every 2nd step (5 Hz). Faults on the five sonars are applied to SONAR_RANGES
// (apply_faults in sonar.hpp); the FLS image shows the scene as it is.
// Config: <config-dir>/sensors/sonar.yaml, overridden by the scenario's `sonar`
// block; the world from the scenario's terrain (auvsil/world/scenario_world.hpp).
//
// Safe reactions: before the first state, or with a non-finite pose, every
// return is STATUS_INVALID (range = max range) and no image is rendered.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "auvsil/config/scenario.hpp"
#include "auvsil/runtime/node.hpp"
#include "auvsil/sensors/sonar_config.hpp"

namespace auvsil::sensors {

std::unique_ptr<runtime::NodeBase> make_sonar_node();

// Loads sonar.yaml from config_dir and applies the scenario's `sonar` block;
// seeds noise and speckle from the scenario seed. Shared by node and one-shot mode.
SonarFileConfig load_for_scenario(const std::string& config_dir, const config::Scenario& scenario);

}  // namespace auvsil::sensors
