// auvsil_cas_sim: in-process closed loop of the real libraries (plant, sonar emulator, LOS
// guidance, bottom follower, depth controller, autopilot, CAS) without the bus, for tuning
// the CAS on the chapter 11 scenarios. Not the acceptance (that runs the real processes
// through tools/sil.sh); gnc's composition of references is approximated here:
//   VERTICAL_ALTITUDE: min(bottom follower pitch, depth controller pitch to min_depth_m)
//   VERTICAL_PITCH: pitch_ref; VERTICAL_DEPTH: depth controller to depth_ref_m.
// usage: auvsil_cas_sim SCENARIO [--no-cas] [--config-dir DIR] [--trace S] [--csv FILE]
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "auvsil/cas/cas.hpp"
#include "auvsil/cas/lcm_convert.hpp"
#include "auvsil/cas/params_yaml.hpp"
#include "auvsil/config/scenario.hpp"
#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/closed_loop.hpp"
#include "auvsil/gnc/gnc_config.hpp"
#include "auvsil/gnc/guidance.hpp"
#include "auvsil/gnc/vehicle_adapter.hpp"
#include "auvsil/math/rotation.hpp"
#include "auvsil/plant/params.hpp"
#include "auvsil/plant/plant.hpp"
#include "auvsil/sensors/sonar.hpp"
#include "auvsil/sensors/sonar_config.hpp"
#include "auvsil/sonar_ranges_t.hpp"
#include "auvsil/world/scenario_world.hpp"

using namespace auvsil;

