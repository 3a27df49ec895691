// FLS fan images: an echo model per beam and range bin, rendered to a
// Cartesian fan with OpenCV and PNG-encoded for sonar_image_t (filled in the node layer,
// sonar_wire.hpp, from the image and FlsImager::geometry()).
//
// Echo model (per beam, per range bin): the beam's across-fan pattern is
// sampled with more lines than ranging uses; each line's first hit deposits
// an echo of level
//   EL = BS(theta_i) + B(across) - TL(r) + TVG(r)   [dB]
// with Lambertian backscatter BS = 10 log10(mu cos^2 theta_i) (theta_i the
// incidence angle to the surface normal), a Gaussian across-beam pattern B,
// two-way transmission loss TL = spreading_db_per_decade log10 r + 2 alpha r and
// the time-varying gain TVG = tvg_db_per_decade log10 r + 2 alpha r; echoes
// spread over the pulse length; then multiplicative speckle (exponential
// intensity, seeded), an additive noise floor, log compression to 8 bits.
//
// Picture: the apex (the sonar) at the bottom centre, range grows upwards, the
// fan angle across the image increasing with the beam index (horizontal
// configuration: port on the left; vertical: the lowest beam on the left).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "auvsil/sensors/sonar.hpp"
#include "auvsil/world/world.hpp"

namespace auvsil::sensors {

struct FlsImageConfig {
  int range_bins = 256;           // [-] bins from min_range_m to max range
  int lines_per_beam = 9;         // [-] across-beam samples of the echo model (> ranging's 3)
  double min_range_m = 1.0;       // [m] nearest range shown
  int width_px = 360;             // [px]
  int height_px = 440;            // [px]
  double backscatter_db = -27.0;  // [dB] Lambert's 10 log10(mu)
  double spreading_db_per_decade = 40.0;  // [dB] two-way spherical spreading
  double tvg_db_per_decade = 30.0;        // [dB] time-varying gain (area-compensated)
  double absorption_db_per_m = 0.1;       // [dB/m] one-way (~400 kHz)
  double pattern_sigma_fraction = 0.4;    // [-] Gaussian across-beam pattern sigma / beam width
  double pulse_length_m = 0.3;            // [m] echo spread along range
  double noise_floor_db = -70.0;          // [dB] additive noise level
  double display_min_db = -75.0;          // [dB] maps to 0
  double display_max_db = -25.0;          // [dB] maps to 254
  bool speckle = true;
  std::string colormap = "copper";  // copper | bone | hot | jet | viridis | gray
  int png_compression = 1;          // [0-3] ISA-L deflate level (0 fastest, 3 smallest)
  uint64_t seed = 1;
  // What FLS_IMAGE carries: "polar", the echo levels as a palette PNG of n_beams x
  // n_range_bins pixels (encoding "png-polar": column = beam, left to right; top row =
  // farthest bin), which the viewers draw as the fan; or "picture", the Cartesian fan
  // itself (encoding "png"). The same picture either way, at a fifth of the bytes and
  // without the remap and its deflate in the sonar.
  std::string message = "polar";
};

// The picture is colour-mapped: `indexed` holds palette indices (0 = outside the
// fan, 1..254 = echo level from display_min_db to display_max_db, 255 =
// overlay ink), the PNG is a palette PNG of it (colour type 3).
// Reuse one FlsImage across frames: render() then allocates nothing once warm.
struct FlsImage {
  cv::Mat db;       // CV_32F echo intensities [dB], rows = range bins, cols = beams
  cv::Mat polar;    // CV_8U echo levels 1..254, rows = range bins (row 0 nearest), cols = beams
                    // (a view into a copy with a one-sample zero border, the remap's source)
  cv::Mat indexed;  // CV_8U fan picture, palette indices
  cv::Mat bgr;      // CV_8UC3 fan picture (filled when render(..., want_bgr))
  std::vector<uint8_t> png;        // encoded picture (empty when not encoded)
  cv::Mat polar_top_far;           // CV_8U polar flipped: row 0 farthest (what png-polar holds)
  std::vector<uint8_t> polar_png;  // palette PNG of polar_top_far (encode_polar)
  double metres_per_px = 0.0;
  double apex_x_px = 0.0, apex_y_px = 0.0;
};

// A palette PNG (colour type 3, 8 bit, filter None) of an 8-bit index image, palette in
// BGR, deflated with ISA-L at `level` in [0, 3]; into `out` (its capacity is reused). A
// non-empty keyword adds a tEXt chunk (keyword, text) after the palette.
void encode_png_palette(const cv::Mat& indexed, const std::array<cv::Vec3b, 256>& palette_bgr,
                        int level, std::vector<uint8_t>& out, const std::string& keyword = "",
                        const std::string& text = "");
std::vector<uint8_t> encode_png_palette(const cv::Mat& indexed,
                                        const std::array<cv::Vec3b, 256>& palette_bgr,
                                        int level = 1);

// The picture's geometry, what an FLS_IMAGE message carries besides the PNG.
struct FlsImageGeometry {
  FlsConfiguration fls_configuration = FlsConfiguration::kVertical;
  double min_range_m = 0.0;  // [m] nearest range shown
  double max_range_m = 0.0;  // [m] the sonar's
  double fov_rad = 0.0;      // fan opening
  int n_beams = kFlsBeams;
  int n_range_bins = 0;
  int width_px = 0, height_px = 0;
  double metres_per_px = 0.0;
  double apex_x_px = 0.0, apex_y_px = 0.0;  // the sonar in the picture
};

class FlsImager {
 public:
  // Throws ConfigError on bad values. Precomputes the remap and the overlay.
  FlsImager(const SonarConfig& sonar, const FlsImageConfig& cfg);
  const FlsImageConfig& config() const { return cfg_; }

