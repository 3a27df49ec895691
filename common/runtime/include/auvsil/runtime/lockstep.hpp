// The lockstep protocol on the bus (docs/design.md "Time"):
//   participants -> SIM_JOIN (node_join_t), repeated until tick 0 arrives;
//   master       -> SIM_CLOCK (sim_clock_t) tick k once every participant due at
//                   tick k-1 acknowledged it (lockstep) or at wall time t_k/speed;
//   participants -> SIM_ACK (tick_ack_t) after publishing their outputs of tick k;
//   master       -> SIM_CLOCK COMMAND_STOP with the reason when the run ends.
// SIM_CLOCK and the data channels travel on the run's bus; SIM_JOIN and SIM_ACK
// on its control bus (same group, port + 1), which only the master subscribes,
// so participants are never woken by each other's acknowledgements.
// NodeDriver runs one node; ClockMaster runs the clock. Both are event-driven,
// so a process holds one of them on udpm:// and the memq host holds the master
// and several drivers on one memq:// instance (bus and control the same).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <lcm/lcm-cpp.hpp>

#include "auvsil/node_join_t.hpp"
#include "auvsil/runtime/node.hpp"
#include "auvsil/sim_clock_t.hpp"
#include "auvsil/sim_silent_t.hpp"
#include "auvsil/tick_ack_t.hpp"

namespace auvsil::runtime {

inline constexpr const char* kClockChannel = "SIM_CLOCK";
inline constexpr const char* kJoinChannel = "SIM_JOIN";
inline constexpr const char* kAckChannel = "SIM_ACK";
// Null messages of a silenced node (sim_silent_t), on the data bus.
inline constexpr const char* kSilentChannel = "SIM_SILENT";

using WallClock = std::chrono::steady_clock;

// Period in ticks of an activity at rate_hz on a base tick of tick_period_us;
// throws ConfigError unless the rate divides the base rate.
int64_t period_ticks(double rate_hz, int64_t tick_period_us, const std::string& who);

// The stamp of the latest message a kRequired input of rate_hz must have
// delivered before tick k can run (-1: none expected yet).
int64_t expected_stamp_us(int64_t tick, int64_t input_period_ticks, int64_t tick_period_us);

// Handles at most one message from either instance (control may be the same
// object as bus); waits up to timeout_ms. Returns the number handled (0 or 1).
int handle_either(lcm::LCM& bus, lcm::LCM& control, int timeout_ms);

// Control messages (SIM_JOIN, SIM_ACK) as encoded LCM bytes.
using ControlSink = std::function<void(const std::string& channel, const void* data, int size)>;

struct DriverOptions {
  double input_timeout_s = 10.0;  // wall time to wait for a required input
  double clock_timeout_s = 30.0;  // wall time without SIM_CLOCK before giving up on the master
  double join_interval_s = 0.05;  // SIM_JOIN repetition before tick 0
  // In-process host: control messages go straight to the master and ticks come
  // through deliver_clock() instead of the bus (the bus still carries SIM_CLOCK
  // for the log). Empty = publish on the control bus, subscribe SIM_CLOCK.
  ControlSink control_sink;
};

class NodeDriver {
 public:
  enum class State { kJoining, kRunning, kStopped, kFailed };

  NodeDriver(NodeBase& node, lcm::LCM& bus, lcm::LCM& control, DriverOptions options);
  ~NodeDriver();

  // Work that does not come from a message: joins, waiting for late inputs,
  // timeouts. Call after every handle()/handleTimeout().
  void poll(WallClock::time_point now);
  // A SIM_CLOCK message (from the bus subscription, or directly from the host).
  void deliver_clock(const sim_clock_t& msg);
  State state() const { return state_; }
  const std::string& failure() const { return failure_; }
  const std::string& stop_reason() const { return stop_reason_; }
  int64_t steps() const { return steps_; }

