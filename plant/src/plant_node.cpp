// auvsil_plant node shell: wires the pure plant library to the bus.
//  - Tick 0 publishes the start state (scenario `start`); tick k > 0 integrates the model
//    over the step with the command in view (stamped before t_k), then publishes t_k.
//  - Until the first command: fins 0 and the propeller rate that holds the start speed.
//  - A command with a NaN/inf/out-of-range value is rejected (the last valid one is held),
//    counted and reported on stderr (at most every report_interval_s); a missing command
//    for longer than node.stale_command_s is reported the same way.
//  - Faults on fin_* and propeller are applied over their window (auvsil/plant/faults.hpp).
//  - Clearance is checked every step and published every 5th; a touch of bottom, ice or
//    surface ends the run ("collided with bottom" / "collided with ice" / "collided with
//    surface").
//  - RUN_INFO (the run's identity and geographic origin, from the scenario it flies) at tick 0
//    and every 10 s of simulated time, so a cut log or a late viewer still finds it.
//  - Leaving the bottom grid ends the run ("left the terrain grid ...", a failed run) unless
//    the scenario's terrain.outside says what lies beyond it: past the edge the world would
//    be invented (edge values extended for ever).
#include "auvsil/plant/plant_node.hpp"

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include "auvsil/actuator_cmd_t.hpp"
#include "auvsil/clearance_t.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/plant/clearance.hpp"
#include "auvsil/plant/faults.hpp"
#include "auvsil/plant/plant.hpp"
#include "auvsil/runtime/node.hpp"
#include "auvsil/runtime/run_info.hpp"
#include "auvsil/vehicle/params_yaml.hpp"
#include "auvsil/vehicle_state_t.hpp"
#include "auvsil/world/scenario_world.hpp"

namespace auvsil::plant {

namespace {

// Node-level settings kept in the vehicle file's `node` section.
struct PlantNodeSettings {
  double stale_command_s = 0.5;             // report ACTUATOR_CMD missing for longer than this
  double clearance_max_distance_m = 200.0;  // search radius of the truth clearance query
  double report_interval_s = 5.0;           // least time between two stderr reports of one kind
};

PlantNodeSettings parse_node_settings(const config::Node& root) {
  PlantNodeSettings s;
  if (auto n = root.maybe_child("node")) {
    n->only_keys({"stale_command_s", "clearance_max_distance_m", "report_interval_s"});
    s.stale_command_s = n->number_or("stale_command_s", s.stale_command_s, 0.02, 60.0);
    s.clearance_max_distance_m =
        n->number_or("clearance_max_distance_m", s.clearance_max_distance_m, 1.0, 1e4);
    s.report_interval_s = n->number_or("report_interval_s", s.report_interval_s, 0.0, 3600.0);
  }
  return s;
}

class PlantNode : public runtime::NodeBase {
 public:
  PlantNodeCounters counters() const {
    return {rejected_, stale_steps_, fault_counters().accepted, fault_counters().rejected,
            faulted_steps_};
  }
  faults::Owner fault_owner() const override { return faults::Owner::kPlant; }

 public:
  PlantNode()
      : NodeBase("plant", 50.0,
                 "6-DOF HUGIN-1000-class vehicle (thesis ch. 3): fins, propeller, current, "
                 "truth clearance and collision") {
    cmd_in_ =
        &add_input<actuator_cmd_t>("ACTUATOR_CMD", 50.0, runtime::Need::kRequired,
                                   "fin angles and propeller rate to apply (held over the step)");
    state_out_ = &add_output<vehicle_state_t>(
        "STATE_TRUTH", 50.0, "true state at t_k (NED, Euler ZYX, body velocities)");
    clear_out_ = &add_output<clearance_t>("CLEARANCE_TRUTH", 10.0,
                                          "hull distance to bottom, ice, surface; contact");
    run_info_out_ = &add_output<run_info_t>(
        runtime::kRunInfoChannel, runtime::kRunInfoRateHz,
        "the run's scenario name, seed, grid files and geographic origin (or none) with its "
        "local frame; at tick 0 and every 10 s");
  }

  std::vector<std::pair<std::string, std::string>> options() const override {
    return {{"--vehicle FILE", "vehicle file (default CONFIG_DIR/vehicle/hugin1000.yaml)"}};
  }

