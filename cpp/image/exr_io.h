// EXR files through OpenEXR itself (no OpenImageIO): the format every capture frame, depth pass
// and linear output uses, so that reading a capture or writing an .exr loads only OpenEXR.
// Channels come in OpenImageIO's order (per layer R, G, B, A, then depth, then the rest by name)
// so that "the first three channels" means the same as before. Internal to image/: callers use
// image_io.h.
#pragma once

#include <filesystem>
#include <string>

#include "image/image.h"

namespace plenillum {

// True if the file starts with OpenEXR's magic number (false if it cannot be read).
bool has_exr_magic(const std::filesystem::path& path);

struct ExrSpec {
  int width = 0, height = 0, channels = 0;
};

// Each throws Error naming `path` on any failure (corrupt header, truncated pixels...).
ExrSpec read_exr_spec(const std::filesystem::path& path);
// Rows [y0, y1) of the data window, first `channels` channels, [y - y0][x][c] (scanline and
// tiled files alike; OpenEXR reads only the chunks holding them).
void read_exr_rows(const std::filesystem::path& path, int y0, int y1, int channels, float* dst);
// Writes `image` to `file` (already the temporary: image_io.cpp makes the write atomic), ZIP
// compressed, as half or float; `target` is the name errors give. Checks the stream after the
// last byte, since OpenEXR's destructor swallows a failed write of the offset table.
void write_exr(const std::filesystem::path& file, const std::filesystem::path& target,
               const Image& image, bool as_half);

// OpenEXR's decoding threads for this process (0: one per core; 1: the calling thread only).
void set_exr_threads(int threads);

}  // namespace plenillum
