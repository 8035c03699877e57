// Relighting under any mix of lights (see scene_relight.h).
#include "relight/scene_relight.h"

#include <algorithm>

#include <omp.h>

#include "capture/manifest.h"
#include "relight/environment.h"
#include "relight/relight.h"
#include "relight/relight_kernel.h"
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
                                       std::span<const float> depth, const std::string& source,
                                       const uint8_t* only) {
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
  return surface_points(camera_from_meta(meta, source), frame, width, height, depth, only);
}

void require_points(std::span<const Light> lights, const SurfacePoints* points,
                    const std::string& source) {
  if (points && !points->empty()) return;
  for (size_t i = 0; i < lights.size(); ++i)
    if (is_positional(lights[i].type))
      throw Error(source + ": light " + std::to_string(i) + " is a " + to_string(lights[i].type) +
                  " light, which needs depth: it lights each pixel from its surface point "
                  "(eye + ray direction × depth, the seed's eq. 6), and " + source +
                  " has none. Capture with `plenillum capture povray --depth` and encode "
                  "again; directional and environment lights need no depth.");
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
// With `ambient` (a layer with ambient visibility), the sky's band 0 is not in the nodes but
// added to ambient[c], for each pixel's ambient visibility to weigh (ShadowLayer::ambient).
// A light that casts no shadows (Light::cast_shadows) goes into `unshadowed` whole.
constexpr int kSkyShadowBand = 4;

// The lights' SH weights and sky nodes being gathered by distant_samples.
class DistantGather {
 public:
  DistantGather(int lmax, ChannelWeights& unshadowed, float* ambient)
      : sky_band_(std::min(lmax, kSkyShadowBand)),
        sky_count_((sky_band_ + 1) * (sky_band_ + 1)),
        grid_(GridSpec{(lmax + sky_band_ + 2) / 2, lmax + sky_band_ + 1,
                       GridLayout::gauss_legendre}),
        basis_(lmax),
        y_(size_t(basis_.count())),
        unshadowed_(unshadowed),
        ambient_(ambient) {
    unshadowed_.lmax = lmax;
    for (auto& w : unshadowed_.w) w.assign(size_t(basis_.count()), 0.f);
  }

  // A light from `dir` of radiance rgb: a sample of its own, or unshadowed.
  void add_direction(Vec3 dir, const float* rgb, bool shadowed) {
    if (shadowed) {
      out.push_back({normalize(dir), {rgb[0], rgb[1], rgb[2]}});
      return;
    }
    basis_.eval(normalize(dir), y_.data());
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < basis_.count(); ++k) unshadowed_.w[c][k] += float(rgb[c] * y_[k]);
  }

  void add_environment(const Light& l, int lmax) {
    const EnvironmentSplit env = split_environment(l, lmax);
    for (const Light& sun : env.suns) add_direction(sun.direction, sun.color.data(), l.cast_shadows);
    // The sky's bands [traced_begin, traced_end) are traced at the nodes, from traced_end on it
    // is unshadowed, and band 0 goes to the ambient visibility when there is one. A sky that
    // casts no shadows is unshadowed from band 0.
    const bool to_ambient = ambient_ && l.cast_shadows;
    const int traced_end = l.cast_shadows ? sky_count_ : 0, traced_begin = to_ambient ? 1 : 0;
    for (int c = 0; c < 3; ++c) {
      for (int k = traced_end; k < basis_.count(); ++k) unshadowed_.w[c][k] += env.sky.w[c][k];
      if (to_ambient) ambient_[c] += env.sky.w[c][0];
    }
    if (traced_begin < traced_end) add_sky_nodes(env.sky, traced_begin, traced_end);
  }

  std::vector<DistantSample> out;

 private:
  // The sky's bands [first, last) as its SH radiance at the grid's nodes times their weights.
  void add_sky_nodes(const ChannelWeights& sky, int first, int last) {
    for (int i = 0; i < grid_.size(); ++i) {
      const Vec3 d = grid_.direction(i);
      basis_.eval(d, y_.data());
      DistantSample s{d, {0, 0, 0}};
      for (int c = 0; c < 3; ++c) {
        for (int k = first; k < last; ++k) s.rgb[c] += sky.w[c][k] * y_[k];
        s.rgb[c] *= grid_.weight(i);
      }
      out.push_back(s);
    }
  }

  const int sky_band_, sky_count_;
  const SphereGrid grid_;
  ShBasis basis_;
  std::vector<double> y_;
  ChannelWeights& unshadowed_;
  float* ambient_;
};

