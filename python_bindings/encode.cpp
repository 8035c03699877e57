// Bindings for cpp/encode/: a loaded capture -> SH coefficient maps, and the one call
// load -> project -> write .pif that the CLI's encode verb also makes.
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <memory>

#include "capture/capture_stack.h"
#include "capture/manifest.h"
#include "common.h"
#include "container/pif.h"
#include "encode/encoder.h"
#include "sh/projection.h"

namespace plenillum::python {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

FitOptions fit_options(int lmax, const std::string& fit, const std::string& regularizer,
                       double lam) {
  return FitOptions{lmax, parse_fit_method(fit, "fit"),
                    parse_regularizer(regularizer, "regularizer"), lam};
}

std::shared_ptr<MapsWithMeta> encode(const CaptureStack& capture, int lmax, const std::string& fit,
                                     const std::string& regularizer, double lam,
                                     const py::object& progress) {
  Projector projector = make_projector(capture.grid, fit_options(lmax, fit, regularizer, lam));
  ProgressFn report = wrap_progress(progress);
  auto out = std::make_shared<MapsWithMeta>();
  {
    py::gil_scoped_release nogil;
    out->maps = project_capture(capture, projector, report);
  }
  out->meta = pif_meta(capture.manifest, projector);
  out->depth = capture.depth;  // positional lights need it
  out->source = capture.dir.string();
  return out;
}

py::dict encode_capture(const std::string& capture_dir, const std::string& pif_path, int lmax,
                        const std::string& fit, const std::string& regularizer, double lam,
                        const py::object& progress, bool allow_nonfinite, const CodecChoice& codec) {
  FitOptions options = fit_options(lmax, fit, regularizer, lam);
  ProgressFn report = wrap_progress(progress);
  Projector projector;
  double load_s = 0, project_s = 0, write_s = 0;
  int width = 0, height = 0, directions = 0;
  PifWriteReport written;
  {
    py::gil_scoped_release nogil;
    // Refuse an unsupported l_max from the manifest alone, before loading any frame.
    projector = make_projector(SphereGrid(read_manifest(capture_dir).grid), options);
    auto t0 = std::chrono::steady_clock::now();
    CaptureStack capture = load_capture(capture_dir, LoadOptions{allow_nonfinite, report});
    load_s = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    CoefficientMaps maps = project_capture(capture, projector, report);
    project_s = seconds_since(t0);
    t0 = std::chrono::steady_clock::now();
    float peak = capture_peak(capture);
    PifWriteOptions write_options = pif_write_options(codec, maps.count(), peak);
    write_options.depth = capture.depth;  // positional lights need it
    written = write_pif(pif_path, maps, pif_meta(capture.manifest, projector), write_options);
    write_s = seconds_since(t0);
    width = capture.width, height = capture.height, directions = capture.grid.size();
  }
  py::dict r = pif_report_dict(written);
  r["path"] = pif_path;
  r["codec"] = codec.codec;
  r["lmax"] = lmax;
  r["fit"] = to_string(options.method);
  r["condition_number"] = projector.condition_number;
  r["design_condition"] = projector.design_condition;
  r["width"] = width, r["height"] = height, r["directions"] = directions;
  r["load_seconds"] = load_s, r["project_seconds"] = project_s, r["write_seconds"] = write_s;
  r["seconds"] = load_s + project_s + write_s;
  return r;
}

}  // namespace

void declare_encode(py::module_& m) {
  m.def("encode", &encode, py::arg("capture"), py::arg("lmax") = 4, py::arg("fit") = "quadrature",
        py::arg("regularizer") = "none", py::arg("lam") = 0.0, py::arg("progress") = py::none(),
        R"doc(
Projects every pixel of a loaded Capture onto real SH up to lmax (the seed's intra-pixel step).

fit is "quadrature" (exact up to capture.grid.max_exact_lmax) or "lsq" (optionally regularised:
regularizer "tikhonov" or "laplace_beltrami" with weight lam). Returns CoefficientMaps whose
.meta is what a .pif keeps. Raises PlenillumError, naming the largest supported l_max, when the
grid cannot support lmax.)doc");
  m.def(
      "encode_capture",
      [](const std::string& capture_dir, const std::string& pif_path, int lmax,
         const std::string& fit, const std::string& regularizer, double lam,
         const py::object& progress, bool allow_nonfinite, int tile_size,
         const std::string& codec, double quality, const std::string& color,
         const std::string& matrix, double adaptive_order, bool constant_pixels,
         double constant_threshold) {
        return encode_capture(capture_dir, pif_path, lmax, fit, regularizer, lam, progress,
                              allow_nonfinite,
                              CodecChoice{codec, color, matrix, quality, adaptive_order, tile_size,
                                          constant_pixels ? constant_threshold : 0.0});
      },
      py::arg("capture_dir"), py::arg("pif_path"), py::arg("lmax") = 4,
      py::arg("fit") = "quadrature", py::arg("regularizer") = "none", py::arg("lam") = 0.0,
      py::arg("progress") = py::none(), py::arg("allow_nonfinite") = false,
      py::arg("tile_size") = 64, py::arg("codec") = "raw", py::arg("quality") = 50.0,
      py::arg("color") = "auto", py::arg("matrix") = "flat", py::arg("adaptive_order") = 0.0,
      py::arg("constant_pixels") = true, py::arg("constant_threshold") = kDefaultConstantFraction,
      R"doc(
Loads a capture folder, encodes it and writes the .pif, with the GIL released, like the CLI's
encode verb (codec options as in save_pif; dct's quality is relative to the capture's brightest
sample; constant_pixels / constant_threshold as in save_pif). Returns a report: {"path",
"bytes", "codec", "tiles", "reduced_order_tiles", "empty_tiles", "constant_pixels", "lmax",
"fit", "condition_number", "design_condition", "width", "height",
"directions", "load_seconds", "project_seconds", "write_seconds", "seconds"}.)doc");
}

}  // namespace plenillum::python
