// World model: heightfields with exact ray casting (thesis 4.2-4.3, replacing the
// fixed-step iteration of table 4.2) and least-distance queries.
#include "auvsil/world/world.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "auvsil/runtime/errors.hpp"

namespace auvsil::world {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// A ray closer than this to the surface counts as touching it (grazing hits).
constexpr double kGrazeTol = 1e-9;
}  // namespace

// A surface h = H(north, east) over a lattice of patches; the solid is where a
// point's h-coordinate is below H. For the bottom h is the elevation (-z) and H
// the bottom elevation; for ice h is the depth z and H the ice-underside depth.
// Each patch is bilinear H(u, v) = c0 + c1 u + c2 v + c3 u v on u, v in [0, 1]
// (u north, v east); in nearest mode each patch is one cell with a constant value.
class Heightfield {
 public:
  Heightfield(const AscGrid& g, double value_sign, Interpolation interp, Outside outside,
              double z_sign)
      : zsign_(z_sign),
        h_(g.cell_m),
        inv_h_(1.0 / g.cell_m),
        nearest_(interp == Interpolation::kNearest) {
    ny_ = g.nrows;
    nx_ = g.ncols;
    nodes_.resize(static_cast<size_t>(ny_) * nx_);
    for (int i = 0; i < ny_; ++i)  // i = 0 southernmost = last file row
      for (int j = 0; j < nx_; ++j)
        nodes_[static_cast<size_t>(i) * nx_ + j] = value_sign * g.value(ny_ - 1 - i, j);
    n_center0_ = g.south_center_north_m();
    e_center0_ = g.west_center_east_m();
    if (nearest_) {
      py_ = ny_;
      px_ = nx_;
      pn0_ = n_center0_ - 0.5 * h_;
      pe0_ = e_center0_ - 0.5 * h_;
    } else {
      py_ = ny_ - 1;
      px_ = nx_ - 1;
      pn0_ = n_center0_;
      pe0_ = e_center0_;
    }
    pn1_ = pn0_ + py_ * h_;
    pe1_ = pe0_ + px_ * h_;
    extend_ = outside.mode == Outside::Mode::kExtendEdge;
    out_value_ = value_sign * outside.elevation_m;
    build_pyramid();
  }

  double z_sign() const { return zsign_; }
  double pn0() const { return pn0_; }
  double pe0() const { return pe0_; }
  double cell() const { return h_; }
  int py() const { return py_; }
  int px() const { return px_; }
  double n_center0() const { return n_center0_; }
  double e_center0() const { return e_center0_; }
  int ny() const { return ny_; }
  int nx() const { return nx_; }

  // Bilinear coefficients of any patch (outside the lattice: the outside rule).
  // Returns false where there is no surface (NaN).
  bool patch(int i, int j, double& c0, double& c1, double& c2, double& c3) const {
    const bool inside = i >= 0 && i < py_ && j >= 0 && j < px_;
    if (!inside && !extend_) {
      c0 = out_value_;
      c1 = c2 = c3 = 0.0;
      return !std::isnan(c0);
    }
    if (nearest_) {
      c0 = node(std::clamp(i, 0, ny_ - 1), std::clamp(j, 0, nx_ - 1));
      c1 = c2 = c3 = 0.0;
      return !std::isnan(c0);
    }
    const int i0 = std::clamp(i, 0, ny_ - 1), i1 = std::clamp(i + 1, 0, ny_ - 1);
    const int j0 = std::clamp(j, 0, nx_ - 1), j1 = std::clamp(j + 1, 0, nx_ - 1);
    const double a00 = node(i0, j0), a10 = node(i1, j0), a01 = node(i0, j1), a11 = node(i1, j1);
    c0 = a00;
    c1 = a10 - a00;
    c2 = a01 - a00;
    c3 = a11 - a10 - a01 + a00;
    return !std::isnan(c0 + c1 + c2 + c3);
  }

  // H at (north, east); NaN where there is no surface.
  double value(double n, double e) const {
    const double x = (n - pn0_) * inv_h_, y = (e - pe0_) * inv_h_;
    const int i = ifloor(x), j = ifloor(y);
    const double fi = i, fj = j;
    double c0, c1, c2, c3;
    if (!patch(i, j, c0, c1, c2, c3)) return kNaN;
    const double u = x - fi, v = y - fj;
    return c0 + c1 * u + c2 * v + c3 * u * v;
  }

  // First t in [0, tmax] where the ray (o + t d, in (n, e, z)) enters the solid.
  bool cast(const double o[3], const double d[3], double tmax, double& t_hit,
            Eigen::Vector3d& normal) const {
    Ray r;
    r.on = o[0];
    r.oe = o[1];
    r.oh = zsign_ * o[2];
    r.dn = d[0];
    r.de = d[1];
    r.dh = zsign_ * d[2];
    r.inv_dn = 1.0 / r.dn;  // +-inf along an axis (then unused: sn = 0)
    r.inv_de = 1.0 / r.de;
    r.x0 = (r.on - pn0_) * inv_h_;
    r.y0 = (r.oe - pe0_) * inv_h_;
    r.du = r.dn * inv_h_;
    r.dv = r.de * inv_h_;
    r.duv = r.du * r.dv;
    r.sn = (r.dn > 0) - (r.dn < 0);
    r.se = (r.de > 0) - (r.de < 0);
    Hit hit;
    // The ray's interval inside the lattice rectangle (slab method).
    double t_in = 0.0, t_out = tmax;
    const double n_lo = pn0_, n_hi = pn1_, e_lo = pe0_, e_hi = pe1_;
    const double n1 = r.on + tmax * r.dn, e1 = r.oe + tmax * r.de;
    bool found = false;
    if (r.on > n_lo && r.on < n_hi && r.oe > e_lo && r.oe < e_hi && n1 > n_lo && n1 < n_hi &&
        e1 > e_lo && e1 < e_hi) {
      // The common case: both ends inside the lattice.
      if (short_ray(r, tmax)) {
        // Walk level 0 from the origin's patch straight away (inside() would
        // too). x0, y0 > 0 here, so truncation is floor (then clamped).
        const double tl = std::min(1e-9, 0.5 * tmax);
        const int i0 = std::min(static_cast<int>(r.x0 + tl * r.du), py_ - 1);
        const int j0 = std::min(static_cast<int>(r.y0 + tl * r.dv), px_ - 1);
        found = nearest_ ? inside_level0<true>(r, 0.0, tmax, i0, j0, hit)
                         : inside_level0<false>(r, 0.0, tmax, i0, j0, hit);
      } else {
        found = inside(r, 0.0, tmax, hit);
      }
    } else if (!(slab(r.on, r.dn, r.inv_dn, n_lo, n_hi, t_in, t_out) &&
                 slab(r.oe, r.de, r.inv_de, e_lo, e_hi, t_in, t_out))) {
      found = outside(r, 0.0, tmax, hit);
    } else {
      if (t_in > 0.0) found = outside(r, 0.0, t_in, hit);
      if (!found) found = inside(r, t_in, t_out, hit);
      if (!found && t_out < tmax) found = outside(r, t_out, tmax, hit);
    }
    if (!found) return false;
    t_hit = hit.t;
    if (hit.wall_axis == 0)
      normal = Eigen::Vector3d(-r.sn, 0.0, 0.0);
    else if (hit.wall_axis == 1)
      normal = Eigen::Vector3d(0.0, -r.se, 0.0);
    else {
      const double k = 1.0 / std::sqrt(hit.dHdn * hit.dHdn + hit.dHde * hit.dHde + 1.0);
      normal = Eigen::Vector3d(-hit.dHdn * k, -hit.dHde * k, zsign_ * k);
    }
    return true;
  }

