// Bindings for cpp/encode/: a loaded capture -> SH coefficient maps, and the one call
// (streamed, optionally within a memory budget) capture -> .pif that the CLI's encode verb makes.
#include <algorithm>
#include <filesystem>
#include <memory>

#include "capture/capture_stack.h"
#include "capture/manifest.h"
#include "common.h"
#include "container/pif.h"
#include "encode/encoder.h"
#include "encode/stream_encoder.h"
#include "sh/projection.h"

namespace plenillum::python {

namespace {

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
  out->static_layer = capture.static_layer;  // relight adds it back
  out->source = capture.dir.string();
  return out;
}

py::dict encode_capture(const std::string& capture_dir, const std::string& pif_path, int lmax,
                        const std::string& fit, const std::string& regularizer, double lam,
                        const py::object& progress, bool allow_nonfinite, const CodecChoice& codec,
                        const py::object& memory_budget, bool shadows,
                        const py::object& unshadowed) {
  StreamEncodeOptions o;
  o.shadows = shadows;
  if (!unshadowed.is_none()) o.unshadowed_dir = py::str(unshadowed).cast<std::string>();
  o.fit = fit_options(lmax, fit, regularizer, lam);
  o.codec = codec;
  o.allow_nonfinite = allow_nonfinite;
  if (!memory_budget.is_none())
    o.memory_budget = py::isinstance<py::str>(memory_budget)
                          ? parse_memory_size(memory_budget.cast<std::string>(), "memory_budget")
                          : memory_budget.cast<uint64_t>();
  o.progress = wrap_progress(progress);
  StreamEncodeReport rep;
  {
    py::gil_scoped_release nogil;
    rep = encode_capture_to_pif(capture_dir, pif_path, o);
  }
  py::dict r = pif_report_dict(rep.written);
  r["path"] = pif_path;
  r["codec"] = codec.codec;
  r["lmax"] = lmax;
  r["fit"] = to_string(o.fit.method);
  r["condition_number"] = rep.projector.condition_number;
  r["design_condition"] = rep.projector.design_condition;
  r["width"] = rep.width, r["height"] = rep.height, r["directions"] = rep.directions;
  r["load_seconds"] = rep.read_seconds, r["project_seconds"] = rep.project_seconds;
  r["write_seconds"] = rep.code_seconds, r["seconds"] = rep.seconds;
  r["strips"] = rep.plan.strips, r["band_rows"] = rep.plan.band_rows;
  r["passes"] = rep.plan.passes, r["buffer_bytes"] = rep.plan.bytes;
  r["nonfinite_replaced"] = rep.nonfinite_replaced;
  r["shadow_layer"] = rep.shadow_layer;
  r["traced_pixels"] = rep.shadows.traced_pixels;
  r["plain_fits_better"] = rep.shadows.plain_fits_better;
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
         const std::string& matrix, double adaptive_order, const py::object& memory_budget,
         bool constant_pixels, double constant_threshold, bool shadows,
         const py::object& unshadowed) {
        return encode_capture(capture_dir, pif_path, lmax, fit, regularizer, lam, progress,
                              allow_nonfinite,
                              CodecChoice{codec, color, matrix, quality, adaptive_order, tile_size,
                                          constant_pixels ? constant_threshold : 0.0},
                              memory_budget, shadows, unshadowed);
      },
      py::arg("capture_dir"), py::arg("pif_path"), py::arg("lmax") = 4,
      py::arg("fit") = "quadrature", py::arg("regularizer") = "none", py::arg("lam") = 0.0,
      py::arg("progress") = py::none(), py::arg("allow_nonfinite") = false,
      py::arg("tile_size") = 64, py::arg("codec") = "raw", py::arg("quality") = 50.0,
      py::arg("color") = "auto", py::arg("matrix") = "flat", py::arg("adaptive_order") = 0.0,
      py::arg("memory_budget") = py::none(), py::arg("constant_pixels") = true,
      py::arg("constant_threshold") = kDefaultConstantFraction, py::arg("shadows") = true,
      py::arg("unshadowed") = py::none(),
      R"doc(
Loads a capture folder, encodes it and writes the .pif, with the GIL released, like the CLI's
encode verb (codec options as in save_pif; dct's quality is relative to the capture's peak,
Capture.peak: its brightest sample, fireflies excepted). memory_budget (bytes, or a string such as "512M") bounds the encoder's buffers: the
capture is then read and coded a strip of tile rows at a time, with the same .pif as without a
bound. constant_pixels / constant_threshold as in save_pif. shadows: make the shadow layer
(docs/shadows.md) when the capture has depth and an unshadowed pass (`unshadowed`: that pass as
a capture folder of its own); shadows=False gives the seed's plain SH. Returns a report: {"path", "bytes",
"codec", "tiles", "reduced_order_tiles", "empty_tiles", "constant_pixels", "lmax", "fit",
"condition_number", "design_condition", "width", "height",
"directions", "load_seconds", "project_seconds", "write_seconds", "seconds", "strips",
"band_rows", "passes", "buffer_bytes", "nonfinite_replaced", "shadow_layer", "traced_pixels", "plain_fits_better"}.)doc");
}

}  // namespace plenillum::python
