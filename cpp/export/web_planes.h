// The coefficient maps as 8-bit image planes a browser decodes natively (docs/web.md, "Data"):
// one RGB plane per SH coefficient k, channel c of plane k holding coefficient k of colour c.
//
// Why this form: 8 bits of a coefficient spread over its whole range would lose the dark half of
// the image (the output is sRGB, so its dark steps are fine). Plane 0 therefore holds the DC term
// through a power curve, c0 = scale·(b/255)^γ, and plane k ≥ 1 the ratio c_k / c0, which for
// the non-negative radiance of a pixel is bounded by max|Y_k|/Y_0 (|∫f·Y_k| ≤ max|Y_k|·∫f):
// r = range·(b − 128)/127, zero exact, so every error is relative to the pixel's own brightness.
#pragma once

#include <cstdint>
#include <vector>

#include "codec/coefficient_maps.h"

namespace plenillum {

constexpr double kWebDcGamma = 2.2;

struct WebPlane {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;          // [y][x][c]
  double scale[3] = {0, 0, 0};       // k = 0: c0 at byte 255; k ≥ 1: the ratio at byte 255
};

// The bound on |c_k / c_0| for non-negative radiance: max over the sphere of |Y_lm| / Y_00.
double sh_ratio_bound(int l, int m);

// Quantises coefficient k of every channel (maps must have 3 channels).
WebPlane quantise_web_plane(const CoefficientMaps& maps, int k);

// The static layer ([y][x][rgb], what the scene shows without the grid light, which the page
// adds to the relit sum) through plane 0's power curve: v = scale·(b/255)^γ per channel, so its
// error too is relative to the pixel's own brightness.
WebPlane quantise_web_static(const std::vector<float>& layer, int width, int height);

// What a page decodes from a plane's byte b (for tests and reports): c0 or the ratio.
double decode_web_dc(uint8_t b, double scale);
double decode_web_ratio(uint8_t b, double scale);

// The depth as 24-bit fixed point over [0, max finite depth] in RGB (R the high byte); pixels
// without a surface (depth ≥ 1e9, as the depth files store the background) get 0xFFFFFF.
struct WebDepth {
  std::vector<uint8_t> rgb;
  double max_depth = 0;
};
WebDepth quantise_web_depth(const std::vector<float>& depth);

}  // namespace plenillum
