// auvsil_testnode: a configurable lockstep participant for runtime tests and benchmarks.
#include "auvsil/runtime/testnode.hpp"

int main(int argc, char** argv) {
  return auvsil::runtime::run_node_main(
      argc, argv, [] { return std::make_unique<auvsil::runtime::TestNode>(); });
}
