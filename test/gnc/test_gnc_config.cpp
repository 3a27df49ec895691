// config/gnc/gnc.yaml loading and the gnc scenarios.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include <gtest/gtest.h>

#include "auvsil/config/scenario.hpp"
#include "auvsil/gnc/gnc_config.hpp"

using namespace auvsil;
using namespace auvsil::gnc;

namespace {
const std::string kConfig = AUVSIL_CONFIG_DIR;
std::string write_tmp(const std::string& name, const std::string& text) {
  const auto p = std::filesystem::temp_directory_path() / name;
  std::ofstream(p) << text;
  return p.string();
}
std::string with_replaced(const std::string& from, const std::string& to) {
  std::ifstream f(kConfig + "/gnc/gnc.yaml");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}
}  // namespace

TEST(GncConfig, RepoFileLoads) {
  const GncConfig c = load_gnc_config(kConfig + "/gnc/gnc.yaml");
  EXPECT_EQ(c.los.lookahead_m, 15.0);
  EXPECT_EQ(c.los.acceptance_radius_m, 10.0);
  EXPECT_NEAR(c.autopilot.pitch_limit_rad, 60.0 * std::numbers::pi / 180.0, 1e-12);
  EXPECT_EQ(c.autopilot.kind, AutopilotKind::kLqTorqueAlloc);
  EXPECT_EQ(c.priority, Priority::kRoll);
  EXPECT_EQ(c.bottom_follower_design.slowdown, 8.0);
  EXPECT_EQ(c.bottom_follower.forward_mount_x_m, 0.0);  // the mounts: load_gnc_design
}

TEST(GncConfig, ScenarioOverridesMergeOverTheFile) {
  YAML::Node over = YAML::Load("{guidance: {integral: true}, autopilot: {type: lq_rudder}}");
  const GncConfig c = load_gnc_config(kConfig + "/gnc/gnc.yaml", over);
  EXPECT_TRUE(c.los.integral);
  EXPECT_EQ(c.los.lookahead_m, 15.0);  // untouched keys stay
  EXPECT_EQ(c.autopilot.kind, AutopilotKind::kLqRudder);
}

TEST(GncConfig, BadValuesNameTheKey) {
  auto expect_error = [](const std::string& text, const std::string& key) {
    const std::string p = write_tmp("gnc_bad.yaml", text);
    try {
      load_gnc_config(p);
      ADD_FAILURE() << "no error for " << key;
    } catch (const runtime::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  expect_error(with_replaced("lookahead_m: 15.0", "lookahed_m: 15.0"), "lookahed_m");
  expect_error(with_replaced("lookahead_m: 15.0", "lookahead_m: -3"), "lookahead_m");
  expect_error(with_replaced("type: lq_torque_alloc", "type: pid"), "type");
  expect_error(with_replaced("pitch_limit_deg: 60.0", "pitch_limit_deg: .nan"), "pitch_limit_deg");
  expect_error(with_replaced("torque_r_diag: [1.0, 1.0, 1.0]", "torque_r_diag: [1.0, 1.0]"),
               "torque_r_diag");
}

TEST(GncScenarios, AllLoad) {
  for (const char* name : {"autopilot_step", "lawnmower", "lawnmower_current",
                           "lawnmower_current_ilos", "lawnmower_gentle"}) {
    const config::Scenario s = config::load_scenario(kConfig + "/scenarios/" + name + ".yaml");
    EXPECT_TRUE(std::filesystem::exists(s.terrain.bottom_path)) << name;
    YAML::Node over;
    if (auto b = s.block("gnc")) over = b->yaml();
    const GncConfig c = load_gnc_config(kConfig + "/gnc/gnc.yaml", over);
    EXPECT_EQ(c.los.integral, std::string(name) == "lawnmower_current_ilos") << name;
  }
  const config::Scenario a = config::load_scenario(kConfig + "/scenarios/autopilot_step.yaml");
  ASSERT_EQ(a.reference_steps.size(), 1u);
  EXPECT_NEAR(a.reference_steps[0].yaw_rad, std::numbers::pi / 2, 1e-12);
  EXPECT_NEAR(a.reference_steps[0].pitch_rad, std::numbers::pi / 4, 1e-12);
  EXPECT_TRUE(a.waypoints.empty());
}

TEST(GncConfig, NavigationModeIdealByDefaultAinsFromTheScenarioOrGncYaml) {
  const GncConfig c = load_gnc_config(kConfig + "/gnc/gnc.yaml");
  EXPECT_EQ(c.navigation_mode, NavigationMode::kIdeal);  // the thesis's, the default
  EXPECT_EQ(c.ains.gate_chi2_per_dof, 25.0);
  EXPECT_EQ(c.ains.initial_position_sigma_m, 0.5);
  const auto ideal = config::load_scenario(kConfig + "/scenarios/lawnmower.yaml");
  EXPECT_EQ(navigation_mode_for(ideal, kConfig), NavigationMode::kIdeal);
  const auto ains = config::load_scenario(kConfig + "/scenarios/lawnmower_ains.yaml");
  EXPECT_EQ(navigation_mode_for(ains, kConfig), NavigationMode::kAins);
  // The scenario's gnc block can choose it too; the top-level key wins over it.
  const std::string base = kConfig + "/scenarios/lawnmower.yaml";
  std::ifstream f(base);
  std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const std::string dir = std::filesystem::path(base).parent_path().string();
  auto scenario = [&](const std::string& name, const std::string& extra) {
    std::string t = text;
    t.replace(t.find("terrain/"), 8, dir + "/terrain/");
    return config::load_scenario(write_tmp(name, t + extra));
  };
  EXPECT_EQ(
      navigation_mode_for(scenario("nav_gnc.yaml", "gnc: {navigation: {mode: ains}}\n"), kConfig),
      NavigationMode::kAins);
  EXPECT_EQ(navigation_mode_for(
                scenario("nav_both.yaml", "navigation: ideal\ngnc: {navigation: {mode: ains}}\n"),
                kConfig),
            NavigationMode::kIdeal);
  try {
    scenario("nav_bad.yaml", "navigation: kalman\n");
    ADD_FAILURE() << "accepted navigation: kalman";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("navigation"), std::string::npos) << e.what();
  }
  try {
    load_gnc_config(write_tmp("gnc_bad_gate.yaml",
                              with_replaced("gate_chi2_per_dof: 25.0", "gate_chi2_per_dof: 0.1")));
    ADD_FAILURE() << "accepted gate_chi2_per_dof 0.1";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("gate_chi2_per_dof"), std::string::npos) << e.what();
  }
}

