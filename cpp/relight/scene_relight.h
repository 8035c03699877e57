// Relighting under any mix of lights: distant lights (directional, environment) fold into one
// weight vector per channel; positional lights (point, spot, projector, area) are evaluated per
// pixel at the surface points the capture's depth gives. Without a positional light the depth
// path is skipped entirely (no surface points are needed or computed).
#pragma once

#include <nlohmann/json.hpp>
#include <functional>
#include <span>
#include <string>

#include "relight/compressed_relightable.h"
#include "relight/positional.h"

namespace plenillum {

bool any_positional(std::span<const Light> lights);

// The capture camera a .pif's meta (or a manifest's JSON) records, checked as a manifest's is.
CameraModel camera_from_meta(const nlohmann::json& meta, const std::string& source);
// The renderer frame recorded in a .pif's meta ("world_frame": name or {"name": ...}); throws
// Error naming `source` when it is missing or unknown.
WorldFrame world_frame_of_meta(const nlohmann::json& meta, const std::string& source);

// Surface points from a .pif's meta and depth; throws Error naming `source` when the depth is
// missing (a positional light needs it) or of the wrong size. `only` as for surface_points.
SurfacePoints surface_points_from_meta(const nlohmann::json& meta, int width, int height,
                                       std::span<const float> depth, const std::string& source,
                                       const uint8_t* only = nullptr);

// Throws the Error relight_scene gives when a light is positional and there are no points.
void require_points(std::span<const Light> lights, const SurfacePoints* points,
                    const std::string& source);

// `points` may be null when no light is positional; otherwise a positional light throws an Error
// saying why depth is needed and how to get it. `source` names the input in messages.
// With a shadow layer (shadow/shadow_layer.h; it needs the points), every light's visibility at
// the traced pixels is its shadow ray through the hull: directional lights one at a time,
// environments as the grid of directions their SH radiance is sampled at.
Image relight_scene(const CoefficientMaps& maps, std::span<const Light> lights,
                    const SurfacePoints* points, const std::string& source,
                    const ShadowLayer* shadows = nullptr);
// The same into `out`, resized to the maps' size when it differs: a relight per frame (a
// preview, the bench) keeps its image rather than page in a fresh one each time (at 1024×256,
// 3 MB of page faults cost about as much as a shadow map). area_estimate: each area light's
// samples share one SH basis per pixel (make_emitters), a live preview's quick first image.
void relight_scene(const CoefficientMaps& maps, std::span<const Light> lights,
                   const SurfacePoints* points, const std::string& source,
                   const ShadowLayer* shadows, Image& out, bool area_estimate = false);

// The distant lights of `lights` (positional ones are left out) straight from a .pif's compressed
// tiles, at the pixels where needed[y·width + x] is 1 (null: all), into `out` (the image's size;
// other pixels unspecified). With a shadow layer (non-empty; `points` then needed) as
// relight_scene draws it; `source` names the input in messages.
// `decoded()` gives the maps with every tile holding a needed pixel decoded (the caller keeps
// them between relights): an environment's many samples are relit from those in one pass.
void relight_distant_pixels(CompressedRelightable& pif, std::span<const Light> lights,
                            const SurfacePoints* points, const ShadowLayer* shadows,
                            const uint8_t* needed, const std::string& source, Image& out,
                            const std::function<const CoefficientMaps&()>& decoded);

}  // namespace plenillum