std::vector<DistantSample> distant_samples(std::span<const Light> lights, int lmax,
                                           ChannelWeights& unshadowed, float* ambient = nullptr) {
  DistantGather gather(lmax, unshadowed, ambient);
  for (const Light& l : lights) {
    if (l.type == LightType::directional) {
      const auto rad = l.radiance();
      gather.add_direction(l.direction, rad.data(), l.cast_shadows);
    }
    if (l.type == LightType::environment) gather.add_environment(l, lmax);
  }
  return std::move(gather.out);
}

bool has_weight(const ChannelWeights& w) {
  for (const auto& channel : w.w)
    for (float v : channel)
      if (v != 0) return true;
  return false;
}

// One distant sample's SH weights per channel: its colour times its direction's basis (y is
// scratch of the basis's size).
ChannelWeights sample_channel_weights(const DistantSample& s, const ShBasis& basis,
                                      std::vector<double>& y) {
  ChannelWeights w;
  w.lmax = basis.lmax();
  basis.eval(s.dir, y.data());
  for (int c = 0; c < 3; ++c) {
    w.w[c].resize(size_t(basis.count()));
    for (int k = 0; k < basis.count(); ++k) w.w[c][size_t(k)] = float(s.rgb[c] * y[size_t(k)]);
  }
  return w;
}

// Where visibility is traced: the layer's traced pixels that `only` wants (null: all of them);
// 1 elsewhere. The buffer is the calling thread's, valid until its next call.
const uint8_t* traced_and_wanted(const ShadowLayer& layer, const uint8_t* only) {
  if (!only) return layer.traced.data();
  static thread_local std::vector<uint8_t> kept;
  kept.resize(layer.traced.size());
  for (size_t p = 0; p < kept.size(); ++p) kept[p] = layer.traced[p] & only[p];
  return kept.data();
}

// out = Σ_samples V_s ⊙ (relit by sample s alone), V_s its visibility per pixel, plus the relight
// by an environment's unshadowed remainder (its bands above the sky's, split_environment), at
// the pixels `only` marks (null: all). `relight(w, image)` relights those pixels by one weight
// vector: from whole maps, or from a .pif's compressed tiles.
template <class Relight>
void shadowed_distant(Relight relight, int lmax, std::span<const Light> lights,
                      const SurfacePoints& points, const ShadowLayer& layer, const uint8_t* only,
                      Image& out) {
  ShBasis basis(lmax);
  std::vector<double> y(basis.count());
  const long n = long(points.width) * points.height;
  if (out.width != points.width || out.height != points.height || out.channels != 3)
    out = Image(points.width, points.height, 3);
  // Kept between relights on this thread: fresh megabyte buffers each time cost page faults
  // comparable to the relight itself.
  // (References: inside the parallel loops a thread_local name would be each worker's own.)
  static thread_local Image kept_relit;
  static thread_local std::vector<float> kept_visibility;
  Image& relit = kept_relit;
  std::vector<float>& visibility = kept_visibility;
  const uint8_t* traced = traced_and_wanted(layer, only);
  if (relit.width != points.width || relit.height != points.height || relit.channels != 3)
    relit = Image(points.width, points.height, 3);
  ChannelWeights unshadowed;
  const std::vector<DistantSample> samples = distant_samples(lights, lmax, unshadowed);
  const bool any_unshadowed = has_weight(unshadowed);
  // Every pixel wanted and nothing unshadowed: the first sample is relit straight into `out` and
  // shadowed there, which saves two passes over the image (a lone light's relight is ~10 ms).
  const bool first_in_place = !only && !any_unshadowed && !samples.empty();
  if (!first_in_place) std::fill(out.pixels.begin(), out.pixels.end(), 0.f);
  if (any_unshadowed) {
    relight(unshadowed, relit);
#pragma omp parallel for schedule(static)
    for (long p = 0; p < n; ++p) {
      if (only && !only[p]) continue;
      for (int c = 0; c < 3; ++c) out.pixels[size_t(p) * 3 + c] += relit.pixels[size_t(p) * 3 + c];
    }
  }
  for (const DistantSample& s : samples) {
    const ChannelWeights w = sample_channel_weights(s, basis, y);
    const bool in_place = first_in_place && &s == &samples.front();
    relight(w, in_place ? out : relit);
    hull_visibility(layer.hull, points.xyz, s.dir, traced, visibility);
    if (in_place) {
#pragma omp parallel for schedule(static)
      for (long p = 0; p < n; ++p)
        if (visibility[size_t(p)] == 0.f)
          for (int c = 0; c < 3; ++c) out.pixels[size_t(p) * 3 + c] = 0.f;
      continue;
    }
#pragma omp parallel for schedule(static)
    for (long p = 0; p < n; ++p) {
      if (only && !only[p]) continue;
      for (int c = 0; c < 3; ++c)
        out.pixels[size_t(p) * 3 + c] += visibility[p] * relit.pixels[size_t(p) * 3 + c];
    }
  }
}

