// Environment images as directions, solid angles and parallel lights (see environment_image.h).
#include "light/environment_image.h"

#include <cmath>
#include <numbers>

#include "image/image_io.h"
#include "util/error.h"

namespace plenillum {

Vec3 environment_direction(int width, int height, double px, double py) {
  const double lambda = 2 * std::numbers::pi * (px / width - 0.5);
  const double beta = std::numbers::pi * (0.5 - py / height);
  return {std::cos(beta) * std::sin(lambda), std::sin(beta), std::cos(beta) * std::cos(lambda)};
}

double environment_pixel_solid_angle(int width, int height, int row) {
  const double top = std::numbers::pi * (0.5 - double(row) / height);
  const double bottom = std::numbers::pi * (0.5 - double(row + 1) / height);
  return (std::sin(top) - std::sin(bottom)) * 2 * std::numbers::pi / width;
}

Image read_environment(const Light& l) {
  Image image = read_image_channels(l.image, 3);
  for (float v : image.pixels)
    if (!std::isfinite(v) || v < 0)
      throw Error(l.image + ": environment pixels must be finite and ≥ 0 (linear radiance)");
  return image;
}

std::vector<Light> environment_as_directional(const Light& light) {
  Image image = read_environment(light);
  const auto& m = light.rotation;
  auto rad = light.radiance();
  std::vector<Light> out;
  for (int row = 0; row < image.height; ++row) {
    const double solid = environment_pixel_solid_angle(image.width, image.height, row);
    for (int col = 0; col < image.width; ++col) {
      Vec3 e = environment_direction(image.width, image.height, col + 0.5, row + 0.5);
      Light l;
      l.cast_shadows = light.cast_shadows;
      l.direction = normalize(m * e);
      for (int c = 0; c < 3; ++c) l.color[c] = float(image.at(col, row, c) * solid * rad[c]);
      if (l.color[0] > 0 || l.color[1] > 0 || l.color[2] > 0) out.push_back(l);
    }
  }
  return out;
}

}  // namespace plenillum
