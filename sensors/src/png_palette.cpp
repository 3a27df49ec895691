// Palette PNG (colour type 3, bit depth 8, filter type 0 "None" on every row)
// deflated with Intel ISA-L (igzip, zlib wrapper).
//
// Why not a PNG library: the FLS picture must be rendered and encoded in < 1 ms
// (bench_sonar). cv::imencode writes no palette PNGs (grayscale loses the
// colours, BGR takes ~4.6 ms) and forces the Sub filter (~1.6 ms even for
// grayscale); libpng is tied to zlib, whose deflate (level 1, Z_RLE, no filter)
// takes ~0.7 ms on a speckled 360 x 440 fan; libdeflate's level 1 is no faster.
// ISA-L's level 1 gives the same size as zlib's in about a third of the time.
// PNG itself is only four chunks around the deflate stream; libpng, OpenCV and
// Pillow decode the result.
#include <isa-l/crc.h>
#include <isa-l/igzip_lib.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "auvsil/sensors/fls_image.hpp"

namespace auvsil::sensors {
namespace {
uint8_t* put32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
  return p + 4;
}
// A chunk whose n data bytes are already at p + 8: writes length, type and CRC.
uint8_t* close_chunk(uint8_t* p, const char* type, size_t n) {
  put32(p, static_cast<uint32_t>(n));
  std::memcpy(p + 4, type, 4);
  const uint32_t crc = crc32_gzip_refl(0, p + 4, 4 + n);  // PNG's CRC-32 (= zlib's crc32)
  return put32(p + 8 + n, crc);
}

constexpr uint32_t kLevelBuf[ISAL_DEF_MAX_LEVEL + 1] = {
    ISAL_DEF_LVL0_DEFAULT, ISAL_DEF_LVL1_DEFAULT, ISAL_DEF_LVL2_DEFAULT, ISAL_DEF_LVL3_DEFAULT};

struct Scratch {
  std::vector<uint8_t> raw, level_buf;
  isal_zstream zs;
};
}  // namespace

void encode_png_palette(const cv::Mat& img, const std::array<cv::Vec3b, 256>& pal, int level,
                        std::vector<uint8_t>& out, const std::string& keyword,
                        const std::string& text) {
  if (img.type() != CV_8UC1 || img.empty())
    throw std::invalid_argument("encode_png_palette: needs a CV_8UC1 image");
  if (level < ISAL_DEF_MIN_LEVEL || level > ISAL_DEF_MAX_LEVEL)
    throw std::invalid_argument("encode_png_palette: level must be in [0, 3]");
  // Per-thread buffers: no allocation per frame once warm.
  thread_local Scratch s;
  const int w = img.cols, h = img.rows;
  const size_t row = static_cast<size_t>(w) + 1;
  s.raw.resize(static_cast<size_t>(h) * row);
  for (int y = 0; y < h; ++y) {
    s.raw[y * row] = 0;  // filter: None
    std::memcpy(&s.raw[y * row + 1], img.ptr<uint8_t>(y), w);
  }
  s.level_buf.resize(kLevelBuf[level]);

  // Signature, IHDR (8 + 25), PLTE (12 + 768), IDAT (12 + at most the input plus stored-block
  // headers and the zlib header and trailer), IEND (12).
  const size_t idat_max = s.raw.size() + 5 * (s.raw.size() / 16384 + 1) + 1024;
  const size_t text_n = keyword.empty() ? 0 : keyword.size() + 1 + text.size();
  out.resize(8 + 25 + 12 + 768 + (text_n ? 12 + text_n : 0) + 12 + idat_max + 12);
  uint8_t* p = out.data();
  static const uint8_t sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::memcpy(p, sig, 8);
  p += 8;
  uint8_t* d = put32(p + 8, static_cast<uint32_t>(w));
  d = put32(d, static_cast<uint32_t>(h));
  d[0] = 8;  // bit depth
  d[1] = 3;  // colour type: palette
  d[2] = 0;  // compression: deflate
  d[3] = 0;  // filter method 0 (rows say "None")
  d[4] = 0;  // no interlace
  p = close_chunk(p, "IHDR", 13);
  d = p + 8;
  for (int i = 0; i < 256; ++i) {  // BGR -> RGB
    *d++ = pal[i][2];
    *d++ = pal[i][1];
    *d++ = pal[i][0];
  }
  p = close_chunk(p, "PLTE", 768);
  if (text_n) {  // tEXt: keyword, a zero byte, the text (Latin-1)
    std::memcpy(p + 8, keyword.data(), keyword.size());
    p[8 + keyword.size()] = 0;
    std::memcpy(p + 9 + keyword.size(), text.data(), text.size());
    p = close_chunk(p, "tEXt", text_n);
  }

  isal_zstream& zs = s.zs;
  isal_deflate_stateless_init(&zs);
  zs.level = static_cast<uint32_t>(level);
  zs.level_buf = s.level_buf.empty() ? nullptr : s.level_buf.data();
  zs.level_buf_size = static_cast<uint32_t>(s.level_buf.size());
  zs.gzip_flag = IGZIP_ZLIB;
  zs.end_of_stream = 1;
  zs.flush = NO_FLUSH;
  zs.next_in = s.raw.data();
  zs.avail_in = static_cast<uint32_t>(s.raw.size());
  zs.next_out = p + 8;
  zs.avail_out = static_cast<uint32_t>(idat_max);
  if (const int rc = isal_deflate_stateless(&zs); rc != COMP_OK)
    throw std::runtime_error("encode_png_palette: isal_deflate_stateless failed (" +
                             std::to_string(rc) + ")");
  p = close_chunk(p, "IDAT", zs.total_out);
  p = close_chunk(p, "IEND", 0);
  out.resize(static_cast<size_t>(p - out.data()));
}

std::vector<uint8_t> encode_png_palette(const cv::Mat& indexed,
                                        const std::array<cv::Vec3b, 256>& palette_bgr, int level) {
  std::vector<uint8_t> out;
  encode_png_palette(indexed, palette_bgr, level, out);
  return out;
}

}  // namespace auvsil::sensors
