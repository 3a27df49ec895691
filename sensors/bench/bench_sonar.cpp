// bench_sonar: exact ray casting vs the thesis's 0.1 m marching (table 4.2) on
// 10 m and 1 m grids, a full sonar update (all five sonars) and one FLS image.
// Single thread. Goals: >= 10 M rays/s on the 10 m grid and >= 10x the marcher; full
// update < 20 us; FLS image < 1 ms. Then how ray casting grows with the grid: 300 x 300
// and 3000 x 3000 cells of 10 m, with the heap the World holds.
//   bench_sonar [--json]     --json: one JSON object instead of the table (tools/sil.sh bench)
#include <malloc.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "auvsil/sensors/fls_image.hpp"
#include "auvsil/sensors/sonar.hpp"
#include "auvsil/world/world.hpp"

using namespace auvsil;
namespace {

// Thread CPU time: the figures stay meaningful on a loaded machine.
struct Clock {
  using time_point = double;
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
  }
};
// The least thread CPU time of kReps runs of f: other tenants of a shared
// machine (caches, memory bandwidth, a busy hyperthread sibling) only ever add
// time, so the least is the figure that belongs to the code.
constexpr int kReps = 5;
template <class F>
double best_seconds(F&& f) {
  double best = 1e300;
  for (int k = 0; k < kReps; ++k) {
    const double t0 = Clock::now();
    f();
    best = std::min(best, Clock::now() - t0);
  }
  return best;
}

// The same for two figures that are compared (a ratio): their runs alternate,
// so that both meet the same conditions.
template <class F, class G>
std::pair<double, double> best_seconds_paired(F&& f, G&& g) {
  std::pair<double, double> best{1e300, 1e300};
  for (int k = 0; k < kReps; ++k) {
    double t0 = Clock::now();
    f();
    best.first = std::min(best.first, Clock::now() - t0);
    t0 = Clock::now();
    g();
    best.second = std::min(best.second, Clock::now() - t0);
  }
  return best;
}

// Rugged synthetic terrain (elevation, m) sampled on an n x n grid of `cell` metres.
world::World make_world(int n, double cell, double rough) {
  world::AscGrid g;
  g.ncols = g.nrows = n;
  g.cell_m = cell;
  g.xll_east_m = g.yll_north_m = 0.0;
  g.data.resize(static_cast<size_t>(n) * n);
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c) {
      const double N = (n - 1 - r + 0.5) * cell, E = (c + 0.5) * cell;
      // Hills of 30 m over ~100 m, ridges of 12 m over ~40 m, bumps of 6 m over ~20 m, and
      // roughness of `rough` m at 3-8 m wavelengths (visible on the 1 m grid only).
      g.data[static_cast<size_t>(r) * n + c] =
          -120.0 + 30.0 * std::sin(0.045 * N) * std::cos(0.06 * E) +
          12.0 * std::sin(0.13 * N + 0.07 * E) +
          6.0 * std::sin(0.31 * E + 1.0) * std::sin(0.27 * N) +
          rough *
              (std::sin(1.1 * N + 0.3 * E) * std::sin(0.9 * E) + 0.5 * std::sin(2.1 * E - 0.7 * N));
    }
  return world::World(g);
}

struct Ray {
  Eigen::Vector3d o, d;
};

// Sonar-like rays: origins 20 m above the bottom, directions from straight down
// to 20 deg above horizontal, any azimuth.
std::vector<Ray> make_rays(const world::World& w, int count, uint64_t seed) {
  std::mt19937_64 rng(seed);
  const double lo_n = w.north_min_m() + 100, hi_n = w.north_max_m() - 100;
  const double lo_e = w.east_min_m() + 100, hi_e = w.east_max_m() - 100;
  std::uniform_real_distribution<double> un(lo_n, hi_n), ue(lo_e, hi_e), az(-M_PI, M_PI),
      el(-0.35, 1.5708);
  std::vector<Ray> rays;
  rays.reserve(count);
  while (static_cast<int>(rays.size()) < count) {
    const double n = un(rng), e = ue(rng);
    const Eigen::Vector3d o(n, e, w.bottom_depth_m(n, e) - 20.0);
    const double a = az(rng), dep = el(rng);
    rays.push_back({o, Eigen::Vector3d(std::cos(dep) * std::cos(a), std::cos(dep) * std::sin(a),
                                       std::sin(dep))});
  }
  return rays;
}

