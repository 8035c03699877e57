// The visibility hull against a closed form: a slab floating over a floor, seen from above.
// Carved from the eye's rays and from analytic shadow masks at a coarse grid of light
// directions, the hull must then predict the slab's shadow at directions between the grid's,
// which no per-pixel interpolation of the masks can.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "relight/positional.h"
#include "shadow/shadow_layer.h"
#include "shadow/visibility_hull.h"
#include "sphere/grid.h"
#include "util/error.h"

namespace plenillum {
namespace {

// The slab [−0.3, 0.3] × [0.8, 1.0] × [−0.3, 0.3] (raised by `lift`) and the floor y = 0,
// x, z ∈ [−2, 2].
constexpr double kSlabLo[3] = {-0.3, 0.8, -0.3}, kSlabHi[3] = {0.3, 1.0, 0.3};

bool ray_hits_slab(Vec3 o, Vec3 d, double lift = 0) {
  const double lo[3] = {kSlabLo[0], kSlabLo[1] + lift, kSlabLo[2]},
               hi[3] = {kSlabHi[0], kSlabHi[1] + lift, kSlabHi[2]};
  double t0 = 1e-9, t1 = 1e30;
  const double oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z};
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dd[a]) < 1e-12) {
      if (oo[a] < lo[a] || oo[a] > hi[a]) return false;
      continue;
    }
    double ta = (lo[a] - oo[a]) / dd[a], tb = (hi[a] - oo[a]) / dd[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

struct SlabScene {
  double lift = 0;
  Vec3 eye{0.9, 3.0, -0.7};
  std::vector<float> points, rays;  // floor samples the eye sees, and the slab's top
  std::vector<Vec3> floor;
};

SlabScene make_scene(double lift = 0) {
  SlabScene s;
  s.lift = lift;
  s.eye.y += lift;
  auto add = [&](Vec3 p) {
    Vec3 r = normalize(p - s.eye);
    s.points.insert(s.points.end(), {float(p.x), float(p.y), float(p.z)});
    s.rays.insert(s.rays.end(), {float(r.x), float(r.y), float(r.z)});
  };
  for (int i = 0; i < 160; ++i)
    for (int j = 0; j < 160; ++j) {
      Vec3 p{-2 + 4 * (i + 0.5) / 160, 0, -2 + 4 * (j + 0.5) / 160};
      if (ray_hits_slab(s.eye, normalize(p - s.eye), lift)) continue;  // hidden from the eye
      add(p);
      s.floor.push_back(p);
    }
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 24; ++j)
      add(Vec3{-0.3 + 0.6 * (i + 0.5) / 24, 1.0 + lift, -0.3 + 0.6 * (j + 0.5) / 24});
  return s;
}

// The analytic masks of grid direction d: lit and shadowed floor and slab points.
void slab_masks(const SlabScene& s, Vec3 d, std::vector<uint8_t>& lit, std::vector<uint8_t>& shadowed) {
  const size_t n = s.points.size() / 3;
  lit.resize(n), shadowed.resize(n);
  for (size_t p = 0; p < n; ++p) {
    const Vec3 x{s.points[3 * p], s.points[3 * p + 1], s.points[3 * p + 2]};
    const bool blocked = ray_hits_slab(x + d * 1e-6, d, s.lift);
    lit[p] = d.y > 0.05 && !blocked;
    shadowed[p] = d.y > 0.05 && blocked;
  }
}

// anchor_reach > 0: a second pass of the shadowed rays after anchor_near_surfaces, as the
// encoder does (encode/shadow_encode.cpp). Without lit rays (`lit_rays` false) nothing but the
// eye carves.
VisibilityHull carve(const SlabScene& s, const SphereGrid& grid, int anchor_reach = 0,
                     bool lit_rays = true) {
  HullCarver carver(hull_grid_around(s.points, 96));
  carver.carve_eye_rays(s.eye, s.points, s.rays);
  std::vector<uint8_t> lit, shadowed;
  for (int i = 0; i < grid.size(); ++i) {
    slab_masks(s, grid.direction(i), lit, shadowed);
    if (lit_rays) carver.carve_lit_rays(grid.direction(i), s.points, lit);
    carver.mark_shadowed_rays(grid.direction(i), s.points, shadowed);
  }
  if (anchor_reach > 0) {
    carver.anchor_near_surfaces(anchor_reach);
    for (int i = 0; i < grid.size(); ++i) {
      slab_masks(s, grid.direction(i), lit, shadowed);
      carver.mark_shadowed_rays(grid.direction(i), s.points, shadowed);
    }
  }
  return carver.finish();
}

