// auvsil_gnc: navigation (ideal), LOS guidance, bottom follower, depth control
// and the autopilots (thesis chapters 5-7), wired to the bus at 50 Hz.
//
// Inputs:  STATE_TRUTH (50 Hz, required)  -> ideal navigation -> STATE_EST (50 Hz)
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
#include "auvsil/autopilot_ref_t.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/gnc_config.hpp"
#include "auvsil/gnc/gnc_node.hpp"
#include "auvsil/gnc/guidance.hpp"
#include "auvsil/gnc/navigation.hpp"
#include "auvsil/gnc/vehicle_adapter.hpp"
#include "auvsil/guidance_t.hpp"
#include "auvsil/math/rotation.hpp"
#include "auvsil/plant/params.hpp"
#include "auvsil/runtime/cli.hpp"
#include "auvsil/runtime/node.hpp"
#include "auvsil/sonar_ranges_t.hpp"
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
  m.current_north_mps = 0.0;  // no current estimator yet
  m.current_east_mps = 0.0;
}

// Bottom echoes by geometry (SONAR_RANGES carries no label): the vertical altimeter looks
// straight down, the forward one 45 deg down (table 4.1); an altimeter echo counts while
// its line of sight points at least kMinDepression below the horizon. The FLS centre beam
// counts when it looks down, or when the fan below it traces a bottom profile
// (fls_beam_sees_bottom): a rising slope ahead counts, ice above does not.
constexpr double kMinDepressionRad = 5.0 * std::numbers::pi / 180.0;
constexpr int kFlsCentreBeam = 22;  // of 45
// FLS fan profile: the beams are 15 deg wide across the fan, so on rugged ground a higher
// beam may echo off a slope to the side a little nearer than a lower one; only a clear
// overhang is taken as ice.
constexpr double kOverhangToleranceM = 5.0;

AltimeterReading reading_from_msg(const sonar_ranges_t& m, const NavState& est,
                                  double forward_depression_rad) {
  AltimeterReading r;
  const auto down = [&](double el) {
    return line_points_down(el, est.roll_rad, est.pitch_rad, kMinDepressionRad);
  };
  r.t_s = 1e-6 * static_cast<double>(m.utime);
  r.max_range_m = std::isfinite(m.max_range_m) && m.max_range_m > 0 ? m.max_range_m : 50.0;
  r.vertical_valid = m.vertical_altimeter_status == sonar_ranges_t::STATUS_VALID &&
                     std::isfinite(m.vertical_altimeter_m) && m.vertical_altimeter_m >= 0.0 &&
                     down(-0.5 * std::numbers::pi);
  r.vertical_no_return = m.vertical_altimeter_status == sonar_ranges_t::STATUS_NO_ECHO;
  r.vertical_m = m.vertical_altimeter_m;
  r.forward_valid = m.forward_altimeter_status == sonar_ranges_t::STATUS_VALID &&
                    std::isfinite(m.forward_altimeter_m) && m.forward_altimeter_m > 0.0 &&
                    (down(-forward_depression_rad) || r.vertical_valid);
  r.forward_m = m.forward_altimeter_m;
  if (m.fls_configuration == sonar_ranges_t::FLS_VERTICAL) {
    // The fan in the vertical plane along the heading (thesis eq. 4.3.3 for each beam).
    const Eigen::Matrix3d rbn =
        math::rotation_body_to_ned(est.roll_rad, est.pitch_rad, est.yaw_rad);
    const Eigen::Vector3d heading(std::cos(est.yaw_rad), std::sin(est.yaw_rad), 0.0);
    std::array<FanEcho, 45> fan{};
    for (int i = 0; i < 45; ++i) {
      const double el = m.fls_beam_angle_rad[i], range = m.fls_m[i];
      if (m.fls_status[i] != sonar_ranges_t::STATUS_VALID || !std::isfinite(range) ||
          range <= 0.0 || !std::isfinite(el) || std::fabs(el) >= 1.6)
        continue;
      const Eigen::Vector3d p = rbn * Eigen::Vector3d(std::cos(el), 0.0, -std::sin(el)) * range;
      fan[static_cast<size_t>(i)] = {true, p.dot(heading), -p.z()};
    }
    const int c = kFlsCentreBeam;
    r.fls_valid =
        fls_beam_sees_bottom(fan, c, kMinDepressionRad, kOverhangToleranceM, r.vertical_valid);
    r.fls_m = m.fls_m[c];
    r.fls_elevation_rad = m.fls_beam_angle_rad[c];
  }
  return r;
}