  // Least distance from (n, e, z) to this solid; negative inside (vertical penetration).
  // near: a surface point of an earlier query close by (or null); its patch is
  // tested first, which tightens the search (the result does not depend on it).
  Distance distance(const Eigen::Vector3d& p, double max_search_m,
                    const Eigen::Vector3d* near = nullptr) const {
    Distance best;
    const double ph = zsign_ * p.z();
    const double hc = value(p.x(), p.y());
    // The nearest point so far: straight below (above, for ice), if there is a surface.
    Nearest nb{max_search_m, Eigen::Vector3d(p.x(), p.y(), kNaN), false};
    if (!std::isnan(hc)) {
      if (ph < hc) {
        best.distance_m = -(hc - ph);
        best.closest_ned = Eigen::Vector3d(p.x(), p.y(), zsign_ * hc);
        return best;
      }
      nb = {ph - hc, Eigen::Vector3d(p.x(), p.y(), hc), true};
    }
    const double x = (p.x() - pn0_) * inv_h_, y = (p.y() - pe0_) * inv_h_;
    int skip_i = -1, skip_j = -1;
    if (near && near->allFinite()) {
      const double hx = (near->x() - pn0_) * inv_h_, hy = (near->y() - pe0_) * inv_h_;
      const int hi = std::clamp(ifloor(hx), 0, py_ - 1), hj = std::clamp(ifloor(hy), 0, px_ - 1);
      double c0, c1, c2, c3;
      const double st[2] = {hx - hi, hy - hj};
      if (block_bound2(0, hi, hj, x, y, ph) < nb.d * nb.d && patch_inside(hi, hj, c0, c1, c2, c3) &&
          (nearest_ || prism_bound2(c0, c1, c2, c3, x - hi, y - hj, ph) < nb.d * nb.d)) {
        evaluate(hi, hj, c0, c1, c2, c3, x - hi, y - hj, ph, nb, st);
        skip_i = hi;
        skip_j = hj;
      }
    }
    // Every patch outside the square of half-size nb.d is farther than nb.d; none farther
    // than max_search_m is searched (straight below stays the answer then), so a point far
    // above a deep hole in a fine grid does not sweep millions of patches.
    const double r = std::min(nb.d, max_search_m) * inv_h_;
    const int i_lo = ifloor((x - r)), i_hi = ifloor((x + r));
    const int j_lo = ifloor((y - r)), j_hi = ifloor((y + r));
    // Patches in the lattice: best first over the min/max pyramid.
    if (i_hi >= 0 && i_lo < py_ && j_hi >= 0 && j_lo < px_)
      search_lattice(x, y, ph, nb, skip_i, skip_j);
    // Patches outside the lattice (the outside rule), plainly: the bound from the coefficients.
    if (i_lo < 0 || i_hi >= py_ || j_lo < 0 || j_hi >= px_) {
      for (int i = i_lo; i <= i_hi; ++i) {
        const bool row_in = i >= 0 && i < py_;
        for (int j = j_lo; j <= j_hi; ++j) {
          if (row_in && j >= 0 && j < px_) {
            j = px_ - 1;  // skip the lattice row (searched above)
            continue;
          }
          double c0, c1, c2, c3;
          if (!patch(i, j, c0, c1, c2, c3)) continue;
          const double pu = x - i, pv = y - j;
          const double du = h_ * std::max({0.0, -pu, pu - 1.0}),
                       dv = h_ * std::max({0.0, -pv, pv - 1.0});
          const double hmax = std::max({c0, c0 + c1, c0 + c2, c0 + c1 + c2 + c3});
          const double dz = std::max(0.0, ph - hmax);
          if (du * du + dv * dv + dz * dz >= nb.d * nb.d) continue;
          evaluate(i, j, c0, c1, c2, c3, pu, pv, ph, nb);
        }
      }
    }
    if (!nb.have) return best;
    best.distance_m = nb.d;
    best.closest_ned = Eigen::Vector3d(nb.q.x(), nb.q.y(), zsign_ * nb.q.z());
    return best;
  }

 private:
  // The nearest surface point found so far: distance d, point q = (north, east, h).
  struct Nearest {
    double d;
    Eigen::Vector3d q;  // (north, east, h)
    bool have;
  };

  // Distance to patch (i, j) (and to its walls where the surface ends); updates nb.
  void evaluate(int i, int j, double c0, double c1, double c2, double c3, double pu, double pv,
                double ph, Nearest& nb, const double* start = nullptr) const {
    double u, v, hq;
    double d = patch_distance(c0, c1, c2, c3, pu, pv, ph, u, v, hq, start);
    if (!nearest_ && (has_nan_ || !extend_)) {
      // Where the surface ends (NODATA, or the step to a constant outside) the
      // patch's column has a vertical wall: the nearest point may lie on it.
      wall_distance(i, j, c0, c1, c2, c3, pu, pv, ph, d, u, v, hq);
    }
    if (d < nb.d) {
      nb.d = d;
      nb.q = Eigen::Vector3d(pn0_ + (i + u) * h_, pe0_ + (j + v) * h_, hq);
      nb.have = true;
    }
  }

  // Lower bound on the distance from (x, y in patch units, ph) to anything in the
  // block (level, bi, bj): its rectangle and its height range [lo, hi]
  // (lo = -inf where walls may go down).
  double block_bound2(int level, int bi, int bj, double x, double y, double ph) const {
    const Level& L = levels_[level];
    const size_t k = L.offset + static_cast<size_t>(bi) * L.nx + bj;
    const double hi = pyr_[k], lo = pyr_min_[k];
    const double s = static_cast<double>(1 << level);
    const double i0 = bi * s, j0 = bj * s;
    const double du = std::max({0.0, i0 - x, x - std::min(i0 + s, static_cast<double>(py_))});
    const double dv = std::max({0.0, j0 - y, y - std::min(j0 + s, static_cast<double>(px_))});
    const double dz = std::max({0.0, ph - hi, lo - ph});
    return h_ * h_ * (du * du + dv * dv) + dz * dz;
  }

