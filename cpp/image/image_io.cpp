// Image files through OpenImageIO (see image_io.h): float reading with errors that name the file,
// and extension-driven atomic writing (.exr linear float/half, .png/.jpg sRGB 8-bit views).
#include "image/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "util/atomic_file.h"
#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// Larger images than this are refused before allocation (a corrupt header can claim anything).
constexpr uint64_t kMaxImageFloats = uint64_t(1) << 30;
constexpr int kMaxImageSide = 1 << 16;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// OIIO keeps errors in per-thread and per-object buffers; always fetch (and clear) both.
std::string oiio_error(const OIIO::ImageInput* in) {
  std::string e = in ? in->geterror() : std::string();
  std::string g = OIIO::geterror();
  if (e.empty()) e = g;
  if (e.empty()) e = "unknown OpenImageIO error";
  while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
  return e;
}

std::unique_ptr<OIIO::ImageInput> open_input(const fs::path& path) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(path.string() + ": no such file");
  if (fs::is_directory(path, ec)) throw Error(path.string() + ": is a directory, not an image");
  auto in = OIIO::ImageInput::open(path.string());
  if (!in) throw Error(path.string() + ": cannot read image: " + oiio_error(nullptr));
  const OIIO::ImageSpec& s = in->spec();
  if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0 || s.width > kMaxImageSide ||
      s.height > kMaxImageSide || uint64_t(s.width) * s.height * s.nchannels > kMaxImageFloats)
    throw Error(path.string() + ": implausible image size " + std::to_string(s.width) + "x" +
                std::to_string(s.height) + " with " + std::to_string(s.nchannels) +
                " channels (corrupt header?)");
  return in;
}

// 8-bit files such as PNG carry sRGB-encoded values; the core works on linear radiance.
void linearize_if_srgb(const OIIO::ImageSpec& spec, float* data, size_t pixels, int channels) {
  if (lower(spec.get_string_attribute("oiio:ColorSpace")) != "srgb") return;
  if (spec.format.basetype == OIIO::TypeDesc::FLOAT || spec.format.basetype == OIIO::TypeDesc::HALF)
    return;
  for (size_t p = 0; p < pixels; ++p)
    for (int c = 0; c < channels; ++c)
      if (c != spec.alpha_channel) {
        float& v = data[p * channels + c];
        v = srgb_to_linear(v);
      }
}

// Refuses a file with fewer than `channels` channels.
void check_channels(const fs::path& path, const OIIO::ImageSpec& spec, int channels) {
  if (spec.nchannels < channels)
    throw Error(path.string() + ": has " + std::to_string(spec.nchannels) + " channel" +
                (spec.nchannels == 1 ? "" : "s") + ", needs at least " + std::to_string(channels) +
                (channels == 3 ? " (RGB)" : ""));
}

Image read_first_channels(const fs::path& path, int channels) {
  auto in = open_input(path);
  const OIIO::ImageSpec spec = in->spec();
  if (channels <= 0) channels = spec.nchannels;
  check_channels(path, spec, channels);
  Image image(spec.width, spec.height, channels);
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, image.pixels.data()))
    throw Error(path.string() +
                ": cannot read pixels (truncated or corrupt file?): " + oiio_error(in.get()));
  if (!in->close()) oiio_error(in.get());  // a close failure after a full read loses nothing
  linearize_if_srgb(spec, image.pixels.data(), image.pixel_count(), channels);
  return image;
}

uint8_t to_srgb8(float v) {
  if (!(v == v)) v = 0;  // NaN shows as black in a preview
  return static_cast<uint8_t>(std::lround(linear_to_srgb(v) * 255.f));
}

void write_with_oiio(const fs::path& target, const fs::path& tmp, const OIIO::ImageSpec& spec,
                     OIIO::TypeDesc data_type, const void* data) {
  auto out = OIIO::ImageOutput::create(tmp.string());
  if (!out) throw Error(target.string() + ": cannot write this format: " + oiio_error(nullptr));
  if (!out->open(tmp.string(), spec))
    throw Error(target.string() + ": cannot create file: " + out->geterror());
  if (!out->write_image(data_type, data))
    throw Error(target.string() + ": cannot write pixels: " + out->geterror());
  if (!out->close()) throw Error(target.string() + ": cannot finish file: " + out->geterror());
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
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
  spec.attribute("png:compressionLevel", compression);
  write_atomically(path, [&](const fs::path& tmp) {
    write_with_oiio(path, tmp, spec, OIIO::TypeDesc::UINT8, bytes.data());
  });
}

float srgb_to_linear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

