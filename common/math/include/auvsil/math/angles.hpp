// Degrees to radians, for defaults written the way the thesis states them (in degrees).
#pragma once

#include <numbers>

namespace auvsil::math {

constexpr double deg_to_rad(double deg) {
  return deg * std::numbers::pi / 180.0;
}

}  // namespace auvsil::math
