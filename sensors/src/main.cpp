// auvsil_sonar: the sonar node, or the one-shot mode (no bus):
//   auvsil_sonar --scenario FILE --pose n,e,d,roll_deg,pitch_deg,yaw_deg --json [--image out.png]
//   auvsil_sonar --bottom B.asc [--ice I.asc] --pose ... --json
// or prints what the readers make of a file (the C++/Python parity tests compare it):
//   auvsil_sonar --print-grid FILE.asc | --print-scenario FILE.yaml
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "auvsil/config/scenario.hpp"
#include "auvsil/runtime/node.hpp"
#include "auvsil/sensors/fls_image.hpp"
#include "auvsil/sensors/sonar_config.hpp"
#include "auvsil/sensors/sonar_node.hpp"
#include "auvsil/world/scenario_world.hpp"

namespace {

using auvsil::runtime::ConfigError;
using namespace auvsil::sensors;

bool one_shot_requested(int argc, char** argv) {
  for (int i = 1; i < argc; ++i)
    if (!std::strcmp(argv[i], "--pose") || !std::strcmp(argv[i], "--json") ||
        !std::strcmp(argv[i], "--image"))
      return true;
  return false;
}

std::string number(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string range_json(const Return& r) {
  return (r.kind == ReturnKind::kBottom || r.kind == ReturnKind::kIce) ? number(r.range_m) : "null";
}

const char* kind_name(ReturnKind k) {
  switch (k) {
    case ReturnKind::kBottom:
      return "bottom";
    case ReturnKind::kIce:
      return "ice";
    case ReturnKind::kInvalid:
      return "invalid";
    default:
      return "none";
  }
}

// --print-grid FILE / --print-scenario FILE: the file as the C++ reader takes it, as JSON.
int print_main(int argc, char** argv) {
  if (argc != 3) throw ConfigError(std::string(argv[1]) + " takes one file and no other option");
  const std::string what = argv[1], path = argv[2];
  if (what == "--print-scenario") {
    std::cout << auvsil::config::scenario_json(auvsil::config::load_scenario(path));
    return 0;
  }
  const auvsil::world::AscGrid g = auvsil::world::load_asc(path);
  const auto num = [](double v) {
    if (std::isnan(v)) return std::string("null");
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return std::string(buf);
  };
  std::ostringstream o;
  o << "{\"ncols\": " << g.ncols << ", \"nrows\": " << g.nrows << ", \"cell_m\": " << num(g.cell_m)
    << ", \"south_m\": " << num(g.south_center_north_m())
    << ", \"west_m\": " << num(g.west_center_east_m())
    << ", \"nodata\": " << (g.nodata ? num(*g.nodata) : "null") << ",\n \"z\": [";
  for (int r = 0; r < g.nrows; ++r) {
    o << (r ? ",\n  [" : "[");
    for (int c = 0; c < g.ncols; ++c) o << (c ? ", " : "") << num(g.value(r, c));
    o << "]";
  }
  o << "]}\n";
  std::cout << o.str();
  return 0;
}

int one_shot(int argc, char** argv) {
  std::map<std::string, std::string> a;
  for (int i = 1; i < argc; ++i) {
    std::string k = argv[i];
    if (k.rfind("--", 0) != 0) throw ConfigError("unexpected argument '" + k + "'");
    k = k.substr(2);
    if (k == "json") {
      a[k] = "true";
      continue;
    }
    if (k != "scenario" && k != "pose" && k != "image" && k != "config-dir" && k != "bottom" &&
        k != "ice" && k != "sensor-profile")
      throw ConfigError(
          "--" + k +
          " is not an option of the one-shot mode (--scenario, --bottom, --ice, --pose, "
          "--json, --image, --config-dir, --sensor-profile)");
    if (i + 1 >= argc) throw ConfigError("--" + k + " needs a value");
    a[k] = argv[++i];
  }
  if (!a.count("pose"))
    throw ConfigError("one-shot mode needs --pose north,east,depth,roll_deg,pitch_deg,yaw_deg");
  std::vector<double> v;
  {
    std::stringstream ss(a["pose"]);
    std::string item;
    while (std::getline(ss, item, ',')) {
      size_t used = 0;
      double x = 0.0;
      try {
        x = std::stod(item, &used);
      } catch (...) {
        used = 0;
      }
      if (used != item.size() || item.empty() || !std::isfinite(x))
        throw ConfigError("--pose: '" + item + "' is not a finite number");
      v.push_back(x);
    }
  }
  if (v.size() != 6)
    throw ConfigError("--pose needs 6 numbers: north,east,depth,roll_deg,pitch_deg,yaw_deg");
  const double deg = std::numbers::pi / 180.0;
  const Pose pose{v[0], v[1], v[2], v[3] * deg, v[4] * deg, v[5] * deg};
  const std::string config_dir =
      a.count("config-dir") ? a["config-dir"] : auvsil::config::default_config_dir();
  SonarFileConfig cfg;
  std::optional<auvsil::world::World> world;
  if (a.count("scenario")) {
    const auvsil::config::Scenario sc = auvsil::config::load_scenario(a["scenario"]);
    cfg = load_for_scenario(config_dir, sc);
    world.emplace(auvsil::world::load_scenario_world(sc));
  } else if (a.count("bottom")) {
    cfg = load_sonar_config(config_dir + "/sensors/sonar.yaml");
    world.emplace(auvsil::world::World::load(
        a["bottom"], a.count("ice") ? std::optional(a["ice"]) : std::nullopt,
        auvsil::world::WorldOptions{}));
  } else {
    throw ConfigError("one-shot mode needs --scenario FILE (or --bottom FILE [--ice FILE])");
  }
  // The scenario's (or sonar.yaml's) noise model, or a preset: `ideal` gives the exact
  // geometry.
  if (a.count("sensor-profile")) apply_sensor_profile(a["sensor-profile"], cfg.sonar.noise);
  const SonarModel model(cfg.sonar);
  const SonarReadings s = model.measure(*world, pose, 0);
  std::ostringstream o;
  o << "{\n  \"vertical_altimeter_m\": " << range_json(s.vertical_altimeter)
    << ",\n  \"forward_altimeter_m\": " << range_json(s.forward_altimeter)
    << ",\n  \"sss_port_m\": " << range_json(s.sss_port)
    << ",\n  \"sss_starboard_m\": " << range_json(s.sss_starboard) << ",\n  \"fls_m\": [";
  for (int b = 0; b < kFlsBeams; ++b) o << (b ? ", " : "") << range_json(s.fls[b]);
  o << "],\n  \"hits\": {\"vertical_altimeter\": \"" << kind_name(s.vertical_altimeter.kind)
    << "\", \"forward_altimeter\": \"" << kind_name(s.forward_altimeter.kind)
    << "\", \"sss_port\": \"" << kind_name(s.sss_port.kind) << "\", \"sss_starboard\": \""
    << kind_name(s.sss_starboard.kind) << "\", \"fls\": [";
  for (int b = 0; b < kFlsBeams; ++b)
    o << (b ? ", " : "") << '"' << kind_name(s.fls[b].kind) << '"';
  o << "]},\n  \"fls_configuration\": \""
    << (s.fls_configuration == FlsConfiguration::kVertical ? "vertical" : "horizontal")
    << "\",\n  \"fls_beam_angle_deg\": [";
  for (int b = 0; b < kFlsBeams; ++b) o << (b ? ", " : "") << number(s.fls_beam_angle_rad[b] / deg);
  o << "],\n  \"max_range_m\": " << number(s.max_range_m)
    << ",\n  \"bottom_depth_m\": " << number(world->bottom_depth_m(pose.north_m, pose.east_m))
    << ",\n  \"ice_depth_m\": ";
  const auto ice = world->ice_depth_m(pose.north_m, pose.east_m);
  o << (ice ? number(*ice) : "null");
  if (a.count("image")) {
    const FlsImager imager(cfg.sonar, cfg.image);
    FlsImage img;
    imager.render(*world, pose, 0, img);
    std::ofstream f(a["image"], std::ios::binary);
    f.write(reinterpret_cast<const char*>(img.png.data()),
            static_cast<std::streamsize>(img.png.size()));
    if (!f) throw ConfigError("--image " + a["image"] + ": cannot write the file");
    o << ",\n  \"image\": \"" << a["image"] << "\"";
  }
  o << "\n}\n";
  std::cout << o.str();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 &&
      (!std::strcmp(argv[1], "--print-grid") || !std::strcmp(argv[1], "--print-scenario"))) {
    try {
      return print_main(argc, argv);
    } catch (const std::exception& e) {
      std::cerr << "auvsil_sonar: " << e.what() << "\n";
      return 2;
    }
  }
  if (one_shot_requested(argc, argv)) {
    try {
      return one_shot(argc, argv);
    } catch (const std::exception& e) {
      std::cerr << "auvsil_sonar: " << e.what() << "\n";
      return 2;
    }
  }
  return auvsil::runtime::run_node_main(argc, argv,
                                        [] { return auvsil::sensors::make_sonar_node(); });
}
