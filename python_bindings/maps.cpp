// Bindings for cpp/codec/coefficient_maps.h: SH coefficient maps as numpy views, with the .pif
// meta that travels with them.
#include <cmath>
#include <memory>

#include "codec/coefficient_maps.h"
#include "common.h"
#include "util/error.h"

namespace plenillum::python {

namespace {

using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;

// A depth array for maps of width × height: (H, W) or (H, W, 1) distances along each ray, ≥ 0.
std::vector<float> depth_from_numpy(const py::object& depth, int width, int height) {
  if (depth.is_none()) return {};
  FloatArray a = FloatArray::ensure(depth);
  if (!a) throw Error("CoefficientMaps.depth: expected an array of distances");
  bool shaped = (a.ndim() == 2 || (a.ndim() == 3 && a.shape(2) == 1)) && a.shape(0) == height &&
                a.shape(1) == width;
  if (!shaped)
    throw Error("CoefficientMaps.depth: expected shape (" + std::to_string(height) + ", " +
                std::to_string(width) + ") for maps of " + std::to_string(width) + "x" +
                std::to_string(height) + " pixels");
  std::vector<float> out(a.data(), a.data() + a.size());
  for (size_t i = 0; i < out.size(); ++i)
    if (!(out[i] >= 0))
      throw Error("CoefficientMaps.depth: pixel (" + std::to_string(i % width) + ", " +
                  std::to_string(i / width) + ") is " + std::to_string(out[i]) +
                  " (distances must be >= 0; >= 1e9 means the ray hits nothing)");
  return out;
}

std::shared_ptr<MapsWithMeta> maps_from_numpy(const FloatArray& data, const py::object& meta,
                                              const py::object& depth) {
  if (data.ndim() != 4)
    throw Error("CoefficientMaps: expected data shaped (channels, K, H, W), got " +
                std::to_string(data.ndim()) + " dimensions");
  int k = int(data.shape(1)), lmax = int(std::lround(std::sqrt(double(k)))) - 1;
  if (k < 1 || sh_count(lmax) != k)
    throw Error("CoefficientMaps: axis 1 must hold (lmax+1)**2 coefficients, got " +
                std::to_string(k));
  auto out = std::make_shared<MapsWithMeta>();
  out->maps = CoefficientMaps(int(data.shape(3)), int(data.shape(2)), lmax, int(data.shape(0)));
  std::copy(data.data(), data.data() + data.size(), out->maps.data.begin());
  if (!meta.is_none()) out->meta = python_to_json(meta);
  out->depth = depth_from_numpy(depth, out->maps.width, out->maps.height);
  return out;
}

}  // namespace

void declare_maps(py::module_& m) {
  py::class_<MapsWithMeta, std::shared_ptr<MapsWithMeta>>(m, "CoefficientMaps", R"doc(
SH coefficient maps (the seed's Fig. 13): one float32 image per colour channel and coefficient,
with the .pif meta (renderer, world frame, camera, grid, fit) that goes with them.

CoefficientMaps(data, meta=None, depth=None) copies a (channels, K, H, W) array (and an (H, W)
depth); encode() and load_pif() return maps whose .data views the core's buffer and whose .depth
is the capture's when it has one.)doc")
      .def(py::init(&maps_from_numpy), py::arg("data"), py::arg("meta") = py::none(),
           py::arg("depth") = py::none())
      .def_property_readonly(
          "data",
          [](py::object self) {
            auto& c = self.cast<MapsWithMeta&>().maps;
            return view_array(c.data.data(),
                              {c.channels, c.count(), c.height, c.width}, self);
          },
          "float32 (channels, K, H, W) view of the maps (no copy), K = (lmax+1)**2 in the order "
          "l*l + l + m.")
      .def(
          "map",
          [](py::object self, int channel, int k) {
            auto& c = self.cast<MapsWithMeta&>().maps;
            if (channel < 0 || channel >= c.channels || k < 0 || k >= c.count())
              throw Error("map(" + std::to_string(channel) + ", " + std::to_string(k) +
                          "): channel or coefficient out of range");
            return view_array(c.map(channel, k), {c.height, c.width}, self);
          },
          py::arg("channel"), py::arg("k"), "One coefficient map as an (H, W) view.")
      .def_property_readonly("lmax", [](const MapsWithMeta& m) { return m.maps.lmax; })
      .def_property_readonly("count", [](const MapsWithMeta& m) { return m.maps.count(); })
      .def_property_readonly("width", [](const MapsWithMeta& m) { return m.maps.width; })
      .def_property_readonly("height", [](const MapsWithMeta& m) { return m.maps.height; })
      .def_property_readonly("channels", [](const MapsWithMeta& m) { return m.maps.channels; })
      .def_property(
          "meta", [](const MapsWithMeta& m) { return json_to_python(m.meta); },
          [](MapsWithMeta& m, const py::object& meta) {
            m.meta = python_to_json(meta);
            m.points.reset();
          },
          "The .pif meta as a dict (a copy; assign a dict to replace it).")
      .def_property(
          "depth",
          [](const MapsWithMeta& m) -> py::object {
            if (m.depth.empty()) return py::none();
            // A copy: assigning .depth replaces the buffer, which a view would outlive.
            return adopt_vector(std::vector<float>(m.depth), {m.maps.height, m.maps.width});
          },
          [](MapsWithMeta& m, const py::object& depth) {
            m.depth = depth_from_numpy(depth, m.maps.width, m.maps.height);
            m.points.reset();
          },
          "float32 (H, W) copy of the distance along each pixel's ray to its surface (the .pif's "
          "depth section), or None; point, spot, projector and area lights need it. Assign an "
          "array (or None) to replace it.")
      .def_property_readonly(
          "has_shadow_layer", [](const MapsWithMeta& m) { return !m.shadows.empty(); },
          "Whether relight() traces shadows through a shadow layer (docs/shadows.md); "
          "relight(..., shadows=False) relights as plain SH.")
      .def_property_readonly(
          "static_layer",
          [](const MapsWithMeta& m) -> py::object {
            if (m.static_layer.empty()) return py::none();
            return adopt_vector(std::vector<float>(m.static_layer),
                                {m.maps.height, m.maps.width, 3});
          },
          "float32 (H, W, 3) copy of the static layer (what the scene showed without the grid "
          "light; the .pif's static_layer section), or None; relight() adds it back.")
      .def("__repr__", [](const MapsWithMeta& m) {
        return "<CoefficientMaps l_max " + std::to_string(m.maps.lmax) + ", " +
               std::to_string(m.maps.width) + "x" + std::to_string(m.maps.height) + ", " +
               std::to_string(m.maps.channels) + " channels>";
      });

}

}  // namespace plenillum::python
