// The fault replayer (auvsil_faults, and inside auvsil_host): a lockstep participant that
// publishes the FAULTS of a fault log (python -m auvsil.faults) into the run. Every fault is
// checked (faults::check) when the log is read: a bad target, kind or value stops the run
// before it starts. A fault starting at t is published at the last tick at or before
// t - 1 s (tick 0 when t < 1 s), with its start in start_utime, so every node holds it
// before its window opens.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "auvsil/fault_t.hpp"
#include "auvsil/faults/faults.hpp"
#include "auvsil/runtime/node.hpp"

namespace auvsil::runtime {

// A fault_t as the fault model's Fault, and why it is refused ("" = applicable): an
// unknown kind, or what faults::check says.
faults::Fault fault_from_message(const fault_t& m);
std::string fault_refusal(const fault_t& m);

// The FAULTS events of a log, checked, in start order. Throws ConfigError naming the event.
std::vector<fault_t> read_fault_log(const std::string& path);

// Participant "faults"; configure() takes --log FILE.
std::unique_ptr<NodeBase> make_fault_replayer();

}  // namespace auvsil::runtime
