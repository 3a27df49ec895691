// auvsil_faults: replays the FAULTS channel of an LCM log into a run, as a lockstep
// participant (auvsil/runtime/fault_replayer.hpp); --check and --list-targets need no bus.
#include <cstdio>
#include <iostream>

#include "auvsil/faults/faults.hpp"
#include "auvsil/runtime/fault_replayer.hpp"

int main(int argc, char** argv) {
  using namespace auvsil;
  bool check = false, list = false;
  std::string log;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--check") check = true;
    if (a == "--list-targets") list = true;
    if (a == "--log" && i + 1 < argc) log = argv[i + 1];
  }
  if (list) {
    std::cout << faults::describe_targets() << "\n";
    return 0;
  }
  if (check) {
    try {
      if (log.empty()) throw runtime::ConfigError("--check needs --log FILE");
      for (const fault_t& f : runtime::read_fault_log(log))
        std::printf("%.6f %s %s value=%g value2=%g duration_s=%g beams=%d..%d seed=%lld\n",
                    1e-6 * static_cast<double>(f.start_utime), f.target.c_str(),
                    faults::kind_name(static_cast<faults::Kind>(f.kind)), f.value, f.value2,
                    f.duration_s, f.beam_first, f.beam_last, static_cast<long long>(f.seed));
    } catch (const std::exception& e) {
      std::cerr << "auvsil_faults: " << e.what() << "\n";
      return 2;
    }
    return 0;
  }
  return runtime::run_node_main(argc, argv, [] { return runtime::make_fault_replayer(); });
}