int main(int argc, char** argv) {
  if (argc < 2 || !std::strcmp(argv[1], "--help")) {
    std::printf("usage: %s SCENARIO [--no-cas] [--config-dir DIR] [--trace S] [--csv FILE]\n",
                argv[0]);
    return argc < 2 ? 2 : 0;
  }
  const std::string scenario_path = argv[1];
  bool no_cas = false;
  std::string config_dir = config::default_config_dir(), csv;
  double trace_s = 0.0;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--no-cas")
      no_cas = true;
    else if (a == "--config-dir" && i + 1 < argc)
      config_dir = argv[++i];
    else if (a == "--trace" && i + 1 < argc)
      trace_s = std::atof(argv[++i]);
    else if (a == "--csv" && i + 1 < argc)
      csv = argv[++i];
  }
  try {
    const config::Scenario sc = config::load_scenario(scenario_path);
    const world::World w = world::load_scenario_world(sc);
    const plant::VehicleParams vp = plant::load_vehicle(config_dir + "/vehicle/hugin1000.yaml");
    const gnc::GncConfig gc = gnc::load_gnc_config(config_dir + "/gnc/gnc.yaml");
    const sensors::SonarFileConfig sonar_cfg =
        sensors::load_sonar_config(config_dir + "/sensors/sonar.yaml");
    cas::CasParams cp = cas::load_params(config_dir + "/cas/cas.yaml", scenario_path);
    const auto& fm = sonar_cfg.sonar.fls.position_body_m;
    cp.fls_mount_body_m = {fm.x(), fm.y(), fm.z()};
    cp.fls_beam_across_rad = sonar_cfg.sonar.fls.beam_across_rad;
    if (no_cas) cp.enabled = false;
    cas::CollisionAvoidance ca(cp);
    const sensors::SonarModel sonar(sonar_cfg.sonar);

    const gnc::VehicleDesignData dd = gnc::design_data_from_vehicle(vp, gc.u0_mps);
    gnc::AutopilotConfig ac = gc.autopilot;
    ac.propeller_rps_per_mps = dd.propeller_rps_per_mps;
    gnc::Autopilot ap(ac, dd.params);
    ap.set_roll_model(
        [vp](const gnc::NavState& s, double vdot) { return gnc::plant_roll_rest(vp, s, vdot); });
    gnc::BottomFollower bf(gc.bottom_follower, gnc::design_outer_loop(ap.pitch_loop(), gc.u0_mps,
                                                                      gc.bottom_follower_design));
    gnc::DepthController dc(gnc::design_outer_loop(ap.pitch_loop(), gc.u0_mps, gc.depth_design),
                            gc.autopilot.pitch_limit_rad);
    std::vector<gnc::LosWaypoint> wps;
    for (const auto& wp : sc.waypoints) wps.push_back({wp.north_m, wp.east_m, wp.altitude_m});
    gnc::LosGuidance los(gc.los, sc.start.north_m, sc.start.east_m, wps);

    plant::Plant pl(vp, sc.seed);
    plant::Vector6d nu = plant::Vector6d::Zero();
    nu(0) = sc.start.speed_mps;
    plant::PlantState s0 =
        plant::make_state(Eigen::Vector3d(sc.start.north_m, sc.start.east_m, sc.start.depth_m), 0,
                          0, sc.start.heading_rad, nu);
    s0.propeller_rps = sc.start.speed_mps * ac.propeller_rps_per_mps;
    pl.reset(s0);
    pl.set_mean_current(sc.current.north_mps, sc.current.east_mps);

    std::ofstream out;
    if (!csv.empty()) {
      out.open(csv);
      out << "t,north,east,depth,pitch_deg,yaw_deg,roll_deg,mode,phase,clearance,min_depth,ice,"
             "altitude,bottom_depth\n";
    }
    const double dt = 0.02;
    cas::CasOutput co;
    gnc::LosOutput g{};
    double min_clear = 1e9, below_crit_s = 0.0, t = 0.0, next_trace = 0.0;
    bool collided = false, complete = false;
    std::map<std::string, double> mode_time, viol_time, min_clear_mode;
    bool in_viol = false;
    int last_mode = -1;
    const int steps = static_cast<int>(sc.max_time_s / dt);
    for (int k = 0; k < steps; ++k) {
      t = k * dt;
      gnc::NavState nav = gnc::nav_from_plant(pl.state());
      nav.t_s = t;
      g = los.update(nav.north_m, nav.east_m, nav.yaw_rad, dt);
      if (g.mission_complete) {
        complete = true;
        break;
      }
      if (k % 5 == 0) {  // 10 Hz: sonar, bottom follower measurement, CAS
        sensors::Pose pose{nav.north_m,  nav.east_m,    nav.depth_m,
                           nav.roll_rad, nav.pitch_rad, nav.yaw_rad};
        const sensors::SonarReadings rd = sonar.measure(w, pose);
        sonar_ranges_t msg{};
        sensors::to_message(rd, msg);
        msg.utime = static_cast<int64_t>(std::llround(t * 1e6));
        gnc::AltimeterReading ar;
        ar.t_s = t;
        ar.max_range_m = msg.max_range_m;
        ar.vertical_valid = msg.vertical_altimeter_status > 0;
        ar.vertical_no_return = msg.vertical_altimeter_status == 0;
        ar.vertical_m = msg.vertical_altimeter_m;
        ar.forward_valid = msg.forward_altimeter_status > 0;
        ar.forward_m = msg.forward_altimeter_m;
        ar.fls_valid = msg.fls_status[22] > 0;
        ar.fls_m = msg.fls_m[22];
        ar.fls_elevation_rad = msg.fls_beam_angle_rad[22];
        bf.measure(ar, nav);
        cas::VehicleState vs;
        vs.utime_us = msg.utime;
        vs.north_m = nav.north_m;
        vs.east_m = nav.east_m;
        vs.depth_m = nav.depth_m;
        vs.roll_rad = nav.roll_rad;
        vs.pitch_rad = nav.pitch_rad;
        vs.yaw_rad = nav.yaw_rad;
        vs.u_mps = nav.u_mps;
        vs.q_radps = nav.q_radps;
        vs.r_radps = nav.r_radps;
        cas::GuidanceInput gi;
        gi.waypoint_index = g.waypoint_index;
        gi.n_waypoints = static_cast<int>(wps.size());
        gi.leg_start_north_m = g.leg_start_north_m;
        gi.leg_start_east_m = g.leg_start_east_m;
        gi.leg_end_north_m = g.leg_end_north_m;
        gi.leg_end_east_m = g.leg_end_east_m;
        gi.along_track_m = g.along_track_m;
        gi.cross_track_m = g.cross_track_m;
        gi.distance_to_waypoint_m = g.distance_to_waypoint_m;
        gi.yaw_ref_rad = g.yaw_ref_rad;
        gi.pitch_ref_rad = bf.pitch_ref(nav, g.altitude_ref_m, t);
        gi.altitude_ref_m = g.altitude_ref_m;
        gi.altitude_m = bf.has_altitude() ? bf.altitude_m() : -1.0;
        gi.speed_ref_mps = gc.speed_ref_mps;
        // The CAS sees the frame of the previous sonar step (one 10 Hz period of latency).
        co = ca.step(msg.utime + 100'000, vs, gi, cas::to_frame(msg));
        const std::string mn = cas::mode_name(co.status.mode);
        if (static_cast<int>(co.status.mode) != last_mode) {
          std::printf("t=%7.1f n=%7.1f e=%7.1f z=%6.1f -> %-11s %s\n", t, nav.north_m, nav.east_m,
                      nav.depth_m, mn.c_str(), co.status.reason.c_str());
          last_mode = static_cast<int>(co.status.mode);
        }
      }
      mode_time[cas::mode_name(co.status.mode)] += dt;
      gnc::AttitudeRef ref;
      ref.speed_mps = co.ref.speed_ref_mps > 0 ? co.ref.speed_ref_mps : gc.speed_ref_mps;
      ref.priority = co.ref.priority == cas::Priority::kPitchYaw ? gnc::Priority::kPitchYaw
                                                                 : gnc::Priority::kRoll;
      ref.yaw_rad = co.ref.yaw_ref_rad;
      switch (co.ref.vertical) {
        case cas::Vertical::kAltitude:
          ref.pitch_rad = std::min(bf.pitch_ref(nav, g.altitude_ref_m, t),
                                   dc.pitch_ref(nav, co.ref.min_depth_m));
          break;
        case cas::Vertical::kPitch:
          ref.pitch_rad = co.ref.pitch_ref_rad;
          break;
        case cas::Vertical::kDepth:
          ref.pitch_rad = dc.pitch_ref(nav, co.ref.depth_ref_m);
          break;
      }
      const gnc::ActuatorDemand cmd = ap.step(nav, ref, dt);
      plant::ActuatorCommand pc;
      pc.fin_rad = cmd.fin_rad;
      pc.propeller_rps = cmd.propeller_rps;
      pl.advance(pc, dt);
      // Clearance of a 4.5 m x 0.375 m capsule hull.
      const Eigen::Matrix3d R = pl.state().R_nb();
      const Eigen::Vector3d c = pl.state().pos_ned_m;
      const double clear = w.least_distance_segment(c + R * Eigen::Vector3d(2.25, 0, 0),
                                                    c - R * Eigen::Vector3d(2.25, 0, 0), 0.01)
                               .distance_m -
                           0.375;
      min_clear = std::min(min_clear, clear);
      if (clear < cp.critical_distance_m) {
        below_crit_s += dt;
        viol_time[cas::mode_name(co.status.mode)] += dt;
        if (!in_viol) {
          const Eigen::Vector3d e = pl.state().euler();
          std::printf(
              "t=%7.1f violation starts n=%.1f e=%.1f z=%.1f clr=%.2f mode=%s ph%d pitch=%.1f "
              "yaw=%.1f\n",
              t, c.x(), c.y(), c.z(), clear, cas::mode_name(co.status.mode),
              co.status.reflexive_phase, e.y() * 57.3, e.z() * 57.3);
        }
        in_viol = true;
      } else {
        in_viol = false;
      }
      {
        const std::string mn = cas::mode_name(co.status.mode);
        auto it = min_clear_mode.find(mn);
        if (it == min_clear_mode.end() || clear < it->second) min_clear_mode[mn] = clear;
      }
      if (clear <= 0.0) {
        collided = true;
        std::printf("t=%7.1f COLLISION at n=%.1f e=%.1f z=%.1f\n", t, c.x(), c.y(), c.z());
        break;
      }
      if (out.is_open() && k % 5 == 0) {
        const Eigen::Vector3d e = pl.state().euler();
        out << t << "," << c.x() << "," << c.y() << "," << c.z() << "," << e.y() * 57.2958 << ","
            << e.z() * 57.2958 << "," << e.x() * 57.2958 << "," << static_cast<int>(co.status.mode)
            << "," << static_cast<int>(co.status.reflexive_phase) << "," << clear << ","
            << co.ref.min_depth_m << "," << co.status.ice_depth_m << ","
            << (bf.has_altitude() ? bf.altitude_m() : -1) << "," << w.bottom_depth_m(c.x(), c.y())
            << "\n";
      }
      if (trace_s > 0 && t >= next_trace) {
        const Eigen::Vector3d e = pl.state().euler();
        std::printf(
            "  t=%7.1f n=%7.1f e=%7.1f z=%6.1f th=%5.1f psi=%6.1f phi=%5.1f clr=%5.1f %s ph%d "
            "min_d=%.1f\n",
            t, c.x(), c.y(), c.z(), e.y() * 57.3, e.z() * 57.3, e.x() * 57.3, clear,
            cas::mode_name(co.status.mode), co.status.reflexive_phase, co.ref.min_depth_m);
        next_trace = t + trace_s;
      }
    }
    std::printf(
        "RESULT %s cas=%s completed=%d collided=%d min_clearance=%.2f critical_violation_s=%.1f "
        "t=%.1f "
        "reflexive=%d edge=%d ice_detected=%d ice_depth=%.2f\n",
        sc.name.c_str(), cp.enabled ? "on" : "off", complete, collided, min_clear, below_crit_s, t,
        co.status.reflexive_count, co.status.edge_follow_count, co.status.ice_detected,
        co.status.ice_depth_m);
    for (const auto& [m, s] : mode_time)
      std::printf("  mode %-11s %7.1f s  violation %5.1f s  min clearance %6.2f\n", m.c_str(), s,
                  viol_time[m], min_clear_mode.count(m) ? min_clear_mode[m] : -1.0);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "auvsil_cas_sim: %s\n", e.what());
    return 1;
  }
  return 0;
}