  void configure(const std::map<std::string, std::string>& args) override {
    const auto get = [&](const std::string& k) -> std::string {
      auto it = args.find(k);
      return it == args.end() ? std::string() : it->second;
    };
    std::string vehicle = get("vehicle");
    if (vehicle.empty()) vehicle = get("config_dir") + "/vehicle/hugin1000.yaml";
    std::optional<config::Scenario> sc;
    if (!get("scenario").empty()) sc = config::load_scenario(get("scenario"));
    YAML::Node over;
    if (sc) {
      if (auto b = sc->block("plant")) over = b->yaml();
    }
    const config::Node file = config::Node::load_file(vehicle);
    const config::Node merged(config::merge_yaml(file.yaml(), over), vehicle);
    const VehicleParams nominal = vehicle::parse_vehicle(merged);
    params_ = nominal;
    if (sc && sc->model_error) {
      // The truth departs from the nominal vehicle gnc designs on (docs/design.md).
      params_ =
          vehicle::with_model_error(nominal, sc->model_error->fraction, sc->model_error->seed);
      std::fprintf(stderr,
                   "plant: model error up to %.0f %% (seed %llu): mass x%.3f, N_ur x%.3f, "
                   "Y_du2 x%.3f\n",
                   100.0 * sc->model_error->fraction,
                   static_cast<unsigned long long>(sc->model_error->seed),
                   params_.mass_kg / nominal.mass_kg, params_.N_ur / nominal.N_ur,
                   params_.Y_du2 / nominal.Y_du2);
    }
    settings_ = parse_node_settings(merged);

    PlantState s = make_state({0, 0, 20}, 0, 0, 0, Vector6d::Zero());
    double speed = 2.05;
    uint64_t seed = 1;
    if (sc) {
      const Eigen::Vector2d off = launch_error_m(sc->start.launch_error_sigma_m, sc->seed);
      s = make_state({sc->start.north_m + off.x(), sc->start.east_m + off.y(), sc->start.depth_m},
                     0, 0, sc->start.heading_rad, Vector6d::Zero());
      speed = sc->start.speed_mps;
      seed = sc->seed;
      if (off.squaredNorm() > 0.0)
        std::fprintf(stderr, "plant: launched %.2f m north, %.2f m east of the planned start\n",
                     off.x(), off.y());
    }
    if (!(speed >= 0.0) || speed > 4.0) {
      throw runtime::ConfigError((sc ? sc->file : std::string("scenario")) +
                                 ": key start.speed_mps: " + std::to_string(speed) +
                                 " outside [0, 4]");
    }
    s.nu(0) = speed;
    start_rps_ = propeller_rps_for_speed(params_, speed);
    s.propeller_rps = start_rps_;
    plant_ = std::make_unique<Plant>(params_, seed);
    if (sc) {
      s.current_ned_mps = {sc->current.north_mps, sc->current.east_mps, 0.0};
      // At rest relative to the water at the start speed.
      s.nu.head<3>() += s.R_nb().transpose() * s.current_ned_mps;
    }
    plant_->reset(s);
    plant_->set_mean_current(s.current_ned_mps.x(), s.current_ned_mps.y());
    last_valid_.propeller_rps = start_rps_;

    const HullGeometry hull{params_.hull_length_m, params_.hull_diameter_m};
    if (sc && !sc->terrain.bottom_path.empty()) {
      const auto opts = world::scenario_world_options(*sc);
      std::optional<world::AscGrid> ice;
      if (sc->terrain.ice_path) ice = world::load_asc(*sc->terrain.ice_path);
      clearance_ = std::make_unique<ClearanceModel>(world::load_asc(sc->terrain.bottom_path), ice,
                                                    opts, hull, settings_.clearance_max_distance_m);
    } else if (sc) {
      throw runtime::ConfigError(sc->file +
                                 ": key terrain: a generator block must be expanded to .asc "
                                 "files first");
    } else {
      // No scenario: deep flat bottom (10 km) so the clearance is defined.
      clearance_ = std::make_unique<ClearanceModel>(
          ClearanceModel::flat(10000.0, std::nullopt, hull, settings_.clearance_max_distance_m));
    }
    if (sc) check_geometry(*sc, s);
    run_info_ = runtime::make_run_info(sc ? &*sc : nullptr);
    if (const std::string why = runtime::run_info_problem(run_info_); !why.empty())
      throw runtime::ConfigError((sc ? sc->file : std::string("scenario")) + ": RUN_INFO: " + why);
  }

