// LCM bus URLs. Every run has its own udpm group and port so parallel runs and
// tests never hear each other; traffic never leaves the host (ttl=0).
#pragma once

#include <string>

namespace auvsil::runtime {

// Throws ConfigError for a udpm URL with ttl > 0 or a malformed URL; memq://
// and file-less providers pass.
void check_bus_url(const std::string& url);

// The run's control bus for SIM_JOIN/SIM_ACK: the same udpm group on port + 1
// (memq:// stays memq://).
std::string control_url(const std::string& url);

// A fresh isolated URL: udpm://239.255.76.N:PORT?ttl=0 with N and PORT drawn at random.
std::string random_bus_url();

}  // namespace auvsil::runtime
