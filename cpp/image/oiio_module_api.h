// The C interface of the OpenImageIO module (cpp/image/oiio/, built as libplenillum_oiio.so).
// The core reads and writes EXR with OpenEXR itself; every other format goes through this
// module, which the core dlopens only when such a file is asked for, so that a process that
// never touches a PNG or an HDR does not load OpenImageIO and the few hundred libraries Debian's
// build of it pulls in (GDAL, FFmpeg, OpenCV...). Plain C types only: the two sides need not
// agree on anything but this header.
#pragma once

#include <cstddef>
#include <cstdint>

extern "C" {

// Bumped whenever a field or a function's meaning changes; the loader refuses another version.
constexpr int kPlenillumOiioAbiVersion = 1;

struct PlenillumOiioSpec {
  int width, height, channels;
  int alpha_channel;   // -1: none
  int srgb_8bit;       // 1: integer pixels encoded with the sRGB transfer (PNG, JPEG...)
  char format[32];     // OpenImageIO's format name, e.g. "png"
};

// Every function returns 0 on success; on failure it writes a NUL-terminated message (without
// the file name) into error[0..error_size) and returns non-zero.
struct PlenillumOiioApi {
  int abi_version;
  int (*read_spec)(const char* path, PlenillumOiioSpec* spec, char* error, size_t error_size);
  // Rows [y0, y1) of the first `channels` channels as float, [y - y0][x][c] (tiled files too).
  int (*read_rows)(const char* path, int y0, int y1, int channels, float* dst, char* error,
                   size_t error_size);
  // An 8-bit sRGB image; the format follows the extension of `path`. jpeg_quality ≤ 0: default.
  int (*write_srgb8)(const char* path, int width, int height, int channels, const uint8_t* data,
                     int jpeg_quality, char* error, size_t error_size);
};

// The module's one exported symbol.
const PlenillumOiioApi* plenillum_oiio_api(void);
using PlenillumOiioApiFunction = const PlenillumOiioApi* (*)(void);
}
