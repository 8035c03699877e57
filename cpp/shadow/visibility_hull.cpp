// The visibility hull (see visibility_hull.h): carving, the bricks' clearance, shadow rays and
// the section's bytes.
#include "shadow/visibility_hull.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cstring>
#include <limits>
#include <type_traits>

#include <omp.h>

#include "codec/zstd_buffer.h"
#include "util/error.h"

namespace plenillum {

namespace {

bool finite_point(const float* p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

// The parameter interval [t0, t1] of origin + t·dir inside the grid's box (t0 > t1: misses).
std::pair<double, double> box_interval(const VoxelGrid& g, Vec3 o, Vec3 d) {
  const double lo[3] = {g.lo.x, g.lo.y, g.lo.z};
  const double hi[3] = {g.lo.x + g.nx * g.cell, g.lo.y + g.ny * g.cell, g.lo.z + g.nz * g.cell};
  const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
  double t0 = -std::numeric_limits<double>::infinity(), t1 = -t0;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dd[a]) < 1e-300) {
      if (oo[a] < lo[a] || oo[a] > hi[a]) return {1, 0};
      continue;
    }
    double ta = (lo[a] - oo[a]) / dd[a], tb = (hi[a] - oo[a]) / dd[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return {t0, t1};
}

// Calls visit(voxel index) for every voxel the segment origin + t·dir, t ∈ [t0, t1], crosses
// whose centre lies within sqrt(radius2) of the ray (Amanatides–Woo traversal).
template <class Visit>
void for_each_voxel_near_ray(const VoxelGrid& g, Vec3 o, Vec3 d, double t0, double t1,
                             double radius2, Visit&& visit) {
  auto [b0, b1] = box_interval(g, o, d);
  t0 = std::max(t0, b0);
  t1 = std::min(t1, b1);
  if (!(t0 < t1)) return;
  const Vec3 start = o + d * t0;
  int cell[3] = {int((start.x - g.lo.x) / g.cell), int((start.y - g.lo.y) / g.cell),
                 int((start.z - g.lo.z) / g.cell)};
  const int n[3] = {g.nx, g.ny, g.nz};
  const double dd[3] = {d.x, d.y, d.z}, lo[3] = {g.lo.x, g.lo.y, g.lo.z},
               oo[3] = {o.x, o.y, o.z};
  int step[3];
  double t_next[3], t_delta[3];
  for (int a = 0; a < 3; ++a) {
    cell[a] = std::clamp(cell[a], 0, n[a] - 1);
    step[a] = dd[a] > 0 ? 1 : -1;
    if (std::abs(dd[a]) < 1e-300) {
      t_next[a] = t_delta[a] = std::numeric_limits<double>::infinity();
      continue;
    }
    double boundary = lo[a] + (cell[a] + (dd[a] > 0 ? 1 : 0)) * g.cell;
    t_next[a] = (boundary - oo[a]) / dd[a];
    t_delta[a] = g.cell / std::abs(dd[a]);
  }
  for (double t = t0; t <= t1;) {
    Vec3 c = g.center(cell[0], cell[1], cell[2]) - o;
    double along = dot(c, d);
    if (dot(c, c) - along * along <= radius2 && along >= t0 - g.cell && along <= t1 + g.cell) {
      if constexpr (std::is_same_v<decltype(visit(size_t(0))), bool>) {
        if (!visit(g.index(cell[0], cell[1], cell[2]))) return;  // the visitor has seen enough
      } else {
        visit(g.index(cell[0], cell[1], cell[2]));
      }
    }
    int a = t_next[0] < t_next[1] ? (t_next[0] < t_next[2] ? 0 : 2) : (t_next[1] < t_next[2] ? 1 : 2);
    t = t_next[a];
    cell[a] += step[a];
    if (cell[a] < 0 || cell[a] >= n[a]) return;
    t_next[a] += t_delta[a];
  }
}

// For each pixel whose mask is set, the voxels near the grid light's ray from its surface
// point towards `direction` (from two voxels off the surface out of the grid), in parallel;
// rays whose surface point `skip(origin)` is true for are left out.
template <class Visit, class Skip>
void for_each_frame_ray(const VoxelGrid& g, Vec3 direction, std::span<const float> points,
                        std::span<const uint8_t> mask, double radius2, Visit&& visit, Skip&& skip) {
  const long pixels = long(mask.size());
  const double offset = 2.0 * g.cell, far = g.diagonal() + g.cell;
#pragma omp parallel for schedule(dynamic, 256)
  for (long i = 0; i < pixels; ++i) {
    if (!mask[i]) continue;
    const float* p = points.data() + 3 * i;
    if (!finite_point(p)) continue;
    const Vec3 o{p[0], p[1], p[2]};
    if (skip(o)) continue;
    for_each_voxel_near_ray(g, o, direction, offset, far, radius2, visit);
  }
}

}  // namespace

VoxelGrid hull_grid_around(std::span<const float> points, int resolution, double min_cell) {
  if (resolution < 8) throw Error("visibility hull: a resolution of at least 8 voxels is needed");
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  bool any = false;
  for (size_t i = 0; i + 2 < points.size(); i += 3) {
    const float* p = points.data() + i;
    if (!finite_point(p)) continue;
    any = true;
    lo = {std::min(lo.x, double(p[0])), std::min(lo.y, double(p[1])), std::min(lo.z, double(p[2]))};
    hi = {std::max(hi.x, double(p[0])), std::max(hi.y, double(p[1])), std::max(hi.z, double(p[2]))};
  }
  if (!any) throw Error("visibility hull: no pixel of the depth pass sees a surface");
  Vec3 size = hi - lo;
  double longest = std::max({size.x, size.y, size.z, 1e-6});
  VoxelGrid g;
  g.cell = std::max(longest / (resolution - 4), min_cell);
  g.lo = lo - Vec3{2 * g.cell, 2 * g.cell, 2 * g.cell};
  g.nx = int(std::ceil(size.x / g.cell)) + 4;
  g.ny = int(std::ceil(size.y / g.cell)) + 4;
  g.nz = int(std::ceil(size.z / g.cell)) + 4;
  return g;
}

HullCarver::HullCarver(const VoxelGrid& grid, double center_radius)
    : grid_(grid),
      radius2_(center_radius * center_radius * grid.cell * grid.cell),
      seen_by_eye_(grid.count(), 0),
      maybe_solid_(grid.count(), 0),
      surface_(grid.count(), 0),
      light_votes_(grid.count(), 0) {}

void HullCarver::carve_eye_rays(Vec3 eye, std::span<const float> points,
                                std::span<const float> rays) {
  const long pixels = long(points.size() / 3);
  const double far = grid_.diagonal() + length(eye - grid_.lo) + grid_.cell;
#pragma omp parallel for schedule(dynamic, 256)
  for (long i = 0; i < pixels; ++i) {
    const float* p = points.data() + 3 * i;
    const float* r = rays.data() + 3 * i;
    Vec3 d;
    double t1 = far;
    if (finite_point(p)) {
      const int vi = int((p[0] - grid_.lo.x) / grid_.cell), vj = int((p[1] - grid_.lo.y) / grid_.cell),
                vk = int((p[2] - grid_.lo.z) / grid_.cell);
      if (vi >= 0 && vj >= 0 && vk >= 0 && vi < grid_.nx && vj < grid_.ny && vk < grid_.nz) {
        std::atomic_ref<uint8_t>(maybe_solid_[grid_.index(vi, vj, vk)]).store(1, std::memory_order_relaxed);
        std::atomic_ref<uint8_t>(surface_[grid_.index(vi, vj, vk)]).store(1, std::memory_order_relaxed);
      }
      Vec3 to = Vec3{p[0], p[1], p[2]} - eye;
      t1 = length(to) - 1.5 * grid_.cell;
      if (t1 <= 0) continue;
      d = to * (1.0 / length(to));
    } else {
      d = normalize(Vec3{r[0], r[1], r[2]});
    }
    for_each_voxel_near_ray(grid_, eye, d, 0, t1, radius2_, [&](size_t v) {
      std::atomic_ref<uint8_t>(seen_by_eye_[v]).store(1, std::memory_order_relaxed);
    });
  }
}

void HullCarver::carve_lit_rays(Vec3 direction, std::span<const float> points,
                                std::span<const uint8_t> lit) {
  for_each_frame_ray(
      grid_, direction, points, lit, radius2_,
      [&](size_t v) { std::atomic_ref<uint32_t>(light_votes_[v]).fetch_add(1, std::memory_order_relaxed); },
      [](Vec3) { return false; });
}

void HullCarver::mark_shadowed_rays(Vec3 direction, std::span<const float> points,
                                    std::span<const uint8_t> shadowed) {
  const double far = grid_.diagonal() + grid_.cell;
  const double cross2 = 0.75 * grid_.cell * grid_.cell;  // the voxels a ray passes through
  const double check_from = (anchor_reach_ + 2.5) * grid_.cell;
  // After anchor_near_surfaces: whether an anchor on the ray explains its shadow.
  auto explained = [&](Vec3 o) {
    if (anchored_.empty()) return false;
    bool found = false;
    for_each_voxel_near_ray(grid_, o, direction, check_from, far, cross2, [&](size_t v) {
      found = anchored_[v] != 0;
      return !found;
    });
    return found;
  };
  for_each_frame_ray(
      grid_, direction, points, shadowed, radius2_,
      [&](size_t v) { std::atomic_ref<uint8_t>(maybe_solid_[v]).store(1, std::memory_order_relaxed); },
      explained);
}

void HullCarver::anchor_near_surfaces(int reach) {
  const VoxelGrid& g = grid_;
  // Within `reach` voxels (Chebyshev) of a surface voxel: a separable running max per axis.
  std::vector<uint8_t> near(surface_);
  const int n[3] = {g.nx, g.ny, g.nz};
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<uint8_t> out(near.size(), 0);
    const long lines = long(g.count()) / n[axis];
#pragma omp parallel for schedule(static)
    for (long l = 0; l < lines; ++l) {
      int ijk[3];
      // The line's fixed coordinates: l enumerates the other two axes.
      const int a = (axis + 1) % 3, b = (axis + 2) % 3;
      ijk[a] = int(l / n[b]), ijk[b] = int(l % n[b]);
      auto at = [&](int t) {
        ijk[axis] = t;
        return g.index(ijk[0], ijk[1], ijk[2]);
      };
      // Forwards from the last near voxel behind, then backwards from the next one ahead.
      for (int t = 0, last = -(1 << 30); t < n[axis]; ++t) {
        if (near[at(t)]) last = t;
        if (t - last <= reach) out[at(t)] = 1;
      }
      for (int t = n[axis] - 1, next = 1 << 30; t >= 0; --t) {
        if (near[at(t)]) next = t;
        if (next - t <= reach) out[at(t)] = 1;
      }
    }
    near.swap(out);
  }
  anchored_.assign(g.count(), 0);
  for (size_t v = 0; v < g.count(); ++v) {
    anchored_[v] = near[v] && maybe_solid_[v] && !seen_by_eye_[v] && light_votes_[v] == 0;
    maybe_solid_[v] = surface_[v];
  }
  anchor_reach_ = reach;
}

