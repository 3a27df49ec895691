// Building the world of a scenario (library auvsil_world_scenario, which adds
// the config loader to auvsil_world).
//
// The scenario's `terrain` block: `bottom`, optional `ice` (paths already
// resolved by auvsil::config::load_scenario), and optionally
//   interpolation: bilinear | nearest      (default bilinear)
//   outside: extend | <elevation m>        (bottom outside the grid: edge values
//                                           extended, or a constant elevation;
//                                           default extend; ice: open water)
// A `generator` block without `bottom` must first be expanded to files by the
// Python tools (auvsil.scenario.expand_generator); the C++ side refuses it.
#pragma once

#include "auvsil/config/scenario.hpp"
#include "auvsil/world/world.hpp"

namespace auvsil::world {

// Options from the terrain block on top of `base`; throws ConfigError naming the key.
WorldOptions scenario_world_options(const config::Scenario& scenario, WorldOptions base = {});

// Loads the scenario's grids (ConfigError on a missing or malformed file).
World load_scenario_world(const config::Scenario& scenario, const WorldOptions& base = {});

}  // namespace auvsil::world
