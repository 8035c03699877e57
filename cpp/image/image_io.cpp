// Image files (see image_io.h): EXR through OpenEXR (exr_io.h), PNG writing through libpng
// (png_io.h), everything else through the OpenImageIO module loaded on first use (oiio_loader.h); float reading with errors that name the
// file, and extension-driven atomic writing (.exr linear float/half, .png/.jpg sRGB 8-bit views).
#include "image/image_io.h"


#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "image/exr_io.h"
#include "image/oiio_loader.h"
#include "image/png_io.h"
#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// Larger images than this are refused before allocation (a corrupt header can claim anything).
constexpr uint64_t kMaxImageFloats = uint64_t(1) << 30;
constexpr int kMaxImageSide = 1 << 16;
constexpr int kJpegQuality = 95;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// What image_io needs of any file's header, whichever library read it.
struct FileSpec {
  int width = 0, height = 0, channels = 0;
  int alpha_channel = -1;
  bool srgb_8bit = false;  // 8-bit sRGB-encoded values (PNG, JPEG): linearised on reading
  bool exr = false;
  std::string format;
};

[[noreturn]] void module_failure(const fs::path& path, const char* error) {
  throw Error(path.string() + ": " + error);
}

// The header of `path` from OpenEXR (EXR) or the OpenImageIO module (anything else), checked
// for existence and plausible size before any pixel is allocated.
FileSpec open_spec(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw Error(path.string() + ": is a directory, not an image");
  FileSpec s;
  if (has_exr_magic(path)) {
    ExrSpec e = read_exr_spec(path);
    s = {e.width, e.height, e.channels, -1, false, true, "openexr"};
  } else {
    PlenillumOiioSpec o{};
    char error[1024];
    if (oiio_module(path).read_spec(path.c_str(), &o, error, sizeof error) != 0)
      module_failure(path, error);
    s = {o.width, o.height, o.channels, o.alpha_channel, o.srgb_8bit != 0, false, o.format};
  }
  if (s.width <= 0 || s.height <= 0 || s.channels <= 0 || s.width > kMaxImageSide ||
      s.height > kMaxImageSide || uint64_t(s.width) * s.height * s.channels > kMaxImageFloats)
    throw Error(path.string() + ": implausible image size " + std::to_string(s.width) + "x" +
                std::to_string(s.height) + " with " + std::to_string(s.channels) +
                " channels (corrupt header?)");
  return s;
}

// 8-bit files such as PNG carry sRGB-encoded values; the core works on linear radiance.
void linearize_if_srgb(const FileSpec& spec, float* data, size_t pixels, int channels) {
  if (!spec.srgb_8bit) return;
  for (size_t p = 0; p < pixels; ++p)
    for (int c = 0; c < channels; ++c)
      if (c != spec.alpha_channel) {
        float& v = data[p * channels + c];
        v = srgb_to_linear(v);
      }
}

// Refuses a file with fewer than `channels` channels.
void check_channels(const fs::path& path, const FileSpec& spec, int channels) {
  if (spec.channels < channels)
    throw Error(path.string() + ": has " + std::to_string(spec.channels) + " channel" +
                (spec.channels == 1 ? "" : "s") + ", needs at least " + std::to_string(channels) +
                (channels == 3 ? " (RGB)" : ""));
}

void read_rows_of(const fs::path& path, const FileSpec& spec, int y0, int y1, int channels,
                  float* dst) {
  if (spec.exr) {
    read_exr_rows(path, y0, y1, channels, dst);
  } else {
    char error[1024];
    if (oiio_module(path).read_rows(path.c_str(), y0, y1, channels, dst, error, sizeof error))
      module_failure(path, error);
  }
  linearize_if_srgb(spec, dst, size_t(y1 - y0) * spec.width, channels);
}

Image read_first_channels(const fs::path& path, int channels) {
  const FileSpec spec = open_spec(path);
  if (channels <= 0) channels = spec.channels;
  check_channels(path, spec, channels);
  Image image(spec.width, spec.height, channels);
  read_rows_of(path, spec, 0, spec.height, channels, image.pixels.data());
  return image;
}

