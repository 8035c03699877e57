// The pieces load_capture is made of, shared with the streamed encoder (encode/stream_encoder.h),
// which reads the same frames a strip of rows at a time: one check per frame file, one row reader
// with the NaN/Inf check, and the depth file.
#pragma once

#include <filesystem>
#include <vector>

#include "capture/manifest.h"
#include "sphere/grid.h"

namespace plenillum {

// The frame of direction i (or its unshadowed twin): exists (else names the grid direction),
// opens, has the manifest's size and at least RGB. Throws Error naming the file.
void check_frame_file(const std::filesystem::path& dir, const Manifest& manifest,
                      const SphereGrid& grid, int i, FramePass pass = FramePass::shadowed);

// Rows [y0, y1) of a frame's RGB into dst ([y - y0][x][rgb]). A NaN/Inf value is an Error
// naming the file, pixel and channel, unless `allow_nonfinite`: then it becomes 0 and counts in
// the returned number.
size_t read_frame_rows(const std::filesystem::path& file, int y0, int y1, int width,
                       bool allow_nonfinite, float* dst);

// The manifest's static layer (static_file: what the scene shows without the grid light),
// [y][x][rgb], validated like a frame (size, RGB, finite); empty without one.
std::vector<float> load_capture_static(const std::filesystem::path& dir, const Manifest& manifest);

// Takes the static layer's rows [y0, y1) out of frame rows dst ([y - y0][x][rgb]), clamped at 0:
// a light only adds radiance. Frame and static layer come from the same deterministic render, so
// where the grid light adds nothing they are equal and the difference is exactly 0; what goes
// below 0 is half-float rounding of the two (at most 2^-11 of the static value) or a scene
// effect that does not add up light by light (radiosity's sampling), neither of which is light.
// A no-op when `layer` is empty.
void subtract_static_rows(const std::vector<float>& layer, int y0, int y1, int width, float* dst);

// The manifest's depth file ([y][x], +Inf read as 1e10), validated; empty without one.
std::vector<float> load_capture_depth(const std::filesystem::path& dir, const Manifest& manifest);

}  // namespace plenillum
