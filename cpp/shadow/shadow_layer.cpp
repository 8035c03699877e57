// The shadow layer's selector bits and per-light visibility (see shadow_layer.h).
#include "shadow/shadow_layer.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <omp.h>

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
// exceeds its own by more than the shadow-ray offset. Each boundary voxel that faces the light
// covers the texels its cube's projection spans, row by row; texels are half a voxel, so an
// edge lands within a voxel, as a traced ray's does (0.75 voxels measured 0.7 dB worse on the
// demo's off-grid light).
struct ShadowMap {
  Vec3 u, v, d;
  double u0 = 0, v0 = 0, texel = 1;
  int nu = 0, nv = 0;
  std::vector<float> depth;

  float at(Vec3 p) const {
    int i = int(std::floor((dot(p, u) - u0) / texel)), j = int(std::floor((dot(p, v) - v0) / texel));
    if (i < 0 || j < 0 || i >= nu || j >= nv) return -std::numeric_limits<float>::infinity();
    return depth[size_t(j) * nu + i];
  }
};

// The maps' memory, kept from one shadow map to the next on the calling thread: fresh buffers of
// megabytes each time cost more in page faults than the splatting (an environment makes ~67).
struct ShadowMapBuffers {
  std::vector<float> depth;
  std::vector<std::vector<float>> extra;  // the other threads' maps
};

