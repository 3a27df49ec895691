#include "auvsil/world/scenario_world.hpp"

#include <cmath>

#include "auvsil/runtime/errors.hpp"

namespace auvsil::world {

WorldOptions scenario_world_options(const config::Scenario& s, WorldOptions o) {
  const YAML::Node t = s.raw["terrain"];
  if (!t || !t.IsMap()) return o;
  const config::Node terrain(t, s.file, "terrain");
  if (terrain.has("interpolation")) {
    const std::string i = terrain.choice("interpolation", {"bilinear", "nearest"});
    o.interpolation = i == "nearest" ? Interpolation::kNearest : Interpolation::kBilinear;
  }
  if (terrain.has("outside")) {
    const YAML::Node v = t["outside"];
    if (v.IsScalar() && v.as<std::string>() == "extend") {
      o.bottom_outside = {Outside::Mode::kExtendEdge};
    } else {
      o.bottom_outside = {Outside::Mode::kConstant, terrain.number("outside", -12000.0, 12000.0)};
    }
  }
  return o;
}

World load_scenario_world(const config::Scenario& s, const WorldOptions& base) {
  if (s.terrain.bottom_path.empty())
    throw runtime::ConfigError(s.file +
                               ": terrain: a generator block must be expanded to .asc files first "
                               "(auvsil.scenario.expand_generator / python -m auvsil.terrain)");
  return World::load(s.terrain.bottom_path, s.terrain.ice_path, scenario_world_options(s, base));
}

}  // namespace auvsil::world
