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
  kernel::weighted_sum_rgb(map_terms(maps, weights), 0, long(maps.pixels()), out.pixels.data());
}

}  // namespace plenillum
