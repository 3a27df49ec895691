// The sonar emulator's readings and FLS images as LCM messages (sonar_wire.hpp).
#include "auvsil/sensors/sonar_wire.hpp"

#include <cstdint>

namespace auvsil::sensors {

// The library's enums carry the wire's values where they are copied across unmapped.
static_assert(static_cast<int8_t>(FlsConfiguration::kVertical) == sonar_ranges_t::FLS_VERTICAL);
static_assert(static_cast<int8_t>(FlsConfiguration::kHorizontal) == sonar_ranges_t::FLS_HORIZONTAL);
static_assert(static_cast<int8_t>(ReturnKind::kInvalid) == sonar_ranges_t::STATUS_INVALID);
static_assert(static_cast<int8_t>(ReturnKind::kNone) == sonar_ranges_t::STATUS_NO_ECHO);
static_assert(static_cast<int8_t>(ReturnKind::kNone) == sonar_truth_t::HIT_NONE);
static_assert(static_cast<int8_t>(ReturnKind::kBottom) == sonar_truth_t::HIT_BOTTOM);
static_assert(static_cast<int8_t>(ReturnKind::kIce) == sonar_truth_t::HIT_ICE);

namespace {
int8_t status_of(ReturnKind k) {
  if (k == ReturnKind::kInvalid) return sonar_ranges_t::STATUS_INVALID;
  return is_echo(k) ? sonar_ranges_t::STATUS_VALID : sonar_ranges_t::STATUS_NO_ECHO;
}
int8_t hit_of(ReturnKind k) {
  if (k == ReturnKind::kBottom) return sonar_truth_t::HIT_BOTTOM;
  return k == ReturnKind::kIce ? sonar_truth_t::HIT_ICE : sonar_truth_t::HIT_NONE;
}
}  // namespace

void to_message(const SonarReadings& s, sonar_ranges_t& msg) {
  msg.max_range_m = s.max_range_m;
  msg.vertical_altimeter_m = s.vertical_altimeter.range_m;
  msg.vertical_altimeter_status = status_of(s.vertical_altimeter.kind);
  msg.forward_altimeter_m = s.forward_altimeter.range_m;
  msg.forward_altimeter_status = status_of(s.forward_altimeter.kind);
  msg.sss_port_m = s.sss_port.range_m;
  msg.sss_port_status = status_of(s.sss_port.kind);
  msg.sss_starboard_m = s.sss_starboard.range_m;
  msg.sss_starboard_status = status_of(s.sss_starboard.kind);
  msg.fls_configuration = static_cast<int8_t>(s.fls_configuration);
  for (int b = 0; b < kFlsBeams; ++b) {
    msg.fls_m[b] = s.fls[b].range_m;
    msg.fls_status[b] = status_of(s.fls[b].kind);
    msg.fls_beam_angle_rad[b] = s.fls_beam_angle_rad[b];
  }
}

void to_truth_message(const SonarReadings& s, sonar_truth_t& msg) {
  const SonarReturns& t = s.truth;
  msg.max_range_m = s.max_range_m;
  msg.vertical_altimeter_m = t.vertical_altimeter.range_m;
  msg.vertical_altimeter_hit = hit_of(t.vertical_altimeter.kind);
  msg.forward_altimeter_m = t.forward_altimeter.range_m;
  msg.forward_altimeter_hit = hit_of(t.forward_altimeter.kind);
  msg.sss_port_m = t.sss_port.range_m;
  msg.sss_port_hit = hit_of(t.sss_port.kind);
  msg.sss_starboard_m = t.sss_starboard.range_m;
  msg.sss_starboard_hit = hit_of(t.sss_starboard.kind);
  for (int b = 0; b < kFlsBeams; ++b) {
    msg.fls_m[b] = t.fls[b].range_m;
    msg.fls_hit[b] = hit_of(t.fls[b].kind);
  }
  msg.faulted_returns = s.faulted_returns;
  msg.noise_dropouts = s.noise_dropouts;
  msg.spurious_echoes = s.spurious_echoes;
}

void to_message(const FlsImager& imager, const FlsImage& img, sonar_image_t& msg) {
  const FlsImageGeometry g = imager.geometry();
  msg.fls_configuration = static_cast<int8_t>(g.fls_configuration);
  msg.min_range_m = g.min_range_m;
  msg.max_range_m = g.max_range_m;
  msg.fov_rad = g.fov_rad;
  msg.n_beams = g.n_beams;
  msg.n_range_bins = g.n_range_bins;
  msg.width_px = g.width_px;
  msg.height_px = g.height_px;
  msg.metres_per_px = g.metres_per_px;
  msg.apex_x_px = g.apex_x_px;
  msg.apex_y_px = g.apex_y_px;
  msg.encoding = imager.polar_message() ? "png-polar" : "png";
  msg.data = imager.polar_message() ? img.polar_png : img.png;
  msg.n_bytes = static_cast<int32_t>(msg.data.size());
}

}  // namespace auvsil::sensors
