// Positional, spot, projector, area and environment lights against closed forms, the lights
// JSON, the depth section of a .pif, and the clear error when depth is missing.
//
// The analytic scene: an equirect camera at the origin inside a sphere of radius R (depth = R
// everywhere), every pixel's transport band-limited, f_p(V) = a_p + b_p·(n_p·V) with n_p facing
// the eye, so its SH coefficients are exact (c_00 = 2√π·a, c_1m = (4π/3)·b·Y_1m(n)) and the relit
// value under a light from direction L at distance d is (radiance·falloff)·(a + b·n·L), computed
// here directly from the geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "camera/camera_model.h"
#include "container/pif.h"
#include "image/image_io.h"
#include "relight/environment.h"
#include "relight/scene_relight.h"
#include "util/error.h"

namespace plenillum {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
constexpr double kPi = std::numbers::pi;
constexpr int W = 16, H = 8;
constexpr double R = 3;

struct Sphere {
  CoefficientMaps maps{W, H, 2};
  std::vector<float> depth = std::vector<float>(W * H, float(R));
  CameraModel camera;
  std::vector<Vec3> ray, normal;
  std::vector<double> a, b;
  SurfacePoints points;

  Sphere() {
    ShBasis basis(2);
    std::vector<double> y(basis.count());
    for (int p = 0; p < W * H; ++p) {
      Vec3 r = ray_direction(camera, W, H, p % W + 0.5, p / W + 0.5);
      ray.push_back(r);
      normal.push_back(r * -1.0);
      a.push_back(0.1 + 0.02 * (p % 5));
      b.push_back(0.4 + 0.05 * (p % 3));
      basis.eval(normal.back(), y.data());
      for (int c = 0; c < 3; ++c) {
        maps.map(c, 0)[p] = float(2 * std::sqrt(kPi) * a[p]);
        for (int k = 1; k < 4; ++k) maps.map(c, k)[p] = float(4 * kPi / 3 * b[p] * y[k]);
      }
    }
    points = surface_points(camera, povray_frame(), W, H, depth);
  }
  double response(int p, Vec3 towards_light) const {
    return a[p] + b[p] * dot(normal[p], normalize(towards_light));
  }
  Vec3 surface(int p) const { return ray[p] * R; }
};

std::vector<Light> lights_of(const std::string& text, const fs::path& base = {}) {
  return parse_lights(json::parse(text), povray_frame(), "test", base);
}

TEST(PositionalLights, SurfacePointsAreEyePlusRayTimesDepth) {
  Sphere s;
  for (int p = 0; p < W * H; p += 7) {
    Vec3 x = s.surface(p);
    EXPECT_NEAR(s.points.xyz[p * 3 + 0], x.x, 1e-5);
    EXPECT_NEAR(s.points.xyz[p * 3 + 1], x.y, 1e-5);
    EXPECT_NEAR(s.points.xyz[p * 3 + 2], x.z, 1e-5);
  }
}

TEST(PositionalLights, PointLightFromTheSurfacePointWithInverseSquareFalloff) {
  Sphere s;
  Vec3 light{0.7, 1.1, -0.4};
  auto lights = lights_of(R"([{"type": "point", "position": [0.7, 1.1, -0.4],
                               "color": [1, 0.5, 0.25], "intensity": 2}])");
  Image out = relight_scene(s.maps, lights, &s.points, "test");
  for (int p = 0; p < W * H; ++p) {
    Vec3 to = light - s.surface(p);
    double expected = 2 * s.response(p, to) / dot(to, to);
    EXPECT_NEAR(out.pixels[p * 3 + 0], expected, 1e-4 * (1 + expected)) << "pixel " << p;
    EXPECT_NEAR(out.pixels[p * 3 + 2], 0.25 * expected, 1e-4 * (1 + expected));
  }
}

TEST(PositionalLights, FalloffNoneAndPovrayFade) {
  Sphere s;
  Vec3 light{-1, 0.5, 1};
  auto none = lights_of(R"([{"type": "point", "position": [-1, 0.5, 1], "falloff": "none"}])");
  auto fade = lights_of(R"([{"type": "point", "position": [-1, 0.5, 1], "falloff": "povray_fade",
                             "fade_distance": 2, "fade_power": 3}])");
  Image a = relight_scene(s.maps, none, &s.points, "test");
  Image b = relight_scene(s.maps, fade, &s.points, "test");
  for (int p = 0; p < W * H; p += 3) {
    Vec3 to = light - s.surface(p);
    double f = s.response(p, to), d = length(to);
    EXPECT_NEAR(a.pixels[p * 3], f, 1e-4);
    EXPECT_NEAR(b.pixels[p * 3], f * 2 / (1 + std::pow(d / 2, 3)), 1e-4);
  }
}

