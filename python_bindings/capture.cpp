// Bindings for cpp/capture/: the manifest (as plain dicts in the JSON form of docs/format.md)
// and loaded captures, whose samples numpy views in place.
#include <pybind11/stl.h>

#include <memory>

#include "camera/camera_model.h"
#include "capture/capture_stack.h"
#include "capture/manifest.h"
#include "common.h"
#include "encode/write_options.h"
#include "util/error.h"

namespace plenillum::python {

namespace {

py::list frame_entries(const SphereGrid& grid, const py::object& frame, bool unshadowed) {
  py::list out;
  std::vector<FrameEntry> entries = frame_entries_for_grid(grid, world_frame_arg(frame, "frame"));
  if (unshadowed) add_unshadowed_entries(entries);
  for (const FrameEntry& e : entries) {
    py::dict d;
    d["index"] = e.index;
    py::list direction;
    for (double c : {e.direction.x, e.direction.y, e.direction.z}) direction.append(c);
    d["direction"] = direction;
    d["file"] = e.file;
    if (e.unshadowed) {
      py::dict twin;
      twin["file"] = e.unshadowed->file;
      d["unshadowed"] = twin;
    }
    out.append(d);
  }
  return out;
}

Manifest manifest_arg(const py::handle& manifest) {
  return manifest_from_json(python_to_json(manifest), "manifest");
}

py::object new_manifest(const SphereGrid& grid, const py::object& frame, int width, int height,
                        const py::object& renderer) {
  Manifest m;
  m.world_frame = world_frame_arg(frame, "frame");
  m.renderer = renderer.is_none() ? m.world_frame.name : renderer.cast<std::string>();
  m.width = width, m.height = height;
  m.grid = grid.spec();
  m.frames = frame_entries_for_grid(grid, m.world_frame);
  return json_to_python(manifest_to_json(m));
}

void declare_manifest(py::module_& m) {
  m.def("new_manifest", &new_manifest, py::arg("grid"), py::arg("frame"), py::arg("width"),
        py::arg("height"), py::arg("renderer") = py::none(), R"doc(
A complete manifest dict for a capture of `grid` in the given renderer frame, with the core's
defaults (camera, unit light) and one frame entry per direction: fill in what differs, then
write_manifest(). renderer defaults to the frame's name.)doc");
  m.def("frame_entries", &frame_entries, py::arg("grid"), py::arg("frame"),
        py::arg("unshadowed") = false, R"doc(
One entry per grid direction, in grid order: {"index", "direction", "file"}, the direction
towards the light in the given renderer frame ("povray", "blender", "core" or a WorldFrame),
the file named frame_0000.exr, ... relative to the capture folder. With unshadowed=True each
entry also names its unshadowed twin, {"unshadowed": {"file": "unshadowed_0000.exr"}}, as the
manifest records it (docs/format.md).)doc");
  m.def(
      "read_manifest",
      [](const std::string& path) { return json_to_python(manifest_to_json(read_manifest(path))); },
      py::arg("path"),
      "Reads and validates a manifest (the capture folder or the manifest.json itself) as a dict.");
  m.def(
      "validate_manifest",
      [](const py::object& manifest) { return json_to_python(manifest_to_json(manifest_arg(manifest))); },
      py::arg("manifest"),
      "Checks a manifest dict as the core reads it (PlenillumError names the field) and returns "
      "it complete, with the core's defaults filled in.");
  m.def(
      "write_manifest",
      [](const py::object& manifest, const std::string& dir) {
        write_manifest(manifest_arg(manifest), dir);
      },
      py::arg("manifest"), py::arg("dir"),
      "Validates a manifest dict and writes <dir>/manifest.json atomically.");
  using FloatArray = py::array_t<float, py::array::c_style | py::array::forcecast>;
  m.def(
      "depth_from_view_z",
      [](const py::object& manifest, const FloatArray& view_z) {
        Manifest man = manifest_arg(manifest);
        if (view_z.ndim() != 2 || view_z.shape(0) != man.height || view_z.shape(1) != man.width)
          throw Error("depth_from_view_z: expected a (" + std::to_string(man.height) + ", " +
                      std::to_string(man.width) + ") array, the manifest's image size");
        std::vector<float> d = ray_distance_from_view_z(
            man.camera, man.width, man.height, std::span<const float>(view_z.data(), view_z.size()));
        return adopt_vector(std::move(d), {man.height, man.width});
      },
      py::arg("manifest"), py::arg("view_z"), R"doc(
Distance along each pixel's ray (what a capture's depth holds) from a depth measured along the
camera's forward axis (a perspective camera's Z pass, as Cycles renders it), for the manifest's
camera, world frame and image size: (H, W) float32. Pixels that hit nothing (>= 1e9) pass as
they are.)doc");
}

void declare_capture_stack(py::module_& m) {
  py::class_<CaptureStack, std::shared_ptr<CaptureStack>>(m, "Capture", R"doc(
A loaded, validated capture: the manifest and every direction's linear RGB frame.)doc")
      .def_property_readonly(
          "samples",
          [](py::object self) {
            auto& c = self.cast<CaptureStack&>();
            return view_array(c.samples.data(),
                              {c.grid.size(), c.height, c.width, py::ssize_t(3)}, self);
          },
          "All frames as a float32 (directions, H, W, 3) view of the capture's own buffer (no "
          "copy); skipped directions are exactly zero.")
      .def(
          "frame",
          [](py::object self, int i) {
            auto& c = self.cast<CaptureStack&>();
            if (i < 0 || i >= c.grid.size())
              throw Error("frame index " + std::to_string(i) + " outside 0.." +
                          std::to_string(c.grid.size() - 1));
            return view_array(c.frame(i), {c.height, c.width, py::ssize_t(3)}, self);
          },
          py::arg("index"), "The frame of direction `index` as an (H, W, 3) view.")
      .def_property_readonly(
          "unshadowed",
          [](py::object self) -> py::object {
            auto& c = self.cast<CaptureStack&>();
            if (!c.has_unshadowed()) return py::none();
            return view_array(c.unshadowed.data(),
                              {c.grid.size(), c.height, c.width, py::ssize_t(3)}, self);
          },
          "The unshadowed pass (each direction under a shadowless unit light) as a float32 "
          "(directions, H, W, 3) view, like samples; None unless loaded with unshadowed=True "
          "from a capture that has one.")
      .def_property_readonly(
          "manifest",
          [](const CaptureStack& c) { return json_to_python(manifest_to_json(c.manifest)); },
          "The manifest as a dict (a fresh copy each time).")
      .def_readonly("grid", &CaptureStack::grid)
      .def_readonly("width", &CaptureStack::width)
      .def_readonly("height", &CaptureStack::height)
      .def_readonly("nonfinite_replaced", &CaptureStack::nonfinite_replaced,
                    "NaN/Inf values replaced by 0 (only when loaded with allow_nonfinite).")
      .def_property_readonly("dir", [](const CaptureStack& c) { return c.dir.string(); })
      .def_property_readonly("peak", &capture_peak,
                             "The peak dct's quality is measured against (save_pif's peak=): the "
                             "brightest sample, fireflies far above the rest excepted.")
      .def_property_readonly("world_frame",
                             [](const CaptureStack& c) { return c.manifest.world_frame; })
      .def("__repr__", [](const CaptureStack& c) {
        return "<Capture " + c.dir.string() + ": " + std::to_string(c.grid.size()) +
               " directions, " + std::to_string(c.width) + "x" + std::to_string(c.height) + ">";
      });

  m.def(
      "load_capture",
      [](const std::string& dir, bool allow_nonfinite, const py::object& progress,
         bool unshadowed) {
        LoadOptions options{allow_nonfinite, wrap_progress(progress), unshadowed};
        auto stack = std::make_shared<CaptureStack>();
        {
          py::gil_scoped_release nogil;
          *stack = load_capture(dir, options);
        }
        return stack;
      },
      py::arg("dir"), py::arg("allow_nonfinite") = false, py::arg("progress") = py::none(),
      py::arg("unshadowed") = false, R"doc(
Loads and validates a capture folder (manifest.json + one linear float EXR per direction).
unshadowed=True also loads the unshadowed pass when the manifest has one (Capture.unshadowed),
with the same checks.

Every inconsistency (missing frame, wrong size or channel count, NaN/Inf pixels unless
allow_nonfinite, bad manifest field) raises PlenillumError naming the file and the field or pixel.
progress(done, total, what) is called as frames load; returning False raises Cancelled.)doc");
}

}  // namespace

void declare_capture(py::module_& m) {
  declare_manifest(m);
  declare_capture_stack(m);
}

}  // namespace plenillum::python
