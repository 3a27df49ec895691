// bench_gnc: start-up design time (CARE solves, pole placement) and per-step
// cost of each autopilot, LOS and the bottom follower. Prints figures only.
#include <chrono>
#include <cstdio>
#include <string>

#include "auvsil/config/scenario.hpp"
#include "auvsil/gnc/autopilot.hpp"
#include "auvsil/gnc/bottom_follower.hpp"
#include "auvsil/gnc/design_model.hpp"
#include "auvsil/gnc/gnc_config.hpp"
#include "auvsil/gnc/guidance.hpp"

using namespace auvsil;
using Clock = std::chrono::steady_clock;

static double us_since(Clock::time_point t0, int n) {
  return std::chrono::duration<double, std::micro>(Clock::now() - t0).count() / n;
}

int main(int argc, char** argv) {
  const std::string dir = argc > 1 ? argv[1] : config::default_config_dir();
  const auto design = gnc::load_gnc_design(dir);
  const auto& vp = design.model.params;
  const auto& cfg = design.cfg;
  const auto vd = gnc::design_data_from_vehicle(vp, cfg.u0_mps);
  volatile double sink = 0;
  {
    const int n = 200;
    auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) {
      gnc::Autopilot ap(cfg.autopilot, vd.params);
      sink = sink + ap.torque_gain()(0, 0);
    }
    std::printf("autopilot design (4 CARE solves + allocation modes): %8.1f us\n", us_since(t0, n));
    gnc::Autopilot ap(cfg.autopilot, vd.params);
    t0 = Clock::now();
    for (int i = 0; i < n; ++i)
      sink = sink +
             gnc::design_outer_loop(ap.pitch_loop(), cfg.u0_mps, cfg.bottom_follower_design).l_h;
    std::printf("bottom follower pole placement:                      %8.2f us\n", us_since(t0, n));
  }
  for (auto kind :
       {gnc::AutopilotKind::kLqRudder, gnc::AutopilotKind::kLqTorqueAlloc,
        gnc::AutopilotKind::kLqIntegralRoll, gnc::AutopilotKind::kFeedbackLinearization}) {
    auto c = cfg.autopilot;
    c.kind = kind;
    gnc::Autopilot ap(c, vd.params);
    ap.set_roll_model(
        [&vp](const gnc::NavState& s, double vdot) { return gnc::design_roll_rest(vp, s, vdot); });
    gnc::NavState s;
    s.u_mps = 2.05;
    s.propeller_rps = 2.65;
    gnc::AttitudeRef ref;
    ref.yaw_rad = 1.0;
    ref.pitch_rad = 0.5;
    const int n = 200000;
    auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) {
      s.roll_rad = 1e-3 * (i % 7);
      sink = sink + ap.step(s, ref, 0.02).fin_rad[0];
    }
    std::printf("autopilot step %-24s %8.3f us\n", gnc::to_string(kind).c_str(), us_since(t0, n));
  }
  gnc::LosGuidance los(cfg.los, 0, 0, {{1e6, 10, 20}});
  const int n = 200000;
  auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) sink = sink + los.update(0.01 * i, 3.0, 0.1, 0.02).yaw_ref_rad;
  std::printf("LOS update:                                         %8.3f us\n", us_since(t0, n));
  std::printf("(sink %g)\n", static_cast<double>(sink));
  return 0;
}
