// Views relight only the tiles and pixels they sample (PifScene over the compressed tiles); the
// image must be what relighting the whole decoded maps and then warping or blending gives
// (relight_scene + sample_view / blend_views: the maps path, an independent implementation of
// the relight), for every codec, with shadows through a shadow layer and with a point light.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "bench/synthetic_light_field.h"
#include "camera/camera_model.h"
#include "capture/lightfield.h"
#include "container/pif.h"
#include "relight/compressed_relightable.h"
#include "relight/environment.h"
#include "relight/scene_relight.h"
#include "shadow/shadow_layer.h"
#include "views/lightfield_view.h"
#include "views/panorama_view.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

CoefficientMaps smooth_maps(int w, int h, int lmax, float phase) {
  CoefficientMaps maps(w, h, lmax);
  for (size_t i = 0; i < maps.data.size(); ++i)
    maps.data[i] = 0.2f + 0.1f * std::sin(0.013f * float(i) + phase) * std::cos(0.0007f * i);
  return maps;
}

// A solid box in front of the panorama's eye, with every pixel traced: the shadows move.
void add_shadow_layer(PifWriteOptions& o, size_t pixels) {
  VisibilityHull hull;
  VoxelGrid g;
  g.lo = {-1, 0, 1};
  g.cell = 0.1;
  g.nx = g.ny = g.nz = 20;
  hull.reset(g);
  for (int i = 8; i < 12; ++i)
    for (int j = 12; j < 16; ++j)
      for (int k = 4; k < 8; ++k) hull.set_solid(i, j, k);
  derive_hull_acceleration(hull);
  o.visibility_hull = encode_hull(hull);
  o.shadow_selector = encode_selector(std::vector<uint8_t>(pixels, 1));
}

struct Panorama {
  fs::path path;
  PifContents whole;
};

Panorama write_panorama(const fs::path& dir, CodecKind kind, bool shadows) {
  const int w = 96, h = 48;
  PifWriteOptions o;
  o.tile_size = 16;
  o.codec.kind = kind;
  o.codec.count = 9;
  if (kind == CodecKind::dct) o.codec.plane_steps.assign(27, 0.001f);
  o.depth.assign(size_t(w) * h, 0.f);
  for (int y = 0; y < h; ++y)  // a floor below the eye, sky above
    for (int x = 0; x < w; ++x)
      o.depth[size_t(y) * w + x] =
          y > h / 2 ? float(1.0 / std::sin(3.14159 * (y + 0.5 - h / 2) / h)) : 1e10f;
  if (shadows) add_shadow_layer(o, size_t(w) * h);
  nlohmann::json meta = {
      {"world_frame", "povray"},
      {"camera",
       {{"model", "equirect"}, {"eye", {0, 1, 0}}, {"look_at", {0, 1, 1}}, {"up", {0, 1, 0}}}}};
  fs::create_directories(dir);
  Panorama p;
  p.path = dir / ("pano_" + to_string(kind) + (shadows ? "_shadows" : "") + ".pif");
  write_pif(p.path, smooth_maps(w, h, 2, 0.3f), meta, o);
  p.whole = read_pif(p.path);
  return p;
}

Image whole_relight(const Panorama& p, const std::vector<Light>& lights) {
  const ShadowLayer layer = shadow_layer_from_sections(
      p.whole.visibility_hull, p.whole.shadow_selector, p.whole.ambient_visibility,
      p.whole.maps.pixels(), "whole");
  SurfacePoints points = surface_points_from_meta(p.whole.header.meta, p.whole.maps.width,
                                                  p.whole.maps.height, p.whole.depth, "whole");
  return relight_scene(p.whole.maps, lights, &points, "whole", &layer);
}

void expect_same(const Image& got, const Image& want, double tolerance, const std::string& what) {
  ASSERT_EQ(got.width, want.width) << what;
  ASSERT_EQ(got.height, want.height) << what;
  double worst = 0;
  for (size_t i = 0; i < got.pixels.size(); ++i)
    worst = std::max(worst, double(std::abs(got.pixels[i] - want.pixels[i])));
  EXPECT_LE(worst, tolerance) << what;
}

