// Lights: what a user relights with, as given in a lights JSON file or from Python, converted to
// the core frame on the way in. Colour is linear RGB; intensity scales it (the seed's
// Property 1). A "unit" light is the capture's own (manifest unit_light). docs/lights.md is the
// user's guide to every field.
//
// Distant lights (directional, environment) fold into per-channel SH weights; positional lights
// (point, spot, projector, area) are evaluated per pixel from the surface point the capture's
// depth gives (relight/positional.h).
#pragma once

#include <array>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sphere/mat3.h"
#include "sphere/world_frame.h"

namespace plenillum {

enum class LightType { directional, point, spot, projector, area, environment };

std::string to_string(LightType type);

// How a positional light dims with the distance d from it: inverse_square (default) 1/d², so a
// light of intensity 1 at distance 1 lights like a unit directional light; none: not at all
// (POV-Ray's plain light_source); povray_fade: POV-Ray's 2 / (1 + (d / fade_distance)^fade_power).
enum class Falloff { inverse_square, none, povray_fade };
enum class AreaShape { rectangle, disk, ellipse };

struct Light {
  LightType type = LightType::directional;
  Vec3 direction{0, 1, 0};  // core frame, unit, from the scene towards the light (directional)
  Vec3 position{0, 0, 0};   // core frame (positional lights; the centre of an area light)
  std::array<float, 3> color{1, 1, 1};
  double intensity = 1;
  // false: the light casts no shadows where a .pif's shadow layer traces them (Cycles' Cast
  // Shadow off); elsewhere the capture's own shadows stay, which no SH relight can take out.
  bool cast_shadows = true;

  // point, spot, projector, area
  Falloff falloff = Falloff::inverse_square;
  double fade_distance = 1, fade_power = 2;  // povray_fade
  // spot, projector, area: the way the light faces, core frame, unit, from the light into the
  // scene (spot and projector: their axis; area: the normal of its side that lights).
  Vec3 axis{0, -1, 0};
  // spot: full intensity within cone_angle·(1 − blend) of the axis, none beyond cone_angle,
  // POV-Ray's cubic in cos between (its radius and falloff); tightness: POV-Ray's cos^tightness.
  double cone_angle_deg = 30, blend = 0.15, tightness = 0;
  // projector: the slide (read through OpenImageIO, linear), horizontal field of view, and up.
  // environment: the equirect image. Paths are absolute or relative to the lights file.
  std::string image;
  double fov_deg = 40;
  Vec3 up{0, 1, 0};  // core frame (projector: the slide's up, made orthogonal to the axis)
  // projector: the handedness of the lights' renderer (WorldFrame::right_handed), which decides
  // which side of the beam the slide's right edge falls on, as in that renderer's own images.
  bool right_handed = false;
  // area: a rectangle spanned by edge vectors u and v (full lengths, core frame), the ellipse
  // inscribed in it, or a disk of `radius` facing `axis`; `samples` stratified point lights share the intensity.
  AreaShape shape = AreaShape::rectangle;
  Vec3 edge_u{1, 0, 0}, edge_v{0, 0, 1};
  double radius = 0.5;
  int samples = 16;  // area; and point, spot with a sphere_radius
  // point, spot: the radius of a sphere the light shines from (soft shadows: Cycles' point and
  // spot Radius, POV-Ray's circular, orient area_light); 0, a point. `samples` point lights
  // share the intensity (sphere_light_samples, relight/positional.h).
  double sphere_radius = 0;
  // area: false, each sample lights all round like POV-Ray's area lights; true, it emits only
  // from the side `axis` faces, with intensity ∝ cos of the angle to `axis` (a Lambertian
  // emitter, as Cycles' area lights are).
  bool one_sided = false;
  // environment: rotation applied to the image's directions (renderer frame, POV-Ray's
  // rotate <x, y, z> convention: about x, then y, then z, degrees), kept as a core-frame matrix.
  Mat3 rotation;

  std::array<float, 3> radiance() const {  // colour × intensity, per channel
    return {float(color[0] * intensity), float(color[1] * intensity), float(color[2] * intensity)};
  }
};

bool is_positional(LightType type);  // point, spot, projector, area: they need depth

// Parses a JSON list of lights given in `frame`'s coordinates. Errors name `source`, the light's
// index and the field. Relative image paths are taken relative to `base_dir`.
std::vector<Light> parse_lights(const nlohmann::json& j, const WorldFrame& frame,
                                const std::string& source,
                                const std::filesystem::path& base_dir = {});
std::vector<Light> read_lights_file(const std::filesystem::path& path, const WorldFrame& frame);

// A directional light towards `dir_renderer` (renderer coordinates) of the given colour.
Light directional_light(const WorldFrame& frame, Vec3 dir_renderer, std::array<float, 3> color,
                        double intensity = 1);

}  // namespace plenillum
