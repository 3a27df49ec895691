// The world model: sea-floor and ice-underside grids (thesis 4.2, "DTM"), with
// exact ray casting and least-distance queries.
//
// Grids are ESRI ASCII (.asc, docs/design.md "Terrain"): values are elevations in
// metres, positive up, sampled at cell centres; xllcorner = east, yllcorner =
// north; the first data row is the northernmost. An ice grid gives the
// elevation of the ice underside; NODATA there is open water. A bottom grid
// must be complete (NODATA is refused).
//
// The surface between samples is bilinear between the four nearest cell
// centres (default) or constant over each cell (`kNearest`, the thesis's DTM).
// Outside the grid the surface is either the edge value extended outwards
// (default for the bottom) or a constant (default for ice: open water).
//
// All queries are in the NED world frame (north, east, depth down) in metres.
// Ray casting is exact: inside each patch the bilinear surface along a ray is a
// quadratic in the ray parameter, solved in closed form; patches are visited in
// ray order (2D DDA) with a max-pyramid over blocks of patches that skips
// empty space. The thesis's fixed 0.1 m marching (table 4.2) is replaced.
// Least distance searches patches best first (min/max pyramid and a prism
// bound per patch) and solves only those that can be nearer.
//
// The world is immutable after construction; every query is const and
// thread-safe.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace auvsil::world {

// One ESRI ASCII grid as read from a file. data is row-major as in the file:
// data[r * ncols + c], row 0 northernmost; NaN where the file had NODATA.
struct AscGrid {
  int ncols = 0;
  int nrows = 0;
  double xll_east_m = 0.0;    // east of the lower-left corner (or centre, see below)
  double yll_north_m = 0.0;   // north of the lower-left corner (or centre)
  bool ll_is_center = false;  // the header used xllcenter/yllcenter
  double cell_m = 0.0;
  std::optional<double> nodata;
  std::vector<double> data;

  // Centre of the south-western (lower-left) cell.
  double south_center_north_m() const { return yll_north_m + (ll_is_center ? 0.0 : 0.5 * cell_m); }
  double west_center_east_m() const { return xll_east_m + (ll_is_center ? 0.0 : 0.5 * cell_m); }
  double value(int row, int col) const { return data[static_cast<size_t>(row) * ncols + col]; }
};

// Limits the parser enforces (absurd sizes are refused, not allocated).
struct AscLimits {
  int64_t max_cells = 50'000'000;  // ncols * nrows
  int max_dim = 100'000;           // ncols, nrows each
  double max_abs_coordinate_m = 1e7;
  double max_abs_elevation_m = 12'000.0;
  double min_cell_m = 1e-3;
  double max_cell_m = 1e5;
};

// Strict parser. Throws auvsil::runtime::ConfigError (auvsil/runtime/errors.hpp)
// with "<source>:<line>: <reason>" on any malformation: missing/duplicate/unknown
// header keys, ncols/nrows < 2, zero/negative/absurd cell size, a value that is
// not a number (or NaN/inf), too few or too many values in a row or in the file.
// `source` names the stream in messages.
AscGrid parse_asc(std::istream& in, const std::string& source, const AscLimits& limits = {});
AscGrid load_asc(const std::string& path, const AscLimits& limits = {});
// Writes a grid in the form parse_asc reads (xllcorner/yllcorner, NODATA -9999).
void write_asc(std::ostream& out, const AscGrid& grid);

enum class Interpolation { kBilinear, kNearest };

// What the surface is outside the grid.
struct Outside {
  enum class Mode { kExtendEdge, kConstant } mode = Mode::kExtendEdge;
  // kConstant: the elevation outside [m, positive up]; NaN = no surface (ice: open water).
  double elevation_m = std::numeric_limits<double>::quiet_NaN();
};

struct WorldOptions {
  Interpolation interpolation = Interpolation::kBilinear;
  Outside bottom_outside{Outside::Mode::kExtendEdge};
  Outside ice_outside{Outside::Mode::kConstant};  // NaN: open water outside the ice grid
};

