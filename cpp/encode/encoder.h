// Encoding: a loaded capture → SH coefficient maps (the seed's intra-pixel step), one matrix
// product of the projector with the stack of frames, and the .pif meta that goes with them.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "capture/capture_stack.h"
#include "codec/coefficient_maps.h"
#include "sh/projection.h"
#include "util/progress.h"

namespace plenillum {

// Which grid directions the manifest keeps (not skipped); skipped ones are exactly zero.
std::vector<bool> kept_directions(const Manifest& manifest);

CoefficientMaps project_capture(const CaptureStack& capture, const Projector& projector,
                                const ProgressFn& progress = {});

// The manifest subset a .pif keeps: renderer, world frame, camera, grid, unit light, fit.
nlohmann::json pif_meta(const Manifest& manifest, const Projector& projector);

}  // namespace plenillum