class GncNode : public runtime::NodeBase {
 public:
  explicit GncNode(bool no_cas)
      : NodeBase(
            "gnc", 50.0,
            "Navigation (ideal: STATE_EST from STATE_TRUTH, optional seeded noise), LOS waypoint "
            "guidance (thesis ch. 6), FLS-aided bottom follower (ch. 7), depth control (10.3) and "
            "the LQ / feedback-linearising autopilots with table 5.1 fin allocation (ch. 5). "
            "Ends the run with 'mission complete' at the last waypoint."),
        no_cas_(no_cas),
        truth_(add_input<vehicle_state_t>(
            "STATE_TRUTH", 50.0, Need::kRequired,
            "truth state; republished as STATE_EST by the ideal navigation")),
        sonar_(add_input<sonar_ranges_t>(
            "SONAR_RANGES", 10.0, Need::kRequired,
            "vertical/forward altimeter and FLS centre beam for the bottom follower")),
        est_(add_output<vehicle_state_t>(
            "STATE_EST", 50.0, "navigation estimate (ideal: truth + configured noise/bias)")),
        cmd_(add_output<actuator_cmd_t>(
            "ACTUATOR_CMD", 50.0,
            "fin angles [rad] (top, bottom, port, starboard) and propeller [rev/s]")),
        guid_(add_output<guidance_t>(
            "GUIDANCE", 10.0, "LOS heading and bottom-follower pitch proposal, leg, errors")) {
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
    YAML::Node gnc_over, plant_over;
    if (auto b = scenario_.block("gnc")) gnc_over = b->yaml();
    if (auto b = scenario_.block("plant")) plant_over = b->yaml();
    cfg_ = load_gnc_config(dir + "/gnc/gnc.yaml", gnc_over);
    const plant::VehicleParams vp =
        plant::load_vehicle(dir + "/vehicle/hugin1000.yaml", plant_over);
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
          [vp](const NavState& s, double vdot) { return plant_roll_rest(vp, s, vdot); });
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
    frozen_.emplace(cfg_.nav_frozen_s, 0.3);
    if (args.count("print-gains")) print_gains();
  }

  faults::Owner fault_owner() const override { return faults::Owner::kGnc; }

  void step(const runtime::TickContext& ctx) override {
    const double t = ctx.t_s();
    const double dt = ctx.dt_s() > 0 ? ctx.dt_s() : 0.02;
    // ---- navigation
    std::optional<NavState> est;
    if (truth_.has() && finite_truth(truth_.latest())) {
      NavState e = nav_->estimate(nav_from_msg(truth_.latest()));
      e.t_s = t;
      e = nav_faults_.apply(faults(), ctx.utime_us, e);
      est = e;
      vehicle_state_t m{};
      msg_from_nav(e, m);
      est_.publish(m);
      bad_truth_reported_ = false;
    } else if (truth_.has() && !bad_truth_reported_) {
      std::cerr << "gnc: STATE_TRUTH with non-finite or absurd fields at t=" << t
                << " s: holding the last actuator demand\n";
      bad_truth_reported_ = true;
    }
    // ---- sonar -> bottom follower (each new sample once)
    if (est) {
      for (const auto& m : sonar_.fresh())
        bf_->measure(
            reading_from_msg(m, *est, cfg_.bottom_follower.forward_altimeter_depression_rad), *est);
    }
    // ---- guidance
    LosOutput g = los_->last();
    const bool steps = !scenario_.reference_steps.empty();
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
    if (est) g = los_->update(est->north_m, est->east_m, est->yaw_rad, dt);
    VerticalRequest own;
    own.mode = VerticalMode::kAltitude;
    own.altitude_ref_m = g.waypoint_index >= 0 ? g.altitude_ref_m : 20.0;
    // Without a usable AUTOPILOT_REF gnc flies its own guidance, but never above the last
    // depth limit the CAS gave (the ice it saw is still there).
    own.min_depth_m = last_cas_min_depth_m_;
    // ---- references
    AttitudeRef ref;
    ref.speed_mps = speed_ref_;
    ref.priority = cfg_.priority;
    ref.yaw_rad = g.yaw_ref_rad;
    VerticalRequest vreq = own;
    if (steps) {
      // Thesis autopilot test: the references are the scenario's steps (guidance and CAS bypassed).
      ref.yaw_rad = scenario_.start.heading_rad;
      ref.pitch_rad = 0.0;
      ref.roll_rad = 0.0;
      for (const auto& s : scenario_.reference_steps)
        if (t >= s.t_s)
          ref.yaw_rad = s.yaw_rad, ref.pitch_rad = s.pitch_rad, ref.roll_rad = s.roll_rad;
      vreq.mode = VerticalMode::kPitch;
      vreq.pitch_ref_rad = ref.pitch_rad;
    } else if (ref_ok) {
      const autopilot_ref_t& r = ref_->latest();
      ref.roll_rad = r.roll_ref_rad;
      ref.yaw_rad = r.yaw_ref_rad;
      ref.speed_mps = r.speed_ref_mps;
      ref.priority =
          r.priority == autopilot_ref_t::PRIORITY_PITCH_YAW ? Priority::kPitchYaw : Priority::kRoll;
      vreq.mode = r.vertical_mode == autopilot_ref_t::VERTICAL_PITCH   ? VerticalMode::kPitch
                  : r.vertical_mode == autopilot_ref_t::VERTICAL_DEPTH ? VerticalMode::kDepth
                                                                       : VerticalMode::kAltitude;
      vreq.pitch_ref_rad = r.pitch_ref_rad;
      vreq.depth_ref_m = r.depth_ref_m;
      vreq.min_depth_m = std::isfinite(r.min_depth_m) ? std::max(0.0, r.min_depth_m) : 0.0;
    }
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
    if (steps_ % 5 == 0) {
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
    ++steps_;
    if (!steps && g.mission_complete && !scenario_.waypoints.empty())
      request_end("mission complete");
  }

 private:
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
  runtime::Input<vehicle_state_t>& truth_;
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
  int64_t steps_ = 0;
};

}  // namespace

std::unique_ptr<runtime::NodeBase> make_gnc_node(bool no_cas) {
  return std::make_unique<GncNode>(no_cas);
}

}  // namespace auvsil::gnc