struct RayFigures {
  double exact_rps, march_rps, hit_fraction, max_diff_m, bundle_rps;
};

RayFigures bench_rays(const world::World& w, int n_exact, int n_march) {
  const auto rays = make_rays(w, n_exact, 1);
  volatile double sink = 0.0;
  int hits = 0;
  for (const Ray& r : rays) hits += w.cast_ray(r.o, r.d, 50.0).kind != world::HitKind::kNone;
  const auto [t_exact, t_march] = best_seconds_paired(
      [&] {
        double acc = 0.0;
        for (const Ray& r : rays) acc += w.cast_ray(r.o, r.d, 50.0).range_m;
        sink = sink + acc;
      },
      [&] {
        double acc = 0.0;
        for (int i = 0; i < n_march; ++i)
          acc += world::march_ray(w, rays[i].o, rays[i].d, 50.0, 0.1).range_m;
        sink = sink + acc;
      });
  const double exact = rays.size() / t_exact, march = n_march / t_march;
  double max_diff = 0.0;
  for (int i = 0; i < n_march; ++i) {
    const auto m = world::march_ray(w, rays[i].o, rays[i].d, 50.0, 0.1);
    const auto h = w.cast_ray(rays[i].o, rays[i].d, 50.0);
    if (m.kind != world::HitKind::kNone && h.kind != world::HitKind::kNone)
      max_diff = std::max(max_diff, m.range_m - h.range_m);
  }
  // Coherent bundles: 157 sonar lines from one pose, poses 2 m apart along a track (as in a run).
  const sensors::SonarModel model(sensors::SonarConfig::thesis_default());
  std::vector<Eigen::Vector3d> dirs;
  dirs.push_back(model.vertical_altimeter_line().dir_body);
  dirs.push_back(model.forward_altimeter_line().dir_body);
  for (const auto& l : model.sss_port_lines()) dirs.push_back(l.dir_body);
  for (const auto& l : model.sss_starboard_lines()) dirs.push_back(l.dir_body);
  for (int b = 0; b < sensors::kFlsBeams; ++b)
    for (const auto& l : model.fls_lines(b)) dirs.push_back(l.dir_body);
  const int poses = 4000;
  const double n0 = w.north_min_m() + 100, e0 = w.east_min_m() + 100;
  std::vector<Eigen::Vector3d> origins;
  for (int k = 0; k < poses; ++k) {
    const double n = n0 + 0.4 * k, e = e0 + 0.25 * k;
    origins.emplace_back(n, e, w.bottom_depth_m(n, e) - 20.0);
  }
  const double bundle = poses * dirs.size() / best_seconds([&] {
                          double acc = 0.0;
                          for (const auto& o : origins)
                            for (const auto& d : dirs) acc += w.cast_ray(o, d, 50.0).range_m;
                          sink = sink + acc;
                        });
  return {exact, march, static_cast<double>(hits) / rays.size(), max_diff, bundle};
}

// Heap bytes in use (small blocks and mmapped ones).
size_t heap_bytes() {
  const struct mallinfo2 m = mallinfo2();
  return m.uordblks + m.hblkhd;
}

struct GridScale {
  int n;
  double exact_rps, bundle_rps, world_bytes;
};

