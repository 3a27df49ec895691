// auvsil_gnc: navigation (ideal or aided inertial), LOS guidance, bottom follower, depth
// control and the autopilots (thesis chapters 5-7), wired to the bus at 50 Hz.
//
// Inputs:  ideal: STATE_TRUTH (50 Hz, required) -> ideal navigation -> STATE_EST (50 Hz)
//          ains:  IMU (50 Hz), DVL (5 Hz), DEPTH, ATTITUDE (10 Hz), all required -> the
//                 error-state Kalman filter (auvsil/gnc/ains.hpp) -> STATE_EST, NAV_STATUS
//          SONAR_RANGES (10 Hz, required) -> bottom follower
//          AUTOPILOT_REF (10 Hz, required unless --no-cas) -> the autopilot's references
// Outputs: STATE_EST (50 Hz), ACTUATOR_CMD (50 Hz), GUIDANCE (10 Hz, every 5th step).
// gnc uses its own navigation output (STATE_EST) internally; it never controls from truth.
#include <array>
#include <cmath>
#include <cstring>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>

#include <Eigen/Core>

#include "auvsil/actuator_cmd_t.hpp"
#include "auvsil/attitude_sensor_t.hpp"
#include "auvsil/autopilot_ref_t.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/depth_sensor_t.hpp"
#include "auvsil/dvl_t.hpp"
#include "auvsil/gnc/ains.hpp"
#include "auvsil/gnc/ains_from_spec.hpp"
#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/current_estimator.hpp"
#include "auvsil/gnc/design_model.hpp"
#include "auvsil/gnc/gnc_config.hpp"
#include "auvsil/gnc/gnc_node.hpp"
#include "auvsil/gnc/guidance.hpp"
#include "auvsil/gnc/navigation.hpp"
#include "auvsil/gnc/reference.hpp"
#include "auvsil/guidance_t.hpp"
#include "auvsil/imu_t.hpp"
#include "auvsil/math/rotation.hpp"
#include "auvsil/nav_status_t.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/node.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/vehicle/nav_sensors_config.hpp"
#include "auvsil/vehicle/params_yaml.hpp"
#include "auvsil/vehicle_state_t.hpp"