 private:
  void on_clock(const lcm::ReceiveBuffer* rbuf, const std::string& channel, const sim_clock_t* msg);
  void on_silent(const lcm::ReceiveBuffer* rbuf, const std::string& channel,
                 const sim_silent_t* msg);
  void try_step(WallClock::time_point now);
  // Takes newly arrived FAULTS into the node's and the runtime's schedules (before a step).
  void take_faults(int64_t t_us);
  void report_faults() const;
  // Inputs that dropped messages of another type or damaged bytes: reported on the first one
  // while running (final = false) and with the total at the stop (final = true).
  void report_decode_errors(bool final);
  void fail(const std::string& why);
  void ack(int8_t status, const std::string& reason, int64_t compute_us);
  template <class T>
  void send_control(const char* channel, const T& msg);

  NodeBase& node_;
  lcm::LCM& lcm_;
  lcm::LCM& control_;
  DriverOptions options_;
  std::vector<lcm::Subscription*> subs_;
  State state_ = State::kJoining;
  std::string failure_;
  std::string stop_reason_;
  int64_t tick_period_us_ = 0;
  int64_t my_period_ticks_ = 0;
  std::vector<int64_t> input_period_ticks_;
  bool realtime_ = false;
  std::optional<int64_t> pending_tick_;
  WallClock::time_point pending_since_{};
  WallClock::time_point last_clock_{};
  WallClock::time_point last_join_{};
  int64_t steps_ = 0;
  std::string silent_target_;  // "node:<name>", set once the node holds a runtime fault
  std::map<std::string, uint64_t> damaged_;  // SIM_CLOCK / SIM_SILENT messages that did not decode
};

struct MasterOptions {
  std::vector<std::string> participants;  // names to wait for
  int64_t tick_period_us = 20000;         // base tick: 50 Hz
  double max_time_s = 600.0;              // simulated time limit
  double speed = 0.0;                     // lockstep pacing sim/wall; 0 = as fast as possible
  bool realtime = false;                  // publish ticks by the wall clock, never wait for acks
  double join_timeout_s = 30.0;           // wall time for every participant to join
  double ack_timeout_s = 10.0;            // wall time for a tick's acknowledgements
};

struct RunSummary {
  std::string status = "running";  // "ended" (normal stop), "failed"
  std::string reason;              // "mission complete", "max_time_s reached", "timeout: ...", ...
  std::string ended_by;            // node that ended or broke the run ("" for the master)
  int64_t ticks = 0;
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  int64_t late_acks = 0;  // realtime: acknowledgements after the next tick was due
  std::string to_json() const;
};

class ClockMaster {
 public:
  // control: where SIM_JOIN/SIM_ACK are subscribed; nullptr when the caller
  // feeds them through on_control_message() (the clock process's raw socket).
  ClockMaster(lcm::LCM& bus, lcm::LCM* control, MasterOptions options);
  ~ClockMaster();

  void poll(WallClock::time_point now);
  bool done() const { return done_; }
  const RunSummary& summary() const { return summary_; }
  // Wall time until the master next needs poll() (for handleTimeout), >= 0.
  int wait_ms(WallClock::time_point now) const;
  // In-process host: called with every tick after it is published.
  std::function<void(const sim_clock_t&)> tick_sink;
  // A SIM_JOIN or SIM_ACK message read by the caller.
  void on_control_message(const std::string& channel, const void* data, int size);
  // Ends the run from outside (SIGINT, a participant process that exited).
  void stop(const std::string& reason, const std::string& by, bool failed);

 private:
  void on_join(const lcm::ReceiveBuffer*, const std::string&, const node_join_t* msg);
  void on_ack(const lcm::ReceiveBuffer*, const std::string&, const tick_ack_t* msg);
  void publish_tick(WallClock::time_point now);
  bool tick_complete() const;

  lcm::LCM& lcm_;
  lcm::LCM* control_;
  MasterOptions options_;
  std::vector<lcm::Subscription*> subs_;
  std::map<std::string, int64_t> period_ticks_;  // joined participants
  std::set<std::string> waiting_;                // due at the current tick, not yet acked
  std::map<std::string, WallClock::time_point> last_ack_;
  std::map<std::string, uint64_t> damaged_;  // control messages that did not decode
  bool started_ = false;
  bool done_ = false;
  bool end_after_tick_ = false;
  std::string end_reason_, end_by_;
  int64_t tick_ = -1;
  WallClock::time_point start_{}, created_{}, tick_sent_{};
  RunSummary summary_;
};

}  // namespace auvsil::runtime
