// Positional lights (point, spot, projector, area) relit per pixel, the seed's eq. 6 and Fig. 6:
// each pixel's surface point x = eye + ray·depth sees the light from the direction
// L(x) = (p − x)/|p − x|, and its response is Σ_k Y_k(L(x))·map_k(x) times the light's radiance,
// falloff, cone and slide at x. Pixels are relit in batches of consecutive pixels held as
// structure-of-arrays (positional_batch.cpp): the batch's light directions and factors, then
// the SH basis for the whole batch (the trig-free recurrence of sh/basis.h, float, vectorised,
// the factor folded into its seed), summed over every emitter into per-pixel weights, then one
// streaming pass over the maps for all emitters together. Batches run in parallel (OpenMP).
#pragma once

#include <cmath>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "camera/camera.h"
#include "codec/coefficient_maps.h"
#include "image/image.h"
#include "light/lights.h"
#include "sphere/world_frame.h"

namespace plenillum {

struct ShadowLayer;

// Every pixel's surface point in the core frame, [y][x][xyz]; NaN where the ray hits nothing
// (depth ≥ 1e9, the depth files' background).
struct SurfacePoints {
  int width = 0, height = 0;
  std::vector<float> xyz;
  // The camera's eye (core frame), the side every point was seen from; NaN when the camera has
  // no single eye (two-plane light fields) or the points came from elsewhere.
  Vec3 eye{NAN, NAN, NAN};
  bool empty() const { return xyz.empty(); }
};

// camera and depth in renderer coordinates (the capture's world frame); depth [y][x]. With
// `only` ([y][x]), pixels where it is 0 get NaN too (a view needs the points it samples).
SurfacePoints surface_points(const CameraModel& camera, const WorldFrame& frame, int width,
                             int height, std::span<const float> depth,
                             const uint8_t* only = nullptr);

// One point emitter (an area light is many): everything per-pixel evaluation needs, in floats.
struct Emitter {
  float pos[3];
  float rgb[3];
  Falloff falloff = Falloff::inverse_square;
  float fade_distance = 1, fade_power = 2;
  // Added to the distance² of the inverse square: a sphere light's sample (r²), so the samples
  // sum to what a disc of radius r facing the point gives, (1 − ¾r²/d²)/d² to second order,
  // where the ball's points alone give (1 + ¼r²/d²)/d² (sphere_light_samples).
  float soften = 0;
  bool casts_shadows = true;  // false: no shadow ray through a shadow layer (visibility 1)
  bool cone = false;  // spot: POV-Ray's cos^tightness and cubic edge
  float axis[3] = {0, -1, 0};
  float cos_outer = 0, cos_inner = 1, tightness = 0;
  const Image* slide = nullptr;  // projector
  float right[3] = {1, 0, 0}, up[3] = {0, 1, 0};
  float tan_x = 1, tan_y = 1;
  // The first emitter of a group of `group` consecutive ones (an area light's samples) that
  // share one SH basis per pixel, evaluated at their light-weighted mean direction with their
  // summed factor: an estimate (their total light, without its spread over the sphere) for
  // about one emitter's cost. 1: an emitter of its own. Ignored with a shadow layer, unless
  // group_keeps_shadows: then each member's shadow ray cuts its factor before the sum (a sphere
  // light, whose members' directions lie within its small angular radius: one basis per pixel
  // for a soft shadow, against one per member).
  int group = 1;
  bool group_keeps_shadows = false;
};

// The positional lights of `lights` as emitters; projector slides are loaded into `slides`
// (which must outlive the emitters). Area lights become their stratified samples; with
// `area_estimate`, each area light's samples are one group (Emitter::group).
std::vector<Emitter> make_emitters(std::span<const Light> lights, std::vector<Image>& slides,
                                   bool area_estimate = false);

// The stratified sample positions of an area light (core frame), for it and for its tests.
std::vector<Vec3> area_light_samples(const Light& light);
// A point or spot light's `samples` positions within its sphere_radius: points of the ball with
// density ∝ (r² − |x − c|²)^(−1/2), which projects along every direction onto the uniform disc of
// radius r — the disc facing each shading point that Cycles samples for a point or spot light of
// that Radius, and POV-Ray's `circular orient` area light. Stratified in radius, Halton in
// direction, fixed jitter (relights repeat); one sample is the centre.
std::vector<Vec3> sphere_light_samples(const Light& light);

// out(x, y, c) += Σ over emitters of their contribution; out must be the maps' size, RGB.
// With a mask ([y][x], the maps' size), only pixels whose mask is non-zero are relit.
// Pixels with no surface (NaN points), masked out or (spots) outside every cone cost nothing
// beyond the test: a batch with none lit is skipped before the basis and the maps.
// With a shadow layer, each traced pixel's light from each emitter is cut by its shadow ray
// through the hull (the maps then hold the unshadowed response there).
void add_emitters(const CoefficientMaps& maps, std::span<const Emitter> emitters,
                  const SurfacePoints& points, Image& out, const uint8_t* mask = nullptr,
                  const ShadowLayer* shadows = nullptr);

// Throws Error unless points and out are the maps' size (out RGB).
void check_emitter_inputs(const CoefficientMaps& maps, const SurfacePoints& points,
                          const Image& out);

}  // namespace plenillum
