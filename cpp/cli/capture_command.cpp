// plenillum capture povray SCENE.pov …: render the light grid with POV-Ray (or, with
// --reference, one image under a lights file). Parses flags and calls the sampler library.
#include <cstdio>
#include <memory>
#include <regex>
#include <sstream>

#include "cli/commands.h"
#include "cli/farm_command.h"
#include "cli/progress_line.h"
#include "light/lights.h"
#include "sampler/povray_driver.h"
#include "sampler/povray_lightfield.h"
#include "util/error.h"

namespace plenillum::cli {

namespace {

struct CaptureArgs {
  std::string scene, output, grid = "10x20", layout = "gauss_legendre", camera = "equirect";
  std::string size = "512x256", eye, look_at, up = "0,1,0", frames, reference, povray = "povray";
  double fov = 0;  // 0: the model's default
  std::string views, plane;  // two_plane: SxT views, the plane's extent W,H between outer eyes
  double focus = 0;          // two_plane: focal-plane distance; 0: |look_at - eye|
  int jobs = 0, frames_per_run = 0;  // jobs 0: default_povray_jobs()
  bool probe = false, depth = false, no_unshadowed = false, check = false, no_static_layer = false;
  double depth_scale = kDefaultDepthScale;
  std::vector<std::string> declares;
};

bool parse_vec3(const std::string& text, Vec3& v) {
  static const std::regex pattern(R"(\s*([^,\s]+)\s*,\s*([^,\s]+)\s*,\s*([^,\s]+)\s*)");
  std::smatch m;
  if (!std::regex_match(text, m, pattern)) return false;
  try {
    size_t n0, n1, n2;
    v = {std::stod(m[1], &n0), std::stod(m[2], &n1), std::stod(m[3], &n2)};
    return long(n0) == m[1].length() && long(n1) == m[2].length() && long(n2) == m[3].length();
  } catch (const std::exception&) {
    return false;
  }
}

bool parse_pair(const std::string& text, int& a, int& b) {
  static const std::regex pattern(R"((\d{1,6})[xX](\d{1,6}))");
  std::smatch m;
  if (!std::regex_match(text, m, pattern)) return false;
  a = std::stoi(m[1]);
  b = std::stoi(m[2]);
  return a > 0 && b > 0;
}

CLI::Validator vec3_check() {
  return CLI::Validator(
      [](std::string& s) {
        Vec3 v;
        return parse_vec3(s, v) ? std::string() : "'" + s + "' is not X,Y,Z";
      },
      "X,Y,Z");
}

CLI::Validator pair_check(const std::string& what) {
  return CLI::Validator(
      [what](std::string& s) {
        int a, b;
        return parse_pair(s, a, b) ? std::string() : "'" + s + "' is not " + what;
      },
      what);
}

PovraySettings settings_from(const CaptureArgs& a) {
  PovraySettings s;
  s.scene = a.scene;
  s.povray = a.povray;
  s.declares = a.declares;
  parse_pair(a.size, s.width, s.height);
  CameraModel& c = s.camera;
  c.model = a.camera;
  parse_vec3(a.eye, c.eye);
  c.look_at = c.eye + Vec3{0, 0, 1};
  if (!a.look_at.empty()) parse_vec3(a.look_at, c.look_at);
  parse_vec3(a.up, c.up);
  // A two_plane reference render is one of its perspective views (at --eye, facing the plane's
  // direction), which is what a novel view of the light field is compared with.
  if (c.model == "two_plane") c.model = "perspective";
  if (a.fov > 0 && c.model == "perspective") c.fov_deg = a.fov;
  if (a.fov > 0 && c.model == "cylindrical") c.vertical_fov_deg = a.fov;
  return s;
}


void run_reference(const CaptureArgs& a) {
  PovrayReferenceOptions o;
  o.povray = settings_from(a);
  o.output = a.output;
  o.threads = a.jobs > 0 ? a.jobs : povray_image_threads(default_povray_jobs());
  o.progress = progress_line("povray reference");
  std::vector<Light> lights = read_lights_file(a.reference, povray_frame());
  render_povray_reference(o, lights);
  std::printf("%s: %dx%d %s reference render of %s under %zu light(s)\n", a.output.c_str(),
              o.povray.width, o.povray.height, o.povray.camera.model.c_str(), a.scene.c_str(),
              lights.size());
}

// The camera plane of a two_plane capture from --eye (its centre), --look-at (the views'
// common direction; its distance is the default focus), --up, --fov, --views, --plane, --size.
TwoPlaneGeometry geometry_from(const CaptureArgs& a, const PovraySettings& s) {
  TwoPlaneGeometry g;
  g.center = s.camera.eye;
  Vec3 ahead = s.camera.look_at - s.camera.eye;
  if (length(ahead) < 1e-12) throw Error("--look-at: must differ from --eye");
  g.forward = normalize(ahead);
  g.up = s.camera.up;
  g.fov_deg = s.camera.fov_deg;
  g.focus_distance = a.focus > 0 ? a.focus : length(ahead);
  if (a.views.empty()) throw Error("--views: a two_plane capture needs --views SxT");
  parse_pair(a.views, g.views_s, g.views_t);
  if (g.views_s * g.views_t > 1 && a.plane.empty())
    throw Error("--plane: a two_plane capture of several views needs --plane W,H (the distance "
                "between the outer eyes along the plane's right and up)");
  if (!a.plane.empty() &&
      std::sscanf(a.plane.c_str(), "%lf,%lf", &g.extent_s, &g.extent_t) != 2)
    throw Error("--plane: expected W,H (scene units), got '" + a.plane + "'");
  g.width = s.width;
  g.height = s.height;
  validate_geometry(g, "--views/--plane");
  return g;
}

void run_light_field(const CaptureArgs& a, PovrayCaptureOptions o) {
  PovrayLightFieldOptions lo;
  lo.geometry = geometry_from(a, o.povray);
  lo.capture = std::move(o);
  PovrayLightFieldReport r = capture_povray_light_field(lo);
  const TwoPlaneGeometry& g = lo.geometry;
  std::printf(
      "%s: two-plane light field, %dx%d views of %dx%d, plane %gx%g; %d frames rendered, "
      "%d already present, %d skipped (probe: black); %d unshadowed frames rendered; "
      "%d POV-Ray runs, %.2f s\n",
      a.output.c_str(), g.views_s, g.views_t, g.width, g.height, g.extent_s, g.extent_t, r.rendered,
      r.already_present, r.skipped_black, r.unshadowed_rendered, r.povray_runs, r.seconds);
}

void run_farm(const CLI::App& cmd, const FarmArgs& farm, const CaptureArgs& a) {
  if (!a.reference.empty()) throw Error("--reference: not with --farm (it renders one image)");
  if (a.camera == "two_plane") throw Error("--farm: two_plane light fields are not split yet");
  FarmCapture c;
  c.renderer = "povray";
  parse_pair(a.grid, c.grid.n_theta, c.grid.n_phi);
  c.grid.layout = parse_grid_layout(a.layout, "--layout");
  parse_pair(a.size, c.width, c.height);
  c.output = a.output;
  c.jobs = a.jobs > 0 ? a.jobs : 2;  // Slurm CPUs per share
  c.depth = a.depth;
  run_farm_capture(cmd, farm, c);
}

PovrayCaptureOptions capture_options(const CaptureArgs& a) {
  PovrayCaptureOptions o;
  o.povray = settings_from(a);
  parse_pair(a.grid, o.grid.n_theta, o.grid.n_phi);
  o.grid.layout = parse_grid_layout(a.layout, "--layout");
  o.output_dir = a.output;
  if (!a.frames.empty()) o.frames = parse_frame_range(a.frames, "--frames");
  o.jobs = a.jobs > 0 ? a.jobs : default_povray_jobs();
  o.probe = a.probe;
  o.depth = a.depth;
  o.depth_scale = a.depth_scale;
  o.unshadowed = !a.no_unshadowed;
  o.frames_per_run = a.frames_per_run;
  o.progress = progress_line("povray");
  o.static_layer = !a.no_static_layer;
  o.log = [](const std::string& m) { std::fprintf(stderr, "note: %s\n", m.c_str()); };
  return o;
}

// --check: the dark frame at probe size and one timed full-size frame; nothing is written.
void run_check(const CaptureArgs& a) {
  if (a.camera == "two_plane")
    throw Error("--check: give the camera of one view (--camera perspective), not two_plane");
  PovrayCaptureOptions o = capture_options(a);
  o.output_dir.clear();
  o.progress = nullptr;  // two renders: a progress line would only interleave with the report
  PovrayCheckReport r = check_povray_scene(o);
  std::printf("%s: %s", a.scene.c_str(), r.text.c_str());
}

void run_capture(const CaptureArgs& a) {
  PovrayCaptureOptions o = capture_options(a);
  if (a.camera == "two_plane") return run_light_field(a, std::move(o));
  PovrayCaptureReport r = capture_povray(o);
  std::printf(
      "%s: %zu rendered, %d already present, %d skipped (probe: black), %d skipped "
      "earlier, of %d requested (grid %s %s: %d directions); %d POV-Ray runs, %.2f s; %s\n",
      a.output.c_str(), r.rendered.size(), r.already_present, r.skipped_black, r.already_skipped,
      r.requested, a.grid.c_str(), a.layout.c_str(), r.grid_frames, r.povray_runs, r.seconds,
      r.renderer_version.c_str());
  if (!r.rendered.empty()) std::printf("rendered frames: %s\n", index_list(r.rendered).c_str());
  const PovrayUnshadowedReport& u = r.unshadowed;
  if (u.recorded) {
    std::printf(
        "unshadowed pass: %zu rendered, %d already present, %d skipped (probe: black), "
        "%d skipped earlier\n",
        u.rendered.size(), u.already_present, u.skipped_black, u.already_skipped);
    if (!u.rendered.empty())
      std::printf("rendered unshadowed frames: %s\n", index_list(u.rendered).c_str());
  } else {
    std::printf("unshadowed pass: off (--no-unshadowed)\n");
  }
  if (r.depth_rendered) std::printf("depth pass: %s/depth.exr\n", a.output.c_str());
  if (r.dark.static_layer)
    std::printf("static layer: %s/static.exr (%.1f %% of the pixels lit without the grid light)\n",
                a.output.c_str(), 100 * r.dark.lit_share());
  else
    std::printf("static layer: none (%s)\n",
                a.no_static_layer ? "--no-static-layer" : "nothing lit without the grid light");
}

}  // namespace

std::string index_list(const std::vector<int>& v) {
  std::ostringstream out;
  for (size_t i = 0; i < v.size(); ++i) {
    size_t j = i;
    while (j + 1 < v.size() && v[j + 1] == v[j] + 1) ++j;
    out << (i ? ", " : "") << v[i];
    if (j > i) out << "-" << v[j];
    i = j;
  }
  return out.str();
}

void add_capture_command(CLI::App& app) {
  CLI::App* capture = app.add_subcommand("capture", "Render a scene once per light direction");
  capture->require_subcommand(1);
  add_capture_blender_command(*capture);
  auto a = std::make_shared<CaptureArgs>();
  CLI::App* cmd = capture->add_subcommand(
      "povray", "Render a geometry-only POV-Ray scene under each light of a sphere grid");
  cmd->add_option("scene", a->scene, "Geometry-only .pov scene (declares no light)")->required();
  cmd->add_option("-o,--output", a->output,
                  "Capture folder (or, with --reference, the output image .exr/.png); not with "
                  "--check");
  cmd->add_option("--grid", a->grid, "Light grid n_theta x n_phi")
      ->check(pair_check("N_THETAxN_PHI"))
      ->capture_default_str();
  cmd->add_option("--layout", a->layout,
                  "Grid rows: gauss_legendre | fejer | clenshaw_curtis | driscoll_healy | "
                  "upper_hemisphere")
      ->check(CLI::IsMember(
          {"gauss_legendre", "fejer", "clenshaw_curtis", "driscoll_healy", "upper_hemisphere"}))
      ->capture_default_str();
  cmd->add_option("--camera", a->camera,
                  "equirect | cylindrical | perspective | two_plane (a light field of "
                  "perspective views, docs/lightfield.md)")
      ->check(CLI::IsMember({"equirect", "cylindrical", "perspective", "two_plane"}))
      ->capture_default_str();
  cmd->add_option("--size", a->size, "Image size WxH")
      ->check(pair_check("WxH"))
      ->capture_default_str();
  cmd->add_option("--eye", a->eye, "Camera position X,Y,Z (POV-Ray coordinates)")
      ->required()
      ->check(vec3_check());
  cmd->add_option("--look-at", a->look_at, "Point the camera faces (default: eye + z)")
      ->check(vec3_check());
  cmd->add_option("--up", a->up, "Camera up vector X,Y,Z")
      ->check(vec3_check())
      ->capture_default_str();
  cmd->add_option("--fov", a->fov,
                  "Degrees: perspective horizontal field of view (default 60); cylindrical "
                  "vertical extent (default 90)")
      ->check(CLI::Range(0.001, 179.999));
  cmd->add_option("--views", a->views,
                  "two_plane: SxT views on the camera plane (S along its right, T along its up)")
      ->check(pair_check("SxT"));
  cmd->add_option("--plane", a->plane,
                  "two_plane: W,H distance between the outer views' eyes along the plane's right "
                  "and up (the plane is centred on --eye, facing --look-at)");
  cmd->add_option("--focus", a->focus,
                  "two_plane: distance of the focal (uv) plane used without depth (default: "
                  "|look-at - eye|)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--frames", a->frames, "Render only grid indices A-B (inclusive)");
  cmd->add_option("--jobs", a->jobs,
                  "POV-Ray processes at once, one thread each (default: 4 per core, " +
                      std::to_string(default_povray_jobs()) +
                      " here: a frame's time is mostly POV-Ray's idle overhead); --reference: "
                      "its threads (default: the cores)")
      ->check(CLI::Range(1, 256));
  cmd->add_option("--frames-per-run", a->frames_per_run,
                  "Frames per POV-Ray process (default: automatic)")
      ->check(CLI::Range(1, 100000));
  cmd->add_flag("--depth", a->depth,
                "Also render the depth pass (distance along each ray) into depth.exr; needed "
                "to relight with point, spot, area and projector lights");
  cmd->add_option("--depth-scale", a->depth_scale,
                  "Depth pass fog distance: depths from scale*3e-5 to scale*1.3 keep ~5e-4 "
                  "relative accuracy")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--no-unshadowed", a->no_unshadowed,
                "Do not render the unshadowed pass (each direction again with a shadowless "
                "light, unshadowed_NNNN.exr), which the hard-shadow relight needs");
  cmd->add_flag("--probe", a->probe,
                "Find the directions that light nothing the camera sees (group probes: several "
                "grid lights per frame, each skip confirmed at full size) and skip them");
  cmd->add_flag("--check", a->check,
                "Only look at the scene: render it without the grid light (probe size) and one "
                "frame at full size, report what lights it on its own (file:line) and the time "
                "a frame takes");
  cmd->add_flag("--no-static-layer", a->no_static_layer,
                "Do not keep what the scene shows without the grid light as the static layer "
                "(its frames then keep it, and relighting scales it with the new light)");
  cmd->add_option("--declare", a->declares, "NAME=VALUE passed to the scene (POV-Ray Declare=)");
  cmd->add_option("--povray", a->povray, "POV-Ray executable")->capture_default_str();
  cmd->add_option("--reference", a->reference,
                  "Render one image under this lights file instead of the grid")
      ->check(CLI::ExistingFile);
  auto farm = std::make_shared<FarmArgs>();
  add_farm_options(*cmd, *farm);
  cmd->callback([a, farm, cmd] {
    if (!std::filesystem::exists(a->scene)) throw Error(a->scene + ": scene file not found");
    if (!a->frames.empty()) parse_frame_range(a->frames, "--frames");
    if (a->check) return run_check(*a);
    if (a->output.empty()) throw Error("-o: a capture needs its output folder (-o DIR)");
    if (!farm->scheduler.empty()) return run_farm(*cmd, *farm, *a);
    a->reference.empty() ? run_capture(*a) : run_reference(*a);
  });
}

}  // namespace plenillum::cli
