// A minimal palette-PNG writer (PNG spec: colour type 3, bit depth 8, filter
// type 0 "None" on every row, zlib deflate). libpng's adaptive filtering costs
// milliseconds on speckled sonar pictures that no filter compresses anyway.
#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "auvsil/sensors/fls_image.hpp"

namespace auvsil::sensors {
namespace {
void put32(std::vector<uint8_t>& b, uint32_t v) {
  b.push_back(static_cast<uint8_t>(v >> 24));
  b.push_back(static_cast<uint8_t>(v >> 16));
  b.push_back(static_cast<uint8_t>(v >> 8));
  b.push_back(static_cast<uint8_t>(v));
}
void chunk(std::vector<uint8_t>& b, const char* type, const uint8_t* data, size_t n) {
  put32(b, static_cast<uint32_t>(n));
  const size_t start = b.size();
  b.resize(start + 4 + n);
  std::memcpy(b.data() + start, type, 4);
  if (n) std::memcpy(b.data() + start + 4, data, n);
  const uLong crc = crc32(0L, b.data() + start, static_cast<uInt>(4 + n));
  put32(b, static_cast<uint32_t>(crc));
}
}  // namespace

std::vector<uint8_t> encode_png_palette(const cv::Mat& img, const std::array<cv::Vec3b, 256>& pal,
                                        int level) {
  if (img.type() != CV_8UC1 || img.empty())
    throw std::invalid_argument("encode_png_palette: needs a CV_8UC1 image");
  const int w = img.cols, h = img.rows;
  std::vector<uint8_t> raw(static_cast<size_t>(h) * (w + 1));
  for (int y = 0; y < h; ++y) {
    raw[static_cast<size_t>(y) * (w + 1)] = 0;  // filter: None
    std::memcpy(&raw[static_cast<size_t>(y) * (w + 1) + 1], img.ptr<uint8_t>(y), w);
  }
  z_stream zs{};
  if (deflateInit2(&zs, std::clamp(level, 0, 9), Z_DEFLATED, 15, 8, Z_RLE) != Z_OK)
    throw std::runtime_error("encode_png_palette: deflateInit2 failed");
  std::vector<uint8_t> z(deflateBound(&zs, raw.size()));
  zs.next_in = raw.data();
  zs.avail_in = static_cast<uInt>(raw.size());
  zs.next_out = z.data();
  zs.avail_out = static_cast<uInt>(z.size());
  const int rc = deflate(&zs, Z_FINISH);
  const size_t zn = zs.total_out;
  deflateEnd(&zs);
  if (rc != Z_STREAM_END) throw std::runtime_error("encode_png_palette: deflate failed");
  std::vector<uint8_t> out;
  out.reserve(zn + 1024);
  static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  out.resize(8);
  std::memcpy(out.data(), sig, 8);
  uint8_t ihdr[13];
  const uint32_t W = static_cast<uint32_t>(w), H = static_cast<uint32_t>(h);
  ihdr[0] = W >> 24, ihdr[1] = W >> 16, ihdr[2] = W >> 8, ihdr[3] = W;
  ihdr[4] = H >> 24, ihdr[5] = H >> 16, ihdr[6] = H >> 8, ihdr[7] = H;
  ihdr[8] = 8;   // bit depth
  ihdr[9] = 3;   // colour type: palette
  ihdr[10] = 0;  // deflate
  ihdr[11] = 0;  // adaptive filtering (method 0)
  ihdr[12] = 0;  // no interlace
  chunk(out, "IHDR", ihdr, sizeof ihdr);
  uint8_t plte[256 * 3];
  for (int i = 0; i < 256; ++i) {
    plte[3 * i] = pal[i][2];  // BGR -> RGB
    plte[3 * i + 1] = pal[i][1];
    plte[3 * i + 2] = pal[i][0];
  }
  chunk(out, "PLTE", plte, sizeof plte);
  chunk(out, "IDAT", z.data(), zn);
  chunk(out, "IEND", nullptr, 0);
  return out;
}

}  // namespace auvsil::sensors
