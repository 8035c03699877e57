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

}  // namespace plenillum
