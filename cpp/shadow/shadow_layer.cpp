// The shadow layer's selector bits and per-light visibility (see shadow_layer.h).
#include "shadow/shadow_layer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>
#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include "codec/zstd_buffer.h"
#include "util/error.h"

namespace plenillum {

std::vector<uint8_t> encode_selector(std::span<const uint8_t> traced) {
  std::vector<uint8_t> bits((traced.size() + 7) / 8, 0);
  for (size_t i = 0; i < traced.size(); ++i)
    if (traced[i]) bits[i / 8] |= uint8_t(1u << (i % 8));
  return zstd_compress(bits.data(), bits.size(), 19);
}

std::vector<uint8_t> decode_selector(std::span<const uint8_t> bytes, size_t pixels,
                                     const std::string& where) {
  std::vector<uint8_t> bits =
      zstd_decompress(bytes.data(), bytes.size(), (pixels + 7) / 8, where + ": shadow_selector");
  std::vector<uint8_t> traced(pixels);
  for (size_t i = 0; i < pixels; ++i) traced[i] = (bits[i / 8] >> (i % 8)) & 1;
  return traced;
}

ShadowLayer shadow_layer_from_sections(std::span<const uint8_t> hull, std::span<const uint8_t> selector,
                                       size_t pixels, const std::string& where) {
  ShadowLayer layer;
  if (hull.empty() && selector.empty()) return layer;
  layer.hull = decode_hull(hull, where);
  layer.traced = decode_selector(selector, pixels, where);
  return layer;
}

std::vector<float> surface_normals(std::span<const float> points, int width, int height,
                                   Vec3 eye, double edge) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<float> normals(size_t(width) * height * 3, nan);
  if (std::isnan(eye.x)) return normals;
  const double edge2 = edge * edge;
#pragma omp parallel for schedule(static)
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const size_t p = size_t(y) * width + x;
      const float* c = points.data() + 3 * p;
      if (std::isnan(c[0])) continue;
      const Vec3 o{c[0], c[1], c[2]};
      // The shorter of the two one-sided steps to a neighbour with a surface, or none.
      auto step = [&](int dx, int dy, Vec3& t) {
        double best = edge2;
        bool found = false;
        for (int s : {-1, 1}) {
          const int xx = x + s * dx, yy = y + s * dy;
          if (xx < 0 || yy < 0 || xx >= width || yy >= height) continue;
          const float* q = points.data() + 3 * (size_t(yy) * width + xx);
          if (std::isnan(q[0])) continue;
          const Vec3 v = (Vec3{q[0], q[1], q[2]} - o) * double(s);
          const double len2 = dot(v, v);
          if (len2 > 0 && len2 < best) best = len2, t = v, found = true;
        }
        return found;
      };
      Vec3 tx, ty;
      if (!step(1, 0, tx) || !step(0, 1, ty)) continue;
      Vec3 n = cross(tx, ty);
      const double len = length(n);
      if (!(len > 0)) continue;
      if (dot(n, eye - o) < 0) n = n * -1.0;
      float* out = normals.data() + 3 * p;
      out[0] = float(n.x / len), out[1] = float(n.y / len), out[2] = float(n.z / len);
    }
  return normals;
}

