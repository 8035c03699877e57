// The bench's view rows: a 1024×768 perspective view of a panorama .pif and a 1024×768
// depth-corrected novel view of a 3×3 light field, each timed in process from the file (open,
// read the tiles it sees, relight the sampled pixels, warp or blend). The inputs are synthesised
// once into the bench folder (the kernels' time does not depend on the values); --view-pif adds
// the row for a real capture (e.g. the demo's attic, with its shadow layer).
#include <cmath>
#include <cstdio>

#include "bench/bench.h"
#include "bench/synthetic_light_field.h"
#include "camera/camera_model.h"
#include "capture/lightfield.h"
#include "container/pif.h"
#include "light/lights.h"
#include "relight/pif_scene.h"
#include "views/lightfield_view.h"
#include "util/process_memory.h"
#include "views/panorama_view.h"

namespace plenillum {

namespace {

namespace fs = std::filesystem;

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
  const TwoPlaneGeometry g = synthetic_two_plane(256, 192);
  LightField lf = make_light_field(g, true, "pif");
  for (size_t i = 0; i < lf.views.size(); ++i) {
    PifWriteOptions o;
    o.depth = plane_depth(g, lf.views[i].eye, 3);
    write_pif(folder / lf.views[i].path, synthetic_maps(g.width, g.height, 4, uint32_t(11 + i)),
              nlohmann::json{{"world_frame", "povray"}}, o);
  }
  write_light_field(lf, folder);
  return folder;
}

// A sun that moves a little every call: no row may profit from an unchanged light.
std::vector<Light> fresh_sun() {
  static int calls = 0;
  const double a = 0.01 * (++calls % 100);
  Light sun;
  sun.direction = normalize(Vec3{0.3 + a, 0.8, -0.5 + a});
  return {sun};
}

void panorama_row(const fs::path& pif, const std::string& name, const std::string& key,
                  const Bandwidth& bw, BenchReport& report) {
  ViewSpec view;
  view.yaw_deg = 30;
  view.width = 1024;
  view.height = 768;
  ViewReport vr;
  const double ms = best_ms([&] { relight_view(pif, fresh_sun(), view, &vr); }, 5, 0.5, 20);
  const std::string note = std::to_string(vr.tiles_decoded) + " of " +
                           std::to_string(vr.tiles_total) + " tiles, " +
                           std::to_string(vr.pixels_relit) + " panorama pixels relit";
  report.rows.push_back(
      timing_row("views", name + ", from the file", ms, kNoValue, bw, note + "; target 30 ms"));
  report.summary[key + "_ms"] = ms;
  // A viewer keeps the file open: tiles, depth and shadow layer are read once.
  PifScene scene(pif);
  const double open_ms =
      best_ms([&] { relight_view(scene, fresh_sun(), view, &vr); }, 5, 0.5, 20);
  report.rows.push_back(
      timing_row("views", name + ", file open", open_ms, kNoValue, bw, note + "; target 30 ms"));
  report.summary[key + "_open_ms"] = open_ms;
}

std::string light_field_note(const LightFieldViewReport& r) {
  char note[200];
  std::snprintf(note, sizeof note,
                "%zu of %d views; read %.1f ms, relight %.1f ms, plan+blend %.1f ms; "
                "target 150 ms",
                r.views_relit.size(), r.views_total, r.load_ms, r.relight_ms, r.blend_ms);
  return note;
}

// From the file (what `plenillum view` does), and in a viewer that keeps the light field open:
// the same viewpoint under a new light (its plan kept), and a new viewpoint every time.
void light_field_rows(const fs::path& lf, const Bandwidth& bw, BenchReport& report) {
  NovelView novel;
  novel.eye = {0.1, 1.05, 0};
  novel.width = 1024;
  novel.height = 768;
  LightFieldViewReport lr;
  const double ms =
      best_ms([&] { relight_light_field_view(lf, fresh_sun(), novel, &lr); }, 5, 0.5, 20);
  const std::string name = "light-field novel view 1024x768, depth-corrected";
  report.rows.push_back(timing_row("views", name, ms, kNoValue, bw, light_field_note(lr)));
  report.summary["lightfield_view_1024x768_ms"] = ms;

  LightFieldViewer viewer(lf);
  const double new_light_ms =
      best_ms([&] { viewer.view(fresh_sun(), novel, &lr); }, 5, 0.5, 20);
  report.rows.push_back(timing_row("views", name + ", viewer open, new light", new_light_ms,
                                   kNoValue, bw, light_field_note(lr) + "; plan kept"));
  report.summary["lightfield_view_1024x768_new_light_ms"] = new_light_ms;
  int moves = 0;
  const double new_eye_ms = best_ms(
      [&] {
        NovelView moved = novel;
        moved.eye.x += 0.001 * (++moves % 50);
        viewer.view(fresh_sun(), moved, &lr);
      },
      5, 0.5, 20);
  report.rows.push_back(timing_row("views", name + ", viewer open, new viewpoint", new_eye_ms,
                                   kNoValue, bw, light_field_note(lr)));
  report.summary["lightfield_view_1024x768_new_viewpoint_ms"] = new_eye_ms;
}

}  // namespace

void bench_views(const BenchOptions& options, const Bandwidth& bw, BenchReport& report) {
  keep_freed_memory();  // as `plenillum view` runs (a viewer's process reuses its pages)
  const fs::path dir = options.out_dir / "views";
  panorama_row(synthetic_panorama(dir), "view 1024x768 of a 512x256 l6 raw panorama",
               "view_1024x768_synthetic", bw, report);
  if (!options.view_pif.empty())
    panorama_row(options.view_pif, "view 1024x768 of " + options.view_pif.filename().string(),
                 "view_1024x768", bw, report);
  light_field_rows(synthetic_light_field(dir), bw, report);
}

}  // namespace plenillum
