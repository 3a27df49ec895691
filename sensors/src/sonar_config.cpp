// YAML -> sonar and image configuration (docs/design.md "Config").
#include "auvsil/sensors/sonar_config.hpp"

#include <cmath>
#include <numbers>

namespace auvsil::sensors {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;

void position(const config::Node& n, Eigen::Vector3d& p) {
  if (!n.has("position_body_m")) return;
  const auto v = n.numbers("position_body_m", 3, -10.0, 10.0);
  p = Eigen::Vector3d(v[0], v[1], v[2]);
}

void single(const config::Node& n, SingleBeamMount& m) {
  n.only_keys({"position_body_m", "depression_deg", "azimuth_deg"});
  position(n, m.position_body_m);
  m.depression_rad = kDeg * n.number_or("depression_deg", m.depression_rad / kDeg, -90.0, 90.0);
  m.azimuth_rad = kDeg * n.number_or("azimuth_deg", m.azimuth_rad / kDeg, -180.0, 180.0);
}
}  // namespace

void apply_sonar_yaml(const config::Node& n, SonarFileConfig& cfg) {
  n.only_keys({"max_range_m", "vertical_altimeter", "forward_altimeter", "side_scan", "fls",
               "noise", "image"});
  SonarConfig& s = cfg.sonar;
  s.max_range_m = n.number_or("max_range_m", s.max_range_m, 1.0, 1000.0);
  if (auto c = n.maybe_child("vertical_altimeter")) single(*c, s.vertical_altimeter);
  if (auto c = n.maybe_child("forward_altimeter")) single(*c, s.forward_altimeter);
  if (auto ss = n.maybe_child("side_scan")) {
    ss->only_keys({"min_from_nadir_deg", "max_from_nadir_deg", "lines", "port", "starboard"});
    for (SideScanMount* m : {&s.sss_port, &s.sss_starboard}) {
      m->min_from_nadir_rad =
          kDeg * ss->number_or("min_from_nadir_deg", m->min_from_nadir_rad / kDeg, 0.0, 180.0);
      m->max_from_nadir_rad =
          kDeg * ss->number_or("max_from_nadir_deg", m->max_from_nadir_rad / kDeg, 0.0, 180.0);
      m->lines = static_cast<int>(ss->integer_or("lines", m->lines, 10, 1000));
    }
    for (const auto& [key, m] : {std::pair{"port", &s.sss_port}, {"starboard", &s.sss_starboard}}) {
      if (auto side = ss->maybe_child(key)) {
        side->only_keys({"position_body_m"});
        position(*side, m->position_body_m);
      }
    }
  }
  if (auto f = n.maybe_child("fls")) {
    f->only_keys({"configuration", "position_body_m", "fov_deg", "beam_across_deg",
                  "lines_per_beam", "tilt_deg", "azimuth_deg"});
    FlsMount& m = s.fls;
    const std::string conf = f->choice_or(
        "configuration", m.configuration == FlsConfiguration::kVertical ? "vertical" : "horizontal",
        {"vertical", "horizontal"});
    m.configuration =
        conf == "vertical" ? FlsConfiguration::kVertical : FlsConfiguration::kHorizontal;
    position(*f, m.position_body_m);
    m.fov_rad = kDeg * f->number_or("fov_deg", m.fov_rad / kDeg, 1.0, 180.0);
    m.beam_across_rad =
        kDeg * f->number_or("beam_across_deg", m.beam_across_rad / kDeg, 0.0, 180.0);
    m.lines_per_beam = static_cast<int>(f->integer_or("lines_per_beam", m.lines_per_beam, 3, 1000));
    m.tilt_rad = kDeg * f->number_or("tilt_deg", m.tilt_rad / kDeg, -90.0, 90.0);
    m.azimuth_rad = kDeg * f->number_or("azimuth_deg", m.azimuth_rad / kDeg, -180.0, 180.0);
  }
  if (auto z = n.maybe_child("noise")) {
    z->only_keys({"enabled", "range_sigma_m", "range_sigma_fraction", "dropout_probability",
                  "grazing_dropout_deg", "spurious_probability", "spurious_min_range_m", "seed"});
    NoiseConfig& c = s.noise;
    c.enabled = z->boolean_or("enabled", c.enabled);
    c.range_sigma_m = z->number_or("range_sigma_m", c.range_sigma_m, 0.0, 100.0);
    c.range_sigma_fraction = z->number_or("range_sigma_fraction", c.range_sigma_fraction, 0.0, 1.0);
    c.dropout_probability = z->number_or("dropout_probability", c.dropout_probability, 0.0, 1.0);
    c.grazing_dropout_rad =
        kDeg * z->number_or("grazing_dropout_deg", c.grazing_dropout_rad / kDeg, 0.0, 90.0);
    c.spurious_probability = z->number_or("spurious_probability", c.spurious_probability, 0.0, 1.0);
    c.spurious_min_range_m =
        z->number_or("spurious_min_range_m", c.spurious_min_range_m, 0.0, 1000.0);
    c.seed =
        static_cast<uint64_t>(z->integer_or("seed", static_cast<int64_t>(c.seed), 0, INT64_MAX));
  }
  if (auto im = n.maybe_child("image")) {
    im->only_keys({"enabled",
                   "range_bins",
                   "lines_per_beam",
                   "min_range_m",
                   "width_px",
                   "height_px",
                   "backscatter_db",
                   "spreading_db_per_decade",
                   "tvg_db_per_decade",
                   "absorption_db_per_m",
                   "pattern_sigma_fraction",
                   "pulse_length_m",
                   "noise_floor_db",
                   "display_min_db",
                   "display_max_db",
                   "speckle",
                   "colormap",
                   "png_compression",
                   "seed",
                   "message"});
    FlsImageConfig& c = cfg.image;
    cfg.image_enabled = im->boolean_or("enabled", cfg.image_enabled);
    c.range_bins = static_cast<int>(im->integer_or("range_bins", c.range_bins, 16, 4096));
    c.lines_per_beam = static_cast<int>(im->integer_or("lines_per_beam", c.lines_per_beam, 1, 200));
    c.min_range_m = im->number_or("min_range_m", c.min_range_m, 0.0, 100.0);
    c.width_px = static_cast<int>(im->integer_or("width_px", c.width_px, 64, 4096));
    c.height_px = static_cast<int>(im->integer_or("height_px", c.height_px, 64, 4096));
    c.backscatter_db = im->number_or("backscatter_db", c.backscatter_db, -100.0, 0.0);
    c.spreading_db_per_decade =
        im->number_or("spreading_db_per_decade", c.spreading_db_per_decade, 0.0, 60.0);
    c.tvg_db_per_decade = im->number_or("tvg_db_per_decade", c.tvg_db_per_decade, 0.0, 60.0);
    c.absorption_db_per_m = im->number_or("absorption_db_per_m", c.absorption_db_per_m, 0.0, 10.0);
    c.pattern_sigma_fraction =
        im->number_or("pattern_sigma_fraction", c.pattern_sigma_fraction, 0.05, 10.0);
    c.pulse_length_m = im->number_or("pulse_length_m", c.pulse_length_m, 0.01, 10.0);
    c.noise_floor_db = im->number_or("noise_floor_db", c.noise_floor_db, -200.0, 0.0);
    c.display_min_db = im->number_or("display_min_db", c.display_min_db, -200.0, 0.0);
    c.display_max_db = im->number_or("display_max_db", c.display_max_db, -200.0, 50.0);
    c.speckle = im->boolean_or("speckle", c.speckle);
    c.colormap =
        im->choice_or("colormap", c.colormap, {"copper", "bone", "hot", "jet", "viridis", "gray"});
    c.png_compression =
        static_cast<int>(im->integer_or("png_compression", c.png_compression, 0, 3));
    c.message = im->choice_or("message", c.message, {"polar", "picture"});
    c.seed =
        static_cast<uint64_t>(im->integer_or("seed", static_cast<int64_t>(c.seed), 0, INT64_MAX));
    if (c.display_max_db <= c.display_min_db)
      throw runtime::ConfigError(im->where("display_max_db") + ": must exceed display_min_db");
  }
  for (const SideScanMount* m : {&s.sss_port, &s.sss_starboard})
    if (m->min_from_nadir_rad >= m->max_from_nadir_rad)
      throw runtime::ConfigError(
          n.file() + ": side_scan: min_from_nadir_deg must be below max_from_nadir_deg");
  s.validate();
}