  // Best-first search of the lattice's patches: blocks in order of their lower
  // bound, stopping when the bound reaches the best distance so far. The result
  // is that of testing every patch (a pruned patch cannot be nearer).
  void search_lattice(double x, double y, double ph, Nearest& nb, int skip_i, int skip_j) const {
    struct Node {
      double b2;
      int level, bi, bj;
    };
    constexpr int kCap = 256;
    std::array<Node, kCap> heap;
    int n = 0;
    auto later = [](const Node& a, const Node& b) { return a.b2 > b.b2; };
    auto push = [&](int level, int bi, int bj) {
      double b2 = block_bound2(level, bi, bj, x, y, ph);
      if (b2 >= nb.d * nb.d) return;
      if (level == 0 && !nearest_) {  // a patch: the tighter prism bound
        double c0, c1, c2, c3;
        if (!patch_inside(bi, bj, c0, c1, c2, c3)) return;
        b2 = std::max(b2, prism_bound2(c0, c1, c2, c3, x - bi, y - bj, ph));
        if (b2 >= nb.d * nb.d) return;
      }
      if (n == kCap) {  // full (never in practice): search this block now
        search_block(level, bi, bj, x, y, ph, nb);
        return;
      }
      heap[n++] = {b2, level, bi, bj};
      std::push_heap(heap.begin(), heap.begin() + n, later);
    };
    const double r = nb.d * inv_h_;
    {
      // A small square: scan its patches, then test them in order of their bound.
      const int i0 = std::max(ifloor(x - r), 0), i1 = std::min(ifloor(x + r), py_ - 1);
      const int j0 = std::max(ifloor(y - r), 0), j1 = std::min(ifloor(y + r), px_ - 1);
      constexpr int kSmall = 64;
      if ((i1 - i0 + 1) * (j1 - j0 + 1) <= kSmall) {
        struct Cand {
          double b2;
          int i, j;
        };
        std::array<Cand, kSmall> cand;
        int nc = 0;
        const double d2 = nb.d * nb.d;
        auto test = [&](int i, int j) {
          const double b2 = block_bound2(0, i, j, x, y, ph);
          if (b2 >= d2 || (i == skip_i && j == skip_j)) return;
          int k = nc++;  // insertion sort by bound
          for (; k > 0 && cand[k - 1].b2 > b2; --k) cand[k] = cand[k - 1];
          cand[k] = {b2, i, j};
        };
        if (levels_.size() < 2) {
          for (int i = i0; i <= i1; ++i)
            for (int j = j0; j <= j1; ++j) test(i, j);
        } else {  // 2 x 2 blocks first
          for (int bi = i0 >> 1; bi <= i1 >> 1; ++bi)
            for (int bj = j0 >> 1; bj <= j1 >> 1; ++bj) {
              if (block_bound2(1, bi, bj, x, y, ph) >= d2) continue;
              for (int i = std::max(2 * bi, i0); i <= std::min(2 * bi + 1, i1); ++i)
                for (int j = std::max(2 * bj, j0); j <= std::min(2 * bj + 1, j1); ++j) test(i, j);
            }
        }
        for (int k = 0; k < nc && cand[k].b2 < nb.d * nb.d; ++k) {
          const int i = cand[k].i, j = cand[k].j;
          double c0, c1, c2, c3;
          if (!patch_inside(i, j, c0, c1, c2, c3)) continue;
          if (!nearest_ && prism_bound2(c0, c1, c2, c3, x - i, y - j, ph) >= nb.d * nb.d) continue;
          evaluate(i, j, c0, c1, c2, c3, x - i, y - j, ph, nb);
        }
        return;
      }
    }
    // Start at the level where the search square spans at most 2 x 2 blocks.
    int level = 0;
    const int top = static_cast<int>(levels_.size()) - 1;
    while (level < top && static_cast<double>(1 << level) < 2.0 * r) ++level;
    const Level& L = levels_[level];
    const int shift = level;
    const int bi0 = std::clamp(ifloor(x - r), 0, py_ - 1) >> shift,
              bi1 = std::clamp(ifloor(x + r), 0, py_ - 1) >> shift;
    const int bj0 = std::clamp(ifloor(y - r), 0, px_ - 1) >> shift,
              bj1 = std::clamp(ifloor(y + r), 0, px_ - 1) >> shift;
    for (int bi = bi0; bi <= std::min(bi1, L.ny - 1); ++bi)
      for (int bj = bj0; bj <= std::min(bj1, L.nx - 1); ++bj) push(level, bi, bj);
    while (n > 0) {
      std::pop_heap(heap.begin(), heap.begin() + n, later);
      const Node nd = heap[--n];
      if (nd.b2 >= nb.d * nb.d) break;  // every other bound is larger
      if (nd.level == 0) {
        double c0, c1, c2, c3;
        if ((nd.bi != skip_i || nd.bj != skip_j) && patch_inside(nd.bi, nd.bj, c0, c1, c2, c3))
          evaluate(nd.bi, nd.bj, c0, c1, c2, c3, x - nd.bi, y - nd.bj, ph, nb);
        continue;
      }
      const Level& C = levels_[nd.level - 1];
      for (int ci = 2 * nd.bi; ci <= std::min(2 * nd.bi + 1, C.ny - 1); ++ci)
        for (int cj = 2 * nd.bj; cj <= std::min(2 * nd.bj + 1, C.nx - 1); ++cj)
          push(nd.level - 1, ci, cj);
    }
  }

  // Lower bound (squared, shrunk by a relative 4e-9 against rounding) on the
  // distance from (pu, pv in patch units, ph) to a bilinear patch and its walls:
  // the distance to the prism under the upper bounding plane
  // P = c0 + c1 u + c2 v + c3 (u + v) / 2 + max(0, -c3) / 2 >= H, since
  // (u + v - 1) / 2 <= uv <= (u + v) / 2 on the patch. The nearest point of a
  // convex polyhedron lies on a face whose half-space the point violates.
  double prism_bound2(double c0, double c1, double c2, double c3, double pu, double pv,
                      double ph) const {
    const double p0 = c0 + 0.5 * std::max(0.0, -c3);
    const double gx = (c1 + 0.5 * c3) * inv_h_, gy = (c2 + 0.5 * c3) * inv_h_;  // slopes
    const double X = pu * h_, Y = pv * h_, hs = h_;
    const double above = ph - (p0 + gx * X + gy * Y);
    double best2 = kInf;
    // 2D distance^2 from (a, z) to {0 <= a' <= len, z' <= z0 + g a'} (a side face).
    auto side2 = [](double a, double z, double z0, double g, double len) {
      if (a >= 0.0 && a <= len && z <= z0 + g * a) return 0.0;
      const double t = std::clamp((a + g * (z - z0)) / (len * (1.0 + g * g)), 0.0, 1.0);
      const double sa = t * len, sz = z0 + g * sa;
      double d2 = (a - sa) * (a - sa) + (z - sz) * (z - sz);
      for (const double e : {0.0, len}) {  // the vertical rays below the ends
        const double ze = std::min(z, z0 + g * e);
        d2 = std::min(d2, (a - e) * (a - e) + (z - ze) * (z - ze));
      }
      return d2;
    };
    if (above > 0.0) {  // the top face
      const double k = above / (1.0 + gx * gx + gy * gy);
      const double fx = X + k * gx, fy = Y + k * gy;  // foot on the plane
      if (fx >= 0.0 && fx <= hs && fy >= 0.0 && fy <= hs) {
        best2 = above * k;
      } else {
        // Along an edge the top is a line; the least distance to it, clamped.
        if (fx < 0.0 || fx > hs) {
          const double xe = fx < 0.0 ? 0.0 : hs, z0 = p0 + gx * xe;
          const double ye = std::clamp((Y + gy * (ph - z0)) / (1.0 + gy * gy), 0.0, hs);
          const double dz = z0 + gy * ye - ph;
          best2 = std::min(best2, (xe - X) * (xe - X) + (ye - Y) * (ye - Y) + dz * dz);
        }
        if (fy < 0.0 || fy > hs) {
          const double ye = fy < 0.0 ? 0.0 : hs, z0 = p0 + gy * ye;
          const double xe = std::clamp((X + gx * (ph - z0)) / (1.0 + gx * gx), 0.0, hs);
          const double dz = z0 + gx * xe - ph;
          best2 = std::min(best2, (xe - X) * (xe - X) + (ye - Y) * (ye - Y) + dz * dz);
        }
      }
    }
    if (X < 0.0 || X > hs) {
      const double xe = X < 0.0 ? 0.0 : hs;
      best2 = std::min(best2, (X - xe) * (X - xe) + side2(Y, ph, p0 + gx * xe, gy, hs));
    }
    if (Y < 0.0 || Y > hs) {
      const double ye = Y < 0.0 ? 0.0 : hs;
      best2 = std::min(best2, (Y - ye) * (Y - ye) + side2(X, ph, p0 + gy * ye, gx, hs));
    }
    if (!(best2 < kInf)) return 0.0;  // inside the prism
    return best2 * (1.0 - 4e-9);
  }

  // Depth-first search of one block (the heap's overflow path).
  void search_block(int level, int bi, int bj, double x, double y, double ph, Nearest& nb) const {
    if (block_bound2(level, bi, bj, x, y, ph) >= nb.d * nb.d) return;
    if (level == 0) {
      double c0, c1, c2, c3;
      if (patch_inside(bi, bj, c0, c1, c2, c3))
        evaluate(bi, bj, c0, c1, c2, c3, x - bi, y - bj, ph, nb);
      return;
    }
    const Level& C = levels_[level - 1];
    for (int ci = 2 * bi; ci <= std::min(2 * bi + 1, C.ny - 1); ++ci)
      for (int cj = 2 * bj; cj <= std::min(2 * bj + 1, C.nx - 1); ++cj)
        search_block(level - 1, ci, cj, x, y, ph, nb);
  }

