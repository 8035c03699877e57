// SH basis: closed forms for l ≤ 2, an independent factorial evaluation of the seed's appendix
// (long double, small l), poles, orthonormality to l_max 64, and float against double.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sh/basis.h"
#include "sh/projection.h"
#include "sphere/direction.h"
#include "sphere/grid.h"

namespace plenillum {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(ShBasis, MatchesClosedFormsUpToL2) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  for (int trial = 0; trial < 50; ++trial) {
    double theta = std::acos(2 * u(rng) - 1), phi = 2 * kPi * u(rng);
    Vec3 d = direction_from_angles(theta, phi);
    auto y = sh_eval(2, theta, phi);
    double x = d.x, yy = d.y, z = d.z;
    double c1 = std::sqrt(3 / (4 * kPi)), c2 = std::sqrt(15 / (4 * kPi));
    EXPECT_NEAR(y[sh_index(0, 0)], 0.5 / std::sqrt(kPi), 1e-15);
    EXPECT_NEAR(y[sh_index(1, -1)], -c1 * z, 1e-14);
    EXPECT_NEAR(y[sh_index(1, 0)], c1 * yy, 1e-14);
    EXPECT_NEAR(y[sh_index(1, 1)], -c1 * x, 1e-14);
    EXPECT_NEAR(y[sh_index(2, -2)], c2 * x * z, 1e-14);
    EXPECT_NEAR(y[sh_index(2, -1)], -c2 * yy * z, 1e-14);
    EXPECT_NEAR(y[sh_index(2, 0)], std::sqrt(5 / (16 * kPi)) * (3 * yy * yy - 1), 1e-14);
    EXPECT_NEAR(y[sh_index(2, 1)], -c2 * x * yy, 1e-14);
    EXPECT_NEAR(y[sh_index(2, 2)], std::sqrt(15 / (16 * kPi)) * (x * x - z * z), 1e-14);
  }
}

// The seed's appendix taken literally: N_lm with factorials and the Q_lm recurrence.
long double appendix_y(int l, int m, long double theta, long double phi) {
  int am = std::abs(m);
  long double x = std::cos(theta);
  std::vector<std::vector<long double>> Q(l + 1, std::vector<long double>(l + 1, 0));
  Q[0][0] = 1;
  for (int mm = 1; mm <= am; ++mm) Q[mm][mm] = (1 - 2 * mm) * std::sqrt(1 - x * x) * Q[mm - 1][mm - 1];
  if (am + 1 <= l) Q[am + 1][am] = x * (2 * am + 1) * Q[am][am];
  for (int ll = am + 2; ll <= l; ++ll)
    Q[ll][am] = x * (2 * ll - 1) / (ll - am) * Q[ll - 1][am] - (ll + am - 1.0L) / (ll - am) * Q[ll - 2][am];
  long double f = 1;
  for (int k = l - am + 1; k <= l + am; ++k) f *= k;  // (l+|m|)!/(l−|m|)!
  long double N = std::sqrt((2 * l + 1) / (2 * std::numbers::pi_v<long double>) / f);
  if (m > 0) return N * Q[l][am] * std::cos(am * phi);
  if (m < 0) return N * Q[l][am] * std::sin(am * phi);
  return N * Q[l][0] / std::sqrt(2.0L);
}

TEST(ShBasis, MatchesSeedAppendixFactorialForm) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const int L = 12;
  for (int trial = 0; trial < 20; ++trial) {
    double theta = std::acos(2 * u(rng) - 1), phi = 2 * kPi * u(rng);
    auto y = sh_eval(L, theta, phi);
    for (int l = 0; l <= L; ++l)
      for (int m = -l; m <= l; ++m)
        EXPECT_NEAR(y[sh_index(l, m)], double(appendix_y(l, m, theta, phi)), 1e-12)
            << "l=" << l << " m=" << m;
  }
}

TEST(ShBasis, PolesHaveOnlyZonalTerms) {
  const int L = 64;
  for (double theta : {0.0, kPi}) {
    auto y = sh_eval(L, theta, 0.3);
    for (int l = 0; l <= L; ++l)
      for (int m = -l; m <= l; ++m) {
        double expect = m != 0 ? 0.0
                               : std::pow(theta == 0 ? 1.0 : -1.0, l) *
                                     std::sqrt((2 * l + 1) / (4 * kPi));
        EXPECT_NEAR(y[sh_index(l, m)], expect, 1e-12) << "l=" << l << " m=" << m;
      }
  }
}

// The Gram matrix G = Yᵀ·W·Y must be the identity. Forming it at l_max 64 costs ~10¹¹ flops, so
// it is probed instead with random vectors: ‖(G − I)v‖∞ for Gaussian v exposes any entry of G − I
// (a row with an error ε shows it with probability ~1 per probe), at the cost of two
// matrix–vector products. Small orders are checked entry by entry.
double gram_error(const SphereGrid& grid, int lmax, int probes) {
  Eigen::MatrixXd Y = design_matrix(grid, lmax);
  Eigen::VectorXd w(grid.size());
  for (int i = 0; i < grid.size(); ++i) w(i) = grid.weight(i);
  if (lmax <= 16) {
    Eigen::MatrixXd gram = Y.transpose() * w.asDiagonal() * Y;
    return (gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff();
  }
  std::mt19937 rng(17);
  std::normal_distribution<double> n;
  double worst = 0;
  for (int probe = 0; probe < probes; ++probe) {
    Eigen::VectorXd v(Y.cols());
    for (int k = 0; k < v.size(); ++k) v(k) = n(rng);
    Eigen::VectorXd gv = Y.transpose() * (w.asDiagonal() * (Y * v));
    worst = std::max(worst, (gv - v).cwiseAbs().maxCoeff() / v.cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(ShBasis, OrthonormalToLmax64OnEveryExactGrid) {
  for (int L : {4, 8, 16, 32, 64}) {
    for (GridSpec spec : {GridSpec{L + 1, 2 * L + 1, GridLayout::gauss_legendre},
                          GridSpec{2 * L + 1, 2 * L + 1, GridLayout::fejer},
                          GridSpec{2 * L + 2, 2 * L + 1, GridLayout::driscoll_healy}}) {
      SphereGrid grid(spec);
      ASSERT_GE(grid.max_exact_lmax(), L);
      EXPECT_LT(gram_error(grid, L, 8), 1e-12) << to_string(spec.layout) << " l_max " << L;
    }
  }
}

// Float evaluation against double evaluation of the same (float-representable) direction: the
// evaluator's own float error. Rounding a direction to float moves Y_32 by up to ~3e-5 by itself
// (its gradient is ~l·|Y|), which is the input's error, not the evaluator's.
TEST(ShBasis, FloatWithin2e5OfDoubleAtL32) {
  ShBasis basis(32);
  std::vector<double> yd(basis.count());
  std::vector<float> yf(basis.count());
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  double worst = 0;
  for (int trial = 0; trial < 500; ++trial) {
    Vec3 d = direction_from_angles(std::acos(2 * u(rng) - 1), 2 * kPi * u(rng));
    float x = float(d.x), y = float(d.y), z = float(d.z);
    basis.eval(double(x), double(y), double(z), yd.data());
    basis.eval(x, y, z, yf.data());
    for (int k = 0; k < basis.count(); ++k) worst = std::max(worst, std::abs(yd[k] - yf[k]));
  }
  EXPECT_LT(worst, 2e-5);
}

}  // namespace
}  // namespace plenillum
