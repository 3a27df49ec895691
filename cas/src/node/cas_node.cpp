// auvsil_cas: the collision avoidance node. Wires GUIDANCE, SONAR_RANGES and STATE_EST to
// the pure CAS library (auvsil/cas/cas.hpp) and publishes AUTOPILOT_REF and CAS_STATUS at
// 10 Hz. Parameters: <config-dir>/cas/cas.yaml, then the scenario's `cas` block.
#include <cstdio>
#include <deque>
#include <filesystem>
#include <limits>

#include <yaml-cpp/yaml.h>
#include <memory>
#include <numbers>
#include <optional>

#include "auvsil/autopilot_ref_t.hpp"
#include "auvsil/cas/cas.hpp"
#include "auvsil/cas/cas_node.hpp"
#include "auvsil/cas/params_yaml.hpp"
#include "auvsil/cas_status_t.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/guidance_t.hpp"
#include "auvsil/runtime/node.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/vehicle/params_yaml.hpp"
#include "auvsil/vehicle/sonar_mounts.hpp"
#include "auvsil/vehicle_state_t.hpp"
#include "lcm_convert.hpp"

namespace {

using namespace auvsil;
using cas::to_frame;
using cas::to_guidance;
using cas::to_state;
using runtime::Need;

class CasNode : public runtime::NodeBase {
 public:
  CasNode()
      : NodeBase("cas", 10.0,
                 "collision avoidance (thesis ch. 10): reflexive avoidance, depth limit, edge "
                 "follower, ice detection; overrides gnc's guidance for its autopilot") {
    guidance_ = &add_input<guidance_t>("GUIDANCE", 10.0, Need::kRequired,
                                       "LOS heading and bottom-follower pitch to pass or override");
    sonar_ =
        &add_input<sonar_ranges_t>("SONAR_RANGES", 10.0, Need::kRequired,
                                   "altimeters, side-scan and FLS ranges: triggers, edge, ice");
    state_ = &add_input<vehicle_state_t>("STATE_EST", 50.0, Need::kRequired,
                                         "position and attitude for the sonar geometry");
    ref_ = &add_output<autopilot_ref_t>("AUTOPILOT_REF", 10.0,
                                        "final yaw/pitch/depth references, min depth, priority");
    status_ = &add_output<cas_status_t>("CAS_STATUS", 10.0,
                                        "mode, reason, side, ice depth, min depth, counters");
  }

  std::vector<std::pair<std::string, std::string>> options() const override {
    return {{"--cas-config FILE", "CAS parameter file (default <config-dir>/cas/cas.yaml)"},
            {"--disable", "pass guidance through (as cas.enabled: false)"}};
  }

  void configure(const std::map<std::string, std::string>& args) override {
    const auto get = [&](const std::string& k) {
      auto it = args.find(k);
      return it == args.end() ? std::string() : it->second;
    };
    std::string config_dir = get("config_dir");
    if (config_dir.empty()) config_dir = config::default_config_dir();
    std::string file = get("cas-config");
    if (file.empty()) file = (std::filesystem::path(config_dir) / "cas" / "cas.yaml").string();
    const std::string scenario = get("scenario");
    std::optional<config::Scenario> sc;
    if (!scenario.empty()) sc = config::load_scenario(scenario);  // validates the whole file
    const auto block = [&](const char* name) {
      YAML::Node over;
      if (sc) {
        if (auto b = sc->block(name)) over = b->yaml();
      }
      return over;
    };
    try {
      cas::CasParams p = cas::load_params(file, scenario);
      // The FLS mount point and beam width are the sonar emulator's own figures
      // (config/sensors/sonar.yaml and the scenario's sonar block), so the geometry matches.
      const vehicle::SonarMounts m =
          vehicle::load_sonar_mounts(config_dir + "/sensors/sonar.yaml", block("sonar"));
      for (int i = 0; i < 3; ++i) p.fls_mount_body_m[i] = m.fls_body_m[i];
      p.fls_beam_across_rad = m.fls_beam_across_rad;
      // The edge follower's yaw model (law 10.3.1 designed as 7.1.2-7.1.7 with yaw) comes from
      // gnc's design model, the one model the controllers are designed on (linearised at its
      // design point, thesis 5.1): J = I_z - N_rdot, damping -N_ur |u0|.
      const vehicle::DesignModel d =
          vehicle::load_design_model(vehicle::design_model_path(config_dir), block("design_model"));
      const vehicle::LinearisedRotation lin = vehicle::linearise_rotation(d.params, d.u0_mps);
      p.yaw_inertia_kgm2 = lin.mass(2, 2);
      p.yaw_damping_nms = lin.damping(2, 2);
      p.validate();
      if (get("disable") == "true") p.enabled = false;
      cas_ = std::make_unique<cas::CollisionAvoidance>(p);
    } catch (const cas::ParamError& e) {
      throw runtime::ConfigError(e.what());
    }
  }

