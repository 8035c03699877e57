// Bindings for cpp/sampler/povray_driver.h: the POV-Ray light-grid sampler and reference renders
// as Python calls. Coordinates are POV-Ray's own, as on the CLI.
#include <pybind11/stl.h>

#include <optional>

#include "common.h"
#include "light/lights.h"
#include "sampler/povray_driver.h"
#include "sphere/grid.h"
#include "util/error.h"

namespace plenillum::python {

namespace {

// The POV-Ray settings shared by captures and reference renders, from keyword arguments.
PovraySettings settings(const std::string& scene, const std::string& camera,
                        std::pair<int, int> size, const DoubleArray& eye,
                        const DoubleArray& look_at, const DoubleArray& up, double fov_deg,
                        double vertical_fov_deg, const std::vector<std::string>& declares,
                        const std::string& povray) {
  PovraySettings s;
  s.scene = scene;
  s.camera.model = camera;
  s.camera.eye = vec3_arg(eye, "eye");
  s.camera.look_at = vec3_arg(look_at, "look_at");
  s.camera.up = vec3_arg(up, "up");
  s.camera.fov_deg = fov_deg;
  s.camera.vertical_fov_deg = vertical_fov_deg;
  s.width = size.first, s.height = size.second;
  s.declares = declares;
  s.povray = povray;
  return s;
}

// A SphereGrid, or (n_theta, n_phi) / (n_theta, n_phi, layout).
GridSpec grid_arg(const py::object& grid) {
  if (py::isinstance<SphereGrid>(grid)) return grid.cast<const SphereGrid&>().spec();
  py::tuple t = py::tuple(grid);
  if (t.size() != 2 && t.size() != 3)
    throw Error("grid: expected a SphereGrid or (n_theta, n_phi[, layout])");
  GridSpec spec{t[0].cast<int>(), t[1].cast<int>()};
  if (t.size() == 3) spec.layout = parse_grid_layout(t[2].cast<std::string>(), "grid layout");
  return spec;
}

std::optional<FrameRange> frames_arg(const py::object& frames) {
  if (frames.is_none()) return std::nullopt;
  if (py::isinstance<py::str>(frames)) return parse_frame_range(frames.cast<std::string>(), "frames");
  auto [a, b] = frames.cast<std::pair<int, int>>();
  return FrameRange{a, b};
}

// Like wrap_progress: called with the GIL held, copied freely without it.
LogFn wrap_log(const py::object& log) {
  if (log.is_none()) return {};
  std::shared_ptr<py::object> fn(new py::object(log), [](py::object* p) {
    py::gil_scoped_acquire gil;
    delete p;
  });
  return [fn](const std::string& message) {
    py::gil_scoped_acquire gil;
    (*fn)(message);
  };
}

py::dict capture_povray_py(const std::string& scene, const std::string& output_dir,
                           const py::object& grid, const std::string& camera,
                           std::pair<int, int> size, const DoubleArray& eye,
                           const DoubleArray& look_at, const DoubleArray& up, double fov_deg,
                           double vertical_fov_deg, const py::object& frames, int jobs, bool probe,
                           const std::vector<std::string>& declares, const std::string& povray,
                           const py::object& progress, const py::object& log, bool depth,
                           bool unshadowed, bool static_layer) {
  PovrayCaptureOptions o;
  o.povray = settings(scene, camera, size, eye, look_at, up, fov_deg, vertical_fov_deg, declares,
                      povray);
  o.grid = grid_arg(grid);
  o.output_dir = output_dir;
  o.frames = frames_arg(frames);
  o.jobs = jobs > 0 ? jobs : default_povray_jobs();  // 0: as many as the CLI runs
  o.probe = probe;
  o.depth = depth;  // the depth pass positional lights need (docs/povray.md)
  o.unshadowed = unshadowed;  // the shadowless twins the hard-shadow relight needs
  o.static_layer = static_layer;  // what the scene shows without the grid light, kept apart
  o.progress = wrap_progress(progress);
  o.log = wrap_log(log);
  PovrayCaptureReport r;
  {
    py::gil_scoped_release nogil;
    r = capture_povray(o);
  }
  py::dict d;
  d["dir"] = output_dir;
  d["grid_frames"] = r.grid_frames, d["requested"] = r.requested;
  d["already_present"] = r.already_present, d["already_skipped"] = r.already_skipped;
  d["probed"] = r.probed, d["skipped_black"] = r.skipped_black;
  d["rendered"] = r.rendered, d["povray_runs"] = r.povray_runs, d["seconds"] = r.seconds;
  d["renderer_version"] = r.renderer_version;
  d["depth_rendered"] = r.depth_rendered;
  const PovrayUnshadowedReport& u = r.unshadowed;
  py::dict twins;
  twins["recorded"] = u.recorded, twins["rendered"] = u.rendered;
  twins["already_present"] = u.already_present, twins["already_skipped"] = u.already_skipped;
  twins["probed"] = u.probed, twins["skipped_black"] = u.skipped_black;
  d["unshadowed"] = twins;
  py::dict dark;
  dark["width"] = r.dark.width, dark["height"] = r.dark.height;
  dark["lit_share"] = r.dark.lit_share(), dark["max_value"] = r.dark.max_value;
  dark["static_layer"] = r.dark.static_layer;
  dark["report"] = describe_dark_frame(r.dark);
  d["dark"] = dark;
  return d;
}

void render_reference_py(const std::string& scene, const std::string& output,
                         const py::object& lights, const std::string& camera,
                         std::pair<int, int> size, const DoubleArray& eye,
                         const DoubleArray& look_at, const DoubleArray& up, double fov_deg,
                         double vertical_fov_deg, const std::vector<std::string>& declares,
                         const std::string& povray, int threads, const py::object& progress) {
  PovrayReferenceOptions o;
  o.povray = settings(scene, camera, size, eye, look_at, up, fov_deg, vertical_fov_deg, declares,
                      povray);
  o.output = output;
  o.threads = threads;
  o.progress = wrap_progress(progress);
  std::vector<Light> ls = lights_from_python(lights, [] { return povray_frame(); });
  py::gil_scoped_release nogil;
  render_povray_reference(o, ls);
}

}  // namespace

void declare_povray(py::module_& m) {
  m.def(
      "povray_templates_dir",
      [](const std::string& templates_dir) {
        PovraySettings s;
        s.templates_dir = templates_dir;
        return povray_templates_dir(s).string();
      },
      py::arg("templates_dir") = "",
      "The folder holding plenillum.inc (and scenes/ with the bundled scenes): templates_dir if "
      "given, else $PLENILLUM_POVRAY_TEMPLATES, else the installed one (<prefix>/share/plenillum/"
      "povray_templates, or plenillum/data/povray_templates of a pip install), else the source "
      "tree's povray_templates/.");
  m.def(
      "povray_version", [](const std::string& povray) { return povray_version(povray); },
      py::arg("povray") = "povray",
      "POV-Ray's version string; PlenillumError if it cannot run.");
  m.def("capture_povray", &capture_povray_py, py::arg("scene"), py::arg("output_dir"),
        py::arg("grid") = py::make_tuple(10, 20, "gauss_legendre"), py::arg("camera") = "equirect",
        py::arg("size") = std::make_pair(512, 256), py::arg("eye") = std::vector<double>{0, 0, 0},
        py::arg("look_at") = std::vector<double>{0, 0, 1},
        py::arg("up") = std::vector<double>{0, 1, 0}, py::arg("fov_deg") = 60.0,
        py::arg("vertical_fov_deg") = 90.0, py::arg("frames") = py::none(), py::arg("jobs") = 0,
        py::arg("probe") = false, py::arg("declares") = std::vector<std::string>{},
        py::arg("povray") = "povray", py::arg("progress") = py::none(), py::arg("log") = py::none(),
        py::arg("depth") = false, py::arg("unshadowed") = true, py::arg("static_layer") = true,
        R"doc(
Renders a geometry-only POV-Ray scene once per light direction of the grid (a SphereGrid or
(n_theta, n_phi[, layout])) into output_dir and writes its manifest; resumes (valid frames are kept). camera is
"equirect", "cylindrical" or "perspective"; size is (width, height); eye, look_at and up are POV-Ray
coordinates. frames "A-B" or (A, B) renders a subset. jobs: POV-Ray processes at once (0: the
CLI's default, four per core: a small frame mostly waits on POV-Ray's start-up). depth=True also renders the depth pass
(depth.exr; point, spot, projector and area lights need it), like the CLI's --depth.
unshadowed=True (the default) also renders every direction with a shadowless light
(unshadowed_NNNN.exr, the manifest's frames[i].unshadowed); unshadowed=False is the CLI's
--no-unshadowed. static_layer=True (the default) keeps what the scene shows without the grid
light (its own lights, sky, emitters: the dark frame, static.exr) as the static layer that the
encoder subtracts and every relight adds back; False is the CLI's --no-static-layer. Returns a
report dict; its "unshadowed" dict counts the twins, its "dark" dict describes the dark frame
("lit_share", "max_value", "static_layer", "report": the text the CLI prints).)doc");
  m.def("render_povray_reference", &render_reference_py, py::arg("scene"), py::arg("output"),
        py::arg("lights"), py::arg("camera") = "equirect",
        py::arg("size") = std::make_pair(512, 256), py::arg("eye") = std::vector<double>{0, 0, 0},
        py::arg("look_at") = std::vector<double>{0, 0, 1},
        py::arg("up") = std::vector<double>{0, 1, 0}, py::arg("fov_deg") = 60.0,
        py::arg("vertical_fov_deg") = 90.0, py::arg("declares") = std::vector<std::string>{},
        py::arg("povray") = "povray", py::arg("threads") = 2, py::arg("progress") = py::none(),
        "Renders the scene with POV-Ray itself under `lights` (dicts in POV-Ray coordinates, or "
        "Light objects) with the same camera settings as a capture, to `output` (.exr).");
}

}  // namespace plenillum::python
