#pragma once

#include <stdexcept>

namespace auvsil::runtime {

// A bad configuration, scenario, terrain file or command-line value. The
// message names the file, the key and the allowed range.
struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

}  // namespace auvsil::runtime
