// plenillum view FILE.pif --lights L.json --yaw .. --pitch .. --fov .. --size WxH -o view.png: a
// relit perspective view of an equirect or cylindrical panorama (cpp/views/panorama_view.h);
// plenillum view LF --lights L.json --eye X,Y,Z [--look-at ..] -o novel.exr: a novel view of an
// encoded two-plane light field (cpp/views/lightfield_view.h).
#include <chrono>
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "container/pif.h"
#include "relight/pif_scene.h"
#include "relight/scene_relight.h"
#include "image/image_io.h"
#include "capture/lightfield.h"
#include "util/error.h"
#include "util/process_memory.h"
#include "views/lightfield_view.h"
#include "views/panorama_view.h"

namespace plenillum::cli {

namespace {

struct ViewArgs {
  std::string input, lights, output, size;
  ViewSpec view;
  double fov = 0;
  std::string eye, look_at;  // light fields
  bool no_depth_correction = false;
  bool no_static_layer = false;
  double focus = 0;
};

bool parse_xyz(const std::string& text, Vec3& v) {
  char tail = 0;
  return std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &v.x, &v.y, &v.z, &tail) == 3;
}

void run_light_field_view(const ViewArgs& a) {
  LightField lf = read_light_field(a.input);
  NovelView v;
  if (a.eye.empty()) throw Error("--eye: a light-field view needs the novel camera's --eye X,Y,Z");
  if (!parse_xyz(a.eye, v.eye)) throw Error("--eye: expected X,Y,Z, got '" + a.eye + "'");
  if (!a.look_at.empty()) {
    Vec3 p;
    if (!parse_xyz(a.look_at, p)) throw Error("--look-at: expected X,Y,Z, got '" + a.look_at + "'");
    v.look_at = p;
  }
  if (!a.size.empty() && (std::sscanf(a.size.c_str(), "%dx%d", &v.width, &v.height) != 2 ||
                          v.width < 1 || v.height < 1 || v.width > 65536 || v.height > 65536))
    throw Error("--size: expected WIDTHxHEIGHT, got '" + a.size + "'");
  v.fov_deg = a.fov;
  v.depth_correction = !a.no_depth_correction;
  v.focus_distance = a.focus;
  v.static_layer = !a.no_static_layer;
  if (lf.kind != "pif")
    throw Error(a.input + ": this light field holds capture folders; encode it first "
                "(plenillum encode " + a.input + " -o OUT_DIR)");
  WorldFrame frame = povray_frame();  // views' .pif meta names it; every view shares it
  {
    PifReader first(light_field_dir(a.input) / lf.views.front().path);
    frame = world_frame_of_meta(first.header().meta, a.input);
  }
  auto lights = read_lights_file(a.lights, frame);
  LightFieldViewReport r;
  Image out = relight_light_field_view(a.input, lights, v, &r);
  write_image(a.output, out);
  std::string relit;
  for (int i : r.views_relit) relit += (relit.empty() ? "" : " ") + lf.views[size_t(i)].path;
  std::printf("%s: %dx%d novel view at %s; %zu of %d views relit (%s): read %.2f ms, relit "
              "in %.2f ms, blended in %.2f ms (%s; taps dropped: %ld occluded, %ld unresolved, %ld outside)\n",
              a.output.c_str(), out.width, out.height, a.eye.c_str(), r.views_relit.size(),
              r.views_total, relit.c_str(), r.load_ms, r.relight_ms, r.blend_ms,
              r.plan.depth_corrected ? "depth-corrected" : "focal plane", r.plan.taps_occluded,
              r.plan.taps_unresolved, r.plan.taps_outside);
}

void run_view(ViewArgs a) {
  keep_freed_memory();
  if (is_light_field(a.input)) return run_light_field_view(a);
  if (!a.eye.empty() || !a.look_at.empty() || a.no_depth_correction || a.focus > 0)
    throw Error(a.input + ": --eye, --look-at, --focus and --no-depth-correction apply to "
                "two-plane light fields, not to a panorama .pif");
  if (a.fov > 0) a.view.fov_deg = a.fov;
  a.view.static_layer = !a.no_static_layer;
  if (a.size.empty()) a.size = "640x480";
  if (std::sscanf(a.size.c_str(), "%dx%d", &a.view.width, &a.view.height) != 2 ||
      a.view.width < 1 || a.view.height < 1 || a.view.width > 65536 || a.view.height > 65536)
    throw Error("--size: expected WIDTHxHEIGHT, got '" + a.size + "'");
  auto t0 = std::chrono::steady_clock::now();
  PifScene scene(a.input, a.view.static_layer);  // opened once: its meta names the lights' frame
  auto lights = read_lights_file(a.lights, world_frame_of_meta(scene.header().meta, a.input));
  ViewReport r;
  Image out = relight_view(scene, lights, a.view, &r);
  double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  write_image(a.output, out);
  std::printf("%s: %dx%d view (yaw %g, pitch %g, fov %g) in %.2f ms; %d of %d tiles decoded, "
              "%ld of %ld panorama pixels relit\n",
              a.output.c_str(), out.width, out.height, a.view.yaw_deg, a.view.pitch_deg,
              a.view.fov_deg, ms, r.tiles_decoded, r.tiles_total, r.pixels_relit,
              r.pixels_total);
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto a = std::make_shared<ViewArgs>();
  CLI::App* cmd =
      app.add_subcommand("view", "Relight a perspective view of a panorama .pif (equirect, "
                         "cylindrical) or a novel view of an encoded two-plane light field");
  cmd->add_option("input", a->input,
                  ".pif of an equirect or cylindrical capture, or an encoded light field (its "
                  "folder or lightfield.json)")
      ->required()->check(CLI::ExistingPath);
  cmd->add_option("--lights", a->lights, "Lights JSON file (renderer coordinates)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("--yaw", a->view.yaw_deg, "Degrees about the panorama's up, towards its right");
  cmd->add_option("--pitch", a->view.pitch_deg, "Degrees up from the horizon")
      ->check(CLI::Range(-89.9, 89.9));
  cmd->add_option("--fov", a->fov,
                  "Horizontal field of view, degrees (default 60; a light field: its views')")
      ->check(CLI::Range(0.01, 179.0));
  cmd->add_option("--size", a->size,
                  "View size WIDTHxHEIGHT (default 640x480; a light field: its views')");
  cmd->add_option("--eye", a->eye, "Light field: the novel camera's position X,Y,Z");
  cmd->add_option("--look-at", a->look_at,
                  "Light field: the point the novel camera faces (default: the views' direction)");
  cmd->add_option("--focus", a->focus,
                  "Light field: focal-plane distance used without depth (default: the index's)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-depth-correction", a->no_depth_correction,
                "Light field: blend at the focal plane even where the views have depth");
  cmd->add_flag("--no-static-layer", a->no_static_layer,
                "Leave out the static layer (what the scene shows without the grid light): the "
                "new lights alone");
  cmd->add_option("-o,--output", a->output, "Output image (.exr linear, .png sRGB)")->required();
  cmd->callback([a] { run_view(*a); });
}

}  // namespace plenillum::cli
