// The visibility hull: a voxel grid of the space that may block light, carved from what the
// capture itself saw, so that relighting can trace a shadow ray to any light direction or
// position — sharp shadows that move with the light instead of cross-fading between the grid's.
//
// A voxel is solid when something says it may be (it holds a surface point of the depth pass,
// or a shadowed ray crossed it: the grid light from a surface point that frame left in shadow
// is blocked somewhere along it) and nothing says it is empty: it is carved when a ray that
// reached its target passes close to its centre — the eye's ray to each pixel's surface, and
// the grid light's ray from each surface point that frame lit. Space no ray crossed is empty
// (outside a perspective camera's view, nothing there explains a shadow). Carving only near
// voxel centres keeps thin occluders (rafters, chair legs) from being carved away by rays that
// graze them.
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "camera/camera_model.h"
#include "sphere/vec3.h"
#include "sphere/world_frame.h"

namespace plenillum {

// An axis-aligned grid of cubic voxels in the core frame.
struct VoxelGrid {
  Vec3 lo;           // corner of voxel (0, 0, 0)
  double cell = 0;   // edge length of a voxel
  int nx = 0, ny = 0, nz = 0;

  size_t count() const { return size_t(nx) * ny * nz; }
  size_t index(int i, int j, int k) const { return (size_t(i) * ny + j) * nz + k; }
  Vec3 center(int i, int j, int k) const {
    return lo + Vec3{(i + 0.5) * cell, (j + 0.5) * cell, (k + 0.5) * cell};
  }
  double diagonal() const { return cell * std::sqrt(double(nx) * nx + double(ny) * ny + double(nz) * nz); }
};

// The grid around `points` (xyz triples, NaN entries ignored), padded by two voxels: voxels of
// edge min_cell, or coarser where the longest side would need more than `resolution` of them.
// Throws Error when no point is finite.
VoxelGrid hull_grid_around(std::span<const float> points, int resolution, double min_cell = 0);

struct VisibilityHull {
  VoxelGrid grid;
  // One bit per voxel, 1 solid. Each row along k (fixed i, j) fills whole 64-bit words, its bits
  // past nz zero, so a row's face neighbours are word operations (the boundary, the bricks) and
  // a 230×94×230 hull takes 0.6 MB instead of a byte per voxel's 5 MB.
  std::vector<uint64_t> solid_bits;
  int row_words = 0;
  // Empty-space skipping: bricks of kHullBrick³ voxels, each with its Chebyshev distance in
  // bricks to the nearest brick holding a solid voxel (0: it holds one; ≤ 255).
  int bx = 0, by = 0, bz = 0;
  std::vector<uint8_t> brick_clearance;
  // Centres of the solid voxels with an empty (or outside) face neighbour, xyz: a ray reaches
  // the inside of a solid region only through one, so shadow maps splat these alone. They are
  // grouped by their empty face neighbours (bit 0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z): the voxels
  // whose empty faces are `f` are boundary[3·face_groups[f] …  3·face_groups[f + 1]). A ray from
  // the light enters a solid region through a face towards the light, so a shadow map splats
  // only the groups with such a face empty (about two thirds of the voxels), range by range.
  std::vector<float> boundary;
  std::vector<uint32_t> face_groups;  // 65 offsets

