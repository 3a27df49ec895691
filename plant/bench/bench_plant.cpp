// bench_plant: RK4 steps per second on one core (goal >= 500,000) and the truth
// clearance query time (goal < 5 us), printed.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "auvsil/config/scenario.hpp"
#include "auvsil/plant/plant.hpp"
#include "auvsil/vehicle/params_yaml.hpp"
#ifdef AUVSIL_PLANT_HAS_WORLD
#include "auvsil/math/rotation.hpp"
#include "auvsil/plant/clearance.hpp"
#endif

using namespace auvsil::plant;
using namespace auvsil::vehicle;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const std::string file =
      argc > 1 ? argv[1] : auvsil::config::default_config_dir() + "/vehicle/hugin1000.yaml";
  const VehicleParams p = load_vehicle(file);
  Plant plant(p);
  PlantState s = make_state({0, 0, 100}, 0, 0, 0, (Vector6d() << 2.05, 0, 0, 0, 0, 0).finished());
  s.propeller_rps = 2.65;
  plant.reset(s);
  plant.set_mean_current(0.1, 0.2);
  ActuatorCommand cmd;
  cmd.propeller_rps = 2.65;
  cmd.fin_rad = {0.2, 0.2, 0.1, 0.1};
  const int n = 2'000'000;
  const auto t0 = Clock::now();
  for (int i = 0; i < n; ++i) plant.step(cmd);
  const double dt = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf(
      "rk4_steps_per_s %.0f (goal >= 500000; %d steps of %.3f s incl. servos and current, "
      "%.1f x real time at 50 Hz)\n",
      n / dt, n, p.step_s, n * p.step_s / dt);
  std::printf("check depth_m %.3f\n", plant.state().pos_ned_m.z());
#ifdef AUVSIL_PLANT_HAS_WORLD
  const HullGeometry hull{p.hull_length_m, p.hull_diameter_m};
  auto bench = [&](const char* name, const ClearanceModel& c, double depth) {
    const int m = 20000;
    double sink = 0;
    const auto t1 = Clock::now();
    for (int i = 0; i < m; ++i) {
      const double a = 1e-3 * i;
      const auto k = c.query({10.0 * std::sin(a), 5.0 * a, depth},
                             auvsil::math::rotation_body_to_ned(0.1 * std::sin(a), 0.2, a));
      sink += k.min_m;
    }
    const double us = 1e6 * std::chrono::duration<double>(Clock::now() - t1).count() / m;
    std::printf("clearance_query_us %-28s %.2f (goal < 5)  [check %.3f]\n", name, us, sink / m);
  };
  bench("flat_bottom_60m", ClearanceModel::flat(60.0, std::nullopt, hull, 200.0), 50.0);
  bench("flat_bottom_and_ice", ClearanceModel::flat(60.0, 20.0, hull, 200.0), 40.0);
  // Rolling terrain grid, 5 m cells.
  auvsil::world::AscGrid g;
  g.ncols = g.nrows = 400;
  g.cell_m = 5.0;
  g.xll_east_m = g.yll_north_m = -1000.0;
  g.data.resize(400 * 400);
  for (int r = 0; r < 400; ++r)
    for (int c = 0; c < 400; ++c)
      g.data[r * 400 + c] = -80.0 + 10.0 * std::sin(0.02 * r) * std::cos(0.03 * c);
  bench("rolling_grid_400x400", ClearanceModel(g, std::nullopt, {}, hull, 200.0), 60.0);
  // The repo's scenario terrains, vehicle 20 m above the middle of each grid.
  const std::string tdir = auvsil::config::default_config_dir() + "/scenarios/terrain/";
  for (const char* name : {"rugged_terrain_bottom.asc", "vertical_obstacle_bottom.asc",
                           "extreme_terrain_bottom.asc"}) {
    try {
      const auto grid = auvsil::world::load_asc(tdir + name);
      const ClearanceModel c(grid, std::nullopt, {}, hull, 200.0);
      const double n0 = c.bottom_world().north_min_m(), n1 = c.bottom_world().north_max_m();
      const double e0 = c.bottom_world().east_min_m(), e1 = c.bottom_world().east_max_m();
      const int m = 2000;
      double sink = 0;
      const auto t1 = Clock::now();
      for (int i = 0; i < m; ++i) {
        const double n = n0 + (n1 - n0) * (0.1 + 0.8 * i / m), e = 0.5 * (e0 + e1);
        const double z = c.bottom_world().bottom_depth_m(n, e) - 20.0;
        sink += c.query({n, e, z}, auvsil::math::rotation_body_to_ned(0, 0.1, 0.3)).min_m;
      }
      const double us = 1e6 * std::chrono::duration<double>(Clock::now() - t1).count() / m;
      std::printf("clearance_query_us %-28s %.2f (20 m altitude)  [check %.3f]\n", name, us,
                  sink / m);
    } catch (const std::exception& ex) {
      std::printf("clearance_query_us %-28s skipped: %s\n", name, ex.what());
    }
  }
#endif
  return 0;
}
