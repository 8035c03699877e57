// encode_static_layer / decode_static_layer (see static_layer_codec.h).
#include "container/static_layer_codec.h"

#include <cmath>
#include <cstring>

#include "codec/zstd_buffer.h"
#include "util/error.h"

namespace plenillum {

namespace {
constexpr int kZstdLevel = 6;
}

std::vector<uint8_t> encode_static_layer(std::span<const float> rgb) {
  std::vector<uint8_t> raw(rgb.size() * 4);
  for (size_t i = 0; i < rgb.size(); ++i) {
    uint32_t u;
    std::memcpy(&u, &rgb[i], 4);
    for (int b = 0; b < 4; ++b) raw[4 * i + b] = uint8_t(u >> (8 * b));
  }
  return zstd_compress(raw.data(), raw.size(), kZstdLevel);
}

std::vector<float> decode_static_layer(std::span<const uint8_t> bytes, size_t pixels,
                                       const std::string& where) {
  std::vector<uint8_t> raw = zstd_decompress(bytes.data(), bytes.size(), pixels * 12, where);
  std::vector<float> rgb(pixels * 3);
  for (size_t i = 0; i < rgb.size(); ++i) {
    uint32_t u = uint32_t(raw[4 * i]) | uint32_t(raw[4 * i + 1]) << 8 |
                 uint32_t(raw[4 * i + 2]) << 16 | uint32_t(raw[4 * i + 3]) << 24;
    std::memcpy(&rgb[i], &u, 4);
    if (!std::isfinite(rgb[i]))
      throw Error(where + ": pixel " + std::to_string(i / 3) + " holds a non-finite value");
  }
  return rgb;
}

}  // namespace plenillum
