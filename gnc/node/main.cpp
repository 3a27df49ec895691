// auvsil_gnc: the gnc node (see auvsil/gnc/gnc_node.hpp). --no-cas is read here
// because it changes the node's inputs, which --interface prints before configure().
#include <cstring>

#include "auvsil/gnc/gnc_node.hpp"

int main(int argc, char** argv) {
  bool no_cas = false;
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--no-cas")) no_cas = true;
  return auvsil::runtime::run_node_main(argc, argv,
                                        [no_cas] { return auvsil::gnc::make_gnc_node(no_cas); });
}
