// Camera models: ray_direction against what POV-Ray really traces (a direction-coded sphere
// around the eye, every pixel) and where POV-Ray really draws markers at known directions;
// pixel_position as the inverse of ray_direction.
#include "camera/camera_model.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "image/image_io.h"
#include "sampler/povray_driver.h"
#include "temp_folder.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;

// An oblique camera, so no axis coincidence can hide a sign or an order mistake.
CameraModel oblique_camera(const std::string& model) {
  CameraModel c;
  c.model = model;
  c.eye = {0.3, 0.2, -0.1};
  c.look_at = {1.0, 0.5, 2.0};
  c.up = {0.2, 1.0, 0.1};
  c.fov_deg = 70;
  c.vertical_fov_deg = 100;
  return c;
}

Image render(const CameraModel& camera, int w, int h, const fs::path& scene, const fs::path& out) {
  PovrayReferenceOptions o;
  o.povray.scene = scene;
  o.povray.camera = camera;
  o.povray.width = w;
  o.povray.height = h;
  o.output = out;
  o.threads = 1;
  render_povray_reference(o, {});
  return read_image_channels(out, 3);
}

double angle_between(Vec3 a, Vec3 b) { return std::atan2(length(cross(a, b)), dot(a, b)); }

class CameraModelTest : public ::testing::TestWithParam<std::string> {};

TEST_P(CameraModelTest, EveryPixelsRayMatchesPovray) {
  TempFolder tmp("camera-" + GetParam());
  CameraModel cam = oblique_camera(GetParam());
  const int w = 40, h = 24;
  Image img = render(cam, w, h, fs::path(PLENILLUM_TEST_DATA) / "povray/direction_sphere.pov",
                     tmp.path / "dirs.exr");
  double worst = 0;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      Vec3 seen{2 * img.at(i, j, 0) - 1.0, 2 * img.at(i, j, 1) - 1.0, 2 * img.at(i, j, 2) - 1.0};
      worst = std::max(worst, angle_between(seen, ray_direction(cam, w, h, i + 0.5, j + 0.5)));
    }
  // Half-float output resolves the colour-coded direction to about 5e-4 per component; a
  // half-pixel shift would be ≥ 0.04 rad here.
  EXPECT_LT(worst, 2.5e-3) << GetParam();
}

TEST_P(CameraModelTest, MarkersLandWherePixelPositionPredicts) {
  TempFolder tmp("markers-" + GetParam());
  CameraModel cam = oblique_camera(GetParam());
  const int w = 128, h = 64;
  // Two in front (any model sees them), one behind and above (panoramas only).
  CameraBasis b = camera_basis(cam);
  const Vec3 dirs[3] = {b.forward + b.right * 0.3 + b.up * 0.1,
                        b.forward - b.right * 0.4 - b.up * 0.15,
                        b.up * 0.5 + b.right * 0.6 - b.forward};
  fs::path scene = tmp.path / "markers.pov";
  {
    std::ofstream s(scene);
    const char* colours[3] = {"<1,0,0>", "<0,1,0>", "<0,0,1>"};
    for (int k = 0; k < 3; ++k) {
      Vec3 p = cam.eye + normalize(dirs[k]) * 10.0;
      s << "sphere { <" << p.x << "," << p.y << "," << p.z << ">, 0.8 pigment { rgb " << colours[k]
        << " } finish { emission 1 diffuse 0 ambient 0 } }\n";
    }
  }
  Image img = render(cam, w, h, scene, tmp.path / "markers.exr");
  int found = 0;
  for (int k = 0; k < 3; ++k) {
    double sx = 0, sy = 0, n = 0;
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i)
        if (img.at(i, j, k) > 0.5) sx += i + 0.5, sy += j + 0.5, n += 1;
    auto predicted = pixel_position(cam, w, h, dirs[k]);
    if (!predicted) {
      EXPECT_EQ(n, 0) << GetParam() << ": marker " << k << " should be out of view";
      continue;
    }
    ASSERT_GT(n, 0) << GetParam() << ": marker " << k << " not found in the image";
    ++found;
    EXPECT_NEAR(sx / n, predicted->px, 0.5) << GetParam() << " marker " << k;
    EXPECT_NEAR(sy / n, predicted->py, 0.5) << GetParam() << " marker " << k;
  }
  EXPECT_GE(found, 2);
}

INSTANTIATE_TEST_SUITE_P(Models, CameraModelTest,
                         ::testing::Values("equirect", "cylindrical", "perspective"));

