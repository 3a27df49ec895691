#include "auvsil/sensors/nav_sensors_node.hpp"

#include <optional>

#include "auvsil/attitude_sensor_t.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/depth_sensor_t.hpp"
#include "auvsil/dvl_t.hpp"
#include "auvsil/imu_t.hpp"
#include "auvsil/sensors/nav_sensors.hpp"
#include "auvsil/sensors/sonar_config.hpp"
#include "auvsil/vehicle/nav_sensors_config.hpp"
#include "auvsil/vehicle_state_t.hpp"
#include "auvsil/world/scenario_world.hpp"

namespace auvsil::sensors {
namespace {

NavTruth truth_from_msg(const vehicle_state_t& s) {
  NavTruth t;
  t.utime_us = s.utime;
  t.position_ned_m = {s.north_m, s.east_m, s.depth_m};
  t.euler_rad = {s.roll_rad, s.pitch_rad, s.yaw_rad};
  t.velocity_body_mps = {s.u_mps, s.v_mps, s.w_mps};
  t.rate_body_radps = {s.p_radps, s.q_radps, s.r_radps};
  t.current_ned_mps = {s.current_north_mps, s.current_east_mps, 0.0};
  return t;
}

class NavSensorsNode : public runtime::NodeBase {
 public:
  NavSensorsNode()
      : NodeBase("navsensors", 50.0,
                 "Navigation sensor emulator (docs/navigation.md): navigation-grade "
                 "IMU (100 Hz samples), 4-beam bottom-tracking DVL with bottom lock only within "
                 "its altitude range, pressure depth sensor and gyrocompass-class attitude "
                 "sensor, from the truth state and the scenario's terrain, seeded."),
        state_(add_input<vehicle_state_t>("STATE_TRUTH", 50.0, runtime::Need::kRequired,
                                          "truth state the sensors measure")),
        imu_(add_output<imu_t>("IMU", 50.0,
                               "two 100 Hz IMU samples of the previous tick interval "
                               "(angular rate, specific force; body frame)")),
        dvl_(add_output<dvl_t>("DVL", 5.0,
                               "bottom-track velocity over ground and water-track velocity "
                               "through the water at the DVL (body frame), altitude, lock "
                               "status")),
        depth_(add_output<depth_sensor_t>("DEPTH", 10.0, "pressure depth [m]")),
        att_(add_output<attitude_sensor_t>("ATTITUDE", 10.0,
                                           "roll, pitch and heading of the attitude sensor")) {}

  void configure(const std::map<std::string, std::string>& args) override {
    auto it = args.find("scenario");
    if (it == args.end())
      throw runtime::ConfigError(
          "navsensors: --scenario FILE is required (terrain and seed come from it)");
    const config::Scenario scenario = config::load_scenario(it->second);
    const std::string dir =
        args.count("config_dir") ? args.at("config_dir") : config::default_config_dir();
    YAML::Node over;
    if (auto b = scenario.block("nav_sensors")) over = b->yaml();
    const NavSensorSpec spec = load_nav_sensor_spec(dir + "/sensors/navigation.yaml", over);
    try {
      model_.emplace(spec, scenario.seed * 1000003ULL + 0x6e6176ULL);
    } catch (const std::invalid_argument& e) {
      throw runtime::ConfigError(std::string("navsensors: ") + e.what());
    }
    // The DVL's beams meet the same bottom as the sonars and the plant (the scenario's terrain).
    world_.emplace(world::load_scenario_world(scenario));
  }

  faults::Owner fault_owner() const override { return faults::Owner::kNavSensors; }

  void step(const runtime::TickContext& ctx) override {
    std::optional<NavTruth> now;
    if (state_.has()) {
      const NavTruth t = truth_from_msg(state_.latest());
      if (finite(t)) now = t;
    }
    // ---- IMU: the interval between the last two truth states.
    imu_t im{};
    im.status = imu_t::STATUS_INVALID;
    im.sample_period_s = 0.5 * ctx.dt_s();
    if (now && prev_ && now->utime_us > prev_->utime_us) {
      auto s = model_->imu(*prev_, *now);
      apply_faults(faults(), ctx.utime_us, s);
      for (int i = 0; i < 2; ++i) {
        im.sample_end_utime[i] = s[static_cast<size_t>(i)].end_utime_us;
        for (int k = 0; k < 3; ++k) {
          im.angular_rate_radps[3 * i + k] = s[static_cast<size_t>(i)].angular_rate_radps[k];
          im.specific_force_mps2[3 * i + k] = s[static_cast<size_t>(i)].specific_force_mps2[k];
        }
      }
      im.sample_period_s = s[0].period_s;
      im.status = imu_t::STATUS_VALID;
    }
    imu_.publish(im);
    // ---- aiding sensors at their rates, valid at the truth's time.
    if (ctx.due(5.0)) {
      dvl_t m{};
      m.status = dvl_t::STATUS_NO_LOCK;
      m.altitude_m = -1.0;
      if (now) {
        DvlReading r = model_->dvl(*now, *world_);
        apply_faults(faults(), ctx.utime_us, r);
        m.valid_utime = r.valid_utime_us;
        m.status = static_cast<int8_t>(r.status);
        m.beams_locked = static_cast<int8_t>(r.beams_locked);
        m.altitude_m = r.altitude_m;
        for (int k = 0; k < 3; ++k) m.velocity_body_mps[k] = r.velocity_body_mps[k];
        m.water_track_status =
            r.water_track_valid ? dvl_t::WATER_TRACK_VALID : dvl_t::WATER_TRACK_INVALID;
        for (int k = 0; k < 3; ++k)
          m.water_velocity_body_mps[k] = r.water_track_valid ? r.water_velocity_body_mps[k] : 0.0;
      }
      dvl_.publish(m);
    }
    if (ctx.due(10.0)) {
      depth_sensor_t d{};
      d.status = depth_sensor_t::STATUS_INVALID;
      attitude_sensor_t a{};
      a.status = attitude_sensor_t::STATUS_INVALID;
      if (now) {
        DepthReading r = model_->depth(*now);
        apply_faults(faults(), ctx.utime_us, r);
        d.valid_utime = r.valid_utime_us;
        d.depth_m = r.depth_m;
        d.status = r.valid ? depth_sensor_t::STATUS_VALID : depth_sensor_t::STATUS_INVALID;
        AttitudeReading q = model_->attitude(*now);
        apply_faults(faults(), ctx.utime_us, q);
        a.valid_utime = q.valid_utime_us;
        a.roll_rad = q.roll_rad;
        a.pitch_rad = q.pitch_rad;
        a.heading_rad = q.heading_rad;
        a.status = q.valid ? attitude_sensor_t::STATUS_VALID : attitude_sensor_t::STATUS_INVALID;
      }
      depth_.publish(d);
      att_.publish(a);
    }
    prev_ = now;
  }

 private:
  runtime::Input<vehicle_state_t>& state_;
  runtime::Output<imu_t>& imu_;
  runtime::Output<dvl_t>& dvl_;
  runtime::Output<depth_sensor_t>& depth_;
  runtime::Output<attitude_sensor_t>& att_;
  std::optional<NavSensors> model_;
  std::optional<world::World> world_;
  std::optional<NavTruth> prev_;
};

}  // namespace

std::unique_ptr<runtime::NodeBase> make_nav_sensors_node() {
  return std::make_unique<NavSensorsNode>();
}

}  // namespace auvsil::sensors