VisibilityHull HullCarver::finish(int min_votes) const {
  VisibilityHull hull;
  hull.reset(grid_);
  const uint32_t votes = uint32_t(std::max(1, min_votes));
  const long rows = long(grid_.nx) * grid_.ny;
#pragma omp parallel for schedule(static)
  for (long r = 0; r < rows; ++r) {
    const int i = int(r / grid_.ny), j = int(r % grid_.ny);
    for (int k = 0; k < grid_.nz; ++k) {
      const size_t v = grid_.index(i, j, k);
      const bool marked = maybe_solid_[v] || (!anchored_.empty() && anchored_[v]);
      if (marked && !seen_by_eye_[v] && light_votes_[v] < votes) hull.set_solid(i, j, k);
    }
  }
  derive_hull_acceleration(hull);
  return hull;
}

namespace {

// Word w of row (i, j)'s face masks: masks[f] has bit k set where voxel k is solid and its face
// neighbour f (0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z) is empty or outside the grid. `outside` is a
// row of zeros; the bits past nz are zero, so the last voxel's +z neighbour is empty.
void row_face_masks(const VisibilityHull& hull, int i, int j, int w, const uint64_t* outside,
                    std::array<uint64_t, 6>& masks) {
  const VoxelGrid& g = hull.grid;
  auto row = [&](int a, int b) { return a < 0 || b < 0 || a >= g.nx || b >= g.ny ? outside : hull.row(a, b); };
  const uint64_t* s = row(i, j);
  const uint64_t below = (s[w] << 1) | (w > 0 ? s[w - 1] >> 63 : 0);
  const uint64_t above = (s[w] >> 1) | (w + 1 < hull.row_words ? s[w + 1] << 63 : 0);
  masks = {s[w] & ~row(i - 1, j)[w], s[w] & ~row(i + 1, j)[w], s[w] & ~row(i, j - 1)[w],
           s[w] & ~row(i, j + 1)[w], s[w] & ~below,             s[w] & ~above};
}

// In parallel over slabs of i, each thread's slabs contiguous (static schedule): a first pass
// counts each thread's voxels per face set, a second writes them at their places in one list.
// The same list, in the same order (i, j, then k), as one thread makes, and nothing regrown.
void collect_boundary(VisibilityHull& hull) {
  const VoxelGrid& g = hull.grid;
  const std::vector<uint64_t> outside(size_t(hull.row_words), 0);
  // Calls visit(faces, i, j, k) for each solid voxel of slab i with an empty face neighbour.
  auto for_each_boundary_voxel = [&](int i, auto&& visit) {
    std::array<uint64_t, 6> masks;
    for (int j = 0; j < g.ny; ++j)
      for (int w = 0; w < hull.row_words; ++w) {
        row_face_masks(hull, i, j, w, outside.data(), masks);
        for (uint64_t any = masks[0] | masks[1] | masks[2] | masks[3] | masks[4] | masks[5]; any;
             any &= any - 1) {
          const int bit = std::countr_zero(any);
          uint8_t faces = 0;
          for (int f = 0; f < 6; ++f) faces |= uint8_t(((masks[size_t(f)] >> bit) & 1) << f);
          visit(faces, i, j, 64 * w + bit);
        }
      }
  };
  std::vector<std::array<uint32_t, 64>> counts;  // [thread][faces]
  std::vector<std::array<uint32_t, 64>> at;      // where each thread writes its next voxel
  hull.face_groups.assign(65, 0);
#pragma omp parallel
  {
#pragma omp single
    counts.assign(size_t(omp_get_num_threads()), {}), at.resize(counts.size());
    const size_t me = size_t(omp_get_thread_num());
#pragma omp for schedule(static)
    for (int i = 0; i < g.nx; ++i)
      for_each_boundary_voxel(i, [&](uint8_t f, int, int, int) { ++counts[me][f]; });
#pragma omp single
    {
      uint32_t total = 0;
      for (int f = 0; f < 64; ++f) {
        for (size_t t = 0; t < counts.size(); ++t) at[t][size_t(f)] = total, total += counts[t][size_t(f)];
        hull.face_groups[size_t(f) + 1] = total;
      }
      hull.boundary.resize(size_t(total) * 3);
    }
#pragma omp for schedule(static)
    for (int i = 0; i < g.nx; ++i)
      for_each_boundary_voxel(i, [&](uint8_t f, int ii, int j, int k) {
        const Vec3 c = g.center(ii, j, k);
        float* out = hull.boundary.data() + size_t(at[me][f]++) * 3;
        out[0] = float(c.x), out[1] = float(c.y), out[2] = float(c.z);
      });
  }
}

// Bricks padded by one on every side, so the chamfer passes read their 26 neighbours without
// bounds checks; the padding stays at the cap (255) and never lowers a neighbour.
struct PaddedBricks {
  int bx, by, bz;
  std::vector<uint8_t> d;
  size_t at(int i, int j, int k) const { return (size_t(i + 1) * (by + 2) + (j + 1)) * (bz + 2) + (k + 1); }
  ptrdiff_t offset(int di, int dj, int dk) const {
    return (ptrdiff_t(di) * (by + 2) + dj) * (bz + 2) + dk;
  }
};

// Which bricks hold a solid voxel. A brick is 4 bits of a row's word (kHullBrick divides 64),
// so each word's nonzero nibbles name the bricks it marks.
void mark_solid_bricks(const VisibilityHull& hull, PaddedBricks& b) {
  static_assert(64 % kHullBrick == 0 && kHullBrick == 4);
  const VoxelGrid& g = hull.grid;
  constexpr uint64_t kNibbleLow = 0x1111111111111111ull;
#pragma omp parallel for schedule(static)
  for (int bi = 0; bi < b.bx; ++bi)
    for (int i = bi * kHullBrick; i < std::min(g.nx, (bi + 1) * kHullBrick); ++i)
      for (int j = 0; j < g.ny; ++j)
        for (int w = 0; w < hull.row_words; ++w) {
          const uint64_t x = hull.row(i, j)[w];
          for (uint64_t nibbles = (x | x >> 1 | x >> 2 | x >> 3) & kNibbleLow; nibbles;
               nibbles &= nibbles - 1)
            b.d[b.at(bi, j / kHullBrick, (64 * w + std::countr_zero(nibbles)) / kHullBrick)] = 0;
        }
}

void compute_brick_clearance(VisibilityHull& hull) {
  const VoxelGrid& g = hull.grid;
  const int B = kHullBrick;
  PaddedBricks b{(g.nx + B - 1) / B, (g.ny + B - 1) / B, (g.nz + B - 1) / B, {}};
  b.d.assign(size_t(b.bx + 2) * (b.by + 2) * (b.bz + 2), 255);
  mark_solid_bricks(hull, b);
  // Chebyshev distance: a forward and a backward raster pass over the 26-neighbourhood, each
  // reading the 13 neighbours the pass has already visited.
  std::array<ptrdiff_t, 13> before;
  int n = 0;
  for (int di = -1; di <= 1; ++di)
    for (int dj = -1; dj <= 1; ++dj)
      for (int dk = -1; dk <= 1; ++dk)
        if (di * 9 + dj * 3 + dk < 0) before[size_t(n++)] = b.offset(di, dj, dk);
  auto relax = [&](uint8_t* c, int sign) {
    int best = *c;
    for (ptrdiff_t o : before) best = std::min(best, c[sign * o] + 1);
    *c = uint8_t(best);
  };
  for (int i = 0; i < b.bx; ++i)
    for (int j = 0; j < b.by; ++j)
      for (int k = 0; k < b.bz; ++k) relax(&b.d[b.at(i, j, k)], +1);
  for (int i = b.bx - 1; i >= 0; --i)
    for (int j = b.by - 1; j >= 0; --j)
      for (int k = b.bz - 1; k >= 0; --k) relax(&b.d[b.at(i, j, k)], -1);
  hull.bx = b.bx, hull.by = b.by, hull.bz = b.bz;
  hull.brick_clearance.resize(size_t(b.bx) * b.by * b.bz);
  for (int i = 0; i < b.bx; ++i)
    for (int j = 0; j < b.by; ++j)
      std::memcpy(&hull.brick_clearance[(size_t(i) * b.by + j) * b.bz], &b.d[b.at(i, j, 0)], size_t(b.bz));
}

}  // namespace