// POV-Ray's spotlight: cubic in cos between cos(falloff) and cos(radius), times cos^tightness.
double povray_spot(double cos_angle, double radius_deg, double falloff_deg, double tightness) {
  if (cos_angle <= 0) return 0;
  double att = std::pow(cos_angle, tightness);
  double lo = std::cos(falloff_deg * kPi / 180), hi = std::cos(radius_deg * kPi / 180);
  if (cos_angle >= hi) return att;
  if (cos_angle < lo) return 0;
  double t = (cos_angle - lo) / (hi - lo);
  return att * (3 - 2 * t) * t * t;
}

TEST(PositionalLights, SpotConeAndBlendFollowPovray) {
  Sphere s;
  Vec3 pos{0, 0.5, 0}, at{1, -1, 2};
  auto lights = lights_of(R"([{"type": "spot", "position": [0, 0.5, 0], "point_at": [1, -1, 2],
                               "cone_angle": 40, "blend": 0.5, "tightness": 3}])");
  Image out = relight_scene(s.maps, lights, &s.points, "test");
  Vec3 axis = normalize(at - pos);
  int lit = 0, dark = 0;
  for (int p = 0; p < W * H; ++p) {
    Vec3 to = pos - s.surface(p);
    double cone = povray_spot(dot(normalize(to) * -1.0, axis), 20, 40, 3);
    double expected = s.response(p, to) / dot(to, to) * cone;
    EXPECT_NEAR(out.pixels[p * 3 + 1], expected, 2e-4 * (1 + expected)) << "pixel " << p;
    (cone > 0 ? lit : dark)++;
  }
  EXPECT_GT(lit, 3);
  EXPECT_GT(dark, 10);
}

TEST(PositionalLights, ProjectorCastsItsSlideWithinItsFieldOfView) {
  Sphere s;
  fs::path dir = fs::temp_directory_path() / "plenillum_projector_test";
  fs::create_directories(dir);
  Image slide(8, 4, 3);  // left half red, right half blue
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) slide.at(x, y, x < 4 ? 0 : 2) = 1;
  write_image(dir / "slide.exr", slide);
  auto lights = lights_of(R"([{"type": "projector", "position": [0, 0, 0], "axis": [0, 0, 1],
                               "image": "slide.exr", "fov": 90, "falloff": "none"}])", dir);
  Image out = relight_scene(s.maps, lights, &s.points, "test");
  int red = 0, blue = 0;
  for (int p = 0; p < W * H; ++p) {
    Vec3 x = s.surface(p);
    double u = x.x / x.z, v = x.y / (x.z * 0.5);  // tan(45°) = 1 across, half that up
    bool inside = x.z > 0 && std::abs(u) < 0.95 && std::abs(v) < 0.95;
    bool outside = x.z <= 0 || std::abs(u) > 1.05 || std::abs(v) > 1.05;
    double f = s.response(p, x * -1.0);
    if (outside) {
      EXPECT_EQ(out.pixels[p * 3] + out.pixels[p * 3 + 2], 0.f) << "pixel " << p;
    } else if (inside && std::abs(u) > 0.3) {  // clear of the seam's bilinear blend
      int lit = u < 0 ? 0 : 2;  // +x is the slide's right (right = up × axis)
      EXPECT_NEAR(out.pixels[p * 3 + lit], f, 1e-4) << "pixel " << p;
      EXPECT_NEAR(out.pixels[p * 3 + 2 - lit], 0, 1e-6) << "pixel " << p;
      (lit == 0 ? red : blue)++;
    }
  }
  EXPECT_GT(red, 0);
  EXPECT_GT(blue, 0);
  fs::remove_all(dir);
}