std::vector<Light> sun_and_lamp(bool lamp) {
  Light sun;
  sun.direction = normalize(Vec3{0.4, 0.7, 0.6});
  sun.color = {1.0f, 0.8f, 0.6f};
  std::vector<Light> lights{sun};
  if (lamp) {
    Light point;
    point.type = LightType::point;
    point.position = {0.3, 1.5, 0.5};
    point.intensity = 0.7;
    lights.push_back(point);
  }
  return lights;
}

TEST(Views, PanoramaViewEqualsWarpingTheWholeRelight) {
  const fs::path dir = fs::temp_directory_path() / "plenillum_views_test";
  ViewSpec view;
  view.yaw_deg = 40;
  view.pitch_deg = -20;
  view.fov_deg = 70;
  view.width = 80;
  view.height = 60;
  for (CodecKind kind : {CodecKind::raw, CodecKind::dct})
    for (bool shadows : {false, true})
      for (bool lamp : {false, true}) {
        const Panorama p = write_panorama(dir, kind, shadows);
        const std::vector<Light> lights = sun_and_lamp(lamp);
        ViewReport report;
        const Image got = relight_view(p.path, lights, view, &report);
        const ViewWarp warp = view_warp(camera_from_meta(p.whole.header.meta, "m"),
                                        p.whole.maps.width, p.whole.maps.height, view);
        const Image want = sample_view(whole_relight(p, lights), warp);
        const std::string what =
            to_string(kind) + (shadows ? " shadows" : "") + (lamp ? " point light" : "");
        expect_same(got, want, 2e-5, what);
        EXPECT_LT(report.tiles_decoded, report.tiles_total) << what;  // only what it sees
        EXPECT_LT(report.pixels_relit, report.pixels_total / 2) << what;
      }
  fs::remove_all(dir);
}

// The equirect warp (float, its own atan2, the basis change folded) lands where the camera
// model's general double-precision mapping puts each view ray, to a thousandth of a pixel.
TEST(Views, EquirectWarpMatchesTheCameraMapping) {
  CameraModel pano;
  pano.model = "equirect";
  pano.eye = {0, 1, 0};
  pano.look_at = {0.3, 1.2, 1};
  pano.up = {0, 1, 0};
  const int pw = 512, ph = 256;
  const CameraRays pano_rays(pano, pw, ph);
  for (double yaw : {0.0, 93.0, 179.5, -135.0})
    for (double pitch : {0.0, 50.0, -80.0}) {
      ViewSpec view;
      view.yaw_deg = yaw;
      view.pitch_deg = pitch;
      view.fov_deg = 120;
      view.width = 61;
      view.height = 47;
      const ViewWarp warp = view_warp(pano, pw, ph, view);
      const CameraRays view_rays(view_camera(pano, view), view.width, view.height);
      double worst = 0;
      for (int y = 0; y < view.height; ++y)
        for (int x = 0; x < view.width; ++x) {
          const auto want = pano_rays.position(view_rays.ray(x + 0.5, y + 0.5));
          ASSERT_TRUE(want.has_value());
          const size_t i = size_t(y) * view.width + x;
          double dx = std::abs(warp.px[i] - want->px);
          dx = std::min(dx, std::abs(dx - pw));  // longitude wraps
          worst = std::max({worst, dx, std::abs(warp.py[i] - want->py)});
        }
      EXPECT_LT(worst, 1e-3) << "yaw " << yaw << " pitch " << pitch;
    }
}

TEST(Views, ShadowsReachTheView) {
  // The box shadows part of the floor under a high sun; without the layer nothing is shadowed.
  const fs::path dir = fs::temp_directory_path() / "plenillum_views_shadow_test";
  ViewSpec view;
  view.pitch_deg = -45;
  view.fov_deg = 90;
  view.width = 64;
  view.height = 48;
  Light sun;
  sun.direction = normalize(Vec3{0, 1, 0.2});
  const std::vector<Light> lights{sun};
  const Image shadowed = relight_view(write_panorama(dir, CodecKind::dct, true).path, lights, view);
  const Image plain = relight_view(write_panorama(dir, CodecKind::dct, false).path, lights, view);
  int darker = 0;
  for (size_t i = 0; i < plain.pixels.size(); ++i)
    darker += shadowed.pixels[i] < 0.5f * plain.pixels[i];
  EXPECT_GT(darker, 30);
  fs::remove_all(dir);
}

