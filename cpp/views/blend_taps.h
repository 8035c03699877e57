// What planning a light-field view and using its plan share (lightfield_view.cpp,
// lightfield_viewer.cpp): the pixels a tap samples, and a flag several threads may set.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstdint>

#include "views/lightfield_view.h"

namespace plenillum {

// The four pixels (and bilinear weights) a tap samples in a w × h view; edges clamp.
struct TapFootprint {
  int x0, x1, y0, y1;
  float tx, ty;
};
inline TapFootprint tap_footprint(const BlendTap& t, int w, int h) {
  const float fx = std::clamp(t.px - 0.5f, 0.f, float(w - 1));
  const float fy = std::clamp(t.py - 0.5f, 0.f, float(h - 1));
  TapFootprint f;
  f.x0 = int(fx);
  f.y0 = int(fy);
  f.x1 = std::min(f.x0 + 1, w - 1);
  f.y1 = std::min(f.y0 + 1, h - 1);
  f.tx = fx - float(f.x0);
  f.ty = fy - float(f.y0);
  return f;
}

// Sets a byte that other threads may set too (relaxed atomics: plain byte stores on x86).
inline void mark_shared(uint8_t& flag) {
  if (!std::atomic_ref<uint8_t>(flag).load(std::memory_order_relaxed))
    std::atomic_ref<uint8_t>(flag).store(1, std::memory_order_relaxed);
}

}  // namespace plenillum