uint8_t to_srgb8(float v) {
  if (!(v == v)) v = 0;  // NaN shows as black in a preview
  return static_cast<uint8_t>(std::lround(linear_to_srgb(v) * 255.f));
}

// The 8-bit sRGB view of `image`: PNG through libpng, JPEG through the OpenImageIO module.
void write_srgb8(const fs::path& path, const Image& image, bool jpeg) {
  // JPEG has no alpha: keep at most RGB there.
  const int channels = jpeg ? std::min(image.channels, 3) : image.channels;
  std::vector<uint8_t> bytes(image.pixel_count() * channels);
  for (size_t p = 0; p < image.pixel_count(); ++p)
    for (int c = 0; c < channels; ++c) {
      float v = image.pixels[p * image.channels + c];
      // Alpha (the fourth channel) is coverage, not radiance: no transfer curve.
      bytes[p * channels + c] =
          (c == 3) ? static_cast<uint8_t>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f))
                   : to_srgb8(v);
    }
  if (!jpeg) {
    write_atomically(path, [&](const fs::path& tmp) {
      write_png_srgb8(tmp, path, image.width, image.height, channels, bytes.data());
    });
    return;
  }
  const PlenillumOiioApi& module = oiio_module(path);
  write_atomically(path, [&](const fs::path& tmp) {
    char error[1024];
    if (module.write_srgb8(tmp.c_str(), image.width, image.height, channels, bytes.data(),
                           jpeg ? kJpegQuality : 0, error, sizeof error) != 0)
      module_failure(path, error);
  });
}

}  // namespace

float linear_to_srgb(float v) {
  if (!(v > 0)) return 0;
  if (v >= 1) return 1;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

void write_png_bytes(const fs::path& path, int width, int height, int channels,
                     const std::vector<uint8_t>& bytes, int compression) {
  if (width <= 0 || height <= 0 || channels <= 0 ||
      bytes.size() != size_t(width) * height * channels)
    throw Error(path.string() + ": cannot write an empty or inconsistent image");
  // libpng's simplified API picks its own zlib level; `compression` is kept for callers.
  (void)compression;
  write_atomically(path, [&](const fs::path& tmp) {
    write_png_srgb8(tmp, path, width, height, channels, bytes.data());
  });
}

float srgb_to_linear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

ImageSpecInfo read_image_spec(const fs::path& path) {
  FileSpec s = open_spec(path);
  return {s.width, s.height, s.channels, s.format};
}

Image read_image(const fs::path& path) { return read_first_channels(path, 0); }

Image read_image_channels(const fs::path& path, int channels) {
  if (channels <= 0)
    throw Error(path.string() + ": asked for " + std::to_string(channels) + " channels");
  return read_first_channels(path, channels);
}

void set_exr_decode_threads(int threads) { set_exr_threads(threads); }

void read_image_rows(const fs::path& path, int y0, int y1, int channels, float* dst) {
  const FileSpec spec = open_spec(path);
  check_channels(path, spec, channels);
  if (y0 < 0 || y1 > spec.height || y0 >= y1)
    throw Error(path.string() + ": rows " + std::to_string(y0) + ".." + std::to_string(y1) +
                " are outside its " + std::to_string(spec.height) + " rows");
  read_rows_of(path, spec, y0, y1, channels, dst);
}

void write_image(const fs::path& path, const Image& image, ExrPixelType exr_type) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != image.pixel_count() * image.channels)
    throw Error(path.string() + ": cannot write an empty or inconsistent image (" +
                std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
                std::to_string(image.channels) + ")");
  std::string ext = lower(path.extension().string());
  if (ext == ".exr") {
    write_atomically(path, [&](const fs::path& tmp) {
      write_exr(tmp, path, image, exr_type == ExrPixelType::half);
    });
  } else if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    write_srgb8(path, image, ext != ".png");
  } else {
    throw Error(path.string() + ": unsupported image extension '" + path.extension().string() +
                "' (use .exr, .png or .jpg)");
  }
}

}  // namespace plenillum
