// The node runtime: a node declares its inputs, outputs and rate; the runtime
// wires them to LCM, runs the node's step() on simulated time in lockstep with
// the clock master (or paced by the wall clock) and acknowledges each tick.
//
// Determinism rule (docs/design.md "Time"): at tick k a node sees, on each input,
// only messages stamped with earlier ticks (utime < t_k); for a required input
// it waits until the message from the publisher's latest tick before k has
// arrived. Outputs are stamped with t_k. The same code runs a node as its own
// process on udpm:// or, with others, inside one process on memq://.
//
// Scheduling: a node of rate R runs at every tick k with k % (base_rate / R) == 0,
// from tick 0. An output of rate R' is "due" at ticks k % (base_rate / R') == 0.
// CONTRACT for required inputs: a publisher publishes each of its periodic
// outputs at every tick it is due, from tick 0 on (publish a neutral or
// "unknown" message when it has nothing yet), because subscribers that declared
// the channel Need::kRequired wait for exactly those stamps.
//
// A node's life: constructor (declare inputs/outputs only: no files, cheap, so
// --interface works without a scenario) -> configure(args) (load config,
// validate; throw ConfigError on bad input) -> step(ctx) every period ->
// finish() when the run stops.
#pragma once

#include <algorithm>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "auvsil/fault_t.hpp"
#include "auvsil/faults/faults.hpp"
#include "auvsil/runtime/corrupt.hpp"
#include "auvsil/runtime/decode.hpp"
#include "auvsil/runtime/errors.hpp"

namespace auvsil::runtime {

// Simulated time of the tick being computed.
struct TickContext {
  int64_t tick = 0;            // tick index k
  int64_t utime_us = 0;        // t_k [us]
  int64_t tick_period_us = 0;  // base tick period [us]
  int64_t step_period_us = 0;  // this node's period [us]
  bool realtime = false;       // paced by the wall clock: inputs may be late
  double t_s() const { return 1e-6 * static_cast<double>(utime_us); }
  double dt_s() const { return 1e-6 * static_cast<double>(step_period_us); }
  // True when an output or activity of rate_hz is due at this tick.
  bool due(double rate_hz) const;
};

// How a node depends on an input channel.
enum class Need {
  kRequired,  // periodic from a lockstep participant at rate_hz: wait for the latest stamp before
              // t_k
  kLatest,    // sporadic or optional: use whatever has arrived stamped before t_k, never wait
};

struct ChannelSpec {
  std::string channel;    // e.g. "STATE_TRUTH"
  std::string type;       // e.g. "vehicle_state_t"
  bool subscribe = true;  // true: input, false: output
  double rate_hz = 0.0;   // nominal rate; 0 = sporadic
  Need need = Need::kLatest;
  std::string what;  // one line: what the node does with it
};

namespace detail {
// What injected channel faults (docs/faults.md) do to one message, decided from its stamp.
struct ChannelAction {
  bool drop = false;     // never comes into view
  int64_t delay_us = 0;  // comes into view this much later
  bool freeze = false;   // consumed, but the message in view stays the previous one
  bool corrupt = false;  // every floating-point field NaN
};

class InputSlot {
 public:
  virtual ~InputSlot() = default;
  virtual void receive(const lcm::ReceiveBuffer* rbuf) = 0;
  // Moves every message stamped before utime_us (and not held back by a channel fault)
  // into view, appending to fresh(); true when the expected stamp (or a later one) has
  // arrived, whether or not a fault keeps it out of view.
  virtual bool advance_to(int64_t utime_us, int64_t expected_us) = 0;
  virtual void clear_fresh() = 0;
  // A stamp the publisher withheld (sim_silent_t): counts as arrived.
  void mark_withheld(int64_t utime_us) { stamp_arrived_us = std::max(stamp_arrived_us, utime_us); }
  ChannelAction action_for(int64_t stamp_us);
  ChannelSpec spec;
  int64_t stamp_in_view_us = -1;  // stamp of the message in view, -1 = none yet
  int64_t stamp_arrived_us = -1;  // latest stamp received (or withheld), in view or not
  uint64_t received = 0;
  uint64_t decode_errors = 0;           // messages that were not a whole spec.type: dropped
  uint64_t decode_errors_reported = 0;  // how many of them the node's log has reported
  // The fault targets that reach this input: "channel:NAME" and "channel:NAME@receiver".
  void set_receiver(const std::string& node) {
    target_all = "channel:" + spec.channel;
    target_mine = target_all + "@" + node;
  }
  // Channel faults: the runtime's schedule (nullptr while it holds none).
  const faults::Schedule* channel_faults = nullptr;
  std::string target_all, target_mine;
  int64_t tick_period_us = 20000;
  uint64_t dropped = 0, delayed = 0, frozen = 0, corrupted = 0;
};
class OutputSlot {
 public:
  virtual ~OutputSlot() = default;
  ChannelSpec spec;
  lcm::LCM* lcm = nullptr;
  int64_t utime_us = 0;  // stamp given to messages published during the current step
  uint64_t published = 0;
  bool muted = false;  // set by the runtime while a node:NAME silent fault is active
  uint64_t withheld = 0;
};
}  // namespace detail

// An input channel as the node sees it during step().
template <class T>
class Input : public detail::InputSlot {
 public:
  bool has() const { return latest_.has_value(); }
  const T& latest() const { return *latest_; }  // precondition: has()
  int64_t latest_utime_us() const { return stamp_in_view_us; }
  // Every message that came into view for this step, oldest first (for
  // sporadic channels such as FAULTS).
  const std::vector<T>& fresh() const { return fresh_; }

