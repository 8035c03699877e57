// SH projection: band-limited round trips by quadrature and least squares on every layout,
// refusal of unsupported orders (naming the largest supported), and regularised fits.
#include <gtest/gtest.h>

#include <random>

#include "sh/basis.h"
#include "sh/projection.h"
#include "util/error.h"

namespace plenillum {
namespace {

Eigen::VectorXd random_coefficients(int lmax, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n;
  Eigen::VectorXd c(sh_count(lmax));
  for (int k = 0; k < c.size(); ++k) c(k) = n(rng);
  return c;
}

double round_trip_error(const SphereGrid& grid, const FitOptions& opt) {
  Eigen::VectorXd c = random_coefficients(opt.lmax, 5);
  Eigen::VectorXd samples = design_matrix(grid, opt.lmax) * c;
  Projector p = make_projector(grid, opt);
  return (p.matrix * samples - c).cwiseAbs().maxCoeff();
}

TEST(Projection, QuadratureRoundTripIsExactOnEveryLayout) {
  for (GridSpec spec : {GridSpec{10, 20, GridLayout::gauss_legendre},
                        GridSpec{19, 19, GridLayout::fejer},
                        GridSpec{19, 19, GridLayout::clenshaw_curtis},
                        GridSpec{20, 19, GridLayout::driscoll_healy}}) {
    SphereGrid grid(spec);
    int L = grid.max_exact_lmax();
    ASSERT_GE(L, 9) << to_string(spec.layout);
    EXPECT_LT(round_trip_error(grid, {L, FitMethod::quadrature}), 1e-12) << to_string(spec.layout);
  }
}

TEST(Projection, HighOrderQuadratureRoundTrip) {
  SphereGrid grid({49, 97, GridLayout::gauss_legendre});
  EXPECT_LT(round_trip_error(grid, {48, FitMethod::quadrature}), 1e-11);
}

TEST(Projection, LeastSquaresRoundTripBeyondTheQuadratureLimit) {
  SphereGrid grid({10, 20, GridLayout::fejer});  // quadrature exact only to l_max 4
  FitOptions opt{8, FitMethod::least_squares};
  Projector p = make_projector(grid, opt);
  EXPECT_GT(p.design_condition, 1.0);
  EXPECT_LT(round_trip_error(grid, opt), 1e-9);
}

// The fit solves the basis matrix by QR, so a band-limited round trip loses about ε·cond(Y);
// the normal equations YᵀY it used to solve lose ε·cond(Y)², which at cond(Y) ≥ 1e4 is ≥ 1e-8.
TEST(Projection, LeastSquaresKeepsAccuracyOnAnIllConditionedGrid) {
  for (int n_theta = 4; n_theta <= 12; ++n_theta) {
    SphereGrid grid({n_theta, 2 * n_theta, GridLayout::upper_hemisphere});
    for (int lmax = 1; lmax <= grid.max_lsq_lmax(); ++lmax) {
      FitOptions opt{lmax, FitMethod::least_squares};
      Projector p;
      try {
        p = make_projector(grid, opt);
      } catch (const Error&) {
        continue;  // refused: condition ≥ 1e6
      }
      if (p.design_condition < 1e4) continue;
      EXPECT_EQ(p.condition_number, p.design_condition);
      EXPECT_LT(round_trip_error(grid, opt), 1e-14 * p.design_condition * 100)
          << n_theta << " rows, l_max " << lmax << ", condition " << p.design_condition;
      EXPECT_LT(round_trip_error(grid, opt), 1e-9);
      return;
    }
  }
  FAIL() << "no hemisphere grid gave an accepted fit with condition in [1e4, 1e6)";
}

TEST(Projection, RefusesUnsupportedOrderNamingTheLimit) {
  SphereGrid grid({10, 20, GridLayout::fejer});
  try {
    make_projector(grid, {6, FitMethod::quadrature});
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("up to l_max 4"), std::string::npos) << e.what();
  }
  try {
    make_projector(grid, {12, FitMethod::least_squares});
    FAIL() << "expected an Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("up to l_max 9"), std::string::npos) << e.what();
  }
}

TEST(Projection, QuadratureRefusesHemisphere) {
  SphereGrid grid({8, 16, GridLayout::upper_hemisphere});
  EXPECT_THROW(make_projector(grid, {2, FitMethod::quadrature}), Error);
}

TEST(Projection, RegularisationBoundsAHemisphereFit) {
  SphereGrid grid({8, 16, GridLayout::upper_hemisphere});
  Eigen::VectorXd samples = Eigen::VectorXd::Ones(grid.size());  // constant radiance
  FitOptions plain{6, FitMethod::least_squares};
  FitOptions reg{6, FitMethod::least_squares, Regularizer::laplace_beltrami, 1e-3};
  Projector p_reg = make_projector(grid, reg);
  EXPECT_LT(p_reg.condition_number, 1e8);
  // The regularised fit stays bounded and reproduces the samples it saw.
  Eigen::VectorXd c = p_reg.matrix * samples;
  EXPECT_LT(c.cwiseAbs().maxCoeff(), 10.0);
  Eigen::VectorXd fitted = design_matrix(grid, 6) * c;
  EXPECT_LT((fitted - samples).cwiseAbs().maxCoeff(), 0.05);
  // Without it the same order is either refused or far worse conditioned.
  try {
    Projector p = make_projector(grid, plain);
    EXPECT_GT(p.condition_number, 100 * p_reg.condition_number);
  } catch (const Error&) {
  }
}

}  // namespace
}  // namespace plenillum
