// Bindings for cpp/container/: the .pif file that SH coefficient maps are stored in.
#include <pybind11/stl.h>

#include <memory>

#include "common.h"
#include "container/pif.h"
#include "util/error.h"

namespace plenillum::python {

void declare_pif(py::module_& m) {
  m.def(
      "save_pif",
      [](const std::string& path, const MapsWithMeta& maps, const py::object& meta,
         int tile_size) {
        nlohmann::json j = meta.is_none() ? maps.meta : python_to_json(meta);
        py::gil_scoped_release nogil;
        write_pif(path, maps.maps, j, PifWriteOptions{tile_size});
      },
      py::arg("path"), py::arg("maps"), py::arg("meta") = py::none(), py::arg("tile_size") = 64,
      "Writes maps to a .pif file atomically, with `meta` (default: maps.meta) in its header.");
  m.def(
      "load_pif",
      [](const std::string& path) {
        auto out = std::make_shared<MapsWithMeta>();
        {
          py::gil_scoped_release nogil;
          PifContents contents = read_pif(path);
          out->maps = std::move(contents.maps);
          out->meta = std::move(contents.header.meta);
        }
        return out;
      },
      py::arg("path"),
      "Reads a whole .pif (checking every tile's checksum) as CoefficientMaps with .meta from its "
      "header. Unknown versions and failed checksums raise PlenillumError.");
  m.def(
      "pif_info",
      [](const std::string& path) { return json_to_python(describe_pif(PifReader(path))); },
      py::arg("path"),
      "What `plenillum info` shows, as a dict: file and section sizes, header fields, tile grid, "
      "bytes per tile and the meta, from the header and index only.");
}

}  // namespace plenillum::python
