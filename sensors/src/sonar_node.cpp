#include "auvsil/sensors/sonar_node.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>

#include "auvsil/config/scenario.hpp"
#include "auvsil/sensors/fls_image.hpp"
#include "auvsil/sensors/sonar.hpp"
#include "auvsil/sensors/sonar_wire.hpp"
#include "auvsil/sonar_image_t.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/sonar_truth_t.hpp"
#include "auvsil/vehicle_state_t.hpp"
#include "auvsil/world/scenario_world.hpp"

namespace auvsil::sensors {

SonarFileConfig load_for_scenario(const std::string& config_dir, const config::Scenario& scenario) {
  SonarFileConfig cfg = load_sonar_config(config_dir + "/sensors/sonar.yaml");
  // The run's seed varies the noise and speckle draws unless the scenario pins them.
  cfg.sonar.noise.seed = cfg.sonar.noise.seed * 1000003ULL + scenario.seed;
  cfg.image.seed = cfg.image.seed * 1000003ULL + scenario.seed;
  apply_sensor_profile(scenario.sensor_profile, cfg.sonar.noise);
  if (auto block = scenario.block("sonar")) apply_sonar_yaml(*block, cfg);
  return cfg;
}

namespace {

class SonarNode : public runtime::NodeBase {
 public:
  SonarNode()
      : NodeBase(
            "sonar", 10.0,
            "Sonar emulator (thesis ch. 4): vertical and forward altimeters, port and starboard "
            "side-scan, 45-beam FLS, cast exactly against the scenario's bottom and ice; FLS fan "
            "images. One-shot: auvsil_sonar --scenario FILE --pose "
            "n,e,d,roll_deg,pitch_deg,yaw_deg "
            "--json [--image out.png]"),
        state_(add_input<vehicle_state_t>(
            "STATE_TRUTH", 50.0, runtime::Need::kRequired,
            "vehicle pose (NED position, Euler angles) that places the sonars")),
        ranges_(add_output<sonar_ranges_t>(
            "SONAR_RANGES", 10.0,
            "ranges [m] and echo status of all five sonars (max 50 m), with noise and faults")),
        truth_(add_output<sonar_truth_t>(
            "SONAR_TRUTH", 10.0,
            "truth only (logger, metrics, plots): noise-free ranges and what each sonar hit")),
        image_(add_output<sonar_image_t>(
            "FLS_IMAGE", 5.0,
            "FLS echo levels (png-polar: beams x range bins) or fan picture (png), with the "
            "picture's geometry")) {}

  std::vector<std::pair<std::string, std::string>> options() const override {
    return {
        {"--fls-frames DIR", "also write every FLS image as DIR/fls_<utime>.png"},
        {"--no-image", "do not render or publish FLS_IMAGE"},
        {"--pose N,E,D,ROLL_DEG,PITCH_DEG,YAW_DEG", "one-shot mode (no bus): ranges at this pose"},
        {"--json",
         "one-shot mode: print every sonar's ranges as JSON (null = nothing within range)"},
        {"--image FILE", "one-shot mode: also write the FLS image (PNG)"},
        {"--bottom FILE", "one-shot mode without a scenario: bottom grid (.asc)"},
        {"--ice FILE", "one-shot mode without a scenario: ice-underside grid (.asc)"},
        {"--sensor-profile NAME",
         "one-shot mode: sonar noise preset instead of the scenario's (ideal = exact geometry)"},
        {"--print-grid FILE",
         "print the .asc grid as the reader takes it (JSON: header, cell-centre values, null = "
         "NODATA) and exit; a malformed file: its error, exit 2"},
        {"--print-scenario FILE",
         "print the scenario as the loader takes it (JSON: start, waypoints, paths, limits, "
         "settings) and exit; a malformed file: its error, exit 2"}};
  }

  void configure(const std::map<std::string, std::string>& args) override {
    auto it = args.find("scenario");
    if (it == args.end())
      throw runtime::ConfigError("sonar: --scenario FILE is required (the terrain comes from it)");
    const config::Scenario scenario = config::load_scenario(it->second);
    const std::string dir =
        args.count("config_dir") ? args.at("config_dir") : config::default_config_dir();
    cfg_ = load_for_scenario(dir, scenario);
    world_.emplace(world::load_scenario_world(scenario));
    model_.emplace(cfg_.sonar);
    if (args.count("no-image")) cfg_.image_enabled = false;
    if (cfg_.image_enabled) imager_.emplace(cfg_.sonar, cfg_.image);
    if (auto f = args.find("fls-frames"); f != args.end()) {
      frames_dir_ = f->second;
      std::error_code ec;
      std::filesystem::create_directories(frames_dir_, ec);
      if (ec)
        throw runtime::ConfigError("--fls-frames " + frames_dir_ +
                                   ": cannot create the folder: " + ec.message());
    }
  }

