// The lockstep protocol on the bus (DESIGN.md "Time"):
//   participants -> SIM_JOIN (node_join_t), repeated until tick 0 arrives;
//   master       -> SIM_CLOCK (sim_clock_t) tick k once every participant due at
//                   tick k-1 acknowledged it (lockstep) or at wall time t_k/speed;
//   participants -> SIM_ACK (tick_ack_t) after publishing their outputs of tick k;
//   master       -> SIM_CLOCK COMMAND_STOP with the reason when the run ends.
// NodeDriver runs one node; ClockMaster runs the clock. Both are event-driven on
// a shared lcm::LCM, so a process holds one of them on udpm:// and the memq host
// holds the master and several drivers on one memq:// instance.
#pragma once

#include <chrono>
#include <cstdint>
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
#include "auvsil/tick_ack_t.hpp"

namespace auvsil::runtime {

inline constexpr const char* kClockChannel = "SIM_CLOCK";
inline constexpr const char* kJoinChannel = "SIM_JOIN";
inline constexpr const char* kAckChannel = "SIM_ACK";

using WallClock = std::chrono::steady_clock;

// Period in ticks of an activity at rate_hz on a base tick of tick_period_us;
// throws ConfigError unless the rate divides the base rate.
int64_t period_ticks(double rate_hz, int64_t tick_period_us, const std::string& who);

// The stamp of the latest message a kRequired input of rate_hz must have
// delivered before tick k can run (-1: none expected yet).
int64_t expected_stamp_us(int64_t tick, int64_t input_period_ticks, int64_t tick_period_us);

struct DriverOptions {
  double input_timeout_s = 10.0;  // wall time to wait for a required input
  double clock_timeout_s = 30.0;  // wall time without SIM_CLOCK before giving up on the master
  double join_interval_s = 0.05;  // SIM_JOIN repetition before tick 0
};

class NodeDriver {
 public:
  enum class State { kJoining, kRunning, kStopped, kFailed };

  NodeDriver(NodeBase& node, lcm::LCM& lcm, DriverOptions options);
  ~NodeDriver();

  // Work that does not come from a message: joins, waiting for late inputs,
  // timeouts. Call after every handle()/handleTimeout().
  void poll(WallClock::time_point now);
  State state() const { return state_; }
  const std::string& failure() const { return failure_; }
  const std::string& stop_reason() const { return stop_reason_; }
  int64_t steps() const { return steps_; }

 private:
  void on_clock(const lcm::ReceiveBuffer* rbuf, const std::string& channel, const sim_clock_t* msg);
  void try_step(WallClock::time_point now);
  void fail(const std::string& why);
  void ack(int8_t status, const std::string& reason, int64_t compute_us);

  NodeBase& node_;
  lcm::LCM& lcm_;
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
  ClockMaster(lcm::LCM& lcm, MasterOptions options);
  ~ClockMaster();

  void poll(WallClock::time_point now);
  bool done() const { return done_; }
  const RunSummary& summary() const { return summary_; }
  // Wall time until the master next needs poll() (for handleTimeout), >= 0.
  int wait_ms(WallClock::time_point now) const;
  // Ends the run from outside (SIGINT, a participant process that exited).
  void stop(const std::string& reason, const std::string& by, bool failed);

 private:
  void on_join(const lcm::ReceiveBuffer*, const std::string&, const node_join_t* msg);
  void on_ack(const lcm::ReceiveBuffer*, const std::string&, const tick_ack_t* msg);
  void publish_tick(WallClock::time_point now);
  bool tick_complete() const;

  lcm::LCM& lcm_;
  MasterOptions options_;
  std::vector<lcm::Subscription*> subs_;
  std::map<std::string, int64_t> period_ticks_;  // joined participants
  std::set<std::string> waiting_;                // due at the current tick, not yet acked
  std::map<std::string, WallClock::time_point> last_ack_;
  bool started_ = false;
  bool done_ = false;
  bool end_after_tick_ = false;
  std::string end_reason_, end_by_;
  int64_t tick_ = -1;
  WallClock::time_point start_{}, created_{}, tick_sent_{};
  RunSummary summary_;
};

}  // namespace auvsil::runtime
