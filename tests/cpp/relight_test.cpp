// Relighting from SH maps: an analytic Lambertian scene against its closed form (Funk–Hecke
// coefficients computed by independent 1-D quadrature), linearity and colour scaling, and the
// fold of many lights.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "relight/relight.h"
#include "sh/projection.h"
#include "sphere/direction.h"

namespace plenillum {
namespace {

constexpr double kPi = std::numbers::pi;

double legendre(int l, double x) {
  double p0 = 1, p1 = x;
  if (l == 0) return 1;
  for (int k = 2; k <= l; ++k) {
    double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  return p1;
}

// Â_l = 2π ∫_0^1 t P_l(t) dt by a fine midpoint rule (independent of the SH code).
double clamped_cosine_band(int l) {
  const int n = 200000;
  double s = 0;
  for (int i = 0; i < n; ++i) {
    double t = (i + 0.5) / n;
    s += t * legendre(l, t);
  }
  return 2 * kPi * s / n;
}

// The band-limited truth: Σ_{l≤L} Â_l (2l+1)/(4π) P_l(n·L) = max(0, n·L) truncated at L.
double truncated_clamped_cosine(double cos_angle, int L) {
  static std::vector<double> bands;
  while (int(bands.size()) <= L) bands.push_back(clamped_cosine_band(int(bands.size())));
  double s = 0;
  for (int l = 0; l <= L; ++l) s += bands[l] * (2 * l + 1) / (4 * kPi) * legendre(l, cos_angle);
  return s;
}

// One pixel per normal: Lambertian albedo ρ, radiance ρ/π·max(0, n·L) under a unit light.
struct LambertScene {
  std::vector<Vec3> normals;
  std::array<float, 3> albedo{0.8f, 0.5f, 0.2f};
};

CoefficientMaps encode_scene(const LambertScene& scene, const SphereGrid& grid, int lmax) {
  Projector p = make_projector(grid, {lmax, FitMethod::quadrature});
  CoefficientMaps maps(int(scene.normals.size()), 1, lmax);
  Eigen::VectorXd s(grid.size());
  for (size_t px = 0; px < scene.normals.size(); ++px)
    for (int c = 0; c < 3; ++c) {
      for (int i = 0; i < grid.size(); ++i)
        s(i) = scene.albedo[c] / kPi * std::max(0.0, dot(scene.normals[px], grid.direction(i)));
      Eigen::VectorXd coeff = p.matrix * s;
      for (int k = 0; k < maps.count(); ++k) maps.map(c, k)[px] = float(coeff(k));
    }
  return maps;
}

LambertScene random_scene(int n) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(0, 1);
  LambertScene s;
  for (int i = 0; i < n; ++i)
    s.normals.push_back(direction_from_angles(std::acos(2 * u(rng) - 1), 2 * kPi * u(rng)));
  return s;
}

TEST(Relight, LambertianSceneMatchesTruncatedClosedForm) {
  const int L = 6;
  SphereGrid grid({32, 64, GridLayout::gauss_legendre});  // exact far beyond L: tiny aliasing
  LambertScene scene = random_scene(64);
  CoefficientMaps maps = encode_scene(scene, grid, L);
  Light light;
  light.direction = normalize(Vec3{0.31, 0.77, -0.55});  // not a grid direction
  light.color = {1.0f, 0.5f, 2.0f};
  light.intensity = 1.5;
  Image out = relight(maps, std::vector<Light>{light});
  double worst_truncated = 0, worst_true = 0;
  for (int px = 0; px < out.width; ++px) {
    double cosang = dot(scene.normals[px], light.direction);
    for (int c = 0; c < 3; ++c) {
      double scale = scene.albedo[c] / kPi * light.color[c] * light.intensity;
      worst_truncated = std::max(worst_truncated,
                                 std::abs(out.at(px, 0, c) - scale * truncated_clamped_cosine(cosang, L)));
      worst_true = std::max(worst_true, std::abs(out.at(px, 0, c) - scale * std::max(0.0, cosang)));
    }
  }
  EXPECT_LT(worst_truncated, 2e-4);  // float maps and aliasing of bands > 31
  EXPECT_LT(worst_true, 0.05);       // the price of truncating at l_max 6
  EXPECT_GT(worst_true, 1e-3);       // ... which is real: the clamp is not band-limited
}

TEST(Relight, TwoLightsAreTheSumOfOneAndTheOther) {
  SphereGrid grid({10, 20});
  LambertScene scene = random_scene(32);
  CoefficientMaps maps = encode_scene(scene, grid, 4);
  Light a, b;
  a.direction = normalize(Vec3{1, 1, 0});
  a.color = {0.2f, 0.3f, 1.0f};
  b.direction = normalize(Vec3{-0.3, 0.2, 1});
  b.color = {1.0f, 0.9f, 0.1f};
  b.intensity = 2.5;
  Image both = relight(maps, std::vector<Light>{a, b});
  Image ia = relight(maps, std::vector<Light>{a}), ib = relight(maps, std::vector<Light>{b});
  for (size_t i = 0; i < both.pixels.size(); ++i)
    EXPECT_NEAR(both.pixels[i], ia.pixels[i] + ib.pixels[i], 1e-5);
  Light a2 = a;
  a2.intensity = 3;
  Image ia2 = relight(maps, std::vector<Light>{a2});
  for (size_t i = 0; i < ia.pixels.size(); ++i) EXPECT_NEAR(ia2.pixels[i], 3 * ia.pixels[i], 1e-5);
}

TEST(Relight, FoldRejectsLightsItCannotFold) {
  Light p;
  p.type = LightType::point;
  EXPECT_THROW(fold_directional_lights(std::vector<Light>{p}, 2), std::exception);
}

}  // namespace
}  // namespace plenillum
