// The batched positional relight (add_emitters) against a straightforward double-precision
// implementation written here — per pixel, per emitter, per coefficient, the basis from
// ShBasis in double — on random maps, random surface points (some without a surface, some
// masked), odd image sizes (partial batches and blocks) and every light type: point with each
// falloff, spot with blend and tightness, projector, area, and mixes of differently coloured
// lights. Also the previous per-pixel path against the same reference, and that without a
// positional light the surface points are never looked at.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "bench/reference_positional.h"
#include "relight/scene_relight.h"
#include "util/error.h"

namespace plenillum {
namespace {

struct Scene {
  CoefficientMaps maps;
  SurfacePoints points;
  std::vector<uint8_t> mask;
};

Scene random_scene(int w, int h, int lmax, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  Scene s;
  s.maps = CoefficientMaps(w, h, lmax);
  for (float& v : s.maps.data) v = u(rng);
  s.points.width = w;
  s.points.height = h;
  s.points.xyz.resize(size_t(w) * h * 3);
  s.mask.resize(size_t(w) * h);
  for (size_t p = 0; p < s.mask.size(); ++p) {
    bool surface = u(rng) > -0.8f;  // about 10 % background
    for (int a = 0; a < 3; ++a) s.points.xyz[p * 3 + a] = surface ? 3 * u(rng) : NAN;
    s.mask[p] = u(rng) > -0.6f;
  }
  return s;
}

// A slide with a black frame, so the edge of the projector's field is continuous and float and
// double agree there too.
Image framed_slide() {
  Image img(9, 6, 3);
  for (int y = 1; y < 5; ++y)
    for (int x = 1; x < 8; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y, c) = 0.2f + 0.1f * float((x * 3 + y * 5 + c) % 7);
  return img;
}

double slide_at(const Image& img, double px, double py, int c) {
  double fx = std::clamp(px - 0.5, 0.0, double(img.width - 1));
  double fy = std::clamp(py - 0.5, 0.0, double(img.height - 1));
  int x0 = int(fx), y0 = int(fy);
  int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  double tx = fx - x0, ty = fy - y0;
  double top = img.at(x0, y0, c) * (1 - tx) + img.at(x1, y0, c) * tx;
  double bottom = img.at(x0, y1, c) * (1 - tx) + img.at(x1, y1, c) * tx;
  return top * (1 - ty) + bottom * ty;
}

// The emitter's RGB factor at x in double, from POV-Ray's definitions (lights.h); `bare` gets
// it without the cone and slide, which are in [0, 1] (what errors are measured against).
bool factor(const Emitter& e, const double* x, const double* dir, double d, double* rgb,
            double* bare) {
  double f = 1;
  if (e.falloff == Falloff::inverse_square) f = 1 / (d * d);
  if (e.falloff == Falloff::povray_fade && e.fade_power > 0)
    f = 2 / (1 + std::pow(d / e.fade_distance, double(e.fade_power)));
  for (int c = 0; c < 3; ++c) bare[c] = e.rgb[c] * f;
  if (e.cone) {
    double c = -(dir[0] * e.axis[0] + dir[1] * e.axis[1] + dir[2] * e.axis[2]);
    if (c <= 0) return false;
    if (e.tightness > 0) f *= std::pow(c, double(e.tightness));
    if (c < e.cos_inner) {
      if (c < e.cos_outer) return false;
      double t = (c - e.cos_outer) / (double(e.cos_inner) - e.cos_outer);
      f *= (3 - 2 * t) * t * t;
    }
  }
  double s[3] = {1, 1, 1};
  if (e.slide) {
    double q[3] = {x[0] - e.pos[0], x[1] - e.pos[1], x[2] - e.pos[2]};
    double z = q[0] * e.axis[0] + q[1] * e.axis[1] + q[2] * e.axis[2];
    if (z <= 0) return false;
    double u = (q[0] * e.right[0] + q[1] * e.right[1] + q[2] * e.right[2]) / (z * e.tan_x);
    double v = (q[0] * e.up[0] + q[1] * e.up[1] + q[2] * e.up[2]) / (z * e.tan_y);
    if (u < -1 || u > 1 || v < -1 || v > 1) return false;
    for (int c = 0; c < 3; ++c)
      s[c] = slide_at(*e.slide, (u + 1) / 2 * e.slide->width, (1 - v) / 2 * e.slide->height, c);
  }
  for (int c = 0; c < 3; ++c) rgb[c] = e.rgb[c] * f * s[c];
  return true;
}

// out, and per pixel the scale errors are relative to: Σ|terms| without the cone and slide
// factors (near a cone's or slide's edge the factor → 0 and float and double may differ by
// far more than 1e-4 of it, though by nothing visible).
void reference(const Scene& s, std::span<const Emitter> emitters, const uint8_t* mask,
               std::vector<double>& out, std::vector<double>& scale) {
  const int K = s.maps.count();
  ShBasis basis(s.maps.lmax);
  std::vector<double> y(K);
  out.assign(s.maps.pixels() * 3, 0);
  scale.assign(s.maps.pixels() * 3, 0);
  for (size_t p = 0; p < s.maps.pixels(); ++p) {
    double x[3] = {s.points.xyz[p * 3], s.points.xyz[p * 3 + 1], s.points.xyz[p * 3 + 2]};
    if (std::isnan(x[0]) || (mask && !mask[p])) continue;
    for (const Emitter& e : emitters) {
      double dir[3] = {e.pos[0] - x[0], e.pos[1] - x[1], e.pos[2] - x[2]};
      double d = std::sqrt(dir[0] * dir[0] + dir[1] * dir[1] + dir[2] * dir[2]);
      for (double& v : dir) v /= d;
      double rgb[3], bare[3];
      bool lit = factor(e, x, dir, d, rgb, bare);
      basis.eval(dir[0], dir[1], dir[2], y.data());
      for (int c = 0; c < 3; ++c)
        for (int k = 0; k < K; ++k) {
          double v = y[k] * s.maps.map(c, k)[p];
          if (lit) out[p * 3 + c] += rgb[c] * v;
          scale[p * 3 + c] += std::abs(bare[c] * v);
        }
    }
  }
}

Emitter point(float x, float y, float z, float r, float g, float b) {
  Emitter e;
  e.pos[0] = x, e.pos[1] = y, e.pos[2] = z;
  e.rgb[0] = r, e.rgb[1] = g, e.rgb[2] = b;
  return e;
}

Emitter spot(float tightness) {
  Emitter e = point(0.5f, 4.f, -0.3f, 2, 1.5f, 1);
  e.cone = true;
  float a[3] = {-0.2f, -1, 0.3f}, n = std::sqrt(0.04f + 1 + 0.09f);
  for (int i = 0; i < 3; ++i) e.axis[i] = a[i] / n;
  e.cos_outer = std::cos(0.6f);
  e.cos_inner = std::cos(0.35f);
  e.tightness = tightness;
  return e;
}

Emitter projector(const Image& slide) {
  Emitter e = point(-0.4f, 0.3f, -4.5f, 1, 1, 1);
  e.slide = &slide;
  e.axis[0] = 0, e.axis[1] = 0, e.axis[2] = 1;
  e.right[0] = 1, e.right[1] = 0, e.right[2] = 0;
  e.up[0] = 0, e.up[1] = 1, e.up[2] = 0;
  e.tan_x = 0.6f;
  e.tan_y = 0.4f;
  return e;
}

std::vector<Emitter> area(int n) {  // a 4×(n/4) grid of samples, one colour
  std::vector<Emitter> out;
  for (int i = 0; i < n; ++i)
    out.push_back(point(-0.5f + 0.3f * (i % 4), 3.5f, 0.2f * (i / 4), 0.8f / n, 0.7f / n,
                        0.6f / n));
  return out;
}

void expect_matches(const Scene& s, std::span<const Emitter> emitters, bool use_mask,
                    const std::string& what) {
  const uint8_t* mask = use_mask ? s.mask.data() : nullptr;
  std::vector<double> ref, scale;
  reference(s, emitters, mask, ref, scale);
  for (int path = 0; path < 2; ++path) {
    Image out(s.maps.width, s.maps.height, 3);
    for (size_t i = 0; i < out.pixels.size(); ++i) out.pixels[i] = 0.125f;  // added to
    if (path == 0)
      add_emitters(s.maps, emitters, s.points, out, mask);
    else
      add_emitters_per_pixel(s.maps, emitters, s.points, out, mask);
    double worst = 0;
    size_t lit = 0;
    for (size_t i = 0; i < ref.size(); ++i) {
      double err = std::abs((double(out.pixels[i]) - 0.125) - ref[i]);
      worst = std::max(worst, err / (scale[i] + 1e-12));
      lit += ref[i] != 0;
    }
    EXPECT_LE(worst, 1e-4) << what << (path == 0 ? " (batched)" : " (per-pixel)");
    EXPECT_GT(lit, ref.size() / 20) << what << ": the test lights too few pixels to mean much";
  }
}

TEST(PositionalBatch, EveryLightTypeMatchesADoublePrecisionReference) {
  const Image slide = framed_slide();
  for (auto [w, h, lmax] : {std::tuple{37, 29, 4}, {64, 16, 6}, {1100, 3, 2}}) {
    Scene s = random_scene(w, h, lmax, 7 + w);
    const std::string size = std::to_string(w) + "x" + std::to_string(h) + " l" +
                             std::to_string(lmax);
    Emitter inverse = point(0.7f, 1.1f, -0.4f, 1, 0.5f, 0.25f);
    Emitter none = inverse, fade2 = inverse, fade15 = inverse;
    none.falloff = Falloff::none;
    fade2.falloff = fade15.falloff = Falloff::povray_fade;
    fade2.fade_distance = 2;
    fade15.fade_distance = 0.8f, fade15.fade_power = 1.5f;
    for (auto& [name, e] : std::vector<std::pair<std::string, Emitter>>{
             {"point inverse-square", inverse}, {"point no falloff", none},
             {"point fade 2", fade2}, {"point fade 1.5", fade15}, {"spot", spot(0)},
             {"spot tightness 3", spot(3)}, {"projector", projector(slide)}})
      for (bool mask : {false, true})
        expect_matches(s, std::span<const Emitter>(&e, 1), mask, name + " " + size);
    expect_matches(s, area(16), false, "area 16 samples " + size);
    std::vector<Emitter> mixed = {inverse, point(-1, 2, 1, 0.2f, 0.9f, 0.4f), spot(1),
                                  projector(slide)};
    expect_matches(s, mixed, true, "mixed colours " + size);
    std::vector<Emitter> grey = {point(1, 2, 1, 2, 2, 2), point(-1, 0.5f, 2, 0.5f, 0.5f, 0.5f),
                                 point(0, 0, 0, 0, 0, 0)};
    expect_matches(s, grey, false, "same colour, one dark " + size);
  }
}

TEST(PositionalBatch, ALightAtASurfacePointLightsNothingThereAndStaysFinite) {
  Scene s = random_scene(20, 4, 3, 99);
  const float* x = s.points.xyz.data() + 3 * 5;
  ASSERT_FALSE(std::isnan(x[0]));
  Emitter e = point(x[0], x[1], x[2], 1, 1, 1);
  Image out(20, 4, 3);
  add_emitters(s.maps, std::span<const Emitter>(&e, 1), s.points, out);
  for (float v : out.pixels) ASSERT_TRUE(std::isfinite(v));
  for (int c = 0; c < 3; ++c) EXPECT_EQ(out.pixels[5 * 3 + c], 0.f);
}

TEST(PositionalBatch, WithoutAPositionalLightTheSurfacePointsAreNeverRead) {
  Scene s = random_scene(8, 4, 2, 3);
  SurfacePoints wrong;  // the wrong size: touching it would throw
  wrong.width = 3;
  wrong.height = 1;
  wrong.xyz.assign(9, 0.f);
  Light sun;
  sun.direction = {0, 1, 0};
  std::vector<Light> lights = {sun};
  Image with = relight_scene(s.maps, lights, &wrong, "test");
  Image without = relight_scene(s.maps, lights, nullptr, "test");
  EXPECT_EQ(with.pixels, without.pixels);
  Light bulb;
  bulb.type = LightType::point;
  lights.push_back(bulb);
  EXPECT_THROW(relight_scene(s.maps, lights, &wrong, "test"), Error);
}

}  // namespace
}  // namespace plenillum
