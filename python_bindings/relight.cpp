// Bindings for cpp/relight/: lights (JSON dicts in a renderer's frame, or Light objects in the
// core frame), relighting from SH coefficient maps under every light type (the CLI's
// relight_scene, with the maps' depth for positional lights), and the seed's Fig. 4
// interpolation of the raw samples for comparison.
#include <pybind11/stl.h>

#include <functional>
#include <optional>
#include <span>

#include "capture/capture_stack.h"
#include "common.h"
#include "relight/interpolate.h"
#include "light/lights.h"
#include "relight/relight.h"
#include "relight/scene_relight.h"
#include "relight/static_layer.h"
#include "util/error.h"

namespace plenillum::python {

namespace {

py::tuple tuple_of(Vec3 v) { return py::make_tuple(v.x, v.y, v.z); }

}  // namespace

std::vector<Light> lights_from_python(const py::handle& lights,
                                      const std::function<WorldFrame()>& frame) {
  if (py::isinstance<py::dict>(lights) && lights.contains("lights")) {  // {"frame", "lights"}
    bool named = lights.contains("frame");  // then the dict's own frame wins
    return parse_lights(python_to_json(lights), named ? WorldFrame{} : frame(), "lights");
  }
  py::list items;
  if (py::isinstance<py::dict>(lights) || py::isinstance<Light>(lights))
    items.append(lights);
  else
    for (auto item : lights) items.append(item);
  std::vector<Light> out;
  nlohmann::json dicts = nlohmann::json::array();
  for (auto item : items) {
    if (py::isinstance<Light>(item))
      out.push_back(item.cast<Light>());
    else
      dicts.push_back(python_to_json(item));
  }
  if (!dicts.empty()) {
    std::vector<Light> parsed = parse_lights(dicts, frame(), "lights");
    out.insert(out.end(), parsed.begin(), parsed.end());
  }
  return out;
}

namespace {

Light light_from_kwargs(py::kwargs kwargs) {
  WorldFrame frame;  // core
  if (kwargs.contains("frame")) {
    frame = world_frame_arg(kwargs["frame"], "frame");
    PyDict_DelItemString(kwargs.ptr(), "frame");
  }
  if (!kwargs.contains("type")) kwargs["type"] = "directional";
  nlohmann::json list = nlohmann::json::array({python_to_json(kwargs)});
  return parse_lights(list, frame, "Light").at(0);
}

py::dict light_to_dict(const Light& l, const py::object& frame_arg) {
  WorldFrame frame = world_frame_arg(frame_arg, "frame");
  py::dict d;
  d["type"] = to_string(l.type);
  // Only fields the lights reader accepts for this type (it rejects any other key).
  if (l.type == LightType::directional) d["direction"] = tuple_of(frame.from_core(l.direction));
  if (is_positional(l.type)) d["position"] = tuple_of(frame.from_core(l.position));
  if (l.type == LightType::spot || l.type == LightType::projector)
    d["axis"] = tuple_of(frame.from_core(l.axis));
  d["color"] = py::make_tuple(l.color[0], l.color[1], l.color[2]);
  d["intensity"] = l.intensity;
  return d;
}

void declare_lights(py::module_& m) {
  py::class_<Light>(m, "Light", R"doc(
A light in the core frame. Light(type="directional", direction=[x, y, z], color=[r, g, b],
intensity=1, frame="core", ...) takes the fields of the lights JSON form, with positions and
directions in `frame`'s coordinates ("povray", "blender", "core"), and converts them to the
core frame. A direction points from the scene towards the light; colour is linear RGB.)doc")
      .def(py::init(&light_from_kwargs))
      .def_property_readonly("type", [](const Light& l) { return to_string(l.type); })
      .def_property_readonly("direction", [](const Light& l) { return tuple_of(l.direction); },
                             "Unit direction towards the light, core frame.")
      .def_property_readonly("position", [](const Light& l) { return tuple_of(l.position); },
                             "Position, core frame (positional lights).")
      .def_readonly("color", &Light::color)
      .def_readonly("intensity", &Light::intensity)
      .def_property_readonly("radiance", &Light::radiance, "colour x intensity per channel.")
      .def("to_dict", &light_to_dict, py::arg("frame") = "core",
           "The light in the JSON form, in `frame`'s coordinates.")
      .def("__repr__", [](const Light& l) {
        return "<Light " + to_string(l.type) + " towards (" + std::to_string(l.direction.x) +
               ", " + std::to_string(l.direction.y) + ", " + std::to_string(l.direction.z) + ")>";
      });

  m.def(
      "parse_lights",
      [](const py::object& lights, const py::object& frame) {
        return lights_from_python(lights, [&] { return world_frame_arg(frame, "frame"); });
      },
      py::arg("lights"), py::arg("frame"),
      "Light objects (core frame) from a list of JSON-form dicts in `frame`'s coordinates.");
  m.def(
      "read_lights_file",
      [](const std::string& path, const py::object& frame) {
        return read_lights_file(path, world_frame_arg(frame, "frame"));
      },
      py::arg("path"), py::arg("frame"), "Reads a lights JSON file given in `frame`'s coordinates.");
  m.def(
      "directional_light",
      [](const DoubleArray& direction, const DoubleArray& color, double intensity,
         const py::object& frame) {
        Vec3 c = vec3_arg(color, "color");
        return directional_light(world_frame_arg(frame, "frame"), vec3_arg(direction, "direction"),
                                 {float(c.x), float(c.y), float(c.z)}, intensity);
      },
      py::arg("direction"), py::arg("color") = std::vector<double>{1, 1, 1},
      py::arg("intensity") = 1.0, py::arg("frame") = "core",
      "A directional Light towards `direction` (in `frame`'s coordinates).");
}

// relight()'s lights: a lights file (what the CLI's --lights reads) or Python lights, both in
// the maps' renderer frame unless `frame` names another.
std::vector<Light> relight_lights(const MapsWithMeta& maps, const py::object& lights,
                                  const py::object& frame) {
  auto renderer_frame = [&] {
    return frame.is_none() ? world_frame_of(maps.meta, maps.source)
                           : world_frame_arg(frame, "frame");
  };
  py::object path_type = py::module_::import("os").attr("PathLike");
  if (py::isinstance<py::str>(lights) || py::isinstance(lights, path_type))
    return read_lights_file(py::str(lights).cast<std::string>(), renderer_frame());
  return lights_from_python(lights, renderer_frame);
}

// Says why a positional light needs depth, and where Python gets it, when the maps carry none.
void require_depth(const MapsWithMeta& maps, std::span<const Light> lights) {
  if (!maps.depth.empty()) return;
  for (size_t i = 0; i < lights.size(); ++i)
    if (is_positional(lights[i].type))
      throw Error(maps.source + ": light " + std::to_string(i) + " is a " +
                  to_string(lights[i].type) +
                  " light, which needs depth: it lights each pixel from its surface point (eye + "
                  "ray direction x depth, the seed's eq. 6), and these maps have no depth. Use "
                  "load_pif() of a .pif encoded from a capture made with `plenillum capture povray "
                  "--depth`, encode() a Capture that has depth, or set maps.depth; directional and "
                  "environment lights need no depth.");
}

// The surface points of the maps (cached on them), computed once with the GIL released.
std::shared_ptr<const SurfacePoints> maps_points(const MapsWithMeta& maps,
                                                 std::shared_ptr<const SurfacePoints> points) {
  if (points) return points;
  return std::make_shared<const SurfacePoints>(surface_points_from_meta(
      maps.meta, maps.maps.width, maps.maps.height, maps.depth, maps.source));
}

// `out` as an (H, W, 3) float32 C-contiguous writable array of the maps' size, or an error.
float* output_buffer(const py::object& out, const MapsWithMeta& maps) {
  const bool is_array = py::isinstance<py::array>(out);
  py::array a = is_array ? py::reinterpret_borrow<py::array>(out) : py::array();
  const bool ok = is_array && is_writable_image(a, maps.maps.height, maps.maps.width, 3);
  if (!ok)
    throw Error("relight: out must be a writable C-contiguous float32 array of shape (" +
                std::to_string(maps.maps.height) + ", " + std::to_string(maps.maps.width) +
                ", 3), the maps' size");
  return static_cast<float*>(a.mutable_data());
}

// The CLI's relight of a whole .pif: relight_scene with the surface points from the maps' meta
// (camera, world frame) and depth, computed only when a light is positional. With `out`, the
// image is written there (and returned) instead of into a new array.
py::object relight_maps(MapsWithMeta& maps, const py::object& lights, const py::object& frame,
                        bool static_layer, bool shadows, const py::object& out,
                        bool area_estimate) {
  std::vector<Light> ls = relight_lights(maps, lights, frame);
  require_depth(maps, ls);
  float* dst = out.is_none() ? nullptr : output_buffer(out, maps);
  std::shared_ptr<const SurfacePoints> points = maps.points;  // read and written under the GIL
  const ShadowLayer* shadow_layer = shadows && !maps.shadows.empty() ? &maps.shadows : nullptr;
  // This thread's image, kept between relights into `out` (a live preview's worker relights one
  // light after another at the same size).
  static thread_local Image kept;
  Image fresh;
  Image& image = dst ? kept : fresh;
  {
    py::gil_scoped_release nogil;
    if (any_positional(ls) || shadow_layer) points = maps_points(maps, points);
    SurfacePoints none;
    const SurfacePoints* pts = points ? points.get() : &none;
    // (With the shadow layer the core relights every area sample exactly: Emitter::group.)
    relight_scene(maps.maps, ls, pts, maps.source, shadow_layer, image, area_estimate);
    if (static_layer) add_static_layer(image, maps.static_layer, maps.maps.width);
    if (dst) std::copy(image.pixels.begin(), image.pixels.end(), dst);
  }
  if (points) maps.points = points;
  if (dst) return out;
  return image_to_numpy(std::move(fresh));
}

void declare_relighting(py::module_& m) {
  m.def(
      "fold_lights",
      [](const py::object& lights, int lmax, const py::object& frame) {
        ChannelWeights w = fold_directional_lights(
            lights_from_python(lights, [&] { return world_frame_arg(frame, "frame"); }), lmax);
        std::vector<float> flat;
        for (const auto& c : w.w) flat.insert(flat.end(), c.begin(), c.end());
        return adopt_vector(std::move(flat), {3, py::ssize_t(sh_count(lmax))});
      },
      py::arg("lights"), py::arg("lmax"), py::arg("frame") = "core",
      "The per-channel SH weights (3, K) that the lights fold into: w_c[k] = sum_i L_i,c Y_k(L_i).");
  m.def("relight", &relight_maps, py::arg("maps"), py::arg("lights"),
        py::arg("frame") = py::none(), py::arg("static_layer") = true,
        py::arg("shadows") = true, py::arg("out") = py::none(),
        py::arg("area_estimate") = false, R"doc(
Relights coefficient maps under any lights the CLI's `relight --lights` takes (the seed's eq. 5
and, for positional lights, eq. 6): returns linear float32 (H, W, 3), the same numbers as
`plenillum relight FILE.pif --lights L.json`.

lights: a lights JSON file path (str or Path, image paths relative to it), or a list of dicts in
the JSON form (docs/lights.md: "directional", "environment", "point", "spot", "projector",
"area"; image paths relative to the working directory) in the capture's renderer frame
(maps.meta's world frame unless frame= names another), and/or Light objects (core frame), or
{"frame": name, "lights": [...]}. A unit light is the capture's own unit light.

Point, spot, projector and area lights light each pixel from its surface point (eye + ray x
depth), so they need maps.depth (load_pif of a .pif with a depth section, or encode of a Capture
with depth) and the camera in maps.meta; without depth they raise PlenillumError saying so.
Directional and environment lights never touch the depth.

static_layer: add the maps' static layer back (what the scene showed without the grid light:
its own lights, sky, emitters; maps.static_layer, kept by the capture), as the CLI does unless
`--no-static-layer`; False gives the new lights alone.

shadows: use the maps' shadow layer when they have one (the default); False relights them as
plain SH, the same numbers as a .pif encoded without it: the fast estimate a live preview shows
while a light moves, before the shadowed relight.

out: an (H, W, 3) float32 C-contiguous array of the maps' size to write the image into (and
return) instead of a new array; a live preview relighting again and again reuses its buffers.

area_estimate: without the shadow layer, each area light's samples share one SH basis per
pixel, at their light-weighted mean direction with their summed light: about one point light's
cost whatever the sample count, an estimate that keeps the light's amount and direction but
not its spread (a live preview's first image, refined by an exact relight).)doc");
  m.def(
      "relight_samples",
      [](const CaptureStack& capture, const py::object& lights, const std::string& interp,
         const py::object& frame, bool static_layer) {
        Interp how = parse_interp(interp, "interp");
        std::vector<Light> ls = lights_from_python(lights, [&] {
          return frame.is_none() ? capture.manifest.world_frame : world_frame_arg(frame, "frame");
        });
        Image out;
        {
          py::gil_scoped_release nogil;
          out = relight_samples(capture, ls, how);
          if (static_layer) add_static_layer(out, capture.static_layer, capture.width);
        }
        return image_to_numpy(std::move(out));
      },
      py::arg("capture"), py::arg("lights"), py::arg("interp") = "bilinear",
      py::arg("frame") = py::none(), py::arg("static_layer") = true,
      "Relights straight from a Capture's raw samples by 'nearest', 'bilinear' or 'bicubic' "
      "interpolation over the grid (the seed's Fig. 4): linear float32 (H, W, 3).");
  m.def(
      "interpolation_weights",
      [](const SphereGrid& grid, const DoubleArray& direction, const std::string& interp) {
        std::vector<double> w =
            interpolation_weights(grid, vec3_arg(direction, "direction"), parse_interp(interp, "interp"));
        return adopt_vector(std::move(w), {grid.size()});
      },
      py::arg("grid"), py::arg("direction"), py::arg("interp") = "bilinear",
      "Weight of each grid sample for a unit light towards `direction` (core frame).");
}

}  // namespace

void declare_relight(py::module_& m) {
  declare_lights(m);
  declare_relighting(m);
}

}  // namespace plenillum::python
