// Open-loop runs without the bus (`auvsil_plant --open-loop INPUTS.yaml`): an initial
// state and piecewise-constant fin angles and propeller rate against time.
//
//   initial: {u_mps: 2.05, depth_m: 100}          # any vehicle_state_t field, the rest 0
//   steps:
//     - {t_s: 0,  fins_deg: [0, 0, 0, 0], propeller_rps: 2.65}   # top, bottom, port, starboard
//     - {t_s: 10, fins_deg: [12.5, 12.5, 0, 0], propeller_rps: 2.65}
//
// `initial` may hold fin_rad (4 values), propeller_rps and current_north_mps /
// current_east_mps (a constant current). An optional `vehicle:` block overrides keys of
// the vehicle file (same layout).
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "auvsil/plant/plant.hpp"

namespace auvsil::plant {

struct InputStep {
  double t_s = 0.0;
  ActuatorCommand cmd;
};

struct OpenLoopInputs {
  PlantState initial;
  std::vector<InputStep> steps;  // sorted by t_s, first at t_s = 0
  YAML::Node vehicle_overrides;
};

// Parses and validates an inputs document (`file` names it in messages); throws
// runtime::ConfigError naming file and key. Reading the file is the program's
// (open_loop_file.hpp, library auvsil_plant_files).
OpenLoopInputs parse_open_loop_inputs(const YAML::Node& doc, const std::string& file);

struct Sample {
  double t_s = 0.0;
  PlantState state;
};

// Integrates for duration_s and samples the state every sample_period_s (from t = 0).
std::vector<Sample> run_open_loop(const VehicleParams& p, const OpenLoopInputs& in,
                                  double duration_s, double sample_period_s = 0.1);

// CSV with a header naming columns and units.
void write_csv(std::ostream& os, const std::vector<Sample>& samples);
std::string csv_header();

}  // namespace auvsil::plant
