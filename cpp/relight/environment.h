// Environment light: an equirectangular HDR image projected onto SH once, L_k = Σ_pixels
// L(ω)·Y_k(ω)·ΔΩ, and folded into the per-channel weights like directional lights, so each
// pixel's response is one dot product per channel (∫ L(ω) f(ω) dω = Σ_k L_k f_k for the
// orthonormal basis). What precomputed radiance transfer does, and the seed does not.
// (The image's mapping to directions: light/environment_image.h.)
#pragma once

#include <vector>

#include "image/image.h"
#include "light/environment_image.h"
#include "light/lights.h"
#include "relight/relight.h"

namespace plenillum {

// Adds the environment's SH projection (rotated, times colour × intensity) to `weights`.
void fold_environment(const Light& light, const Image& image, ChannelWeights& weights);

// An environment split for relighting with traced visibility: its brightest pixels (a sun,
// radiance above sun_ratio × the environment's mean, at most max_suns of them) as directional
// lights at their own directions, so each casts its own hard shadow; the rest (the sky) folded
// into SH weights up to lmax, where a band-limited sun would ring and cast a weak shadow.
struct EnvironmentSplit {
  std::vector<Light> suns;
  ChannelWeights sky;
};
EnvironmentSplit split_environment(const Light& light, int lmax, double sun_ratio = 20,
                                   int max_suns = 16);

// Every distant light of `lights` folded into weights up to `lmax`: directional lights by
// evaluating Y at their direction, environment lights by projecting their image (read here).
// Positional lights are left out (relight/positional.h handles them).
ChannelWeights fold_distant_lights(std::span<const Light> lights, int lmax);

}  // namespace plenillum
