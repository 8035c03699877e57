// Relighting a coded tile in the DCT domain equals decoding its planes, undoing the colour
// transform and taking the weighted sum — for every codec and colour space.
#include <gtest/gtest.h>

#include <cmath>

#include "relight/tile_relight.h"

namespace plenillum {
namespace {

TEST(TileRelight, DctDomainEqualsDecodeThenSum) {
  const int w = 19, h = 13, K = 9;
  std::vector<float> planes(size_t(3) * K * w * h);
  for (size_t i = 0; i < planes.size(); ++i) planes[i] = std::sin(0.37f * i) * std::cos(0.011f * i);
  ChannelWeights weights;
  weights.lmax = 2;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < K; ++k) weights.w[r].push_back(0.3f * (r + 1) - 0.1f * k);
  for (ColorSpace color : {ColorSpace::rgb, ColorSpace::ycocg}) {
    for (CodecKind kind : {CodecKind::raw, CodecKind::dct}) {
      CodecConfig cfg;
      cfg.kind = kind;
      cfg.color = color;
      cfg.count = K;
      cfg.plane_steps.assign(3 * K, 0.002f);
      auto bytes = encode_tile_planes(planes.data(), w, h, K, cfg);
      std::vector<float> decoded(planes.size());
      decode_tile_planes(bytes.data(), bytes.size(), w, h, K, cfg, decoded.data(), "t");
      const Mat3& inv = inverse_matrix(color);
      std::vector<float> expect(size_t(w) * h * 3, 0.f), got(expect.size());
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < K; ++k)
          for (int i = 0; i < w * h; ++i)
            for (int r = 0; r < 3; ++r)
              expect[size_t(i) * 3 + r] += weights.w[r][k] * inv(r, j) * decoded[(size_t(j) * K + k) * w * h + i];
      relight_coded_tile(bytes.data(), bytes.size(), w, h, K, cfg, weights, got.data(), "t");
      for (size_t i = 0; i < got.size(); ++i)
        ASSERT_NEAR(got[i], expect[i], 2e-5) << to_string(kind) << " " << to_string(color) << " at " << i;
    }
  }
}

TEST(TileRelight, NeededPixelsGetTheWholeTilesValues) {
  // Only some pixels wanted (a view's footprints): DCT blocks and raw row spans without one are
  // skipped, and the wanted pixels are exactly what relighting the whole tile gives.
  const int w = 37, h = 21, K = 4;
  std::vector<float> planes(size_t(3) * K * w * h);
  for (size_t i = 0; i < planes.size(); ++i) planes[i] = std::cos(0.21f * i) + 0.1f;
  ChannelWeights weights;
  weights.lmax = 1;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < K; ++k) weights.w[r].push_back(0.5f - 0.2f * k + 0.1f * r);
  std::vector<uint8_t> needed(size_t(w) * h, 0);
  for (int y = 3; y < 9; ++y)
    for (int x = 20; x < 26; ++x) needed[size_t(y) * w + x] = 1;
  needed[size_t(17) * w + 2] = 1;
  for (CodecKind kind : {CodecKind::raw, CodecKind::dct}) {
    CodecConfig cfg;
    cfg.kind = kind;
    cfg.color = ColorSpace::ycocg;
    cfg.count = K;
    cfg.plane_steps.assign(3 * K, 0.01f);
    auto bytes = encode_tile_planes(planes.data(), w, h, K, cfg);
    std::vector<float> whole(size_t(w) * h * 3), part(whole.size(), -7.f);
    relight_coded_tile(bytes.data(), bytes.size(), w, h, K, cfg, weights, whole.data(), "t");
    relight_coded_tile(bytes.data(), bytes.size(), w, h, K, cfg, weights, part.data(), "t", {},
                       needed.data());
    int untouched = 0;
    for (size_t i = 0; i < needed.size(); ++i) {
      for (int r = 0; r < 3; ++r)
        if (needed[i]) ASSERT_EQ(part[i * 3 + r], whole[i * 3 + r]) << to_string(kind) << " " << i;
      untouched += part[i * 3] == -7.f;
    }
    EXPECT_GT(untouched, w * h / 2) << to_string(kind);  // most of the tile was never relit
  }
}

}  // namespace
}  // namespace plenillum
