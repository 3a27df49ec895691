// The plant node on an in-process memq:// bus (runtime Host): start state, rates,
// command rejection and hold, collision ending the run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>

#include "auvsil/actuator_cmd_t.hpp"
#include "auvsil/clearance_t.hpp"
#include "auvsil/plant/plant_node.hpp"
#include "auvsil/run_info_t.hpp"
#include "auvsil/runtime/host.hpp"
#include "auvsil/vehicle_state_t.hpp"

using namespace auvsil;

namespace {
const std::string kSrc = AUVSIL_SOURCE_DIR;

// Publishes a scripted ACTUATOR_CMD every tick.
class CmdNode : public runtime::NodeBase {
 public:
  explicit CmdNode(std::function<actuator_cmd_t(int64_t)> script)
      : NodeBase("gnc", 50.0, "scripted commands"), script_(std::move(script)) {
    out_ = &add_output<actuator_cmd_t>("ACTUATOR_CMD", 50.0, "scripted");
  }
  void step(const runtime::TickContext& ctx) override {
    actuator_cmd_t m = script_(ctx.tick);
    out_->publish(m);
  }

 private:
  std::function<actuator_cmd_t(int64_t)> script_;
  runtime::Output<actuator_cmd_t>* out_ = nullptr;
};

std::string write_scenario(const std::string& name, double depth_m, double current_east,
                           const std::string& extra = "") {
  const auto dir = std::filesystem::temp_directory_path() / ("auvsil_plant_test_" + name);
  std::filesystem::create_directories(dir);
  const auto path = dir / "scenario.yaml";
  std::ofstream(path) << "name: " << name << "\n"
                      << "terrain: {bottom: " << kSrc
                      << "/config/scenarios/terrain/flat_150m.asc}\n"
                      << "start: {north_m: -20.0, east_m: 5.0, depth_m: " << depth_m
                      << ", heading_deg: 90.0, speed_mps: 2.05}\n"
                      << "waypoints:\n  - {north_m: 180.0, east_m: 0.0, altitude_m: 20.0}\n"
                      << "current: {north_mps: 0.0, east_mps: " << current_east << "}\n"
                      << "max_time_s: 300\nseed: 3\n"
                      << extra;
  return path.string();
}

struct Run {
  runtime::RunSummary summary;
  std::vector<vehicle_state_t> states;
  std::vector<clearance_t> clearances;
  std::vector<run_info_t> run_infos;
  plant::PlantNodeCounters counters;
};

Run run(const std::string& scenario, double max_time_s,
        std::function<actuator_cmd_t(int64_t)> script) {
  runtime::HostOptions opt;
  opt.master.max_time_s = max_time_s;
  Run r;
  opt.tap = [&](const std::string& ch, const void* data, int size) {
    if (ch == "STATE_TRUTH") {
      vehicle_state_t m;
      if (m.decode(data, 0, size) > 0) r.states.push_back(m);
    } else if (ch == "CLEARANCE_TRUTH") {
      clearance_t m;
      if (m.decode(data, 0, size) > 0) r.clearances.push_back(m);
    } else if (ch == "RUN_INFO") {
      run_info_t m;
      if (m.decode(data, 0, size) > 0) r.run_infos.push_back(m);
    }
  };
  runtime::Host host(opt);
  auto node = plant::make_plant_node();
  node->configure({{"config_dir", kSrc + "/config"}, {"scenario", scenario}});
  const runtime::NodeBase* plant_ptr = node.get();
  host.add(std::move(node));
  host.add(std::make_unique<CmdNode>(std::move(script)));
  r.summary = host.run();
  r.counters = plant::plant_node_counters(*plant_ptr);
  return r;
}

actuator_cmd_t cmd(double fin, double prop) {
  actuator_cmd_t m{};
  for (double& f : m.fin_cmd_rad) f = fin;
  m.propeller_cmd_rps = prop;
  return m;
}
}  // namespace