TEST(PositionalLights, AreaLightIsTheMeanOfItsStratifiedSamples) {
  Sphere s;
  auto lights = lights_of(R"([{"type": "area", "position": [0.5, 1, 0.2], "axis1": [1, 0, 0],
                               "axis2": [0, 0, 0.5], "samples": 9, "intensity": 3}])");
  auto samples = area_light_samples(lights[0]);
  ASSERT_EQ(samples.size(), 9u);
  for (int i = 0; i < 3; ++i)  // one sample per 3 × 3 stratum
    for (int j = 0; j < 3; ++j) {
      Vec3 q = samples[size_t(j * 3 + i)] - Vec3{0.5, 1, 0.2};
      EXPECT_GE(q.x + 0.5, i / 3.0);
      EXPECT_LE(q.x + 0.5, (i + 1) / 3.0);
      EXPECT_GE(q.z / 0.5 + 0.5, j / 3.0);
      EXPECT_LE(q.z / 0.5 + 0.5, (j + 1) / 3.0);
      EXPECT_NEAR(q.y, 0, 1e-12);
    }
  Image out = relight_scene(s.maps, lights, &s.points, "test");
  for (int p = 0; p < W * H; p += 5) {
    double expected = 0;
    for (Vec3 q : samples) {
      Vec3 to = q - s.surface(p);
      expected += 3.0 / 9 * s.response(p, to) / dot(to, to);
    }
    EXPECT_NEAR(out.pixels[p * 3], expected, 1e-4 * (1 + expected));
  }
  auto disk = lights_of(R"([{"type": "area", "shape": "disk", "position": [0, 2, 0],
                             "normal": [0, -1, 0], "radius": 0.5, "samples": 16}])");
  for (Vec3 q : area_light_samples(disk[0])) {
    EXPECT_LE(std::hypot(q.x, q.z), 0.5 + 1e-9);
    EXPECT_NEAR(q.y, 2, 1e-12);
  }
}

// A point light with a radius r lights like the disc of radius r facing each shading point
// (Cycles' point Radius, POV-Ray's circular orient area light): its samples project onto that
// disc uniformly along any direction, and relit, they give the disc's closed form
// 2(1 − d/√(d² + r²))/r² in place of 1/d² (checked where that differs from 1/d² by 0.3-1.4 %).
TEST(PositionalLights, PointLightWithARadiusIsTheDiscFacingEachPoint) {
  auto many = lights_of(R"([{"type": "point", "position": [0.2, 0.4, -0.1], "radius": 0.4,
                             "samples": 4096}])");
  const Vec3 c{0.2, 0.4, -0.1};
  const std::vector<Vec3> q = sphere_light_samples(many[0]);
  ASSERT_EQ(q.size(), 4096u);
  for (Vec3 x : q) EXPECT_LE(length(x - c), 0.4 + 1e-9);
  for (Vec3 u : {Vec3{0, 1, 0}, normalize(Vec3{1, -2, 0.5}), normalize(Vec3{-0.3, 0.1, 1})})
    for (double t : {0.1, 0.25, 0.5, 0.75, 0.9}) {
      int inside = 0;
      for (Vec3 x : q) {
        const Vec3 v = x - c, across = v - u * dot(v, u);
        inside += dot(across, across) <= t * 0.16;
      }
      EXPECT_NEAR(inside / 4096.0, t, 0.02) << "share within √t of the radius, t = " << t;
    }

  Sphere s;
  auto lights = lights_of(R"([{"type": "point", "position": [0.5, 1.1, -0.4], "radius": 0.3,
                               "samples": 4096, "intensity": 2}])");
  const Vec3 light{0.5, 1.1, -0.4};
  Image out = relight_scene(s.maps, lights, &s.points, "test");
  double smallest_gap = 1;
  for (int p = 0; p < W * H; ++p) {
    const Vec3 to = light - s.surface(p);
    const double d2 = dot(to, to), r2 = 0.09;
    const double disc = 2 * (1 - std::sqrt(d2) / std::sqrt(d2 + r2)) / r2;
    const double expected = 2 * s.response(p, to) * disc;
    EXPECT_NEAR(out.pixels[p * 3], expected, 2e-3 * expected) << "pixel " << p;
    smallest_gap = std::min(smallest_gap, 1 - disc * d2);
  }
  EXPECT_GT(smallest_gap, 3e-3);  // the disc is told from a point light
}

