// Captures and reference renders for the bench, cached under options.out_dir.
#include "bench/bench_scene.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include "bench/bench_positional.h"
#include "capture/manifest.h"
#include "image/image_io.h"
#include "util/atomic_file.h"

namespace plenillum {

namespace fs = std::filesystem;

PovraySettings bench_povray_settings(const BenchOptions& options) {
  PovraySettings s;
  s.scene = options.scene.empty()
                ? povray_templates_dir(PovraySettings{}) / "scenes/attic.pov"
                : options.scene;
  s.width = options.width;
  s.height = options.height;
  s.camera.model = "equirect";
  s.camera.eye = {0, 1.3, -1.5};  // the attic's suggested view
  s.camera.look_at = {0, 1.3, 1};
  return s;
}

BenchCapture ensure_capture(const BenchOptions& options, GridSpec grid, bool probe,
                            const std::string& name, bool depth) {
  BenchCapture c;
  c.dir = options.out_dir / name;
  PovrayCaptureOptions o;
  o.povray = bench_povray_settings(options);
  o.grid = grid;
  o.output_dir = c.dir;
  o.jobs = default_povray_jobs();  // what `capture povray` runs: its time is what users see
  o.probe = probe;
  o.depth = depth;
  if (options.log) o.log = options.log;
  if (options.log) options.log("capture " + name + " (" + std::to_string(grid.n_theta * grid.n_phi) +
                               " directions" + (probe ? ", probe" : "") + ")");
  PovrayCaptureReport r = capture_povray(o);
  const fs::path sidecar = c.dir / "bench_capture.json";
  if (!r.rendered.empty() || r.probed > 0) {
    // Written only by a run that rendered: its time is what the capture costs.
    nlohmann::json j = {{"seconds", r.seconds},
                        {"rendered", r.rendered.size()},
                        {"probed", r.probed},
                        {"skipped_black", r.skipped_black},
                        {"complete_run", r.already_present == 0 && r.already_skipped == 0}};
    write_text_atomically(sidecar, j.dump(1) + "\n");
  }
  if (fs::exists(sidecar)) {
    nlohmann::json j = nlohmann::json::parse(std::ifstream(sidecar));
    if (j.value("complete_run", false)) c.seconds = j.value("seconds", kNoValue);
    c.rendered = j.value("rendered", 0);
    c.probed = j.value("probed", 0);
  }
  for (const auto& f : r.manifest.frames) c.skipped += f.skipped ? 1 : 0;
  return c;
}

namespace {

Light unit_light(Vec3 dir, std::array<float, 3> color) {
  Light l;
  l.type = LightType::directional;
  double n = std::sqrt(dir.x * dir.x + dir.y * dir.y + dir.z * dir.z);
  l.direction = {dir.x / n, dir.y / n, dir.z / n};
  l.color = color;
  return l;
}

// Off-grid settings: three single white lights from the open sky side and one warm + cool pair.
std::vector<std::vector<Light>> reference_light_sets() {
  return {{unit_light({0.3, 0.8, -0.5}, {1, 1, 1})},
          {unit_light({-0.6, 0.5, -0.6}, {1, 1, 1})},
          {unit_light({0.7, 0.35, 0.2}, {1, 1, 1})},
          {unit_light({0.2, 0.9, -0.3}, {1, 0.8f, 0.6f}),
           unit_light({-0.5, 0.4, 0.7}, {0.3f, 0.4f, 0.8f})}};
}

std::string light_key(const std::vector<Light>& lights) {
  std::string key;
  char buf[96];
  for (const auto& l : lights) {
    std::snprintf(buf, sizeof buf, "%s%.3f_%.3f_%.3f", key.empty() ? "" : "+", l.direction.x,
                  l.direction.y, l.direction.z);
    key += buf;
  }
  return key;
}

// POV-Ray's render of `lights` at `path`, rendered first if no earlier run left it there.
ReferenceRender cached_reference(const BenchOptions& options, const fs::path& path,
                                 const std::vector<Light>& lights) {
  if (!fs::exists(path)) {
    if (options.log) options.log("reference render " + path.filename().string());
    PovrayReferenceOptions o;
    o.povray = bench_povray_settings(options);
    o.output = path;
    o.threads = 2;
    render_povray_reference(o, lights);
  }
  return {lights, read_image(path)};
}

}  // namespace

std::vector<ReferenceRender> ensure_references(const BenchOptions& options) {
  std::vector<ReferenceRender> refs;
  const fs::path dir = options.out_dir / "references";
  fs::create_directories(dir);
  int i = 0;
  for (auto& lights : reference_light_sets()) {
    const fs::path path = dir / ("ref" + std::to_string(i++) + "_" + std::to_string(options.width) +
                                 "x" + std::to_string(options.height) + "_" + light_key(lights) +
                                 ".exr");
    refs.push_back(cached_reference(options, path, lights));
  }
  return refs;
}

std::vector<ReferenceRender> ensure_positional_references(const BenchOptions& options,
                                                          std::vector<std::string>& names) {
  const fs::path dir = options.out_dir / "references";
  fs::create_directories(dir);
  const std::vector<std::pair<std::string, Light>> lights = {
      {"point", bench_point_light(0, 1)}, {"spot", bench_spot_light()},
      {"area16", bench_area_light(16)}};
  std::vector<ReferenceRender> refs;
  names.clear();
  for (const auto& [name, light] : lights) {
    // The file name says what the light is, so a change of the bench's lights renders anew.
    char key[160];
    std::snprintf(key, sizeof key, "%s_%.2f_%.2f_%.2f_i%.2f", name.c_str(), light.position.x,
                  light.position.y, light.position.z, light.intensity);
    const fs::path path = dir / ("positional_" + std::string(key) + "_" +
                                 std::to_string(options.width) + "x" +
                                 std::to_string(options.height) + ".exr");
    refs.push_back(cached_reference(options, path, {light}));
    names.push_back(name);
  }
  return refs;
}

}  // namespace plenillum