  faults::Owner fault_owner() const override { return faults::Owner::kSonar; }

  void step(const runtime::TickContext& ctx) override {
    sonar_ranges_t msg{};
    sonar_truth_t truth{};
    std::optional<Pose> pose;
    if (state_.has()) {
      const vehicle_state_t& s = state_.latest();
      Pose p{s.north_m, s.east_m, s.depth_m, s.roll_rad, s.pitch_rad, s.yaw_rad};
      if (std::isfinite(p.north_m) && std::isfinite(p.east_m) && std::isfinite(p.depth_m) &&
          std::isfinite(p.roll_rad) && std::isfinite(p.pitch_rad) && std::isfinite(p.yaw_rad) &&
          std::fabs(p.north_m) < 1e7 && std::fabs(p.east_m) < 1e7 && std::fabs(p.depth_m) < 1e5)
        pose = p;
    }
    if (pose) {
      SonarReadings r = model_->measure(*world_, *pose, static_cast<uint64_t>(ctx.utime_us));
      apply_faults(faults(), ctx.utime_us, r);
      to_message(r, msg);
      to_truth_message(r, truth);
    } else {
      SonarReadings none;
      none.max_range_m = cfg_.sonar.max_range_m;
      none.fls_configuration = cfg_.sonar.fls.configuration;
      for (Return* r :
           {&none.vertical_altimeter, &none.forward_altimeter, &none.sss_port, &none.sss_starboard})
        *r = {none.max_range_m, ReturnKind::kInvalid};
      for (int b = 0; b < kFlsBeams; ++b) {
        none.fls[b] = {none.max_range_m, ReturnKind::kInvalid};
        none.fls_beam_angle_rad[b] = model_->fls_beam_angle_rad(b);
      }
      for (Return* r : {&none.truth.vertical_altimeter, &none.truth.forward_altimeter,
                        &none.truth.sss_port, &none.truth.sss_starboard})
        *r = {none.max_range_m, ReturnKind::kNone};
      for (Return& r : none.truth.fls) r = {none.max_range_m, ReturnKind::kNone};
      to_message(none, msg);
      to_truth_message(none, truth);
    }
    ranges_.publish(msg);
    truth_.publish(truth);
    if (imager_ && pose && (steps_ % 2 == 0)) {
      const auto key = static_cast<uint64_t>(ctx.utime_us);
      // The Cartesian picture only when it is sent or written to a file.
      if (!imager_->polar_message() || !frames_dir_.empty())
        imager_->render(*world_, *pose, key, img_);
      else
        imager_->levels(*world_, *pose, key, img_);
      if (imager_->polar_message()) imager_->encode_polar(img_);
      sonar_image_t im{};
      to_message(*imager_, img_, im);
      image_.publish(im);
      if (!frames_dir_.empty()) {
        char name[64];
        std::snprintf(name, sizeof name, "/fls_%012lld.png", static_cast<long long>(ctx.utime_us));
        std::ofstream(frames_dir_ + name, std::ios::binary)
            .write(reinterpret_cast<const char*>(img_.png.data()),
                   static_cast<std::streamsize>(img_.png.size()));
      }
    }
    ++steps_;
  }

 private:
  runtime::Input<vehicle_state_t>& state_;
  runtime::Output<sonar_ranges_t>& ranges_;
  runtime::Output<sonar_truth_t>& truth_;
  runtime::Output<sonar_image_t>& image_;
  SonarFileConfig cfg_;
  std::optional<world::World> world_;
  std::optional<SonarModel> model_;
  std::optional<FlsImager> imager_;
  FlsImage img_;
  std::string frames_dir_;
  int64_t steps_ = 0;
};

}  // namespace

std::unique_ptr<runtime::NodeBase> make_sonar_node() {
  return std::make_unique<SonarNode>();
}

}  // namespace auvsil::sensors
