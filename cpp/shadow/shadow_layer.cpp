// The shadow layer's selector bits and per-light visibility (see shadow_layer.h).
#include "shadow/shadow_layer.h"

#include <algorithm>
#include <atomic>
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

std::vector<uint8_t> encode_ambient(std::span<const uint8_t> ambient) {
  return zstd_compress(ambient.data(), ambient.size(), 19);
}

std::vector<uint8_t> decode_ambient(std::span<const uint8_t> bytes, size_t pixels,
                                    const std::string& where) {
  return zstd_decompress(bytes.data(), bytes.size(), pixels, where + ": ambient_visibility");
}

ShadowLayer shadow_layer_from_sections(std::span<const uint8_t> hull, std::span<const uint8_t> selector,
                                       std::span<const uint8_t> ambient, size_t pixels,
                                       const std::string& where) {
  ShadowLayer layer;
  if (hull.empty() && selector.empty()) return layer;
  layer.hull = decode_hull(hull, where);
  layer.traced = decode_selector(selector, pixels, where);
  if (!ambient.empty()) layer.ambient = decode_ambient(ambient, pixels, where);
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
// covered exactly when the ray along d through it crosses the voxel, as a traced ray would —
// grown by the map's footprint growth on every side (kShadowGrowth, visibility_hull.h).
struct Footprint {
  float a[3] = {0, 0, 0}, b[3] = {0, 0, 0}, bound[3] = {1, 1, 1};
  float hu = 0, hv = 0;  // half extents, in texels
  alignas(16) float offs[3][kStencil * kStencil];  // a_k·column + b_k·row of each stencil texel
};

Footprint footprint(const VoxelGrid& g, const MapFrame& m, double growth) {
  Footprint f;
  const double grow = growth * g.cell / m.texel;  // in texels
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
    f.a[k] = float(na), f.b[k] = float(nb), f.bound[k] = float(bound + grow);
  }
  for (int k = 0; k < 3; ++k)
    for (int r = 0; r < kStencil; ++r)
      for (int c = 0; c < kStencil; ++c) f.offs[k][r * kStencil + c] = f.a[k] * c + f.b[k] * r;
  // The stencil starts at the first texel centre of the grown extent; the widest hexagons
  // (4.06 texels grown) may lose their last column's rim.
  f.hu = float(0.5 * (std::abs(e[0][0]) + std::abs(e[1][0]) + std::abs(e[2][0])) + grow);
  f.hv = float(0.5 * (std::abs(e[0][1]) + std::abs(e[1][1]) + std::abs(e[2][1])) + grow);
  return f;
}

// Receivers' lowest depths, per tile of kTile × kTile texels, each lowered to the lowest of the
// 2×2 tiles from it (a voxel's 4×4 stencil starting in a tile lies within those) and raised by
// the shadow-ray offset: a voxel whose depth does not exceed the threshold of the tile its
// stencil starts in shadows no point looked up under its footprint, and is not splatted (54 %
// of the voxels facing the light on the demo's hull; the tile of the voxel's centre and its
// 3×3 neighbourhood, as before, culled 42 %).
constexpr int kTile = 4;
struct ReceiverTiles {
  int nu = 0, nv = 0;
  const float* threshold = nullptr;  // [tv][tu]
};

// floor(x) for a texel coordinate, without a library call (x86-64's baseline has no roundsd);
// INT_MIN beyond ±2³⁰ texels (off any map).
inline int floor_to_int(double x) {
  if (!(std::abs(x) < 1073741824.0)) return std::numeric_limits<int>::min();
  const int t = int(x);
  return t - (double(t) > x ? 1 : 0);
}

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

// What finding the receivers needs: the map's frame in doubles (texels and keys are decided
// in double, as the ray march and every earlier map did).
struct ReceiverFrame {
  double ux, uy, uz, vx, vy, vz, dx, dy, dz, u0, v0, inv, offset;
  int nu, nv, tiles_nu;
  const uint8_t* only;
  ReceiverFrame(const MapFrame& m, double off, int tiles, const uint8_t* o)
      : ux(m.u.x), uy(m.u.y), uz(m.u.z), vx(m.v.x), vy(m.v.y), vz(m.v.z),
        dx(m.d.x), dy(m.d.y), dz(m.d.z), u0(m.u0), v0(m.v0), inv(1 / m.texel), offset(off),
        nu(m.nu), nv(m.nv), tiles_nu(tiles), only(o) {}
};