namespace auvsil::gnc {
namespace {

using runtime::ConfigError;
using runtime::Need;

bool finite_truth(const vehicle_state_t& s) {
  const double v[] = {s.north_m, s.east_m, s.depth_m, s.roll_rad, s.pitch_rad, s.yaw_rad,
                      s.u_mps,   s.v_mps,  s.w_mps,   s.p_radps,  s.q_radps,   s.r_radps};
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return std::abs(s.north_m) < 1e7 && std::abs(s.east_m) < 1e7 && std::abs(s.depth_m) < 1e5;
}

NavState nav_from_msg(const vehicle_state_t& s) {
  NavState n;
  n.t_s = 1e-6 * static_cast<double>(s.utime);
  n.north_m = s.north_m;
  n.east_m = s.east_m;
  n.depth_m = s.depth_m;
  n.roll_rad = s.roll_rad;
  n.pitch_rad = s.pitch_rad;
  n.yaw_rad = s.yaw_rad;
  n.u_mps = s.u_mps;
  n.v_mps = s.v_mps;
  n.w_mps = s.w_mps;
  n.p_radps = s.p_radps;
  n.q_radps = s.q_radps;
  n.r_radps = s.r_radps;
  for (int i = 0; i < 4; ++i) n.fin_rad[i] = s.fin_rad[i];
  n.propeller_rps = s.propeller_rps;
  n.current_north_mps = s.current_north_mps;
  n.current_east_mps = s.current_east_mps;
  return n;
}

void msg_from_nav(const NavState& n, vehicle_state_t& m) {
  m.north_m = n.north_m;
  m.east_m = n.east_m;
  m.depth_m = n.depth_m;
  m.roll_rad = n.roll_rad;
  m.pitch_rad = n.pitch_rad;
  m.yaw_rad = n.yaw_rad;
  m.u_mps = n.u_mps;
  m.v_mps = n.v_mps;
  m.w_mps = n.w_mps;
  m.p_radps = n.p_radps;
  m.q_radps = n.q_radps;
  m.r_radps = n.r_radps;
  for (int i = 0; i < 4; ++i) m.fin_rad[i] = n.fin_rad[i];
  m.propeller_rps = n.propeller_rps;
  m.current_north_mps = n.current_north_mps;  // 0 while there is no estimate
  m.current_east_mps = n.current_east_mps;
}

// SONAR_RANGES as a plain sample for the bottom follower's reading (altimeter_reading).
SonarSample sonar_sample(const sonar_ranges_t& m) {
  SonarSample x;
  x.t_s = 1e-6 * static_cast<double>(m.utime);
  x.max_range_m = m.max_range_m;
  x.vertical = {m.vertical_altimeter_status == sonar_ranges_t::STATUS_VALID,
                m.vertical_altimeter_status == sonar_ranges_t::STATUS_NO_ECHO,
                m.vertical_altimeter_m};
  x.forward = {m.forward_altimeter_status == sonar_ranges_t::STATUS_VALID,
               m.forward_altimeter_status == sonar_ranges_t::STATUS_NO_ECHO, m.forward_altimeter_m};
  x.fls_vertical = m.fls_configuration == sonar_ranges_t::FLS_VERTICAL;
  for (size_t i = 0; i < x.fls.size(); ++i) {
    x.fls[i] = {m.fls_status[i] == sonar_ranges_t::STATUS_VALID,
                m.fls_status[i] == sonar_ranges_t::STATUS_NO_ECHO, m.fls_m[i]};
    x.fls_elevation_rad[i] = m.fls_beam_angle_rad[i];
  }
  return x;
}

// AUTOPILOT_REF as a plain command (the node checked it usable).
CasCommand cas_command(const autopilot_ref_t& r) {
  CasCommand c;
  c.roll_rad = r.roll_ref_rad;
  c.yaw_rad = r.yaw_ref_rad;
  c.pitch_rad = r.pitch_ref_rad;
  c.speed_mps = r.speed_ref_mps;
  c.priority =
      r.priority == autopilot_ref_t::PRIORITY_PITCH_YAW ? Priority::kPitchYaw : Priority::kRoll;
  c.vertical_mode = r.vertical_mode == autopilot_ref_t::VERTICAL_PITCH   ? VerticalMode::kPitch
                    : r.vertical_mode == autopilot_ref_t::VERTICAL_DEPTH ? VerticalMode::kDepth
                                                                         : VerticalMode::kAltitude;
  c.depth_ref_m = r.depth_ref_m;
  c.min_depth_m = r.min_depth_m;
  return c;
}

class GncNode : public runtime::NodeBase {
 public:
  GncNode(bool no_cas, NavigationMode mode)
      : NodeBase("gnc", 50.0,
                 "Navigation (ideal: STATE_EST from STATE_TRUTH, optional seeded noise; ains: an "
                 "error-state Kalman filter on IMU, DVL, depth and attitude sensor, "
                 "docs/navigation.md), LOS waypoint guidance (thesis ch. 6), FLS-aided bottom "
                 "follower (ch. 7), depth control (10.3) and the LQ / feedback-linearising "
                 "autopilots with table 5.1 fin allocation (ch. 5). Ends the run with 'mission "
                 "complete' at the last waypoint. This interface: navigation " +
                     std::string(to_string(mode)) + " (--navigation ideal|ains)."),
        no_cas_(no_cas),
        mode_(mode),
        sonar_(add_input<sonar_ranges_t>(
            "SONAR_RANGES", 10.0, Need::kRequired,
            "vertical/forward altimeter and FLS centre beam for the bottom follower")),
        est_(add_output<vehicle_state_t>(
            "STATE_EST", 50.0,
            "navigation estimate of the tick before (ideal: truth + configured noise/bias, "
            "the true current; ains: the filter's, the current from the DVL's water track)")),
        cmd_(add_output<actuator_cmd_t>(
            "ACTUATOR_CMD", 50.0,
            "fin angles [rad] (top, bottom, port, starboard) and propeller [rev/s]")),
        guid_(add_output<guidance_t>(
            "GUIDANCE", 10.0, "LOS heading and bottom-follower pitch proposal, leg, errors")) {
    if (mode_ == NavigationMode::kIdeal) {
      truth_ = &add_input<vehicle_state_t>(
          "STATE_TRUTH", 50.0, Need::kRequired,
          "truth state; republished as STATE_EST by the ideal navigation");
    } else {
      imu_ = &add_input<imu_t>("IMU", 50.0, Need::kRequired,
                               "two 100 Hz IMU samples per tick: the strapdown propagation");
      dvl_ = &add_input<dvl_t>("DVL", 5.0, Need::kRequired,
                               "bottom-track velocity: the filter's velocity aiding; water "
                               "track: the current estimate");
      depth_sensor_ = &add_input<depth_sensor_t>("DEPTH", 10.0, Need::kRequired,
                                                 "pressure depth: the filter's depth aiding");
      attitude_ = &add_input<attitude_sensor_t>(
          "ATTITUDE", 10.0, Need::kRequired,
          "roll, pitch and heading: the filter's attitude aiding and its initial attitude");
      nav_status_ = &add_output<nav_status_t>(
          "NAV_STATUS", 10.0, "the filter's covariance of STATE_EST, biases and aiding counts");
    }
    if (!no_cas_)
      ref_ =
          &add_input<autopilot_ref_t>("AUTOPILOT_REF", 10.0, Need::kRequired,
                                      "final roll/pitch/yaw references, vertical mode, min depth, "
                                      "priority from the CAS (not subscribed with --no-cas)");
  }

