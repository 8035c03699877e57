// k-means++ seeding, Lloyd iterations and batched nearest-codeword search (see vq_codebook.h).
#include "codec/vq_codebook.h"

#include <Eigen/Core>
#include <algorithm>
#include <random>

#include "util/error.h"

namespace plenillum {

namespace {

using RowMatrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Nearest codeword of each row of X: argmin ‖x‖² − 2x·c + ‖c‖², ‖x‖² dropped (constant per row).
std::vector<int> nearest(const RowMatrix& C, const float* x, size_t n, int dim) {
  std::vector<int> out(n);
  Eigen::VectorXf c2 = C.rowwise().squaredNorm();
  constexpr size_t kBatch = 4096;
  for (size_t b0 = 0; b0 < n; b0 += kBatch) {
    size_t m = std::min(kBatch, n - b0);
    Eigen::Map<const RowMatrix> X(x + b0 * dim, m, dim);
    RowMatrix d = (-2.f * X * C.transpose()).rowwise() + c2.transpose();
#pragma omp parallel for
    for (long i = 0; i < long(m); ++i) d.row(i).minCoeff(&out[b0 + i]);
  }
  return out;
}

RowMatrix kmeans_pp_seed(const RowMatrix& X, int k, std::mt19937_64& rng) {
  const long n = X.rows();
  RowMatrix C(k, X.cols());
  C.row(0) = X.row(std::uniform_int_distribution<long>(0, n - 1)(rng));
  Eigen::VectorXf d2 = (X.rowwise() - C.row(0)).rowwise().squaredNorm();
  for (int j = 1; j < k; ++j) {
    double total = d2.cast<double>().sum();
    long pick = 0;
    if (total > 0) {
      double r = std::uniform_real_distribution<double>(0, total)(rng), acc = 0;
      for (pick = 0; pick < n - 1; ++pick) {
        acc += d2(pick);
        if (acc >= r) break;
      }
    } else {
      pick = std::uniform_int_distribution<long>(0, n - 1)(rng);
    }
    C.row(j) = X.row(pick);
    d2 = d2.cwiseMin((X.rowwise() - C.row(j)).rowwise().squaredNorm());
  }
  return C;
}

}  // namespace

VqCodebook train_codebook(const float* vectors, size_t n, int dim, const VqTraining& opt) {
  if (n == 0 || dim <= 0 || opt.entries < 1 || opt.entries > 256)
    throw Error("VQ training needs vectors and 1..256 codebook entries");
  std::mt19937_64 rng(opt.seed);
  size_t m = std::min(n, opt.max_samples);
  RowMatrix X(m, dim);
  std::vector<size_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t i = 0; i < m; ++i)
    X.row(long(i)) = Eigen::Map<const Eigen::RowVectorXf>(vectors + order[i] * dim, dim);
  int k = int(std::min<size_t>(opt.entries, m));
  RowMatrix C = kmeans_pp_seed(X, k, rng);
  for (int it = 0; it < opt.iterations; ++it) {
    auto labels = nearest(C, X.data(), m, dim);
    RowMatrix sum = RowMatrix::Zero(k, dim);
    std::vector<int> count(k, 0);
    for (size_t i = 0; i < m; ++i) {
      sum.row(labels[i]) += X.row(long(i));
      ++count[labels[i]];
    }
    for (int j = 0; j < k; ++j)
      if (count[j] > 0) C.row(j) = sum.row(j) / float(count[j]);
  }
  VqCodebook book;
  book.dim = dim;
  book.entries = opt.entries;
  book.codewords.assign(size_t(opt.entries) * dim, 0.f);
  std::copy(C.data(), C.data() + size_t(k) * dim, book.codewords.begin());
  for (int j = k; j < opt.entries; ++j)  // fewer vectors than entries: repeat the last codeword
    std::copy(C.data() + size_t(k - 1) * dim, C.data() + size_t(k) * dim,
              book.codewords.begin() + size_t(j) * dim);
  return book;
}

std::vector<uint8_t> assign_codewords(const VqCodebook& book, const float* vectors, size_t n) {
  Eigen::Map<const RowMatrix> C(book.codewords.data(), book.entries, book.dim);
  auto labels = nearest(C, vectors, n, book.dim);
  return {labels.begin(), labels.end()};
}

std::vector<float> plane_blocks4(const float* plane, int width, int height) {
  const int bw = (width + 3) / 4, bh = (height + 3) / 4;
  std::vector<float> out(size_t(bw) * bh * 16);
  float* o = out.data();
  for (int by = 0; by < bh; ++by)
    for (int bx = 0; bx < bw; ++bx)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x)
          *o++ = plane[size_t(std::min(by * 4 + y, height - 1)) * width + std::min(bx * 4 + x, width - 1)];
  return out;
}

}  // namespace plenillum
