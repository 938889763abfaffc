#include <zlib.h>
#include <cstdio>
#include <stdexcept>
#include <strata/frontends/datasets/simulator.hpp>
#include <strata/frontends/datasets/text_parsing.hpp>

namespace strata::datasets::sim {
namespace {
void put32(std::vector<unsigned char>& b, std::uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(static_cast<unsigned char>(v >> s));
}
// A PNG chunk: length, type, data, CRC-32 of type + data (PNG spec, section 5.3).
void chunk(std::FILE* f, const char* type, const std::vector<unsigned char>& data) {
  std::vector<unsigned char> b;
  put32(b, static_cast<std::uint32_t>(data.size()));
  b.insert(b.end(), type, type + 4);
  b.insert(b.end(), data.begin(), data.end());
  const uLong crc = crc32(0L, b.data() + 4, static_cast<uInt>(b.size() - 4));
  put32(b, static_cast<std::uint32_t>(crc));
  std::fwrite(b.data(), 1, b.size(), f);
}
}  // namespace

void writePngGray(const std::string& path, int w, int h, const std::vector<std::uint8_t>& px) {
  if (w <= 0 || h <= 0 || px.size() != static_cast<std::size_t>(w) * static_cast<std::size_t>(h))
    throw std::invalid_argument("PNG size does not match the pixel buffer");
  std::vector<unsigned char> raw;
  raw.reserve(static_cast<std::size_t>(h) * (static_cast<std::size_t>(w) + 1));
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);  // filter type None
    raw.insert(raw.end(), px.begin() + static_cast<long>(y) * w, px.begin() + static_cast<long>(y + 1) * w);
  }
  uLongf len = compressBound(static_cast<uLong>(raw.size()));
  std::vector<unsigned char> z(len);
  if (compress2(z.data(), &len, raw.data(), static_cast<uLong>(raw.size()), Z_BEST_SPEED) != Z_OK)
    throw std::runtime_error("zlib compression failed for " + path);
  z.resize(len);
  std::FILE* f = openForWrite(path, "wb");
  static const unsigned char sig[8] = {137, 80, 78, 71, 13, 10, 26, 10};
  std::fwrite(sig, 1, 8, f);
  std::vector<unsigned char> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(w));
  put32(ihdr, static_cast<std::uint32_t>(h));
  ihdr.insert(ihdr.end(), {8, 0, 0, 0, 0});  // 8-bit, greyscale, deflate, filter 0, no interlace
  chunk(f, "IHDR", ihdr);
  chunk(f, "IDAT", z);
  chunk(f, "IEND", {});
  closeWritten(f, path);
}

}  // namespace strata::datasets::sim
