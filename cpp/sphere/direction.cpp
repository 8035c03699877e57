// angles_from_direction (see direction.h).
#include "sphere/direction.h"

#include <algorithm>
#include <numbers>

namespace plenillum {

SphericalAngles angles_from_direction(Vec3 dir) {
  double r = length(dir);
  double y = std::clamp(dir.y / r, -1.0, 1.0);
  double phi = std::atan2(dir.z, dir.x);
  if (phi < 0) phi += 2 * std::numbers::pi;
  return {std::acos(y), phi};
}

}  // namespace plenillum