  struct Ray {
    double on, oe, oh, dn, de, dh, inv_dn, inv_de;
    double x0, y0, du, dv, duv;  // origin and direction in patch units; du dv
    int sn, se;
  };
  struct Hit {
    double t = 0.0, dHdn = 0.0, dHde = 0.0;
    int wall_axis = -1;  // 0: entered through a north/south face, 1: east/west, -1: top surface
  };

  double node(int i, int j) const { return nodes_[static_cast<size_t>(i) * nx_ + j]; }
  static int clamp_index(double f) { return static_cast<int>(std::clamp(f, -1e9, 1e9)); }
  // floor() as an int, clamped to +-1e9, without a libm call (baseline x86-64 has no roundsd).
  static int ifloor(double x) {
    x = x >= -1e9 ? (x <= 1e9 ? x : 1e9) : -1e9;  // NaN -> -1e9
    const int i = static_cast<int>(x);
    return i - (static_cast<double>(i) > x);
  }

  static bool slab(double o, double d, double inv_d, double lo, double hi, double& t0, double& t1) {
    if (d == 0.0) return o >= lo && o <= hi && t0 <= t1;
    double a = (lo - o) * inv_d, b = (hi - o) * inv_d;
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a);
    t1 = std::min(t1, b);
    return t0 <= t1;
  }

  void build_pyramid() {
    // Per-patch maxima (float, rounded up: the bound stays conservative), then
    // 2 x 2 block maxima level by level, all in one array.
    has_nan_ = false;
    for (double v : nodes_) has_nan_ = has_nan_ || std::isnan(v);
    int dy = py_, dx = px_;
    levels_.clear();
    pyr_.clear();
    levels_.push_back({dy, dx, 0});
    pyr_.resize(static_cast<size_t>(dy) * dx);
    for (int i = 0; i < py_; ++i)
      for (int j = 0; j < px_; ++j) {
        double c0, c1, c2, c3;
        const double m = patch(i, j, c0, c1, c2, c3)
                             ? std::max({c0, c0 + c1, c0 + c2, c0 + c1 + c2 + c3})
                             : -kInf;
        pyr_[static_cast<size_t>(i) * px_ + j] = round_up(m);
      }
    // Per-patch minima (rounded down) for the distance bounds: +inf without a
    // surface, -inf where a wall may go down (nearest columns, open edges).
    pyr_min_.assign(pyr_.size(), std::numeric_limits<float>::infinity());
    const bool walls = !nearest_ && (has_nan_ || !extend_);
    for (int i = 0; i < py_; ++i)
      for (int j = 0; j < px_; ++j) {
        double c0, c1, c2, c3;
        double m = kInf;
        if (patch(i, j, c0, c1, c2, c3)) {
          m = std::min({c0, c0 + c1, c0 + c2, c0 + c1 + c2 + c3});
          if (nearest_ || (walls && (open_edge(i, j, -1, 0) || open_edge(i, j, 1, 0) ||
                                     open_edge(i, j, 0, -1) || open_edge(i, j, 0, 1))))
            m = -kInf;
        }
        pyr_min_[static_cast<size_t>(i) * px_ + j] = -round_up(-m);
      }
    while (dy > 1 || dx > 1) {
      const int ny = (dy + 1) / 2, nx = (dx + 1) / 2;
      const size_t lo = levels_.back().offset, off = pyr_.size();
      pyr_.resize(off + static_cast<size_t>(ny) * nx, -std::numeric_limits<float>::infinity());
      pyr_min_.resize(pyr_.size(), std::numeric_limits<float>::infinity());
      for (int i = 0; i < dy; ++i)
        for (int j = 0; j < dx; ++j) {
          const size_t up = off + static_cast<size_t>(i / 2) * nx + j / 2,
                       dn = lo + static_cast<size_t>(i) * dx + j;
          pyr_[up] = std::max(pyr_[up], pyr_[dn]);
          pyr_min_[up] = std::min(pyr_min_[up], pyr_min_[dn]);
        }
      levels_.push_back({ny, nx, off});
      dy = ny;
      dx = nx;
    }
    for (size_t l = 0; l < levels_.size() && l < kMaxLevels; ++l)
      block_m_[l] = h_ * static_cast<double>(1ull << l);
  }

  static float round_up(double m) {
    if (std::isinf(m)) return static_cast<float>(m);
    float f = static_cast<float>(m);
    if (static_cast<double>(f) < m) f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return f;
  }

  // Coefficients of a patch inside the lattice (no clamping).
  bool patch_inside(int i, int j, double& c0, double& c1, double& c2, double& c3) const {
    if (nearest_) {
      c0 = node(i, j);
      c1 = c2 = c3 = 0.0;
      return !has_nan_ || !std::isnan(c0);
    }
    const double* r0 = &nodes_[static_cast<size_t>(i) * nx_ + j];
    const double* r1 = r0 + nx_;
    const double a00 = r0[0], a01 = r0[1], a10 = r1[0], a11 = r1[1];
    c0 = a00;
    c1 = a10 - a00;
    c2 = a01 - a00;
    c3 = a11 - a10 - a01 + a00;
    return !has_nan_ || !std::isnan(c0 + c1 + c2 + c3);
  }

  // Exact first entry into the solid of patch (i, j) for t in [ta, tb].
  bool patch_hit(const Ray& r, int i, int j, double ta, double tb, int entry_axis, Hit& hit) const {
    double c0, c1, c2, c3;
    if (!patch(i, j, c0, c1, c2, c3)) return false;
    return patch_hit_c(r, i, j, c0, c1, c2, c3, ta, tb, entry_axis, hit);
  }

  bool patch_hit_c(const Ray& r, int i, int j, double c0, double c1, double c2, double c3,
                   double ta, double tb, int entry_axis, Hit& hit) const {
    const Quad q = quad(r, i, j, c0, c1, c2, c3, ta);
    return solve(r, q, c1, c2, c3, ta, tb - ta, entry_axis, hit);
  }

  // Along the ray in patch (i, j), from t = ta: the ray's height minus the
  // surface's, f(s) = c + b s + a s^2 with s = t - ta (thesis 4.3, exact).
  struct Quad {
    double ua, va, c, b, a;  // (ua, va): the ray at ta in patch units
  };
  static Quad quad(const Ray& r, int i, int j, double c0, double c1, double c2, double c3,
                   double ta) {
    Quad q;
    q.ua = r.x0 + ta * r.du - i;
    q.va = r.y0 + ta * r.dv - j;
    const double ha = r.oh + ta * r.dh;
    q.c = ha - (c0 + c1 * q.ua + c2 * q.va + c3 * q.ua * q.va);
    q.b = r.dh - (c1 * r.du + c2 * r.dv + c3 * (q.ua * r.dv + q.va * r.du));
    q.a = -c3 * r.duv;
    return q;
  }

  // The first entry into the solid for s in [0, len]; false when there is none.
  // Whether there is one is decided without a branch (it is unpredictable for
  // random rays); only an entry is then located.
  bool solve(const Ray& r, const Quad& q, double c1, double c2, double c3, double ta, double len,
             int entry_axis, Hit& hit) const {
    const double a = q.a, b = q.b, c = q.c;
    const double fl = c + len * (b + a * len);
    // Both ends above: a hit needs a dip (a > 0) with its vertex inside and below.
    const double sv = -b / (2.0 * a);
    const double fv = c + sv * (b + a * sv);
    const bool at_start = c <= kGrazeTol, at_end = fl <= kGrazeTol;
    const bool dip = (a > 0.0) & (sv > 0.0) & (sv < len) & (fv <= kGrazeTol);
    if (!(at_start | at_end | dip)) return false;
    double s;
    if (at_start) {
      s = 0.0;
      hit.wall_axis = (c < -1e-7 && ta > 0.0) ? entry_axis : -1;
    } else {
      s = first_root(a, b, c, at_end ? len : sv);
      hit.wall_axis = -1;
    }
    hit.t = ta + s;
    const double u = q.ua + s * r.du, v = q.va + s * r.dv;
    hit.dHdn = (c1 + c3 * v) * inv_h_;
    hit.dHde = (c2 + c3 * u) * inv_h_;
    return true;
  }

  // Smallest root of c + b s + a s^2 in [0, hi], given f(0) > 0 >= f(hi) (to tolerance).
  static double first_root(double a, double b, double c, double hi) {
    double s = hi;
    if (std::fabs(a) * hi < 1e-12 * (std::fabs(b) + 1e-300)) {
      if (b < 0.0) s = -c / b;
    } else {
      const double disc = b * b - 4.0 * a * c;
      if (disc <= 0.0) {
        s = -b / (2.0 * a);
      } else {
        const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
        // With c > 0 the first root is c / q where f falls at 0 (b < 0: then
        // c / q is the lesser positive root), else q / a (a < 0, one positive root).
        s = b < 0.0 ? c / q : q / a;
        if (!std::isfinite(s)) s = hi;
      }
    }
    return std::clamp(s, 0.0, hi);
  }

  // Level-0 DDA over any patches (used outside the lattice rectangle).
  bool outside(const Ray& r, double ta, double tb, Hit& hit) const {
    if (ta > tb) return false;
    if (!extend_) {
      // Constant surface (or none) outside: a plane.
      if (std::isnan(out_value_)) return false;
      const double ha = r.oh + ta * r.dh;
      if (ha <= out_value_ + kGrazeTol) {
        hit.t = ta;
        hit.wall_axis = -1;
        hit.dHdn = hit.dHde = 0.0;
        // Entering the outside plane from the grid through its border is a wall.
        if (ta > 0.0 && ha < out_value_ - 1e-7) hit.wall_axis = entry_axis_at(r, ta);
        return true;
      }
      if (r.dh >= 0.0) return false;
      const double t = ta + (ha - out_value_) / (-r.dh);
      if (t > tb) return false;
      hit.t = t;
      hit.wall_axis = -1;
      hit.dHdn = hit.dHde = 0.0;
      return true;
    }
    const double tl = ta + std::min(1e-9, 0.5 * (tb - ta));
    int i = ifloor(((r.on + tl * r.dn - pn0_) * inv_h_));
    int j = ifloor(((r.oe + tl * r.de - pe0_) * inv_h_));
    double t = ta;
    int axis = ta > 0.0 ? entry_axis_at(r, ta) : -1;
    for (int guard = 0; guard < 10'000'000; ++guard) {
      const double tn = r.sn > 0 ? (pn0_ + (i + 1) * h_ - r.on) * r.inv_dn
                                 : (r.sn < 0 ? (pn0_ + i * h_ - r.on) * r.inv_dn : kInf);
      const double te = r.se > 0 ? (pe0_ + (j + 1) * h_ - r.oe) * r.inv_de
                                 : (r.se < 0 ? (pe0_ + j * h_ - r.oe) * r.inv_de : kInf);
      double tx = std::min({tn, te, tb});
      if (tx < t) tx = t;
      if (patch_hit(r, i, j, t, tx, axis, hit)) return true;
      if (tx >= tb) return false;
      if (tn < te) {
        i += r.sn;
        axis = 0;
      } else if (te < tn) {
        j += r.se;
        axis = 1;
      } else {
        i += r.sn;
        j += r.se;
        axis = 0;
      }
      t = tx;
    }
    return false;
  }

  // Which lattice face the ray crosses at ta (for wall normals at the rectangle border).
  int entry_axis_at(const Ray& r, double ta) const {
    const double n = r.on + ta * r.dn, e = r.oe + ta * r.de;
    const double dn = std::min(std::fabs(n - pn0_), std::fabs(n - (pn0_ + py_ * h_)));
    const double de = std::min(std::fabs(e - pe0_), std::fabs(e - (pe0_ + px_ * h_)));
    return dn <= de ? 0 : 1;
  }

  // A ray whose span [ta, tb] crosses 6 patches or less walks level 0 only.
  static bool short_ray(const Ray& r, double span) {
    return span * span * (r.du * r.du + r.dv * r.dv) <= 36.0;
  }

  // Level-0 2D DDA (Amanatides & Woo, incremental crossings) for short rays:
  // patches whose maximum lies below the ray are skipped, the others get the
  // exact test (thesis 4.3). The ray's height is carried from patch to patch
  // and the maximum's index follows the steps.
  template <bool kNear>
  bool inside_level0(const Ray& r, double ta, double tb, int i, int j, Hit& hit) const {
    const double bn = (pn0_ + (i + (r.sn > 0)) * h_ - r.on) * r.inv_dn;  // next crossings
    const double be = (pe0_ + (j + (r.se > 0)) * h_ - r.oe) * r.inv_de;
    double tmn = r.sn ? bn : kInf, tme = r.se ? be : kInf;
    const double dtn = r.sn ? h_ * std::fabs(r.inv_dn) : kInf;
    const double dte = r.se ? h_ * std::fabs(r.inv_de) : kInf;
    const double* nd = nodes_.data();
    const float* m0 = pyr_.data();
    const ptrdiff_t stride = nx_, dk_n = r.sn * static_cast<ptrdiff_t>(px_);
    ptrdiff_t k = static_cast<ptrdiff_t>(i) * px_ + j;  // this patch's maximum: m0[k]
    double t = ta;
    // The ray's height (less the graze tolerance) where it enters this patch.
    const double oh = r.oh - kGrazeTol;
    double h_in = oh + t * r.dh;
    int axis = ta > 0.0 ? entry_axis_at(r, ta) : -1;
    for (int guard = 0; guard < 100'000'000; ++guard) {
      double tx = tmn < tme ? tmn : tme;
      if (tx > tb) tx = tb;
      if (tx < t) tx = t;
      const double h_out = oh + tx * r.dh;
      // (Patches without a surface have the maximum -inf.)
      if (std::min(h_in, h_out) <= static_cast<double>(m0[k])) {
        const double* p0 = nd + i * stride + j;
        double c0, c1, c2, c3;
        if constexpr (kNear) {
          c0 = p0[0];
          c1 = c2 = c3 = 0.0;
        } else {
          const double a00 = p0[0], a01 = p0[1], a10 = p0[stride], a11 = p0[stride + 1];
          c0 = a00;
          c1 = a10 - a00;
          c2 = a01 - a00;
          c3 = a11 - a10 - a01 + a00;
        }
        if (patch_hit_c(r, i, j, c0, c1, c2, c3, t, tx, axis, hit)) return true;
      }
      if (tx >= tb) return false;
      if (tmn < tme) {
        i += r.sn;
        k += dk_n;
        tmn += dtn;
        axis = 0;
      } else if (tme < tmn) {
        j += r.se;
        k += r.se;
        tme += dte;
        axis = 1;
      } else {
        i += r.sn;
        j += r.se;
        k += dk_n + r.se;
        tmn += dtn;
        tme += dte;
        axis = 0;
      }
      if (static_cast<unsigned>(i) >= static_cast<unsigned>(py_) ||
          static_cast<unsigned>(j) >= static_cast<unsigned>(px_))
        return false;
      t = tx;
      h_in = h_out;
    }
    return false;
  }

  // Hierarchical traversal inside the lattice rectangle: skip blocks whose
  // maximum lies below the ray, descend where it does not, exact test per patch.
  // Rays shorter than a few cells walk level 0 only (a plain 2D DDA).
  bool inside(const Ray& r, double ta, double tb, Hit& hit) const {
    if (ta > tb) return false;
    const int top = static_cast<int>(levels_.size()) - 1;
    int lstart = 0;
    if (!short_ray(r, tb - ta)) {
      const double len_cells = (tb - ta) * std::sqrt(r.du * r.du + r.dv * r.dv);
      while (lstart < top && lstart + 1 < kMaxLevels &&
             static_cast<double>(1 << lstart) < len_cells)
        ++lstart;
    }
    const double tl = ta + std::min(1e-9, 0.5 * (tb - ta));
    const int i0 = std::clamp(ifloor(((r.on + tl * r.dn - pn0_) * inv_h_)), 0, py_ - 1);
    const int j0 = std::clamp(ifloor(((r.oe + tl * r.de - pe0_) * inv_h_)), 0, px_ - 1);
    if (lstart == 0)
      return nearest_ ? inside_level0<true>(r, ta, tb, i0, j0, hit)
                      : inside_level0<false>(r, ta, tb, i0, j0, hit);
    int lv = lstart;
    int bi = i0 >> lv, bj = j0 >> lv;
    double t = ta;
    // The ray's height (less the graze tolerance) where it enters this block.
    const double oh = r.oh - kGrazeTol;
    double h_in = oh + t * r.dh;
    int axis = ta > 0.0 ? entry_axis_at(r, ta) : -1;
    const int an = r.sn > 0 ? 1 : 0, ae = r.se > 0 ? 1 : 0;
    for (int guard = 0; guard < 100'000'000; ++guard) {
      const double s = block_m_[lv];
      const double tn = r.sn ? (pn0_ + (bi + an) * s - r.on) * r.inv_dn : kInf;
      const double te = r.se ? (pe0_ + (bj + ae) * s - r.oe) * r.inv_de : kInf;
      double tx = tn < te ? tn : te;
      if (tx > tb) tx = tb;
      if (tx < t) tx = t;
      const double h_out = oh + tx * r.dh;
      const Level& L = levels_[lv];
      if (std::min(h_in, h_out) <=
          static_cast<double>(pyr_[L.offset + static_cast<size_t>(bi) * L.nx + bj])) {
        if (lv > 0) {
          // Descend into the child block that holds the ray at t.
          --lv;
          const double inv_sc = inv_h_ / static_cast<double>(1 << lv);
          const Level& C = levels_[lv];
          {
            // The 2 x 2 children are read next, and their patches' nodes
            // likely: ask for them all at once (cache misses overlap).
            const int r0 = 2 * bi, r1 = std::min(2 * bi + 1, C.ny - 1), col = 2 * bj;
            __builtin_prefetch(&pyr_[C.offset + static_cast<size_t>(r0) * C.nx + col]);
            __builtin_prefetch(&pyr_[C.offset + static_cast<size_t>(r1) * C.nx + col]);
            if (lv == 0)
              for (int row = r0; row <= std::min(r0 + 2, ny_ - 1); ++row)
                __builtin_prefetch(&nodes_[static_cast<size_t>(row) * nx_ + col]);
          }
          const int ci = ifloor(((r.on + t * r.dn - pn0_) * inv_sc));
          const int cj = ifloor(((r.oe + t * r.de - pe0_) * inv_sc));
          bi = std::clamp(ci, 2 * bi, std::min(2 * bi + 1, C.ny - 1));
          bj = std::clamp(cj, 2 * bj, std::min(2 * bj + 1, C.nx - 1));
          continue;
        }
        double c0, c1, c2, c3;
        if (patch_inside(bi, bj, c0, c1, c2, c3) &&
            patch_hit_c(r, bi, bj, c0, c1, c2, c3, t, tx, axis, hit))
          return true;
      }
      if (tx >= tb) return false;
      const int pi = bi >> 1, pj = bj >> 1;
      if (tn < te) {
        bi += r.sn;
        axis = 0;
      } else if (te < tn) {
        bj += r.se;
        axis = 1;
      } else {
        bi += r.sn;
        bj += r.se;
        axis = 0;
      }
      if (bi < 0 || bi >= L.ny || bj < 0 || bj >= L.nx) return false;
      t = tx;
      h_in = h_out;
      // Ascend when the step left the parent block (the parent was not yet tested).
      if (lv < lstart && ((bi >> 1) != pi || (bj >> 1) != pj)) {
        ++lv;
        bi >>= 1;
        bj >>= 1;
      }
    }
    return false;
  }

  // Whether the edge between patch (i, j) and its neighbour (i + di, j + dj) is a
  // discontinuity: the neighbour has no surface, or it is the constant outside.
  bool open_edge(int i, int j, int di, int dj) const {
    const int ni = i + di, nj = j + dj;
    const bool in_here = i >= 0 && i < py_ && j >= 0 && j < px_;
    const bool in_there = ni >= 0 && ni < py_ && nj >= 0 && nj < px_;
    if (!extend_ && in_here != in_there) return true;
    double a, b, c, d;
    return !patch(ni, nj, a, b, c, d);
  }

  // Distance to the walls of patch (i, j)'s column on its open edges; updates d, u, v, hq.
  void wall_distance(int i, int j, double c0, double c1, double c2, double c3, double pu, double pv,
                     double ph, double& d, double& u, double& v, double& hq) const {
    // Edges: (fixed coordinate, value, neighbour step). Along each edge the top is linear.
    struct Edge {
      bool along_v;  // the edge runs along v (u fixed), else along u (v fixed)
      double fixed;  // the fixed coordinate (0 or 1)
      int di, dj;
    };
    static constexpr Edge kEdges[4] = {
        {true, 0.0, -1, 0}, {true, 1.0, 1, 0}, {false, 0.0, 0, -1}, {false, 1.0, 0, 1}};
    for (const Edge& e : kEdges) {
      if (!open_edge(i, j, e.di, e.dj)) continue;
      // Top line H(s) = ha + (hb - ha) s, s in [0, 1] along the edge.
      double ha, hb, along, perp;
      if (e.along_v) {
        ha = c0 + c1 * e.fixed;
        hb = ha + c2 + c3 * e.fixed;
        along = pv;
        perp = pu - e.fixed;
      } else {
        ha = c0 + c2 * e.fixed;
        hb = ha + c1 + c3 * e.fixed;
        along = pu;
        perp = pv - e.fixed;
      }
      // Closest point of the wall {0 <= s <= 1, height <= H(s)} in the wall's plane (metres).
      const double x = along * h_, len = h_;
      double bx, by, best2;
      const double sc = std::clamp(x / len, 0.0, 1.0);
      if (x >= 0.0 && x <= len && ph <= ha + (hb - ha) * sc) {
        bx = x, by = ph, best2 = 0.0;
      } else {
        // The top segment from (0, ha) to (len, hb).
        const double dx = len, dy = hb - ha;
        const double t =
            std::clamp(((x - 0.0) * dx + (ph - ha) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
        bx = t * dx, by = ha + t * dy;
        best2 = (x - bx) * (x - bx) + (ph - by) * (ph - by);
        // The two vertical sides below the top's ends.
        for (const auto& [sx, top] : {std::pair{0.0, ha}, {len, hb}}) {
          const double yy = std::min(ph, top);
          const double d2 = (x - sx) * (x - sx) + (ph - yy) * (ph - yy);
          if (d2 < best2) best2 = d2, bx = sx, by = yy;
        }
      }
      const double dp = perp * h_;
      const double dist = std::sqrt(best2 + dp * dp);
      if (dist < d) {
        d = dist;
        hq = by;
        if (e.along_v) {
          u = e.fixed;
          v = bx / h_;
        } else {
          v = e.fixed;
          u = bx / h_;
        }
      }
    }
  }

  // Least distance from the point (pu, pv in patch units, ph) to the patch surface.
  double patch_distance(double c0, double c1, double c2, double c3, double pu, double pv, double ph,
                        double& u, double& v, double& hq, const double* start = nullptr) const {
    u = std::clamp(pu, 0.0, 1.0);
    v = std::clamp(pv, 0.0, 1.0);
    if (nearest_) {  // a column: top face plus walls, exact
      hq = std::min(ph, c0);
      const double du = h_ * (pu - u), dv = h_ * (pv - v), dz = ph - hq;
      return std::sqrt(du * du + dv * dv + dz * dz);
    }
    // Projected Newton on |S(u, v) - p|^2, S = (h u, h v, H(u, v)), from two
    // starts (the projection and the best of the corners and centre); the lesser
    // wins. One start suffices where dist2 is provably convex (below).
    const double h2 = h_ * h_;
    auto dist2 = [&](double uu, double vv, double& dz) {
      const double du = h_ * (uu - pu), dv = h_ * (vv - pv);
      dz = c0 + c1 * uu + c2 * vv + c3 * uu * vv - ph;
      return du * du + dv * dv + dz * dz;
    };
    auto solve = [&](double& uu, double& vv) {
      double rz;  // H - ph at (uu, vv)
      double f0 = dist2(uu, vv, rz);
      for (int it = 0; it < 30; ++it) {
        const double hu = c1 + c3 * vv, hv = c2 + c3 * uu;
        const double gu = h2 * (uu - pu) + hu * rz, gv = h2 * (vv - pv) + hv * rz;
        const double a11 = h2 + hu * hu, a22 = h2 + hv * hv;
        double a12 = hu * hv + rz * c3;
        double det = a11 * a22 - a12 * a12;
        if (det <= 1e-12 * a11 * a22) {  // not convex here: Gauss-Newton
          a12 = hu * hv;
          det = a11 * a22 - a12 * a12;
        }
        double su = -(a22 * gu - a12 * gv) / det, sv = -(a11 * gv - a12 * gu) / det;
        // Active set: a coordinate on its bound with the gradient pushing outwards stays there.
        const bool fix_u = (uu <= 0.0 && gu > 0.0) || (uu >= 1.0 && gu < 0.0);
        const bool fix_v = (vv <= 0.0 && gv > 0.0) || (vv >= 1.0 && gv < 0.0);
        if (fix_u && fix_v) break;
        if (fix_u) {
          su = 0.0;
          sv = -gv / a22;
        } else if (fix_v) {
          sv = 0.0;
          su = -gu / a11;
        }
        double nu = std::clamp(uu + su, 0.0, 1.0), nv = std::clamp(vv + sv, 0.0, 1.0);
        // Never go uphill: halve the step until the distance does not grow. A
        // step below 1e-9 that does not descend is rounding: converged.
        double nz;
        double f1 = dist2(nu, nv, nz);
        if (f1 > f0 && std::fabs(nu - uu) + std::fabs(nv - vv) < 1e-9) break;
        int k = 0;
        for (; k < 20 && f1 > f0; ++k) {
          nu = 0.5 * (nu + uu);
          nv = 0.5 * (nv + vv);
          if (k < 19) f1 = dist2(nu, nv, nz);
        }
        const double step = std::fabs(nu - uu) + std::fabs(nv - vv);
        uu = nu;
        vv = nv;
        f0 = k == 20 ? dist2(uu, vv, nz) : f1;
        rz = nz;
        if (step < 1e-12 || k == 20) break;  // converged, or no descent: stalled
      }
      return f0;
    };
    // dist2 is strictly convex on the patch where the determinant of its Hessian
    // / 2, [[h^2 + Hu^2, Hu Hv + e], [Hu Hv + e, h^2 + Hv^2]] with e = (H - ph) c3,
    // h^4 - e^2 + h^2 (Hu^2 + Hv^2) - 2 Hu Hv e, stays positive: bounded below
    // from the ranges of |Hu|, |Hv| (linear along the patch) and |e|. Then its
    // one minimum is that of any start ending on a KKT point (the other start
    // would find it again), and a given start (a nearby query's answer) may serve.
    const double hlo = std::min({c0, c0 + c1, c0 + c2, c0 + c1 + c2 + c3}),
                 hhi = std::max({c0, c0 + c1, c0 + c2, c0 + c1 + c2 + c3});
    const double e = std::max(std::fabs(hlo - ph), std::fabs(hhi - ph)) * std::fabs(c3);
    auto range = [](double a, double b, double& lo, double& hi) {  // of |x|, x in [a, b]
      lo = a * b <= 0.0 ? 0.0 : std::min(std::fabs(a), std::fabs(b));
      hi = std::max(std::fabs(a), std::fabs(b));
    };
    double hu_lo, hu_hi, hv_lo, hv_hi;
    range(c1, c1 + c3, hu_lo, hu_hi);
    range(c2, c2 + c3, hv_lo, hv_hi);
    const bool convex =
        h2 * h2 - e * e + h2 * (hu_lo * hu_lo + hv_lo * hv_lo) - 2.0 * hu_hi * hv_hi * e >
        0.01 * h2 * h2;
    auto kkt = [&](double uu, double vv) {
      const double hu = c1 + c3 * vv, hv = c2 + c3 * uu;
      const double rz = c0 + c1 * uu + c2 * vv + c3 * uu * vv - ph;
      const double gu = h2 * (uu - pu) + hu * rz, gv = h2 * (vv - pv) + hv * rz;
      const double tol = 1e-9 * (h2 + std::fabs(rz) * (std::fabs(hu) + std::fabs(hv)));
      auto ok = [tol](double w, double g) {
        return w <= 0.0 ? g >= -tol : (w >= 1.0 ? g <= tol : std::fabs(g) <= tol);
      };
      return ok(uu, gu) && ok(vv, gv);
    };
    if (convex && start) {
      double su = std::clamp(start[0], 0.0, 1.0), sv = std::clamp(start[1], 0.0, 1.0);
      const double fs = solve(su, sv);
      if (kkt(su, sv)) {
        u = su;
        v = sv;
        hq = c0 + c1 * u + c2 * v + c3 * u * v;
        return std::sqrt(fs);
      }
    }
    double f1 = solve(u, v);
    if (convex && kkt(u, v)) {
      hq = c0 + c1 * u + c2 * v + c3 * u * v;
      return std::sqrt(f1);
    }
    double dz;
    double bu = 0.5, bv = 0.5, bf = dist2(0.5, 0.5, dz);
    for (const auto& [cu, cv] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}}) {
      const double f = dist2(cu, cv, dz);
      if (f < bf) bf = f, bu = cu, bv = cv;
    }
    if (const double f2 = solve(bu, bv); f2 < f1) {
      f1 = f2;
      u = bu;
      v = bv;
    }
    hq = c0 + c1 * u + c2 * v + c3 * u * v;
    return std::sqrt(f1);
  }

  double zsign_;
  double h_, inv_h_;
  bool nearest_;
  int ny_ = 0, nx_ = 0, py_ = 0, px_ = 0;
  double n_center0_ = 0, e_center0_ = 0, pn0_ = 0, pe0_ = 0;
  double pn1_ = 0, pe1_ = 0;  // the lattice's far edges
  bool extend_ = true;
  double out_value_ = kNaN;
  std::vector<double> nodes_;
  struct Level {
    int ny, nx;
    size_t offset;
  };
  static constexpr int kMaxLevels = 31;
  std::vector<Level> levels_;
  std::vector<float> pyr_;      // block maxima of every level (level 0: per patch)
  std::vector<float> pyr_min_;  // block minima, same layout (for distance bounds)
  std::array<double, kMaxLevels> block_m_{};
  bool has_nan_ = false;
};

