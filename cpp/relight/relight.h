// Relighting from SH coefficient maps (the seed's eq. 5 with Properties 1 and 2). Directional
// lights are folded first into one weight vector per channel, w_c[k] = Σ_i L_i,c·Y_k(L_i), so the
// per-pixel work is one dot product per channel whatever the number of lights.
#pragma once

#include <algorithm>
#include <span>
#include <type_traits>
#include <vector>

#include "codec/coefficient_maps.h"
#include "image/image.h"
#include "light/lights.h"
#include "relight/relight_kernel.h"

namespace plenillum {

struct ChannelWeights {
  int lmax = 0;
  std::vector<float> w[3];  // per channel, (l_max+1)² weights
};

// Folds every directional light; throws Error for light types this path cannot relight.
ChannelWeights fold_directional_lights(std::span<const Light> lights, int lmax);

// The kernel's terms for relighting `maps` (CoefficientMaps or HalfCoefficientMaps) by
// `weights`: map (c, k) with weight w_c[k], for the coefficients and channels both have.
template <class Maps>
auto map_terms(const Maps& maps, const ChannelWeights& weights) {
  kernel::RgbTerms<std::remove_cvref_t<decltype(*maps.map(0, 0))>> terms;
  const int count = std::min(maps.count(), sh_count(weights.lmax));
  for (int c = 0; c < std::min(maps.channels, 3); ++c)
    for (int k = 0; k < count; ++k) terms.add(c, maps.map(c, k), weights.w[c][k]);
  return terms;
}

// out(x, y, c) = Σ_k w_c[k]·map_{c,k}(x, y), written into an RGB image of the maps' size.
void apply_weights(const CoefficientMaps& maps, const ChannelWeights& weights, Image& out);

Image relight(const CoefficientMaps& maps, std::span<const Light> lights);

}  // namespace plenillum