void expect_shadow_between_grid_directions(int anchor_reach) {
  const SlabScene scene = make_scene();
  const SphereGrid grid(GridSpec{6, 12, GridLayout::gauss_legendre});  // ~30° steps
  const VisibilityHull hull = carve(scene, grid, anchor_reach);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0, 1);
  int tested = 0, agreed = 0, shadowed = 0, shadow_found = 0;
  for (int trial = 0; trial < 40; ++trial) {
    // Off-grid directions above 35° elevation, where the slab's shadow falls on the floor.
    double elevation = (35 + 50 * u(rng)) * M_PI / 180, azimuth = 2 * M_PI * u(rng);
    Vec3 d{std::cos(elevation) * std::cos(azimuth), std::sin(elevation),
           std::cos(elevation) * std::sin(azimuth)};
    for (size_t p = 0; p < scene.floor.size(); p += 7) {
      const Vec3 x = scene.floor[p];
      const bool truth = !ray_hits_slab(x + d * 1e-6, d);
      const bool traced = hull_ray_clear(hull, x, d, shadow_ray_offset(hull), 1e30);
      ++tested;
      agreed += truth == traced;
      if (!truth) {
        ++shadowed;
        shadow_found += !traced;
      }
    }
  }
  ASSERT_GT(shadowed, 200);
  // The shadow's edge is found to within about a voxel (4.3 / 92 units): a few pixels of the
  // band are off, nowhere near the ~30° ambiguity between grid directions.
  EXPECT_GT(double(agreed) / tested, 0.985) << agreed << " of " << tested;
  EXPECT_GT(double(shadow_found) / shadowed, 0.93) << shadow_found << " of " << shadowed;
}

TEST(VisibilityHull, PredictsTheShadowBetweenGridDirections) { expect_shadow_between_grid_directions(0); }
TEST(VisibilityHull, PredictsTheShadowBetweenGridDirectionsWithAnchors) {
  expect_shadow_between_grid_directions(12);
}

TEST(VisibilityHull, OccludersAreSolidAndOpenSpaceIsEmpty) {
  const SlabScene scene = make_scene();
  const VisibilityHull hull = carve(scene, SphereGrid(GridSpec{6, 12, GridLayout::gauss_legendre}));
  const VoxelGrid& g = hull.grid;
  auto solid_at = [&](Vec3 p) {
    int i = int((p.x - g.lo.x) / g.cell), j = int((p.y - g.lo.y) / g.cell),
        k = int((p.z - g.lo.z) / g.cell);
    return hull.solid_at(i, j, k);
  };
  EXPECT_TRUE(solid_at({0.0, 0.9, 0.0}));    // inside the slab
  EXPECT_FALSE(solid_at({1.2, 1.5, 1.2}));   // open air the eye and the light crossed
  EXPECT_FALSE(solid_at({0.0, 0.4, -1.0}));  // air beside the slab
  EXPECT_FALSE(solid_at({-1.9, 0.9, -1.9}));  // a corner of the box no shadowed ray crossed
}

