// The straightforward relight the fast kernel is measured against: per pixel, per channel, per
// coefficient, a double-precision dot product over the coefficient-major maps, one thread, no
// SIMD (vectorisation is switched off for it). Same inputs and outputs as apply_weights.
#pragma once

#include "codec/coefficient_maps.h"
#include "image/image.h"
#include "relight/relight.h"

namespace plenillum {

void reference_apply_weights(const CoefficientMaps& maps, const ChannelWeights& weights,
                             Image& out);

// The kernel main had before this benchmark (one map per pass over a 2048-pixel accumulator,
// static OpenMP chunks, strided RGB stores), kept so its speed-up is measured, not remembered.
void previous_apply_weights(const CoefficientMaps& maps, const ChannelWeights& weights,
                            Image& out);

}  // namespace plenillum
