#include "auvsil/plant/open_loop_file.hpp"

#include "auvsil/config/yaml.hpp"

namespace auvsil::plant {

OpenLoopInputs load_open_loop_inputs(const std::string& path) {
  const config::Node doc = config::Node::load_file(path);
  return parse_open_loop_inputs(doc.yaml(), path);
}

}  // namespace auvsil::plant
