// auvsil_gnc_sim: the thesis's autopilot test (ch. 5) for each autopilot, in
// process (plant library + gnc library, no bus). Writes one CSV per run and
// prints the autopilot table. Used by tools/auvsil/autopilot_figures.py.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "auvsil/config/scenario.hpp"
#include "auvsil/gnc/closed_loop.hpp"
#include "auvsil/vehicle/params_yaml.hpp"

using namespace auvsil;

int main(int argc, char** argv) {
  std::string config_dir = config::default_config_dir();
  std::string out_dir = ".";
  double duration = 80.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "auvsil_gnc_sim: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--config-dir")
      config_dir = next();
    else if (a == "--out")
      out_dir = next();
    else if (a == "--duration-s")
      duration = std::stod(next());
    else if (a == "--help") {
      std::cout << "usage: auvsil_gnc_sim [--config-dir DIR] [--out DIR] [--duration-s S]\n"
                   "Runs the thesis autopilot test (t=10 s: yaw 90 deg, pitch 45 deg) for each\n"
                   "autopilot in process; writes OUT/autopilot_<name>.csv and prints the table.\n";
      return 0;
    } else {
      std::cerr << "auvsil_gnc_sim: unknown option " << a << "\n";
      return 2;
    }
  }
  try {
    const vehicle::VehicleParams vp = vehicle::load_vehicle(config_dir + "/vehicle/hugin1000.yaml");
    const gnc::GncConfig cfg = gnc::load_gnc_config(config_dir + "/gnc/gnc.yaml");
    std::filesystem::create_directories(out_dir);
    struct Case {
      std::string name;
      gnc::AutopilotKind kind;
      gnc::Priority prio;
    };
    const std::vector<Case> cases = {
        {"lq_rudder", gnc::AutopilotKind::kLqRudder, gnc::Priority::kRoll},
        {"lq_torque_alloc_roll", gnc::AutopilotKind::kLqTorqueAlloc, gnc::Priority::kRoll},
        {"lq_torque_alloc_pitch_yaw", gnc::AutopilotKind::kLqTorqueAlloc, gnc::Priority::kPitchYaw},
        {"lq_integral_roll", gnc::AutopilotKind::kLqIntegralRoll, gnc::Priority::kRoll},
        {"feedback_linearization", gnc::AutopilotKind::kFeedbackLinearization,
         gnc::Priority::kRoll}};
    std::printf("%-28s %10s %12s %10s %10s %9s %9s %9s %9s\n", "autopilot", "peak_roll",
                "steady_roll", "pitch_err", "yaw_err", "pitch_tr", "yaw_tr", "pitch_ts", "yaw_ts");
    for (const auto& c : cases) {
      gnc::StepTestSpec spec;
      spec.duration_s = duration;
      spec.priority = c.prio;
      const auto run = gnc::run_step_test(vp, cfg, c.kind, spec);
      const auto m = gnc::step_metrics(run, spec);
      std::printf("%-28s %10.5f %12.6f %10.5f %10.5f %9.2f %9.2f %9.2f %9.2f\n", c.name.c_str(),
                  m.peak_roll_rad, m.steady_roll_rad, m.steady_pitch_error_rad,
                  m.steady_yaw_error_rad, m.pitch_rise_s, m.yaw_rise_s, m.pitch_settling_s,
                  m.yaw_settling_s);
      std::ofstream f(out_dir + "/autopilot_" + c.name + ".csv");
      f << "t_s,roll_rad,pitch_rad,yaw_rad,roll_ref_rad,pitch_ref_rad,yaw_ref_rad,p_radps,q_radps,"
           "r_radps,u_mps,fin_top_rad,fin_bottom_rad,fin_port_rad,fin_starboard_rad,"
           "fin_cmd_top_rad,fin_cmd_bottom_rad,fin_cmd_port_rad,fin_cmd_starboard_rad,"
           "tau_k_demand_nm,tau_m_demand_nm,tau_n_demand_nm,tau_k_alloc_nm,tau_m_alloc_nm,"
           "tau_n_alloc_nm\n";
      for (const auto& s : run) {
        f << s.t_s << ',' << s.nav.roll_rad << ',' << s.nav.pitch_rad << ',' << s.nav.yaw_rad << ','
          << s.ref.roll_rad << ',' << s.ref.pitch_rad << ',' << s.ref.yaw_rad << ','
          << s.nav.p_radps << ',' << s.nav.q_radps << ',' << s.nav.r_radps << ',' << s.nav.u_mps;
        for (double v : s.nav.fin_rad) f << ',' << v;
        for (double v : s.cmd.fin_rad) f << ',' << v;
        for (int i = 0; i < 3; ++i) f << ',' << s.torque_demand_nm(i);
        for (int i = 0; i < 3; ++i) f << ',' << s.torque_allocated_nm(i);
        f << '\n';
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "auvsil_gnc_sim: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
