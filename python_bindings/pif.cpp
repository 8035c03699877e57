// Bindings for cpp/container/: the .pif file that SH coefficient maps are stored in.
#include <pybind11/stl.h>

#include <memory>

#include "common.h"
#include "codec/tile_codec.h"
#include "container/pif.h"
#include "util/error.h"

namespace plenillum::python {

py::dict pif_report_dict(const PifWriteReport& r) {
  py::dict d;
  d["bytes"] = r.bytes, d["tiles"] = r.tiles, d["reduced_order_tiles"] = r.reduced_order_tiles;
  d["empty_tiles"] = r.empty_tiles, d["coefficients_stored"] = r.coefficients_stored;
  d["coefficients_full"] = r.coefficients_full;
  d["constant_pixels"] = r.constant_pixels;
  return d;
}

void declare_pif(py::module_& m) {
  m.def(
      "save_pif",
      [](const std::string& path, const MapsWithMeta& maps, const py::object& meta,
         int tile_size, const std::string& codec, double quality, const py::object& peak,
         const std::string& color, const std::string& matrix, double adaptive_order,
         bool constant_pixels, double constant_threshold) {
        nlohmann::json j = meta.is_none() ? maps.meta : python_to_json(meta);
        if (codec == "dct" && peak.is_none())
          throw Error("save_pif: codec 'dct' needs peak= (the capture's peak, Capture.peak), which "
                      "its quality target is relative to");
        CodecChoice args{codec,     color,     matrix,
                         quality,   adaptive_order, tile_size,
                         constant_pixels ? constant_threshold : 0.0};
        PifWriteOptions options =
            pif_write_options(args, maps.maps.count(), peak.is_none() ? 1.0 : peak.cast<double>());
        options.depth = maps.depth;  // a depth section when the maps carry one
        options.static_layer = maps.static_layer;  // and a static layer
        // and the shadow layer: without it the traced pixels, which hold the unshadowed
        // response, would relight with no shadows at all
        add_shadow_layer(options, maps.shadows);
        PifWriteReport report;
        {
          py::gil_scoped_release nogil;
          report = write_pif(path, maps.maps, j, options);
        }
        return pif_report_dict(report);
      },
      py::arg("path"), py::arg("maps"), py::arg("meta") = py::none(), py::arg("tile_size") = 64,
      py::arg("codec") = "raw", py::arg("quality") = 50.0, py::arg("peak") = py::none(),
      py::arg("color") = "auto", py::arg("matrix") = "flat", py::arg("adaptive_order") = 0.0,
      py::arg("constant_pixels") = true, py::arg("constant_threshold") = kDefaultConstantFraction,
      R"doc(
Writes maps to a .pif file atomically, with `meta` (default: maps.meta) in its header,
maps.depth (when set) as its depth section, its static layer and its shadow layer (maps loaded
from a .pif that has them), and returns what was written ({"bytes", "tiles",
"reduced_order_tiles", "empty_tiles", ...}).

codec "raw" (exact float32), "dct" (8x8 DCT; quality = target noise PSNR in dB against peak,
the capture's peak, Capture.peak) or "vq"; color "auto" (ycocg for dct/vq), "rgb" or "ycocg";
matrix "flat" or "jpeg" (dct); adaptive_order: per tile, drop the highest bands while they hold
at most this fraction of the energy; constant_pixels: store pixels whose k >= 1 energy is at most
constant_threshold of their k = 0 energy as their constant (report["constant_pixels"] counts
them).)doc");
  m.def(
      "load_pif",
      [](const std::string& path) {
        auto out = std::make_shared<MapsWithMeta>();
        {
          py::gil_scoped_release nogil;
          PifContents contents = read_pif(path);
          out->maps = std::move(contents.maps);
          out->meta = std::move(contents.header.meta);
          out->depth = std::move(contents.depth);
          out->static_layer = std::move(contents.static_layer);
          out->shadows = shadow_layer_from_sections(contents.visibility_hull,
                                                    contents.shadow_selector,
                                                    contents.ambient_visibility,
                                                    out->maps.pixels(), path);
          out->source = path;
        }
        return out;
      },
      py::arg("path"),
      "Reads a whole .pif (checking every tile's checksum) as CoefficientMaps with .meta from its "
      "header and .depth from its depth section (None without one). Unknown versions and failed "
      "checksums raise PlenillumError.");
  m.def(
      "pif_info",
      [](const std::string& path) {
        PifReader reader(path);
        nlohmann::json d = describe_pif(reader);
        d["constant_pixels"] = count_constant_pixels(reader);
        return json_to_python(d);
      },
      py::arg("path"),
      "What `plenillum info` shows, as a dict: file and section sizes, header fields, tile grid, "
      "bytes per tile, the meta, and the constant-pixel count (which reads every tile).");
}

}  // namespace plenillum::python