World::World(const AscGrid& bottom, std::optional<AscGrid> ice, const WorldOptions& options)
    : options_(options) {
  for (double v : bottom.data)
    if (std::isnan(v))
      throw runtime::ConfigError("bottom grid: NODATA cells are not allowed in a bottom grid");
  if (bottom.ncols < 2 || bottom.nrows < 2 || !(bottom.cell_m > 0.0) ||
      bottom.data.size() != static_cast<size_t>(bottom.ncols) * bottom.nrows)
    throw runtime::ConfigError("bottom grid: inconsistent dimensions");
  if (options.bottom_outside.mode == Outside::Mode::kConstant &&
      !std::isfinite(options.bottom_outside.elevation_m))
    throw runtime::ConfigError(
        "world options: a constant bottom outside the grid needs a finite elevation");
  bottom_ = std::make_unique<Heightfield>(bottom, 1.0, options.interpolation,
                                          options.bottom_outside, -1.0);
  if (ice) {
    if (ice->ncols < 2 || ice->nrows < 2 || !(ice->cell_m > 0.0) ||
        ice->data.size() != static_cast<size_t>(ice->ncols) * ice->nrows)
      throw runtime::ConfigError("ice grid: inconsistent dimensions");
    ice_ =
        std::make_unique<Heightfield>(*ice, -1.0, options.interpolation, options.ice_outside, 1.0);
  }
}