enum class HitKind : int8_t { kNone = 0, kBottom = 1, kIce = 2 };  // = sonar_ranges_t HIT_*

struct RayHit {
  double range_m = 0.0;  // distance from the origin to the hit (max_range_m when kNone)
  HitKind kind = HitKind::kNone;
  Eigen::Vector3d point_ned = Eigen::Vector3d::Zero();   // hit point (valid when kind != kNone)
  Eigen::Vector3d normal_ned = Eigen::Vector3d::Zero();  // unit surface normal pointing into water
};

struct Distance {
  // Least Euclidean distance from the point to the solid (bottom or ice) [m].
  // Negative when the point is inside the solid: then minus the vertical
  // penetration depth.
  double distance_m = std::numeric_limits<double>::infinity();
  HitKind kind = HitKind::kNone;  // which surface is nearest (kNone: no surface at all)
  Eigen::Vector3d closest_ned = Eigen::Vector3d::Zero();  // nearest surface point
};

class Heightfield;  // internal

class World {
 public:
  // bottom: elevation grid (complete). ice: optional ice-underside elevation grid.
  // Throws ConfigError when a grid is unusable (bottom with NODATA).
  World(const AscGrid& bottom, std::optional<AscGrid> ice = std::nullopt,
        const WorldOptions& options = {});
  // Loads the files (load_asc) and builds the world.
  static World load(const std::string& bottom_path, const std::optional<std::string>& ice_path,
                    const WorldOptions& options = {});
  // A flat bottom at bottom_depth_m and optional level ice (tests, sweeps).
  static World flat(double bottom_depth_m, std::optional<double> ice_depth_m = std::nullopt,
                    double half_size_m = 1000.0, double cell_m = 10.0);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;

  // Depth of the sea floor at (north, east) [m, positive down].
  double bottom_depth_m(double north_m, double east_m) const;
  // Depth of the ice underside [m, positive down]; nullopt = open water.
  std::optional<double> ice_depth_m(double north_m, double east_m) const;
  bool has_ice() const;

  // First intersection of the ray origin + t dir (dir unit, NED), 0 <= t <=
  // max_range_m, with bottom or ice. An origin inside the solid hits at range 0.
  RayHit cast_ray(const Eigen::Vector3d& origin_ned, const Eigen::Vector3d& dir_ned,
                  double max_range_m) const;

  // Least distance from a point to either surface (see Distance).
  Distance least_distance(const Eigen::Vector3d& point_ned) const;
  // The same, given the closest point of an earlier query close by (a hint
  // that speeds up the search: the result does not depend on it; NaN: none).
  Distance least_distance(const Eigen::Vector3d& point_ned, const Eigen::Vector3d& near_ned) const;
  // Least distance from the segment a-b to either surface, to tolerance_m (branch and
  // bound on a convexity bound of the squared point distance). For a capsule hull of radius
  // r the clearance is this minus r. Segments whose middle is farther than beyond_m plus
  // half their length return the least of the ends and the middle at once.
  Distance least_distance_segment(const Eigen::Vector3d& a_ned, const Eigen::Vector3d& b_ned,
                                  double tolerance_m = 1e-3,
                                  double beyond_m = std::numeric_limits<double>::infinity()) const;

  // Extent of the bottom grid's cell centres [m].
  double north_min_m() const;
  double north_max_m() const;
  double east_min_m() const;
  double east_max_m() const;
  double cell_m() const;
  const WorldOptions& options() const { return options_; }

 private:
  WorldOptions options_;
  std::unique_ptr<Heightfield> bottom_;
  std::unique_ptr<Heightfield> ice_;
};

// Reference ray caster by fixed-step marching (the thesis's table 4.2), for
// tests and benchmarks only: step_m along the ray, returns the first sample
// inside the solid (or refined by bisection when refine is true).
RayHit march_ray(const World& world, const Eigen::Vector3d& origin_ned,
                 const Eigen::Vector3d& dir_ned, double max_range_m, double step_m,
                 bool refine = false);

}  // namespace auvsil::world
