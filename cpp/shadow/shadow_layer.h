// The shadow layer of a .pif (docs/format.md, "Shadow layer"; docs/shadows.md): what a relight
// needs to draw hard shadows that move with the light. Where a pixel is `traced`, its
// coefficient maps hold its *unshadowed* response S (smooth in the light direction, what SH
// keeps well) and its visibility towards any light is a shadow ray through the hull; elsewhere
// (the hull disagreed with the capture's own shadows there: mirrors, noise, occluders the
// capture could not see) the maps hold the plain SH of the shadowed radiance and visibility is 1,
// the seed's method unchanged.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "shadow/visibility_hull.h"

namespace plenillum {

struct ShadowLayer {
  VisibilityHull hull;
  std::vector<uint8_t> traced;  // [y][x]: 1 where visibility is traced through the hull

  bool empty() const { return hull.empty(); }
};

// The "shadow_selector" section: the traced bits, zstd-compressed.
std::vector<uint8_t> encode_selector(std::span<const uint8_t> traced);
std::vector<uint8_t> decode_selector(std::span<const uint8_t> bytes, size_t pixels,
                                     const std::string& where);

// The layer from a .pif's two sections (PifContents / PifReader); an empty layer when both are
// empty. Errors name `where`.
ShadowLayer shadow_layer_from_sections(std::span<const uint8_t> hull, std::span<const uint8_t> selector,
                                       size_t pixels, const std::string& where);

// Visibility of one distant light (`direction` towards it, core frame) at every surface point
// (points [pixel][xyz]): 0 where a solid voxel of the hull lies beyond the shadow-ray offset
// along the ray to the light, else 1 — and 1 where there is no surface or, with `only`, where
// only[pixel] is 0. An orthographic shadow map of the hull's boundary voxels: one splat per voxel
// and one look-up per pixel, rather than a march per pixel.
void hull_visibility(const VisibilityHull& hull, std::span<const float> points, Vec3 direction,
                     const uint8_t* only, std::vector<float>& visibility);

// hull_visibility at the layer's traced pixels (1 elsewhere).
void directional_visibility(const ShadowLayer& layer, std::span<const float> points,
                            Vec3 direction, std::vector<float>& visibility);

// Whether the segment from surface point `x` to the light position `light` is clear.
inline bool point_light_clear(const VisibilityHull& hull, const float* x, const float* light) {
  Vec3 o{x[0], x[1], x[2]}, d = Vec3{light[0], light[1], light[2]} - o;
  double len = length(d);
  if (len <= 0) return true;
  return hull_ray_clear(hull, o, d * (1.0 / len), shadow_ray_offset(hull), len);
}

}  // namespace plenillum
