// Relighting under any mix of lights (see scene_relight.h).
#include "relight/scene_relight.h"

#include "capture/manifest.h"
#include "relight/environment.h"
#include "shadow/shadow_layer.h"
#include "sh/basis.h"
#include "sphere/grid.h"
#include "util/error.h"

#include <algorithm>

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

// Each directional light as it is; each environment split (split_environment) into its sun,
// directional lights at their own directions, and its sky: the sky's bands up to kSkyShadowBand
// as its SH radiance at the nodes of a Gauss–Legendre grid times their weights (the grid
// integrates the product with the maps' band l_max exactly, so where visibility is 1 the nodes
// sum to the folded sky), and its higher bands, unshadowed, into `unshadowed`. A smooth sky's
// light is nearly all in its low bands; fewer nodes make fewer shadow maps. On the demo's sky,
// band 4 (66 nodes at l_max 6) measured the same as band 6 (98 nodes): 32.98 dB; band 2 32.0.
constexpr int kSkyShadowBand = 4;

std::vector<DistantSample> distant_samples(std::span<const Light> lights, int lmax,
                                           ChannelWeights& unshadowed) {
  std::vector<DistantSample> out;
  const int sky_band = std::min(lmax, kSkyShadowBand);
  const int n_theta = (lmax + sky_band + 2) / 2, n_phi = lmax + sky_band + 1;
  const SphereGrid grid(GridSpec{n_theta, n_phi, GridLayout::gauss_legendre});
  ShBasis basis(lmax);
  std::vector<double> y(basis.count());
  unshadowed.lmax = lmax;
  for (auto& w : unshadowed.w) w.assign(size_t(basis.count()), 0.f);
  const int sky_count = (sky_band + 1) * (sky_band + 1);
  for (const Light& l : lights) {
    if (l.type == LightType::directional) {
      auto rad = l.radiance();
      out.push_back({normalize(l.direction), {rad[0], rad[1], rad[2]}});
    }
    if (l.type != LightType::environment) continue;
    const EnvironmentSplit env = split_environment(l, lmax);
    for (const Light& sun : env.suns)
      out.push_back({sun.direction, {sun.color[0], sun.color[1], sun.color[2]}});
    for (int c = 0; c < 3; ++c)
      for (int k = sky_count; k < basis.count(); ++k) unshadowed.w[c][k] += env.sky.w[c][k];
    for (int i = 0; i < grid.size(); ++i) {
      const Vec3 d = grid.direction(i);
      basis.eval(d, y.data());
      DistantSample s{d, {0, 0, 0}};
      for (int c = 0; c < 3; ++c) {
        for (int k = 0; k < sky_count; ++k) s.rgb[c] += env.sky.w[c][k] * y[k];
        s.rgb[c] *= grid.weight(i);
      }
      out.push_back(s);
    }
  }
  return out;
}

// Sample s's SH weights per channel: its radiance times the basis at its direction.
ChannelWeights sample_weights(const DistantSample& s, const ShBasis& basis) {
  std::vector<double> y(basis.count());
  basis.eval(s.dir, y.data());
  ChannelWeights w;
  w.lmax = basis.lmax();
  for (int c = 0; c < 3; ++c) {
    w.w[c].resize(basis.count());
    for (int k = 0; k < basis.count(); ++k) w.w[c][k] = float(s.rgb[c] * y[k]);
  }
  return w;
}

// out += Σ_samples V_s ⊙ (the maps relit by sample s alone): one weighted sum of the maps and
// one visibility image per sample.
void add_each_shadowed(const CoefficientMaps& maps, std::span<const DistantSample> samples,
                       const SurfacePoints& points, const ShadowLayer& layer, Image& out) {
  ShBasis basis(maps.lmax);
  // Kept between relights on this thread: fresh megabyte buffers each time cost page faults
  // comparable to the relight itself.
  // (References: inside the parallel loops a thread_local name would be each worker's own.)
  static thread_local Image kept_relit;
  static thread_local std::vector<float> kept_visibility;
  Image& relit = kept_relit;
  std::vector<float>& visibility = kept_visibility;
  const long n = long(maps.pixels());
  for (const DistantSample& s : samples) {
    apply_weights(maps, sample_weights(s, basis), relit);
    directional_visibility(layer, points.xyz, s.dir, visibility);
#pragma omp parallel for schedule(static)
    for (long p = 0; p < n; ++p)
      for (int c = 0; c < 3; ++c) out.pixels[size_t(p) * 3 + c] += visibility[p] * relit.pixels[size_t(p) * 3 + c];
  }
}