TEST(PlantNode, StartRatesRejectionAndHold) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto r = run(write_scenario("basic", 30.0, 0.3), 4.0, [&](int64_t tick) {
    if (tick == 50) return cmd(nan, 2.65);  // rejected
    if (tick >= 60) return cmd(0.1, 99.0);  // propeller out of range: rejected every tick
    return cmd(0.1, 2.65);
  });
  ASSERT_EQ(r.summary.status, "ended") << r.summary.reason;
  ASSERT_EQ(r.states.size(), static_cast<size_t>(r.summary.ticks));
  EXPECT_EQ(r.clearances.size(), (r.states.size() + 4) / 5);
  // Tick 0: the scenario's start, at rest in the water at the start speed, heading east.
  const auto& s0 = r.states.front();
  EXPECT_EQ(s0.utime, 0);
  EXPECT_DOUBLE_EQ(s0.north_m, -20.0);
  EXPECT_DOUBLE_EQ(s0.depth_m, 30.0);
  EXPECT_NEAR(s0.yaw_rad, M_PI / 2, 1e-12);
  EXPECT_NEAR(s0.u_mps, 2.05 + 0.3, 1e-9);  // current from astern
  EXPECT_NEAR(s0.propeller_rps, 2.65, 0.02);
  EXPECT_DOUBLE_EQ(s0.current_east_mps, 0.3);
  EXPECT_EQ(r.states[7].utime, 7 * 20000);
  // Commands move the fins at the servo rate and are held through the rejected ones.
  EXPECT_NEAR(r.states[50].fin_rad[0], 0.1, 1e-9);
  EXPECT_NEAR(r.states[55].fin_rad[0], 0.1, 1e-9);
  EXPECT_NEAR(r.states.back().propeller_rps, s0.propeller_rps, 0.01);
  EXPECT_EQ(r.counters.rejected_commands, 1u + (r.summary.ticks - 61));
  // Clearance to the 150 m floor.
  EXPECT_NEAR(r.clearances.front().bottom_m, 150.0 - 30.0 - 0.375, 0.05);
  EXPECT_NEAR(r.clearances.front().surface_m, 30.0 - 0.375, 1e-6);
  EXPECT_EQ(r.clearances.front().contact, 0);
}

TEST(PlantNode, TouchingTheBottomEndsTheRun) {
  // 2 m above the floor, nose down with all horizontal fins.
  const auto r = run(write_scenario("collide", 147.6, 0.0), 60.0, [](int64_t) {
    actuator_cmd_t m = cmd(0.0, 2.65);
    m.fin_cmd_rad[2] = m.fin_cmd_rad[3] = -0.2;
    return m;
  });
  EXPECT_EQ(r.summary.status, "ended");
  EXPECT_EQ(r.summary.reason, "collided with bottom");
  EXPECT_LT(r.summary.sim_time_s, 20.0);
  ASSERT_FALSE(r.clearances.empty());
  EXPECT_EQ(r.clearances.back().contact, clearance_t::CONTACT_BOTTOM);
  EXPECT_LE(r.clearances.back().bottom_m, 0.0);
}

TEST(PlantNode, SameScenarioSameStates) {
  auto script = [](int64_t tick) {
    actuator_cmd_t m = cmd(0.05 * std::sin(0.05 * static_cast<double>(tick)), 2.65);
    return m;
  };
  const auto a = run(write_scenario("det", 60.0, 0.2), 3.0, script);
  const auto b = run(write_scenario("det", 60.0, 0.2), 3.0, script);
  ASSERT_EQ(a.states.size(), b.states.size());
  for (size_t i = 0; i < a.states.size(); ++i) {
    EXPECT_EQ(a.states[i].north_m, b.states[i].north_m);
    EXPECT_EQ(a.states[i].yaw_rad, b.states[i].yaw_rad);
  }
  EXPECT_GT(std::abs(a.states.back().r_radps), 1e-4);
}

TEST(PlantNode, PublishesRunInfoAtTickZeroAndEveryTenSeconds) {
  const auto hold = [](int64_t) { return cmd(0.0, 2.65); };
  const auto geo =
      run(write_scenario("geo", 60.0, 0.0, "origin: {lat_deg: 63.4305, lon_deg: 10.3951}\n"), 20.5,
          hold);
  ASSERT_EQ(geo.summary.status, "ended") << geo.summary.reason;
  ASSERT_EQ(geo.run_infos.size(), 3u);  // t = 0, 10, 20 s
  for (size_t i = 0; i < geo.run_infos.size(); ++i) {
    const run_info_t& m = geo.run_infos[i];
    EXPECT_EQ(m.utime, static_cast<int64_t>(i) * 10'000'000);
    EXPECT_EQ(m.scenario_name, "geo");
    EXPECT_EQ(m.seed, 3);
    EXPECT_EQ(m.bottom_grid, "flat_150m.asc");
    EXPECT_EQ(m.ice_grid, "");
    EXPECT_EQ(m.origin_kind, run_info_t::ORIGIN_WGS84);
    EXPECT_EQ(m.origin_lat_deg, 63.4305);
    EXPECT_EQ(m.origin_lon_deg, 10.3951);
    EXPECT_EQ(m.frame_proj.rfind("+proj=tmerc +lat_0=63.4305 +lon_0=10.3951 +k=1 ", 0), 0u);
  }
  const auto metres = run(write_scenario("metres", 60.0, 0.0), 0.5, hold);
  ASSERT_EQ(metres.run_infos.size(), 1u);
  EXPECT_EQ(metres.run_infos[0].origin_kind, run_info_t::ORIGIN_NONE);
  EXPECT_EQ(metres.run_infos[0].frame_proj, "");
}
