// The shadow layer's selector bits and per-light visibility (see shadow_layer.h).
#include "shadow/shadow_layer.h"

#include <algorithm>
#include <cmath>
#include <limits>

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

namespace {

// An orthographic shadow map of the hull for light from `d`: over the plane ⊥ d, the largest
// depth x·d of a solid voxel covering each texel. A surface point is in shadow exactly when a
// solid voxel lies above it, towards the light, in its column: when the map's depth there
// exceeds its own by more than the shadow-ray offset. Each boundary voxel covers the texels
// its cube's projection spans; texels are 0.75 voxels, so an edge lands within a voxel, as a
// traced ray's does.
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

ShadowMap make_shadow_map(const VisibilityHull& hull, Vec3 d) {
  ShadowMap m;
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
  const long count = long(hull.boundary.size() / 3);
  for (long b = 0; b < count; ++b) {
    const Vec3 c{hull.boundary[3 * b], hull.boundary[3 * b + 1], hull.boundary[3 * b + 2]};
    const double cu = dot(c, m.u) - m.u0, cv = dot(c, m.v) - m.v0;
    const float depth = float(dot(c, d));
    // Texels whose centres lie inside the hexagon's bounding box, then inside the hexagon.
    const int i0 = std::max(0, int(std::ceil((cu - hu) / m.texel - 0.5)));
    const int i1 = std::min(m.nu - 1, int(std::floor((cu + hu) / m.texel - 0.5)));
    const int j0 = std::max(0, int(std::ceil((cv - hv) / m.texel - 0.5)));
    const int j1 = std::min(m.nv - 1, int(std::floor((cv + hv) / m.texel - 0.5)));
    for (int j = j0; j <= j1; ++j) {
      float* row = m.depth.data() + size_t(j) * m.nu;
      const double qv = (j + 0.5) * m.texel - cv;
      for (int i = i0; i <= i1; ++i) {
        const double qu = (i + 0.5) * m.texel - cu;
        bool inside = true;
        for (int k = 0; k < normals && inside; ++k)
          inside = std::abs(qu * n[k][0] + qv * n[k][1]) <= bound[k];
        if (inside) row[i] = std::max(row[i], depth);
      }
    }
  }
  return m;
}

}  // namespace

void hull_visibility(const VisibilityHull& hull, std::span<const float> points, Vec3 direction,
                     const uint8_t* only, std::vector<float>& visibility) {
  const long pixels = long(points.size() / 3);
  visibility.assign(size_t(pixels), 1.f);
  const ShadowMap map = make_shadow_map(hull, normalize(direction));
  const double offset = shadow_ray_offset(hull);
#pragma omp parallel for schedule(static)
  for (long i = 0; i < pixels; ++i) {
    const float* p = points.data() + 3 * i;
    if ((only && !only[i]) || std::isnan(p[0])) continue;
    const Vec3 x{p[0], p[1], p[2]};
    visibility[i] = map.at(x) > dot(x, map.d) + offset ? 0.f : 1.f;
  }
}

void directional_visibility(const ShadowLayer& layer, std::span<const float> points,
                            Vec3 direction, std::vector<float>& visibility) {
  if (points.size() != layer.traced.size() * 3)
    throw Error("shadow layer: the surface points do not match the selector's pixels");
  hull_visibility(layer.hull, points, direction, layer.traced.data(), visibility);
}

}  // namespace plenillum
