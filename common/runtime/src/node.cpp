#include "auvsil/runtime/node.hpp"

#include <cmath>

#include "auvsil/runtime/lockstep.hpp"

namespace auvsil::runtime {

bool TickContext::due(double rate_hz) const {
  return tick % period_ticks(rate_hz, tick_period_us, "activity") == 0;
}

NodeBase::NodeBase(std::string name, double rate_hz, std::string description, bool fault_injection)
    : name_(std::move(name)), rate_hz_(rate_hz), description_(std::move(description)) {
  if (fault_injection)
    fault_input_ = &add_input<fault_t>(
        "FAULTS", 0.0, Need::kLatest,
        "injected faults (docs/faults.md): this node's own targets, and channel and node "
        "faults applied by its runtime to its inputs and outputs");
}

namespace detail {
ChannelAction InputSlot::action_for(int64_t stamp_us) {
  ChannelAction a;
  for (const faults::Fault& f : channel_faults->all()) {
    if (!f.active_at(stamp_us) || (f.target != target_all && f.target != target_mine)) continue;
    // The same draw in every receiver of the channel (and every run): keyed by stamp.
    const double u =
        faults::uniform01(f.seed, faults::hash_string(f.target), static_cast<uint64_t>(stamp_us));
    switch (f.kind) {
      case faults::Kind::kDrop:
        a.drop = a.drop || u < f.value;
        break;
      case faults::Kind::kDelay:
        a.delay_us = std::max(a.delay_us, static_cast<int64_t>(f.value) * tick_period_us);
        break;
      case faults::Kind::kFreeze:
        a.freeze = true;
        break;
      case faults::Kind::kCorrupt:
        a.corrupt = a.corrupt || u < f.value;
        break;
      default:
        break;
    }
  }
  return a;
}
}  // namespace detail

NodeBase::~NodeBase() = default;

std::vector<ChannelSpec> NodeBase::interface() const {
  std::vector<ChannelSpec> out;
  for (const auto& in : inputs_) out.push_back(in->spec);
  for (const auto& o : outputs_) out.push_back(o->spec);
  return out;
}

int64_t period_ticks(double rate_hz, int64_t tick_period_us, const std::string& who) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || tick_period_us <= 0) {
    throw ConfigError(who + ": rate " + std::to_string(rate_hz) + " Hz must be positive");
  }
  const double ticks = 1e6 / (rate_hz * static_cast<double>(tick_period_us));
  const double rounded = std::round(ticks);
  if (rounded < 1.0 || std::abs(ticks - rounded) > 1e-6) {
    throw ConfigError(who + ": rate " + std::to_string(rate_hz) +
                      " Hz does not divide the base rate " +
                      std::to_string(1e6 / static_cast<double>(tick_period_us)) + " Hz");
  }
  return static_cast<int64_t>(rounded);
}

int64_t expected_stamp_us(int64_t tick, int64_t input_period_ticks, int64_t tick_period_us) {
  if (tick <= 0) return -1;
  const int64_t j = ((tick - 1) / input_period_ticks) * input_period_ticks;
  return j * tick_period_us;
}

}  // namespace auvsil::runtime
