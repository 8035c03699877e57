// The synthetic light field of the view bench and the views test (see synthetic_light_field.h).
#include "bench/synthetic_light_field.h"

#include "camera/camera_model.h"

namespace plenillum {

TwoPlaneGeometry synthetic_two_plane(int width, int height) {
  TwoPlaneGeometry g;
  g.center = {0, 1, 0};
  g.fov_deg = 50;
  g.views_s = g.views_t = 3;
  g.extent_s = 0.6;
  g.extent_t = 0.4;
  g.focus_distance = 3;
  g.width = width;
  g.height = height;
  return g;
}

std::vector<float> plane_depth(const TwoPlaneGeometry& g, Vec3 eye, double distance,
                               double slope) {
  const CameraModel cam = two_plane_camera(g, eye);
  std::vector<float> depth(size_t(g.width) * g.height);
  for (int y = 0; y < g.height; ++y)
    for (int x = 0; x < g.width; ++x) {
      const Vec3 ray = ray_direction(cam, g.width, g.height, x + 0.5, y + 0.5);
      depth[size_t(y) * g.width + x] = float((distance + slope * x) / dot(ray, g.forward));
    }
  return depth;
}

}  // namespace plenillum
