// auvsil_host: the plant, sonar, gnc and cas nodes (and navsensors when the scenario's
// navigation is ains) in one process on memq://,
// driven by the same lockstep as separate processes (for sweeps and fast tests).
// Writes the run's LCM log itself (lcm-logger cannot listen to memq://).
#include <csignal>
#include <fstream>
#include <iostream>

#include "auvsil/cas/cas_node.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/gnc/gnc_node.hpp"
#include "auvsil/plant/plant_node.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/fault_replayer.hpp"
#include "auvsil/runtime/host.hpp"
#include "auvsil/sensors/nav_sensors_node.hpp"
#include "auvsil/sensors/sonar_node.hpp"

using namespace auvsil;

namespace {
volatile std::sig_atomic_t g_signal = 0;
void on_signal(int sig) {
  g_signal = sig;
}
}  // namespace

int main(int argc, char** argv) {
  const std::vector<runtime::OptionSpec> specs = {
      {"scenario", "FILE", "scenario YAML (required)"},
      {"no-cas", "", "run without the collision avoidance system (gnc feeds its own guidance)"},
      {"log", "FILE", "write every message to this LCM log"},
      {"no-image", "", "do not render or publish FLS_IMAGE (the CAS reads ranges, not pictures)"},
      {"faults", "LOG", "replay this fault log into the run (python -m auvsil.faults)"},
      {"max-time-s", "S", "simulated time limit (default: the scenario's max_time_s)"},
      {"speed", "S", "pace simulated/wall time; 0 = as fast as possible (default 0)"},
      {"summary", "FILE", "write the run summary JSON there too"},
      {"config-dir", "DIR", "config folder (default <repo>/config)"},
      {"input-timeout-s", "S", "wall seconds a node may wait for an input (default 10)"},
      {"help", "", "print this help and exit"},
  };
  const std::string usage = runtime::usage_text(
      "auvsil_host", "--scenario FILE [--no-cas] [--no-image] [--log FILE] [options]",
      "Runs plant, sonar, gnc and cas (and navsensors when the scenario's navigation is ains) "
      "in one process on memq:// in lockstep, as fast as the "
      "machine allows, and prints a one-line JSON summary. Exit 0 when the run ended "
      "normally, 1 when it failed, 2 on bad arguments or configuration.",
      specs);
  std::map<std::string, std::string> args;
  runtime::HostOptions opt;
  bool no_cas = false;
  std::vector<std::unique_ptr<runtime::NodeBase>> nodes;
  try {
    args = runtime::parse_args(argc, argv, specs);
    if (runtime::arg_flag(args, "help")) {
      std::cout << usage;
      return 0;
    }
    if (!args.count("scenario")) throw runtime::ConfigError("--scenario FILE is required");
    const auto scenario = config::load_scenario(args.at("scenario"));
    no_cas = runtime::arg_flag(args, "no-cas") || !scenario.cas.enabled;
    opt.master.max_time_s = runtime::arg_number(args, "max-time-s", scenario.max_time_s, 0.0, 1e7);
    opt.master.speed = runtime::arg_number(args, "speed", 0.0, 0.0, 1e6);
    opt.driver.input_timeout_s = runtime::arg_number(args, "input-timeout-s", 10.0, 0.01, 3600);
    opt.log_path = runtime::arg_text(args, "log", "");
    std::map<std::string, std::string> node_args = {{"scenario", args.at("scenario")}};
    node_args["config-dir"] = runtime::arg_text(args, "config-dir", config::default_config_dir());
    node_args["config_dir"] = node_args["config-dir"];
    const gnc::NavigationMode navigation =
        gnc::navigation_mode_for(scenario, node_args["config-dir"]);
    nodes.push_back(plant::make_plant_node());
    nodes.push_back(sensors::make_sonar_node());
    if (navigation == gnc::NavigationMode::kAins) nodes.push_back(sensors::make_nav_sensors_node());
    nodes.push_back(gnc::make_gnc_node(no_cas, navigation));
    if (!no_cas) nodes.push_back(cas::make_cas_node());
    if (args.count("faults")) nodes.push_back(runtime::make_fault_replayer());
    for (auto& n : nodes) {
      auto a = node_args;
      if (n->name() == "gnc" && no_cas) a["no-cas"] = "true";
      if (n->name() == "faults") a["log"] = args.at("faults");
      if (n->name() == "sonar" && runtime::arg_flag(args, "no-image")) a["no-image"] = "true";
      n->configure(a);
    }
  } catch (const std::exception& e) {
    std::cerr << "auvsil_host: " << e.what() << "\n";
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  runtime::Host host(opt);
  for (auto& n : nodes) host.add(std::move(n));
  runtime::RunSummary summary;
  try {
    summary = host.run([] { return g_signal != 0; });
  } catch (const std::exception& e) {
    std::cerr << "auvsil_host: " << e.what() << "\n";
    return 1;
  }
  const std::string json = summary.to_json();
  std::cout << json << std::endl;
  if (args.count("summary")) std::ofstream(args.at("summary")) << json << "\n";
  return summary.status == "ended" ? 0 : 1;
}