ImageSpecInfo read_image_spec(const fs::path& path) {
  auto in = open_input(path);
  ImageSpecInfo info{in->spec().width, in->spec().height, in->spec().nchannels, in->format_name()};
  in->close();
  return info;
}

Image read_image(const fs::path& path) { return read_first_channels(path, 0); }

Image read_image_channels(const fs::path& path, int channels) {
  if (channels <= 0)
    throw Error(path.string() + ": asked for " + std::to_string(channels) + " channels");
  return read_first_channels(path, channels);
}

void set_exr_decode_threads(int threads) { OIIO::attribute("exr_threads", threads); }

void read_image_rows(const fs::path& path, int y0, int y1, int channels, float* dst,
                     std::vector<float>& scratch) {
  auto in = open_input(path);
  const OIIO::ImageSpec& spec = in->spec();
  check_channels(path, spec, channels);
  if (y0 < 0 || y1 > spec.height || y0 >= y1)
    throw Error(path.string() + ": rows " + std::to_string(y0) + ".." + std::to_string(y1) +
                " are outside its " + std::to_string(spec.height) + " rows");
  const OIIO::stride_t pixel = OIIO::stride_t(channels) * sizeof(float);
  bool ok;
  if (spec.tile_width > 0) {
    // Tiles must be read whole: the rows of the tiles that hold [y0, y1), then the rows asked.
    const int th = std::max(spec.tile_height, 1);
    const int t0 = (y0 / th) * th, t1 = std::min(spec.height, ((y1 + th - 1) / th) * th);
    scratch.resize(size_t(t1 - t0) * spec.width * channels);
    ok = in->read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + t0, spec.y + t1, spec.z,
                        spec.z + 1, 0, channels, OIIO::TypeDesc::FLOAT, scratch.data(), pixel);
    if (ok)
      std::memcpy(dst, scratch.data() + size_t(y0 - t0) * spec.width * channels,
                  size_t(y1 - y0) * spec.width * pixel);
  } else {
    ok = in->read_scanlines(0, 0, spec.y + y0, spec.y + y1, spec.z, 0, channels,
                            OIIO::TypeDesc::FLOAT, dst, pixel);
  }
  if (!ok)
    throw Error(path.string() + ": cannot read rows " + std::to_string(y0) + ".." +
                std::to_string(y1) + " (truncated or corrupt file?): " + oiio_error(in.get()));
  if (!in->close()) oiio_error(in.get());  // a close failure after a full read loses nothing
  linearize_if_srgb(spec, dst, size_t(y1 - y0) * spec.width, channels);
}

void write_image(const fs::path& path, const Image& image, ExrPixelType exr_type) {
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != image.pixel_count() * image.channels)
    throw Error(path.string() + ": cannot write an empty or inconsistent image (" +
                std::to_string(image.width) + "x" + std::to_string(image.height) + "x" +
                std::to_string(image.channels) + ")");
  std::string ext = lower(path.extension().string());
  if (ext == ".exr") {
    OIIO::ImageSpec spec(
        image.width, image.height, image.channels,
        exr_type == ExrPixelType::half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
    spec.attribute("compression", "zip");
    spec.attribute("oiio:ColorSpace", "Linear");
    write_atomically(path, [&](const fs::path& tmp) {
      write_with_oiio(path, tmp, spec, OIIO::TypeDesc::FLOAT, image.pixels.data());
    });
  } else if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") {
    // JPEG has no alpha: keep at most RGB there.
    int channels = (ext == ".png") ? image.channels : std::min(image.channels, 3);
    std::vector<uint8_t> bytes(image.pixel_count() * channels);
    for (size_t p = 0; p < image.pixel_count(); ++p)
      for (int c = 0; c < channels; ++c) {
        float v = image.pixels[p * image.channels + c];
        // Alpha (the fourth channel) is coverage, not radiance: no transfer curve.
        bytes[p * channels + c] =
            (c == 3) ? static_cast<uint8_t>(std::lround(std::clamp(v, 0.f, 1.f) * 255.f))
                     : to_srgb8(v);
      }
    OIIO::ImageSpec spec(image.width, image.height, channels, OIIO::TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (ext != ".png") spec.attribute("Compression", "jpeg:95");
    write_atomically(path, [&](const fs::path& tmp) {
      write_with_oiio(path, tmp, spec, OIIO::TypeDesc::UINT8, bytes.data());
    });
  } else {
    throw Error(path.string() + ": unsupported image extension '" + path.extension().string() +
                "' (use .exr, .png or .jpg)");
  }
}

}  // namespace plenillum
