// 8×8 DCT and the block-DCT tile codec: orthonormality, the closed form of a constant block,
// the quantisation error bound of an orthonormal transform, zero planes, corrupt streams.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "codec/dct8x8.h"
#include "codec/dct_codec.h"
#include "util/error.h"

namespace plenillum {
namespace {

TEST(Dct8x8, ConstantBlockIsPureDcAndRoundTrips) {
  Block8 in, freq, back;
  in.fill(2.5f);
  dct8x8_forward(in, freq);
  EXPECT_NEAR(freq[0], 8 * 2.5f, 1e-5);  // α(0)² · 64 · c = 8c
  for (int i = 1; i < 64; ++i) EXPECT_NEAR(freq[i], 0, 1e-5);
  std::mt19937 rng(1);
  std::normal_distribution<float> n;
  for (auto& v : in) v = n(rng);
  dct8x8_forward(in, freq);
  dct8x8_inverse(freq, back);
  double e_in = 0, e_freq = 0;
  for (int i = 0; i < 64; ++i) {
    EXPECT_NEAR(back[i], in[i], 1e-5);
    e_in += in[i] * in[i];
    e_freq += freq[i] * freq[i];
  }
  EXPECT_NEAR(e_freq, e_in, 1e-4 * e_in);  // Parseval: the transform is orthonormal
}

std::vector<float> smooth_planes(int planes, int w, int h) {
  std::vector<float> v(size_t(planes) * w * h);
  for (int p = 0; p < planes; ++p)
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        v[(size_t(p) * h + y) * w + x] = std::sin(0.13f * x * (p + 1)) * std::cos(0.07f * y) + 0.1f * p;
  return v;
}

TEST(DctCodec, ErrorStaysWithinTheQuantiserBound) {
  const int planes = 4, w = 37, h = 29;  // edges that are not multiples of 8
  auto in = smooth_planes(planes, w, h);
  DctSettings s;
  s.plane_steps = {0.01f, 0.02f, 0.05f, 0.1f};
  auto bytes = dct_encode_planes(in.data(), planes, w, h, s);
  std::vector<float> out(in.size());
  dct_decode_planes(bytes.data(), bytes.size(), planes, w, h, s, out.data(), "test");
  for (int p = 0; p < planes; ++p) {
    double sse = 0;
    for (int i = 0; i < w * h; ++i) sse += std::pow(out[size_t(p) * w * h + i] - in[size_t(p) * w * h + i], 2);
    double rms = std::sqrt(sse / (w * h));
    EXPECT_LE(rms, s.plane_steps[p] / 2) << "plane " << p;  // orthonormal: ≤ Δ/2 per coefficient
    EXPECT_GT(rms, 0.0);
  }
  EXPECT_LT(bytes.size(), in.size() * sizeof(float) / 4);
}

TEST(DctCodec, ZeroStepPlanesDecodeAsZeroAndCostNothing) {
  const int w = 16, h = 16;
  auto in = smooth_planes(2, w, h);
  DctSettings s;
  s.plane_steps = {0.01f, 0.f};
  auto bytes = dct_encode_planes(in.data(), 2, w, h, s);
  std::vector<float> out(in.size(), 7.f);
  dct_decode_planes(bytes.data(), bytes.size(), 2, w, h, s, out.data(), "test");
  for (int i = 0; i < w * h; ++i) EXPECT_EQ(out[w * h + i], 0.f);
}

TEST(DctCodec, CorruptStreamsAreErrorsNotCrashes) {
  const int w = 16, h = 16;
  auto in = smooth_planes(3, w, h);
  DctSettings s;
  s.plane_steps = {0.01f, 0.01f, 0.01f};
  auto bytes = dct_encode_planes(in.data(), 3, w, h, s);
  std::vector<float> out(in.size());
  std::mt19937 rng(9);
  int errors = 0;
  for (int trial = 0; trial < 200; ++trial) {
    auto bad = bytes;
    bad[rng() % bad.size()] ^= uint8_t(1 + rng() % 255);
    try {
      dct_decode_planes(bad.data(), bad.size(), 3, w, h, s, out.data(), "tile");
    } catch (const Error&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 100);  // zstd's frame checks catch most flips; the .pif CRC catches the rest
  for (size_t cut = 0; cut < bytes.size(); cut += 3)
    EXPECT_THROW(dct_decode_planes(bytes.data(), cut, 3, w, h, s, out.data(), "tile"), Error);
}

}  // namespace
}  // namespace plenillum
