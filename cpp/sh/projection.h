// Projection of sampled spherical functions onto SH: the matrix P (K × N) with c = P·s for the
// N samples s of one pixel and channel on a SphereGrid, built by quadrature or by (optionally
// regularised) least squares. Applying P to a whole capture is one matrix product.
#pragma once

#include <Eigen/Core>
#include <string>

#include "sphere/grid.h"

namespace plenillum {

enum class FitMethod { quadrature, least_squares };
enum class Regularizer { none, tikhonov, laplace_beltrami };

std::string to_string(FitMethod method);
FitMethod parse_fit_method(const std::string& name, const std::string& field);
std::string to_string(Regularizer reg);
Regularizer parse_regularizer(const std::string& name, const std::string& field);

struct FitOptions {
  int lmax = 4;
  FitMethod method = FitMethod::quadrature;
  Regularizer regularizer = Regularizer::none;  // least squares only
  double lambda = 0;                            // regularisation weight (least squares only)
};

struct Projector {
  FitOptions options;
  Eigen::MatrixXd matrix;         // K × N: coefficients = matrix · samples
  double condition_number = 1;    // σ_max/σ_min of the (regularised) basis matrix QR solves
  double design_condition = 1;    // σ_max/σ_min of the bare N × K design matrix
  std::string summary() const;    // one line for logs and the CLI
};

// Builds the projector, or throws Error when the grid cannot support the requested l_max with
// that method; the message names the largest l_max it supports.
Projector make_projector(const SphereGrid& grid, const FitOptions& options);

// The N × K design matrix Y(i, k) = Y_k(direction i).
Eigen::MatrixXd design_matrix(const SphereGrid& grid, int lmax);

}  // namespace plenillum
