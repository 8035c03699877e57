// libplenillum_oiio.so: every image format but EXR, through OpenImageIO, behind the C interface
// of image/oiio_module_api.h. The core loads it on demand (image/oiio_loader.cpp); it is the only
// code of the project that links OpenImageIO, and it holds no logic of its own beyond
// translating calls and errors.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "image/oiio_module_api.h"

namespace {

void set_error(char* error, size_t size, std::string message) {
  if (!error || size == 0) return;
  while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  if (message.empty()) message = "unknown OpenImageIO error";
  std::snprintf(error, size, "%s", message.c_str());
}

// OIIO keeps errors in per-thread and per-object buffers; always fetch (and clear) both.
std::string oiio_error(const OIIO::ImageInput* in) {
  std::string e = in ? in->geterror() : std::string();
  std::string g = OIIO::geterror();
  return e.empty() ? g : e;
}

bool is_srgb_8bit(const OIIO::ImageSpec& spec) {
  std::string space = spec.get_string_attribute("oiio:ColorSpace");
  std::transform(space.begin(), space.end(), space.begin(), ::tolower);
  return space == "srgb" && spec.format.basetype != OIIO::TypeDesc::FLOAT &&
         spec.format.basetype != OIIO::TypeDesc::HALF;
}

// Nothing may unwind through the C interface: an exception (bad_alloc) becomes an error.
template <class F>
int guarded(char* error, size_t error_size, F&& body) {
  try {
    return body();
  } catch (const std::exception& e) {
    set_error(error, error_size, e.what());
    return 1;
  }
}

int read_spec_unguarded(const char* path, PlenillumOiioSpec* out, char* error, size_t error_size) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return set_error(error, error_size, "cannot read image: " + oiio_error(nullptr)), 1;
  const OIIO::ImageSpec& s = in->spec();
  out->width = s.width;
  out->height = s.height;
  out->channels = s.nchannels;
  out->alpha_channel = s.alpha_channel;
  out->srgb_8bit = is_srgb_8bit(s) ? 1 : 0;
  std::snprintf(out->format, sizeof out->format, "%s", in->format_name());
  in->close();
  return 0;
}

int read_rows_unguarded(const char* path, int y0, int y1, int channels, float* dst, char* error,
              size_t error_size) {
  auto in = OIIO::ImageInput::open(path);
  if (!in) return set_error(error, error_size, "cannot read image: " + oiio_error(nullptr)), 1;
  const OIIO::ImageSpec& spec = in->spec();
  const OIIO::stride_t pixel = OIIO::stride_t(channels) * sizeof(float);
  bool ok;
  if (spec.tile_width > 0) {
    // Tiles must be read whole: the rows of the tiles that hold [y0, y1), then the rows asked.
    const int th = std::max(spec.tile_height, 1);
    const int t0 = (y0 / th) * th, t1 = std::min(spec.height, ((y1 + th - 1) / th) * th);
    std::vector<float> scratch(size_t(t1 - t0) * spec.width * channels);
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
    return set_error(error, error_size,
                     "cannot read rows " + std::to_string(y0) + ".." + std::to_string(y1) +
                         " (truncated or corrupt file?): " + oiio_error(in.get())),
           1;
  if (!in->close()) oiio_error(in.get());  // a close failure after a full read loses nothing
  return 0;
}

int write_srgb8_unguarded(const char* path, int width, int height, int channels, const uint8_t* data,
                int jpeg_quality, char* error, size_t error_size) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out)
    return set_error(error, error_size, "cannot write this format: " + OIIO::geterror()), 1;
  OIIO::ImageSpec spec(width, height, channels, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  if (jpeg_quality > 0) spec.attribute("Compression", "jpeg:" + std::to_string(jpeg_quality));
  if (!out->open(path, spec))
    return set_error(error, error_size, "cannot create file: " + out->geterror()), 1;
  if (!out->write_image(OIIO::TypeDesc::UINT8, data))
    return set_error(error, error_size, "cannot write pixels: " + out->geterror()), 1;
  if (!out->close()) return set_error(error, error_size, "cannot finish file: " + out->geterror()), 1;
  return 0;
}

int read_spec(const char* path, PlenillumOiioSpec* out, char* error, size_t error_size) {
  return guarded(error, error_size,
                 [&] { return read_spec_unguarded(path, out, error, error_size); });
}
int read_rows(const char* path, int y0, int y1, int channels, float* dst, char* error,
              size_t error_size) {
  return guarded(error, error_size, [&] {
    return read_rows_unguarded(path, y0, y1, channels, dst, error, error_size);
  });
}
int write_srgb8(const char* path, int width, int height, int channels, const uint8_t* data,
                int jpeg_quality, char* error, size_t error_size) {
  return guarded(error, error_size, [&] {
    return write_srgb8_unguarded(path, width, height, channels, data, jpeg_quality, error,
                                 error_size);
  });
}

const PlenillumOiioApi kApi{kPlenillumOiioAbiVersion, read_spec, read_rows, write_srgb8};

}  // namespace

extern "C" __attribute__((visibility("default"))) const PlenillumOiioApi* plenillum_oiio_api(
    void) {
  return &kApi;
}