constexpr long kReceiverBlock = 256;

// low[tile] = min(low[tile], depth) over a block's receivers. Neighbouring pixels mostly share
// a tile: a run's lowest is kept in a register and stored when the tile changes (a min through
// memory per pixel waited on the previous pixel's store).
inline void lower_tiles(const int32_t* tile, const float* depth, long n, float* low) {
  long run = -1;
  float run_low = std::numeric_limits<float>::infinity();
  for (long i = 0; i < n; ++i) {
    if (tile[i] < 0) continue;
    if (tile[i] != run) {
      if (run >= 0) low[run] = std::min(low[run], run_low);
      run = tile[i], run_low = depth[i];
      continue;
    }
    run_low = std::min(run_low, depth[i]);
  }
  if (run >= 0) low[run] = std::min(low[run], run_low);
}

// Pixels first … first + n − 1 (n ≤ kReceiverBlock): each one's texel (−1: not looked up) and
// key (its depth towards the light plus the offset), and the lowest depth of each tile's.
void find_receivers(const ReceiverFrame& r, const float* points, long first, long n,
                    int32_t* texel, double* key, float* low) {
  int32_t tile[kReceiverBlock];
  float depth[kReceiverBlock];
  for (long j = 0; j < n; ++j) {
    const long i = first + j;
    const float* p = points + 3 * i;
    texel[i] = -1, tile[j] = -1;
    if ((r.only && !r.only[i]) || std::isnan(p[0])) continue;
    const double x = p[0], y = p[1], z = p[2];
    const int tu = floor_to_int(((x * r.ux + y * r.uy + z * r.uz) - r.u0) * r.inv),
              tv = floor_to_int(((x * r.vx + y * r.vy + z * r.vz) - r.v0) * r.inv);
    if (tu < 0 || tv < 0 || tu >= r.nu || tv >= r.nv) continue;
    const double d = x * r.dx + y * r.dy + z * r.dz;
    texel[i] = tv * r.nu + tu;
    key[i] = d + r.offset;
    tile[j] = (tv / kTile) * r.tiles_nu + tu / kTile;
    depth[j] = float(d);
  }
  lower_tiles(tile, depth, n, low);
}

#if defined(__x86_64__)
bool receivers_avx2_ok() {
  static const bool ok = __builtin_cpu_supports("avx2");
  return ok;
}

// (x·ax + y·ay) + z·az, as the scalar code rounds it.
__attribute__((target("avx2"), always_inline)) inline __m256d along_avx2(
    __m256d x, __m256d y, __m256d z, __m256d ax, __m256d ay, __m256d az) {
  return _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(x, ax), _mm256_mul_pd(y, ay)),
                       _mm256_mul_pd(z, az));
}

