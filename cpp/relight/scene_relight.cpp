// Relighting under any mix of lights (see scene_relight.h).
#include "relight/scene_relight.h"

#include "relight/environment.h"
#include "util/error.h"

namespace plenillum {

using nlohmann::json;

namespace {

Vec3 vec3_of(const json& j, const char* key, Vec3 fallback, const std::string& where) {
  if (!j.contains(key)) return fallback;
  const json& v = j[key];
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() ||
      !v[2].is_number())
    throw Error(where + ": field \"camera." + key + "\" must be a list of 3 numbers");
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

}  // namespace

bool any_positional(std::span<const Light> lights) {
  for (const Light& l : lights)
    if (is_positional(l.type)) return true;
  return false;
}

CameraModel camera_from_meta(const json& meta, const std::string& source) {
  if (!meta.contains("camera") || !meta["camera"].is_object())
    throw Error(source + ": no camera in its meta (positional lights need the capture camera)");
  const json& c = meta["camera"];
  CameraModel cam;
  cam.model = c.value("model", cam.model);
  cam.eye = vec3_of(c, "eye", cam.eye, source);
  cam.look_at = vec3_of(c, "look_at", cam.look_at, source);
  cam.up = vec3_of(c, "up", cam.up, source);
  cam.fov_deg = c.value("fov_deg", cam.fov_deg);
  cam.vertical_fov_deg = c.value("vertical_fov_deg", cam.vertical_fov_deg);
  return cam;
}

WorldFrame world_frame_from_meta(const json& meta, const std::string& source) {
  if (!meta.contains("world_frame")) return povray_frame();
  const auto& f = meta["world_frame"];
  std::string name = f.is_string() ? f.get<std::string>() : f.value("name", "");
  return world_frame_by_name(name, source + ": field \"world_frame\"");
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
  return surface_points(camera_from_meta(meta, source), world_frame_from_meta(meta, source),
                        width, height, depth);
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