TEST(CameraModel, PixelPositionInvertsRayDirection) {
  for (std::string model : {"equirect", "cylindrical", "perspective"}) {
    CameraModel cam = oblique_camera(model);
    for (double py : {0.5, 7.3, 15.5})
      for (double px : {0.5, 11.2, 31.5}) {
        auto p = pixel_position(cam, 32, 16, ray_direction(cam, 32, 16, px, py));
        ASSERT_TRUE(p) << model;
        EXPECT_NEAR(p->px, px, 1e-9) << model;
        EXPECT_NEAR(p->py, py, 1e-9) << model;
      }
  }
}

TEST(CameraModel, EquirectCentreLooksAtTargetAndRightIsPovrayRight) {
  CameraModel cam;  // eye 0, look_at +z, up +y: POV-Ray's default orientation
  Vec3 centre = ray_direction(cam, 64, 32, 32, 16);
  EXPECT_NEAR(centre.z, 1, 1e-12);
  Vec3 quarter = ray_direction(cam, 64, 32, 48, 16);  // three quarters across: longitude +90°
  EXPECT_NEAR(quarter.x, 1, 1e-12);
  Vec3 top = ray_direction(cam, 64, 32, 32, 0);
  EXPECT_NEAR(top.y, 1, 1e-12);
}

TEST(CameraModel, RightHandedRendererHasRightAtForwardCrossUp) {
  // A Blender camera looking along +X with +Z up sees −Y on its right (as Blender renders it).
  CameraModel cam;
  cam.look_at = {1, 0, 0};
  cam.up = {0, 0, 1};
  cam.right_handed = true;
  CameraBasis b = camera_basis(cam);
  EXPECT_NEAR(b.right.y, -1, 1e-12);
  EXPECT_NEAR(b.up.z, 1, 1e-12);
  EXPECT_NEAR(ray_direction(cam, 64, 32, 32, 16).x, 1, 1e-12);  // the centre
  EXPECT_NEAR(ray_direction(cam, 64, 32, 48, 16).y, -1, 1e-12);  // the right quarter
  EXPECT_NEAR(ray_direction(cam, 64, 32, 32, 0).z, 1, 1e-12);    // the top edge
  cam.model = "perspective";
  cam.fov_deg = 60;
  EXPECT_LT(ray_direction(cam, 40, 20, 39.5, 10).y, -0.4);  // the right edge looks towards −Y
  // The same camera in POV-Ray's convention is its mirror image.
  cam.right_handed = false;
  EXPECT_GT(ray_direction(cam, 40, 20, 39.5, 10).y, 0.4);
  // pixel_position inverts ray_direction either way round.
  for (bool rh : {false, true})
    for (std::string model : {"equirect", "cylindrical", "perspective"}) {
      CameraModel c = oblique_camera(model);
      c.right_handed = rh;
      auto p = pixel_position(c, 32, 16, ray_direction(c, 32, 16, 27.3, 5.1));
      ASSERT_TRUE(p) << model;
      EXPECT_NEAR(p->px, 27.3, 1e-9) << model << rh;
      EXPECT_NEAR(p->py, 5.1, 1e-9) << model << rh;
    }
}

TEST(CameraModel, ViewZBecomesTheDistanceAlongEachRay) {
  // A wall facing the camera at view-axis distance 2: every pixel's view Z is 2, and its ray
  // distance must put the surface point back on the wall; the "nothing hit" value passes.
  for (bool rh : {false, true}) {
    CameraModel cam = oblique_camera("perspective");
    cam.right_handed = rh;
    const int w = 12, h = 8;
    std::vector<float> z(w * h, 2.f);
    z[5] = 1e10f;
    std::vector<float> d = ray_distance_from_view_z(cam, w, h, z);
    const Vec3 f = camera_basis(cam).forward;
    for (int p = 0; p < w * h; ++p) {
      if (p == 5) {
        EXPECT_EQ(d[p], 1e10f);
        continue;
      }
      Vec3 x = cam.eye + ray_direction(cam, w, h, p % w + 0.5, p / w + 0.5) * d[p];
      EXPECT_NEAR(dot(x - cam.eye, f), 2, 1e-5) << p;
      EXPECT_GT(d[p], 2.f - 1e-6f);
    }
  }
  EXPECT_THROW(ray_distance_from_view_z(CameraModel{}, 4, 4, std::vector<float>(3)), Error);
}

TEST(CameraModel, RejectsDegenerateCameras) {
  CameraModel c;
  c.look_at = c.eye;
  EXPECT_THROW(validate_camera_model(c, "cam"), Error);
  c = CameraModel{};
  c.up = {0, 0, 2};  // parallel to the view direction
  EXPECT_THROW(validate_camera_model(c, "cam"), Error);
  c = CameraModel{};
  c.model = "fisheye";
  EXPECT_THROW(validate_camera_model(c, "cam"), Error);
  c = CameraModel{};
  c.model = "perspective";
  c.fov_deg = 180;
  EXPECT_THROW(validate_camera_model(c, "cam"), Error);
}

}  // namespace
}  // namespace plenillum
