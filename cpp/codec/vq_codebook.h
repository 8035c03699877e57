// Vector quantisation of 4×4 blocks (the seed's VQ comparison, §VII-B): a k-means codebook
// trained with k-means++ seeding from a fixed seed (reproducible), on a bounded random sample of
// the blocks so training takes seconds where the seed's took hours, and nearest-codeword
// assignment through one matrix product per batch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace plenillum {

struct VqCodebook {
  int dim = 16;
  int entries = 256;
  std::vector<float> codewords;  // entries × dim
  const float* codeword(int i) const { return codewords.data() + size_t(i) * dim; }
};

struct VqTraining {
  int entries = 256;
  int iterations = 10;
  size_t max_samples = 4096;  // training set size; assignment still covers every vector
  uint64_t seed = 1;
};

// vectors: n × dim, row-major.
VqCodebook train_codebook(const float* vectors, size_t n, int dim, const VqTraining& options);

// Index of the nearest codeword of each vector.
std::vector<uint8_t> assign_codewords(const VqCodebook& book, const float* vectors, size_t n);

// Cuts a width × height plane into 4×4 blocks (edges replicated), raster order: n × 16.
std::vector<float> plane_blocks4(const float* plane, int width, int height);

}  // namespace plenillum
