// Bindings for cpp/image/: reading and writing images through the core's OpenImageIO layer, as
// float32 numpy arrays (H, W, C) of linear radiance.
#include "common.h"
#include "image/image_io.h"
#include "util/error.h"

namespace plenillum::python {

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

}  // namespace

// An Image handed to numpy without copying its pixels: (H, W, C) float32.
py::array_t<float> image_to_numpy(Image&& image) {
  py::ssize_t h = image.height, w = image.width, c = image.channels;
  return adopt_vector(std::move(image.pixels), {h, w, c});
}

// An (H, W, C) or (H, W) float array as an Image (one copy: Image owns its pixels).
Image image_from_numpy(const FloatArray& a, const std::string& what) {
  if (a.ndim() != 2 && a.ndim() != 3)
    throw Error(what + ": expected an (H, W) or (H, W, C) array, got " + std::to_string(a.ndim()) +
                " dimensions");
  int c = a.ndim() == 3 ? int(a.shape(2)) : 1;
  Image image(int(a.shape(1)), int(a.shape(0)), c);
  std::copy(a.data(), a.data() + a.size(), image.pixels.begin());
  return image;
}

bool is_writable_image(const py::array& a, py::ssize_t height, py::ssize_t width, py::ssize_t channels) {
  return a.ndim() == 3 && a.shape(0) == height && a.shape(1) == width && a.shape(2) == channels &&
         a.dtype().is(py::dtype::of<float>()) && a.writeable() && (a.flags() & py::array::c_style);
}

// rgb (H, W, 3) float32 into rgba (H, W, 4) float32, alpha 1, rows bottom-up when `flip_rows`
// (Blender's image pixels start at the bottom row). Both C-contiguous; one pass where numpy's
// strided copy took 2.4 ms at 1024x512. Serial on purpose: a copy gains little from a second
// thread, and on a busy machine two threads waited for each other (7.7 ms instead of 1.6).
void pack_rgba(const py::array_t<float, py::array::c_style>& rgb, py::array& rgba,
               bool flip_rows) {
  const bool ok = rgb.ndim() == 3 && rgb.shape(2) == 3 &&
                  is_writable_image(rgba, rgb.shape(0), rgb.shape(1), 4);
  if (!ok)
    throw Error("pack_rgba: expected rgb (H, W, 3) and a writable C-contiguous float32 rgba "
                "(H, W, 4) of the same H and W");
  const long h = long(rgb.shape(0)), w = long(rgb.shape(1));
  const float* src = rgb.data();
  float* dst = static_cast<float*>(rgba.mutable_data());
  py::gil_scoped_release nogil;
  for (long y = 0; y < h; ++y) {
    const float* s = src + (flip_rows ? h - 1 - y : y) * w * 3;
    float* d = dst + y * w * 4;
    for (long x = 0; x < w; ++x) {
      d[4 * x] = s[3 * x];
      d[4 * x + 1] = s[3 * x + 1];
      d[4 * x + 2] = s[3 * x + 2];
      d[4 * x + 3] = 1.f;
    }
  }
}

void declare_image(py::module_& m) {
  m.def("pack_rgba", &pack_rgba, py::arg("rgb"), py::arg("rgba"), py::arg("flip_rows") = true,
        "Writes linear RGB (H, W, 3) float32 into `rgba` (H, W, 4) float32 with alpha 1, rows "
        "in reverse order when flip_rows (an image top row first into Blender's bottom-up "
        "pixels): a live preview's upload buffer, in one pass.");
  m.def(
      "read_image",
      [](const std::string& path) {
        Image image;
        {
          py::gil_scoped_release nogil;
          image = read_image(path);
        }
        return image_to_numpy(std::move(image));
      },
      py::arg("path"),
      "Reads an image (EXR, PNG, ...) as linear float32 (H, W, C). PlenillumError names the file "
      "on any failure.");
  m.def(
      "read_image_spec",
      [](const std::string& path) {
        ImageSpecInfo s = read_image_spec(path);
        py::dict d;
        d["width"] = s.width, d["height"] = s.height, d["channels"] = s.channels;
        d["format"] = s.format;
        return d;
      },
      py::arg("path"), "Size, channels and format of an image file, from its header only.");
  m.def(
      "write_image",
      [](const std::string& path, const FloatArray& array, const std::string& exr_type) {
        if (exr_type != "single" && exr_type != "half")
          throw Error("exr_type: expected 'single' or 'half', got '" + exr_type + "'");
        Image image = image_from_numpy(array, path);
        py::gil_scoped_release nogil;
        write_image(path, image, exr_type == "half" ? ExrPixelType::half : ExrPixelType::single);
      },
      py::arg("path"), py::arg("array"), py::arg("exr_type") = "single", R"doc(
Writes an (H, W) or (H, W, C) array of linear radiance, atomically. The extension picks the
format: .exr keeps linear float (exr_type "single" or "half"); .png/.jpg store an sRGB-encoded
8-bit view of the linear values.)doc");
}

}  // namespace plenillum::python
