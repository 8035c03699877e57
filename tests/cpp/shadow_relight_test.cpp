// The shadowed directional relight (relight_scene with a shadow layer: one parallel region that
// builds each light's shadow map and relights block by block) against its parts computed apart
// — each light's plain relight times its visibility, summed — and that visibility against the
// independent ray march through the hull; on one thread and on several, and with the shadow map
// built inside an enclosing parallel region of one thread per caller.
#include <gtest/gtest.h>

#include <omp.h>

#include <cmath>
#include <random>

#include "image/image_io.h"
#include "relight/relight.h"
#include "relight/scene_relight.h"
#include "shadow/shadow_layer.h"
#include "shadow/visibility_hull.h"
#include "temp_folder.h"

namespace plenillum {
namespace {

// Slats and blocks over a floor: shadows with edges in every direction.
VisibilityHull slats_hull() {
  VisibilityHull hull;
  VoxelGrid g;
  g.lo = {-1, 0, -1};
  g.cell = 0.05;
  g.nx = 40, g.ny = 30, g.nz = 40;
  hull.reset(g);
  auto box = [&](int i0, int i1, int j0, int j1, int k0, int k1) {
    for (int i = i0; i < i1; ++i)
      for (int j = j0; j < j1; ++j)
        for (int k = k0; k < k1; ++k) hull.set_solid(i, j, k);
  };
  for (int s = 0; s < 6; ++s) box(4 + 6 * s, 6 + 6 * s, 18, 19, 2, 38);  // thin slats
  box(10, 18, 8, 12, 10, 16);
  box(24, 27, 4, 22, 24, 28);
  derive_hull_acceleration(hull);
  return hull;
}

struct Scene {
  CoefficientMaps maps{96, 64, 2};
  SurfacePoints points{96, 64, {}};
  ShadowLayer layer;
};

Scene make_scene() {
  Scene s;
  s.layer.hull = slats_hull();
  const VoxelGrid& g = s.layer.hull.grid;
  const int W = s.maps.width, H = s.maps.height;
  s.points.xyz.resize(size_t(W) * H * 3);
  s.layer.traced.assign(size_t(W) * H, 1);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {  // the floor, half a voxel above the grid's bottom
      const size_t p = size_t(y) * W + x;
      float* q = s.points.xyz.data() + 3 * p;
      q[0] = float(g.lo.x + (x + 0.5) / W * g.nx * g.cell);
      q[1] = float(g.lo.y + 0.5 * g.cell);
      q[2] = float(g.lo.z + (y + 0.5) / H * g.nz * g.cell);
      if (x % 17 == 3) s.layer.traced[p] = 0;  // untraced pixels keep visibility 1
      if (x == 50 && y % 5 == 0) q[0] = q[1] = q[2] = NAN;  // no surface
    }
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> value(0.2f, 1.f);
  for (float& v : s.maps.data) v = value(rng);
  return s;
}

Light directional(Vec3 d, std::array<float, 3> color) {
  Light l;
  l.type = LightType::directional;
  l.direction = normalize(d);
  l.color = color;
  return l;
}

// Σ over the lights of the plain relight by that light alone times its visibility.
Image by_parts(const Scene& s, const std::vector<Light>& lights) {
  Image sum(s.maps.width, s.maps.height, 3), one;
  std::vector<float> visibility;
  for (const Light& l : lights) {
    apply_weights(s.maps, fold_directional_lights(std::span<const Light>(&l, 1), s.maps.lmax), one);
    directional_visibility(s.layer, s.points.xyz, l.direction, visibility);
    for (size_t p = 0; p < visibility.size(); ++p)
      for (int c = 0; c < 3; ++c) sum.pixels[3 * p + c] += visibility[p] * one.pixels[3 * p + c];
  }
  return sum;
}

TEST(ShadowRelight, DirectionalEqualsItsPartsOnAnyNumberOfThreads) {
  const Scene s = make_scene();
  const std::vector<std::vector<Light>> settings = {
      {directional({0.3, 0.8, -0.4}, {1, 1, 1})},
      {directional({-0.5, 0.6, 0.2}, {1, 0.8f, 0.6f}), directional({0.1, 0.9, 0.6}, {0.3f, 0.4f, 0.9f})}};
  const int threads = omp_get_max_threads();
  for (const auto& lights : settings) {
    const Image expected = by_parts(s, lights);
    size_t shadowed = 0;
    for (int team : {1, 2, 3}) {
      omp_set_num_threads(team);
      Image out;
      relight_scene(s.maps, lights, &s.points, "test", &s.layer, out);
      ASSERT_EQ(out.pixels.size(), expected.pixels.size());
      for (size_t i = 0; i < out.pixels.size(); ++i)
        ASSERT_NEAR(out.pixels[i], expected.pixels[i], 1e-6f * (1 + std::abs(expected.pixels[i])))
            << "value " << i << " on " << team << " threads";
      // The by-value form is the same relight.
      const Image again = relight_scene(s.maps, lights, &s.points, "test", &s.layer);
      EXPECT_EQ(again.pixels, out.pixels);
      shadowed = 0;
      for (size_t p = 0; p < out.pixels.size() / 3; ++p) shadowed += out.pixels[3 * p] == 0.f;
    }
    omp_set_num_threads(threads);
    EXPECT_GT(shadowed, size_t(s.maps.width) * s.maps.height / 20) << "the scene must have shadows to test";
  }
}

// The visibility the relight multiplies by against the independent ray march at every traced
// floor pixel: ≥ 95 % agree (measured 97 %: six one-voxel slats make many edges), and every one
// that does not lies within a voxel of a shadow edge.
TEST(ShadowRelight, VisibilityAgreesWithTheRayMarch) {
  const Scene s = make_scene();
  const Vec3 d = normalize(Vec3{0.35, 0.75, -0.3});
  std::vector<float> visibility;
  directional_visibility(s.layer, s.points.xyz, d, visibility, 0.0);  // exact: no growth
  size_t tested = 0, agreed = 0, shadowed = 0;
  for (size_t p = 0; p < visibility.size(); ++p) {
    const float* x = s.points.xyz.data() + 3 * p;
    if (!s.layer.traced[p] || std::isnan(x[0])) {
      EXPECT_EQ(visibility[p], 1.f) << "pixel " << p;
      continue;
    }
    const VisibilityHull& hull = s.layer.hull;
    auto clear_at = [&](Vec3 y) { return hull_ray_clear(hull, y, d, shadow_ray_offset(hull), 1e30); };
    const Vec3 at{x[0], x[1], x[2]};
    const bool clear = clear_at(at), lit = visibility[p] > 0.5f;
    ++tested;
    shadowed += !clear;
    if (clear == lit) {
      ++agreed;
      continue;
    }
    bool near_edge = false;
    for (const Vec3 side : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 0, 1}, Vec3{0, 0, -1}})
      near_edge = near_edge || clear_at(at + side * hull.grid.cell) == lit;
    EXPECT_TRUE(near_edge) << "pixel " << p;
  }
  EXPECT_GT(shadowed, tested / 10);
  EXPECT_GE(double(agreed) / double(tested), 0.95) << agreed << " of " << tested;
}

