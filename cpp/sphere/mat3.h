// Mat3: the core's one 3×3 matrix, three Vec3 rows of doubles, with the few operations the core
// needs (a renderer's frame, an environment's rotation, a colour transform). Row-major, acting on
// column vectors: (M·v)_r = rows[r]·v.
#pragma once

#include <array>

#include "sphere/vec3.h"

namespace plenillum {

struct Mat3 {
  std::array<Vec3, 3> rows{Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};

  double operator()(int r, int c) const {
    const Vec3& row = rows[size_t(r)];
    return c == 0 ? row.x : c == 1 ? row.y : row.z;
  }
  Vec3 column(int c) const { return {(*this)(0, c), (*this)(1, c), (*this)(2, c)}; }

  static Mat3 from_columns(Vec3 a, Vec3 b, Vec3 c) {
    return {{Vec3{a.x, b.x, c.x}, Vec3{a.y, b.y, c.y}, Vec3{a.z, b.z, c.z}}};
  }
};

inline Vec3 operator*(const Mat3& m, Vec3 v) {
  return {dot(m.rows[0], v), dot(m.rows[1], v), dot(m.rows[2], v)};
}

inline Mat3 transpose(const Mat3& m) { return Mat3::from_columns(m.rows[0], m.rows[1], m.rows[2]); }

inline Mat3 operator*(const Mat3& a, const Mat3& b) {
  return Mat3::from_columns(a * b.column(0), a * b.column(1), a * b.column(2));
}

inline double determinant(const Mat3& m) { return dot(cross(m.rows[0], m.rows[1]), m.rows[2]); }

}  // namespace plenillum