  std::vector<std::pair<std::string, std::string>> options() const override {
    return {
        {"--no-cas",
         "no CAS runs: feed gnc's own guidance to the autopilot (AUTOPILOT_REF not subscribed)"},
        {"--navigation MODE",
         "ideal | ains (default: the scenario's navigation key, else gnc.yaml's navigation.mode)"},
        {"--autopilot NAME",
         "override: lq_rudder | lq_torque_alloc | lq_integral_roll | feedback_linearization"},
        {"--priority P", "override the allocation priority: roll | pitch_yaw"},
        {"--print-gains", "print the computed gains at start-up (stderr)"}};
  }

  void configure(const std::map<std::string, std::string>& args) override {
    auto it = args.find("scenario");
    if (it == args.end())
      throw ConfigError("gnc: --scenario FILE is required (the mission comes from it)");
    scenario_ = config::load_scenario(it->second);
    const std::string dir =
        args.count("config_dir") ? args.at("config_dir") : config::default_config_dir();
    YAML::Node gnc_over, design_over, sonar_over;
    if (auto b = scenario_.block("gnc")) gnc_over = b->yaml();
    if (auto b = scenario_.block("design_model")) design_over = b->yaml();
    if (auto b = scenario_.block("sonar")) sonar_over = b->yaml();
    // The controllers are designed on gnc's own model of the vehicle, never the plant's.
    const GncDesign design = load_gnc_design(dir, gnc_over, design_over, sonar_over);
    cfg_ = design.cfg;
    const NavigationMode wanted = navigation_mode_for(scenario_, dir);
    if (args.count("navigation") && args.at("navigation") != to_string(mode_))
      throw ConfigError("--navigation must be ideal or ains");
    if (!args.count("navigation") && wanted != mode_)
      throw ConfigError(std::string("gnc: the scenario asks for navigation ") + to_string(wanted) +
                        " but this node was made for " + to_string(mode_) +
                        " (start it with --navigation " + to_string(wanted) + ")");
    if (mode_ == NavigationMode::kAins) configure_ains(dir);
    const vehicle::VehicleParams vp = design.model.params;
    const VehicleDesignData vd = design_data_from_vehicle(vp, cfg_.u0_mps);
    AutopilotConfig ac = cfg_.autopilot;
    ac.propeller_rps_per_mps = vd.propeller_rps_per_mps;
    // Scenario keys win over gnc.yaml; the command line wins over both.
    if (scenario_.raw["autopilot"]) ac.kind = autopilot_kind_from_string(scenario_.autopilot);
    if (scenario_.raw["autopilot_priority"])
      cfg_.priority =
          scenario_.autopilot_priority == "pitch_yaw" ? Priority::kPitchYaw : Priority::kRoll;
    try {
      if (args.count("autopilot")) ac.kind = autopilot_kind_from_string(args.at("autopilot"));
    } catch (const std::invalid_argument& e) {
      throw ConfigError(std::string("--autopilot: ") + e.what());
    }
    if (args.count("priority")) {
      const std::string p = args.at("priority");
      if (p != "roll" && p != "pitch_yaw")
        throw ConfigError("--priority must be roll or pitch_yaw");
      cfg_.priority = p == "roll" ? Priority::kRoll : Priority::kPitchYaw;
    }
    try {
      autopilot_.emplace(ac, vd.params);
      autopilot_->set_roll_model(
          [vp](const NavState& s, double vdot) { return design_roll_rest(vp, s, vdot); });
      const PitchLoop pl = autopilot_->pitch_loop();
      bf_.emplace(cfg_.bottom_follower,
                  design_outer_loop(pl, cfg_.u0_mps, cfg_.bottom_follower_design));
      depth_.emplace(design_outer_loop(pl, cfg_.u0_mps, cfg_.depth_design), ac.pitch_limit_rad);
      std::vector<LosWaypoint> wps;
      for (const auto& w : scenario_.waypoints) wps.push_back({w.north_m, w.east_m, w.altitude_m});
      los_.emplace(cfg_.los, scenario_.start.north_m, scenario_.start.east_m, wps);
      nav_.emplace(cfg_.navigation, scenario_.seed * 7919ULL + 17ULL);
    } catch (const std::exception& e) {
      throw ConfigError(std::string("gnc: controller design failed: ") + e.what());
    }
    speed_ref_ = scenario_.start.speed_mps > 0.0 ? scenario_.start.speed_mps : cfg_.speed_ref_mps;
    steps_.clear();
    for (const auto& s : scenario_.reference_steps)
      steps_.push_back({s.t_s, s.yaw_rad, s.pitch_rad, s.roll_rad});
    frozen_.emplace(cfg_.nav_frozen_s, 0.3);
    if (args.count("print-gains")) print_gains();
  }

