// The gnc node on a real (memq://) bus in the single-process host, with a test
// plant node (plant library) and a test sonar node (sonar library over a flat
// bottom): mission complete ends the run, channel rates, the autopilot test
// through the node (reference steps), determinism of the payloads.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>

#include <unistd.h>

#include <gtest/gtest.h>

#include "auvsil/actuator_cmd_t.hpp"
#include "auvsil/autopilot_ref_t.hpp"
#include "auvsil/gnc/gnc_node.hpp"
#include "auvsil/guidance_t.hpp"
#include "auvsil/plant/plant.hpp"
#include "auvsil/runtime/host.hpp"
#include "auvsil/sensors/sonar.hpp"
#include "auvsil/sensors/sonar_wire.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/vehicle/params_yaml.hpp"
#include "auvsil/vehicle_state_t.hpp"
#include "auvsil/world/world.hpp"

using namespace auvsil;

namespace {

const std::string kConfig = AUVSIL_CONFIG_DIR;

// Plant stand-in: integrates the plant library with the last ACTUATOR_CMD.
class TestPlant : public runtime::NodeBase {
 public:
  TestPlant(const vehicle::VehicleParams& vp, double n, double e, double d, double yaw, double u)
      : NodeBase("plant", 50.0, "test plant"),
        cmd_(add_input<actuator_cmd_t>("ACTUATOR_CMD", 50.0, runtime::Need::kRequired, "cmd")),
        out_(add_output<vehicle_state_t>("STATE_TRUTH", 50.0, "truth")),
        plant_(vp, 1) {
    vehicle::Vector6d nu = vehicle::Vector6d::Zero();
    nu(0) = u;
    auto s = plant::make_state(Eigen::Vector3d(n, e, d), 0, 0, yaw, nu);
    s.propeller_rps = vehicle::propeller_rps_for_speed(vp, u);
    plant_.reset(s);
    cmd0_.propeller_rps = s.propeller_rps;
  }
  void step(const runtime::TickContext& ctx) override {
    plant::ActuatorCommand c = cmd0_;
    if (cmd_.has()) {
      for (int i = 0; i < 4; ++i) c.fin_rad[i] = cmd_.latest().fin_cmd_rad[i];
      c.propeller_rps = cmd_.latest().propeller_cmd_rps;
    }
    if (ctx.tick > 0) plant_.advance(c, ctx.dt_s());
    const plant::PlantState& p = plant_.state();
    const Eigen::Vector3d e = p.euler();
    vehicle_state_t m{};
    m.north_m = p.pos_ned_m.x(), m.east_m = p.pos_ned_m.y(), m.depth_m = p.pos_ned_m.z();
    m.roll_rad = e.x(), m.pitch_rad = e.y(), m.yaw_rad = e.z();
    m.u_mps = p.nu(0), m.v_mps = p.nu(1), m.w_mps = p.nu(2);
    m.p_radps = p.nu(3), m.q_radps = p.nu(4), m.r_radps = p.nu(5);
    for (int i = 0; i < 4; ++i) m.fin_rad[i] = p.fin_rad[i];
    m.propeller_rps = p.propeller_rps;
    out_.publish(m);
  }

 private:
  runtime::Input<actuator_cmd_t>& cmd_;
  runtime::Output<vehicle_state_t>& out_;
  plant::Plant plant_;
  plant::ActuatorCommand cmd0_;
};

class TestSonar : public runtime::NodeBase {
 public:
  explicit TestSonar(double bottom_depth_m)
      : NodeBase("sonar", 10.0, "test sonar"),
        in_(add_input<vehicle_state_t>("STATE_TRUTH", 50.0, runtime::Need::kRequired, "pose")),
        out_(add_output<sonar_ranges_t>("SONAR_RANGES", 10.0, "ranges")),
        world_(world::World::flat(bottom_depth_m, std::nullopt, 3000.0, 20.0)),
        model_(sensors::SonarConfig::thesis_default()) {}
  void step(const runtime::TickContext&) override {
    sonar_ranges_t m{};
    sensors::SonarReadings r;
    if (in_.has()) {
      const auto& s = in_.latest();
      r = model_.measure(world_,
                         {s.north_m, s.east_m, s.depth_m, s.roll_rad, s.pitch_rad, s.yaw_rad});
    }
    sensors::to_message(r, m);
    out_.publish(m);
  }

