#include "auvsil/plant/open_loop.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>
#include <ostream>

#include "auvsil/config/yaml.hpp"

namespace auvsil::plant {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

OpenLoopInputs parse_open_loop_inputs(const YAML::Node& yaml, const std::string& file) {
  const config::Node doc(yaml, file);
  doc.only_keys({"initial", "steps", "vehicle"});
  OpenLoopInputs in;
  std::map<std::string, double> v;
  const std::vector<std::string> scalars = {"north_m",         "east_m",
                                            "depth_m",         "roll_rad",
                                            "pitch_rad",       "yaw_rad",
                                            "u_mps",           "v_mps",
                                            "w_mps",           "p_radps",
                                            "q_radps",         "r_radps",
                                            "propeller_rps",   "current_north_mps",
                                            "current_east_mps"};
  if (auto init = doc.maybe_child("initial")) {
    std::vector<std::string> allowed = scalars;
    allowed.push_back("fin_rad");
    allowed.push_back("utime");
    init->only_keys(allowed);
    for (const auto& k : scalars) v[k] = init->number_or(k, 0.0, -1e6, 1e6);
    if (std::abs(v["roll_rad"]) > 10 || std::abs(v["pitch_rad"]) > 10 ||
        std::abs(v["yaw_rad"]) > 100) {
      throw config::ConfigError(file +
                                ": key initial: angles must be in radians (|roll|, |pitch| <= 10)");
    }
    if (init->has("fin_rad")) {
      const auto f = init->numbers("fin_rad", 4, -1.0, 1.0);
      for (int i = 0; i < 4; ++i) in.initial.fin_rad[i] = f[i];
    }
  } else {
    for (const auto& k : scalars) v[k] = 0.0;
  }
  Vector6d nu;
  nu << v["u_mps"], v["v_mps"], v["w_mps"], v["p_radps"], v["q_radps"], v["r_radps"];
  const std::array<double, 4> fins = in.initial.fin_rad;
  in.initial = make_state({v["north_m"], v["east_m"], v["depth_m"]}, v["roll_rad"], v["pitch_rad"],
                          v["yaw_rad"], nu);
  in.initial.fin_rad = fins;
  in.initial.propeller_rps = v["propeller_rps"];
  in.initial.current_ned_mps = {v["current_north_mps"], v["current_east_mps"], 0.0};

  for (const auto& s : doc.sequence("steps")) {
    s.only_keys({"t_s", "fins_deg", "propeller_rps"});
    InputStep st;
    st.t_s = s.number("t_s", 0.0, 1e7);
    const auto f = s.numbers("fins_deg", 4, -90.0, 90.0);
    for (int i = 0; i < 4; ++i) st.cmd.fin_rad[i] = f[i] * kDeg;
    st.cmd.propeller_rps = s.number("propeller_rps", -100.0, 100.0);
    if (!in.steps.empty() && st.t_s <= in.steps.back().t_s) {
      throw config::ConfigError(s.where("t_s") + ": steps must be in increasing time");
    }
    in.steps.push_back(st);
  }
  if (in.steps.empty()) throw config::ConfigError(file + ": key steps: needs at least one step");
  if (in.steps.front().t_s != 0.0) {
    throw config::ConfigError(file + ": key steps[0].t_s: the first step must be at t_s 0");
  }
  if (yaml["vehicle"]) in.vehicle_overrides = yaml["vehicle"];
  return in;
}

std::vector<Sample> run_open_loop(const VehicleParams& p, const OpenLoopInputs& in,
                                  double duration_s, double sample_period_s) {
  Plant plant(p, 1);
  plant.reset(in.initial);
  plant.set_mean_current(in.initial.current_ned_mps.x(), in.initial.current_ned_mps.y());
  const auto n_steps = static_cast<int64_t>(std::llround(duration_s / p.step_s));
  const auto every = std::max<int64_t>(1, std::llround(sample_period_s / p.step_s));
  std::vector<Sample> out;
  out.reserve(static_cast<size_t>(n_steps / every + 2));
  size_t k = 0;
  for (int64_t i = 0; i <= n_steps; ++i) {
    const double t = static_cast<double>(i) * p.step_s;
    if (i % every == 0) out.push_back({t, plant.state()});
    if (i == n_steps) break;
    while (k + 1 < in.steps.size() && in.steps[k + 1].t_s <= t + 1e-9) ++k;
    plant.step(in.steps[k].cmd);
  }
  for (auto& s : out) s.state.t_s = s.t_s;
  return out;
}

std::string csv_header() {
  return "utime,north_m,east_m,depth_m,roll_rad,pitch_rad,yaw_rad,u_mps,v_mps,w_mps,p_radps,"
         "q_radps,r_radps,fin_top_rad,fin_bottom_rad,fin_port_rad,fin_starboard_rad,"
         "propeller_rps";
}

void write_csv(std::ostream& os, const std::vector<Sample>& samples) {
  os << csv_header() << "\n";
  char buf[512];
  for (const auto& s : samples) {
    const auto e = s.state.euler();
    const auto& x = s.state;
    std::snprintf(buf, sizeof(buf),
                  "%lld,%.6f,%.6f,%.6f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,%.9f,"
                  "%.9f,%.9f,%.6f\n",
                  static_cast<long long>(std::llround(s.t_s * 1e6)), x.pos_ned_m.x(),
                  x.pos_ned_m.y(), x.pos_ned_m.z(), e(0), e(1), e(2), x.nu(0), x.nu(1), x.nu(2),
                  x.nu(3), x.nu(4), x.nu(5), x.fin_rad[0], x.fin_rad[1], x.fin_rad[2], x.fin_rad[3],
                  x.propeller_rps);
    os << buf;
  }
}

}  // namespace auvsil::plant
