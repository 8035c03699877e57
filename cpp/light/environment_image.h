// An environment light's equirectangular image as directions and solid angles: the mapping both
// the SH fold (relight/environment.h) and a renderer's reference (one parallel light per pixel)
// integrate over, kept here so the sampler needs nothing of the relight.
//
// Mapping (core frame, which is POV-Ray's): pixel centre (i + ½, j + ½) of a W × H image looks
// along longitude λ = 2π((i + ½)/W − ½) (positive towards +x), latitude β = π(½ − (j + ½)/H):
// ω = (cosβ sinλ, sinβ, cosβ cosλ), i.e. the image's centre looks along +z, its top is +y —
// what plenillum's equirect camera at the origin looking along +z renders.
#pragma once

#include <vector>

#include "image/image.h"
#include "light/lights.h"

namespace plenillum {

// The core-frame direction of pixel position (px, py) of a width × height environment image,
// before the light's rotation.
Vec3 environment_direction(int width, int height, double px, double py);

// Solid angle of any pixel of row `row` (exact cell area: Δ(sinβ)·2π/W).
double environment_pixel_solid_angle(int width, int height, int row);

// The light's image (RGB), checked: every pixel finite and ≥ 0. Errors name the file.
Image read_environment(const Light& light);

// The environment as one directional light per pixel (direction of the pixel's centre, colour =
// its radiance × solid angle × colour × intensity; black pixels left out): the same integral by
// the midpoint rule, which a renderer with parallel lights can render (reference images).
std::vector<Light> environment_as_directional(const Light& light);

}  // namespace plenillum