  // A start whose hull is already in the bottom, the ice or the surface would end the run at
  // tick 0, and a start or waypoint off the bottom grid flies over invented terrain: both are
  // refused unless terrain.outside says what lies beyond the grid.
  void check_geometry(const config::Scenario& sc, const PlantState& s) {
    const Clearance c = clearance_->query(s.pos_ned_m, s.R_nb());
    if (c.contact != Contact::kNone) {
      const char* what = c.contact == Contact::kBottom ? "in the bottom"
                         : c.contact == Contact::kIce  ? "in the ice"
                                                       : "through the surface";
      char m[256];
      std::snprintf(m, sizeof m,
                    ": key start.depth_m: %g m puts the hull %s at north %g m, east %g m "
                    "(altitude %.1f m)",
                    sc.start.depth_m, what, sc.start.north_m, sc.start.east_m, c.altitude_m);
      throw runtime::ConfigError(sc.file + m);
    }
    const YAML::Node t = sc.raw["terrain"];
    if (t && t.IsMap() && t["outside"]) return;
    const world::World& w = clearance_->bottom_world();
    const double h = 0.5 * w.cell_m();
    const GridBounds g{w.north_min_m() - h, w.north_max_m() + h, w.east_min_m() - h,
                       w.east_max_m() + h};
    grid_bounds_ = g;  // also the run-time check in step()
    const auto off_grid = [&](double n, double e) { return !g.contains(n, e); };
    const auto refuse = [&](const std::string& key, double n, double e) {
      char m[320];
      std::snprintf(m, sizeof m,
                    ": key %s: north %g m, east %g m is outside the bottom grid %s (north %g .. "
                    "%g m, east %g .. %g m); set terrain.outside (extend | an elevation) to "
                    "fly beyond it",
                    key.c_str(), n, e, sc.terrain.bottom_path.c_str(), g.north_min_m, g.north_max_m,
                    g.east_min_m, g.east_max_m);
      throw runtime::ConfigError(sc.file + m);
    };
    if (off_grid(sc.start.north_m, sc.start.east_m))
      refuse("start", sc.start.north_m, sc.start.east_m);
    for (size_t i = 0; i < sc.waypoints.size(); ++i) {
      const auto& wp = sc.waypoints[i];
      if (off_grid(wp.north_m, wp.east_m))
        refuse("waypoints[" + std::to_string(i) + "]", wp.north_m, wp.east_m);
    }
  }

  void step(const runtime::TickContext& ctx) override {
    const double t = ctx.t_s();
    if (ctx.due(runtime::kRunInfoRateHz)) run_info_out_->publish(run_info_);
    if (cmd_in_->has()) {
      const auto& m = cmd_in_->latest();
      if (m.utime != last_cmd_utime_) {
        last_cmd_utime_ = m.utime;
        ActuatorCommand c;
        for (int i = 0; i < 4; ++i) c.fin_rad[i] = m.fin_cmd_rad[i];
        c.propeller_rps = m.propeller_cmd_rps;
        std::string why;
        if (command_valid(params_, c, &why)) {
          last_valid_ = c;
        } else {
          ++rejected_;
          report(t, last_reject_report_,
                 "rejected ACTUATOR_CMD (" + std::to_string(rejected_) + " so far): " + why +
                     "; holding the last valid command");
        }
      }
      if (t - 1e-6 * static_cast<double>(cmd_in_->latest_utime_us()) > settings_.stale_command_s) {
        ++stale_steps_;
        report(t, last_stale_report_,
               "ACTUATOR_CMD stale: none for " +
                   std::to_string(t - 1e-6 * cmd_in_->latest_utime_us()) +
                   " s; holding the last valid command");
      }
    } else if (ctx.tick > 0 && t > settings_.stale_command_s) {
      ++stale_steps_;
      report(t, last_stale_report_,
             "no ACTUATOR_CMD yet; holding fins 0 and the start propeller rate");
    }
    if (ctx.tick > 0) {
      // The command of the step that ends at t_k, with the faults active at its start.
      const int64_t step_start_us = ctx.utime_us - ctx.step_period_us;
      const ActuatorCommand applied = actuator_faults_.filter(faults(), step_start_us, last_valid_,
                                                              plant_->state(), ctx.dt_s());
      if (actuator_faults_.active_mask() != 0) ++faulted_steps_;
      plant_->advance(applied, ctx.dt_s());
    }
    publish_state(ctx);
    const Clearance c = clearance_->query(plant_->state().pos_ned_m, plant_->state().R_nb());
    clearance_window_.add(c);
    if (ctx.tick % 5 == 0 || c.contact != Contact::kNone)
      publish_clearance(clearance_window_.take());
    if (c.contact != Contact::kNone && !ended_) {
      ended_ = true;
      const char* what = c.contact == Contact::kBottom ? "bottom"
                         : c.contact == Contact::kIce  ? "ice"
                                                       : "surface";
      std::cerr << "plant: t=" << t << " s: hull touched the " << what << "\n";
      request_end(std::string("collided with ") + what);
    }
    const Eigen::Vector3d& p = plant_->state().pos_ned_m;
    if (grid_bounds_ && !ended_ && !grid_bounds_->contains(p.x(), p.y())) {
      ended_ = true;
      char m[200];
      std::snprintf(m, sizeof m, "left the terrain grid at north %.1f m, east %.1f m", p.x(),
                    p.y());
      std::cerr << "plant: t=" << t << " s: " << m << "\n";
      request_end(m);
    }
  }

