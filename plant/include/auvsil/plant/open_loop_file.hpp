// Open-loop inputs from a file (library auvsil_plant_files, the program side of
// `auvsil_plant --open-loop`): the plant library parses documents, this reads them.
#pragma once

#include <string>

#include "auvsil/plant/open_loop.hpp"

namespace auvsil::plant {

// Reads, parses and validates an inputs file; throws runtime::ConfigError naming file and key.
OpenLoopInputs load_open_loop_inputs(const std::string& path);

}  // namespace auvsil::plant
