// YCoCg matrices and the per-pixel transform (see color_transform.h).
#include "codec/color_transform.h"

#include "util/error.h"

namespace plenillum {

std::string to_string(ColorSpace space) { return space == ColorSpace::rgb ? "rgb" : "ycocg"; }

ColorSpace parse_color_space(const std::string& name, const std::string& field) {
  if (name == "rgb") return ColorSpace::rgb;
  if (name == "ycocg") return ColorSpace::ycocg;
  throw Error(field + ": unknown colour space '" + name + "' (expected rgb or ycocg)");
}

const Matrix3& forward_matrix(ColorSpace space) {
  static const Matrix3 identity{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  static const Matrix3 ycocg{{{0.25f, 0.5f, 0.25f}, {0.5f, 0, -0.5f}, {-0.25f, 0.5f, -0.25f}}};
  return space == ColorSpace::rgb ? identity : ycocg;
}

const Matrix3& inverse_matrix(ColorSpace space) {
  static const Matrix3 identity{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  static const Matrix3 ycocg{{{1, 1, -1}, {1, 0, 1}, {1, -1, -1}}};
  return space == ColorSpace::rgb ? identity : ycocg;
}

void transform_planes(const Matrix3& m, float* c0, float* c1, float* c2, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    float a = c0[i], b = c1[i], c = c2[i];
    c0[i] = m[0][0] * a + m[0][1] * b + m[0][2] * c;
    c1[i] = m[1][0] * a + m[1][1] * b + m[1][2] * c;
    c2[i] = m[2][0] * a + m[2][1] * b + m[2][2] * c;
  }
}

}  // namespace plenillum
