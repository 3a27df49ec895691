#include "auvsil/plant/clearance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace auvsil::plant {

namespace {
// The ice underside seen from below is a bottom seen from above in a world mirrored in
// z (z' = -z): the mirrored grid is -(ice elevation); open water (NODATA) becomes a pit,
// so the ice edge turns into a wall reaching up through the surface.
world::AscGrid mirrored_ice(const world::AscGrid& ice, double pit_m) {
  world::AscGrid g = ice;
  g.nodata.reset();
  for (double& v : g.data) v = std::isnan(v) ? pit_m : -v;
  return g;
}
// The open-water "pit" of the mirrored ice world: deeper than the surface and the ice
// by the search radius plus a margin, so the ice edge becomes a wall through the surface
// (a deeper pit only slows the world's distance search).
double pit_elevation(const world::AscGrid& ice, double max_distance_m) {
  double lo = 0.0;
  for (double v : ice.data) {
    if (!std::isnan(v)) lo = std::min(lo, -v);
  }
  return lo - max_distance_m - 50.0;
}
Eigen::Vector3d mirror(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), -p.z()};
}
// The clearance along the hull axis is found to within this (a bound, see axis_distance).
constexpr double kAxisTolerance_m = 0.01;
}  // namespace

ClearanceModel::ClearanceModel(const world::AscGrid& bottom,
                               const std::optional<world::AscGrid>& ice,
                               const world::WorldOptions& options, HullGeometry hull,
                               double max_distance_m)
    : hull_(hull), max_distance_m_(max_distance_m) {
  bottom_ = std::make_shared<const world::World>(bottom, std::nullopt, options);
  if (ice) {
    world::WorldOptions o = options;
    const double pit = pit_elevation(*ice, max_distance_m);
    o.bottom_outside = {world::Outside::Mode::kConstant, pit};  // no ice outside the grid
    ice_ = std::make_shared<const world::World>(mirrored_ice(*ice, pit), std::nullopt, o);
  }
}

ClearanceModel ClearanceModel::flat(double bottom_depth_m, std::optional<double> ice_depth_m,
                                    HullGeometry hull, double max_distance_m) {
  ClearanceModel c;
  c.hull_ = hull;
  c.max_distance_m_ = max_distance_m;
  c.bottom_ = std::make_shared<const world::World>(world::World::flat(bottom_depth_m));
  if (ice_depth_m) {
    c.ice_ = std::make_shared<const world::World>(world::World::flat(-*ice_depth_m));
  }
  return c;
}

double ClearanceModel::axis_distance(const world::World& w, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b) const {
  // Farther than the search radius plus the hull: reported as max_distance_m anyway.
  return w.least_distance_segment(a, b, kAxisTolerance_m, max_distance_m_ + hull_.diameter_m)
      .distance_m;
}

Clearance ClearanceModel::query(const Eigen::Vector3d& pos, const Eigen::Matrix3d& R) const {
  const double radius = 0.5 * hull_.diameter_m;
  const double half_axis = std::max(0.0, 0.5 * hull_.length_m - radius);
  const Eigen::Vector3d axis = R.col(0) * half_axis;
  const Eigen::Vector3d a = pos + axis, b = pos - axis;
  Clearance c;
  c.max_distance_m = max_distance_m_;
  c.bottom_m = std::min(axis_distance(*bottom_, a, b) - radius, max_distance_m_);
  c.ice_m = max_distance_m_;
  if (ice_)
    c.ice_m = std::min(axis_distance(*ice_, mirror(a), mirror(b)) - radius, max_distance_m_);
  c.surface_m = std::min(a.z(), b.z()) - radius;
  c.min_m = std::min({c.bottom_m, c.ice_m, c.surface_m});
  c.altitude_m = bottom_->bottom_depth_m(pos.x(), pos.y()) - pos.z();
  if (c.bottom_m <= 0.0) {
    c.contact = Contact::kBottom;
  } else if (c.ice_m <= 0.0) {
    c.contact = Contact::kIce;
  } else if (c.surface_m <= 0.0) {
    c.contact = Contact::kSurface;
  }
  return c;
}

void ClearanceWindow::add(const Clearance& c) {
  if (n_++ == 0) {
    acc_ = c;
    return;
  }
  acc_.bottom_m = std::min(acc_.bottom_m, c.bottom_m);
  acc_.ice_m = std::min(acc_.ice_m, c.ice_m);
  acc_.surface_m = std::min(acc_.surface_m, c.surface_m);
  acc_.min_m = std::min(acc_.min_m, c.min_m);
  acc_.altitude_m = c.altitude_m;
  acc_.max_distance_m = c.max_distance_m;
  if (acc_.contact == Contact::kNone) acc_.contact = c.contact;
}

Clearance ClearanceWindow::take() {
  const Clearance out = acc_;
  acc_ = Clearance{};
  n_ = 0;
  return out;
}

}  // namespace auvsil::plant
