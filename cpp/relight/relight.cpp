// Folding directional lights into SH weights, and the per-pixel weighted sum of coefficient maps.
#include "relight/relight.h"

#include <algorithm>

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

void apply_weights(const CoefficientMaps& maps, const ChannelWeights& weights, Image& out) {
  if (out.width != maps.width || out.height != maps.height || out.channels != 3)
    out = Image(maps.width, maps.height, 3);
  const long pixels = long(maps.pixels());
  const int count = std::min(maps.count(), sh_count(weights.lmax));
  constexpr long kChunk = 2048;  // a chunk's accumulator stays in L1 while every map streams by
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

Image relight(const CoefficientMaps& maps, std::span<const Light> lights) {
  Image out(maps.width, maps.height, 3);
  apply_weights(maps, fold_directional_lights(lights, maps.lmax), out);
  return out;
}

}  // namespace plenillum
