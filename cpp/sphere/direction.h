// Directions on the unit sphere in the core frame and the seed's angles:
// V = (sinθ cosφ, cosθ, sinθ sinφ): y up, θ from +y, φ from +x towards +z (docs/conventions.md).
#pragma once

#include "sphere/vec3.h"

namespace plenillum {

struct SphericalAngles {
  double theta = 0;  // [0, π], from +y
  double phi = 0;    // [0, 2π), from +x towards +z
};

inline Vec3 direction_from_angles(double theta, double phi) {
  double s = std::sin(theta);
  return {s * std::cos(phi), std::cos(theta), s * std::sin(phi)};
}

// Inverse of direction_from_angles; `dir` need not be normalised.
SphericalAngles angles_from_direction(Vec3 dir);

}  // namespace plenillum
