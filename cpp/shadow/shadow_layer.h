// The shadow layer of a .pif (docs/format.md, "Shadow layer"; docs/shadows.md): what a relight
// needs to draw hard shadows that move with the light. Where a pixel is `traced`, its
// coefficient maps hold its *unshadowed* response S (smooth in the light direction, what SH
// keeps well) and its visibility towards any light is a shadow ray through the hull; elsewhere
// (the hull disagreed with the capture's own shadows there: mirrors, noise, occluders the
// capture could not see) the maps hold the plain SH of the shadowed radiance and visibility is 1,
// the seed's method unchanged. A uniform sky's light is not traced but given by each pixel's
// ambient visibility, measured from the capture (docs/shadows.md, "Ambient visibility").
#pragma once

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "shadow/visibility_hull.h"

namespace plenillum {

struct ShadowLayer {
  VisibilityHull hull;
  std::vector<uint8_t> traced;  // [y][x]: 1 where visibility is traced through the hull
  // [y][x]: each pixel's ambient visibility × kAmbientOne, the share of its unshadowed response
  // to a uniform sky (band 0 of S) that its captured frames hold (band 0 of f's plain SH, as
  // luminance): kAmbientOne where untraced. A sky's band 0 lights a pixel by this, not by the
  // hull. Empty in files written before it (a sky's band 0 is then traced as its other bands).
  std::vector<uint8_t> ambient;

  bool empty() const { return hull.empty(); }
  bool has_ambient() const { return !ambient.empty(); }
};

constexpr int kAmbientOne = 255;  // ambient visibility 1 (8 bits: 0.4 % steps)

// The "shadow_selector" section: the traced bits, zstd-compressed.
std::vector<uint8_t> encode_selector(std::span<const uint8_t> traced);
std::vector<uint8_t> decode_selector(std::span<const uint8_t> bytes, size_t pixels,
                                     const std::string& where);
// The "ambient_visibility" section: the ambient bytes, zstd-compressed.
std::vector<uint8_t> encode_ambient(std::span<const uint8_t> ambient);
std::vector<uint8_t> decode_ambient(std::span<const uint8_t> bytes, size_t pixels,
                                    const std::string& where);

// The layer from a .pif's sections (PifContents / PifReader); an empty layer when hull and
// selector are empty; `ambient` may be empty (a file written before it). Errors name `where`.
ShadowLayer shadow_layer_from_sections(std::span<const uint8_t> hull, std::span<const uint8_t> selector,
                                       std::span<const uint8_t> ambient, size_t pixels,
                                       const std::string& where);

// An orthographic shadow map of the hull for one distant light (`direction` towards it, core
// frame), for the surface points ([pixel][xyz]) it is looked up at: one splat per boundary voxel
// and one look-up per pixel, rather than a ray march per pixel (docs/shadows.md, "Relighting").
// build() is called by *every* thread of the innermost enclosing OpenMP parallel region (its
// loops are orphaned work-sharing constructs; outside a region it runs on the calling thread
// alone) and ends with a barrier, so a relight can build the map and then use it in the same
// region: one fork and a few barriers per light instead of one parallel region per step, which
// on a busy 2-core machine each wait for a thread that another process has taken.
class DirectionalShadowMap {
 public:
  // Sizes the buffers shared by the threads for `pixels` surface points and any direction:
  // called on the thread that then opens the parallel region, before it (so build needs no
  // barrier of its own to size them).
  void prepare(const VisibilityHull& hull, long pixels);

  // `only` ([pixel], may be null): the pixels looked up; lit() is true at the others, at
  // pixels without a surface (NaN) and off the map.
  void build(const VisibilityHull& hull, std::span<const float> points, Vec3 direction,
             const uint8_t* only);

  // Whether the light reaches surface point `pixel`: no solid voxel lies beyond the shadow-ray
  // offset along the ray towards it (as hull_ray_clear decides, within a voxel at edges).
  bool lit(long pixel) const { return lit_[size_t(pixel)]; }

  // How far the next builds grow each voxel's footprint, in voxels (kShadowGrowth unless set;
  // 0: each texel is covered exactly when the ray along the light through its centre crosses
  // the voxel, as a traced ray decides). Set before the region, like prepare.
  void set_footprint_growth(double voxels) { growth_ = voxels; }

 private:
  bool look_up(long pixel) const {
    const int32_t t = texel_[size_t(pixel)];
    if (t < 0) return true;
    float top = maps_[0][size_t(t)];
    const int team = team_.load(std::memory_order_relaxed);
    for (int m = 1; m < team; ++m) top = std::max(top, maps_[size_t(m)][size_t(t)]);
    return !(top > key_[size_t(pixel)]);
  }