void derive_hull_acceleration(VisibilityHull& hull) {
  compute_brick_clearance(hull);
  collect_boundary(hull);
}

namespace {
// Whether sample p (in voxel i, j, k) lies within `thick` voxels of a solid face neighbour.
// fx, fy, fz: its position inside the voxel, 0 to 1 per axis.
bool near_solid_face(const VisibilityHull& hull, double fx, double fy, double fz, int i, int j,
                     int k, double thick) {
  const VoxelGrid& g = hull.grid;
  return (fx < thick && i > 0 && hull.solid_at(i - 1, j, k)) ||
         (fx > 1 - thick && i + 1 < g.nx && hull.solid_at(i + 1, j, k)) ||
         (fy < thick && j > 0 && hull.solid_at(i, j - 1, k)) ||
         (fy > 1 - thick && j + 1 < g.ny && hull.solid_at(i, j + 1, k)) ||
         (fz < thick && k > 0 && hull.solid_at(i, j, k - 1)) ||
         (fz > 1 - thick && k + 1 < g.nz && hull.solid_at(i, j, k + 1));
}
}  // namespace

bool hull_ray_clear(const VisibilityHull& hull, Vec3 o, Vec3 d, double t_start, double t_end,
                    double thickness) {
  const VoxelGrid& g = hull.grid;
  auto [b0, b1] = box_interval(g, o, d);
  double t = std::max(t_start, b0), t1 = std::min(t_end, b1);
  const double fine = 0.5 * g.cell, brick = kHullBrick * g.cell, inv = 1.0 / g.cell;
  while (t < t1) {
    const Vec3 p = o + d * t;
    const double u = (p.x - g.lo.x) * inv, v = (p.y - g.lo.y) * inv, w = (p.z - g.lo.z) * inv;
    const int i = int(u), j = int(v), k = int(w);
    if (i < 0 || j < 0 || k < 0 || i >= g.nx || j >= g.ny || k >= g.nz) {
      t += fine;  // rounding at the box's faces
      continue;
    }
    int c = hull.brick_clearance[(size_t(i / kHullBrick) * hull.by + j / kHullBrick) * hull.bz +
                                 k / kHullBrick];
    if (c == 0) {
      if (hull.solid_at(i, j, k)) return false;
      if (thickness > 0 && near_solid_face(hull, u - i, v - j, w - k, i, j, k, thickness))
        return false;
      t += fine;
    } else {
      t += std::max(fine, (c - 1) * brick + fine);
    }
  }
  return true;
}