namespace {

// An orthographic shadow map of the hull for light from `d`: over the plane ⊥ d, the largest
// depth x·d of a solid voxel covering each texel. A surface point is in shadow exactly when a
// solid voxel lies above it, towards the light, in its column: when the map's depth there
// exceeds its own by more than the shadow-ray offset. Texels are half a voxel, so an edge lands
// within a voxel, as a traced ray's does (0.75 voxels measured 0.7 dB worse on the demo's
// off-grid light).
struct MapFrame {
  Vec3 u, v, d;
  double u0 = 0, v0 = 0, texel = 1;
  int nu = 0, nv = 0;
};

// Texels a voxel's footprint spans per axis, at most: its hexagon is at most √3 voxels, 2√3
// texels, across, which holds at most 4 texel centres. Each voxel writes a 4×4 stencil.
constexpr int kStencil = 4;

MapFrame map_frame(const VoxelGrid& g, Vec3 d) {
  MapFrame m;
  m.d = d;
  Vec3 a = std::abs(d.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  m.u = normalize(cross(d, a));
  m.v = cross(d, m.u);
  double ulo = 1e300, uhi = -1e300, vlo = 1e300, vhi = -1e300;
  for (int c = 0; c < 8; ++c) {
    Vec3 p = g.lo + Vec3{(c & 1) * g.nx * g.cell, ((c >> 1) & 1) * g.ny * g.cell,
                         ((c >> 2) & 1) * g.nz * g.cell};
    ulo = std::min(ulo, dot(p, m.u)), uhi = std::max(uhi, dot(p, m.u));
    vlo = std::min(vlo, dot(p, m.v)), vhi = std::max(vhi, dot(p, m.v));
  }
  m.texel = 0.5 * g.cell;
  m.u0 = ulo, m.v0 = vlo;
  // The box's projection, a texel of margin, and room for a stencil past a footprint's edge.
  m.nu = int(std::ceil((uhi - ulo) / m.texel)) + 1 + kStencil;
  m.nv = int(std::ceil((vhi - vlo) / m.texel)) + 1 + kStencil;
  return m;
}

// A voxel's footprint on the map is the hexagon spanned by its three edges projected (a
// zonotope): a texel centre q (relative to the voxel's, in texels) is inside exactly when
// |a_k q.u + b_k q.v| ≤ bound_k for the normal (a_k, b_k) of each projected edge — so a texel is
// covered exactly when the ray along d through it crosses the voxel, as a traced ray would.
struct Footprint {
  float a[3] = {0, 0, 0}, b[3] = {0, 0, 0}, bound[3] = {1, 1, 1};
  float hu = 0, hv = 0;  // half extents, in texels
  alignas(16) float offs[3][kStencil * kStencil];  // a_k·column + b_k·row of each stencil texel
};

Footprint footprint(const VoxelGrid& g, const MapFrame& m) {
  Footprint f;
  double e[3][2];
  const Vec3 axes[3] = {{g.cell, 0, 0}, {0, g.cell, 0}, {0, 0, g.cell}};
  for (int k = 0; k < 3; ++k)
    e[k][0] = dot(axes[k], m.u) / m.texel, e[k][1] = dot(axes[k], m.v) / m.texel;
  for (int k = 0; k < 3; ++k) {
    const double len = std::hypot(e[k][0], e[k][1]);
    if (len < 1e-6) continue;  // an edge along d: the others bound the hexagon (slab k: always)
    const double na = -e[k][1] / len, nb = e[k][0] / len;
    double bound = 0;
    for (int j = 0; j < 3; ++j) bound += 0.5 * std::abs(e[j][0] * na + e[j][1] * nb);
    f.a[k] = float(na), f.b[k] = float(nb), f.bound[k] = float(bound);
  }
  for (int k = 0; k < 3; ++k)
    for (int r = 0; r < kStencil; ++r)
      for (int c = 0; c < kStencil; ++c) f.offs[k][r * kStencil + c] = f.a[k] * c + f.b[k] * r;
  f.hu = float(0.5 * (std::abs(e[0][0]) + std::abs(e[1][0]) + std::abs(e[2][0])));
  f.hv = float(0.5 * (std::abs(e[0][1]) + std::abs(e[1][1]) + std::abs(e[2][1])));
  return f;
}

// Receivers' lowest depths, per tile of kTile × kTile texels, each lowered to its 3×3
// neighbourhood's (a footprint reaches under 2 texels from its voxel's centre) and raised by the
// shadow-ray offset: a voxel whose depth does not exceed its tile's threshold shadows no point
// looked up under its footprint, and is not splatted (about a third of them on the demo's hull).
constexpr int kTile = 4;
struct ReceiverTiles {
  int nu = 0, nv = 0;
  std::vector<float> threshold;
};

// floor for the small range texel coordinates take (≥ −2¹⁰), without a library call.
inline int floor_int(float x) { return int(x + 1024.f) - 1024; }

// map[texel] = max(map[texel], depth) over the voxel's footprint: the 4×4 stencil from the
// first texel centre in its extent, each texel tested against the three slabs. Branch-free:
// with the tests as branches (or a loop over each row's exact span) mispredictions cost
// more than the arithmetic; measured 1.6x slower on the demo's hull.
inline void splat_voxel(const Footprint& f, float cu, float cv, float depth, float* map, int nu) {
  const int i0 = -floor_int(-(cu - f.hu - 0.5f)), j0 = -floor_int(-(cv - f.hv - 0.5f));
  const float qu = float(i0) + 0.5f - cu, qv = float(j0) + 0.5f - cv;
  float* at = map + size_t(j0) * nu + i0;
#if defined(__SSE2__)
  const __m128 sign = _mm_set1_ps(-0.f), none = _mm_set1_ps(-std::numeric_limits<float>::infinity());
  const __m128 dv = _mm_set1_ps(depth);
  __m128 base[3], bound[3];
  for (int k = 0; k < 3; ++k)
    base[k] = _mm_set1_ps(f.a[k] * qu + f.b[k] * qv), bound[k] = _mm_set1_ps(f.bound[k]);
  for (int r = 0; r < kStencil; ++r) {
    __m128 in = _mm_castsi128_ps(_mm_set1_epi32(-1));
    for (int k = 0; k < 3; ++k) {
      const __m128 t = _mm_andnot_ps(sign, _mm_add_ps(base[k], _mm_load_ps(f.offs[k] + kStencil * r)));
      in = _mm_and_ps(in, _mm_cmple_ps(t, bound[k]));
    }
    float* row = at + size_t(r) * nu;
    const __m128 value = _mm_or_ps(_mm_and_ps(in, dv), _mm_andnot_ps(in, none));
    _mm_storeu_ps(row, _mm_max_ps(_mm_loadu_ps(row), value));
  }
#else
  float base[3];
  for (int k = 0; k < 3; ++k) base[k] = f.a[k] * qu + f.b[k] * qv;
  for (int r = 0; r < kStencil; ++r) {
    float* row = at + size_t(r) * nu;
    for (int c = 0; c < kStencil; ++c) {
      const int s = r * kStencil + c;
      const bool in = (std::abs(base[0] + f.offs[0][s]) <= f.bound[0]) &
                      (std::abs(base[1] + f.offs[1][s]) <= f.bound[1]) &
                      (std::abs(base[2] + f.offs[2][s]) <= f.bound[2]);
      row[c] = std::max(row[c], in ? depth : -std::numeric_limits<float>::infinity());
    }
  }
#endif
}

#if defined(__x86_64__)
// splat_voxel with two stencil rows per AVX2 vector.
__attribute__((target("avx2"), always_inline)) inline void splat_voxel_avx2(
    const Footprint& f, float cu, float cv, float depth, float* map, int nu) {
  const int i0 = -floor_int(-(cu - f.hu - 0.5f)), j0 = -floor_int(-(cv - f.hv - 0.5f));
  const float qu = float(i0) + 0.5f - cu, qv = float(j0) + 0.5f - cv;
  float* at = map + size_t(j0) * nu + i0;
  const __m256 sign = _mm256_set1_ps(-0.f), none = _mm256_set1_ps(-std::numeric_limits<float>::infinity());
  const __m256 dv = _mm256_set1_ps(depth);
  for (int r = 0; r < kStencil; r += 2) {
    __m256 in = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
    for (int k = 0; k < 3; ++k) {
      const __m256 base = _mm256_set1_ps(f.a[k] * qu + f.b[k] * qv);
      const __m256 t = _mm256_andnot_ps(sign, _mm256_add_ps(base, _mm256_loadu_ps(f.offs[k] + kStencil * r)));
      in = _mm256_and_ps(in, _mm256_cmp_ps(t, _mm256_set1_ps(f.bound[k]), _CMP_LE_OQ));
    }
    const __m256 value = _mm256_blendv_ps(none, dv, in);
    float* row0 = at + size_t(r) * nu;
    float* row1 = row0 + nu;
    const __m256 old = _mm256_set_m128(_mm_loadu_ps(row1), _mm_loadu_ps(row0));
    const __m256 merged = _mm256_max_ps(old, value);
    _mm_storeu_ps(row0, _mm256_castps256_ps128(merged));
    _mm_storeu_ps(row1, _mm256_extractf128_ps(merged, 1));
  }
}
#endif

// The maps' memory, kept from one shadow map to the next on the calling thread: fresh buffers of
// megabytes each time cost more in page faults than the splatting (an environment makes ~67).
struct ShadowMapBuffers {
  std::vector<float> depth;
  std::vector<std::vector<float>> extra;  // the other threads' maps
  std::vector<int32_t> texel;             // each pixel's texel; −1: not looked up
  ReceiverTiles tiles;
};

// Each pixel's texel (−1 where it is not looked up: not wanted, no surface, off the map) and
// the tiles' thresholds.
void find_receivers(const MapFrame& m, double offset, std::span<const float> points,
                    const uint8_t* only, std::vector<int32_t>& texel, ReceiverTiles& tiles) {
  const long pixels = long(points.size() / 3);
  texel.assign(size_t(pixels), -1);
  tiles.nu = (m.nu + kTile - 1) / kTile, tiles.nv = (m.nv + kTile - 1) / kTile;
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> low(size_t(tiles.nu) * tiles.nv, inf);
  const double inv_texel = 1 / m.texel;
#pragma omp parallel
  {
    std::vector<float> mine(low.size(), inf);
#pragma omp for schedule(static) nowait
    for (long i = 0; i < pixels; ++i) {
      const float* p = points.data() + 3 * i;
      if ((only && !only[i]) || std::isnan(p[0])) continue;
      const Vec3 x{p[0], p[1], p[2]};
      const int tu = int(std::floor((dot(x, m.u) - m.u0) * inv_texel)),
                tv = int(std::floor((dot(x, m.v) - m.v0) * inv_texel));
      if (tu < 0 || tv < 0 || tu >= m.nu || tv >= m.nv) continue;
      texel[size_t(i)] = tv * m.nu + tu;
      float& t = mine[size_t(tv / kTile) * tiles.nu + tu / kTile];
      t = std::min(t, float(dot(x, m.d)));
    }
#pragma omp critical
    for (size_t t = 0; t < low.size(); ++t) low[t] = std::min(low[t], mine[t]);
  }
  // Less a hair for the float rounding of depths the look-up compares in double.
  const float raise = float(offset * (1 - 1e-3));
  tiles.threshold.resize(low.size());
  for (int tv = 0; tv < tiles.nv; ++tv)
    for (int tu = 0; tu < tiles.nu; ++tu) {
      float lowest = inf;
      for (int b = std::max(0, tv - 1); b <= std::min(tiles.nv - 1, tv + 1); ++b)
        for (int a = std::max(0, tu - 1); a <= std::min(tiles.nu - 1, tu + 1); ++a)
          lowest = std::min(lowest, low[size_t(b) * tiles.nu + a]);
      tiles.threshold[size_t(tv) * tiles.nu + tu] = lowest + raise;
    }
}

// Voxel centres to texel coordinates and depth towards the light, in floats.
struct TexelTransform {
  float ux, uy, uz, vx, vy, vz, dx, dy, dz, u0, v0, inv;
  explicit TexelTransform(const MapFrame& m)
      : ux(float(m.u.x)), uy(float(m.u.y)), uz(float(m.u.z)),
        vx(float(m.v.x)), vy(float(m.v.y)), vz(float(m.v.z)),
        dx(float(m.d.x)), dy(float(m.d.y)), dz(float(m.d.z)),
        u0(float(m.u0)), v0(float(m.v0)), inv(float(1 / m.texel)) {}
};

// Splats voxels first … last − 1 of `centres`: their texel coordinates and depths, then the
// ones above their tile's threshold, compacted (a branch per voxel mispredicts), one by one.
#define PLENILLUM_SPLAT_RANGE(SPLAT)                                                   \
  constexpr int kChunk = 256;                                                          \
  float cus[kChunk], cvs[kChunk], depths[kChunk];                                      \
  for (long b0 = first; b0 < last; b0 += kChunk) {                                     \
    const int n = int(std::min<long>(kChunk, last - b0));                              \
    int kept = 0;                                                                      \
    for (int i = 0; i < n; ++i) {                                                      \
      const float* c = centres + 3 * (b0 + i);                                         \
      const float cu = ((c[0] * t.ux + c[1] * t.uy + c[2] * t.uz) - t.u0) * t.inv;     \
      const float cv = ((c[0] * t.vx + c[1] * t.vy + c[2] * t.vz) - t.v0) * t.inv;     \
      const float depth = c[0] * t.dx + c[1] * t.dy + c[2] * t.dz;                     \
      const int tu = std::clamp(floor_int(cu) / kTile, 0, tiles.nu - 1);              \
      const int tv = std::clamp(floor_int(cv) / kTile, 0, tiles.nv - 1);              \
      cus[kept] = cu, cvs[kept] = cv, depths[kept] = depth;                            \
      kept += depth > tiles.threshold[size_t(tv) * tiles.nu + tu] ? 1 : 0;             \
    }                                                                                  \
    for (int i = 0; i < kept; ++i) SPLAT(f, cus[i], cvs[i], depths[i], map, nu);       \
  }

void splat_range(const TexelTransform& t, const Footprint& f, const ReceiverTiles& tiles,
                 const float* centres, long first, long last, float* map, int nu) {
  PLENILLUM_SPLAT_RANGE(splat_voxel)
}
#if defined(__x86_64__)
__attribute__((target("avx2"))) void splat_range_avx2(const TexelTransform& t, const Footprint& f,
                                                      const ReceiverTiles& tiles,
                                                      const float* centres, long first, long last,
                                                      float* map, int nu) {
  PLENILLUM_SPLAT_RANGE(splat_voxel_avx2)
}
#endif
#undef PLENILLUM_SPLAT_RANGE

// Splats every boundary voxel with an empty face towards the light (a ray from the light enters
// a solid region only through such a face, so the others never set a texel: about a third of
// the boundary is skipped). The voxels come grouped by their empty faces, so the groups that
// face the light are whole ranges: no per-voxel test. Each thread splats a share of the voxels
// into its own map (`depth`, then `extra`); a look-up takes the max over them (cheaper than
// merging the maps: only the receivers' texels are read).
void splat_boundary(const VisibilityHull& hull, const MapFrame& m, const ReceiverTiles& tiles,
                    std::vector<float>& depth, std::vector<std::vector<float>>& extra) {
  const float none = -std::numeric_limits<float>::infinity();
  depth.assign(size_t(m.nu) * m.nv, none);
  const Footprint f = footprint(hull.grid, m);
  const Vec3 d = m.d;
  const uint8_t facing = uint8_t((d.x < 0 ? 1 : d.x > 0 ? 2 : 0) | (d.y < 0 ? 4 : d.y > 0 ? 8 : 0) |
                                 (d.z < 0 ? 16 : d.z > 0 ? 32 : 0));
  const TexelTransform to_texels(m);
  const int nu = m.nu;
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
#endif
#pragma omp parallel
  {
    std::vector<float>* mine = &depth;
#pragma omp single
    extra.resize(size_t(std::max(0, omp_get_num_threads() - 1)));
    if (omp_get_thread_num() > 0) {
      mine = &extra[size_t(omp_get_thread_num() - 1)];
      mine->assign(depth.size(), none);
    }
    float* map = mine->data();
    for (int faces = 1; faces < 64; ++faces) {
      if (!(faces & facing)) continue;
      const long first = long(hull.face_groups[size_t(faces)]),
                 last = long(hull.face_groups[size_t(faces) + 1]);
#pragma omp for schedule(dynamic, 8) nowait
      for (long b = first; b < last; b += 256) {
        const long end = std::min(last, b + 256);
#if defined(__x86_64__)
        if (avx2) {
          splat_range_avx2(to_texels, f, tiles, hull.boundary.data(), b, end, map, nu);
          continue;
        }
#endif
        splat_range(to_texels, f, tiles, hull.boundary.data(), b, end, map, nu);
      }
    }
  }
}

}  // namespace

void hull_visibility(const VisibilityHull& hull, std::span<const float> points, Vec3 direction,
                     const uint8_t* only, std::vector<float>& visibility) {
  const long pixels = long(points.size() / 3);
  visibility.assign(size_t(pixels), 1.f);
  if (hull.boundary.empty()) return;
  static thread_local ShadowMapBuffers buffers;
  const MapFrame m = map_frame(hull.grid, normalize(direction));
  const double offset = shadow_ray_offset(hull);
  find_receivers(m, offset, points, only, buffers.texel, buffers.tiles);
  splat_boundary(hull, m, buffers.tiles, buffers.depth, buffers.extra);
  const float* map = buffers.depth.data();
  // (A reference: inside the parallel loop the thread_local name would be each worker's own.)
  const std::vector<std::vector<float>>& extra = buffers.extra;
  const float* other = extra.empty() ? nullptr : extra[0].data();
  const int32_t* texel = buffers.texel.data();
#pragma omp parallel for schedule(static)
  for (long i = 0; i < pixels; ++i) {
    if (texel[i] < 0) continue;
    float top = map[texel[i]];
    if (other) top = std::max(top, other[texel[i]]);
    for (size_t e = 1; e < extra.size(); ++e) top = std::max(top, extra[e][size_t(texel[i])]);
    const float* p = points.data() + 3 * i;
    visibility[size_t(i)] =
        top > double(p[0]) * m.d.x + double(p[1]) * m.d.y + double(p[2]) * m.d.z + offset ? 0.f : 1.f;
  }
}

void directional_visibility(const ShadowLayer& layer, std::span<const float> points,
                            Vec3 direction, std::vector<float>& visibility) {
  if (points.size() != layer.traced.size() * 3)
    throw Error("shadow layer: the surface points do not match the selector's pixels");
  hull_visibility(layer.hull, points, direction, layer.traced.data(), visibility);
}

}  // namespace plenillum