TEST(Views, LightFieldViewEqualsBlendingWholeRelights) {
  const fs::path dir = fs::temp_directory_path() / "plenillum_views_lf_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const TwoPlaneGeometry g = synthetic_two_plane(48, 32);
  LightField lf = make_light_field(g, true, "pif");
  std::vector<std::vector<float>> depth(lf.views.size());
  std::vector<CoefficientMaps> maps;
  for (size_t i = 0; i < lf.views.size(); ++i) {
    PifWriteOptions o;
    o.tile_size = 16;
    o.codec.kind = CodecKind::dct;
    o.codec.count = 9;
    o.codec.plane_steps.assign(27, 0.001f);
    o.depth = plane_depth(g, lf.views[i].eye, 3, 0.02);  // a slanted plane
    write_pif(dir / lf.views[i].path, smooth_maps(g.width, g.height, 2, 0.1f * float(i)),
              nlohmann::json{{"world_frame", "povray"}}, o);
    PifContents whole = read_pif(dir / lf.views[i].path);
    depth[i] = whole.depth;
    maps.push_back(std::move(whole.maps));
  }
  write_light_field(lf, dir);
  NovelView view;
  view.eye = {0.13, 1.07, 0};
  view.width = 64;
  view.height = 40;
  const std::vector<Light> lights = sun_and_lamp(false);
  LightFieldViewReport report;
  const Image got = relight_light_field_view(dir, lights, view, &report);
  std::vector<Image> relit(lf.views.size());
  for (size_t i = 0; i < lf.views.size(); ++i)
    relit[i] = relight_scene(maps[i], lights, nullptr, "v");
  const Image want = blend_views(plan_blend(lf, view, depth), relit);
  expect_same(got, want, 2e-5, "light field");
  EXPECT_TRUE(report.plan.depth_corrected);

  // A viewer keeps the light field open and the last view's plan: the same images as the
  // one-shot call, under a new light with the plan kept, and from a new eye with a new plan.
  LightFieldViewer viewer(dir);
  LightFieldViewReport first, again, moved;
  expect_same(viewer.view(lights, view, &first), got, 0, "viewer");
  Light low;
  low.direction = normalize(Vec3{-0.5, 0.3, -0.6});
  const std::vector<Light> other{low};
  expect_same(viewer.view(other, view, &again), relight_light_field_view(dir, other, view), 0,
              "viewer, new light");
  NovelView elsewhere = view;
  elsewhere.eye = {-0.2, 0.95, 0};
  expect_same(viewer.view(other, elsewhere, &moved),
              relight_light_field_view(dir, other, elsewhere), 0, "viewer, new eye");
  EXPECT_TRUE(first.replanned);
  EXPECT_FALSE(again.replanned);
  EXPECT_TRUE(moved.replanned);
  double change = 0;  // the new light does change the image
  const Image before = relight_light_field_view(dir, lights, elsewhere);
  const Image after = relight_light_field_view(dir, other, elsewhere);
  for (size_t i = 0; i < before.pixels.size(); ++i)
    change = std::max(change, double(std::abs(before.pixels[i] - after.pixels[i])));
  EXPECT_GT(change, 0.01);
  fs::remove_all(dir);
}

TEST(Views, CompressedPixelsEqualTheWholeRelightWhereNeeded) {
  const fs::path dir = fs::temp_directory_path() / "plenillum_views_pixels_test";
  const Panorama p = write_panorama(dir, CodecKind::dct, false);
  CompressedRelightable pif(p.path);
  std::vector<uint8_t> needed(p.whole.maps.pixels(), 0);
  for (size_t i = 0; i < needed.size(); i += 7) needed[i] = 1;
  const std::vector<Light> lights = sun_and_lamp(false);
  Image got;
  pif.relight_pixels(fold_distant_lights(lights, 2), needed.data(), got);
  const Image want = relight_scene(p.whole.maps, lights, nullptr, "whole");
  for (size_t i = 0; i < needed.size(); ++i)
    if (needed[i])
      for (int c = 0; c < 3; ++c)
        ASSERT_NEAR(got.pixels[i * 3 + c], want.pixels[i * 3 + c], 2e-5) << i;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace plenillum
