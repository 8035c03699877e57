// plenillum relight INPUT --lights L.json [M.json ...] -o OUT: relight a .pif (SH) or, for
// comparison, a capture folder straight from its raw samples (--interp nearest|bilinear|bicubic),
// under one lights file (OUT an image) or many (OUT a folder), reading the input once.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <vector>

#include "capture/capture_stack.h"
#include "capture/manifest.h"
#include "cli/commands.h"
#include "cli/progress_line.h"
#include "container/pif.h"
#include "image/image_io.h"
#include "encode/write_options.h"
#include "relight/interpolate.h"
#include "relight/pif_scene.h"
#include "relight/scene_relight.h"
#include "relight/static_layer.h"
#include "util/error.h"
#include "util/process_memory.h"

namespace plenillum::cli {

namespace fs = std::filesystem;

namespace {

struct RelightArgs {
  std::string input, output, interp, window, format = "exr";
  std::vector<std::string> lights;
  bool no_static_layer = false;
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

// Cuts the window out of an image the size of the input.
Image crop_to_window(const Image& full, const std::string& window, const std::string& input) {
  PixelWindow w = parse_window(window);
  if (w.width == 0 || w.height == 0) return full;
  if (w.x0 < 0 || w.y0 < 0 || w.x0 + w.width > full.width || w.y0 + w.height > full.height)
    throw Error(input + ": --window is outside the " + std::to_string(full.width) + "x" +
                std::to_string(full.height) + " image");
  Image out(w.width, w.height, 3);
  for (int y = 0; y < w.height; ++y)
    for (int x = 0; x < w.width; ++x)
      for (int c = 0; c < 3; ++c) out.at(x, y, c) = full.at(w.x0 + x, w.y0 + y, c);
  return out;
}

// The window's pixels as a mask of the whole image (empty without a window).
std::vector<uint8_t> window_mask(const std::string& window, int width, int height,
                                 const std::string& input) {
  PixelWindow w = parse_window(window);
  if (w.width == 0 || w.height == 0) return {};
  if (w.x0 < 0 || w.y0 < 0 || w.x0 + w.width > width || w.y0 + w.height > height)
    throw Error(input + ": --window is outside the " + std::to_string(width) + "x" +
                std::to_string(height) + " image");
  std::vector<uint8_t> mask(size_t(width) * height, 0);
  for (int y = w.y0; y < w.y0 + w.height; ++y)
    std::fill_n(mask.begin() + ptrdiff_t(size_t(y) * width + w.x0), w.width, uint8_t(1));
  return mask;
}

// A .pif opened once for every lights file of the run (PifScene): only the tiles the window
// touches are read, relit from their compressed payloads (the first set cache cold), with the
// shadow layer and positional lights at the window's surface points.
class PifRelighter {
 public:
  PifRelighter(const std::string& input, bool static_layer)
      : input_(input), scene_(input, static_layer) {}

  WorldFrame frame() const { return world_frame_of_meta(scene_.header().meta, input_); }

  Image relight(const std::vector<Light>& lights, const std::string& window, double& ms) {
    const PifHeader& h = scene_.header();
    const std::vector<uint8_t> mask = window_mask(window, h.width, h.height, input_);
    auto t0 = std::chrono::steady_clock::now();
    Image full = scene_.relight(lights, mask.empty() ? nullptr : mask.data());
    ms = ms_since(t0);
    CompressedRelightable& tiles = scene_.tiles();
    std::fprintf(stderr, "%s: %s codec, %d tiles relit, %.2f MB in memory (%.2f MB compressed)\n",
                 input_.c_str(), h.codec.c_str(), scene_.tiles_touched(),
                 tiles.memory_in_use() / 1e6, tiles.compressed_bytes() / 1e6);
    return crop_to_window(full, window, input_);
  }

