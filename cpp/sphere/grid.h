// SphereGrid: the n_θ × n_φ grid of light directions (the seed's Fig. 3) with exact quadrature
// weights for its rows. Rows are placed by a layout; columns are φ_j = 2πj/n_φ. A layout's row
// rule integrates polynomials in cosθ exactly up to a degree, and the uniform φ columns integrate
// trigonometric polynomials of degree < n_φ exactly, which is what makes SH projection exact up
// to max_exact_lmax().
#pragma once

#include <string>
#include <vector>

#include "sphere/direction.h"

namespace plenillum {

enum class GridLayout {
  gauss_legendre,   // rows at Gauss–Legendre nodes in cosθ: exact to degree 2n_θ−1 (default)
  fejer,            // cell-centred rows θ_i = (i+½)π/n_θ, Fejér's first rule: degree n_θ−1
  clenshaw_curtis,  // rows θ_i = iπ/(n_θ−1), both poles included: degree n_θ−1
  driscoll_healy,   // rows θ_i = iπ/n_θ, north pole included: interpolatory, degree n_θ−1
  upper_hemisphere  // cell-centred rows over θ ∈ [0, π/2]: no full-sphere rule; fit by lsq
};

std::string to_string(GridLayout layout);
// Parses a layout name; throws Error naming `field` for an unknown one.
GridLayout parse_grid_layout(const std::string& name, const std::string& field);

struct GridSpec {
  int n_theta = 10;
  int n_phi = 20;
  GridLayout layout = GridLayout::gauss_legendre;
};

class SphereGrid {
 public:
  explicit SphereGrid(GridSpec spec);  // throws Error for sizes it cannot build

  const GridSpec& spec() const { return spec_; }
  int n_theta() const { return spec_.n_theta; }
  int n_phi() const { return spec_.n_phi; }
  int size() const { return spec_.n_theta * spec_.n_phi; }
  int index(int row, int col) const { return row * spec_.n_phi + col; }

  double theta(int row) const { return theta_[row]; }
  double phi(int col) const;
  Vec3 direction(int i) const { return direction_from_angles(theta_[i / n_phi()], phi(i % n_phi())); }
  // Quadrature weight of sample i: Σ_i w_i f(dir_i) ≈ ∫_S² f dω. Sums to 4π on full-sphere grids.
  double weight(int i) const { return row_weight_[i / n_phi()] * col_weight_; }
  const std::vector<double>& thetas() const { return theta_; }

  bool covers_sphere() const { return spec_.layout != GridLayout::upper_hemisphere; }
  // Largest polynomial degree in cosθ that the row rule integrates exactly (−1: none).
  int exact_row_degree() const;
  // Largest l_max for which quadrature projection is exact (Gram matrix = identity); −1 if none.
  int max_exact_lmax() const;
  // Largest l_max a least-squares fit can be full rank on: each order m needs n_φ > 2|m| and
  // each band needs as many rows as degrees l − |m| + 1.
  int max_lsq_lmax() const;

 private:
  GridSpec spec_;
  std::vector<double> theta_;
  std::vector<double> row_weight_;  // weight in x = cosθ of each row
  double col_weight_ = 0;           // 2π / n_φ
};

}  // namespace plenillum