ShadowMap make_shadow_map(const VisibilityHull& hull, Vec3 d, ShadowMapBuffers& buffers) {
  ShadowMap m;
  m.depth.swap(buffers.depth);
  m.d = d;
  Vec3 a = std::abs(d.x) < 0.6 ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
  m.u = normalize(cross(d, a));
  m.v = cross(d, m.u);
  const VoxelGrid& g = hull.grid;
  double ulo = 1e300, uhi = -1e300, vlo = 1e300, vhi = -1e300;
  for (int c = 0; c < 8; ++c) {
    Vec3 p = g.lo + Vec3{(c & 1) * g.nx * g.cell, ((c >> 1) & 1) * g.ny * g.cell,
                         ((c >> 2) & 1) * g.nz * g.cell};
    ulo = std::min(ulo, dot(p, m.u)), uhi = std::max(uhi, dot(p, m.u));
    vlo = std::min(vlo, dot(p, m.v)), vhi = std::max(vhi, dot(p, m.v));
  }
  m.texel = 0.5 * g.cell;
  m.u0 = ulo, m.v0 = vlo;
  m.nu = int(std::ceil((uhi - ulo) / m.texel)) + 1;
  m.nv = int(std::ceil((vhi - vlo) / m.texel)) + 1;
  const float none = -std::numeric_limits<float>::infinity();
  m.depth.assign(size_t(m.nu) * m.nv, none);
  // A voxel's shadow on the plane is the hexagon spanned by its three edges projected (a
  // zonotope): a texel centre q (relative to the voxel's) is inside exactly when
  // |q·n_i| ≤ ½ Σ_j |e_j·n_i| for the normal n_i of each projected edge e_i — so a texel is
  // covered exactly when the ray along d through it crosses the voxel, as a traced ray would.
  double e[3][2], n[3][2], bound[3];
  int normals = 0;
  const Vec3 axes[3] = {{g.cell, 0, 0}, {0, g.cell, 0}, {0, 0, g.cell}};
  for (int a = 0; a < 3; ++a) e[a][0] = dot(axes[a], m.u), e[a][1] = dot(axes[a], m.v);
  for (int a = 0; a < 3; ++a) {
    const double len = std::hypot(e[a][0], e[a][1]);
    if (len < 1e-6 * g.cell) continue;  // an edge along d: the others bound the hexagon
    n[normals][0] = -e[a][1] / len, n[normals][1] = e[a][0] / len;
    bound[normals] = 0;
    for (int b = 0; b < 3; ++b)
      bound[normals] += 0.5 * std::abs(e[b][0] * n[normals][0] + e[b][1] * n[normals][1]);
    ++normals;
  }
  const double hu = 0.5 * (std::abs(e[0][0]) + std::abs(e[1][0]) + std::abs(e[2][0]));
  const double hv = 0.5 * (std::abs(e[0][1]) + std::abs(e[1][1]) + std::abs(e[2][1]));
  // In texel units, slab k on row offset qv (texel centre minus voxel centre, vertically) spans
  // qu ∈ centre_k·qv ± half_k; a slab parallel to the rows (row_only) only bounds qv.
  struct Slab {
    float centre, half, row_bound;
    bool row_only;
  };
  Slab slabs[3];
  for (int k = 0; k < normals; ++k) {
    const double a = n[k][0], b = n[k][1], bt = bound[k] / m.texel;
    slabs[k].row_only = std::abs(a) < 1e-9;
    slabs[k].centre = slabs[k].row_only ? 0.f : float(-b / a);
    slabs[k].half = slabs[k].row_only ? 0.f : float(std::abs(bt / a));
    slabs[k].row_bound = slabs[k].row_only ? float(bt / std::abs(b)) : 0.f;
  }
  const float hu_t = float(hu / m.texel), hv_t = float(hv / m.texel);
  const float inv_texel = float(1 / m.texel);
  // Faces through which light from d enters a voxel (bits as VisibilityHull::boundary_faces).
  const uint8_t facing = uint8_t((d.x < 0 ? 1 : d.x > 0 ? 2 : 0) | (d.y < 0 ? 4 : d.y > 0 ? 8 : 0) |
                                 (d.z < 0 ? 16 : d.z > 0 ? 32 : 0));
  const long count = long(hull.boundary.size() / 3);
  const bool by_face = hull.boundary_faces.size() == size_t(count);
  // floor for the small range texel coordinates take (≥ −2¹⁰), without a library call.
  auto floor_int = [](float x) { return int(x + 1024.f) - 1024; };
  const float ux = float(m.u.x), uy = float(m.u.y), uz = float(m.u.z);
  const float vx = float(m.v.x), vy = float(m.v.y), vz = float(m.v.z);
  const float dx = float(d.x), dy = float(d.y), dz = float(d.z);
  const float u0 = float(m.u0), v0 = float(m.v0);
  // Each thread splats a share of the voxels into its own map; the maps merge by max.
  std::vector<std::vector<float>>& extra = buffers.extra;
#pragma omp parallel
  {
    std::vector<float>* mine = &m.depth;
#pragma omp single
    extra.resize(size_t(std::max(0, omp_get_num_threads() - 1)));
    if (omp_get_thread_num() > 0) {
      mine = &extra[size_t(omp_get_thread_num() - 1)];
      mine->assign(m.depth.size(), none);
    }
#pragma omp for schedule(dynamic, 4096)
    for (long b = 0; b < count; ++b) {
      if (by_face && !(hull.boundary_faces[size_t(b)] & facing)) continue;
      const float* c = hull.boundary.data() + 3 * b;
      // The voxel centre in texel units, and its depth towards the light.
      const float cu = ((c[0] * ux + c[1] * uy + c[2] * uz) - u0) * inv_texel;
      const float cv = ((c[0] * vx + c[1] * vy + c[2] * vz) - v0) * inv_texel;
      const float depth = c[0] * dx + c[1] * dy + c[2] * dz;
      // Rows whose texel centres (j + ½) lie within the hexagon's vertical extent.
      const int j0 = std::max(0, -floor_int(-(cv - hv_t - 0.5f)));
      const int j1 = std::min(m.nv - 1, floor_int(cv + hv_t - 0.5f));
      for (int j = j0; j <= j1; ++j) {
        const float qv = float(j) + 0.5f - cv;
        float lo = -hu_t, hi = hu_t;
        for (int k = 0; k < normals; ++k) {
          if (slabs[k].row_only) {
            if (std::abs(qv) > slabs[k].row_bound) hi = lo - 1;
            continue;
          }
          lo = std::max(lo, slabs[k].centre * qv - slabs[k].half);
          hi = std::min(hi, slabs[k].centre * qv + slabs[k].half);
        }
        if (hi < lo) continue;
        // Texels whose centres i + ½ lie in cu + [lo, hi].
        const int a0 = std::max(0, -floor_int(-(cu + lo - 0.5f)));
        const int a1 = std::min(m.nu - 1, floor_int(cu + hi - 0.5f));
        float* row = mine->data() + size_t(j) * m.nu;
        for (int i = a0; i <= a1; ++i) row[i] = std::max(row[i], depth);
      }
    }
  }
  for (const auto& e : extra) {
    const long texels = long(m.depth.size());
#pragma omp parallel for schedule(static)
    for (long t = 0; t < texels; ++t) m.depth[size_t(t)] = std::max(m.depth[size_t(t)], e[size_t(t)]);
  }
  return m;
}

}  // namespace

void hull_visibility(const VisibilityHull& hull, std::span<const float> points, Vec3 direction,
                     const uint8_t* only, std::vector<float>& visibility) {
  const long pixels = long(points.size() / 3);
  visibility.assign(size_t(pixels), 1.f);
  static thread_local ShadowMapBuffers buffers;
  ShadowMap map = make_shadow_map(hull, normalize(direction), buffers);
  const double offset = shadow_ray_offset(hull);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < pixels; ++i) {
    const float* p = points.data() + 3 * i;
    if ((only && !only[i]) || std::isnan(p[0])) continue;
    const Vec3 x{p[0], p[1], p[2]};
    visibility[i] = map.at(x) > dot(x, map.d) + offset ? 0.f : 1.f;
  }
  buffers.depth.swap(map.depth);
}

void directional_visibility(const ShadowLayer& layer, std::span<const float> points,
                            Vec3 direction, std::vector<float>& visibility) {
  if (points.size() != layer.traced.size() * 3)
    throw Error("shadow layer: the surface points do not match the selector's pixels");
  hull_visibility(layer.hull, points, direction, layer.traced.data(), visibility);
}

}  // namespace plenillum