 private:
  runtime::Input<vehicle_state_t>& in_;
  runtime::Output<sonar_ranges_t>& out_;
  world::World world_;
  sensors::SonarModel model_;
};

// CAS stand-in: passes gnc's guidance back as AUTOPILOT_REF and, from skip_after_s on,
// declares waypoint skip_index unreachable (thesis ch. 13) while it is the active one.
class TestCas : public runtime::NodeBase {
 public:
  TestCas(int skip_index, double skip_after_s)
      : NodeBase("cas", 10.0, "test cas"),
        in_(add_input<guidance_t>("GUIDANCE", 10.0, runtime::Need::kRequired, "guidance")),
        out_(add_output<autopilot_ref_t>("AUTOPILOT_REF", 10.0, "refs")),
        skip_index_(skip_index),
        skip_after_s_(skip_after_s) {}
  void step(const runtime::TickContext& ctx) override {
    guidance_t g{};  // before the first GUIDANCE: heading north at nominal speed
    g.speed_ref_mps = 2.05;
    g.waypoint_index = -1;
    if (in_.has()) g = in_.latest();
    autopilot_ref_t r{};
    r.yaw_ref_rad = g.yaw_ref_rad;
    r.pitch_ref_rad = g.pitch_ref_rad;
    r.vertical_mode = autopilot_ref_t::VERTICAL_ALTITUDE;
    r.speed_ref_mps = g.speed_ref_mps;
    r.priority = autopilot_ref_t::PRIORITY_ROLL;
    if (ctx.t_s() >= skip_after_s_ && g.waypoint_index == skip_index_)
      r.skip_waypoint_number = skip_index_ + 1;
    out_.publish(r);
  }

 private:
  runtime::Input<guidance_t>& in_;
  runtime::Output<autopilot_ref_t>& out_;
  int skip_index_;
  double skip_after_s_;
};

struct RunResult {
  runtime::RunSummary summary;
  std::map<std::string, int> counts;
  std::vector<vehicle_state_t> est;
  std::vector<guidance_t> guidance;
  std::vector<std::string> payloads;
};

RunResult run(const std::string& scenario_yaml, double max_time_s, double n0, double e0, double d0,
              double yaw0, std::unique_ptr<runtime::NodeBase> cas = nullptr) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("gnc_node_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / "scenario.yaml";
  std::ofstream(path) << scenario_yaml;
  RunResult res;
  runtime::HostOptions opt;
  opt.master.max_time_s = max_time_s;
  opt.tap = [&](const std::string& ch, const void* data, int size) {
    ++res.counts[ch];
    if (ch == "STATE_EST") {
      vehicle_state_t m;
      m.decode(data, 0, size);
      res.est.push_back(m);
    } else if (ch == "GUIDANCE") {
      guidance_t m;
      m.decode(data, 0, size);
      res.guidance.push_back(m);
    }
    if (ch == "STATE_EST" || ch == "ACTUATOR_CMD" || ch == "GUIDANCE")
      res.payloads.emplace_back(static_cast<const char*>(data), size);
  };
  runtime::Host host(opt);
  const vehicle::VehicleParams vp = vehicle::load_vehicle(kConfig + "/vehicle/hugin1000.yaml");
  host.add(std::make_unique<TestPlant>(vp, n0, e0, d0, yaw0, 2.05));
  host.add(std::make_unique<TestSonar>(150.0));
  auto g = gnc::make_gnc_node(cas == nullptr);
  std::map<std::string, std::string> args{{"scenario", path.string()}, {"config_dir", kConfig}};
  if (!cas) args["no-cas"] = "true";
  g->configure(args);
  host.add(std::move(g));
  if (cas) host.add(std::move(cas));
  res.summary = host.run();
  std::filesystem::remove_all(dir);
  return res;
}

const std::string kTerrain = kConfig + "/scenarios/terrain/flat_150m.asc";

std::string mission_yaml() {
  return "name: gnc_node_mission\nterrain: {bottom: " + kTerrain +
         "}\nstart: {north_m: 0, east_m: 0, depth_m: 125, heading_deg: 0, speed_mps: 2.05}\n"
         "waypoints:\n  - {north_m: 80, east_m: 0, altitude_m: 20}\n"
         "  - {north_m: 80, east_m: 60, altitude_m: 25}\n"
         "cas: {enabled: false}\nmax_time_s: 300\nseed: 3\n";
}

}  // namespace

