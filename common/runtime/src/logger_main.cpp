// auvsil_logger: writes every message of a run's bus to an LCM log file (the
// lcm-logger format, through liblcm's event log) as a lockstep participant.
//
// Why not plain lcm-logger: liblcm drops a subscriber's messages once it falls
// 30 behind, which a busy 2-core machine running the lockstep at full speed
// causes in lcm-logger. This logger never drops (unbounded queue, 4 MB socket
// buffer) and acknowledges tick k only after it has written SIM_CLOCK k, which
// arrives after every message stamped before it; so the run can never get more
// than one tick ahead of the log, and the log is complete.
#include <sys/time.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

#include "auvsil/node_join_t.hpp"
#include "auvsil/runtime/bus.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/lockstep.hpp"
#include "auvsil/sim_clock_t.hpp"
#include "auvsil/tick_ack_t.hpp"

using namespace auvsil;
using namespace auvsil::runtime;

namespace {
volatile std::sig_atomic_t g_signal = 0;
void on_signal(int sig) {
  g_signal = sig;
}

int64_t wall_us() {
  timeval tv{};
  gettimeofday(&tv, nullptr);
  return static_cast<int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
}

struct Logger {
  lcm::LogFile* log = nullptr;
  lcm::LCM* control = nullptr;
  std::string name;
  int64_t events = 0;
  bool started = false;
  bool stopped = false;
  WallClock::time_point last_clock = WallClock::now();

  void on_message(const lcm::ReceiveBuffer* rbuf, const std::string& channel) {
    lcm::LogEvent ev;
    ev.eventnum = events++;
    ev.timestamp = wall_us();
    ev.channel = channel;
    ev.datalen = static_cast<int32_t>(rbuf->data_size);
    ev.data = rbuf->data;
    log->writeEvent(&ev);
    if (channel != kClockChannel) return;
    sim_clock_t c;
    if (!safe_decode(rbuf, c)) return;
    last_clock = WallClock::now();
    started = true;
    if (c.command == sim_clock_t::COMMAND_STOP) {
      stopped = true;
      return;
    }
    tick_ack_t a;
    a.utime = c.utime;
    a.tick = c.tick;
    a.node = name;
    a.status = tick_ack_t::STATUS_OK;
    a.compute_us = 0;
    control->publish(kAckChannel, &a);
  }
};
}  // namespace

int main(int argc, char** argv) {
  const std::vector<OptionSpec> specs = {
      {"url", "URL", "LCM bus of the run (udpm://239.255.76.N:PORT?ttl=0)"},
      {"allow-ttl", "", "accept a udpm URL with ttl > 0 (traffic leaves the host; warns)"},
      {"log", "FILE", "log file to write (overwritten) (required)"},
      {"name", "NAME", "participant name (default logger)"},
      {"clock-timeout-s", "S", "wall seconds without SIM_CLOCK before giving up (default 30)"},
      {"help", "", "print this help and exit"},
      {"interface", "", "print the channels this process uses and exit"},
  };
  const std::string usage = usage_text(
      "auvsil_logger", "--url URL --log FILE",
      "Logs every channel of a run's bus to FILE in the lcm-logger format, as a lockstep "
      "participant (it acknowledges each tick once logged), so nothing is ever dropped.",
      specs);
  std::map<std::string, std::string> args;
  std::string url, path;
  double clock_timeout_s = 30.0;
  try {
    args = parse_args(argc, argv, specs);
    if (arg_flag(args, "help")) {
      std::cout << usage;
      return 0;
    }
    if (arg_flag(args, "interface")) {
      std::cout
          << "auvsil_logger: logs a run's bus\n\nsubscribes:\n"
             "  .*               (every type)      all       written to the log\n"
             "  SIM_CLOCK        sim_clock_t       per tick  lockstep ticks\n"
             "\npublishes:\n"
             "  SIM_JOIN         node_join_t       sporadic  announces the logger (control bus)\n"
             "  SIM_ACK          tick_ack_t        per tick  tick k logged (control bus)\n\n"
          << lcm_type_doc("sim_clock_t");
      return 0;
    }
    url = arg_text(args, "url", "udpm://239.255.76.67:7667?ttl=0");
    accept_bus_url("auvsil_logger", url, arg_flag(args, "allow-ttl"));
    path = arg_text(args, "log", "");
    if (path.empty()) throw ConfigError("--log FILE is required");
    clock_timeout_s = arg_number(args, "clock-timeout-s", 30.0, 0.1, 3600.0);
  } catch (const ConfigError& e) {
    std::cerr << "auvsil_logger: " << e.what() << "\n\n" << usage;
    return 2;
  }
  // A 4 MB kernel buffer (net.core.rmem_max permitting) rides out scheduling gaps.
  const std::string listen_url =
      url.rfind("udpm://", 0) == 0 ? url + "&recv_buf_size=4194304" : url;
  lcm::LCM bus(listen_url);
  lcm::LCM control(control_url(url));
  if (!bus.good() || !control.good()) {
    std::cerr << "auvsil_logger: cannot open the LCM bus " << url << "\n";
    return 1;
  }
  lcm::LogFile log(path, "w");
  if (!log.good()) {
    std::cerr << "auvsil_logger: cannot write " << path << "\n";
    return 1;
  }
  Logger logger;
  logger.log = &log;
  logger.control = &control;
  logger.name = arg_text(args, "name", "logger");
  // A plain function with a context pointer, not LCM's member-function subscribe: GCC's
  // -fsanitize=vptr miscompiles the pointer-to-member call in that one of LCM's header
  // templates (docs/fuzzing.md "UBSan vptr").
  lcm::Subscription* sub = bus.subscribeFunction(
      ".*",
      +[](const lcm::ReceiveBuffer* rbuf, const std::string& channel, Logger* l) {
        l->on_message(rbuf, channel);
      },
      &logger);
  sub->setQueueCapacity(1 << 30);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  node_join_t join;
  join.node = logger.name;
  join.rate_hz = 50.0;
  join.pid = static_cast<int32_t>(::getpid());
  auto last_join = WallClock::now() - std::chrono::seconds(1);
  int rc = 0;
  while (!logger.stopped && !g_signal) {
    const auto now = WallClock::now();
    if (!logger.started && now - last_join > std::chrono::milliseconds(50)) {
      control.publish(kJoinChannel, &join);
      last_join = now;
    }
    if (std::chrono::duration<double>(now - logger.last_clock).count() > clock_timeout_s) {
      std::cerr << "auvsil_logger: no SIM_CLOCK for " << clock_timeout_s << " s; closing the log\n";
      rc = 1;
      break;
    }
    bus.handleTimeout(20);
  }
  // Take what is still queued (a stop by signal), then close the file.
  while (bus.handleTimeout(0) > 0) {
  }
  bus.unsubscribe(sub);
  std::fprintf(stderr, "auvsil_logger: %lld events written to %s\n",
               static_cast<long long>(logger.events), path.c_str());
  return rc;
}