SonarFileConfig load_sonar_config(const std::string& path) {
  SonarFileConfig cfg;
  apply_sonar_yaml(config::Node::load_file(path), cfg);
  return cfg;
}

void apply_sensor_profile(const std::string& profile, NoiseConfig& n) {
  // Every preset sets the whole error model (seed kept), whatever the file holds.
  auto set = [&n](double sigma_m, double fraction, double dropout) {
    n.enabled = true;
    n.range_sigma_m = sigma_m;
    n.range_sigma_fraction = fraction;
    n.dropout_probability = dropout;
    n.grazing_dropout_rad = 0.0;
    n.spurious_probability = 0.0;
  };
  if (profile == "config") return;
  if (profile == "ideal") {
    n.enabled = false;
  } else if (profile == "mild") {
    set(0.05, 0.002, 0.01);
  } else if (profile == "fls") {
    set(0.1, 0.005, 0.05);
  } else if (profile == "realistic") {
    set(0.05, 0.002, 0.01);
    n.grazing_dropout_rad = 80.0 * kDeg;
    n.spurious_probability = 0.002;
  } else {
    throw runtime::ConfigError("sensor_profile '" + profile +
                               "' is unknown: config, ideal, mild, fls or realistic");
  }
}

}  // namespace auvsil::sensors