// The same sum from whole maps, with one pass over them: per pixel,
//   Σ_s V_s(p)·(w_s · m(p)) = (W − Σ_{s: V_s(p) = 0} w_s) · m(p),   W = Σ_s w_s + unshadowed,
// so each block of pixels starts from W and subtracts the weights of the samples occluded there:
// once for the block where a sample is occluded at all its pixels, per pixel only where its
// shadow's edge crosses the block. Then one dot product per pixel, instead of one weighted sum of
// the maps and one pass over the image per sample (an environment has ~70 samples).
constexpr int kBlockPixels = 64;

// How many distant samples the lights make, at least (an environment: many).
size_t distant_sample_count(std::span<const Light> lights) {
  size_t n = 0;
  for (const Light& l : lights)
    n += l.type == LightType::directional ? 1 : l.type == LightType::environment ? 64 : 0;
  return n;
}

struct SampleWeights {
  int channels = 0, count = 0, samples = 0;
  std::vector<float> all;  // [c][k]: every sample's and the unshadowed remainder's
  std::vector<float> per;  // [s][c][k]
  float ambient[3] = {0, 0, 0};  // [c]: the skies' band 0 that ambient visibility weighs
};

SampleWeights sample_weights(std::span<const DistantSample> samples, const ChannelWeights& unshadowed,
                             int lmax, int channels) {
  SampleWeights w;
  ShBasis basis(lmax);
  w.channels = channels, w.count = basis.count(), w.samples = int(samples.size());
  const size_t ck = size_t(channels) * w.count;
  w.all.assign(ck, 0.f);
  w.per.assign(ck * samples.size(), 0.f);
  std::vector<double> y(basis.count());
  for (size_t s = 0; s < samples.size(); ++s) {
    const ChannelWeights one = sample_channel_weights(samples[s], basis, y);
    float* ws = w.per.data() + s * ck;
    for (int c = 0; c < channels; ++c)
      for (int k = 0; k < w.count; ++k) {
        ws[c * w.count + k] = one.w[c][size_t(k)];
        w.all[c * w.count + k] += ws[c * w.count + k];
      }
  }
  for (int c = 0; c < channels; ++c)
    for (int k = 0; k < w.count; ++k) w.all[c * w.count + k] += unshadowed.w[c][k];
  return w;
}

