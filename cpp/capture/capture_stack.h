// CaptureStack: a loaded capture — the manifest and every frame's linear RGB radiance, validated.
#pragma once

#include <filesystem>
#include <vector>

#include "capture/manifest.h"
#include "sphere/grid.h"
#include "util/progress.h"

namespace plenillum {

struct CaptureStack {
  std::filesystem::path dir;
  Manifest manifest;
  SphereGrid grid{GridSpec{}};
  int width = 0, height = 0;
  std::vector<float> samples;     // [direction][y][x][rgb]; skipped directions are exactly zero
  size_t nonfinite_replaced = 0;  // NaN/Inf values set to 0 (only with allow_nonfinite)

  size_t pixels() const { return size_t(width) * height; }
  size_t frame_floats() const { return pixels() * 3; }
  const float* frame(int i) const { return samples.data() + size_t(i) * frame_floats(); }
  float* frame(int i) { return samples.data() + size_t(i) * frame_floats(); }
};

struct LoadOptions {
  bool allow_nonfinite = false;  // replace NaN/Inf pixels by 0 and report them instead of failing
  ProgressFn progress;
};

// Loads and validates: every frame present, readable, of the manifest's size with ≥ 3 channels,
// finite. Each failure is an Error naming the file and the field or pixel.
CaptureStack load_capture(const std::filesystem::path& dir, const LoadOptions& options = {});

}  // namespace plenillum