World World::load(const std::string& bottom_path, const std::optional<std::string>& ice_path,
                  const WorldOptions& options) {
  AscGrid b = load_asc(bottom_path);
  std::optional<AscGrid> i;
  if (ice_path) i = load_asc(*ice_path);
  try {
    return World(b, std::move(i), options);
  } catch (const runtime::ConfigError& e) {
    throw runtime::ConfigError(bottom_path + ": " + e.what());
  }
}

World World::flat(double bottom_depth_m, std::optional<double> ice_depth_m, double half_size_m,
                  double cell_m) {
  AscGrid g;
  g.ncols = g.nrows = std::max(2, static_cast<int>(std::ceil(2.0 * half_size_m / cell_m)));
  g.cell_m = cell_m;
  g.xll_east_m = g.yll_north_m = -0.5 * g.ncols * cell_m;
  g.data.assign(static_cast<size_t>(g.ncols) * g.nrows, -bottom_depth_m);
  std::optional<AscGrid> ice;
  if (ice_depth_m) {
    ice = g;
    std::fill(ice->data.begin(), ice->data.end(), -*ice_depth_m);
  }
  return World(g, std::move(ice));
}

World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

double World::bottom_depth_m(double north_m, double east_m) const {
  return -bottom_->value(north_m, east_m);
}

