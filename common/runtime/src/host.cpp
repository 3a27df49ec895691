#include "auvsil/runtime/host.hpp"

#include <sys/time.h>

#include <stdexcept>

namespace auvsil::runtime {

namespace {
int64_t wall_us() {
  timeval tv{};
  gettimeofday(&tv, nullptr);
  return static_cast<int64_t>(tv.tv_sec) * 1000000 + tv.tv_usec;
}
}  // namespace

Host::Host(HostOptions options) : options_(std::move(options)) {}
Host::~Host() = default;

void Host::add(std::unique_ptr<NodeBase> node) {
  nodes_.push_back(std::move(node));
}

RunSummary Host::run(const std::function<bool()>& interrupted) {
  lcm::LCM lcm("memq://");
  if (!lcm.good()) throw std::runtime_error("cannot open memq://");
  std::unique_ptr<lcm::LogFile> log;
  if (!options_.log_path.empty()) {
    log = std::make_unique<lcm::LogFile>(options_.log_path, "w");
    if (!log->good()) throw ConfigError(options_.log_path + ": cannot write the log");
  }
  int64_t event_number = 0;
  struct Tap {
    lcm::LogFile* log;
    int64_t* n;
    const std::function<void(const std::string&, const void*, int)>* tap;
  } tap_state{log.get(), &event_number, &options_.tap};
  lcm::Subscription* all = nullptr;
  if (log || options_.tap) {
    all = lcm.subscribeFunction(
        ".*",
        +[](const lcm::ReceiveBuffer* rbuf, const std::string& channel, Tap* t) {
          if (t->log) {
            lcm::LogEvent ev;
            ev.eventnum = (*t->n)++;
            ev.timestamp = wall_us();
            ev.channel = channel;
            ev.datalen = static_cast<int32_t>(rbuf->data_size);
            ev.data = rbuf->data;
            t->log->writeEvent(&ev);
          }
          if (*t->tap) (*t->tap)(channel, rbuf->data, static_cast<int>(rbuf->data_size));
        },
        &tap_state);
    all->setQueueCapacity(1 << 30);
  }
  MasterOptions mopt = options_.master;
  mopt.participants.clear();
  for (const auto& n : nodes_) mopt.participants.push_back(n->name());
  // The lockstep control runs by direct calls (ticks to the drivers, acks to
  // the master); data messages and SIM_CLOCK go through memq:// as on a bus.
  ClockMaster master(lcm, nullptr, mopt);
  DriverOptions dopt = options_.driver;
  dopt.control_sink = [&master](const std::string& ch, const void* data, int size) {
    master.on_control_message(ch, data, size);
  };
  std::vector<std::unique_ptr<NodeDriver>> drivers;
  for (auto& n : nodes_) drivers.push_back(std::make_unique<NodeDriver>(*n, lcm, lcm, dopt));
  master.tick_sink = [&](const sim_clock_t& c) {
    for (auto& d : drivers) {
      if (master.done() && c.command == sim_clock_t::COMMAND_TICK) break;
      d->deliver_clock(c);
    }
  };

  auto now = WallClock::now();
  for (auto& d : drivers) d->poll(now);
  int idle_ms = 0;
  while (!master.done()) {
    // Deliver every queued data message before the master may advance.
    while (lcm.handleTimeout(idle_ms) > 0) idle_ms = 0;
    now = WallClock::now();
    for (auto& d : drivers) d->poll(now);
    const int64_t before = master.summary().ticks;
    master.poll(now);
    // Nothing moved (a node waits for a late input, or pacing): wait a little.
    idle_ms = master.summary().ticks == before && !master.done() ? 1 : 0;
    if (interrupted && interrupted()) master.stop("interrupted", "", true);
  }
  while (lcm.handleTimeout(0) > 0) {
  }
  if (all) lcm.unsubscribe(all);
  log.reset();  // closes and flushes the file
  return master.summary();
}

}  // namespace auvsil::runtime
