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
  kernel::weighted_sum_rgb(map_terms(maps, weights), 0, long(maps.pixels()), out.pixels.data());
}

Image relight(const CoefficientMaps& maps, std::span<const Light> lights) {
  Image out(maps.width, maps.height, 3);
  apply_weights(maps, fold_directional_lights(lights, maps.lmax), out);
  return out;
}

}  // namespace plenillum
