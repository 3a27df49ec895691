// Channel and node faults applied by the node runtime (docs/faults.md): drop, delay,
// freeze and corrupt on a receiver's input, a silent node's null messages, and the
// checks on FAULTS a node's runtime makes. Runs on the memq host with test nodes.
#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "auvsil/fault_t.hpp"
#include "auvsil/runtime/host.hpp"
#include "auvsil/runtime/testnode.hpp"
#include "auvsil/vehicle_state_t.hpp"

using namespace auvsil::runtime;
using auvsil::fault_t;

namespace {

fault_t make(const std::string& target, int8_t kind, double value, double start_s,
             double duration_s, int64_t seed = 5) {
  fault_t f{};
  f.start_utime = static_cast<int64_t>(start_s * 1e6);
  f.target = target;
  f.kind = kind;
  f.value = value;
  f.duration_s = duration_s;
  f.beam_first = f.beam_last = -1;
  f.seed = seed;
  return f;
}

// Publishes its faults on FAULTS at tick 0 (as auvsil_faults does, ahead of their start).
class Injector : public NodeBase {
 public:
  explicit Injector(std::vector<fault_t> faults)
      : NodeBase("injector", 50.0, "publishes faults", false),
        out_(add_output<fault_t>("FAULTS", 0.0, "faults")),
        faults_(std::move(faults)) {}
  void step(const TickContext& ctx) override {
    if (ctx.tick != 0) return;
    for (fault_t f : faults_) out_.publish(f);
  }

 private:
  Output<fault_t>& out_;
  std::vector<fault_t> faults_;
};

// Records, at each step, the stamp and value of the message in view on channel A.
class Probe : public NodeBase {
 public:
  explicit Probe(std::string name)
      : NodeBase(std::move(name), 50.0, "records input A"),
        in_(add_input<auvsil::test_value_t>("A", 50.0, Need::kRequired, "probe")) {}
  void step(const TickContext& ctx) override {
    seen[ctx.tick] = {in_.has() ? in_.latest_utime_us() : -1, in_.has() ? in_.latest().value : 0};
    fresh[ctx.tick] = in_.fresh().size();
  }
  std::map<int64_t, std::pair<int64_t, int64_t>> seen;  // tick -> (stamp, value)
  std::map<int64_t, size_t> fresh;
  const FaultCounters& counters() const { return fault_counters(); }

 private:
  Input<auvsil::test_value_t>& in_;
};

struct FaultRun {
  RunSummary summary;
  Probe* probe = nullptr;
  Probe* other = nullptr;
  std::map<std::string, int> published;  // messages per channel on the bus
};

FaultRun run(const std::vector<fault_t>& faults, double max_time_s = 3.0) {
  HostOptions opt;
  opt.master.max_time_s = max_time_s;
  opt.driver.input_timeout_s = 2.0;
  FaultRun r;
  opt.tap = [&r](const std::string& ch, const void*, int) { ++r.published[ch]; };
  auto host = std::make_unique<Host>(opt);
  host->add(std::make_unique<Injector>(faults));
  TestNodeConfig a{"a", 50.0, "A", {}};
  host->add(std::make_unique<TestNode>(a));
  auto p = std::make_unique<Probe>("probe");
  auto q = std::make_unique<Probe>("other");
  r.probe = p.get();
  r.other = q.get();
  host->add(std::move(p));
  host->add(std::move(q));
  static std::vector<std::unique_ptr<Host>> keep;  // the probes live as long as their host
  r.summary = host->run();
  keep.push_back(std::move(host));
  return r;
}

constexpr int64_t kTick = 20000;
// Ticks whose input stamp (the publisher's previous tick) lies in [1 s, 2 s).
bool stamp_in_window(int64_t tick) {
  return (tick - 1) * kTick >= 1'000'000 && (tick - 1) * kTick < 2'000'000;
}

}  // namespace

TEST(ChannelFaults, DropIsSeededSameInEveryReceiverAndOnlyInItsWindow) {
  const FaultRun r = run({make("channel:A", fault_t::KIND_DROP, 0.5, 1.0, 1.0)});
  ASSERT_EQ(r.summary.status, "ended") << r.summary.reason;  // no stall on dropped inputs
  int dropped = 0, window = 0;
  for (const auto& [tick, sv] : r.probe->seen) {
    if (tick == 0) continue;
    const int64_t expected = (tick - 1) * kTick;
    if (!stamp_in_window(tick)) {
      EXPECT_EQ(sv.first, expected) << "tick " << tick;  // untouched outside the window
      continue;
    }
    ++window;
    if (sv.first != expected) {
      ++dropped;
      EXPECT_LT(sv.first, expected);           // the last one that got through stays in view
      EXPECT_EQ(r.probe->fresh.at(tick), 0u);  // nothing new this step
    }
    EXPECT_EQ(r.other->seen.at(tick), sv) << "tick " << tick;  // the same draw for both
  }
  EXPECT_EQ(window, 50);
  EXPECT_GT(dropped, 15);
  EXPECT_LT(dropped, 35);
  // Repeatable.
  const FaultRun again = run({make("channel:A", fault_t::KIND_DROP, 0.5, 1.0, 1.0)});
  EXPECT_EQ(again.probe->seen, r.probe->seen);
  // Another seed drops other messages.
  const FaultRun other = run({make("channel:A", fault_t::KIND_DROP, 0.5, 1.0, 1.0, 99)});
  EXPECT_NE(other.probe->seen, r.probe->seen);
}

