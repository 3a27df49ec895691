// The CAS node (GUIDANCE, SONAR_RANGES, STATE_EST in; AUTOPILOT_REF, CAS_STATUS out at
// 10 Hz), for the auvsil_cas binary and the single-process host.
#pragma once

#include <memory>

#include "auvsil/runtime/node.hpp"

namespace auvsil::cas {

std::unique_ptr<runtime::NodeBase> make_cas_node();

}  // namespace auvsil::cas
