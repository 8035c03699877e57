// Relighting under any mix of lights (see scene_relight.h).
#include "relight/scene_relight.h"

#include "capture/manifest.h"
#include "relight/environment.h"
#include "util/error.h"

namespace plenillum {

using nlohmann::json;

bool any_positional(std::span<const Light> lights) {
  for (const Light& l : lights)
    if (is_positional(l.type)) return true;
  return false;
}

CameraModel camera_from_meta(const json& meta, const std::string& source) {
  if (!meta.contains("camera") || !meta["camera"].is_object())
    throw Error(source + ": no camera in its meta (positional lights need the capture camera)");
  CameraModel camera = camera_from_json(meta["camera"], source);
  // Maps made in Python may carry no frame: their camera is POV-Ray's (the core's) way round.
  if (meta.contains("world_frame"))
    camera.right_handed = world_frame_of_meta(meta, source).right_handed;
  return camera;
}

WorldFrame world_frame_of_meta(const nlohmann::json& meta, const std::string& source) {
  const std::string field = source + ": world_frame";
  if (!meta.is_object() || !meta.contains("world_frame"))
    throw Error(field + " is missing: say which renderer's coordinates the lights use");
  const auto& f = meta["world_frame"];
  if (f.is_string()) return world_frame_by_name(f.get<std::string>(), field);
  if (f.is_object() && f.contains("name") && f["name"].is_string())
    return world_frame_by_name(f["name"].get<std::string>(), field + ".name");
  throw Error(field + " must be a frame name or an object with a name");
}

SurfacePoints surface_points_from_meta(const json& meta, int width, int height,
                                       std::span<const float> depth, const std::string& source) {
  if (depth.empty())
    throw Error(source + " has no depth: a point, spot, projector or area light lights each "
                "pixel from its surface point (eye + ray direction × depth, the seed's eq. 6), so "
                "it needs the distance along each pixel's ray. Capture with `plenillum capture "
                "povray --depth` (or bake with depth in Blender) and encode again; directional "
                "and environment lights need no depth.");
  if (depth.size() != size_t(width) * height)
    throw Error(source + ": its depth has " + std::to_string(depth.size()) + " values for " +
                std::to_string(width) + "x" + std::to_string(height) + " pixels");
  // Maps made in Python may carry no frame: their points are in POV-Ray's (the core's) frame.
  const WorldFrame frame =
      meta.contains("world_frame") ? world_frame_of_meta(meta, source) : povray_frame();
  return surface_points(camera_from_meta(meta, source), frame, width, height, depth);
}

Image relight_scene(const CoefficientMaps& maps, std::span<const Light> lights,
                    const SurfacePoints* points, const std::string& source) {
  Image out(maps.width, maps.height, 3);
  apply_weights(maps, fold_distant_lights(lights, maps.lmax), out);
  if (!any_positional(lights)) return out;
  if (!points || points->empty()) {
    for (size_t i = 0; i < lights.size(); ++i)
      if (is_positional(lights[i].type))
        throw Error(source + ": light " + std::to_string(i) + " is a " +
                    to_string(lights[i].type) +
                    " light, which needs depth: it lights each pixel from its surface point "
                    "(eye + ray direction × depth, the seed's eq. 6), and " + source +
                    " has none. Capture with `plenillum capture povray --depth` and encode "
                    "again; directional and environment lights need no depth.");
  }
  std::vector<Image> slides;
  std::vector<Emitter> emitters = make_emitters(lights, slides);
  add_emitters(maps, emitters, *points, out);
  return out;
}

}  // namespace plenillum