// Under a slab raised 0.8 above the floor lies space the eye never sees, more than the anchors'
// reach (12 voxels of 0.043) from any surface. With no lit rays to carve it (what leaves the
// demo's phantoms behind its pillar: space the sparse lit rays missed), the shadowed rays
// from the floor mark it on their way through the slab. A second pass, in which the slab (seen
// from above) explains those rays, leaves it empty and keeps the slab.
TEST(VisibilityHull, AnchorsEmptyTheUnseenSpaceBehindAnOccluder) {
  const SlabScene scene = make_scene(0.8);
  const SphereGrid grid(GridSpec{6, 12, GridLayout::gauss_legendre});
  const VisibilityHull one = carve(scene, grid, 0, false), two = carve(scene, grid, 12, false);
  const VoxelGrid& g = one.grid;
  auto count_solid = [&](const VisibilityHull& h, Vec3 lo, Vec3 hi) {
    int solid = 0, all = 0;
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.ny; ++j)
        for (int k = 0; k < g.nz; ++k) {
          const Vec3 c = g.center(i, j, k);
          if (c.x < lo.x || c.y < lo.y || c.z < lo.z || c.x > hi.x || c.y > hi.y || c.z > hi.z) continue;
          ++all;
          solid += h.solid_at(i, j, k);
        }
    return std::pair{solid, all};
  };
  // Well inside the slab, and the unseen air between it and the floor.
  const Vec3 slab_lo{-0.25, 1.65, -0.25}, slab_hi{0.25, 1.75, 0.25};
  const Vec3 under_lo{-0.25, 0.7, -0.25}, under_hi{0.25, 1.0, 0.25};
  const auto [slab_one, slab_all] = count_solid(one, slab_lo, slab_hi);
  const auto [slab_two, slab_all2] = count_solid(two, slab_lo, slab_hi);
  const auto [under_one, under_all] = count_solid(one, under_lo, under_hi);
  const auto [under_two, under_all2] = count_solid(two, under_lo, under_hi);
  EXPECT_EQ(slab_one, slab_all);
  EXPECT_EQ(slab_two, slab_all2);
  EXPECT_GT(under_one, under_all / 3) << under_one << " of " << under_all;  // measured 501 of 1008
  EXPECT_LT(under_two, under_all / 50) << under_two << " of " << under_all2;
  std::printf("under the slab: %d of %d voxels solid in one pass, %d in two\n", under_one, under_all, under_two);
}

TEST(VisibilityHull, SectionRoundTripsAndRejectsCorruptBytes) {
  const SlabScene scene = make_scene();
  const VisibilityHull hull = carve(scene, SphereGrid(GridSpec{4, 8, GridLayout::gauss_legendre}));
  std::vector<uint8_t> bytes = encode_hull(hull);
  VisibilityHull back = decode_hull(bytes, "test.pif");
  EXPECT_EQ(back.solid_bits, hull.solid_bits);
  EXPECT_EQ(back.brick_clearance, hull.brick_clearance);
  EXPECT_EQ(back.grid.nx, hull.grid.nx);
  std::vector<uint8_t> truncated(bytes.begin(), bytes.begin() + 20);
  EXPECT_THROW(decode_hull(truncated, "test.pif"), Error);
  std::vector<uint8_t> bad = bytes;
  bad[bytes.size() - 3] ^= 0xff;  // inside the zstd frame
  EXPECT_THROW(decode_hull(bad, "test.pif"), Error);
  std::vector<uint8_t> absurd = bytes;
  absurd[36] = 0xff, absurd[37] = 0xff, absurd[38] = 0xff;  // nx = 16 million
  EXPECT_THROW(decode_hull(absurd, "test.pif"), Error);
}

TEST(ShadowLayer, SelectorRoundTrips) {
  std::vector<uint8_t> traced(1000);
  for (size_t i = 0; i < traced.size(); ++i) traced[i] = (i * 7919) % 3 == 0;
  EXPECT_EQ(decode_selector(encode_selector(traced), traced.size(), "t"), traced);
  EXPECT_THROW(decode_selector(encode_selector(traced), 1009, "t"), Error);  // 127 bytes, not 125
}

