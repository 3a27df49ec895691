#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "auvsil/config/scenario.hpp"
#include "auvsil/runtime/bus.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/lockstep.hpp"

namespace auvsil::runtime {

const std::map<std::string, std::string>& lcm_type_docs();  // generated from lcmtypes/

namespace {

volatile std::sig_atomic_t g_signal = 0;
void on_signal(int sig) {
  g_signal = sig;
}

std::string default_url() {
  if (const char* env = std::getenv("AUVSIL_LCM_URL")) return env;
  return "udpm://239.255.76.67:7667?ttl=0";
}

std::vector<OptionSpec> common_options() {
  return {
      {"url", "URL",
       "LCM bus (default $AUVSIL_LCM_URL or udpm://239.255.76.67:7667?ttl=0; ttl>0 refused)"},
      {"allow-ttl", "", "accept a udpm URL with ttl > 0 (traffic leaves the host; warns)"},
      {"scenario", "FILE", "scenario YAML (config/scenarios/NAME.yaml)"},
      {"config-dir", "DIR",
       "folder with vehicle/, sensors/, gnc/, cas/ configs (default <repo>/config)"},
      {"name", "NAME", "participant name on the bus (default: the node's own name)"},
      {"input-timeout-s", "S",
       "wall seconds to wait for a required input before failing (default 10)"},
      {"clock-timeout-s", "S", "wall seconds without SIM_CLOCK before failing (default 30)"},
      {"help", "", "print this help and exit"},
      {"interface", "", "print the channels, types, rates and units this node uses and exit"},
  };
}

std::string rate_text(double hz) {
  if (hz <= 0.0) return "sporadic";
  std::ostringstream s;
  s << hz << " Hz";
  return s.str();
}

void print_interface(const NodeBase& node, std::ostream& os) {
  os << node.name() << ": " << node.description() << "\n";
  os << "runs at " << rate_text(node.rate_hz()) << " of simulated time (lockstep on SIM_CLOCK)\n";
  auto specs = node.interface();
  specs.insert(specs.begin(), {kClockChannel, "sim_clock_t", true, 0.0, Need::kLatest,
                               "lockstep ticks from the clock master"});
  const bool faults = std::any_of(specs.begin(), specs.end(), [](const ChannelSpec& c) {
    return c.channel == "FAULTS" && c.subscribe;
  });
  if (faults) {
    specs.insert(specs.begin() + 1,
                 {kSilentChannel, "sim_silent_t", true, 0.0, Need::kLatest,
                  "null messages of a silenced node: its withheld stamps are not waited for"});
    specs.push_back({kSilentChannel, "sim_silent_t", false, 0.0, Need::kLatest,
                     "null messages while this node is silenced by a node:NAME fault"});
  }
  specs.push_back({kJoinChannel, "node_join_t", false, 0.0, Need::kLatest,
                   "announces this participant until tick 0 (control bus: port + 1)"});
  specs.push_back({kAckChannel, "tick_ack_t", false, node.rate_hz(), Need::kLatest,
                   "acknowledges each computed tick (control bus: port + 1)"});
  for (bool sub : {true, false}) {
    os << (sub ? "\nsubscribes:\n" : "\npublishes:\n");
    for (const auto& c : specs) {
      if (c.subscribe != sub) continue;
      char line[256];
      std::snprintf(line, sizeof line, "  %-16s %-17s %-9s %-9s ", c.channel.c_str(),
                    c.type.c_str(), rate_text(c.rate_hz).c_str(),
                    sub ? (c.need == Need::kRequired ? "required" : "latest") : "");
      os << line << c.what << "\n";
    }
  }
  os << "\ntypes (package auvsil; units and frames per field):\n";
  std::vector<std::string> seen;
  for (const auto& c : specs) {
    if (std::find(seen.begin(), seen.end(), c.type) != seen.end()) continue;
    seen.push_back(c.type);
    os << "\n" << lcm_type_doc(c.type);
  }
}

}  // namespace

std::string lcm_type_doc(const std::string& type) {
  const auto& docs = lcm_type_docs();
  auto it = docs.find(type);
  return it == docs.end() ? "" : it->second;
}

int run_node_main(int argc, char** argv, const NodeFactory& factory) {
  std::unique_ptr<NodeBase> node = factory();
  const std::string program = argc > 0 ? argv[0] : node->name();
  std::vector<OptionSpec> specs = common_options();
  for (const auto& [opt, help] : node->options()) {
    std::string key = opt, value;
    if (key.rfind("--", 0) == 0) key = key.substr(2);
    if (auto sp = key.find(' '); sp != std::string::npos) {
      value = key.substr(sp + 1);
      key = key.substr(0, sp);
    }
    specs.push_back({key, value, help});
  }
  const std::string usage =
      usage_text(program, "[--url URL] [--scenario FILE] [options]",
                 node->description() +
                     "\nIt waits for ticks from the clock master (auvsil_clock) on the bus; "
                     "tools/sil.sh starts everything for a run.",
                 specs);
  std::map<std::string, std::string> args;
  try {
    args = parse_args(argc, argv, specs);
  } catch (const ConfigError& e) {
    std::cerr << program << ": " << e.what() << "\n\n" << usage;
    return 2;
  }
  if (arg_flag(args, "help")) {
    std::cout << usage;
    return 0;
  }
  if (arg_flag(args, "interface")) {
    print_interface(*node, std::cout);
    return 0;
  }
  DriverOptions dopt;
  std::string url;
  try {
    url = arg_text(args, "url", default_url());
    accept_bus_url(node->name(), url, arg_flag(args, "allow-ttl"));
    dopt.input_timeout_s = arg_number(args, "input-timeout-s", 10.0, 0.01, 3600.0);
    dopt.clock_timeout_s = arg_number(args, "clock-timeout-s", 30.0, 0.1, 3600.0);
    if (args.count("name")) node->set_name(args.at("name"));
    if (!args.count("config-dir")) args["config-dir"] = config::default_config_dir();
    args["config_dir"] = args.at("config-dir");
    node->configure(args);
  } catch (const std::exception& e) {
    std::cerr << node->name() << ": " << e.what() << "\n";
    return 2;
  }
  lcm::LCM lcm(url);
  lcm::LCM control(control_url(url));
  if (!lcm.good() || !control.good()) {
    std::cerr << node->name() << ": cannot open the LCM bus " << url << "\n";
    return 1;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  NodeDriver driver(*node, lcm, control, dopt);
  while (driver.state() == NodeDriver::State::kJoining ||
         driver.state() == NodeDriver::State::kRunning) {
    if (g_signal) {
      std::cerr << node->name() << ": stopped by signal " << g_signal << "\n";
      node->finish();
      return 0;
    }
    lcm.handleTimeout(10);
    driver.poll(WallClock::now());
  }
  return driver.state() == NodeDriver::State::kFailed ? 1 : 0;
}

}  // namespace auvsil::runtime
