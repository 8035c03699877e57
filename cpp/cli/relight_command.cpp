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
#include "encode/write_options.h"
#include "relight/compressed_relightable.h"
#include "relight/interpolate.h"
#include "relight/relight.h"
#include "relight/scene_relight.h"
#include "shadow/shadow_layer.h"
#include "util/error.h"

namespace plenillum::cli {

namespace fs = std::filesystem;

namespace {

struct RelightArgs {
  std::string input, lights, output, interp, window;
};

PixelWindow parse_window(const std::string& text) {
  PixelWindow w;
  if (text.empty()) return w;
  if (std::sscanf(text.c_str(), "%d,%d,%d,%d", &w.x0, &w.y0, &w.width, &w.height) != 4 ||
      w.width <= 0 || w.height <= 0)
    throw Error("--window: expected X,Y,WIDTH,HEIGHT in pixels, got '" + text + "'");
  return w;
}

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// Positional lights need every pixel's surface point: the maps and the depth section are read
// whole, and the window is cut from the relit image.
Image relight_pif_positional(const RelightArgs& a, const std::vector<Light>& lights, double& ms) {
  PifContents pif = read_pif(a.input);
  SurfacePoints points;  // stays empty without depth: relight_scene then says why it is needed
  if (!pif.depth.empty())
    points = surface_points_from_meta(pif.header.meta, pif.maps.width, pif.maps.height, pif.depth,
                                      a.input);
  const ShadowLayer shadows = shadow_layer_from_sections(
      pif.visibility_hull, pif.shadow_selector, pif.maps.pixels(), a.input);
  auto t0 = std::chrono::steady_clock::now();
  Image full = relight_scene(pif.maps, lights, &points, a.input, &shadows);
  ms = ms_since(t0);
  PixelWindow w = parse_window(a.window);
  if (w.width == 0 || w.height == 0) return full;
  if (w.x0 < 0 || w.y0 < 0 || w.x0 + w.width > full.width || w.y0 + w.height > full.height)
    throw Error(a.input + ": --window is outside the " + std::to_string(full.width) + "x" +
                std::to_string(full.height) + " image");
  Image out(w.width, w.height, 3);
  for (int y = 0; y < w.height; ++y)
    for (int x = 0; x < w.width; ++x)
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = full.at(w.x0 + x, w.y0 + y, c);
  return out;
}

// Relights straight from the compressed tiles the window touches (cache cold: a fresh open).
// The lights are read first (the header alone gives their frame), so a positional light's
// whole-file read is the only read of the tiles.
Image relight_pif(const RelightArgs& a, double& ms) {
  PifReader header(a.input);
  auto lights = read_lights_file(a.lights, world_frame_of_meta(header.header().meta, a.input));
  // Shadow layers trace from every pixel's surface point, as positional lights do.
  if (any_positional(lights) || header.has_shadow_layer())
    return relight_pif_positional(a, lights, ms);
  CompressedRelightable pif(a.input);
  auto t0 = std::chrono::steady_clock::now();
  Image out = pif.relight(lights, parse_window(a.window));
  ms = ms_since(t0);
  std::fprintf(stderr, "%s: %s codec, %d tiles decoded, %.2f MB in memory (%.2f MB compressed)\n",
               a.input.c_str(), pif.header().codec.c_str(), pif.last_stats().tiles_touched,
               pif.memory_in_use() / 1e6, pif.compressed_bytes() / 1e6);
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
  if (is_capture && !a.window.empty())
    throw Error("--window relights part of a .pif; it does not apply to a capture folder");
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
  cmd->add_option("--window", args->window, "X,Y,WIDTH,HEIGHT: relight only this crop (.pif)");

  cmd->callback([args] { run_relight(*args); });
}

}  // namespace plenillum::cli
