// HullCarver::carve_in_front_of_depth (see visibility_hull.h): free space read from the depth
// pass itself, voxel by voxel, rather than from the eye's rays.
//
// Why: an eye ray carves only the voxels whose centres it passes within center_radius of, so
// where neighbouring pixels' rays are about a voxel apart (far surfaces), roughly half the voxels
// in front of a wall are never carved. Shadowed rays from other surfaces mark such voxels as
// maybe solid, and they stay: a light near the wall then finds phantom blockers a few voxels off
// it (false shadows and speckles on the demo's back walls under its point light). Projecting each
// voxel into the image and comparing its distance with the nearest depth over its footprint
// carves every voxel the camera sees through, however sparse the rays.
#include <algorithm>
#include <cmath>
#include <limits>

#include "shadow/visibility_hull.h"

namespace plenillum {

namespace {

// The pixels a voxel (centre c, bounding radius r, seen from eye) may cover: the bounding box of
// the projections of its centre and of four points r off it across the view; false when a
// projection fails (outside a perspective frame), the box wraps round a panorama's seam or is
// larger than max_side pixels (voxels close to the camera, which its dense eye rays carve).
constexpr int kMaxFootprint = 12;  // pixels on a side
struct PixelBox {
  int x0, x1, y0, y1;
};
bool voxel_footprint(const CameraRays& camera, const WorldFrame& frame, Vec3 eye, Vec3 c, double r,
                     int width, int height, int max_side, PixelBox& box) {
  const Vec3 d = c - eye;
  const double dist = length(d);
  const Vec3 f = d * (1.0 / dist);
  const Vec3 a = std::abs(f.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  const Vec3 e1 = normalize(cross(f, a)), e2 = cross(f, e1);
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  const Vec3 offsets[5] = {Vec3{}, e1 * r, e1 * -r, e2 * r, e2 * -r};
  for (const Vec3& o : offsets) {
    const auto p = camera.position(frame.from_core(d + o));
    if (!p) return false;
    xlo = std::min(xlo, p->px), xhi = std::max(xhi, p->px);
    ylo = std::min(ylo, p->py), yhi = std::max(yhi, p->py);
  }
  if (xhi - xlo > 0.5 * width) return false;  // across an equirect seam
  // Pixels whose centres (i + ½) lie in the box, widened by one pixel: bilinear neighbours.
  box = {int(std::floor(xlo - 0.5)), int(std::ceil(xhi - 0.5)), int(std::floor(ylo - 0.5)),
         int(std::ceil(yhi - 0.5))};
  box.x0 = std::max(box.x0, 0), box.y0 = std::max(box.y0, 0);
  box.x1 = std::min(box.x1, width - 1), box.y1 = std::min(box.y1, height - 1);
  return box.x1 >= box.x0 && box.y1 >= box.y0 && box.x1 - box.x0 < max_side &&
         box.y1 - box.y0 < max_side;
}

// The voxels holding a surface point and their 26 neighbours. An occluder thinner than a pixel
// can fall between the pixels' rays along part of its length, and there its voxels would look
// seen through; where it shows in the depth at all, its neighbours are kept.
std::vector<uint8_t> voxels_near_points(const VoxelGrid& g, std::span<const float> points) {
  std::vector<uint8_t> out(g.count(), 0);
  for (size_t p = 0; p + 2 < points.size(); p += 3) {
    const float* x = points.data() + p;
    if (!(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]))) continue;
    const int i = int(std::floor((x[0] - g.lo.x) / g.cell)), j = int(std::floor((x[1] - g.lo.y) / g.cell)),
              k = int(std::floor((x[2] - g.lo.z) / g.cell));
    for (int a = std::max(i - 1, 0); a <= std::min(i + 1, g.nx - 1); ++a)
      for (int b = std::max(j - 1, 0); b <= std::min(j + 1, g.ny - 1); ++b)
        for (int c = std::max(k - 1, 0); c <= std::min(k + 1, g.nz - 1); ++c) out[g.index(a, b, c)] = 1;
  }
  return out;
}

}  // namespace

void HullCarver::carve_in_front_of_depth(Vec3 eye, const CameraRays& camera,
                                         const WorldFrame& frame, int width, int height,
                                         std::span<const float> points,
                                         std::span<const float> rays, double margin) {
  // Each pixel's distance to its surface (infinite where it saw nothing).
  const size_t pixels = size_t(width) * height;
  std::vector<float> distance(pixels, std::numeric_limits<float>::infinity());
  for (size_t p = 0; p < pixels; ++p) {
    const float* x = points.data() + 3 * p;
    if (std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]))
      distance[p] = float(length(Vec3{x[0], x[1], x[2]} - eye));
  }
  const VoxelGrid& g = grid_;
  const std::vector<uint8_t> near_surface = voxels_near_points(g, points);
  const double radius = 0.5 * std::sqrt(3.0) * g.cell;  // the voxel's bounding sphere
  const long count = long(g.count());
#pragma omp parallel for schedule(dynamic, 4096)
  for (long v = 0; v < count; ++v) {
    // Only voxels that would be solid can change the hull.
    if (!maybe_solid_[size_t(v)] || seen_by_eye_[size_t(v)] || near_surface[size_t(v)]) continue;
    const int i = int(v / (long(g.ny) * g.nz)), j = int((v / g.nz) % g.ny), k = int(v % g.nz);
    const Vec3 c = g.center(i, j, k) - eye;
    if (length(c) <= radius) continue;
    PixelBox b;
    if (!voxel_footprint(camera, frame, eye, c + eye, radius, width, height, kMaxFootprint, b))
      continue;
    // Empty only when every pixel of the footprint sees its surface more than `margin` voxels
    // beyond the point where its ray passes the voxel's centre: a nearer surface anywhere in it
    // may be a thin occluder's edge, whose far side the rays grazing it cannot vouch for.
    bool clear = true;
    for (int y = b.y0; y <= b.y1 && clear; ++y)
      for (int x = b.x0; x <= b.x1; ++x) {
        const size_t p = size_t(y) * width + x;
        const float* r = rays.data() + 3 * p;
        const double t = c.x * r[0] + c.y * r[1] + c.z * r[2];
        if (distance[p] <= t + margin * g.cell) {
          clear = false;
          break;
        }
      }
    if (clear) seen_by_eye_[size_t(v)] = 1;
  }
}

}  // namespace plenillum
