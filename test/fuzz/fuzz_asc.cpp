// Fuzz target: the ESRI ASCII grid parser (world::parse_asc), then the world built on the grid
// with a few ray casts and distance queries through it, as auvsil_sonar and auvsil_plant use
// it. The first byte chooses whether the grid is the bottom or the ice of a flat bottom.
#include <cmath>
#include <sstream>

#include "auvsil/runtime/errors.hpp"
#include "auvsil/world/world.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace auvsil;
  if (size < 1) return 0;
  const bool as_ice = data[0] & 1;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  world::AscLimits limits;
  limits.max_cells = 1 << 16;  // keeps each input cheap; the real limit is checked the same way
  world::AscGrid grid;
  try {
    grid = world::parse_asc(in, "fuzz.asc", limits);
  } catch (const runtime::ConfigError& e) {
    const std::string what = e.what();
    if (what.rfind("fuzz.asc", 0) != 0) fuzz::fuzz_fail("grid error without the file: " + what);
    return 0;
  }
  if (grid.ncols < 2 || grid.nrows < 2 ||
      grid.data.size() != static_cast<size_t>(grid.ncols) * static_cast<size_t>(grid.nrows) ||
      !(grid.cell_m > 0.0))
    fuzz::fuzz_fail("parse_asc returned an inconsistent grid");
  for (double v : grid.data)
    if (!std::isnan(v) && !std::isfinite(v)) fuzz::fuzz_fail("parse_asc returned an infinity");
  try {
    std::optional<world::World> w;
    if (as_ice) {
      world::AscGrid bottom = grid;
      for (double& v : bottom.data) v = -2000.0;
      bottom.nodata.reset();
      w.emplace(bottom, grid);
    } else {
      w.emplace(grid);
    }
    const double n = grid.south_center_north_m() + 0.5 * grid.nrows * grid.cell_m;
    const double e = grid.west_center_east_m() + 0.5 * grid.ncols * grid.cell_m;
    (void)w->bottom_depth_m(n, e);
    (void)w->ice_depth_m(n, e);
    (void)w->cast_ray({n, e, 0.0}, {0.0, 0.0, 1.0}, 500.0);
    (void)w->cast_ray({n, e, 10.0}, {0.6, 0.0, 0.8}, 500.0);
    (void)w->cast_ray({n - grid.cell_m, e, 5.0}, {0.8, 0.6, 0.0}, 500.0);
    (void)w->least_distance({n, e, 10.0});
  } catch (const runtime::ConfigError&) {  // e.g. a bottom with NODATA cells: refused by name
  }
  return 0;
}
