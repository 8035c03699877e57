// YCoCg: the inverse really inverts the forward transform, and grey goes to luma only.
#include <gtest/gtest.h>

#include "codec/color_transform.h"

namespace plenillum {
namespace {

TEST(ColorTransform, InverseUndoesForwardAndGreyHasNoChroma) {
  const Mat3& f = forward_matrix(ColorSpace::ycocg);
  const Mat3& g = inverse_matrix(ColorSpace::ycocg);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      float s = 0;
      for (int k = 0; k < 3; ++k) s += g(i, k) * f(k, j);
      EXPECT_FLOAT_EQ(s, i == j ? 1.f : 0.f);
    }
  float r[1] = {0.7f}, gr[1] = {0.7f}, b[1] = {0.7f};
  transform_planes(f, r, gr, b, 1);
  EXPECT_FLOAT_EQ(r[0], 0.7f);
  EXPECT_FLOAT_EQ(gr[0], 0.f);
  EXPECT_FLOAT_EQ(b[0], 0.f);
}

}  // namespace
}  // namespace plenillum
