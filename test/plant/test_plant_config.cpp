// Vehicle file and open-loop inputs: validation messages name file, key and range.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "auvsil/config/yaml.hpp"
#include "auvsil/plant/open_loop.hpp"
#include "auvsil/vehicle/params_yaml.hpp"

using namespace auvsil::plant;
using namespace auvsil::vehicle;

namespace {
const std::string kVehicle = std::string(AUVSIL_SOURCE_DIR) + "/config/vehicle/hugin1000.yaml";

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const auvsil::runtime::ConfigError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(PlantConfig, LoadsVehicleFile) {
  const VehicleParams p = load_vehicle(kVehicle);
  EXPECT_NEAR(p.weight_n, p.buoyancy_n, 1.0);  // neutral
  EXPECT_NEAR(p.fin_max_rad, 12.5 * M_PI / 180.0, 1e-12);
  EXPECT_GT(p.fin_rate_limit_radps, 0.0);
  EXPECT_EQ(p.file, kVehicle);
}

TEST(PlantConfig, OverridesReplaceKeys) {
  YAML::Node over = YAML::Load("{fins: {max_deg: 10}, integrator: {step_s: 0.01}}");
  const VehicleParams p = load_vehicle(kVehicle, over);
  EXPECT_NEAR(p.fin_max_rad, 10.0 * M_PI / 180.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.step_s, 0.01);
  EXPECT_DOUBLE_EQ(p.Y_du2, load_vehicle(kVehicle).Y_du2);
}

TEST(PlantConfig, BadValuesNameFileKeyAndRange) {
  auto with = [&](const std::string& yaml) {
    return error_of([&] { load_vehicle(kVehicle, YAML::Load(yaml)); });
  };
  std::string e = with("{fins: {max_deg: 100}}");
  EXPECT_NE(e.find("hugin1000.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("fins.max_deg"), std::string::npos) << e;
  EXPECT_NE(e.find("45"), std::string::npos) << e;
  e = with("{damping: {N_ur: 5.0}}");  // damping must be negative
  EXPECT_NE(e.find("damping.N_ur"), std::string::npos) << e;
  e = with("{damping: {N_urr: -5.0}}");  // typo
  EXPECT_NE(e.find("N_urr"), std::string::npos) << e;
  e = with("{integrator: {step_s: .nan}}");
  EXPECT_NE(e.find("integrator.step_s"), std::string::npos) << e;
  e = with("{rigid_body: {displaced_volume_m3: 2.0}}");
  EXPECT_NE(e.find("displaced_volume_m3"), std::string::npos) << e;
  e = error_of([] { load_vehicle("/nonexistent/vehicle.yaml"); });
  EXPECT_NE(e.find("/nonexistent/vehicle.yaml"), std::string::npos) << e;
}

TEST(PlantOpenLoop, ParsesInputsAndRuns) {
  const YAML::Node doc = YAML::Load(R"(
initial: {u_mps: 2.05, depth_m: 100, propeller_rps: 2.65, yaw_rad: 0.5}
steps:
  - {t_s: 0,  fins_deg: [0, 0, 0, 0], propeller_rps: 2.65}
  - {t_s: 1, fins_deg: [12.5, 12.5, 0, 0], propeller_rps: 2.65}
)");
  const OpenLoopInputs in = parse_open_loop_inputs(doc, "in.yaml");
  ASSERT_EQ(in.steps.size(), 2u);
  EXPECT_NEAR(in.steps[1].cmd.fin_rad[0], 12.5 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(in.initial.euler()(2), 0.5, 1e-12);
  const auto s = run_open_loop(load_vehicle(kVehicle), in, 3.0, 0.1);
  ASSERT_EQ(s.size(), 31u);
  EXPECT_DOUBLE_EQ(s[0].state.nu(0), 2.05);
  EXPECT_DOUBLE_EQ(s[10].state.fin_rad[0], 0.0);  // step at 1 s not yet applied at t = 1 s
  EXPECT_GT(s[30].state.fin_rad[0], 0.2);
  std::ostringstream os;
  write_csv(os, s);
  const std::string csv = os.str();
  EXPECT_EQ(csv.substr(0, csv.find('\n')), csv_header());
  EXPECT_NE(csv_header().find("north_m"), std::string::npos);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 32);
}

TEST(PlantOpenLoop, RejectsBadInputs) {
  auto err = [](const std::string& y) {
    return error_of([&] { parse_open_loop_inputs(YAML::Load(y), "in.yaml"); });
  };
  EXPECT_NE(err("{steps: []}").find("steps"), std::string::npos);
  EXPECT_NE(err("{steps: [{t_s: 1, fins_deg: [0,0,0,0], propeller_rps: 1}]}").find("t_s"),
            std::string::npos);
  EXPECT_NE(err("{steps: [{t_s: 0, fins_deg: [0,0,0], propeller_rps: 1}]}").find("fins_deg"),
            std::string::npos);
  EXPECT_NE(err("{initial: {speed: 2}, steps: [{t_s: 0, fins_deg: [0,0,0,0], propeller_rps: 1}]}")
                .find("speed"),
            std::string::npos);
  EXPECT_NE(err("{steps: [{t_s: 0, fins_deg: [0,0,.nan,0], propeller_rps: 1}]}").find("fins_deg"),
            std::string::npos);
}
