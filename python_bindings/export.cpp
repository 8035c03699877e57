// Bindings for cpp/export/: a .pif as a folder a browser relights (docs/web.md).
#include <pybind11/stl.h>

#include "common.h"
#include "export/web_export.h"

namespace plenillum::python {

void declare_export(py::module_& m) {
  m.def(
      "export_web",
      [](const std::string& pif, const std::string& output, int lmax, const py::object& progress) {
        WebExportOptions options;
        options.lmax = lmax;
        ProgressFn fn = wrap_progress(progress);
        WebExportReport r;
        {
          py::gil_scoped_release nogil;
          r = export_web(pif, output, options, fn);
        }
        py::dict d;
        d["width"] = r.width, d["height"] = r.height, d["lmax"] = r.lmax, d["planes"] = r.planes;
        d["depth"] = r.depth, d["data_bytes"] = r.data_bytes, d["total_bytes"] = r.total_bytes;
        return d;
      },
      py::arg("pif"), py::arg("output"), py::arg("lmax") = -1, py::arg("progress") = py::none(),
      R"doc(
Writes `output`, a folder that relights the .pif in a browser (WebGL2) from any static file
server, offline: the page (the repository's web/ folder, or $PLENILLUM_WEB_ASSETS) and the data
(scene.json, one 8-bit PNG plane per SH coefficient, depth.png when the .pif has depth). What
`plenillum export web PIF -o OUTPUT` does; returns the sizes as a dict. lmax: export only bands
up to it (-1: the file's own, at most 9). An existing `output` is replaced only when it is an
earlier export or empty. progress(done, total, what) may return False to cancel.)doc");
}

}  // namespace plenillum::python