// The shadow map (boundary voxels facing the light, splatted row by row) against an independent
// ray march through the same hull, from every floor point, at off-grid directions away from the
// eye (whose own direction hides the slab's shadow).
TEST(ShadowLayer, ShadowMapMatchesTheRayMarch) {
  const SlabScene scene = make_scene();
  const VisibilityHull hull = carve(scene, SphereGrid(GridSpec{6, 12, GridLayout::gauss_legendre}));
  std::vector<float> floor;
  for (const Vec3& p : scene.floor) floor.insert(floor.end(), {float(p.x), float(p.y), float(p.z)});
  std::vector<float> visibility;
  for (const Vec3 d : {Vec3{0.5, 0.6, 0.6}, Vec3{-0.6, 0.5, 0.4}, Vec3{-0.4, 0.7, -0.6}}) {
    const Vec3 u = normalize(d);
    hull_visibility(hull, floor, u, nullptr, visibility);
    size_t agree = 0, shadowed = 0;
    for (size_t i = 0; i < scene.floor.size(); ++i) {
      const bool clear = hull_ray_clear(hull, scene.floor[i], u, shadow_ray_offset(hull), 1e9);
      agree += clear == (visibility[i] > 0.5f);
      shadowed += !clear;
    }
    EXPECT_GT(shadowed, 200u) << "the slab shadows part of the floor " << d.x << "," << d.y;
    EXPECT_GE(double(agree) / double(scene.floor.size()), 0.995)
        << d.x << "," << d.y << "," << d.z << ": " << agree << " of " << scene.floor.size();
  }
}

// The footprint growth (kShadowGrowth) only widens shadows, by a fraction of a voxel: the
// map with it shadows every floor point the exact map does, and the points it adds lie where
// the slab's shadow, moved by at most half a voxel across the light, reaches them.
TEST(ShadowLayer, FootprintGrowthWidensShadowsByAFractionOfAVoxel) {
  const SlabScene scene = make_scene();
  const VisibilityHull hull = carve(scene, SphereGrid(GridSpec{6, 12, GridLayout::gauss_legendre}));
  std::vector<float> floor;
  for (const Vec3& p : scene.floor) floor.insert(floor.end(), {float(p.x), float(p.y), float(p.z)});
  std::vector<float> exact, grown;
  size_t added_all = 0;
  for (const Vec3 d : {Vec3{0.5, 0.6, 0.6}, Vec3{-0.6, 0.5, 0.4}, Vec3{-0.4, 0.7, -0.6}}) {
    const Vec3 u = normalize(d);
    hull_visibility(hull, floor, u, nullptr, exact, 0.0);
    hull_visibility(hull, floor, u, nullptr, grown);
    const Vec3 a = normalize(cross(u, Vec3{0, 0, 1})), b = cross(u, a);
    for (size_t i = 0; i < scene.floor.size(); ++i) {
      if (exact[i] < 0.5f) EXPECT_LT(grown[i], 0.5f) << "point " << i;
      if (!(exact[i] > 0.5f && grown[i] < 0.5f)) continue;
      ++added_all;
      // Moved half a voxel across the light (on the plane perpendicular to it), the exact map's
      // shadow reaches the point: the floor point moved along the light's plane keeps its depth.
      bool reached = false;
      for (int k = 0; k < 8 && !reached; ++k) {
        const double t = k * M_PI / 4;
        const Vec3 side = (a * std::cos(t) + b * std::sin(t)) * (0.5 * hull.grid.cell);
        reached = !hull_ray_clear(hull, scene.floor[i] + side, u, shadow_ray_offset(hull), 1e9);
      }
      EXPECT_TRUE(reached) << "point " << i;
    }
  }
  EXPECT_GT(added_all, 0u);
}

// A tilted plane seen from an eye above it: every normal is the plane's, turned towards the eye.
TEST(ShadowLayer, SurfaceNormalsOfAPlaneFaceTheEye) {
  const int w = 16, h = 12;
  const Vec3 n = normalize(Vec3{0.2, 1, -0.3}), a = normalize(cross(n, Vec3{1, 0, 0})),
             b = cross(n, a);
  std::vector<float> points;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec3 p = a * (0.1 * x) + b * (0.1 * y);
      points.insert(points.end(), {float(p.x), float(p.y), float(p.z)});
    }
  points[3 * 5] = NAN;  // a pixel without a surface
  for (const Vec3 eye : {n * 3.0, n * -3.0}) {
    const std::vector<float> normals = surface_normals(points, w, h, eye, 1.0);
    EXPECT_TRUE(std::isnan(normals[3 * 5]));
    const double side = dot(eye, n) > 0 ? 1 : -1;
    for (int p = 0; p < w * h; ++p) {
      if (p == 5) continue;
      EXPECT_NEAR(normals[3 * p] * side, n.x, 1e-5);
      EXPECT_NEAR(normals[3 * p + 1] * side, n.y, 1e-5);
      EXPECT_NEAR(normals[3 * p + 2] * side, n.z, 1e-5);
    }
  }
}