TEST(PositionalLights, OneSidedAreaLightIsLambertianAndDarkBehind) {
  Sphere s;
  // A 1 × 0.5 rectangle at the centre facing +y (axis1 × axis2 = x × −z = +y), then flipped.
  auto up = lights_of(R"([{"type": "area", "position": [0, 0, 0], "axis1": [1, 0, 0],
                           "axis2": [0, 0, -0.5], "samples": 9, "intensity": 2,
                           "one_sided": true}])");
  auto down = lights_of(R"([{"type": "area", "position": [0, 0, 0], "axis1": [1, 0, 0],
                             "axis2": [0, 0, 0.5], "samples": 9, "intensity": 2,
                             "one_sided": true}])");
  ASSERT_NEAR(up[0].axis.y, 1, 1e-12);
  Image a = relight_scene(s.maps, up, &s.points, "test");
  Image b = relight_scene(s.maps, down, &s.points, "test");
  // cos at the light between its normal and the way to the surface point, zero behind.
  auto expected = [&](const Light& l, int p) {
    double sum = 0;
    for (Vec3 q : area_light_samples(l)) {
      Vec3 to = q - s.surface(p);
      double c = -dot(normalize(to), l.axis);
      if (c > 0) sum += 2.0 / 9 * s.response(p, to) / dot(to, to) * c;
    }
    return sum;
  };
  for (int p = 0; p < W * H; ++p) {
    double expected_up = expected(up[0], p), expected_down = expected(down[0], p);
    EXPECT_NEAR(a.pixels[p * 3], expected_up, 1e-4 * (1 + expected_up)) << p;
    EXPECT_NEAR(b.pixels[p * 3], expected_down, 1e-4 * (1 + expected_down)) << p;
  }
  auto ellipse = lights_of(R"([{"type": "area", "shape": "ellipse", "position": [0, 2, 0],
                                "axis1": [1, 0, 0], "axis2": [0, 0, 0.5], "samples": 25}])");
  for (Vec3 q : area_light_samples(ellipse[0])) {  // inside the ellipse of semi-axes ½ and ¼
    EXPECT_LE(std::pow(q.x / 0.5, 2) + std::pow(q.z / 0.25, 2), 1 + 1e-9);
    EXPECT_NEAR(q.y, 2, 1e-12);
  }
}

TEST(EnvironmentLight, BlenderFrameImagesAreBlenderWorldTextures) {
  // One bright pixel at a Blender world texture's centre lights from Blender +X, one at its
  // right quarter from −Y, one at its top from +Z; a scalar rotation turns about Blender's Z.
  fs::path dir = fs::temp_directory_path() / "plenillum_env_blender_test";
  fs::create_directories(dir);
  struct Case {
    int x, y;
    Vec3 blender;
  };
  for (Case c : {Case{32, 16, {1, 0, 0}}, Case{48, 16, {0, -1, 0}}, Case{32, 0, {0, 0, 1}}}) {
    Image img(64, 32, 3);
    img.at(c.x, c.y, 0) = 1;
    write_image(dir / "dot.exr", img);
    auto l = parse_lights(json::parse(R"([{"type": "environment", "image": "dot.exr"}])"),
                          blender_frame(), "test", dir);
    auto d = environment_as_directional(l[0]);
    ASSERT_EQ(d.size(), 1u);
    Vec3 want = blender_frame().to_core(c.blender);
    EXPECT_GT(dot(d[0].direction, want), 0.99) << c.x << "," << c.y;
  }
  Image img(64, 32, 3);
  img.at(32, 16, 0) = 1;  // towards +X; turned 90° about Z: towards +Y
  write_image(dir / "dot.exr", img);
  auto l = parse_lights(
      json::parse(R"([{"type": "environment", "image": "dot.exr", "rotation": 90}])"),
      blender_frame(), "test", dir);
  EXPECT_GT(dot(environment_as_directional(l[0])[0].direction,
                blender_frame().to_core({0, 1, 0})), 0.99);
  auto m = parse_lights(json::parse(R"([{"type": "environment", "image": "dot.exr",
                                         "rotation": [[0, -1, 0], [1, 0, 0], [0, 0, 1]]}])"),
                        blender_frame(), "test", dir);
  EXPECT_GT(dot(environment_as_directional(m[0])[0].direction,
                blender_frame().to_core({0, 1, 0})), 0.99);
  EXPECT_THROW(parse_lights(json::parse(R"([{"type": "environment", "image": "dot.exr",
                                             "rotation": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}])"),
                            blender_frame(), "test", dir),
               Error);  // a reflection is no rotation
  fs::remove_all(dir);
}

