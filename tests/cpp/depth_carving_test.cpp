// Carving the hull from the depth pass (HullCarver::carve_in_front_of_depth) against a closed
// form: a floor with a thin wall standing on it, seen from above by a perspective camera whose
// pixels land two voxels apart on the floor. Shadowed rays from every floor point fill the space
// above it with "maybe solid" voxels; eye rays, being sparse, carve only some of the air. The
// depth pass must carve the air the camera sees through, keep the thin wall (thinner than two
// voxels) whole, and leave alone what the camera cannot see (behind the wall, under the floor).
#include <gtest/gtest.h>

#include <cmath>

#include "camera/camera_model.h"
#include "shadow/visibility_hull.h"

namespace plenillum {
namespace {

// The wall: x ∈ [−0.05, 0.05], y ∈ [0, 1], z ∈ [−1, 1] on the floor y = 0.
constexpr double kWallHalf = 0.05, kWallTop = 1.0, kWallHalfLength = 1.0;

bool in_wall(Vec3 p) {
  return std::abs(p.x) <= kWallHalf && p.y >= 0 && p.y <= kWallTop &&
         std::abs(p.z) <= kWallHalfLength;
}

// Distance along the ray from o (unit d) to the floor or the wall, whichever is first.
double trace(Vec3 o, Vec3 d) {
  double best = d.y < 0 ? -o.y / d.y : INFINITY;
  for (double face : {-kWallHalf, kWallHalf}) {  // the wall's two large faces
    if (std::abs(d.x) < 1e-12) continue;
    const double t = (face - o.x) / d.x;
    const Vec3 p = o + d * t;
    if (t > 0 && t < best && p.y >= 0 && p.y <= kWallTop && std::abs(p.z) <= kWallHalfLength)
      best = t;
  }
  const double t = (kWallTop - o.y) / d.y;  // its top
  const Vec3 p = o + d * t;
  if (t > 0 && t < best && std::abs(p.x) <= kWallHalf && std::abs(p.z) <= kWallHalfLength) best = t;
  return best;
}

struct Scene {
  CameraModel camera;
  int width = 40, height = 40;
  std::vector<float> points, rays;
};

Scene make_scene() {
  Scene s;
  s.camera.model = "perspective";
  s.camera.eye = {0.7, 3.0, 0.2};
  s.camera.look_at = {0.7, 0, 0.2};
  s.camera.up = {0, 0, 1};
  s.camera.fov_deg = 90;
  const CameraRays rays(s.camera, s.width, s.height);
  for (int y = 0; y < s.height; ++y)
    for (int x = 0; x < s.width; ++x) {
      const Vec3 d = normalize(rays.ray(x + 0.5, y + 0.5));
      const Vec3 p = s.camera.eye + d * trace(s.camera.eye, d);
      s.points.insert(s.points.end(), {float(p.x), float(p.y), float(p.z)});
      s.rays.insert(s.rays.end(), {float(d.x), float(d.y), float(d.z)});
    }
  return s;
}

struct Counts {
  int air_solid = 0, air = 0, wall_solid = 0, wall = 0, hidden_solid = 0, hidden = 0;
};

// Voxels by where their centres are: air the camera sees through (in its view, more than two
// voxels in front of its surface), inside the wall, or hidden behind the wall from the camera.
Counts count(const VisibilityHull& hull, const Scene& s) {
  Counts c;
  const VoxelGrid& g = hull.grid;
  const CameraRays camera(s.camera, s.width, s.height);
  auto in_view = [&](Vec3 to) {  // well inside the frame
    const auto at = camera.position(to);
    return at && at->px > 2 && at->py > 2 && at->px < s.width - 2 && at->py < s.height - 2;
  };
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      for (int k = 0; k < g.nz; ++k) {
        const Vec3 p = g.center(i, j, k);
        if (p.y < 0.02 || p.y > 2.0) continue;
        const bool solid = hull.solid_at(i, j, k);
        const Vec3 to = p - s.camera.eye;
        const double dist = length(to), surface = trace(s.camera.eye, to * (1 / dist));
        if (in_wall(p)) {
          ++c.wall, c.wall_solid += solid;
        } else if (dist < surface - 3 * g.cell && in_view(to) && std::abs(p.x) > 0.4) {
          ++c.air, c.air_solid += solid;
        } else if (surface < dist && std::abs(p.z) < 0.9 && std::abs(p.x) < 0.6 &&
                   std::abs(p.x) > 0.1 && p.x < 0 && p.y < 0.9) {
          ++c.hidden, c.hidden_solid += solid;
        }
      }
  return c;
}

VisibilityHull carve(const Scene& s, bool from_depth) {
  HullCarver carver(hull_grid_around(s.points, 72));
  carver.carve_eye_rays(s.camera.eye, s.points, s.rays);
  // Every surface point shadowed towards a fan of directions: maybe solid all over the air.
  const std::vector<uint8_t> all(s.points.size() / 3, 1);
  for (int a = 0; a < 12; ++a)
    for (double elevation : {0.5, 0.9, 1.3}) {
      const double az = a * M_PI / 6;
      carver.mark_shadowed_rays(
          Vec3{std::cos(elevation) * std::cos(az), std::sin(elevation),
               std::cos(elevation) * std::sin(az)},
          s.points, all);
    }
  if (from_depth)
    carver.carve_in_front_of_depth(s.camera.eye, CameraRays(s.camera, s.width, s.height),
                                   WorldFrame{}, s.width, s.height, s.points, s.rays);
  return carver.finish();
}

TEST(DepthCarving, CarvesTheAirBetweenSparseRaysAndKeepsAThinWall) {
  const Scene scene = make_scene();
  const Counts rays_only = count(carve(scene, false), scene);
  const Counts with_depth = count(carve(scene, true), scene);
  ASSERT_GT(rays_only.air, 1000);
  ASSERT_GT(rays_only.wall, 20);
  ASSERT_GT(rays_only.hidden, 50);
  // Sparse eye rays leave many phantom voxels in the air; the depth pass finds them all.
  // (Measured: 65 % of the air voxels left solid by the rays alone, 0.3 % with the depth pass.)
  EXPECT_GT(rays_only.air_solid, rays_only.air / 2) << "the scene must be a hard case for rays";
  EXPECT_LT(with_depth.air_solid, with_depth.air / 200)
      << with_depth.air_solid << " of " << with_depth.air << " air voxels left solid";
  // The wall, under two voxels thick, loses nothing to the depth pass (the rays alone keep 89 %
  // of it), and what the camera cannot see is untouched.
  EXPECT_EQ(with_depth.wall_solid, rays_only.wall_solid);
  EXPECT_GT(with_depth.wall_solid, with_depth.wall * 17 / 20);
  EXPECT_EQ(with_depth.hidden_solid, rays_only.hidden_solid);
}

}  // namespace
}  // namespace plenillum
