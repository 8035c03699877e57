// Sphere grid: direction ↔ angles, quadrature weights exact to each layout's degree, and the
// l_max each grid supports.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sphere/direction.h"
#include "sphere/grid.h"
#include "sphere/world_frame.h"
#include "util/error.h"

namespace plenillum {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Direction, SeedFormulaAndInverse) {
  Vec3 v = direction_from_angles(kPi / 2, 0);
  EXPECT_NEAR(v.x, 1, 1e-15);
  EXPECT_NEAR(direction_from_angles(0, 1.0).y, 1, 1e-15);
  EXPECT_NEAR(direction_from_angles(kPi / 2, kPi / 2).z, 1, 1e-15);
  for (double t : {0.1, 1.0, 2.5})
    for (double p : {0.2, 3.0, 6.0}) {
      SphericalAngles a = angles_from_direction(direction_from_angles(t, p) * 3.0);
      EXPECT_NEAR(a.theta, t, 1e-12);
      EXPECT_NEAR(a.phi, p, 1e-12);
    }
}

// Σ_rows w_i cos^k θ_i against ∫_{-1}^{1} x^k dx, for every k the rule claims to be exact for.
double max_moment_error(const SphereGrid& grid, int degree) {
  double worst = 0;
  for (int k = 0; k <= degree; ++k) {
    double sum = 0;
    for (int i = 0; i < grid.size(); ++i) sum += grid.weight(i) * std::pow(grid.direction(i).y, k);
    double exact = 2 * kPi * (k % 2 ? 0.0 : 2.0 / (k + 1));
    worst = std::max(worst, std::abs(sum - exact));
  }
  return worst;
}

TEST(SphereGrid, RowRulesAreExactToTheirDegree) {
  for (GridLayout layout : {GridLayout::gauss_legendre, GridLayout::fejer,
                            GridLayout::clenshaw_curtis, GridLayout::driscoll_healy}) {
    for (int n : {4, 9, 16, 33}) {
      SphereGrid grid({n, 8, layout});
      EXPECT_LT(max_moment_error(grid, grid.exact_row_degree()), 1e-12)
          << to_string(layout) << " n=" << n;
    }
  }
}

TEST(SphereGrid, PlainSinThetaRuleIsWorseThanFejer) {
  // The naive sinθ·Δθ·Δφ weights on the same cell-centred rows: what the exact rule replaces.
  SphereGrid grid({20, 40, GridLayout::fejer});
  double naive = 0, fejer = 0;
  for (int i = 0; i < grid.size(); ++i) {
    double t = grid.theta(i / grid.n_phi());
    double y2 = std::pow(std::cos(t), 2);
    naive += std::sin(t) * (kPi / 20) * (2 * kPi / 40) * y2;
    fejer += grid.weight(i) * y2;
  }
  EXPECT_GT(std::abs(naive - 4 * kPi / 3), 1e-3);
  EXPECT_LT(std::abs(fejer - 4 * kPi / 3), 1e-13);
}

TEST(SphereGrid, SupportedLmax) {
  EXPECT_EQ(SphereGrid({10, 20, GridLayout::gauss_legendre}).max_exact_lmax(), 9);
  EXPECT_EQ(SphereGrid({10, 20, GridLayout::fejer}).max_exact_lmax(), 4);
  EXPECT_EQ(SphereGrid({10, 20, GridLayout::clenshaw_curtis}).max_exact_lmax(), 4);
  EXPECT_EQ(SphereGrid({10, 8, GridLayout::gauss_legendre}).max_exact_lmax(), 3);
  EXPECT_EQ(SphereGrid({10, 20, GridLayout::upper_hemisphere}).max_exact_lmax(), -1);
  EXPECT_EQ(SphereGrid({10, 20, GridLayout::fejer}).max_lsq_lmax(), 9);
}

TEST(SphereGrid, RefusesImpossibleSizes) {
  EXPECT_THROW(SphereGrid({0, 20}), Error);
  EXPECT_THROW(SphereGrid({10, -1}), Error);
  EXPECT_THROW(SphereGrid({1, 4, GridLayout::clenshaw_curtis}), Error);
  EXPECT_THROW(parse_grid_layout("hexagonal", "--layout"), Error);
}

TEST(WorldFrame, BlenderZUpMapsToCoreYUp) {
  WorldFrame b = blender_frame();
  Vec3 up = b.to_core({0, 0, 1});
  EXPECT_EQ(up.y, 1);
  Vec3 back = b.from_core(b.to_core({0.3, -0.4, 0.5}));
  EXPECT_NEAR(back.x, 0.3, 1e-15);
  EXPECT_NEAR(back.y, -0.4, 1e-15);
  EXPECT_NEAR(back.z, 0.5, 1e-15);
  Vec3 px = povray_frame().to_core({1, 0, 0});
  EXPECT_EQ(px.x, 1);
}

}  // namespace
}  // namespace plenillum
