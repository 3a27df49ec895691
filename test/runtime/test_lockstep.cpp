// Lockstep tests: ordering, determinism (memq host vs separate processes on
// udpm, full speed vs paced vs a loaded CPU), dead or hung participants, and
// real-time pacing.
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <atomic>
#include <chrono>
#include <map>
#include <sstream>
#include <thread>

#include <gtest/gtest.h>

#include "auvsil/runtime/bus.hpp"
#include "auvsil/runtime/host.hpp"
#include "auvsil/runtime/testnode.hpp"

extern char** environ;
using namespace auvsil::runtime;
using Payloads = std::map<std::string, std::vector<std::string>>;

namespace {

// The ring of test nodes used throughout: two rates, fan-in, a cycle.
std::vector<TestNodeConfig> ring() {
  TestNodeConfig a{"a", 50.0, "A", {{"D", 10.0}}};
  TestNodeConfig b{"b", 50.0, "B", {{"A", 50.0}}};
  TestNodeConfig c{"c", 10.0, "C", {{"B", 50.0}}};
  TestNodeConfig d{"d", 10.0, "D", {{"C", 10.0}, {"A", 50.0}}};
  return {a, b, c, d};
}

// SIM_JOIN carries process ids and SIM_ACK wall-clock compute times: not payload.
bool is_payload_channel(const std::string& ch) {
  return ch != "SIM_JOIN" && ch != "SIM_ACK" && ch != "LCM_SELF_TEST";
}

Payloads run_memq(double max_time_s) {
  HostOptions opt;
  opt.master.max_time_s = max_time_s;
  Payloads p;
  opt.tap = [&](const std::string& ch, const void* data, int size) {
    if (is_payload_channel(ch)) p[ch].emplace_back(static_cast<const char*>(data), size);
  };
  Host host(opt);
  for (const auto& c : ring()) host.add(std::make_unique<TestNode>(c));
  auto summary = host.run();
  EXPECT_EQ(summary.status, "ended") << summary.reason;
  return p;
}

pid_t spawn(const std::vector<std::string>& words) {
  std::vector<char*> argv;
  for (const auto& w : words) argv.push_back(const_cast<char*>(w.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  EXPECT_EQ(posix_spawn(&pid, argv[0], nullptr, nullptr, argv.data(), environ), 0) << words[0];
  return pid;
}

// Waits for a process; -1 if it did not exit within timeout_s (then it is killed).
int wait_exit(pid_t pid, double timeout_s) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < until) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) {
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  return -1;
}

struct ProcessRun {
  Payloads payloads;
  std::chrono::steady_clock::time_point first_tick{},
      last_tick{};  // receive times of SIM_CLOCK ticks
  int clock_exit = -1;
  double wall_s = 0.0;
};

// Runs the ring as separate processes on a fresh udpm bus, recording every message.
ProcessRun run_processes(const std::vector<TestNodeConfig>& nodes,
                         const std::vector<std::string>& clock_args,
                         const std::map<std::string, std::vector<std::string>>& extra = {},
                         const std::string& may_hang = "") {
  const std::string bin = AUVSIL_BIN_DIR;
  const std::string url = random_bus_url();
  ProcessRun run;
  lcm::LCM rec(url);
  EXPECT_TRUE(rec.good());
  std::mutex mu;
  struct Ctx {
    Payloads* p;
    std::mutex* mu;
    ProcessRun* run;
  } ctx{&run.payloads, &mu, &run};
  lcm::Subscription* all = rec.subscribeFunction(
      ".*",
      +[](const lcm::ReceiveBuffer* rb, const std::string& ch, Ctx* c) {
        if (!is_payload_channel(ch)) return;
        std::lock_guard<std::mutex> lock(*c->mu);
        if (ch == "SIM_CLOCK" && (*c->p)[ch].size() < 2) {
          // the first tick; the last one is overwritten below until the end
          if ((*c->p)[ch].empty()) c->run->first_tick = std::chrono::steady_clock::now();
        }
        if (ch == "SIM_CLOCK") {
          auvsil::sim_clock_t m;
          if (m.decode(rb->data, 0, static_cast<int>(rb->data_size)) > 0 &&
              m.command == auvsil::sim_clock_t::COMMAND_TICK) {
            c->run->last_tick = std::chrono::steady_clock::now();
          }
        }
        (*c->p)[ch].emplace_back(static_cast<const char*>(rb->data), rb->data_size);
      },
      &ctx);
  all->setQueueCapacity(1 << 20);  // liblcm drops beyond 30 queued messages by default
  std::atomic<bool> stop{false};
  std::thread pump([&] {
    while (!stop) rec.handleTimeout(20);
  });
  std::string names;
  for (const auto& n : nodes) names += (names.empty() ? "" : ",") + n.name;
  std::vector<std::string> clock = {bin + "/auvsil_clock", "--url", url, "--participants", names};
  clock.insert(clock.end(), clock_args.begin(), clock_args.end());
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<pid_t> pids;
  for (const auto& n : nodes) {
    std::vector<std::string> w = {bin + "/auvsil_testnode",
                                  "--url",
                                  url,
                                  "--name",
                                  n.name,
                                  "--rate",
                                  std::to_string(n.rate_hz),
                                  "--publish",
                                  n.publish,
                                  "--input-timeout-s",
                                  "5",
                                  "--clock-timeout-s",
                                  "5"};
    std::string subs;
    for (const auto& [ch, hz] : n.inputs)
      subs += (subs.empty() ? "" : ",") + ch + ":" + std::to_string(hz);
    if (!subs.empty()) w.insert(w.end(), {"--subscribe", subs});
    if (extra.count(n.name)) w.insert(w.end(), extra.at(n.name).begin(), extra.at(n.name).end());
    pids.push_back(spawn(w));
  }
  const pid_t clock_pid = spawn(clock);
  run.clock_exit = wait_exit(clock_pid, 60.0);
  run.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (size_t i = 0; i < pids.size(); ++i) {
    const int code = wait_exit(pids[i], nodes[i].name == may_hang ? 0.5 : 10.0);
    if (nodes[i].name != may_hang) {
      EXPECT_NE(code, -1) << nodes[i].name << " did not exit";
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  stop = true;
  pump.join();
  return run;
}

void expect_same(const Payloads& a, const Payloads& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (const auto& [ch, list] : a) {
    ASSERT_TRUE(b.count(ch)) << what << ": channel " << ch;
    ASSERT_EQ(list.size(), b.at(ch).size()) << what << ": count on " << ch;
    for (size_t i = 0; i < list.size(); ++i) {
      ASSERT_EQ(list[i], b.at(ch)[i]) << what << ": message " << i << " on " << ch;
    }
  }
}

// Records, at each of its steps, the stamp of the latest message on its input.
class StampProbe : public NodeBase {
 public:
  StampProbe(double rate_hz, const std::string& channel, double publisher_hz)
      : NodeBase("probe", rate_hz, "records input stamps"),
        in_(add_input<auvsil::test_value_t>(channel, publisher_hz, Need::kRequired, "probe")) {}
  void step(const TickContext& ctx) override {
    seen.emplace_back(ctx.tick, in_.has() ? in_.latest_utime_us() : -1);
  }
  std::vector<std::pair<int64_t, int64_t>> seen;

 private:
  Input<auvsil::test_value_t>& in_;
};

}  // namespace

TEST(Lockstep, NodeSeesOnlyTheLatestEarlierStamp) {
  HostOptions opt;
  opt.master.max_time_s = 1.0;
  Host host(opt);
  auto fast = ring()[0];  // "a" publishes A at 50 Hz
  fast.inputs.clear();
  auto slow = ring()[2];  // "c" publishes C at 10 Hz
  slow.inputs.clear();
  host.add(std::make_unique<TestNode>(fast));
  host.add(std::make_unique<TestNode>(slow));
  auto p50 = std::make_unique<StampProbe>(50.0, "A", 50.0);
  auto p10 = std::make_unique<StampProbe>(50.0, "C", 10.0);
  p10->set_name("probe10");
  auto* probe50 = p50.get();
  auto* probe10 = p10.get();
  host.add(std::move(p50));
  host.add(std::move(p10));
  ASSERT_EQ(host.run().status, "ended");
  ASSERT_EQ(probe50->seen.size(), 51u);
  for (const auto& [tick, stamp] : probe50->seen) {
    EXPECT_EQ(stamp, tick == 0 ? -1 : (tick - 1) * 20000) << "tick " << tick;
  }
  for (const auto& [tick, stamp] : probe10->seen) {
    EXPECT_EQ(stamp, tick == 0 ? -1 : ((tick - 1) / 5) * 5 * 20000) << "tick " << tick;
  }
}

TEST(Lockstep, MemqRunsAreRepeatable) {
  const auto a = run_memq(4.0);
  const auto b = run_memq(4.0);
  ASSERT_EQ(a.at("A").size(), 201u);
  ASSERT_EQ(a.at("C").size(), 41u);
  expect_same(a, b, "memq vs memq");
}

TEST(Lockstep, SameBytesAcrossProcessesSpeedsAndLoad) {
  const auto reference = run_memq(4.0);
  auto full = run_processes(ring(), {"--max-time-s", "4"});
  ASSERT_EQ(full.clock_exit, 0);
  expect_same(reference, full.payloads, "memq vs udpm processes at full speed");

  auto paced = run_processes(ring(), {"--max-time-s", "4", "--speed", "4"});
  ASSERT_EQ(paced.clock_exit, 0);
  EXPECT_GT(paced.wall_s, 0.95) << "speed 4 over 4 s of sim time takes about 1 s";
  expect_same(reference, paced.payloads, "memq vs udpm paced at speed 4");

  // Two CPU hogs on this 2-core machine, and one participant doing real work.
  std::atomic<bool> hog{true};
  std::vector<std::thread> hogs;
  for (int i = 0; i < 2; ++i) {
    hogs.emplace_back([&] {
      volatile uint64_t x = 0;
      while (hog) x = x + 1;
    });
  }
  auto loaded = run_processes(ring(), {"--max-time-s", "4"}, {{"b", {"--work-us", "200"}}});
  hog = false;
  for (auto& t : hogs) t.join();
  ASSERT_EQ(loaded.clock_exit, 0);
  expect_same(reference, loaded.payloads, "memq vs udpm under CPU load");
}

TEST(Lockstep, RealTimeSpeedOneIsPaced) {
  auto nodes = ring();
  nodes.resize(2);
  nodes[0].inputs.clear();
  auto run = run_processes(nodes, {"--max-time-s", "4", "--speed", "1"});
  ASSERT_EQ(run.clock_exit, 0);
  EXPECT_GT(run.wall_s, 4.0);
  EXPECT_LT(run.wall_s, 5.5);
}

TEST(Lockstep, RealTimeModeKeepsWallClockWithinTwoPercentOver10s) {
  auto nodes = ring();
  auto run = run_processes(nodes, {"--max-time-s", "10", "--realtime"});
  ASSERT_EQ(run.clock_exit, 0);
  const double span_s = std::chrono::duration<double>(run.last_tick - run.first_tick).count();
  // 501 ticks: tick 0 to tick 500 is 10 s of simulated time.
  EXPECT_EQ(run.payloads.at("SIM_CLOCK").size(), 502u);
  EXPECT_NEAR(span_s, 10.0, 0.2);
}

TEST(Lockstep, DeadParticipantStopsTheRunNamingIt) {
  auto run = run_processes(ring(), {"--max-time-s", "100", "--ack-timeout-s", "1"},
                           {{"c", {"--die-at-tick", "30"}}});
  EXPECT_EQ(run.clock_exit, 1);
  EXPECT_LT(run.wall_s, 15.0);
  const auto& clocks = run.payloads.at("SIM_CLOCK");
  auvsil::sim_clock_t last;
  last.decode(clocks.back().data(), 0, static_cast<int>(clocks.back().size()));
  EXPECT_EQ(last.command, auvsil::sim_clock_t::COMMAND_STOP);
  EXPECT_NE(last.reason.find("from c"), std::string::npos) << last.reason;
  EXPECT_EQ(last.tick, 30);
}

TEST(Lockstep, HungParticipantStopsTheRunNamingIt) {
  auto run = run_processes(ring(), {"--max-time-s", "100", "--ack-timeout-s", "1"},
                           {{"b", {"--hang-at-tick", "12"}}}, "b");
  EXPECT_EQ(run.clock_exit, 1);
  const auto& clocks = run.payloads.at("SIM_CLOCK");
  auvsil::sim_clock_t last;
  last.decode(clocks.back().data(), 0, static_cast<int>(clocks.back().size()));
  EXPECT_NE(last.reason.find("from b"), std::string::npos) << last.reason;
}

TEST(Lockstep, NodeEndRequestStopsAfterItsTick) {
  HostOptions opt;
  opt.master.max_time_s = 100.0;
  Host host(opt);
  auto cfgs = ring();
  cfgs[1].end_at_tick = 77;
  for (const auto& c : cfgs) host.add(std::make_unique<TestNode>(c));
  auto s = host.run();
  EXPECT_EQ(s.status, "ended");
  EXPECT_EQ(s.ended_by, "b");
  EXPECT_EQ(s.ticks, 78);
  EXPECT_NEAR(s.sim_time_s, 77 * 0.02, 1e-9);
}

TEST(Lockstep, JoinTimeoutNamesTheMissingNode) {
  HostOptions opt;
  opt.master.join_timeout_s = 0.3;
  lcm::LCM lcm("memq://");
  MasterOptions m;
  m.participants = {"plant", "ghost"};
  m.join_timeout_s = 0.3;
  ClockMaster master(lcm, &lcm, m);
  const auto t0 = WallClock::now();
  while (!master.done() && WallClock::now() - t0 < std::chrono::seconds(5)) {
    lcm.handleTimeout(20);
    master.poll(WallClock::now());
  }
  ASSERT_TRUE(master.done());
  EXPECT_EQ(master.summary().status, "failed");
  EXPECT_NE(master.summary().reason.find("plant, ghost"), std::string::npos);
}
