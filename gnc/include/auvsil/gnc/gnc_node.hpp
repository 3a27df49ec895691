// The gnc node (library auvsil_gnc_node), for auvsil_gnc's main and for
// in-process hosts (memq://). no_cas: AUTOPILOT_REF is not subscribed and gnc's
// own guidance drives the autopilot.
#pragma once

#include <memory>

#include "auvsil/runtime/node.hpp"

namespace auvsil::gnc {
std::unique_ptr<runtime::NodeBase> make_gnc_node(bool no_cas);
}  // namespace auvsil::gnc
