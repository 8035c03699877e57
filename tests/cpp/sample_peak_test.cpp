// SamplePeak: the dct peak is the brightest sample, except for fireflies far above the rest.
#include "encode/sample_peak.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

namespace plenillum {
namespace {

std::vector<float> uniform_samples(size_t n, float top, unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.f, top);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

TEST(SamplePeak, IsTheBrightestSampleWithoutOutliers) {
  SamplePeak p;
  auto v = uniform_samples(1 << 20, 0.8f);
  p.add(v.data(), v.size());
  float top = 0;
  for (float x : v) top = std::max(top, x);
  EXPECT_EQ(p.peak(), top);
  EXPECT_EQ(p.brightest(), top);
  // The level only 1e-5 of the samples exceed: 0.8·(1 − 1e-5), to the bin above it.
  EXPECT_GE(p.high_level(), 0.8f * (1 - 1e-5f));
  EXPECT_LE(p.high_level(), 0.8f * 1.045f);
}

TEST(SamplePeak, IgnoresAFireflyAndKeepsTheBrightestOfTheRest) {
  SamplePeak p;
  auto v = uniform_samples(1 << 20, 0.8f);
  v[12345] = 1e6f;
  v[999] = 3e5f;
  p.add(v.data(), v.size());
  EXPECT_EQ(p.brightest(), 1e6f);
  // Rounded up to its histogram bin (16 per octave): within 4.4 % above the true 0.8.
  EXPECT_GE(p.peak(), 0.8f * (1 - 1e-5f));
  EXPECT_LE(p.peak(), 0.8f * 1.045f);
}

TEST(SamplePeak, KeepsBrightRegionsThatAreNotOutliers) {
  // A lamp: 1 % of the samples at 50 among values below 1 is the scene's real peak.
  SamplePeak p;
  auto v = uniform_samples(1 << 20, 1.f);
  for (size_t i = 0; i < v.size(); i += 100) v[i] = 50.f;
  p.add(v.data(), v.size());
  EXPECT_EQ(p.peak(), 50.f);
}

TEST(SamplePeak, MergesPerThreadHistogramsAsOne) {
  auto v = uniform_samples(1 << 16, 2.f, 9);
  v[77] = 1e9f;
  SamplePeak whole, a, b;
  whole.add(v.data(), v.size());
  a.add(v.data(), v.size() / 3);
  b.add(v.data() + v.size() / 3, v.size() - v.size() / 3);
  a.merge(b);
  EXPECT_EQ(a.peak(), whole.peak());
  EXPECT_EQ(a.brightest(), whole.brightest());
}

TEST(SamplePeak, NonPositiveAndNaNSamplesHaveNoPeak) {
  SamplePeak p;
  for (float x : {0.f, -3.f, std::numeric_limits<float>::quiet_NaN()}) p.add(x);
  EXPECT_EQ(p.peak(), 0.f);
}

}  // namespace
}  // namespace plenillum
