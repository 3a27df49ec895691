#include "auvsil/gnc/closed_loop_bf.hpp"

#include <algorithm>
#include <cmath>

#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/design_model.hpp"

namespace auvsil::gnc {

AltimeterReading altimeter_reading(const sensors::SonarReadings& r, double t_s) {
  using sensors::ReturnKind;
  AltimeterReading a;
  a.t_s = t_s;
  a.max_range_m = r.max_range_m;
  a.vertical_valid = r.vertical_altimeter.kind == ReturnKind::kBottom;
  a.vertical_no_return = r.vertical_altimeter.kind == ReturnKind::kNone;
  a.vertical_m = r.vertical_altimeter.range_m;
  a.forward_valid = r.forward_altimeter.kind == ReturnKind::kBottom;
  a.forward_m = r.forward_altimeter.range_m;
  if (r.fls_configuration == sensors::FlsConfiguration::kVertical) {
    const int c = sensors::kFlsBeams / 2;
    a.fls_valid = r.fls[c].kind == ReturnKind::kBottom;
    a.fls_m = r.fls[c].range_m;
    a.fls_elevation_rad = r.fls_beam_angle_rad[c];
  }
  return a;
}

world::AscGrid rugged_profile_grid(double base_depth_m) {
  world::AscGrid g;
  g.cell_m = 5.0;
  g.ncols = 21;   // east -50 .. 50
  g.nrows = 320;  // north -100 .. 1500
  g.xll_east_m = -52.5;
  g.yll_north_m = -100.0;
  g.data.resize(static_cast<size_t>(g.ncols) * g.nrows);
  auto ramp = [](double x, double x0, double x1) {
    return std::clamp((x - x0) / (x1 - x0), 0.0, 1.0);
  };
  for (int r = 0; r < g.nrows; ++r) {
    const double n = g.yll_north_m + (g.nrows - 1 - r + 0.5) * g.cell_m;  // row 0 northernmost
    double h = 0.0;                                            // height above the base floor
    h += 35.0 * ramp(n, 250, 285) - 35.0 * ramp(n, 380, 430);  // ridge, 45 deg up
    h += 85.0 * ramp(n, 600, 640) - 45.0 * ramp(n, 760, 820);  // steep cliff (~65 deg)
    h += 12.0 * std::sin(n / 23.0) * ramp(n, 850, 900) * (1.0 - ramp(n, 940, 990));  // hummocks
    h += 55.0 * ramp(n, 1000, 1030) - 65.0 * ramp(n, 1120, 1180);  // a second wall (~60 deg)
    for (int c = 0; c < g.ncols; ++c)
      g.data[static_cast<size_t>(r) * g.ncols + c] = -base_depth_m + h;
  }
  return g;
}

std::vector<BottomFollowSample> run_bottom_follow(const vehicle::VehicleParams& vp,
                                                  const GncConfig& cfg, const world::World& w,
                                                  const BottomFollowRunSpec& spec) {
  const VehicleDesignData d = design_data_from_vehicle(vp, cfg.u0_mps);
  AutopilotConfig ac = cfg.autopilot;
  ac.propeller_rps_per_mps = d.propeller_rps_per_mps;
  Autopilot ap(ac, d.params);
  BottomFollowerConfig bc = cfg.bottom_follower;
  bc.use_fls = spec.use_fls;
  BottomFollower bf(bc, design_outer_loop(ap.pitch_loop(), cfg.u0_mps, cfg.bottom_follower_design));
  DepthController dc(design_outer_loop(ap.pitch_loop(), cfg.u0_mps, cfg.depth_design),
                     cfg.autopilot.pitch_limit_rad);
  LosGuidance los(cfg.los, spec.start_n, spec.start_e,
                  {{spec.end_n, spec.start_e, spec.altitude_ref_m}});
  const sensors::SonarModel sonar(sensors::SonarConfig::thesis_default());
  plant::Plant pl(vp, 1);
  vehicle::Vector6d nu = vehicle::Vector6d::Zero();
  nu(0) = cfg.speed_ref_mps;
  plant::PlantState s0 = plant::make_state(
      Eigen::Vector3d(spec.start_n, spec.start_e, spec.start_depth_m), 0, 0, 0, nu);
  s0.propeller_rps = cfg.speed_ref_mps * d.propeller_rps_per_mps;
  pl.reset(s0);
  const double dt = 0.02;
  std::vector<BottomFollowSample> out;
  for (int k = 0; k * dt <= spec.max_time_s; ++k) {
    const double t = k * dt;
    NavState nav = nav_from_plant(pl.state());
    nav.t_s = t;
    if (k % 5 == 0) {  // sonar at 10 Hz
      sensors::Pose pose{nav.north_m,  nav.east_m,    nav.depth_m,
                         nav.roll_rad, nav.pitch_rad, nav.yaw_rad};
      bf.measure(altimeter_reading(sonar.measure(w, pose), t), nav);
    }
    const LosOutput g = los.update(nav.north_m, nav.east_m, nav.yaw_rad, dt);
    if (g.mission_complete) break;
    VerticalRequest vr;
    vr.altitude_ref_m = spec.altitude_ref_m;
    vr.min_depth_m = spec.min_depth_m;
    const VerticalOutput vo = vertical_pitch_ref(vr, nav, bf, dc, t, cfg.autopilot.pitch_limit_rad);
    AttitudeRef ref;
    ref.speed_mps = cfg.speed_ref_mps;
    ref.priority = cfg.priority;
    ref.yaw_rad = g.yaw_ref_rad;
    ref.pitch_rad = vo.pitch_ref_rad;
    const ActuatorDemand cmd = ap.step(nav, ref, dt);
    const Eigen::Vector3d pos(nav.north_m, nav.east_m, nav.depth_m);
    const double bottom = w.bottom_depth_m(nav.north_m, nav.east_m);
    out.push_back({t, nav.north_m, nav.depth_m, nav.pitch_rad, vo.pitch_ref_rad, bottom,
                   w.least_distance(pos).distance_m, bottom - nav.depth_m, bf.feedforward_rad()});
    if (bottom - nav.depth_m < 0.0) break;  // collided
    plant::ActuatorCommand pc;
    pc.fin_rad = cmd.fin_rad;
    pc.propeller_rps = cmd.propeller_rps;
    pl.advance(pc, dt);
  }
  return out;
}

}  // namespace auvsil::gnc