// A hull of random boxes in a 48³ grid: thin slats, blocks and single voxels, so that shadow
// edges run in every direction.
VisibilityHull random_box_hull(std::mt19937& rng) {
  VisibilityHull hull;
  VoxelGrid g;
  g.lo = {-1, -0.5, -1.2};
  g.cell = 0.05;
  g.nx = 48, g.ny = 40, g.nz = 44;
  hull.reset(g);
  std::uniform_int_distribution<int> at(2, 37), size(1, 8);
  for (int box = 0; box < 30; ++box) {
    const int i0 = at(rng), j0 = at(rng), k0 = at(rng);
    const int si = size(rng), sj = box % 3 == 0 ? 1 : size(rng), sk = size(rng);
    for (int i = i0; i < std::min(hull.grid.nx, i0 + si); ++i)
      for (int j = j0; j < std::min(hull.grid.ny, j0 + sj); ++j)
        for (int k = k0; k < std::min(hull.grid.nz, k0 + sk); ++k) hull.set_solid(i, j, k);
  }
  derive_hull_acceleration(hull);
  return hull;
}

// The shadow map (hull_visibility) against the independent ray march (hull_ray_clear) from
// random points in the hull's empty space, at random directions and the axes: at least 99 % of
// the points agree, and every one that does not lies within a voxel of a shadow edge (a march
// from a point a voxel aside, across d or along it, gives the map's answer). Looked up at half the points
// (`only`), the map must give the same answer there: its receiver culling drops no occluder.
TEST(ShadowLayer, ShadowMapMatchesTheRayMarchOnRandomHulls) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0, 1), sym(-1, 1);
  size_t tested = 0, agreed = 0, shadowed = 0;
  for (int scene = 0; scene < 3; ++scene) {
    const VisibilityHull hull = random_box_hull(rng);
    const VoxelGrid& g = hull.grid;
    std::vector<float> points;
    std::vector<uint8_t> only;
    while (points.size() < 3 * 6000) {
      const Vec3 p = g.lo + Vec3{unit(rng) * g.nx, unit(rng) * g.ny, unit(rng) * g.nz} * g.cell;
      const int i = int((p.x - g.lo.x) / g.cell), j = int((p.y - g.lo.y) / g.cell),
                k = int((p.z - g.lo.z) / g.cell);
      if (hull.solid_at(i, j, k)) continue;
      points.insert(points.end(), {float(p.x), float(p.y), float(p.z)});
      only.push_back(uint8_t(points.size() / 3 % 2));
    }
    std::vector<Vec3> directions = {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}};
    for (int r = 0; r < 6; ++r) directions.push_back(normalize(Vec3{sym(rng), sym(rng), sym(rng)}));
    std::vector<float> all, some;
    for (const Vec3 d : directions) {
      hull_visibility(hull, points, d, nullptr, all, 0.0);  // exact: no footprint growth
      hull_visibility(hull, points, d, only.data(), some, 0.0);
      const Vec3 a = std::abs(d.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
      const Vec3 u = normalize(cross(d, a)), v = cross(d, u);
      for (size_t p = 0; p < only.size(); ++p) {
        const Vec3 x{points[3 * p], points[3 * p + 1], points[3 * p + 2]};
        const bool map_clear = all[p] > 0.5f;
        if (only[p]) EXPECT_EQ(some[p], all[p]) << "point " << p;
        const bool clear = hull_ray_clear(hull, x, d, shadow_ray_offset(hull), 1e30);
        ++tested;
        shadowed += !clear;
        if (clear == map_clear) {
          ++agreed;
          continue;
        }
        bool near_edge = false;
        // A voxel aside, or along the ray (an occluder's end at the shadow ray's offset: the
        // map compares voxel centres' depths, the march samples every half voxel).
        for (const Vec3 side : {u, u * -1.0, v, v * -1.0, (u + v) * 0.7071, (u - v) * 0.7071,
                                (v - u) * 0.7071, (u + v) * -0.7071, d, d * -1.0})
          near_edge = near_edge ||
                      hull_ray_clear(hull, x + side * g.cell, d, shadow_ray_offset(hull), 1e30) == map_clear;
        EXPECT_TRUE(near_edge) << "point " << x.x << "," << x.y << "," << x.z << " light "
                               << d.x << "," << d.y << "," << d.z;
      }
    }
  }
  EXPECT_GT(shadowed, tested / 10);
  EXPECT_GE(double(agreed) / double(tested), 0.99) << agreed << " of " << tested;
}

