// The fast relight kernels against the reference implementation (an independent double-precision
// loop), against closed forms, and the float16 path against its rounding bound.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <numbers>
#include <random>

#include "bench/reference_relight.h"
#include "relight/half_maps.h"
#include "relight/relight.h"
#include "relight/relight_kernel.h"
#include "util/error.h"

namespace plenillum {
namespace {

CoefficientMaps random_maps(int w, int h, int lmax, uint32_t seed) {
  CoefficientMaps maps(w, h, lmax);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 4.f);
  for (float& v : maps.data) v = u(rng);
  return maps;
}

ChannelWeights random_weights(int lmax, uint32_t seed, bool some_zero) {
  ChannelWeights cw;
  cw.lmax = lmax;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.f, 2.f);
  for (auto& w : cw.w) {
    w.resize(sh_count(lmax));
    for (size_t k = 0; k < w.size(); ++k) w[k] = some_zero && k % 3 == 1 ? 0.f : u(rng);
  }
  return cw;
}

// Σ_k |w_k·m_k| at a pixel: the scale a float sum's rounding error is relative to.
double magnitude(const CoefficientMaps& maps, const ChannelWeights& cw, size_t p, int c) {
  double s = 0;
  int count = std::min(maps.count(), sh_count(cw.lmax));
  for (int k = 0; k < count; ++k) s += std::fabs(double(cw.w[c][k]) * maps.map(c, k)[p]);
  return s;
}

TEST(RelightKernel, FastEqualsReferenceWithin1e5Relative) {
  // Sizes that are not multiples of the chunk or the vector width; orders whose counts are not
  // multiples of four; zero weights; weights of a lower order than the maps.
  for (auto [w, h] : {std::pair{37, 29}, {1024, 3}, {1, 1}, {300, 7}})
    for (int lmax : {0, 1, 2, 4, 6})
      for (int wl : {lmax, std::max(0, lmax - 1)}) {
        CoefficientMaps maps = random_maps(w, h, lmax, 7 + lmax);
        ChannelWeights cw = random_weights(wl, 11 + wl, lmax % 2 == 0);
        Image fast, ref;
        apply_weights(maps, cw, fast);
        reference_apply_weights(maps, cw, ref);
        ASSERT_EQ(fast.width, w);
        ASSERT_EQ(fast.channels, 3);
        for (size_t p = 0; p < maps.pixels(); ++p)
          for (int c = 0; c < 3; ++c) {
            double bound = 1e-5 * std::max(1e-30, magnitude(maps, cw, p, c));
            ASSERT_NEAR(fast.pixels[p * 3 + c], ref.pixels[p * 3 + c], bound)
                << w << "x" << h << " lmax " << lmax << " weights " << wl << " pixel " << p;
          }
      }
}

TEST(RelightKernel, SingleConstantMapGivesClosedForm) {
  // Maps holding only a constant c in the Y_00 map relight, under any light direction, to
  // radiance · Y_00 · c with Y_00 = 1/(2√π) (the fold's weight times the map).
  CoefficientMaps maps(19, 5, 2);
  for (int c = 0; c < 3; ++c)
    for (size_t p = 0; p < maps.pixels(); ++p) maps.map(c, 0)[p] = 3.f;
  Light l;
  l.direction = {0.6, 0.0, 0.8};
  l.color = {1.f, 0.5f, 0.25f};
  l.intensity = 2;
  Image out = relight(maps, std::span<const Light>(&l, 1));
  const double y00 = 0.5 / std::sqrt(std::numbers::pi);
  for (size_t p = 0; p < maps.pixels(); ++p)
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(out.pixels[p * 3 + c], 3 * y00 * l.color[c] * 2, 1e-6);
}

TEST(RelightKernel, WeightedSumHandlesEveryCountAndLength) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (int count = 0; count <= 9; ++count)
    for (long n : {1L, 7L, 8L, 9L, 33L}) {
      std::vector<std::vector<float>> maps(count, std::vector<float>(n));
      std::vector<std::vector<uint16_t>> half(count, std::vector<uint16_t>(n));
      std::vector<const float*> ptr;
      std::vector<const uint16_t*> hptr;
      std::vector<float> w(count);
      for (int j = 0; j < count; ++j) {
        w[j] = u(rng);
        for (long i = 0; i < n; ++i) {
          // Values exactly representable in binary16, so both paths see the same numbers.
          maps[j][i] = std::round(u(rng) * 256.f) / 256.f;
          _Float16 f = _Float16(maps[j][i]);
          std::memcpy(&half[j][i], &f, 2);
        }
        ptr.push_back(maps[j].data());
        hptr.push_back(half[j].data());
      }
      std::vector<float> acc(n, 99.f), acc16(n, 99.f);
      kernel::weighted_sum_f32(acc.data(), ptr.data(), w.data(), count, n);
      kernel::weighted_sum_f16(acc16.data(), hptr.data(), w.data(), count, n);
      for (long i = 0; i < n; ++i) {
        double expect = 0, mag = 0;
        for (int j = 0; j < count; ++j) {
          expect += double(w[j]) * maps[j][i];
          mag += std::fabs(double(w[j]) * maps[j][i]);
        }
        ASSERT_NEAR(acc[i], expect, 1e-6 * (mag + 1e-30)) << count << " maps, n " << n;
        ASSERT_NEAR(acc16[i], expect, 1e-6 * (mag + 1e-30)) << count << " maps, n " << n;
      }
    }
}

TEST(RelightKernel, Float16WithinItsRoundingBound) {
  CoefficientMaps maps = random_maps(130, 9, 4, 3);
  ChannelWeights cw = random_weights(4, 4, false);
  HalfCoefficientMaps half = to_half(maps);
  EXPECT_EQ(half.data.size(), maps.data.size());
  Image f16, ref;
  apply_weights(half, cw, f16);
  reference_apply_weights(maps, cw, ref);
  for (size_t p = 0; p < maps.pixels(); ++p)
    for (int c = 0; c < 3; ++c) {
      // Each coefficient rounds to 11 significant bits: relative error ≤ 2⁻¹¹ per term.
      double bound = (std::ldexp(1.0, -11) + 1e-5) * magnitude(maps, cw, p, c);
      ASSERT_NEAR(f16.pixels[p * 3 + c], ref.pixels[p * 3 + c], bound) << "pixel " << p;
    }
  // And it is exactly the reference relight of the rounded maps, up to float summation.
  CoefficientMaps rounded = to_float(half);
  reference_apply_weights(rounded, cw, ref);
  for (size_t p = 0; p < maps.pixels(); ++p)
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(f16.pixels[p * 3 + c], ref.pixels[p * 3 + c],
                  1e-5 * magnitude(rounded, cw, p, c));
}

TEST(RelightKernel, Float16RoundsToNearestAndRejectsOverflow) {
  CoefficientMaps maps(3, 1, 0, 1);
  maps.data = {1.f, 1.f + std::ldexp(1.f, -10) * 0.75f, -0.333333f};
  CoefficientMaps back = to_float(to_half(maps));
  EXPECT_EQ(back.data[0], 1.f);
  EXPECT_EQ(back.data[1], 1.f + std::ldexp(1.f, -10));  // 1 + 0.75 ulp rounds up to 1 + ulp
  EXPECT_NEAR(back.data[2], -0.333333f, std::ldexp(0.25, -11));
  maps.data[1] = 1e5f;
  EXPECT_THROW(to_half(maps), Error);
}

}  // namespace
}  // namespace plenillum
