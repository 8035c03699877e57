// Float16 coefficient maps: conversion and the relight kernel over them.
#include "relight/half_maps.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <string>

#include "relight/relight_kernel.h"
#include "util/error.h"

namespace plenillum {

HalfCoefficientMaps to_half(const CoefficientMaps& maps) {
  HalfCoefficientMaps h;
  h.width = maps.width;
  h.height = maps.height;
  h.lmax = maps.lmax;
  h.channels = maps.channels;
  h.data.resize(maps.data.size());
  for (size_t i = 0; i < maps.data.size(); ++i) {
    const float v = maps.data[i];
    if (!(std::fabs(v) <= 65504.f)) {
      size_t plane = i / maps.pixels(), p = i % maps.pixels();
      throw Error("coefficient map channel " + std::to_string(plane / maps.count()) + " k " +
                  std::to_string(plane % maps.count()) + " pixel (" +
                  std::to_string(p % maps.width) + ", " + std::to_string(p / maps.width) +
                  "): value " + std::to_string(v) + " does not fit float16");
    }
    _Float16 f = _Float16(v);
    std::memcpy(&h.data[i], &f, 2);
  }
  return h;
}

CoefficientMaps to_float(const HalfCoefficientMaps& h) {
  CoefficientMaps maps(h.width, h.height, h.lmax, h.channels);
  for (size_t i = 0; i < h.data.size(); ++i) {
    _Float16 f;
    std::memcpy(&f, &h.data[i], 2);
    maps.data[i] = float(f);
  }
  return maps;
}

void apply_weights(const HalfCoefficientMaps& maps, const ChannelWeights& weights, Image& out) {
  if (out.width != maps.width || out.height != maps.height || out.channels != 3)
    out = Image(maps.width, maps.height, 3);
  const long pixels = long(maps.pixels());
  const int count = std::min(maps.count(), sh_count(weights.lmax));
  const int channels = std::min(maps.channels, 3);
  std::vector<const uint16_t*> base[3];
  std::vector<float> w[3];
  for (int c = 0; c < channels; ++c)
    for (int k = 0; k < count; ++k)
      if (weights.w[c][k] != 0.f) {
        base[c].push_back(maps.map(c, k));
        w[c].push_back(weights.w[c][k]);
      }
  constexpr long kChunk = 1024;
  const long chunks = (pixels + kChunk - 1) / kChunk;
#pragma omp parallel
  {
    alignas(64) float acc[3][kChunk];
    std::vector<const uint16_t*> ptrs[3];
    for (int c = 0; c < 3; ++c) ptrs[c].resize(base[c].size());
#pragma omp for schedule(dynamic, 8)
    for (long chunk = 0; chunk < chunks; ++chunk) {
      const long p0 = chunk * kChunk, n = std::min(kChunk, pixels - p0);
      for (int c = 0; c < 3; ++c) {
        for (size_t j = 0; j < ptrs[c].size(); ++j) ptrs[c][j] = base[c][j] + p0;
        kernel::weighted_sum_f16(acc[c], ptrs[c].data(), w[c].data(), int(ptrs[c].size()), n);
      }
      kernel::interleave_rgb(acc[0], acc[1], acc[2], out.pixels.data() + p0 * 3, n);
    }
  }
}

}  // namespace plenillum
