// The bench's view rows: a 1024×768 perspective view of a panorama .pif and a 1024×768
// depth-corrected novel view of a 3×3 light field, each timed in process from the file (open,
// read the tiles it sees, relight the sampled pixels, warp or blend). The inputs are synthesised
// once into the bench folder (the kernels' time does not depend on the values); --view-pif adds
// the row for a real capture (e.g. the demo's attic, with its shadow layer).
#include <cmath>
#include <cstdio>

#include "bench/bench.h"
#include "camera/camera_model.h"
#include "capture/lightfield.h"
#include "container/pif.h"
#include "light/lights.h"
#include "relight/pif_scene.h"
#include "views/lightfield_view.h"
#include "views/panorama_view.h"

namespace plenillum {

namespace {

namespace fs = std::filesystem;

std::vector<Light> bench_sun() {
  Light sun;
  sun.direction = normalize(Vec3{0.3, 0.8, -0.5});
  return {sun};
}

// A 512×256 equirect panorama of l_max 6 maps, stored raw like the demo's attic.
fs::path synthetic_panorama(const fs::path& dir) {
  const fs::path path = dir / "view_panorama.pif";
  if (fs::exists(path)) return path;
  fs::create_directories(dir);
  nlohmann::json meta = {
      {"world_frame", "povray"},
      {"camera",
       {{"model", "equirect"}, {"eye", {0, 1, 0}}, {"look_at", {0, 1, 1}}, {"up", {0, 1, 0}}}}};
  write_pif(path, synthetic_maps(512, 256, 6, 7), meta);
  return path;
}

// A 3×3 light field of 256×192 views (l_max 4, DCT-free raw), every view seeing a plane 3 units
// ahead, with its depth.
fs::path synthetic_light_field(const fs::path& dir) {
  const fs::path folder = dir / "view_lightfield";
  if (fs::exists(folder / kLightFieldFile)) return folder;
  fs::create_directories(folder);
  TwoPlaneGeometry g;
  g.center = {0, 1, 0};
  g.fov_deg = 50;
  g.views_s = g.views_t = 3;
  g.extent_s = 0.6;
  g.extent_t = 0.4;
  g.focus_distance = 3;
  g.width = 256;
  g.height = 192;
  LightField lf = make_light_field(g, true, "pif");
  for (size_t i = 0; i < lf.views.size(); ++i) {
    const CameraModel cam = two_plane_camera(g, lf.views[i].eye);
    PifWriteOptions o;
    o.depth.resize(size_t(g.width) * g.height);
    for (int y = 0; y < g.height; ++y)
      for (int x = 0; x < g.width; ++x) {
        const Vec3 ray = ray_direction(cam, g.width, g.height, x + 0.5, y + 0.5);
        o.depth[size_t(y) * g.width + x] = float(3 / dot(ray, g.forward));
      }
    write_pif(folder / lf.views[i].path, synthetic_maps(g.width, g.height, 4, uint32_t(11 + i)),
              nlohmann::json{{"world_frame", "povray"}}, o);
  }
  write_light_field(lf, folder);
  return folder;
}

void panorama_row(const fs::path& pif, const std::string& name, const std::string& key,
                  const Bandwidth& bw, BenchReport& report) {
  const std::vector<Light> sun = bench_sun();
  ViewSpec view;
  view.yaw_deg = 30;
  view.width = 1024;
  view.height = 768;
  ViewReport vr;
  const double ms = best_ms([&] { relight_view(pif, sun, view, &vr); }, 5, 0.5, 20);
  const std::string note = std::to_string(vr.tiles_decoded) + " of " +
                           std::to_string(vr.tiles_total) + " tiles, " +
                           std::to_string(vr.pixels_relit) + " panorama pixels relit";
  report.rows.push_back(
      timing_row("views", name + ", from the file", ms, kNoValue, bw, note + "; target 30 ms"));
  report.summary[key + "_ms"] = ms;
  // A viewer keeps the file open: tiles, depth and shadow layer are read once.
  PifScene scene(pif);
  const double open_ms = best_ms([&] { relight_view(scene, sun, view, &vr); }, 5, 0.5, 20);
  report.rows.push_back(
      timing_row("views", name + ", file open", open_ms, kNoValue, bw, note + "; target 30 ms"));
  report.summary[key + "_open_ms"] = open_ms;
}

}  // namespace

void bench_views(const BenchOptions& options, const Bandwidth& bw, BenchReport& report) {
  const fs::path dir = options.out_dir / "views";
  panorama_row(synthetic_panorama(dir), "view 1024x768 of a 512x256 l6 raw panorama",
               "view_1024x768_synthetic", bw, report);
  if (!options.view_pif.empty())
    panorama_row(options.view_pif, "view 1024x768 of " + options.view_pif.filename().string(),
                 "view_1024x768", bw, report);
  const fs::path lf = synthetic_light_field(dir);
  NovelView novel;
  novel.eye = {0.1, 1.05, 0};
  novel.width = 1024;
  novel.height = 768;
  LightFieldViewReport lr;
  const std::vector<Light> sun = bench_sun();
  const double ms = best_ms([&] { relight_light_field_view(lf, sun, novel, &lr); }, 5, 0.5, 20);
  char note[160];
  std::snprintf(note, sizeof note,
                "%zu of 9 views; read %.1f ms, relight %.1f ms, plan+blend %.1f ms; target 150 ms",
                lr.views_relit.size(), lr.load_ms, lr.relight_ms, lr.blend_ms);
  report.rows.push_back(timing_row("views", "light-field novel view 1024x768, depth-corrected", ms,
                                   kNoValue, bw, note));
  report.summary["lightfield_view_1024x768_ms"] = ms;
}

}  // namespace plenillum