  void finish() override {
    if (rejected_ > 0 || stale_steps_ > 0) {
      std::cerr << "plant: " << rejected_ << " rejected commands, " << stale_steps_
                << " steps with a stale command\n";
    }
  }

 private:
  void report(double t, double& last, const std::string& msg) {
    if (last >= 0.0 && t - last < settings_.report_interval_s) return;
    last = t;
    std::cerr << "plant: t=" << t << " s: " << msg << "\n";
  }

  void publish_state(const runtime::TickContext&) {
    const PlantState& s = plant_->state();
    const auto e = s.euler();
    vehicle_state_t m{};
    m.north_m = s.pos_ned_m.x();
    m.east_m = s.pos_ned_m.y();
    m.depth_m = s.pos_ned_m.z();
    m.roll_rad = e(0);
    m.pitch_rad = e(1);
    m.yaw_rad = e(2);
    m.u_mps = s.nu(0);
    m.v_mps = s.nu(1);
    m.w_mps = s.nu(2);
    m.p_radps = s.nu(3);
    m.q_radps = s.nu(4);
    m.r_radps = s.nu(5);
    for (int i = 0; i < 4; ++i) m.fin_rad[i] = s.fin_rad[i];
    m.propeller_rps = s.propeller_rps;
    m.current_north_mps = s.current_ned_mps.x();
    m.current_east_mps = s.current_ned_mps.y();
    state_out_->publish(m);
  }

  void publish_clearance(const Clearance& c) {
    clearance_t m{};
    m.bottom_m = c.bottom_m;
    m.ice_m = c.ice_m;
    m.surface_m = c.surface_m;
    m.min_m = c.min_m;
    m.altitude_m = c.altitude_m;
    m.max_distance_m = c.max_distance_m;
    m.contact = static_cast<int8_t>(c.contact);
    clear_out_->publish(m);
  }

  runtime::Input<actuator_cmd_t>* cmd_in_ = nullptr;
  runtime::Output<vehicle_state_t>* state_out_ = nullptr;
  runtime::Output<clearance_t>* clear_out_ = nullptr;
  runtime::Output<run_info_t>* run_info_out_ = nullptr;
  run_info_t run_info_;
  VehicleParams params_;
  PlantNodeSettings settings_;
  std::unique_ptr<Plant> plant_;
  std::unique_ptr<ClearanceModel> clearance_;
  // The bottom grid's extent (cell edges) when the run must stay on it (no terrain.outside).
  struct GridBounds {
    double north_min_m, north_max_m, east_min_m, east_max_m;
    bool contains(double n, double e) const {
      return n >= north_min_m && n <= north_max_m && e >= east_min_m && e <= east_max_m;
    }
  };
  std::optional<GridBounds> grid_bounds_;
  ClearanceWindow clearance_window_;  // 50 Hz truth, published as 10 Hz window minima
  ActuatorFaults actuator_faults_;
  ActuatorCommand last_valid_;
  double start_rps_ = 0.0;
  int64_t last_cmd_utime_ = -1;
  uint64_t rejected_ = 0, stale_steps_ = 0, faulted_steps_ = 0;
  double last_reject_report_ = -1, last_stale_report_ = -1;
  bool ended_ = false;
};

}  // namespace

std::unique_ptr<runtime::NodeBase> make_plant_node() {
  return std::make_unique<PlantNode>();
}

PlantNodeCounters plant_node_counters(const runtime::NodeBase& node) {
  const auto* p = dynamic_cast<const PlantNode*>(&node);
  return p ? p->counters() : PlantNodeCounters{};
}

int run_plant_node(int argc, char** argv) {
  return runtime::run_node_main(argc, argv, [] { return make_plant_node(); });
}

}  // namespace auvsil::plant