  std::vector<uint8_t> lit_;    // [pixel]: 1 where the light reaches it
  std::vector<int32_t> texel_;  // [pixel]: its texel; −1 where it is not looked up
  std::vector<double> key_;     // [pixel]: its depth towards the light plus the offset
  std::vector<std::vector<float>> maps_;  // per thread: the depth nearest the light per texel
  std::vector<std::vector<float>> lows_;  // per thread: its receivers' lowest depth per tile
  std::vector<float> threshold_;          // per tile: voxels no deeper shadow nothing looked up
  std::atomic<int> team_{1};              // threads of the last build: the maps lit() reads
  double growth_ = kShadowGrowth;         // voxels
};

// Visibility of one distant light (`direction` towards it, core frame) at every surface point
// (points [pixel][xyz]): 0 where a solid voxel of the hull lies beyond the shadow-ray offset
// along the ray to the light, else 1 — and 1 where there is no surface or, with `only`, where
// only[pixel] is 0. An orthographic shadow map of the hull's boundary voxels: one splat per voxel
// and one look-up per pixel, rather than a march per pixel.
void hull_visibility(const VisibilityHull& hull, std::span<const float> points, Vec3 direction,
                     const uint8_t* only, std::vector<float>& visibility,
                     double footprint_growth = kShadowGrowth);

// hull_visibility at the layer's traced pixels (1 elsewhere).
void directional_visibility(const ShadowLayer& layer, std::span<const float> points,
                            Vec3 direction, std::vector<float>& visibility,
                            double footprint_growth = kShadowGrowth);

// Each pixel's unit surface normal from its neighbours' points ([pixel][xyz], width × height
// pixels; the one-sided difference with the smaller step on each axis), turned towards `eye`
// (the side the camera saw); NaN where the pixel has no surface, both its neighbours on an axis
// lie across a depth edge (more than `edge` away), or eye is NaN.
std::vector<float> surface_normals(std::span<const float> points, int width, int height,
                                   Vec3 eye, double edge);
inline std::vector<float> surface_normals(const VisibilityHull& hull, std::span<const float> points,
                                          int width, int height, Vec3 eye) {
  return surface_normals(points, width, height, eye, 4 * hull.grid.cell);
}

// Whether the segment from surface point `x` to the light position `light` is clear. A ray that
// leaves its surface at a grazing angle (|n·l| < kGrazing) clips the surface's own voxels well
// past the plain offset (dark speckles on walls and roofs lit from the side), so there, given
// the surface's normal n (not NaN), the ray starts kNormalOffset voxels off the surface on the
// light's side and is checked from kNormalStart voxels on. Elsewhere the plain offset along the
// ray stays: offsetting every ray along its normal leaked light at the roof opening's edges
// (0.7 dB lost on the demo's point light). The constants were chosen on that light.
// Between grazing and head-on, the ray starts where it has risen kLift voxels above the surface
// (kLift / |n·l| along it, at most kLiftMax): at n·l ≈ 0.4 the plain offset ends a voxel above
// a wall, inside the band of maybe-solid voxels the hull keeps beside every surface, which
// speckled the walls behind the demo's chair under its spot light. The chair view gains
// 0.17 dB, the area light 0.23 dB; point, spot and Fig. 8 stay within 0.05 dB.
constexpr double kGrazing = 0.3, kNormalOffset = 0.75, kNormalStart = 1.0;
constexpr double kLift = 2.0, kLiftMax = 6.0;
inline bool point_light_clear(const VisibilityHull& hull, const float* x, const float* light,
                              const float* n = nullptr) {
  Vec3 o{x[0], x[1], x[2]};
  double start = shadow_ray_offset(hull);
  if (n && !std::isnan(n[0])) {
    const Vec3 nn{n[0], n[1], n[2]}, to = Vec3{light[0], light[1], light[2]} - o;
    const double c = dot(nn, to) / length(to);
    if (std::abs(c) < kGrazing) {
      o = o + nn * ((c < 0 ? -kNormalOffset : kNormalOffset) * hull.grid.cell);
      start = kNormalStart * hull.grid.cell;
    } else {
      start = std::max(start, std::min(kLiftMax, kLift / std::abs(c)) * hull.grid.cell);
    }
  }
  Vec3 d = Vec3{light[0], light[1], light[2]} - o;
  double len = length(d);
  if (len <= 0) return true;
  return hull_ray_clear(hull, o, d * (1.0 / len), start, len, kShadowGrowth);
}

}  // namespace plenillum
