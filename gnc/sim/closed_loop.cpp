#include "auvsil/gnc/closed_loop.hpp"

#include <algorithm>
#include <cmath>

#include "auvsil/gnc/design_model.hpp"
#include "auvsil/math/rotation.hpp"

namespace auvsil::gnc {

NavState nav_from_plant(const plant::PlantState& s) {
  NavState n;
  const Eigen::Vector3d e = s.euler();
  n.t_s = s.t_s;
  n.north_m = s.pos_ned_m.x();
  n.east_m = s.pos_ned_m.y();
  n.depth_m = s.pos_ned_m.z();
  n.roll_rad = e.x();
  n.pitch_rad = e.y();
  n.yaw_rad = e.z();
  n.u_mps = s.nu(0);
  n.v_mps = s.nu(1);
  n.w_mps = s.nu(2);
  n.p_radps = s.nu(3);
  n.q_radps = s.nu(4);
  n.r_radps = s.nu(5);
  n.fin_rad = s.fin_rad;
  n.propeller_rps = s.propeller_rps;
  n.current_north_mps = s.current_ned_mps.x();
  n.current_east_mps = s.current_ned_mps.y();
  return n;
}

namespace {
Autopilot make_autopilot(const vehicle::VehicleParams& vp, const GncConfig& cfg, AutopilotKind kind) {
  const VehicleDesignData d = design_data_from_vehicle(vp, cfg.u0_mps);
  AutopilotConfig ac = cfg.autopilot;
  ac.kind = kind;
  ac.propeller_rps_per_mps = d.propeller_rps_per_mps;
  Autopilot ap(ac, d.params);
  ap.set_roll_model([vp](const NavState& s, double vdot) { return design_roll_rest(vp, s, vdot); });
  return ap;
}
}  // namespace

std::vector<SimSample> run_step_test(const vehicle::VehicleParams& vp, const GncConfig& cfg,
                                     AutopilotKind kind, const StepTestSpec& spec) {
  Autopilot ap = make_autopilot(vp, cfg, kind);
  plant::Plant pl(vp, 1);
  vehicle::Vector6d nu = vehicle::Vector6d::Zero();
  nu(0) = spec.speed_mps;
  plant::PlantState s0 = plant::make_state(Eigen::Vector3d(0, 0, 100), 0, 0, 0, nu);
  s0.propeller_rps = spec.speed_mps * ap.config().propeller_rps_per_mps;
  pl.reset(s0);
  const double dt = 0.02;
  std::vector<SimSample> out;
  const int n = static_cast<int>(std::round(spec.duration_s / dt));
  out.reserve(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double t = k * dt;
    NavState nav = nav_from_plant(pl.state());
    nav.t_s = t;
    AttitudeRef ref;
    ref.speed_mps = spec.speed_mps;
    ref.priority = spec.priority;
    ref.roll_rad = spec.roll_ref_rad;
    if (t >= spec.t_step_s) {
      ref.yaw_rad = spec.yaw_step_rad;
      ref.pitch_rad = spec.pitch_step_rad;
    }
    const ActuatorDemand cmd = ap.step(nav, ref, dt);
    out.push_back(
        {t, nav, ref, cmd, 0.0, -1, 0.0, ap.last_torque_nm(), ap.last_allocation().torque_nm});
    plant::ActuatorCommand pc;
    pc.fin_rad = cmd.fin_rad;
    pc.propeller_rps = cmd.propeller_rps;
    pl.advance(pc, dt);
  }
  return out;
}

StepMetrics step_metrics(const std::vector<SimSample>& run, const StepTestSpec& spec) {
  StepMetrics m;
  if (run.empty()) return m;
  const double t_end = run.back().t_s;
  int n_last = 0;
  for (const auto& s : run) {
    if (s.t_s >= spec.t_step_s)
      m.peak_roll_rad = std::max(m.peak_roll_rad, std::abs(s.nav.roll_rad));
    if (s.t_s >= t_end - 10.0) {
      m.steady_roll_rad += std::abs(s.nav.roll_rad - s.ref.roll_rad);
      m.steady_pitch_error_rad += std::abs(s.nav.pitch_rad - s.ref.pitch_rad);
      m.steady_yaw_error_rad += std::abs(math::wrap_pi(s.nav.yaw_rad - s.ref.yaw_rad));
      ++n_last;
    }
  }
  if (n_last > 0) {
    m.steady_roll_rad /= n_last;
    m.steady_pitch_error_rad /= n_last;
    m.steady_yaw_error_rad /= n_last;
  }
  // Settling: last time outside a 5 % band around the final reference.
  double last_out_pitch = spec.t_step_s, last_out_yaw = spec.t_step_s;
  const double band_p = 0.05 * std::abs(spec.pitch_step_rad),
               band_y = 0.05 * std::abs(spec.yaw_step_rad);
  for (const auto& s : run) {
    if (s.t_s < spec.t_step_s) continue;
    if (m.pitch_rise_s < 0 &&
        (s.nav.pitch_rad - 0.9 * spec.pitch_step_rad) * spec.pitch_step_rad >= 0)
      m.pitch_rise_s = s.t_s - spec.t_step_s;
    if (m.yaw_rise_s < 0 && (s.nav.yaw_rad - 0.9 * spec.yaw_step_rad) * spec.yaw_step_rad >= 0)
      m.yaw_rise_s = s.t_s - spec.t_step_s;
    if (std::abs(s.nav.pitch_rad - spec.pitch_step_rad) > band_p) last_out_pitch = s.t_s;
    if (std::abs(math::wrap_pi(s.nav.yaw_rad - spec.yaw_step_rad)) > band_y) last_out_yaw = s.t_s;
  }
  m.pitch_settling_s = last_out_pitch >= t_end - 1e-9 ? -1.0 : last_out_pitch - spec.t_step_s;
  m.yaw_settling_s = last_out_yaw >= t_end - 1e-9 ? -1.0 : last_out_yaw - spec.t_step_s;
  return m;
}

std::vector<SimSample> run_los(const vehicle::VehicleParams& vp, const GncConfig& cfg,
                               const LosRunSpec& spec) {
  Autopilot ap = make_autopilot(vp, cfg, cfg.autopilot.kind);
  LosConfig lc = cfg.los;
  lc.integral = spec.integral;
  LosGuidance los(lc, spec.start_n, spec.start_e, spec.waypoints);
  plant::Plant pl(vp, 1);
  vehicle::Vector6d nu = vehicle::Vector6d::Zero();
  nu(0) = cfg.speed_ref_mps;
  plant::PlantState s0 = plant::make_state(
      Eigen::Vector3d(spec.start_n, spec.start_e, spec.depth_m), 0, 0, spec.heading_rad, nu);
  s0.propeller_rps = cfg.speed_ref_mps * ap.config().propeller_rps_per_mps;
  s0.current_ned_mps = Eigen::Vector3d(spec.current_n_mps, spec.current_e_mps, 0.0);
  pl.reset(s0);
  pl.set_mean_current(spec.current_n_mps, spec.current_e_mps);
  const double dt = 0.02;
  std::vector<SimSample> out;
  DepthController depth(design_outer_loop(ap.pitch_loop(), cfg.u0_mps, cfg.depth_design),
                        cfg.autopilot.pitch_limit_rad);
  for (int k = 0; k * dt <= spec.max_time_s; ++k) {
    const double t = k * dt;
    NavState nav = nav_from_plant(pl.state());
    nav.t_s = t;
    const LosOutput g = los.update(nav.north_m, nav.east_m, nav.yaw_rad, dt);
    if (g.mission_complete) break;
    AttitudeRef ref;
    ref.speed_mps = cfg.speed_ref_mps;
    ref.priority = cfg.priority;
    ref.yaw_rad = g.yaw_ref_rad;
    ref.pitch_rad = depth.pitch_ref(nav, spec.depth_m);
    const ActuatorDemand cmd = ap.step(nav, ref, dt);
    out.push_back({t, nav, ref, cmd, g.cross_track_m, g.waypoint_index, g.along_track_m,
                   ap.last_torque_nm(), ap.last_allocation().torque_nm});
    plant::ActuatorCommand pc;
    pc.fin_rad = cmd.fin_rad;
    pc.propeller_rps = cmd.propeller_rps;
    pl.advance(pc, dt);
  }
  return out;
}

}  // namespace auvsil::gnc
