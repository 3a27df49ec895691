#include "auvsil/runtime/testnode.hpp"

#include <chrono>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "auvsil/runtime/cli.hpp"

namespace auvsil::runtime {

namespace {
int64_t mix(int64_t h, int64_t v) {
  uint64_t x = static_cast<uint64_t>(h) ^ static_cast<uint64_t>(v);
  x *= 1099511628211ULL;
  x ^= x >> 29;
  return static_cast<int64_t>(x);
}
}  // namespace

std::vector<std::pair<std::string, double>> parse_channel_list(const std::string& text) {
  std::vector<std::pair<std::string, double>> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    if (item.empty()) continue;
    const auto colon = item.find(':');
    if (colon == std::string::npos) throw ConfigError("'" + item + "': expected CHANNEL:RATE_HZ");
    std::map<std::string, std::string> a{{"rate", item.substr(colon + 1)}};
    out.emplace_back(item.substr(0, colon), arg_number(a, "rate", 0, 0.001, 1e6));
  }
  return out;
}

TestNode::TestNode() : NodeBase("test", 50.0, "a lockstep test participant (runtime tests)") {}

TestNode::TestNode(const TestNodeConfig& config) : TestNode() {
  config_ = config;
  set_name(config_.name);
  declare();
}

std::vector<std::pair<std::string, std::string>> TestNode::options() const {
  return {{"--rate HZ", "step rate (default 50)"},
          {"--publish CHANNEL", "publish test_value_t there every step"},
          {"--subscribe CH:HZ,..", "required inputs and their publishers' rates"},
          {"--die-at-tick N", "crash (exit 3) at tick N"},
          {"--hang-at-tick N", "stop answering at tick N"},
          {"--end-at-tick N", "ask the master to end the run at tick N"},
          {"--work-us N", "busy-wait N us per step"}};
}

void TestNode::configure(const std::map<std::string, std::string>& args) {
  config_.name = name();
  config_.rate_hz = arg_number(args, "rate", 50.0, 0.001, 1e6);
  config_.publish = arg_text(args, "publish", "");
  config_.inputs = parse_channel_list(arg_text(args, "subscribe", ""));
  config_.die_at_tick = static_cast<int64_t>(arg_number(args, "die-at-tick", -1, -1, 1e12));
  config_.hang_at_tick = static_cast<int64_t>(arg_number(args, "hang-at-tick", -1, -1, 1e12));
  config_.end_at_tick = static_cast<int64_t>(arg_number(args, "end-at-tick", -1, -1, 1e12));
  config_.work_us = static_cast<int64_t>(arg_number(args, "work-us", 0, 0, 1e7));
  declare();
}

void TestNode::declare() {
  set_rate_hz(config_.rate_hz);
  for (const auto& [ch, hz] : config_.inputs) {
    in_.push_back(&add_input<test_value_t>(ch, hz, Need::kRequired, "folded into the hash"));
  }
  if (!config_.publish.empty()) {
    out_ = &add_output<test_value_t>(config_.publish, config_.rate_hz, "the running hash");
  }
}

void TestNode::step(const TickContext& ctx) {
  if (ctx.tick == config_.die_at_tick) std::_Exit(3);
  if (ctx.tick == config_.hang_at_tick) {
    for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  value_ = mix(value_, ctx.utime_us);
  for (auto* in : in_) {
    if (in->has()) {
      value_ = mix(value_, in->latest_utime_us());
      value_ = mix(value_, in->latest().value);
    }
  }
  if (config_.work_us > 0) {
    const auto until =
        std::chrono::steady_clock::now() + std::chrono::microseconds(config_.work_us);
    while (std::chrono::steady_clock::now() < until) {
    }
  }
  ++steps_;
  if (out_) {
    test_value_t m;
    m.node = name();
    m.value = value_;
    m.steps = steps_;
    out_->publish(m);
  }
  if (ctx.tick == config_.end_at_tick) request_end("test end at tick " + std::to_string(ctx.tick));
}

}  // namespace auvsil::runtime