  void receive(const lcm::ReceiveBuffer* rbuf) override {
    T msg;
    if (!safe_decode(rbuf, msg)) {  // another type on the channel, or damaged bytes
      ++decode_errors;
      return;
    }
    ++received;
    pending_.push_back({std::move(msg), false, detail::ChannelAction{}});
  }
  bool advance_to(int64_t utime_us, int64_t expected_us) override {
    for (auto it = pending_.begin(); it != pending_.end();) {
      Pending& p = *it;
      if (p.msg.utime >= utime_us) {
        ++it;
        continue;
      }
      if (!p.decided) {  // first look at this message: decide what faults do to it
        p.decided = true;
        stamp_arrived_us = std::max(stamp_arrived_us, static_cast<int64_t>(p.msg.utime));
        p.action = channel_faults ? action_for(p.msg.utime) : detail::ChannelAction{};
        if (p.action.drop) {
          ++dropped;
          it = pending_.erase(it);
          continue;
        }
        if (p.action.delay_us > 0) ++delayed;
        if (p.action.corrupt) {
          corrupt_to_nan(p.msg);
          ++corrupted;
        }
      }
      if (p.msg.utime + p.action.delay_us >= utime_us) {
        ++it;  // delayed: not yet in view
        continue;
      }
      if (p.action.freeze && latest_) {  // the last message again, under the new stamp
        ++frozen;
        const auto stamp = p.msg.utime;
        p.msg = *latest_;
        p.msg.utime = stamp;
      }
      if (p.msg.utime >= stamp_in_view_us) {
        stamp_in_view_us = p.msg.utime;
        latest_ = p.msg;
      }
      fresh_.push_back(std::move(p.msg));
      it = pending_.erase(it);
    }
    return expected_us < 0 || stamp_arrived_us >= expected_us;
  }
  void clear_fresh() override { fresh_.clear(); }

