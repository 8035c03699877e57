// Relighting under any mix of lights (see scene_relight.h).
#include "relight/scene_relight.h"

#include "capture/manifest.h"
#include "relight/environment.h"
#include "shadow/shadow_layer.h"
#include "sh/basis.h"
#include "sphere/grid.h"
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

namespace {

// A distant light of radiance rgb from direction dir (core frame, unit).
struct DistantSample {
  Vec3 dir;
  double rgb[3];
};

// Each directional light as it is; each environment as its SH radiance (the bands the maps
// hold) at the nodes of a Gauss–Legendre grid times their weights: with visibility 1 the sum
// over the nodes equals the folded environment exactly, since the grid integrates products of
// two functions of band l_max exactly.
std::vector<DistantSample> distant_samples(std::span<const Light> lights, int lmax) {
  std::vector<DistantSample> out;
  const SphereGrid grid(GridSpec{lmax + 1, 2 * lmax + 2, GridLayout::gauss_legendre});
  ShBasis basis(lmax);
  std::vector<double> y(basis.count());
  for (const Light& l : lights) {
    if (l.type == LightType::directional) {
      auto rad = l.radiance();
      out.push_back({normalize(l.direction), {rad[0], rad[1], rad[2]}});
    }
    if (l.type != LightType::environment) continue;
    ChannelWeights env = fold_distant_lights(std::span<const Light>(&l, 1), lmax);
    for (int i = 0; i < grid.size(); ++i) {
      const Vec3 d = grid.direction(i);
      basis.eval(d, y.data());
      DistantSample s{d, {0, 0, 0}};
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < basis.count(); ++k) s.rgb[c] += env.w[c][k] * y[k];
        s.rgb[c] *= grid.weight(i);
      }
      out.push_back(s);
    }
  }
  return out;
}

// out += Σ_samples V_s ⊙ (the maps relit by sample s alone), V_s its visibility per pixel.
void add_shadowed_distant(const CoefficientMaps& maps, std::span<const Light> lights,
                          const SurfacePoints& points, const ShadowLayer& layer, Image& out) {
  ShBasis basis(maps.lmax);
  std::vector<double> y(basis.count());
  Image relit(maps.width, maps.height, 3);
  std::vector<float> visibility;
  for (const DistantSample& s : distant_samples(lights, maps.lmax)) {
    ChannelWeights w;
    w.lmax = maps.lmax;
    basis.eval(s.dir, y.data());
    for (int c = 0; c < 3; ++c) {
      w.w[c].resize(basis.count());
      for (int k = 0; k < basis.count(); ++k) w.w[c][k] = float(s.rgb[c] * y[k]);
    }
    apply_weights(maps, w, relit);
    directional_visibility(layer, points.xyz, s.dir, visibility);
    const long n = long(maps.pixels());
#pragma omp parallel for schedule(static)
    for (long p = 0; p < n; ++p)
      for (int c = 0; c < 3; ++c) out.pixels[size_t(p) * 3 + c] += visibility[p] * relit.pixels[size_t(p) * 3 + c];
  }
}

}  // namespace

Image relight_scene(const CoefficientMaps& maps, std::span<const Light> lights,
                    const SurfacePoints* points, const std::string& source,
                    const ShadowLayer* shadows) {
  Image out(maps.width, maps.height, 3);
  const bool shadowed = shadows && !shadows->empty();
  if (shadowed && (!points || points->empty()))
    throw Error(source + ": its shadow layer traces from each pixel's surface point, and it has "
                "no depth");
  if (shadowed)
    add_shadowed_distant(maps, lights, *points, *shadows, out);
  else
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
  add_emitters(maps, emitters, *points, out, nullptr, shadowed ? shadows : nullptr);
  return out;
}

}  // namespace plenillum
