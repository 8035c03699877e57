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

const Mat3& forward_matrix(ColorSpace space) {
  static const Mat3 identity;
  static const Mat3 ycocg{{Vec3{0.25, 0.5, 0.25}, Vec3{0.5, 0, -0.5}, Vec3{-0.25, 0.5, -0.25}}};
  return space == ColorSpace::rgb ? identity : ycocg;
}

const Mat3& inverse_matrix(ColorSpace space) {
  static const Mat3 identity;
  static const Mat3 ycocg{{Vec3{1, 1, -1}, Vec3{1, 0, 1}, Vec3{1, -1, -1}}};
  return space == ColorSpace::rgb ? identity : ycocg;
}

void transform_planes(const Mat3& matrix, float* c0, float* c1, float* c2, size_t n) {
  // In float, as the planes are: the YCoCg entries are exact in float.
  float m[3][3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) m[r][c] = float(matrix(r, c));
  for (size_t i = 0; i < n; ++i) {
    float a = c0[i], b = c1[i], c = c2[i];
    c0[i] = m[0][0] * a + m[0][1] * b + m[0][2] * c;
    c1[i] = m[1][0] * a + m[1][1] * b + m[1][2] * c;
    c2[i] = m[2][0] * a + m[2][1] * b + m[2][2] * c;
  }
}

}  // namespace plenillum
