// auvsil_faults: replays the FAULTS channel of an LCM log into a run, as a
// lockstep participant, so fault injection is as deterministic as the rest:
// a fault stamped t in the log is published at the first tick t_k >= t.
#include <algorithm>
#include <cmath>
#include <memory>

#include "auvsil/fault_t.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/node.hpp"

namespace auvsil::runtime {
namespace {

class FaultReplayer : public NodeBase {
 public:
  FaultReplayer()
      : NodeBase("faults", 50.0, "replays the FAULTS channel of a fault log into the run"),
        out_(add_output<fault_t>("FAULTS", 0.0, "faults from the log, at their start times")) {}

  std::vector<std::pair<std::string, std::string>> options() const override {
    return {{"--log FILE", "LCM log with fault_t events on FAULTS (python -m auvsil.faults)"}};
  }

  void configure(const std::map<std::string, std::string>& args) override {
    const std::string path = arg_text(args, "log", "");
    if (path.empty()) throw ConfigError("--log FILE is required");
    lcm::LogFile log(path, "r");
    if (!log.good()) throw ConfigError(path + ": cannot read the fault log");
    int64_t index = 0;
    while (const lcm::LogEvent* ev = log.readNextEvent()) {
      ++index;
      if (ev->channel != "FAULTS") continue;
      fault_t f;
      if (f.decode(ev->data, 0, ev->datalen) < 0) {
        throw ConfigError(path + ": event " + std::to_string(index) +
                          " on FAULTS is not a fault_t");
      }
      if (f.utime < 0 || !std::isfinite(f.value) || !std::isfinite(f.duration_s) ||
          f.duration_s < 0 || f.kind < fault_t::KIND_CLEAR || f.kind > fault_t::KIND_SCALE) {
        throw ConfigError(path + ": event " + std::to_string(index) +
                          ": fault with negative time, NaN value or unknown kind");
      }
      faults_.push_back(f);
    }
    std::stable_sort(faults_.begin(), faults_.end(),
                     [](const fault_t& a, const fault_t& b) { return a.utime < b.utime; });
    std::fprintf(stderr, "[faults] %zu faults from %s\n", faults_.size(), path.c_str());
  }

  void step(const TickContext& ctx) override {
    while (next_ < faults_.size() && faults_[next_].utime <= ctx.utime_us) {
      fault_t f = faults_[next_++];
      out_.publish(f);
    }
  }

 private:
  Output<fault_t>& out_;
  std::vector<fault_t> faults_;
  size_t next_ = 0;
};

}  // namespace
}  // namespace auvsil::runtime

int main(int argc, char** argv) {
  return auvsil::runtime::run_node_main(
      argc, argv, [] { return std::make_unique<auvsil::runtime::FaultReplayer>(); });
}
