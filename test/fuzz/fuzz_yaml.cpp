// Fuzz target: every YAML loader of the C++ side. The first byte chooses the loader, the rest
// is the file:
//   0 vehicle (config/vehicle/*.yaml, config/gnc/design_model.yaml: vehicle::parse_vehicle,
//     then the design-model loader)
//   1 sonar (config/sensors/sonar.yaml, also the mounts loader)   2 navigation sensors
//   (config/sensors/navigation.yaml) 3 gnc (config/gnc/gnc.yaml)              4 cas
//   (config/cas/cas.yaml) 5 scenario (config/scenarios/*.yaml), then every node configured on it as
//   auvsil_host does
//     (grids from config/scenarios/terrain, the per-process override blocks, the waypoint checks)
//   6 plant open-loop inputs (auvsil_plant --open-loop)
// Fault scripts are read by the Python tools only (auvsil.faults --spec; property tests in
// test/python/test_reader_properties.py); the C++ side reads their fault logs (fuzz_fault_log).
// A loader may only refuse with an exception whose message names a file (ConfigError, or the
// CAS's ParamError); a crash, a hang or a sanitizer report is a finding.
#include <map>
#include <memory>
#include <vector>

#include "auvsil/cas/cas_node.hpp"
#include "auvsil/cas/params_yaml.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/gnc/gnc_config.hpp"
#include "auvsil/gnc/gnc_node.hpp"
#include "auvsil/plant/open_loop_file.hpp"
#include "auvsil/plant/plant_node.hpp"
#include "auvsil/runtime/errors.hpp"
#include "auvsil/sensors/nav_sensors_node.hpp"
#include "auvsil/sensors/sonar_config.hpp"
#include "auvsil/sensors/sonar_node.hpp"
#include "auvsil/vehicle/nav_sensors_config.hpp"
#include "auvsil/vehicle/params_yaml.hpp"
#include "auvsil/vehicle/sonar_mounts.hpp"
#include "fuzz_common.hpp"

namespace {

using namespace auvsil;

void configure_nodes(const std::string& scenario_path) {
  const config::Scenario sc = config::load_scenario(scenario_path);
  const std::string config_dir = fuzz::source_dir() + "/config";
  const std::map<std::string, std::string> args = {
      {"scenario", scenario_path}, {"config_dir", config_dir}, {"config-dir", config_dir}};
  const gnc::NavigationMode nav = gnc::navigation_mode_for(sc, config_dir);
  std::vector<std::unique_ptr<runtime::NodeBase>> nodes;
  nodes.push_back(plant::make_plant_node());
  nodes.push_back(sensors::make_sonar_node());
  nodes.push_back(sensors::make_nav_sensors_node());
  nodes.push_back(gnc::make_gnc_node(!sc.cas.enabled, nav));
  nodes.push_back(cas::make_cas_node());
  for (auto& n : nodes) n->configure(args);
}

void load(uint8_t which, const std::string& path) {
  switch (which % 7) {
    case 0: {
      const config::Node root = config::Node::load_file(path);
      (void)vehicle::parse_vehicle(root);
      (void)vehicle::load_design_model(path);
      break;
    }
    case 1:
      (void)sensors::load_sonar_config(path);
      (void)vehicle::load_sonar_mounts(path);
      break;
    case 2:
      (void)vehicle::load_nav_sensor_spec(path);
      break;
    case 3:
      (void)gnc::load_gnc_config(path);
      break;
    case 4:
      (void)cas::load_params(path, "");
      break;
    case 5:
      configure_nodes(path);
      break;
    case 6:
      (void)plant::load_open_loop_inputs(path);
      break;
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // Scenarios name their grids relative to their folder: terrain/<name>.asc.
  std::error_code ec;
  std::filesystem::create_directory_symlink(fuzz::source_dir() + "/config/scenarios/terrain",
                                            fuzz::scratch_dir() / "terrain", ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const std::string path = fuzz::write_scratch("fuzz.yaml", data + 1, size - 1);
  try {
    load(data[0], path);
  } catch (const std::exception& e) {
    // ConfigError, or the CAS's ParamError (both end the process with exit 2 and the message);
    // either way the message must name the file.
    const std::string what = e.what();
    if (what.find(".yaml") == std::string::npos && what.find(".asc") == std::string::npos)
      fuzz::fuzz_fail(std::string("a refusal that names no file (") + typeid(e).name() +
                      "): " + what);
  }
  return 0;
}