TEST(GncNode, MissionCompleteEndsTheRunAndRatesHold) {
  const RunResult r = run(mission_yaml(), 300.0, 0, 0, 125, 0);
  EXPECT_EQ(r.summary.status, "ended") << r.summary.reason;
  EXPECT_EQ(r.summary.reason, "mission complete");
  EXPECT_EQ(r.summary.ended_by, "gnc");
  EXPECT_LT(r.summary.sim_time_s, 200.0);
  // 50 Hz STATE_EST and ACTUATOR_CMD, 10 Hz GUIDANCE.
  EXPECT_NEAR(r.counts.at("STATE_EST"), 50.0 * r.summary.sim_time_s, 3);
  EXPECT_NEAR(r.counts.at("ACTUATOR_CMD"), 50.0 * r.summary.sim_time_s, 3);
  EXPECT_NEAR(r.counts.at("GUIDANCE"), 10.0 * r.summary.sim_time_s, 2);
  ASSERT_FALSE(r.guidance.empty());
  // gnc ends the run on the 50 Hz tick it enters the last circle of acceptance; the last
  // 10 Hz GUIDANCE may come up to 4 ticks earlier.
  EXPECT_EQ(r.guidance.back().waypoint_index, 1);
  EXPECT_LT(r.guidance.back().distance_to_waypoint_m, 10.0 + 5 * 0.02 * 2.1);
  EXPECT_EQ(r.guidance.back().n_waypoints, 2);
  // Second leg heads east at its own altitude reference.
  bool saw_leg2 = false;
  for (const auto& g : r.guidance)
    if (g.waypoint_index == 1) {
      saw_leg2 = true;
      EXPECT_EQ(g.altitude_ref_m, 25.0);
    }
  EXPECT_TRUE(saw_leg2);
  EXPECT_GT(r.est.back().east_m, 45.0);
  EXPECT_GT(r.guidance.back().altitude_m, 0.0);
}

TEST(GncNode, ReferenceStepsRunTheAutopilotTestAndAreDeterministic) {
  const std::string yaml = "name: gnc_node_steps\nterrain: {bottom: " + kTerrain +
                           "}\nstart: {north_m: 0, east_m: 0, depth_m: 120, heading_deg: 0, "
                           "speed_mps: 2.05}\nwaypoints: []\nreference_steps:\n"
                           "  - {t_s: 10, yaw_deg: 90, pitch_deg: 45}\n"
                           "autopilot: lq_torque_alloc\nautopilot_priority: roll\n"
                           "cas: {enabled: false}\nmax_time_s: 60\nseed: 1\n";
  const RunResult a = run(yaml, 60.0, 0, 0, 120, 0);
  EXPECT_EQ(a.summary.status, "ended") << a.summary.reason;
  ASSERT_GT(a.est.size(), 2900u);
  double peak_roll = 0;
  for (const auto& s : a.est) peak_roll = std::max(peak_roll, std::abs(s.roll_rad));
  EXPECT_LT(peak_roll, 0.0178);  // a tenth of LQ rudder control's 0.178 rad
  EXPECT_NEAR(a.est.back().yaw_rad, std::numbers::pi / 2, 0.05);
  EXPECT_NEAR(a.est.back().pitch_rad, std::numbers::pi / 4, 0.05);
  EXPECT_NEAR(a.guidance.back().yaw_ref_rad, std::numbers::pi / 2, 1e-12);
  const RunResult b = run(yaml, 60.0, 0, 0, 120, 0);
  EXPECT_EQ(a.payloads, b.payloads);  // same scenario and seed: the same bytes
}

TEST(GncNode, WaypointTheCasDeclaresUnreachableIsSkippedAndTheMissionGoesOn) {
  // Waypoint 0 is 400 m ahead; at 10 s the CAS declares it unreachable: gnc turns for
  // waypoint 1 on the leg starting at waypoint 0 and completes the mission.
  const std::string yaml = "name: gnc_node_skip\nterrain: {bottom: " + kTerrain +
                           "}\nstart: {north_m: 0, east_m: 0, depth_m: 125, heading_deg: 0, "
                           "speed_mps: 2.05}\nwaypoints:\n"
                           "  - {north_m: 400, east_m: 0, altitude_m: 20}\n"
                           "  - {north_m: 0, east_m: 60, altitude_m: 20}\n"
                           "max_time_s: 300\nseed: 3\n";
  const RunResult r = run(yaml, 300.0, 0, 0, 125, 0, std::make_unique<TestCas>(0, 10.0));
  EXPECT_EQ(r.summary.reason, "mission complete");
  ASSERT_FALSE(r.guidance.empty());
  double t_switch = -1, north_max = 0;
  for (const auto& g : r.guidance)
    if (g.waypoint_index == 1 && t_switch < 0) {
      t_switch = 1e-6 * static_cast<double>(g.utime);
      EXPECT_EQ(g.leg_start_north_m, 400.0);  // the next leg starts from the skipped waypoint
    }
  for (const auto& s : r.est) north_max = std::max(north_max, s.north_m);
  EXPECT_GT(t_switch, 10.0);
  EXPECT_LT(t_switch, 10.5);   // within a few ticks of the request
  EXPECT_LT(north_max, 60.0);  // it never went on to waypoint 0
  EXPECT_EQ(r.guidance.back().waypoint_index, 1);
}
