// Normalised, trig-free real SH recurrence (see basis.h for the derivation).
#include "sh/basis.h"

#include <cmath>
#include <numbers>

#include "sphere/direction.h"
#include "util/error.h"

namespace plenillum {

ShBasis::ShBasis(int lmax) : lmax_(lmax) {
  if (lmax < 0 || lmax > 512) throw Error("l_max " + std::to_string(lmax) + " is outside 0..512");
  diag_.assign(lmax + 1, 1.0 / std::sqrt(4 * std::numbers::pi));
  for (int m = 1; m <= lmax; ++m) diag_[m] = -std::sqrt((2.0 * m + 1) / (2.0 * m));
  a_.assign(count(), 0);
  b_.assign(count(), 0);
  for (int m = 0; m <= lmax; ++m) {
    for (int l = m + 1; l <= lmax; ++l) {
      double l2 = double(l) * l, m2 = double(m) * m, lm1 = l - 1.0;
      a_[sh_index(l, m)] = std::sqrt((4 * l2 - 1) / (l2 - m2));
      b_[sh_index(l, m)] = (l == m + 1) ? 0.0 : std::sqrt((lm1 * lm1 - m2) / (4 * lm1 * lm1 - 1));
    }
  }
}

template <typename T>
void ShBasis::eval_impl(T x, T y, T z, T* out) const {
  const T sqrt2 = T(std::numbers::sqrt2);
  T pmm = T(diag_[0]);
  T cm = 1, sm = 0;  // Re and Im of (x + iz)^m
  for (int m = 0; m <= lmax_; ++m) {
    if (m > 0) {
      pmm *= T(diag_[m]);
      T c = cm * x - sm * z;
      sm = cm * z + sm * x;
      cm = c;
    }
    T p_prev = 0, p = pmm;
    for (int l = m; l <= lmax_; ++l) {
      if (l > m) {
        int i = sh_index(l, m);
        T next = T(a_[i]) * (y * p - T(b_[i]) * p_prev);
        p_prev = p;
        p = next;
      }
      if (m == 0) {
        out[sh_index(l, 0)] = p;
      } else {
        out[sh_index(l, m)] = sqrt2 * p * cm;
        out[sh_index(l, -m)] = sqrt2 * p * sm;
      }
    }
  }
}

template void ShBasis::eval_impl<double>(double, double, double, double*) const;
template void ShBasis::eval_impl<float>(float, float, float, float*) const;

std::vector<double> sh_eval(int lmax, double theta, double phi) {
  ShBasis basis(lmax);
  std::vector<double> out(basis.count());
  basis.eval(direction_from_angles(theta, phi), out.data());
  return out;
}

}  // namespace plenillum
