// auvsil_gnc: the gnc node (see auvsil/gnc/gnc_node.hpp). --no-cas is read here
// and --navigation (or the scenario's navigation) are read here because they change the
// node's inputs, which --interface prints before configure().
#include <cstring>

#include "auvsil/gnc/gnc_node.hpp"

int main(int argc, char** argv) {
  bool no_cas = false;
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--no-cas")) no_cas = true;
  const auto mode = auvsil::gnc::navigation_mode_from_args(argc, argv);
  return auvsil::runtime::run_node_main(
      argc, argv, [no_cas, mode] { return auvsil::gnc::make_gnc_node(no_cas, mode); });
}