  faults::Owner fault_owner() const override { return faults::Owner::kGnc; }

  void step(const runtime::TickContext& ctx) override {
    const double t = ctx.t_s();
    const double dt = ctx.dt_s() > 0 ? ctx.dt_s() : 0.02;
    // ---- navigation
    std::optional<NavState> est;
    if (mode_ == NavigationMode::kAins) {
      est = ains_step(ctx);
    } else if (truth_->has() && finite_truth(truth_->latest())) {
      NavState e = nav_->estimate(nav_from_msg(truth_->latest()));
      e.t_s = t;
      e = nav_faults_.apply(faults(), ctx.utime_us, e);
      est = e;
      vehicle_state_t m{};
      msg_from_nav(e, m);
      est_.publish(m);
      bad_truth_reported_ = false;
    } else if (truth_->has() && !bad_truth_reported_) {
      std::cerr << "gnc: STATE_TRUTH with non-finite or absurd fields at t=" << t
                << " s: holding the last actuator demand\n";
      bad_truth_reported_ = true;
    }
    // ---- sonar -> bottom follower (each new sample once)
    if (est) {
      for (const auto& m : sonar_.fresh())
        bf_->measure(altimeter_reading(sonar_sample(m), *est,
                                       cfg_.bottom_follower.forward_altimeter_depression_rad),
                     *est);
    }
    // ---- guidance
    LosOutput g = los_->last();
    const bool steps = !steps_.empty();
    const bool ref_ok = !steps && ref_ && ref_->has() && usable(ref_->latest(), t);
    if (ref_ok && ref_->latest().skip_waypoint_number > 0 &&
        los_->skip(ref_->latest().skip_waypoint_number - 1)) {
      std::cerr << "gnc: waypoint index " << ref_->latest().skip_waypoint_number - 1
                << " declared unreachable by the CAS at t=" << t << " s: skipped\n";
    }
    if (ref_ok && ref_->latest().abort_mission != 0 && !end_request()) {
      std::cerr << "gnc: t=" << t << " s: the CAS aborts the mission (fail-safe)\n";
      request_end("mission aborted by the CAS (fail-safe)");
    }
    if (ref_ok) last_cas_min_depth_m_ = std::max(0.0, ref_->latest().min_depth_m);
    if (est) g = los_->update(est->north_m, est->east_m, est->yaw_rad, dt, current_input(*est));
    // ---- references (steps, else the CAS, else gnc's own guidance)
    ReferenceInputs in;
    in.guidance = g;
    if (ref_ok) in.cas = cas_command(ref_->latest());
    in.steps = &steps_;
    in.start_heading_rad = scenario_.start.heading_rad;
    in.t_s = t;
    in.speed_ref_mps = speed_ref_;
    in.priority = cfg_.priority;
    in.fallback_altitude_m = cfg_.fallback_altitude_m;
    in.last_cas_min_depth_m = last_cas_min_depth_m_;
    const References chosen = choose_references(in);
    AttitudeRef ref = chosen.attitude;
    const VerticalRequest& own = chosen.own;
    const VerticalRequest& vreq = chosen.vertical;
    double bf_pitch = 0.0;
    if (est) {
      bf_pitch = vertical_pitch_ref(own, *est, *bf_, *depth_, t, cfg_.autopilot.pitch_limit_rad)
                     .pitch_ref_rad;
      ref.pitch_rad =
          vertical_pitch_ref(vreq, *est, *bf_, *depth_, t, cfg_.autopilot.pitch_limit_rad)
              .pitch_ref_rad;
    }
    // ---- autopilot
    actuator_cmd_t c{};
    if (est) {
      last_cmd_ = autopilot_->step(*est, ref, dt);
      have_cmd_ = true;
    }
    for (int i = 0; i < 4; ++i) c.fin_cmd_rad[i] = have_cmd_ ? last_cmd_.fin_rad[i] : 0.0;
    c.propeller_cmd_rps = have_cmd_ ? last_cmd_.propeller_rps
                                    : speed_ref_ * autopilot_->config().propeller_rps_per_mps;
    // Fail-safe: the autopilot cannot close its loops on a frozen estimate. Neutral fins
    // leave the attitude to the hull's own stability (metacentric height), at a safe speed.
    const bool frozen = est && frozen_->update(t, *est);
    if (frozen) {
      for (double& f : c.fin_cmd_rad) f = 0.0;
      c.propeller_cmd_rps = cfg_.safe_speed_mps * autopilot_->config().propeller_rps_per_mps;
    }
    if (frozen != frozen_reported_) {
      std::cerr << "gnc: t=" << t << " s: navigation estimate "
                << (frozen ? "frozen: neutral fins at the safe speed" : "moving again") << "\n";
      frozen_reported_ = frozen;
    }
    cmd_.publish(c);
    // ---- GUIDANCE at 10 Hz
    if (ticks_ % 5 == 0) {
      guidance_t m{};
      m.waypoint_index = g.mission_complete ? static_cast<int32_t>(scenario_.waypoints.size()) - 1
                                            : g.waypoint_index;
      m.n_waypoints = static_cast<int32_t>(scenario_.waypoints.size());
      m.leg_start_north_m = g.leg_start_north_m;
      m.leg_start_east_m = g.leg_start_east_m;
      m.leg_end_north_m = g.leg_end_north_m;
      m.leg_end_east_m = g.leg_end_east_m;
      m.along_track_m = g.along_track_m;
      m.cross_track_m = g.cross_track_m;
      m.distance_to_waypoint_m = g.distance_to_waypoint_m;
      m.yaw_ref_rad = steps ? ref.yaw_rad : g.yaw_ref_rad;
      m.pitch_ref_rad = steps ? ref.pitch_rad : bf_pitch;
      m.altitude_ref_m = own.altitude_ref_m;
      m.altitude_m = bf_->has_altitude() ? bf_->altitude_m() : -1.0;
      m.speed_ref_mps = speed_ref_;
      m.mission_complete = g.mission_complete ? 1 : 0;
      guid_.publish(m);
    }
    ++ticks_;
    if (!steps && g.mission_complete && !scenario_.waypoints.empty())
      request_end("mission complete");
  }

