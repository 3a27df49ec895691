// auvsil_cas: the collision avoidance node (see auvsil/cas/cas_node.hpp).
#include "auvsil/cas/cas_node.hpp"

int main(int argc, char** argv) {
  return auvsil::runtime::run_node_main(argc, argv, [] { return auvsil::cas::make_cas_node(); });
}
