// Shared glue for the binding files: the declare_<concern> functions module.cpp calls, numpy
// arrays that view or adopt C++ buffers without copying, JSON <-> Python conversion, progress
// callbacks and world-frame arguments. Nothing here computes what the core computes.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "codec/coefficient_maps.h"
#include "container/pif.h"
#include "encode/write_options.h"
#include "image/image.h"
#include "light/lights.h"
#include "relight/positional.h"
#include "shadow/shadow_layer.h"
#include "sphere/world_frame.h"
#include "util/progress.h"

namespace plenillum::python {

namespace py = pybind11;

void declare_errors(py::module_& m);
void declare_sphere(py::module_& m);
void declare_sh(py::module_& m);
void declare_image(py::module_& m);
void declare_capture(py::module_& m);
void declare_maps(py::module_& m);
void declare_pif(py::module_& m);
void declare_encode(py::module_& m);
void declare_relight(py::module_& m);
void declare_povray(py::module_& m);
void declare_lightfield(py::module_& m);
void declare_export(py::module_& m);

// A numpy array viewing `data` (C order, `shape`), kept alive by `base` (the owning Python object).
template <typename T>
py::array_t<T> view_array(T* data, std::vector<py::ssize_t> shape, py::handle base,
                          bool writeable = true) {
  py::array_t<T> a(shape, data, base);
  if (!writeable) a.attr("setflags")(py::arg("write") = false);
  return a;
}

// A numpy array that adopts `values` (moved, not copied) through a capsule that frees it.
template <typename T>
py::array_t<T> adopt_vector(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule free_when_done(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), free_when_done);
}

// An Image handed to numpy without copying its pixels: (H, W, C) float32.
py::array_t<float> image_to_numpy(Image&& image);
// An (H, W) or (H, W, C) array as an Image (one copy: an Image owns its pixels).
Image image_from_numpy(const py::array_t<float, py::array::c_style | py::array::forcecast>& a,
                       const std::string& what);
// Whether `a` is an (H, W, C) float32 array, writable and C-contiguous: a buffer the core may
// write an image into in place.
bool is_writable_image(const py::array& a, py::ssize_t height, py::ssize_t width, py::ssize_t channels);

// plenillum.CoefficientMaps: the core's maps and the .pif meta that travels with them (the
// manifest subset: renderer, world frame, camera, grid, fit), and the depth when there is one.
// depth: the capture's [y][x] distances along each ray (the .pif's depth section), empty without;
// positional lights need it. source names where the maps came from, for error messages.
// shadows: the .pif's shadow layer (shadow/shadow_layer.h), empty without one.
struct MapsWithMeta {
  CoefficientMaps maps;
  nlohmann::json meta = nlohmann::json::object();
  std::vector<float> depth;
  ShadowLayer shadows;
  std::vector<float> static_layer;  // [y][x][rgb]; empty without one (relight/static_layer.h)
  std::string source = "CoefficientMaps";
  // The surface points (eye + ray × depth) positional lights need, computed by the first relight
  // that needs them and kept: a live preview relights the same maps many times a second. Reset
  // whenever meta or depth is assigned.
  std::shared_ptr<const SurfacePoints> points;
};

// save_pif/encode_capture's codec keywords map onto the core's CodecChoice
// (cpp/encode/write_options.h), exactly as the CLI's encode flags do.
py::dict pif_report_dict(const PifWriteReport& report);

// JSON values as Python objects (dict, list, str, int, float, bool, None) and back. numpy arrays
// and scalars are accepted on the way in (through .tolist()).
py::object json_to_python(const nlohmann::json& j);
nlohmann::json python_to_json(py::handle obj);

// Wraps a Python callable (done, total, what) -> bool|None as a ProgressFn. The callable is
// called with the GIL held, from whatever thread the core reports on; None returned means go on.
// A null callable gives a null ProgressFn. Copies of the result never touch Python refcounts
// without the GIL, so the core may copy it freely while the GIL is released.
ProgressFn wrap_progress(const py::object& callable);

// Lights from Python: a list (or one) of dicts in the JSON form, given in the renderer frame
// `frame()`, or Light objects (already core frame); {"frame": name, "lights": [...]} too. frame()
// is only called when a dict needs it.
std::vector<Light> lights_from_python(const py::handle& lights,
                                      const std::function<WorldFrame()>& frame);

// A world frame given as a name ("povray", "blender", "core") or a WorldFrame object.
WorldFrame world_frame_arg(const py::handle& frame, const std::string& field);

// A 3-vector from any array-like of 3 numbers; `what` names the argument in the error.
using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
Vec3 vec3_arg(const DoubleArray& v, const std::string& what);

// The renderer frame recorded in a .pif meta or manifest JSON ("world_frame": name or {name}).
WorldFrame world_frame_of(const nlohmann::json& meta, const std::string& source);

}  // namespace plenillum::python
