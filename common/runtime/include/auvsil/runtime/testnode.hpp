// A configurable lockstep participant for the runtime's tests and benchmarks:
// it folds every input message (stamp and value) into a running hash and
// publishes it, so any difference in what a node saw shows in the log bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "auvsil/runtime/node.hpp"
#include "auvsil/test_value_t.hpp"

namespace auvsil::runtime {

struct TestNodeConfig {
  std::string name = "test";
  double rate_hz = 50.0;
  std::string publish;                                 // channel for test_value_t ("" = none)
  std::vector<std::pair<std::string, double>> inputs;  // required inputs: channel, publisher rate
  int64_t die_at_tick = -1;   // call std::_Exit(3) at this tick (a crashing participant)
  int64_t hang_at_tick = -1;  // stop answering from this tick (sleeps forever)
  int64_t end_at_tick = -1;   // request the end of the run at this tick
  int64_t work_us = 0;        // busy-wait this long per step (CPU load)
};

// "A:50,B:10" -> {{"A",50},{"B",10}}; throws ConfigError.
std::vector<std::pair<std::string, double>> parse_channel_list(const std::string& text);

class TestNode : public NodeBase {
 public:
  TestNode();
  explicit TestNode(const TestNodeConfig& config);
  std::vector<std::pair<std::string, std::string>> options() const override;
  void configure(const std::map<std::string, std::string>& args) override;
  void step(const TickContext& ctx) override;
  int64_t value() const { return value_; }

 private:
  void declare();
  TestNodeConfig config_;
  std::vector<Input<test_value_t>*> in_;
  Output<test_value_t>* out_ = nullptr;
  int64_t value_ = 1469598103934665603LL;
  int64_t steps_ = 0;
};

}  // namespace auvsil::runtime