std::optional<double> World::ice_depth_m(double north_m, double east_m) const {
  if (!ice_) return std::nullopt;
  const double v = ice_->value(north_m, east_m);
  if (std::isnan(v)) return std::nullopt;
  return v;
}

bool World::has_ice() const {
  return ice_ != nullptr;
}

RayHit World::cast_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                       double max_range_m) const {
  RayHit out;
  out.range_m = max_range_m;
  const double o[3] = {origin.x(), origin.y(), origin.z()};
  const double d[3] = {dir.x(), dir.y(), dir.z()};
  if (!(max_range_m >= 0.0) || !origin.allFinite() || !dir.allFinite()) return out;
  double t = 0.0;
  Eigen::Vector3d nrm;
  if (bottom_->cast(o, d, max_range_m, t, nrm)) {
    out.range_m = t;
    out.kind = HitKind::kBottom;
    out.normal_ned = nrm;
  }
  if (ice_ && ice_->cast(o, d, out.range_m, t, nrm) &&
      (out.kind == HitKind::kNone || t < out.range_m)) {
    out.range_m = t;
    out.kind = HitKind::kIce;
    out.normal_ned = nrm;
  }
  if (out.kind != HitKind::kNone) out.point_ned = origin + out.range_m * dir;
  return out;
}

