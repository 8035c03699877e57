// Image files. Reading gives linear float; writing picks the format from the extension: .exr is
// linear float (half or float), .png/.jpg an sRGB-encoded 8-bit view of the linear values. Writes
// are atomic (temporary file + rename). EXR goes through OpenEXR and PNG writing through libpng;
// every other format through OpenImageIO, in a module loaded only when such a file is first asked
// for (oiio_loader.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "image/image.h"

namespace plenillum {

struct ImageSpecInfo {
  int width = 0, height = 0, channels = 0;
  std::string format;  // OpenImageIO's format name, e.g. "openexr", "png"
};

// Header only: size and channels. Throws Error naming the file if it cannot be opened.
ImageSpecInfo read_image_spec(const std::filesystem::path& path);
// The whole image as float. Throws Error naming the file on any failure (missing, truncated...).
Image read_image(const std::filesystem::path& path);
// Reads the first `channels` channels (RGB from RGBA); throws if the file has fewer.
Image read_image_channels(const std::filesystem::path& path, int channels);

// Rows [y0, y1) of the first `channels` channels into dst ([y - y0][x][c], float), reading only
// the scanline chunks or tiles that hold them (scanline and tiled files). Throws Error naming
// the file, like read_image_channels.
void read_image_rows(const std::filesystem::path& path, int y0, int y1, int channels, float* dst);

// OpenEXR's decoding threads for this process (0: one per core; 1: the calling thread only).
void set_exr_decode_threads(int threads);

enum class ExrPixelType { half, single };
void write_image(const std::filesystem::path& path, const Image& image,
                 ExrPixelType exr_type = ExrPixelType::single);

// 8-bit data written as it is (no transfer curve: the bytes are not radiance), as PNG, atomically.
// `compression` (zlib's level 0..9) is not used: libpng's simplified API picks its own.
void write_png_bytes(const std::filesystem::path& path, int width, int height, int channels,
                     const std::vector<uint8_t>& bytes, int compression = 9);

// sRGB transfer of one linear value, clamped to [0, 1].
float linear_to_srgb(float v);
// Inverse sRGB transfer (8-bit sRGB files such as PNG are linearised with it on reading).
float srgb_to_linear(float v);

}  // namespace plenillum
