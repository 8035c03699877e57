// The depth_log16 section: relative error within its bound, rays that hit nothing kept, rows
// independent, corrupt bytes refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "container/depth_codec.h"
#include "util/error.h"

namespace plenillum {
namespace {

TEST(DepthCodec, RelativeErrorWithinTheLogStep) {
  const int W = 37, H = 11;
  std::vector<float> depth(W * H);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (float& d : depth) d = float(0.05 * std::pow(2000.0, u(rng)));  // 0.05 to 100
  depth[5] = 1e10f;   // a ray that hits nothing
  depth[W] = 0.05f;   // the nearest, exactly
  std::vector<float> back = decode_depth_log16(encode_depth_log16(depth, W), depth.size(), W, "t");
  const double bound = std::log(2000.0) / 65534 / 2 * 1.01;
  for (size_t i = 0; i < depth.size(); ++i) {
    if (i == 5) {
      EXPECT_GE(back[i], 1e9f);
      continue;
    }
    EXPECT_LE(std::abs(std::log(double(back[i]) / depth[i])), bound) << i;
  }
}

TEST(DepthCodec, CompressesASmoothDepthWellBelowFourBytesAPixel) {
  const int W = 256, H = 128;
  std::vector<float> depth(W * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) depth[y * W + x] = float(2 + std::sin(x * 0.02) + 0.01 * y);
  EXPECT_LT(encode_depth_log16(depth, W).size(), depth.size());  // < 1 byte a pixel
}

TEST(DepthCodec, RefusesCorruptSections) {
  std::vector<float> depth(64, 3.f);
  std::vector<uint8_t> bytes = encode_depth_log16(depth, 8);
  EXPECT_THROW(decode_depth_log16(std::vector<uint8_t>(bytes.begin(), bytes.begin() + 6), 64, 8, "t"), Error);
  EXPECT_THROW(decode_depth_log16(bytes, 65, 8, "t"), Error);
  std::vector<uint8_t> bad = bytes;
  float nan = std::nanf("");
  std::memcpy(bad.data(), &nan, 4);
  EXPECT_THROW(decode_depth_log16(bad, 64, 8, "t"), Error);
}

}  // namespace
}  // namespace plenillum