// The same rays (per cell of terrain they cross) on a 300 x 300 and a 3000 x 3000 grid of
// 10 m cells: the cost of a ray depends on the cells it crosses, not on the grid's size,
// so rays/s should hold while memory grows with the cells.
std::vector<GridScale> bench_grid_scale() {
  std::vector<GridScale> out;
  for (int n : {300, 3000}) {
    const size_t before = heap_bytes();
    auto w = std::make_unique<world::World>(make_world(n, 10.0, 0.5));
    const size_t after = heap_bytes();
    const RayFigures f = bench_rays(*w, 300'000, 2000);
    out.push_back({n, f.exact_rps, f.bundle_rps, static_cast<double>(after - before)});
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--json")) {
      json = true;
    } else {
      std::fprintf(stderr,
                   "usage: bench_sonar [--json]\n  ray casting, sonar update and FLS image "
                   "timings (thread CPU time); --json prints them as one JSON object\n");
      return std::strcmp(argv[i], "--help") ? 2 : 0;
    }
  }
  // In JSON mode the table goes to stderr and stdout carries only the JSON.
  FILE* const table = json ? stderr : stdout;
  std::fprintf(table, "bench_sonar (1 thread, thread CPU time, the least of %d runs of each)\n\n",
               kReps);
  std::fprintf(table, "%-26s %13s %13s %13s %7s %6s %12s\n", "ray casting, 50 m rays",
               "exact random", "exact sonar", "march 0.1 m", "ratio", "hits", "march error");
  const world::World w10 = make_world(300, 10.0, 0.5);  // 3 km x 3 km, thesis resolution
  const world::World w1 = make_world(2000, 1.0, 0.5);   // 2 km x 2 km at 1 m, with roughness
  RayFigures figs[2];
  int gi = 0;
  for (const auto& [name, w] :
       {std::pair{"10 m grid (300 x 300)", &w10}, {"1 m grid (2000 x 2000)", &w1}}) {
    const RayFigures f = figs[gi++] = bench_rays(*w, 1'000'000, 20000);
    std::fprintf(table, "%-26s %13.3g %13.3g %13.3g %6.0fx %5.0f%% %10.3f m\n", name, f.exact_rps,
                 f.bundle_rps, f.march_rps, f.exact_rps / f.march_rps, 100.0 * f.hit_fraction,
                 f.max_diff_m);
  }
  std::fprintf(
      table,
      "  [ray/s]. random: origins anywhere, 20 m above the bottom, directions from 20 deg up to\n"
      "  straight down; sonar: the 157 sonar lines from poses along a track. ratio = exact random\n"
      "  / march (same rays). march error = worst overshoot of the 0.1 m march against the exact\n"
      "  hit (more than 0.1 m: the march stepped over a grazing hit).\n"
      "  Goals: >= 1e7 ray/s on the 10 m grid, >= 10x the marcher.\n\n");

  // Full sonar update: all five sonars.
  const sensors::SonarModel model(sensors::SonarConfig::thesis_default());
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> un(300.0, 2700.0), ang(-0.3, 0.3), yaw(-M_PI, M_PI);
  std::vector<sensors::Pose> poses(20000);
  for (auto& p : poses) {
    p.north_m = un(rng);
    p.east_m = un(rng);
    p.depth_m = w10.bottom_depth_m(p.north_m, p.east_m) - 20.0;
    p.roll_rad = 0.3 * ang(rng);
    p.pitch_rad = ang(rng);
    p.yaw_rad = yaw(rng);
  }
  volatile double sink = 0.0;
  for (int i = 0; i < 1000; ++i) sink = sink + model.measure(w10, poses[i]).fls[22].range_m;
  const double us = 1e6 / poses.size() * best_seconds([&] {
                      for (const auto& p : poses)
                        sink = sink + model.measure(w10, p).fls[22].range_m;
                    });
  std::fprintf(table, "%-34s %10.2f us  (%d lines, goal < 20 us)\n", "full sonar update (5 sonars)",
               us, model.line_count());

  // Noise on.
  sensors::SonarConfig nc = sensors::SonarConfig::thesis_default();
  nc.noise.enabled = true;
  nc.noise.dropout_probability = 0.01;
  const sensors::SonarModel noisy(nc);
  const double us_noisy = 1e6 / poses.size() * best_seconds([&] {
                            for (size_t i = 0; i < poses.size(); ++i)
                              sink = sink + noisy.measure(w10, poses[i], i).fls[22].range_m;
                          });
  std::fprintf(table, "%-34s %10.2f us\n", "full sonar update, noise on", us_noisy);

  // Clearance queries (the plant's hull axis, 4.5 m, at 20 m altitude).
  const int nq = 2000;
  const double us_seg =
      1e6 / nq * best_seconds([&] {
        for (int i = 0; i < nq; ++i) {
          const auto& p = poses[i];
          const Eigen::Vector3d a(p.north_m, p.east_m, p.depth_m);
          const Eigen::Vector3d b =
              a + 4.5 * Eigen::Vector3d(std::cos(p.yaw_rad), std::sin(p.yaw_rad), 0.0);
          sink = sink + w10.least_distance_segment(a, b, 1e-3).distance_m;
        }
      });
  const double us_point =
      1e6 / nq * best_seconds([&] {
        for (int i = 0; i < nq; ++i)
          sink = sink + w10.least_distance(
                               Eigen::Vector3d(poses[i].north_m, poses[i].east_m, poses[i].depth_m))
                            .distance_m;
      });
  std::fprintf(table, "%-34s %10.2f us  (point: %.2f us)\n", "least distance, 4.5 m segment",
               us_seg, us_point);

  // One FLS image. OpenCV on one thread: thread CPU time then counts all of the image's work.
  cv::setNumThreads(1);
  const sensors::FlsImager imager(sensors::SonarConfig::thesis_default(),
                                  sensors::FlsImageConfig{});
  sensors::FlsImage img;
  const int frames = 200;
  for (int i = 0; i < 10; ++i) imager.render(w10, poses[i], i, img, true);
  const double ms_render = 1e3 / frames * best_seconds([&] {
                             for (int i = 0; i < frames; ++i)
                               imager.render(w10, poses[i], i, img, false);
                           });
  cv::Mat db;
  const double ms_echo = 1e3 / frames * best_seconds([&] {
                           for (int i = 0; i < frames; ++i) imager.echo(w10, poses[i], i, db);
                         });
  size_t bytes = 0;
  const double ms_png = 1e3 / frames * best_seconds([&] {
                          bytes = 0;
                          for (int i = 0; i < frames; ++i) {
                            imager.render(w10, poses[i], i, img, true);
                            bytes += img.png.size();
                          }
                        });
  std::fprintf(
      table, "%-34s %10.3f ms  (echo model %.3f ms: %d beams x %d lines x %d bins; %dx%d px)\n",
      "FLS image, rendered", ms_render, ms_echo, sensors::kFlsBeams, imager.config().lines_per_beam,
      imager.config().range_bins, imager.config().width_px, imager.config().height_px);
  std::fprintf(table, "%-34s %10.3f ms  (PNG %.1f kB; goal for the image < 1 ms)\n",
               "FLS image, rendered + PNG", ms_png, bytes / 1024.0 / frames);

  const std::vector<GridScale> grids = bench_grid_scale();
  std::fprintf(table,
               "\ngrid size, 10 m cells           exact random   exact sonar   World heap\n");
  for (const GridScale& g : grids)
    std::fprintf(table, "%4d x %-4d                     %13.3g %13.3g %9.1f MB\n", g.n, g.n,
                 g.exact_rps, g.bundle_rps, g.world_bytes / 1e6);
  if (json) {
    std::printf(
        "{\"rays_per_s_exact_10m\": %.6g, \"rays_per_s_march_10m\": %.6g, "
        "\"rays_per_s_sonar_10m\": %.6g, \"rays_per_s_exact_1m\": %.6g, "
        "\"rays_per_s_march_1m\": %.6g, \"rays_per_s_sonar_1m\": %.6g, "
        "\"sonar_update_us\": %.4g, \"sonar_update_noise_us\": %.4g, "
        "\"fls_image_ms\": %.4g, \"fls_image_render_ms\": %.4g, \"fls_echo_ms\": %.4g, "
        "\"fls_png_bytes\": %.0f, \"fls_beams\": %d, \"grid_scale\": [",
        figs[0].exact_rps, figs[0].march_rps, figs[0].bundle_rps, figs[1].exact_rps,
        figs[1].march_rps, figs[1].bundle_rps, us, us_noisy, ms_png, ms_render, ms_echo,
        static_cast<double>(bytes) / frames, sensors::kFlsBeams);
    for (size_t i = 0; i < grids.size(); ++i)
      std::printf(
          "%s{\"cells\": %d, \"cell_m\": 10, \"rays_per_s_exact\": %.6g, "
          "\"rays_per_s_sonar\": %.6g, \"world_bytes\": %.0f}",
          i ? ", " : "", grids[i].n, grids[i].exact_rps, grids[i].bundle_rps, grids[i].world_bytes);
    std::printf("]}\n");
  }
  return 0;
}
