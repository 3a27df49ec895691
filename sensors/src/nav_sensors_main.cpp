// auvsil_navsensors: the navigation sensor node (see auvsil/sensors/nav_sensors_node.hpp).
#include "auvsil/runtime/node.hpp"
#include "auvsil/sensors/nav_sensors_node.hpp"

int main(int argc, char** argv) {
  return auvsil::runtime::run_node_main(argc, argv,
                                        [] { return auvsil::sensors::make_nav_sensors_node(); });
}