namespace {
constexpr uint32_t kHullMagic = 0x4c4c5548;  // "HULL"
void put_f64(std::vector<uint8_t>& out, double v) {
  uint8_t b[8];
  std::memcpy(b, &v, 8);
  out.insert(out.end(), b, b + 8);
}
void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  for (int s = 0; s < 32; s += 8) out.push_back(uint8_t(v >> s));
}
uint32_t get_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
double get_f64(const uint8_t* p) {
  double v;
  std::memcpy(&v, p, 8);
  return v;
}
constexpr size_t kHullHeaderBytes = 4 + 4 * 8 + 3 * 4;
// The 64 bits of `bits` from bit `at` on (bit b of byte n is bit 8·n + b); bits has 8 bytes
// past the last one `at` can name.
uint64_t read_bits(const std::vector<uint8_t>& bits, size_t at) {
  const size_t byte = at / 8;
  const int shift = int(at % 8);
  uint64_t word = 0;
  for (int b = 0; b < 8; ++b) word |= uint64_t(bits[byte + size_t(b)]) << (8 * b);
  if (shift) word = (word >> shift) | (uint64_t(bits[byte + 8]) << (64 - shift));
  return word;
}
}  // namespace

std::vector<uint8_t> encode_hull(const VisibilityHull& hull) {
  const VoxelGrid& g = hull.grid;
  // The section keeps the voxels' bits in index order, rows unpadded.
  std::vector<uint8_t> bits((g.count() + 7) / 8, 0);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j)
      for (int k = 0; k < g.nz; ++k)
        if (hull.solid_at(i, j, k)) {
          const size_t v = g.index(i, j, k);
          bits[v / 8] |= uint8_t(1u << (v % 8));
        }
  std::vector<uint8_t> out;
  put_u32(out, kHullMagic);
  put_f64(out, g.lo.x);
  put_f64(out, g.lo.y);
  put_f64(out, g.lo.z);
  put_f64(out, g.cell);
  put_u32(out, uint32_t(g.nx));
  put_u32(out, uint32_t(g.ny));
  put_u32(out, uint32_t(g.nz));
  std::vector<uint8_t> packed = zstd_compress(bits.data(), bits.size(), 19);
  out.insert(out.end(), packed.begin(), packed.end());
  return out;
}

