// FLS fan images: echo model, polar -> Cartesian remap, colormap, overlay, PNG.
#include "auvsil/sensors/fls_image.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "auvsil/math/rotation.hpp"
#include "auvsil/runtime/errors.hpp"

namespace auvsil::sensors {
namespace {
using runtime::ConfigError;
constexpr double kRad2Deg = 180.0 / std::numbers::pi;

uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

cv::Mat copper_lut() {
  cv::Mat lut(256, 1, CV_8UC3);
  for (int i = 0; i < 256; ++i) {
    const double x = i / 255.0;
    lut.at<cv::Vec3b>(i) = cv::Vec3b(cv::saturate_cast<uchar>(255 * 0.4975 * x),
                                     cv::saturate_cast<uchar>(255 * 0.7812 * x),
                                     cv::saturate_cast<uchar>(255 * std::min(1.0, 1.25 * x)));
  }
  return lut;
}
}  // namespace

FlsImager::FlsImager(const SonarConfig& sonar, const FlsImageConfig& cfg)
    : sonar_(sonar), cfg_(cfg) {
  sonar_.validate();
  const double rmax = sonar_.max_range_m;
  if (cfg_.range_bins < 16 || cfg_.range_bins > 4096)
    throw ConfigError("fls image: range_bins must be in [16, 4096]");
  if (cfg_.lines_per_beam < 1 || cfg_.lines_per_beam > 200)
    throw ConfigError("fls image: lines_per_beam must be in [1, 200]");
  if (!(cfg_.min_range_m >= 0.0 && cfg_.min_range_m < rmax))
    throw ConfigError("fls image: min_range_m must be in [0, max_range_m)");
  if (cfg_.width_px < 64 || cfg_.height_px < 64 || cfg_.width_px > 4096 || cfg_.height_px > 4096)
    throw ConfigError("fls image: width_px and height_px must be in [64, 4096]");
  if (!(cfg_.display_max_db > cfg_.display_min_db))
    throw ConfigError("fls image: display_max_db must exceed display_min_db");
  if (!(cfg_.pulse_length_m > 0.0) || !(cfg_.pattern_sigma_fraction > 0.0))
    throw ConfigError("fls image: pulse_length_m and pattern_sigma_fraction must be > 0");
  if (cfg_.png_compression < 0 || cfg_.png_compression > 3)
    throw ConfigError("fls image: png_compression must be in [0, 3]");
  if (cfg_.message != "polar" && cfg_.message != "picture")
    throw ConfigError("fls image: message must be polar or picture");
  // The echo model's lines: across each beam, weighted by a Gaussian pattern.
  const FlsMount& f = sonar_.fls;
  const double step = f.fov_rad / kFlsBeams;
  const int nl = cfg_.lines_per_beam;
  for (int b = 0; b < kFlsBeams; ++b) {
    const double centre = (b - 0.5 * (kFlsBeams - 1)) * step;
    for (int l = 0; l < nl; ++l) {
      const double a =
          nl == 1 ? 0.0 : f.beam_across_rad * (-0.5 + static_cast<double>(l) / (nl - 1));
      lines_[b].push_back({f.position_body_m, fls_direction_body(f, centre, a)});
      const double sig = cfg_.pattern_sigma_fraction * std::max(f.beam_across_rad, 1e-6);
      weight_db_[b].push_back(-0.5 * (a / sig) * (a / sig) * 10.0 / std::log(10.0));
    }
  }
  // Geometry of the picture: apex at the bottom centre, labels above the fan.
  const int w = cfg_.width_px, h = cfg_.height_px;
  const double half = 0.5 * f.fov_rad;
  const double top_margin = 26.0, bottom_margin = 8.0, side_margin = 6.0;
  m_per_px_ = rmax / (h - top_margin - bottom_margin);
  const double half_width_m = rmax * std::sin(std::min(half, 0.5 * std::numbers::pi));
  m_per_px_ = std::max(m_per_px_, half_width_m / (0.5 * w - side_margin));
  apex_x_ = 0.5 * w;
  apex_y_ = h - bottom_margin;
  // The remap's source is the polar image with a one-sample zero border, so every lookup
  // stays inside it (the fast path): (1, 1) is bin 0 of beam 0, and pixels outside the fan
  // read the zero corner (0, 0).
  cv::Mat map_x(h, w, CV_32F), map_y(h, w, CV_32F);
  const double rmin = cfg_.min_range_m, bin_m = (rmax - rmin) / cfg_.range_bins;
  const int band_rows = 8;
  for (int y0 = 0; y0 < h; y0 += band_rows) {
    int x_lo = w, x_hi = -1;
    for (int y = y0; y < std::min(h, y0 + band_rows); ++y) {
      for (int x = 0; x < w; ++x) {
        const double dx = (x - apex_x_) * m_per_px_, dy = (apex_y_ - y) * m_per_px_;
        const double r = std::hypot(dx, dy), phi = std::atan2(dx, dy);
        float mx = 0.f, my = 0.f;
        if (r >= rmin && r <= rmax && std::fabs(phi) <= half) {
          mx = static_cast<float>((phi + half) / f.fov_rad * kFlsBeams + 0.5);
          my = static_cast<float>((r - rmin) / bin_m + 0.5);
          x_lo = std::min(x_lo, x);
          x_hi = std::max(x_hi, x);
        }
        map_x.at<float>(y, x) = mx;
        map_y.at<float>(y, x) = my;
      }
    }
    // Row strips cropped to the fan: remap touches ~45 % of the picture.
    if (x_hi >= x_lo) bands_.emplace_back(x_lo, y0, x_hi - x_lo + 1, std::min(band_rows, h - y0));
  }
  // Fixed-point maps: remap runs about twice as fast.
  cv::convertMaps(map_x, map_y, map_fx_, map_fy_, CV_16SC2);
  // Overlay: range rings, fan edges, labels.
  cv::Mat overlay = cv::Mat::zeros(h, w, CV_8U);
  const cv::Scalar ink(255);
  const cv::Point apex(static_cast<int>(std::lround(apex_x_)),
                       static_cast<int>(std::lround(apex_y_)));
  const double ring_step = rmax > 60.0 ? 20.0 : 10.0;
  for (double rr = ring_step; rr <= rmax + 1e-9; rr += ring_step) {
    const int rp = static_cast<int>(std::lround(rr / m_per_px_));
    cv::ellipse(overlay, apex, cv::Size(rp, rp), -90.0, -half * kRad2Deg, half * kRad2Deg, ink, 1,
                cv::LINE_8);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f m", rr);
    const cv::Point at(apex.x + 3,
                       apex.y - rp + 12);  // just inside the ring, beside the centre line
    cv::putText(overlay, buf, at, cv::FONT_HERSHEY_PLAIN, 0.8, ink, 1, cv::LINE_8);
  }
  const double a0 = f.configuration == FlsConfiguration::kVertical ? -f.tilt_rad : f.azimuth_rad;
  {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6f", a0 * kRad2Deg);
    axis_deg_text_ = buf;
  }
  for (int k = -1; k <= 1; ++k) {
    const double phi = k * half;
    const cv::Point end(apex.x + static_cast<int>(std::lround(rmax / m_per_px_ * std::sin(phi))),
                        apex.y - static_cast<int>(std::lround(rmax / m_per_px_ * std::cos(phi))));
    cv::line(overlay, apex, end, ink, 1, cv::LINE_8);
    char buf[32];
    std::snprintf(buf, sizeof buf, "%+.1f", (a0 + phi) * kRad2Deg);
    int base = 0;
    const cv::Size ts = cv::getTextSize(buf, cv::FONT_HERSHEY_PLAIN, 0.8, 1, &base);
    cv::Point at(end.x - ts.width / 2, std::max(ts.height + 2, end.y - 4));
    at.x = std::clamp(at.x, 1, w - ts.width - 1);
    cv::putText(overlay, buf, at, cv::FONT_HERSHEY_PLAIN, 0.8, ink, 1, cv::LINE_8);
  }
  cv::putText(overlay,
              f.configuration == FlsConfiguration::kVertical ? "FLS vertical (elev deg)"
                                                             : "FLS horizontal (brg deg)",
              cv::Point(4, h - 10), cv::FONT_HERSHEY_PLAIN, 0.8, ink, 1, cv::LINE_8);
  // Drawn once; each frame writes only these pixels.
  cv::findNonZero(overlay, overlay_px_);
  // Palette: 0 black (outside), 1..254 the colormap, 255 the overlay ink.
  const std::string& cm = cfg_.colormap;
  cv::Mat ramp(256, 1, CV_8U), colors;
  for (int i = 0; i < 256; ++i) ramp.at<uchar>(i) = static_cast<uchar>(i);
  if (cm == "gray") {
    cv::cvtColor(ramp, colors, cv::COLOR_GRAY2BGR);
  } else if (cm == "copper") {
    colors = copper_lut();
  } else {
    const int id = cm == "bone"  ? cv::COLORMAP_BONE
                   : cm == "hot" ? cv::COLORMAP_HOT
                   : cm == "jet" ? cv::COLORMAP_JET
                   : cm == "viridis"
                       ? cv::COLORMAP_VIRIDIS
                       : throw ConfigError("fls image: unknown colormap '" + cm + "'");
    cv::applyColorMap(ramp, colors, id);
  }
  for (int i = 1; i <= 254; ++i) palette_[i] = colors.at<cv::Vec3b>((i - 1) * 255 / 253);
  palette_[0] = cv::Vec3b(0, 0, 0);
  palette_[255] = cv::Vec3b(210, 210, 210);
  palette_lut_.create(256, 1, CV_8UC3);
  for (int i = 0; i < 256; ++i) palette_lut_.at<cv::Vec3b>(i) = palette_[i];
  // Exponential(1) samples: intensity speckle of fully developed (Rayleigh) scattering.
  std::mt19937_64 rng(mix(cfg_.seed));
  std::exponential_distribution<float> ex(1.0f);
  expo_.resize(1 << 16);
  for (float& v : expo_) v = ex(rng);
}

void FlsImager::echo(const world::World& world, const Pose& pose, uint64_t key, cv::Mat& db) const {
  const int nb = cfg_.range_bins;
  const double rmax = sonar_.max_range_m, rmin = cfg_.min_range_m, bin_m = (rmax - rmin) / nb;
  db.create(nb, kFlsBeams, CV_32F);
  db.setTo(0.0f);
  const Eigen::Matrix3d r = math::rotation_body_to_ned(pose.roll_rad, pose.pitch_rad, pose.yaw_rad);
  const Eigen::Vector3d p(pose.north_m, pose.east_m, pose.depth_m);
  const double mu = std::pow(10.0, 0.1 * cfg_.backscatter_db);
  const double range_exp = 0.1 * (cfg_.tvg_db_per_decade - cfg_.spreading_db_per_decade);
  const double sigma_bins = std::max(0.5, 0.5 * cfg_.pulse_length_m / bin_m);
  const int reach = static_cast<int>(std::ceil(2.5 * sigma_bins));
  const double absorb_net = 0.0;  // TVG compensates the absorption loss 2 alpha r exactly
  for (int b = 0; b < kFlsBeams; ++b) {
    const auto& lines = lines_[b];
    for (size_t l = 0; l < lines.size(); ++l) {
      const Eigen::Vector3d d = r * lines[l].dir_body;
      const world::RayHit hit = world.cast_ray(p + r * lines[l].origin_body_m, d, rmax);
      if (hit.kind == world::HitKind::kNone || hit.range_m < rmin) continue;
      const double cos_i = std::fabs(d.dot(hit.normal_ned));
      // EL = BS(theta_i) + B(across) - TL + TVG (linear intensity), per line.
      const double level =
          mu * cos_i * cos_i * std::pow(10.0, 0.1 * weight_db_[b][l] + absorb_net) *
          std::pow(std::max(hit.range_m, 1.0), range_exp) / static_cast<double>(lines.size());
      const double c = (hit.range_m - rmin) / bin_m - 0.5;
      const int k0 = static_cast<int>(std::floor(c));
      for (int k = std::max(0, k0 - reach); k <= std::min(nb - 1, k0 + reach + 1); ++k) {
        const double z = (k - c) / sigma_bins;
        db.at<float>(k, b) += static_cast<float>(level * std::exp(-0.5 * z * z));
      }
    }
  }
  const float noise = static_cast<float>(std::pow(10.0, 0.1 * cfg_.noise_floor_db));
  uint64_t s = mix(cfg_.seed ^ mix(key)) | 1;
  const size_t mask = expo_.size() - 1;
  for (int k = 0; k < nb; ++k) {
    float* row = db.ptr<float>(k);
    for (int b = 0; b < kFlsBeams; ++b) {
      float v = row[b];
      if (cfg_.speckle) {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        v = v * expo_[s & mask] + noise * expo_[(s >> 20) & mask];
      } else {
        v += noise;
      }
      row[b] = v;
    }
  }
  cv::log(db, db);  // natural log, then to dB
  db *= static_cast<float>(10.0 / std::log(10.0));
}

void FlsImager::levels(const world::World& world, const Pose& pose, uint64_t key,
                       FlsImage& out) const {
  echo(world, pose, key, out.db);
  // out.polar is a view into `bordered`, which has a one-sample zero border; reused across
  // frames (the border is never written).
  const int nb = cfg_.range_bins;
  cv::Size whole;
  cv::Point ofs;
  if (!out.polar.empty()) out.polar.locateROI(whole, ofs);
  if (out.polar.empty() || out.polar.type() != CV_8U || whole != cv::Size(kFlsBeams + 2, nb + 2) ||
      ofs != cv::Point(1, 1)) {
    out.polar = cv::Mat::zeros(nb + 2, kFlsBeams + 2, CV_8U)(cv::Rect(1, 1, kFlsBeams, nb));
  }
  // dB -> levels 1..254 (0 and 255 are reserved for the background and the overlay).
  const double scale = 253.0 / (cfg_.display_max_db - cfg_.display_min_db);
  out.db.convertTo(out.polar, CV_8U, scale, 1.0 - cfg_.display_min_db * scale);
  cv::min(out.polar, 254, out.polar);
  cv::max(out.polar, 1, out.polar);
  out.metres_per_px = m_per_px_;
  out.apex_x_px = apex_x_;
  out.apex_y_px = apex_y_;
}

void FlsImager::encode_polar(FlsImage& out) const {
  cv::flip(out.polar, out.polar_top_far, 0);
  // The fan's axis (elevation of a vertical FLS, bearing of a horizontal one) labels the
  // drawn fan's edges as the picture does.
  encode_png_palette(out.polar_top_far, palette_, cfg_.png_compression, out.polar_png,
                     "fan_axis_deg", axis_deg_text_);
}

void FlsImager::render(const world::World& world, const Pose& pose, uint64_t key, FlsImage& out,
                       bool encode, bool want_bgr) const {
  levels(world, pose, key, out);
  cv::Mat bordered = out.polar;
  bordered.adjustROI(1, 1, 1, 1);
  // Index 0 outside the fan; the bands cover every pixel inside it.
  const int w = cfg_.width_px, h = cfg_.height_px;
  if (out.indexed.rows != h || out.indexed.cols != w || out.indexed.type() != CV_8U ||
      !out.indexed.isContinuous())
    out.indexed = cv::Mat(h, w, CV_8U);
  out.indexed.setTo(0);
  for (const cv::Rect& r : bands_) {
    cv::Mat dst = out.indexed(r);
    cv::remap(bordered, dst, map_fx_(r), map_fy_(r), cv::INTER_LINEAR, cv::BORDER_CONSTANT,
              cv::Scalar(0));
  }
  uchar* const pix = out.indexed.data;
  for (const cv::Point& q : overlay_px_) pix[q.y * w + q.x] = 255;
  if (want_bgr) cv::applyColorMap(out.indexed, out.bgr, palette_lut_);
  if (encode)
    encode_png_palette(out.indexed, palette_, cfg_.png_compression, out.png);
  else
    out.png.clear();
}

FlsImageGeometry FlsImager::geometry() const {
  FlsImageGeometry g;
  g.fls_configuration = sonar_.fls.configuration;
  g.min_range_m = cfg_.min_range_m;
  g.max_range_m = sonar_.max_range_m;
  g.fov_rad = sonar_.fls.fov_rad;
  g.n_beams = kFlsBeams;
  g.n_range_bins = cfg_.range_bins;
  g.width_px = cfg_.width_px;
  g.height_px = cfg_.height_px;
  g.metres_per_px = m_per_px_;
  g.apex_x_px = apex_x_;
  g.apex_y_px = apex_y_;
  return g;
}

}  // namespace auvsil::sensors
