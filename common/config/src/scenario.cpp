#include "auvsil/config/scenario.hpp"

#include <cstdlib>
#include <filesystem>
#include <numbers>

#include <unistd.h>

namespace auvsil::config {

namespace fs = std::filesystem;

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

std::string resolve(const Node& node, const std::string& key, const std::string& dir) {
  fs::path p(node.text(key));
  if (p.is_relative()) p = fs::path(dir) / p;
  p = p.lexically_normal();
  if (!fs::exists(p))
    throw ConfigError(node.where(key) + ": file " + p.string() + " does not exist");
  return p.string();
}

// Latitude/longitude positions are resolved to north_m/east_m by the Python launcher
// (python -m auvsil.scenario resolve, as tools/sil.sh does) with pyproj, like the chart
// importer: the nodes read metres only.
void refuse_geographic(const Node& node) {
  for (const char* key : {"lat_deg", "lon_deg"}) {
    if (node.has(key))
      throw ConfigError(node.where(key) +
                        ": a geographic position; resolve the scenario to metres first "
                        "(python -m auvsil.scenario resolve SCENARIO --out FILE; tools/sil.sh "
                        "does it)");
  }
}
}  // namespace

std::optional<Node> Scenario::block(const std::string& process) const {
  if (!raw.IsMap() || !raw[process].IsDefined() || raw[process].IsNull()) return std::nullopt;
  Node top(raw, file);
  return top.child(process);
}

Scenario load_scenario(const std::string& path) {
  runtime::require_readable_file(path, "scenario file");
  Node top = Node::load_file(path);
  if (!top.is_map()) throw ConfigError(path + ": a scenario must be a YAML map");
  top.only_keys({"name",
                 "description",
                 "terrain",
                 "start",
                 "waypoints",
                 "cas",
                 "current",
                 "max_time_s",
                 "seed",
                 "autopilot",
                 "autopilot_priority",
                 "reference_steps",
                 "sensor_profile",
                 "navigation",
                 "plant",
                 "design_model",
                 "sonar",
                 "gnc",
                 "nav",
                 "nav_sensors",
                 "faults",
                 "origin"});
  Scenario s;
  s.file = fs::absolute(path).lexically_normal().string();
  s.dir = fs::path(s.file).parent_path().string();
  s.raw = top.yaml();
  s.name = top.text_or("name", fs::path(path).stem().string());

  Node terrain = top.child("terrain");
  terrain.only_keys({"bottom", "ice", "generator", "interpolation", "outside"});
  if (terrain.has("generator")) {
    s.terrain.generator = terrain.yaml()["generator"];
    if (terrain.has("bottom")) s.terrain.bottom_path = resolve(terrain, "bottom", s.dir);
  } else {
    s.terrain.bottom_path = resolve(terrain, "bottom", s.dir);
  }
  if (terrain.has("ice")) s.terrain.ice_path = resolve(terrain, "ice", s.dir);

  Node start = top.child("start");
  refuse_geographic(start);
  start.only_keys({"north_m", "east_m", "depth_m", "heading_deg", "speed_mps"});
  s.start.north_m = start.number("north_m", -1e6, 1e6);
  s.start.east_m = start.number("east_m", -1e6, 1e6);
  s.start.depth_m = start.number("depth_m", 0.0, 1000.0);
  s.start.heading_rad = start.number_or("heading_deg", 0.0, -360.0, 360.0) * kDeg;
  s.start.speed_mps = start.number_or("speed_mps", 0.0, 0.0, 3.0);

  for (const Node& wp : top.sequence("waypoints")) {
    refuse_geographic(wp);
    wp.only_keys({"north_m", "east_m", "altitude_m"});
    s.waypoints.push_back({wp.number("north_m", -1e6, 1e6), wp.number("east_m", -1e6, 1e6),
                           wp.number("altitude_m", 1.0, 200.0)});
  }
  if (s.waypoints.empty() && !top.has("reference_steps")) {
    throw ConfigError(top.where("waypoints") + ": a mission needs at least one waypoint");
  }

  if (auto cas = top.maybe_child("cas")) {
    cas->only_keys({"enabled", "critical_distance_m", "min_surface_distance_m",
                    "reflexive_backtrack_m", "reflexive_climb_m", "edge_distance_m"});
    s.cas.enabled = cas->boolean_or("enabled", true);
    s.cas.critical_distance_m = cas->number_or("critical_distance_m", 10.0, 0.0, 50.0);
    s.cas.min_surface_distance_m = cas->number_or("min_surface_distance_m", 15.0, 0.0, 200.0);
    s.cas.reflexive_backtrack_m = cas->number_or("reflexive_backtrack_m", 30.0, 0.0, 500.0);
    s.cas.reflexive_climb_m = cas->number_or("reflexive_climb_m", 30.0, 0.0, 500.0);
    s.cas.edge_distance_m = cas->number_or("edge_distance_m", 20.0, 1.0, 50.0);
  }
  if (auto cur = top.maybe_child("current")) {
    cur->only_keys({"north_mps", "east_mps", "model", "time_constant_s", "sigma_mps"});
    s.current.north_mps = cur->number_or("north_mps", 0.0, -3.0, 3.0);
    s.current.east_mps = cur->number_or("east_mps", 0.0, -3.0, 3.0);
  }
  s.max_time_s = top.number_or("max_time_s", 600.0, 1.0, 1e6);
  s.seed = static_cast<uint64_t>(top.integer_or("seed", 1, 0, (int64_t{1} << 53)));
  s.autopilot =
      top.choice_or("autopilot", "lq_torque_alloc",
                    {"lq_rudder", "lq_torque_alloc", "lq_integral_roll", "feedback_linearization"});
  s.autopilot_priority = top.choice_or("autopilot_priority", "roll", {"roll", "pitch_yaw"});
  s.sensor_profile =
      top.choice_or("sensor_profile", "config", {"config", "ideal", "mild", "fls", "realistic"});
  if (top.has("navigation")) s.navigation = top.choice("navigation", {"ideal", "ains"});
  if (top.has("nav_sensors") && !top.child("nav_sensors").is_map())
    throw ConfigError(top.where("nav_sensors") +
                      ": must be a map (keys of sensors/navigation.yaml)");
  if (top.has("reference_steps")) {
    for (const Node& st : top.sequence("reference_steps")) {
      st.only_keys({"t_s", "yaw_deg", "pitch_deg", "roll_deg"});
      s.reference_steps.push_back({st.number("t_s", 0.0, 1e6),
                                   st.number_or("yaw_deg", 0.0, -720.0, 720.0) * kDeg,
                                   st.number_or("pitch_deg", 0.0, -60.0, 60.0) * kDeg,
                                   st.number_or("roll_deg", 0.0, -90.0, 90.0) * kDeg});
    }
  }
  return s;
}

std::string default_config_dir() {
  if (const char* env = std::getenv("AUVSIL_CONFIG_DIR")) return env;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    // <repo>/build/<preset>/bin/<exe>  ->  <repo>/config
    for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path()) {
      if (fs::exists(p / "config" / "vehicle") || fs::exists(p / "config" / "scenarios")) {
        return (p / "config").string();
      }
    }
  }
  return "config";
}

}  // namespace auvsil::config