// hull_visibility called from inside a parallel loop (as an encoder's worker might) opens a
// region of one thread; the map it builds there is the same as from outside.
TEST(ShadowRelight, ShadowMapInsideAParallelLoopEqualsOutside) {
  const Scene s = make_scene();
  std::vector<Vec3> directions;
  for (int i = 0; i < 4; ++i) directions.push_back(normalize(Vec3{0.2 * i - 0.3, 0.8, 0.1 * i}));
  std::vector<std::vector<float>> outside(directions.size()), inside(directions.size());
  for (size_t i = 0; i < directions.size(); ++i)
    hull_visibility(s.layer.hull, s.points.xyz, directions[i], nullptr, outside[i]);
#pragma omp parallel for schedule(static, 1)
  for (int i = 0; i < int(directions.size()); ++i)
    hull_visibility(s.layer.hull, s.points.xyz, directions[size_t(i)], nullptr, inside[size_t(i)]);
  for (size_t i = 0; i < directions.size(); ++i) EXPECT_EQ(inside[i], outside[i]) << "direction " << i;
}

// A uniform sky has only band 0, which a layer with ambient visibility does not trace: each pixel
// gets its unshadowed band-0 response times its ambient visibility, whatever the hull holds
// (the closed form: a sky of radiance L has Y_00 weight L·2√π). A layer written before ambient
// visibility traces the same sky through the hull, and the slats darken the floor.
TEST(ShadowRelight, AUniformSkyIsLitByAmbientVisibilityNotTheHull) {
  TempFolder dir("uniform-sky");
  const float radiance[3] = {0.5f, 0.4f, 0.3f};
  Image sky(512, 256, 3);  // fine enough that its bands above 0 fold to ~1e-5 of band 0
  for (size_t i = 0; i < sky.pixels.size(); ++i) sky.pixels[i] = radiance[i % 3];
  write_image(dir.path / "sky.exr", sky);
  Light env;
  env.type = LightType::environment;
  env.image = (dir.path / "sky.exr").string();
  const std::vector<Light> lights{env};

  Scene s = make_scene();
  const Image traced_sky = relight_scene(s.maps, lights, &s.points, "test", &s.layer);
  s.layer.ambient.resize(s.layer.traced.size());
  for (size_t p = 0; p < s.layer.ambient.size(); ++p)
    s.layer.ambient[p] = s.layer.traced[p] ? uint8_t((p * 37) % (kAmbientOne + 1)) : kAmbientOne;
  const Image out = relight_scene(s.maps, lights, &s.points, "test", &s.layer);
  const double y00 = 2 * std::sqrt(std::acos(-1.0));
  double darkened = 0, open_floor = 0;
  for (size_t p = 0; p < s.layer.ambient.size(); ++p)
    for (int c = 0; c < 3; ++c) {
      const double unshadowed = radiance[c] * y00 * s.maps.map(c, 0)[p];
      const double want = unshadowed * s.layer.ambient[p] / kAmbientOne;
      ASSERT_NEAR(out.pixels[3 * p + c], want, 1e-4 * (1 + std::abs(unshadowed))) << "pixel " << p;
      if (!s.layer.traced[p]) {  // untraced: plain SH, with or without ambient visibility
        ASSERT_NEAR(traced_sky.pixels[3 * p + c], unshadowed, 1e-4 * (1 + std::abs(unshadowed)));
        continue;
      }
      darkened += unshadowed - traced_sky.pixels[3 * p + c];
      open_floor += unshadowed;
    }
  EXPECT_GT(darkened, 0.05 * open_floor) << "the slats must shade the traced sky to test";
}

