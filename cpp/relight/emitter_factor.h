// The per-pixel factor of one emitter (falloff, spot cone, projector slide), shared by the
// per-pixel path and the batched path of positional.cpp / positional_batch.cpp. Internal header.
#pragma once

#include <algorithm>
#include <cmath>

#include "image/image.h"
#include "relight/positional.h"

namespace plenillum::detail {

// Bilinear lookup of a slide at image position (px, py), pixel centres at i + ½, edges clamped.
inline void slide_rgb(const Image& img, float px, float py, float* rgb) {
  float fx = std::clamp(px - 0.5f, 0.f, float(img.width - 1));
  float fy = std::clamp(py - 0.5f, 0.f, float(img.height - 1));
  int x0 = int(fx), y0 = int(fy);
  int x1 = std::min(x0 + 1, img.width - 1), y1 = std::min(y0 + 1, img.height - 1);
  float tx = fx - x0, ty = fy - y0;
  for (int c = 0; c < 3; ++c) {
    float top = img.at(x0, y0, c) * (1 - tx) + img.at(x1, y0, c) * tx;
    float bottom = img.at(x0, y1, c) * (1 - tx) + img.at(x1, y1, c) * tx;
    rgb[c] = top * (1 - ty) + bottom * ty;
  }
}

inline float falloff_factor(const Emitter& e, float d2, float d) {
  switch (e.falloff) {
    case Falloff::inverse_square: return 1.f / (d2 + e.soften);
    case Falloff::none: return 1.f;
    case Falloff::povray_fade:
      if (e.fade_power <= 0) return 1.f;
      if (e.fade_distance < 1e-10f) return std::pow(d, -e.fade_power);
      return 2.f / (1.f + std::pow(d / e.fade_distance, e.fade_power));
  }
  return 1.f;
}

// POV-Ray's cubic_spline(low, high, pos).
inline float cubic_edge(float low, float high, float pos) {
  if (pos < low) return 0.f;
  if (pos >= high) return 1.f;
  float t = (pos - low) / (high - low);
  return (3 - 2 * t) * t * t;
}

// A spot's cone factor for c = cos(angle to the axis): POV-Ray's cos^tightness and cubic edge.
inline float cone_factor(const Emitter& e, float c) {
  if (c <= 0) return 0.f;
  float f = 1.f;
  if (e.tightness > 0) f *= std::pow(c, e.tightness);
  if (c < e.cos_inner) f *= cubic_edge(e.cos_outer, e.cos_inner, c);
  return f;
}

// A projector's slide colour at surface point x; false outside its field of view.
inline bool slide_factor(const Emitter& e, const float* x, float* s) {
  float q[3] = {x[0] - e.pos[0], x[1] - e.pos[1], x[2] - e.pos[2]};
  float z = q[0] * e.axis[0] + q[1] * e.axis[1] + q[2] * e.axis[2];
  if (z <= 0) return false;
  float u = (q[0] * e.right[0] + q[1] * e.right[1] + q[2] * e.right[2]) / (z * e.tan_x);
  float v = (q[0] * e.up[0] + q[1] * e.up[1] + q[2] * e.up[2]) / (z * e.tan_y);
  if (u < -1 || u > 1 || v < -1 || v > 1) return false;
  slide_rgb(*e.slide, (u + 1) * 0.5f * e.slide->width, (1 - v) * 0.5f * e.slide->height, s);
  return true;
}

// The emitter's RGB factor at surface point x seen along unit direction (dx, dy, dz) towards
// the light at distance d; false when it does not light x.
inline bool emitter_factor(const Emitter& e, const float* x, float dx, float dy, float dz, float d2,
                           float d, float* rgb) {
  float f = falloff_factor(e, d2, d);
  if (e.cone) {
    f *= cone_factor(e, -(dx * e.axis[0] + dy * e.axis[1] + dz * e.axis[2]));
    if (f == 0.f) return false;
  }
  if (e.slide) {
    float s[3];
    if (!slide_factor(e, x, s)) return false;
    for (int c = 0; c < 3; ++c) rgb[c] = e.rgb[c] * f * s[c];
    return true;
  }
  for (int c = 0; c < 3; ++c) rgb[c] = e.rgb[c] * f;
  return true;
}

}  // namespace plenillum::detail
