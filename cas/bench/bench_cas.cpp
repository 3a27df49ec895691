// bench_cas: wall time of one CAS step (validation, ice detection, triggers, mode logic) on
// synthetic frames: open water, level ice, a wall ahead. Prints figures; asserts nothing.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "auvsil/cas/cas.hpp"

using namespace auvsil::cas;

namespace {
SonarFrame frame(int kind, int64_t utime_us) {
  SonarFrame f;
  f.utime_us = utime_us;
  f.max_range_m = 50;
  const RawRange none{50, 0};
  f.vertical_altimeter = f.forward_altimeter = f.sss_port = f.sss_starboard = none;
  for (int i = 0; i < kFlsBeams; ++i) {
    const double el = (-22.5 + 45.0 * i / 44.0) * std::numbers::pi / 180;
    f.fls_beam_angle_rad[i] = el;
    double r = 50;
    if (kind == 1 && el > 0) r = 15.0 / std::sin(el);  // level ice 15 m above
    if (kind == 2) r = 30.0 / std::cos(el);            // wall 30 m ahead
    f.fls[i] = r < 50 ? RawRange{r, 1} : none;
  }
  return f;
}
}  // namespace

int main() {
  const char* names[] = {"open water", "level ice", "wall ahead"};
  for (int kind = 0; kind < 3; ++kind) {
    CollisionAvoidance cas{CasParams{}};
    VehicleState s;
    s.depth_m = 45;
    s.u_mps = 2.05;
    GuidanceInput g;
    g.waypoint_index = 1;
    g.leg_end_north_m = 1000;
    const int n = 20000;
    const auto t0 = std::chrono::steady_clock::now();
    int modes = 0;
    for (int k = 0; k < n; ++k) {
      const int64_t t = 100'000LL * k;
      const CasOutput o = cas.step(t, s, g, frame(kind, t - 50'000));
      modes += static_cast<int>(o.status.mode);
    }
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() /
        n;
    std::printf("bench_cas %-11s %8.2f us/step (%d steps; budget at 10 Hz: 100000 us) [%d]\n",
                names[kind], us, n, modes % 7);
  }
  return 0;
}
