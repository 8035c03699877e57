// Results that must not depend on the machine's thread count, and integer overflows a forged
// file must turn into errors: the environment fold's reduction, and the DCT streams' DC
// prediction in both of their readers.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <limits>

#include "codec/dct_codec.h"
#include "relight/environment.h"
#include "relight/tile_relight.h"
#include "util/error.h"

namespace plenillum {
namespace {

ChannelWeights fold_with_threads(const Light& light, const Image& sky, int threads) {
  const int saved = omp_get_max_threads();
  omp_set_num_threads(threads);
  ChannelWeights w;
  w.lmax = 4;
  for (auto& c : w.w) c.assign(25, 0.f);
  fold_environment(light, sky, w);
  omp_set_num_threads(saved);
  return w;
}

TEST(Determinism, EnvironmentFoldIsTheSameBitsWhateverTheThreadCount) {
  Image sky(64, 37, 3);  // 37 rows: blocks of rows do not divide it evenly
  for (size_t i = 0; i < sky.pixels.size(); ++i)
    sky.pixels[i] = float(std::fabs(std::sin(0.731 * double(i)))) * (1 + float(i % 97));
  Light light;
  light.type = LightType::environment;
  const ChannelWeights one = fold_with_threads(light, sky, 1);
  for (int threads : {2, 3, 5}) {
    const ChannelWeights many = fold_with_threads(light, sky, threads);
    for (int c = 0; c < 3; ++c) EXPECT_EQ(many.w[c], one.w[c]) << threads << " threads";
  }
  // And it is the projection: a constant sky of radiance 1 gives Y_00 weight √(4π).
  Image white(64, 32, 3);
  std::fill(white.pixels.begin(), white.pixels.end(), 1.f);
  EXPECT_NEAR(fold_with_threads(light, white, 3).w[1][0], std::sqrt(4 * M_PI), 1e-5);
}

void put_varint(std::vector<uint8_t>& out, uint64_t v) {
  while (v >= 0x80) {
    out.push_back(uint8_t(v) | 0x80);
    v >>= 7;
  }
  out.push_back(uint8_t(v));
}

// Two 8×8 blocks of one plane, each with only a DC level of +2^62 + 2^62: the second block's
// predicted DC overflows int64 (zigzag(v) = 2v for v ≥ 0).
std::vector<uint8_t> overflowing_dc_stream(int planes) {
  std::vector<uint8_t> s;
  for (int p = 0; p < planes; ++p)
    for (int block = 0; block < 2; ++block) {
      put_varint(s, 1);                                                   // one level
      put_varint(s, 0);                                                   // run 0: the DC
      put_varint(s, uint64_t(std::numeric_limits<int64_t>::max()) << 1);  // zigzag(INT64_MAX)
    }
  return s;
}

TEST(Determinism, AnOverflowingDcPredictionIsAnErrorInBothDctReaders) {
  struct Ignore : DctBlockVisitor {
    void block(int, int, int, const std::array<float, 64>&) override {}
  } ignore;
  DctSettings s;
  s.plane_steps = {1.f};
  try {
    dct_visit_stream(overflowing_dc_stream(1), 1, 16, 8, s, ignore, "tile 3");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tile 3: DCT DC level overflows"), std::string::npos)
        << e.what();
  }

  CodecConfig cfg;
  cfg.kind = CodecKind::dct;
  cfg.count = 1;
  cfg.plane_steps.assign(3, 1.f);
  ChannelWeights w;
  for (auto& c : w.w) c.assign(1, 1.f);
  std::vector<float> out(16 * 8 * 3);
  try {
    relight_dct_stream(overflowing_dc_stream(3), 16, 8, 1, cfg, w, out.data(), "tile 4");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tile 4: DCT DC level overflows"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace plenillum
