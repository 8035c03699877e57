// Raw-sample interpolation weights: partition of unity, exact reproduction at grid directions,
// continuity across the poles and φ = 0, and convergence order nearest < bilinear < bicubic.
#include <gtest/gtest.h>

#include <numbers>
#include <numeric>

#include "relight/interpolate.h"

namespace plenillum {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Interpolate, WeightsSumToOneAndHitGridDirectionsExactly) {
  SphereGrid grid({10, 20});
  for (Interp m : {Interp::nearest, Interp::bilinear, Interp::bicubic}) {
    for (Vec3 d : {Vec3{0.3, 0.9, 0.1}, Vec3{0, 1, 0}, Vec3{0, -1, 0.01}, Vec3{1, 0, -0.001}}) {
      auto w = interpolation_weights(grid, normalize(d), m);
      EXPECT_NEAR(std::accumulate(w.begin(), w.end(), 0.0), 1.0, 1e-12) << to_string(m);
    }
    for (int i : {0, 37, 199}) {
      auto w = interpolation_weights(grid, grid.direction(i), m);
      EXPECT_NEAR(w[i], 1.0, 1e-9) << to_string(m) << " sample " << i;
    }
  }
}

// Interpolates a smooth function and returns the worst error over off-grid directions.
double worst_error(const SphereGrid& grid, Interp m) {
  auto f = [](Vec3 d) { return std::exp(0.8 * d.x - 0.5 * d.y + 0.3 * d.z); };
  double worst = 0;
  for (int t = 1; t < 40; ++t)
    for (int p = 0; p < 40; ++p) {
      Vec3 d = direction_from_angles(kPi * t / 40.0, 2 * kPi * (p + 0.37) / 40);
      auto w = interpolation_weights(grid, d, m);
      double v = 0;
      for (int i = 0; i < grid.size(); ++i) v += w[i] * f(grid.direction(i));
      worst = std::max(worst, std::abs(v - f(d)));
    }
  return worst;
}

TEST(Interpolate, HigherOrderIsMoreAccurateOnSmoothFunctions) {
  SphereGrid grid({24, 48, GridLayout::fejer});
  double e0 = worst_error(grid, Interp::nearest), e1 = worst_error(grid, Interp::bilinear),
         e3 = worst_error(grid, Interp::bicubic);
  EXPECT_LT(e1, e0 / 3);
  EXPECT_LT(e3, e1 / 2);
  EXPECT_LT(e3, 5e-3);
}

}  // namespace
}  // namespace plenillum
