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
    r.inv_dn = r.dn != 0.0 ? 1.0 / r.dn : kInf;
    r.inv_de = r.de != 0.0 ? 1.0 / r.de : kInf;
    r.sn = r.dn > 0 ? 1 : (r.dn < 0 ? -1 : 0);
    r.se = r.de > 0 ? 1 : (r.de < 0 ? -1 : 0);
    Hit hit;
    // The ray's interval inside the lattice rectangle (slab method).
    double t_in = 0.0, t_out = tmax;
    const double n_lo = pn0_, n_hi = pn0_ + py_ * h_, e_lo = pe0_, e_hi = pe0_ + px_ * h_;
    bool crosses = slab(r.on, r.dn, r.inv_dn, n_lo, n_hi, t_in, t_out) &&
                   slab(r.oe, r.de, r.inv_de, e_lo, e_hi, t_in, t_out);
    bool found = false;
    if (!crosses) {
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
    else
      normal = Eigen::Vector3d(-hit.dHdn, -hit.dHde, zsign_).normalized();
    return true;
  }

  // Least distance from (n, e, z) to this solid; negative inside (vertical penetration).
  Distance distance(const Eigen::Vector3d& p, double max_search_m) const {
    Distance best;
    const double ph = zsign_ * p.z();
    const double hc = value(p.x(), p.y());
    double best_d = max_search_m;
    Eigen::Vector3d best_q(p.x(), p.y(), kNaN);
    bool have = false;
    if (!std::isnan(hc)) {
      if (ph < hc) {
        best.distance_m = -(hc - ph);
        best.closest_ned = Eigen::Vector3d(p.x(), p.y(), zsign_ * hc);
        return best;
      }
      best_d = ph - hc;
      best_q.z() = hc;
      have = true;
    }
    const double x = (p.x() - pn0_) * inv_h_, y = (p.y() - pe0_) * inv_h_;
    const double r = best_d * inv_h_;
    const int i_lo = ifloor((x - r)), i_hi = ifloor((x + r));
    const int j_lo = ifloor((y - r)), j_hi = ifloor((y + r));
    const double pu_all = x, pv_all = y;
    for (int i = i_lo; i <= i_hi; ++i) {
      for (int j = j_lo; j <= j_hi; ++j) {
        double c0, c1, c2, c3;
        if (!patch(i, j, c0, c1, c2, c3)) continue;
        // Lower bound: horizontal distance to the patch and height above its maximum.
        const double pu = pu_all - i, pv = pv_all - j;  // point in patch units
        const double du = h_ * std::max({0.0, -pu, pu - 1.0}),
                     dv = h_ * std::max({0.0, -pv, pv - 1.0});
        const double hmax = std::max({c0, c0 + c1, c0 + c2, c0 + c1 + c2 + c3});
        const double dz = std::max(0.0, ph - hmax);
        if (du * du + dv * dv + dz * dz >= best_d * best_d) continue;
        double u, v, hq;
        double d = patch_distance(c0, c1, c2, c3, pu, pv, ph, u, v, hq);
        if (!nearest_ && (has_nan_ || !extend_)) {
          // Where the surface ends (NODATA, or the step to a constant outside) the
          // patch's column has a vertical wall: the nearest point may lie on it.
          wall_distance(i, j, c0, c1, c2, c3, pu, pv, ph, d, u, v, hq);
        }
        if (d < best_d) {
          best_d = d;
          best_q = Eigen::Vector3d(pn0_ + (i + u) * h_, pe0_ + (j + v) * h_, hq);
          have = true;
        }
      }
    }
    if (!have) return best;
    best.distance_m = best_d;
    best.closest_ned = Eigen::Vector3d(best_q.x(), best_q.y(), zsign_ * best_q.z());
    return best;
  }

 private:
  struct Ray {
    double on, oe, oh, dn, de, dh, inv_dn, inv_de;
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
    while (dy > 1 || dx > 1) {
      const int ny = (dy + 1) / 2, nx = (dx + 1) / 2;
      const size_t lo = levels_.back().offset, off = pyr_.size();
      pyr_.resize(off + static_cast<size_t>(ny) * nx, -std::numeric_limits<float>::infinity());
      for (int i = 0; i < dy; ++i)
        for (int j = 0; j < dx; ++j) {
          float& m = pyr_[off + static_cast<size_t>(i / 2) * nx + j / 2];
          m = std::max(m, pyr_[lo + static_cast<size_t>(i) * dx + j]);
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
    const double ua = (r.on + ta * r.dn - pn0_) * inv_h_ - i,
                 va = (r.oe + ta * r.de - pe0_) * inv_h_ - j;
    const double du = r.dn * inv_h_, dv = r.de * inv_h_;
    const double ha = r.oh + ta * r.dh;
    // f(s) = h(s) - H(s) = c + b s + a s^2, s = t - ta.
    const double c = ha - (c0 + c1 * ua + c2 * va + c3 * ua * va);
    const double b = r.dh - (c1 * du + c2 * dv + c3 * (ua * dv + va * du));
    const double a = -c3 * du * dv;
    const double len = tb - ta;
    double s;
    if (c <= kGrazeTol) {
      s = 0.0;
      hit.wall_axis = (c < -1e-7 && ta > 0.0) ? entry_axis : -1;
    } else {
      const double fl = c + len * (b + a * len);
      if (fl <= kGrazeTol) {
        s = first_root(a, b, c, len);
      } else {
        // Both ends above: a hit needs a dip (a > 0) with its vertex inside.
        if (a <= 0.0) return false;
        const double sv = -b / (2.0 * a);
        if (sv <= 0.0 || sv >= len) return false;
        const double fv = c + sv * (b + a * sv);
        if (fv > kGrazeTol) return false;
        s = first_root(a, b, c, sv);
      }
      hit.wall_axis = -1;
    }
    hit.t = ta + s;
    const double u = ua + s * du, v = va + s * dv;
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
        const double r1 = q / a, r2 = q != 0.0 ? c / q : kInf;
        s = kInf;
        if (r1 >= 0.0) s = std::min(s, r1);
        if (r2 >= 0.0) s = std::min(s, r2);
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

  // Level-0 2D DDA (Amanatides & Woo, incremental crossings) for short rays.
  bool inside_level0(const Ray& r, double ta, double tb, int i, int j, Hit& hit) const {
    double tmn = r.sn > 0 ? (pn0_ + (i + 1) * h_ - r.on) * r.inv_dn
                          : (r.sn < 0 ? (pn0_ + i * h_ - r.on) * r.inv_dn : kInf);
    double tme = r.se > 0 ? (pe0_ + (j + 1) * h_ - r.oe) * r.inv_de
                          : (r.se < 0 ? (pe0_ + j * h_ - r.oe) * r.inv_de : kInf);
    const double dtn = r.sn ? h_ * std::fabs(r.inv_dn) : kInf;
    const double dte = r.se ? h_ * std::fabs(r.inv_de) : kInf;
    const float* m0 = pyr_.data();
    double t = ta;
    int axis = ta > 0.0 ? entry_axis_at(r, ta) : -1;
    for (int guard = 0; guard < 100'000'000; ++guard) {
      double tx = tmn < tme ? tmn : tme;
      if (tx > tb) tx = tb;
      if (tx < t) tx = t;
      const double hmin = r.dh >= 0.0 ? r.oh + t * r.dh : r.oh + tx * r.dh;
      if (hmin <= static_cast<double>(m0[static_cast<size_t>(i) * px_ + j]) + kGrazeTol) {
        double c0, c1, c2, c3;
        if (patch_inside(i, j, c0, c1, c2, c3) &&
            patch_hit_c(r, i, j, c0, c1, c2, c3, t, tx, axis, hit))
          return true;
      }
      if (tx >= tb) return false;
      if (tmn < tme) {
        i += r.sn;
        tmn += dtn;
        axis = 0;
      } else if (tme < tmn) {
        j += r.se;
        tme += dte;
        axis = 1;
      } else {
        i += r.sn;
        j += r.se;
        tmn += dtn;
        tme += dte;
        axis = 0;
      }
      if (static_cast<unsigned>(i) >= static_cast<unsigned>(py_) ||
          static_cast<unsigned>(j) >= static_cast<unsigned>(px_))
        return false;
      t = tx;
    }
    return false;
  }

  // Hierarchical traversal inside the lattice rectangle: skip blocks whose
  // maximum lies below the ray, descend where it does not, exact test per patch.
  // Rays shorter than a few cells walk level 0 only (a plain 2D DDA).
  bool inside(const Ray& r, double ta, double tb, Hit& hit) const {
    if (ta > tb) return false;
    const int top = static_cast<int>(levels_.size()) - 1;
    const double len2_cells = (tb - ta) * (tb - ta) * (r.dn * r.dn + r.de * r.de) * inv_h_ * inv_h_;
    int lstart = 0;
    const double len_cells = len2_cells > 36.0 ? std::sqrt(len2_cells) : 0.0;
    if (len_cells > 6.0)
      while (lstart < top && lstart + 1 < kMaxLevels &&
             static_cast<double>(1 << lstart) < len_cells)
        ++lstart;
    const double tl = ta + std::min(1e-9, 0.5 * (tb - ta));
    const int i0 = std::clamp(ifloor(((r.on + tl * r.dn - pn0_) * inv_h_)), 0, py_ - 1);
    const int j0 = std::clamp(ifloor(((r.oe + tl * r.de - pe0_) * inv_h_)), 0, px_ - 1);
    if (lstart == 0) return inside_level0(r, ta, tb, i0, j0, hit);
    int lv = lstart;
    int bi = i0 >> lv, bj = j0 >> lv;
    double t = ta;
    int axis = ta > 0.0 ? entry_axis_at(r, ta) : -1;
    const int an = r.sn > 0 ? 1 : 0, ae = r.se > 0 ? 1 : 0;
    for (int guard = 0; guard < 100'000'000; ++guard) {
      const double s = block_m_[lv];
      const double tn = r.sn ? (pn0_ + (bi + an) * s - r.on) * r.inv_dn : kInf;
      const double te = r.se ? (pe0_ + (bj + ae) * s - r.oe) * r.inv_de : kInf;
      double tx = tn < te ? tn : te;
      if (tx > tb) tx = tb;
      if (tx < t) tx = t;
      const double hmin = r.dh >= 0.0 ? r.oh + t * r.dh : r.oh + tx * r.dh;
      const Level& L = levels_[lv];
      if (hmin <=
          static_cast<double>(pyr_[L.offset + static_cast<size_t>(bi) * L.nx + bj]) + kGrazeTol) {
        if (lv > 0) {
          // Descend into the child block that holds the ray at t.
          --lv;
          const double inv_sc = inv_h_ / static_cast<double>(1 << lv);
          const Level& C = levels_[lv];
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
                        double& u, double& v, double& hq) const {
    u = std::clamp(pu, 0.0, 1.0);
    v = std::clamp(pv, 0.0, 1.0);
    if (nearest_) {  // a column: top face plus walls, exact
      hq = std::min(ph, c0);
      const double du = h_ * (pu - u), dv = h_ * (pv - v), dz = ph - hq;
      return std::sqrt(du * du + dv * dv + dz * dz);
    }
    // Projected Newton on |S(u, v) - p|^2, S = (h u, h v, H(u, v)), from two
    // starts (the projection and the best of the corners and centre); the lesser wins.
    const double h2 = h_ * h_;
    auto dist2 = [&](double uu, double vv) {
      const double du = h_ * (uu - pu), dv = h_ * (vv - pv),
                   dz = c0 + c1 * uu + c2 * vv + c3 * uu * vv - ph;
      return du * du + dv * dv + dz * dz;
    };
    auto solve = [&](double& uu, double& vv) {
      for (int it = 0; it < 30; ++it) {
        const double hu = c1 + c3 * vv, hv = c2 + c3 * uu;
        const double rz = c0 + c1 * uu + c2 * vv + c3 * uu * vv - ph;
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
        // Never go uphill: halve the step until the distance does not grow.
        const double f0 = dist2(uu, vv);
        for (int k = 0; k < 20 && dist2(nu, nv) > f0; ++k) {
          nu = 0.5 * (nu + uu);
          nv = 0.5 * (nv + vv);
        }
        const double step = std::fabs(nu - uu) + std::fabs(nv - vv);
        uu = nu;
        vv = nv;
        if (step < 1e-12) break;
      }
      return dist2(uu, vv);
    };
    double bu = 0.5, bv = 0.5, bf = dist2(0.5, 0.5);
    for (const auto& [cu, cv] : {std::pair{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}, {1.0, 1.0}}) {
      const double f = dist2(cu, cv);
      if (f < bf) bf = f, bu = cu, bv = cv;
    }
    double f1 = solve(u, v);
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
  bool extend_ = true;
  double out_value_ = kNaN;
  std::vector<double> nodes_;
  struct Level {
    int ny, nx;
    size_t offset;
  };
  static constexpr int kMaxLevels = 31;
  std::vector<Level> levels_;
  std::vector<float> pyr_;  // block maxima of every level (level 0: per patch)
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
  constexpr double kMaxSearch = 500.0;  // [m] surfaces farther than this are not searched
  Distance b = bottom_->distance(p, kMaxSearch);
  if (std::isfinite(b.distance_m)) b.kind = HitKind::kBottom;
  if (ice_) {
    Distance i = ice_->distance(p, std::min(kMaxSearch, std::max(b.distance_m, 0.0)));
    if (std::isfinite(i.distance_m) && i.distance_m < b.distance_m) {
      i.kind = HitKind::kIce;
      return i;
    }
  }
  return b;
}

Distance World::least_distance_segment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       double tol) const {
  const double len = (b - a).norm();
  Distance best = least_distance(a);
  {
    Distance db = least_distance(b);
    if (db.distance_m < best.distance_m) best = db;
  }
  if (len <= tol) return best;
  tol = std::max(tol, 1e-6);
  struct Interval {
    double s0, s1, f0, f1;
  };
  std::vector<Interval> stack;
  stack.push_back({0.0, 1.0, least_distance(a).distance_m, least_distance(b).distance_m});
  int evals = 0;
  while (!stack.empty() && evals < 2000) {
    const Interval iv = stack.back();
    stack.pop_back();
    // 1-Lipschitz along the segment: the least value on the interval is bounded below.
    const double lb = 0.5 * (iv.f0 + iv.f1 - len * (iv.s1 - iv.s0));
    if (lb >= best.distance_m - tol) continue;
    const double sm = 0.5 * (iv.s0 + iv.s1);
    const Distance dm = least_distance(a + sm * (b - a));
    ++evals;
    if (dm.distance_m < best.distance_m) best = dm;
    if (len * (iv.s1 - iv.s0) < tol) continue;
    stack.push_back({iv.s0, sm, iv.f0, dm.distance_m});
    stack.push_back({sm, iv.s1, dm.distance_m, iv.f1});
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