TEST(EnvironmentLight, ConstantAndRotatedHemisphereAgainstClosedForms) {
  Sphere s;
  fs::path dir = fs::temp_directory_path() / "plenillum_env_test";
  fs::create_directories(dir);
  Image env(64, 32, 3);
  for (size_t i = 0; i < env.pixels.size(); ++i) env.pixels[i] = 0.5f;
  write_image(dir / "const.exr", env);
  Image top(64, 32, 3);  // the upper hemisphere (β > 0), unit radiance
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 64; ++x)
      for (int c = 0; c < 3; ++c) top.at(x, y, c) = 1;
  write_image(dir / "top.exr", top);
  auto constant = lights_of(R"([{"type": "environment", "image": "const.exr"}])", dir);
  auto rotated = lights_of(R"([{"type": "environment", "image": "top.exr",
                                "rotation": [90, 0, 0]}])", dir);
  Image a = relight_scene(s.maps, constant, nullptr, "test");  // needs no depth
  Image b = relight_scene(s.maps, rotated, nullptr, "test");
  for (int p = 0; p < W * H; ++p) {
    EXPECT_NEAR(a.pixels[p * 3], 0.5 * 4 * kPi * s.a[p], 1e-4) << "pixel " << p;
    // ∫_H (a + b n·V) dΩ = 2π a + π b (n·h); rotate x by 90° takes +y to +z.
    double expected = 2 * kPi * s.a[p] + kPi * s.b[p] * s.normal[p].z;
    EXPECT_NEAR(b.pixels[p * 3], expected, 3e-3 * (1 + std::abs(expected))) << "pixel " << p;
  }
  // The same integral as parallel lights (what the POV-Ray reference renders).
  auto parallel = environment_as_directional(rotated[0]);
  Image c = relight_scene(s.maps, parallel, nullptr, "test");
  for (int p = 0; p < W * H; ++p) EXPECT_NEAR(c.pixels[p * 3], b.pixels[p * 3], 1e-4);
  fs::remove_all(dir);
}

TEST(PositionalLights, WithoutDepthTheErrorSaysWhyDepthIsNeeded) {
  Sphere s;
  auto lights = lights_of(R"([{"type": "directional", "direction": [0, 1, 0]},
                              {"type": "spot", "position": [0, 1, 0], "axis": [0, -1, 0]}])");
  try {
    relight_scene(s.maps, lights, nullptr, "scene.pif");
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("light 1 is a spot light, which needs depth"), std::string::npos) << m;
    EXPECT_NE(m.find("--depth"), std::string::npos) << m;
  }
  EXPECT_THROW(surface_points_from_meta(json::object(), W, H, {}, "scene.pif"), Error);
}

TEST(LightsJson, ErrorsNameTheLightAndTheField) {
  auto expect_error = [](const std::string& text, const std::string& needle) {
    try {
      lights_of(text);
      FAIL() << "expected an Error for " << text;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error(R"([{"type": "point"}])", "light 0: field \"position\" is missing");
  expect_error(R"([{"type": "spot", "position": [0, 1, 0]}])", "point_at");
  expect_error(R"([{"type": "point", "position": [0, 1, 0], "falloff": "cubic"}])",
               "unknown falloff 'cubic'");
  expect_error(R"([{"type": "projector", "position": [0, 1, 0], "axis": [0, -1, 0]}])",
               "field \"image\"");
  expect_error(R"([{"type": "area", "position": [0, 1, 0], "axis1": [1, 0, 0],
                    "axis2": [2, 0, 0]}])", "span a rectangle");
  expect_error(R"([{"type": "spot", "position": [0, 1, 0], "axis": [0, -1, 0],
                    "cone_angle": 120}])", "cone_angle");
  expect_error(R"([{"type": "environment"}])", "field \"image\"");
}

TEST(PifDepth, TheDepthSectionRoundTripsAndIsChecked) {
  Sphere s;
  fs::path file = fs::temp_directory_path() / "plenillum_depth_test.pif";
  PifWriteOptions options;
  options.tile_size = 8;
  for (int p = 0; p < W * H; ++p) s.depth[p] = 1.5f + 0.001f * p;
  options.depth = s.depth;
  write_pif(file, s.maps, json{{"camera", {{"model", "equirect"}}}}, options);
  PifContents back = read_pif(file);
  ASSERT_EQ(back.depth.size(), s.depth.size());
  // depth_log16: within half a log step of the range [1.5, 1.5 + 0.001·(W·H − 1)].
  const double step = std::log(double(s.depth.back()) / s.depth.front()) / 65534;
  for (size_t i = 0; i < s.depth.size(); ++i)
    EXPECT_LE(std::abs(std::log(double(back.depth[i]) / s.depth[i])), 0.51 * step) << i;
  EXPECT_EQ(back.header.codec_params["sections"], json::array({"depth_log16"}));
  options.depth.resize(3);
  EXPECT_THROW(write_pif(file, s.maps, json::object(), options), Error);
  write_pif(file, s.maps, json::object(), PifWriteOptions{});
  EXPECT_TRUE(read_pif(file).depth.empty());
  fs::remove(file);
}

}  // namespace
}  // namespace plenillum