// out's pixels p0 … p0+n−1 (n ≤ kBlockPixels); lit is [sample][pixel], 1 where visible;
// ambient ([pixel], null without) weighs w.ambient.
void relight_visible_block(const CoefficientMaps& maps, const SampleWeights& w,
                           const std::vector<uint8_t>& lit, const uint8_t* ambient, long p0,
                           int n, float* out) {
  const int K = w.count, C = w.channels;
  const size_t ck = size_t(C) * K, pixels = maps.pixels();
  // The block's weights [c][k] and per-pixel corrections [c][k][i], on the stack up to l_max 6.
  constexpr size_t kStackTerms = 3 * 49;
  float stack_block[kStackTerms];
  alignas(32) float stack_fix[kStackTerms * kBlockPixels];
  std::vector<float> heap;
  float *block = stack_block, *fix = stack_fix;
  if (ck > kStackTerms) {
    heap.resize(ck * (kBlockPixels + 1));
    block = heap.data(), fix = heap.data() + ck;
  }
  std::copy(w.all.begin(), w.all.end(), block);
  bool any_fix = false;
  float occluded[kBlockPixels];
  for (int s = 0; s < w.samples; ++s) {
    const uint8_t* v = lit.data() + size_t(s) * pixels + p0;
    int visible = 0;
    for (int i = 0; i < n; ++i) visible += v[i];
    if (visible == n) continue;
    const float* ws = w.per.data() + size_t(s) * ck;
    if (visible == 0) {
      for (size_t j = 0; j < ck; ++j) block[j] -= ws[j];
      continue;
    }
    if (!any_fix) std::fill_n(fix, ck * kBlockPixels, 0.f), any_fix = true;
    for (int i = 0; i < n; ++i) occluded[i] = float(1 - v[i]);
    for (size_t j = 0; j < ck; ++j) {
      float* f = fix + j * kBlockPixels;
      const float wj = ws[j];
      for (int i = 0; i < kBlockPixels; ++i) f[i] -= occluded[i] * wj;
    }
  }
  for (int c = 0; c < 3; ++c) {
    float acc[kBlockPixels] = {};
    for (int k = 0; c < C && k < K; ++k) {
      const float* m = maps.map(c, k) + p0;
      const float b = block[size_t(c) * K + k];
      if (any_fix) {
        const float* f = fix + (size_t(c) * K + k) * kBlockPixels;
        for (int i = 0; i < n; ++i) acc[i] += (b + f[i]) * m[i];
      } else {
        for (int i = 0; i < n; ++i) acc[i] += b * m[i];
      }
    }
    if (ambient && c < C) {
      const float* m = maps.map(c, 0) + p0;
      const float a = w.ambient[c] / float(kAmbientOne);
      for (int i = 0; i < n; ++i) acc[i] += a * float(ambient[p0 + i]) * m[i];
    }
    for (int i = 0; i < n; ++i) out[(p0 + i) * 3 + c] = acc[i];
  }
}

// `only` ([pixel], null: all): the pixels relit; the others of `out` are left unspecified.
void shadowed_distant_maps(const CoefficientMaps& maps, std::span<const Light> lights,
                           const SurfacePoints& points, const ShadowLayer& layer,
                           const uint8_t* only, Image& out) {
  ChannelWeights unshadowed;
  float ambient[3] = {0, 0, 0};
  const std::vector<DistantSample> samples = distant_samples(
      lights, maps.lmax, unshadowed, layer.has_ambient() ? ambient : nullptr);
  SampleWeights w = sample_weights(samples, unshadowed, maps.lmax, std::min(maps.channels, 3));
  std::copy_n(ambient, 3, w.ambient);
  const uint8_t* ambient_of = layer.has_ambient() ? layer.ambient.data() : nullptr;
  const long pixels = long(maps.pixels());
  // Each sample's visibility at every pixel, kept between relights on this thread (fresh
  // megabytes each time cost page faults).
  static thread_local std::vector<uint8_t> kept_lit;
  static thread_local std::vector<float> kept_visibility;
  std::vector<uint8_t>& lit = kept_lit;
  std::vector<float>& visibility = kept_visibility;
  lit.resize(size_t(pixels) * samples.size());
  const uint8_t* traced = traced_and_wanted(layer, only);
  for (size_t s = 0; s < samples.size(); ++s) {
    hull_visibility(layer.hull, points.xyz, samples[s].dir, traced, visibility);
    uint8_t* v = lit.data() + s * size_t(pixels);
#pragma omp parallel for schedule(static)
    for (long p = 0; p < pixels; ++p) v[p] = visibility[size_t(p)] > 0.5f;
  }
  if (out.width != maps.width || out.height != maps.height || out.channels != 3)
    out = Image(maps.width, maps.height, 3);
  const long blocks = (pixels + kBlockPixels - 1) / kBlockPixels;
#pragma omp parallel for schedule(dynamic, 16)
  for (long b = 0; b < blocks; ++b) {
    const long p0 = b * kBlockPixels;
    if (only && std::none_of(only + p0, only + std::min(pixels, p0 + kBlockPixels),
                             [](uint8_t v) { return v != 0; }))
      continue;
    relight_visible_block(maps, w, lit, ambient_of, p0,
                          int(std::min<long>(kBlockPixels, pixels - p0)), out.pixels.data());
  }
}