VisibilityHull decode_hull(std::span<const uint8_t> bytes, const std::string& where) {
  if (bytes.size() < kHullHeaderBytes || get_u32(bytes.data()) != kHullMagic)
    throw Error(where + ": the visibility_hull section is truncated or not a hull");
  VisibilityHull hull;
  VoxelGrid& g = hull.grid;
  const uint8_t* p = bytes.data() + 4;
  g.lo = {get_f64(p), get_f64(p + 8), get_f64(p + 16)};
  g.cell = get_f64(p + 24);
  g.nx = int(get_u32(p + 32));
  g.ny = int(get_u32(p + 36));
  g.nz = int(get_u32(p + 40));
  const bool sane = std::isfinite(g.lo.x) && std::isfinite(g.lo.y) && std::isfinite(g.lo.z) &&
                    std::isfinite(g.cell) && g.cell > 0 && g.nx > 0 && g.ny > 0 && g.nz > 0 &&
                    g.nx <= 4096 && g.ny <= 4096 && g.nz <= 4096 &&
                    g.count() <= (size_t(1) << 31);
  if (!sane) throw Error(where + ": the visibility_hull section's grid is invalid");
  std::vector<uint8_t> bits =
      zstd_decompress(bytes.data() + kHullHeaderBytes, bytes.size() - kHullHeaderBytes,
                      (g.count() + 7) / 8, where + ": visibility_hull");
  bits.resize(bits.size() + 8, 0);  // read_bits reads a word past any position
  hull.reset(g);
  const long rows = long(g.nx) * g.ny;
#pragma omp parallel for schedule(static)
  for (long r = 0; r < rows; ++r) {
    uint64_t* row = hull.solid_bits.data() + size_t(r) * hull.row_words;
    for (int w = 0; w < hull.row_words; ++w) {
      const int n = std::min(64, g.nz - 64 * w);
      const uint64_t word = read_bits(bits, size_t(r) * g.nz + 64 * size_t(w));
      row[w] = n == 64 ? word : word & ((uint64_t(1) << n) - 1);
    }
  }
  derive_hull_acceleration(hull);
  return hull;
}

}  // namespace plenillum