// A light with cast_shadows false (Cycles' Cast Shadow off) is relit as if there were no layer:
// alone, beside a light that keeps its shadows, and for directional, point and environment
// lights (whose many sky samples take the per-pixel path).
TEST(ShadowRelight, ALightThatCastsNoShadowsIsRelitAsWithoutTheLayer) {
  TempFolder dir("no-shadows");
  Image sky(64, 32, 3);
  for (size_t i = 0; i < sky.pixels.size(); ++i) sky.pixels[i] = 0.2f + 0.1f * float(i % 7);
  write_image(dir.path / "sky.exr", sky);
  const Scene s = make_scene();
  Light sun = directional({0.3, 0.8, -0.4}, {1, 0.9, 0.8}), point, env;
  point.type = LightType::point;
  point.position = {0.1, 1.2, 0.2};
  env.type = LightType::environment;
  env.image = (dir.path / "sky.exr").string();
  const Light shadowed = directional({-0.5, 0.6, 0.2}, {0.4, 0.5, 0.9});
  auto expect_near = [](const Image& got, const Image& want, const char* what) {
    ASSERT_EQ(got.pixels.size(), want.pixels.size());
    for (size_t i = 0; i < got.pixels.size(); ++i)
      ASSERT_NEAR(got.pixels[i], want.pixels[i], 1e-5f * (1 + std::abs(want.pixels[i])))
          << what << ", value " << i;
  };
  for (Light* l : {&sun, &point, &env}) {
    l->cast_shadows = false;
    const std::vector<Light> alone{*l}, both{*l, shadowed}, other{shadowed};
    const Image plain = relight_scene(s.maps, alone, &s.points, "test");
    expect_near(relight_scene(s.maps, alone, &s.points, "test", &s.layer), plain,
                to_string(l->type).c_str());
    Image want = relight_scene(s.maps, other, &s.points, "test", &s.layer);
    for (size_t i = 0; i < want.pixels.size(); ++i) want.pixels[i] += plain.pixels[i];
    expect_near(relight_scene(s.maps, both, &s.points, "test", &s.layer), want,
                (to_string(l->type) + " beside a shadowed light").c_str());
    l->cast_shadows = true;  // and with its shadows it differs
    const Image traced = relight_scene(s.maps, std::vector<Light>{*l}, &s.points, "test", &s.layer);
    double gap = 0;
    for (size_t i = 0; i < traced.pixels.size(); ++i)
      gap = std::max(gap, double(std::abs(traced.pixels[i] - plain.pixels[i])));
    EXPECT_GT(gap, 0.05) << to_string(l->type) << ": the slats must shadow it to test";
  }
}

}  // namespace
}  // namespace plenillum
