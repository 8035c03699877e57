// Two-plane light fields: the index (eyes, JSON round trip, errors) and novel views blended from
// views of an analytic scene — a textured plane — rendered here by ray-plane intersection, so
// the exact novel image is known: depth-corrected blending reproduces it, blending at the wrong
// focal plane does not, and a novel eye at a captured view reproduces that view exactly.
#include "capture/lightfield.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "camera/camera_model.h"
#include "util/error.h"
#include "views/lightfield_view.h"

namespace plenillum {
namespace {

constexpr double kPlaneZ = 3;  // the scene: the plane z = kPlaneZ, textured

Vec3 texture(Vec3 p) {
  return {0.5 + 0.3 * std::sin(3 * p.x) * std::cos(2 * p.y), 0.4 + 0.2 * std::cos(4 * p.x + p.y),
          0.6 + 0.25 * std::sin(2.5 * p.y)};
}

TwoPlaneGeometry geometry() {
  TwoPlaneGeometry g;
  g.center = {0, 0, 0};
  g.forward = {0, 0, 1};
  g.fov_deg = 50;
  g.views_s = 3;
  g.views_t = 3;
  g.extent_s = 0.4;
  g.extent_t = 0.3;
  g.focus_distance = kPlaneZ;
  g.width = 64;
  g.height = 48;
  return g;
}

// The camera's image of the plane, and its depth (distance along each ray).
Image render(const CameraModel& c, int w, int h, std::vector<float>* depth = nullptr) {
  Image im(w, h, 3);
  if (depth) depth->assign(size_t(w) * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Vec3 r = ray_direction(c, w, h, x + 0.5, y + 0.5);
      double lambda = (kPlaneZ - c.eye.z) / r.z;
      Vec3 t = texture(c.eye + r * lambda);
      im.at(x, y, 0) = float(t.x);
      im.at(x, y, 1) = float(t.y);
      im.at(x, y, 2) = float(t.z);
      if (depth) (*depth)[size_t(y) * w + x] = float(lambda);
    }
  return im;
}

struct Views {
  LightField lf;
  std::vector<Image> images;
  std::vector<std::vector<float>> depth;
};

Views capture(const TwoPlaneGeometry& g) {
  Views v{make_light_field(g, true, "pif"), {}, {}};
  for (const auto& view : v.lf.views) {
    v.depth.emplace_back();
    v.images.push_back(render(two_plane_camera(g, view.eye), g.width, g.height, &v.depth.back()));
  }
  return v;
}

// Largest absolute difference over pixels at least `margin` pixels inside the frame (the
// views' frames do not cover the novel frame's edges).
double max_error(const Image& a, const Image& b, int margin) {
  double e = 0;
  for (int y = margin; y < a.height - margin; ++y)
    for (int x = margin; x < a.width - margin; ++x)
      for (int c = 0; c < 3; ++c) e = std::max(e, double(std::abs(a.at(x, y, c) - b.at(x, y, c))));
  return e;
}

TEST(LightField, EyesLieOnTheCameraPlaneGrid) {
  TwoPlaneGeometry g = geometry();
  LightField lf = make_light_field(g, false, "capture");
  ASSERT_EQ(lf.views.size(), 9u);
  EXPECT_NEAR(lf.view(0, 0).eye.x, -0.2, 1e-12);  // right is +x for forward +z, up +y
  EXPECT_NEAR(lf.view(0, 0).eye.y, -0.15, 1e-12);
  EXPECT_NEAR(lf.view(2, 1).eye.x, 0.2, 1e-12);
  EXPECT_NEAR(lf.view(2, 1).eye.y, 0, 1e-12);
  EXPECT_EQ(lf.view(2, 1).path, "view_02_01");
  EXPECT_EQ(make_light_field(g, false, "pif").view(1, 2).path, "view_01_02.pif");
}

TEST(LightField, IndexRoundTripsAndNamesBadFields) {
  LightField lf = make_light_field(geometry(), true, "pif");
  LightField back = light_field_from_json(light_field_to_json(lf), "lf.json");
  EXPECT_EQ(back.views.size(), lf.views.size());
  EXPECT_TRUE(back.depth);
  EXPECT_NEAR(back.geometry.extent_t, 0.3, 1e-12);
  auto j = light_field_to_json(lf);
  j["version"] = 9;
  EXPECT_THROW(light_field_from_json(j, "lf.json"), Error);
  j = light_field_to_json(lf);
  j["views"][4]["eye"] = {5, 5, 5};
  try {
    light_field_from_json(j, "lf.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("views[4].eye"), std::string::npos) << e.what();
  }
  j = light_field_to_json(lf);
  j["camera"]["extent"] = {0, 0.3};
  EXPECT_THROW(light_field_from_json(j, "lf.json"), Error);
}

TEST(LightField, NovelEyeBetweenViewsNeedsFourAndMatchesTheScene) {
  TwoPlaneGeometry g = geometry();
  Views v = capture(g);
  NovelView nv;
  nv.eye = {0.07, -0.04, 0};  // inside the cell of views (1, 0), (2, 0), (1, 1), (2, 1)
  EXPECT_EQ(needed_views(v.lf, nv), (std::vector<int>{1, 2, 4, 5}));
  Image truth = render(novel_camera(g, nv), g.width, g.height);

  BlendPlan corrected = plan_blend(v.lf, nv, v.depth);
  EXPECT_TRUE(corrected.depth_corrected);
  double e_depth = max_error(blend_views(corrected, v.images), truth, 6);
  // The focal plane at the wrong distance: the views disagree on where the plane's points are.
  nv.depth_correction = false;
  nv.focus_distance = kPlaneZ / 4;
  double e_wrong_focus = max_error(blend_views(plan_blend(v.lf, nv, v.depth), v.images), truth, 6);
  // The focal plane where the scene is: as good as depth.
  nv.focus_distance = kPlaneZ;
  double e_focus = max_error(blend_views(plan_blend(v.lf, nv, v.depth), v.images), truth, 6);
  std::printf(
      "max error: depth-corrected %.2g, focal plane at the scene %.2g, at a quarter of "
      "its distance %.2g\n",
      e_depth, e_focus, e_wrong_focus);
  EXPECT_LT(e_depth, 0.01);  // bilinear (u, v) sampling of a smooth texture
  EXPECT_LT(e_focus, 0.01);
  EXPECT_GT(e_wrong_focus, 5 * e_depth);
}

TEST(LightField, NovelEyeAtAViewReproducesItExactly) {
  TwoPlaneGeometry g = geometry();
  Views v = capture(g);
  NovelView nv;
  nv.eye = v.lf.view(2, 1).eye;
  EXPECT_EQ(needed_views(v.lf, nv), std::vector<int>{5});
  Image out = blend_views(plan_blend(v.lf, nv, v.depth), v.images);
  EXPECT_LT(max_error(out, v.images[5], 0), 1e-5);
}

TEST(LightField, EyeInFrontOfThePlaneBlendsPerRay) {
  TwoPlaneGeometry g = geometry();
  Views v = capture(g);
  NovelView nv;
  nv.eye = {0.03, 0.02, 0.5};  // off the plane: rays cross it at different (s, t)
  EXPECT_GT(needed_views(v.lf, nv).size(), 4u);
  Image truth = render(novel_camera(g, nv), g.width, g.height);
  EXPECT_LT(max_error(blend_views(plan_blend(v.lf, nv, v.depth), v.images), truth, 8), 0.01);
}

TEST(LightField, PlanRefusesViewsItWasNotGiven) {
  TwoPlaneGeometry g = geometry();
  Views v = capture(g);
  NovelView nv;
  nv.eye = {0.07, -0.04, 0};
  BlendPlan plan = plan_blend(v.lf, nv, v.depth);
  v.images[1] = Image();
  EXPECT_THROW(blend_views(plan, v.images), Error);
}

}  // namespace
}  // namespace plenillum
