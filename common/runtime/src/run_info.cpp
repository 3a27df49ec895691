#include "auvsil/runtime/run_info.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

namespace auvsil::runtime {

namespace {
std::string file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

std::string local_frame_proj(double lat_deg, double lon_deg) {
  // Python's f"{x:.10g}" and C's "%.10g" give the same text for every finite double.
  char buf[160];
  std::snprintf(buf, sizeof buf,
                "+proj=tmerc +lat_0=%.10g +lon_0=%.10g +k=1 +x_0=0 +y_0=0 +datum=WGS84 "
                "+units=m +no_defs",
                lat_deg, lon_deg);
  return buf;
}

run_info_t make_run_info(const config::Scenario* scenario) {
  run_info_t m{};
  m.utime = 0;
  m.origin_kind = run_info_t::ORIGIN_NONE;
  m.origin_lat_deg = 0.0;
  m.origin_lon_deg = 0.0;
  m.seed = 1;
  if (!scenario) return m;
  const config::Scenario& s = *scenario;
  m.scenario_name = s.name;
  m.seed = static_cast<int64_t>(s.seed);
  if (!s.terrain.bottom_path.empty()) m.bottom_grid = file_name(s.terrain.bottom_path);
  if (s.terrain.ice_path) m.ice_grid = file_name(*s.terrain.ice_path);
  if (s.origin) {
    m.origin_kind = run_info_t::ORIGIN_WGS84;
    m.origin_lat_deg = s.origin->lat_deg;
    m.origin_lon_deg = s.origin->lon_deg;
    m.frame_proj = local_frame_proj(s.origin->lat_deg, s.origin->lon_deg);
  }
  return m;
}

std::string run_info_problem(const run_info_t& m) {
  if (m.origin_kind == run_info_t::ORIGIN_NONE) {
    if (m.origin_lat_deg != 0.0 || m.origin_lon_deg != 0.0 || !m.frame_proj.empty())
      return "origin_kind ORIGIN_NONE with an origin (origin_lat_deg " + number(m.origin_lat_deg) +
             ", origin_lon_deg " + number(m.origin_lon_deg) + ", frame_proj '" + m.frame_proj +
             "')";
    return "";
  }
  if (m.origin_kind != run_info_t::ORIGIN_WGS84)
    return "origin_kind " + std::to_string(m.origin_kind) +
           " is neither ORIGIN_NONE (0) nor ORIGIN_WGS84 (1)";
  if (!std::isfinite(m.origin_lat_deg) || m.origin_lat_deg < -85.0 || m.origin_lat_deg > 85.0)
    return "origin_lat_deg " + number(m.origin_lat_deg) + " is outside [-85, 85] deg";
  if (!std::isfinite(m.origin_lon_deg) || m.origin_lon_deg < -180.0 || m.origin_lon_deg > 360.0)
    return "origin_lon_deg " + number(m.origin_lon_deg) + " is outside [-180, 360] deg";
  const std::string want = local_frame_proj(m.origin_lat_deg, m.origin_lon_deg);
  if (m.frame_proj != want)
    return "frame_proj '" + m.frame_proj + "' is not the origin's frame '" + want + "'";
  return "";
}

}  // namespace auvsil::runtime