  // Every voxel of `g` empty.
  void reset(const VoxelGrid& g) {
    grid = g;
    row_words = (g.nz + 63) / 64;
    solid_bits.assign(size_t(g.nx) * g.ny * row_words, 0);
  }
  const uint64_t* row(int i, int j) const { return solid_bits.data() + (size_t(i) * grid.ny + j) * row_words; }
  bool solid_at(int i, int j, int k) const { return (row(i, j)[k >> 6] >> (k & 63)) & 1; }
  void set_solid(int i, int j, int k) {
    solid_bits[(size_t(i) * grid.ny + j) * row_words + size_t(k >> 6)] |= uint64_t(1) << (k & 63);
  }
  bool empty() const { return solid_bits.empty(); }
};

// Accumulates the carving rays, then makes the hull. Not thread-safe per call; each call is
// parallel inside.
class HullCarver {
 public:
  explicit HullCarver(const VoxelGrid& grid, double center_radius = 0.4);
  // The eye's rays: from `eye` to each pixel's surface point (stopping short by a voxel and a
  // half), or through the whole grid where the pixel saw nothing (NaN point, `rays` gives the
  // direction). points and rays are [pixel][xyz].
  void carve_eye_rays(Vec3 eye, std::span<const float> points, std::span<const float> rays);
  // The same free space read from the depth itself (shadow/depth_carving.cpp), voxel by voxel:
  // carved when every pixel whose ray crosses its bounding sphere sees its surface more than
  // `margin` voxels beyond the sphere (camera in renderer coordinates, `frame` taking them to
  // the core's; points and unit rays as above, width × height). It reaches the voxels between
  // sparse rays, which eye rays miss. Looks only at voxels marked maybe solid so far: call it
  // after mark_shadowed_rays.
  void carve_in_front_of_depth(Vec3 eye, const CameraRays& camera, const WorldFrame& frame,
                               int width, int height, std::span<const float> points,
                               std::span<const float> rays, double margin = 1.0);
  // One grid frame: from each lit pixel's surface point towards `direction` (unit), out of the
  // grid. lit is one byte per pixel.
  void carve_lit_rays(Vec3 direction, std::span<const float> points, std::span<const uint8_t> lit);
  // The same frame's shadowed pixels: the voxels their rays pass near may block the light.
  void mark_shadowed_rays(Vec3 direction, std::span<const float> points,
                          std::span<const uint8_t> shadowed);
  // After a first pass of mark_shadowed_rays (and the depth carving): the voxels that would be
  // solid within `reach` voxels of one holding a surface point become anchors, and every other
  // shadowed-ray mark is forgotten. A second pass of mark_shadowed_rays then marks only the rays
  // that cross no anchor beyond reach + 2.5 voxels from their surface point (nearer anchors may
  // be the ray's own surface): a shadowed ray through a seen occluder is explained by it, and
  // no longer marks the space behind the occluder that no eye ray and no lit ray reached
  // (phantom blockers there speckled the floor behind the demo's pillar). Rays with a nearer
  // blocker, or none seen, mark as in the first pass.
  void anchor_near_surfaces(int reach);
  // Solid: voxels holding a surface point, crossed by a shadowed ray or anchored, that no eye
  // ray crossed and fewer than min_votes light rays did.
  VisibilityHull finish(int min_votes = 1) const;

 private:
  VoxelGrid grid_;
  double radius2_;
  std::vector<uint8_t> seen_by_eye_, maybe_solid_, surface_;
  std::vector<uint8_t> anchored_;  // empty until anchor_near_surfaces
  int anchor_reach_ = 0;
  std::vector<uint32_t> light_votes_;
};

constexpr int kHullBrick = 4;
// Fills what relighting derives from the solid bits: the bricks' clearance (two chamfer passes over
// the 26-neighbourhood) and the boundary voxels.
void derive_hull_acceleration(VisibilityHull& hull);

// How much thicker than its voxels the hull casts shadows, in voxels: a shadow map grows each
// voxel's footprint by this much on every side, and a positional light's shadow ray is blocked
// where it passes this close to a solid voxel's face. The carving erodes a solid's boundary (a
// lit ray passing within 0.4 voxels of a boundary voxel's centre carves it, though the solid may
// fill part of it), so the exact hull cast shadows a little smaller than the captured ones: on
// the Blender light scene at 256×192 the sky light leaking at their outlines was 1.1 % of the
// image's. Measured on the demo (docs/shadows.md, "Relighting"): shadow maps at 0 / 0.1 / 0.15 /
// 0.2 voxels, off-grid light 30.62 / 31.31 / 31.46 / 31.54 dB, environment 34.16 / 34.46 / 34.50
// / 34.45 dB, the Blender Sun 32.49 / 32.55 / 32.69 / 32.56 dB; shadow rays at 0.15 / 0.25
// voxels, spot 37.76 → 38.03 / 38.33 dB, Fig. 8 42.53 → 42.79 / 42.84 dB, the point light
// 45.77 → 45.79 / 45.69 and the area light 50.42 → 50.42 / 50.26 dB.
constexpr double kShadowGrowth = 0.15;

// Whether the ray origin + t·dir, t in [t_start, t_end], misses every solid voxel; a ray that
// leaves the grid is unblocked from there on. dir must be unit. With a `thickness` (voxels,
// below 0.5), the ray is also blocked where a sample along it lies that close to the face of a
// solid face neighbour of its voxel.
bool hull_ray_clear(const VisibilityHull& hull, Vec3 origin, Vec3 dir, double t_start,
                    double t_end, double thickness = 0);

// The distance a shadow ray starts from its surface point, so that it does not hit the voxels
// of the surface itself: 2.5 voxels.
inline double shadow_ray_offset(const VisibilityHull& hull) { return 2.5 * hull.grid.cell; }

// The "visibility_hull" section (docs/format.md): the grid as a small header and the solid bits
// compressed with zstd. decode_hull checks sizes and names `where` in its errors.
std::vector<uint8_t> encode_hull(const VisibilityHull& hull);
VisibilityHull decode_hull(std::span<const uint8_t> bytes, const std::string& where);

}  // namespace plenillum
