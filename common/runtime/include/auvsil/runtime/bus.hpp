// LCM bus URLs. Every run has its own udpm group and port so parallel runs and
// tests never hear each other; traffic never leaves the host (ttl=0).
#pragma once

#include <string>

namespace auvsil::runtime {

// Checks a bus URL and returns its ttl (0 for memq://). Throws ConfigError for a
// malformed URL, a provider other than udpm:// and memq://, a udpm URL without an
// explicit ttl, and a ttl above 0 unless allow_ttl.
int check_bus_url(const std::string& url, bool allow_ttl = false);

// check_bus_url for a program's --url (allow_ttl: its --allow-ttl flag); a ttl above 0 it
// lets through is announced by a warning on stderr naming the program.
int accept_bus_url(const std::string& program, const std::string& url, bool allow_ttl);

// The run's control bus for SIM_JOIN/SIM_ACK: the same udpm group on port + 1
// (memq:// stays memq://).
std::string control_url(const std::string& url);

// A fresh isolated URL: udpm://239.255.76.N:PORT?ttl=0 with N and PORT drawn at random.
std::string random_bus_url();

}  // namespace auvsil::runtime
