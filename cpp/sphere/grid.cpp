// Row placements and exact quadrature weights for each grid layout (see grid.h).
#include "sphere/grid.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "util/error.h"

namespace plenillum {

namespace {

constexpr double kPi = std::numbers::pi;

struct RowRule {
  std::vector<double> theta, weight;
};

// Fejér's first rule on the Chebyshev nodes x_i = cos((i+½)π/n).
RowRule fejer_rule(int n) {
  RowRule r;
  for (int i = 0; i < n; ++i) {
    double t = (i + 0.5) * kPi / n, s = 0;
    for (int k = 1; k <= n / 2; ++k) s += std::cos(2 * k * t) / (4.0 * k * k - 1);
    r.theta.push_back(t);
    r.weight.push_back(2.0 / n * (1 - 2 * s));
  }
  return r;
}

// Clenshaw–Curtis on x_i = cos(iπ/N), N = n−1, both end points (the poles) included.
RowRule clenshaw_curtis_rule(int n) {
  RowRule r;
  int N = n - 1;
  for (int i = 0; i <= N; ++i) {
    double t = i * kPi / N, s = 0;
    for (int k = 1; k <= N / 2; ++k) {
      double b = (2 * k == N) ? 1.0 : 2.0;
      s += b * std::cos(2 * k * t) / (4.0 * k * k - 1);
    }
    double c = (i == 0 || i == N) ? 1.0 : 2.0;
    r.theta.push_back(t);
    r.weight.push_back(c / N * (1 - s));
  }
  return r;
}

// Legendre P_n(x) and its derivative by the three-term recurrence.
std::pair<double, double> legendre_with_derivative(int n, double x) {
  double p0 = 1, p1 = x;
  if (n == 0) return {1, 0};
  for (int k = 2; k <= n; ++k) {
    double p2 = ((2 * k - 1) * x * p1 - (k - 1) * p0) / k;
    p0 = p1;
    p1 = p2;
  }
  return {p1, n * (x * p1 - p0) / (x * x - 1)};
}

// Gauss–Legendre by Newton's method from Chebyshev-like starting points; θ ascending.
RowRule gauss_legendre_rule(int n) {
  RowRule r;
  for (int i = 0; i < n; ++i) {
    double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
    for (int it = 0; it < 100; ++it) {
      auto [p, dp] = legendre_with_derivative(n, x);
      double dx = p / dp;
      x -= dx;
      if (std::abs(dx) < 1e-16) break;
    }
    auto [p, dp] = legendre_with_derivative(n, x);
    r.theta.push_back(std::acos(x));
    r.weight.push_back(2.0 / ((1 - x * x) * dp * dp));
  }
  return r;
}

// Interpolatory weights for arbitrary nodes: integrate the Legendre polynomials P_0..P_{n−1}
// exactly (∫P_0 = 2, others 0). Legendre rows keep the system well conditioned.
std::vector<double> interpolatory_weights(const std::vector<double>& theta, double lo, double hi) {
  int n = static_cast<int>(theta.size());
  Eigen::MatrixXd A(n, n);
  Eigen::VectorXd moments = Eigen::VectorXd::Zero(n);
  // Map [lo, hi] (in x) onto [−1, 1] so the same Legendre moments serve hemispheres too.
  double half = (hi - lo) / 2, mid = (hi + lo) / 2;
  for (int i = 0; i < n; ++i) {
    double u = (std::cos(theta[i]) - mid) / half;
    for (int k = 0; k < n; ++k) A(k, i) = legendre_with_derivative(k, u).first;
  }
  moments(0) = 2 * half;
  Eigen::VectorXd w = A.colPivHouseholderQr().solve(moments);
  return {w.data(), w.data() + n};
}

RowRule driscoll_healy_rule(int n) {
  RowRule r;
  for (int i = 0; i < n; ++i) r.theta.push_back(i * kPi / n);
  r.weight = interpolatory_weights(r.theta, -1, 1);
  return r;
}

RowRule upper_hemisphere_rule(int n) {
  RowRule r;
  for (int i = 0; i < n; ++i) r.theta.push_back((i + 0.5) * (kPi / 2) / n);
  r.weight = interpolatory_weights(r.theta, 0, 1);
  return r;
}

}  // namespace

std::string to_string(GridLayout layout) {
  switch (layout) {
    case GridLayout::gauss_legendre: return "gauss_legendre";
    case GridLayout::fejer: return "fejer";
    case GridLayout::clenshaw_curtis: return "clenshaw_curtis";
    case GridLayout::driscoll_healy: return "driscoll_healy";
    case GridLayout::upper_hemisphere: return "upper_hemisphere";
  }
  return "?";
}

GridLayout parse_grid_layout(const std::string& name, const std::string& field) {
  for (GridLayout l : {GridLayout::gauss_legendre, GridLayout::fejer, GridLayout::clenshaw_curtis,
                       GridLayout::driscoll_healy, GridLayout::upper_hemisphere})
    if (to_string(l) == name) return l;
  throw Error(field + ": unknown grid layout '" + name +
              "' (expected gauss_legendre, fejer, clenshaw_curtis, driscoll_healy or "
              "upper_hemisphere)");
}

SphereGrid::SphereGrid(GridSpec spec) : spec_(spec) {
  int min_rows = spec.layout == GridLayout::clenshaw_curtis ? 2 : 1;
  if (spec.n_theta < min_rows || spec.n_phi < 1 || spec.n_theta > 4096 || spec.n_phi > 8192)
    throw Error("light grid " + std::to_string(spec.n_theta) + "x" + std::to_string(spec.n_phi) +
                ": n_theta must be " + std::to_string(min_rows) +
                "..4096 and n_phi 1..8192 for layout " + to_string(spec.layout));
  RowRule rule;
  switch (spec.layout) {
    case GridLayout::gauss_legendre: rule = gauss_legendre_rule(spec.n_theta); break;
    case GridLayout::fejer: rule = fejer_rule(spec.n_theta); break;
    case GridLayout::clenshaw_curtis: rule = clenshaw_curtis_rule(spec.n_theta); break;
    case GridLayout::driscoll_healy: rule = driscoll_healy_rule(spec.n_theta); break;
    case GridLayout::upper_hemisphere: rule = upper_hemisphere_rule(spec.n_theta); break;
  }
  theta_ = std::move(rule.theta);
  row_weight_ = std::move(rule.weight);
  col_weight_ = 2 * kPi / spec.n_phi;
}

double SphereGrid::phi(int col) const { return 2 * kPi * col / spec_.n_phi; }

int SphereGrid::exact_row_degree() const {
  int n = spec_.n_theta;
  switch (spec_.layout) {
    case GridLayout::gauss_legendre: return 2 * n - 1;
    case GridLayout::fejer:
    case GridLayout::clenshaw_curtis:
    case GridLayout::driscoll_healy: return n - 1;
    case GridLayout::upper_hemisphere: return -1;
  }
  return -1;
}

int SphereGrid::max_exact_lmax() const {
  if (!covers_sphere()) return -1;
  return std::min(exact_row_degree() / 2, (spec_.n_phi - 1) / 2);
}

int SphereGrid::max_lsq_lmax() const {
  // Order m = 0 sees every row; orders m >= 1 vanish at the poles, so they see only the rows
  // off the poles and need l - m + 1 <= that many. m = 1 is the binding case: with both poles
  // (Clenshaw–Curtis) it sees n_θ − 2 rows, so l_max <= n_θ − 2; one pole leaves n_θ − 1.
  int rows = spec_.n_theta;
  int limit = spec_.layout == GridLayout::clenshaw_curtis ? rows - 2 : rows - 1;
  return std::min(limit, (spec_.n_phi - 1) / 2);
}

}  // namespace plenillum
