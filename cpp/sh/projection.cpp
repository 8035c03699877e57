// Quadrature and least-squares projectors (see projection.h).
#include "sh/projection.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <sstream>

#include "sh/basis.h"
#include "util/error.h"

namespace plenillum {

std::string to_string(FitMethod method) {
  return method == FitMethod::quadrature ? "quadrature" : "lsq";
}

FitMethod parse_fit_method(const std::string& name, const std::string& field) {
  if (name == "quadrature") return FitMethod::quadrature;
  if (name == "lsq" || name == "least_squares") return FitMethod::least_squares;
  throw Error(field + ": unknown fit method '" + name + "' (expected quadrature or lsq)");
}

std::string to_string(Regularizer reg) {
  switch (reg) {
    case Regularizer::none: return "none";
    case Regularizer::tikhonov: return "tikhonov";
    case Regularizer::laplace_beltrami: return "laplace_beltrami";
  }
  return "?";
}

Regularizer parse_regularizer(const std::string& name, const std::string& field) {
  for (Regularizer r : {Regularizer::none, Regularizer::tikhonov, Regularizer::laplace_beltrami})
    if (to_string(r) == name) return r;
  throw Error(field + ": unknown regulariser '" + name +
              "' (expected none, tikhonov or laplace_beltrami)");
}

std::string Projector::summary() const {
  std::ostringstream s;
  s << "l_max " << options.lmax << ", " << to_string(options.method);
  if (options.method == FitMethod::least_squares && options.regularizer != Regularizer::none)
    s << " + " << to_string(options.regularizer) << " λ=" << options.lambda;
  s << ", condition number " << condition_number;
  return s.str();
}

Eigen::MatrixXd design_matrix(const SphereGrid& grid, int lmax) {
  ShBasis basis(lmax);
  Eigen::MatrixXd Y(grid.size(), basis.count());
  std::vector<double> row(basis.count());
  for (int i = 0; i < grid.size(); ++i) {
    basis.eval(grid.direction(i), row.data());
    for (int k = 0; k < basis.count(); ++k) Y(i, k) = row[k];
  }
  return Y;
}

namespace {

std::string grid_name(const SphereGrid& grid) {
  return std::to_string(grid.n_theta()) + "x" + std::to_string(grid.n_phi()) + " " +
         to_string(grid.spec().layout) + " grid";
}

Projector quadrature_projector(const SphereGrid& grid, const FitOptions& opt) {
  int supported = grid.max_exact_lmax();
  if (!grid.covers_sphere())
    throw Error("the " + grid_name(grid) +
                " does not cover the sphere, so quadrature cannot project it; use --fit lsq");
  if (opt.lmax > supported)
    throw Error("the " + grid_name(grid) + " integrates SH exactly only up to l_max " +
                std::to_string(supported) + "; asked for " + std::to_string(opt.lmax) +
                " (use --lmax " + std::to_string(supported) + ", a finer grid, or --fit lsq)");
  Eigen::MatrixXd Y = design_matrix(grid, opt.lmax);
  // An exact rule has Gram matrix = identity: the fit is perfectly conditioned.
  Projector p{opt, Y.transpose(), 1, 1};
  for (int i = 0; i < grid.size(); ++i) p.matrix.col(i) *= grid.weight(i);
  return p;
}

Eigen::VectorXd penalty_diagonal(Regularizer reg, int lmax) {
  Eigen::VectorXd d = Eigen::VectorXd::Zero(sh_count(lmax));
  for (int l = 0; l <= lmax; ++l)
    for (int m = -l; m <= l; ++m) {
      double v = reg == Regularizer::tikhonov ? 1.0 : double(l) * (l + 1);
      d(sh_index(l, m)) = reg == Regularizer::laplace_beltrami ? v * v : v;
    }
  return d;
}

// σ_max/σ_min of a tall matrix (∞ when it is rank-deficient).
double matrix_condition(const Eigen::MatrixXd& A) {
  Eigen::BDCSVD<Eigen::MatrixXd> svd(A);
  const auto& s = svd.singularValues();
  return s(s.size() - 1) > 0 ? s(0) / s(s.size() - 1) : std::numeric_limits<double>::infinity();
}

// Least squares by a QR factorisation of the (regularised) basis matrix itself, never of the
// normal equations YᵀY, whose condition is the square of Y's: with a regulariser the system is
// A = [Y; √λ·D^½], whose AᵀA is YᵀY + λD. The projector is the first N columns of A⁺ = Π·R⁻¹·Qᵀ.
Projector least_squares_projector(const SphereGrid& grid, const FitOptions& opt) {
  bool regularised = opt.regularizer != Regularizer::none && opt.lambda > 0;
  if (!regularised && opt.lmax > grid.max_lsq_lmax())
    throw Error("the " + grid_name(grid) + " supports a least-squares fit only up to l_max " +
                std::to_string(grid.max_lsq_lmax()) + "; asked for " + std::to_string(opt.lmax) +
                " (use a lower --lmax, a finer grid, or a regulariser)");
  const Eigen::MatrixXd Y = design_matrix(grid, opt.lmax);
  const Eigen::Index N = Y.rows(), K = Y.cols();
  Eigen::MatrixXd A = Y;
  if (regularised) {
    A.conservativeResize(N + K, K);
    A.bottomRows(K) =
        (opt.lambda * penalty_diagonal(opt.regularizer, opt.lmax)).cwiseSqrt().asDiagonal();
  }
  Projector p{opt, {}, 0, 0};
  p.design_condition = matrix_condition(Y);
  p.condition_number = regularised ? matrix_condition(A) : p.design_condition;
  if (!regularised && !(p.design_condition < 1e6))
    throw Error("the least-squares fit at l_max " + std::to_string(opt.lmax) + " on the " +
                grid_name(grid) + " is ill-conditioned (condition number " +
                std::to_string(p.design_condition) + "); use a regulariser or a lower --lmax");
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  const Eigen::MatrixXd Q = qr.householderQ() * Eigen::MatrixXd::Identity(A.rows(), K);
  const Eigen::MatrixXd x = qr.matrixR()
                                .topLeftCorner(K, K)
                                .triangularView<Eigen::Upper>()
                                .solve(Q.topRows(N).transpose());
  p.matrix = qr.colsPermutation() * x;
  return p;
}

}  // namespace

Projector make_projector(const SphereGrid& grid, const FitOptions& options) {
  if (options.lmax < 0) throw Error("l_max must be ≥ 0, got " + std::to_string(options.lmax));
  return options.method == FitMethod::quadrature ? quadrature_projector(grid, options)
                                                 : least_squares_projector(grid, options);
}

}  // namespace plenillum
