// The single-process host: several nodes and the clock master on one memq://
// bus in one thread, with exactly the lockstep of separate processes (same
// drivers, same master), for sweeps and fast tests. It writes every message to
// an LCM log file like lcm-logger would.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "auvsil/runtime/lockstep.hpp"

namespace auvsil::runtime {

struct HostOptions {
  MasterOptions master;  // participants are filled in from the nodes
  DriverOptions driver;
  std::string log_path;  // "" = no log
  // Called with every message (channel, bytes) as it is dispatched; for tests.
  std::function<void(const std::string&, const void*, int)> tap;
};

class Host {
 public:
  explicit Host(HostOptions options);
  ~Host();
  // Adds a configured node (before run()).
  void add(std::unique_ptr<NodeBase> node);
  // Runs to the end; interrupted() is polled and stops the run when true.
  RunSummary run(const std::function<bool()>& interrupted = {});

 private:
  HostOptions options_;
  std::vector<std::unique_ptr<NodeBase>> nodes_;
};

}  // namespace auvsil::runtime