// find_receivers four pixels to a vector: the same double operations in the same order (no
// fused multiply-add), so the same texels and keys bit for bit.
__attribute__((target("avx2"))) void find_receivers_avx2(const ReceiverFrame& r,
                                                         const float* points, long first, long n,
                                                         int32_t* texel, double* key, float* low) {
  alignas(32) int32_t tile[kReceiverBlock];
  alignas(32) float depth[kReceiverBlock];
  const __m256d ux = _mm256_set1_pd(r.ux), uy = _mm256_set1_pd(r.uy), uz = _mm256_set1_pd(r.uz);
  const __m256d vx = _mm256_set1_pd(r.vx), vy = _mm256_set1_pd(r.vy), vz = _mm256_set1_pd(r.vz);
  const __m256d dx = _mm256_set1_pd(r.dx), dy = _mm256_set1_pd(r.dy), dz = _mm256_set1_pd(r.dz);
  const __m256d u0 = _mm256_set1_pd(r.u0), v0 = _mm256_set1_pd(r.v0), inv = _mm256_set1_pd(r.inv);
  const __m256d off = _mm256_set1_pd(r.offset), zero = _mm256_setzero_pd();
  const __m256d nu = _mm256_set1_pd(r.nu), nv = _mm256_set1_pd(r.nv);
  const __m128i nu_i = _mm_set1_epi32(r.nu), tiles_nu = _mm_set1_epi32(r.tiles_nu);
  const __m128i none = _mm_set1_epi32(-1);
  long j = 0;
  for (; j + 4 <= n; j += 4) {
    const float* p = points + 3 * (first + j);
    const __m256d x = _mm256_cvtps_pd(_mm_set_ps(p[9], p[6], p[3], p[0]));
    const __m256d y = _mm256_cvtps_pd(_mm_set_ps(p[10], p[7], p[4], p[1]));
    const __m256d z = _mm256_cvtps_pd(_mm_set_ps(p[11], p[8], p[5], p[2]));
    const __m256d fu = _mm256_floor_pd(_mm256_mul_pd(_mm256_sub_pd(along_avx2(x, y, z, ux, uy, uz), u0), inv));
    const __m256d fv = _mm256_floor_pd(_mm256_mul_pd(_mm256_sub_pd(along_avx2(x, y, z, vx, vy, vz), v0), inv));
    const __m256d d = along_avx2(x, y, z, dx, dy, dz);
    // On the map (false for NaN: no surface).
    const __m256d in = _mm256_and_pd(
        _mm256_and_pd(_mm256_cmp_pd(fu, zero, _CMP_GE_OQ), _mm256_cmp_pd(fu, nu, _CMP_LT_OQ)),
        _mm256_and_pd(_mm256_cmp_pd(fv, zero, _CMP_GE_OQ), _mm256_cmp_pd(fv, nv, _CMP_LT_OQ)));
    // The mask's lanes as 32-bit all-ones or zero (an all-ones double is a NaN with its sign
    // set, and converts to one).
    __m128i keep = _mm_srai_epi32(_mm_castps_si128(_mm256_cvtpd_ps(in)), 31);
    if (r.only) {
      const uint8_t* o = r.only + first + j;
      keep = _mm_and_si128(keep, _mm_cmpgt_epi32(_mm_set_epi32(o[3], o[2], o[1], o[0]),
                                                 _mm_setzero_si128()));
    }
    const __m256d fu_in = _mm256_and_pd(fu, in), fv_in = _mm256_and_pd(fv, in);
    const __m128i tu = _mm256_cvttpd_epi32(fu_in), tv = _mm256_cvttpd_epi32(fv_in);
    const __m128i t = _mm_add_epi32(_mm_mullo_epi32(tv, nu_i), tu);
    const __m128i tl = _mm_add_epi32(_mm_mullo_epi32(_mm_srli_epi32(tv, 2), tiles_nu),
                                     _mm_srli_epi32(tu, 2));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(texel + first + j), _mm_blendv_epi8(none, t, keep));
    _mm_store_si128(reinterpret_cast<__m128i*>(tile + j), _mm_blendv_epi8(none, tl, keep));
    _mm256_storeu_pd(key + first + j, _mm256_add_pd(d, off));
    _mm_store_ps(depth + j, _mm256_cvtpd_ps(d));
  }
  if (j < n) {  // the block's last pixels, one by one
    find_receivers(r, points, first + j, n - j, texel, key, low);
    n = j;
  }
  lower_tiles(tile, depth, n, low);
}
#endif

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
// ones above their tile's threshold, compacted (a branch per voxel mispredicts), one by one. The
// tests are a pass of their own: compacting as they are made chained every voxel's store to
// the previous one's threshold load (measured: the culling took as long as the splatting).
#define PLENILLUM_SPLAT_RANGE(SPLAT)                                                   \
  constexpr int kChunk = 256;                                                          \
  float cus[kChunk], cvs[kChunk], depths[kChunk];                                      \
  uint8_t above[kChunk];                                                               \
  int order[kChunk];                                                                   \
  for (long b0 = first; b0 < last; b0 += kChunk) {                                     \
    const int n = int(std::min<long>(kChunk, last - b0));                              \
    for (int i = 0; i < n; ++i) {                                                      \
      const float* c = centres + 3 * (b0 + i);                                         \
      const float cu = ((c[0] * t.ux + c[1] * t.uy + c[2] * t.uz) - t.u0) * t.inv;     \
      const float cv = ((c[0] * t.vx + c[1] * t.vy + c[2] * t.vz) - t.v0) * t.inv;     \
      const float depth = c[0] * t.dx + c[1] * t.dy + c[2] * t.dz;                     \
      const int i0 = -floor_int(-(cu - f.hu - 0.5f)), j0 = -floor_int(-(cv - f.hv - 0.5f)); \
      const int tu = std::clamp(i0 / kTile, 0, tiles.nu - 1);                          \
      const int tv = std::clamp(j0 / kTile, 0, tiles.nv - 1);                          \
      cus[i] = cu, cvs[i] = cv, depths[i] = depth;                                     \
      above[i] = depth > tiles.threshold[size_t(tv) * tiles.nu + tu] ? 1 : 0;          \
    }                                                                                  \
    int kept = 0;                                                                      \
    for (int i = 0; i < n; ++i) order[kept] = i, kept += above[i];                     \
    for (int k = 0; k < kept; ++k) {                                                   \
      const int i = order[k];                                                          \
      SPLAT(f, cus[i], cvs[i], depths[i], map, nu);                                    \
    }                                                                                  \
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

// Splats this thread's share of the boundary voxels with an empty face towards the light into
// its own map (a ray from the light enters a solid region only through such a face, so the
// others never set a texel: about a third of the boundary is skipped). The voxels come grouped
// by their empty faces, so the groups that face the light are whole ranges: no per-voxel test.
// A look-up takes the max over the threads' maps (cheaper than merging them: only the
// receivers' texels are read). Orphaned `for nowait`: every thread of the region calls it.
void splat_share(const VisibilityHull& hull, const MapFrame& m, const ReceiverTiles& tiles,
                 double growth, float* map) {
  const Footprint f = footprint(hull.grid, m, growth);
  const Vec3 d = m.d;
  const uint8_t facing = uint8_t((d.x < 0 ? 1 : d.x > 0 ? 2 : 0) | (d.y < 0 ? 4 : d.y > 0 ? 8 : 0) |
                                 (d.z < 0 ? 16 : d.z > 0 ? 32 : 0));
  const TexelTransform to_texels(m);
  const int nu = m.nu;
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
#endif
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

}  // namespace

void DirectionalShadowMap::prepare(const VisibilityHull& hull, long pixels) {
  const size_t threads = size_t(std::max(1, omp_get_max_threads()));
  texel_.resize(size_t(pixels));
  key_.resize(size_t(pixels));
  lit_.resize(size_t(pixels));
  if (maps_.size() < threads) maps_.resize(threads);
  if (lows_.size() < threads) lows_.resize(threads);
  // The most tiles any direction's map needs: the box's projection is no wider than its diagonal.
  const VoxelGrid& g = hull.grid;
  if (hull.boundary.empty()) return;  // (build looks nothing up)
  const double diagonal = g.cell * std::sqrt(double(g.nx) * g.nx + double(g.ny) * g.ny + double(g.nz) * g.nz);
  const long texels = long(std::ceil(diagonal / (0.5 * g.cell))) + 2 + kStencil;
  const long tiles = (texels + kTile - 1) / kTile;
  threshold_.resize(size_t(tiles * tiles));
}

void DirectionalShadowMap::build(const VisibilityHull& hull, std::span<const float> points,
                                 Vec3 direction, const uint8_t* only) {
  const long pixels = long(points.size() / 3);
  const float inf = std::numeric_limits<float>::infinity();
  if (hull.boundary.empty()) {  // nothing casts a shadow (and the grid may have no size)
#pragma omp for schedule(static)
    for (long i = 0; i < pixels; ++i) lit_[size_t(i)] = 1;
    return;  // (the loop's barrier)
  }
  // Every thread makes the same frame (a few dot products) rather than waiting for one to.
  const MapFrame m = map_frame(hull.grid, normalize(direction));
  const double offset = shadow_ray_offset(hull);
  const int tiles_nu = (m.nu + kTile - 1) / kTile, tiles_nv = (m.nv + kTile - 1) / kTile;
  team_.store(omp_get_num_threads(), std::memory_order_relaxed);  // the same value from all
  const size_t me = size_t(omp_get_thread_num());
  std::vector<float>& low = lows_[me];
  low.assign(size_t(tiles_nu) * tiles_nv, inf);
  // Each thread clears its own map: the clearing is shared too.
  maps_[me].assign(size_t(m.nu) * m.nv, -inf);
  // Each pixel's texel and comparison key, and each tile's lowest receiver.
  const ReceiverFrame frame(m, offset, tiles_nu, only);
  const long blocks = (pixels + kReceiverBlock - 1) / kReceiverBlock;
#pragma omp for schedule(dynamic, 8) nowait
  for (long b = 0; b < blocks; ++b) {
    const long first = b * kReceiverBlock, n = std::min(kReceiverBlock, pixels - first);
#if defined(__x86_64__)
    if (receivers_avx2_ok()) {
      find_receivers_avx2(frame, points.data(), first, n, texel_.data(), key_.data(), low.data());
      continue;
    }
#endif
    find_receivers(frame, points.data(), first, n, texel_.data(), key_.data(), low.data());
  }
#pragma omp barrier
  // Each tile's threshold: the lowest receiver over the threads and its 2×2 tiles, raised
  // by the offset less a hair for the float rounding of depths the look-up compares in double.
  const float raise = float(offset * (1 - 1e-3));
  const int team = omp_get_num_threads();
#pragma omp for schedule(dynamic, 16)
  for (int tv = 0; tv < tiles_nv; ++tv)
    for (int tu = 0; tu < tiles_nu; ++tu) {
      float lowest = inf;
      for (int t = 0; t < team; ++t)
        for (int b = tv; b <= std::min(tiles_nv - 1, tv + 1); ++b)
          for (int a = tu; a <= std::min(tiles_nu - 1, tu + 1); ++a)
            lowest = std::min(lowest, lows_[size_t(t)][size_t(b) * tiles_nu + a]);
      threshold_[size_t(tv) * tiles_nu + tu] = lowest + raise;
    }
  splat_share(hull, m, {tiles_nu, tiles_nv, threshold_.data()}, growth_, maps_[me].data());
#pragma omp barrier
  // Each pixel's answer, while the maps are still in the cache (looked up later, between the
  // coefficient maps a relight streams, each look-up missed it).
#pragma omp for schedule(dynamic, 8192)
  for (long i = 0; i < pixels; ++i) lit_[size_t(i)] = look_up(i);
}

void hull_visibility(const VisibilityHull& hull, std::span<const float> points, Vec3 direction,
                     const uint8_t* only, std::vector<float>& visibility, double footprint_growth) {
  const long pixels = long(points.size() / 3);
  visibility.resize(size_t(pixels));
  static thread_local DirectionalShadowMap kept;
  // (A reference: inside the parallel region the thread_local name would be each worker's own.)
  DirectionalShadowMap& map = kept;
  map.prepare(hull, pixels);
  map.set_footprint_growth(footprint_growth);
#pragma omp parallel
  {
    map.build(hull, points, direction, only);
#pragma omp for schedule(static)
    for (long i = 0; i < pixels; ++i) visibility[size_t(i)] = map.lit(i) ? 1.f : 0.f;
  }
}

void directional_visibility(const ShadowLayer& layer, std::span<const float> points,
                            Vec3 direction, std::vector<float>& visibility,
                            double footprint_growth) {
  if (points.size() != layer.traced.size() * 3)
    throw Error("shadow layer: the surface points do not match the selector's pixels");
  hull_visibility(layer.hull, points, direction, layer.traced.data(), visibility, footprint_growth);
}

}  // namespace plenillum
