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
  // [y][x] distance along each pixel's ray to the first surface, in renderer units (the
  // manifest's depth_file); empty when the capture has no depth. Rays that hit nothing hold a
  // huge value (≥ 1e9; +Inf in the file is read as 1e10).
  std::vector<float> depth;
  // The unshadowed pass, laid out as samples (skipped twins exactly zero); empty unless loaded
  // with LoadOptions::unshadowed from a capture that has one.
  std::vector<float> unshadowed;
  // The static layer ([y][x][rgb], the manifest's static_file): what the scene shows without the
  // grid light. load_capture has already taken it out of samples and unshadowed, so they hold
  // the grid light's response alone; every relight adds it back (relight/static_layer.h).
  // Empty when the capture has none.
  std::vector<float> static_layer;

  size_t pixels() const { return size_t(width) * height; }
  size_t frame_floats() const { return pixels() * 3; }
  const float* frame(int i) const { return samples.data() + size_t(i) * frame_floats(); }
  float* frame(int i) { return samples.data() + size_t(i) * frame_floats(); }
  bool has_unshadowed() const { return !unshadowed.empty(); }
  const float* unshadowed_frame(int i) const {
    return unshadowed.data() + size_t(i) * frame_floats();
  }
};

struct LoadOptions {
  bool allow_nonfinite = false;  // replace NaN/Inf pixels by 0 and report them instead of failing
  ProgressFn progress;
  bool unshadowed = false;  // also load the unshadowed pass, when the manifest has one
};

// Loads and validates: the static layer and the depth file if the manifest names one (its size, one channel at least,
// no NaN or negative distance), every frame present, readable, of the manifest's size with ≥ 3
// channels, finite; with options.unshadowed, every unshadowed frame the same way. Each failure is
// an Error naming the file and the field or pixel.
CaptureStack load_capture(const std::filesystem::path& dir, const LoadOptions& options = {});

}  // namespace plenillum
