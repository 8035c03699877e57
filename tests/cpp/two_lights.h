// Two directional lights, one white and one orange, from unrelated directions: the fixture the
// compressed-relight tests light with (a single light or an axis could hide an order mistake).
#pragma once

#include <vector>

#include "light/lights.h"
#include "sphere/vec3.h"

namespace plenillum {

inline std::vector<Light> two_lights() {
  Light a, b;
  a.direction = normalize(Vec3{0.3, 0.8, -0.2});
  b.direction = normalize(Vec3{-0.6, 0.2, 0.7});
  b.color = {1.0f, 0.6f, 0.2f};
  return {a, b};
}

}  // namespace plenillum
