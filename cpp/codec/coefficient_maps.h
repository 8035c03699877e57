// CoefficientMaps: the seed's Fig. 13 — one image per SH coefficient per colour channel, stored
// coefficient-major ([channel][coefficient][pixel]) so relighting streams each map once.
#pragma once

#include <cstddef>
#include <vector>

#include "sh/basis.h"

namespace plenillum {

struct CoefficientMaps {
  int width = 0, height = 0, lmax = 0, channels = 3;
  std::vector<float> data;  // [channel][coefficient][y·width + x]

  CoefficientMaps() = default;
  CoefficientMaps(int w, int h, int l, int c = 3)
      : width(w), height(h), lmax(l), channels(c), data(size_t(c) * sh_count(l) * w * h, 0.f) {}
  int count() const { return sh_count(lmax); }
  size_t pixels() const { return size_t(width) * height; }
  float* map(int channel, int k) { return data.data() + (size_t(channel) * count() + k) * pixels(); }
  const float* map(int channel, int k) const {
    return data.data() + (size_t(channel) * count() + k) * pixels();
  }
};

}  // namespace plenillum
