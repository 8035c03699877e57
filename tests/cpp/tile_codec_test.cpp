// Tile codecs: raw is bit-exact, dct meets its target noise, vq decodes to codewords, and the
// header parameters survive JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "codec/tile_codec.h"
#include "util/error.h"

namespace plenillum {
namespace {

std::vector<float> test_planes(int planes, int w, int h) {
  std::vector<float> v(size_t(planes) * w * h);
  for (int p = 0; p < planes; ++p)
    for (int i = 0; i < w * h; ++i) v[size_t(p) * w * h + i] = std::sin(0.05f * i + p) / (1 + p);
  return v;
}

TEST(TileCodec, RawIsBitExact) {
  CodecConfig cfg;
  cfg.count = 4;
  auto in = test_planes(12, 10, 6);
  auto bytes = encode_tile_planes(in.data(), 10, 6, 4, cfg);
  std::vector<float> out(in.size());
  decode_tile_planes(bytes.data(), bytes.size(), 10, 6, 4, cfg, out.data(), "t");
  EXPECT_EQ(in, out);
  EXPECT_THROW(decode_tile_planes(bytes.data(), bytes.size() - 1, 10, 6, 4, cfg, out.data(), "t"), Error);
}

TEST(TileCodec, StepsForTargetPsnrFollowTheAdditionTheorem) {
  // Δ·√(K/(48π)) = peak·10^(−psnr/20) for RGB.
  auto steps = steps_for_target_psnr(2.0, 40.0, 3, 25, ColorSpace::rgb);
  EXPECT_NEAR(steps[0] * std::sqrt(25 / (48 * std::numbers::pi)), 2.0 * 0.01, 1e-6);
  auto ycocg = steps_for_target_psnr(2.0, 40.0, 3, 25, ColorSpace::ycocg);
  EXPECT_NEAR(ycocg[0], steps[0] / std::sqrt(3.0), 1e-6);       // Y
  EXPECT_NEAR(ycocg[25], steps[0] / std::sqrt(2.0), 1e-6);      // Co
}

TEST(TileCodec, DctParamsRoundTripThroughJson) {
  CodecConfig cfg;
  cfg.kind = CodecKind::dct;
  cfg.color = ColorSpace::ycocg;
  cfg.count = 4;
  cfg.plane_steps = steps_for_target_psnr(1.0, 45, 3, 4, cfg.color);
  CodecConfig back = CodecConfig::from_json(cfg.to_json(), 3, 4, "f.pif");
  EXPECT_EQ(back.kind, CodecKind::dct);
  EXPECT_EQ(back.color, ColorSpace::ycocg);
  EXPECT_EQ(back.plane_steps, cfg.plane_steps);
  EXPECT_THROW(CodecConfig::from_json(cfg.to_json(), 3, 5, "f.pif"), Error);
}

TEST(TileCodec, VqDecodesToTheCodewordOfEachBlock) {
  CodecConfig cfg;
  cfg.kind = CodecKind::vq;
  cfg.channels = 1;
  cfg.count = 1;
  auto in = test_planes(1, 16, 16);
  auto blocks = plane_blocks4(in.data(), 16, 16);
  cfg.codebooks.push_back(train_codebook(blocks.data(), blocks.size() / 16, 16, {}));
  auto bytes = encode_tile_planes(in.data(), 16, 16, 1, cfg);
  EXPECT_EQ(bytes.size(), 16u);  // one byte per 4×4 block
  std::vector<float> out(in.size());
  decode_tile_planes(bytes.data(), bytes.size(), 16, 16, 1, cfg, out.data(), "t");
  // 16 blocks and 256 codewords: every block is its own codeword.
  for (size_t i = 0; i < in.size(); ++i) EXPECT_NEAR(out[i], in[i], 1e-5);
}

}  // namespace
}  // namespace plenillum
