// apply_projector (see apply_projector.h): a small register-blocked kernel over panels of 64
// columns. Each panel is first copied (zero-padded) into a contiguous buffer, so the edge of the
// data takes exactly the path its middle takes.
#include "encode/apply_projector.h"

#include <algorithm>
#include <cstring>

#include "util/error.h"

namespace plenillum {

namespace {

typedef float v4 __attribute__((vector_size(16)));
constexpr int kPanel = 64;   // columns per panel
constexpr int kStripe = 8;   // columns per register block (two v4)

inline v4 load4(const float* p) {
  v4 v;
  std::memcpy(&v, p, sizeof(v));
  return v;
}
inline void store4(float* p, v4 v) { std::memcpy(p, &v, sizeof(v)); }

// R rows of the output for 8 columns of a packed panel: acc = acc + p·s, in n order.
template <int R>
void block(const float* by_column, int K, int k0, int N, const float* panel, float* dst) {
  v4 lo[R], hi[R];
  for (int r = 0; r < R; ++r) lo[r] = hi[r] = v4{0, 0, 0, 0};
  for (int n = 0; n < N; ++n) {
    const v4 s0 = load4(panel + size_t(n) * kPanel), s1 = load4(panel + size_t(n) * kPanel + 4);
    const float* pk = by_column + size_t(n) * K + k0;
    for (int r = 0; r < R; ++r) {
      const float w = pk[r];
      lo[r] = lo[r] + w * s0;
      hi[r] = hi[r] + w * s1;
    }
  }
  for (int r = 0; r < R; ++r) {
    store4(dst + r * kStripe, lo[r]);
    store4(dst + r * kStripe + 4, hi[r]);
  }
}

void rows_block(const FloatProjector& p, int k0, int R, const float* panel, float* dst) {
  switch (R) {
    case 6: return block<6>(p.by_column.data(), p.rows, k0, p.cols, panel, dst);
    case 5: return block<5>(p.by_column.data(), p.rows, k0, p.cols, panel, dst);
    case 4: return block<4>(p.by_column.data(), p.rows, k0, p.cols, panel, dst);
    case 3: return block<3>(p.by_column.data(), p.rows, k0, p.cols, panel, dst);
    case 2: return block<2>(p.by_column.data(), p.rows, k0, p.cols, panel, dst);
    default: return block<1>(p.by_column.data(), p.rows, k0, p.cols, panel, dst);
  }
}

}  // namespace

FloatProjector float_projector(const Projector& projector, const std::vector<bool>& keep) {
  const auto& M = projector.matrix;
  if (keep.size() != size_t(M.cols()))
    throw Error("projector has " + std::to_string(M.cols()) + " columns for " +
                std::to_string(keep.size()) + " directions");
  FloatProjector p;
  p.rows = int(M.rows());
  for (int n = 0; n < int(M.cols()); ++n) {
    if (!keep[n]) continue;
    p.directions.push_back(n);
    for (int k = 0; k < p.rows; ++k) p.by_column.push_back(float(M(k, n)));
  }
  p.cols = int(p.directions.size());
  return p;
}

void apply_projector(const FloatProjector& p, const float* const* rows, size_t m,
                     float* const* out) {
  const long panels = long((m + kPanel - 1) / kPanel);
  const int K = p.rows, N = p.cols;
#pragma omp parallel
  {
    std::vector<float> panel(size_t(std::max(N, 1)) * kPanel);
    std::vector<float> result(size_t(6) * kStripe);
#pragma omp for schedule(static)
    for (long q = 0; q < panels; ++q) {
      const size_t j0 = size_t(q) * kPanel, w = std::min<size_t>(kPanel, m - j0);
      for (int n = 0; n < N; ++n) {
        float* dst = panel.data() + size_t(n) * kPanel;
        std::memcpy(dst, rows[n] + j0, w * sizeof(float));
        std::fill(dst + w, dst + kPanel, 0.f);
      }
      for (size_t s = 0; s < w; s += kStripe) {
        const size_t ws = std::min<size_t>(kStripe, w - s);
        for (int k0 = 0; k0 < K; k0 += 6) {
          const int R = std::min(6, K - k0);
          rows_block(p, k0, R, panel.data() + s, result.data());
          for (int r = 0; r < R; ++r)
            std::memcpy(out[k0 + r] + j0 + s, result.data() + r * kStripe, ws * sizeof(float));
        }
      }
    }
  }
}

}  // namespace plenillum