 private:
  void configure_ains(const std::string& dir) {
    // The filter is tuned from the sensors' datasheet figures (the file, not the scenario's
    // nav_sensors block: a sensor worse than its datasheet is not known to the filter).
    const vehicle::NavSensorSpec spec =
        vehicle::load_nav_sensor_spec(dir + "/sensors/navigation.yaml");
    AinsConfig a = ains_config_from_spec(spec);
    a.initial_position_sigma_m = cfg_.ains.initial_position_sigma_m;
    a.initial_velocity_sigma_mps = cfg_.ains.initial_velocity_sigma_mps;
    a.initial_attitude_sigma_rad = cfg_.ains.initial_attitude_sigma_rad;
    a.gate_chi2_per_dof = cfg_.ains.gate_chi2_per_dof;
    a.gate_lockout_s = cfg_.ains.gate_lockout_s;
    a.max_imu_gap_s = cfg_.ains.max_imu_gap_s;
    try {
      ains_.emplace(a);
      current_est_.emplace(cfg_.current);
      dvl_position_body_m_ = spec.dvl.position_body_m;
    } catch (const std::invalid_argument& e) {
      throw ConfigError(std::string("gnc: ") + e.what());
    }
  }

  // The current as guidance sees it: the estimate's (ideal navigation: the true current).
  CurrentInput current_input(const NavState& e) const {
    CurrentInput c;
    c.valid = mode_ == NavigationMode::kIdeal || current_valid_;
    c.north_mps = e.current_north_mps;
    c.east_mps = e.current_east_mps;
    const Eigen::Vector3d v_ned = math::rotation_body_to_ned(e.roll_rad, e.pitch_rad, e.yaw_rad) *
                                  Eigen::Vector3d(e.u_mps, e.v_mps, e.w_mps);
    c.speed_through_water_mps = std::hypot(v_ned.x() - c.north_mps, v_ned.y() - c.east_mps);
    return c;
  }

  // One aiding measurement waiting for the propagation to reach its time of validity.
  struct Aiding {
    int64_t valid_utime = 0;
    int kind = 0;  // 0 DVL, 1 depth, 2 attitude
    Eigen::Vector3d z = Eigen::Vector3d::Zero();
  };

  // One DVL water-track ping waiting for the estimate of its step (the current estimate).
  struct WaterPing {
    int64_t valid_utime = 0;
    Eigen::Vector3d velocity_body_mps = Eigen::Vector3d::Zero();
  };

  void count(AidingResult r, int32_t& accepted) {
    if (r == AidingResult::kAccepted)
      ++accepted;
    else
      ++rejected_updates_;
  }