// Pixels per block of the shadowed directional relight: the SH kernel's weighted sum of a block,
// then its occluded pixels zeroed while it is still in the cache.
constexpr long kShadowBlock = 2048;

// One light on one or two threads: the last thread builds the shadow map alone (in a region of
// its own, whose barriers are its own) while the others sum the SH blocks, then it takes the
// blocks that are left; then the occluded pixels are zeroed. On two cores the build is compute
// and scales 1.25× over both threads, the sum is memory-bound: side by side they finish
// sooner than one after the other on both (1024×256: 3.7 against 4.9 ms, load 0.9–2.3).
void built_beside_the_sum(const CoefficientMaps& maps, const kernel::RgbTerms<float>& terms,
                          Vec3 dir, const SurfacePoints& points, const ShadowLayer& layer,
                          DirectionalShadowMap& map, Image& out) {
  const long pixels = long(maps.pixels()), blocks = (pixels + kShadowBlock - 1) / kShadowBlock;
  float* rgb = out.pixels.data();
#pragma omp parallel
  {
    if (omp_get_thread_num() == omp_get_num_threads() - 1) {
#pragma omp parallel num_threads(1)
      map.build(layer.hull, points.xyz, dir, layer.traced.data());
    }
#pragma omp for schedule(dynamic, 1)
    for (long b = 0; b < blocks; ++b) {
      const long p0 = b * kShadowBlock, n = std::min(kShadowBlock, pixels - p0);
      kernel::weighted_sum_rgb(terms, p0, n, rgb + 3 * p0, false);
    }
#pragma omp for schedule(static)
    for (long p = 0; p < pixels; ++p)
      if (!map.lit(p)) rgb[3 * p] = rgb[3 * p + 1] = rgb[3 * p + 2] = 0.f;
  }
}

// A light or two from whole maps at every pixel (relight_scene's common case), in one parallel
// region: per light, its shadow map built by every thread, then each block of pixels relit by
// that light's weights and shadowed. Against a weighted sum, a shadow map and a pass that
// multiplies, each its own parallel region with a buffer of visibility between them, this is one
// fork for all the lights and five barriers per light (four in the map's build, one after the
// blocks; bench/README.md, "Shadow layer"). One light on two threads or fewer:
// built_beside_the_sum.
void shadowed_directional_maps(const CoefficientMaps& maps, std::span<const DistantSample> samples,
                               const SurfacePoints& points, const ShadowLayer& layer, Image& out) {
  const long pixels = long(maps.pixels());
  std::vector<kernel::RgbTerms<float>> terms;
  {
    ShBasis basis(maps.lmax);
    std::vector<double> y(basis.count());
    for (const DistantSample& s : samples) terms.push_back(map_terms(maps, sample_channel_weights(s, basis, y)));
  }
  static thread_local DirectionalShadowMap kept;
  DirectionalShadowMap& map = kept;  // (inside the region a thread_local name is each worker's)
  const long blocks = (pixels + kShadowBlock - 1) / kShadowBlock;
  float* rgb = out.pixels.data();
  map.prepare(layer.hull, pixels);
  if (samples.size() == 1 && omp_get_max_threads() <= 2) {
    built_beside_the_sum(maps, terms[0], samples[0].dir, points, layer, map, out);
    return;
  }
#pragma omp parallel
  {
    std::vector<float> scratch;  // a later light's block, before it is added
    for (size_t s = 0; s < samples.size(); ++s) {
      map.build(layer.hull, points.xyz, samples[s].dir, layer.traced.data());
      // Dynamic: on a busy machine a thread that loses its core does not hold the image back.
#pragma omp for schedule(dynamic, 4)
      for (long b = 0; b < blocks; ++b) {
        const long p0 = b * kShadowBlock, n = std::min(kShadowBlock, pixels - p0);
        float* at = rgb + 3 * p0;
        if (s == 0) {
          kernel::weighted_sum_rgb(terms[s], p0, n, at, false);
          for (long i = 0; i < n; ++i)
            if (!map.lit(p0 + i)) at[3 * i] = at[3 * i + 1] = at[3 * i + 2] = 0.f;
          continue;
        }
        scratch.resize(size_t(3 * kShadowBlock));
        kernel::weighted_sum_rgb(terms[s], p0, n, scratch.data(), false);
        for (long i = 0; i < n; ++i)
          if (map.lit(p0 + i))
            for (int c = 0; c < 3; ++c) at[3 * i + c] += scratch[size_t(3 * i + c)];
      }  // (its barrier: the next light's map reuses this one's buffers)
    }
  }
}

}  // namespace