Distance World::least_distance(const Eigen::Vector3d& p) const {
  return least_distance(p, Eigen::Vector3d::Constant(kNaN));
}

Distance World::least_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& near_ned) const {
  constexpr double kMaxSearch = 500.0;  // [m] surfaces farther than this are not searched
  const Eigen::Vector3d* near = near_ned.allFinite() ? &near_ned : nullptr;
  Distance b = bottom_->distance(p, kMaxSearch, near);
  if (std::isfinite(b.distance_m)) b.kind = HitKind::kBottom;
  if (ice_) {
    Distance i = ice_->distance(p, std::min(kMaxSearch, std::max(b.distance_m, 0.0)), near);
    if (std::isfinite(i.distance_m) && i.distance_m < b.distance_m) {
      i.kind = HitKind::kIce;
      return i;
    }
  }
  return b;
}

Distance World::least_distance_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       double tol, double beyond_m) const {
  // The squared distance to any set obeys |x|^2 - f(x)^2 convex (a maximum of linear
  // functions), so between samples fa, fb a distance l apart, at fraction u:
  //   f^2 >= (1 - u) fa^2 + u fb^2 - u (1 - u) l^2.
  // Intervals whose bound can still beat the best sample by more than tol are halved; the
  // rest are done. Ends and middle first; each sample starts from the previous one's closest
  // point (the same result, faster).
  Eigen::Vector3d near = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  Distance best;
  auto f = [&](double s) {
    const Distance d = least_distance(a + s * (b - a), near);
    if (d.kind != HitKind::kNone) near = d.closest_ned;
    if (d.distance_m < best.distance_m) best = d;
    return d.distance_m;
  };
  const double len = (b - a).norm();
  const double f0 = f(0.0), fm = f(0.5), f1 = f(1.0);
  // 1-Lipschitz: with the middle farther than beyond_m + len / 2, so is the whole segment.
  if (!std::isfinite(best.distance_m) || fm - 0.5 * len > beyond_m) return best;
  struct Interval {
    double s0, s1, f0, f1;
  };
  std::array<Interval, 64> stack{};
  int n = 0;
  stack[n++] = {0.0, 0.5, f0, fm};
  stack[n++] = {0.5, 1.0, fm, f1};
  while (n > 0) {
    const Interval iv = stack[--n];
    const double l = len * (iv.s1 - iv.s0);
    const double l2 = l * l, fa2 = iv.f0 * iv.f0, fb2 = iv.f1 * iv.f1;
    const double u = l2 > 0.0 ? std::clamp((fa2 + l2 - fb2) / (2.0 * l2), 0.0, 1.0) : 0.0;
    const double bound2 = (1.0 - u) * fa2 + u * fb2 - u * (1.0 - u) * l2;
    if (std::sqrt(std::max(bound2, 0.0)) >= best.distance_m - tol || n + 2 > 64) continue;
    const double sm = 0.5 * (iv.s0 + iv.s1), fmid = f(sm);
    stack[n++] = {iv.s0, sm, iv.f0, fmid};
    stack[n++] = {sm, iv.s1, fmid, iv.f1};
  }
  return best;
}

double World::north_min_m() const {
  return bottom_->n_center0();
}
double World::north_max_m() const {
  return bottom_->n_center0() + (bottom_->ny() - 1) * bottom_->cell();
}
double World::east_min_m() const {
  return bottom_->e_center0();
}
double World::east_max_m() const {
  return bottom_->e_center0() + (bottom_->nx() - 1) * bottom_->cell();
}
double World::cell_m() const {
  return bottom_->cell();
}

RayHit march_ray(const World& world, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                 double max_range_m, double step_m, bool refine) {
  // Thesis table 4.2: step along the ray until below the bottom or above the ice.
  auto solid = [&](double t, HitKind& kind) {
    const Eigen::Vector3d p = o + t * d;
    if (p.z() >= world.bottom_depth_m(p.x(), p.y())) {
      kind = HitKind::kBottom;
      return true;
    }
    const auto ice = world.ice_depth_m(p.x(), p.y());
    if (ice && p.z() <= *ice) {
      kind = HitKind::kIce;
      return true;
    }
    return false;
  };
  RayHit out;
  out.range_m = max_range_m;
  HitKind kind = HitKind::kNone;
  double prev = 0.0;
  for (double t = 0.0;; t += step_m) {
    const double tc = std::min(t, max_range_m);
    if (solid(tc, kind)) {
      double lo = prev, hi = tc;
      if (refine && tc > 0.0) {
        for (int k = 0; k < 60; ++k) {
          const double mid = 0.5 * (lo + hi);
          HitKind km;
          if (solid(mid, km))
            hi = mid, kind = km;
          else
            lo = mid;
        }
      }
      out.range_m = hi;
      out.kind = kind;
      out.point_ned = o + hi * d;
      return out;
    }
    prev = tc;
    if (tc >= max_range_m) break;
  }
  return out;
}

}  // namespace auvsil::world