 private:
  std::string input_;
  PifScene scene_;  // with the static layer unless --no-static-layer
};

// Where each lights file's image goes: -o itself for one lights file and an image name;
// otherwise -o is a folder and each image is named after its lights file (a.json → DIR/a.exr).
std::vector<fs::path> output_paths(const RelightArgs& a) {
  const fs::path out(a.output);
  const std::string ext = out.extension().string();
  const bool image_name = ext == ".exr" || ext == ".png" || ext == ".jpg" || ext == ".jpeg";
  if (a.lights.size() == 1 && image_name && !fs::is_directory(out)) return {out};
  if (image_name)
    throw Error("-o " + a.output + ": with " + std::to_string(a.lights.size()) +
                " lights files, -o is the folder their images go to (one per lights file)");
  if (a.format != "exr" && a.format != "png" && a.format != "jpg")
    throw Error("--format: expected exr, png or jpg, got '" + a.format + "'");
  std::vector<fs::path> paths;
  std::map<fs::path, std::string> taken;
  for (const std::string& lights : a.lights) {
    fs::path target = out / (fs::path(lights).stem().string() + "." + a.format);
    auto [it, fresh] = taken.emplace(target, lights);
    if (!fresh)
      throw Error(lights + " and " + it->second + " would both write " + target.string() +
                  " (rename one of the lights files)");
    paths.push_back(target);
  }
  return paths;
}

void report(const fs::path& output, const Image& out, double ms, const std::string& method) {
  std::printf("%s: %dx%d relit in %.2f ms (%s)\n", output.c_str(), out.width, out.height, ms,
              method.c_str());
  std::fflush(stdout);
}

// Every lights file is read and checked before the first image is relit, so a bad one costs
// nothing and leaves no partial set of outputs.
void relight_pif_files(const RelightArgs& a, const std::vector<fs::path>& outputs) {
  PifRelighter pif(a.input, !a.no_static_layer);
  std::vector<std::vector<Light>> sets;
  for (const std::string& file : a.lights) sets.push_back(read_lights_file(file, pif.frame()));
  for (size_t i = 0; i < sets.size(); ++i) {
    double ms = 0;
    Image out = pif.relight(sets[i], a.window, ms);
    write_image(outputs[i], out);
    report(outputs[i], out, ms, "spherical harmonics");
  }
}

void relight_capture_files(const RelightArgs& a, const std::vector<fs::path>& outputs) {
  if (a.interp.empty())
    throw Error(a.input + " is a capture folder: give --interp nearest|bilinear|bicubic "
                "(or relight its encoded .pif)");
  Interp interp = parse_interp(a.interp, "--interp");
  Manifest manifest = read_manifest(a.input);
  std::vector<std::vector<Light>> sets;
  for (const std::string& file : a.lights)
    sets.push_back(read_lights_file(file, manifest.world_frame));
  CaptureStack capture = load_capture(a.input, {false, progress_line("loading frames")});
  for (size_t i = 0; i < sets.size(); ++i) {
    auto t0 = std::chrono::steady_clock::now();
    Image out = relight_samples(capture, sets[i], interp);
    if (!a.no_static_layer) add_static_layer(out, capture.static_layer, capture.width);
    double ms = ms_since(t0);
    write_image(outputs[i], out);
    report(outputs[i], out, ms, "raw samples, " + a.interp);
  }
}

void run_relight(const RelightArgs& a) {
  keep_freed_memory();  // many lights files: each relight reuses the last one's pages
  bool is_capture = fs::is_directory(a.input);
  if (is_capture && !a.window.empty())
    throw Error("--window relights part of a .pif; it does not apply to a capture folder");
  if (!is_capture && !a.interp.empty())
    throw Error("--interp relights raw samples: give a capture folder, not " + a.input);
  const std::vector<fs::path> outputs = output_paths(a);
  if (is_capture)
    relight_capture_files(a, outputs);
  else
    relight_pif_files(a, outputs);
}

}  // namespace

void add_relight_command(CLI::App& app) {
  auto args = std::make_shared<RelightArgs>();
  CLI::App* cmd = app.add_subcommand("relight", "Relight a .pif (or a capture's raw samples)");
  cmd->add_option("input", args->input, ".pif file, or a capture folder with --interp")
      ->required()->check(CLI::ExistingPath);
  cmd->add_option("--lights", args->lights,
                  "Lights JSON file(s) (renderer coordinates); several relight the input once "
                  "each into the -o folder")
      ->required()->expected(1, -1)->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", args->output,
                  "Output image (.exr linear, .png sRGB), or the folder of one image per lights "
                  "file (named after it)")
      ->required();
  cmd->add_option("--format", args->format, "exr | png | jpg: the images' format in an -o folder")
      ->capture_default_str();
  cmd->add_option("--interp", args->interp, "nearest | bilinear | bicubic (capture folders)");
  cmd->add_option("--window", args->window, "X,Y,WIDTH,HEIGHT: relight only this crop (.pif)");
  cmd->add_flag("--no-static-layer", args->no_static_layer,
                "Leave out the static layer (what the scene shows without the grid light, kept "
                "by the capture): the new lights alone");
  cmd->callback([args] { run_relight(*args); });
}

}  // namespace plenillum::cli
