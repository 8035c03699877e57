// PNG writing with libpng itself (its simplified API): relit previews and views are written as
// PNG far more often than any other non-EXR format, and libpng is a small library where
// OpenImageIO loads a few hundred. Internal to image/: callers use image_io.h.
#pragma once

#include <cstdint>
#include <filesystem>

namespace plenillum {

// An 8-bit sRGB-encoded image of 1 to 4 channels (grey, grey+alpha, RGB, RGBA), [y][x][c], to
// `file` (already the temporary); `target` is the name errors give. libpng checks the flush and
// the close, so a full disk is an error.
void write_png_srgb8(const std::filesystem::path& file, const std::filesystem::path& target,
                     int width, int height, int channels, const uint8_t* data);

}  // namespace plenillum