TEST(GncDesign, TheDesignModelAndTheSonarMountsAreGncsOwnInputs) {
  const GncDesign d = load_gnc_design(kConfig);
  EXPECT_DOUBLE_EQ(d.cfg.u0_mps, 2.0474);  // the design point of config/gnc/design_model.yaml
  EXPECT_DOUBLE_EQ(d.model.params.N_ur, -1320.0);
  // The bottom follower's sonar geometry is the emulator's (config/sensors/sonar.yaml).
  const auto& b = d.cfg.bottom_follower;
  EXPECT_DOUBLE_EQ(b.vertical_mount_x_m, 0.5);
  EXPECT_DOUBLE_EQ(b.vertical_mount_z_m, 0.375);
  EXPECT_DOUBLE_EQ(b.forward_mount_x_m, 1.5);
  EXPECT_DOUBLE_EQ(b.fls_mount_x_m, 2.2);
  EXPECT_NEAR(b.forward_altimeter_depression_rad, 45.0 * std::numbers::pi / 180.0, 1e-12);
  // A scenario's design_model: block changes the design, its sonar: block the mounts.
  const GncDesign o = load_gnc_design(
      kConfig, YAML::Node(),
      YAML::Load("{design_point: {surge_speed_mps: 1.5}, damping: {N_ur: -900}}"),
      YAML::Load(
          "{fls: {position_body_m: [3.0, 0.0, 0.2]}, forward_altimeter: {depression_deg: 30}}"));
  EXPECT_DOUBLE_EQ(o.cfg.u0_mps, 1.5);
  EXPECT_DOUBLE_EQ(o.model.params.N_ur, -900.0);
  EXPECT_DOUBLE_EQ(o.cfg.bottom_follower.fls_mount_x_m, 3.0);
  EXPECT_DOUBLE_EQ(o.cfg.bottom_follower.fls_mount_z_m, 0.2);
  EXPECT_NEAR(o.cfg.bottom_follower.forward_altimeter_depression_rad, std::numbers::pi / 6, 1e-12);
  // The plant's own sections are no part of a design model; a design point is required.
  EXPECT_THROW(load_gnc_design(kConfig, YAML::Node(), YAML::Load("{node: {stale_command_s: 1}}")),
               config::ConfigError);
  EXPECT_THROW(
      load_gnc_design(kConfig, YAML::Node(), YAML::Load("{design_point: {surge_speed_mps: 9}}")),
      config::ConfigError);
  // gnc.yaml no longer holds the mounts (one home): the old keys are refused.
  EXPECT_THROW(load_gnc_config(kConfig + "/gnc/gnc.yaml",
                               YAML::Load("{bottom_follower: {fls_mount_m: [2.2, 0.1]}}")),
               config::ConfigError);
}
