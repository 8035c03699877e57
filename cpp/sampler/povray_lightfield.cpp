// capture_povray_light_field: one capture_povray per camera-plane view (see povray_lightfield.h).
#include "sampler/povray_lightfield.h"

#include <chrono>

#include "util/error.h"

namespace plenillum {

namespace fs = std::filesystem;

namespace {

// The geometry fields a resumed light field must keep (the views' eyes follow from them).
void check_same_geometry(const LightField& old, const LightField& now, const fs::path& file) {
  nlohmann::json a = light_field_to_json(old)["camera"], b = light_field_to_json(now)["camera"];
  a["image"] = light_field_to_json(old)["image"];
  b["image"] = light_field_to_json(now)["image"];
  for (auto it = b.begin(); it != b.end(); ++it) {
    const nlohmann::json& was = a[it.key()];
    bool differs = was.dump() != it.value().dump();
    if (differs && was.is_array() && it.value().is_array() && was.size() == it.value().size()) {
      differs = false;  // numbers written and read back: compare with a tolerance
      for (size_t i = 0; i < was.size(); ++i)
        if (!was[i].is_number() || std::abs(was[i].get<double>() - it.value()[i].get<double>()) >
                                       1e-9 * (1 + std::abs(was[i].get<double>())))
          differs = true;
    } else if (differs && was.is_number() && it.value().is_number()) {
      differs = std::abs(was.get<double>() - it.value().get<double>()) >
                1e-9 * (1 + std::abs(was.get<double>()));
    }
    if (differs)
      throw Error(file.string() + ": " + it.key() + " is " + was.dump() +
                  " in the light field already there, but " + it.value().dump() +
                  " in this run; use another output folder or the same settings");
  }
}

}  // namespace

PovrayLightFieldReport capture_povray_light_field(const PovrayLightFieldOptions& o) {
  auto start = std::chrono::steady_clock::now();
  const TwoPlaneGeometry& g = o.geometry;
  validate_geometry(g, "two_plane camera");
  if (o.capture.povray.width != g.width || o.capture.povray.height != g.height)
    throw Error("two_plane camera: the capture size and the light field's view size differ");
  if (o.capture.output_dir.empty()) throw Error("output: no output folder given");
  const fs::path dir = fs::absolute(o.capture.output_dir);
  LightField lf = make_light_field(g, o.capture.depth, "capture");
  if (fs::exists(dir / kLightFieldFile)) {
    LightField old = read_light_field(dir);
    check_same_geometry(old, lf, dir / kLightFieldFile);
    lf.depth = lf.depth || old.depth;
  } else if (fs::exists(dir / "manifest.json")) {
    throw Error((dir / "manifest.json").string() +
                ": the folder holds a single-camera capture; use another output folder");
  }
  fs::create_directories(dir);
  write_light_field(lf, dir);

  PovrayLightFieldReport report;
  const long n_views = long(lf.views.size());
  for (long i = 0; i < n_views; ++i) {
    const LightFieldView& v = lf.views[size_t(i)];
    PovrayCaptureOptions view = o.capture;
    view.povray.camera = two_plane_camera(g, v.eye);
    view.output_dir = dir / v.path;
    // Depth already rendered for a view is kept by capture_povray itself; a light field with
    // depth asks every view for it, so a resumed run fills in the views that lack it.
    view.depth = lf.depth;
    if (o.capture.progress) {
      view.progress = [&, i](long done, long total, const std::string& what) {
        return o.capture.progress(i * total + done, n_views * total, v.path + ": " + what);
      };
    }
    PovrayCaptureReport r = capture_povray(view);
    report.rendered += int(r.rendered.size());
    report.already_present += r.already_present;
    report.skipped_black += r.skipped_black;
    report.unshadowed_rendered += int(r.unshadowed.rendered.size());
    report.povray_runs += r.povray_runs;
    report.views.push_back(std::move(r));
  }
  report.light_field = lf;
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return report;
}

}  // namespace plenillum
