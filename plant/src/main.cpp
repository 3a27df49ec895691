// auvsil_plant: the plant node, or an open-loop run of the model without the bus:
//   auvsil_plant --open-loop INPUTS.yaml --duration S --csv OUT.csv [--vehicle FILE]
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <string>

#include "auvsil/config/scenario.hpp"
#include "auvsil/plant/open_loop.hpp"
#include "auvsil/plant/open_loop_file.hpp"
#include "auvsil/vehicle/params_yaml.hpp"

#ifdef AUVSIL_PLANT_NODE
#include "auvsil/plant/plant_node.hpp"
#endif

namespace {

int open_loop_main(int argc, char** argv) {
  std::map<std::string, std::string> a;
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0) {
      std::cerr << "auvsil_plant: unexpected argument '" << k << "'\n";
      return 2;
    }
    k = k.substr(2);
    if (i + 1 >= argc) {
      std::cerr << "auvsil_plant: --" << k << " needs a value\n";
      return 2;
    }
    a[k] = argv[++i];
  }
  for (const auto& kv : a) {
    if (kv.first != "open-loop" && kv.first != "duration" && kv.first != "csv" &&
        kv.first != "vehicle" && kv.first != "config-dir") {
      std::cerr << "auvsil_plant: unknown option --" << kv.first
                << " with --open-loop (allowed: --duration, --csv, --vehicle, --config-dir)\n";
      return 2;
    }
  }
  if (!a.count("duration") || !a.count("csv")) {
    std::cerr << "usage: auvsil_plant --open-loop INPUTS.yaml --duration S --csv OUT.csv "
                 "[--vehicle FILE | --config-dir DIR]\n";
    return 2;
  }
  double duration = 0.0;
  try {
    size_t used = 0;
    duration = std::stod(a["duration"], &used);
    if (used != a["duration"].size() || !(duration > 0.0) || duration > 1e6) throw 0;
  } catch (...) {
    std::cerr << "auvsil_plant: --duration must be a number of seconds in (0, 1e6]\n";
    return 2;
  }
  try {
    std::string vehicle = a.count("vehicle") ? a["vehicle"] : "";
    if (vehicle.empty()) {
      const std::string dir =
          a.count("config-dir") ? a["config-dir"] : auvsil::config::default_config_dir();
      vehicle = dir + "/vehicle/hugin1000.yaml";
    }
    const auto inputs = auvsil::plant::load_open_loop_inputs(a["open-loop"]);
    const auto params = auvsil::vehicle::load_vehicle(vehicle, inputs.vehicle_overrides);
    const auto samples = auvsil::plant::run_open_loop(params, inputs, duration, 0.1);
    std::ofstream os(a["csv"]);
    if (!os) {
      std::cerr << "auvsil_plant: cannot write " << a["csv"] << "\n";
      return 1;
    }
    auvsil::plant::write_csv(os, samples);
    if (!os) {
      std::cerr << "auvsil_plant: error writing " << a["csv"] << "\n";
      return 1;
    }
  } catch (const std::exception& e) {
    std::cerr << "auvsil_plant: " << e.what() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--open-loop") == 0) return open_loop_main(argc, argv);
  }
#ifdef AUVSIL_PLANT_NODE
  return auvsil::plant::run_plant_node(argc, argv);
#else
  std::cerr << "auvsil_plant: built without the node runtime/world model; only --open-loop "
               "INPUTS.yaml --duration S --csv OUT.csv is available\n";
  return 2;
#endif
}
