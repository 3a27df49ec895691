// Total-least-squares line through 2-D points (a wall is as well posed as a level roof).
#pragma once

#include <cmath>

namespace auvsil::cas {

struct LineFit {
  double cx = 0.0, cy = 0.0;  // centroid
  double angle_rad = 0.0;     // direction (cos, sin) of the line, in (-pi/2, pi/2]
};

// n >= 2 points (x[i], y[i]).
inline LineFit fit_line_tls(const double* x, const double* y, int n) {
  LineFit f;
  for (int i = 0; i < n; ++i) f.cx += x[i], f.cy += y[i];
  f.cx /= n, f.cy /= n;
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  for (int i = 0; i < n; ++i) {
    const double dx = x[i] - f.cx, dy = y[i] - f.cy;
    sxx += dx * dx, syy += dy * dy, sxy += dx * dy;
  }
  f.angle_rad = 0.5 * std::atan2(2.0 * sxy, sxx - syy);
  return f;
}

}  // namespace auvsil::cas
