// Vehicle file and open-loop inputs: validation messages name file, key and range.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <utility>

#include <Eigen/Eigenvalues>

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

TEST(ModelError, SeededBoundedFactorsThatKeepTheTrimAndAValidMassMatrix) {
  const VehicleParams p = load_vehicle(kVehicle);
  const VehicleParams same = with_model_error(p, 0.0, 7);
  EXPECT_EQ(same.N_ur, p.N_ur);
  EXPECT_EQ(same.mass_kg, p.mass_kg);
  const VehicleParams a = with_model_error(p, 0.2, 7), b = with_model_error(p, 0.2, 7);
  const VehicleParams c = with_model_error(p, 0.2, 8);
  EXPECT_EQ(a.N_ur, b.N_ur);  // the same seed, the same vehicle
  EXPECT_NE(a.N_ur, c.N_ur);
  int changed = 0;
  for (const auto& [x, x0] : {std::pair{a.mass_kg, p.mass_kg},
                              {a.X_udot, p.X_udot},
                              {a.N_rdot, p.N_rdot},
                              {a.Y_uv, p.Y_uv},
                              {a.N_ur, p.N_ur},
                              {a.M_uq, p.M_uq},
                              {a.K_up, p.K_up},
                              {a.N_rabsr, p.N_rabsr},
                              {a.Y_du2, p.Y_du2},
                              {a.Z_du2, p.Z_du2}}) {
    EXPECT_GE(x / x0, 0.8 - 1e-12);
    EXPECT_LE(x / x0, 1.2 + 1e-12);
    changed += x != x0;
  }
  EXPECT_EQ(changed, 10);
  // Weight and buoyancy scale together (the vehicle is trimmed as before) and the inertia
  // with the mass; the geometry and the propeller are untouched.
  EXPECT_NEAR(a.buoyancy_n / a.weight_n, p.buoyancy_n / p.weight_n, 1e-12);
  EXPECT_NEAR(a.inertia_kgm2(2, 2) / p.inertia_kgm2(2, 2), a.mass_kg / p.mass_kg, 1e-12);
  EXPECT_EQ(a.T_nn, p.T_nn);
  EXPECT_EQ(a.r_g_m, p.r_g_m);
  // Over many seeds the mass matrix stays symmetric positive definite.
  for (uint64_t s = 0; s < 200; ++s) {
    const Matrix6d M = with_model_error(p, 0.2, s).mass_matrix();
    EXPECT_LT((M - M.transpose()).norm(), 1e-9);
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Matrix6d>(M).eigenvalues().minCoeff(), 0.0) << s;
  }
}
