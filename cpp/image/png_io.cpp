// PNG writing through libpng (see png_io.h).
#include "image/png_io.h"

#include <png.h>

#include <string>

#include "util/error.h"

namespace plenillum {

void write_png_srgb8(const std::filesystem::path& file, const std::filesystem::path& target,
                     int width, int height, int channels, const uint8_t* data) {
  static const png_uint_32 kFormats[] = {PNG_FORMAT_GRAY, PNG_FORMAT_GA, PNG_FORMAT_RGB,
                                         PNG_FORMAT_RGBA};
  if (channels < 1 || channels > 4)
    throw Error(target.string() + ": a PNG holds 1 to 4 channels, not " +
                std::to_string(channels) + " (write an .exr)");
  png_image image{};
  image.version = PNG_IMAGE_VERSION;
  image.width = png_uint_32(width);
  image.height = png_uint_32(height);
  image.format = kFormats[channels - 1];  // 8-bit without the linear flag: sRGB-encoded
  if (!png_image_write_to_file(&image, file.c_str(), 0, data, 0, nullptr))
    throw Error(target.string() + ": cannot write PNG: " + image.message);
  png_image_free(&image);
}

}  // namespace plenillum
