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
constexpr int kHullPoints = 9;  // samples along the hull axis, then local refinement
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
  // The point distance is 1-Lipschitz. Ends and middle first: far from everything (the
  // search radius) or 20 m away (sampling error ~ s^2 / 8 D about 2 cm) they
  // suffice; otherwise kHullPoints samples and a golden-section refinement between the best
  // sample's neighbours (exact for planar surfaces, where the minimum is at an end).
  // Each query starts from the previous one's closest point (the same result, faster).
  Eigen::Vector3d near = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  auto f = [&](double s) {
    const world::Distance d = w.least_distance(a + s * (b - a), near);
    if (d.kind != world::HitKind::kNone) near = d.closest_ned;
    return d.distance_m;
  };
  const double len = (b - a).norm();
  const double f0 = f(0.0), fm = f(0.5), f1 = f(1.0);
  double best = std::min({f0, fm, f1});
  if (!std::isfinite(best) || fm - 0.5 * len > max_distance_m_ + hull_.diameter_m) return best;
  if (best > 20.0) return best;  // sampling error (len/2)^2 / (8 D) < 2.2 cm for the 3.75 m axis
  int ib = best == f0 ? 0 : (best == f1 ? kHullPoints - 1 : (kHullPoints - 1) / 2);
  std::array<double, kHullPoints> d{};
  for (int i = 0; i < kHullPoints; ++i) {
    d[i] = i == 0 ? f0
                  : (i == kHullPoints - 1 ? f1
                                          : (2 * i == kHullPoints - 1
                                                 ? fm
                                                 : f(static_cast<double>(i) / (kHullPoints - 1))));
    if (d[i] < best) {
      best = d[i];
      ib = i;
    }
  }
  const double h = 1.0 / (kHullPoints - 1);
  // Lipschitz lower bound on the intervals next to the best sample: refine only if it can win.
  double lb = best;
  if (ib > 0) lb = std::min(lb, 0.5 * (d[ib - 1] + d[ib] - len * h));
  if (ib < kHullPoints - 1) lb = std::min(lb, 0.5 * (d[ib + 1] + d[ib] - len * h));
  if (lb >= best - 0.005) return best;
  double lo = std::max(0.0, (ib - 1) * h), hi = std::min(1.0, (ib + 1) * h);
  constexpr double g = 0.6180339887498949;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo), g1 = f(x1), g2 = f(x2);
  for (int it = 0; it < 6; ++it) {
    if (g1 < g2) {
      hi = x2;
      x2 = x1;
      g2 = g1;
      x1 = hi - g * (hi - lo);
      g1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      g1 = g2;
      x2 = lo + g * (hi - lo);
      g2 = f(x2);
    }
  }
  return std::min({best, g1, g2});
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

}  // namespace auvsil::plant
