// VQ codebook: reproducible training, clustered data recovered exactly, and assignment picks
// the nearest codeword (checked by brute force).
#include <gtest/gtest.h>

#include <random>

#include "codec/vq_codebook.h"

namespace plenillum {
namespace {

TEST(VqCodebook, RecoversWellSeparatedClustersAndIsReproducible) {
  const int dim = 16, clusters = 8, per = 200;
  std::mt19937 rng(4);
  std::normal_distribution<float> noise(0, 0.01f);
  std::vector<float> centres(clusters * dim), data;
  for (auto& c : centres) c = std::uniform_real_distribution<float>(-10, 10)(rng);
  for (int c = 0; c < clusters; ++c)
    for (int i = 0; i < per; ++i)
      for (int d = 0; d < dim; ++d) data.push_back(centres[c * dim + d] + noise(rng));
  VqTraining opt;
  opt.entries = clusters;
  VqCodebook a = train_codebook(data.data(), clusters * per, dim, opt);
  VqCodebook b = train_codebook(data.data(), clusters * per, dim, opt);
  EXPECT_EQ(a.codewords, b.codewords);
  auto labels = assign_codewords(a, data.data(), clusters * per);
  double worst = 0;
  for (size_t i = 0; i < labels.size(); ++i)
    for (int d = 0; d < dim; ++d)
      worst = std::max(worst, double(std::abs(a.codeword(labels[i])[d] - data[i * dim + d])));
  EXPECT_LT(worst, 0.1);  // every vector lands on its own cluster's centre
}

TEST(VqCodebook, AssignmentIsTheNearestCodeword) {
  std::mt19937 rng(5);
  std::normal_distribution<float> n;
  std::vector<float> data(3000 * 16);
  for (auto& v : data) v = n(rng);
  VqCodebook book = train_codebook(data.data(), 3000, 16, {});
  auto labels = assign_codewords(book, data.data(), 3000);
  for (int i = 0; i < 3000; i += 37) {
    double best = 1e300;
    for (int j = 0; j < book.entries; ++j) {
      double d = 0;
      for (int k = 0; k < 16; ++k) d += std::pow(book.codeword(j)[k] - data[i * 16 + k], 2);
      best = std::min(best, d);
    }
    double got = 0;
    for (int k = 0; k < 16; ++k) got += std::pow(book.codeword(labels[i])[k] - data[i * 16 + k], 2);
    EXPECT_NEAR(got, best, 1e-4 * (1 + best));
  }
}

}  // namespace
}  // namespace plenillum