// A point light's shadows on a floor under random boxes, through add_emitters (which marches
// every other pixel of every other row and lets the pixels between copy agreeing neighbours),
// against the ray march from every pixel (point_light_clear): at least 99 % of the pixels agree,
// and every one that does not lies within a voxel of a shadow edge.
TEST(ShadowLayer, PointLightShadowsMatchTheRayMarchAtEveryPixel) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0, 1);
  size_t tested = 0, agreed = 0, shadowed = 0;
  for (int scene = 0; scene < 2; ++scene) {
    ShadowLayer layer;
    layer.hull = random_box_hull(rng);
    const VoxelGrid& g = layer.hull.grid;
    const int W = 160, H = 120;
    SurfacePoints points{W, H, std::vector<float>(size_t(W) * H * 3)};
    points.eye = g.lo + Vec3{0.5 * g.nx * g.cell, 3.0, 0.5 * g.nz * g.cell};
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {  // the floor, half a voxel above the grid's bottom
        float* p = points.xyz.data() + 3 * (size_t(y) * W + x);
        p[0] = float(g.lo.x + (x + 0.5) / W * g.nx * g.cell);
        p[1] = float(g.lo.y + 0.5 * g.cell);
        p[2] = float(g.lo.z + (y + 0.5) / H * g.nz * g.cell);
      }
    layer.traced.assign(size_t(W) * H, 1);
    CoefficientMaps maps(W, H, 0);
    std::fill(maps.data.begin(), maps.data.end(), 1.f);
    const std::vector<float> normals = surface_normals(layer.hull, points.xyz, W, H, points.eye);
    for (int light = 0; light < 3; ++light) {
      Emitter e;
      const Vec3 at = g.lo + Vec3{unit(rng) * g.nx, (1.05 + 0.3 * unit(rng)) * g.ny, unit(rng) * g.nz} * g.cell;
      e.pos[0] = float(at.x), e.pos[1] = float(at.y), e.pos[2] = float(at.z);
      e.rgb[0] = e.rgb[1] = e.rgb[2] = 1;
      Image out(W, H, 3);
      add_emitters(maps, std::span<const Emitter>(&e, 1), points, out, nullptr, &layer);
      for (size_t p = 0; p < size_t(W) * H; ++p) {
        const float* x = points.xyz.data() + 3 * p;
        const bool lit = out.pixels[3 * p] > 0;
        const bool clear = point_light_clear(layer.hull, x, e.pos, normals.data() + 3 * p);
        ++tested;
        shadowed += !clear;
        if (lit == clear) {
          ++agreed;
          continue;
        }
        bool near_edge = false;
        for (const Vec3 side : {Vec3{1, 0, 0}, Vec3{-1, 0, 0}, Vec3{0, 0, 1}, Vec3{0, 0, -1}}) {
          const Vec3 y = Vec3{x[0], x[1], x[2]} + side * g.cell;
          const float ys[3] = {float(y.x), float(y.y), float(y.z)};
          near_edge = near_edge || point_light_clear(layer.hull, ys, e.pos, normals.data() + 3 * p) == lit;
        }
        EXPECT_TRUE(near_edge) << "pixel " << p % W << "," << p / W << " light " << light;
      }
    }
  }
  EXPECT_GT(shadowed, tested / 20);
  EXPECT_GE(double(agreed) / double(tested), 0.99) << agreed << " of " << tested;
}

}  // namespace
}  // namespace plenillum
