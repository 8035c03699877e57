// The depth_log16 section (see depth_codec.h).
#include "container/depth_codec.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "camera/camera.h"
#include "codec/zstd_buffer.h"
#include "util/error.h"

namespace plenillum {

namespace {
constexpr float kNoSurface = kNoSurfaceThreshold, kNoSurfaceOut = kNoSurfaceDepth;
constexpr uint16_t kNoSurfaceCode = 65535;
constexpr double kLevels = 65534;  // codes 0 … 65534 span [near, far] in log space
constexpr size_t kHeader = 8;      // float32 near, float32 far
}  // namespace

std::vector<uint8_t> encode_depth_log16(std::span<const float> depth, int width) {
  float near = 0, far = 0;
  for (float d : depth)
    if (d > 0 && d < kNoSurface) {
      near = near == 0 ? d : std::min(near, d);
      far = std::max(far, d);
    }
  const double lo = near > 0 ? std::log(double(near)) : 0;
  const double span = far > near ? std::log(double(far)) - lo : 1;
  std::vector<uint8_t> codes(depth.size() * 2);
  uint16_t previous = 0;
  for (size_t i = 0; i < depth.size(); ++i) {
    if (width > 0 && i % size_t(width) == 0) previous = 0;
    const float d = depth[i];
    uint16_t q = kNoSurfaceCode;
    if (d < kNoSurface)
      q = d <= near ? 0 : uint16_t(std::lround((std::log(double(d)) - lo) / span * kLevels));
    const uint16_t delta = uint16_t(q - previous);  // rows delta-coded, modulo 2^16
    previous = q;
    codes[2 * i] = uint8_t(delta), codes[2 * i + 1] = uint8_t(delta >> 8);
  }
  std::vector<uint8_t> out(kHeader);
  std::memcpy(out.data(), &near, 4);
  std::memcpy(out.data() + 4, &far, 4);
  std::vector<uint8_t> packed = zstd_compress(codes.data(), codes.size(), 19);
  out.insert(out.end(), packed.begin(), packed.end());
  return out;
}

std::vector<float> decode_depth_log16(std::span<const uint8_t> bytes, size_t pixels, int width,
                                      const std::string& where) {
  if (bytes.size() < kHeader) throw Error(where + ": the depth_log16 section is truncated");
  float near, far;
  std::memcpy(&near, bytes.data(), 4);
  std::memcpy(&far, bytes.data() + 4, 4);
  if (!std::isfinite(near) || !std::isfinite(far) || near < 0 || far < near)
    throw Error(where + ": the depth_log16 section's range is invalid");
  std::vector<uint8_t> codes =
      zstd_decompress(bytes.data() + kHeader, bytes.size() - kHeader, pixels * 2, where + ": depth_log16");
  const double lo = near > 0 ? std::log(double(near)) : 0;
  const double span = far > near ? std::log(double(far)) - lo : 1;
  std::vector<float> depth(pixels);
  uint16_t previous = 0;
  for (size_t i = 0; i < pixels; ++i) {
    if (width > 0 && i % size_t(width) == 0) previous = 0;
    previous = uint16_t(previous + (uint16_t(codes[2 * i]) | uint16_t(codes[2 * i + 1]) << 8));
    if (previous == kNoSurfaceCode) {
      depth[i] = kNoSurfaceOut;
    } else if (previous > kLevels) {
      throw Error(where + ": the depth_log16 section has an invalid code at pixel " +
                  std::to_string(i));
    } else {
      depth[i] = float(std::exp(lo + span * previous / kLevels));
    }
  }
  return depth;
}

}  // namespace plenillum