TEST(ChannelFaults, DelayShiftsWhatTheReceiverSeesByWholeTicks) {
  const FaultRun r = run({make("channel:A@probe", fault_t::KIND_DELAY, 3, 1.0, 1.0)});
  ASSERT_EQ(r.summary.status, "ended") << r.summary.reason;
  for (const auto& [tick, sv] : r.probe->seen) {
    if (tick < 60 || tick > 100) continue;
    // Stamps in the window are seen 3 ticks late; the last stamp before it stays in view.
    const int64_t normal = (tick - 1) * kTick;
    if (normal >= 1'000'000 && normal < 2'000'000) {
      EXPECT_EQ(sv.first, std::max<int64_t>(normal - 3 * kTick, 1'000'000 - kTick))
          << "tick " << tick;
    }
    // Only the named receiver is affected.
    EXPECT_EQ(r.other->seen.at(tick).first, normal) << "tick " << tick;
  }
}

TEST(ChannelFaults, FreezeRepeatsTheLastMessageUnderNewStamps) {
  const FaultRun r = run({make("channel:A", fault_t::KIND_FREEZE, 0, 1.0, 1.0)});
  ASSERT_EQ(r.summary.status, "ended") << r.summary.reason;
  const auto held = r.probe->seen.at(50);  // stamp 0.98 s: the last before the window
  ASSERT_EQ(held.first, 980000);
  for (int64_t tick = 51; tick <= 100; ++tick) {
    EXPECT_EQ(r.probe->seen.at(tick).first, (tick - 1) * kTick) << tick;  // stamps go on
    EXPECT_EQ(r.probe->seen.at(tick).second, held.second) << tick;        // the value does not
  }
  EXPECT_NE(r.probe->seen.at(102).second, held.second);  // after the window: live again
}

TEST(ChannelFaults, CorruptSetsEveryFloatToNaNInAFraction) {
  auvsil::faults::Schedule sched;
  auvsil::faults::Fault f;
  f.target = "channel:STATE_EST";
  f.kind = auvsil::faults::Kind::kCorrupt;
  f.value = 1.0;
  f.start_us = 0;
  sched.add(f);
  Input<auvsil::vehicle_state_t> in;
  in.spec.channel = "STATE_EST";
  in.set_receiver("cas");  // as the node's driver does
  in.channel_faults = &sched;
  auvsil::vehicle_state_t m{};
  m.utime = 20000;
  m.north_m = 3.0;
  m.fin_rad[2] = 0.1;
  std::vector<uint8_t> bytes(m.getEncodedSize());
  m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  lcm::ReceiveBuffer rb{bytes.data(), static_cast<uint32_t>(bytes.size()), 0};
  in.receive(&rb);
  ASSERT_TRUE(in.advance_to(40000, 20000));
  ASSERT_TRUE(in.has());
  EXPECT_EQ(in.latest().utime, 20000);  // integers stay
  EXPECT_TRUE(std::isnan(in.latest().north_m));
  EXPECT_TRUE(std::isnan(in.latest().fin_rad[2]));
  EXPECT_TRUE(std::isnan(in.latest().current_east_mps));
  EXPECT_EQ(in.corrupted, 1u);
}

TEST(NodeFaults, SilentNodeKeepsTheLockstepAndPublishesNothingInItsWindow) {
  const FaultRun r = run({make("node:a", fault_t::KIND_SILENT, 0, 1.0, 0.5)});
  ASSERT_EQ(r.summary.status, "ended") << r.summary.reason;  // receivers did not stall
  EXPECT_EQ(r.summary.ticks, 151);
  // a published A at 50 Hz except for the 25 ticks of [1.0, 1.5) s.
  EXPECT_EQ(r.published.at("A"), 151 - 25);
  EXPECT_EQ(r.published.at("SIM_SILENT"), 25);
  EXPECT_EQ(r.probe->seen.at(75).first, 980000);  // at 1.5 s the last A in view is 0.98 s
  EXPECT_EQ(r.probe->seen.at(76).first, 1'500'000);
}

TEST(NodeFaults, RefusedFaultsAreCountedNotApplied) {
  // Delay must be whole ticks; a drop fraction above 1 is refused; unknown targets too.
  const FaultRun r = run({make("channel:A", fault_t::KIND_DELAY, 2.5, 1.0, 1.0),
                          make("channel:A", fault_t::KIND_DROP, 1.5, 1.0, 1.0),
                          make("radar", fault_t::KIND_DROPOUT, 0, 1.0, 1.0),
                          make("channel:A", fault_t::KIND_DROP, 1.0, 0.0, 0.0)});
  ASSERT_EQ(r.summary.status, "ended");
  EXPECT_EQ(r.probe->counters().rejected, 3u);
  EXPECT_EQ(r.probe->counters().accepted, 1u);
  EXPECT_EQ(r.probe->counters().late, 1u);  // starts at 0 s, seen at the first step after
}
