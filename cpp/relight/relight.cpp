// Folding directional lights into SH weights, and the per-pixel weighted sum of coefficient maps.
#include "relight/relight.h"

#include <algorithm>

#include "relight/relight_kernel.h"
#include "util/error.h"

namespace plenillum {

ChannelWeights fold_directional_lights(std::span<const Light> lights, int lmax) {
  ShBasis basis(lmax);
  ChannelWeights cw;
  cw.lmax = lmax;
  for (auto& w : cw.w) w.assign(basis.count(), 0.f);
  std::vector<double> y(basis.count());
  for (size_t i = 0; i < lights.size(); ++i) {
    const Light& light = lights[i];
    if (light.type != LightType::directional)
      throw Error("light " + std::to_string(i) + ": type '" + to_string(light.type) +
                  "' cannot be folded into directional SH weights");
    basis.eval(light.direction, y.data());
    auto rad = light.radiance();
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < basis.count(); ++k) cw.w[c][k] += float(rad[c] * y[k]);
  }
  return cw;
}

// The light-independent part: which maps a channel reads, with their weights (zero weights and
// maps the file does not have are dropped, so they are never streamed).
struct ChannelTerms {
  std::vector<const float*> maps;
  std::vector<float> w;
};

void apply_weights(const CoefficientMaps& maps, const ChannelWeights& weights, Image& out) {
  if (out.width != maps.width || out.height != maps.height || out.channels != 3)
    out = Image(maps.width, maps.height, 3);
  const long pixels = long(maps.pixels());
  const int count = std::min(maps.count(), sh_count(weights.lmax));
  const int channels = std::min(maps.channels, 3);
  ChannelTerms terms[3];
  for (int c = 0; c < channels; ++c)
    for (int k = 0; k < count; ++k)
      if (weights.w[c][k] != 0.f) {
        terms[c].maps.push_back(maps.map(c, k));
        terms[c].w.push_back(weights.w[c][k]);
      }
  // Three accumulators of a chunk (12 KiB) stay in L1 while the maps stream by, each map once.
  // Chunks are handed out dynamically: on a busy machine a thread that loses its core does not
  // hold the image back, the other takes its share.
  constexpr long kChunk = 1024;
  const long chunks = (pixels + kChunk - 1) / kChunk;
#pragma omp parallel
  {
    alignas(64) float acc[3][kChunk];
    std::vector<const float*> ptrs[3];
    for (int c = 0; c < 3; ++c) ptrs[c].resize(terms[c].maps.size());
#pragma omp for schedule(dynamic, 8)
    for (long chunk = 0; chunk < chunks; ++chunk) {
      const long p0 = chunk * kChunk, n = std::min(kChunk, pixels - p0);
      for (int c = 0; c < 3; ++c) {
        for (size_t j = 0; j < ptrs[c].size(); ++j) ptrs[c][j] = terms[c].maps[j] + p0;
        kernel::weighted_sum_f32(acc[c], ptrs[c].data(), terms[c].w.data(), int(ptrs[c].size()),
                                 n);
      }
      kernel::interleave_rgb(acc[0], acc[1], acc[2], out.pixels.data() + p0 * 3, n);
    }
  }
}

Image relight(const CoefficientMaps& maps, std::span<const Light> lights) {
  Image out(maps.width, maps.height, 3);
  apply_weights(maps, fold_directional_lights(lights, maps.lmax), out);
  return out;
}

}  // namespace plenillum
