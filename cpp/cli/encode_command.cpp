// plenillum encode DIR -o FILE.pif: stream a capture through the SH projection into a .pif
// (encode/stream_encoder.h), optionally within --memory-budget.
#include <malloc.h>

#include <cstdio>
#include <filesystem>

#include "capture/lightfield.h"
#include "cli/commands.h"
#include "cli/progress_line.h"
#include "encode/stream_encoder.h"
#include "image/image_io.h"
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
  std::string memory_budget;  // empty: no bound
  bool no_shadows = false;
  std::string unshadowed;     // the unshadowed pass as its own capture folder
  int hull_resolution = ShadowEncodeOptions{}.hull_resolution;
  double shadow_agreement = ShadowEncodeOptions{}.min_agreement;
};

// Process settings that speed up reading hundreds of EXR frames band by band (measured on a
// 1024x256 x 200 capture: system time halved): malloc keeps blocks under 8 MiB in its heap and
// does not hand freed memory back below 256 MiB, so the per-file buffers of OpenEXR and OIIO are
// reused instead of being mapped, faulted in and unmapped again for every band of every frame
// (the encoder's large buffers are still mapped and returned); and OpenEXR decodes on the calling
// thread, since the encoder already reads two frames at once. The CLI only: the library leaves a
// host process's (Python's) allocator and OIIO settings alone.
void tune_process_for_encoding() {
  ::mallopt(M_MMAP_THRESHOLD, 8 << 20);
  ::mallopt(M_TRIM_THRESHOLD, 256 << 20);
  set_exr_decode_threads(1);
}

void encode_one(const EncodeArgs& a) {
  StreamEncodeOptions o;
  o.fit = FitOptions{a.lmax, parse_fit_method(a.fit, "--fit"),
                     parse_regularizer(a.regularizer, "--regularizer"), a.lambda};
  o.codec = a.codec;
  if (a.no_constant_pixels) o.codec.constant_fraction = 0;
  o.allow_nonfinite = a.allow_nonfinite;
  if (!a.memory_budget.empty()) o.memory_budget = parse_memory_size(a.memory_budget, "--memory-budget");
  o.progress = progress_line("encoding");
  o.shadows = !a.no_shadows;
  o.unshadowed_dir = a.unshadowed;
  o.shadow.hull_resolution = a.hull_resolution;
  o.shadow.min_agreement = a.shadow_agreement;
  StreamEncodeReport r = encode_capture_to_pif(a.capture_dir, a.output, o);
  if (r.nonfinite_replaced > 0)
    std::fprintf(stderr, "%s: %zu non-finite sample values (NaN/Inf) replaced by 0 "
                 "(--allow-nonfinite)\n", a.capture_dir.c_str(), r.nonfinite_replaced);
  std::fprintf(stderr, "fit: %s\n", r.projector.summary().c_str());
  std::fprintf(stderr, "plan: %d strip%s of %d rows read in bands of %d rows, %d pass%s%s, "
               "buffers about %.1f MiB\n", r.plan.strips, r.plan.strips == 1 ? "" : "s",
               r.plan.strip_rows, r.plan.band_rows, r.plan.passes, r.plan.passes == 1 ? "" : "es",
               r.plan.passes == 2 && r.plan.scan_rows != r.plan.band_rows
                   ? (" (the first in bands of " + std::to_string(r.plan.scan_rows) + " rows)").c_str()
                   : "",
               double(r.plan.bytes) / (1 << 20));
  if (r.shadow_layer_left_out)
    std::fprintf(stderr, "shadow layer: left out: --memory-budget streams the capture and the "
                 "layer needs it whole (docs/shadows.md); the .pif is the seed's plain SH\n");
  if (r.shadow_layer)
    std::fprintf(stderr, "shadow layer: hull %dx%dx%d of %.4g units, %llu of %llu pixels traced "
                 "(mean agreement with the capture's shadows %.3f; %llu more agreed but plain SH fits "
                 "their samples better); hull %.2f s, agreement %.2f s\n",
                 r.shadows.hull_nx, r.shadows.hull_ny, r.shadows.hull_nz, r.shadows.hull_cell,
                 static_cast<unsigned long long>(r.shadows.traced_pixels),
                 static_cast<unsigned long long>(r.shadows.pixels), r.shadows.mean_agreement,
                 static_cast<unsigned long long>(r.shadows.plain_fits_better),
                 r.shadows.hull_seconds, r.shadows.agreement_seconds);
  const PifWriteReport& w = r.written;
  const int count = r.projector.options.lmax >= 0 ? sh_count(r.projector.options.lmax) : 0;
  const double pixels = double(r.width) * r.height;
  const double raw = pixels * 3 * r.directions * sizeof(float);
  std::printf("%s: %dx%d, %d directions, l_max %d (%d coefficients), codec %s, %llu bytes "
              "(%.3f bytes/pixel), %.1f:1 against raw float32 samples; %d of %d tiles at a "
              "lower order, %d empty; %llu constant pixels; read %.2f s, project %.2f s, code+write %.2f s, "
              "total %.2f s\n",
              a.output.c_str(), r.width, r.height, r.directions, r.projector.options.lmax, count,
              a.codec.codec.c_str(), static_cast<unsigned long long>(w.bytes),
              double(w.bytes) / pixels, raw / double(w.bytes), w.reduced_order_tiles, w.tiles,
              w.empty_tiles, static_cast<unsigned long long>(w.constant_pixels), r.read_seconds, r.project_seconds, r.code_seconds, r.seconds);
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
  tune_process_for_encoding();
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
                  "dct: target noise PSNR in dB against the capture's peak, fireflies excepted "
                  "(higher = larger)");
  cmd->add_option("--color", args->codec.color, "auto | rgb | ycocg (auto: ycocg for dct/vq)");
  cmd->add_option("--matrix", args->codec.matrix, "dct quantisation matrix: flat | jpeg");
  cmd->add_option("--adaptive-order", args->codec.adaptive_order,
                  "Per tile, drop the highest bands while they hold at most this energy fraction")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--memory-budget", args->memory_budget,
                  "Bound the encoder's buffers (e.g. 512M, 4G): frames are read and coded a strip "
                  "of tile rows at a time; the .pif is the same as without a bound");
  cmd->add_option("--constant-threshold", args->codec.constant_fraction,
                  "Store a pixel as its constant when its k >= 1 energy is at most this fraction "
                  "of its k = 0 energy")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--no-constant-pixels", args->no_constant_pixels,
                "Never store a pixel as its constant (same as --constant-threshold 0)");
  cmd->add_flag("--no-shadows", args->no_shadows,
                "Leave out the shadow layer: the seed's plain SH of the shadowed frames");
  cmd->add_option("--unshadowed", args->unshadowed,
                  "The unshadowed pass as a capture folder of its own (same grid and camera)")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--hull-resolution", args->hull_resolution,
                  "Voxels along the visibility hull's longest side")
      ->check(CLI::Range(16, 2048));
  cmd->add_option("--shadow-agreement", args->shadow_agreement,
                  "Trace a pixel's shadows where the hull matches at least this share of the "
                  "capture's own shadows there (else keep its plain SH)")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_flag("--allow-nonfinite", args->allow_nonfinite,
                "Replace NaN/Inf pixels by 0 (and report them) instead of failing");
  cmd->callback([args] { run_encode(*args); });
}

}  // namespace plenillum::cli
