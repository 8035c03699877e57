// Quantising coefficient maps and depth into 8-bit planes for the web viewer (see web_planes.h).
#include "export/web_planes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "camera/camera.h"
#include "util/error.h"

namespace plenillum {

namespace {

// A pixel darker than this fraction of the channel's brightest DC carries no ratio (its ratios
// would be noise over zero; the page gets 0 for them).
constexpr double kRatioFloor = 1e-6;
constexpr double kNoSurface = kNoSurfaceThreshold;

uint8_t ratio_byte(double r, double scale) {
  if (!(scale > 0)) return 128;
  double t = std::clamp(r / scale, -1.0, 1.0);
  return uint8_t(128 + std::lround(127 * t));
}

// Writes n values (every `stride`-th of `v`) as bytes b = 255·(v/scale)^(1/γ) into every third
// byte of `out`, scale the largest value (negative values as 0); returns the scale.
double power_curve_bytes(const float* v, size_t stride, size_t n, uint8_t* out) {
  double top = 0;
  for (size_t p = 0; p < n; ++p) top = std::max(top, double(v[p * stride]));
  for (size_t p = 0; p < n; ++p) {
    double t = top > 0 ? std::max(0.0, double(v[p * stride])) / top : 0;
    out[p * 3] = uint8_t(std::lround(255 * std::pow(t, 1 / kWebDcGamma)));
  }
  return top;
}

}  // namespace

double sh_ratio_bound(int l, int m) {
  // max|Y_lm| over the sphere, found on a fine θ grid (the φ factor peaks at 1, times √2 for
  // m ≠ 0); Y_lm for l ≤ 9 varies slowly enough that 4096 rows find the peak to < 1e-5.
  ShBasis basis(l);
  std::vector<double> y(basis.count());
  double peak = 0;
  for (int i = 0; i <= 4096; ++i) {
    double theta = std::numbers::pi * i / 4096;
    basis.eval(std::sin(theta), std::cos(theta), 0.0, y.data());
    double v = std::abs(y[sh_index(l, std::abs(m))]);
    peak = std::max(peak, v);
  }
  return peak * std::sqrt(4 * std::numbers::pi);
}

WebPlane quantise_web_plane(const CoefficientMaps& maps, int k) {
  if (maps.channels != 3) throw Error("web export: the maps have " +
                                      std::to_string(maps.channels) + " channels, not 3");
  WebPlane plane;
  plane.width = maps.width;
  plane.height = maps.height;
  const size_t n = maps.pixels();
  plane.rgb.assign(n * 3, 0);
  const int l = int(std::sqrt(double(k)));
  const double bound = k == 0 ? 0 : sh_ratio_bound(l, k - l * l - l);
  for (int c = 0; c < 3; ++c) {
    const float* dc = maps.map(c, 0);
    double dc_max = 0;
    for (size_t p = 0; p < n; ++p) dc_max = std::max(dc_max, double(dc[p]));
    if (k == 0) {
      plane.scale[c] = power_curve_bytes(dc, 1, n, plane.rgb.data() + c);
      continue;
    }
    const float* ck = maps.map(c, k);
    const double floor = kRatioFloor * dc_max;
    double peak = 0;
    for (size_t p = 0; p < n; ++p)
      if (dc[p] > floor) peak = std::max(peak, std::abs(double(ck[p]) / dc[p]));
    plane.scale[c] = std::min(peak, bound);
    for (size_t p = 0; p < n; ++p)
      plane.rgb[p * 3 + c] =
          dc[p] > floor ? ratio_byte(double(ck[p]) / dc[p], plane.scale[c]) : uint8_t(128);
  }
  return plane;
}

WebPlane quantise_web_static(const std::vector<float>& layer, int width, int height) {
  const size_t n = size_t(width) * size_t(height);
  if (layer.size() != n * 3)
    throw Error("web export: the static layer holds " + std::to_string(layer.size()) +
                " values, not " + std::to_string(n * 3) + " (" + std::to_string(width) + "x" +
                std::to_string(height) + " RGB)");
  WebPlane plane;
  plane.width = width;
  plane.height = height;
  plane.rgb.assign(n * 3, 0);
  for (int c = 0; c < 3; ++c)
    plane.scale[c] = power_curve_bytes(layer.data() + c, 3, n, plane.rgb.data() + c);
  return plane;
}

double decode_web_dc(uint8_t b, double scale) { return scale * std::pow(b / 255.0, kWebDcGamma); }

double decode_web_ratio(uint8_t b, double scale) { return scale * (int(b) - 128) / 127.0; }

WebDepth quantise_web_depth(const std::vector<float>& depth) {
  WebDepth out;
  for (float d : depth)
    if (std::isfinite(d) && d < kNoSurface) out.max_depth = std::max(out.max_depth, double(d));
  out.rgb.assign(depth.size() * 3, 0xFF);
  constexpr double kFull = 16777214;  // 0xFFFFFE: 0xFFFFFF means "no surface"
  for (size_t p = 0; p < depth.size(); ++p) {
    double d = depth[p];
    if (!std::isfinite(d) || d >= kNoSurface || !(out.max_depth > 0)) continue;
    uint32_t v = uint32_t(std::lround(std::clamp(d / out.max_depth, 0.0, 1.0) * kFull));
    out.rgb[p * 3] = uint8_t(v >> 16);
    out.rgb[p * 3 + 1] = uint8_t(v >> 8);
    out.rgb[p * 3 + 2] = uint8_t(v);
  }
  return out;
}

}  // namespace plenillum
