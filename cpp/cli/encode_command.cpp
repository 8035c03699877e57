// plenillum encode DIR -o FILE.pif: load a capture, project every pixel onto SH, write the .pif.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "capture/capture_stack.h"
#include "capture/lightfield.h"
#include "cli/commands.h"
#include "cli/progress_line.h"
#include "container/pif.h"
#include "encode/encoder.h"
#include "encode/write_options.h"
#include "util/error.h"

namespace plenillum::cli {

namespace {

struct EncodeArgs {
  std::string capture_dir, output;
  int lmax = 4;
  std::string fit = "quadrature", regularizer = "none";
  double lambda = 0;
  bool allow_nonfinite = false, no_constant_pixels = false;
  CodecChoice codec;
};

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void encode_one(const EncodeArgs& a) {
  auto t0 = std::chrono::steady_clock::now();
  FitOptions fit{a.lmax, parse_fit_method(a.fit, "--fit"),
                 parse_regularizer(a.regularizer, "--regularizer"), a.lambda};
  LoadOptions load{a.allow_nonfinite, progress_line("loading frames")};
  CaptureStack capture = load_capture(a.capture_dir, load);
  double t_load = seconds_since(t0);
  if (capture.nonfinite_replaced > 0)
    std::fprintf(stderr, "%s: %zu non-finite sample values (NaN/Inf) replaced by 0 "
                 "(--allow-nonfinite)\n", a.capture_dir.c_str(), capture.nonfinite_replaced);
  Projector projector = make_projector(capture.grid, fit);
  std::fprintf(stderr, "fit: %s\n", projector.summary().c_str());
  auto t1 = std::chrono::steady_clock::now();
  CoefficientMaps maps = project_capture(capture, projector, progress_line("encoding"));
  double t_project = seconds_since(t1);
  auto t2 = std::chrono::steady_clock::now();
  CodecChoice choice = a.codec;
  if (a.no_constant_pixels) choice.constant_fraction = 0;
  PifWriteOptions options = pif_write_options(choice, maps.count(), capture_peak(capture));
  options.depth = capture.depth;  // the depth section, when the capture has one
  PifWriteReport report = write_pif(a.output, maps, pif_meta(capture.manifest, projector),
                                    options);
  double t_write = seconds_since(t2);
  auto bytes = report.bytes;
  double raw = double(capture.samples.size()) * sizeof(float);
  std::printf("%s: %dx%d, %d directions, l_max %d (%d coefficients), codec %s, %llu bytes "
              "(%.3f bytes/pixel), %.1f:1 against raw float32 samples; %d of %d tiles at a "
              "lower order, %d empty; %llu constant pixels; load %.2f s, project %.2f s, "
              "code+write %.2f s, total %.2f s\n",
              a.output.c_str(), capture.width, capture.height, capture.grid.size(), maps.lmax,
              maps.count(), a.codec.codec.c_str(), static_cast<unsigned long long>(bytes),
              double(bytes) / double(capture.pixels()), raw / double(bytes),
              report.reduced_order_tiles, report.tiles, report.empty_tiles,
              static_cast<unsigned long long>(report.constant_pixels), t_load, t_project,
              t_write, seconds_since(t0));
}

// A two-plane light field: every view folder becomes OUT/view_SS_TT.pif, then OUT/lightfield.json
// indexes them (docs/lightfield.md). Each view is encoded exactly as a single capture is.
void encode_light_field(const EncodeArgs& a) {
  namespace fs = std::filesystem;
  LightField lf = read_light_field(a.capture_dir);
  fs::path out(a.output);
  if (out.extension() == ".pif")
    throw Error(a.capture_dir + " is a two-plane light field: -o names an output folder (one .pif "
                "per view and lightfield.json), not a .pif file");
  if (fs::exists(out) && !fs::is_directory(out))
    throw Error(a.output + ": exists and is not a folder");
  fs::create_directories(out);
  LightField encoded = make_light_field(lf.geometry, lf.depth, "pif");
  for (size_t i = 0; i < lf.views.size(); ++i) {
    EncodeArgs view = a;
    view.capture_dir = (light_field_dir(a.capture_dir) / lf.views[i].path).string();
    view.output = (out / encoded.views[i].path).string();
    encode_one(view);
  }
  write_light_field(encoded, out);
  std::printf("%s: light field of %zu views indexed in %s\n", a.output.c_str(), lf.views.size(),
              (out / kLightFieldFile).c_str());
}

void run_encode(const EncodeArgs& a) {
  is_light_field(a.capture_dir) ? encode_light_field(a) : encode_one(a);
}

}  // namespace

void add_encode_command(CLI::App& app) {
  auto args = std::make_shared<EncodeArgs>();
  CLI::App* cmd = app.add_subcommand("encode", "Project a capture onto spherical harmonics (.pif)");
  cmd->add_option("capture", args->capture_dir, "Capture folder (with manifest.json), or a two-plane light field (lightfield.json)")
      ->required()->check(CLI::ExistingDirectory);
  cmd->add_option("-o,--output", args->output, "Output .pif file (a light field: output folder)")->required();
  cmd->add_option("--lmax", args->lmax, "Highest SH band")->check(CLI::Range(0, 64));
  cmd->add_option("--fit", args->fit, "quadrature | lsq");
  cmd->add_option("--regularizer", args->regularizer, "none | tikhonov | laplace_beltrami (lsq)");
  cmd->add_option("--lambda", args->lambda, "Regularisation weight (lsq)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--tile-size", args->codec.tile_size, "Tile edge in pixels")
      ->check(CLI::Range(8, 4096));
  cmd->add_option("--codec", args->codec.codec, "raw | dct | vq");
  cmd->add_option("--quality", args->codec.quality_db,
                  "dct: target noise PSNR in dB against the brightest sample (higher = larger)");
  cmd->add_option("--color", args->codec.color, "auto | rgb | ycocg (auto: ycocg for dct/vq)");
  cmd->add_option("--matrix", args->codec.matrix, "dct quantisation matrix: flat | jpeg");
  cmd->add_option("--adaptive-order", args->codec.adaptive_order,
                  "Per tile, drop the highest bands while they hold at most this energy fraction")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--constant-threshold", args->codec.constant_fraction,
                  "Store a pixel as its constant when its k >= 1 energy is at most this fraction "
                  "of its k = 0 energy")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--no-constant-pixels", args->no_constant_pixels,
                "Never store a pixel as its constant (same as --constant-threshold 0)");
  cmd->add_flag("--allow-nonfinite", args->allow_nonfinite,
                "Replace NaN/Inf pixels by 0 (and report them) instead of failing");
  cmd->callback([args] { run_encode(*args); });
}

}  // namespace plenillum::cli
