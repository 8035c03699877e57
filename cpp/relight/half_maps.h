// Coefficient maps stored as IEEE binary16 (half the bytes of float32, so half the memory
// traffic of a relight), and relighting from them. Half keeps 11 significant bits: a relit pixel
// differs from the float32 relight by at most 2⁻¹¹·Σ_k |w_k·c_k| (plus subnormal flush near
// 6·10⁻⁵·Σ|w_k|), far below a capture's error against its renderer.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/coefficient_maps.h"
#include "image/image.h"
#include "relight/relight.h"

namespace plenillum {

struct HalfCoefficientMaps {
  int width = 0, height = 0, lmax = 0, channels = 3;
  std::vector<uint16_t> data;  // [channel][coefficient][y·width + x], binary16 bit patterns

  int count() const { return sh_count(lmax); }
  size_t pixels() const { return size_t(width) * height; }
  const uint16_t* map(int channel, int k) const {
    return data.data() + (size_t(channel) * count() + k) * pixels();
  }
};

// Rounds every coefficient to the nearest binary16 (values beyond ±65504 become ±inf: throws
// Error naming the map and pixel instead).
HalfCoefficientMaps to_half(const CoefficientMaps& maps);
CoefficientMaps to_float(const HalfCoefficientMaps& maps);

// out(x, y, c) = Σ_k w_c[k]·map_{c,k}(x, y), as apply_weights for float32 maps.
void apply_weights(const HalfCoefficientMaps& maps, const ChannelWeights& weights, Image& out);

}  // namespace plenillum
