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
  }
  MasterOptions mopt = options_.master;
  mopt.participants.clear();
  for (const auto& n : nodes_) mopt.participants.push_back(n->name());
  ClockMaster master(lcm, mopt);
  std::vector<std::unique_ptr<NodeDriver>> drivers;
  for (auto& n : nodes_) drivers.push_back(std::make_unique<NodeDriver>(*n, lcm, options_.driver));

  auto now = WallClock::now();
  for (auto& d : drivers) d->poll(now);
  master.poll(now);
  while (!master.done()) {
    lcm.handleTimeout(master.wait_ms(now));
    now = WallClock::now();
    for (auto& d : drivers) d->poll(now);
    master.poll(now);
    if (interrupted && interrupted()) master.stop("interrupted", "", true);
  }
  while (lcm.handleTimeout(0) > 0) {
  }
  if (all) lcm.unsubscribe(all);
  log.reset();  // closes and flushes the file
  return master.summary();
}

}  // namespace auvsil::runtime