  // The aided inertial navigation at one step: initialise from the attitude and depth
  // sensors, propagate with the new IMU samples, apply the aiding in time order, and
  // return the estimate for the tick before this one (as the ideal navigation does).
  std::optional<NavState> ains_step(const runtime::TickContext& ctx) {
    Ains& f = *ains_;
    for (const auto& m : dvl_->fresh()) {
      if (m.water_track_status == dvl_t::WATER_TRACK_VALID)
        water_track_.push_back({m.valid_utime,
                                {m.water_velocity_body_mps[0], m.water_velocity_body_mps[1],
                                 m.water_velocity_body_mps[2]}});
      bottom_lock_ = m.status == dvl_t::STATUS_BOTTOM_LOCK;
      if (bottom_lock_)
        pending_.push_back(
            {m.valid_utime,
             0,
             {m.velocity_body_mps[0], m.velocity_body_mps[1], m.velocity_body_mps[2]}});
    }
    for (const auto& m : depth_sensor_->fresh())
      if (m.status == depth_sensor_t::STATUS_VALID)
        pending_.push_back({m.valid_utime, 1, {m.depth_m, 0.0, 0.0}});
    for (const auto& m : attitude_->fresh())
      if (m.status == attitude_sensor_t::STATUS_VALID)
        pending_.push_back({m.valid_utime, 2, {m.roll_rad, m.pitch_rad, m.heading_rad}});
    std::stable_sort(pending_.begin(), pending_.end(), [](const Aiding& a, const Aiding& b) {
      return a.valid_utime < b.valid_utime;
    });
    if (!f.initialised() && !nav_lost_) {
      // The mission starts from the launch pose (a surface fix and alignment: the scenario's
      // start) at t = 0, so STATE_EST is there from tick 1 as with the ideal navigation; the
      // sensors correct it from their first readings on.
      const auto& st = scenario_.start;
      const Eigen::Vector3d euler(0.0, 0.0, st.heading_rad);
      const Eigen::Matrix3d r = math::rotation_body_to_ned(0.0, 0.0, st.heading_rad);
      f.initialise(0.0, Eigen::Vector3d(st.north_m, st.east_m, st.depth_m),
                   r * Eigen::Vector3d(st.speed_mps, 0.0, 0.0), euler, false);
      std::erase_if(pending_, [](const Aiding& a) { return a.valid_utime <= 0; });
    }
    if (f.initialised()) {
      for (const auto& m : imu_->fresh()) {
        if (m.status != imu_t::STATUS_VALID) continue;
        for (int i = 0; i < 2; ++i) {
          const double t_end = 1e-6 * static_cast<double>(m.sample_end_utime[i]);
          const double step = t_end - f.state().t_s;
          if (step <= 1e-7) continue;  // before the filter's time (the start, or repeated)
          apply_pending(f, m.sample_end_utime[i] - static_cast<int64_t>(std::llround(1e6 * step)));
          const Eigen::Vector3d w(m.angular_rate_radps[3 * i], m.angular_rate_radps[3 * i + 1],
                                  m.angular_rate_radps[3 * i + 2]);
          const Eigen::Vector3d a(m.specific_force_mps2[3 * i], m.specific_force_mps2[3 * i + 1],
                                  m.specific_force_mps2[3 * i + 2]);
          if (!f.propagate(w, a, step)) {
            ++imu_rejected_;
            if (step > cfg_.ains.max_imu_gap_s && !nav_lost_) {
              // Nothing to bridge the gap with: the solution is lost, STATE_EST stops (the
              // CAS's state_lost watchdog takes over).
              nav_lost_ = true;
              std::cerr << "gnc: t=" << ctx.t_s() << " s: IMU gap of " << step
                        << " s: aided inertial navigation lost, STATE_EST stops\n";
            }
          }
        }
      }
      apply_pending(f, static_cast<int64_t>(std::llround(1e6 * f.state().t_s)));
    }
    // Aiding waits for the IMU at most kMaxPending readings (an IMU outage): the oldest go.
    constexpr size_t kMaxPending = 500;
    if (nav_lost_) pending_.clear();
    if (pending_.size() > kMaxPending) {
      rejected_updates_ += static_cast<int32_t>(pending_.size() - kMaxPending);
      pending_.erase(pending_.begin(),
                     pending_.begin() + static_cast<std::ptrdiff_t>(pending_.size() - kMaxPending));
    }
    // The estimate at the filter's own time, the end of the last IMU sample: two ticks
    // before this step (the IMU's samples reach gnc one tick after the emulator saw the
    // truth), one tick older than the ideal navigation's. Not extrapolated: the error of
    // STATE_EST is the one NAV_STATUS's covariance describes.
    const int64_t ref_us = static_cast<int64_t>(std::llround(1e6 * f.state().t_s));
    const double age = 1e-6 * static_cast<double>(ctx.utime_us - ctx.tick_period_us - ref_us);
    const bool usable = f.initialised() && !nav_lost_ && age <= cfg_.ains.max_imu_gap_s;
    if (ctx.due(10.0)) publish_nav_status(f, ref_us, usable);
    if (!usable) {  // not started, lost, or the IMU stalled: say nothing
      water_track_.clear();
      return std::nullopt;
    }
    NavState e = f.nav_state(0.0);
    // The current: the filter's velocity over ground against the water track's.
    for (const WaterPing& w : water_track_)
      current_est_->update(1e-6 * static_cast<double>(w.valid_utime), e, w.velocity_body_mps,
                           dvl_position_body_m_);
    water_track_.clear();
    const CurrentEstimate c = current_est_->at(f.state().t_s);
    current_valid_ = c.valid;
    e.current_north_mps = c.north_mps;
    e.current_east_mps = c.east_mps;
    for (int i = 0; i < 4; ++i) e.fin_rad[i] = have_cmd_ ? last_cmd_.fin_rad[i] : 0.0;
    e.propeller_rps = have_cmd_ ? last_cmd_.propeller_rps : 0.0;
    e.t_s = ctx.t_s();
    e = nav_faults_.apply(faults(), ctx.utime_us, e);
    vehicle_state_t m{};
    msg_from_nav(e, m);
    est_.publish(m);
    return e;
  }

