#include "auvsil/config/scenario.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "auvsil/config/cas_limits.hpp"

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
                 "model_error",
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
  start.only_keys(
      {"north_m", "east_m", "depth_m", "heading_deg", "speed_mps", "launch_error_sigma_m"});
  s.start.north_m = start.number("north_m", -1e6, 1e6);
  s.start.east_m = start.number("east_m", -1e6, 1e6);
  s.start.depth_m = start.number("depth_m", 0.0, 1000.0);
  s.start.heading_rad = start.number_or("heading_deg", 0.0, -360.0, 360.0) * kDeg;
  s.start.speed_mps = start.number_or("speed_mps", 0.0, 0.0, 3.0);
  s.start.launch_error_sigma_m = start.number_or("launch_error_sigma_m", 0.0, 0.0, 50.0);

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
    std::vector<std::string> keys{"enabled"};
    for (const CasKeyRange& k : kScenarioCasKeys) keys.emplace_back(k.name);
    cas->only_keys(keys);
    s.cas.enabled = cas->boolean_or("enabled", true);
    for (const CasKeyRange& k : kScenarioCasKeys) {
      const std::string key(k.name);
      if (cas->has(key)) cas->number(key, k.lo, k.hi);  // applied by the CAS over cas.yaml
    }
  }
  if (auto cur = top.maybe_child("current")) {
    for (const char* key : {"model", "time_constant_s", "sigma_mps"}) {
      if (cur->has(key))
        throw ConfigError(cur->where(key) +
                          ": the scenario's current is constant (north_mps, east_mps); a "
                          "Gauss-Markov current is set by the vehicle's current block, in a "
                          "scenario as plant: {current: {time_constant_s: .., sigma_mps: ..}}");
    }
    cur->only_keys({"north_mps", "east_mps"});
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
  if (top.has("model_error")) {
    const Node me = top.child("model_error");
    me.only_keys({"fraction", "seed"});
    s.model_error =
        Scenario::ModelError{me.number("fraction", 0.0, 0.5),
                             static_cast<uint64_t>(me.integer_or(
                                 "seed", static_cast<int64_t>(s.seed), 0, (int64_t{1} << 53)))};
  }
  if (top.has("origin")) {
    // The same ranges as auvsil.scenario (and auvsil.charts.LocalFrame).
    const Node o = top.child("origin");
    o.only_keys({"lat_deg", "lon_deg"});
    s.origin = GeoOrigin{o.number("lat_deg", -85.0, 85.0), o.number("lon_deg", -180.0, 360.0)};
  }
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

namespace {
std::string json_string(const std::string& v) {
  std::string out = "\"";
  for (const unsigned char c : v) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out + "\"";
}

std::string json_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

std::string scenario_json(const Scenario& s) {
  std::ostringstream o;
  const auto opt = [](const std::optional<std::string>& v) {
    return v ? json_string(*v) : std::string("null");
  };
  o << "{\"file\": " << json_string(s.file) << ", \"name\": " << json_string(s.name)
    << ",\n \"terrain\": {\"bottom\": "
    << (s.terrain.bottom_path.empty() ? "null" : json_string(s.terrain.bottom_path))
    << ", \"ice\": " << opt(s.terrain.ice_path)
    << ", \"generator\": " << (s.terrain.generator ? "true" : "false") << "},\n \"start\": {"
    << "\"north_m\": " << json_number(s.start.north_m)
    << ", \"east_m\": " << json_number(s.start.east_m)
    << ", \"depth_m\": " << json_number(s.start.depth_m)
    << ", \"heading_rad\": " << json_number(s.start.heading_rad)
    << ", \"speed_mps\": " << json_number(s.start.speed_mps)
    << ", \"launch_error_sigma_m\": " << json_number(s.start.launch_error_sigma_m)
    << "},\n \"waypoints\": [";
  for (size_t i = 0; i < s.waypoints.size(); ++i) {
    const Waypoint& w = s.waypoints[i];
    o << (i ? ", " : "") << "[" << json_number(w.north_m) << ", " << json_number(w.east_m) << ", "
      << json_number(w.altitude_m) << "]";
  }
  o << "],\n \"cas_enabled\": " << (s.cas.enabled ? "true" : "false") << ", \"current\": ["
    << json_number(s.current.north_mps) << ", " << json_number(s.current.east_mps)
    << "], \"max_time_s\": " << json_number(s.max_time_s) << ", \"seed\": " << s.seed
    << ",\n \"autopilot\": " << json_string(s.autopilot)
    << ", \"autopilot_priority\": " << json_string(s.autopilot_priority)
    << ", \"sensor_profile\": " << json_string(s.sensor_profile)
    << ", \"navigation\": " << opt(s.navigation) << ", \"model_error\": ";
  if (s.model_error)
    o << "[" << json_number(s.model_error->fraction) << ", " << s.model_error->seed << "]";
  else
    o << "null";
  o << ", \"origin\": ";
  if (s.origin)
    o << "[" << json_number(s.origin->lat_deg) << ", " << json_number(s.origin->lon_deg) << "]";
  else
    o << "null";
  o << ",\n \"reference_steps\": [";
  for (size_t i = 0; i < s.reference_steps.size(); ++i) {
    const ReferenceStep& r = s.reference_steps[i];
    o << (i ? ", " : "") << "[" << json_number(r.t_s) << ", " << json_number(r.yaw_rad) << ", "
      << json_number(r.pitch_rad) << ", " << json_number(r.roll_rad) << "]";
  }
  o << "],\n \"blocks\": [";
  bool first = true;
  for (const char* b : {"plant", "design_model", "sonar", "gnc", "nav", "nav_sensors", "faults"}) {
    if (!s.raw[b].IsDefined() || s.raw[b].IsNull()) continue;  // the blocks given, unread here
    o << (first ? "" : ", ") << json_string(b);
    first = false;
  }
  o << "]}\n";
  return o.str();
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