  // Echo intensities [dB] per (bin, beam) for the pose; key selects the speckle draw.
  void echo(const world::World& world, const Pose& pose, uint64_t key, cv::Mat& db) const;
  // Echo and its 8-bit levels (out.polar) with the picture's geometry: no picture.
  void levels(const world::World& world, const Pose& pose, uint64_t key, FlsImage& out) const;
  // out.polar as a palette PNG into out.polar_png (what a "polar" message carries).
  void encode_polar(FlsImage& out) const;
  // Echo, picture and (optionally) PNG.
  void render(const world::World& world, const Pose& pose, uint64_t key, FlsImage& out,
              bool encode = true, bool want_bgr = false) const;
  const std::array<cv::Vec3b, 256>& palette() const { return palette_; }
  FlsImageGeometry geometry() const;
  // Whether config().message is "polar" (png-polar from FlsImage::polar_png), else the
  // picture (png from FlsImage::png).
  bool polar_message() const { return cfg_.message == "polar"; }

 private:
  SonarConfig sonar_;
  FlsImageConfig cfg_;
  std::array<std::vector<Line>, kFlsBeams> lines_;
  std::array<std::vector<double>, kFlsBeams> weight_db_;
  // Remap of the zero-bordered polar image (fixed point); outside the fan the maps point
  // at the zero corner. Only the bands (row strips cropped to the fan) are remapped.
  cv::Mat map_fx_, map_fy_;
  std::vector<cv::Rect> bands_;
  std::vector<cv::Point> overlay_px_;  // the static overlay's pixels (rings, edges, labels)
  std::array<cv::Vec3b, 256> palette_{};
  cv::Mat palette_lut_;  // 256 x 1 CV_8UC3
  double m_per_px_ = 0.0, apex_x_ = 0.0, apex_y_ = 0.0;
  std::string axis_deg_text_;  // the fan's axis [deg], the png-polar's fan_axis_deg
  std::vector<float> expo_;    // exponential(1) samples for speckle
};

}  // namespace auvsil::sensors
