// Real spherical harmonics exactly as the seed's appendix: orthonormal on S², Condon–Shortley
// phase, cos(mφ) for m > 0 and sin(|m|φ) for m < 0, stored at index l*l + l + m.
//
// Evaluated from the direction vector without trigonometry or factorials: with x = sinθcosφ,
// z = sinθsinφ, sin^mθ·e^{imφ} = (x + iz)^m, and P̄_lm(cosθ)/sin^mθ obeys the normalised
// three-term recurrence in y = cosθ. Every factor stays O(1), so it is accurate in double to
// l_max well beyond 64, and has no singularity at the poles.
#pragma once

#include <vector>

#include "sphere/vec3.h"

namespace plenillum {

constexpr int sh_count(int lmax) { return (lmax + 1) * (lmax + 1); }
constexpr int sh_index(int l, int m) { return l * l + l + m; }

// Precomputed recurrence factors for one l_max; cheap to evaluate many directions with.
class ShBasis {
 public:
  explicit ShBasis(int lmax);
  int lmax() const { return lmax_; }
  int count() const { return sh_count(lmax_); }
  // out[sh_index(l, m)] = Y_lm(dir) for a unit vector (x, y, z) in the core frame.
  void eval(double x, double y, double z, double* out) const { eval_impl(x, y, z, out); }
  void eval(float x, float y, float z, float* out) const { eval_impl(x, y, z, out); }
  void eval(Vec3 d, double* out) const { eval(d.x, d.y, d.z, out); }

 private:
  template <typename T>
  void eval_impl(T x, T y, T z, T* out) const;

  int lmax_;
  std::vector<double> diag_;  // P'_mm = diag_[m]·P'_{m−1,m−1}
  std::vector<double> a_, b_;  // P'_lm = a·(y·P'_{l−1,m} − b·P'_{l−2,m}), at sh_index(l, m)
};

// Convenience: all (l_max+1)² values at angles (θ, φ) of the seed's formula.
std::vector<double> sh_eval(int lmax, double theta, double phi);

}  // namespace plenillum