Image relight_scene(const CoefficientMaps& maps, std::span<const Light> lights,
                    const SurfacePoints* points, const std::string& source,
                    const ShadowLayer* shadows) {
  Image out;
  relight_scene(maps, lights, points, source, shadows, out);
  return out;
}

void relight_scene(const CoefficientMaps& maps, std::span<const Light> lights,
                   const SurfacePoints* points, const std::string& source,
                   const ShadowLayer* shadows, Image& out, bool area_estimate) {
  if (out.width != maps.width || out.height != maps.height || out.channels != 3)
    out = Image(maps.width, maps.height, 3);
  const bool shadowed = shadows && !shadows->empty();
  if (shadowed && (!points || points->empty()))
    throw Error(source + ": its shadow layer traces from each pixel's surface point, and it has "
                "no depth");
  if (shadowed) {
    if (points->xyz.size() != shadows->traced.size() * 3)
      throw Error(source + ": its surface points do not match the shadow layer's pixels");
    // A light or two: their weighted sums of the maps (the tuned kernel) cost less than the
    // per-pixel weights' dot; an environment's ~70 samples cost 2.6x less as per-pixel weights.
    if (distant_sample_count(lights) <= 2) {
      ChannelWeights unshadowed;  // lights that cast no shadows
      const std::vector<DistantSample> samples = distant_samples(lights, maps.lmax, unshadowed);
      if (samples.empty())
        std::fill(out.pixels.begin(), out.pixels.end(), 0.f);
      else
        shadowed_directional_maps(maps, samples, *points, *shadows, out);
      if (has_weight(unshadowed)) {
        Image extra;
        apply_weights(maps, unshadowed, extra);
        for (size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] += extra.pixels[i];
      }
    } else
      shadowed_distant_maps(maps, lights, *points, *shadows, nullptr, out);
  }
  else
    apply_weights(maps, fold_distant_lights(lights, maps.lmax), out);
  if (!any_positional(lights)) return;
  require_points(lights, points, source);
  std::vector<Image> slides;
  std::vector<Emitter> emitters = make_emitters(lights, slides, area_estimate);
  add_emitters(maps, emitters, *points, out, nullptr, shadowed ? shadows : nullptr);
}

void relight_distant_pixels(CompressedRelightable& pif, std::span<const Light> lights,
                            const SurfacePoints* points, const ShadowLayer* shadows,
                            const uint8_t* needed, const std::string& source, Image& out,
                            const std::function<const CoefficientMaps&()>& decoded) {
  const int lmax = pif.header().lmax;
  if (!shadows || shadows->empty()) {
    pif.relight_pixels(fold_distant_lights(lights, lmax), needed, out);
    return;
  }
  if (!points || points->empty())
    throw Error(source + ": its shadow layer traces from each pixel's surface point, and it has "
                "no depth");
  if (distant_sample_count(lights) <= 2) {
    shadowed_distant([&](const ChannelWeights& w, Image& im) { pif.relight_pixels(w, needed, im); },
                     lmax, lights, *points, *shadows, needed, out);
    return;
  }
  // Many samples (an environment): the needed tiles decoded (once, by the caller) and relit in
  // one pass, rather than every tile relit once per sample (the demo's sky: ~70 tile relights).
  shadowed_distant_maps(decoded(), lights, *points, *shadows, needed, out);
}

}  // namespace plenillum
