// The seed's Fig. 4 alternatives to SH: relighting straight from the raw samples by nearest,
// bilinear or bicubic (Catmull–Rom) interpolation over the (θ, φ) grid. Like SH, the lights fold
// into one weight per sample direction and channel, and the image is a weighted sum of frames.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "capture/capture_stack.h"
#include "image/image.h"
#include "light/lights.h"

namespace plenillum {

enum class Interp { nearest, bilinear, bicubic };
std::string to_string(Interp interp);
Interp parse_interp(const std::string& name, const std::string& field);

// Weight of each grid sample (length grid.size()) for a unit light towards `dir` (core frame).
std::vector<double> interpolation_weights(const SphereGrid& grid, Vec3 dir, Interp interp);

Image relight_samples(const CaptureStack& capture, std::span<const Light> lights, Interp interp);

}  // namespace plenillum
