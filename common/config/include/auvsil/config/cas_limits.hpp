// The CAS parameters a scenario's `cas` block may set (thesis table 11.1) and their ranges,
// in one place: the scenario loader (config::load_scenario) refuses a value outside them
// before any process starts, and the CAS (cas::CasParams::validate) holds cas.yaml and the
// scenario's block to the same ranges. The values the CAS uses when a scenario says nothing
// are those of config/cas/cas.yaml.
#pragma once

#include <array>
#include <stdexcept>
#include <string_view>

namespace auvsil::config {

struct CasKeyRange {
  std::string_view name;
  double lo;
  double hi;
};

inline constexpr std::array<CasKeyRange, 5> kScenarioCasKeys{{
    {"critical_distance_m", 0.0, 50.0},      // least distance to any object (table 10.1 goal 1)
    {"min_surface_distance_m", 0.0, 200.0},  // depth limit below detected ice or surface (10.3)
    {"reflexive_backtrack_m", 0.0, 500.0},   // go back x m (table 10.4)
    {"reflexive_climb_m", 0.0, 500.0},       // while climbing y m (table 10.4)
    {"edge_distance_m", 1.0, 50.0},          // d_ref of law 10.3.1
}};

// The range of a key of kScenarioCasKeys; used in a constant expression, a name that is not
// in the table does not compile.
constexpr const CasKeyRange& cas_key_range(std::string_view name) {
  for (const CasKeyRange& k : kScenarioCasKeys)
    if (k.name == name) return k;
  throw std::out_of_range("not a scenario cas key");
}

}  // namespace auvsil::config
