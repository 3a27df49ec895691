// auvsil_clock: the lockstep clock master of a run (docs/design.md "Time").
#include <poll.h>

#include <cmath>
#include <csignal>
#include <fstream>
#include <iostream>
#include <sstream>

#include "auvsil/runtime/bus.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/control_socket.hpp"
#include "auvsil/runtime/lockstep.hpp"

using namespace auvsil::runtime;

namespace {
volatile std::sig_atomic_t g_signal = 0;
void on_signal(int sig) {
  g_signal = sig;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {
      {"url", "URL", "LCM bus of the run (udpm://239.255.76.N:PORT?ttl=0 or memq://)"},
      {"allow-ttl", "", "accept a udpm URL with ttl > 0 (traffic leaves the host; warns)"},
      {"participants", "A,B,..", "names of the nodes to wait for (required)"},
      {"tick-hz", "HZ", "base tick rate (default 50)"},
      {"max-time-s", "S", "simulated time limit (default 600)"},
      {"speed", "S", "lockstep pacing, simulated/wall time; 0 = as fast as possible (default 0)"},
      {"realtime", "", "real-time mode: ticks by the wall clock at speed 1, never wait for acks"},
      {"join-timeout-s", "S", "wall seconds for every participant to join (default 30)"},
      {"ack-timeout-s", "S", "wall seconds for a tick's acknowledgements (default 10)"},
      {"summary", "FILE", "write the run summary JSON there too"},
      {"help", "", "print this help and exit"},
      {"interface", "", "print the channels this process uses and exit"},
  };
  const std::string usage = usage_text(
      "auvsil_clock", "--participants A,B,.. [--url URL] [options]",
      "The clock master: waits for every participant's SIM_JOIN, publishes SIM_CLOCK ticks, "
      "waits for each due participant's SIM_ACK before the next tick (lockstep) or paces ticks "
      "by the wall clock (--realtime), and stops the run at mission end, max_time_s, a node's "
      "error or a timeout (naming the node). Prints a one-line JSON summary; exit 0 when the "
      "run ended normally, 1 when it failed, 2 on bad arguments.",
      specs);
  std::map<std::string, std::string> args;
  MasterOptions opt;
  std::string url;
  try {
    args = parse_args(argc, argv, specs);
    if (arg_flag(args, "help")) {
      std::cout << usage;
      return 0;
    }
    if (arg_flag(args, "interface")) {
      std::cout << "auvsil_clock: the lockstep clock master\n\nsubscribes:\n"
                   "  SIM_JOIN         node_join_t       sporadic  participants announcing "
                   "themselves (control bus: port+1)\n"
                   "  SIM_ACK          tick_ack_t        per tick  participants finishing a tick "
                   "(control bus: port+1)\n"
                   "\npublishes:\n"
                   "  SIM_CLOCK        sim_clock_t       per tick  ticks and the final stop\n\n"
                << lcm_type_doc("sim_clock_t") << "\n"
                << lcm_type_doc("node_join_t") << "\n"
                << lcm_type_doc("tick_ack_t");
      return 0;
    }
    url = arg_text(args, "url", "udpm://239.255.76.67:7667?ttl=0");
    accept_bus_url("auvsil_clock", url, arg_flag(args, "allow-ttl"));
    opt.participants = split(arg_text(args, "participants", ""), ',');
    if (opt.participants.empty()) throw ConfigError("--participants is required");
    const double tick_hz = arg_number(args, "tick-hz", 50.0, 1.0, 10000.0);
    opt.tick_period_us = static_cast<int64_t>(std::llround(1e6 / tick_hz));
    opt.max_time_s = arg_number(args, "max-time-s", 600.0, 0.0, 1e7);
    opt.speed = arg_number(args, "speed", 0.0, 0.0, 1e6);
    opt.realtime = arg_flag(args, "realtime");
    if (opt.realtime) opt.speed = 1.0;
    opt.join_timeout_s = arg_number(args, "join-timeout-s", 30.0, 0.1, 3600.0);
    opt.ack_timeout_s = arg_number(args, "ack-timeout-s", 10.0, 0.01, 3600.0);
  } catch (const ConfigError& e) {
    std::cerr << "auvsil_clock: " << e.what() << "\n\n" << usage;
    return 2;
  }
  // The summary is written for every run that got this far, a failed start included, so
  // the launcher can always say why a run ended (tools/sil.sh reads it).
  auto write_summary = [&](const RunSummary& summary) {
    const std::string json = summary.to_json();
    std::cout << json << std::endl;
    if (args.count("summary")) std::ofstream(args.at("summary")) << json << "\n";
  };
  auto fail_to_start = [&](const std::string& reason) {
    std::cerr << "auvsil_clock: " << reason << "\n";
    RunSummary failed;
    failed.status = "failed";
    failed.reason = reason;
    write_summary(failed);
    return 1;
  };
  lcm::LCM lcm(url);
  if (!lcm.good()) return fail_to_start("cannot open the LCM bus " + url);
  // memq:// (tests) keeps everything in liblcm; udpm reads the control bus raw.
  const bool memq = url.rfind("memq://", 0) == 0;
  std::unique_ptr<ControlSocket> control;
  try {
    if (!memq) control = std::make_unique<ControlSocket>(control_url(url));
  } catch (const ConfigError& e) {
    return fail_to_start(e.what());
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  ClockMaster master(lcm, memq ? &lcm : nullptr, opt);
  auto now = WallClock::now();
  master.poll(now);
  std::string channel;
  std::vector<uint8_t> payload;
  while (!master.done()) {
    if (memq) {
      lcm.handleTimeout(master.wait_ms(now));
    } else {
      pollfd pfd{control->fd(), POLLIN, 0};
      if (::poll(&pfd, 1, master.wait_ms(now)) > 0) {
        while (control->read(channel, payload)) {
          master.on_control_message(channel, payload.data(), static_cast<int>(payload.size()));
        }
      }
    }
    now = WallClock::now();
    if (g_signal) master.stop("interrupted by signal " + std::to_string(g_signal), "", true);
    master.poll(now);
  }
  write_summary(master.summary());
  return master.summary().status == "ended" ? 0 : 1;
}