// The same sum for directional lights, which mostly agree: a pixel that every sample reaches
// gets the maps relit by all of them folded into one weight vector (one weighted sum for the
// whole image instead of one per sample), one that none reaches nothing, and only the pixels
// in between (penumbrae) sum per sample, in a second pass that repeats the visibility look-ups
// rather than keeping every sample's visibility image. Where the samples disagree over much of
// the image (lights from far-apart directions), the per-pixel sums would cost more than
// add_each_shadowed's streamed ones, so that does the work.
void add_directional_shadowed(const CoefficientMaps& maps, std::span<const DistantSample> samples,
                              const SurfacePoints& points, const ShadowLayer& layer, Image& out) {
  ShBasis basis(maps.lmax);
  std::vector<ChannelWeights> weights;
  ChannelWeights folded;
  folded.lmax = maps.lmax;
  for (int c = 0; c < 3; ++c) folded.w[c].assign(basis.count(), 0.f);
  for (const DistantSample& s : samples) {
    weights.push_back(sample_weights(s, basis));
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < basis.count(); ++k) folded.w[c][k] += weights.back().w[c][k];
  }
  const long n = long(maps.pixels());
  const int total = int(samples.size());
  std::vector<int> seen(size_t(n), 0);  // how many samples reach each pixel
  std::vector<float> visibility;
  for (const DistantSample& s : samples) {
    directional_visibility(layer, points.xyz, s.dir, visibility);
#pragma omp parallel for schedule(static)
    for (long p = 0; p < n; ++p) seen[size_t(p)] += visibility[size_t(p)] > 0.5f;
  }
  long between = 0;
#pragma omp parallel for schedule(static) reduction(+ : between)
  for (long p = 0; p < n; ++p) between += seen[size_t(p)] > 0 && seen[size_t(p)] < total;
  if (4 * between > n) return add_each_shadowed(maps, samples, points, layer, out);

  Image all(maps.width, maps.height, 3);
  apply_weights(maps, folded, all);
#pragma omp parallel for schedule(static)
  for (long p = 0; p < n; ++p)
    if (seen[size_t(p)] == total)
      for (int c = 0; c < 3; ++c) out.pixels[size_t(p) * 3 + c] += all.pixels[size_t(p) * 3 + c];
  if (between == 0) return;
  const int channels = std::min(maps.channels, 3), count = std::min(basis.count(), maps.count());
  for (size_t s = 0; s < samples.size(); ++s) {
    directional_visibility(layer, points.xyz, samples[s].dir, visibility);
    const ChannelWeights& w = weights[s];
#pragma omp parallel for schedule(static)
    for (long p = 0; p < n; ++p) {
      const int reached = seen[size_t(p)];
      if (reached == 0 || reached == total || visibility[size_t(p)] <= 0.5f) continue;
      for (int c = 0; c < channels; ++c) {
        float sum = 0;
        for (int k = 0; k < count; ++k) sum += w.w[c][k] * maps.map(c, k)[p];
        out.pixels[size_t(p) * 3 + c] += sum;
      }
    }
  }
}


// out += Σ_samples V_s ⊙ (the maps relit by sample s alone), V_s its visibility per pixel, plus
// the maps relit by an environment's unshadowed remainder (its bands above the sky's). An
// environment's nodes span the sphere, so every pixel sees some and not others: they are summed
// one by one; directional lights go the folded way.
void add_shadowed_distant(const CoefficientMaps& maps, std::span<const Light> lights,
                          const SurfacePoints& points, const ShadowLayer& layer, Image& out) {
  std::vector<Light> directional, environments;
  for (const Light& l : lights) {
    if (l.type == LightType::directional) directional.push_back(l);
    if (l.type == LightType::environment) environments.push_back(l);
  }
  ChannelWeights unshadowed;
  const std::vector<DistantSample> sun = distant_samples(directional, maps.lmax, unshadowed);
  if (!sun.empty()) add_directional_shadowed(maps, sun, points, layer, out);
  if (environments.empty()) return;
  const std::vector<DistantSample> env = distant_samples(environments, maps.lmax, unshadowed);
  bool any_unshadowed = false;
  for (const auto& w : unshadowed.w)
    for (float v : w) any_unshadowed = any_unshadowed || v != 0;
  if (any_unshadowed) {
    Image relit(maps.width, maps.height, 3);
    apply_weights(maps, unshadowed, relit);
    const long n = long(maps.pixels());
#pragma omp parallel for schedule(static)
    for (long p = 0; p < n * 3; ++p) out.pixels[size_t(p)] += relit.pixels[size_t(p)];
  }
  add_each_shadowed(maps, env, points, layer, out);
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
