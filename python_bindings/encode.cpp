// Bindings for cpp/encode/: a loaded capture -> SH coefficient maps.
#include <memory>

#include "capture/capture_stack.h"
#include "capture/manifest.h"
#include "common.h"
#include "encode/encoder.h"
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
  return out;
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
}

}  // namespace plenillum::python