  void step(const runtime::TickContext& ctx) override {
    if (!cas_) cas_ = std::make_unique<cas::CollisionAvoidance>(cas::CasParams{});
    const cas::VehicleState s = state_->has() ? to_state(state_->latest()) : bad_state();
    const cas::GuidanceInput g =
        guidance_->has() ? to_guidance(guidance_->latest()) : bad_guidance();
    for (const auto& m : state_->fresh()) {
      history_.push_back(m);
      if (history_.size() > 25) history_.pop_front();
    }
    std::optional<cas::SonarFrame> frame;
    std::optional<cas::VehicleState> pose;
    if (sonar_->has()) {
      frame = to_frame(sonar_->latest());
      // The state stamped like the sonar frame: both come from the same plant tick.
      for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
        if (it->utime <= frame->utime_us) {
          pose = to_state(*it);
          break;
        }
      }
    }
    const cas::CasOutput out = cas_->step(ctx.utime_us, s, g, frame, pose ? &*pose : nullptr);

    autopilot_ref_t r{};
    r.roll_ref_rad = out.ref.roll_ref_rad;
    r.pitch_ref_rad = out.ref.pitch_ref_rad;
    r.yaw_ref_rad = out.ref.yaw_ref_rad;
    r.vertical_mode = static_cast<int8_t>(out.ref.vertical);
    r.depth_ref_m = out.ref.depth_ref_m;
    r.min_depth_m = out.ref.min_depth_m;
    r.speed_ref_mps = out.ref.speed_ref_mps;
    r.priority = static_cast<int8_t>(out.ref.priority);
    r.skip_waypoint_number = out.ref.skip_waypoint_index + 1;  // -1 (none) -> 0
    r.abort_mission = out.ref.abort_mission ? 1 : 0;
    ref_->publish(r);

    const cas::CasStatus& st = out.status;
    cas_status_t m{};
    m.mode = static_cast<int8_t>(st.mode);
    m.mode_name = cas::mode_name(st.mode);
    m.reason = st.reason;
    m.reflexive_phase = st.reflexive_phase;
    m.trigger = static_cast<int8_t>(st.trigger);
    m.side = static_cast<int8_t>(st.side);
    m.ice_detected = st.ice_detected ? 1 : 0;
    m.ice_depth_m = st.ice_depth_m;
    m.min_depth_m = st.min_depth_m;
    m.critical_distance_m = st.critical_distance_m;
    m.closest_range_m = st.closest_range_m;
    m.reflexive_count = st.reflexive_count;
    m.edge_follow_count = st.edge_follow_count;
    m.skipped_waypoint = st.skipped_waypoint;
    m.sonar_valid = st.sonar_valid ? 1 : 0;
    m.input_faults = st.input_faults;
    m.reaction = st.reaction;
    m.rejected_inputs = st.rejected_inputs;
    m.progress_stage = st.progress_stage;
    m.progress_escalations = st.progress_escalations;
    m.progress_reason = st.progress_reason;
    m.progress_stall_s = st.progress_stall_s;
    m.progress_winding_turns = st.progress_winding_turns;
    if (st.reaction != last_reaction_) {
      std::fprintf(stderr, "[cas] t=%.2f s: fail-safe reaction '%s' (input faults '%s'): %s\n",
                   ctx.t_s(), st.reaction.c_str(), st.input_faults.c_str(), st.reason.c_str());
      last_reaction_ = st.reaction;
    }
    if (st.progress_escalations != last_escalations_) {
      std::fprintf(stderr, "[cas] t=%.2f s: progress stage %d: %s\n", ctx.t_s(),
                   static_cast<int>(st.progress_stage), st.progress_reason.c_str());
      last_escalations_ = st.progress_escalations;
    }
    status_->publish(m);
  }

 private:
  static cas::VehicleState bad_state() {
    cas::VehicleState s;
    s.north_m = std::numeric_limits<double>::quiet_NaN();
    return s;
  }
  static cas::GuidanceInput bad_guidance() {
    cas::GuidanceInput g;
    g.yaw_ref_rad = std::numeric_limits<double>::quiet_NaN();
    return g;
  }

  runtime::Input<guidance_t>* guidance_;
  runtime::Input<sonar_ranges_t>* sonar_;
  runtime::Input<vehicle_state_t>* state_;
  std::deque<vehicle_state_t> history_;  // recent STATE_EST, for the sonar frame's pose
  runtime::Output<autopilot_ref_t>* ref_;
  runtime::Output<cas_status_t>* status_;
  std::unique_ptr<cas::CollisionAvoidance> cas_;
  std::string last_reaction_;
  int32_t last_escalations_ = 0;
};

}  // namespace

namespace auvsil::cas {
std::unique_ptr<runtime::NodeBase> make_cas_node() {
  return std::make_unique<CasNode>();
}
}  // namespace auvsil::cas
