// The reference relight: the textbook double loop, kept deliberately plain.
#include "bench/reference_relight.h"

#include <algorithm>

namespace plenillum {

__attribute__((optimize("no-tree-vectorize", "no-tree-slp-vectorize"))) void
reference_apply_weights(const CoefficientMaps& maps, const ChannelWeights& weights, Image& out) {
  if (out.width != maps.width || out.height != maps.height || out.channels != 3)
    out = Image(maps.width, maps.height, 3);
  const int count = std::min(maps.count(), sh_count(weights.lmax));
  const size_t pixels = maps.pixels();
  for (size_t p = 0; p < pixels; ++p)
    for (int c = 0; c < 3; ++c) {
      double sum = 0;
      if (c < maps.channels)
        for (int k = 0; k < count; ++k) sum += double(weights.w[c][k]) * maps.map(c, k)[p];
      out.pixels[p * 3 + c] = float(sum);
    }
}

void previous_apply_weights(const CoefficientMaps& maps, const ChannelWeights& weights,
                            Image& out) {
  if (out.width != maps.width || out.height != maps.height || out.channels != 3)
    out = Image(maps.width, maps.height, 3);
  const long pixels = long(maps.pixels());
  const int count = std::min(maps.count(), sh_count(weights.lmax));
  constexpr long kChunk = 2048;
  const long chunks = (pixels + kChunk - 1) / kChunk;
#pragma omp parallel for schedule(static)
  for (long chunk = 0; chunk < chunks; ++chunk) {
    const long p0 = chunk * kChunk, n = std::min(kChunk, pixels - p0);
    float acc[kChunk];
    for (int c = 0; c < std::min(maps.channels, 3); ++c) {
      std::fill(acc, acc + n, 0.f);
      for (int k = 0; k < count; ++k) {
        const float w = weights.w[c][k];
        if (w == 0.f) continue;
        const float* __restrict map = maps.map(c, k) + p0;
        for (long i = 0; i < n; ++i) acc[i] += w * map[i];
      }
      float* dst = out.pixels.data() + p0 * 3 + c;
      for (long i = 0; i < n; ++i) dst[i * 3] = acc[i];
    }
  }
}

}  // namespace plenillum
