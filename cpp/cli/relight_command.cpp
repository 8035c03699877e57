// plenillum relight INPUT --lights L.json -o OUT: relight a .pif (SH) or, for comparison, a
// capture folder straight from its raw samples (--interp nearest|bilinear|bicubic).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "capture/capture_stack.h"
#include "cli/commands.h"
#include "cli/progress_line.h"
#include "container/pif.h"
#include "image/image_io.h"
#include "relight/interpolate.h"
#include "relight/relight.h"
#include "relight/scene_relight.h"
#include "util/error.h"

namespace plenillum::cli {

namespace fs = std::filesystem;

namespace {

struct RelightArgs {
  std::string input, lights, output, interp;
};

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

WorldFrame frame_of_meta(const nlohmann::json& meta, const std::string& source) {
  if (!meta.contains("world_frame")) return povray_frame();
  const auto& f = meta["world_frame"];
  std::string name = f.is_string() ? f.get<std::string>() : f.value("name", "");
  return world_frame_by_name(name, source + ": field \"world_frame\"");
}

Image relight_pif(const RelightArgs& a, double& ms) {
  PifContents pif = read_pif(a.input);
  auto lights = read_lights_file(a.lights, frame_of_meta(pif.header.meta, a.input));
  // The depth path only when a positional light needs it (its error says why otherwise).
  SurfacePoints points;
  if (any_positional(lights) && !pif.depth.empty())
    points = surface_points_from_meta(pif.header.meta, pif.maps.width, pif.maps.height, pif.depth,
                                      a.input);
  auto t0 = std::chrono::steady_clock::now();
  Image out = relight_scene(pif.maps, lights, &points, a.input);
  ms = ms_since(t0);
  return out;
}

Image relight_capture(const RelightArgs& a, double& ms) {
  if (a.interp.empty())
    throw Error(a.input + " is a capture folder: give --interp nearest|bilinear|bicubic "
                "(or relight its encoded .pif)");
  Interp interp = parse_interp(a.interp, "--interp");
  CaptureStack capture = load_capture(a.input, {false, progress_line("loading frames")});
  auto lights = read_lights_file(a.lights, capture.manifest.world_frame);
  auto t0 = std::chrono::steady_clock::now();
  Image out = relight_samples(capture, lights, interp);
  ms = ms_since(t0);
  return out;
}

void run_relight(const RelightArgs& a) {
  double ms = 0;
  bool is_capture = fs::is_directory(a.input);
  if (!is_capture && !a.interp.empty())
    throw Error("--interp relights raw samples: give a capture folder, not " + a.input);
  Image out = is_capture ? relight_capture(a, ms) : relight_pif(a, ms);
  write_image(a.output, out);
  std::printf("%s: %dx%d relit in %.2f ms (%s)\n", a.output.c_str(), out.width, out.height, ms,
              is_capture ? ("raw samples, " + a.interp).c_str() : "spherical harmonics");
}

}  // namespace

void add_relight_command(CLI::App& app) {
  auto args = std::make_shared<RelightArgs>();
  CLI::App* cmd = app.add_subcommand("relight", "Relight a .pif (or a capture's raw samples)");
  cmd->add_option("input", args->input, ".pif file, or a capture folder with --interp")
      ->required()->check(CLI::ExistingPath);
  cmd->add_option("--lights", args->lights, "Lights JSON file (renderer coordinates)")
      ->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output, "Output image (.exr linear, .png sRGB)")
      ->required();
  cmd->add_option("--interp", args->interp, "nearest | bilinear | bicubic (capture folders)");
  cmd->callback([args] { run_relight(*args); });
}

}  // namespace plenillum::cli