 private:
  struct Pending {
    T msg;
    bool decided;
    detail::ChannelAction action;
  };
  std::optional<T> latest_;
  std::vector<T> fresh_;
  std::deque<Pending> pending_;
};

// An output channel. publish() stamps the message with the current tick.
template <class T>
class Output : public detail::OutputSlot {
 public:
  void publish(T& msg) {
    msg.utime = utime_us;
    if (muted) {  // node:NAME silent fault: computed, withheld (the runtime says so on SIM_SILENT)
      ++withheld;
      return;
    }
    lcm->publish(spec.channel, &msg);
    ++published;
  }
};

// Fault messages a node's runtime has taken (docs/faults.md).
struct FaultCounters {
  uint64_t accepted = 0;  // checked and scheduled (the node's own targets or runtime targets)
  uint64_t rejected = 0;  // refused by faults::check (reported in the node's log)
  uint64_t late = 0;      // arrived after their start (applied from arrival; reported)
};

class NodeBase {
 public:
  // fault_injection: the node takes FAULTS (its own targets, channel and node faults);
  // off for the harness's own participants (fault replayer, logger).
  NodeBase(std::string name, double rate_hz, std::string description, bool fault_injection = true);
  virtual ~NodeBase();
  NodeBase(const NodeBase&) = delete;
  NodeBase& operator=(const NodeBase&) = delete;

  const std::string& name() const { return name_; }
  double rate_hz() const { return rate_hz_; }
  const std::string& description() const { return description_; }
  // Renames the participant (several test nodes of one binary in one run).
  void set_name(std::string name) { name_ = std::move(name); }

  // Node-specific command-line options, for --help: pairs of "--key VALUE"
  // and a one-line description.
  virtual std::vector<std::pair<std::string, std::string>> options() const { return {}; }
  // Load configuration. args holds every "--key value" of the command line
  // (keys without the dashes; flags map to "true"), "scenario" when --scenario
  // was given, and always "config_dir". Throw ConfigError on any bad value.
  virtual void configure(const std::map<std::string, std::string>& /*args*/) {}
  // One period of work at simulated time ctx.utime_us.
  virtual void step(const TickContext& ctx) = 0;
  // The run is over (stop command, or the node asked to end it).
  virtual void finish() {}

  // Ask the clock master to end the run normally after this tick
  // ("mission complete", "collided with bottom").
  void request_end(std::string reason) { end_reason_ = std::move(reason); }
  const std::optional<std::string>& end_request() const { return end_reason_; }

  std::vector<ChannelSpec> interface() const;

  // Which fault targets this node applies itself (faults::owner_of); kNone = none.
  virtual faults::Owner fault_owner() const { return faults::Owner::kNone; }
  const FaultCounters& fault_counters() const { return fault_counters_; }

 protected:
  // Checked faults on this node's own targets (fault_owner()), up to date at each step.
  const faults::Schedule& faults() const { return own_faults_; }
  // Inputs and outputs are declared in the constructor (so --interface lists
  // them) or, when they depend on options, in configure().
  void set_rate_hz(double rate_hz) { rate_hz_ = rate_hz; }
  template <class T>
  Input<T>& add_input(const std::string& channel, double rate_hz, Need need,
                      const std::string& what) {
    auto slot = std::make_unique<Input<T>>();
    slot->spec = {channel, T::getTypeName(), true, rate_hz, need, what};
    auto& ref = *slot;
    inputs_.push_back(std::move(slot));
    return ref;
  }
  template <class T>
  Output<T>& add_output(const std::string& channel, double rate_hz, const std::string& what) {
    auto slot = std::make_unique<Output<T>>();
    slot->spec = {channel, T::getTypeName(), false, rate_hz, Need::kLatest, what};
    auto& ref = *slot;
    outputs_.push_back(std::move(slot));
    return ref;
  }

 private:
  friend class NodeDriver;
  std::string name_;
  double rate_hz_;
  std::string description_;
  std::optional<std::string> end_reason_;
  Input<fault_t>* fault_input_ = nullptr;
  faults::Schedule own_faults_, runtime_faults_;
  FaultCounters fault_counters_;
  std::vector<std::unique_ptr<detail::InputSlot>> inputs_;
  std::vector<std::unique_ptr<detail::OutputSlot>> outputs_;
};

using NodeFactory = std::function<std::unique_ptr<NodeBase>()>;

// The whole main() of a node binary: parses the common options (--url,
// --scenario, --config-dir, --realtime, timeouts, --help, --interface) and the
// node's own, configures the node and drives it until the run stops.
// Returns the exit code (0 normal stop, 1 error, 2 bad arguments/config).
int run_node_main(int argc, char** argv, const NodeFactory& factory);

}  // namespace auvsil::runtime
