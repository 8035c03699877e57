// The first, per-pixel implementation of positional lights (the SH basis evaluated per pixel and
// emitter): the bench's row the batched add_emitters (relight/positional.h) is measured against,
// and the tests' float reference for it. Same contract as add_emitters, without shadows.
#pragma once

#include <cstdint>
#include <span>

#include "relight/positional.h"

namespace plenillum {

void add_emitters_per_pixel(const CoefficientMaps& maps, std::span<const Emitter> emitters,
                            const SurfacePoints& points, Image& out, const uint8_t* mask = nullptr);

}  // namespace plenillum