  // Applies the waiting aiding valid up to t_us (1 ms tolerance); refuses stale ones.
  void apply_pending(Ains& f, int64_t t_us) {
    const int64_t now_us = static_cast<int64_t>(std::llround(1e6 * f.state().t_s));
    auto it = pending_.begin();
    for (; it != pending_.end() && it->valid_utime <= t_us + 1000; ++it) {
      if (it->valid_utime < now_us - 100000) {  // more than 0.1 s old: refused
        ++rejected_updates_;
        continue;
      }
      if (it->kind == 0) {
        const AidingResult r = f.update_dvl(it->z);
        if (r == AidingResult::kAccepted) last_dvl_s_ = f.state().t_s;
        count(r, dvl_updates_);
      }
      if (it->kind == 1) count(f.update_depth(it->z.x()), depth_updates_);
      if (it->kind == 2) count(f.update_attitude(it->z.x(), it->z.y(), it->z.z()), att_updates_);
      if (f.gate_resets() != reported_resets_) {  // a gate lockout resolved (ains.hpp)
        reported_resets_ = f.gate_resets();
        static const char* const kWhat[] = {"DVL", "depth", "attitude"};
        std::cerr << "gnc: t=" << f.state().t_s << " s: ains: " << kWhat[it->kind]
                  << " refused by the gate for " << cfg_.ains.gate_lockout_s
                  << " s: the states it observes re-opened (gate reset " << reported_resets_
                  << ")\n";
      }
    }
    pending_.erase(pending_.begin(), it);
  }

  void publish_nav_status(const Ains& f, int64_t valid_us, bool usable) {
    nav_status_t s{};
    s.valid_utime = valid_us;
    s.initialised = usable ? 1 : 0;
    s.since_dvl_s = -1.0;
    if (!usable) {  // neutral: nothing estimated
      nav_status_->publish(s);
      return;
    }
    const AinsMatrix& p = f.covariance();
    for (int i = 0; i < 9; ++i)
      for (int j = 0; j < 9; ++j) s.covariance_pva[9 * i + j] = p(i, j);
    const AinsState& x = f.state();
    for (int k = 0; k < 3; ++k) {
      s.position_sigma_m[k] = std::sqrt(p(kPos + k, kPos + k));
      s.velocity_sigma_mps[k] = std::sqrt(p(kVel + k, kVel + k));
      s.attitude_sigma_rad[k] = std::sqrt(p(kAtt + k, kAtt + k));
      s.gyro_bias_radps[k] = x.gyro_bias_radps[k];
      s.accel_bias_mps2[k] = x.accel_bias_mps2[k];
    }
    s.dvl_scale_error = x.dvl_scale;
    s.heading_bias_rad = x.heading_bias_rad;
    s.depth_bias_m = x.depth_bias_m;
    s.bottom_lock = bottom_lock_ ? 1 : 0;
    s.since_dvl_s = last_dvl_s_ < 0.0 ? -1.0 : x.t_s - last_dvl_s_;
    s.dvl_updates = dvl_updates_;
    s.depth_updates = depth_updates_;
    s.attitude_updates = att_updates_;
    s.rejected_updates = rejected_updates_ + imu_rejected_;
    s.gate_resets = f.gate_resets();
    nav_status_->publish(s);
  }

  bool usable(const autopilot_ref_t& r, double t) {
    const bool finite = std::isfinite(r.roll_ref_rad) && std::isfinite(r.pitch_ref_rad) &&
                        std::isfinite(r.yaw_ref_rad) && std::isfinite(r.speed_ref_mps) &&
                        std::isfinite(r.depth_ref_m) && r.speed_ref_mps >= 0.0 &&
                        r.speed_ref_mps < 5.0;
    const bool fresh = t - 1e-6 * static_cast<double>(r.utime) <= cfg_.autopilot_ref_max_age_s;
    if ((!finite || !fresh) && !bad_ref_reported_) {
      std::cerr << "gnc: AUTOPILOT_REF "
                << (finite ? "older than autopilot_ref_max_age_s"
                           : "with non-finite or out-of-range fields")
                << " at t=" << t << " s: using gnc's own guidance until a good one arrives\n";
      bad_ref_reported_ = true;
    }
    if (finite && fresh) bad_ref_reported_ = false;
    return finite && fresh;
  }

