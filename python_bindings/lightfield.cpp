// Python: novel views of an encoded two-plane light field (cpp/views/lightfield_view.h), the
// same call `plenillum view LF --eye ...` makes. docs/lightfield.md has the blend.
#include <pybind11/stl.h>

#include <optional>

#include "capture/lightfield.h"
#include "common.h"
#include "container/pif.h"
#include "relight/scene_relight.h"
#include "util/error.h"
#include "views/lightfield_view.h"

namespace plenillum::python {

namespace {

Vec3 vec3_of(const py::handle& v, const char* name) {
  auto xs = v.cast<std::vector<double>>();
  if (xs.size() != 3) throw Error(std::string(name) + ": expected 3 numbers (x, y, z)");
  return {xs[0], xs[1], xs[2]};
}

py::tuple light_field_view(const std::string& index, const py::object& lights,
                           const py::object& eye, const py::object& look_at, double fov,
                           int width, int height, bool depth_correction, double focus) {
  LightField lf = read_light_field(index);
  if (lf.kind != "pif")
    throw Error(index + ": this light field holds capture folders; encode it first");
  NovelView v;
  v.eye = vec3_of(eye, "eye");
  if (!look_at.is_none()) v.look_at = vec3_of(look_at, "look_at");
  v.fov_deg = fov;
  v.width = width;
  v.height = height;
  v.depth_correction = depth_correction;
  v.focus_distance = focus;
  std::vector<Light> ls = lights_from_python(lights, [&] {
    PifReader first(light_field_dir(index) / lf.views.front().path);
    return world_frame_of_meta(first.header().meta, index);
  });
  LightFieldViewReport r;
  Image out;
  {
    py::gil_scoped_release release;
    out = relight_light_field_view(index, ls, v, &r);
  }
  py::dict report;
  py::list relit;
  for (int i : r.views_relit) relit.append(lf.views[size_t(i)].path);
  report["views_relit"] = relit;
  report["views_total"] = r.views_total;
  report["load_ms"] = r.load_ms;
  report["relight_ms"] = r.relight_ms;
  report["blend_ms"] = r.blend_ms;
  report["depth_corrected"] = r.plan.depth_corrected;
  report["taps_occluded"] = r.plan.taps_occluded;
  report["taps_unresolved"] = r.plan.taps_unresolved;
  report["taps_outside"] = r.plan.taps_outside;
  return py::make_tuple(image_to_numpy(std::move(out)), report);
}

}  // namespace

void declare_lightfield(py::module_& m) {
  m.def("light_field_view", &light_field_view, py::arg("index"), py::arg("lights"),
        py::arg("eye"), py::arg("look_at") = py::none(), py::arg("fov") = 0.0,
        py::arg("width") = 0, py::arg("height") = 0, py::arg("depth_correction") = true,
        py::arg("focus") = 0.0,
        R"(A novel view of an encoded two-plane light field (its folder or lightfield.json).

Relights only the views the novel camera at `eye` blends from (the <= 4 neighbours on the
camera plane) under `lights` (as relight() takes them, in the renderer's coordinates) and
blends them with Gortler's linear-bilinear interpolation, depth-corrected where the views have
depth (depth_correction=False: at the focal plane `focus`, default the index's). look_at,
fov (degrees, horizontal), width and height default to the views'. Returns
(image (H, W, 3) float32 linear, report dict: views_relit, load_ms, relight_ms, blend_ms, ...).
docs/lightfield.md.)");
}

}  // namespace plenillum::python
