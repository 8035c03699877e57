// The POV-Ray scene-language text the driver generates: the per-capture include with the camera
// vectors and the light grid's directions (computed here in C++, never re-derived in SDL), the
// include for a reference render under a list of lights, and the small wrapper scene that puts
// a geometry-only scene between them and povray_templates/plenillum.inc.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "capture/manifest.h"
#include "light/lights.h"
#include "sphere/grid.h"

namespace plenillum {

// Distance of the parallel lights' location from the origin: POV-Ray's parallel lights only
// shadow with objects between the light's location plane and the surface, so it must exceed the
// scene's extent.
constexpr double kDefaultPovrayLightDistance = 1e5;

// "<x, y, z>" with every digit a double holds.
std::string povray_vector(Vec3 v);
// A POV-Ray string literal for a path; throws Error for paths POV-Ray cannot quote (", \).
std::string povray_path_literal(const std::filesystem::path& path);

// #declare lines for the camera: PL_Camera_Type, PL_Camera_Location/Direction/Right/Up.
std::string povray_camera_declarations(const CameraModel& camera, int width, int height);

// The capture's include: camera, PL_Light_Distance, PL_Mode = "grid" and PL_Grid_Directions,
// the renderer-frame direction towards the light of every grid index (frame_number picks one).
std::string povray_grid_include(const CameraModel& camera, int width, int height,
                                const SphereGrid& grid, double light_distance);

// A reference render's include: PL_Mode = "lights" with each directional light's renderer-frame
// direction and colour × intensity in arrays, and every positional light written out as its
// POV-Ray light_source (povray_positional_light). Environment lights must have been expanded into
// directional lights first (environment_as_directional); `slides[i]` is the linear EXR copy of
// light i's slide (projectors only).
struct SlideFile {
  std::filesystem::path path;  // a linear EXR POV-Ray reads as an image_map
  double aspect = 1;           // height / width
};
std::string povray_lights_include(const CameraModel& camera, int width, int height,
                                  const std::vector<Light>& lights, double light_distance,
                                  const std::vector<SlideFile>& slides = {});

// The POV-Ray light_source matching a positional light (renderer = core coordinates):
// point: light_source, inverse_square as fade_power 2 with fade_distance 1e-3 and colour ×
//   5·10⁵ (POV-Ray's 2/(1 + (d/f)²) is then 1/(d² + 10⁻⁶)); none: no fade; povray_fade: as given.
// spot: spotlight, radius cone·(1 − blend), falloff cone, tightness.
// area: area_light over the rectangle (or a circular one over the disk), 17 × 17 lights,
//   area_illumination on (each sub-light shades, not just shadows), adaptive 4.
// projector: a point light inside a small black housing (no_image, no_reflection) whose only
//   window is the slide, a filter-1 image_map (interpolate 2): light leaves tinted by the slide.
//   (projected_through would mask but not tint.) The housing is 2 cm across: keep the projector
//   that far from other objects.
std::string povray_positional_light(const Light& light, const SlideFile& slide = {});

// A group probe's include (povray_probe.h): includes `grid_include` (the camera and every grid
// direction), then PL_Mode = "groups": frame_number g lights the scene with the unit light of
// every grid index of groups[g] at once (shadowless ones when `shadowless`).
std::string povray_groups_include(const std::filesystem::path& grid_include,
                                  const std::vector<std::vector<int>>& groups, bool shadowless);

// The depth pass's include: camera, PL_Mode = "depth" and PL_Depth_Scale (plenillum_depth.inc).
// `fog`: the fog's grey level, 1 (white) or 0 (black; the second pass of a scene that lights
// itself, see render_depth_pass).
std::string povray_depth_include(const CameraModel& camera, int width, int height,
                                 double depth_scale, double fog = 1);

// The wrapper scene: declares PLENILLUM, includes `setup_include`, plenillum_header.inc (linear
// gamma, which POV-Ray only takes the first time), the scene, then plenillum.inc (found on
// POV-Ray's library path), whose camera, light and settings come last and win.
std::string povray_wrapper_scene(const std::filesystem::path& setup_include,
                                 const std::filesystem::path& scene, const std::string& purpose);

}  // namespace plenillum