  void print_gains() const {
    const auto& a = *autopilot_;
    std::cerr << "gnc: autopilot " << to_string(a.kind()) << ", u0 " << cfg_.u0_mps << " m/s\n"
              << "  torque LQ K (rows K M N; cols p q r phi theta psi):\n"
              << a.torque_gain() << "\n"
              << "  fin LQ K (rows top bottom port starboard):\n"
              << a.rudder_gain() << "\n"
              << "  integral-roll K:\n"
              << a.integral_gain() << "\n"
              << "  feedback-linearisation roll [kd kp]: " << a.fl_roll_gain().transpose() << "\n"
              << "  torque authority at u0 [N m]: " << a.torque_authority_nm().transpose() << "\n"
              << "  bottom follower [L_h L_theta L_q]: " << bf_->gains().l_h << " "
              << bf_->gains().l_theta << " " << bf_->gains().l_q << "\n"
              << "  depth controller [L_h L_theta L_q]: " << depth_->gains().l_h << " "
              << depth_->gains().l_theta << " " << depth_->gains().l_q << "\n";
  }

  bool no_cas_;
  NavigationMode mode_;
  runtime::Input<vehicle_state_t>* truth_ = nullptr;
  runtime::Input<imu_t>* imu_ = nullptr;
  runtime::Input<dvl_t>* dvl_ = nullptr;
  runtime::Input<depth_sensor_t>* depth_sensor_ = nullptr;
  runtime::Input<attitude_sensor_t>* attitude_ = nullptr;
  runtime::Output<nav_status_t>* nav_status_ = nullptr;
  std::optional<Ains> ains_;
  std::vector<Aiding> pending_;
  std::vector<WaterPing> water_track_;
  std::optional<CurrentEstimator> current_est_;
  Eigen::Vector3d dvl_position_body_m_ = Eigen::Vector3d::Zero();
  bool current_valid_ = false;
  bool bottom_lock_ = false, nav_lost_ = false;
  double last_dvl_s_ = -1.0;
  int reported_resets_ = 0;
  int32_t dvl_updates_ = 0, depth_updates_ = 0, att_updates_ = 0, rejected_updates_ = 0,
          imu_rejected_ = 0;
  runtime::Input<sonar_ranges_t>& sonar_;
  runtime::Input<autopilot_ref_t>* ref_ = nullptr;
  runtime::Output<vehicle_state_t>& est_;
  runtime::Output<actuator_cmd_t>& cmd_;
  runtime::Output<guidance_t>& guid_;
  config::Scenario scenario_;
  GncConfig cfg_;
  std::optional<Autopilot> autopilot_;
  std::optional<BottomFollower> bf_;
  std::optional<DepthController> depth_;
  std::optional<LosGuidance> los_;
  std::optional<IdealNavigation> nav_;
  NavigationFaults nav_faults_;
  double last_cas_min_depth_m_ = 0.0;
  std::optional<FrozenEstimateDetector> frozen_;
  bool frozen_reported_ = false;
  double speed_ref_ = 2.05;
  ActuatorDemand last_cmd_;
  bool have_cmd_ = false;
  bool bad_truth_reported_ = false, bad_ref_reported_ = false;
  int64_t ticks_ = 0;
  std::vector<ReferenceStep> steps_;  // the scenario's reference steps (autopilot test)
};

}  // namespace

std::unique_ptr<runtime::NodeBase> make_gnc_node(bool no_cas, NavigationMode navigation) {
  return std::make_unique<GncNode>(no_cas, navigation);
}

}  // namespace auvsil::gnc

namespace auvsil::gnc {

NavigationMode navigation_mode_from_args(int argc, char** argv) {
  std::string scenario, dir = config::default_config_dir();
  for (int i = 1; i + 1 < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--navigation")
      return std::string(argv[i + 1]) == "ains" ? NavigationMode::kAins : NavigationMode::kIdeal;
    if (a == "--scenario") scenario = argv[i + 1];
    if (a == "--config-dir") dir = argv[i + 1];
  }
  if (scenario.empty()) return NavigationMode::kIdeal;
  try {
    return navigation_mode_for(config::load_scenario(scenario), dir);
  } catch (const std::exception&) {
    return NavigationMode::kIdeal;  // configure() loads the scenario again and says what is wrong
  }
}

}  // namespace auvsil::gnc
