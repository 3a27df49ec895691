// The gnc node (library auvsil_gnc_node), for auvsil_gnc's main and for
// in-process hosts (memq://). no_cas: AUTOPILOT_REF is not subscribed and gnc's
// own guidance drives the autopilot. navigation: where STATE_EST comes from (the inputs
// differ: STATE_TRUTH for ideal, IMU, DVL, DEPTH and ATTITUDE for ains); configure()
// refuses a scenario that asks for the other one.
#pragma once

#include <memory>

#include "auvsil/gnc/gnc_config.hpp"
#include "auvsil/runtime/node.hpp"

namespace auvsil::gnc {
std::unique_ptr<runtime::NodeBase> make_gnc_node(
    bool no_cas, NavigationMode navigation = NavigationMode::kIdeal);
// The navigation mode an auvsil_gnc command line asks for: --navigation, else the one of
// --scenario (and --config-dir); ideal when neither says (or the scenario cannot be read:
// configure() reports that).
NavigationMode navigation_mode_from_args(int argc, char** argv);
}  // namespace auvsil::gnc
